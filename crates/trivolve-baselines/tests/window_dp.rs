//! The polygon DP of `trivolve-local`, as used by its window moves, against
//! the exhaustive enumeration: after a window move, the triangulation is the
//! best of all triangulations that agree with the old one outside the
//! window, for every criterion the DP is exact for.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trivolve_baselines::{costs_agree, for_each_triangulation};
use trivolve_criteria::{Criterion, IncrementalCost, Objective};
use trivolve_geom::{generate, random_insertion, FlipPolicy, PointSet};
use trivolve_local::{grow_patch, window_move, WindowObjective};

fn rotate_min_first(t: [u32; 3]) -> [u32; 3] {
    let m = (0..3).min_by_key(|&i| t[i]).unwrap_or(0);
    [t[m], t[(m + 1) % 3], t[(m + 2) % 3]]
}

#[test]
fn a_window_move_reaches_the_exhaustive_optimum_of_its_window_for_every_criterion() {
    let mut objectives: Vec<Objective> = Criterion::ALL.iter().map(|&c| Objective::single(c)).collect();
    for text in ["0.33*mw + 0.33*mimas + 0.33*mamis", "mw[dir=30..50:0.1]", "mw{x>=0.5} + maxweight{x<0.5}"] {
        objectives.push(Objective::parse(text).unwrap());
    }
    let mut exact_checked = 0;
    for (k, o) in objectives.iter().enumerate() {
        for seed in 0..6u64 {
            let n = 8 + (seed % 2) as usize;
            let set = PointSet::new(generate::uniform(n, 100 * k as u64 + seed)).unwrap().points;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut tri = random_insertion(&set, &mut rng, FlipPolicy::None);
            let eval = o.normalized_against(&tri);
            let mut cost = IncrementalCost::new(&eval, &tri);
            let w = WindowObjective::new(&cost, &set);
            let start = rng.random_range(0..tri.num_triangles() as u32);
            let size = 4 + (seed as usize % 8);
            let (patch, _) = grow_patch(&tri, start, size, &mut rng.clone());
            let outside: Vec<[u32; 3]> = (0..tri.num_triangles() as u32)
                .filter(|t| !patch.contains(t))
                .map(|t| rotate_min_first(tri.triangles()[t as usize]))
                .collect();
            let before = eval.cost(&tri);
            window_move(&mut tri, &mut cost, &w, before, start, size, &mut rng);
            tri.validate().unwrap();
            let after = eval.cost(&tri);
            assert!(after <= before + 1e-12 * before.abs().max(1.0), "{o}: {before} -> {after}");
            let mut best = f64::INFINITY;
            for_each_triangulation(&set, |t| {
                let canon = t.canonical_triangles();
                if outside.iter().all(|x| canon.binary_search(x).is_ok()) {
                    best = best.min(eval.cost(t));
                }
            })
            .unwrap();
            if w.is_exact() {
                exact_checked += 1;
                assert!(costs_agree(after, best), "{o} seed {seed}: window {after}, exhaustive {best}");
            }
        }
    }
    assert!(exact_checked >= 60, "{exact_checked}");
}
