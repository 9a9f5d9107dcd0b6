//! `trivolve bench`: fixed, seeded experiments whose Markdown tables are
//! committed under docs/ — the paper's own tables re-run ([`paper`]), the
//! quality scoreboard against exact references ([`quality`]) and the Pareto
//! fronts against reference fronts ([`pareto`]); and the costs of scale: one
//! island as N grows ([`scale`]), one job as workers are added ([`islands`]).
//!
//! All run the optimizer on one thread (`islands`: one thread per worker),
//! so every run gets the same CPU whatever else the machine does, and the
//! paper's single-PC timings compare.

use clap::Parser;
use trivolve_run::RunOptions;

use crate::CliError;

mod islands;
mod journal;
mod paper;
mod pareto;
mod quality;
mod scale;

/// `--generations` of every budgeted run: far beyond what a budget allows,
/// so the wall-time rule is the one that stops it.
const GENERATION_CAP: u64 = 1_000_000_000;

/// `trivolve optimize`'s run options, parsed from flags exactly as the command parses them.
#[derive(Debug, Parser)]
struct OptimizeFlags {
    #[command(flatten)]
    run: RunOptions,
}

impl OptimizeFlags {
    /// `flags` (without the command name) parsed as `trivolve optimize` parses
    /// them; an error names the benchmark `bench`.
    fn parse_flags(bench: &str, flags: Vec<String>) -> Result<OptimizeFlags, CliError> {
        OptimizeFlags::try_parse_from(std::iter::once("optimize".to_string()).chain(flags))
            .map_err(|e| CliError::check(format!("{bench}: optimizer flags: {e}")))
    }
}

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(subcommand)]
    pub suite: Suite,
}

#[derive(Debug, clap::Subcommand)]
pub enum Suite {
    /// Tables 4/8 (time for 100 generations x 50 vs N) and Tables 5, 7, 10 (quality vs p_c, p_m, generations).
    Paper(paper::PaperArgs),
    /// The GA's gap to exact optima (MWT, Delaunay's min angle, exhaustive at N <= 12), paper preset vs defaults.
    Quality(quality::QualityArgs),
    /// `optimize --pareto` against reference fronts: the exact supported front (N <= 200, feature `exact`), else the best known.
    Pareto(pareto::ParetoArgs),
    /// One island of the defaults at 1,000 to 1,000,000 points: time per generation and peak memory per point per member.
    Scale(scale::ScaleArgs),
    /// One job of 8 islands on 1, 2 and 4 workers (local processes) beside `optimize`: speed-up and bytes per epoch.
    Islands(islands::IslandsArgs),
}

pub fn run(args: Args) -> Result<(), CliError> {
    match args.suite {
        Suite::Paper(a) => paper::run(a),
        Suite::Quality(a) => quality::run(a),
        Suite::Pareto(a) => pareto::run(a),
        Suite::Scale(a) => scale::run(a),
        Suite::Islands(a) => islands::run(a),
    }
}

/// The pool every benchmarked optimizer run executes in.
fn single_thread_pool() -> Result<rayon::ThreadPool, CliError> {
    rayon::ThreadPoolBuilder::new().num_threads(1).build().map_err(|e| CliError::input(format!("thread pool: {e}")))
}

/// Least-squares slope of log(time) against log(N) (NaN for fewer than two
/// positive times): the exponent of a power law through the points.
pub(super) fn exponent(points: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = points.iter().filter(|p| p.1 > 0.0).map(|&(n, t)| (n.ln(), t.ln())).collect();
    let k = pts.len() as f64;
    if k < 2.0 {
        return f64::NAN;
    }
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / k, sy / k);
    let (num, den) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + (p.0 - mx) * (p.1 - my), a.1 + (p.0 - mx).powi(2)));
    num / den
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponent_of_a_power_law_is_its_power() {
        let pts: Vec<(f64, f64)> = [10.0, 20.0, 50.0, 100.0].iter().map(|&n: &f64| (n, 3.0 * n.powf(1.5))).collect();
        assert!((exponent(&pts) - 1.5).abs() < 1e-9);
    }
}
