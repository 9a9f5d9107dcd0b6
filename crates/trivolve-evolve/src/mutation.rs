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

/// The inner edges chosen by one Bernoulli(p) coin per half-edge slot
/// `3 * t + corner` (in slot order), kept when the slot names an inner edge
/// from its lower-numbered triangle: every inner edge has exactly one such
/// slot, so each is chosen with probability p, independently. The coins are
/// drawn as geometric gaps, so the work is the number of edges chosen, not
/// the number of edges (at the paper's p = 0.001 a pass over every edge
/// cost more than the flips and their pricing).
fn sampled_inner_edges<R: Rng + ?Sized>(tri: &Triangulation, p: f64, rng: &mut R) -> Vec<EdgeRef> {
    let adj = tri.adjacency();
    let slots = 3 * adj.len();
    let mut chosen = Vec::new();
    let mut slot = next_gap(p, rng);
    while slot < slots {
        let (t, i) = (slot / 3, slot % 3);
        let u = adj[t][i];
        if u != NONE && (t as u32) < u {
            chosen.push(EdgeRef::new(t as u32, i as u8));
        }
        slot = slot.saturating_add(1).saturating_add(next_gap(p, rng));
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

    /// Each inner edge is chosen with probability p, independently of the
    /// others: over many draws every edge's frequency is near p, and pairs
    /// of edges are chosen together near p^2 of the time.
    #[test]
    fn sampling_chooses_each_inner_edge_with_probability_p() {
        let ps = PointSet::new(generate::uniform(60, 4)).unwrap().points;
        let tri = delaunay(&ps);
        let edges: Vec<EdgeRef> = tri.inner_edges().collect();
        let (p, draws) = (0.2, 20_000);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut count = vec![0u32; 3 * tri.num_triangles()];
        let mut both = 0u32;
        for _ in 0..draws {
            let chosen = sampled_inner_edges(&tri, p, &mut rng);
            assert!(chosen.windows(2).all(|w| w[0].index() < w[1].index()), "in edge order");
            for e in &chosen {
                assert!(edges.contains(e), "{e:?} is not an inner edge named from its lower triangle");
                count[e.index()] += 1;
            }
            both += u32::from(chosen.contains(&edges[0]) && chosen.contains(&edges[1]));
        }
        for e in &edges {
            let f = f64::from(count[e.index()]) / f64::from(draws);
            assert!((f - p).abs() < 0.02, "{e:?}: {f}");
        }
        let f2 = f64::from(both) / f64::from(draws);
        assert!((f2 - p * p).abs() < 0.01, "pairs: {f2}");
        assert!(sampled_inner_edges(&tri, 1.0, &mut rng).len() == edges.len());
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
