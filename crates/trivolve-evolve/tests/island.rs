//! The optimizer's promises, as specifications: determinism, resumability,
//! validity of every individual, monotone best-ever, and the paper's claims
//! that can be checked without timing.

use std::sync::Arc;

use trivolve_evolve::{
    Archipelago, ArchipelagoSpec, Checkpoint, CrossoverKind, EvolveSpec, Island, Problem, StopFlag, StopReason,
    Termination, Topology,
};
use trivolve_geom::{generate, Point, PointSet, Triangulation};

/// Total edge length: the paper's f_MW with s_i = 1.
fn weight(t: &Triangulation) -> f64 {
    t.edges()
        .map(|e| {
            let (a, b) = t.edge_vertices(e);
            t.points().point(a).distance(t.points().point(b))
        })
        .sum()
}

fn set(points: Vec<Point>) -> PointSet {
    PointSet::new(points).unwrap().points
}

fn problem() -> Arc<dyn Problem> {
    Arc::new(weight)
}

fn test_spec() -> EvolveSpec {
    EvolveSpec { validate_individuals: true, p_mutation: 0.01, ..EvolveSpec::paper() }
}

#[test]
fn every_individual_of_every_generation_validates_and_best_ever_never_worsens() {
    for dist in generate::Distribution::ALL {
        let ps = set(dist.generate(60, 3));
        for crossover in [CrossoverKind::Reduced, CrossoverKind::Full] {
            let spec = EvolveSpec { crossover, population: 20, ..test_spec() };
            let mut island = Island::new(&ps, problem(), spec, 11, 0);
            let epoch = island.evolve(15, &[], 3);
            for w in epoch.stats.windows(2) {
                assert!(w[1].best_ever <= w[0].best_ever);
            }
            assert!(epoch.stats.iter().all(|s| s.best <= s.mean && s.mean <= s.worst));
            assert_eq!(epoch.elites.len(), 3);
            assert!(epoch.elites.windows(2).all(|w| w[0].cost <= w[1].cost));
            island.best().tri.validate().unwrap();
        }
    }
}

#[test]
fn island_runs_are_reproducible_and_thread_count_independent() {
    let ps = set(generate::uniform(120, 1));
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut island = Island::new(&ps, problem(), EvolveSpec::default(), 5, 2);
            let epoch = island.evolve(20, &[], 2);
            (island.best().tri.triangles().to_vec(), island.best().cost, epoch.stats)
        })
    };
    let one = run(1);
    assert_eq!(one, run(1));
    assert_eq!(one, run(2));
    assert_eq!(one, run(4));
}

#[test]
fn an_island_restored_from_a_checkpoint_continues_bit_identically() {
    let ps = set(generate::gaussian(100, 4));
    let spec = EvolveSpec::default();
    let mut straight = Island::new(&ps, problem(), spec.clone(), 9, 1);
    straight.evolve(10, &[], 2);
    let bytes = straight.checkpoint().to_bytes().unwrap();
    let end = straight.evolve(10, &[], 2);

    let cp = Checkpoint::from_bytes(&bytes).unwrap();
    let mut resumed = Island::restore(&ps, problem(), spec, &cp).unwrap();
    let end2 = resumed.evolve(10, &[], 2);
    assert_eq!(end.stats, end2.stats);
    assert_eq!(straight.best().tri.triangles(), resumed.best().tri.triangles());
    assert_eq!(straight.checkpoint(), resumed.checkpoint());
    // Compact: well under 2 KB per point per individual.
    assert!(bytes.len() < 2048 * 100 * 50, "{} bytes", bytes.len());
}

#[test]
fn a_corrupt_checkpoint_is_refused_with_a_reason() {
    let ps = set(generate::uniform(30, 1));
    let island = Island::new(&ps, problem(), EvolveSpec::paper(), 1, 0);
    let mut cp = island.checkpoint();
    cp.population[3].0[0] = [0, 0, 1];
    assert!(Island::restore(&ps, problem(), EvolveSpec::paper(), &cp).is_err());
    assert!(Checkpoint::from_bytes(&[1, 2, 3]).is_err());
}

#[test]
fn archipelago_is_deterministic_for_every_topology() {
    let ps = set(generate::clusters(80, 2));
    for topology in [Topology::Ring, Topology::Full, Topology::Random] {
        let spec = ArchipelagoSpec { islands: 3, migration_interval: 4, migrants: 2, topology };
        let run = || {
            let mut a = Archipelago::new(&ps, problem(), EvolveSpec::default(), spec.clone(), 77);
            let r = a.run(&Termination::generations(12), |_| {});
            (r.best.tri.triangles().to_vec(), r.best.cost, r.stats)
        };
        assert_eq!(run(), run(), "{topology:?}");
    }
}

/// Every triangulation of a small point set, by brute force over edge subsets
/// of the right size (fine for 5 points).
fn all_triangulations(ps: &PointSet) -> Vec<Triangulation> {
    let n = ps.len() as u32;
    let pairs: Vec<(u32, u32)> = (0..n).flat_map(|a| (a + 1..n).map(move |b| (a, b))).collect();
    let mut out = Vec::new();
    for mask in 0u32..(1 << pairs.len()) {
        let edges: Vec<(u32, u32)> =
            pairs.iter().enumerate().filter(|(i, _)| mask & (1 << i) != 0).map(|(_, &p)| p).collect();
        if let Ok(t) = Triangulation::from_edges(ps.clone(), &edges) {
            out.push(t);
        }
    }
    out
}

#[test]
fn paper_fig2_min_weight_reaches_the_global_optimum() {
    let ps = set([(0.0, 0.0), (1.4, 4.5), (3.8, 4.9), (7.15, 3.1), (8.0, 0.0)].map(|(x, y)| Point::new(x, y)).to_vec());
    let all = all_triangulations(&ps);
    assert_eq!(all.len(), 5, "a convex pentagon has 5 triangulations");
    let optimum = all.iter().min_by(|a, b| weight(a).total_cmp(&weight(b))).unwrap().canonical_triangles();
    for seed in 0..5 {
        let mut a = Archipelago::new(&ps, problem(), EvolveSpec::paper(), ArchipelagoSpec::single(), seed);
        let r = a.run(&Termination::generations(100), |_| {});
        assert_eq!(r.best.tri.canonical_triangles(), optimum, "seed {seed}");
    }
}

/// A problem that raises `stop` at its `at`-th evaluation: a fault hook that
/// interrupts an island at a chosen point without any clock.
fn raising_at(at: usize, stop: StopFlag) -> Arc<dyn Problem> {
    let calls = std::sync::atomic::AtomicUsize::new(0);
    Arc::new(move |t: &Triangulation| {
        if calls.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1 == at {
            stop.raise(StopReason::Interrupted);
        }
        weight(t)
    })
}

#[test]
fn a_stop_during_initialization_leaves_a_complete_valid_population() {
    let ps = set(generate::uniform(80, 2));
    let stop = StopFlag::new();
    // Raised by member 0's evaluation: no other member is started.
    let spec = EvolveSpec { population: 12, ..test_spec() };
    let island = Island::new_until(&ps, raising_at(1, stop.clone()), spec, 3, 0, &stop);
    assert!(!island.init_complete());
    assert_eq!(island.population().len(), 12);
    let first = island.population()[0].tri.triangles().to_vec();
    for m in island.population() {
        m.tri.validate().unwrap();
        assert_eq!(m.tri.triangles(), first.as_slice());
    }
    let full = Island::new(&ps, problem(), EvolveSpec { population: 12, ..test_spec() }, 3, 0);
    assert!(full.init_complete());
    assert_eq!(full.population()[0].tri.triangles(), first.as_slice());
}

#[test]
fn an_interrupted_generation_is_discarded_whole_and_the_island_continues_identically() {
    let ps = set(generate::uniform(70, 5));
    let spec = EvolveSpec { population: 16, p_mutation: 0.05, ..EvolveSpec::default() };
    let mut straight = Island::new(&ps, problem(), spec.clone(), 4, 1);
    let all = straight.evolve(6, &[], 2);
    assert!(!all.interrupted);

    // 16 initial evaluations, then a few per generation: raise well inside
    // the run, after at least one whole generation.
    let stop = StopFlag::new();
    let mut cut = Island::new(&ps, raising_at(16 + 40, stop.clone()), spec, 4, 1);
    let first = cut.evolve_until(6, &[], 2, &stop);
    assert!(first.interrupted);
    assert!(stop.is_raised());
    let done = first.stats.len() as u64;
    assert!(done < 6, "the flag was raised during generation {}", done + 1);
    assert_eq!(cut.generation(), done);
    assert_eq!(first.stats[..], all.stats[..done as usize]);
    // The island is at a generation boundary: continuing gives the same run.
    let rest = cut.evolve(6 - done, &[], 2);
    assert_eq!(rest.stats[..], all.stats[done as usize..]);
    assert_eq!(cut.checkpoint(), straight.checkpoint());
}

#[test]
fn a_raised_flag_stops_an_archipelago_with_its_reason_and_best() {
    let ps = set(generate::uniform(50, 8));
    let stop = StopFlag::new();
    stop.raise(StopReason::TimeLimit);
    let spec = ArchipelagoSpec { islands: 2, ..ArchipelagoSpec::default() };
    let mut a = Archipelago::new_until(&ps, problem(), EvolveSpec::default(), spec, 1, &stop);
    let r = a.run_until(&Termination::generations(50), &stop, |_| {});
    assert_eq!(r.stop, StopReason::TimeLimit);
    assert_eq!(r.generations, 0);
    r.best.tri.validate().unwrap();
    assert!(r.best.cost <= r.initial_best.cost);
}
