//! A request to stop a run early, raised from outside the optimizer (a
//! signal handler, a timer, a cancelled job) and read by islands at safe
//! points: before each member of the initial population, before each
//! generation, and before each member's alteration inside a generation.
//!
//! The optimizer never raises it itself and never reads a clock: the shell
//! decides *when* to stop, the islands decide only *where* it is safe. A run
//! whose flag is never raised is byte-identical to one without a flag.

use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Arc;

use crate::StopReason;

/// A shared, cloneable stop request with the reason of whoever raised it
/// first (later raises do not change the reason).
#[derive(Clone, Debug, Default)]
pub struct StopFlag(Arc<AtomicU8>);

const NOT_RAISED: u8 = 0;

fn encode(r: StopReason) -> u8 {
    match r {
        StopReason::Generations => 1,
        StopReason::Stagnation => 2,
        StopReason::TimeLimit => 3,
        StopReason::Target => 4,
        StopReason::Interrupted => 5,
    }
}

fn decode(v: u8) -> Option<StopReason> {
    Some(match v {
        1 => StopReason::Generations,
        2 => StopReason::Stagnation,
        3 => StopReason::TimeLimit,
        4 => StopReason::Target,
        5 => StopReason::Interrupted,
        _ => return None,
    })
}

impl StopFlag {
    /// A flag that nobody has raised yet.
    pub fn new() -> Self {
        StopFlag::default()
    }

    /// Asks every island that reads this flag to stop at its next safe
    /// point. The first reason wins.
    pub fn raise(&self, reason: StopReason) {
        let _ = self.0.compare_exchange(NOT_RAISED, encode(reason), Ordering::SeqCst, Ordering::SeqCst);
    }

    /// Whether a stop was asked for.
    pub fn is_raised(&self) -> bool {
        self.0.load(Ordering::Relaxed) != NOT_RAISED
    }

    /// The reason given by the first [`StopFlag::raise`], if any.
    pub fn reason(&self) -> Option<StopReason> {
        decode(self.0.load(Ordering::SeqCst))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_reason_wins_and_clones_share_the_flag() {
        let a = StopFlag::new();
        let b = a.clone();
        assert!(!a.is_raised());
        assert_eq!(a.reason(), None);
        b.raise(StopReason::TimeLimit);
        a.raise(StopReason::Interrupted);
        assert!(a.is_raised());
        assert_eq!(a.reason(), Some(StopReason::TimeLimit));
    }
}
