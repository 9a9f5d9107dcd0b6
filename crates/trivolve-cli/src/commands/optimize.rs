//! `trivolve optimize`: the paper's genetic optimization on one machine.
//!
//! Islands run on this machine's cores (rayon); the result depends only on
//! the points, the objective, the options and the seed, never on `--threads`.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use serde_json::{json, Value};
use trivolve_criteria::Criterion;
use trivolve_evolve::{ArchipelagoCheckpoint, RunResult, RunSpec, StopFlag, StopReason};
use trivolve_geom::Triangulation;
pub(crate) use trivolve_run::best_mesh_extra;
use trivolve_run::{Plan, RunError, RunOptions, Start, TimeLimit};

use super::cluster::LogFormat;
use crate::args::ColorBy;
use crate::output::{FileKind, OutputPlan};
use crate::progress::{Display, RunProgress};
use crate::{checkpoint, input, output, plot, run_control, CliError};

/// The largest set whose summary table gets a greedy column (the greedy
/// triangulation took 4.7 s at 100,000 uniform points and 68 s at 1,000,000
/// on a loaded 2-core machine).
const SUMMARY_GREEDY_MAX_POINTS: usize = 200_000;

#[derive(Debug, clap::Args)]
#[command(
    after_help = "The objective grammar and examples: trivolve optimize --help",
    after_long_help = crate::args::objective_help()
)]
pub struct Args {
    /// Point file: text "x y" (or "x y z") lines, Triangle .node or .poly, or GeoJSON; the
    /// segments and holes of a .poly or of GeoJSON polygons and lines make a domain, whose
    /// constrained edges every member keeps.
    pub points: PathBuf,
    #[command(flatten)]
    pub run: RunOptions,
    /// Check points of a terrain, "x y z" per line, at which the interpolation-error criteria
    /// (ipe, maxipe) measure a mesh; each must lie in the region the members cover.
    #[arg(long, value_name = "FILE", conflicts_with = "pareto")]
    pub check_points: Option<PathBuf>,
    /// Worker threads (default: all cores). Never changes the result.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Refuse duplicate points instead of merging them.
    #[arg(long)]
    pub strict: bool,
    /// The best mesh (format by extension: .json, .off, .ele, .geojson, .svg).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// The best mesh as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// Fill the triangles of the best mesh's picture (--svg, -o BEST.svg) by a measure.
    #[arg(long, value_enum, default_value_t = ColorBy::None)]
    pub color_by: ColorBy,
    /// Best and mean cost per generation per island, as SVG.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Spec, per-generation statistics and timings as JSON.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// No progress bar and no summary table.
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// Progress when stderr is not a terminal: a text line every few seconds, or a JSON object per line.
    #[arg(long, value_enum, default_value = "text")]
    pub log_format: LogFormat,
    /// Write the run's state to FILE at epoch boundaries (at most every few seconds) and when
    /// interrupted; `--resume FILE` continues it.
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
    /// Continue the run checkpointed in FILE (same points and options; a new --time-limit), to the
    /// same result as a run never stopped. Checkpoints go on to FILE unless --checkpoint says otherwise.
    #[arg(long, value_name = "FILE", conflicts_with = "init")]
    pub resume: Option<PathBuf>,
    /// Start from this triangulation of the same points (a mesh file, e.g. an earlier BEST.json) as
    /// member 0 of island 0: the result is never worse than it.
    #[arg(long, value_name = "MESH")]
    pub init: Option<PathBuf>,
    /// A Pareto front of 2 to 4 criteria instead of one best: comma-separated
    /// terms of the objective grammar (e.g. "mw,mamis" or "mw{x<0},mimas"),
    /// each normalized by its Delaunay value. -o then writes FRONT.json,
    /// --plot the hypervolume per generation.
    #[arg(long, value_name = "CRITERIA")]
    pub pareto: Option<String>,
    /// With --pareto: how survival truncates a front, crowding (NSGA-II, the
    /// default) or hypervolume (SMS-EMOA's contributions; docs/pareto.md compares them).
    #[arg(long, value_name = "SELECTION", requires = "pareto")]
    pub pareto_selection: Option<String>,
    /// With --pareto: a picture per front member, DIR/member-000.svg, ... in front order.
    #[arg(long, value_name = "DIR", requires = "pareto")]
    pub svg_dir: Option<PathBuf>,
    /// With --pareto: the front as a scatter (a scatter matrix for 3-4
    /// criteria) with Delaunay, greedy and the certified single-criterion optima marked.
    #[arg(long, value_name = "FRONT.svg", requires = "pareto")]
    pub front_plot: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    if let Some(criteria) = args.pareto.clone() {
        return super::optimize_pareto::run(args, &criteria);
    }
    output_plan(&args).check()?;
    let started = Instant::now();
    // Bad options are refused before the points are read.
    let spec = args.run.resolve()?;
    args.run.initial(&spec.objective)?;
    // The limit bounds the whole run, initialization included; the islands
    // only see the flag.
    let stop = StopFlag::new();
    let _time_limit = spec.termination.time_limit.map(|limit| TimeLimit::arm(&stop, limit));
    let interrupts = run_control::Interrupts::install(&stop)?;
    let (input, plan) =
        read_input_and_plan(&args.points, args.check_points.as_deref(), args.strict, args.quiet, &args.run)?;
    let points = &input.points;
    if let (Some(scaling), false) = (args.run.scaling_for(points.len())?, args.quiet) {
        eprintln!("{scaling}");
    }
    let spec = &plan.spec;
    let resume = match &args.resume {
        Some(path) => Some(checkpoint::read(path, spec, input.checkpoint_input())?),
        None => None,
    };
    let start = match &resume {
        Some(cp) => Start::Resume(cp),
        None => Start::Fresh { warm: args.init.as_ref().map(|p| warm_start(p, &args.points, &input)).transpose()? },
    };
    let display = Display::choose(args.quiet, args.log_format == LogFormat::Json);
    let progress = RunProgress::start(display, spec.termination.generations, spec.termination.time_limit, started);
    let mut saver =
        args.checkpoint.as_ref().or(args.resume.as_ref()).map(|p| Saver::new(p, spec, input.checkpoint_input()));
    let outcome = plan.execute(
        input.region(),
        start,
        args.threads,
        &stop,
        || progress.evolving(),
        |view, p| {
            progress.epoch(p.generation, p.best_cost);
            if let Some(saver) = saver.as_mut() {
                saver.boundary(view.checkpoint());
            }
        },
    );
    if let Ok(outcome) = &outcome {
        // An interrupted epoch ends with islands at different generations:
        // the last line shows the result's best, not the last boundary's.
        progress.epoch(outcome.result.generations, outcome.result.best.cost);
    }
    progress.finish();
    let outcome = outcome.map_err(|e| match e {
        RunError::Resume(reason) => {
            let path = args.resume.as_deref().unwrap_or(Path::new("--resume"));
            CliError::input(format!("{}: {reason}", path.display()))
        }
        e => CliError::from(e),
    })?;
    let (result, reference) = (&outcome.result, &outcome.reference);
    if let Some(saver) = saver {
        saver.finish()?;
    }
    let elapsed = started.elapsed();
    write_outputs(&args, spec, result, reference, elapsed)?;
    if !args.quiet {
        // The greedy triangulation is a column of the table only; it cannot fail
        // on a valid point set, and if it did the column would just be empty.
        // Above SUMMARY_GREEDY_MAX_POINTS it would take longer than many runs
        // (68 s at 1,000,000 points): the column says "-" and a line says why.
        // It triangulates the convex hull, so a domain's table has none.
        let skipped = points.len() > SUMMARY_GREEDY_MAX_POINTS;
        let greedy = (input.domain.is_none() && !skipped).then(|| trivolve_baselines::greedy(points).ok()).flatten();
        eprint!("{}", summary(spec, result, reference, greedy.as_ref(), elapsed));
        if skipped {
            eprintln!(
                "greedy: not computed above {SUMMARY_GREEDY_MAX_POINTS} points \
                 (trivolve baseline {} --method greedy)",
                args.points.display()
            );
        }
    }
    match interrupts.error() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// What a run triangulates, as `optimize` and `submit` read and check it:
/// the points (with a domain, heights), the `--check-points`, the
/// objective's needs of them, and the plan for them (on a domain
/// [`Plan::for_domain`]).
pub(crate) fn read_input_and_plan(
    points: &Path,
    check_points: Option<&Path>,
    strict: bool,
    quiet: bool,
    run: &RunOptions,
) -> Result<(input::RunInput, Plan), CliError> {
    let mut input = input::read_run_input(points, strict, quiet)?;
    if let Some(path) = check_points {
        input = input.with_check_points(&input::read_check_points(path)?)?;
    }
    let n = input.points.len();
    let plan = match input.domain {
        Some(_) => Plan::for_domain(run, n)?,
        None => Plan::new(run, n)?,
    };
    // A terrain criterion (abn, area3d, ...) needs the heights of an x y z file, ipe and maxipe check points.
    plan.spec
        .objective
        .check_points(&input.points)
        .map_err(|e| CliError::input(format!("{}: {e}", points.display())))?;
    Ok((input, plan))
}

/// BEST.json, the SVG, the plot and the report, as asked. An interrupted
/// run's say so ("stop": "interrupted", and in their titles).
fn write_outputs(
    args: &Args,
    spec: &RunSpec,
    result: &RunResult,
    reference: &Triangulation,
    elapsed: Duration,
) -> Result<(), CliError> {
    let interrupted = result.stop == StopReason::Interrupted;
    let mark = |title: String| if interrupted { format!("{title} (interrupted)") } else { title };
    let fill = args.color_by.fill(&result.best.tri);
    let mut svg = fill.apply(best_svg_options(result.best.cost, spec));
    svg.title = svg.title.map(mark);
    if let Some(path) = &args.output {
        output::write_mesh(path, &result.best.tri, trivolve_run::run_best_extra(result, spec), &svg)?;
    }
    if let Some(path) = &args.svg {
        output::write_file(path, &trivolve_geom::svg::render(&result.best.tri, &svg))?;
    }
    if let Some(path) = &args.plot {
        let title = mark(spec.objective.to_string());
        let delaunay = spec.problem(reference).cost(reference);
        let input = plot::PlotInput {
            stats: &result.stats,
            title: &title,
            delaunay: Some(delaunay),
            initial: Some(result.initial_best.cost),
        };
        output::write_file(path, &plot::convergence_svg(&input))?;
    }
    if let Some(path) = &args.report {
        let report = report_json(args, spec, result, elapsed);
        output::write_file(path, &(serde_json::to_string_pretty(&report).unwrap_or_default() + "\n"))?;
    }
    Ok(())
}

/// Every file the run will write, checked before the points are read.
fn output_plan(args: &Args) -> OutputPlan<'_> {
    OutputPlan::new()
        .file("-o", args.output.as_deref(), FileKind::Mesh)
        .file("--svg", args.svg.as_deref(), FileKind::Svg)
        .file("--plot", args.plot.as_deref(), FileKind::Svg)
        .file("--report", args.report.as_deref(), FileKind::Json)
}

/// `--init MESH`: a triangulation of exactly the run's points (the same
/// points in the same order, as BEST.json of a run on the same file has them),
/// and of its domain when it has one.
fn warm_start(path: &Path, points_path: &Path, input: &input::RunInput) -> Result<Triangulation, CliError> {
    let points = &input.points;
    let mesh = input::read_mesh(path)?;
    let refuse = |reason: String| CliError::input(format!("{}: {reason}", path.display()));
    if mesh.points.len() != points.len() {
        return Err(refuse(format!(
            "a mesh of {} points; {} has {} (after merging duplicates)",
            mesh.points.len(),
            points_path.display(),
            points.len()
        )));
    }
    if let Some(i) = mesh.points.iter().zip(points.points()).position(|(a, b)| a.x != b.x || a.y != b.y) {
        return Err(refuse(format!("point {} differs from point {} of {}", i, i, points_path.display())));
    }
    match input.domain.as_ref().and_then(Triangulation::domain) {
        Some(domain) => Triangulation::from_triangles_in_domain(points.clone(), mesh.triangles, domain.clone())
            .map_err(|e| refuse(format!("not a valid triangulation of the domain of {}: {e}", points_path.display()))),
        None => Triangulation::from_triangles(points.clone(), mesh.triangles)
            .map_err(|e| refuse(format!("not a valid triangulation: {e}"))),
    }
}

/// How often at most a checkpoint is written at epoch boundaries.
const CHECKPOINT_EVERY: Duration = Duration::from_secs(5);

/// `--checkpoint FILE`: the last epoch boundary's state, written when due
/// and at the end (an interrupted run's last boundary, or the finished run).
struct Saver<'a> {
    path: &'a Path,
    spec: &'a RunSpec,
    input: checkpoint::Input<'a>,
    last_write: Option<Instant>,
    pending: Option<ArchipelagoCheckpoint>,
    error: Option<CliError>,
}

impl<'a> Saver<'a> {
    fn new(path: &'a Path, spec: &'a RunSpec, input: checkpoint::Input<'a>) -> Self {
        Saver { path, spec, input, last_write: None, pending: None, error: None }
    }

    /// After an epoch: `cp` is the state at its boundary (`None` when the
    /// epoch was interrupted: the previous boundary stays the one to write).
    fn boundary(&mut self, cp: Option<ArchipelagoCheckpoint>) {
        let Some(cp) = cp else { return };
        self.pending = Some(cp);
        if self.last_write.is_none_or(|t| t.elapsed() >= CHECKPOINT_EVERY) {
            self.write();
        }
    }

    fn write(&mut self) {
        if let Some(cp) = self.pending.take() {
            if let Err(e) = checkpoint::write(self.path, self.spec, self.input, &cp) {
                self.error.get_or_insert(e);
            }
            self.last_write = Some(Instant::now());
        }
    }

    fn finish(mut self) -> Result<(), CliError> {
        self.write();
        self.error.map_or(Ok(()), Err)
    }
}

/// BEST.json's result keys and the best mesh's SVG options: one
/// implementation (trivolve-run), shared with `trivolve result` and the dashboard's downloads.
pub(crate) use trivolve_run::best_svg_options;

fn report_json(args: &Args, spec: &RunSpec, r: &RunResult, elapsed: Duration) -> Value {
    json!({
        "trivolve_version": env!("CARGO_PKG_VERSION"),
        "points": args.points.display().to_string(),
        "objective": spec.objective.to_string(),
        "seed": spec.seed,
        "evolve": spec.evolve,
        "archipelago": spec.archipelago,
        "termination": spec.termination,
        "stop": r.stop,
        "generations": r.generations,
        "best_cost": r.best.cost,
        "best_island": r.best_island,
        "initial_best_cost": r.initial_best.cost,
        "elapsed_seconds": elapsed.as_secs_f64(),
        "evolve_seconds": r.elapsed.as_secs_f64(),
        "islands": r.stats,
    })
}

fn summary(
    spec: &RunSpec,
    r: &RunResult,
    reference: &Triangulation,
    greedy: Option<&Triangulation>,
    elapsed: Duration,
) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "objective {}  |  cost {:.6}  (Delaunay {:.6}, best initial {:.6})\n",
        spec.objective,
        r.best.cost,
        spec.problem(reference).cost(reference),
        r.initial_best.cost
    ));
    s.push_str(&format!(
        "{:<16} {:<4} {:>16} {:>16} {:>16} {:>16}\n",
        "criterion", "dir", "best", "delaunay", "greedy", "initial"
    ));
    for c in Criterion::ALL {
        let g = greedy.map_or("-".to_string(), |g| format!("{:.6}", c.evaluate(g)));
        s.push_str(&format!(
            "{:<16} {:<4} {:>16.6} {:>16.6} {:>16} {:>16.6}\n",
            c.code(),
            c.direction().name(),
            c.evaluate(&r.best.tri),
            c.evaluate(reference),
            g,
            c.evaluate(&r.initial_best.tri)
        ));
    }
    s.push_str(&format!(
        "{} on {}, stopped by {}, {:.3} s\n",
        output::count(r.generations, "generation"),
        output::count(spec.archipelago.islands as u64, "island"),
        r.stop.name(),
        elapsed.as_secs_f64()
    ));
    s
}

#[cfg(test)]
mod tests {
    use clap::{Parser, ValueEnum};
    use trivolve_run::{Choice, CrossoverArg, InitKindArg, NormalizeArg, Preset, TopologyArg};

    use super::*;

    #[derive(Debug, Parser)]
    struct Flags {
        #[command(flatten)]
        run: RunOptions,
    }

    #[test]
    fn no_flags_are_the_libraries_default_options() {
        // trivolve.optimize builds RunOptions without clap, from its Default.
        assert_eq!(Flags::try_parse_from(["optimize"]).unwrap().run, RunOptions::default());
    }

    fn same_spellings<T: ValueEnum + Choice + PartialEq + std::fmt::Debug>() {
        let clap: Vec<(String, T)> =
            T::value_variants().iter().map(|v| (v.to_possible_value().unwrap().get_name().to_string(), *v)).collect();
        let ours: Vec<(String, T)> = T::NAMES.iter().map(|(n, v)| (n.to_string(), *v)).collect();
        assert_eq!(clap, ours);
    }

    #[test]
    fn choices_are_spelt_as_the_flags_spell_them() {
        same_spellings::<Preset>();
        same_spellings::<CrossoverArg>();
        same_spellings::<InitKindArg>();
        same_spellings::<TopologyArg>();
        same_spellings::<NormalizeArg>();
    }

    #[test]
    fn flag_errors_keep_their_one_line_messages_and_exit_code() {
        let o = Flags::try_parse_from(["optimize", "--objective", "mamis", "--initial", "mwt"]).unwrap().run;
        let e = CliError::from(o.resolve().unwrap_err());
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().starts_with("--initial: mwt needs") && !e.to_string().contains('\n'), "{e}");
        let o = Flags::try_parse_from(["optimize", "--time-limit", "-1"]).unwrap().run;
        assert_eq!(o.resolve().unwrap_err().to_string(), "--time-limit: must be a positive number of seconds, got -1");
    }
}
