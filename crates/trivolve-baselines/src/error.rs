//! The one error type of this crate.

use crate::Method;

/// Why a baseline could not be computed. Every variant is about the input
/// (too many points for the method, points not in convex position, an
/// objective the method cannot optimize exactly) except [`BaselineError::Internal`],
/// which reports a broken invariant of this crate instead of a wrong mesh,
/// and [`BaselineError::Cancelled`], the caller's own stop.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BaselineError {
    #[error("--method {method} handles at most {limit} points, this set has {points}")]
    TooManyPoints { method: Method, points: usize, limit: usize },
    #[error(
        "--method convex-dp needs points in convex position: {on_hull} of the {points} points lie on the convex hull"
    )]
    NotConvex { points: usize, on_hull: usize },
    #[error("--method {method} cannot optimize '{objective}' exactly: {why}")]
    NotDecomposable { method: Method, objective: String, why: &'static str },
    #[error("{0}")]
    BadOption(String),
    #[error(
        "--method {method} solves only the objective '{solves}' (alone, optionally with a positive weight), not '{objective}'"
    )]
    OtherObjective { method: Method, solves: &'static str, objective: String },
    #[error(
        "--method {method} is not in this build: rebuild with `cargo build --release -p trivolve-cli --features {feature}` (needs cmake and libclang-dev)"
    )]
    NotEnabled { method: Method, feature: &'static str },
    #[error("internal error in {what}: {detail} (this is a bug in trivolve-baselines)")]
    Internal { what: &'static str, detail: String },
    /// The caller's cancellation check said stop (the `*_until` functions):
    /// no result, and nothing is wrong with the input.
    #[error("stopped before it finished")]
    Cancelled,
}
