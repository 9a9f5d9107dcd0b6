//! The run layer's promises, by counters and never by clocks: a stop raised
//! during initialization ends the run with its reason and a complete
//! population; seeded members come first and change nothing else; a run
//! resumed from any epoch boundary ends bit-identical to one never stopped.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use rand::SeedableRng;
use trivolve_evolve::{
    Archipelago, ArchipelagoCheckpoint, ArchipelagoSpec, EvolveSpec, InitKind, Island, Problem, RunResult, StopFlag,
    StopReason, Termination, Topology,
};
use trivolve_geom::{delaunay, generate, random_insertion, FlipPolicy, PointSet, Triangulation};

/// Total edge length: the paper's f_MW with s_i = 1.
fn weight(t: &Triangulation) -> f64 {
    t.edges()
        .map(|e| {
            let (a, b) = t.edge_vertices(e);
            t.points().point(a).distance(t.points().point(b))
        })
        .sum()
}

fn points(n: usize, seed: u64) -> PointSet {
    PointSet::new(generate::uniform(n, seed)).unwrap().points
}

/// A problem that raises `stop` with `reason` at its `at`-th evaluation.
fn raising_at(at: usize, stop: StopFlag, reason: StopReason) -> Arc<dyn Problem> {
    let calls = AtomicUsize::new(0);
    Arc::new(move |t: &Triangulation| {
        if calls.fetch_add(1, Ordering::SeqCst) + 1 == at {
            stop.raise(reason);
        }
        weight(t)
    })
}

#[test]
fn a_time_limit_raised_during_initialization_ends_the_run_with_time_limit_and_complete_populations() {
    let ps = points(90, 3);
    let stop = StopFlag::new();
    // 3 islands x 20 members: the 5th evaluation is inside initialization.
    let problem = raising_at(5, stop.clone(), StopReason::TimeLimit);
    let evolve = EvolveSpec { population: 20, ..EvolveSpec::default() };
    let spec = ArchipelagoSpec { islands: 3, ..ArchipelagoSpec::default() };
    let mut a = Archipelago::new_until(&ps, problem, evolve, spec, 9, &stop);
    assert!(a.islands().iter().any(|i| !i.init_complete()));
    for island in a.islands() {
        assert_eq!(island.population().len(), 20);
        for m in island.population() {
            m.tri.validate().unwrap();
        }
    }
    let r = a.run_until(&Termination::generations(100), &stop, |_| {});
    assert_eq!(r.stop, StopReason::TimeLimit);
    assert_eq!(r.generations, 0);
    r.best.tri.validate().unwrap();
    // An epoch cut short leaves no checkpoint to resume from.
    assert!(a.checkpoint().is_none());
}

#[test]
fn seeded_members_come_first_and_every_other_member_is_unchanged() {
    let ps = points(70, 4);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(99);
    let given = random_insertion(&ps, &mut rng, FlipPolicy::None);
    let problem: Arc<dyn Problem> = Arc::new(weight);
    for seed_delaunay in [false, true] {
        let spec = EvolveSpec { population: 8, seed_delaunay, ..EvolveSpec::paper() };
        let plain = Island::new(&ps, problem.clone(), spec.clone(), 5, 1);
        let seeded = Island::seeded_until(&ps, problem.clone(), spec, 5, 1, vec![given.clone()], &StopFlag::new());
        assert_eq!(seeded.population()[0].tri.triangles(), given.triangles());
        let first_generated = if seed_delaunay {
            assert_eq!(seeded.population()[1].tri.triangles(), delaunay(&ps).triangles());
            2
        } else {
            1
        };
        for k in first_generated..8 {
            assert_eq!(seeded.population()[k].tri.triangles(), plain.population()[k].tri.triangles(), "member {k}");
        }
    }
}

#[test]
fn a_warm_start_is_never_worse_than_the_given_mesh() {
    let ps = points(120, 6);
    let given = delaunay(&ps);
    let problem: Arc<dyn Problem> = Arc::new(weight);
    let evolve = EvolveSpec { population: 10, seed_delaunay: false, ..EvolveSpec::paper() };
    let spec = ArchipelagoSpec { islands: 2, migration_interval: 3, migrants: 1, topology: Topology::Ring };
    let mut a = Archipelago::seeded_until(&ps, problem, evolve, spec, 2, vec![vec![given.clone()]], &StopFlag::new());
    let r = a.run(&Termination::generations(6), |_| {});
    assert!(r.best.cost <= weight(&given));
    assert!(r.initial_best.cost <= weight(&given));
}

#[test]
fn perturbed_delaunay_members_are_valid_distinct_and_reproducible() {
    let ps = points(200, 7);
    let spec = EvolveSpec {
        population: 6,
        seed_delaunay: false,
        init: InitKind::PerturbedDelaunay { p_flip: 0.2 },
        validate_individuals: true,
        ..EvolveSpec::paper()
    };
    let problem: Arc<dyn Problem> = Arc::new(weight);
    let a = Island::new(&ps, problem.clone(), spec.clone(), 3, 0);
    let b = Island::new(&ps, problem, spec, 3, 0);
    let d = delaunay(&ps);
    for (m, n) in a.population().iter().zip(b.population()) {
        m.tri.validate().unwrap();
        assert_eq!(m.tri.triangles(), n.tri.triangles());
        assert_ne!(m.tri.canonical_triangles(), d.canonical_triangles());
    }
    assert_ne!(a.population()[0].tri.canonical_triangles(), a.population()[1].tri.canonical_triangles());
}

fn key(r: &RunResult) -> (Vec<[u32; 3]>, f64, u64, StopReason, Vec<Vec<trivolve_evolve::GenerationStats>>) {
    (r.best.tri.triangles().to_vec(), r.best.cost, r.generations, r.stop, r.stats.clone())
}

#[test]
fn a_run_resumed_from_any_epoch_boundary_ends_bit_identical() {
    let ps = points(80, 8);
    let problem: Arc<dyn Problem> = Arc::new(weight);
    let evolve = EvolveSpec { population: 12, p_mutation: 0.02, ..EvolveSpec::default() };
    let spec = ArchipelagoSpec { islands: 3, migration_interval: 3, migrants: 2, topology: Topology::Random };
    let termination = Termination::generations(14);
    let mut straight = Archipelago::new(&ps, problem.clone(), evolve.clone(), spec.clone(), 21);
    let mut checkpoints: Vec<ArchipelagoCheckpoint> = Vec::new();
    let whole = straight.run_observed(&termination, &StopFlag::new(), |view, p| {
        assert!(p.at_boundary);
        checkpoints.push(view.checkpoint().unwrap());
    });
    assert_eq!(checkpoints.len(), 5, "epochs of 3, 3, 3, 3, 2 generations");
    assert_eq!(checkpoints.last().unwrap().stopped, Some(StopReason::Generations));
    assert_eq!(straight.checkpoint().as_ref(), checkpoints.last());
    for (e, cp) in checkpoints.iter().enumerate() {
        // Through bytes, as the CLI stores it.
        let bytes = postcard::to_stdvec(cp).unwrap();
        let cp: ArchipelagoCheckpoint = postcard::from_bytes(&bytes).unwrap();
        let mut resumed = Archipelago::restore(&ps, problem.clone(), evolve.clone(), &cp).unwrap();
        let r = resumed.run_until(&termination, &StopFlag::new(), |_| {});
        assert_eq!(key(&r), key(&whole), "resumed after epoch {}", e + 1);
        assert_eq!(r.initial_best.cost, whole.initial_best.cost);
    }
}

#[test]
fn a_checkpoint_of_other_points_is_refused() {
    let ps = points(60, 1);
    let problem: Arc<dyn Problem> = Arc::new(weight);
    let evolve = EvolveSpec { population: 6, ..EvolveSpec::default() };
    let spec = ArchipelagoSpec { islands: 2, migration_interval: 2, migrants: 1, topology: Topology::Ring };
    let mut a = Archipelago::new(&ps, problem.clone(), evolve.clone(), spec, 1);
    a.run(&Termination::generations(4), |_| {});
    let cp = a.checkpoint().unwrap();
    let other = points(60, 2);
    assert!(Archipelago::restore(&other, problem.clone(), evolve.clone(), &cp).is_err());
    let bigger = EvolveSpec { population: 7, ..evolve };
    assert!(Archipelago::restore(&ps, problem, bigger, &cp).is_err());
}
