//! `trivolve optimize`: the paper's genetic optimization on one machine.
//!
//! Islands run on this machine's cores (rayon); the result depends only on
//! the points, the objective, the options and the seed, never on `--threads`.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use clap::ValueEnum;
use serde_json::{json, Map, Value};
use trivolve_criteria::{Criterion, Normalize, Objective};
use trivolve_evolve::{
    optimize, ArchipelagoSpec, CrossoverKind, EvolveSpec, LocalSearch, RunResult, RunSpec, Selection, Stagnation,
    Termination, Topology,
};
use trivolve_geom::svg::SvgOptions;
use trivolve_geom::Triangulation;

use crate::{input, output, plot, CliError};

/// The objective of the paper's Tables 4-10.
pub const PAPER_OBJECTIVE: &str = "0.33*mw + 0.33*mimas + 0.33*mamis";

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Preset {
    /// The paper: population 50, 100 generations, p_c 0.25, p_m 0.001, reduced
    /// crossover, roulette, no elitism, one island.
    Paper,
    /// trivolve's defaults: the paper's operators with one elite, a
    /// Delaunay-seeded member, the memetic operators (incremental pricing,
    /// flip descent, exact window moves) and 4 islands on a ring.
    Default,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum CrossoverArg {
    Reduced,
    Full,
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
    /// Stop after this many seconds (checked between epochs; not reproducible).
    #[arg(long, allow_hyphen_values = true)]
    pub time_limit: Option<f64>,
    /// Stop when the best cost is at most this.
    #[arg(long, allow_hyphen_values = true)]
    pub target: Option<f64>,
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
    /// No memetic operators at all (the paper's GA with the preset's other settings).
    #[arg(long)]
    pub no_local: bool,
    /// Memetic operators: the DeWall crossover instead of partition crossover.
    #[arg(long)]
    pub no_partition_crossover: bool,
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
}

impl RunOptions {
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
        {
            // Asking for a memetic operator turns the incremental path on.
            evolve.local.incremental = true;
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
            "local.p_local" => "--local-p".to_string(),
            "local.window_min" => "--window-size".to_string(),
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
    let spec = args.run.resolve()?;
    let points = input::read_point_set(&args.points, args.strict, args.quiet)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .map_err(|e| CliError::input(format!("--threads: {e}")))?;
    let started = Instant::now();
    let bar = crate::progress::bar(spec.termination.generations, args.quiet);
    let (result, reference) = pool.install(|| {
        optimize(&points, &spec, |p| {
            bar.set_position(p.generation);
            bar.set_message(format!("best {:.6}", p.best_cost));
        })
    });
    bar.finish_and_clear();
    let elapsed = started.elapsed();
    let svg = best_svg_options(result.best.cost, &spec);
    if let Some(path) = &args.output {
        output::write_mesh(path, &result.best.tri, best_mesh_extra(&result.best.tri, result.best.cost, &spec), &svg)?;
    }
    if let Some(path) = &args.svg {
        output::write_file(path, &trivolve_geom::svg::render(&result.best.tri, &svg))?;
    }
    if let Some(path) = &args.plot {
        output::write_file(path, &plot::convergence_svg(&result.stats, &spec.objective.to_string()))?;
    }
    if let Some(path) = &args.report {
        let report = report_json(&args, &spec, &result, elapsed);
        output::write_file(path, &(serde_json::to_string_pretty(&report).unwrap_or_default() + "\n"))?;
    }
    if !args.quiet {
        eprint!("{}", summary(&spec, &result, &reference, elapsed));
    }
    Ok(())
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
