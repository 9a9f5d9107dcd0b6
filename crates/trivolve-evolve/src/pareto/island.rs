//! One multi-objective island: an NSGA-II population evolving under the
//! single-objective island's operators (DeWall crossover, flip mutation, the
//! memetic local search of `memetic`, here on a random weighting of the
//! normalized criteria per member), with its own generator seeded from (job
//! seed, island index) only.
//!
//! Like [`crate::Island`] it is pure: each generation the island's generator
//! draws the parents (binary tournaments on rank, then crowding distance),
//! one seed per member and the crossover decisions, in member order; each
//! member's crossover, mutation and local search then use generators of
//! their own from its seed, so members are altered and evaluated in parallel
//! and combined in member order, and the result does not depend on the number
//! of threads.

use std::sync::Arc;

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use trivolve_criteria::IncrementalCost;
use trivolve_geom::Triangulation;

use crate::crossover::{crossover, Child};
use crate::island::{island_rng, member_rng};
use crate::memetic::improve;
use crate::mutation::mutate;
use crate::pareto::epoch::{ParetoCheckpoint, ParetoEpoch};
use crate::pareto::sort::{crowding_distance, non_dominated_sort, ranks, same, survivors_by, Selection};
use crate::pareto::{Criteria, ParetoMember};
use crate::{CheckpointError, EvolveSpec, InitKind, LocalSearch, Region, StopFlag};

/// Streams of a member's generators (distinct from the single-objective
/// island's, whose draws they never share anyway: the seeds differ).
const CROSSOVER_STREAM: u64 = 1;
const MUTATION_STREAM: u64 = 0x7061_6d75_7461; // "pamuta"
const LOCAL_STREAM: u64 = 0x7061_6c6f_6361; // "paloca"
/// The island generator's stream offset, so that a multi-objective island
/// never replays the draws of the single-objective island of the same index.
const ISLAND_STREAM: u32 = 1 << 20;

/// What one generation of one island did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParetoGenerationStats {
    /// Generations completed by the island so far (this one included).
    pub generation: u64,
    /// Distinct non-dominated members of the population after the generation.
    pub front_size: usize,
    /// Children attempted by crossover (two per pair).
    pub crossovers: u32,
    /// Children that were incomplete (abandoned when reduced, completed when full).
    pub crossovers_incomplete: u32,
    /// Edge flips done by mutation.
    pub flips: u32,
}

/// An island of the multi-objective archipelago.
pub struct ParetoIsland {
    index: u32,
    criteria: Arc<Criteria>,
    spec: EvolveSpec,
    rng: ChaCha8Rng,
    population: Vec<ParetoMember>,
    /// Per member: its front number and crowding distance within its front.
    rank: Vec<usize>,
    crowd: Vec<f64>,
    generation: u64,
    selection: Selection,
}

impl ParetoIsland {
    /// A new island of `region` (the convex hull of points, or a domain, as
    /// [`crate::Island`]'s): `seeded` first (kept as given: Delaunay, greedy,
    /// or any triangulation of the region), then the region's Delaunay
    /// triangulation when `spec.seed_delaunay`, then members built as
    /// `spec.init` says (on a domain [`Region::random_member`]), each
    /// improved by the local search on a random weighting of the criteria
    /// when the spec's memetic operators are on. Once `stop` is raised,
    /// members not yet built are copies of member 0.
    pub fn new<'a>(
        region: impl Into<Region<'a>>,
        criteria: Arc<Criteria>,
        spec: EvolveSpec,
        job_seed: u64,
        index: u32,
        seeded: Vec<Triangulation>,
        stop: &StopFlag,
    ) -> Self {
        let region = region.into();
        let mut rng = island_rng(job_seed, index + ISLAND_STREAM);
        let n = spec.population;
        let seeds: Vec<u64> = (0..n).map(|_| rng.next_u64()).collect();
        let mut given: Vec<Option<Triangulation>> = seeded.into_iter().take(n).map(Some).collect();
        let s = given.len();
        let needs_delaunay = (spec.seed_delaunay && s < n) || matches!(spec.init, InitKind::PerturbedDelaunay { .. });
        let reference = needs_delaunay.then(|| region.delaunay());
        given.resize_with(n, || None);
        let build = |k: usize, seed: u64, given: Option<Triangulation>| -> ParetoMember {
            let mut tri = match (given, &reference, spec.init) {
                (Some(t), _, _) => return ParetoMember::new(t, &criteria),
                (None, Some(d), _) if k == s && spec.seed_delaunay => return ParetoMember::new(d.clone(), &criteria),
                (None, Some(d), InitKind::PerturbedDelaunay { p_flip }) => {
                    let mut t = d.clone();
                    mutate(&mut t, p_flip, &mut member_rng(seed, 0));
                    t
                }
                _ => region.random_member(spec.init_flips, &mut member_rng(seed, 0)),
            };
            local_search(&criteria, &spec.local, &mut tri, true, &mut member_rng(seed, LOCAL_STREAM));
            ParetoMember::new(tri, &criteria)
        };
        let first = build(0, seeds[0], given[0].take());
        let rest: Vec<Option<ParetoMember>> = seeds[1..]
            .par_iter()
            .zip(given[1..].par_iter_mut())
            .enumerate()
            .map(|(k, (&seed, g))| (g.is_some() || !stop.is_raised()).then(|| build(k + 1, seed, g.take())))
            .collect();
        let mut population = Vec::with_capacity(n);
        population.push(first.clone());
        population.extend(rest.into_iter().map(|m| m.unwrap_or_else(|| first.clone())));
        let mut island = ParetoIsland {
            index,
            criteria,
            spec,
            rng,
            population,
            rank: Vec::new(),
            crowd: Vec::new(),
            generation: 0,
            selection: Selection::default(),
        };
        island.rerank();
        island
    }

    /// The island with survival truncating its last front by `selection`
    /// (a new island uses [`Selection::Crowding`]).
    pub fn with_selection(mut self, selection: Selection) -> Self {
        self.selection = selection;
        self
    }

    /// The island's index in its archipelago.
    pub fn index(&self) -> u32 {
        self.index
    }

    /// Generations evolved so far.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The members, in survival order (best rank first).
    pub fn population(&self) -> &[ParetoMember] {
        &self.population
    }

    /// The distinct non-dominated members of the population, in member order.
    pub fn front(&self) -> Vec<&ParetoMember> {
        (0..self.population.len())
            .filter(|&i| self.rank[i] == 0)
            .filter(|&i| !(0..i).any(|j| same(&self.population[j].values, &self.population[i].values)))
            .map(|i| &self.population[i])
            .collect()
    }

    /// Up to `k` non-dominated members to send to other islands: the least
    /// crowded first (extremes first), ties by member order.
    pub fn emigrants(&self, k: usize) -> Vec<ParetoMember> {
        let mut front: Vec<usize> = (0..self.population.len()).filter(|&i| self.rank[i] == 0).collect();
        front.sort_by(|&a, &b| self.crowd[b].total_cmp(&self.crowd[a]).then(a.cmp(&b)));
        front.into_iter().take(k).map(|i| self.population[i].clone()).collect()
    }

    /// Merges `immigrants` into the population by NSGA-II's survival (the
    /// population keeps its size).
    pub fn receive(&mut self, immigrants: &[ParetoMember]) {
        if immigrants.is_empty() {
            return;
        }
        let mut combined = std::mem::take(&mut self.population);
        combined.extend(immigrants.iter().cloned());
        self.survive(combined);
    }

    /// Evolves up to `generations` generations, stopping before a generation
    /// once `stop` is raised.
    pub fn evolve(&mut self, generations: u64, stop: &StopFlag) -> Vec<ParetoGenerationStats> {
        let mut stats = Vec::new();
        for _ in 0..generations {
            if stop.is_raised() {
                break;
            }
            stats.push(self.step());
        }
        stats
    }

    /// One epoch: receives `immigrants` (NSGA-II survival merges them),
    /// evolves `len` generations (fewer once `stop` is raised), then picks
    /// its `emigrants` least crowded non-dominated members. The local
    /// archipelago and a cluster worker both run an island's epoch with
    /// this, so they compute the same thing.
    pub fn run_epoch(
        &mut self,
        immigrants: &[ParetoMember],
        len: u64,
        emigrants: usize,
        stop: &StopFlag,
    ) -> ParetoEpoch {
        self.receive(immigrants);
        let mut epoch = ParetoEpoch::default();
        for _ in 0..len {
            let step = self.evolve(1, stop);
            if step.is_empty() {
                break;
            }
            epoch.stats.extend(step);
            epoch.fronts.push(self.front().into_iter().map(|m| m.values.clone()).collect());
        }
        epoch.emigrants = self.emigrants(emigrants);
        epoch
    }

    /// The island as plain data at a generation boundary: its generator's
    /// state and its members' triangles in population order (their values
    /// are recomputed on restore, bit for bit).
    pub fn checkpoint(&self) -> ParetoCheckpoint {
        ParetoCheckpoint {
            index: self.index,
            generation: self.generation,
            rng_seed: self.rng.get_seed(),
            rng_stream: self.rng.get_stream(),
            rng_word_pos: self.rng.get_word_pos(),
            population: self.population.iter().map(|m| m.tri.triangles().to_vec()).collect(),
        }
    }

    /// Rebuilds an island from `cp` (which may come from elsewhere: every
    /// member is checked to be a triangulation of `region`); it continues as
    /// the checkpointed island would have, bit for bit.
    pub fn restore<'a>(
        region: impl Into<Region<'a>>,
        criteria: Arc<Criteria>,
        spec: EvolveSpec,
        selection: Selection,
        cp: &ParetoCheckpoint,
    ) -> Result<Self, CheckpointError> {
        if cp.population.len() != spec.population {
            return Err(CheckpointError::PopulationSize { expected: spec.population, found: cp.population.len() });
        }
        let region = region.into();
        let population = cp
            .population
            .par_iter()
            .enumerate()
            .map(|(k, tris)| {
                let tri = region
                    .member(tris.clone())
                    .map_err(|e| CheckpointError::Member { member: k, reason: e.to_string() })?;
                Ok(ParetoMember::new(tri, &criteria))
            })
            .collect::<Result<Vec<_>, CheckpointError>>()?;
        let mut rng = ChaCha8Rng::from_seed(cp.rng_seed);
        rng.set_stream(cp.rng_stream);
        rng.set_word_pos(cp.rng_word_pos);
        let mut island = ParetoIsland {
            index: cp.index,
            criteria,
            spec,
            rng,
            population,
            rank: Vec::new(),
            crowd: Vec::new(),
            generation: cp.generation,
            selection,
        };
        island.rerank();
        Ok(island)
    }

    /// One generation: tournaments, crossover, mutation, local search on a
    /// random weighting, then survival of the best half of parents and children.
    fn step(&mut self) -> ParetoGenerationStats {
        let spec = &self.spec;
        let n = self.population.len();
        let parents: Vec<usize> = (0..n).map(|_| tournament(&self.rank, &self.crowd, &mut self.rng)).collect();
        let seeds: Vec<u64> = (0..n).map(|_| self.rng.next_u64()).collect();
        let crossing: Vec<usize> = (0..n).filter(|_| self.rng.random::<f64>() < spec.p_crossover).collect();
        let pairs: Vec<(usize, usize)> = crossing.chunks_exact(2).map(|c| (c[0], c[1])).collect();
        let population = &self.population;
        let outcomes: Vec<_> = pairs
            .par_iter()
            .map(|&(k1, k2)| {
                let (f, m) = (&population[parents[k1]].tri, &population[parents[k2]].tri);
                crossover(f, m, spec.crossover, &mut member_rng(seeds[k1], CROSSOVER_STREAM))
            })
            .collect();
        let mut children: Vec<Option<Child>> = (0..n).map(|_| None).collect();
        let (mut crossovers, mut incomplete) = (0u32, 0u32);
        for (&(k1, k2), out) in pairs.iter().zip(outcomes) {
            crossovers += 2;
            incomplete += out.incomplete;
            let [c1, c2] = out.children;
            children[k1] = c1;
            children[k2] = c2;
        }
        let criteria = &*self.criteria;
        let offspring: Vec<(ParetoMember, u32)> = children
            .into_par_iter()
            .enumerate()
            .map(|(k, child)| {
                let mut tri = match child {
                    Some(c) => c.tri,
                    None => population[parents[k]].tri.clone(),
                };
                let flips = mutate(&mut tri, spec.p_mutation, &mut member_rng(seeds[k], MUTATION_STREAM));
                local_search(criteria, &spec.local, &mut tri, false, &mut member_rng(seeds[k], LOCAL_STREAM));
                if spec.validate_individuals {
                    if let Err(e) = tri.validate() {
                        panic!("test mode: member {k} is invalid after crossover/mutation: {e}");
                    }
                }
                (ParetoMember::new(tri, criteria), flips)
            })
            .collect();
        let flips = offspring.iter().map(|(_, f)| f).sum();
        let mut combined = std::mem::take(&mut self.population);
        combined.extend(offspring.into_iter().map(|(m, _)| m));
        self.survive(combined);
        self.generation += 1;
        ParetoGenerationStats {
            generation: self.generation,
            front_size: self.front().len(),
            crossovers,
            crossovers_incomplete: incomplete,
            flips,
        }
    }

    /// Keeps the population's size of `combined`'s members by NSGA-II's
    /// survival, then ranks the new population.
    fn survive(&mut self, combined: Vec<ParetoMember>) {
        let values: Vec<Vec<f64>> = combined.iter().map(|m| m.values.clone()).collect();
        let keep = survivors_by(&values, self.spec.population, self.selection);
        let mut slots: Vec<Option<ParetoMember>> = combined.into_iter().map(Some).collect();
        self.population = keep.into_iter().filter_map(|i| slots[i].take()).collect();
        self.rerank();
    }

    fn rerank(&mut self) {
        let values: Vec<Vec<f64>> = self.population.iter().map(|m| m.values.clone()).collect();
        let fronts = non_dominated_sort(&values);
        self.rank = ranks(&fronts, values.len());
        self.crowd = vec![0.0; values.len()];
        for front in &fronts {
            for (&i, d) in front.iter().zip(crowding_distance(&values, front)) {
                self.crowd[i] = d;
            }
        }
    }
}

/// NSGA-II's crowded binary tournament: two members drawn uniformly; the
/// lower rank wins, then the larger crowding distance, then the lower index.
fn tournament(rank: &[usize], crowd: &[f64], rng: &mut ChaCha8Rng) -> usize {
    let n = rank.len();
    let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
    let key = |i: usize| (rank[i], std::cmp::Reverse(crowd[i].to_bits()), i);
    // Crowding distances are >= 0 (or infinite), whose bit patterns order as the values do.
    if key(a) <= key(b) {
        a
    } else {
        b
    }
}

/// The memetic operators on a random weighting of the normalized criteria
/// (uniform on the simplex, drawn from `rng`), as memetic multi-objective
/// algorithms do: each member descends towards a random supported point.
/// `force`: always (initial members), else with probability `p_local`.
fn local_search(criteria: &Criteria, spec: &LocalSearch, tri: &mut Triangulation, force: bool, rng: &mut ChaCha8Rng) {
    if !spec.operators_active() {
        return;
    }
    let lambda: Vec<f64> = {
        // -ln(u) per criterion, normalized: a uniform draw on the simplex.
        let e: Vec<f64> = (0..criteria.len()).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
        let sum: f64 = e.iter().sum();
        e.into_iter().map(|x| if sum > 0.0 { x / sum } else { 1.0 / criteria.len() as f64 }).collect()
    };
    let Some(eval) = criteria.weighting(&lambda, tri.points()) else { return };
    let mut state = IncrementalCost::new(&eval, tri);
    let start = state.cost();
    improve(spec, tri, &mut state, start, None, force, rng);
}
