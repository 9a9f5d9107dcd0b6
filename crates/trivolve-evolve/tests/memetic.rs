//! The memetic operators' promises: thread-count independence, bit-identical
//! checkpoint restore, full-evaluation prices on everything that leaves an
//! island, validity, and the paper preset untouched.

use std::sync::Arc;

use trivolve_criteria::{Evaluator, Objective};
use trivolve_evolve::{Checkpoint, EvolveSpec, InitKind, Island, LocalSearch, Problem};
use trivolve_geom::{delaunay, generate, PointSet, Triangulation};

fn set(n: usize, seed: u64) -> PointSet {
    PointSet::new(generate::uniform(n, seed)).unwrap().points
}

fn eval(ps: &PointSet, text: &str) -> Arc<Evaluator> {
    Arc::new(Evaluator::with_reference(&Objective::parse(text).unwrap(), &delaunay(ps)))
}

const OBJECTIVES: [&str; 4] = ["mw", "0.33*mw + 0.33*mimas + 0.33*mamis", "mamia", "mw*mimas*mamis"];

fn spec() -> EvolveSpec {
    EvolveSpec {
        population: 12,
        p_crossover: 0.5,
        p_mutation: 0.02,
        validate_individuals: true,
        ..EvolveSpec::default()
    }
}

/// Both ways the default preset builds its members: random insertion, and
/// (from 5,000 points) perturbations of one descended Delaunay triangulation.
fn specs() -> [EvolveSpec; 2] {
    [spec(), EvolveSpec { init: InitKind::PerturbedDelaunay { p_flip: 0.1 }, ..spec() }]
}

type Snapshot = (Vec<[u32; 3]>, u64, Vec<u64>);

fn snapshot(island: &Island<Evaluator>) -> Snapshot {
    (
        island.best().tri.triangles().to_vec(),
        island.best().cost.to_bits(),
        island.population().iter().map(|m| m.cost.to_bits()).collect(),
    )
}

#[test]
fn memetic_islands_are_reproducible_and_thread_count_independent() {
    let ps = set(90, 1);
    for (text, spec) in OBJECTIVES.iter().flat_map(|t| specs().map(|s| (t, s))) {
        let problem = eval(&ps, text);
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut island = Island::new(&ps, problem.clone(), spec.clone(), 5, 2);
                island.evolve(6, &[], 2);
                snapshot(&island)
            })
        };
        let one = run(1);
        assert_eq!(one, run(1), "{text}");
        assert_eq!(one, run(3), "{text}");
    }
}

#[test]
fn a_memetic_island_restored_from_a_checkpoint_continues_bit_identically() {
    let ps = set(80, 4);
    for (text, spec) in OBJECTIVES.iter().flat_map(|t| specs().map(|s| (t, s))) {
        let problem = eval(&ps, text);
        let mut straight = Island::new(&ps, problem.clone(), spec.clone(), 9, 1);
        straight.evolve(4, &[], 2);
        let bytes = straight.checkpoint().to_bytes().unwrap();
        let end = straight.evolve(4, &[], 2);
        let cp = Checkpoint::from_bytes(&bytes).unwrap();
        let mut resumed = Island::restore(&ps, problem, spec, &cp).unwrap();
        let end2 = resumed.evolve(4, &[], 2);
        assert_eq!(end.stats, end2.stats, "{text}");
        assert_eq!(snapshot(&straight), snapshot(&resumed), "{text}");
    }
}

#[test]
fn emigrants_and_the_best_carry_full_evaluation_costs() {
    let ps = set(100, 2);
    for (text, spec) in OBJECTIVES.iter().flat_map(|t| specs().map(|s| (t, s))) {
        let problem = eval(&ps, text);
        let mut island = Island::new(&ps, problem.clone(), spec, 3, 0);
        let epoch = island.evolve(5, &[], 3);
        // What the cluster's coordinator checks: the best equals the last statistics.
        assert_eq!(island.best().cost.to_bits(), epoch.stats.last().unwrap().best_ever.to_bits(), "{text}");
        for m in epoch.elites.iter().chain([island.best()]) {
            assert_eq!(m.cost.to_bits(), problem.cost(&m.tri).to_bits(), "{text}");
            m.tri.validate().unwrap();
        }
    }
}

#[test]
fn the_paper_operators_without_pricing_ignore_the_incremental_path() {
    // The paper's operators with full evaluations, through the evaluator and
    // through a plain closure (no incremental path): the same bytes.
    let ps = set(70, 6);
    let problem = eval(&ps, "0.33*mw + 0.33*mimas + 0.33*mamis");
    let p2 = problem.clone();
    let closure: Arc<dyn Problem> = Arc::new(move |t: &Triangulation| p2.cost(t));
    let spec = EvolveSpec { local: LocalSearch::off(), ..EvolveSpec::paper() };
    let mut a = Island::new(&ps, problem, spec.clone(), 8, 0);
    let mut b = Island::new(&ps, closure, spec, 8, 0);
    assert_eq!(a.evolve(10, &[], 2).stats, b.evolve(10, &[], 2).stats);
    assert_eq!(a.best().tri.triangles(), b.best().tri.triangles());
    // The preset prices mutations by deltas and runs no operator.
    assert_eq!(EvolveSpec::paper().local, LocalSearch { incremental: true, ..LocalSearch::off() });
    assert!(!EvolveSpec::paper().local.operators_active());
}

#[test]
fn the_paper_preset_prices_members_like_a_full_evaluation() {
    // Priced by deltas, every member's recorded cost is its full evaluation
    // to 1e-9 relative, and what leaves an epoch (best, elites) is re-priced
    // exactly; the same seed gives the same bytes.
    let ps = set(120, 2);
    let problem = eval(&ps, "0.33*mw + 0.33*mimas + 0.33*mamis");
    let run = || {
        let mut island = Island::new(&ps, problem.clone(), EvolveSpec::paper(), 3, 0);
        let epoch = island.evolve(20, &[], 3);
        for m in island.population() {
            let full = problem.cost(&m.tri);
            assert!((m.cost - full).abs() <= 1e-9 * full.abs(), "{} vs {full}", m.cost);
        }
        for e in &epoch.elites {
            assert_eq!(e.cost, problem.cost(&e.tri));
        }
        assert_eq!(island.best().cost, problem.cost(&island.best().tri));
        (epoch.stats, island.best().tri.triangles().to_vec())
    };
    assert_eq!(run(), run());
}

#[test]
fn local_search_beats_the_same_island_without_it_on_min_weight() {
    let ps = set(150, 3);
    let problem = eval(&ps, "mw");
    let run = |local: LocalSearch| {
        let spec = EvolveSpec { local, ..EvolveSpec::default() };
        let mut island = Island::new(&ps, problem.clone(), spec, 1, 0);
        island.evolve(10, &[], 1);
        island.best().cost
    };
    let (with, without) = (run(LocalSearch::default()), run(LocalSearch::off()));
    assert!(with < without, "{with} vs {without}");
}

#[test]
fn perturbed_members_are_distinct_and_priced_like_a_full_evaluation() {
    let ps = set(150, 3);
    for text in OBJECTIVES {
        let problem = eval(&ps, text);
        let spec = EvolveSpec { seed_delaunay: true, ..specs()[1].clone() };
        let island = Island::new(&ps, problem.clone(), spec, 4, 0);
        let pop = island.population();
        for m in pop {
            m.tri.validate().unwrap();
            let full = problem.cost(&m.tri);
            assert!((m.cost - full).abs() <= 1e-9 * full.abs().max(1e-12), "{text}: {} vs {full}", m.cost);
        }
        // On `mw` the perturbations end at different local optima. (On the
        // paper's objective at this size all 12 descend to one: the
        // population starts without diversity there.)
        if text == "mw" {
            let distinct: std::collections::BTreeSet<_> = pop.iter().map(|m| m.tri.canonical_triangles()).collect();
            assert!(distinct.len() >= pop.len() / 2, "{text}: {} distinct of {}", distinct.len(), pop.len());
        }
        // The Delaunay member descends from Delaunay: no worse than it.
        assert!(pop[0].cost <= problem.cost(&delaunay(&ps)) + 1e-9, "{text}");
    }
}
