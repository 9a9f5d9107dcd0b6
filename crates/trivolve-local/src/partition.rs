//! Partition crossover: the edges two parents share cut the convex hull
//! into regions; in each region, independently, the child takes the parent
//! whose sub-triangulation costs less.
//!
//! Every region is a union of triangles in both parents (its boundary is
//! made of shared edges, hull edges included), so any choice per region is a
//! triangulation. For a decomposable objective ([`Items`]) the cost is the
//! shared part plus one independent part per region, so the child is never
//! worse than the better parent: additively, the sum of the per-region
//! minima; for a bottleneck, the largest of the per-region minima.
//!
//! A region is found in the first parent by a flood fill over non-shared
//! edges, and in the second through any of its boundary half-edges (the
//! triangle on the region's side of a shared edge lies in the same region in
//! both parents).

use trivolve_geom::{Triangulation, NONE};

use crate::decompose::{worse, Items};

/// The directed edges `a -> b` of a triangulation grouped by `a` (counting
/// sort, O(N)), each with the triangle on its left: what edge membership and
/// "the triangle beside this edge" cost in O(degree) instead of a search.
struct DirectedEdges {
    start: Vec<u32>,
    to: Vec<(u32, u32)>,
}

impl DirectedEdges {
    fn new(t: &Triangulation) -> DirectedEdges {
        let n = t.points().len();
        let mut start = vec![0u32; n + 1];
        for x in t.triangles() {
            for &a in x {
                start[a as usize + 1] += 1;
            }
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut to = vec![(0, 0); 3 * t.num_triangles()];
        for (s, x) in t.triangles().iter().enumerate() {
            for i in 0..3 {
                let a = x[i] as usize;
                to[fill[a] as usize] = (x[(i + 1) % 3], s as u32);
                fill[a] += 1;
            }
        }
        DirectedEdges { start, to }
    }

    /// The triangle on the left of `a -> b`, if the edge is there.
    fn left_of(&self, a: u32, b: u32) -> Option<u32> {
        let range = self.start[a as usize] as usize..self.start[a as usize + 1] as usize;
        self.to[range].iter().find(|e| e.0 == b).map(|e| e.1)
    }

    /// Whether the undirected edge `{a, b}` is there.
    fn has(&self, a: u32, b: u32) -> bool {
        self.left_of(a, b).is_some() || self.left_of(b, a).is_some()
    }
}

/// The side of a triangle opposite corner `c` (the convention of
/// [`trivolve_geom::EdgeRef`]), counter-clockwise.
fn side(x: &[u32; 3], c: usize) -> (u32, u32) {
    (x[(c + 1) % 3], x[(c + 2) % 3])
}

/// Per triangle of `t`, which of its sides (by opposite corner) the other
/// parent has too.
fn shared_sides(t: &Triangulation, other: &DirectedEdges) -> Vec<[bool; 3]> {
    t.triangles()
        .iter()
        .map(|x| {
            std::array::from_fn(|c| {
                let (a, b) = side(x, c);
                other.has(a, b)
            })
        })
        .collect()
}

/// Regions of `t` cut by the sides it shares with the other parent:
/// `region[slot]`, and the count.
fn regions(t: &Triangulation, shared: &[[bool; 3]]) -> (Vec<u32>, usize) {
    let n = t.num_triangles();
    let mut region = vec![u32::MAX; n];
    let mut count = 0;
    let mut stack = Vec::new();
    for s in 0..n {
        if region[s] != u32::MAX {
            continue;
        }
        region[s] = count as u32;
        stack.push(s as u32);
        while let Some(x) = stack.pop() {
            let sides = t.adjacency()[x as usize].iter().zip(&shared[x as usize]);
            for (&u, &is_shared) in sides {
                if u == NONE || region[u as usize] != u32::MAX || is_shared {
                    continue;
                }
                region[u as usize] = count as u32;
                stack.push(u);
            }
        }
        count += 1;
    }
    (region, count)
}

/// The partition crossover child of `f` and `m` under `items`, or `None`
/// when it would be a copy of `f` (identical parents, or `f` at least as good
/// in every region).
///
/// O(N) beside the child's construction: edge membership through
/// `DirectedEdges`, and only the triangles of regions where the parents
/// differ are priced (a triangle whose three sides are shared is a region
/// of its own, the same triangle in both parents).
pub fn partition_crossover(f: &Triangulation, m: &Triangulation, items: &Items) -> Option<Triangulation> {
    let (df, dm) = (DirectedEdges::new(f), DirectedEdges::new(m));
    let (sf, sm) = (shared_sides(f, &dm), shared_sides(m, &df));
    if sf.iter().all(|s| s.iter().all(|&b| b)) {
        return None;
    }
    let (rf, count) = regions(f, &sf);
    let (rm, _) = regions(m, &sm);
    // Region of f -> region of m, through any triangle side of f that is a
    // shared edge (hull edges are shared): the triangle of m on the same side.
    let mut f_to_m = vec![u32::MAX; count];
    for (s, t) in f.triangles().iter().enumerate() {
        let r = rf[s] as usize;
        if f_to_m[r] != u32::MAX {
            continue;
        }
        for c in (0..3).filter(|&c| sf[s][c]) {
            let (a, b) = side(t, c);
            if let Some(k) = dm.left_of(a, b) {
                f_to_m[r] = rm[k as usize];
                break;
            }
        }
    }
    if f_to_m.contains(&u32::MAX) {
        return None;
    }
    // Per-region costs: triangles and non-shared (inner) edges.
    let region_cost = |t: &Triangulation, region: &[u32], shared: &[[bool; 3]], of: &dyn Fn(u32) -> usize| {
        let mut c = vec![Cost::new(items.bottleneck); count];
        for (s, x) in t.triangles().iter().enumerate() {
            if shared[s].iter().all(|&b| b) {
                continue;
            }
            let r = of(region[s]);
            c[r].add_tri(items, x);
            // Sides in the order (0, 1), (1, 2), (2, 0): the order of the sums.
            for k in [2, 0, 1] {
                let (a, b) = side(x, k);
                // Each inner edge once: from its side with a < b.
                if a < b && !shared[s][k] {
                    c[r].add_edge(items, a, b);
                }
            }
        }
        c
    };
    let cf = region_cost(f, &rf, &sf, &|r| r as usize);
    let mut m_to_f = vec![usize::MAX; rm.iter().map(|&r| r as usize + 1).max().unwrap_or(0)];
    for (r, &q) in f_to_m.iter().enumerate() {
        m_to_f[q as usize] = r;
    }
    if m_to_f.contains(&usize::MAX) {
        return None;
    }
    let cm = region_cost(m, &rm, &sm, &|r| m_to_f[r as usize]);
    let take_m: Vec<bool> = cf.iter().zip(&cm).map(|(a, b)| b.better_than(a)).collect();
    if !take_m.contains(&true) {
        return None;
    }
    let mut tris: Vec<[u32; 3]> = Vec::with_capacity(f.num_triangles());
    for (s, x) in f.triangles().iter().enumerate() {
        if !take_m[rf[s] as usize] {
            tris.push(*x);
        }
    }
    for (s, x) in m.triangles().iter().enumerate() {
        if take_m[m_to_f[rm[s] as usize]] {
            tris.push(*x);
        }
    }
    // A region's boundary is made of shared edges, and the constrained
    // segments of a domain are shared by every triangulation of it: the
    // child keeps them all, and the domain.
    Triangulation::from_triangles_trusted(f.points().clone(), tris)
        .ok()
        .map(|t| t.with_domain_trusted(f.domain().cloned()))
}

/// A region's cost: a sum, or the worst badness (`None`: counts nothing).
#[derive(Clone, Copy, Debug)]
struct Cost {
    bottleneck: bool,
    sum: f64,
    worst: Option<f64>,
}

impl Cost {
    fn new(bottleneck: bool) -> Cost {
        Cost { bottleneck, sum: 0.0, worst: None }
    }

    fn add_tri(&mut self, items: &Items, x: &[u32; 3]) {
        if self.bottleneck {
            self.worst = worse(self.worst, items.tri_badness(x[0], x[1], x[2]));
        } else if items.has_tri_terms() {
            self.sum += items.tri_cost(x[0], x[1], x[2]);
        }
    }

    fn add_edge(&mut self, items: &Items, a: u32, b: u32) {
        if self.bottleneck {
            self.worst = worse(self.worst, items.edge_badness(a, b));
        } else {
            self.sum += items.edge_cost(a, b);
        }
    }

    /// Strictly better (ties keep the first parent). For a bottleneck,
    /// counting nothing beats any badness (it can only lower the maximum).
    fn better_than(&self, other: &Cost) -> bool {
        if self.bottleneck {
            match (self.worst, other.worst) {
                (None, Some(_)) => true,
                (Some(a), Some(b)) => a < b,
                _ => false,
            }
        } else {
            self.sum < other.sum
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use trivolve_criteria::{Criterion, Evaluator, Objective};
    use trivolve_geom::{generate, random_insertion, FlipPolicy, PointSet};

    #[test]
    fn the_child_is_never_worse_than_the_better_parent_on_decomposable_objectives() {
        let mut objectives: Vec<Objective> =
            ["mw", "0.33*mw + 0.33*mimas + 0.33*mamis", "mw{x>=0.5} + maxweight{x<0.5}"]
                .iter()
                .map(|t| Objective::parse(t).unwrap())
                .collect();
        objectives.extend(Criterion::ALL.iter().map(|&c| Objective::single(c)));
        let mut crossed = 0;
        for (k, o) in objectives.iter().enumerate() {
            let set = PointSet::new(generate::uniform(120, k as u64)).unwrap().points;
            let eval = Evaluator::new(o, &set);
            let Ok(items) = Items::new(&eval, set.points()) else { continue };
            for seed in 0..4u64 {
                let f = random_insertion(&set, &mut ChaCha8Rng::seed_from_u64(2 * seed), FlipPolicy::Delaunay);
                let mut m = f.clone();
                // A relative: the same mesh with many random flips.
                let mut rng = ChaCha8Rng::seed_from_u64(2 * seed + 1);
                let edges: Vec<_> = m.inner_edges().collect();
                for (i, e) in edges.into_iter().enumerate() {
                    if i % 3 == 0 && rand::Rng::random::<bool>(&mut rng) {
                        let _ = m.flip(e);
                    }
                }
                let Some(child) = partition_crossover(&f, &m, &items) else { continue };
                child.validate().unwrap();
                crossed += 1;
                let best = eval.cost(&f).min(eval.cost(&m));
                let c = eval.cost(&child);
                assert!(c <= best + 1e-9 * best.abs().max(1e-9), "{o}: child {c}, better parent {best}");
            }
        }
        assert!(crossed > 20, "{crossed}");
    }

    #[test]
    fn identical_parents_give_no_child() {
        let set = PointSet::new(generate::uniform(50, 1)).unwrap().points;
        let f = trivolve_geom::delaunay(&set);
        let eval = Evaluator::new(&Objective::parse("mw").unwrap(), &set);
        let items = Items::new(&eval, set.points()).unwrap();
        assert!(partition_crossover(&f, &f.clone(), &items).is_none());
    }
}
