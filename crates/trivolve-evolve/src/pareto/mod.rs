//! Multi-objective optimization: a Pareto front of triangulations instead of
//! one best, by an island model in the NSGA-II family (Deb et al. 2002: fast
//! non-dominated sorting, crowding distance, crowded tournaments, survival of
//! the best half of parents and children; [`Selection::Hypervolume`] truncates
//! the last front by exclusive hypervolume contributions instead, as SMS-EMOA
//! does).
//!
//! - [`Criteria`]: 2 to 4 criterion terms (each a term of the objective
//!   grammar: a criterion with its direction weights and regions), each
//!   normalized by its value on the Delaunay triangulation and oriented for
//!   minimization (a max-criterion enters as `-f / |f_Delaunay|`).
//! - [`ParetoIsland`]: one population under the single-objective island's
//!   operators (DeWall crossover, flip mutation, the memetic local search on
//!   a random weighting of the normalized criteria per member).
//! - [`optimize_pareto`]: islands on rayon's threads, migration of
//!   non-dominated members at epoch boundaries (the same [`Topology`](crate::Topology) as the
//!   single-objective archipelago), the front of all islands at the end.
//! - [`sort`] and [`hypervolume`]: the indicator machinery.
//!
//! Pure and deterministic like the rest of the crate: the result depends on
//! the points, the criteria, the spec and the seed only, never on the number
//! of threads; no I/O, no clocks. The partition crossover of the
//! single-objective island is not used (it needs one scalar cost to tell
//! which parent is better in a region).

pub mod epoch;
pub mod hypervolume;
mod island;
pub mod sort;

use std::sync::Arc;

use rayon::prelude::*;
use trivolve_criteria::{Combine, Evaluator, Normalize, Objective, ObjectiveError, Term};
use trivolve_geom::{PointSet, Triangulation};

pub use epoch::{final_front, immigrants_of, ParetoCheckpoint, ParetoEpoch, ParetoEpochDriver, ParetoEpochOutcome};
pub use island::{ParetoGenerationStats, ParetoIsland};
pub use sort::Selection;

use crate::{ArchipelagoSpec, EvolveSpec, Region, SpecError, StopFlag, StopReason};

/// The fewest and the most criteria of a front.
pub const CRITERIA_RANGE: std::ops::RangeInclusive<usize> = 2..=4;

/// Why a list of terms is not a set of Pareto criteria.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParetoError {
    /// Fewer than 2 or more than 4 criteria.
    #[error("a Pareto front needs 2 to 4 criteria, got {0}")]
    Count(usize),
    /// A criterion was given twice (the same term, regions and weights included).
    #[error("criterion '{0}' is given twice")]
    Duplicate(String),
    /// A term with a weight other than 1 (a weight means nothing on its own axis).
    #[error("criterion '{0}' has a weight; Pareto criteria take none (each is its own axis)")]
    Weighted(String),
    /// The terms do not make an objective (bad region or direction weight).
    #[error(transparent)]
    Objective(#[from] ObjectiveError),
}

/// Whether `points` carry what every one of `terms` measures: an error
/// naming the first terrain criterion when they have no heights, or the
/// first interpolation-error one when they have no check points
/// ([`Objective::check_points`]; its `term` is the criterion's index).
pub fn check_measurable(terms: &[Term], points: &PointSet) -> Result<(), ObjectiveError> {
    Objective::new(Combine::Sum, terms.to_vec(), Normalize::None)?.check_points(points)
}

/// Checks a list of criteria without preparing it: 2 to 4 terms, none
/// weighted, none twice (what [`Criteria::new`] refuses besides a bad term).
pub fn check_terms(terms: &[Term]) -> Result<(), ParetoError> {
    if !CRITERIA_RANGE.contains(&terms.len()) {
        return Err(ParetoError::Count(terms.len()));
    }
    for (i, t) in terms.iter().enumerate() {
        if t.weight != 1.0 {
            return Err(ParetoError::Weighted(t.to_string()));
        }
        if terms[..i].contains(t) {
            return Err(ParetoError::Duplicate(t.to_string()));
        }
    }
    Ok(())
}

/// The criteria of a front, prepared for one point set: each term's raw
/// value and its normalized value oriented for minimization.
#[derive(Clone, Debug)]
pub struct Criteria {
    terms: Vec<Term>,
    /// All terms at once, normalized against the Delaunay triangulation: one
    /// pass gives every raw value; its coefficients orient and normalize them.
    all: Evaluator,
}

impl Criteria {
    /// `terms` (2 to 4, distinct, unweighted) prepared with normalization
    /// divisors from `reference`, the Delaunay triangulation of the points
    /// (of a domain, its constrained one). A terrain criterion (`abn`, ...)
    /// is refused when the points have no heights, `ipe` and `maxipe` when
    /// they have no check points ([`Objective::check_points`]): there would
    /// be nothing to measure.
    pub fn new(terms: Vec<Term>, reference: &Triangulation) -> Result<Criteria, ParetoError> {
        check_terms(&terms)?;
        check_measurable(&terms, reference.points())?;
        let objective = Objective::new(Combine::Sum, terms.clone(), Normalize::Reference)?;
        let all = Evaluator::with_reference(&objective, reference);
        Ok(Criteria { terms, all })
    }

    /// The number of criteria.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// Never true (a front has at least two criteria); for clippy's sake.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    /// The terms, in the order given.
    pub fn terms(&self) -> &[Term] {
        &self.terms
    }

    /// Each criterion's name: its term as the grammar writes it (`mw`, `mw{x>=0}`).
    pub fn names(&self) -> Vec<String> {
        self.terms.iter().map(Term::to_string).collect()
    }

    /// The normalization divisor of each criterion (`|f|` on Delaunay, or 1 where that is 0).
    pub fn scales(&self) -> &[f64] {
        self.all.scales()
    }

    /// The raw value of each criterion on `tri` (one pass).
    pub fn raw(&self, tri: &Triangulation) -> Vec<f64> {
        self.all.term_values(tri)
    }

    /// Raw values normalized and oriented for minimization: `f / scale` for a
    /// min-criterion, `-f / scale` for a max-criterion.
    pub fn oriented(&self, raw: &[f64]) -> Vec<f64> {
        raw.iter().zip(self.all.coefficients()).map(|(v, c)| v * c).collect()
    }

    /// The scalar objective `sum_i lambda_i * oriented_i` (the normalization
    /// folded into the weights, so no reference is recomputed); `None` if a
    /// weight is not a finite non-negative number.
    pub fn weighting(&self, lambda: &[f64], points: &PointSet) -> Option<Evaluator> {
        let terms = self
            .terms
            .iter()
            .zip(lambda)
            .zip(self.all.scales())
            .map(|((t, l), s)| t.clone().with_weight(l / s))
            .collect();
        let objective = Objective::new(Combine::Sum, terms, Normalize::None).ok()?;
        // Normalize::None: no Delaunay triangulation is computed here.
        Some(Evaluator::new(&objective, points))
    }
}

/// One member of a front: a triangulation with its criteria values.
#[derive(Clone, Debug)]
pub struct ParetoMember {
    /// The triangulation.
    pub tri: Triangulation,
    /// Each criterion's raw value.
    pub raw: Vec<f64>,
    /// Each criterion normalized and oriented for minimization ([`Criteria::oriented`]).
    pub values: Vec<f64>,
}

impl ParetoMember {
    /// `tri` evaluated under `criteria`.
    pub fn new(tri: Triangulation, criteria: &Criteria) -> Self {
        let raw = criteria.raw(&tri);
        let values = criteria.oriented(&raw);
        ParetoMember { tri, raw, values }
    }
}

/// Everything a multi-objective run depends on besides the points and the criteria.
#[derive(Clone, Debug, PartialEq)]
pub struct ParetoSpec {
    /// The operators of each island (selection and elitism are NSGA-II's own).
    pub evolve: EvolveSpec,
    /// Islands, epoch length (`migration_interval`), non-dominated members
    /// each island sends per migration (`migrants`), topology.
    pub archipelago: ArchipelagoSpec,
    /// Generations to run.
    pub generations: u64,
    /// The job seed.
    pub seed: u64,
    /// How survival truncates the last front that fits only in part
    /// (default: NSGA-II's crowding distance).
    pub selection: Selection,
}

impl ParetoSpec {
    /// Validates every part; the error names the field.
    pub fn validate(&self) -> Result<(), SpecError> {
        self.evolve.validate()?;
        self.archipelago.validate(self.evolve.population)?;
        if self.generations == 0 {
            return Err(SpecError::new("generations", "must be at least 1, got 0".into()));
        }
        Ok(())
    }
}

/// Progress after each epoch.
#[derive(Clone, Debug)]
pub struct ParetoProgress {
    /// Generations completed.
    pub generation: u64,
    /// Generations asked for.
    pub total: u64,
    /// Distinct non-dominated members over all islands.
    pub front_size: usize,
}

/// The outcome of a multi-objective run.
#[derive(Clone, Debug)]
pub struct ParetoResult {
    /// The distinct non-dominated members of all islands' final populations,
    /// sorted by their first oriented criterion (best first), then the next.
    pub front: Vec<ParetoMember>,
    /// Generations completed (by every island).
    pub generations: u64,
    /// Why the run ended.
    pub stop: StopReason,
    /// The oriented values of the front of all islands after each generation,
    /// the initial populations' first (entry 0).
    pub history: Vec<Vec<Vec<f64>>>,
    /// Per island, per generation.
    pub stats: Vec<Vec<ParetoGenerationStats>>,
}

/// Runs `spec` on `region` (points, or a domain) under `criteria` with the local archipelago:
/// each island starts with `seeded` (e.g. Delaunay, greedy) and evolves
/// `migration_interval` generations per epoch; at each epoch boundary
/// every island receives the `migrants` least crowded non-dominated members
/// of its sources ([`crate::migration::sources`], as in the single-objective archipelago).
/// Stops before the next generation once `stop` is raised, with its reason.
pub fn optimize_pareto<'a>(
    region: impl Into<Region<'a>>,
    criteria: Arc<Criteria>,
    spec: &ParetoSpec,
    seeded: &[Triangulation],
    stop: &StopFlag,
    mut progress: impl FnMut(&ParetoProgress),
) -> ParetoResult {
    let region = region.into();
    let k = spec.archipelago.islands;
    let mut islands: Vec<ParetoIsland> = (0..k)
        .into_par_iter()
        .map(|i| {
            let (c, e) = (criteria.clone(), spec.evolve.clone());
            ParetoIsland::new(region, c, e, spec.seed, i as u32, seeded.to_vec(), stop).with_selection(spec.selection)
        })
        .collect();
    let initial: Vec<Vec<Vec<f64>>> = islands.iter().map(island_front).collect();
    let mut driver = ParetoEpochDriver::new(spec, &initial);
    let mut stats: Vec<Vec<ParetoGenerationStats>> = vec![Vec::new(); k];
    let mut incoming: Vec<Vec<ParetoMember>> = vec![Vec::new(); k];
    let emigrants = if k > 1 { spec.archipelago.migrants } else { 0 };
    while !driver.is_finished() && !stop.is_raised() {
        let len = driver.next_len();
        // Each island records its front after every generation, so the joint
        // front's history is per generation whatever the epoch length.
        let epochs: Vec<ParetoEpoch> = islands
            .par_iter_mut()
            .zip(incoming)
            .map(|(island, immigrants)| island.run_epoch(&immigrants, len, emigrants, stop))
            .collect();
        let reports: Vec<&ParetoEpoch> = epochs.iter().collect();
        let outcome = driver.finish_epoch(&reports);
        incoming = immigrants_of(&outcome, &reports);
        for (s, e) in stats.iter_mut().zip(epochs) {
            s.extend(e.stats);
        }
        let front_size = driver.history().last().map_or(0, Vec::len);
        progress(&ParetoProgress { generation: driver.generation(), total: spec.generations, front_size });
        if outcome == ParetoEpochOutcome::Stopped {
            break;
        }
    }
    // Stopped from outside after a migration was decided: the islands
    // receive it, as they would at the start of the next epoch.
    islands.par_iter_mut().zip(incoming).for_each(|(island, immigrants)| island.receive(&immigrants));
    let front = final_front(islands.iter().flat_map(|i| i.population()));
    let generation = driver.generation();
    let stop =
        if driver.is_finished() { StopReason::Generations } else { stop.reason().unwrap_or(StopReason::Interrupted) };
    ParetoResult { front, generations: generation, stop, history: driver.history().to_vec(), stats }
}

/// An island's front's oriented values.
pub fn island_front(island: &ParetoIsland) -> Vec<Vec<f64>> {
    island.front().into_iter().map(|m| m.values.clone()).collect()
}
