//! Every option of a run (`trivolve optimize`'s flags, `trivolve.optimize`'s
//! keyword arguments), the presets they override, and their resolution into
//! a validated [`RunSpec`]. With the feature `clap`, [`RunOptions`] is also
//! the CLI's flag set (clap reads the same doc comments as help), so the
//! defaults below are the ones `--help` prints; [`RunOptions::default`]
//! holds them for callers without clap.

use std::fmt;
use std::time::Duration;

use trivolve_baselines::{Seed, SeedList};
use trivolve_criteria::{Normalize, Objective};
use trivolve_evolve::{
    ArchipelagoSpec, CrossoverKind, EvolveSpec, InitKind, LocalSearch, RunSpec, Selection, Stagnation, Termination,
    Topology, VertexOrder,
};

use crate::RunError;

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

/// The most member-points (members of all islands times points) the default
/// preset holds when neither `--population` nor `--islands` is given; past it
/// [`RunOptions::resolve_for`] takes fewer islands and smaller populations
/// ([`Scaling`]). Measured: a member takes about 190 bytes per point (its
/// triangulation and its incremental cost; 100,000 uniform points, one island
/// of 4 and of 12 members: 203 and 355 MB peak), so the budget is about
/// 3.8 GB. The rule reads the number of points and the spec alone, never the
/// machine's free memory, so the same command chooses the same spec anywhere.
pub const MEMBER_POINTS_BUDGET: usize = 20_000_000;

/// The population an island keeps while [`MEMBER_POINTS_BUDGET`] removes
/// islands; below one island of it, the population shrinks instead.
pub const SCALED_POPULATION_FLOOR: usize = 10;

/// What [`RunOptions::resolve_for`] changed for a large point set: islands and
/// population, before and after. `Display` gives the line `trivolve optimize`
/// and `trivolve submit` print.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Scaling {
    /// The number of points the rule was applied to.
    pub points: usize,
    /// Islands: the preset's, and the scaled.
    pub islands: (usize, usize),
    /// Members per island: the preset's, and the scaled.
    pub population: (usize, usize),
}

impl Scaling {
    /// The rule: `islands x population x points <= MEMBER_POINTS_BUDGET`,
    /// dropping islands first (down to one) while each keeps
    /// [`SCALED_POPULATION_FLOOR`] members, then members, but never below
    /// `migrants + 1` (the archipelago's own bound). `None` when the preset
    /// fits.
    fn rule(points: usize, islands: usize, population: usize, migrants: usize) -> Option<Scaling> {
        if islands.saturating_mul(population).saturating_mul(points) <= MEMBER_POINTS_BUDGET {
            return None;
        }
        let total = MEMBER_POINTS_BUDGET / points.max(1);
        let to_islands = (total / SCALED_POPULATION_FLOOR).clamp(1, islands.max(1));
        let to_population = (total / to_islands).min(population).max(migrants + 1);
        Some(Scaling { points, islands: (islands, to_islands), population: (population, to_population) })
    }
}

impl fmt::Display for Scaling {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let islands = |k: usize| if k == 1 { "1 island".to_string() } else { format!("{k} islands") };
        write!(
            f,
            "{} points: {} of {} members instead of {} of {} (the default preset holds at most {} member-points, \
             about 190 bytes each; --islands and --population override)",
            self.points,
            islands(self.islands.1),
            self.population.1,
            islands(self.islands.0),
            self.population.0,
            MEMBER_POINTS_BUDGET,
        )
    }
}

/// From this many points, `--preset default` without `--vertex-order` numbers
/// the points along the Hilbert curve while it works ([`VertexOrder::Hilbert`]).
/// Measured on one island of the defaults (docs/scale.md, quiet machine):
/// 12 % less time per generation at 10,000 points, 13 % at 100,000, 20 % at
/// 1,000,000, and 7 % at 1,000. Below this size the gain is small and runs
/// keep the numbering of every result published before (the scoreboard, the
/// paper's tables), byte for byte.
pub const HILBERT_FROM_POINTS: usize = 10_000;

/// Above this many points, `--preset default` without `--initial` seeds
/// Delaunay alone: the greedy triangulation and the exact MWT are built
/// before any island starts, and measured on 1,000,000 uniform points (2
/// shared cores, loaded) they took 68 s and 168 s, more than a typical
/// run's whole budget (at 100,000: 4.7 s and 9.6 s). `--initial
/// delaunay,greedy,mwt` brings them back at any size.
pub const BUILT_SEEDS_MAX_POINTS: usize = 200_000;

/// The objective of the paper's Tables 4-10.
pub const PAPER_OBJECTIVE: &str = "0.33*mw + 0.33*mimas + 0.33*mamis";

/// The setting a run starts from before its flags override it (`--preset`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Preset {
    /// The paper: population 50, 100 generations, p_c 0.25, p_m 0.001, reduced
    /// crossover, roulette, no elitism, one island.
    Paper,
    /// trivolve's defaults: the paper's operators with one elite, seeded
    /// members (Delaunay, greedy, the exact MWT for mw; see --initial), the memetic operators
    /// (incremental pricing, flip descent, exact window moves) and 4 islands on a ring.
    Default,
}

/// The crossover operator, as `--crossover` names it
/// ([`CrossoverKind`](trivolve_evolve::CrossoverKind)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum CrossoverArg {
    /// The paper's: a child that cannot be completed is abandoned (its parent survives).
    Reduced,
    /// A child that cannot be completed is completed by a constrained Delaunay triangulation.
    Full,
}

/// How the members after the seeded ones are built, as `--init-kind` names it
/// ([`InitKind`](trivolve_evolve::InitKind)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum InitKindArg {
    /// The paper's random-order insertion (about a second per member at 100,000 points).
    Insertion,
    /// The Delaunay triangulation with random flips (linear time per member).
    Perturbed,
}

/// The migration topology, as `--topology` names it ([`Topology`](trivolve_evolve::Topology)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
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
    pub fn specs(self) -> (EvolveSpec, ArchipelagoSpec) {
        match self {
            Preset::Paper => (EvolveSpec::paper(), ArchipelagoSpec::single()),
            Preset::Default => (EvolveSpec::default(), ArchipelagoSpec::default()),
        }
    }
}

/// A flag's help with its default under each preset, read from the presets
/// themselves so the text cannot drift: "[default: 50]" when they agree,
/// "[default: 1; --preset paper: 0]" when they differ.
#[cfg(feature = "clap")]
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
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct RunOptions {
    /// The objective to minimize: a weighted sum or a product of criteria,
    /// with optional direction weights, regions and ";normalize=" (grammar
    /// and examples at the end of --help).
    #[cfg_attr(feature = "clap", arg(long, value_name = "EXPR", default_value = PAPER_OBJECTIVE, allow_hyphen_values = true))]
    pub objective: String,
    /// Divide each criterion by its value on the Delaunay triangulation of the
    /// points (reference) or not (none). Given, it overrides the objective's own
    /// ";normalize="; not given, the objective's own decides (default none).
    #[cfg_attr(feature = "clap", arg(long, value_enum, value_name = "MODE"))]
    pub normalize: Option<NormalizeArg>,
    /// Start from this setting; the flags below override it.
    #[cfg_attr(feature = "clap", arg(long, value_enum, default_value = "default"))]
    pub preset: Preset,
    /// Triangulations per island (`--population`); `None`: the preset's.
    #[cfg_attr(feature = "clap", arg(long, value_name = "N", help = per_preset("Triangulations per island", |e, _| e.population.to_string())))]
    pub population: Option<usize>,
    /// Generations to run, at most (--stagnation, --time-limit and --target can stop earlier).
    #[cfg_attr(feature = "clap", arg(long, value_name = "N", default_value_t = Termination::default().generations))]
    pub generations: u64,
    /// Probability of crossover per member, p_c (`--pc`); `None`: the preset's.
    #[cfg_attr(feature = "clap", arg(long, value_name = "P", help = per_preset("Probability of crossover per member", |e, _| e.p_crossover.to_string())))]
    pub pc: Option<f64>,
    /// Probability of flipping each inner edge in mutation, p_m (`--pm`); `None`: the preset's.
    #[cfg_attr(feature = "clap", arg(long, value_name = "P", help = per_preset("Probability of flipping each inner edge (mutation)", |e, _| e.p_mutation.to_string())))]
    pub pm: Option<f64>,
    /// The crossover operator (`--crossover`); `None`: the preset's.
    #[cfg_attr(feature = "clap", arg(long, value_enum, help = per_preset("The crossover operator", |e, _| crossover_name(e.crossover).to_string())))]
    pub crossover: Option<CrossoverArg>,
    /// Tournament selection of this size instead of the roulette wheel [default: roulette].
    #[cfg_attr(feature = "clap", arg(long, value_name = "K"))]
    pub tournament: Option<u32>,
    /// Members carried unchanged into the next generation (`--elitism`); `None`: the preset's.
    #[cfg_attr(feature = "clap", arg(long, value_name = "N", help = per_preset("Members carried unchanged into the next generation", |e, _| e.elitism.to_string())))]
    pub elitism: Option<usize>,
    /// How the initial members are built (after the seeded ones).
    #[cfg_attr(feature = "clap", arg(long, value_enum))]
    pub init_kind: Option<InitKindArg>,
    /// With `--init-kind perturbed`: the probability that each inner edge of Delaunay is flipped.
    #[cfg_attr(feature = "clap", arg(long))]
    pub init_p_flip: Option<f64>,
    /// Islands evolving side by side (`--islands`); `None`: the preset's.
    #[cfg_attr(feature = "clap", arg(long, value_name = "K", help = per_preset("Islands: populations evolving side by side, exchanging migrants", |_, a| a.islands.to_string())))]
    pub islands: Option<usize>,
    /// Generations between migrations, an epoch (`--migration-interval`); `None`: the preset's.
    #[cfg_attr(feature = "clap", arg(long, value_name = "GENERATIONS", help = per_preset("Generations between migrations (an epoch)", |_, a| a.migration_interval.to_string())))]
    pub migration_interval: Option<u64>,
    /// Elites each island receives per migration (`--migrants`); `None`: the preset's.
    #[cfg_attr(feature = "clap", arg(long, value_name = "N", help = per_preset("Elites each island receives per migration", |_, a| a.migrants.to_string())))]
    pub migrants: Option<usize>,
    /// Which islands send migrants to which (`--topology`); `None`: the preset's.
    #[cfg_attr(feature = "clap", arg(long, value_enum, help = per_preset("Which islands send migrants to which", |_, a| topology_name(a.topology).to_string())))]
    pub topology: Option<TopologyArg>,
    /// Seed of every random choice: the same points, options and seed give the same result.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 1))]
    pub seed: u64,
    /// Stop when the best improved by less than 1 % within 0.75 x generations (the paper's rule).
    #[cfg_attr(feature = "clap", arg(long))]
    pub stagnation: bool,
    /// Stop after this many seconds, initialization included (the best so far is kept; not reproducible).
    #[cfg_attr(feature = "clap", arg(long, value_name = "SECONDS", allow_hyphen_values = true))]
    pub time_limit: Option<f64>,
    /// Stop when the best cost is at most this.
    #[cfg_attr(feature = "clap", arg(long, value_name = "COST", allow_hyphen_values = true))]
    pub target: Option<f64>,
    /// Seeded initial members of every island, comma-separated: delaunay,
    /// greedy, mwt (the exact minimum weight triangulation, when it certifies
    /// within its work bounds; objectives that weight mw only), or none.
    /// Default: every one that applies (delaunay,greedy, and mwt when the
    /// objective weights mw); none with --preset paper. `trivolve submit`
    /// has the coordinator build them, with the same result.
    #[cfg_attr(feature = "clap", arg(long, value_name = "LIST"))]
    pub initial: Option<String>,
    /// Memetic operators: probability that a member gets flip descent and
    /// window moves in a generation (0 = only incremental pricing).
    #[cfg_attr(feature = "clap", arg(long))]
    pub local_p: Option<f64>,
    /// Memetic operators: window moves per member that gets them.
    #[cfg_attr(feature = "clap", arg(long))]
    pub windows: Option<u32>,
    /// Memetic operators: triangles per window, MIN..MAX (e.g. 6..30).
    #[cfg_attr(feature = "clap", arg(long))]
    pub window_size: Option<String>,
    /// Memetic operators: at most this many flips per flip descent.
    #[cfg_attr(feature = "clap", arg(long))]
    pub descent_flips: Option<u32>,
    /// Memetic operators: edge insertions per member at the worst triangle
    /// (objectives with an extreme criterion).
    #[cfg_attr(feature = "clap", arg(long))]
    pub edge_insertions: Option<u32>,
    /// Memetic operators: windows around one inner vertex per member that
    /// gets them (the vertex's whole fan re-chosen at once).
    #[cfg_attr(feature = "clap", arg(long))]
    pub vertex_windows: Option<u32>,
    /// Memetic operators: the largest window around an inner vertex, in triangles.
    #[cfg_attr(feature = "clap", arg(long))]
    pub vertex_window_max: Option<u32>,
    /// No memetic operators at all (the paper's GA with the preset's other settings).
    #[cfg_attr(feature = "clap", arg(long))]
    pub no_local: bool,
    /// Memetic operators: the DeWall crossover instead of partition crossover.
    #[cfg_attr(feature = "clap", arg(long))]
    pub no_partition_crossover: bool,
    /// How the run numbers the points while it works: input (as given) or hilbert (along the
    /// Hilbert curve, so that neighbours in the plane are neighbours in memory; convex hulls
    /// only). Outputs are in the input's numbering either way. Default: hilbert from 10,000
    /// points with --preset default, else input.
    #[cfg_attr(feature = "clap", arg(long, value_enum, value_name = "ORDER"))]
    pub vertex_order: Option<VertexOrderArg>,
}

/// `--vertex-order`: the numbering a run works in ([`VertexOrder`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum VertexOrderArg {
    /// The points as the input gave them (after merging duplicates).
    Input,
    /// Along the Hilbert curve over the points' bounding box.
    Hilbert,
}

#[cfg(feature = "clap")]
fn crossover_name(c: CrossoverKind) -> &'static str {
    match c {
        CrossoverKind::Reduced => "reduced",
        CrossoverKind::Full => "full",
    }
}

#[cfg(feature = "clap")]
fn topology_name(t: Topology) -> &'static str {
    match t {
        Topology::Ring => "ring",
        Topology::Full => "full",
        Topology::Random => "random",
    }
}

/// `--normalize`: given or not. Not given, the expression's own
/// `;normalize=` decides (none when it has none).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum NormalizeArg {
    /// Raw criterion values, as in the paper.
    None,
    /// Divide each criterion by its value on the Delaunay triangulation of the same points.
    Reference,
}

impl From<NormalizeArg> for Normalize {
    fn from(n: NormalizeArg) -> Normalize {
        match n {
            NormalizeArg::None => Normalize::None,
            NormalizeArg::Reference => Normalize::Reference,
        }
    }
}

/// The objective a command works with: `text` parsed, its own `;normalize=`
/// honoured unless `--normalize` was given, which then wins.
pub fn objective(text: &str, normalize: Option<NormalizeArg>) -> Result<Objective, RunError> {
    let o = Objective::parse(text).map_err(|e| RunError::option("--objective", e.to_string()))?;
    Ok(match normalize {
        Some(n) => o.with_normalize(n.into()),
        None => o,
    })
}

/// The spellings of a choice option's values (as clap spells the variants),
/// for callers without clap: [`Choice::from_name`] reads one.
pub trait Choice: Sized + Copy + 'static {
    /// The option's flag, for errors (`--preset`).
    const OPTION: &'static str;
    /// Every value with its spelling.
    const NAMES: &'static [(&'static str, Self)];

    /// The value spelt `name`, or the error naming the valid spellings.
    fn from_name(name: &str) -> Result<Self, RunError> {
        Self::NAMES.iter().find(|(n, _)| *n == name).map(|&(_, v)| v).ok_or_else(|| {
            let valid: Vec<&str> = Self::NAMES.iter().map(|(n, _)| *n).collect();
            RunError::option(Self::OPTION, format!("expected one of {}, got '{name}'", valid.join(", ")))
        })
    }
}

impl Choice for Preset {
    const OPTION: &'static str = "--preset";
    const NAMES: &'static [(&'static str, Self)] = &[("paper", Preset::Paper), ("default", Preset::Default)];
}

impl Choice for CrossoverArg {
    const OPTION: &'static str = "--crossover";
    const NAMES: &'static [(&'static str, Self)] = &[("reduced", CrossoverArg::Reduced), ("full", CrossoverArg::Full)];
}

impl Choice for InitKindArg {
    const OPTION: &'static str = "--init-kind";
    const NAMES: &'static [(&'static str, Self)] =
        &[("insertion", InitKindArg::Insertion), ("perturbed", InitKindArg::Perturbed)];
}

impl Choice for TopologyArg {
    const OPTION: &'static str = "--topology";
    const NAMES: &'static [(&'static str, Self)] =
        &[("ring", TopologyArg::Ring), ("full", TopologyArg::Full), ("random", TopologyArg::Random)];
}

impl Choice for VertexOrderArg {
    const OPTION: &'static str = "--vertex-order";
    const NAMES: &'static [(&'static str, Self)] =
        &[("input", VertexOrderArg::Input), ("hilbert", VertexOrderArg::Hilbert)];
}

impl Choice for NormalizeArg {
    const OPTION: &'static str = "--normalize";
    const NAMES: &'static [(&'static str, Self)] =
        &[("none", NormalizeArg::None), ("reference", NormalizeArg::Reference)];
}

impl Default for RunOptions {
    /// The flags' defaults: the paper's objective, `--preset default`,
    /// `--generations 100`, `--seed 1`, nothing else given.
    fn default() -> Self {
        RunOptions {
            objective: PAPER_OBJECTIVE.to_string(),
            normalize: None,
            preset: Preset::Default,
            population: None,
            generations: Termination::default().generations,
            pc: None,
            pm: None,
            crossover: None,
            tournament: None,
            elitism: None,
            init_kind: None,
            init_p_flip: None,
            islands: None,
            migration_interval: None,
            migrants: None,
            topology: None,
            seed: 1,
            stagnation: false,
            time_limit: None,
            target: None,
            initial: None,
            local_p: None,
            windows: None,
            window_size: None,
            descent_flips: None,
            edge_insertions: None,
            vertex_windows: None,
            vertex_window_max: None,
            no_local: false,
            no_partition_crossover: false,
            vertex_order: None,
        }
    }
}

impl RunOptions {
    /// [`RunOptions::resolve`] for a set of `points` points: the default
    /// preset's initial members follow [`PERTURBED_FROM_POINTS`] unless
    /// `--init-kind` or `--init-p-flip` says otherwise. `submit` resolves
    /// the same way, so a cluster job stays identical to the local run.
    ///
    /// A large set also gets fewer islands and members when neither
    /// `--islands` nor `--population` is given ([`RunOptions::scaling_for`]),
    /// and Delaunay alone as its seeded member when `--initial` is not given
    /// ([`RunOptions::initial_for`]).
    pub fn resolve_for(&self, points: usize) -> Result<RunSpec, RunError> {
        let mut spec = self.resolve()?;
        let chosen = self.init_kind.is_some() || self.init_p_flip.is_some();
        if self.preset == Preset::Default && !chosen && points >= PERTURBED_FROM_POINTS {
            spec.evolve.init = InitKind::PerturbedDelaunay { p_flip: DEFAULT_P_FLIP };
        }
        if let Some(s) = self.scaling(&spec, points) {
            spec.archipelago.islands = s.islands.1;
            spec.evolve.population = s.population.1;
        }
        if self.vertex_order.is_none() && self.preset == Preset::Default && points >= HILBERT_FROM_POINTS {
            spec.vertex_order = VertexOrder::Hilbert;
        }
        Ok(spec)
    }

    /// What [`RunOptions::resolve_for`] changes in islands and population for
    /// `points` points ([`MEMBER_POINTS_BUDGET`]): `None` when nothing (the
    /// paper preset, `--islands` or `--population` given, or a set that fits).
    pub fn scaling_for(&self, points: usize) -> Result<Option<Scaling>, RunError> {
        Ok(self.scaling(&self.resolve()?, points))
    }

    fn scaling(&self, spec: &RunSpec, points: usize) -> Option<Scaling> {
        if self.preset != Preset::Default || self.islands.is_some() || self.population.is_some() {
            return None;
        }
        Scaling::rule(points, spec.archipelago.islands, spec.evolve.population, spec.archipelago.migrants)
    }

    /// Resolves preset and overrides, validating every value.
    pub fn resolve(&self) -> Result<RunSpec, RunError> {
        let objective = objective(&self.objective, self.normalize)?;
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
            let bad = || RunError::option("--window-size", format!("expected MIN..MAX (e.g. 6..30), got '{text}'"));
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
                return Err(RunError::option("--init-p-flip", "only with --init-kind perturbed"));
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
                return Err(RunError::option("--time-limit", format!("must be a positive number of seconds, got {s}")));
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
        evolve.validate().map_err(|e| RunError::option(flag(e.field), e.reason))?;
        archipelago.validate(evolve.population).map_err(|e| RunError::option(flag(e.field), e.reason))?;
        termination.validate().map_err(|e| RunError::option(flag(e.field), e.reason))?;
        let vertex_order = match self.vertex_order {
            Some(VertexOrderArg::Hilbert) => VertexOrder::Hilbert,
            Some(VertexOrderArg::Input) | None => VertexOrder::Input,
        };
        Ok(RunSpec { objective, evolve, archipelago, termination, seed: self.seed, vertex_order })
    }

    /// The seeded initial members: `--initial`, else every member that
    /// applies to the objective ([`SeedList::all_for`]; none for `--preset
    /// paper`). `mwt` for an objective without `mw` is bad input.
    /// `trivolve submit` sends the same list in the job spec.
    pub fn initial(&self, objective: &Objective) -> Result<SeedList, RunError> {
        match (&self.initial, self.preset) {
            (Some(text), _) => {
                SeedList::parse(text, objective).map_err(|e| RunError::option("--initial", e.to_string()))
            }
            (None, Preset::Paper) => Ok(SeedList::none()),
            (None, Preset::Default) => Ok(SeedList::all_for(objective)),
        }
    }

    /// [`RunOptions::initial`] for a set of `points` points: without
    /// `--initial`, the default preset seeds Delaunay alone above
    /// [`BUILT_SEEDS_MAX_POINTS`].
    pub fn initial_for(&self, objective: &Objective, points: usize) -> Result<SeedList, RunError> {
        if self.initial.is_none() && self.preset == Preset::Default && points > BUILT_SEEDS_MAX_POINTS {
            return Ok(SeedList::delaunay());
        }
        self.initial(objective)
    }
}

#[cfg(test)]
mod tests {
    use trivolve_geom::PointSet;

    use super::*;
    use crate::seeded_members;

    fn options(objective: &str) -> RunOptions {
        RunOptions { objective: objective.into(), ..RunOptions::default() }
    }

    fn initial(o: RunOptions) -> String {
        o.initial(&o.resolve().unwrap().objective).unwrap().to_string()
    }

    #[test]
    fn the_default_options_are_the_default_preset_for_100_generations() {
        let spec = RunOptions::default().resolve().unwrap();
        let (evolve, archipelago) = Preset::Default.specs();
        assert_eq!(spec.objective, Objective::parse(PAPER_OBJECTIVE).unwrap());
        assert_eq!((spec.archipelago, spec.termination.generations, spec.seed), (archipelago, 100, 1));
        assert_eq!(spec.evolve, EvolveSpec { seed_delaunay: true, ..evolve });
    }

    #[test]
    fn initial_members_default_to_all_that_apply_and_to_none_in_the_paper_preset() {
        let with = |objective: &str, preset: Preset, list: Option<&str>| RunOptions {
            preset,
            initial: list.map(str::to_string),
            ..options(objective)
        };
        assert_eq!(initial(with("mw", Preset::Default, None)), "delaunay,greedy,mwt");
        assert_eq!(initial(with("0.5*mamis + 0.5*msr", Preset::Default, None)), "delaunay,greedy");
        assert_eq!(initial(with("mw", Preset::Default, Some("delaunay"))), "delaunay");
        assert_eq!(initial(with("mw", Preset::Default, Some("mwt,greedy"))), "mwt,greedy");
        assert_eq!(initial(with("mw", Preset::Paper, None)), "none");
        assert_eq!(initial(with("mw", Preset::Paper, Some("greedy"))), "greedy");
        assert_eq!(initial(with(PAPER_OBJECTIVE, Preset::Default, Some("none"))), "none");
    }

    #[test]
    fn the_delaunay_member_is_the_specs_seed_delaunay() {
        for (preset, list, seeded) in [
            (Preset::Default, Some("delaunay"), true),
            (Preset::Default, Some("greedy,mwt"), false),
            (Preset::Default, Some("none"), false),
            (Preset::Default, None, true),
            (Preset::Paper, None, false),
        ] {
            let o = RunOptions { preset, initial: list.map(str::to_string), ..RunOptions::default() };
            assert_eq!(o.resolve().unwrap().evolve.seed_delaunay, seeded, "{preset:?} {list:?}");
        }
    }

    #[test]
    fn refused_options_name_the_flag_and_the_keyword() {
        let e = RunOptions { initial: Some("mwt".into()), ..options("mamis") }.resolve().unwrap_err();
        assert!(e.to_string().starts_with("--initial: mwt needs") && !e.to_string().contains('\n'), "{e}");
        let e = RunOptions { time_limit: Some(-1.0), ..RunOptions::default() }.resolve().unwrap_err();
        assert_eq!(e.to_string(), "--time-limit: must be a positive number of seconds, got -1");
        assert_eq!(e.keyword_message(), "time_limit: must be a positive number of seconds, got -1");
        let e = RunOptions { pc: Some(1.5), ..RunOptions::default() }.resolve().unwrap_err();
        assert!(e.to_string().starts_with("--pc: ") && e.keyword_message().starts_with("pc: "), "{e}");
        let e = options("mamiss").resolve().unwrap_err();
        assert!(e.keyword_message().starts_with("objective: unknown criterion 'mamiss'"), "{e}");
        let e = RunOptions { window_size: Some("6-30".into()), ..RunOptions::default() }.resolve().unwrap_err();
        assert_eq!(e.keyword_message(), "window_size: expected MIN..MAX (e.g. 6..30), got '6-30'");
    }

    #[test]
    fn choices_read_their_spellings_and_name_the_valid_ones() {
        assert_eq!(Preset::from_name("paper"), Ok(Preset::Paper));
        assert_eq!(TopologyArg::from_name("random"), Ok(TopologyArg::Random));
        let e = Preset::from_name("papr").unwrap_err();
        assert_eq!(e.to_string(), "--preset: expected one of paper, default, got 'papr'");
    }

    #[test]
    fn large_point_sets_get_perturbed_members_unless_the_kind_is_chosen() {
        let o = RunOptions::default();
        assert_eq!(o.resolve_for(PERTURBED_FROM_POINTS - 1).unwrap().evolve.init, InitKind::RandomInsertion);
        let perturbed = InitKind::PerturbedDelaunay { p_flip: DEFAULT_P_FLIP };
        assert_eq!(o.resolve_for(PERTURBED_FROM_POINTS).unwrap().evolve.init, perturbed);
        let chosen = RunOptions { init_kind: Some(InitKindArg::Insertion), ..RunOptions::default() };
        assert_eq!(chosen.resolve_for(PERTURBED_FROM_POINTS).unwrap().evolve.init, InitKind::RandomInsertion);
        let paper = RunOptions { preset: Preset::Paper, ..RunOptions::default() };
        assert_eq!(paper.resolve_for(PERTURBED_FROM_POINTS).unwrap().evolve.init, InitKind::RandomInsertion);
    }

    #[test]
    fn large_sets_get_fewer_islands_and_members_by_a_rule_of_the_count_alone() {
        let o = RunOptions::default();
        // 4 islands of 50 fit up to 100,000 points.
        assert_eq!(o.scaling_for(100_000).unwrap(), None);
        assert_eq!(o.resolve_for(100_000).unwrap().evolve.population, 50);
        let s = o.scaling_for(1_000_000).unwrap().unwrap();
        assert_eq!((s.islands, s.population), ((4, 2), (50, 10)));
        let spec = o.resolve_for(1_000_000).unwrap();
        assert_eq!((spec.archipelago.islands, spec.evolve.population), (2, 10));
        assert!(spec.archipelago.islands * spec.evolve.population * 1_000_000 <= MEMBER_POINTS_BUDGET);
        assert_eq!(
            s.to_string(),
            "1000000 points: 2 islands of 10 members instead of 4 islands of 50 (the default preset holds at most \
             20000000 member-points, about 190 bytes each; --islands and --population override)"
        );
        // Islands go first while each keeps its floor, then members.
        let s = o.scaling_for(200_000).unwrap().unwrap();
        assert_eq!((s.islands.1, s.population.1), (4, 25));
        let s = o.scaling_for(5_000_000).unwrap().unwrap();
        assert_eq!((s.islands.1, s.population.1), (1, 4));
        // Never below the migrants + 1 the archipelago needs, and the spec stays valid.
        let s = o.scaling_for(100_000_000).unwrap().unwrap();
        assert_eq!((s.islands.1, s.population.1), (1, ArchipelagoSpec::default().migrants + 1));
        let spec = o.resolve_for(100_000_000).unwrap();
        spec.archipelago.validate(spec.evolve.population).unwrap();
        // Explicit flags and the paper preset are left as they are.
        let given = RunOptions { population: Some(50), ..RunOptions::default() };
        assert_eq!(given.scaling_for(1_000_000).unwrap(), None);
        assert_eq!(given.resolve_for(1_000_000).unwrap().archipelago.islands, 4);
        let given = RunOptions { islands: Some(3), ..RunOptions::default() };
        assert_eq!(given.resolve_for(1_000_000).unwrap().evolve.population, 50);
        let paper = RunOptions { preset: Preset::Paper, ..RunOptions::default() };
        assert_eq!(paper.scaling_for(1_000_000).unwrap(), None);
        assert_eq!(paper.resolve_for(1_000_000).unwrap().evolve.population, EvolveSpec::paper().population);
    }

    #[test]
    fn large_sets_seed_delaunay_alone_unless_initial_is_given() {
        let o = options("mw");
        let objective = o.resolve().unwrap().objective;
        assert_eq!(o.initial_for(&objective, BUILT_SEEDS_MAX_POINTS).unwrap().to_string(), "delaunay,greedy,mwt");
        assert_eq!(o.initial_for(&objective, BUILT_SEEDS_MAX_POINTS + 1).unwrap().to_string(), "delaunay");
        let given = RunOptions { initial: Some("greedy,mwt".into()), ..options("mw") };
        assert_eq!(given.initial_for(&objective, 1_000_000).unwrap().to_string(), "greedy,mwt");
        let paper = RunOptions { preset: Preset::Paper, ..options("mw") };
        assert_eq!(paper.initial_for(&objective, 1_000_000).unwrap().to_string(), "none");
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
