//! One island: a population evolving under the paper's operators, with its own
//! random generator seeded from (job seed, island index) only.
//!
//! An island is pure: no I/O, no clocks, no threads of its own beyond rayon's
//! data parallelism, whose results never depend on the number of threads. Each
//! generation the island's generator first draws one seed per member, in
//! member order; every member's crossover and mutation then use a small
//! generator of their own from that seed, so members can be altered and
//! evaluated in parallel and combined in member order.
//!
//! A [`StopFlag`] raised from outside stops an island at a safe point
//! (see [`Island::new_until`] and [`Island::evolve_until`]): an interrupted
//! generation is discarded whole, generator included, so the island is always
//! at a generation boundary and its best is the best of completed generations.

use std::sync::Arc;

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use trivolve_geom::Triangulation;

use trivolve_criteria::{Evaluator, IncrementalCost};

use trivolve_local::{partition_crossover, Items};

use crate::crossover::{crossover, Child, CrossoverOutcome};
use crate::memetic::{improve, keeps_state};
use crate::mutation::{mutate, mutate_priced};
use crate::selection::select;
use crate::{EvolveSpec, InitKind, Problem, Region, StopFlag};

/// One member: a triangulation and its cost (lower is better).
#[derive(Clone, Debug)]
pub struct Individual {
    /// The member's triangulation.
    pub tri: Triangulation,
    /// Its cost under the island's problem (lower is better).
    pub cost: f64,
}

impl Individual {
    /// The member `tri` with its cost evaluated by `problem` (a full evaluation).
    pub fn new<P: Problem + ?Sized>(tri: Triangulation, problem: &P) -> Self {
        let cost = problem.cost(&tri);
        Individual { tri, cost }
    }
}

/// Statistics of one generation of one island.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GenerationStats {
    /// The generation these statistics describe (1 for the first evolved generation).
    pub generation: u64,
    /// Best cost of all generations so far (never increases).
    ///
    /// With the memetic operators, member costs are sums of priced changes
    /// and the best is re-priced by a full evaluation at each epoch's last
    /// generation, so there `best_ever` can lie a few ulps (about 1e-15
    /// relative) above `best`. Left so on purpose: the statistics are part
    /// of a job's stored result, which a job resumed across releases must
    /// reproduce to the bit.
    pub best_ever: f64,
    /// The best cost of this generation's members.
    pub best: f64,
    /// The mean cost of this generation's members.
    pub mean: f64,
    /// The worst (largest) cost of this generation's members.
    pub worst: f64,
    /// Children attempted by crossover (two per pair).
    pub crossovers: u32,
    /// Children that were incomplete (abandoned when reduced, completed when full).
    pub crossovers_incomplete: u32,
    /// Edge flips done by mutation.
    pub flips: u32,
}

/// What an island reports after `evolve`.
#[derive(Clone, Debug)]
pub struct Epoch {
    /// The island's best members at the end of the epoch, best first.
    pub elites: Vec<Individual>,
    /// One entry per generation completed (fewer than asked when interrupted).
    pub stats: Vec<GenerationStats>,
    /// The epoch was cut short by a [`StopFlag`].
    pub interrupted: bool,
}

/// Everything needed to continue an island bit-identically: its population
/// (triangles only; adjacency is rebuilt), generator state and counters. The
/// points are not included: they are stored once per job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The island's index in its archipelago.
    pub index: u32,
    /// Generations the island has evolved.
    pub generation: u64,
    /// The ChaCha8 generator's key ([`island_rng`] expands the job seed into it).
    pub rng_seed: [u8; 32],
    /// The generator's stream number.
    pub rng_stream: u64,
    /// The generator's position in its stream (in 32-bit words), so it resumes on the next draw.
    pub rng_word_pos: u128,
    /// The population in member order, each as `(triangles, cost)`; triangles in their stored order
    /// and rotation, which the resumed run depends on.
    pub population: Vec<(Vec<[u32; 3]>, f64)>,
    /// The best member of all generations so far, as `(triangles, cost)`.
    pub best: (Vec<[u32; 3]>, f64),
}

impl Checkpoint {
    /// Compact binary form (postcard: varint indices).
    pub fn to_bytes(&self) -> Result<Vec<u8>, CheckpointError> {
        postcard::to_stdvec(self).map_err(|e| CheckpointError::Encode(e.to_string()))
    }

    /// Decodes [`Checkpoint::to_bytes`]; the members are not checked here ([`Island::restore`]
    /// validates them against the points).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, CheckpointError> {
        postcard::from_bytes(bytes).map_err(|e| CheckpointError::Decode(e.to_string()))
    }
}

/// Why a checkpoint cannot be restored.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CheckpointError {
    /// The bytes are not a checkpoint (truncated, corrupted or of another version).
    #[error("checkpoint does not decode: {0}")]
    Decode(String),
    /// The checkpoint could not be serialized (postcard reports why).
    #[error("checkpoint does not encode: {0}")]
    Encode(String),
    /// The population has another size than the spec asks for.
    #[error("checkpoint holds {found} members, the spec says {expected}")]
    PopulationSize {
        /// The spec's population size.
        expected: usize,
        /// The members in the checkpoint.
        found: usize,
    },
    /// A stored member is not a triangulation of the job's points.
    #[error("checkpoint member {member} is not a triangulation of the job's points: {reason}")]
    Member {
        /// The member's position in the population.
        member: usize,
        /// Why it is not one (a [`ValidationError`](trivolve_geom::ValidationError) as text).
        reason: String,
    },
}

/// An island of the archipelago.
pub struct Island<P: Problem + ?Sized> {
    index: u32,
    problem: Arc<P>,
    spec: EvolveSpec,
    rng: ChaCha8Rng,
    population: Vec<Individual>,
    /// Per member, its incremental cost state when the memetic operators
    /// run (built on demand: a restored island starts without them).
    states: Vec<Option<IncrementalCost>>,
    best: Individual,
    /// Whether `best.cost` is a full evaluation of `best.tri` (as
    /// [`Island::reprice`] leaves it), so repricing it again would give the
    /// same bits and is skipped; false whenever `best` is replaced otherwise.
    best_repriced: bool,
    generation: u64,
    /// False when the initial population was cut short by a stop.
    init_complete: bool,
}

/// The island's generator: the job seed expanded to a ChaCha key, the island
/// index as the stream, so islands never share random numbers.
pub fn island_rng(job_seed: u64, index: u32) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(job_seed);
    rng.set_stream(u64::from(index));
    rng
}

const MUTATION_STREAM: u64 = 0x6d75_7461_7465; // "mutate"
const LOCAL_STREAM: u64 = 0x006c_6f63_616c; // "local"

pub(crate) fn member_rng(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

impl<P: Problem + ?Sized> Island<P> {
    /// A new island with the paper's initial population: random-order
    /// incremental insertion, one seed per member (member 0 the Delaunay
    /// triangulation when `spec.seed_delaunay`; see [`InitKind`] for the other
    /// ways to build members). `region`: the points (their convex hull) or
    /// a domain ([`Region`]).
    pub fn new<'a>(
        region: impl Into<Region<'a>>,
        problem: Arc<P>,
        spec: EvolveSpec,
        job_seed: u64,
        index: u32,
    ) -> Self {
        Self::new_until(region, problem, spec, job_seed, index, &StopFlag::new())
    }

    /// [`Island::new`], interruptible: member 0 is always built; once `stop`
    /// is raised, members not yet started are copies of member 0, so the
    /// island is complete (and valid) however early it was stopped. See
    /// [`Island::init_complete`].
    pub fn new_until<'a>(
        region: impl Into<Region<'a>>,
        problem: Arc<P>,
        spec: EvolveSpec,
        job_seed: u64,
        index: u32,
        stop: &StopFlag,
    ) -> Self {
        Self::seeded_until(region, problem, spec, job_seed, index, Vec::new(), stop)
    }

    /// [`Island::new_until`] whose first members are `seeded` (triangulations
    /// of the region, in order: a warm start, reference solutions; always
    /// included, even when `stop` is raised), followed by
    /// the Delaunay triangulation when `spec.seed_delaunay`, then members built
    /// as `spec.init` says. Member k always draws the k-th seed, so a member's
    /// triangulation does not depend on how many were seeded before it.
    /// Seeded members beyond the population size are ignored.
    pub fn seeded_until<'a>(
        region: impl Into<Region<'a>>,
        problem: Arc<P>,
        spec: EvolveSpec,
        job_seed: u64,
        index: u32,
        seeded: Vec<Triangulation>,
        stop: &StopFlag,
    ) -> Self {
        let region = region.into();
        let mut rng = island_rng(job_seed, index);
        let seeds: Vec<u64> = (0..spec.population).map(|_| rng.next_u64()).collect();
        let eval = memetic_evaluator(&*problem, &spec);
        let mut seeded: Vec<Option<Triangulation>> = seeded.into_iter().take(spec.population).map(Some).collect();
        let s = seeded.len();
        let needs_delaunay =
            (spec.seed_delaunay && s < spec.population) || matches!(spec.init, InitKind::PerturbedDelaunay { .. });
        let reference = needs_delaunay.then(|| region.delaunay());
        let build = |k: usize, seed: u64, given: Option<Triangulation>| {
            let mut tri = match (given, &reference, spec.init) {
                (Some(t), _, _) => t,
                (None, Some(d), _) if k == s && spec.seed_delaunay => d.clone(),
                (None, Some(d), InitKind::PerturbedDelaunay { p_flip }) => {
                    let mut t = d.clone();
                    mutate(&mut t, p_flip, &mut member_rng(seed, 0));
                    t
                }
                _ => region.random_member(spec.init_flips, &mut member_rng(seed, 0)),
            };
            match eval {
                // Every initial member starts from a local optimum.
                Some(eval) => {
                    let mut state = IncrementalCost::new(eval, &tri);
                    let start = state.cost();
                    let rng = &mut member_rng(seed, LOCAL_STREAM);
                    let cost = improve(&spec.local, &mut tri, &mut state, start, None, true, rng);
                    let (cost, state) = settle(eval, &tri, cost, state);
                    (Individual { tri, cost }, state)
                }
                None => (Individual::new(tri, &*problem), None),
            }
        };
        let first = build(0, seeds[0], seeded.first_mut().and_then(Option::take));
        seeded.resize_with(spec.population, || None);
        let rest: Vec<Option<(Individual, Option<IncrementalCost>)>> = seeds[1..]
            .par_iter()
            .zip(seeded[1..].par_iter_mut())
            .enumerate()
            .map(|(k, (&seed, given))| (given.is_some() || !stop.is_raised()).then(|| build(k + 1, seed, given.take())))
            .collect();
        let init_complete = rest.iter().all(Option::is_some);
        let mut members = Vec::with_capacity(spec.population);
        members.push(first.clone());
        members.extend(rest.into_iter().map(|m| m.unwrap_or_else(|| first.clone())));
        let (population, states): (Vec<Individual>, Vec<Option<IncrementalCost>>) = members.into_iter().unzip();
        let best = best_of(&population).clone();
        let mut island = Island {
            index,
            problem,
            spec,
            rng,
            population,
            states,
            best,
            best_repriced: false,
            generation: 0,
            init_complete,
        };
        island.reprice(1);
        island
    }

    /// The island's index in its archipelago (0-based); its generator is derived from it.
    pub fn index(&self) -> u32 {
        self.index
    }

    /// The best individual of all generations so far.
    pub fn best(&self) -> &Individual {
        &self.best
    }

    /// The current generation's members, in member order.
    pub fn population(&self) -> &[Individual] {
        &self.population
    }

    /// Generations evolved so far.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// False when [`Island::new_until`] was stopped before every member of
    /// the initial population was built (the missing ones copy member 0).
    pub fn init_complete(&self) -> bool {
        self.init_complete
    }

    /// Receives `immigrants` (each replaces the worst member if it is better),
    /// evolves `generations` generations, and returns the `emigrants` best
    /// members with per-generation statistics.
    pub fn evolve(&mut self, generations: u64, immigrants: &[Individual], emigrants: usize) -> Epoch {
        self.evolve_until(generations, immigrants, emigrants, &StopFlag::new())
    }

    /// [`Island::evolve`], stopping early when `stop` is raised: before a
    /// generation, or inside one (that generation is then discarded whole,
    /// generator included). Immigrants are always received.
    pub fn evolve_until(
        &mut self,
        generations: u64,
        immigrants: &[Individual],
        emigrants: usize,
        stop: &StopFlag,
    ) -> Epoch {
        self.receive(immigrants);
        let mut stats = Vec::with_capacity(generations as usize);
        let mut interrupted = false;
        for _ in 0..generations {
            match (!stop.is_raised()).then(|| self.step(stop)).flatten() {
                Some(s) => stats.push(s),
                None => {
                    interrupted = true;
                    break;
                }
            }
        }
        let elites = match self.reprice(emigrants) {
            Some(chosen) => {
                // The epoch's last statistics report the re-priced best.
                if let Some(last) = stats.last_mut() {
                    last.best_ever = self.best.cost;
                }
                chosen.into_iter().take(emigrants).map(|i| self.population[i].clone()).collect()
            }
            None => self.elites(emigrants),
        };
        Epoch { elites, stats, interrupted }
    }

    /// With the memetic operators, member costs are recorded as sums of
    /// priced changes, which agree with a full evaluation only to about
    /// 1e-9 relative: at an epoch boundary the best and the `emigrants` best
    /// members are re-priced by a full evaluation, so whatever leaves the
    /// island (and the result) is bit-identical to a recomputation.
    /// Returns the re-priced members, best first (`None`: nothing to do).
    fn reprice(&mut self, emigrants: usize) -> Option<Vec<usize>> {
        memetic_evaluator(&*self.problem, &self.spec)?;
        if !self.best_repriced {
            self.best.cost = self.problem.cost(&self.best.tri);
            self.best_repriced = true;
        }
        let mut chosen = self.elite_indices(emigrants.max(1));
        // Only re-priced members may become the best (never a recorded sum).
        for &i in &chosen {
            self.population[i].cost = self.problem.cost(&self.population[i].tri);
            if self.population[i].cost < self.best.cost {
                self.best = self.population[i].clone();
            }
        }
        chosen.sort_by(|&a, &b| self.population[a].cost.total_cmp(&self.population[b].cost).then(a.cmp(&b)));
        Some(chosen)
    }

    /// The `k` best members, best first (ties by member order).
    pub fn elites(&self, k: usize) -> Vec<Individual> {
        self.elite_indices(k).into_iter().map(|i| self.population[i].clone()).collect()
    }

    fn elite_indices(&self, k: usize) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.population.len()).collect();
        order.sort_by(|&a, &b| self.population[a].cost.total_cmp(&self.population[b].cost).then(a.cmp(&b)));
        order.truncate(k);
        order
    }

    fn receive(&mut self, immigrants: &[Individual]) {
        for imm in immigrants {
            let worst = worst_index(&self.population);
            if imm.cost < self.population[worst].cost {
                self.population[worst] = imm.clone();
                self.states[worst] = None;
            }
            if imm.cost < self.best.cost {
                self.best = imm.clone();
                self.best_repriced = false;
            }
        }
    }

    /// One generation: select, alter (crossover, mutation), evaluate, keep
    /// elites. `None` (and the island unchanged) when `stop` was raised
    /// before every member was altered.
    fn step(&mut self, stop: &StopFlag) -> Option<GenerationStats> {
        let rng_before = self.rng.clone();
        let spec = &self.spec;
        let n = self.population.len();
        let costs: Vec<f64> = self.population.iter().map(|i| i.cost).collect();
        let parents = select(spec.selection, &costs, &mut self.rng);
        let seeds: Vec<u64> = (0..n).map(|_| self.rng.next_u64()).collect();
        let crossing: Vec<usize> = (0..n).filter(|_| self.rng.random::<f64>() < spec.p_crossover).collect();
        let pairs: Vec<(usize, usize)> = crossing.chunks_exact(2).map(|c| (c[0], c[1])).collect();

        let population = &self.population;
        let points = population[0].tri.points().clone();
        let partition = memetic_evaluator(&*self.problem, spec)
            .filter(|_| spec.local.partition_crossover)
            .and_then(|eval| Items::new(eval, points.points()).ok());
        let outcomes: Vec<_> = pairs
            .par_iter()
            .map(|&(k1, k2)| {
                if stop.is_raised() {
                    return None;
                }
                let (f, m) = (&population[parents[k1]].tri, &population[parents[k2]].tri);
                if let Some(child) = partition.as_ref().and_then(|items| partition_crossover(f, m, items)) {
                    // One child; the second parent survives.
                    return Some(CrossoverOutcome {
                        children: [Some(Child::new(child)), None],
                        incomplete: 0,
                        copied: 0,
                    });
                }
                Some(crossover(f, m, spec.crossover, &mut member_rng(seeds[k1], 1)))
            })
            .collect();
        let Some(outcomes) = outcomes.into_iter().collect::<Option<Vec<_>>>() else {
            self.rng = rng_before;
            return None;
        };
        // Per member: its child, and the members its left and right sides come from.
        let mut children: Vec<Option<(Child, [usize; 2])>> = (0..n).map(|_| None).collect();
        let (mut crossovers, mut incomplete) = (0u32, 0u32);
        for (&(k1, k2), out) in pairs.iter().zip(outcomes) {
            crossovers += 2;
            incomplete += out.incomplete;
            let [c1, c2] = out.children;
            children[k1] = c1.map(|c| (c, [parents[k1], parents[k2]]));
            children[k2] = c2.map(|c| (c, [parents[k2], parents[k1]]));
        }
        let problem = &*self.problem;
        let eval = memetic_evaluator(problem, spec);
        let states = &self.states;
        let validate = spec.validate_individuals;
        let altered: Vec<Option<(Individual, u32, Option<IncrementalCost>)>> = children
            .into_par_iter()
            .enumerate()
            .map(|(k, child)| {
                if stop.is_raised() {
                    return None;
                }
                let crossed = child.is_some();
                let parent = &population[parents[k]];
                let (mut tri, provenance) = match child {
                    Some((c, sides)) => (c.tri, c.kept.map(|kept| (kept, sides))),
                    None => (parent.tri.clone(), None),
                };
                let mutation_rng = &mut member_rng(seeds[k], MUTATION_STREAM);
                let (ind, flips, state) = match eval {
                    Some(eval) => {
                        let (mut state, start) = match (crossed, &states[parents[k]]) {
                            (false, Some(s)) => (s.clone(), parent.cost),
                            (false, None) => (IncrementalCost::new(eval, &tri), parent.cost),
                            (true, _) => {
                                // From the parents' states when the child is
                                // made of their triangles (the same bits).
                                let s = match &provenance {
                                    Some(([kx, ky], [x, y])) => match (&states[*x], &states[*y]) {
                                        (Some(sx), Some(sy)) => IncrementalCost::splice(
                                            eval,
                                            &tri,
                                            &[(sx, kx.as_slice()), (sy, ky.as_slice())],
                                        ),
                                        _ => IncrementalCost::new(eval, &tri),
                                    },
                                    None => IncrementalCost::new(eval, &tri),
                                };
                                let c = s.cost();
                                (s, c)
                            }
                        };
                        let m = mutate_priced(&mut tri, &mut state, spec.p_mutation, mutation_rng);
                        let cost = start + m.delta;
                        let from = (!crossed).then_some(m.touched.as_slice());
                        let rng = &mut member_rng(seeds[k], LOCAL_STREAM);
                        let cost = improve(&spec.local, &mut tri, &mut state, cost, from, false, rng);
                        let (cost, state) = settle(eval, &tri, cost, state);
                        (Individual { tri, cost }, m.flips, state)
                    }
                    None => {
                        let flips = mutate(&mut tri, spec.p_mutation, mutation_rng);
                        let ind = if crossed || flips > 0 {
                            Individual::new(tri, problem)
                        } else {
                            Individual { tri, cost: parent.cost }
                        };
                        (ind, flips, None)
                    }
                };
                if validate {
                    if let Err(e) = ind.tri.validate() {
                        panic!("test mode: member {k} is invalid after crossover/mutation: {e}");
                    }
                }
                Some((ind, flips, state))
            })
            .collect();
        let Some(altered) = altered.into_iter().collect::<Option<Vec<_>>>() else {
            self.rng = rng_before;
            return None;
        };
        let flips = altered.iter().map(|(_, f, _)| f).sum();
        let (mut next, mut next_states): (Vec<Individual>, Vec<Option<IncrementalCost>>) =
            altered.into_iter().map(|(i, _, s)| (i, s)).unzip();
        if spec.elitism > 0 {
            let elites = self.elite_indices(spec.elitism);
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|&a, &b| next[b].cost.total_cmp(&next[a].cost).then(a.cmp(&b)));
            // Swapped, not cloned: the old population is dropped below, so
            // an elite moves over and the child it replaces goes with it (at
            // a million points a member is some 80 MB to copy).
            for (slot, elite) in order.into_iter().zip(elites) {
                std::mem::swap(&mut next[slot], &mut self.population[elite]);
                std::mem::swap(&mut next_states[slot], &mut self.states[elite]);
            }
        }
        self.states = next_states;
        self.population = next;
        self.generation += 1;
        let gen_best = best_of(&self.population);
        if gen_best.cost < self.best.cost {
            self.best = gen_best.clone();
            self.best_repriced = false;
        }
        let sum: f64 = self.population.iter().map(|i| i.cost).sum();
        Some(GenerationStats {
            generation: self.generation,
            best_ever: self.best.cost,
            best: gen_best.cost,
            mean: sum / n as f64,
            worst: self.population.iter().map(|i| i.cost).fold(f64::NEG_INFINITY, f64::max),
            crossovers,
            crossovers_incomplete: incomplete,
            flips,
        })
    }

    /// A checkpoint from which [`Island::restore`] continues bit-identically.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            index: self.index,
            generation: self.generation,
            rng_seed: self.rng.get_seed(),
            rng_stream: self.rng.get_stream(),
            rng_word_pos: self.rng.get_word_pos(),
            population: self.population.iter().map(|i| (i.tri.triangles().to_vec(), i.cost)).collect(),
            best: (self.best.tri.triangles().to_vec(), self.best.cost),
        }
    }

    /// Rebuilds an island from a checkpoint. Every member is checked to be a
    /// valid triangulation of the region (a checkpoint may come from elsewhere).
    pub fn restore<'a>(
        region: impl Into<Region<'a>>,
        problem: Arc<P>,
        spec: EvolveSpec,
        cp: &Checkpoint,
    ) -> Result<Self, CheckpointError> {
        if cp.population.len() != spec.population {
            return Err(CheckpointError::PopulationSize { expected: spec.population, found: cp.population.len() });
        }
        let region = region.into();
        let member = |k: usize, tris: &[[u32; 3]], cost: f64| -> Result<Individual, CheckpointError> {
            let tri = region
                .member(tris.to_vec())
                .map_err(|e| CheckpointError::Member { member: k, reason: e.to_string() })?;
            Ok(Individual { tri, cost })
        };
        let population = cp
            .population
            .par_iter()
            .enumerate()
            .map(|(k, (tris, cost))| member(k, tris, *cost))
            .collect::<Result<Vec<_>, _>>()?;
        let best = member(cp.population.len(), &cp.best.0, cp.best.1)?;
        let mut rng = ChaCha8Rng::from_seed(cp.rng_seed);
        rng.set_stream(cp.rng_stream);
        rng.set_word_pos(cp.rng_word_pos);
        Ok(Island {
            index: cp.index,
            problem,
            spec,
            rng,
            states: vec![None; population.len()],
            population,
            best,
            best_repriced: false,
            generation: cp.generation,
            init_complete: true,
        })
    }
}

/// The problem's incremental path when the spec's memetic operators run, or
/// when it asks only for mutations priced by deltas and the objective keeps a
/// state between generations (a sum: a product is re-priced in full after
/// every change, so a state would only double the work).
fn memetic_evaluator<'p, P: Problem + ?Sized>(problem: &'p P, spec: &EvolveSpec) -> Option<&'p Evaluator> {
    let eval = problem.evaluator()?;
    (spec.local.operators_active() || (spec.local.incremental && keeps_state(eval))).then_some(eval)
}

/// A member's recorded cost and the state it keeps (see `memetic`): a
/// product is re-priced in full and keeps no state.
fn settle(eval: &Evaluator, tri: &Triangulation, cost: f64, state: IncrementalCost) -> (f64, Option<IncrementalCost>) {
    if keeps_state(eval) {
        (cost, Some(state))
    } else {
        (eval.cost(tri), None)
    }
}

fn best_of(pop: &[Individual]) -> &Individual {
    let mut best = &pop[0];
    for i in &pop[1..] {
        if i.cost < best.cost {
            best = i;
        }
    }
    best
}

fn worst_index(pop: &[Individual]) -> usize {
    let mut w = 0;
    for (k, i) in pop.iter().enumerate() {
        if i.cost > pop[w].cost {
            w = k;
        }
    }
    w
}
