//! `trivolve optimize`: the paper's genetic optimization on one machine.
//!
//! Islands run on this machine's cores (rayon); the result depends only on
//! the points, the objective, the options and the seed, never on `--threads`.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::ValueEnum;
use serde_json::{json, Map, Value};
use trivolve_criteria::{Criterion, Normalize, Objective};
use trivolve_evolve::{
    ArchipelagoCheckpoint, ArchipelagoSpec, CrossoverKind, EvolveSpec, InitKind, LocalRun, RunResult, RunSpec,
    Selection, Stagnation, StopFlag, StopReason, Termination, Topology,
};
use trivolve_geom::svg::SvgOptions;
use trivolve_geom::{PointSet, Triangulation};

use super::cluster::LogFormat;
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
    /// trivolve's defaults: the paper's operators with one elite, a
    /// Delaunay-seeded member, and 4 islands on a ring.
    Default,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CrossoverArg {
    Reduced,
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
    Ring,
    Full,
    Random,
}

/// Every option of a run; `trivolve submit` takes the same ones.
#[derive(Debug, Clone, clap::Args)]
pub struct RunOptions {
    /// The objective, e.g. "0.6*mw + 0.4*mamis" or "mw*mimas*mamis".
    #[arg(long, default_value = PAPER_OBJECTIVE)]
    pub objective: String,
    /// Divide each criterion by its value on the Delaunay triangulation.
    #[arg(long, default_value = "none", value_parser = ["none", "reference"])]
    pub normalize: String,
    /// Start from this setting; the flags below override it.
    #[arg(long, value_enum, default_value = "default")]
    pub preset: Preset,
    #[arg(long)]
    pub population: Option<usize>,
    #[arg(long)]
    pub generations: Option<u64>,
    /// Probability of crossover per member.
    #[arg(long)]
    pub pc: Option<f64>,
    /// Probability of flipping each inner edge.
    #[arg(long)]
    pub pm: Option<f64>,
    #[arg(long, value_enum)]
    pub crossover: Option<CrossoverArg>,
    /// Tournament selection of this size instead of the roulette wheel.
    #[arg(long)]
    pub tournament: Option<u32>,
    /// Members carried unchanged into the next generation.
    #[arg(long)]
    pub elitism: Option<usize>,
    /// How the initial members are built (after the seeded ones).
    #[arg(long, value_enum)]
    pub init_kind: Option<InitKindArg>,
    /// With `--init-kind perturbed`: the probability that each inner edge of Delaunay is flipped.
    #[arg(long)]
    pub init_p_flip: Option<f64>,
    #[arg(long)]
    pub islands: Option<usize>,
    /// Generations between migrations.
    #[arg(long)]
    pub migration_interval: Option<u64>,
    /// Elites each island receives per migration.
    #[arg(long)]
    pub migrants: Option<usize>,
    #[arg(long, value_enum)]
    pub topology: Option<TopologyArg>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Stop when the best improved by less than 1 % within 0.75 x generations (the paper's rule).
    #[arg(long)]
    pub stagnation: bool,
    /// Stop after this many seconds, initialization included (the best so far is kept; not reproducible).
    #[arg(long, allow_hyphen_values = true)]
    pub time_limit: Option<f64>,
    /// Stop when the best cost is at most this.
    #[arg(long, allow_hyphen_values = true)]
    pub target: Option<f64>,
}

#[derive(Debug, clap::Args)]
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
    /// The best mesh (format by extension: .json, .off, .ele, .geojson).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// The best mesh as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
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
        let normalize: Normalize =
            self.normalize.parse().map_err(|e: String| CliError::input(format!("--normalize: {e}")))?;
        let objective = Objective::parse(&self.objective)
            .map_err(|e| CliError::input(format!("--objective: {e}")))?
            .with_normalize(normalize);
        let (mut evolve, mut archipelago) = match self.preset {
            Preset::Paper => (EvolveSpec::paper(), ArchipelagoSpec::single()),
            Preset::Default => (EvolveSpec::default(), ArchipelagoSpec::default()),
        };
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
        let mut termination = Termination::generations(self.generations.unwrap_or(100));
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
}

pub fn run(args: Args) -> Result<(), CliError> {
    let started = Instant::now();
    let spec = args.run.resolve()?;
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
    let seeded = match &args.init {
        Some(path) => vec![vec![warm_start(path, &args.points, &points)?]],
        None => Vec::new(),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::input(format!("--threads: {e}")))?;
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
    progress.finish();
    let (result, reference) = outcome.map_err(|e| {
        let path = args.resume.as_deref().unwrap_or(Path::new("--resume"));
        CliError::input(format!("{}: {e}", path.display()))
    })?;
    if let Some(saver) = saver {
        saver.finish()?;
    }
    let elapsed = started.elapsed();
    write_outputs(&args, &spec, &result, elapsed)?;
    if !args.quiet {
        eprint!("{}", summary(&spec, &result, &reference, elapsed));
    }
    match interrupts.error() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// BEST.json, the SVG, the plot and the report, as asked. An interrupted
/// run's say so ("stop": "interrupted", and in their titles).
fn write_outputs(args: &Args, spec: &RunSpec, result: &RunResult, elapsed: Duration) -> Result<(), CliError> {
    let interrupted = result.stop == StopReason::Interrupted;
    let mark = |title: String| if interrupted { format!("{title} (interrupted)") } else { title };
    let mut svg = best_svg_options(result.best.cost, spec);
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
        output::write_file(path, &plot::convergence_svg(&result.stats, &mark(spec.objective.to_string())))?;
    }
    if let Some(path) = &args.report {
        let report = report_json(args, spec, result, elapsed);
        output::write_file(path, &(serde_json::to_string_pretty(&report).unwrap_or_default() + "\n"))?;
    }
    Ok(())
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

/// The keys BEST.json adds to the mesh contract. `trivolve result` writes a
/// cluster job's best with this same function, so both files are identical.
pub(crate) fn best_mesh_extra(t: &Triangulation, cost: f64, spec: &RunSpec) -> Map<String, Value> {
    let criteria: Map<String, Value> =
        Criterion::ALL.iter().map(|c| (c.code().to_string(), json!(c.evaluate(t)))).collect();
    let mut extra = Map::new();
    extra.insert("cost".into(), json!(cost));
    extra.insert("objective".into(), json!(spec.objective.to_string()));
    extra.insert("seed".into(), json!(spec.seed));
    extra.insert("criteria".into(), Value::Object(criteria));
    extra
}

/// How the best mesh is drawn (`--svg`, `-o BEST.svg`); shared with `trivolve result`.
pub(crate) fn best_svg_options(cost: f64, spec: &RunSpec) -> SvgOptions<'static> {
    SvgOptions { title: Some(format!("{}  cost {:.6}", spec.objective, cost)), ..SvgOptions::default() }
}

fn report_json(args: &Args, spec: &RunSpec, r: &RunResult, elapsed: Duration) -> Value {
    json!({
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

fn summary(spec: &RunSpec, r: &RunResult, reference: &Triangulation, elapsed: Duration) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "objective {}  |  cost {:.6}  (Delaunay {:.6}, best initial {:.6})\n",
        spec.objective,
        r.best.cost,
        spec.problem(reference).cost(reference),
        r.initial_best.cost
    ));
    s.push_str(&format!("{:<16} {:<4} {:>16} {:>16} {:>16}\n", "criterion", "dir", "best", "delaunay", "initial"));
    for c in Criterion::ALL {
        s.push_str(&format!(
            "{:<16} {:<4} {:>16.6} {:>16.6} {:>16.6}\n",
            c.code(),
            c.direction().name(),
            c.evaluate(&r.best.tri),
            c.evaluate(reference),
            c.evaluate(&r.initial_best.tri)
        ));
    }
    s.push_str(&format!(
        "{} generations on {} island(s), stopped by {:?}, {:.3} s\n",
        r.generations,
        spec.archipelago.islands,
        r.stop,
        elapsed.as_secs_f64()
    ));
    s
}
