//! `trivolve bench quality`: the scoreboard. How far is the optimizer from
//! the true optimum, and from the peers a user could run instead, on a
//! fixed, seeded suite of point sets?
//!
//! Every objective is scored for every method ([`Runner`]): the Delaunay and
//! greedy triangulations, first-improvement flip hill-climbing from Delaunay
//! (to its flip-local optimum), simulated annealing from Delaunay (the same wall
//! time as the GA, converted into flip attempts by [`peers::anneal_for`]),
//! and the optimizer with `--preset paper` and `--preset default`, against:
//!
//! - `mw`: the certified exact minimum weight triangulation;
//! - `mamia` (the smallest angle, maximized): Delaunay, which is optimal for it;
//! - `mimaa`, `maxe` and `minheight` (the largest angle, the longest edge and
//!   the smallest height): the exact polynomial algorithm of each
//!   ([`EXTREMES`]: edge insertion, the relative neighbourhood graph);
//! - the mixed objectives of the paper's figures 13, 14, 16 and 25: in a
//!   build with the feature `exact` and up to [`EXACT_MAX_N`] points, the
//!   certified optimum of the integer program (`baseline --method exact`)
//!   where it closes within [`EXACT_SECONDS`]; elsewhere the best of all
//!   methods on the set, labelled as such;
//! - N <= 12: every criterion and every figure objective against the
//!   exhaustive optimum.
//!
//! The exact references of the large sets are computed first, as many at a
//! time as there are cores ([`references_first`]): their answers depend on
//! the machine's load only where the integer program's time limit cuts a
//! solve, and the budgeted runs after them, whose results do, then have it
//! to themselves.
//!
//! Each optimizer run is `trivolve optimize` itself (its flags parsed by the
//! same [`RunOptions`](trivolve_run::RunOptions), its seeded members built by the same
//! [`seeded_members_until`], run by [`LocalRun`]), stopped by
//! the wall-time budget on one thread, which counts building the seeded
//! members, as in `trivolve optimize`. Gaps to certified optima below
//! [`costs_agree`] are a bug in a method or the reference and stop the run
//! with the case, instead of being reported. Beside the tables, the mean
//! gap of each method against the fraction of the budget spent is drawn as
//! curves (SVG, next to the Markdown given by `-o`).

use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use indicatif::ProgressBar;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use trivolve_baselines::{
    costs_agree, for_each_triangulation, greedy, hill_climb, solve, solve_with, Method, SeedList, SolveOptions,
};
use trivolve_criteria::{Criterion, Evaluator, Objective};
use trivolve_evolve::{LocalRun, StopFlag};
use trivolve_geom::generate::Distribution;
use trivolve_geom::{delaunay, PointSet, Triangulation};

use super::journal::Journal;
use super::{OptimizeFlags, GENERATION_CAP};
use crate::plot::{gap_curves_svg, CurvePanel};
use crate::{output, peers, CliError};
use trivolve_run::{seeded_members_until, TimeLimit, PAPER_OBJECTIVE};

#[derive(Debug, clap::Args)]
pub struct QualityArgs {
    /// A subset small enough for a test (seconds): N = 20 and 10, one seed.
    #[arg(long)]
    pub quick: bool,
    /// Also write the tables (Markdown) to this file, and the curves of the
    /// mean gap against wall time beside it (NAME-curves.svg).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Only the sets of at most this many points (the N <= 12 sets always).
    #[arg(long, value_name = "N")]
    pub max_n: Option<usize>,
    /// Only the sets of at least this many points (above 12, the N <= 12
    /// sets are left out). With `--max-n` and `--tables`, the full suite
    /// (hours) can be run part by part.
    #[arg(long, value_name = "N")]
    pub min_n: Option<usize>,
    /// Only these tables, comma-separated (default: all): `mw`, `mamia`,
    /// `extremes` (`mimaa`, `maxe`, `minheight` against their exact
    /// algorithms), `figures` (13, 14, 16, 25) and `small` (N <= 12, against
    /// the exhaustive optimum).
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub tables: Vec<TableKind>,
    /// Only the first K seeds of each size.
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
    pub seeds: Option<u64>,
    /// Record every finished set and objective in FILE (JSON lines) as it is
    /// done, and resume from it: run the command again after an interrupt and
    /// only what is missing is run. A journal belongs to the build that wrote
    /// it; another build refuses it.
    #[arg(long, value_name = "FILE")]
    pub journal: Option<PathBuf>,
}

/// A table of the scoreboard, as `--tables` names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum TableKind {
    /// `mw` against the exact MWT.
    Mw,
    /// `mamia` against Delaunay.
    Mamia,
    /// `mimaa`, `maxe` and `minheight` against their exact polynomial algorithms.
    Extremes,
    /// The objectives of figures 13, 14, 16 and 25.
    Figures,
    /// N <= 12, every criterion and figure against the exhaustive optimum.
    Small,
}

impl TableKind {
    fn name(self) -> &'static str {
        match self {
            TableKind::Mw => "mw",
            TableKind::Mamia => "mamia",
            TableKind::Extremes => "extremes",
            TableKind::Figures => "figures",
            TableKind::Small => "small",
        }
    }
}

/// Which tables and sizes a run scores (`--tables`, `--min-n`, `--max-n`).
#[derive(Clone, Copy)]
struct Selection<'a> {
    args: &'a QualityArgs,
}

impl Selection<'_> {
    fn has(self, table: TableKind) -> bool {
        self.args.tables.is_empty() || self.args.tables.contains(&table)
    }

    /// Whether sets of `n` points (a large part's size) are scored.
    fn size(self, n: usize) -> bool {
        self.args.max_n.is_none_or(|m| n <= m) && self.args.min_n.is_none_or(|m| n >= m)
    }

    /// Whether the N <= 12 sets are scored.
    fn small(self) -> bool {
        self.has(TableKind::Small) && self.args.min_n.is_none_or(|m| m <= 12)
    }

    /// Objectives scored per large set.
    fn large_objectives(self) -> usize {
        usize::from(self.has(TableKind::Mw))
            + usize::from(self.has(TableKind::Mamia))
            + if self.has(TableKind::Extremes) { EXTREMES.len() } else { 0 }
            + if self.has(TableKind::Figures) { FIGURES.len() } else { 0 }
    }
}

/// Point sets of every size (N, wall-time budget in seconds of each optimizer
/// run), distribution and seed. The seed makes the point set (except for the
/// grid, which has none) and is the optimizer's `--seed`.
struct Part {
    sizes: &'static [(usize, f64)],
    distributions: &'static [Distribution],
    seeds: &'static [u64],
}

/// The whole suite: `large` is scored on `mw`, `mamia` and the figures'
/// objectives, `small` (N <= 12) on every criterion and figure objective
/// against the exhaustive optimum.
struct SuiteDef {
    large: &'static [Part],
    small: Part,
}

/// Budgets grow linearly with N (0.8 s per 100 points from N = 100).
///
/// Runtime: three runs spend the budget per set and objective (anneal and
/// both presets), so 3 x 9 objectives x (25 sets x 7 s + 15 sets x 64 s)
/// plus 30 small sets x 20 objectives x 3 x 0.05 s: about 8.6 hours, 9-9.5
/// with the exact references, the hill-climbs and the epochs run past B; run
/// it in parts (`--tables`, `--min-n`, `--max-n`, with a `--journal`).
const FULL: SuiteDef = SuiteDef {
    large: &[
        Part {
            sizes: &[(20, 0.2), (50, 0.4), (100, 0.8), (200, 1.6), (500, 4.0)],
            distributions: &Distribution::ALL,
            seeds: &[1, 2, 3, 4, 5],
        },
        Part {
            sizes: &[(1000, 8.0), (2000, 16.0), (5000, 40.0)],
            distributions: &Distribution::ALL,
            seeds: &[1, 2, 3],
        },
    ],
    small: Part { sizes: &[(10, 0.05), (12, 0.05)], distributions: &Distribution::ALL, seeds: &[1, 2, 3] },
};

const QUICK: SuiteDef = SuiteDef {
    large: &[Part { sizes: &[(20, 0.02)], distributions: &Distribution::ALL, seeds: &[1] }],
    small: Part { sizes: &[(10, 0.01)], distributions: &[Distribution::Uniform], seeds: &[1] },
};

/// The paper's figures with mixed objectives (README's list of figures).
const FIGURES: [(&str, &str); 4] = [
    ("13", "0.6*mw + 0.4*mamis"),
    ("14", "0.5*mw + 0.5*msr"),
    ("16", PAPER_OBJECTIVE),
    ("25", "0.25*mw + 0.25*mimas + 0.25*mamis + 0.25*msr"),
];

/// The criteria whose optimum an exact polynomial algorithm computes, with
/// that algorithm and what it is (`mamia` has its own table: Delaunay).
const EXTREMES: [(Criterion, Method, &str); 3] = [
    (Criterion::Mimaa, Method::MinMaxAngle, "the min-max angle triangulation (edge insertion)"),
    (
        Criterion::Maxe,
        Method::MinMaxLength,
        "the min-max edge length triangulation (relative neighbourhood graph and polygon DPs)",
    ),
    (Criterion::MinHeight, Method::MaxMinHeight, "the max-min height triangulation (edge insertion)"),
];

/// The largest set whose figure objectives get the integer program's
/// certified optimum as their reference (feature `exact`).
const EXACT_MAX_N: usize = 200;

/// The integer program's time limit per set and objective; a solve that
/// does not close in it leaves that set's reference the best of all methods.
const EXACT_SECONDS: f64 = 120.0;

/// Points of the curves: the best cost of each run at `k / FRACTIONS` of its budget.
const FRACTIONS: usize = 20;

/// A method of the scoreboard.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Runner {
    Delaunay,
    Greedy,
    HillClimb,
    Anneal,
    Paper,
    Default,
}

impl Runner {
    const ALL: [Runner; 6] =
        [Runner::Delaunay, Runner::Greedy, Runner::HillClimb, Runner::Anneal, Runner::Paper, Runner::Default];

    fn name(self) -> &'static str {
        match self {
            Runner::Delaunay => "Delaunay",
            Runner::Greedy => "greedy",
            Runner::HillClimb => "hill-climb",
            Runner::Anneal => "anneal",
            Runner::Paper => "paper",
            Runner::Default => "default",
        }
    }

    /// The `--preset` of an optimizer run.
    fn preset(self) -> Option<&'static str> {
        match self {
            Runner::Paper => Some("paper"),
            Runner::Default => Some("default"),
            _ => None,
        }
    }

    /// The table's column names of this method.
    fn header(self) -> &'static str {
        match self {
            Runner::Delaunay => "Delaunay",
            Runner::Greedy => "greedy",
            Runner::HillClimb => "hill-climb | hits | s",
            Runner::Anneal => "anneal | hits | s",
            Runner::Paper => "paper | hits | gens | s",
            Runner::Default => "default | hits | gens | s",
        }
    }
}

/// Runs per set and objective that spend the budget (what the progress bar counts).
fn budgeted_runs() -> u64 {
    Runner::ALL.iter().filter(|r| matches!(r, Runner::Anneal | Runner::Paper | Runner::Default)).count() as u64
}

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

/// `--initial` of the default preset's runs on `objective`: on `mw`
/// Delaunay alone, so the table measures the evolution and not the exact
/// MWT seeded (the goal is stated so); elsewhere every member that
/// applies (Delaunay, greedy, the MWT when the objective weights `mw`).
fn initial_flag(objective: &Objective) -> String {
    let plain_mw = objective.terms().len() == 1 && objective.terms()[0].criterion == Criterion::Mw;
    if plain_mw {
        SeedList::delaunay().to_string()
    } else {
        SeedList::all_for(objective).to_string()
    }
}

/// One point set of the suite, with what every objective shares: its
/// Delaunay and greedy triangulations and their times.
struct Case {
    distribution: Distribution,
    n: usize,
    seed: u64,
    budget: f64,
    points: PointSet,
    delaunay: (Triangulation, f64),
    greedy: (Triangulation, f64),
}

impl Case {
    fn new(distribution: Distribution, n: usize, seed: u64, budget: f64) -> Result<Case, CliError> {
        let name = format!("{} N = {n} seed {seed}", distribution.name());
        let points = PointSet::new(distribution.generate(n, seed))
            .map_err(|e| CliError::check(format!("bench quality: {name}: {e}")))?
            .points;
        let started = Instant::now();
        let del = delaunay(&points);
        let delaunay = (del, started.elapsed().as_secs_f64());
        let started = Instant::now();
        let g = greedy(&points).map_err(|e| CliError::check(format!("bench quality: {name}: greedy: {e}")))?;
        let greedy = (g, started.elapsed().as_secs_f64());
        Ok(Case { distribution, n, seed, budget, points, delaunay, greedy })
    }

    fn name(&self) -> String {
        format!("{} N = {} seed {}", self.distribution.name(), self.n, self.seed)
    }

    /// The journal's key of this set's `what` (an objective or a reference).
    fn key(&self, what: &str) -> String {
        format!("{} B = {} | {what}", self.name(), self.budget)
    }

    /// The part's sets of the sizes `keep` selects, with at most `seeds` seeds each.
    fn all(part: &Part, keep: impl Fn(usize) -> bool, seeds: Option<u64>) -> Result<Vec<Case>, CliError> {
        let mut cases = Vec::new();
        let seeds = &part.seeds[..part.seeds.len().min(seeds.map_or(usize::MAX, |k| k as usize))];
        for &(n, budget) in part.sizes.iter().filter(|(n, _)| keep(*n)) {
            for &d in part.distributions {
                for &seed in seeds {
                    cases.push(Case::new(d, n, seed, budget)?);
                }
            }
        }
        Ok(cases)
    }
}

/// What one method did on one case and objective: its cost, wall time,
/// generations (optimizer runs) and its best cost over time (seconds since
/// its start).
#[derive(Serialize, Deserialize)]
struct Outcome {
    cost: f64,
    seconds: f64,
    generations: Option<u64>,
    trace: Vec<(f64, f64)>,
}

impl Outcome {
    /// A triangulation computed once: its cost is known from its time on.
    fn fixed(cost: f64, seconds: f64) -> Outcome {
        Outcome { cost, seconds, generations: None, trace: vec![(seconds, cost)] }
    }

    /// The best cost reached by `seconds`, if any.
    fn best_at(&self, seconds: f64) -> Option<f64> {
        self.trace.iter().take_while(|(t, _)| *t <= seconds).map(|p| p.1).reduce(f64::min)
    }
}

fn parse_objective(text: &str) -> Result<Objective, CliError> {
    Objective::parse(text).map_err(|e| CliError::check(format!("bench quality: objective '{text}': {e}")))
}

/// Runs every method of [`Runner::ALL`] on `case` for `objective`.
fn run_all(pool: &rayon::ThreadPool, case: &Case, objective: &str) -> Result<Vec<Outcome>, CliError> {
    let eval = Evaluator::new(&parse_objective(objective)?, &case.points);
    let mut outcomes = Vec::new();
    for runner in Runner::ALL {
        outcomes.push(match runner {
            Runner::Delaunay => Outcome::fixed(eval.cost(&case.delaunay.0), case.delaunay.1),
            Runner::Greedy => Outcome::fixed(eval.cost(&case.greedy.0), case.greedy.1),
            Runner::HillClimb => {
                let started = Instant::now();
                let r = hill_climb(case.delaunay.0.clone(), &eval, case.seed);
                Outcome::fixed(r.cost, case.delaunay.1 + started.elapsed().as_secs_f64())
            }
            Runner::Anneal => {
                let run = peers::anneal_for(&case.delaunay.0, &eval, case.budget, case.seed)
                    .map_err(|e| CliError::check(format!("bench quality: {}: anneal: {e}", case.name())))?;
                Outcome { cost: run.result.cost, seconds: run.seconds, generations: None, trace: run.trace }
            }
            Runner::Paper | Runner::Default => run_ga(pool, case, objective, runner.preset().unwrap_or("default"))?,
        });
    }
    Ok(outcomes)
}

fn run_ga(pool: &rayon::ThreadPool, case: &Case, objective: &str, preset: &str) -> Result<Outcome, CliError> {
    let mut flags = optimize_flags(objective, preset, &case.seed.to_string(), &case.budget.to_string());
    if preset == "default" {
        flags.extend(["--initial".to_string(), initial_flag(&parse_objective(objective)?)]);
    }
    let parsed = OptimizeFlags::parse_flags("bench quality", flags)?;
    let spec = parsed.run.resolve()?;
    let initial = parsed.run.initial(&spec.objective)?;
    let started = Instant::now();
    let mut trace = Vec::new();
    let stop = StopFlag::new();
    let (result, _) = pool.install(|| -> Result<_, CliError> {
        // The budget is held as `trivolve optimize` holds it: a timer raises
        // the flag, so a run stops inside an epoch, not at its end, and the
        // seeded members are built inside the budget (a stop while they are
        // built keeps those finished).
        let _time_limit = spec.termination.time_limit.map(|limit| TimeLimit::arm(&stop, limit));
        let seeded = seeded_members_until(&case.points, &initial, spec.archipelago.islands, &stop)?;
        Ok(LocalRun::fresh(&case.points, &spec, seeded, &stop)
            .run(&stop, |_, p| traced(&mut trace, started.elapsed().as_secs_f64(), p.best_cost)))
    })?;
    let seconds = started.elapsed().as_secs_f64();
    traced(&mut trace, seconds, result.best.cost);
    Ok(Outcome { cost: result.best.cost, seconds, generations: Some(result.generations), trace })
}

/// Adds the best cost at `seconds` to a trace, unless there is none yet (a
/// run stopped while its first members were built reports an infinite
/// best): JSON has no infinity, so the journal would write `null`, which
/// does not read back as a number, and the run would be done again on
/// every resume.
fn traced(trace: &mut Vec<(f64, f64)>, seconds: f64, best: f64) {
    if best.is_finite() {
        trace.push((seconds, best));
    }
}

/// Gap of `cost` over the minimum `reference`, in percent of the reference.
fn gap_percent(cost: f64, reference: f64) -> f64 {
    if costs_agree(cost, reference) {
        0.0
    } else {
        100.0 * (cost - reference) / reference.abs().max(f64::MIN_POSITIVE)
    }
}

/// Refuses a cost below a proven minimum: the method or the reference is wrong.
fn check_not_below(case: &Case, what: &str, cost: f64, reference: &str, minimum: f64) -> Result<(), CliError> {
    if cost < minimum && !costs_agree(cost, minimum) {
        return Err(CliError::check(format!(
            "bench quality: {}: {what} has cost {cost:.12} below the {reference} minimum {minimum:.12} \
             (gap {:.3e} %): a bug in the method or the reference",
            case.name(),
            gap_percent(cost, minimum)
        )));
    }
    Ok(())
}

/// Gaps (percent) of several runs to their references, and how many hit it.
#[derive(Clone, Default)]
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

    /// The standard deviation over the runs (the spread over seeds).
    fn sd(&self) -> f64 {
        let m = self.mean();
        (self.gaps.iter().map(|g| (g - m) * (g - m)).sum::<f64>() / self.gaps.len().max(1) as f64).sqrt()
    }

    fn worst(&self) -> f64 {
        self.gaps.iter().copied().fold(0.0, f64::max)
    }

    /// "mean ± sd / worst".
    fn cell(&self) -> String {
        format!("{:.3} ± {:.3} / {:.3}", self.mean(), self.sd(), self.worst())
    }

    /// "hits/runs".
    fn hits_cell(&self) -> String {
        format!("{}/{}", self.hits, self.gaps.len())
    }
}

/// One method's runs in a row of a table.
#[derive(Clone, Default)]
struct RunnerStats {
    gaps: Gaps,
    generations: Vec<u64>,
    seconds: Vec<f64>,
}

impl RunnerStats {
    fn push(&mut self, outcome: &Outcome, reference: f64) {
        self.gaps.push(outcome.cost, reference);
        self.generations.extend(outcome.generations);
        self.seconds.push(outcome.seconds);
    }

    fn mean_seconds(&self) -> f64 {
        self.seconds.iter().sum::<f64>() / self.seconds.len().max(1) as f64
    }

    /// The cells of `runner`'s columns (see [`Runner::header`]).
    fn cells(&self, runner: Runner) -> String {
        let gens = self.generations.iter().sum::<u64>() as f64 / self.generations.len().max(1) as f64;
        match runner {
            Runner::Delaunay | Runner::Greedy => self.gaps.cell(),
            Runner::HillClimb | Runner::Anneal => {
                format!("{} | {} | {:.3}", self.gaps.cell(), self.gaps.hits_cell(), self.mean_seconds())
            }
            Runner::Paper | Runner::Default => {
                format!("{} | {} | {gens:.0} | {:.3}", self.gaps.cell(), self.gaps.hits_cell(), self.mean_seconds())
            }
        }
    }
}

/// A row of a table: one size and distribution (or one size and objective,
/// for N <= 12) over its sets.
struct Row {
    /// The cells that name the row.
    lead: String,
    runs: Vec<RunnerStats>,
    /// Sets whose reference is a certified optimum, and the reference's seconds.
    certified: usize,
    reference_seconds: Vec<f64>,
}

impl Row {
    fn sets(&self) -> usize {
        self.runs.first().map_or(0, |r| r.gaps.gaps.len())
    }
}

/// The mean gap of each method at each fraction of the budget.
#[derive(Clone)]
struct Curves {
    sum: Vec<[f64; FRACTIONS]>,
    count: Vec<[u32; FRACTIONS]>,
}

impl Curves {
    fn new() -> Curves {
        Curves { sum: vec![[0.0; FRACTIONS]; Runner::ALL.len()], count: vec![[0; FRACTIONS]; Runner::ALL.len()] }
    }

    fn add(&mut self, outcomes: &[Outcome], budget: f64, reference: f64) {
        for (r, o) in outcomes.iter().enumerate() {
            for k in 0..FRACTIONS {
                if let Some(c) = o.best_at(budget * (k + 1) as f64 / FRACTIONS as f64) {
                    self.sum[r][k] += gap_percent(c, reference).max(0.0);
                    self.count[r][k] += 1;
                }
            }
        }
    }

    /// Per method, (fraction of the budget, mean gap) where every run had a cost.
    fn panel(&self, title: String) -> CurvePanel {
        let full = self.count.iter().map(|c| c[FRACTIONS - 1]).max().unwrap_or(0);
        let curves = Runner::ALL
            .iter()
            .enumerate()
            .map(|(r, runner)| {
                let points = (0..FRACTIONS)
                    .filter(|&k| self.count[r][k] == full && full > 0)
                    .map(|k| ((k + 1) as f64 / FRACTIONS as f64, self.sum[r][k] / f64::from(full)))
                    .collect();
                (runner.name().to_string(), points)
            })
            .collect();
        CurvePanel { title, curves }
    }
}

/// One table of the scoreboard: its rows and its curves.
struct Table {
    heading: String,
    rows: Vec<Row>,
    curves: Curves,
}

impl Table {
    fn new(heading: String) -> Table {
        Table { heading, rows: Vec::new(), curves: Curves::new() }
    }

    /// Adds `outcomes` to the row named `lead` (the last row, or a new one).
    /// The reference is `certified` (checked: nothing may be below it) when
    /// given, else the best of the outcomes and `other`.
    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        lead: String,
        case: &Case,
        what: &str,
        outcomes: &[Outcome],
        certified: Option<(&str, f64)>,
        other: Option<f64>,
        reference_seconds: Option<f64>,
    ) -> Result<(), CliError> {
        let reference = match certified {
            Some((name, minimum)) => {
                for (runner, o) in Runner::ALL.iter().zip(outcomes) {
                    check_not_below(case, &format!("{} ({what})", runner.name()), o.cost, name, minimum)?;
                }
                minimum
            }
            None => outcomes.iter().map(|o| o.cost).chain(other).fold(f64::INFINITY, f64::min),
        };
        let index = match self.rows.iter().position(|r| r.lead == lead) {
            Some(i) => i,
            None => {
                self.rows.push(Row {
                    lead,
                    runs: vec![RunnerStats::default(); Runner::ALL.len()],
                    certified: 0,
                    reference_seconds: Vec::new(),
                });
                self.rows.len() - 1
            }
        };
        let row = &mut self.rows[index];
        for (stats, o) in row.runs.iter_mut().zip(outcomes) {
            stats.push(o, reference);
        }
        row.certified += usize::from(certified.is_some());
        row.reference_seconds.extend(reference_seconds);
        self.curves.add(outcomes, case.budget, reference);
        Ok(())
    }

    /// Every row's runs of each method, pooled.
    fn pooled(&self) -> Vec<Gaps> {
        let mut all = vec![Gaps::default(); Runner::ALL.len()];
        for row in &self.rows {
            for (g, r) in all.iter_mut().zip(&row.runs) {
                g.extend(&r.gaps);
            }
        }
        all
    }
}

/// Every table, in report order.
struct Scoreboard {
    mw: Table,
    mamia: Table,
    extremes: Vec<Table>,
    figures: Vec<Table>,
    small: Table,
}

/// An exact reference's cost, whether it is certified, and its time.
#[derive(Serialize, Deserialize)]
struct Reference {
    cost: f64,
    certified: bool,
    seconds: f64,
}

fn reference(method: Method, case: &Case, objective: &Objective) -> Result<Reference, CliError> {
    let started = Instant::now();
    let s = solve(method, &case.points, objective)
        .map_err(|e| CliError::check(format!("bench quality: {}: {method}: {e}", case.name())))?;
    Ok(Reference { cost: s.cost, certified: s.certified, seconds: started.elapsed().as_secs_f64() })
}

/// The journal keys of a set's references: the exact MWT, an extreme
/// criterion's exact algorithm, the integer program of a figure.
fn mwt_key(case: &Case) -> String {
    case.key("exact MWT")
}

fn extreme_key(case: &Case, criterion: Criterion, method: Method) -> String {
    case.key(&format!("{} {}", method.name(), criterion.code()))
}

fn exact_key(case: &Case, objective: &str) -> String {
    case.key(&format!("exact {objective}"))
}

/// Whether the figures of `case` have the integer program's optimum as
/// their reference (feature `exact`, N <= [`EXACT_MAX_N`]).
fn exact_applies(case: &Case) -> bool {
    cfg!(feature = "exact") && case.n <= EXACT_MAX_N
}

/// The integer program's optimum of `objective` on `case`, within [`EXACT_SECONDS`].
fn exact_solve(case: &Case, objective: &str) -> Result<Reference, CliError> {
    let parsed =
        Objective::parse(objective).map_err(|e| CliError::check(format!("bench quality: {objective}: {e}")))?;
    let started = Instant::now();
    let options = SolveOptions { time_limit_seconds: Some(EXACT_SECONDS) };
    let s = solve_with(Method::Exact, &case.points, &parsed, &options)
        .map_err(|e| CliError::check(format!("bench quality: {}: exact: {e}", case.name())))?;
    Ok(Reference { cost: s.cost, certified: s.certified, seconds: started.elapsed().as_secs_f64() })
}

/// The integer program's optimum of a figure's objective (`None` where
/// [`exact_applies`] does not), memoized in the journal.
fn exact_reference(journal: &mut Journal, case: &Case, objective: &str) -> Result<Option<Reference>, CliError> {
    if !exact_applies(case) {
        return Ok(None);
    }
    journal.memo(&exact_key(case, objective), || exact_solve(case, objective)).map(Some)
}

/// A reference to compute: its journal key and how.
type ReferenceWork<'a> = (String, Box<dyn Fn() -> Result<Reference, CliError> + Send + Sync + 'a>);

/// The exact references of the large sets the run scores, computed before
/// any budgeted run, as many at a time as there are cores, and recorded in
/// the journal as each ends. Each solve is deterministic (the integer
/// program on one thread), so the answers are those of one at a time, but
/// for a solve its time limit ([`EXACT_SECONDS`]) cuts; their seconds are
/// measured on a machine doing two. The budgeted runs,
/// whose results depend on the wall time they get, then have the machine to
/// themselves, and the integer program's hours at N = 100-200 take half the
/// wall time on two cores.
fn references_first(journal: &mut Journal, cases: &[Case], selection: Selection) -> Result<(), CliError> {
    let mut todo: Vec<ReferenceWork> = Vec::new();
    for case in cases {
        if selection.has(TableKind::Mw) {
            let mw = Objective::single(Criterion::Mw);
            todo.push((mwt_key(case), Box::new(move || reference(Method::Mwt, case, &mw))));
        }
        if selection.has(TableKind::Extremes) {
            for (criterion, method, _) in EXTREMES {
                let objective = Objective::single(criterion);
                todo.push((
                    extreme_key(case, criterion, method),
                    Box::new(move || reference(method, case, &objective)),
                ));
            }
        }
        if selection.has(TableKind::Figures) && exact_applies(case) {
            for (_, objective) in FIGURES {
                todo.push((exact_key(case, objective), Box::new(move || exact_solve(case, objective))));
            }
        }
    }
    todo.retain(|(key, _)| !journal.has(key));
    if todo.is_empty() {
        return Ok(());
    }
    let bar = crate::progress::counted("reference", todo.len() as u64, false);
    bar.set_message("the exact references first, in parallel");
    let journal = Mutex::new(journal);
    todo.par_iter().try_for_each(|(key, solve)| {
        let r = solve()?;
        bar.inc(1);
        journal.lock().map_err(|_| CliError::check("bench quality: a reference's solve panicked"))?.record(key, &r)
    })?;
    bar.finish_and_clear();
    Ok(())
}

/// Where the curves go: `NAME-curves.svg` beside `NAME.md`.
fn curves_path(markdown: &Path) -> PathBuf {
    let stem = markdown.file_stem().map_or("quality".into(), |s| s.to_string_lossy().into_owned());
    markdown.with_file_name(format!("{stem}-curves.svg"))
}

pub fn run(args: QualityArgs) -> Result<(), CliError> {
    // Fail on a bad or unwritable path now, not after minutes of work.
    output::OutputPlan::new()
        .file("-o", args.output.as_deref(), output::FileKind::Markdown)
        .file("-o (curves)", args.output.as_deref().map(curves_path).as_deref(), output::FileKind::Svg)
        .check()?;
    let suite = if args.quick { &QUICK } else { &FULL };
    let pool = super::single_thread_pool()?;
    let selection = Selection { args: &args };
    if let (Some(lo), Some(hi)) = (args.min_n, args.max_n) {
        if lo > hi {
            return Err(CliError::input(format!("bench quality: --min-n {lo} is above --max-n {hi}: no set is left")));
        }
    }
    let mut large = Vec::new();
    if selection.large_objectives() > 0 {
        for part in suite.large {
            large.extend(Case::all(part, |n| selection.size(n), args.seeds)?);
        }
    }
    let small = if selection.small() { Case::all(&suite.small, |_| true, args.seeds)? } else { Vec::new() };
    let mut journal = match &args.journal {
        Some(path) => Journal::open(path, if args.quick { "bench quality --quick" } else { "bench quality" })?,
        None => Journal::none(),
    };
    let started = Instant::now();
    references_first(&mut journal, &large, selection)?;
    let objectives = large.len() * selection.large_objectives() + small.len() * (Criterion::ALL.len() + FIGURES.len());
    let bar = crate::progress::counted("run", objectives as u64 * budgeted_runs(), false);

    let mut board = Scoreboard {
        mw: Table::new("`mw`: gap (%) to the exact minimum weight triangulation".into()),
        mamia: Table::new("`mamia`: gap (%) to Delaunay's smallest angle (optimal for it)".into()),
        extremes: EXTREMES
            .iter()
            .map(|(c, _, what)| Table::new(format!("`{}`: gap (%) to {what}", c.code())))
            .collect(),
        figures: FIGURES
            .iter()
            .map(|(fig, objective)| {
                let to = if cfg!(feature = "exact") {
                    format!("the integer program's certified optimum (N <= {EXACT_MAX_N}, where certified) or else the best of all methods")
                } else {
                    "the best of all methods (not certified)".to_string()
                };
                Table::new(format!("Figure {fig} (`{objective}`): gap (%) to {to}"))
            })
            .collect(),
        small: Table::new("N <= 12: every criterion and figure objective, gap (%) to the exhaustive optimum".into()),
    };
    for case in &large {
        bar.set_message(case.name());
        score_large(&pool, &mut journal, case, &mut board, selection, &bar)?;
    }
    let mut triangulations: Vec<(usize, u64)> = Vec::new();
    for case in &small {
        bar.set_message(case.name());
        triangulations.push((case.n, score_small(&pool, &mut journal, case, &mut board.small, &bar)?));
    }
    bar.finish_and_clear();

    let curves_file = args.output.as_deref().map(curves_path);
    let work = Work { seconds: started.elapsed().as_secs_f64(), resumed: journal.resumed() };
    let md = report(&args, suite, &board, &triangulations, curves_file.as_deref(), work);
    print!("{md}");
    if let (Some(path), Some(curves)) = (&args.output, &curves_file) {
        output::write_file(path, &md)?;
        output::write_file(curves, &gap_curves_svg(&panels(&board, selection)))?;
    }
    Ok(())
}

/// The curves' panels, one per table the run scored (`--tables`).
fn panels(board: &Scoreboard, selection: Selection) -> Vec<CurvePanel> {
    let mut tables: Vec<(&Table, String)> = Vec::new();
    if selection.has(TableKind::Mw) {
        tables.push((&board.mw, "mw (to the exact MWT)".into()));
    }
    if selection.has(TableKind::Mamia) {
        tables.push((&board.mamia, "mamia (to Delaunay)".into()));
    }
    if selection.has(TableKind::Extremes) {
        for (t, (c, _, _)) in board.extremes.iter().zip(EXTREMES) {
            tables.push((t, format!("{} (to its exact algorithm)", c.code())));
        }
    }
    if selection.has(TableKind::Figures) {
        for (t, (fig, _)) in board.figures.iter().zip(FIGURES) {
            tables.push((t, format!("figure {fig} (to the best of all)")));
        }
    }
    if selection.small() {
        tables.push((&board.small, "N <= 12 (to the exhaustive optimum)".into()));
    }
    tables.into_iter().map(|(t, title)| t.curves.panel(title)).collect()
}

/// The cells that name a row of the large sets: "N | points | distribution | B".
fn large_lead(case: &Case) -> String {
    format!("{} | {} | {} | {}", case.n, case.points.len(), case.distribution.name(), case.budget)
}

/// Adds one set to its row of the `mw`, `mamia` and figure tables.
fn score_large(
    pool: &rayon::ThreadPool,
    journal: &mut Journal,
    case: &Case,
    board: &mut Scoreboard,
    selection: Selection,
    bar: &ProgressBar,
) -> Result<(), CliError> {
    let lead = large_lead(case);
    if selection.has(TableKind::Mw) {
        let mw = Objective::single(Criterion::Mw);
        let exact = journal.memo(&mwt_key(case), || reference(Method::Mwt, case, &mw))?;
        let outcomes = journal.memo(&case.key(Criterion::Mw.code()), || run_all(pool, case, Criterion::Mw.code()))?;
        bar.inc(budgeted_runs());
        let certified = exact.certified.then_some(("exact MWT", exact.cost));
        board.mw.add(lead.clone(), case, "mw", &outcomes, certified, Some(exact.cost), Some(exact.seconds))?;
    }
    if selection.has(TableKind::Mamia) {
        let mamia = Evaluator::new(&Objective::single(Criterion::Mamia), &case.points);
        let del_mamia = mamia.cost(&case.delaunay.0);
        let code = Criterion::Mamia.code();
        let outcomes = journal.memo(&case.key(code), || run_all(pool, case, code))?;
        bar.inc(budgeted_runs());
        board.mamia.add(lead.clone(), case, "mamia", &outcomes, Some(("Delaunay", del_mamia)), None, None)?;
    }
    if selection.has(TableKind::Extremes) {
        for (table, (criterion, method, _)) in board.extremes.iter_mut().zip(EXTREMES) {
            let code = criterion.code();
            let objective = Objective::single(criterion);
            let exact = journal.memo(&extreme_key(case, criterion, method), || reference(method, case, &objective))?;
            let outcomes = journal.memo(&case.key(code), || run_all(pool, case, code))?;
            bar.inc(budgeted_runs());
            let certified = exact.certified.then_some((method.name(), exact.cost));
            table.add(lead.clone(), case, code, &outcomes, certified, Some(exact.cost), Some(exact.seconds))?;
        }
    }
    if !selection.has(TableKind::Figures) {
        return Ok(());
    }
    for (table, (_, objective)) in board.figures.iter_mut().zip(FIGURES) {
        let outcomes = journal.memo(&case.key(objective), || run_all(pool, case, objective))?;
        bar.inc(budgeted_runs());
        let exact = exact_reference(journal, case, objective)?;
        let certified = exact.as_ref().filter(|r| r.certified).map(|r| ("exact", r.cost));
        let (other, seconds) = (exact.as_ref().map(|r| r.cost), exact.as_ref().map(|r| r.seconds));
        table.add(lead.clone(), case, objective, &outcomes, certified, other, seconds)?;
    }
    Ok(())
}

/// Adds one small set to the exhaustive table's rows (one per size and
/// objective); returns how many triangulations the set has.
fn score_small(
    pool: &rayon::ThreadPool,
    journal: &mut Journal,
    case: &Case,
    table: &mut Table,
    bar: &ProgressBar,
) -> Result<u64, CliError> {
    let optima = journal.memo(&case.key("exhaustive"), || exhaustive_optima(case))?;
    for (objective, &optimum) in small_objectives().iter().zip(&optima.costs) {
        let outcomes = journal.memo(&case.key(objective), || run_all(pool, case, objective))?;
        bar.inc(budgeted_runs());
        let lead = format!("{} | `{}`", case.n, objective);
        table.add(lead, case, objective, &outcomes, Some(("exhaustive", optimum)), None, None)?;
    }
    Ok(optima.triangulations)
}

/// The objectives of the N <= 12 table: every criterion alone, then the figures'.
fn small_objectives() -> Vec<String> {
    Criterion::ALL.iter().map(|c| c.code().to_string()).chain(FIGURES.iter().map(|f| f.1.to_string())).collect()
}

/// The exhaustive optimum of every objective of [`small_objectives`] on one small set.
#[derive(Serialize, Deserialize)]
struct SmallOptima {
    costs: Vec<f64>,
    triangulations: u64,
}

/// Enumerates the set's triangulations once and keeps every objective's
/// minimum cost; checks on the way that Delaunay attains the `mamia` optimum
/// and the exact MWT the `mw` one.
fn exhaustive_optima(case: &Case) -> Result<SmallOptima, CliError> {
    let objectives = small_objectives();
    let mut evaluators = Vec::new();
    for o in &objectives {
        evaluators.push(Evaluator::new(&parse_objective(o)?, &case.points));
    }
    let mut costs = vec![f64::INFINITY; evaluators.len()];
    let triangulations = for_each_triangulation(&case.points, |t| {
        for (best, eval) in costs.iter_mut().zip(&evaluators) {
            *best = best.min(eval.cost(t));
        }
    })
    .map_err(|e| CliError::check(format!("bench quality: {}: exhaustive: {e}", case.name())))?;
    let position = |c: Criterion| objectives.iter().position(|o| o == c.code()).unwrap_or(0);
    let del_mamia = evaluators[position(Criterion::Mamia)].cost(&case.delaunay.0);
    let optimum_mamia = costs[position(Criterion::Mamia)];
    if !costs_agree(del_mamia, optimum_mamia) {
        return Err(CliError::check(format!(
            "bench quality: {}: Delaunay's mamia cost {del_mamia} is not the exhaustive optimum {optimum_mamia}",
            case.name()
        )));
    }
    let exact = reference(Method::Mwt, case, &Objective::single(Criterion::Mw))?;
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

/// The header and alignment lines of a table whose rows start with `lead` columns.
fn header(md: &mut String, lead: &[&str]) {
    let methods: Vec<&str> = Runner::ALL.iter().map(|r| r.header()).collect();
    let _ = writeln!(md, "| {} | {} |", lead.join(" | "), methods.join(" | "));
    let columns = lead.len() + methods.iter().map(|m| m.split('|').count()).sum::<usize>();
    let align: Vec<&str> = (0..columns)
        .map(|c| if matches!(lead.get(c), Some(&"distribution" | &"objective")) { "---" } else { "---:" })
        .collect();
    let _ = writeln!(md, "|{}|", align.join("|"));
}

fn method_cells(row: &Row) -> String {
    Runner::ALL.iter().zip(&row.runs).map(|(r, s)| s.cells(*r)).collect::<Vec<_>>().join(" | ")
}

/// What this invocation did: its wall time, and the pieces of work taken
/// from the journal instead.
struct Work {
    seconds: f64,
    resumed: usize,
}

/// The command line that makes this report (the journal aside: it changes
/// nothing in the tables).
fn command_line(args: &QualityArgs) -> String {
    let mut command = "trivolve bench quality".to_string();
    if args.quick {
        command.push_str(" --quick");
    }
    if let Some(n) = args.min_n {
        let _ = write!(command, " --min-n {n}");
    }
    if let Some(n) = args.max_n {
        let _ = write!(command, " --max-n {n}");
    }
    if let Some(k) = args.seeds {
        let _ = write!(command, " --seeds {k}");
    }
    if !args.tables.is_empty() {
        let names: Vec<&str> = args.tables.iter().map(|t| t.name()).collect();
        let _ = write!(command, " --tables {}", names.join(","));
    }
    command
}

fn report(
    args: &QualityArgs,
    suite: &SuiteDef,
    board: &Scoreboard,
    triangulations: &[(usize, u64)],
    curves: Option<&Path>,
    work: Work,
) -> String {
    let mut md = String::new();
    let command = command_line(args);
    let seconds = work.seconds;
    let resumed = match work.resumed {
        0 => String::new(),
        k => format!("; {k} pieces of work resumed from its `--journal`, their time not included"),
    };
    let seeds_of = |p: &Part| p.seeds.len().min(args.seeds.map_or(usize::MAX, |k| k as usize));
    let _ = writeln!(md, "# Quality scoreboard: the GA against exact optima and its peers\n");
    let _ = writeln!(
        md,
        "Made by `{command}` ({seconds:.0} s{resumed}). Every optimizer run is `trivolve optimize POINTS {} --threads 1` with \
         `--preset paper` and with `--preset default` (seeded members: on `mw` `--initial delaunay`, so the \
         table measures the evolution and not the exact MWT seeded; elsewhere every member that applies, \
         `--initial delaunay,greedy` plus `mwt` when the objective weights `mw`), stopped by the wall-time budget B (a timer stops the run at its next safe point, as in `trivolve optimize`; it starts before the seeded \
         members are built, so their time is inside B). \
         The peers, at equal wall time: the Delaunay and greedy triangulations (computed once), first-improvement \
         flip hill-climbing from Delaunay until no flip improves (`trivolve baseline --method hill-climb --seed S`; \
         it ends before the budget, its time is its own, Delaunay's included), and simulated annealing over random flips from Delaunay (`trivolve baseline --method anneal --time-limit B --seed S`: \
         B is converted into flip attempts by a rate measured on the same set and objective, the measurement \
         included in B; geometric cooling from accepting the mean uphill flip with probability 0.5 to 1e-6). \
         The seed of the point set is the run's `--seed`; the grid has no seed (the same points, different runs).\n",
        optimize_flags("OBJ", "PRESET", "S", "B").join(" ")
    );
    let _ = writeln!(
        md,
        "A gap is `100 * (cost - reference) / |reference|` of the objective's cost, 0 when the two agree within \
         `trivolve_baselines::costs_agree` (relative 1e-9), which is also what counts as a hit. The reference is \
         a certified optimum where one exists (exact MWT, Delaunay for `mamia`, edge insertion for `mimaa` and \
         `minheight`, the relative neighbourhood graph's algorithm for `maxe`, the exhaustive optimum at N <= 12); \
         for the figures' mixed objectives at larger N it is the best cost of all methods on the set, so a gap \
         of 0 there means \"best of the methods\", not \"optimal\". Cells are `mean ± sd / worst` over the seeds \
         (sd: the spread over seeds); gens is the mean number of generations reached (by each island), s the \
         mean wall time of a run. A cost below a certified optimum stops the bench with an error, so no gap \
         to one is negative.\n"
    );
    let selection = Selection { args };
    summary(&mut md, board, selection);

    let sizes: Vec<String> = suite
        .large
        .iter()
        .flat_map(|p| {
            let seeds = seeds_of(p);
            p.sizes
                .iter()
                .filter(|(n, _)| selection.size(*n))
                .map(move |(n, b)| format!("N = {n}: {b} s ({seeds} seeds)"))
        })
        .collect();
    if selection.has(TableKind::Mw) {
        mw_table(&mut md, &board.mw, &sizes);
    }
    if selection.has(TableKind::Mamia) {
        let _ = writeln!(md, "## {}\n", board.mamia.heading);
        header(&mut md, &["N", "points", "distribution", "B (s)"]);
        for r in &board.mamia.rows {
            let _ = writeln!(md, "| {} | {} |", r.lead, method_cells(r));
        }
        let _ = writeln!(md);
    }
    if selection.has(TableKind::Extremes) {
        let note = "exact: sets whose optimum the algorithm certified (their gaps are to it), and its mean time \
                    (the references are computed before the budgeted runs, two or more at a time).";
        reference_tables(&mut md, &board.extremes, Some(note));
    }
    if selection.has(TableKind::Figures) {
        let note = format!(
            "exact: sets up to N = {EXACT_MAX_N} whose optimum the integer program certified within \
             {EXACT_SECONDS} s (their gaps are to it), and its mean time (one solver thread each, computed before \
             the budgeted runs, as many at a time as there are cores); the other rows' gaps are to the best of \
             all methods."
        );
        reference_tables(&mut md, &board.figures, cfg!(feature = "exact").then_some(note.as_str()));
    }
    if selection.small() {
        small_table(&mut md, suite, &board.small, triangulations, &seeds_of);
    }
    curves_section(&mut md, curves);
    md
}

/// The `mw` table's section.
fn mw_table(md: &mut String, table: &Table, sizes: &[String]) {
    let _ = writeln!(md, "## {}\n", table.heading);
    let _ = writeln!(
        md,
        "Budget B per N: {}. MWT: sets whose exact MWT is certified, and its mean time (global rayon pool, \
         computed before the budgeted runs, several at a time). \
         Where a set's MWT is not certified, its gaps are to the best of the MWT and all methods, not to a proven \
         optimum.\n",
        sizes.join(", ")
    );
    header(md, &["N", "points", "distribution", "B (s)", "MWT certified", "MWT (s)"]);
    for r in &table.rows {
        let certified = if r.certified == r.sets() {
            format!("{}/{}", r.certified, r.sets())
        } else {
            format!("**{}/{} (not certified: {})**", r.certified, r.sets(), r.sets() - r.certified)
        };
        let mwt_s = r.reference_seconds.iter().sum::<f64>() / r.reference_seconds.len().max(1) as f64;
        let _ = writeln!(md, "| {} | {certified} | {mwt_s:.4} | {} |", r.lead, method_cells(r));
    }
    let _ = writeln!(md);
}

/// The sections of tables with an exact reference where one was computed
/// (the extreme criteria, the figures' objectives), `note` under each heading.
fn reference_tables(md: &mut String, tables: &[Table], note: Option<&str>) {
    for table in tables {
        let _ = writeln!(md, "## {}\n", table.heading);
        if let Some(note) = note {
            let _ = writeln!(md, "{note}\n");
        }
        header(md, &["N", "points", "distribution", "B (s)", "exact certified", "exact (s)"]);
        for r in &table.rows {
            let (certified, seconds) = if r.reference_seconds.is_empty() {
                ("-".to_string(), "-".to_string())
            } else {
                let s = r.reference_seconds.iter().sum::<f64>() / r.reference_seconds.len() as f64;
                (format!("{}/{}", r.certified, r.sets()), format!("{s:.2}"))
            };
            let _ = writeln!(md, "| {} | {certified} | {seconds} | {} |", r.lead, method_cells(r));
        }
        let _ = writeln!(md);
    }
}

/// The N <= 12 table's section.
fn small_table(
    md: &mut String,
    suite: &SuiteDef,
    table: &Table,
    triangulations: &[(usize, u64)],
    seeds_of: &dyn Fn(&Part) -> usize,
) {
    let _ = writeln!(md, "## {}\n", table.heading);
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
        &suite.small.seeds[..seeds_of(&suite.small)],
        sizes.join("; ")
    );
    header(md, &["N", "objective"]);
    for r in &table.rows {
        let _ = writeln!(md, "| {} | {} |", r.lead, method_cells(r));
    }
    let _ = writeln!(md);
}

/// The section that points at the curves.
fn curves_section(md: &mut String, curves: Option<&Path>) {
    let _ = writeln!(md, "## Mean gap against wall time\n");
    let _ = writeln!(
        md,
        "For each table and method, the mean over its runs of the gap of the best cost reached by k/{FRACTIONS} of \
         the budget B (k = 1..{FRACTIONS}), drawn where every run had a cost by then (the Delaunay and greedy \
         triangulations from the moment they are computed; the optimizer after its first epoch; anneal from its \
         first report, every {} flip attempts).\n",
        trivolve_baselines::OBSERVE_EVERY
    );
    if let Some(path) = curves {
        let name = path.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
        let _ = writeln!(md, "![mean gap (%) against the fraction of the budget, per method]({name})");
    }
}

/// The scoreboard's summary: each method's gaps pooled over each table.
fn summary(md: &mut String, board: &Scoreboard, selection: Selection) {
    let pooled = |tables: &[Table]| {
        let mut all = vec![Gaps::default(); Runner::ALL.len()];
        for t in tables {
            for (all, g) in all.iter_mut().zip(t.pooled()) {
                all.extend(&g);
            }
        }
        all
    };
    let (extremes, figures) = (pooled(&board.extremes), pooled(&board.figures));
    let lines: [(bool, &str, Vec<Gaps>); 5] = [
        (selection.has(TableKind::Mw), "`mw`, gap to exact MWT", board.mw.pooled()),
        (selection.has(TableKind::Mamia), "`mamia`, gap to Delaunay", board.mamia.pooled()),
        (
            selection.has(TableKind::Extremes),
            "`mimaa`, `maxe`, `minheight`, gap to their exact algorithms (where certified)",
            extremes,
        ),
        (
            selection.has(TableKind::Figures),
            if cfg!(feature = "exact") {
                "figures 13, 14, 16, 25, gap to the certified optimum (N <= 200, where certified) or else the best of all methods"
            } else {
                "figures 13, 14, 16, 25, gap to the best of all methods"
            },
            figures,
        ),
        (selection.small(), "N <= 12, every criterion and figure, gap to exhaustive", board.small.pooled()),
    ];
    let _ = writeln!(md, "## Summary\n");
    let names: Vec<&str> = Runner::ALL.iter().map(|r| r.name()).collect();
    let _ = writeln!(md, "| measure | {} |", names.join(" | "));
    let _ = writeln!(md, "|---|{}|", vec!["---:"; names.len()].join("|"));
    for (_, label, g) in lines.into_iter().filter(|l| l.0) {
        let cells: Vec<String> = g.iter().map(Gaps::cell).collect();
        let hits: Vec<String> = g.iter().map(Gaps::hits_cell).collect();
        let _ = writeln!(md, "| {label}: mean ± sd / worst (%) | {} |", cells.join(" | "));
        let _ = writeln!(md, "| {label}: hit | {} |", hits.join(" | "));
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
        assert!((g.sd() - 5.0).abs() < 1e-9);
    }

    #[test]
    fn max_criteria_gaps_are_positive_when_worse() {
        // mamia's cost is minus the angle: 30 degrees against an optimum of 40 is 25 % worse.
        assert!((gap_percent(-30.0, -40.0) - 25.0).abs() < 1e-9);
    }

    #[test]
    fn the_suite_flags_parse_as_optimize_parses_them() {
        for preset in ["paper", "default"] {
            let flags = optimize_flags("mw", preset, "3", "0.5");
            let parsed = OptimizeFlags::parse_flags("test", flags).unwrap();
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

    #[test]
    fn every_figure_objective_parses_and_names_the_papers_mix() {
        for (_, objective) in FIGURES {
            parse_objective(objective).unwrap();
        }
        assert_eq!(FIGURES[2].1, "0.33*mw + 0.33*mimas + 0.33*mamis");
    }

    #[test]
    fn the_best_cost_at_a_time_is_the_minimum_reported_by_then() {
        let o = Outcome { cost: 1.0, seconds: 3.0, generations: None, trace: vec![(1.0, 5.0), (2.0, 3.0), (3.0, 1.0)] };
        assert_eq!(o.best_at(0.5), None);
        assert_eq!(o.best_at(2.5), Some(3.0));
        assert_eq!(o.best_at(9.0), Some(1.0));
    }

    #[test]
    fn a_traced_outcome_reads_back_from_the_journal_without_running_again() {
        let mut trace = Vec::new();
        traced(&mut trace, 0.1, f64::INFINITY);
        traced(&mut trace, 0.2, 4.0);
        assert_eq!(trace, vec![(0.2, 4.0)]);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("j.jsonl");
        let o = Outcome { cost: 4.0, seconds: 0.2, generations: Some(0), trace };
        let mut j = Journal::open(&path, "quality").unwrap();
        j.memo("k", || Ok(vec![o])).unwrap();
        drop(j);
        let mut j = Journal::open(&path, "quality").unwrap();
        let back: Vec<Outcome> = j.memo("k", || panic!("recorded, not run again")).unwrap();
        assert_eq!((back[0].trace.clone(), j.resumed()), (vec![(0.2, 4.0)], 1));
    }

    #[test]
    fn the_defaults_seed_every_member_that_applies_but_the_exact_mwt_on_plain_mw() {
        assert_eq!(initial_flag(&parse_objective("mw").unwrap()), "delaunay");
        assert_eq!(initial_flag(&parse_objective(FIGURES[0].1).unwrap()), "delaunay,greedy,mwt");
        assert_eq!(initial_flag(&parse_objective("mamia").unwrap()), "delaunay,greedy");
    }

    #[test]
    fn curves_sit_beside_the_markdown() {
        assert_eq!(curves_path(Path::new("docs/quality.md")), PathBuf::from("docs/quality-curves.svg"));
    }
}
