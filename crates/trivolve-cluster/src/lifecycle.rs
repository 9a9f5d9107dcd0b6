//! How a job ends, and which workers a tick finds gone: the pure part of the
//! job state machine, in the way `EpochDriver` and [`crate::schedule`] are
//! pure. Events come in (a client's cancel, a tick's clock readings as
//! durations), effects go out (an [`End`]: the state to commit and publish,
//! whether the best so far is the result, whether the job's workers drop
//! it, whether a running slot is freed); the engine is the shell that applies
//! them to the store, the workers' streams and the watchers. Nothing here
//! reads a clock or touches a socket.
//!
//! The rest of the state machine, what happens to a job while it runs (an
//! epoch's end, a worker lost, islands placed on a joining worker or moved
//! at a boundary), is [`crate::running`]'s, pure in the same way.

use std::collections::{BTreeMap, BTreeSet};
use std::time::Duration;

use trivolve_evolve::StopReason;

use crate::job::{JobState, Stop};

/// Where a job is, as far as ending it goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Phase {
    /// Out of the queue, its seeded members being built (it holds a running slot).
    Building,
    /// Waiting for a running slot.
    Queued,
    /// Its islands run on workers.
    Running,
    /// Stored as finished.
    Ended,
    /// Not in the store.
    Unknown,
}

/// Why a job's workers drop it (the `DropJob` reason they log).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum DropWhy {
    /// A client cancelled it.
    Cancelled,
    /// It failed.
    Failed,
    /// A time limit ended it mid-epoch.
    TimeLimit,
}

/// The effects of ending a job, for the engine to apply in this order:
/// commit the end (with the best member so far as its result when
/// `with_result`) and publish its state event; then tell its workers to drop
/// it; then admit queued jobs into the freed running slot.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct End {
    /// Its final state.
    pub state: JobState,
    /// Why it stopped, for a success.
    pub stop: Option<Stop>,
    /// Why it failed (empty otherwise).
    pub error: String,
    /// The best member of the epochs finished is the job's result.
    pub with_result: bool,
    /// Its workers drop it, stopping the epochs still running there.
    pub drop: Option<DropWhy>,
    /// It held a running slot: queued jobs may start.
    pub admit: bool,
}

impl End {
    fn without_result(state: JobState, error: String, phase: Phase) -> End {
        let why = if state == JobState::Cancelled { DropWhy::Cancelled } else { DropWhy::Failed };
        End {
            state,
            stop: None,
            error,
            with_result: false,
            drop: (phase == Phase::Running).then_some(why),
            admit: matches!(phase, Phase::Running | Phase::Building),
        }
    }
}

/// A cancel of a job the store does not hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct NotFound;

/// A client cancels the job: it ends CANCELLED wherever it is; a finished
/// job is left as it is (`None`).
pub(crate) fn on_cancel(phase: Phase) -> Result<Option<End>, NotFound> {
    match phase {
        Phase::Building | Phase::Queued | Phase::Running => {
            Ok(Some(End::without_result(JobState::Cancelled, String::new(), phase)))
        }
        Phase::Ended => Ok(None),
        Phase::Unknown => Err(NotFound),
    }
}

/// The job cannot go on (`reason`, which the job's error keeps): it ends FAILED.
pub(crate) fn on_failure(phase: Phase, reason: &str) -> End {
    End::without_result(JobState::Failed, reason.to_string(), phase)
}

/// Whose time limit a running job ran past.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Overtime {
    /// `--max-job-seconds`.
    Coordinator(Duration),
    /// The job's `termination.time_limit`.
    Job(Duration),
}

/// Whether a job that has run for `elapsed` is past the coordinator's
/// wall-time limit (checked first) or its own time limit. The job's own limit
/// is otherwise read at epoch boundaries only; this stops it mid-epoch.
pub(crate) fn overtime(elapsed: Duration, coordinator: Option<Duration>, job: Option<Duration>) -> Option<Overtime> {
    match (coordinator, job) {
        (Some(limit), _) if elapsed > limit => Some(Overtime::Coordinator(limit)),
        (_, Some(limit)) if elapsed > limit => Some(Overtime::Job(limit)),
        _ => None,
    }
}

/// A running job ran past a time limit: SUCCEEDED with the best member of
/// the epochs finished so far (`has_best`) and the limit as its stop reason,
/// or FAILED when no epoch finished (there is no result). Either way its
/// epoch in flight is stopped on the workers.
pub(crate) fn on_overtime(which: Overtime, has_best: bool) -> End {
    let (stop, reason) = match which {
        Overtime::Coordinator(limit) => (
            Stop::WallTimeLimit,
            format!(
                "no epoch finished within the coordinator's wall-time limit of {} s (--max-job-seconds)",
                limit.as_secs_f64()
            ),
        ),
        Overtime::Job(limit) => (
            Stop::Run(StopReason::TimeLimit),
            format!("no epoch finished within the job's time limit of {} s", limit.as_secs_f64()),
        ),
    };
    if has_best {
        End {
            state: JobState::Succeeded,
            stop: Some(stop),
            error: String::new(),
            with_result: true,
            drop: Some(DropWhy::TimeLimit),
            admit: true,
        }
    } else {
        on_failure(Phase::Running, &reason)
    }
}

/// A task outstanding on a worker, as a tick sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Outstanding<W> {
    /// The worker running it.
    pub worker: W,
    /// Since it was sent.
    pub age: Duration,
    /// Epochs it runs: the current one and the replayed ones.
    pub epochs: u32,
}

/// The workers with a task past its deadline: the epoch deadline times the
/// epochs the task runs (replays included) times the turns it may wait for
/// one of its worker's threads (the worker's outstanding tasks beyond its
/// `threads` queue there). A worker missing from `threads` counts as one thread.
pub(crate) fn late_workers<W: Copy + Ord>(
    tasks: &[Outstanding<W>],
    threads: &BTreeMap<W, u32>,
    epoch_deadline: Duration,
) -> BTreeSet<W> {
    let mut outstanding: BTreeMap<W, u32> = BTreeMap::new();
    for t in tasks {
        *outstanding.entry(t.worker).or_default() += 1;
    }
    tasks
        .iter()
        .filter(|t| {
            let threads = threads.get(&t.worker).map_or(1, |&n| n.max(1));
            let turns = outstanding.get(&t.worker).copied().unwrap_or(1).div_ceil(threads).max(1);
            t.age > epoch_deadline * t.epochs * turns
        })
        .map(|t| t.worker)
        .collect()
}

/// The workers not heard from (no heartbeat, no message) for longer than `timeout`.
pub(crate) fn silent_workers<W: Copy + Ord>(
    quiet_for: impl IntoIterator<Item = (W, Duration)>,
    timeout: Duration,
) -> Vec<W> {
    quiet_for.into_iter().filter(|&(_, q)| q > timeout).map(|(w, _)| w).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: Duration = Duration::from_secs(1);

    #[test]
    fn a_cancel_ends_the_job_wherever_it_is_and_frees_only_what_it_held() {
        let running = on_cancel(Phase::Running).unwrap().unwrap();
        assert_eq!((running.state, running.stop, running.with_result), (JobState::Cancelled, None, false));
        assert_eq!((running.drop, running.admit), (Some(DropWhy::Cancelled), true), "its workers stop its epochs");
        let queued = on_cancel(Phase::Queued).unwrap().unwrap();
        assert_eq!((queued.drop, queued.admit), (None, false), "no worker and no slot to free");
        let building = on_cancel(Phase::Building).unwrap().unwrap();
        assert_eq!((building.drop, building.admit), (None, true), "its running slot is freed");
        assert_eq!(building.state, JobState::Cancelled);
        assert_eq!(on_cancel(Phase::Ended), Ok(None), "a finished job is left as it is");
        assert_eq!(on_cancel(Phase::Unknown), Err(NotFound));
    }

    #[test]
    fn a_failure_keeps_its_reason_and_drops_a_running_job_from_its_workers() {
        let e = on_failure(Phase::Running, "cannot store the epoch: too big");
        assert_eq!((e.state, e.error.as_str()), (JobState::Failed, "cannot store the epoch: too big"));
        assert_eq!((e.drop, e.admit, e.with_result), (Some(DropWhy::Failed), true, false));
        let unloaded = on_failure(Phase::Queued, "stored spec: bad");
        assert_eq!((unloaded.drop, unloaded.admit), (None, false));
    }

    #[test]
    fn the_coordinators_limit_is_checked_before_the_jobs_and_only_past_it() {
        assert_eq!(overtime(2 * S, Some(S), Some(S)), Some(Overtime::Coordinator(S)));
        assert_eq!(overtime(2 * S, Some(3 * S), Some(S)), Some(Overtime::Job(S)));
        assert_eq!(overtime(2 * S, None, Some(S)), Some(Overtime::Job(S)));
        assert_eq!(overtime(S, Some(S), Some(S)), None, "at the limit is not past it");
        assert_eq!(overtime(10 * S, None, None), None);
    }

    #[test]
    fn overtime_keeps_the_best_so_far_or_fails_naming_the_limit() {
        let wall = on_overtime(Overtime::Coordinator(S), true);
        assert_eq!((wall.state, wall.stop), (JobState::Succeeded, Some(Stop::WallTimeLimit)));
        assert_eq!((wall.with_result, wall.drop, wall.admit), (true, Some(DropWhy::TimeLimit), true));
        let own = on_overtime(Overtime::Job(S / 2), true);
        assert_eq!(own.stop, Some(Stop::Run(StopReason::TimeLimit)));
        let none = on_overtime(Overtime::Coordinator(S), false);
        assert_eq!((none.state, none.with_result, none.stop), (JobState::Failed, false, None));
        assert!(none.error.contains("1 s (--max-job-seconds)"), "{}", none.error);
        let none = on_overtime(Overtime::Job(S / 2), false);
        assert!(none.error.contains("the job's time limit of 0.5 s"), "{}", none.error);
        assert_eq!(none.drop, Some(DropWhy::Failed));
    }

    #[test]
    fn a_task_is_late_after_its_epochs_times_the_turns_it_waits_for_a_thread() {
        let task = |worker: u64, secs: u64, epochs: u32| Outstanding { worker, age: Duration::from_secs(secs), epochs };
        let one_thread: BTreeMap<u64, u32> = [(1, 1), (2, 2)].into();
        // One task of one epoch: late after one deadline.
        assert_eq!(late_workers(&[task(1, 11, 1)], &one_thread, 10 * S), BTreeSet::from([1]));
        assert!(late_workers(&[task(1, 10, 1)], &one_thread, 10 * S).is_empty());
        // Three epochs (two replayed): three deadlines.
        assert!(late_workers(&[task(1, 29, 3)], &one_thread, 10 * S).is_empty());
        // Two tasks on one thread: the second waits a turn, so both get twice as long.
        assert!(late_workers(&[task(1, 19, 1), task(1, 19, 1)], &one_thread, 10 * S).is_empty());
        assert_eq!(late_workers(&[task(1, 21, 1), task(1, 1, 1)], &one_thread, 10 * S), BTreeSet::from([1]));
        // Two tasks on two threads: no waiting; an unknown worker counts one thread.
        assert_eq!(late_workers(&[task(2, 11, 1), task(2, 1, 1)], &one_thread, 10 * S), BTreeSet::from([2]));
        assert_eq!(late_workers(&[task(9, 11, 1)], &one_thread, 10 * S), BTreeSet::from([9]));
    }

    #[test]
    fn a_worker_is_silent_only_past_the_timeout() {
        let quiet = [(1u64, 3 * S), (2, S), (3, 2 * S)];
        assert_eq!(silent_workers(quiet, 2 * S), vec![1]);
        assert!(silent_workers(quiet, 5 * S).is_empty());
    }
}
