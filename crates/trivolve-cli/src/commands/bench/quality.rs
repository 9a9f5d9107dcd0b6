//! `trivolve bench quality`: the scoreboard. How far is the optimizer from
//! the true optimum, measured against exact references on a fixed, seeded
//! suite of point sets?
//!
//! - `mw`: against the certified exact minimum weight triangulation, with
//!   the greedy and Delaunay triangulations' gaps beside it;
//! - `mamia` (the smallest angle, maximized): against Delaunay, which is
//!   optimal for it;
//! - N <= 12: every criterion alone against the exhaustive optimum.
//!
//! Each optimizer run is `trivolve optimize` itself (its flags parsed by the
//! same [`RunOptions`] and run by [`trivolve_evolve::optimize`]) with
//! `--preset paper` and with the defaults, both stopped by the same wall-time
//! budget on one thread. The gaps are to exact optima, so a negative one
//! beyond [`costs_agree`] is a bug in the optimizer or the reference and
//! stops the run with the case, instead of being reported.

use std::fmt::Write;
use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;
use indicatif::ProgressBar;
use trivolve_baselines::{costs_agree, for_each_triangulation, solve, Method, Solution};
use trivolve_criteria::{Criterion, Evaluator, Objective};
use trivolve_evolve::optimize;
use trivolve_geom::generate::Distribution;
use trivolve_geom::{delaunay, PointSet};

use crate::commands::optimize::RunOptions;
use crate::{output, CliError};

#[derive(Debug, clap::Args)]
pub struct QualityArgs {
    /// A subset small enough for a test (seconds): N = 20 and 10, one seed.
    #[arg(long)]
    pub quick: bool,
    /// Also write the tables (Markdown) to this file.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

/// Point sets of every size (N, wall-time budget in seconds of each optimizer
/// run), distribution and seed. The seed makes the point set (except for the
/// grid, which has none) and is the optimizer's `--seed`.
struct Part {
    sizes: &'static [(usize, f64)],
    distributions: &'static [Distribution],
    seeds: &'static [u64],
}

/// The whole suite: `large` is scored on `mw` and `mamia`, `small` (N <= 12)
/// on every criterion against the exhaustive optimum.
struct SuiteDef {
    large: Part,
    small: Part,
}

const FULL: SuiteDef = SuiteDef {
    large: Part {
        sizes: &[(20, 0.2), (50, 0.4), (100, 0.8), (200, 1.6), (500, 4.0)],
        distributions: &Distribution::ALL,
        seeds: &[1, 2, 3, 4, 5],
    },
    small: Part { sizes: &[(10, 0.05), (12, 0.05)], distributions: &Distribution::ALL, seeds: &[1, 2, 3] },
};

const QUICK: SuiteDef = SuiteDef {
    large: Part { sizes: &[(20, 0.02)], distributions: &Distribution::ALL, seeds: &[1] },
    small: Part { sizes: &[(10, 0.01)], distributions: &[Distribution::Uniform], seeds: &[1] },
};

/// `--generations` of every run: far beyond what a budget allows, so the
/// wall-time rule is the one that stops it.
const GENERATION_CAP: u64 = 1_000_000_000;

/// The two settings compared, as `--preset` names them.
const PRESETS: [&str; 2] = ["paper", "default"];

/// The `trivolve optimize` flags of one run.
fn optimize_flags(objective: &str, preset: &str, seed: &str, budget: &str) -> Vec<String> {
    [
        "--objective",
        objective,
        "--preset",
        preset,
        "--time-limit",
        budget,
        "--generations",
        &GENERATION_CAP.to_string(),
        "--seed",
        seed,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

/// `trivolve optimize`'s run options, parsed from flags exactly as the command parses them.
#[derive(Debug, Parser)]
struct OptimizeFlags {
    #[command(flatten)]
    run: RunOptions,
}

/// One point set of the suite.
struct Case {
    distribution: Distribution,
    n: usize,
    seed: u64,
    budget: f64,
    points: PointSet,
}

impl Case {
    fn new(distribution: Distribution, n: usize, seed: u64, budget: f64) -> Result<Case, CliError> {
        let points = PointSet::new(distribution.generate(n, seed))
            .map_err(|e| CliError::check(format!("bench quality: {} N = {n} seed {seed}: {e}", distribution.name())))?
            .points;
        Ok(Case { distribution, n, seed, budget, points })
    }

    fn name(&self) -> String {
        format!("{} N = {} seed {}", self.distribution.name(), self.n, self.seed)
    }

    fn all(part: &Part) -> Result<Vec<Case>, CliError> {
        let mut cases = Vec::new();
        for &(n, budget) in part.sizes {
            for &d in part.distributions {
                for &seed in part.seeds {
                    cases.push(Case::new(d, n, seed, budget)?);
                }
            }
        }
        Ok(cases)
    }
}

/// The outcome of one optimizer run.
struct GaRun {
    cost: f64,
    generations: u64,
    seconds: f64,
}

fn run_ga(pool: &rayon::ThreadPool, case: &Case, objective: &str, preset: &str) -> Result<GaRun, CliError> {
    let flags = optimize_flags(objective, preset, &case.seed.to_string(), &case.budget.to_string());
    let parsed = OptimizeFlags::try_parse_from(std::iter::once("optimize".to_string()).chain(flags))
        .map_err(|e| CliError::check(format!("bench quality: optimizer flags: {e}")))?;
    let spec = parsed.run.resolve()?;
    let started = Instant::now();
    let (result, _) = pool.install(|| optimize(&case.points, &spec, |_| {}));
    Ok(GaRun { cost: result.best.cost, generations: result.generations, seconds: started.elapsed().as_secs_f64() })
}

/// Gap of `cost` over the minimum `reference`, in percent of the reference.
fn gap_percent(cost: f64, reference: f64) -> f64 {
    if costs_agree(cost, reference) {
        0.0
    } else {
        100.0 * (cost - reference) / reference.abs().max(f64::MIN_POSITIVE)
    }
}

/// Refuses a cost below a proven minimum: the optimizer or the reference is wrong.
fn check_not_below(case: &Case, what: &str, cost: f64, reference: &str, minimum: f64) -> Result<(), CliError> {
    if cost < minimum && !costs_agree(cost, minimum) {
        return Err(CliError::check(format!(
            "bench quality: {}: {what} has cost {cost:.12} below the {reference} minimum {minimum:.12} \
             (gap {:.3e} %): a bug in the optimizer or the reference",
            case.name(),
            gap_percent(cost, minimum)
        )));
    }
    Ok(())
}

/// Gaps (percent) of several runs to their references, and how many hit it.
#[derive(Default)]
struct Gaps {
    gaps: Vec<f64>,
    hits: usize,
}

impl Gaps {
    fn push(&mut self, cost: f64, reference: f64) {
        let g = gap_percent(cost, reference);
        if g == 0.0 {
            self.hits += 1;
        }
        self.gaps.push(g);
    }

    fn extend(&mut self, other: &Gaps) {
        self.gaps.extend_from_slice(&other.gaps);
        self.hits += other.hits;
    }

    fn mean(&self) -> f64 {
        self.gaps.iter().sum::<f64>() / self.gaps.len().max(1) as f64
    }

    fn worst(&self) -> f64 {
        self.gaps.iter().copied().fold(0.0, f64::max)
    }

    /// "mean / worst".
    fn cell(&self) -> String {
        format!("{:.3} / {:.3}", self.mean(), self.worst())
    }

    /// "hits/runs".
    fn hits_cell(&self) -> String {
        format!("{}/{}", self.hits, self.gaps.len())
    }
}

/// One preset's runs in a row of a table.
#[derive(Default)]
struct PresetRuns {
    gaps: Gaps,
    generations: Vec<u64>,
    seconds: Vec<f64>,
}

impl PresetRuns {
    fn push(&mut self, run: &GaRun, reference: f64) {
        self.gaps.push(run.cost, reference);
        self.generations.push(run.generations);
        self.seconds.push(run.seconds);
    }

    fn mean_generations(&self) -> f64 {
        self.generations.iter().sum::<u64>() as f64 / self.generations.len().max(1) as f64
    }

    fn mean_seconds(&self) -> f64 {
        self.seconds.iter().sum::<f64>() / self.seconds.len().max(1) as f64
    }

    /// "mean / worst | hits | generations | seconds".
    fn cells(&self) -> String {
        format!(
            "{} | {} | {:.0} | {:.3}",
            self.gaps.cell(),
            self.gaps.hits_cell(),
            self.mean_generations(),
            self.mean_seconds()
        )
    }
}

/// A row of the `mw` and `mamia` tables: one size and distribution over its seeds.
struct LargeRow {
    n: usize,
    points: usize,
    distribution: Distribution,
    budget: f64,
    mwt_certified: usize,
    mwt_seconds: Vec<f64>,
    mw_greedy: Gaps,
    mw_delaunay: Gaps,
    mw: [PresetRuns; 2],
    mamia_greedy: Gaps,
    mamia_delaunay: Gaps,
    mamia: [PresetRuns; 2],
}

impl LargeRow {
    fn new(case: &Case) -> LargeRow {
        LargeRow {
            n: case.n,
            points: case.points.len(),
            distribution: case.distribution,
            budget: case.budget,
            mwt_certified: 0,
            mwt_seconds: Vec::new(),
            mw_greedy: Gaps::default(),
            mw_delaunay: Gaps::default(),
            mw: Default::default(),
            mamia_greedy: Gaps::default(),
            mamia_delaunay: Gaps::default(),
            mamia: Default::default(),
        }
    }

    /// The cells that name the row: "N | points | distribution | B".
    fn lead(&self) -> String {
        format!("{} | {} | {} | {}", self.n, self.points, self.distribution.name(), self.budget)
    }

    fn sets(&self) -> usize {
        self.mw_delaunay.gaps.len()
    }
}

/// A row of the exhaustive table: one size and criterion over every small set.
struct SmallRow {
    n: usize,
    criterion: Criterion,
    runs: [PresetRuns; 2],
}

fn reference(method: Method, case: &Case, objective: &Objective) -> Result<(Solution, f64), CliError> {
    let started = Instant::now();
    let s = solve(method, &case.points, objective)
        .map_err(|e| CliError::check(format!("bench quality: {}: {method}: {e}", case.name())))?;
    Ok((s, started.elapsed().as_secs_f64()))
}

pub fn run(args: QualityArgs) -> Result<(), CliError> {
    // Fail on a bad or unwritable path now, not after minutes of work.
    output::OutputPlan::new().file("-o", args.output.as_deref(), output::FileKind::Markdown).check()?;
    let suite = if args.quick { &QUICK } else { &FULL };
    let pool = super::single_thread_pool()?;
    let large = Case::all(&suite.large)?;
    let small = Case::all(&suite.small)?;
    let total = (large.len() * 2 * PRESETS.len() + small.len() * Criterion::ALL.len() * PRESETS.len()) as u64;
    let bar = crate::progress::counted("run", total, false);
    let started = Instant::now();

    let mut rows: Vec<LargeRow> = Vec::new();
    for case in &large {
        bar.set_message(case.name());
        let same_row = |r: &LargeRow| r.n == case.n && r.distribution == case.distribution;
        if !rows.last().is_some_and(same_row) {
            rows.push(LargeRow::new(case));
        }
        if let Some(row) = rows.last_mut() {
            score_large(&pool, case, row, &bar)?;
        }
    }
    let mut small_rows: Vec<SmallRow> = Vec::new();
    let mut triangulations: Vec<(usize, u64)> = Vec::new();
    for case in &small {
        bar.set_message(case.name());
        triangulations.push((case.n, score_small(&pool, case, &mut small_rows, &bar)?));
    }
    bar.finish_and_clear();

    let md = report(&args, suite, &rows, &small_rows, &triangulations, started.elapsed().as_secs_f64());
    print!("{md}");
    if let Some(path) = &args.output {
        output::write_file(path, &md)?;
    }
    Ok(())
}

/// Adds one set to its row of the `mw` and `mamia` tables.
fn score_large(pool: &rayon::ThreadPool, case: &Case, row: &mut LargeRow, bar: &ProgressBar) -> Result<(), CliError> {
    let mw = Objective::single(Criterion::Mw);
    let del = delaunay(&case.points);
    let (exact, mwt_seconds) = reference(Method::Mwt, case, &mw)?;
    let (greedy, _) = reference(Method::Greedy, case, &mw)?;
    row.mwt_seconds.push(mwt_seconds);
    let del_mw = Evaluator::new(&mw, &case.points).cost(&del);
    if exact.certified {
        row.mwt_certified += 1;
        check_not_below(case, "greedy", greedy.cost, "exact MWT", exact.cost)?;
        check_not_below(case, "Delaunay", del_mw, "exact MWT", exact.cost)?;
    }
    row.mw_greedy.push(greedy.cost, exact.cost);
    row.mw_delaunay.push(del_mw, exact.cost);
    for (p, preset) in PRESETS.iter().enumerate() {
        let run = run_ga(pool, case, Criterion::Mw.code(), preset)?;
        if exact.certified {
            check_not_below(case, &format!("the GA (--preset {preset}, mw)"), run.cost, "exact MWT", exact.cost)?;
        }
        row.mw[p].push(&run, exact.cost);
        bar.inc(1);
    }

    let mamia = Evaluator::new(&Objective::single(Criterion::Mamia), &case.points);
    let del_mamia = mamia.cost(&del);
    let greedy_mamia = mamia.cost(&greedy.triangulation);
    check_not_below(case, "greedy (mamia)", greedy_mamia, "Delaunay", del_mamia)?;
    row.mamia_greedy.push(greedy_mamia, del_mamia);
    row.mamia_delaunay.push(del_mamia, del_mamia);
    for (p, preset) in PRESETS.iter().enumerate() {
        let run = run_ga(pool, case, Criterion::Mamia.code(), preset)?;
        check_not_below(case, &format!("the GA (--preset {preset}, mamia)"), run.cost, "Delaunay", del_mamia)?;
        row.mamia[p].push(&run, del_mamia);
        bar.inc(1);
    }
    Ok(())
}

/// Adds one small set to the exhaustive table's rows (one per size and
/// criterion); returns how many triangulations the set has.
fn score_small(
    pool: &rayon::ThreadPool,
    case: &Case,
    rows: &mut Vec<SmallRow>,
    bar: &ProgressBar,
) -> Result<u64, CliError> {
    let optima = exhaustive_optima(case)?;
    for (&criterion, &optimum) in Criterion::ALL.iter().zip(&optima.costs) {
        let index = match rows.iter().position(|r| r.n == case.n && r.criterion == criterion) {
            Some(i) => i,
            None => {
                rows.push(SmallRow { n: case.n, criterion, runs: Default::default() });
                rows.len() - 1
            }
        };
        for (p, preset) in PRESETS.iter().enumerate() {
            let run = run_ga(pool, case, criterion.code(), preset)?;
            let what = format!("the GA (--preset {preset}, {})", criterion.code());
            check_not_below(case, &what, run.cost, "exhaustive", optimum)?;
            rows[index].runs[p].push(&run, optimum);
            bar.inc(1);
        }
    }
    Ok(optima.triangulations)
}

/// The exhaustive optimum of every criterion alone on one small set.
struct SmallOptima {
    /// In [`Criterion::ALL`] order.
    costs: Vec<f64>,
    triangulations: u64,
}

/// Enumerates the set's triangulations once and keeps every criterion's
/// minimum cost; checks on the way that Delaunay attains the `mamia` optimum
/// and the exact MWT the `mw` one.
fn exhaustive_optima(case: &Case) -> Result<SmallOptima, CliError> {
    let evaluators: Vec<Evaluator> =
        Criterion::ALL.iter().map(|&c| Evaluator::new(&Objective::single(c), &case.points)).collect();
    let mut costs = vec![f64::INFINITY; evaluators.len()];
    let triangulations = for_each_triangulation(&case.points, |t| {
        for (best, eval) in costs.iter_mut().zip(&evaluators) {
            *best = best.min(eval.cost(t));
        }
    })
    .map_err(|e| CliError::check(format!("bench quality: {}: exhaustive: {e}", case.name())))?;
    let position = |c: Criterion| Criterion::ALL.iter().position(|&d| d == c).unwrap_or(0);
    let del = delaunay(&case.points);
    let del_mamia = evaluators[position(Criterion::Mamia)].cost(&del);
    let optimum_mamia = costs[position(Criterion::Mamia)];
    if !costs_agree(del_mamia, optimum_mamia) {
        return Err(CliError::check(format!(
            "bench quality: {}: Delaunay's mamia cost {del_mamia} is not the exhaustive optimum {optimum_mamia}",
            case.name()
        )));
    }
    let (exact, _) = reference(Method::Mwt, case, &Objective::single(Criterion::Mw))?;
    let optimum_mw = costs[position(Criterion::Mw)];
    if exact.certified && !costs_agree(exact.cost, optimum_mw) {
        return Err(CliError::check(format!(
            "bench quality: {}: exact MWT {} (certified {}) is not the exhaustive optimum {optimum_mw}",
            case.name(),
            exact.cost,
            exact.certified
        )));
    }
    Ok(SmallOptima { costs, triangulations })
}

fn report(
    args: &QualityArgs,
    suite: &SuiteDef,
    rows: &[LargeRow],
    small_rows: &[SmallRow],
    triangulations: &[(usize, u64)],
    seconds: f64,
) -> String {
    let mut md = String::new();
    let command = if args.quick { "trivolve bench quality --quick" } else { "trivolve bench quality" };
    let _ = writeln!(md, "# Quality scoreboard: the GA against exact optima\n");
    let _ = writeln!(
        md,
        "Made by `{command}` ({seconds:.0} s). Every optimizer run is `trivolve optimize POINTS {} --threads 1` with \
         `--preset paper` (population 50, p_c 0.25, p_m 0.001, reduced crossover, roulette, no elitism, one island) \
         and with `--preset default` (the same operators, one elite, a Delaunay-seeded member, 4 islands on a ring \
         migrating 2 every 10 generations), both stopped by the same wall-time budget B (checked between epochs: \
         every generation for the paper's single island, every 10 for the defaults). The seed of the point set is \
         the run's `--seed`; the grid has no seed (the same points, different runs).\n",
        optimize_flags("OBJ", "PRESET", "S", "B").join(" ")
    );
    let _ = writeln!(
        md,
        "A gap is `100 * (cost - optimum) / |optimum|` of the objective's cost, 0 when the two agree within \
         `trivolve_baselines::costs_agree` (relative 1e-9), which is also what counts as a hit. Cells are \
         `mean / worst` over the seeds; gens is the mean number of generations reached (by each island: the \
         defaults' 4 islands share the one thread), s the mean wall time of a run. A cost below a proven optimum stops the bench with an error, so no gap here is negative.\n"
    );
    summary(&mut md, rows, small_rows);

    let _ = writeln!(md, "## `mw`: gap (%) to the exact minimum weight triangulation\n");
    let _ = writeln!(
        md,
        "Budget B per N: {}. MWT: sets whose exact MWT is certified, and its mean time (global rayon pool). \
         Where a set's MWT is not certified, its gaps are to the best triangulation found, not to a proven optimum.\n",
        suite.large.sizes.iter().map(|(n, b)| format!("N = {n}: {b} s")).collect::<Vec<_>>().join(", ")
    );
    let _ = writeln!(
        md,
        "| N | points | distribution | B (s) | MWT certified | MWT (s) | greedy | Delaunay | \
         paper | hits | gens | s | default | hits | gens | s |"
    );
    let _ = writeln!(md, "|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        let certified = if r.mwt_certified == r.sets() {
            format!("{}/{}", r.mwt_certified, r.sets())
        } else {
            format!("**{}/{} (not certified: {})**", r.mwt_certified, r.sets(), r.sets() - r.mwt_certified)
        };
        let mwt_s = r.mwt_seconds.iter().sum::<f64>() / r.mwt_seconds.len().max(1) as f64;
        let _ = writeln!(
            md,
            "| {} | {certified} | {mwt_s:.4} | {} | {} | {} | {} |",
            r.lead(),
            r.mw_greedy.cell(),
            r.mw_delaunay.cell(),
            r.mw[0].cells(),
            r.mw[1].cells()
        );
    }

    let _ = writeln!(md, "\n## `mamia`: gap (%) to Delaunay's smallest angle (optimal for it)\n");
    let _ = writeln!(
        md,
        "| N | points | distribution | B (s) | greedy | Delaunay | paper | hits | gens | s | default | hits | gens | s |"
    );
    let _ = writeln!(md, "|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} |",
            r.lead(),
            r.mamia_greedy.cell(),
            r.mamia_delaunay.cell(),
            r.mamia[0].cells(),
            r.mamia[1].cells()
        );
    }

    let _ = writeln!(md, "\n## N <= 12: every criterion alone, gap (%) to the exhaustive optimum\n");
    let sizes: Vec<String> = suite
        .small
        .sizes
        .iter()
        .map(|&(n, b)| {
            let counts: Vec<u64> = triangulations.iter().filter(|t| t.0 == n).map(|t| t.1).collect();
            let range = match (counts.iter().min(), counts.iter().max()) {
                (Some(lo), Some(hi)) if lo == hi => format!("{lo} triangulations"),
                (Some(lo), Some(hi)) => format!("{lo} to {hi} triangulations"),
                _ => "no set".to_string(),
            };
            format!("N = {n}: B = {b} s, {range}")
        })
        .collect();
    let _ = writeln!(
        md,
        "Sets: {} x seeds {:?}; {}. Each set's enumeration also checks that Delaunay attains the `mamia` optimum \
         and the exact MWT the `mw` one.\n",
        suite.small.distributions.iter().map(|d| d.name()).collect::<Vec<_>>().join(", "),
        suite.small.seeds,
        sizes.join("; ")
    );
    let _ = writeln!(md, "| N | criterion | paper | hits | gens | s | default | hits | gens | s |");
    let _ = writeln!(md, "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in small_rows {
        let _ = writeln!(md, "| {} | {} | {} | {} |", r.n, r.criterion.code(), r.runs[0].cells(), r.runs[1].cells());
    }
    md
}

/// The scoreboard's summary: each preset's gaps over the whole suite.
fn summary(md: &mut String, rows: &[LargeRow], small_rows: &[SmallRow]) {
    let mut mw = [Gaps::default(), Gaps::default()];
    let mut mamia = [Gaps::default(), Gaps::default()];
    let mut small = [Gaps::default(), Gaps::default()];
    for r in rows {
        for p in 0..PRESETS.len() {
            mw[p].extend(&r.mw[p].gaps);
            mamia[p].extend(&r.mamia[p].gaps);
        }
    }
    for r in small_rows {
        for (p, gaps) in small.iter_mut().enumerate() {
            gaps.extend(&r.runs[p].gaps);
        }
    }
    let _ = writeln!(md, "## Summary\n");
    let _ = writeln!(md, "| measure | paper preset | default preset |");
    let _ = writeln!(md, "|---|---:|---:|");
    let lines: [(&str, &[Gaps; 2]); 3] = [
        ("`mw`, gap to exact MWT", &mw),
        ("`mamia`, gap to Delaunay", &mamia),
        ("N <= 12, every criterion, gap to exhaustive", &small),
    ];
    for (label, g) in lines {
        let _ = writeln!(md, "| {label}: mean / worst (%) | {} | {} |", g[0].cell(), g[1].cell());
        let _ = writeln!(md, "| {label}: optimum hit | {} | {} |", g[0].hits_cell(), g[1].hits_cell());
    }
    let _ = writeln!(md);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_gap_within_tolerance_is_a_hit_and_zero() {
        let mut g = Gaps::default();
        g.push(10.0 * (1.0 + 1e-12), 10.0);
        g.push(11.0, 10.0);
        assert_eq!(g.hits, 1);
        assert_eq!(g.gaps[0], 0.0);
        assert!((g.worst() - 10.0).abs() < 1e-9);
        assert!((g.mean() - 5.0).abs() < 1e-9);
    }

    #[test]
    fn max_criteria_gaps_are_positive_when_worse() {
        // mamia's cost is minus the angle: 30 degrees against an optimum of 40 is 25 % worse.
        assert!((gap_percent(-30.0, -40.0) - 25.0).abs() < 1e-9);
    }

    #[test]
    fn the_suite_flags_parse_as_optimize_parses_them() {
        for preset in PRESETS {
            let flags = optimize_flags("mw", preset, "3", "0.5");
            let parsed = OptimizeFlags::try_parse_from(std::iter::once("optimize".to_string()).chain(flags)).unwrap();
            let spec = parsed.run.resolve().unwrap();
            assert_eq!(spec.seed, 3);
            assert_eq!(spec.termination.generations, GENERATION_CAP);
            assert_eq!(spec.termination.time_limit, Some(std::time::Duration::from_millis(500)));
        }
    }

    #[test]
    fn every_small_size_is_within_the_exhaustive_limit() {
        for suite in [&FULL, &QUICK] {
            assert!(suite.small.sizes.iter().all(|&(n, _)| n <= trivolve_baselines::EXHAUSTIVE_MAX_POINTS));
        }
    }
}
