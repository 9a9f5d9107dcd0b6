//! The cluster's own model of a job, independent of protobuf: what the
//! engine decides on, the store keeps and the command line shows.
//!
//! Protobuf enums and messages are converted to these types at the gRPC
//! edge (the service handlers, the worker session, the client: see
//! `crate::wire`) and nowhere else; nothing here but the tests names
//! `trivolve_proto::v1`.

use std::fmt;

/// Where a job is in its life: queued, running, then one of three ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum JobState {
    /// Stored, waiting for a running slot (or for its seeded members).
    Queued,
    /// Its islands run on workers.
    Running,
    /// Stopped by its termination rule or a time limit, with a result.
    Succeeded,
    /// Stopped by an error (no result, or one that cannot be trusted).
    Failed,
    /// Stopped by a client.
    Cancelled,
}

impl JobState {
    /// Every state, in the order of a job's life.
    pub const ALL: [JobState; 5] =
        [JobState::Queued, JobState::Running, JobState::Succeeded, JobState::Failed, JobState::Cancelled];

    /// Whether the job has ended: it never changes state again.
    pub fn is_terminal(self) -> bool {
        matches!(self, JobState::Succeeded | JobState::Failed | JobState::Cancelled)
    }

    /// Its name as `trivolve jobs` and the metrics' labels show it.
    pub fn name(self) -> &'static str {
        match self {
            JobState::Queued => "queued",
            JobState::Running => "running",
            JobState::Succeeded => "succeeded",
            JobState::Failed => "failed",
            JobState::Cancelled => "cancelled",
        }
    }

    /// The number the job store keeps for it. Stable: stored data depends on
    /// it (and it equals the `trivolve.v1.JobState` value, so the wire
    /// conversion is a lookup that cannot drift).
    pub fn code(self) -> i32 {
        match self {
            JobState::Queued => 1,
            JobState::Running => 2,
            JobState::Succeeded => 3,
            JobState::Failed => 4,
            JobState::Cancelled => 5,
        }
    }

    /// The state of a stored (or sent) number; `None` for any other.
    pub fn from_code(code: i32) -> Option<JobState> {
        JobState::ALL.into_iter().find(|s| s.code() == code)
    }
}

impl fmt::Display for JobState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::JobState;
    use trivolve_proto::v1;

    #[test]
    fn only_the_three_ends_are_terminal() {
        let ends: Vec<JobState> = JobState::ALL.into_iter().filter(|s| s.is_terminal()).collect();
        assert_eq!(ends, [JobState::Succeeded, JobState::Failed, JobState::Cancelled]);
    }

    #[test]
    fn codes_round_trip_and_equal_the_wire_values() {
        for s in JobState::ALL {
            assert_eq!(JobState::from_code(s.code()), Some(s));
            let wire = v1::JobState::try_from(s.code()).map(|w| w.as_str_name().to_ascii_lowercase());
            assert_eq!(wire, Ok(format!("job_state_{}", s.name())));
        }
        assert_eq!(JobState::from_code(0), None, "UNSPECIFIED is no state");
        assert_eq!(JobState::from_code(6), None);
    }
}
