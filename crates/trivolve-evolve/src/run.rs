//! A whole optimization run as one value: objective, operators, islands,
//! termination and seed. The same `RunSpec` drives `trivolve optimize` and a
//! cluster job, which is what makes their results identical.

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use trivolve_criteria::{Evaluator, Objective};
use trivolve_geom::{delaunay, PointSet, Triangulation};

use crate::{Archipelago, ArchipelagoSpec, EvolveSpec, Problem, Progress, RunResult, SpecError, StopFlag, Termination};

/// Everything a run depends on besides the points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    pub objective: Objective,
    pub evolve: EvolveSpec,
    pub archipelago: ArchipelagoSpec,
    pub termination: Termination,
    pub seed: u64,
}

impl RunSpec {
    /// The paper's setting (one island, 100 generations) for `objective`.
    pub fn paper(objective: Objective, seed: u64) -> Self {
        RunSpec {
            objective,
            evolve: EvolveSpec::paper(),
            archipelago: ArchipelagoSpec::single(),
            termination: Termination::generations(100),
            seed,
        }
    }

    /// Validates every part; the error names the field.
    pub fn validate(&self) -> Result<(), SpecError> {
        self.evolve.validate()?;
        self.archipelago.validate(self.evolve.population)?;
        self.termination.validate()
    }

    /// The problem every island of this run minimizes: the objective prepared
    /// for `points` (normalized against their Delaunay triangulation, computed
    /// once, when the objective asks for it).
    pub fn problem(&self, reference: &Triangulation) -> Evaluator {
        Evaluator::with_reference(&self.objective, reference)
    }
}

impl Problem for Evaluator {
    fn cost(&self, tri: &Triangulation) -> f64 {
        Evaluator::cost(self, tri)
    }

    fn evaluator(&self) -> Option<&Evaluator> {
        Some(self)
    }
}

/// Runs `spec` on `points` with the local archipelago. `progress` is called
/// after every epoch. Returns the result and the Delaunay reference used.
pub fn optimize(points: &PointSet, spec: &RunSpec, progress: impl FnMut(&Progress)) -> (RunResult, Triangulation) {
    optimize_until(points, spec, &StopFlag::new(), progress)
}

/// [`optimize`], stopping at the next safe point (initialization included)
/// once `stop` is raised; see [`Archipelago::run_until`].
pub fn optimize_until(
    points: &PointSet,
    spec: &RunSpec,
    stop: &StopFlag,
    progress: impl FnMut(&Progress),
) -> (RunResult, Triangulation) {
    let reference = delaunay(points);
    let problem = Arc::new(spec.problem(&reference));
    let mut arch =
        Archipelago::new_until(points, problem, spec.evolve.clone(), spec.archipelago.clone(), spec.seed, stop);
    (arch.run_until(&spec.termination, stop, progress), reference)
}
