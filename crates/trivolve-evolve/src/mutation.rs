//! The paper's mutation (Algorithm 2): every inner edge is flipped with
//! probability p_m, when the flip is legal (strictly convex quadrilateral).

use rand::Rng;
use trivolve_criteria::IncrementalCost;
use trivolve_geom::{EdgeRef, Triangulation, NONE};

/// Flips each inner edge of `tri` with probability `p`, in edge order; returns
/// the number of flips done. Which edges are tried is drawn with geometric
/// gaps (the same distribution as one coin per edge, with far fewer draws for
/// the paper's p = 0.001).
pub fn mutate<R: Rng + ?Sized>(tri: &mut Triangulation, p: f64, rng: &mut R) -> u32 {
    mutate_with(tri, p, rng, |tri, e| tri.flip(e).is_ok())
}

/// What [`mutate_priced`] did.
#[derive(Clone, Debug, Default)]
pub struct PricedMutation {
    /// Flips taken.
    pub flips: u32,
    /// The sum of the flips' cost changes, in order.
    pub delta: f64,
    /// The edges around every flip (both new triangles' sides), where a
    /// descent should look first.
    pub touched: Vec<EdgeRef>,
}

/// [`mutate`] (the same edges, the same random numbers) with every flip
/// priced and applied through `cost`, which must be bound to `tri`.
pub fn mutate_priced<R: Rng + ?Sized>(
    tri: &mut Triangulation,
    cost: &mut IncrementalCost,
    p: f64,
    rng: &mut R,
) -> PricedMutation {
    let mut out = PricedMutation::default();
    out.flips = mutate_with(tri, p, rng, |tri, e| {
        let Ok(d) = cost.delta_for_flip(tri, e) else { return false };
        let Ok(new) = cost.flip(tri, e) else { return false };
        out.delta += d;
        let u = tri.adjacency()[new.tri as usize][new.corner as usize];
        out.touched.extend((0..3).flat_map(|c| [EdgeRef::new(new.tri, c), EdgeRef::new(u, c)]));
        true
    });
    out
}

/// The edge choice of the paper's mutation, flipping through `flip` (which
/// says whether the flip was done): the edges are chosen on the
/// triangulation as it was before any flip, then tried in edge order.
fn mutate_with<R: Rng + ?Sized>(
    tri: &mut Triangulation,
    p: f64,
    rng: &mut R,
    mut flip: impl FnMut(&mut Triangulation, EdgeRef) -> bool,
) -> u32 {
    if p <= 0.0 {
        return 0;
    }
    let chosen = sampled_inner_edges(tri, p, rng);
    let mut flips = 0;
    for e in chosen {
        if flip(tri, e) {
            flips += 1;
        }
    }
    flips
}

// What the one-compare ownership test in `sampled_inner_edges` relies on.
const _: () = assert!(NONE == u32::MAX);

/// The inner edges at positions g0, g0 + 1 + g1, ... of
/// [`Triangulation::inner_edges`], the gaps drawn by [`next_gap`] until one
/// passes the last edge: the edges and the generator's state a walk over a
/// list of every inner edge gives (so a job keeps its bytes across releases),
/// found in one pass over the adjacency that skips whole triangles, with no
/// list (at the paper's p = 0.001 listing every edge cost more than the flips
/// and their pricing).
fn sampled_inner_edges<R: Rng + ?Sized>(tri: &Triangulation, p: f64, rng: &mut R) -> Vec<EdgeRef> {
    let mut chosen = Vec::new();
    let mut skip = next_gap(p, rng);
    for (t, a) in tri.adjacency().iter().enumerate() {
        let t32 = t as u32;
        // Inner edges named from this triangle: t < u, u not NONE. NONE is
        // u32::MAX, so `u + 1` wraps to 0 exactly for it: one compare each.
        let owned = a.map(|u| u.wrapping_add(1) > t32 + 1);
        let count = usize::from(owned[0]) + usize::from(owned[1]) + usize::from(owned[2]);
        if skip >= count {
            skip -= count;
            continue;
        }
        for (i, &o) in owned.iter().enumerate() {
            if !o {
                continue;
            }
            if skip > 0 {
                skip -= 1;
                continue;
            }
            chosen.push(EdgeRef::new(t32, i as u8));
            skip = next_gap(p, rng);
        }
    }
    chosen
}

/// The number of failures before the next success of a Bernoulli(p) sequence.
fn next_gap<R: Rng + ?Sized>(p: f64, rng: &mut R) -> usize {
    if p >= 1.0 {
        return 0;
    }
    let u: f64 = rng.random();
    // 1 - u is in (0, 1], so the logarithm is finite.
    let g = ((1.0 - u).ln() / (1.0 - p).ln()).floor();
    if g.is_finite() && g < usize::MAX as f64 {
        g as usize
    } else {
        usize::MAX
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngCore, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use trivolve_geom::{delaunay, generate, PointSet};

    #[test]
    fn flip_rate_matches_the_probability() {
        let ps = PointSet::new(generate::uniform(500, 1)).unwrap().points;
        let base = delaunay(&ps);
        let inner = base.inner_edges().count();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut tried = 0u32;
        let trials = 400;
        for _ in 0..trials {
            let mut t = base.clone();
            // With p = 1 on Delaunay every edge is tried; count tries via p.
            tried += mutate(&mut t, 0.01, &mut rng);
            t.validate().unwrap();
        }
        let per = tried as f64 / trials as f64;
        // Expected flips <= 0.01 * inner (some are illegal): a sanity window.
        assert!(per > 0.3 * 0.01 * inner as f64 && per <= 0.012 * inner as f64, "{per} of {inner}");
        let mut t = base.clone();
        assert_eq!(mutate(&mut t, 0.0, &mut rng), 0);
        assert_eq!(t.triangles(), base.triangles());
    }

    /// The sampled edges are those a walk over the list of every inner edge
    /// picks, and the generator ends in the same state.
    #[test]
    fn sampling_matches_a_walk_over_every_edge() {
        let ps = PointSet::new(generate::uniform(300, 4)).unwrap().points;
        let tri = delaunay(&ps);
        let edges: Vec<EdgeRef> = tri.inner_edges().collect();
        for (seed, p) in [(1, 0.001), (2, 0.01), (3, 0.3), (4, 0.999), (5, 1.0)] {
            let mut walk_rng = ChaCha8Rng::seed_from_u64(seed);
            let mut expected = Vec::new();
            let mut k = next_gap(p, &mut walk_rng);
            while k < edges.len() {
                expected.push(edges[k]);
                k = k.saturating_add(1).saturating_add(next_gap(p, &mut walk_rng));
            }
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            assert_eq!(sampled_inner_edges(&tri, p, &mut rng), expected, "p = {p}");
            assert_eq!(rng.next_u64(), walk_rng.next_u64(), "p = {p}: the generators diverged");
        }
    }

    #[test]
    fn priced_mutation_flips_the_same_edges_and_prices_them() {
        let ps = PointSet::new(generate::uniform(400, 3)).unwrap().points;
        let base = delaunay(&ps);
        let eval =
            trivolve_criteria::Objective::parse("0.33*mw + 0.33*mimas + 0.33*mamis").unwrap().normalized_against(&base);
        let (mut a, mut b) = (base.clone(), base.clone());
        let fa = mutate(&mut a, 0.02, &mut ChaCha8Rng::seed_from_u64(9));
        let mut cost = IncrementalCost::new(&eval, &b);
        let m = mutate_priced(&mut b, &mut cost, 0.02, &mut ChaCha8Rng::seed_from_u64(9));
        assert_eq!(fa, m.flips);
        assert!(m.flips > 0);
        assert_eq!(a.triangles(), b.triangles());
        let (before, after) = (eval.cost(&base), eval.cost(&b));
        assert!((before + m.delta - after).abs() <= 1e-9 * after.abs(), "{before} + {} vs {after}", m.delta);
    }
}
