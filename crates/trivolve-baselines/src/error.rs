//! The one error type of this crate.

use crate::Method;

/// Why a baseline could not be computed. Every variant is about the input
/// (too many points for the method, points not in convex position, an
/// objective the method cannot optimize exactly) except [`BaselineError::Internal`],
/// which reports a broken invariant of this crate instead of a wrong mesh,
/// and [`BaselineError::Cancelled`], the caller's own stop.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BaselineError {
    /// The set has more points than the method's limit (enumeration, the dynamic programs).
    #[error("--method {method} handles at most {limit} points, this set has {points}")]
    TooManyPoints {
        /// The method asked for.
        method: Method,
        /// How many points the set has.
        points: usize,
        /// The most the method handles.
        limit: usize,
    },
    /// `convex-dp` got points that are not in convex position.
    #[error(
        "--method convex-dp needs points in convex position: {on_hull} of the {points} points lie on the convex hull"
    )]
    NotConvex {
        /// How many points the set has.
        points: usize,
        /// How many of them are vertices of the convex hull.
        on_hull: usize,
    },
    /// The method needs an objective it can split over triangles or edges, and this one cannot be.
    #[error("--method {method} cannot optimize '{objective}' exactly: {why}")]
    NotDecomposable {
        /// The method asked for.
        method: Method,
        /// The objective, as text.
        objective: String,
        /// What stops the decomposition.
        why: &'static str,
    },
    /// A method option is out of range; the text says which and why.
    #[error("{0}")]
    BadOption(String),
    /// A method that solves one criterion was asked for another objective.
    #[error(
        "--method {method} solves only the objective '{solves}' (alone, optionally with a positive weight), not '{objective}'"
    )]
    OtherObjective {
        /// The method asked for.
        method: Method,
        /// The criterion code it solves.
        solves: &'static str,
        /// The objective asked for, as text.
        objective: String,
    },
    /// The method needs a cargo feature this build was compiled without.
    #[error(
        "--method {method} is not in this build: rebuild with `cargo build --release -p trivolve-cli --features {feature}` (needs cmake and libclang-dev)"
    )]
    NotEnabled {
        /// The method asked for.
        method: Method,
        /// The feature that enables it.
        feature: &'static str,
    },
    /// A broken invariant of this crate (a bug), reported instead of returning a wrong mesh.
    #[error("internal error in {what}: {detail} (this is a bug in trivolve-baselines)")]
    Internal {
        /// The algorithm that failed.
        what: &'static str,
        /// What went wrong.
        detail: String,
    },
    /// The caller's cancellation check said stop (the `*_until` functions):
    /// no result, and nothing is wrong with the input.
    #[error("stopped before it finished")]
    Cancelled,
}
