//! The exact minimum weight triangulation (MWT) at scale.
//!
//! 1. **Candidates** (`candidates`): the pairs that pass the diamond test
//!    and hold no point; a superset of the edges of every MWT.
//! 2. **LMT-skeleton** (`lmt`): edges that cannot be in a locally minimal
//!    triangulation are removed; surviving edges that no surviving edge
//!    crosses are *certain*, i.e. in every MWT.
//! 3. **Faces** (`faces`): the skeleton cuts the hull into faces; each is
//!    triangulated independently and optimally:
//!    - a simple polygon with nothing inside by the `O(k^3)` polygon DP
//!      (module `polygon_dp`), with the surviving edges inside the face as
//!      the usable diagonals;
//!    - any other face (points inside, dangling edges, holes) by the exact
//!      region search (module `region`), within a budget.
//! 4. **What is left** (faces too large for the DP or the search, or whose
//!    search ran out of budget): with the cargo feature `exact`, all of them
//!    together go to the integer program of module `ip`, restricted to the
//!    alive empty triangles inside them with the skeleton edges fixed
//!    (within [`MwtOptions::ip_max_triangles`] and
//!    [`MwtOptions::ip_max_nodes`], counts, never a clock). That the
//!    restriction reaches every alive triangle of those faces: take any
//!    edge-connected set of alive triangles with no skeleton side, its
//!    lexicographically smallest vertex `v`, and the side at `v` that comes
//!    first clockwise; that side is a surviving non-skeleton edge, so some
//!    alive triangle lies beyond it, with a side at `v` further clockwise, a
//!    contradiction. So every such set touches a skeleton edge of its face.
//! 5. The MWT is the skeleton plus the faces' optima. A face that no solver
//!    finished is completed greedily; the result is then `certified: false`
//!    with a proven lower bound: the skeleton's weight, plus each solved
//!    face's optimum, plus for the unsolved faces the larger of the integer
//!    program's proven bound (when it ran) and the sum, per face, of the
//!    shortest surviving candidate edges it could use, as many as every
//!    triangulation of that face adds.
//!
//! Two kinds of input bypass the skeleton, whose candidate graph would have
//! `O(N^2)` edges and `O(N^3)` triangles there (module `special`): points in
//! convex position, and a convex polygon with one point inside (the
//! paper's Fig. 18); both are solved exactly by an interval DP over the hull.
//! Any other set whose candidate graph is that dense is triangulated
//! greedily, uncertified, with the lower bound of the `3N - 3 - h` shortest
//! candidate edges.
//!
//! Large sets run on a Hilbert-sorted copy of the points (memory locality),
//! and sets with extreme coordinates on a copy scaled by a power of two
//! (exact); the result is in the caller's numbering. Every triangulation produced is
//! validated by [`Triangulation::from_edges`]; the weight is the `mw`
//! criterion of `trivolve-criteria`.

pub(crate) mod candidates;
#[cfg(feature = "exact")]
pub(crate) mod empty;
pub(crate) mod faces;
pub(crate) mod lmt;
mod region;
mod special;

use rayon::prelude::*;
use trivolve_criteria::measure::length;
use trivolve_criteria::Criterion;
use trivolve_geom::{convex_hull, PointSet, Triangulation};

use crate::exact::Metric;
use crate::greedy::greedy_edges_until;
use crate::grid::Grid;
use crate::BaselineError;
use trivolve_local::polygon_dp;

use faces::Face;
use lmt::{Lmt, Status};

/// Limits of the exact MWT.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MwtOptions {
    /// The most regions the exact search of one general face may memoize
    /// before it gives up on that face (which then stays uncertified).
    pub region_budget: usize,
    /// General faces with more points than this are not searched.
    pub region_max_points: usize,
    /// Simple faces with more vertices than this are not given to the
    /// `O(k^3)` polygon DP (memory `O(k^2)`); the same bound applies to the
    /// hull of a set in convex position or with a single point inside.
    pub polygon_max_vertices: usize,
    /// When the candidate graph is this dense (the sum over points of the
    /// squared candidate degree, per point), its triangles are not listed
    /// (there would be `O(N^3)` of them, as for points nearly in convex
    /// position); the result is then the greedy triangulation, uncertified,
    /// with the lower bound of the shortest candidate edges.
    pub dense_degree2_per_point: usize,
    /// Feature `exact`: the faces left unsolved go to the integer program
    /// when they hold at most this many alive empty triangles in all (0: never).
    pub ip_max_triangles: usize,
    /// Feature `exact`: the most branch-and-bound nodes of that program; past
    /// them the faces stay unsolved, with the program's bound.
    pub ip_max_nodes: usize,
}

impl Default for MwtOptions {
    fn default() -> Self {
        MwtOptions {
            region_budget: 100_000,
            region_max_points: 60,
            polygon_max_vertices: 1_500,
            dense_degree2_per_point: 10_000,
            ip_max_triangles: 1_000_000,
            ip_max_nodes: 100_000,
        }
    }
}

/// What the MWT pipeline found on the way (for reports and benchmarks). For
/// the convex-position and one-point-inside cases the skeleton is the hull,
/// with one face (a polygon, or a general face), and no candidates are listed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MwtStats {
    /// Pairs that passed the diamond test.
    pub candidates: usize,
    /// Triangles of the candidate graph (three candidate edges).
    pub triangles: usize,
    /// Candidate edges the LMT-skeleton did not remove.
    pub surviving: usize,
    /// Edges of the LMT-skeleton (certain edges, hull included).
    pub skeleton: usize,
    /// Bounded faces of the skeleton.
    pub faces: usize,
    /// Faces that are triangles already (nothing to solve).
    pub triangle_faces: usize,
    /// Faces for the polygon DP: simple polygons with nothing inside.
    pub polygon_faces: usize,
    /// Faces for the region search: with holes or points inside.
    pub general_faces: usize,
    /// Faces that neither solved, solved by the integer program (feature `exact`).
    pub ip_faces: usize,
    /// Faces left to the greedy completion (uncertified).
    pub unsolved_faces: usize,
    /// The most points on one face.
    pub largest_face: usize,
}

/// The minimum weight triangulation, or the best found with a lower bound.
#[derive(Clone, Debug)]
pub struct MwtResult {
    /// The triangulation found, validated: the minimum weight one when `certified`.
    pub triangulation: Triangulation,
    /// Its weight: the `mw` criterion (sum of edge lengths).
    pub weight: f64,
    /// Whether `triangulation` is proven to have minimum weight.
    pub certified: bool,
    /// A proven lower bound on the minimum weight (`== weight` when certified).
    pub lower_bound: f64,
    /// What the skeleton and the face solvers did, for reports and benchmarks.
    pub stats: MwtStats,
}

/// The exact minimum weight triangulation of `points`, with default limits.
///
/// ```
/// use trivolve_baselines::mwt;
/// use trivolve_geom::{generate, PointSet};
/// let set = PointSet::new(generate::uniform(1_000, 7)).unwrap().points;
/// let r = mwt(&set).unwrap();
/// assert!(r.certified);
/// r.triangulation.validate().unwrap();
/// assert_eq!(r.lower_bound, r.weight);
/// ```
pub fn mwt(points: &PointSet) -> Result<MwtResult, BaselineError> {
    mwt_with(points, &MwtOptions::default())
}

fn internal(detail: impl Into<String>) -> BaselineError {
    BaselineError::Internal { what: "minimum weight triangulation", detail: detail.into() }
}

/// How one face ended.
enum FaceOutcome {
    /// Solved: the edges added inside, and their total length.
    Solved(Vec<(u32, u32)>, f64),
    /// Not solved: a lower bound on the length any triangulation adds inside.
    Unsolved(f64),
}

/// [`mwt`] with explicit limits.
pub fn mwt_with(points: &PointSet, options: &MwtOptions) -> Result<MwtResult, BaselineError> {
    mwt_until(points, options, &|| false)
}

/// [`mwt_with`], giving up with [`BaselineError::Cancelled`] soon after
/// `cancelled` returns true (polled per point while candidates are listed,
/// and between the pipeline's steps).
pub fn mwt_until(
    points: &PointSet,
    options: &MwtOptions,
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<MwtResult, BaselineError> {
    // Large sets run on a spatially sorted copy (memory locality), extreme
    // coordinates on a rescaled one; the edges come back in the caller's numbering.
    let (edges, certified, bound, stats) = match crate::spatial::working_copy(points) {
        Some(copy) => {
            let (es, c, b, s) = mwt_edges(&copy.points, options, cancelled)?;
            let back = &copy.original;
            // The bound is a length of the copy: back to the caller's units.
            (es.into_iter().map(|(x, y)| (back[x as usize], back[y as usize])).collect(), c, b / copy.scale, s)
        }
        None => mwt_edges(points, options, cancelled)?,
    };
    let triangulation = Triangulation::from_edges(points.clone(), &edges).map_err(|e| internal(e.to_string()))?;
    let weight = Criterion::Mw.evaluate(&triangulation);
    let lower_bound = if certified { weight } else { bound.min(weight) };
    Ok(MwtResult { triangulation, weight, certified, lower_bound, stats })
}

/// What the pipeline returns: all edges of the result, whether it is
/// certified, the lower bound, and the statistics.
type Pipeline = (Vec<(u32, u32)>, bool, f64, MwtStats);

/// The pipeline on `ps`.
fn mwt_edges(
    ps: &PointSet,
    options: &MwtOptions,
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<Pipeline, BaselineError> {
    let check = || if cancelled() { Err(BaselineError::Cancelled) } else { Ok(()) };
    let len = |a: u32, b: u32| length(ps.point(a), ps.point(b));
    let hull = convex_hull(ps);
    let inside = ps.len() - hull.len();
    if inside <= 1 && hull.len() <= options.polygon_max_vertices {
        let perimeter: f64 = (0..hull.len()).map(|i| len(hull[i], hull[(i + 1) % hull.len()])).sum();
        let found = if inside == 0 {
            special::convex(ps, &hull)
        } else {
            let mut on_hull = vec![false; ps.len()];
            hull.iter().for_each(|&v| on_hull[v as usize] = true);
            let c = (0..ps.len() as u32).find(|&v| !on_hull[v as usize]).unwrap_or(0);
            special::one_inside(ps, &hull, c)
        };
        if let Some((edges, w)) = found {
            let stats = MwtStats {
                skeleton: hull.len(),
                faces: 1,
                polygon_faces: usize::from(inside == 0),
                general_faces: inside,
                largest_face: ps.len(),
                ..MwtStats::default()
            };
            return Ok((edges, true, perimeter + w, stats));
        }
    }
    let grid = Grid::new(ps, 2.0);
    let cands = candidates::diamond_candidates(ps, &grid, cancelled);
    check()?;
    from_candidates(ps, &grid, &hull, cands, options, cancelled)
}

/// The pipeline from the candidate edges on. Any superset of the edges of
/// every MWT (pairs `(a, b)`, `a < b`, sorted, none with a point on it) gives
/// the same optimum; the diamond test's is the smallest one at hand.
fn from_candidates(
    ps: &PointSet,
    grid: &Grid,
    hull: &[u32],
    cands: Vec<(u32, u32)>,
    options: &MwtOptions,
    cancelled: &(dyn Fn() -> bool + Sync),
) -> Result<Pipeline, BaselineError> {
    let check = || if cancelled() { Err(BaselineError::Cancelled) } else { Ok(()) };
    let len = |a: u32, b: u32| length(ps.point(a), ps.point(b));
    let mut stats = MwtStats { candidates: cands.len(), ..MwtStats::default() };
    let mut degree = vec![0u64; ps.len()];
    for &(a, b) in &cands {
        degree[a as usize] += 1;
        degree[b as usize] += 1;
    }
    let degree2: u64 = degree.iter().map(|d| d * d).sum();
    if degree2 > options.dense_degree2_per_point as u64 * ps.len() as u64 {
        // Too dense to list triangles: greedy, bounded by the lightest
        // candidate edges (every triangulation has 3N - 3 - h of them).
        let mut lens: Vec<f64> = cands.iter().map(|&(a, b)| len(a, b)).collect();
        lens.sort_unstable_by(f64::total_cmp);
        let bound = lens.iter().take(3 * ps.len() - 3 - hull.len()).sum();
        return Ok((greedy_edges_until(ps, &[], cancelled)?, false, bound, stats));
    }
    let mut lmt = Lmt::new(ps, grid, cands);
    check()?;
    stats.triangles = lmt.tris.len();
    lmt.run();
    check()?;
    stats.surviving = lmt.status.iter().filter(|&&s| s != Status::Impossible).count();
    let skeleton: Vec<(u32, u32)> =
        lmt.edges.iter().zip(&lmt.status).filter(|(_, &s)| s == Status::Certain).map(|(&e, _)| e).collect();
    stats.skeleton = skeleton.len();
    let metric = Metric::new(ps);
    let face_list = faces::faces(ps, &metric, &skeleton).map_err(internal)?;
    stats.faces = face_list.len();

    let apexes = |a: u32, b: u32| -> Vec<u32> { lmt.apexes_left_of(a, b).collect() };
    let oracle = region::Oracle { ps, metric: metric.clone(), apexes: &apexes, length: &len };
    let outcomes: Vec<(FaceKind, FaceOutcome)> =
        face_list.par_iter().with_min_len(64).map(|f| solve_face(&lmt, &oracle, f, options)).collect();
    check()?;

    let mut edges = skeleton.clone();
    let mut bound: f64 = skeleton.iter().map(|&(a, b)| len(a, b)).sum();
    let mut unsolved: Vec<&Face> = Vec::new();
    let mut unsolved_bound = 0.0;
    for (f, (kind, outcome)) in face_list.iter().zip(&outcomes) {
        stats.largest_face = stats.largest_face.max(f.vertices().len());
        match kind {
            FaceKind::Triangle => stats.triangle_faces += 1,
            FaceKind::Polygon => stats.polygon_faces += 1,
            FaceKind::General => stats.general_faces += 1,
        }
        match outcome {
            FaceOutcome::Solved(es, w) => {
                edges.extend_from_slice(es);
                bound += w;
            }
            FaceOutcome::Unsolved(lb) => {
                unsolved.push(f);
                unsolved_bound += lb;
            }
        }
    }
    if !unsolved.is_empty() {
        match left_faces(&lmt, &unsolved, options)? {
            LeftFaces::Solved(es, w) => {
                stats.ip_faces = unsolved.len();
                edges.extend(es);
                bound += w;
            }
            LeftFaces::Unsolved(ip_bound) => {
                stats.unsolved_faces = unsolved.len();
                bound += unsolved_bound.max(ip_bound.unwrap_or(0.0));
            }
        }
    }
    let certified = stats.unsolved_faces == 0;
    let edges = if certified { edges } else { greedy_edges_until(ps, &edges, cancelled)? };
    Ok((edges, certified, bound, stats))
}

/// What became of the faces the polygon DP and the region search left.
#[cfg_attr(not(feature = "exact"), allow(dead_code))]
enum LeftFaces {
    /// Solved by the integer program: the edges of its triangles and the
    /// length they add inside the faces.
    Solved(Vec<(u32, u32)>, f64),
    /// Not solved; the integer program's proven bound on that length, when it ran.
    Unsolved(Option<f64>),
}

/// The faces left unsolved, to the integer program (feature `exact`).
#[cfg(feature = "exact")]
fn left_faces(lmt: &Lmt, faces: &[&Face], options: &MwtOptions) -> Result<LeftFaces, BaselineError> {
    if options.ip_max_triangles == 0 {
        return Ok(LeftFaces::Unsolved(None));
    }
    let boundary: Vec<(u32, u32)> = faces
        .iter()
        .flat_map(|f| std::iter::once(&f.outer).chain(&f.holes))
        .flat_map(|c| (0..c.len()).map(move |i| (c[i], c[(i + 1) % c.len()])))
        .collect();
    let limits = crate::ip::FaceLimits { max_triangles: options.ip_max_triangles, max_nodes: options.ip_max_nodes };
    let Some(found) = crate::ip::mwt_faces(lmt, &boundary, &limits)? else {
        return Ok(LeftFaces::Unsolved(None));
    };
    let Some(triangles) = found.triangles else {
        return Ok(LeftFaces::Unsolved(found.inner_bound));
    };
    let ps = lmt.ps;
    let mut es = Vec::with_capacity(3 * triangles.len());
    let mut inner = std::collections::BTreeSet::new();
    for t in &triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            es.push((a, b));
            let e = lmt.edge_id(a, b).ok_or_else(|| internal("a face triangle's side is no candidate"))?;
            if lmt.status[e as usize] != Status::Certain {
                inner.insert(e);
            }
        }
    }
    let w = inner
        .iter()
        .map(|&e| {
            let (a, b) = lmt.edges[e as usize];
            length(ps.point(a), ps.point(b))
        })
        .sum();
    Ok(LeftFaces::Solved(es, w))
}

/// Without the feature `exact` the faces left stay unsolved.
#[cfg(not(feature = "exact"))]
fn left_faces(_: &Lmt, _: &[&Face], _: &MwtOptions) -> Result<LeftFaces, BaselineError> {
    Ok(LeftFaces::Unsolved(None))
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum FaceKind {
    Triangle,
    Polygon,
    General,
}

fn solve_face(lmt: &Lmt, oracle: &region::Oracle, f: &Face, options: &MwtOptions) -> (FaceKind, FaceOutcome) {
    if f.outer.len() == 3 && f.holes.is_empty() && f.isolated.is_empty() {
        return (FaceKind::Triangle, FaceOutcome::Solved(Vec::new(), 0.0));
    }
    if f.is_simple() {
        if f.outer.len() <= options.polygon_max_vertices {
            if let Some((w, es)) = polygon_face(lmt, &f.outer) {
                return (FaceKind::Polygon, FaceOutcome::Solved(es, w));
            }
        }
        return (FaceKind::Polygon, FaceOutcome::Unsolved(face_lower_bound(lmt, f)));
    }
    if f.vertices().len() > options.region_max_points {
        return (FaceKind::General, FaceOutcome::Unsolved(face_lower_bound(lmt, f)));
    }
    match region::solve_face(oracle, f, options.region_budget) {
        Some(s) => {
            let mut es = Vec::with_capacity(3 * s.triangles.len());
            for t in &s.triangles {
                for k in 0..3 {
                    es.push((t[k], t[(k + 1) % 3]));
                }
            }
            (FaceKind::General, FaceOutcome::Solved(es, s.weight))
        }
        None => (FaceKind::General, FaceOutcome::Unsolved(face_lower_bound(lmt, f))),
    }
}

/// The polygon DP on a simple face: diagonals are the surviving edges that
/// leave a vertex into the face. Returns the inner weight and all edges of
/// the triangles.
fn polygon_face(lmt: &Lmt, poly: &[u32]) -> Option<(f64, Vec<(u32, u32)>)> {
    let ps = lmt.ps;
    let k = poly.len();
    let mut pos: std::collections::HashMap<u32, usize> = std::collections::HashMap::with_capacity(k);
    for (i, &v) in poly.iter().enumerate() {
        pos.insert(v, i);
    }
    let mut chord = vec![f64::NAN; k * k];
    for (i, &u) in poly.iter().enumerate() {
        let (prev, next) = (poly[(i + k - 1) % k], poly[(i + 1) % k]);
        let turn = ps.orient(prev, u, next);
        for &(w, e) in lmt.neighbours(u) {
            if lmt.status[e as usize] != Status::Possible {
                continue;
            }
            let Some(&j) = pos.get(&w) else { continue };
            // Strictly inside the face's angle at u (counter-clockwise from next to prev).
            let inside = if turn > 0.0 {
                ps.orient(u, next, w) > 0.0 && ps.orient(u, w, prev) > 0.0
            } else if turn < 0.0 {
                !(ps.orient(u, prev, w) >= 0.0 && ps.orient(u, w, next) >= 0.0)
            } else {
                ps.orient(u, next, w) > 0.0
            };
            if inside {
                let (a, b) = (i.min(j), i.max(j));
                chord[a * k + b] = length(ps.point(u), ps.point(w));
            }
        }
    }
    let (w, tris) = polygon_dp::additive(
        k,
        |i, j| {
            let c = chord[i * k + j];
            (!c.is_nan()).then_some(c)
        },
        |i, m, j| (ps.orient(poly[i], poly[m], poly[j]) > 0.0).then_some(0.0),
    )?;
    let mut es = Vec::with_capacity(3 * tris.len());
    for t in tris {
        es.push((poly[t[0]], poly[t[1]]));
        es.push((poly[t[1]], poly[t[2]]));
        es.push((poly[t[0]], poly[t[2]]));
    }
    Some((w, es))
}

/// A lower bound on the weight any triangulation adds inside face `f`: the
/// sum of the shortest surviving candidate edges between its points, as many
/// as every triangulation of the face adds.
fn face_lower_bound(lmt: &Lmt, f: &Face) -> f64 {
    let ps = lmt.ps;
    let verts = f.vertices();
    let mut lens: Vec<f64> = Vec::new();
    for &u in &verts {
        for &(w, e) in lmt.neighbours(u) {
            if w > u && lmt.status[e as usize] == Status::Possible && verts.binary_search(&w).is_ok() {
                lens.push(length(ps.point(u), ps.point(w)));
            }
        }
    }
    lens.sort_unstable_by(f64::total_cmp);
    lens.iter().take(f.inner_edge_count()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use trivolve_geom::generate;

    /// Every pair with no point on its segment: the candidate set without any filter.
    fn all_pairs(ps: &PointSet) -> Vec<(u32, u32)> {
        let n = ps.len() as u32;
        (0..n)
            .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
            .filter(|&(a, b)| !(0..n).any(|z| z != a && z != b && ps.on_segment(a, b, z)))
            .collect()
    }

    fn sorted_edges(mut es: Vec<(u32, u32)>) -> Vec<(u32, u32)> {
        es.iter_mut().for_each(|e| *e = (e.0.min(e.1), e.0.max(e.1)));
        es.sort_unstable();
        es.dedup();
        es
    }

    #[test]
    fn the_diamond_filter_never_drops_an_edge_of_the_unfiltered_optimum() {
        let options = MwtOptions::default();
        let mut sets: Vec<PointSet> =
            (0..10).map(|s| PointSet::new(generate::uniform(36, s)).unwrap().points).collect();
        sets.push(PointSet::new(generate::clusters(36, 4)).unwrap().points);
        sets.push(PointSet::new(generate::grid(6, 6)).unwrap().points);
        for (k, ps) in sets.iter().enumerate() {
            let hull = convex_hull(ps);
            let grid = Grid::new(ps, 2.0);
            let filtered = candidates::diamond_candidates(ps, &grid, &|| false);
            let every = all_pairs(ps);
            assert!(filtered.len() < every.len(), "set {k}: the filter removed nothing");
            let (want, want_certified, want_w, _) =
                from_candidates(ps, &grid, &hull, every, &options, &|| false).unwrap();
            let (got, got_certified, got_w, _) =
                from_candidates(ps, &grid, &hull, filtered.clone(), &options, &|| false).unwrap();
            let random = k < 10;
            assert!((want_certified && got_certified) || !random, "set {k}");
            let want = sorted_edges(want);
            for e in &want {
                assert!(filtered.binary_search(e).is_ok(), "set {k}: the optimum's edge {e:?} was filtered out");
            }
            if want_certified && got_certified {
                assert!((want_w - got_w).abs() <= 1e-12 * want_w, "set {k}: {want_w} vs {got_w}");
            }
            if random {
                // Random sets have one optimum: the same edges.
                assert_eq!(sorted_edges(got), want, "set {k}");
            }
        }
    }
}
