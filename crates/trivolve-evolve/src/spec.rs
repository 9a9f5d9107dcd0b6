//! What an island does: the genetic operators' parameters and the rules that
//! end a run. Plain data (serde), validated once, carried unchanged to every
//! island, local or remote.

use std::time::Duration;

use serde::{Deserialize, Serialize};
use trivolve_geom::FlipPolicy;

/// How children are completed when the DeWall crossover leaves gaps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CrossoverKind {
    /// The paper's choice: an incomplete child is abandoned (its parent survives).
    #[default]
    Reduced,
    /// An incomplete child is completed: the accepted edges become constraints
    /// of a constrained Delaunay triangulation (crate `spade`).
    Full,
}

/// How parents are chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Selection {
    /// The paper's roulette wheel, `population` spins (see [`crate::selection`]
    /// for the cost-to-weight transform).
    #[default]
    Roulette,
    /// Beyond the paper: the best of `k` members drawn uniformly, `population` times.
    Tournament(u32),
}

/// How the members of the initial population that are not seeded are built.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitKind {
    /// The paper's: a random triangulation of the hull, then the points
    /// inserted in random order (with [`EvolveSpec::init_flips`]). About a
    /// second per member at 100,000 points.
    #[default]
    RandomInsertion,
    /// Beyond the paper: the Delaunay triangulation (built once per island)
    /// with each inner edge flipped with probability `p_flip` by the
    /// mutation operator, in linear time; members start near Delaunay, so a
    /// large set gets a complete population in a fraction of the random
    /// insertion's time. `trivolve optimize --preset default` uses it (p_flip
    /// 0.05) from 5,000 points on, where it was measured to reach the same
    /// best as random insertion with a population built about 5x sooner.
    PerturbedDelaunay {
        /// Probability that each inner edge of the Delaunay triangulation is flipped (in `[0, 1]`).
        p_flip: f64,
    },
}

/// The operators of one island.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvolveSpec {
    /// Members per generation (the paper's pop_size).
    pub population: usize,
    /// Probability that a member is chosen for crossover (p_c).
    pub p_crossover: f64,
    /// Probability that an inner edge is flipped by mutation (p_m).
    pub p_mutation: f64,
    /// How two parents make children (the paper's DeWall crossover, full or reduced).
    pub crossover: CrossoverKind,
    /// How parents are chosen.
    pub selection: Selection,
    /// The best members of a generation carried unchanged into the next
    /// (replacing the worst children); 0 in the paper.
    pub elitism: usize,
    /// How the initial members are built (absent in old specs: random insertion).
    #[serde(default)]
    pub init: InitKind,
    /// Flips during the initial random insertion.
    pub init_flips: FlipPolicy,
    /// Make member 0 of the initial population the Delaunay triangulation, so
    /// the result is never worse than it.
    pub seed_delaunay: bool,
    /// Validate every individual of every generation (slow; a test mode).
    pub validate_individuals: bool,
    /// Local search on the members (beyond the paper; [`LocalSearch::off`]
    /// in [`EvolveSpec::paper`], and when absent from a serialized spec).
    #[serde(default = "LocalSearch::off")]
    pub local: LocalSearch,
}

/// The memetic operators: incremental pricing, flip descent and exact window
/// moves (crate `trivolve-local`), applied to each member from its own seeded
/// generator. They need a problem with an incremental path
/// ([`crate::Problem::evaluator`]); with any other problem they are off.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LocalSearch {
    /// Price mutation flips by their cost change (no full evaluation of a
    /// mutation-only member); implied by every operator below.
    pub incremental: bool,
    /// Probability that a member gets the local operators in a generation.
    pub p_local: f64,
    /// At most this many flips per flip descent.
    pub descent_flips: u32,
    /// Window moves per member that gets the local operators.
    pub windows: u32,
    /// The window's number of triangles is drawn from `window_min..=window_max`.
    pub window_min: u32,
    /// The upper end of that range (`>= window_min`).
    pub window_max: u32,
    /// Crossover by regions (the parents' shared edges cut the hull; each
    /// region from the parent that is better there) for objectives that
    /// decompose; the DeWall crossover for the others and when the parents
    /// do not differ usefully.
    pub partition_crossover: bool,
    /// Edge insertions per member that gets the local operators, rooted at
    /// the worst triangle of the objective's first extreme term (none
    /// without one); stops at the first that does not improve.
    pub edge_insertions: u32,
    /// Windows around one inner vertex per member that gets the local
    /// operators (its whole fan of edges re-chosen at once; sum objectives
    /// and surrogates), of `window_min..=vertex_window_max` triangles.
    pub vertex_windows: u32,
    /// The largest window around an inner vertex (at most 200).
    pub vertex_window_max: u32,
}

impl LocalSearch {
    /// No local search: the paper's operators alone.
    pub fn off() -> Self {
        LocalSearch {
            incremental: false,
            p_local: 0.0,
            descent_flips: 0,
            windows: 0,
            window_min: 6,
            window_max: 6,
            partition_crossover: false,
            edge_insertions: 0,
            vertex_windows: 0,
            vertex_window_max: 6,
        }
    }

    /// Whether any memetic operator runs (incremental pricing included).
    pub fn active(&self) -> bool {
        self.incremental || self.operators_active()
    }

    /// Whether an operator beyond incremental pricing runs.
    pub fn operators_active(&self) -> bool {
        self.partition_crossover
            || (self.p_local > 0.0
                && (self.descent_flips > 0 || self.windows > 0 || self.edge_insertions > 0 || self.vertex_windows > 0))
    }

    /// Checks that `p_local` is a probability and that `2 <= window_min <= window_max <= 200` (and
    /// `vertex_window_max` likewise, when vertex windows run); the error names the field.
    pub fn validate(&self) -> Result<(), SpecError> {
        if !(0.0..=1.0).contains(&self.p_local) {
            return Err(SpecError::new(
                "local.p_local",
                format!("must be a probability in [0, 1], got {}", self.p_local),
            ));
        }
        if self.window_min < 2 || self.window_max < self.window_min || self.window_max > 200 {
            return Err(SpecError::new(
                "local.window_min",
                format!(
                    "window sizes must satisfy 2 <= window_min <= window_max <= 200, got {}..={}",
                    self.window_min, self.window_max
                ),
            ));
        }
        if self.vertex_windows > 0 && (self.vertex_window_max < self.window_min || self.vertex_window_max > 200) {
            return Err(SpecError::new(
                "local.vertex_window_max",
                format!(
                    "must satisfy window_min ({}) <= vertex_window_max <= 200, got {}",
                    self.window_min, self.vertex_window_max
                ),
            ));
        }
        Ok(())
    }
}

impl Default for LocalSearch {
    /// trivolve's memetic defaults, from a sweep on uniform and circle sets of
    /// N = 200 and 1,000 under `mw` and `0.33*mw + 0.33*mimas + 0.33*mamis`
    /// (8 windows of 6..30 triangles per member, every member, partition
    /// crossover: the lowest `mw` gap to the exact MWT at equal wall time).
    fn default() -> Self {
        LocalSearch {
            incremental: true,
            p_local: 1.0,
            descent_flips: 100_000,
            windows: 8,
            window_min: 6,
            window_max: 30,
            partition_crossover: true,
            edge_insertions: 4,
            vertex_windows: 1,
            vertex_window_max: 60,
        }
    }
}

impl EvolveSpec {
    /// The paper's setting: 50 members, p_c 0.25, p_m 0.001, reduced DeWall
    /// crossover, roulette, no elitism, initial population by random insertion
    /// with local (Delaunay) flips, nothing seeded. Mutations are priced by
    /// their flips' cost changes (`local.incremental`), which changes how a
    /// cost is computed (to 1e-9 relative), not what the algorithm does.
    pub fn paper() -> Self {
        EvolveSpec {
            population: 50,
            p_crossover: 0.25,
            p_mutation: 0.001,
            crossover: CrossoverKind::Reduced,
            selection: Selection::Roulette,
            elitism: 0,
            init: InitKind::RandomInsertion,
            init_flips: FlipPolicy::Delaunay,
            seed_delaunay: false,
            validate_individuals: false,
            local: LocalSearch { incremental: true, ..LocalSearch::off() },
        }
    }

    /// Checks every field; the error names the field and the bad value.
    pub fn validate(&self) -> Result<(), SpecError> {
        if self.population < 2 {
            return Err(SpecError::new("population", format!("must be at least 2, got {}", self.population)));
        }
        for (field, p) in [("p_crossover", self.p_crossover), ("p_mutation", self.p_mutation)] {
            if !(0.0..=1.0).contains(&p) {
                return Err(SpecError::new(field, format!("must be a probability in [0, 1], got {p}")));
            }
        }
        if self.elitism >= self.population {
            return Err(SpecError::new(
                "elitism",
                format!("must be smaller than the population ({}), got {}", self.population, self.elitism),
            ));
        }
        if let InitKind::PerturbedDelaunay { p_flip } = self.init {
            if !(0.0..=1.0).contains(&p_flip) {
                return Err(SpecError::new("init", format!("p_flip must be a probability in [0, 1], got {p_flip}")));
            }
        }
        if let Selection::Tournament(k) = self.selection {
            if k == 0 || k as usize > self.population {
                return Err(SpecError::new(
                    "selection",
                    format!("tournament size must be in 1..={}, got {k}", self.population),
                ));
            }
        }
        self.local.validate()
    }
}

impl Default for EvolveSpec {
    /// trivolve's defaults: the paper's operators plus one elite, a
    /// Delaunay-seeded member (never worse than Delaunay, never losing the
    /// best) and the memetic operators ([`LocalSearch::default`]).
    fn default() -> Self {
        EvolveSpec { elitism: 1, seed_delaunay: true, local: LocalSearch::default(), ..EvolveSpec::paper() }
    }
}

/// The paper's stagnation rule: stop when the best improved by less than
/// `min_improvement` (relative) within the last `window` x generations.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Stagnation {
    /// The fraction of [`Termination::generations`] to look back over, in `(0, 1]` (at least one
    /// generation).
    pub window: f64,
    /// The smallest improvement of the best cost over that window, relative to the cost at its
    /// start (a fraction, `>= 0`), that keeps the run going.
    pub min_improvement: f64,
}

impl Default for Stagnation {
    fn default() -> Self {
        Stagnation { window: 0.75, min_improvement: 0.01 }
    }
}

/// When a run ends: whichever rule fires first. Rules other than the
/// generation count are checked at epoch boundaries (every generation when
/// there is one island), so a run is reproducible for a given spec; a wall-time
/// limit, by nature, is not.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Termination {
    /// The largest number of generations (at least 1).
    pub generations: u64,
    /// The stagnation rule, if any.
    pub stagnation: Option<Stagnation>,
    /// A wall-time limit, if any; checked at epoch boundaries, and the only rule whose outcome is
    /// not reproducible.
    pub time_limit: Option<Duration>,
    /// Stop as soon as the best cost is at most this.
    pub target: Option<f64>,
}

impl Termination {
    /// Termination after `generations` generations and no other rule.
    pub fn generations(generations: u64) -> Self {
        Termination { generations, stagnation: None, time_limit: None, target: None }
    }

    /// Checks `generations >= 1`, a stagnation window in `(0, 1]` with a finite non-negative
    /// improvement, and a finite target; the error names the field.
    pub fn validate(&self) -> Result<(), SpecError> {
        if self.generations == 0 {
            return Err(SpecError::new("generations", "must be at least 1, got 0".into()));
        }
        if let Some(s) = self.stagnation {
            if !(s.window > 0.0 && s.window <= 1.0) {
                return Err(SpecError::new("stagnation.window", format!("must be in (0, 1], got {}", s.window)));
            }
            if !(s.min_improvement >= 0.0 && s.min_improvement.is_finite()) {
                return Err(SpecError::new(
                    "stagnation.min_improvement",
                    format!("must be a finite non-negative fraction, got {}", s.min_improvement),
                ));
            }
        }
        if let Some(t) = self.target {
            if !t.is_finite() {
                return Err(SpecError::new("target", format!("must be finite, got {t}")));
            }
        }
        Ok(())
    }
}

impl Default for Termination {
    fn default() -> Self {
        Termination::generations(100)
    }
}

/// A spec field that is out of range.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct SpecError {
    /// The field's name, as in a serialized spec (`stagnation.window`).
    pub field: &'static str,
    /// What is wrong with its value.
    pub reason: String,
}

impl SpecError {
    /// The error for `field`, with `reason` saying what is wrong.
    pub fn new(field: &'static str, reason: String) -> Self {
        SpecError { field, reason }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_fields_are_named() {
        let mut s = EvolveSpec::paper();
        s.population = 0;
        assert_eq!(s.validate().unwrap_err().field, "population");
        let mut s = EvolveSpec::paper();
        s.p_mutation = 1.5;
        assert_eq!(s.validate().unwrap_err().field, "p_mutation");
        let mut s = EvolveSpec::paper();
        s.p_crossover = f64::NAN;
        assert_eq!(s.validate().unwrap_err().field, "p_crossover");
        assert_eq!(Termination::generations(0).validate().unwrap_err().field, "generations");
        EvolveSpec::paper().validate().unwrap();
        EvolveSpec::default().validate().unwrap();
    }
}
