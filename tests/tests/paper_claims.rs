//! The paper's claims that can be checked without timing, end to end:
//! geometry, criteria and the optimizer together.

use trivolve_baselines::for_each_triangulation;
use trivolve_criteria::{Criterion, Objective};
use trivolve_evolve::{optimize, RunSpec};
use trivolve_geom::{delaunay, generate, Point, PointSet, Triangulation};

fn set(points: Vec<Point>) -> PointSet {
    PointSet::new(points).expect("valid points").points
}

/// Every triangulation of a small point set (the baselines' exhaustive
/// enumeration, itself checked against the Catalan and grid counts).
fn all_triangulations(ps: &PointSet) -> Vec<Triangulation> {
    let mut out = Vec::new();
    for_each_triangulation(ps, |t| out.push(t.clone())).expect("a small point set");
    out
}

#[test]
fn fig2_min_weight_finds_the_global_optimum_that_local_flips_miss() {
    let ps = set([(0.0, 0.0), (1.4, 4.5), (3.8, 4.9), (7.15, 3.1), (8.0, 0.0)].map(|(x, y)| Point::new(x, y)).to_vec());
    let objective = Objective::parse("mw").unwrap();
    let all = all_triangulations(&ps);
    assert_eq!(all.len(), 5);
    let best = all.iter().min_by(|a, b| objective.cost(a).total_cmp(&objective.cost(b))).unwrap();
    for seed in 0..5 {
        let (r, _) = optimize(&ps, &RunSpec::paper(objective.clone(), seed), |_| {});
        assert_eq!(r.best.tri.canonical_triangles(), best.canonical_triangles(), "seed {seed}");
    }
}

#[test]
fn mw_on_small_sets_matches_brute_force() {
    let objective = Objective::parse("mw").unwrap();
    for seed in 0..4 {
        let ps = set(generate::uniform(7, seed));
        let optimum = all_triangulations(&ps).iter().map(|t| objective.cost(t)).fold(f64::INFINITY, f64::min);
        let (r, _) = optimize(&ps, &RunSpec::paper(objective.clone(), seed), |_| {});
        assert!((r.best.cost - optimum).abs() <= 1e-9 * optimum.abs(), "seed {seed}: {} vs {optimum}", r.best.cost);
    }
}

#[test]
fn maxmin_angle_reaches_the_delaunay_min_angle() {
    let objective = Objective::parse("mamia").unwrap();
    for seed in 0..3 {
        let ps = set(generate::uniform(20, 100 + seed));
        let target = Criterion::Mamia.evaluate(&delaunay(&ps));
        let mut spec = RunSpec::paper(objective.clone(), seed);
        spec.termination.generations = 200;
        let (r, _) = optimize(&ps, &spec, |_| {});
        let reached = Criterion::Mamia.evaluate(&r.best.tri);
        assert!((reached - target).abs() <= 1e-9 * target, "seed {seed}: {reached} vs Delaunay {target}");
    }
}

#[test]
fn every_generation_keeps_the_best_ever_and_valid_members() {
    let ps = set(generate::gaussian(40, 5));
    let objective = Objective::parse("0.33*mw + 0.33*mimas + 0.33*mamis").unwrap();
    let mut spec = RunSpec::paper(objective, 3);
    spec.evolve.validate_individuals = true;
    spec.termination.generations = 40;
    let (r, _) = optimize(&ps, &spec, |_| {});
    // Costs priced by deltas are re-priced in full at every epoch's end,
    // which can move the best by a few ulps (1e-9 relative at most).
    for w in r.stats[0].windows(2) {
        assert!(w[1].best_ever <= w[0].best_ever + 1e-9 * w[0].best_ever.abs(), "{w:?}");
    }
    assert!(r.stats[0].last().unwrap().best_ever < r.stats[0][0].best_ever, "the best improves");
    r.best.tri.validate().unwrap();
}
