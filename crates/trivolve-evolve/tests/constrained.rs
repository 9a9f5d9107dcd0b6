//! The optimizer on domains (issue 20 item 3): no operator loses a
//! constrained segment or leaves the domain (random small domains: a square
//! with holes, breaklines in the hull, a non-convex boundary; random seeds
//! and specs), runs are thread-count independent, and a run resumed from a
//! checkpoint ends bit-identical.

use std::sync::Arc;

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trivolve_criteria::{Criterion, Evaluator, Objective, Term};
use trivolve_evolve::crossover::crossover;
use trivolve_evolve::pareto::{optimize_pareto, Criteria, ParetoResult, ParetoSpec, Selection};
use trivolve_evolve::{
    Archipelago, ArchipelagoCheckpoint, ArchipelagoSpec, CrossoverKind, EvolveSpec, InitKind, Island, LocalSearch,
    Region, RunResult, StopFlag, Termination, Topology,
};
use trivolve_geom::{constrained_delaunay, DomainSpec, Fill, Point, PointSet, Triangulation};

/// Points strictly inside `keep`, drawn uniformly in `[lo, hi]^2`.
fn inner_points(rng: &mut ChaCha8Rng, count: usize, lo: f64, hi: f64, keep: impl Fn(f64, f64) -> bool) -> Vec<Point> {
    let mut out = Vec::new();
    while out.len() < count {
        let (x, y) = (rng.random_range(lo..hi), rng.random_range(lo..hi));
        if keep(x, y) {
            out.push(Point::new(x, y));
        }
    }
    out
}

fn ring(first: u32, count: u32) -> Vec<[u32; 2]> {
    (0..count).map(|k| [first + k, first + (k + 1) % count]).collect()
}

fn square(cx: f64, cy: f64, r: f64) -> Vec<Point> {
    vec![Point::new(cx - r, cy - r), Point::new(cx + r, cy - r), Point::new(cx + r, cy + r), Point::new(cx - r, cy + r)]
}

/// The square [0, 10]^2 with two square holes (sizes drawn) and points between.
fn square_with_holes(rng: &mut ChaCha8Rng, inner: usize) -> Triangulation {
    let (r1, r2) = (rng.random_range(0.6..1.4), rng.random_range(0.6..1.4));
    let mut pts = square(5.0, 5.0, 5.0);
    pts.extend(square(3.0, 3.0, r1));
    pts.extend(square(7.0, 7.0, r2));
    let mut segments = ring(0, 4);
    segments.extend(ring(4, 4));
    segments.extend(ring(8, 4));
    let clear = |x: f64, y: f64, cx: f64, cy: f64, r: f64| (x - cx).abs() > r + 0.1 || (y - cy).abs() > r + 0.1;
    pts.extend(inner_points(rng, inner, 0.1, 9.9, |x, y| clear(x, y, 3.0, 3.0, r1) && clear(x, y, 7.0, 7.0, r2)));
    let spec = DomainSpec { segments, holes: vec![Point::new(3.0, 3.0), Point::new(7.0, 7.0)], fill: Fill::Enclosed };
    constrained_delaunay(&PointSet::new(pts).unwrap().points, &spec).unwrap()
}

/// Points in the unit square with two breaklines that must be edges (the
/// hull is the boundary).
fn breaklines(rng: &mut ChaCha8Rng, inner: usize) -> Triangulation {
    let y = rng.random_range(0.2..0.8);
    let mut pts = vec![Point::new(0.1, y), Point::new(0.6, y), Point::new(0.7, 0.1), Point::new(0.7, 0.9)];
    pts.extend(inner_points(rng, inner, 0.0, 1.0, |_, _| true));
    let spec = DomainSpec { segments: vec![[0, 1], [2, 3]], holes: Vec::new(), fill: Fill::ConvexHull };
    constrained_delaunay(&PointSet::new(pts).unwrap().points, &spec).unwrap()
}

/// A non-convex L-shaped boundary.
fn l_shape(rng: &mut ChaCha8Rng, inner: usize) -> Triangulation {
    let arm = rng.random_range(3.0..6.0);
    let mut pts = vec![
        Point::new(0.0, 0.0),
        Point::new(10.0, 0.0),
        Point::new(10.0, arm),
        Point::new(arm, arm),
        Point::new(arm, 10.0),
        Point::new(0.0, 10.0),
    ];
    pts.extend(inner_points(rng, inner, 0.1, 9.9, |x, y| x < arm - 0.1 || y < arm - 0.1));
    let spec = DomainSpec { segments: ring(0, 6), holes: Vec::new(), fill: Fill::Enclosed };
    constrained_delaunay(&PointSet::new(pts).unwrap().points, &spec).unwrap()
}

/// The square [0, 10]^2 whose boundary passes through (10, 5), and a
/// diamond hole with that vertex: the hole touches the boundary there.
fn hole_touching_the_boundary(rng: &mut ChaCha8Rng, inner: usize) -> Triangulation {
    let w = rng.random_range(1.5..3.0);
    let mut pts = vec![
        Point::new(0.0, 0.0),
        Point::new(10.0, 0.0),
        Point::new(10.0, 5.0),
        Point::new(10.0, 10.0),
        Point::new(0.0, 10.0),
        Point::new(10.0 - w, 5.0 - w),
        Point::new(10.0 - 2.0 * w, 5.0),
        Point::new(10.0 - w, 5.0 + w),
    ];
    let mut segments = ring(0, 5);
    segments.extend([[2, 5], [5, 6], [6, 7], [7, 2]]);
    pts.extend(inner_points(rng, inner, 0.1, 9.9, |x, y| (x - (10.0 - w)).abs() + (y - 5.0).abs() > w + 0.1));
    let spec = DomainSpec { segments, holes: vec![Point::new(10.0 - w, 5.0)], fill: Fill::Enclosed };
    constrained_delaunay(&PointSet::new(pts).unwrap().points, &spec).unwrap()
}

/// The kinds of domain the tests draw from.
const DOMAIN_KINDS: usize = 4;

fn domain(kind: usize, seed: u64, inner: usize) -> Triangulation {
    let rng = &mut ChaCha8Rng::seed_from_u64(seed);
    match kind % DOMAIN_KINDS {
        0 => square_with_holes(rng, inner),
        1 => breaklines(rng, inner),
        2 => l_shape(rng, inner),
        _ => hole_touching_the_boundary(rng, inner),
    }
}

const OBJECTIVES: [&str; 4] = ["mw", "0.5*mw + 0.5*mamis", "mamia", "mw*mimas"];

fn problem(cdt: &Triangulation, text: &str) -> Arc<Evaluator> {
    Arc::new(Evaluator::with_reference(&Objective::parse(text).unwrap(), cdt))
}

/// `t` triangulates the domain of `cdt`: the same domain, every segment an
/// edge, every triangle inside (`validate` against the domain).
fn assert_in_domain(t: &Triangulation, cdt: &Triangulation, what: &str) {
    let (d, want) = (t.domain().unwrap_or_else(|| panic!("{what}: the domain is lost")), cdt.domain().unwrap());
    assert_eq!(d.segments(), want.segments(), "{what}");
    assert_eq!(d.holes(), want.holes(), "{what}");
    t.validate().unwrap_or_else(|e| panic!("{what}: {e}"));
    assert_eq!(t.num_triangles(), cdt.num_triangles(), "{what}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Every member of every island, after a run with random operators,
    /// still triangulates the domain with all its segments.
    #[test]
    fn the_optimizer_never_loses_a_constraint(
        kind in 0usize..DOMAIN_KINDS,
        seed in any::<u64>(),
        objective in 0usize..OBJECTIVES.len(),
        full in any::<bool>(),
        memetic in any::<bool>(),
        perturbed in any::<bool>(),
        p_mutation in 0.0f64..0.3,
    ) {
        let cdt = domain(kind, seed, 25);
        let evolve = EvolveSpec {
            population: 8,
            p_crossover: 0.8,
            p_mutation,
            crossover: if full { CrossoverKind::Full } else { CrossoverKind::Reduced },
            init: if perturbed { InitKind::PerturbedDelaunay { p_flip: 0.3 } } else { InitKind::RandomInsertion },
            local: if memetic { LocalSearch::default() } else { LocalSearch::off() },
            validate_individuals: true,
            ..EvolveSpec::default()
        };
        let spec = ArchipelagoSpec { islands: 2, migration_interval: 2, migrants: 1, topology: Topology::Ring };
        let mut arch = Archipelago::new(Region::Domain(&cdt), problem(&cdt, OBJECTIVES[objective]), evolve, spec, seed);
        let r = arch.run(&Termination::generations(6), |_| {});
        assert_in_domain(&r.best.tri, &cdt, "the best");
        for (i, island) in arch.islands().iter().enumerate() {
            for (k, m) in island.population().iter().enumerate() {
                assert_in_domain(&m.tri, &cdt, &format!("island {i} member {k}"));
            }
        }
    }
}

/// The crossover of two members of a domain keeps the domain, and on
/// parents that differ the children take from both (they are not copies):
/// also where a hole touches the boundary (a vertex of both, domain kind 3),
/// complete children are assembled from whole triangles of both parents and
/// the full crossover never falls back to copying a parent (the outcome's
/// `copied`).
#[test]
fn crossover_children_of_a_domain_keep_it_and_mix_their_parents() {
    for kind in 0..DOMAIN_KINDS {
        let cdt = domain(kind, 7, 60);
        let region = Region::Domain(&cdt);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (mut made, mut assembled, mut mixed, mut incomplete, mut copied) = (0, 0, 0, 0, 0);
        for _ in 0..40 {
            let f = region.random_member(Default::default(), &mut rng);
            let m = region.random_member(Default::default(), &mut rng);
            for ck in [CrossoverKind::Reduced, CrossoverKind::Full] {
                let out = crossover(&f, &m, ck, &mut rng);
                incomplete += out.incomplete;
                copied += out.copied;
                if ck == CrossoverKind::Full {
                    assert!(out.children.iter().all(Option::is_some), "domain {kind}: the full crossover completes");
                }
                for c in out.children.iter().flatten() {
                    assert_in_domain(&c.tri, &cdt, &format!("domain {kind} child"));
                    made += 1;
                    assembled += usize::from(c.kept.is_some());
                    let tris = c.tri.canonical_triangles();
                    mixed += usize::from(tris != f.canonical_triangles() && tris != m.canonical_triangles());
                }
            }
        }
        let counts = format!(
            "domain {kind}: {made} children, {assembled} assembled, {mixed} mixed, {incomplete} incomplete, {copied} copied"
        );
        assert_eq!(copied, 0, "{counts}");
        assert!(made > 40 && assembled > 20 && 2 * mixed > made, "{counts}");
    }
}

/// Random members of a domain differ from each other and from the
/// constrained Delaunay triangulation.
#[test]
fn random_members_of_a_domain_are_diverse() {
    for kind in 0..3 {
        let cdt = domain(kind, 2, 40);
        let region = Region::Domain(&cdt);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let a = region.random_member(Default::default(), &mut rng);
        let b = region.random_member(Default::default(), &mut rng);
        assert_in_domain(&a, &cdt, "a");
        assert_in_domain(&b, &cdt, "b");
        assert_ne!(a.canonical_triangles(), b.canonical_triangles(), "domain {kind}");
        assert_ne!(a.canonical_triangles(), cdt.canonical_triangles(), "domain {kind}");
    }
}

fn key(r: &RunResult) -> (Vec<[u32; 3]>, u64, u64, Vec<Vec<trivolve_evolve::GenerationStats>>) {
    (r.best.tri.triangles().to_vec(), r.best.cost.to_bits(), r.generations, r.stats.clone())
}

fn run_spec() -> (EvolveSpec, ArchipelagoSpec) {
    let evolve = EvolveSpec { population: 10, p_crossover: 0.6, p_mutation: 0.05, ..EvolveSpec::default() };
    let spec = ArchipelagoSpec { islands: 3, migration_interval: 3, migrants: 2, topology: Topology::Random };
    (evolve, spec)
}

#[test]
fn runs_on_a_domain_do_not_depend_on_the_thread_count() {
    for kind in 0..3 {
        let cdt = domain(kind, 11, 50);
        let problem = problem(&cdt, "0.5*mw + 0.5*mamis");
        let (evolve, spec) = run_spec();
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut a = Archipelago::new(Region::Domain(&cdt), problem.clone(), evolve.clone(), spec.clone(), 5);
                key(&a.run(&Termination::generations(7), |_| {}))
            })
        };
        assert_eq!(run(1), run(2), "domain {kind}");
    }
}

#[test]
fn a_run_on_a_domain_resumed_from_any_epoch_boundary_ends_bit_identical() {
    let cdt = domain(0, 4, 50);
    let problem = problem(&cdt, "mw");
    let (evolve, spec) = run_spec();
    let termination = Termination::generations(8);
    let mut straight = Archipelago::new(Region::Domain(&cdt), problem.clone(), evolve.clone(), spec, 21);
    let mut checkpoints: Vec<ArchipelagoCheckpoint> = Vec::new();
    let whole = straight.run_observed(&termination, &StopFlag::new(), |view, _| {
        checkpoints.push(view.checkpoint().unwrap());
    });
    assert_eq!(checkpoints.len(), 3, "epochs of 3, 3, 2 generations");
    for (e, cp) in checkpoints.iter().enumerate() {
        let bytes = postcard::to_stdvec(cp).unwrap();
        let cp: ArchipelagoCheckpoint = postcard::from_bytes(&bytes).unwrap();
        let mut resumed = Archipelago::restore(Region::Domain(&cdt), problem.clone(), evolve.clone(), &cp).unwrap();
        let r = resumed.run_until(&termination, &StopFlag::new(), |_| {});
        assert_eq!(key(&r), key(&whole), "resumed after epoch {}", e + 1);
        assert_in_domain(&r.best.tri, &cdt, "the resumed best");
    }
    // The same checkpoint on the points alone (the convex hull) is refused:
    // its members do not cover the hull.
    let cp = checkpoints.last().unwrap();
    assert!(Archipelago::restore(cdt.points(), problem, evolve, cp).is_err());
}

/// An island restored from its checkpoint continues bit-identically on a
/// domain (the members' states are rebuilt, the domain reattached).
#[test]
fn an_island_of_a_domain_restores_bit_identically() {
    let cdt = domain(2, 9, 40);
    let problem = problem(&cdt, "0.5*mw + 0.5*mamis");
    let (evolve, _) = run_spec();
    let mut straight = Island::new(Region::Domain(&cdt), problem.clone(), evolve.clone(), 3, 1);
    straight.evolve(3, &[], 2);
    let cp = straight.checkpoint();
    let mut resumed = Island::restore(Region::Domain(&cdt), problem, evolve, &cp).unwrap();
    let (a, b) = (straight.evolve(4, &[], 2), resumed.evolve(4, &[], 2));
    assert_eq!(a.stats, b.stats);
    assert_eq!(straight.best().tri.triangles(), resumed.best().tri.triangles());
    assert_in_domain(&resumed.best().tri, &cdt, "the restored island's best");
}

/// `optimize --pareto` on a domain: every member of the front triangulates
/// the domain with all its segments, and the front is the same on one and
/// two threads.
#[test]
fn a_pareto_front_on_a_domain_keeps_every_segment_and_is_the_same_on_one_and_two_threads() {
    for kind in 0..DOMAIN_KINDS {
        let cdt = domain(kind, 5, 30);
        let terms = vec![Term::new(Criterion::Mw), Term::new(Criterion::Mamis)];
        let criteria = Arc::new(Criteria::new(terms, &cdt).unwrap());
        let (mut evolve, archipelago) = run_spec();
        evolve.validate_individuals = true;
        let spec = ParetoSpec { evolve, archipelago, generations: 6, seed: 4, selection: Selection::default() };
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                optimize_pareto(Region::Domain(&cdt), criteria.clone(), &spec, &[], &StopFlag::new(), |_| {})
            })
        };
        let key = |r: &ParetoResult| -> Vec<(Vec<u64>, Vec<[u32; 3]>)> {
            r.front.iter().map(|m| (m.raw.iter().map(|v| v.to_bits()).collect(), m.tri.triangles().to_vec())).collect()
        };
        let (one, two) = (run(1), run(2));
        assert!(!one.front.is_empty());
        for (i, m) in one.front.iter().enumerate() {
            assert_in_domain(&m.tri, &cdt, &format!("domain {kind} front member {i}"));
        }
        assert_eq!(key(&one), key(&two), "domain {kind}");
    }
}
