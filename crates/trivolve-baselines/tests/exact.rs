//! The integer program (feature `exact`) against the enumeration oracle.
//!
//! On every set the exhaustive search can do, the integer program's optimum
//! equals the exhaustive one for each criterion alone and for mixtures (the
//! paper's objectives, regions, direction weights, extremes mixed with sums);
//! a convex polygon's optimum equals the polygon DP's; pruning is applied
//! only where its proof holds; a time-limited solve never reports a lower
//! bound above the cost of what it returns; products are refused.

#![cfg(feature = "exact")]

mod common;

use common::*;
use trivolve_baselines::{
    convex_dp, costs_agree, exhaustive, ip_optimum, ip_relaxation_bound, solve_with, BaselineError, IpOptions, Method,
    Pruning, SolveOptions,
};
use trivolve_criteria::{Criterion, Objective};
use trivolve_geom::{generate, PointSet};

fn opts() -> IpOptions {
    IpOptions::default()
}

/// Random and degenerate sets of 3 to 12 points.
fn small_sets() -> Vec<(String, PointSet)> {
    let mut v: Vec<(String, PointSet)> = Vec::new();
    for (n, seed) in [(3, 1), (4, 2), (6, 3), (7, 4), (8, 5), (9, 6), (10, 7), (11, 8), (12, 9)] {
        v.push((format!("uniform {n}/{seed}"), set(generate::uniform(n, seed))));
    }
    v.push(("clusters 10".into(), set(generate::clusters(10, 3))));
    v.push(("ring 11 with 2 inside".into(), ring(11, 2, 15)));
    for (name, ps) in degenerate_small() {
        v.push((name.to_string(), ps));
    }
    v
}

fn check(name: &str, ps: &PointSet, o: &Objective) {
    let best = exhaustive(ps, o).unwrap();
    let ip = ip_optimum(ps, o, &opts()).unwrap();
    ip.triangulation.validate().unwrap();
    assert!(ip.certified, "{name}, {o}: not certified");
    assert_eq!(ip.lower_bound, Some(ip.cost), "{name}, {o}");
    assert!(costs_agree(ip.cost, best.cost), "{name}, {o}: ip {} vs exhaustive {}", ip.cost, best.cost);
}

#[test]
fn ip_equals_exhaustive_for_every_criterion_alone() {
    for (name, ps) in small_sets() {
        for c in Criterion::ALL {
            check(&name, &ps, &Objective::single(c));
        }
    }
}

#[test]
fn ip_equals_exhaustive_for_mixtures_regions_and_direction_weights() {
    let mut objectives: Vec<Objective> = decomposable_objectives();
    for text in [
        "0.33*mw + 0.33*mimas + 0.33*mamis; normalize=reference",
        "mw + mamia",
        "mimaa + 0.1*msr",
        "maxe + mine + mw",
        "0.5*mimar + 0.5*maxaspect + 0.2*minheight",
        "maxecc + mamir; normalize=reference",
        "mamia{x<0.3} + mw",
        "mine{box(0.2,0.2,0.8,0.8)} + 0.01*mw",
        "minheight{y>0.5} + maxe{y<0.5}",
        "mw[dir=30..50:0.1] + mimas{x<0.5} + mine[dir=0..45:2]",
        "maxe[dir=0..90:3] + mamis{x>=0.5}",
    ] {
        objectives.push(Objective::parse(text).unwrap());
    }
    for (name, ps) in small_sets().into_iter().filter(|(_, ps)| ps.len() >= 6) {
        for o in &objectives {
            check(&name, &ps, o);
        }
    }
}

#[test]
fn ip_equals_the_polygon_dp_on_convex_polygons() {
    for (n, seed) in [(14, 1), (20, 2)] {
        let ps = convex(n, seed);
        for o in decomposable_objectives() {
            let (_, dp) = convex_dp(&ps, &o).unwrap();
            let ip = ip_optimum(&ps, &o, &opts()).unwrap();
            assert!(ip.certified && costs_agree(ip.cost, dp), "convex {n}, {o}: ip {} vs dp {dp}", ip.cost);
        }
    }
}

#[test]
fn pruning_is_applied_only_to_positive_multiples_of_the_plain_weight() {
    let ps = set(generate::uniform(40, 11));
    for (text, pruned) in [
        ("mw", true),
        ("3*mw; normalize=reference", true),
        ("mimas", false),
        ("mamis", false),
        ("mw + mimas", false),
        ("mw[dir=30..50:0.1]", false),
        ("mw{x<0.5}", false),
        ("maxe", false),
        ("0*mw", false),
    ] {
        let o = Objective::parse(text).unwrap();
        let r = ip_optimum(&ps, &o, &opts()).unwrap();
        let want = if pruned { Pruning::MinWeight } else { Pruning::None };
        assert_eq!(r.stats.pruning, want, "{text}");
        assert!(r.certified, "{text}");
    }
    // The pruned model is smaller, and its optimum is the exact MWT's.
    let mw = Objective::single(Criterion::Mw);
    let pruned = ip_optimum(&ps, &mw, &opts()).unwrap();
    let full = ip_optimum(&ps, &Objective::parse("mw + 0*mimas").unwrap(), &opts()).unwrap();
    assert_eq!(full.stats.pruning, Pruning::None);
    assert!(pruned.stats.triangles < full.stats.triangles / 2, "{:?} vs {:?}", pruned.stats, full.stats);
    assert!(costs_agree(pruned.cost, full.cost));
    let mwt = trivolve_baselines::mwt(&ps).unwrap();
    assert!(mwt.certified && costs_agree(pruned.cost, mwt.weight));
}

#[test]
fn a_time_limited_solve_returns_a_triangulation_with_a_bound_not_above_its_cost() {
    let ps = set(generate::uniform(80, 5));
    let o = Objective::parse("0.33*mw + 0.33*mimas + 0.33*mamis").unwrap();
    for limit in [1e-3, 0.05] {
        let r = ip_optimum(&ps, &o, &IpOptions { time_limit_seconds: Some(limit) }).unwrap();
        r.triangulation.validate().unwrap();
        if let Some(b) = r.lower_bound {
            assert!(b <= r.cost, "limit {limit}: bound {b} above cost {}", r.cost);
        }
        assert_eq!(r.certified, r.lower_bound == Some(r.cost) && r.certified);
    }
    let lp = ip_relaxation_bound(&ps, &o, &opts()).unwrap();
    let ip = ip_optimum(&ps, &o, &opts()).unwrap();
    assert!(ip.certified);
    assert!(lp <= ip.cost + 1e-9 * ip.cost.abs(), "LP bound {lp} above the optimum {}", ip.cost);
}

#[test]
fn products_are_refused_with_the_reason() {
    let ps = set(generate::uniform(8, 1));
    let o = Objective::parse("mw*mimas*mamis").unwrap();
    let e = ip_optimum(&ps, &o, &opts()).unwrap_err();
    assert!(matches!(e, BaselineError::NotDecomposable { method: Method::Exact, .. }), "{e}");
    let text = e.to_string();
    assert!(text.contains("product") && text.contains("linear") && !text.contains('\n'), "{text}");
    let e = solve_with(Method::Exact, &ps, &o, &SolveOptions::default()).unwrap_err();
    assert!(matches!(e, BaselineError::NotDecomposable { .. }));
}

#[test]
fn the_same_input_gives_the_same_triangulation() {
    let ps = set(generate::uniform(40, 21));
    for text in ["0.33*mw + 0.33*mimas + 0.33*mamis", "mimaa + 0.01*mw", "mw"] {
        let o = Objective::parse(text).unwrap();
        let a = ip_optimum(&ps, &o, &opts()).unwrap();
        let b = ip_optimum(&ps, &o, &opts()).unwrap();
        assert_eq!(a.triangulation.canonical_triangles(), b.triangulation.canonical_triangles(), "{text}");
        assert_eq!(a.cost.to_bits(), b.cost.to_bits(), "{text}");
    }
}
