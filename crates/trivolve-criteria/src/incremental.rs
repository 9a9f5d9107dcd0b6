//! Incremental evaluation under edge flips: what mutation and local search
//! run on.
//!
//! How it works and how exact it is: see [`IncrementalCost`].
//!
//! This module never flips anything itself except through
//! [`IncrementalCost::flip`], which flips and updates in one call.

use trivolve_geom::{EdgeRef, FlipError, Point, Quad, Triangulation, NONE};

use crate::eval::{self, heights_of, normal_of, tri_points, tri_points_rotated, with_fixed, Agg, Compiled, Evaluator};
use crate::measure::{self, length, Needs, TriangleMeasures};
use crate::objective::Combine;

/// A minimum segment tree over `n` leaves (iterative, bottom-up).
#[derive(Clone, Debug)]
struct MinTree {
    n: usize,
    t: Vec<f64>,
}

impl MinTree {
    fn new(leaves: Vec<f64>) -> MinTree {
        let n = leaves.len();
        let mut t = vec![f64::INFINITY; n];
        t.extend(leaves);
        for i in (1..n).rev() {
            t[i] = t[2 * i].min(t[2 * i + 1]);
        }
        MinTree { n, t }
    }

    #[inline]
    fn root(&self) -> f64 {
        if self.n == 0 {
            f64::INFINITY
        } else {
            self.t[1.min(self.t.len() - 1)]
        }
    }

    #[inline]
    fn leaf(&self, i: usize) -> f64 {
        self.t[self.n + i]
    }

    /// Every leaf, in slot order.
    fn leaves(&self) -> &[f64] {
        &self.t[self.n..]
    }

    fn set(&mut self, i: usize, v: f64) {
        let mut i = i + self.n;
        if self.t[i] == v {
            return;
        }
        self.t[i] = v;
        while i > 1 {
            i >>= 1;
            let m = self.t[2 * i].min(self.t[2 * i + 1]);
            if self.t[i] == m {
                // Unchanged here, so unchanged above.
                return;
            }
            self.t[i] = m;
        }
    }

    /// Minimum over leaves `[l, r)`.
    fn query(&self, l: usize, r: usize) -> f64 {
        let (mut l, mut r) = (l + self.n, r + self.n);
        let mut m = f64::INFINITY;
        while l < r {
            if l & 1 == 1 {
                m = m.min(self.t[l]);
                l += 1;
            }
            if r & 1 == 1 {
                r -= 1;
                m = m.min(self.t[r]);
            }
            l >>= 1;
            r >>= 1;
        }
        m
    }

    /// A leaf holding the minimum (the leftmost among equal ones on the path).
    fn argmin(&self) -> Option<usize> {
        if self.n == 0 || self.root() == f64::INFINITY {
            return None;
        }
        let mut i = 1;
        while i < self.n {
            i = if self.t[2 * i] <= self.t[2 * i + 1] { 2 * i } else { 2 * i + 1 };
        }
        Some(i - self.n)
    }

    /// Minimum over every leaf except `a` and `b` (`a != b`).
    fn min_excluding(&self, a: usize, b: usize) -> f64 {
        let (a, b) = (a.min(b), a.max(b));
        self.query(0, a).min(self.query(a + 1, b)).min(self.query(b + 1, self.n))
    }
}

/// Neumaier's compensated sum.
#[derive(Clone, Copy, Debug, Default)]
struct Sum {
    s: f64,
    c: f64,
}

impl Sum {
    #[inline]
    fn add(&mut self, x: f64) {
        let t = self.s + x;
        if self.s.abs() >= x.abs() {
            self.c += (self.s - t) + x;
        } else {
            self.c += (x - t) + self.s;
        }
        self.s = t;
    }

    #[inline]
    fn value(&self) -> f64 {
        self.s + self.c
    }
}

#[derive(Clone, Debug)]
enum State {
    /// Summed per triangle: each edge is held by one triangle (see
    /// [`held_edges_value`]), and `cache` keeps each triangle slot's share
    /// when the mesh has at most [`EDGE_CACHE_MAX_TRIANGLES`] triangles, so a
    /// crossover child copies the shares of the triangles it keeps instead
    /// of measuring them again. A flip marks its two slots' shares unknown
    /// (NaN; no share is NaN, the points being finite) rather than measure
    /// them: a splice measures those it keeps, and at p_m = 1 most are
    /// flipped again before any splice. Above that bound the 8 bytes per triangle
    /// per member are not spent (issue 17's memory per point per member at a
    /// million points) and a splice measures every triangle; the sum is the
    /// same bits either way. A flip's delta measures the two diagonals.
    EdgeSum {
        sum: Sum,
        cache: Option<Vec<f64>>,
    },
    TriSum {
        sum: Sum,
        cache: Vec<f64>,
    },
    /// Keys are `sign * value` (so the tree always minimizes), `+inf` outside the region.
    EdgeExtreme {
        tree: MinTree,
        sign: f64,
    },
    TriExtreme {
        tree: MinTree,
        sign: f64,
    },
    /// A sum over inner edges of a function of the two triangles at the edge
    /// (a terrain edge term); the triangles' normals are
    /// [`IncrementalCost::normals`].
    PairSum {
        sum: Sum,
    },
    /// An extreme of such a term, over the half-edge slots `3 t + corner`
    /// like [`State::EdgeExtreme`] (`+inf` on hull edges).
    PairExtreme {
        tree: MinTree,
        sign: f64,
    },
}

/// The edges whose value a flip of `q` changes for a term of two triangles:
/// the diagonal and the four outer edges of the quadrilateral. For each outer
/// edge: its endpoints, the triangle across it (or `NONE`), and which
/// triangle of the quad holds it before (`0` for `t`, `1` for `u`) and after
/// the flip (after: `t = (a, b, d)`, `u = (d, c, a)`, see [`Quad`]).
fn outer_edges(tri: &Triangulation, q: &Quad) -> [(u32, u32, u32, usize, usize); 4] {
    let adj = tri.adjacency();
    let (t, u, i, j) = (q.t as usize, q.u as usize, q.ti as usize, q.uj as usize);
    // Before the flip `t = (a, b, c)` has `a` at corner i, `u = (d, c, b)` has `d` at corner j.
    let (t_a, t_b) = (adj[t][(i + 1) % 3], adj[t][(i + 2) % 3]); // across c-a, a-b
    let (u_a, u_b) = (adj[u][(j + 1) % 3], adj[u][(j + 2) % 3]); // across b-d, d-c
    [(q.a, q.b, t_b, 0, 0), (q.c, q.a, t_a, 0, 1), (q.b, q.d, u_a, 1, 0), (q.d, q.c, u_b, 1, 1)]
}

/// The corner of triangle `nb` whose opposite edge faces triangle `of`.
fn corner_facing(tri: &Triangulation, nb: u32, of: u32) -> usize {
    let row = tri.adjacency()[nb as usize];
    (0..3).find(|&k| row[k] == of).unwrap_or(0)
}

/// Meshes of at most this many triangles keep an edge-sum term's share per
/// triangle (see [`State::EdgeSum`]): 8 bytes per triangle per member.
pub(crate) const EDGE_CACHE_MAX_TRIANGLES: usize = 1 << 18;

/// Whether a mesh of `nt` triangles keeps its edge-sum shares.
fn keeps_edge_shares(nt: usize) -> bool {
    nt <= EDGE_CACHE_MAX_TRIANGLES
}

/// The share of an edge-sum term that a triangle holds: its hull sides, and
/// the inner sides it names from the lower point to the higher
/// ([`measure::lower`], the canonical rotation's order; counter-clockwise, so
/// the triangle on the other side names the edge the other way and exactly
/// one of the two holds it), added in canonical corner order. `p` and `a`:
/// the triangle's points and neighbours, rotated canonically ([`tri_points`]);
/// `sides`: its side lengths in that order. It depends on the triangle's
/// points only, never on its slot or the vertex numbers, so a triangle a
/// crossover child keeps holds the same share as in its parent, and a
/// renumbered mesh has the same shares.
#[inline]
fn held_edges_value(c: &Compiled, p: &[Point; 3], a: &[u32; 3], sides: &[f64; 3]) -> f64 {
    let mut share = 0.0;
    for e in 0..3 {
        let (i, j) = (p[(e + 1) % 3], p[(e + 2) % 3]);
        if a[e] == NONE || measure::lower(i, j) {
            if let Some(x) = c.edge_value(i, j, sides[e]) {
                share += x;
            }
        }
    }
    share
}

/// Minimum of `tree` over every leaf not in `skip` (sorted, distinct).
fn min_excluding_all(tree: &MinTree, skip: &[usize]) -> f64 {
    let mut m = f64::INFINITY;
    let mut from = 0;
    for &s in skip {
        m = m.min(tree.query(from, s));
        from = s + 1;
    }
    m.min(tree.query(from, tree.n))
}

#[inline]
fn key(v: Option<f64>, sign: f64) -> f64 {
    match v {
        Some(v) => sign * v,
        None => f64::INFINITY,
    }
}

#[inline]
fn from_key(k: f64, sign: f64) -> f64 {
    if k == f64::INFINITY {
        0.0
    } else {
        sign * k
    }
}

/// A triangle a splice adds (not kept from a source), rotated canonically
/// ([`tri_points_rotated`]): its points, neighbours, measures and the
/// rotation.
struct Fresh {
    p: [Point; 3],
    a: [u32; 3],
    m: TriangleMeasures,
    r: usize,
}

/// Appends, piece by piece, the `per` values of every kept source slot:
/// the kept triangles of a spliced child, in its slot order.
fn copy_kept(out: &mut Vec<f64>, per: usize, sources: &[(&[f64], &[bool])]) {
    for (src, keep) in sources {
        for (from, _) in keep.iter().enumerate().filter(|(_, &k)| k) {
            out.extend_from_slice(&src[per * from..per * from + per]);
        }
    }
}

fn sign_of(agg: Agg) -> f64 {
    if agg == Agg::Max {
        -1.0
    } else {
        1.0
    }
}

/// The cost of a triangulation kept up to date under flips, with the cost
/// change of a flip available without performing it.
///
/// # How
///
/// A flip replaces two triangles (`t`, `u`) and one edge (the diagonal); every
/// other item keeps its value. So, per term:
///
/// - an **edge sum** changes by `value(new diagonal) - value(old diagonal)`: O(1);
/// - a **triangle sum** changes by the two new triangles' values minus the two
///   old ones (cached per triangle slot): O(1);
/// - an **edge extreme** is kept in a segment tree over the half-edge slots
///   `3 t + corner` (an inner edge sits in two slots with the same value, which
///   a min or max does not mind): the extreme without the old diagonal is
///   the root when the old diagonal is not the extreme (O(1)), else a query
///   over the other slots (O(log n));
/// - a **triangle extreme** likewise, over the triangle slots.
///
/// The cost is then recombined from the maintained term values (for a sum, the
/// change is formed directly as `sum_i c_i * delta f_i`, which keeps small
/// deltas exact instead of differencing two large costs).
///
/// **Agreement with a full evaluation.** Per-item values are bit-identical to
/// [`Evaluator`]'s (the same code computes them, on canonically rotated
/// triangles), so extremes agree exactly. Sums are maintained with compensated
/// (Neumaier) summation; they agree with a fresh full evaluation to within
/// `1e-12 * (sum of |items| + 1)` in practice. The tests check
/// `|incremental - full| <= 1e-9 * max(1, |full|)` after 10,000 random flips.
///
///
/// # Use
///
/// Bind it to one triangulation: build it with [`IncrementalCost::new`], then
/// every flip of that triangulation must go through [`IncrementalCost::flip`]
/// (or be followed by [`IncrementalCost::apply_flip`] with the [`Quad`] taken
/// before the flip). Anything else (a crossover child, a rebuilt mesh) needs a
/// new state or [`IncrementalCost::resync`].
///
/// ```
/// use rand::SeedableRng;
/// use trivolve_criteria::{IncrementalCost, Objective};
/// use trivolve_geom::{generate, random_insertion, FlipPolicy, PointSet};
///
/// let set = PointSet::new(generate::uniform(300, 4)).unwrap().points;
/// let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
/// let mut tri = random_insertion(&set, &mut rng, FlipPolicy::None);
///
/// let objective = Objective::parse("0.33*mw + 0.33*mimas + 0.33*mamis").unwrap();
/// let eval = objective.normalized_against(&tri); // once per point set
/// let mut state = IncrementalCost::new(&eval, &tri);
///
/// // Local search: flip every edge whose flip lowers the cost, until none does.
/// loop {
///     let edges: Vec<_> = tri.inner_edges().collect();
///     let mut improved = false;
///     for e in edges {
///         if let Ok(delta) = state.delta_for_flip(&tri, e) {
///             if delta < -1e-12 {
///                 state.flip(&mut tri, e).unwrap();
///                 improved = true;
///             }
///         }
///     }
///     if !improved {
///         break;
///     }
/// }
/// assert!((state.cost() - eval.cost(&tri)).abs() <= 1e-9 * eval.cost(&tri).abs().max(1.0));
/// ```
#[derive(Clone, Debug)]
pub struct IncrementalCost {
    eval: Evaluator,
    /// What resync and apply need from a triangle (its sides, for edge terms).
    needs: Needs,
    /// What a delta needs from the two new triangles (edge terms only look at
    /// the diagonal, measured on its own).
    needs_delta: Needs,
    any_edges: bool,
    states: Vec<State>,
    /// The upward normal of every triangle slot, kept when a term is a
    /// terrain term (empty otherwise).
    normals: Vec<[f64; 3]>,
    /// The check points each triangle slot holds, ascending, kept when a
    /// term is measured at check points (empty otherwise).
    held: Vec<Vec<u32>>,
    /// Per term, the part no flip changes (check points at vertices).
    fixed: Vec<Option<f64>>,
    values: Vec<f64>,
    cost: f64,
}

impl IncrementalCost {
    /// Evaluates `tri` in full and keeps what later flips need: O(n) time, and
    /// O(n) memory per extreme or triangle-sum term, and per edge-sum term
    /// up to 2^18 triangles.
    pub fn new(eval: &Evaluator, tri: &Triangulation) -> IncrementalCost {
        let mut s = IncrementalCost::new_empty(eval);
        s.resync(tri);
        s
    }

    /// A state with no terms yet (filled by `resync` or `splice`).
    fn new_empty(eval: &Evaluator) -> IncrementalCost {
        let any_edges = eval.compiled.iter().any(|c| c.on_edges);
        let needs = Needs { lengths: eval.needs.lengths || any_edges, ..eval.needs };
        let needs_delta = Needs { lengths: false, ..eval.needs };
        IncrementalCost {
            eval: eval.clone(),
            needs,
            needs_delta,
            any_edges,
            states: Vec::new(),
            normals: Vec::new(),
            held: Vec::new(),
            fixed: Vec::new(),
            values: Vec::new(),
            cost: 0.0,
        }
    }

    /// Recomputes everything from `tri` (after changes not made through this state).
    pub fn resync(&mut self, tri: &Triangulation) {
        let nt = tri.num_triangles();
        let mut states: Vec<State> = self
            .eval
            .compiled
            .iter()
            .map(|c| match (c.on_edges, c.agg) {
                (true, Agg::Sum) if c.surface => State::PairSum { sum: Sum::default() },
                (true, _) if c.surface => State::PairExtreme { tree: MinTree::new(Vec::new()), sign: sign_of(c.agg) },
                (true, Agg::Sum) => {
                    State::EdgeSum { sum: Sum::default(), cache: keeps_edge_shares(nt).then(|| vec![0.0; nt]) }
                }
                (false, Agg::Sum) => State::TriSum { sum: Sum::default(), cache: vec![0.0; nt] },
                (true, _) => State::EdgeExtreme { tree: MinTree::new(Vec::new()), sign: sign_of(c.agg) },
                (false, _) => State::TriExtreme { tree: MinTree::new(Vec::new()), sign: sign_of(c.agg) },
            })
            .collect();
        let mut leaves: Vec<Vec<f64>> = states
            .iter()
            .map(|s| match s {
                State::EdgeExtreme { .. } | State::PairExtreme { .. } => vec![f64::INFINITY; 3 * nt],
                State::TriExtreme { .. } => vec![f64::INFINITY; nt],
                _ => Vec::new(),
            })
            .collect();
        let pts = tri.points().points();
        self.normals = eval::normals_of(&self.eval.compiled, tri);
        let check_points = tri.points().check_points().filter(|_| self.eval.compiled.iter().any(|c| c.samples));
        self.held = match check_points {
            Some(_) => (0..nt as u32)
                .map(|t| {
                    let mut held = Vec::new();
                    tri.check_points_in(t, &mut held);
                    held
                })
                .collect(),
            None => Vec::new(),
        };
        self.fixed =
            self.eval.compiled.iter().map(|c| c.vertex_samples_value(tri.points()).filter(|_| c.samples)).collect();
        let heights = tri.points().heights();
        let (normals, held) = (&self.normals, &self.held);
        for (t, (tv, av)) in tri.triangles().iter().zip(tri.adjacency()).enumerate() {
            let (p, cv, a, r) = tri_points_rotated(pts, *tv, *av);
            let m = measure::triangle(&p, self.needs);
            for ((state, leaf), c) in states.iter_mut().zip(leaves.iter_mut()).zip(&self.eval.compiled) {
                if c.samples {
                    let v = check_points.and_then(|cp| c.samples_value(cp, &p, heights_of(heights, cv), &held[t]));
                    match state {
                        State::TriSum { sum, cache } => {
                            cache[t] = v.unwrap_or(0.0);
                            sum.add(cache[t]);
                        }
                        State::TriExtreme { sign, .. } => leaf[t] = key(v, *sign),
                        _ => {}
                    }
                    continue;
                }
                match state {
                    State::EdgeSum { sum, cache } => {
                        let v = held_edges_value(c, &p, &a, &m.sides);
                        if let Some(cache) = cache {
                            cache[t] = v;
                        }
                        sum.add(v);
                    }
                    State::TriSum { sum, cache } => {
                        let v =
                            c.tri_item(&m.by_slot(), &p, normals.get(t).copied().unwrap_or_default()).unwrap_or(0.0);
                        cache[t] = v;
                        sum.add(v);
                    }
                    State::PairSum { sum } => {
                        for e in 0..3 {
                            if a[e] != NONE && (t as u32) < a[e] {
                                let (n, o) = (normals[t], normals[a[e] as usize]);
                                if let Some(v) = c.pair_value(p[(e + 1) % 3], p[(e + 2) % 3], n, o) {
                                    sum.add(v);
                                }
                            }
                        }
                    }
                    State::PairExtreme { sign, .. } => {
                        for e in 0..3 {
                            if a[e] != NONE {
                                let (n, o) = (normals[t], normals[a[e] as usize]);
                                let v = c.pair_value(p[(e + 1) % 3], p[(e + 2) % 3], n, o);
                                leaf[3 * t + (e + r) % 3] = key(v, *sign);
                            }
                        }
                    }
                    State::EdgeExtreme { sign, .. } => {
                        for e in 0..3 {
                            let v = c.edge_value(p[(e + 1) % 3], p[(e + 2) % 3], m.sides[e]);
                            leaf[3 * t + (e + r) % 3] = key(v, *sign);
                        }
                    }
                    State::TriExtreme { sign, .. } => {
                        leaf[t] = key(c.tri_item(&m.by_slot(), &p, normals.get(t).copied().unwrap_or_default()), *sign)
                    }
                }
            }
        }
        for (state, leaf) in states.iter_mut().zip(leaves) {
            match state {
                State::EdgeExtreme { tree, .. } | State::TriExtreme { tree, .. } | State::PairExtreme { tree, .. } => {
                    *tree = MinTree::new(leaf)
                }
                _ => {}
            }
        }
        self.states = states;
        self.refresh();
    }

    /// The state of `tri`, a triangulation spliced from whole triangles of
    /// other triangulations and new triangles, in the order of
    /// [`Triangulation::splice_trusted`] with the same pieces, each given here
    /// by its source's state and keep mask. The kept triangles' values are
    /// copied from their sources' states and only the new triangles are
    /// measured, so a crossover child costs a fraction of
    /// [`IncrementalCost::new`], whose result this is bit for bit: the same
    /// values, summed in the same order. Falls back to `new` when a source
    /// state was made for another objective, and for an objective with a
    /// terrain term (whose edge items depend on the neighbours, which a splice
    /// changes at every seam).
    pub fn splice(eval: &Evaluator, tri: &Triangulation, pieces: &[(&IncrementalCost, &[bool])]) -> IncrementalCost {
        let nt = tri.num_triangles();
        let same_terms = |s: &IncrementalCost| {
            s.states.len() == eval.compiled.len()
                && s.states.iter().zip(&eval.compiled).all(|(st, c)| {
                    matches!(
                        (st, c.on_edges, c.agg),
                        (State::EdgeSum { .. }, true, Agg::Sum)
                            | (State::TriSum { .. }, false, Agg::Sum)
                            | (State::EdgeExtreme { .. }, true, Agg::Min | Agg::Max)
                            | (State::TriExtreme { .. }, false, Agg::Min | Agg::Max)
                    )
                })
        };
        let kept: usize = pieces.iter().map(|(_, keep)| keep.iter().filter(|&&k| k).count()).sum();
        // Check-point terms: which triangle holds a check point changes at every seam too.
        let surface = eval.compiled.iter().any(|c| c.surface || c.samples);
        if surface || kept > nt || !pieces.iter().all(|(s, _)| same_terms(s)) {
            return IncrementalCost::new(eval, tri);
        }
        let mut s = IncrementalCost::new_empty(eval);
        let pts = tri.points().points();
        // Measures of the new triangles (slots kept..nt), computed once for every term.
        let fresh: Vec<Fresh> = (kept..nt)
            .map(|t| {
                let (p, _, a, r) = tri_points_rotated(pts, tri.triangles()[t], tri.adjacency()[t]);
                Fresh { p, a, m: measure::triangle(&p, s.needs), r }
            })
            .collect();
        // The kept triangles come first, piece by piece, in source order:
        // each term copies their values in runs and measures only `fresh`.
        // The values of term k kept from each piece (the matched terms above
        // make every source the right kind).
        let sources = |k: usize, values: fn(&State) -> &[f64]| -> Vec<(&[f64], &[bool])> {
            pieces.iter().map(|(st, keep)| (values(&st.states[k]), *keep)).collect()
        };
        let mut states: Vec<State> = Vec::with_capacity(eval.compiled.len());
        for (k, c) in eval.compiled.iter().enumerate() {
            let state = match (c.on_edges, c.agg) {
                (true, Agg::Sum) => {
                    // Each triangle's share, summed in slot order as `resync`
                    // does (so the same bits): copied from the sources' caches
                    // for the kept triangles when they have them, else
                    // measured (its sides as `measure::triangle` gives them).
                    let cached: Option<Vec<(&[f64], &[bool])>> = pieces
                        .iter()
                        .map(|(st, keep)| match &st.states[k] {
                            State::EdgeSum { cache: Some(cache), .. } => Some((cache.as_slice(), *keep)),
                            _ => None,
                        })
                        .collect();
                    let share = |f: &Fresh| held_edges_value(c, &f.p, &f.a, &f.m.sides);
                    let lengths = Needs { lengths: true, ..Needs::default() };
                    let measured = |t: usize| {
                        let (p, _, a) = tri_points(pts, tri.triangles()[t], tri.adjacency()[t]);
                        held_edges_value(c, &p, &a, &measure::triangle(&p, lengths).sides)
                    };
                    let cache = match cached {
                        Some(sources) if keeps_edge_shares(nt) => {
                            let mut cache = Vec::with_capacity(nt);
                            copy_kept(&mut cache, 1, &sources);
                            // A share a flip left unknown (NaN) is measured now.
                            for (t, v) in cache.iter_mut().enumerate().filter(|(_, v)| v.is_nan()) {
                                *v = measured(t);
                            }
                            cache.extend(fresh.iter().map(share));
                            cache
                        }
                        _ => (0..nt)
                            .map(|t| match t.checked_sub(kept).and_then(|f| fresh.get(f)) {
                                Some(f) => share(f),
                                None => measured(t),
                            })
                            .collect(),
                    };
                    let mut sum = Sum::default();
                    for &v in &cache {
                        sum.add(v);
                    }
                    State::EdgeSum { sum, cache: keeps_edge_shares(nt).then_some(cache) }
                }
                (false, Agg::Sum) => {
                    let mut cache = Vec::with_capacity(nt);
                    copy_kept(
                        &mut cache,
                        1,
                        &sources(k, |st| match st {
                            State::TriSum { cache, .. } => cache,
                            _ => &[],
                        }),
                    );
                    cache.extend(fresh.iter().map(|f| c.tri_value(&f.m, &f.p).unwrap_or(0.0)));
                    let mut sum = Sum::default();
                    for &v in &cache {
                        sum.add(v);
                    }
                    State::TriSum { sum, cache }
                }
                (true, agg) => {
                    let sign = sign_of(agg);
                    let mut leaf = Vec::with_capacity(3 * nt);
                    copy_kept(
                        &mut leaf,
                        3,
                        &sources(k, |st| match st {
                            State::EdgeExtreme { tree, .. } => tree.leaves(),
                            _ => &[],
                        }),
                    );
                    for Fresh { p, m, r, .. } in &fresh {
                        let mut slots = [f64::INFINITY; 3];
                        for e in 0..3 {
                            slots[(e + r) % 3] = key(c.edge_value(p[(e + 1) % 3], p[(e + 2) % 3], m.sides[e]), sign);
                        }
                        leaf.extend_from_slice(&slots);
                    }
                    State::EdgeExtreme { tree: MinTree::new(leaf), sign }
                }
                (false, agg) => {
                    let sign = sign_of(agg);
                    let mut leaf = Vec::with_capacity(nt);
                    copy_kept(
                        &mut leaf,
                        1,
                        &sources(k, |st| match st {
                            State::TriExtreme { tree, .. } => tree.leaves(),
                            _ => &[],
                        }),
                    );
                    leaf.extend(fresh.iter().map(|f| key(c.tri_value(&f.m, &f.p), sign)));
                    State::TriExtreme { tree: MinTree::new(leaf), sign }
                }
            };
            states.push(state);
        }
        s.states = states;
        s.refresh();
        s
    }

    fn refresh(&mut self) {
        self.values = self
            .states
            .iter()
            .zip(&self.eval.compiled)
            .enumerate()
            .map(|(k, (s, c))| {
                let v = match s {
                    State::EdgeSum { sum, .. } | State::TriSum { sum, .. } | State::PairSum { sum } => sum.value(),
                    State::EdgeExtreme { tree, sign }
                    | State::TriExtreme { tree, sign }
                    | State::PairExtreme { tree, sign } => {
                        if tree.root() == f64::INFINITY {
                            return with_fixed(c.agg, None, self.fixed.get(k).copied().flatten()).unwrap_or(0.0);
                        }
                        from_key(tree.root(), *sign)
                    }
                };
                with_fixed(c.agg, Some(v), self.fixed.get(k).copied().flatten()).unwrap_or(0.0)
            })
            .collect();
        self.cost = self.eval.cost_of(&self.values);
    }

    /// The current cost (equal to [`Evaluator::cost`] of the bound triangulation,
    /// to the tolerance in the module documentation).
    pub fn cost(&self) -> f64 {
        self.cost
    }

    /// The current raw value of each term.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The evaluator whose terms, scales and coefficients this state tracks.
    pub fn evaluator(&self) -> &Evaluator {
        &self.eval
    }

    /// The triangle slot holding the item that decides extreme term `k`
    /// (the worst triangle, or a triangle of the worst edge), in O(log n);
    /// `None` for a sum term or when the term counts no item. Where local
    /// search on an extreme criterion starts (edge insertion).
    pub fn extreme_triangle(&self, k: usize) -> Option<u32> {
        match self.states.get(k)? {
            State::TriExtreme { tree, .. } => tree.argmin().map(|s| s as u32),
            State::EdgeExtreme { tree, .. } | State::PairExtreme { tree, .. } => tree.argmin().map(|s| (s / 3) as u32),
            _ => None,
        }
    }

    /// The change of the cost if inner edge `e` of `tri` were flipped
    /// (negative: the flip improves), without flipping. Refused exactly when
    /// [`Triangulation::flip`] would refuse. O(1) for sum terms, O(log n) at
    /// worst for extreme terms.
    pub fn delta_for_flip(&self, tri: &Triangulation, e: EdgeRef) -> Result<f64, FlipError> {
        let q = tri.quad(e)?;
        // The same exact test as `Triangulation::flip`.
        let ps = tri.points();
        if !(ps.orient(q.a, q.b, q.d) > 0.0 && ps.orient(q.d, q.c, q.a) > 0.0) {
            return Err(FlipError::NotConvex(e));
        }
        if tri.is_constrained(e) {
            return Err(FlipError::Constrained(e));
        }
        Ok(self.delta_for_quad(tri, &q))
    }

    /// [`IncrementalCost::delta_for_flip`] for a quadrilateral the caller
    /// knows to be strictly convex (from [`Triangulation::quad`] and
    /// [`Triangulation::is_flippable`]); for a non-convex one the result is
    /// finite but meaningless.
    pub fn delta_for_quad(&self, tri: &Triangulation, q: &Quad) -> f64 {
        let pts = tri.points().points();
        let new_t = tri_points(pts, [q.a, q.b, q.d], [NONE; 3]).0;
        let new_u = tri_points(pts, [q.d, q.c, q.a], [NONE; 3]).0;
        let mt = measure::triangle(&new_t, self.needs_delta).by_slot();
        let mu = measure::triangle(&new_u, self.needs_delta).by_slot();
        let (pa, pb, pc, pd) = (pts[q.a as usize], pts[q.b as usize], pts[q.c as usize], pts[q.d as usize]);
        let (old_len, new_len) = if self.any_edges { (length(pb, pc), length(pa, pd)) } else { (0.0, 0.0) };
        let (t, u) = (q.t as usize, q.u as usize);
        let (s1, s2) = (3 * t + q.ti as usize, 3 * u + q.uj as usize);
        // Terrain terms: the normals before (`old`) and after (`new`) the flip, of t and u.
        let surface = !self.normals.is_empty();
        let (old, new) = if surface {
            let z = tri.points().heights();
            (
                [self.normals[t], self.normals[u]],
                [normal_of(pts, z, [q.a, q.b, q.d]), normal_of(pts, z, [q.d, q.c, q.a])],
            )
        } else {
            ([[0.0; 3]; 2], [[0.0; 3]; 2])
        };
        let outer = if surface { outer_edges(tri, q) } else { [(0, 0, NONE, 0, 0); 4] };
        // Check-point terms: the check points of t and u, split by the new diagonal.
        let check_points = tri.points().check_points().filter(|_| !self.held.is_empty());
        let (held_t, held_u) = match check_points {
            Some(_) => self.split_held(tri, q),
            None => (Vec::new(), Vec::new()),
        };
        let new_z = check_points.map(|_| {
            let z = tri.points().heights();
            let cv = |v: [u32; 3]| heights_of(z, tri_points(pts, v, [NONE; 3]).1);
            [cv([q.a, q.b, q.d]), cv([q.d, q.c, q.a])]
        });
        let samples_of = |c: &crate::eval::Compiled| -> [Option<f64>; 2] {
            match (check_points, new_z) {
                (Some(cp), Some(z)) => {
                    [c.samples_value(cp, &new_t, z[0], &held_t), c.samples_value(cp, &new_u, z[1], &held_u)]
                }
                _ => [None, None],
            }
        };

        // The change of term k's value f_k.
        let delta_f = |k: usize| -> f64 {
            let c = &self.eval.compiled[k];
            match &self.states[k] {
                State::EdgeSum { .. } => {
                    c.edge_value(pa, pd, new_len).unwrap_or(0.0) - c.edge_value(pb, pc, old_len).unwrap_or(0.0)
                }
                State::TriSum { cache, .. } if c.samples => {
                    let [vt, vu] = samples_of(c);
                    (vt.unwrap_or(0.0) - cache[t]) + (vu.unwrap_or(0.0) - cache[u])
                }
                State::TriSum { cache, .. } => {
                    (c.tri_item(&mt, &new_t, new[0]).unwrap_or(0.0) - cache[t])
                        + (c.tri_item(&mu, &new_u, new[1]).unwrap_or(0.0) - cache[u])
                }
                State::PairSum { .. } => {
                    let mut d = c.pair_value(pa, pd, new[0], new[1]).unwrap_or(0.0)
                        - c.pair_value(pb, pc, old[0], old[1]).unwrap_or(0.0);
                    for &(p, q, nb, before, after) in outer.iter().filter(|o| o.2 != NONE) {
                        let (p, q, n) = (pts[p as usize], pts[q as usize], self.normals[nb as usize]);
                        d += c.pair_value(p, q, new[after], n).unwrap_or(0.0)
                            - c.pair_value(p, q, old[before], n).unwrap_or(0.0);
                    }
                    d
                }
                State::PairExtreme { tree, sign } => {
                    // Every half-edge slot whose value the flip changes: the six of
                    // t and u, and the outer neighbours' slots facing them.
                    let mut skip = [usize::MAX; 10];
                    for k in 0..3 {
                        skip[k] = 3 * t + k;
                        skip[3 + k] = 3 * u + k;
                    }
                    let mut n_skip = 6;
                    let mut new_key = key(c.pair_value(pa, pd, new[0], new[1]), *sign);
                    for &(p, q, nb, before, after) in outer.iter().filter(|o| o.2 != NONE) {
                        skip[n_skip] = 3 * nb as usize + corner_facing(tri, nb, [t as u32, u as u32][before]);
                        n_skip += 1;
                        let (p, q) = (pts[p as usize], pts[q as usize]);
                        new_key = new_key.min(key(c.pair_value(p, q, new[after], self.normals[nb as usize]), *sign));
                    }
                    let skip = &mut skip[..n_skip];
                    let m = tree.root();
                    let rest = if skip.iter().all(|&s| tree.leaf(s) > m) {
                        m
                    } else {
                        skip.sort_unstable();
                        min_excluding_all(tree, skip)
                    };
                    from_key(rest.min(new_key), *sign) - self.values[k]
                }
                State::EdgeExtreme { tree, sign } => {
                    let m = tree.root();
                    let rest = if tree.leaf(s1) > m { m } else { tree.min_excluding(s1, s2) };
                    let new = rest.min(key(c.edge_value(pa, pd, new_len), *sign));
                    from_key(new, *sign) - self.values[k]
                }
                State::TriExtreme { tree, sign } => {
                    let m = tree.root();
                    let rest = if tree.leaf(t) > m && tree.leaf(u) > m { m } else { tree.min_excluding(t, u) };
                    let [vt, vu] = if c.samples {
                        samples_of(c)
                    } else {
                        [c.tri_item(&mt, &new_t, new[0]), c.tri_item(&mu, &new_u, new[1])]
                    };
                    let new = rest.min(key(vt, *sign)).min(key(vu, *sign));
                    let counted = (new != f64::INFINITY).then(|| from_key(new, *sign));
                    with_fixed(c.agg, counted, self.fixed.get(k).copied().flatten()).unwrap_or(0.0) - self.values[k]
                }
            }
        };

        match self.eval.objective().combine() {
            Combine::Sum => {
                let mut d = 0.0f64;
                for (k, coef) in self.eval.coef.iter().enumerate() {
                    d += coef * delta_f(k);
                }
                d.clamp(-f64::MAX, f64::MAX)
            }
            Combine::Product => {
                let mut buf = [0.0f64; 8];
                let mut big = Vec::new();
                let n = self.states.len();
                let vals: &mut [f64] = if n <= buf.len() {
                    &mut buf[..n]
                } else {
                    big.resize(n, 0.0);
                    &mut big
                };
                for (k, v) in vals.iter_mut().enumerate() {
                    *v = (self.values[k] + delta_f(k)).max(0.0);
                }
                (self.eval.cost_of(vals) - self.cost).clamp(-f64::MAX, f64::MAX)
            }
        }
    }

    /// Updates the state after `tri_after` had the flip of `quad` applied
    /// (`quad` as [`Triangulation::quad`] gave it *before* the flip).
    pub fn apply_flip(&mut self, tri_after: &Triangulation, quad: &Quad) {
        let pts = tri_after.points().points();
        let tris = tri_after.triangles();
        let adj = tri_after.adjacency();
        let (pa, pb, pc, pd) = (pts[quad.a as usize], pts[quad.b as usize], pts[quad.c as usize], pts[quad.d as usize]);
        let (old_len, new_len) = if self.any_edges { (length(pb, pc), length(pa, pd)) } else { (0.0, 0.0) };
        let slots = [quad.t as usize, quad.u as usize];
        let geo: [([Point; 3], usize, TriangleMeasures); 2] = slots.map(|s| {
            let (p, _, _, r) = tri_points_rotated(pts, tris[s], adj[s]);
            (p, r, measure::triangle(&p, self.needs))
        });
        // Terrain terms: t's and u's normals before and after, and the outer
        // edges (after the flip `t = (a, b, d)` with neighbours across b-d,
        // -, a-b; `u = (d, c, a)` across c-a, -, d-c).
        let surface = !self.normals.is_empty();
        let (old, new) = if surface {
            let z = tri_after.points().heights();
            ([self.normals[slots[0]], self.normals[slots[1]]], slots.map(|s| normal_of(pts, z, tris[s])))
        } else {
            ([[0.0; 3]; 2], [[0.0; 3]; 2])
        };
        let (at, au) = (adj[slots[0]], adj[slots[1]]);
        let outer = [
            (quad.a, quad.b, at[2], 0, 0),
            (quad.c, quad.a, au[0], 0, 1),
            (quad.b, quad.d, at[0], 1, 0),
            (quad.d, quad.c, au[2], 1, 1),
        ];
        if surface {
            for (k, &s) in slots.iter().enumerate() {
                self.normals[s] = new[k];
            }
        }
        let check_points = tri_after.points().check_points().filter(|_| !self.held.is_empty());
        if check_points.is_some() {
            let (held_t, held_u) = self.split_held(tri_after, quad);
            (self.held[slots[0]], self.held[slots[1]]) = (held_t, held_u);
        }
        let z = tri_after.points().heights();
        let sampled: [Option<&[u32]>; 2] = slots.map(|s| check_points.map(|_| self.held[s].as_slice()));
        let normals = &self.normals;
        let normal = |k: usize| if surface { new[k] } else { [0.0; 3] };
        for (state, c) in self.states.iter_mut().zip(&self.eval.compiled) {
            if c.samples {
                for (k, &s) in slots.iter().enumerate() {
                    let (p, cv, _) = tri_points(pts, tris[s], adj[s]);
                    let v = match (check_points, sampled[k]) {
                        (Some(cp), Some(held)) => c.samples_value(cp, &p, heights_of(z, cv), held),
                        _ => None,
                    };
                    match state {
                        State::TriSum { sum, cache } => {
                            sum.add(v.unwrap_or(0.0));
                            sum.add(-cache[s]);
                            cache[s] = v.unwrap_or(0.0);
                        }
                        State::TriExtreme { tree, sign } => tree.set(s, key(v, *sign)),
                        _ => {}
                    }
                }
                continue;
            }
            match state {
                State::EdgeSum { sum, cache } => {
                    sum.add(c.edge_value(pa, pd, new_len).unwrap_or(0.0));
                    sum.add(-c.edge_value(pb, pc, old_len).unwrap_or(0.0));
                    // The two shares are measured again only if a splice keeps them.
                    if let Some(cache) = cache {
                        for &s in &slots {
                            cache[s] = f64::NAN;
                        }
                    }
                }
                State::TriSum { sum, cache } => {
                    for (k, (&s, (p, _, m))) in slots.iter().zip(&geo).enumerate() {
                        let v = c.tri_item(&m.by_slot(), p, normal(k)).unwrap_or(0.0);
                        sum.add(v);
                        sum.add(-cache[s]);
                        cache[s] = v;
                    }
                }
                State::EdgeExtreme { tree, sign } => {
                    for (&s, (p, r, m)) in slots.iter().zip(&geo) {
                        for e in 0..3 {
                            let v = c.edge_value(p[(e + 1) % 3], p[(e + 2) % 3], m.sides[e]);
                            tree.set(3 * s + (e + r) % 3, key(v, *sign));
                        }
                    }
                }
                State::TriExtreme { tree, sign } => {
                    for (k, (&s, (p, _, m))) in slots.iter().zip(&geo).enumerate() {
                        tree.set(s, key(c.tri_item(&m.by_slot(), p, normal(k)), *sign));
                    }
                }
                State::PairSum { sum } => {
                    sum.add(c.pair_value(pa, pd, new[0], new[1]).unwrap_or(0.0));
                    sum.add(-c.pair_value(pb, pc, old[0], old[1]).unwrap_or(0.0));
                    for &(p, q, nb, before, after) in outer.iter().filter(|o| o.2 != NONE) {
                        let (p, q, n) = (pts[p as usize], pts[q as usize], normals[nb as usize]);
                        sum.add(c.pair_value(p, q, new[after], n).unwrap_or(0.0));
                        sum.add(-c.pair_value(p, q, old[before], n).unwrap_or(0.0));
                    }
                }
                State::PairExtreme { tree, sign } => {
                    // Both sides of every edge of t and u (the diagonal, and the
                    // outer edges with their neighbours' slots).
                    for &s in &slots {
                        for e in 0..3 {
                            let nb = adj[s][e];
                            if nb == NONE {
                                tree.set(3 * s + e, f64::INFINITY);
                                continue;
                            }
                            let (p, q) = (pts[tris[s][(e + 1) % 3] as usize], pts[tris[s][(e + 2) % 3] as usize]);
                            let v = key(c.pair_value(p, q, normals[s], normals[nb as usize]), *sign);
                            tree.set(3 * s + e, v);
                            tree.set(3 * nb as usize + corner_facing(tri_after, nb, s as u32), v);
                        }
                    }
                }
            }
        }
        self.refresh();
    }

    /// The check points of the quadrilateral's triangles `t` and `u`, split by
    /// the diagonal `a-d` the flip makes: those of the new `t = (a, b, d)`
    /// (left of `d -> a`, exactly) and those of the new `u`, both ascending.
    /// `q` is the quadrilateral as [`Triangulation::quad`] gave it before the
    /// flip (its corners are the same points after it).
    fn split_held(&self, tri: &Triangulation, q: &Quad) -> (Vec<u32>, Vec<u32>) {
        let set = tri.points();
        let (a, b) = (&self.held[q.t as usize], &self.held[q.u as usize]);
        let (mut in_t, mut in_u) = (Vec::new(), Vec::new());
        let (mut i, mut j) = (0, 0);
        while i < a.len() || j < b.len() {
            let next = if j == b.len() || (i < a.len() && a[i] < b[j]) {
                i += 1;
                a[i - 1]
            } else {
                j += 1;
                b[j - 1]
            };
            if set.check_point_left_of(q.d, q.a, next) {
                in_t.push(next);
            } else {
                in_u.push(next);
            }
        }
        (in_t, in_u)
    }

    /// Flips inner edge `e` of `tri` and updates the state; returns the new edge.
    pub fn flip(&mut self, tri: &mut Triangulation, e: EdgeRef) -> Result<EdgeRef, FlipError> {
        let q = tri.quad(e)?;
        let new = tri.flip(e)?;
        self.apply_flip(tri, &q);
        Ok(new)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_tree_queries_match_a_scan() {
        let vals: Vec<f64> = (0..37).map(|i| ((i * 7919) % 101) as f64).collect();
        let mut tree = MinTree::new(vals.clone());
        let mut vals = vals;
        for step in 0..200 {
            let i = (step * 13) % vals.len();
            let v = ((step * 31) % 97) as f64;
            vals[i] = v;
            tree.set(i, v);
            assert_eq!(tree.root(), vals.iter().copied().fold(f64::INFINITY, f64::min));
            let (a, b) = (step % 37, (step * 5 + 3) % 37);
            if a != b {
                let want = vals
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| *k != a && *k != b)
                    .map(|(_, v)| *v)
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(tree.min_excluding(a, b), want);
            }
        }
        let one = MinTree::new(vec![3.0]);
        assert_eq!(one.root(), 3.0);
        let m = tree.argmin().unwrap();
        assert_eq!(vals[m], vals.iter().copied().fold(f64::INFINITY, f64::min));
    }

    /// The shares an edge-sum term keeps per triangle are, after flips made
    /// through the state, the ones a full build computes; and a splice from
    /// sources that keep none (meshes above `EDGE_CACHE_MAX_TRIANGLES`)
    /// measures the same bits.
    #[test]
    fn edge_sum_shares_survive_flips_and_a_splice_without_them_sums_the_same() {
        use rand::{Rng, SeedableRng};
        use trivolve_geom::{generate, random_insertion, FlipPolicy, PointSet};
        let set = PointSet::new(generate::uniform(200, 3)).unwrap().points;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let a = random_insertion(&set, &mut rng, FlipPolicy::None);
        let objective = crate::Objective::parse("0.5*mw + 0.3*mimas + mw{x<0.5}").unwrap();
        let eval = objective.normalized_against(&a);
        let state_a = IncrementalCost::new(&eval, &a);
        let (mut b, mut state_b) = (a.clone(), state_a.clone());
        let mut flips = 0;
        while flips < 300 {
            let e = EdgeRef::new(rng.random_range(0..b.num_triangles() as u32), rng.random_range(0..3u8));
            flips += u32::from(state_b.flip(&mut b, e).is_ok());
        }
        let caches = |s: &IncrementalCost| -> Vec<Vec<f64>> {
            s.states
                .iter()
                .filter_map(|st| match st {
                    State::EdgeSum { cache: Some(c), .. } => Some(c.clone()),
                    _ => None,
                })
                .collect()
        };
        let (flipped, full_b) = (caches(&state_b), caches(&IncrementalCost::new(&eval, &b)));
        assert_eq!(flipped.len(), 2);
        for (got, want) in flipped.iter().zip(&full_b) {
            assert!(got.iter().any(|v| v.is_nan()));
            assert!(got.iter().zip(want).all(|(g, w)| g.is_nan() || g == w));
        }

        let strip = |s: &IncrementalCost| {
            let mut s = s.clone();
            for st in &mut s.states {
                if let State::EdgeSum { cache, .. } = st {
                    *cache = None;
                }
            }
            s
        };
        let keep_a: Vec<bool> = (0..a.num_triangles()).map(|_| rng.random_bool(0.5)).collect();
        let keep_b: Vec<bool> = (0..b.num_triangles())
            .map(|s| !keep_a[s] && b.triangles()[s] == a.triangles()[s] && rng.random_bool(0.5))
            .collect();
        assert!(keep_b.iter().any(|&k| k));
        let new: Vec<[u32; 3]> =
            (0..a.num_triangles()).filter(|&s| !keep_a[s] && !keep_b[s]).map(|s| a.triangles()[s]).collect();
        let child = Triangulation::splice_trusted(set.clone(), &[(&a, &keep_a), (&b, &keep_b)], new).unwrap();
        let full = IncrementalCost::new(&eval, &child);
        for (sa, sb) in [(state_a.clone(), state_b.clone()), (strip(&state_a), strip(&state_b))] {
            let spliced = IncrementalCost::splice(&eval, &child, &[(&sa, &keep_a), (&sb, &keep_b)]);
            assert_eq!(spliced.values(), full.values());
            assert_eq!(spliced.cost(), full.cost());
            assert_eq!(caches(&spliced), caches(&full));
        }
        // `b` spliced from two halves of itself keeps its flipped triangles,
        // whose shares are unknown: measured, the same bits as a full build.
        let half: Vec<bool> = (0..b.num_triangles()).map(|_| rng.random_bool(0.5)).collect();
        let other: Vec<bool> = half.iter().map(|&k| !k).collect();
        let again = Triangulation::splice_trusted(set.clone(), &[(&b, &half), (&b, &other)], Vec::new()).unwrap();
        let spliced = IncrementalCost::splice(&eval, &again, &[(&state_b, &half), (&state_b, &other)]);
        let full = IncrementalCost::new(&eval, &again);
        assert_eq!(spliced.values(), full.values());
        assert_eq!(caches(&spliced), caches(&full));
    }

    #[test]
    fn compensated_sum_recovers_small_terms() {
        let mut s = Sum::default();
        s.add(1e16);
        for _ in 0..1000 {
            s.add(1.0);
        }
        s.add(-1e16);
        assert_eq!(s.value(), 1000.0);
    }
}
