//! `trivolve optimize`: the paper's genetic optimization on one machine.
//!
//! Islands run on this machine's cores (rayon); the result depends only on
//! the points, the objective, the options and the seed, never on `--threads`.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::ValueEnum;
use serde_json::{json, Value};
use trivolve_baselines::{island_members, Seed, SeedList};
use trivolve_criteria::{Criterion, Objective};
use trivolve_evolve::{
    ArchipelagoCheckpoint, ArchipelagoSpec, CrossoverKind, EvolveSpec, InitKind, LocalRun, LocalSearch, RunResult,
    RunSpec, Selection, Stagnation, StopFlag, StopReason, Termination, Topology,
};
use trivolve_geom::{PointSet, Triangulation};

use super::cluster::LogFormat;
use crate::args::{ColorBy, NormalizeArg};
use crate::output::{FileKind, OutputPlan};
use crate::progress::{Display, RunProgress};
use crate::{checkpoint, input, output, plot, run_control, CliError};

/// `--init-kind perturbed`'s flip probability when none is given.
pub const DEFAULT_P_FLIP: f64 = 0.05;

/// From this many points on, `--preset default` builds its initial members as
/// perturbed Delaunay triangulations instead of by random insertion. Measured
/// (uniform points, the paper's objective, 2 shared cores): at 10,000 points
/// random insertion took 5.4 s of a 20 s run to build 4 x 50 members, the
/// perturbed ones 1.1 s, for the same best after 20 s; at 100,000 points
/// random insertion cannot finish the population inside a 10 s limit (about
/// 140 s unloaded), the perturbed one can. Below it, random insertion costs
/// little and keeps the paper's diversity.
pub const PERTURBED_FROM_POINTS: usize = 5_000;

/// The objective of the paper's Tables 4-10.
pub const PAPER_OBJECTIVE: &str = "0.33*mw + 0.33*mimas + 0.33*mamis";

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Preset {
    /// The paper: population 50, 100 generations, p_c 0.25, p_m 0.001, reduced
    /// crossover, roulette, no elitism, one island.
    Paper,
    /// trivolve's defaults: the paper's operators with one elite, seeded
    /// members (Delaunay, greedy, the exact MWT for mw; see --initial), the memetic operators
    /// (incremental pricing, flip descent, exact window moves) and 4 islands on a ring.
    Default,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CrossoverArg {
    /// The paper's: a child that cannot be completed is abandoned (its parent survives).
    Reduced,
    /// A child that cannot be completed is completed by a constrained Delaunay triangulation.
    Full,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum InitKindArg {
    /// The paper's random-order insertion (about a second per member at 100,000 points).
    Insertion,
    /// The Delaunay triangulation with random flips (linear time per member).
    Perturbed,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TopologyArg {
    /// Island i receives from island i - 1.
    Ring,
    /// Every island receives the best elites of all the others.
    Full,
    /// Each epoch, each island receives from one other drawn at random (seeded).
    Random,
}

impl Preset {
    /// The operators and the islands this preset starts from.
    fn specs(self) -> (EvolveSpec, ArchipelagoSpec) {
        match self {
            Preset::Paper => (EvolveSpec::paper(), ArchipelagoSpec::single()),
            Preset::Default => (EvolveSpec::default(), ArchipelagoSpec::default()),
        }
    }
}

/// A flag's help with its default under each preset, read from the presets
/// themselves so the text cannot drift: "[default: 50]" when they agree,
/// "[default: 1; --preset paper: 0]" when they differ.
fn per_preset(text: &str, value: fn(&EvolveSpec, &ArchipelagoSpec) -> String) -> String {
    let (e, a) = Preset::Default.specs();
    let default = value(&e, &a);
    let (e, a) = Preset::Paper.specs();
    let paper = value(&e, &a);
    if paper == default {
        format!("{text} [default: {default}]")
    } else {
        format!("{text} [default: {default}; --preset paper: {paper}]")
    }
}

/// Every option of a run; `trivolve submit` takes the same ones.
#[derive(Debug, Clone, clap::Args)]
pub struct RunOptions {
    /// The objective to minimize: a weighted sum or a product of criteria,
    /// with optional direction weights, regions and ";normalize=" (grammar
    /// and examples at the end of --help).
    #[arg(long, value_name = "EXPR", default_value = PAPER_OBJECTIVE, allow_hyphen_values = true)]
    pub objective: String,
    /// Divide each criterion by its value on the Delaunay triangulation of the
    /// points (reference) or not (none). Given, it overrides the objective's own
    /// ";normalize="; not given, the objective's own decides (default none).
    #[arg(long, value_enum, value_name = "MODE")]
    pub normalize: Option<NormalizeArg>,
    /// Start from this setting; the flags below override it.
    #[arg(long, value_enum, default_value = "default")]
    pub preset: Preset,
    #[arg(long, value_name = "N", help = per_preset("Triangulations per island", |e, _| e.population.to_string()))]
    pub population: Option<usize>,
    /// Generations to run, at most (--stagnation, --time-limit and --target can stop earlier).
    #[arg(long, value_name = "N", default_value_t = Termination::default().generations)]
    pub generations: u64,
    #[arg(long, value_name = "P", help = per_preset("Probability of crossover per member", |e, _| e.p_crossover.to_string()))]
    pub pc: Option<f64>,
    #[arg(long, value_name = "P", help = per_preset("Probability of flipping each inner edge (mutation)", |e, _| e.p_mutation.to_string()))]
    pub pm: Option<f64>,
    #[arg(long, value_enum, help = per_preset("The crossover operator", |e, _| crossover_name(e.crossover).to_string()))]
    pub crossover: Option<CrossoverArg>,
    /// Tournament selection of this size instead of the roulette wheel [default: roulette].
    #[arg(long, value_name = "K")]
    pub tournament: Option<u32>,
    #[arg(long, value_name = "N", help = per_preset("Members carried unchanged into the next generation", |e, _| e.elitism.to_string()))]
    pub elitism: Option<usize>,
    /// How the initial members are built (after the seeded ones).
    #[arg(long, value_enum)]
    pub init_kind: Option<InitKindArg>,
    /// With `--init-kind perturbed`: the probability that each inner edge of Delaunay is flipped.
    #[arg(long)]
    pub init_p_flip: Option<f64>,
    #[arg(long, value_name = "K", help = per_preset("Islands: populations evolving side by side, exchanging migrants", |_, a| a.islands.to_string()))]
    pub islands: Option<usize>,
    #[arg(long, value_name = "GENERATIONS", help = per_preset("Generations between migrations (an epoch)", |_, a| a.migration_interval.to_string()))]
    pub migration_interval: Option<u64>,
    #[arg(long, value_name = "N", help = per_preset("Elites each island receives per migration", |_, a| a.migrants.to_string()))]
    pub migrants: Option<usize>,
    #[arg(long, value_enum, help = per_preset("Which islands send migrants to which", |_, a| topology_name(a.topology).to_string()))]
    pub topology: Option<TopologyArg>,
    /// Seed of every random choice: the same points, options and seed give the same result.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Stop when the best improved by less than 1 % within 0.75 x generations (the paper's rule).
    #[arg(long)]
    pub stagnation: bool,
    /// Stop after this many seconds, initialization included (the best so far is kept; not reproducible).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub time_limit: Option<f64>,
    /// Stop when the best cost is at most this.
    #[arg(long, value_name = "COST", allow_hyphen_values = true)]
    pub target: Option<f64>,
    /// Seeded initial members of every island, comma-separated: delaunay,
    /// greedy, mwt (the exact minimum weight triangulation, when it certifies
    /// within its work bounds; objectives that weight mw only), or none.
    /// Default: every one that applies (delaunay,greedy, and mwt when the
    /// objective weights mw); none with --preset paper. `trivolve submit`
    /// has the coordinator build them, with the same result.
    #[arg(long, value_name = "LIST")]
    pub initial: Option<String>,
    /// Memetic operators: probability that a member gets flip descent and
    /// window moves in a generation (0 = only incremental pricing).
    #[arg(long)]
    pub local_p: Option<f64>,
    /// Memetic operators: window moves per member that gets them.
    #[arg(long)]
    pub windows: Option<u32>,
    /// Memetic operators: triangles per window, MIN..MAX (e.g. 6..30).
    #[arg(long)]
    pub window_size: Option<String>,
    /// Memetic operators: at most this many flips per flip descent.
    #[arg(long)]
    pub descent_flips: Option<u32>,
    /// Memetic operators: edge insertions per member at the worst triangle
    /// (objectives with an extreme criterion).
    #[arg(long)]
    pub edge_insertions: Option<u32>,
    /// Memetic operators: windows around one inner vertex per member that
    /// gets them (the vertex's whole fan re-chosen at once).
    #[arg(long)]
    pub vertex_windows: Option<u32>,
    /// Memetic operators: the largest window around an inner vertex, in triangles.
    #[arg(long)]
    pub vertex_window_max: Option<u32>,
    /// No memetic operators at all (the paper's GA with the preset's other settings).
    #[arg(long)]
    pub no_local: bool,
    /// Memetic operators: the DeWall crossover instead of partition crossover.
    #[arg(long)]
    pub no_partition_crossover: bool,
}

fn crossover_name(c: CrossoverKind) -> &'static str {
    match c {
        CrossoverKind::Reduced => "reduced",
        CrossoverKind::Full => "full",
    }
}

fn topology_name(t: Topology) -> &'static str {
    match t {
        Topology::Ring => "ring",
        Topology::Full => "full",
        Topology::Random => "random",
    }
}

#[derive(Debug, clap::Args)]
#[command(
    after_help = "The objective grammar and examples: trivolve optimize --help",
    after_long_help = crate::args::objective_help()
)]
pub struct Args {
    /// Point file: text "x y" lines, Triangle .node, or GeoJSON.
    pub points: PathBuf,
    #[command(flatten)]
    pub run: RunOptions,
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
}

impl RunOptions {
    /// [`RunOptions::resolve`] for a set of `points` points: the default
    /// preset's initial members follow [`PERTURBED_FROM_POINTS`] unless
    /// `--init-kind` or `--init-p-flip` says otherwise. `submit` resolves
    /// the same way, so a cluster job stays identical to the local run.
    pub fn resolve_for(&self, points: usize) -> Result<RunSpec, CliError> {
        let mut spec = self.resolve()?;
        let chosen = self.init_kind.is_some() || self.init_p_flip.is_some();
        if self.preset == Preset::Default && !chosen && points >= PERTURBED_FROM_POINTS {
            spec.evolve.init = InitKind::PerturbedDelaunay { p_flip: DEFAULT_P_FLIP };
        }
        Ok(spec)
    }

    /// Resolves preset and overrides, validating every value.
    pub fn resolve(&self) -> Result<RunSpec, CliError> {
        let objective = crate::args::objective(&self.objective, self.normalize)?;
        let (mut evolve, mut archipelago) = self.preset.specs();
        if let Some(v) = self.population {
            evolve.population = v;
        }
        if let Some(v) = self.pc {
            evolve.p_crossover = v;
        }
        if let Some(v) = self.pm {
            evolve.p_mutation = v;
        }
        if let Some(v) = self.crossover {
            evolve.crossover = match v {
                CrossoverArg::Reduced => CrossoverKind::Reduced,
                CrossoverArg::Full => CrossoverKind::Full,
            };
        }
        if let Some(k) = self.tournament {
            evolve.selection = Selection::Tournament(k);
        }
        if let Some(v) = self.elitism {
            evolve.elitism = v;
        }
        if self.no_local {
            evolve.local = LocalSearch::off();
        }
        if self.no_partition_crossover {
            evolve.local.partition_crossover = false;
        }
        if let Some(v) = self.local_p {
            evolve.local.p_local = v;
        }
        if let Some(v) = self.windows {
            evolve.local.windows = v;
        }
        if let Some(v) = self.descent_flips {
            evolve.local.descent_flips = v;
        }
        if let Some(v) = self.edge_insertions {
            evolve.local.edge_insertions = v;
        }
        if let Some(v) = self.vertex_windows {
            evolve.local.vertex_windows = v;
        }
        if let Some(v) = self.vertex_window_max {
            evolve.local.vertex_window_max = v;
        }
        if let Some(text) = &self.window_size {
            let bad = || CliError::input(format!("--window-size: expected MIN..MAX (e.g. 6..30), got '{text}'"));
            let (a, b) = text.split_once("..").ok_or_else(bad)?;
            evolve.local.window_min = a.trim().parse().map_err(|_| bad())?;
            evolve.local.window_max = b.trim().parse().map_err(|_| bad())?;
        }
        if self.local_p.is_some()
            || self.windows.is_some()
            || self.descent_flips.is_some()
            || self.edge_insertions.is_some()
            || self.vertex_windows.is_some()
        {
            // Asking for a memetic operator turns the incremental path on.
            evolve.local.incremental = true;
        }
        match (self.init_kind, self.init_p_flip) {
            (Some(InitKindArg::Insertion), Some(_)) => {
                return Err(CliError::input("--init-p-flip: only with --init-kind perturbed"));
            }
            (Some(InitKindArg::Insertion), None) => evolve.init = InitKind::RandomInsertion,
            (Some(InitKindArg::Perturbed), p) | (None, p @ Some(_)) => {
                let p_flip = p.unwrap_or(match evolve.init {
                    InitKind::PerturbedDelaunay { p_flip } => p_flip,
                    InitKind::RandomInsertion => DEFAULT_P_FLIP,
                });
                evolve.init = InitKind::PerturbedDelaunay { p_flip };
            }
            (None, None) => {}
        }
        if let Some(v) = self.islands {
            archipelago.islands = v;
        }
        if let Some(v) = self.migration_interval {
            archipelago.migration_interval = v;
        }
        if let Some(v) = self.migrants {
            archipelago.migrants = v;
        }
        if let Some(v) = self.topology {
            archipelago.topology = match v {
                TopologyArg::Ring => Topology::Ring,
                TopologyArg::Full => Topology::Full,
                TopologyArg::Random => Topology::Random,
            };
        }
        evolve.seed_delaunay = self.initial(&objective)?.contains(Seed::Delaunay);
        let mut termination = Termination::generations(self.generations);
        if self.stagnation {
            termination.stagnation = Some(Stagnation::default());
        }
        if let Some(s) = self.time_limit {
            if !(s > 0.0 && s.is_finite()) {
                return Err(CliError::input(format!("--time-limit: must be a positive number of seconds, got {s}")));
            }
            termination.time_limit = Some(Duration::from_secs_f64(s));
        }
        termination.target = self.target;
        let flag = |field: &str| match field {
            "p_crossover" => "--pc".to_string(),
            "p_mutation" => "--pm".to_string(),
            "selection" => "--tournament".to_string(),
            "local.p_local" => "--local-p".to_string(),
            "local.window_min" => "--window-size".to_string(),
            "init" => "--init-p-flip".to_string(),
            f => format!("--{}", f.replace('_', "-")),
        };
        evolve.validate().map_err(|e| CliError::input(format!("{}: {}", flag(e.field), e.reason)))?;
        archipelago
            .validate(evolve.population)
            .map_err(|e| CliError::input(format!("{}: {}", flag(e.field), e.reason)))?;
        termination.validate().map_err(|e| CliError::input(format!("{}: {}", flag(e.field), e.reason)))?;
        Ok(RunSpec { objective, evolve, archipelago, termination, seed: self.seed })
    }

    /// The seeded initial members: `--initial`, else every member that
    /// applies to the objective ([`SeedList::all_for`]; none for `--preset
    /// paper`). `mwt` for an objective without `mw` is bad input.
    /// `trivolve submit` sends the same list in the job spec.
    pub fn initial(&self, objective: &Objective) -> Result<SeedList, CliError> {
        match (&self.initial, self.preset) {
            (Some(text), _) => SeedList::parse(text, objective).map_err(|e| CliError::input(format!("--initial: {e}"))),
            (None, Preset::Paper) => Ok(SeedList::none()),
            (None, Preset::Default) => Ok(SeedList::all_for(objective)),
        }
    }
}

/// The members every island starts with besides its own
/// ([`island_members`]: Delaunay is the spec's `seed_delaunay`), the same
/// on every island, as the coordinator hands them to a cluster job's islands.
pub(crate) fn seeded_members(
    points: &PointSet,
    list: &SeedList,
    islands: usize,
) -> Result<Vec<Vec<Triangulation>>, CliError> {
    let members: Vec<Triangulation> = island_members(points, list)
        .map_err(|e| CliError::check(format!("--initial: {e}")))?
        .into_iter()
        .map(|(_, t)| t)
        .collect();
    Ok(vec![members; islands])
}

pub fn run(args: Args) -> Result<(), CliError> {
    output_plan(&args).check()?;
    let started = Instant::now();
    let spec = args.run.resolve()?;
    let initial = args.run.initial(&spec.objective)?;
    // The limit bounds the whole run, initialization included; the islands
    // only see the flag.
    let stop = StopFlag::new();
    if let Some(limit) = spec.termination.time_limit {
        run_control::arm_time_limit(&stop, limit);
    }
    let interrupts = run_control::Interrupts::install(&stop)?;
    let points = input::read_point_set(&args.points, args.strict, args.quiet)?;
    let spec = args.run.resolve_for(points.len())?;
    let resume = match &args.resume {
        Some(path) => Some(checkpoint::read(path, &spec, &points)?),
        None => None,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::input(format!("--threads: {e}")))?;
    let mut seeded = pool.install(|| seeded_members(&points, &initial, spec.archipelago.islands))?;
    if let Some(path) = &args.init {
        // The warm start goes first, on island 0.
        seeded[0].insert(0, warm_start(path, &args.points, &points)?);
    }
    let display = Display::choose(args.quiet, args.log_format == LogFormat::Json);
    let progress = RunProgress::start(display, spec.termination.generations, spec.termination.time_limit, started);
    let mut saver = args.checkpoint.as_ref().or(args.resume.as_ref()).map(|p| Saver::new(p, &spec, &points));
    let outcome = pool.install(|| {
        let local = match &resume {
            Some(cp) => LocalRun::resume(&points, &spec, cp),
            None => Ok(LocalRun::fresh(&points, &spec, seeded, &stop)),
        };
        progress.evolving();
        local.map(|local| {
            local.run(&stop, |view, p| {
                progress.epoch(p.generation, p.best_cost);
                if let Some(saver) = saver.as_mut() {
                    saver.boundary(view.checkpoint());
                }
            })
        })
    });
    if let Ok((result, _)) = &outcome {
        // An interrupted epoch ends with islands at different generations:
        // the last line shows the result's best, not the last boundary's.
        progress.epoch(result.generations, result.best.cost);
    }
    progress.finish();
    let (result, reference) = outcome.map_err(|e| {
        let path = args.resume.as_deref().unwrap_or(Path::new("--resume"));
        CliError::input(format!("{}: {e}", path.display()))
    })?;
    if let Some(saver) = saver {
        saver.finish()?;
    }
    let elapsed = started.elapsed();
    write_outputs(&args, &spec, &result, &reference, elapsed)?;
    if !args.quiet {
        // The greedy triangulation is a column of the table only; it cannot fail
        // on a valid point set, and if it did the column would just be empty.
        let greedy = trivolve_baselines::greedy(&points).ok();
        eprint!("{}", summary(&spec, &result, &reference, greedy.as_ref(), elapsed));
    }
    match interrupts.error() {
        Some(e) => Err(e),
        None => Ok(()),
    }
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
        let mut extra = best_mesh_extra(&result.best.tri, result.best.cost, spec);
        if interrupted {
            extra.insert("stop".into(), json!(result.stop));
        }
        output::write_mesh(path, &result.best.tri, extra, &svg)?;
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
/// points in the same order, as BEST.json of a run on the same file has them).
fn warm_start(path: &Path, points_path: &Path, points: &PointSet) -> Result<Triangulation, CliError> {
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
    Triangulation::from_triangles(points.clone(), mesh.triangles)
        .map_err(|e| refuse(format!("not a valid triangulation: {e}")))
}

/// How often at most a checkpoint is written at epoch boundaries.
const CHECKPOINT_EVERY: Duration = Duration::from_secs(5);

/// `--checkpoint FILE`: the last epoch boundary's state, written when due
/// and at the end (an interrupted run's last boundary, or the finished run).
struct Saver<'a> {
    path: &'a Path,
    spec: &'a RunSpec,
    points: &'a PointSet,
    last_write: Option<Instant>,
    pending: Option<ArchipelagoCheckpoint>,
    error: Option<CliError>,
}

impl<'a> Saver<'a> {
    fn new(path: &'a Path, spec: &'a RunSpec, points: &'a PointSet) -> Self {
        Saver { path, spec, points, last_write: None, pending: None, error: None }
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
            if let Err(e) = checkpoint::write(self.path, self.spec, self.points, &cp) {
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
/// implementation, shared with `trivolve result` and the dashboard's downloads.
pub(crate) use trivolve_dashboard::export::{best_mesh_extra, best_svg_options};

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
    use clap::Parser;

    use super::*;

    #[derive(Debug, Parser)]
    struct Flags {
        #[command(flatten)]
        run: RunOptions,
    }

    fn options(args: &[&str]) -> RunOptions {
        Flags::try_parse_from(std::iter::once("optimize").chain(args.iter().copied())).unwrap().run
    }

    fn initial(args: &[&str]) -> String {
        let o = options(args);
        o.initial(&o.resolve().unwrap().objective).unwrap().to_string()
    }

    #[test]
    fn initial_members_default_to_all_that_apply_and_to_none_in_the_paper_preset() {
        assert_eq!(initial(&["--objective", "mw"]), "delaunay,greedy,mwt");
        assert_eq!(initial(&["--objective", "0.5*mamis + 0.5*msr"]), "delaunay,greedy");
        assert_eq!(initial(&["--objective", "mw", "--initial", "delaunay"]), "delaunay");
        assert_eq!(initial(&["--objective", "mw", "--initial", "mwt,greedy"]), "mwt,greedy");
        assert_eq!(initial(&["--objective", "mw", "--preset", "paper"]), "none");
        assert_eq!(initial(&["--objective", "mw", "--preset", "paper", "--initial", "greedy"]), "greedy");
        assert_eq!(initial(&["--initial", "none"]), "none");
    }

    #[test]
    fn the_delaunay_member_is_the_specs_seed_delaunay() {
        for (args, seeded) in [
            (&["--initial", "delaunay"][..], true),
            (&["--initial", "greedy,mwt"][..], false),
            (&["--initial", "none"][..], false),
            (&[][..], true),
            (&["--preset", "paper"][..], false),
        ] {
            assert_eq!(options(args).resolve().unwrap().evolve.seed_delaunay, seeded, "{args:?}");
        }
    }

    #[test]
    fn initial_mwt_without_mw_is_bad_input_on_one_line() {
        let e = options(&["--objective", "mamis", "--initial", "mwt"]).resolve().unwrap_err();
        assert_eq!(e.exit_code(), 2);
        assert!(e.to_string().starts_with("--initial: mwt needs") && !e.to_string().contains('\n'), "{e}");
    }

    #[test]
    fn seeded_members_leave_delaunay_to_the_spec_and_repeat_on_every_island() {
        let points = PointSet::new(trivolve_geom::generate::uniform(40, 3)).unwrap().points;
        let list = SeedList::parse("delaunay,greedy,mwt", &Objective::parse("mw").unwrap()).unwrap();
        let members = seeded_members(&points, &list, 3).unwrap();
        assert_eq!(members.len(), 3);
        assert!(members.iter().all(|m| m.len() == 2), "greedy and the certified MWT");
        assert_eq!(members[0][1].canonical_triangles(), members[2][1].canonical_triangles());
    }
}
