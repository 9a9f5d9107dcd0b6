//! `trivolve-run`: a run of `trivolve optimize` as a library, shared by the
//! CLI (`optimize`, `submit`, `result`, `bench quality`) and the Python
//! bindings (`trivolve.optimize`), so that both turn the same options into
//! the same [`RunSpec`](trivolve_evolve::RunSpec), run it the same way and
//! write the same BEST.json bytes.
//!
//! - [`RunOptions`]: every option of a run, the preset they override, and
//!   [`RunOptions::resolve_for`] into a validated spec (feature `clap`: it is
//!   also the CLI's flag set).
//! - [`Plan`]: a resolved spec with its seeded initial members, run by
//!   [`Plan::execute`] on a thread pool of its own, stoppable by a
//!   [`StopFlag`](trivolve_evolve::StopFlag) ([`TimeLimit`] raises it at the
//!   wall-time limit).
//! - [`best_json`]: BEST.json of a finished run ([`best_mesh_extra`] is the
//!   map of keys it adds to the mesh contract; a cluster job's result uses it too).
//!
//! - [`ParetoPlan`]: `trivolve optimize --pareto`, a front of 2 to 4
//!   criteria (`trivolve_evolve::pareto`), with its hypervolume, knee,
//!   [`front_json`] (FRONT.json) and [`pareto_report`].
//!
//! Pure: nothing here prints, reads or writes files; errors are [`RunError`].

mod best;
mod error;
mod options;
mod pareto;
mod plan;

pub use best::{best_json, best_mesh_extra, best_svg_options, run_best_extra};
pub use error::RunError;
pub use options::{
    objective, Choice, CrossoverArg, InitKindArg, NormalizeArg, Preset, RunOptions, Scaling, TopologyArg,
    VertexOrderArg, BUILT_SEEDS_MAX_POINTS, DEFAULT_P_FLIP, HILBERT_FROM_POINTS, MEMBER_POINTS_BUDGET, PAPER_OBJECTIVE,
    PERTURBED_FROM_POINTS, SCALED_POPULATION_FLOOR,
};
pub use pareto::{
    front_json, front_json_of, knee, pareto_report, parse_criteria, parse_selection, single_criterion_optima,
    ParetoOutcome, ParetoPlan,
};
pub use plan::{seeded_members, seeded_members_until, Outcome, Plan, Start, TimeLimit};
