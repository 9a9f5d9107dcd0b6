//! Test hooks, compiled only with the cargo feature `fault-injection`
//! (which this crate's own tests turn on through a dev-dependency on
//! itself): a worker that misbehaves at a chosen epoch ([`Fault`]), the
//! coordinator's building of seeded members held or failing
//! ([`SeedsFault`]), the [`Gate`] a test opens to let a held step go
//! on, and the [`JobClock`] that measures jobs' running time as the test
//! says. They let recovery and time limits be tested without depending on
//! timing; a production build has none of them.

use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

use trivolve_evolve::StopFlag;

/// Test hooks: a worker that misbehaves on purpose at a chosen epoch, so
/// recovery can be tested without depending on timing.
#[derive(Clone, Debug)]
pub enum Fault {
    /// The worker dies (its stream closes, it does not reconnect) instead of
    /// reporting the first island epoch numbered `epoch` or later.
    DieBeforeReporting {
        /// The first island epoch the fault applies to.
        epoch: u64,
    },
    /// The worker keeps its stream and heartbeats but never reports the first
    /// island epoch numbered `epoch` or later (once; it behaves afterwards), so
    /// only the coordinator's epoch deadline can notice.
    StallOnce {
        /// The first island epoch the fault applies to.
        epoch: u64,
    },
    /// The worker keeps its stream open but stops its heartbeats and answers
    /// from the first island epoch numbered `epoch` or later (a hung process)
    /// until its next connection, so only the heartbeat timeout can notice.
    GoSilent {
        /// The first island epoch the fault applies to.
        epoch: u64,
    },
    /// Island epochs numbered `epoch` or later wait, before being reported,
    /// until `gate` is opened (or the job is dropped): the test decides when
    /// the job moves on.
    Hold {
        /// The first island epoch the fault applies to.
        epoch: u64,
        /// What lets the held epochs go on.
        gate: Gate,
    },
    /// The first island epoch numbered `epoch` or later stops after its
    /// first generation until `gate` is opened or the epoch is stopped (the
    /// job dropped): a long epoch that only a stop can end early.
    HoldMidEpoch {
        /// The first island epoch the fault applies to.
        epoch: u64,
        /// What lets the held epoch go on.
        gate: Gate,
    },
}

/// A gate for [`Fault::Hold`]: closed until [`Gate::open`].
#[derive(Clone, Debug, Default)]
pub struct Gate(Arc<(Mutex<GateState>, Condvar)>);

#[derive(Debug, Default)]
struct GateState {
    open: bool,
    waiting: usize,
}

impl Gate {
    /// A closed gate.
    pub fn new() -> Self {
        Gate::default()
    }

    /// Lets every waiting and future epoch through.
    pub fn open(&self) {
        let (m, cv) = &*self.0;
        if let Ok(mut s) = m.lock() {
            s.open = true;
        }
        cv.notify_all();
    }

    /// Waits until at least one epoch is held at the gate (false after `timeout`).
    pub fn wait_held(&self, timeout: Duration) -> bool {
        let (m, cv) = &*self.0;
        let Ok(guard) = m.lock() else { return false };
        cv.wait_timeout_while(guard, timeout, |s| s.waiting == 0 && !s.open)
            .map(|(s, _)| s.waiting > 0)
            .unwrap_or(false)
    }

    /// Whether the gate has been opened.
    pub fn is_open(&self) -> bool {
        self.0 .0.lock().is_ok_and(|s| s.open)
    }

    /// Blocks the calling thread until the gate is open or `stop` is raised
    /// (looked at every few milliseconds: a flag has no waker).
    pub(crate) fn pass_until(&self, stop: &StopFlag) {
        let (m, cv) = &*self.0;
        let Ok(mut s) = m.lock() else { return };
        s.waiting += 1;
        cv.notify_all();
        while !s.open && !stop.is_raised() {
            s = match cv.wait_timeout(s, Duration::from_millis(10)) {
                Ok((s, _)) => s,
                Err(_) => return,
            };
        }
        s.waiting -= 1;
    }
}

/// The jobs' running time as the coordinator reads it for their time limits
/// (`CoordinatorConfig::job_clock`): it stands still until the test
/// advances it, so a limit is reached when the test says, however long the
/// epochs before take on a loaded machine.
#[derive(Clone, Debug, Default)]
pub struct JobClock(Arc<Mutex<Duration>>);

impl JobClock {
    /// A clock at zero that moves only when the test advances it.
    pub fn new() -> Self {
        JobClock::default()
    }

    /// Moves the clock on by `by`.
    pub fn advance(&self, by: Duration) {
        if let Ok(mut now) = self.0.lock() {
            *now += by;
        }
    }

    /// The time advanced so far.
    pub(crate) fn now(&self) -> Duration {
        self.0.lock().map_or(Duration::ZERO, |now| *now)
    }
}

/// Test hooks: the coordinator's building of a job's seeded initial members
/// (greedy, MWT) held or failing on purpose, so tests see the engine go on
/// meanwhile and the job fail alone, without depending on timing.
#[derive(Clone, Debug)]
pub enum SeedsFault {
    /// Every build waits until `gate` is opened.
    Hold(Gate),
    /// Every build panics, as a bug in a baseline would.
    Panic,
}

impl SeedsFault {
    /// Runs the hook: waits at the gate, or panics.
    pub(crate) fn fire(&self) {
        match self {
            SeedsFault::Hold(gate) => gate.pass_until(&StopFlag::new()),
            SeedsFault::Panic => panic!("the seeds fault hook"),
        }
    }
}
