//! The integer program (feature `exact`) against the enumeration oracle.
//!
//! On every set the exhaustive search can do, the integer program's optimum
//! equals the exhaustive one for each criterion alone and for mixtures (the
//! paper's objectives, regions, direction weights, extremes mixed with sums);
//! a convex polygon's optimum equals the polygon DP's; pruning is applied
//! only where its proof holds; a time-limited solve never reports a lower
//! bound above the cost of what it returns; products are refused. The exact
//! MWT sends the faces its DP and search leave to the program and certifies
//! them at the optimum of the full program, on the hard family too.

#![cfg(feature = "exact")]

mod common;

use common::*;
use trivolve_baselines::{
    convex_dp, costs_agree, exhaustive, ip_optimum, ip_relaxation_bound, mwt, mwt_with, solve_with, BaselineError,
    IpOptions, Method, MwtOptions, Pruning, SolveOptions,
};
use trivolve_criteria::{Criterion, Objective};
use trivolve_geom::{generate, PointSet};

/// Seeds of `polygon_inner(60, 5, seed)`: the skeleton leaves one face of
/// all 65 points, above the region search's limit (0 to 3 all do).
const HARD_SEEDS: [u64; 2] = [1, 2];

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

/// `text` with a zero-weight extreme term: the same optimum, but solved
/// over every empty triangle at once (the whole program, no pricing).
fn whole(text: &str) -> Objective {
    let (sum, options) = text.split_once(';').map_or((text, String::new()), |(s, o)| (s, format!(";{o}")));
    Objective::parse(&format!("{sum} + 0*mimaa{options}")).unwrap()
}

#[test]
fn pricing_and_reduced_cost_fixing_keep_the_whole_programs_optimum() {
    let sums = [
        "0.33*mw + 0.33*mimas + 0.33*mamis",
        "0.33*mw + 0.33*mimas + 0.33*mamis; normalize=reference",
        "0.6*mw + 0.4*mamis",
        "mimas",
        "mw + 0*mimas",
        "mw[dir=30..50:0.1] + mimas{x<0.5} + 0.2*msr",
    ];
    let (mut priced_size, mut whole_size) = (0, 0);
    for (n, seed) in [(30, 1), (45, 2), (60, 3)] {
        let ps = set(generate::uniform(n, seed));
        for text in sums {
            let o = Objective::parse(text).unwrap();
            let priced = ip_optimum(&ps, &o, &opts()).unwrap();
            let full = ip_optimum(&ps, &whole(text), &opts()).unwrap();
            priced.triangulation.validate().unwrap();
            assert!(priced.certified && full.certified, "{n}/{seed} {text}");
            assert_eq!(full.stats.generated, 0, "{text}: the whole program is not priced");
            assert!(priced.stats.rounds > 0 && priced.stats.generated > 0, "{text}: {:?}", priced.stats);
            // Same objective value (the whole program's cost has the 0-weight term's 0 added).
            assert!(
                costs_agree(priced.cost, full.cost),
                "{n}/{seed} {text}: priced {} vs whole {}",
                priced.cost,
                full.cost
            );
            assert!(priced.stats.triangles <= full.stats.triangles, "{text}");
            priced_size += priced.stats.triangles;
            whole_size += full.stats.triangles;
            // The LP by pricing is the whole LP.
            let lp = ip_relaxation_bound(&ps, &o, &opts()).unwrap();
            let lp_full = ip_relaxation_bound(&ps, &whole(text), &opts()).unwrap();
            let tol = 1e-6 * (1.0 + lp_full.abs());
            assert!((lp - lp_full).abs() <= tol, "{n}/{seed} {text}: priced LP {lp} vs whole LP {lp_full}");
            assert!(lp <= priced.cost + tol, "{text}");
        }
    }
    // Pricing (and fixing, when the LP is not integral) solves smaller programs.
    assert!(priced_size < whole_size, "priced {priced_size} vs whole {whole_size} triangles");
}

#[test]
fn a_pricing_stopped_by_the_time_limit_keeps_a_true_bound() {
    let ps = set(generate::uniform(120, 4));
    let o = Objective::parse("0.33*mw + 0.33*mimas + 0.33*mamis").unwrap();
    let optimum = ip_optimum(&ps, &o, &opts()).unwrap();
    assert!(optimum.certified);
    for limit in [0.0, 1e-3, 0.02] {
        let r = ip_optimum(&ps, &o, &IpOptions { time_limit_seconds: Some(limit) }).unwrap();
        r.triangulation.validate().unwrap();
        assert!(r.cost >= optimum.cost - 1e-9 * optimum.cost.abs(), "limit {limit}");
        if let Some(b) = r.lower_bound {
            assert!(b <= optimum.cost + 1e-9 * optimum.cost.abs(), "limit {limit}: bound {b} above {}", optimum.cost);
            assert!(b <= r.cost);
        }
    }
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

/// The MWT with nothing but the skeleton and the integer program: every
/// face that is not a triangle goes to the program.
fn starved_but_exact() -> MwtOptions {
    MwtOptions { region_budget: 0, polygon_max_vertices: 0, ..MwtOptions::default() }
}

#[test]
fn the_mwt_face_program_equals_the_exhaustive_optimum_on_every_face_kind() {
    let mw = Objective::single(Criterion::Mw);
    let mut sets: Vec<(String, PointSet)> = small_sets();
    for seed in [15u64, 7805, 11885, 12109, 14483, 1, 2, 3] {
        sets.push((format!("ring {seed}"), ring(10 + (seed % 3) as usize, 1 + (seed % 2) as usize, seed)));
    }
    let mut through_ip = 0;
    for (name, ps) in sets.into_iter().filter(|(_, ps)| ps.len() >= 5) {
        let optimum = exhaustive(&ps, &mw).unwrap().cost;
        let r = mwt_with(&ps, &starved_but_exact()).unwrap();
        r.triangulation.validate().unwrap();
        assert!(r.certified && r.stats.unsolved_faces == 0, "{name}: {:?}", r.stats);
        assert!(costs_agree(r.weight, optimum), "{name}: {} vs {optimum}", r.weight);
        assert_eq!(r.lower_bound, r.weight);
        through_ip += usize::from(r.stats.ip_faces > 0);
    }
    assert!(through_ip >= 10, "only {through_ip} sets reached the face program");
}

/// The hard family of the exact MWT: a regular 60-gon with 5 points inside,
/// where the skeleton leaves a face too large for the region search.
fn hard_family() -> Vec<(String, PointSet)> {
    HARD_SEEDS.iter().map(|&s| (format!("60-gon + 5, seed {s}"), set(generate::polygon_inner(60, 5, s)))).collect()
}

#[test]
fn the_mwt_certifies_the_hard_family_at_the_full_programs_optimum() {
    let mw = Objective::single(Criterion::Mw);
    // `mw + 0*mimas` is not pruned: every empty triangle of the set is a variable.
    let unpruned = Objective::parse("mw + 0*mimas").unwrap();
    let without_ip = MwtOptions { ip_max_triangles: 0, ..MwtOptions::default() };
    for (i, (name, ps)) in hard_family().into_iter().enumerate() {
        let heuristic = mwt_with(&ps, &without_ip).unwrap();
        assert!(!heuristic.certified, "{name}: the family is no longer hard: {:?}", heuristic.stats);
        let r = mwt_with(&ps, &MwtOptions::default()).unwrap();
        r.triangulation.validate().unwrap();
        assert!(r.certified && r.stats.ip_faces > 0, "{name}: {:?}", r.stats);
        assert!(r.weight <= heuristic.weight * (1.0 + 1e-12), "{name}: {} above {}", r.weight, heuristic.weight);
        assert!(heuristic.lower_bound <= r.weight * (1.0 + 1e-12), "{name}");
        let full = ip_optimum(&ps, &mw, &opts()).unwrap();
        assert!(full.certified && costs_agree(full.cost, r.weight), "{name}: ip {} vs mwt {}", full.cost, r.weight);
        if i == 0 {
            // Over every empty triangle (about C(60, 3) of them): once is enough.
            let free = ip_optimum(&ps, &unpruned, &opts()).unwrap();
            assert_eq!(free.stats.pruning, Pruning::None);
            assert!(
                free.certified && costs_agree(free.cost, r.weight),
                "{name}: unpruned {} vs {}",
                free.cost,
                r.weight
            );
        }
        let s = solve_with(Method::Mwt, &ps, &mw, &SolveOptions::default()).unwrap();
        assert!(s.certified && s.lower_bound == Some(s.cost), "{name}");
    }
}

#[test]
fn on_concentric_polygons_the_face_program_equals_the_dp_and_the_full_program() {
    // Rings of 15: the skeleton leaves the inner 15-gon, which the DP solves
    // and which, starved, goes to the face program.
    let mw = Objective::single(Criterion::Mw);
    let ps = set(generate::concentric(3, 45, 1));
    let dp = mwt(&ps).unwrap();
    let r = mwt_with(&ps, &starved_but_exact()).unwrap();
    assert!(dp.certified && r.certified && r.stats.ip_faces > 0, "{:?}", r.stats);
    assert!(costs_agree(r.weight, dp.weight), "{} vs {}", r.weight, dp.weight);
    let full = ip_optimum(&ps, &mw, &opts()).unwrap();
    assert!(full.certified && costs_agree(full.cost, r.weight));
}

#[test]
fn a_face_program_stopped_by_its_node_limit_keeps_a_true_bound() {
    let ps = set(generate::polygon_inner(60, 5, HARD_SEEDS[0]));
    let optimum = mwt(&ps).unwrap();
    assert!(optimum.certified);
    let stopped = mwt_with(&ps, &MwtOptions { ip_max_nodes: 0, ..MwtOptions::default() }).unwrap();
    stopped.triangulation.validate().unwrap();
    if !stopped.certified {
        assert!(stopped.lower_bound <= optimum.weight * (1.0 + 1e-12));
        assert!(stopped.weight >= optimum.weight * (1.0 - 1e-12));
    }
    let skipped = mwt_with(&ps, &MwtOptions { ip_max_triangles: 1, ..MwtOptions::default() }).unwrap();
    assert!(!skipped.certified && skipped.stats.ip_faces == 0 && skipped.lower_bound <= optimum.weight);
}
