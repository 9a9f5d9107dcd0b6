//! Conversions between the cluster's own types (`crate::job`) and their
//! protobuf forms: the gRPC edge, used by the service handlers, the worker
//! session and the client, and by nothing that decides.

use trivolve_proto::v1;

use crate::job::JobState;

impl From<JobState> for v1::JobState {
    fn from(s: JobState) -> v1::JobState {
        // The codes are the wire's values (a test in `crate::job` holds them equal).
        v1::JobState::try_from(s.code()).unwrap_or(v1::JobState::Unspecified)
    }
}

/// A state as sent (`v1::JobState` as i32); `None` for UNSPECIFIED or a
/// value this build does not know.
pub(crate) fn state_from_wire(v: i32) -> Option<JobState> {
    JobState::from_code(v)
}
