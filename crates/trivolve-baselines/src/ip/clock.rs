//! The exact path's clock: the `--time-limit` deadline that every phase
//! checks, and the seconds each phase took (for the report).
//!
//! Without a time limit the deadline never passes, so no clock reading
//! decides anything: the timings are only reported. A test can make the
//! deadline pass at the first check of a chosen phase (a hook, no timing),
//! to see what every phase returns when stopped.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A phase of the exact path, in the order they run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Phase {
    /// The start triangulation (the better of Delaunay and greedy).
    Start,
    /// The flip descent from the start (sums of criteria only).
    Descent,
    /// The empty pairs and triangles (and, for `mw`, the diamond test and
    /// the LMT-skeleton).
    Enumeration,
    /// The objective's coefficients of every variable.
    Model,
    /// The LP by column generation: restricted LP solves and pricing.
    Pricing,
    /// Reduced-cost fixing.
    Fixing,
    /// The integer program (or the whole model's LP relaxation).
    Program,
}

impl Phase {
    /// Every phase, in order.
    #[cfg(test)]
    pub(crate) const ALL: [Phase; 7] =
        [Phase::Start, Phase::Descent, Phase::Enumeration, Phase::Model, Phase::Pricing, Phase::Fixing, Phase::Program];

    /// The phase's key in the report (`"phases"` of `baseline --method exact`).
    pub(crate) fn name(self) -> &'static str {
        match self {
            Phase::Start => "start",
            Phase::Descent => "descent",
            Phase::Enumeration => "enumeration",
            Phase::Model => "model",
            Phase::Pricing => "pricing",
            Phase::Fixing => "fixing",
            Phase::Program => "program",
        }
    }
}

/// The deadline and the phase timings of one solve.
pub(crate) struct Clock {
    deadline: Option<Instant>,
    /// Test hook: the deadline passes at the first check in this phase.
    expire_in: Option<Phase>,
    /// Set once the deadline has passed: every later check says so too.
    expired: AtomicBool,
    current: Phase,
    since: Instant,
    timings: Vec<(&'static str, f64)>,
}

impl Clock {
    /// A clock whose deadline is `time_limit_seconds` from now (never without one).
    pub(crate) fn new(time_limit_seconds: Option<f64>) -> Clock {
        let now = Instant::now();
        let deadline = time_limit_seconds
            .and_then(|s| Duration::try_from_secs_f64(s.max(0.0)).ok())
            .and_then(|d| now.checked_add(d));
        // A limit too large for the clock is no limit; 0 (or less) is spent at the first check.
        Clock {
            deadline,
            expire_in: None,
            expired: AtomicBool::new(false),
            current: Phase::Start,
            since: now,
            timings: Vec::new(),
        }
    }

    /// A clock without a time limit whose deadline passes at the first
    /// check in `phase` (the test hook).
    #[cfg(test)]
    pub(crate) fn expiring_in(phase: Phase) -> Clock {
        Clock { expire_in: Some(phase), ..Clock::new(None) }
    }

    /// Ends the current phase (recording its seconds) and starts `phase`.
    pub(crate) fn enter(&mut self, phase: Phase) {
        self.close();
        self.current = phase;
    }

    /// Records the current phase's seconds (once; a phase entered twice adds up).
    fn close(&mut self) {
        let now = Instant::now();
        let s = now.duration_since(self.since).as_secs_f64();
        self.since = now;
        let name = self.current.name();
        match self.timings.iter_mut().find(|(n, _)| *n == name) {
            Some((_, t)) => *t += s,
            None => self.timings.push((name, s)),
        }
    }

    /// The seconds per phase so far, in the order they ran (the current one included).
    pub(crate) fn timings(&mut self) -> Vec<(&'static str, f64)> {
        self.close();
        self.timings.clone()
    }

    /// Whether the deadline has passed (sticky: once it has, it stays so).
    pub(crate) fn passed(&self) -> bool {
        if self.expired.load(Ordering::Relaxed) {
            return true;
        }
        let now = self.expire_in == Some(self.current) || self.deadline.is_some_and(|d| Instant::now() >= d);
        if now {
            self.expired.store(true, Ordering::Relaxed);
        }
        now
    }

    /// The seconds left for a solver's own limit: `None` without a time
    /// limit (and without the hook), 0 once the deadline has passed.
    pub(crate) fn remaining(&self) -> Option<f64> {
        if self.passed() {
            return Some(0.0);
        }
        self.deadline.map(|d| d.saturating_duration_since(Instant::now()).as_secs_f64())
    }
}
