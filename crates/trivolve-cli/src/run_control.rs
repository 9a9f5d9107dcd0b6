//! What stops a local run from outside the optimizer besides its wall-time
//! limit (`trivolve_run::TimeLimit`): SIGINT / SIGTERM (a signal thread).
//! It only raises the run's [`StopFlag`]; the islands stop at their next
//! safe point and the run ends with the best so far, so the optimizer
//! itself never reads a clock.
//!
//! Signals come through `signal-hook` (its iterator: a self-pipe read by a
//! thread of ours, so nothing but an atomic write happens in the handler). It
//! is the crate behind tokio's own signal handling, already in our tree, and
//! unlike `ctrlc` it says which signal came, which picks the exit code.

use std::sync::atomic::{AtomicI32, Ordering};
use std::sync::Arc;

use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;
use trivolve_evolve::{StopFlag, StopReason};

use crate::CliError;

/// SIGINT and SIGTERM for the rest of the process: the first raises the stop
/// flag with [`StopReason::Interrupted`]; a second one exits at once with
/// 128 + its number, writing nothing more.
pub struct Interrupts {
    received: Arc<AtomicI32>,
}

impl Interrupts {
    pub fn install(stop: &StopFlag) -> Result<Self, CliError> {
        let mut signals = Signals::new([SIGINT, SIGTERM])
            .map_err(|e| CliError::check(format!("cannot handle SIGINT and SIGTERM: {e}")))?;
        let received = Arc::new(AtomicI32::new(0));
        let (stop, seen) = (stop.clone(), received.clone());
        std::thread::spawn(move || {
            for signal in signals.forever() {
                if seen.compare_exchange(0, signal, Ordering::SeqCst, Ordering::SeqCst).is_ok() {
                    stop.raise(StopReason::Interrupted);
                } else {
                    std::process::exit(128 + signal);
                }
            }
        });
        Ok(Interrupts { received })
    }

    /// The first signal received, if any.
    pub fn received(&self) -> Option<i32> {
        Some(self.received.load(Ordering::SeqCst)).filter(|&s| s != 0)
    }

    /// The error that ends an interrupted command (exit code 128 + signal).
    pub fn error(&self) -> Option<CliError> {
        self.received().map(|signal| CliError::Interrupted { signal })
    }
}

/// The conventional name of the signals handled here.
pub fn signal_name(signal: i32) -> &'static str {
    match signal {
        SIGINT => "SIGINT",
        SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}
