//! `trivolve bench pareto`: how close does `trivolve optimize --pareto` come
//! to the true front, on a fixed, seeded suite of point sets and the
//! criteria pairs (mw, mamis), (mw, mimas), (mw, msr)?
//!
//! The reference of a set and pair:
//!
//! - up to [`EXACT_MAX_N`] points, in a build with the feature `exact`: the
//!   supported points of the exact front and each criterion's certified
//!   optimum ([`exact_supported_front`]: the integer program on a dichotomic
//!   sweep of weights). The exact front may hold points between the
//!   supported ones, so a run's hypervolume can exceed this reference's.
//! - elsewhere: the best known front, the non-dominated members of every
//!   run on the set and pair (all seeds and selections), labelled as such.
//!
//! Each optimizer run is `trivolve optimize POINTS --pareto PAIR` itself
//! (flags parsed by the same `RunOptions`, run by the same `ParetoPlan`) on
//! one thread, stopped by the wall-time budget, once with each survival
//! [`Selection`] (NSGA-II's crowding distance, the default, and the
//! SMS-EMOA-style hypervolume contributions), which is what issue 18 asks
//! to compare. Its front is scored by the
//! hypervolume ratio (README's hypervolume: criteria normalized by their
//! Delaunay values, oriented for minimization, against the reference point
//! `w + 0.1 |w|` of the worst values `w` over the run's front, the
//! reference front and the run's references, Delaunay and greedy), the gap
//! of its extremes to the certified single-criterion optima, and how many
//! of its members a reference point beats by more than 0.1 % in every
//! criterion.

use std::fmt::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use trivolve_baselines::{exact_supported_front, SolveOptions};
use trivolve_evolve::pareto::hypervolume::{hypervolume, reference_point};
use trivolve_evolve::pareto::sort::non_dominated;
use trivolve_evolve::pareto::Selection;
use trivolve_evolve::StopFlag;
use trivolve_geom::generate::Distribution;
use trivolve_geom::PointSet;
use trivolve_run::{parse_criteria, single_criterion_optima, ParetoPlan, TimeLimit};

use super::journal::Journal;
use super::{OptimizeFlags, GENERATION_CAP};
use crate::{output, CliError};

#[derive(Debug, clap::Args)]
pub struct ParetoArgs {
    /// A subset small enough for a test (seconds): N = 12 and 20 against the
    /// reference, N = 40 against the best known front, one set each.
    #[arg(long)]
    pub quick: bool,
    /// Also write the table (Markdown) to this file.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// Only the sets of at most this many points.
    #[arg(long, value_name = "N")]
    pub max_n: Option<usize>,
    /// Record every finished run and reference in FILE (JSON lines) as it is
    /// done, and resume from it (see `bench quality --journal`).
    #[arg(long, value_name = "FILE")]
    pub journal: Option<PathBuf>,
}

/// The criteria pairs of the goals.
const PAIRS: [&str; 3] = ["mw,mamis", "mw,mimas", "mw,msr"];

/// The largest set whose reference is the exact supported front (feature `exact`).
const EXACT_MAX_N: usize = 200;

/// The integer program's time limit per solve of the sweep; a solve that
/// does not close in it leaves the reference uncertified (said in the table).
const EXACT_SECONDS: f64 = 120.0;

/// A member is beaten by a reference point when that point is better by
/// more than this fraction in every criterion (the goal: 0.1 %).
const BEATEN_BY: f64 = 1e-3;

/// Point sets of some sizes (N, wall-time budget in seconds of each run),
/// distributions and seeds, and the optimizer seeds run on each set.
struct Part {
    sizes: &'static [(usize, f64)],
    distributions: &'static [Distribution],
    sets: &'static [u64],
    runs: &'static [u64],
}

/// The whole suite: 10 s per run up to N = 100 (the goal), then
/// more. Runtime: 2 selections x 3 pairs x (3 distributions x 3 sets x
/// (3 x 10 s + 20 s) + 3 seeds x (30 + 60 + 120 s)) = 6 x (450 + 630) s,
/// about 1.8 hours of runs, plus the exact fronts (up to 120 s per solve
/// at N = 200).
const FULL: [Part; 2] = [
    Part {
        sizes: &[(20, 10.0), (50, 10.0), (100, 10.0), (200, 20.0)],
        distributions: &[Distribution::Uniform, Distribution::Gaussian, Distribution::Clusters],
        sets: &[1, 2, 3],
        runs: &[1],
    },
    Part {
        sizes: &[(500, 30.0), (1000, 60.0), (2000, 120.0)],
        distributions: &[Distribution::Uniform],
        sets: &[1],
        runs: &[1, 2, 3],
    },
];

const QUICK: [Part; 2] = [
    Part { sizes: &[(12, 0.3), (20, 0.3)], distributions: &[Distribution::Uniform], sets: &[1], runs: &[1] },
    Part { sizes: &[(40, 0.3)], distributions: &[Distribution::Uniform], sets: &[1], runs: &[1, 2] },
];

/// One point set of the suite.
struct Case {
    distribution: Distribution,
    n: usize,
    seed: u64,
    budget: f64,
    runs: &'static [u64],
    points: PointSet,
}

impl Case {
    fn name(&self) -> String {
        format!("{} N = {} seed {}", self.distribution.name(), self.n, self.seed)
    }

    /// The journal's key of this set's `what`.
    fn key(&self, what: &str) -> String {
        format!("{} B = {} | {what}", self.name(), self.budget)
    }

    fn all(suite: &[Part], max_n: Option<usize>) -> Result<Vec<Case>, CliError> {
        let mut cases = Vec::new();
        for part in suite {
            for &(n, budget) in part.sizes.iter().filter(|(n, _)| max_n.is_none_or(|m| *n <= m)) {
                for &distribution in part.distributions {
                    for &seed in part.sets {
                        let points = PointSet::new(distribution.generate(n, seed))
                            .map_err(|e| {
                                CliError::check(format!(
                                    "bench pareto: {} N = {n} seed {seed}: {e}",
                                    distribution.name()
                                ))
                            })?
                            .points;
                        cases.push(Case { distribution, n, seed, budget, runs: part.runs, points });
                    }
                }
            }
        }
        Ok(cases)
    }

    /// Whether this set's reference is the exact supported front.
    fn exact(&self) -> bool {
        cfg!(feature = "exact") && self.n <= EXACT_MAX_N
    }
}

/// What one run left: its front's oriented values (normalized by Delaunay,
/// minimized), its references' (Delaunay, greedy), the certified
/// single-criterion optima it knows (criterion index, oriented value), its
/// generations and wall time.
#[derive(Clone, Serialize, Deserialize)]
struct Run {
    front: Vec<Vec<f64>>,
    references: Vec<Vec<f64>>,
    optima: Vec<(usize, f64)>,
    generations: u64,
    seconds: f64,
}

/// The `trivolve optimize --pareto` flags of one run.
fn optimize_flags(seed: &str, budget: &str) -> Vec<String> {
    ["--preset", "default", "--time-limit", budget, "--generations", &GENERATION_CAP.to_string(), "--seed", seed]
        .iter()
        .map(|s| s.to_string())
        .collect()
}

fn run_one(case: &Case, pair: &str, seed: u64, selection: Selection) -> Result<Run, CliError> {
    let parsed =
        OptimizeFlags::parse_flags("bench pareto", optimize_flags(&seed.to_string(), &case.budget.to_string()))?;
    let mut plan = ParetoPlan::new(&parsed.run, pair, case.points.len())?;
    plan.spec.selection = selection;
    let stop = StopFlag::new();
    let started = Instant::now();
    // Armed before the run, as `trivolve optimize --pareto` arms it: the
    // budget bounds the Delaunay and greedy members too.
    let _time_limit = plan.time_limit.map(|limit| TimeLimit::arm(&stop, limit));
    let outcome = plan.execute(&case.points, Some(1), &stop, |_| {})?;
    let seconds = started.elapsed().as_secs_f64();
    let optima = single_criterion_optima(&case.points, &outcome.criteria)
        .into_iter()
        .map(|(i, _, m)| (i, m.values[i]))
        .collect();
    Ok(Run {
        front: outcome.result.front.iter().map(|m| m.values.clone()).collect(),
        references: outcome.references.iter().map(|(_, m)| m.values.clone()).collect(),
        optima,
        generations: outcome.result.generations,
        seconds,
    })
}

/// The exact supported front of a set and pair, in oriented values, and
/// each criterion's optimum alone.
#[derive(Clone, Serialize, Deserialize)]
struct Exact {
    points: Vec<Vec<f64>>,
    /// Per criterion: its optimum's oriented value, when certified.
    optima: Vec<Option<f64>>,
    certified: bool,
    solves: usize,
    seconds: f64,
}

fn exact_front(case: &Case, pair: &str) -> Result<Exact, CliError> {
    let terms = parse_criteria(pair)?;
    let [a, b] = terms.as_slice() else {
        return Err(CliError::check(format!("bench pareto: '{pair}' is not a pair of criteria")));
    };
    let started = Instant::now();
    let options = SolveOptions { time_limit_seconds: Some(EXACT_SECONDS) };
    let front = exact_supported_front(&case.points, &[a.clone(), b.clone()], &options)
        .map_err(|e| CliError::check(format!("bench pareto: {}: {pair}: exact front: {e}", case.name())))?;
    Ok(Exact {
        points: front.points.iter().map(|p| p.values.to_vec()).collect(),
        optima: front.optima.iter().enumerate().map(|(i, o)| o.certified.then_some(o.point.values[i])).collect(),
        certified: front.certified,
        solves: front.solves,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// One row of the table: a size, distribution, pair and selection over its sets and runs.
#[derive(Default)]
struct Row {
    n: usize,
    distribution: String,
    pair: String,
    selection: Selection,
    budget: f64,
    /// Whether the reference is the exact supported front (else the best known).
    exact: bool,
    /// Sets whose exact front had a solve stopped by the time limit.
    uncertified: usize,
    reference_points: Vec<usize>,
    reference_seconds: Vec<f64>,
    ratios: Vec<f64>,
    front_sizes: Vec<usize>,
    generations: Vec<u64>,
    /// Per criterion, the gaps (%) of the runs' extremes to certified optima.
    extreme_gaps: [Vec<f64>; 2],
    beaten: usize,
    members: usize,
}

/// Gap (%) of the best oriented value `best` over the optimum `optimum`.
fn gap_percent(best: f64, optimum: f64) -> f64 {
    if trivolve_baselines::costs_agree(best, optimum) {
        0.0
    } else {
        100.0 * (best - optimum) / optimum.abs().max(f64::MIN_POSITIVE)
    }
}

/// Whether `r` is better than `m` by more than [`BEATEN_BY`] in every criterion.
fn beats(r: &[f64], m: &[f64]) -> bool {
    r.iter().zip(m).all(|(r, m)| *r < m - BEATEN_BY * m.abs())
}

impl Row {
    /// Scores `run` against the reference front `reference` and the optima.
    fn add(&mut self, run: &Run, reference: &[Vec<f64>], optima: &[Option<f64>]) {
        let seen = run.front.iter().chain(reference).chain(&run.references).map(Vec::as_slice);
        let point = reference_point(seen, 2);
        let (hv, hv_ref) = (hypervolume(&run.front, &point), hypervolume(reference, &point));
        self.ratios.push(if hv_ref > 0.0 { hv / hv_ref } else { 1.0 });
        self.front_sizes.push(run.front.len());
        self.generations.push(run.generations);
        for (c, gaps) in self.extreme_gaps.iter_mut().enumerate() {
            let optimum = optima[c].or_else(|| run.optima.iter().find(|o| o.0 == c).map(|o| o.1));
            let best = run.front.iter().map(|v| v[c]).fold(f64::INFINITY, f64::min);
            if let (Some(o), true) = (optimum, best.is_finite()) {
                gaps.push(gap_percent(best, o));
            }
        }
        self.beaten += run.front.iter().filter(|m| reference.iter().any(|r| beats(r, m))).count();
        self.members += run.front.len();
    }

    fn cells(&self) -> String {
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
        let sizes: Vec<f64> = self.front_sizes.iter().map(|&s| s as f64).collect();
        let gens: Vec<f64> = self.generations.iter().map(|&g| g as f64).collect();
        let points: Vec<f64> = self.reference_points.iter().map(|&s| s as f64).collect();
        let worst = self.ratios.iter().copied().fold(f64::INFINITY, f64::min);
        let gap = |g: &[f64]| {
            if g.is_empty() {
                "-".to_string()
            } else {
                format!("{:.3} / {:.3}", mean(g), g.iter().copied().fold(0.0, f64::max))
            }
        };
        let reference = match (self.exact, self.uncertified) {
            (false, _) => "best known".to_string(),
            (true, 0) => "exact supported".to_string(),
            (true, k) => format!("exact supported (**{k} sets not certified**)"),
        };
        let reference_s = if self.reference_seconds.is_empty() {
            "-".to_string()
        } else {
            format!("{:.2}", mean(&self.reference_seconds))
        };
        format!(
            "{} | {} | {} | {} | {} | {} | {:.1} | {reference_s} | {:.4} | {:.4} | {:.1} | {:.0} | {} | {} | {} | {}/{}",
            self.n,
            self.distribution,
            self.pair,
            self.selection.name(),
            self.ratios.len(),
            self.budget,
            mean(&points),
            mean(&self.ratios),
            worst,
            mean(&sizes),
            mean(&gens),
            gap(&self.extreme_gaps[0]),
            gap(&self.extreme_gaps[1]),
            reference,
            self.beaten,
            self.members
        )
    }
}

const HEADER: &str = "| N | data set | criteria | selection | runs | B (s) | reference points | reference (s) | HV ratio mean | HV ratio worst | front size | gens | extreme gap 1 (%) mean / worst | extreme gap 2 (%) mean / worst | reference | members beaten by > 0.1 % |";

/// Runs one set and pair under every selection (or takes the runs from the
/// journal) and scores them into their rows.
fn score(journal: &mut Journal, case: &Case, pair: &str, rows: &mut Vec<Row>) -> Result<(), CliError> {
    let mut runs: Vec<(Selection, Vec<Run>)> = Vec::new();
    for selection in Selection::ALL {
        let mut those = Vec::new();
        for &seed in case.runs {
            let key = case.key(&format!("{pair} {} seed {seed}", selection.name()));
            those.push(journal.memo(&key, || run_one(case, pair, seed, selection))?);
        }
        runs.push((selection, those));
    }
    let exact = if case.exact() {
        Some(journal.memo(&case.key(&format!("exact {pair}")), || exact_front(case, pair))?)
    } else {
        None
    };
    let (reference, optima) = match &exact {
        Some(e) => (e.points.clone(), e.optima.clone()),
        None => {
            let all: Vec<Vec<f64>> = runs.iter().flat_map(|r| &r.1).flat_map(|r| r.front.iter().cloned()).collect();
            (non_dominated(&all).into_iter().map(|i| all[i].clone()).collect(), vec![None, None])
        }
    };
    for (selection, those) in &runs {
        let lead = (case.n, case.distribution.name(), pair, *selection);
        let index = match rows.iter().position(|r| (r.n, r.distribution.as_str(), r.pair.as_str(), r.selection) == lead)
        {
            Some(i) => i,
            None => {
                rows.push(Row {
                    n: case.n,
                    distribution: lead.1.to_string(),
                    pair: pair.to_string(),
                    selection: *selection,
                    budget: case.budget,
                    ..Row::default()
                });
                rows.len() - 1
            }
        };
        let row = &mut rows[index];
        if let Some(e) = &exact {
            row.reference_seconds.push(e.seconds);
            row.exact = true;
            row.uncertified += usize::from(!e.certified);
        }
        row.reference_points.push(reference.len());
        for run in those {
            row.add(run, &reference, &optima);
        }
    }
    Ok(())
}

fn command_line(args: &ParetoArgs) -> String {
    let mut command = "trivolve bench pareto".to_string();
    if args.quick {
        command.push_str(" --quick");
    }
    if let Some(n) = args.max_n {
        let _ = write!(command, " --max-n {n}");
    }
    command
}

pub fn run(args: ParetoArgs) -> Result<(), CliError> {
    output::OutputPlan::new().file("-o", args.output.as_deref(), output::FileKind::Markdown).check()?;
    let suite = if args.quick { &QUICK } else { &FULL };
    let cases = Case::all(suite, args.max_n)?;
    let mut journal = match &args.journal {
        Some(path) => Journal::open(path, if args.quick { "bench pareto --quick" } else { "bench pareto" })?,
        None => Journal::none(),
    };
    let total: usize = cases.iter().map(|c| c.runs.len() * PAIRS.len() * Selection::ALL.len()).sum();
    let bar = crate::progress::counted("run", total as u64, false);
    let started = Instant::now();
    let mut rows: Vec<Row> = Vec::new();
    for case in &cases {
        for pair in PAIRS {
            bar.set_message(format!("{} {pair}", case.name()));
            score(&mut journal, case, pair, &mut rows)?;
            bar.inc((case.runs.len() * Selection::ALL.len()) as u64);
        }
    }
    bar.finish_and_clear();
    let md = report(&args, &rows, started.elapsed(), journal.resumed());
    print!("{md}");
    if let Some(path) = &args.output {
        output::write_file(path, &md)?;
    }
    Ok(())
}

fn report(args: &ParetoArgs, rows: &[Row], elapsed: Duration, resumed: usize) -> String {
    let mut md = String::new();
    let resumed = match resumed {
        0 => String::new(),
        k => format!("; {k} pieces of work resumed from its `--journal`, their time not included"),
    };
    let _ = writeln!(md, "# Pareto fronts against reference fronts\n");
    let _ = writeln!(
        md,
        "Made by `{}` ({:.0} s{resumed}). Every run is `trivolve optimize POINTS --pareto PAIR {} --threads 1`, \
         stopped by the wall-time budget B; the set's seed is its point set's, the runs' seeds are 1, 2, ... \
         Selection: how survival truncates the last front that fits only in part, `crowding` (NSGA-II, the \
         default of `optimize --pareto`) or `hypervolume` (the member of least exclusive hypervolume contribution \
         leaves, one at a time, as in SMS-EMOA: `--pareto-selection hypervolume` on `optimize` and `submit`).\n",
        command_line(args),
        elapsed.as_secs_f64(),
        optimize_flags("S", "B").join(" ")
    );
    let exact = if cfg!(feature = "exact") {
        format!(
            "up to N = {EXACT_MAX_N}: the supported points of the exact front and each criterion's certified optimum \
             (`trivolve_baselines::exact_supported_front`: the integer program on a dichotomic sweep of weights, each \
             solve limited to {EXACT_SECONDS} s; reference (s) is its time); the exact front may have points between \
             the supported ones, so a ratio above 1 is possible"
        )
    } else {
        "**this build has no feature `exact`**, so no set has the exact supported front".to_string()
    };
    let _ = writeln!(
        md,
        "Reference: {exact}; elsewhere the best known front, the non-dominated members of all runs on the set and \
         pair, both selections (so a ratio of 1 is the best of the runs). HV ratio: the run's hypervolume over the \
         reference's, both on the criteria normalized by their Delaunay values and oriented for minimization, \
         against the reference point `w + 0.1 |w|` of the worst values `w` over the run's front, the reference and \
         the Delaunay and greedy triangulations (README's definition). Extreme gap c: the gap (%) of the front's \
         best value of criterion c to its certified optimum alone (the exact MWT for `mw`, the integer program for \
         the others; '-' where none is certified). Members beaten: front members some reference point beats by \
         more than 0.1 % in every criterion, over all members of the row's runs.\n"
    );
    let _ = writeln!(md, "{HEADER}");
    let columns = HEADER.matches('|').count() - 1;
    let align: Vec<&str> = (0..columns).map(|c| if matches!(c, 1 | 2 | 3 | 14) { "---" } else { "---:" }).collect();
    let _ = writeln!(md, "|{}|", align.join("|"));
    for row in rows {
        let _ = writeln!(md, "| {} |", row.cells());
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_suite_flags_parse_as_optimize_parses_them() {
        let parsed = OptimizeFlags::parse_flags("test", optimize_flags("3", "0.5")).unwrap();
        let plan = ParetoPlan::new(&parsed.run, PAIRS[0], 50).unwrap();
        assert_eq!(plan.spec.seed, 3);
        assert_eq!(plan.time_limit, Some(Duration::from_millis(500)));
    }

    #[test]
    fn a_reference_point_beats_a_member_only_when_better_in_every_criterion_by_a_thousandth() {
        assert!(beats(&[0.99, -1.01], &[1.0, -1.0]));
        assert!(!beats(&[0.9995, -1.01], &[1.0, -1.0]));
        assert!(!beats(&[0.5, -1.0], &[1.0, -1.0]));
    }

    #[test]
    fn the_budget_is_ten_seconds_up_to_n_100_in_the_full_suite() {
        assert!(FULL.iter().flat_map(|p| p.sizes).filter(|s| s.0 <= 100).all(|s| s.1 == 10.0));
        for pair in PAIRS {
            assert_eq!(parse_criteria(pair).unwrap().len(), 2);
        }
    }
}
