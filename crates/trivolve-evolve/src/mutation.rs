//! The paper's mutation (Algorithm 2): every inner edge is flipped with
//! probability p_m, when the flip is legal (strictly convex quadrilateral).

use rand::Rng;
use trivolve_criteria::IncrementalCost;
use trivolve_geom::{EdgeRef, Triangulation};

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
/// says whether the flip was done).
fn mutate_with<R: Rng + ?Sized>(
    tri: &mut Triangulation,
    p: f64,
    rng: &mut R,
    mut flip: impl FnMut(&mut Triangulation, EdgeRef) -> bool,
) -> u32 {
    if p <= 0.0 {
        return 0;
    }
    let edges: Vec<_> = tri.inner_edges().collect();
    let mut flips = 0;
    let mut k = next_gap(p, rng);
    while k < edges.len() {
        if flip(tri, edges[k]) {
            flips += 1;
        }
        k = k.saturating_add(1).saturating_add(next_gap(p, rng));
    }
    flips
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
    use rand::SeedableRng;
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
