//! The DeWall crossover of the paper (section 3, Fig. 4, Algorithm 3).
//!
//! A random line L splits the points; a child takes the edges of one parent
//! that lie wholly left of L, the edges of the other parent that lie wholly
//! right of L, then the edges cut by L from both parents that cross nothing
//! already taken. The two one-sided sets cannot cross (L separates them), so
//! only cut edges are tested, by walking along each one in the other parent.
//! The child edge set is planar by construction, so it is a complete
//! triangulation exactly when it has 3N - h - 3 edges; otherwise the
//! *reduced* crossover abandons the child and the *full* one completes it.
//!
//! The line is drawn through two random points of the bounding box until no
//! input point lies exactly on it (exact test) and both sides hold points, so
//! every point is strictly left or right.
//!
//! A parent's cut edges are found by walking the line through it, from the
//! hull edge where it enters to the one where it leaves: the walk needs only
//! the points' sides, and costs the triangles the line crosses, not O(N).
//! How many edges lie wholly on each side follows from Euler's formula (see
//! `Cut::walk`), so no child looks at every edge of its parents.
//!
//! **Domains.** Parents of a domain (constrained segments, a boundary that
//! need not be convex, holes) share their constrained edges, so every one
//! is taken: wholly on a side, it is that side's parent's; cut by the line,
//! it is an edge of the other parent too, which it therefore crosses
//! nothing of. The line may cross a non-convex domain several times, so the
//! cut is found by classifying every edge, and the child's edge count is
//! the parents' (`(3 T + B) / 2`, B boundary edges). A traced face outside a
//! boundary edge is never a triangle, and an assembled child is validated
//! against the domain; if it fails (a vertex where a hole touches the
//! boundary has fans the tracing does not follow), the reduced crossover
//! abandons it and the full one completes it by the domain's constrained
//! Delaunay triangulation of the child's edges, or, if even that is refused,
//! copies the first parent: deterministic in every case.

use rand::Rng;
use trivolve_geom::{
    constrained_delaunay, DomainSpec, EdgeRef, Fill, Point, PointSet, SegmentWalk, Triangulation, NONE,
};

use crate::CrossoverKind;

/// What one crossover of two parents produced.
#[derive(Debug)]
pub struct CrossoverOutcome {
    /// (left of the first parent + right of the second, left of the second +
    /// right of the first); `None` where the child was abandoned.
    pub children: [Option<Child>; 2],
    /// Children that were incomplete (abandoned by `Reduced`, completed by `Full`).
    pub incomplete: u32,
    /// Children of a domain that are a copy of their first parent: the full
    /// crossover's last resort when completing one is refused.
    pub copied: u32,
}

/// One child of a crossover.
#[derive(Debug)]
pub struct Child {
    /// The child triangulation (of the parents' points).
    pub tri: Triangulation,
    /// When the child is made of whole triangles of its parents and new
    /// triangles across the line, in the order of
    /// [`Triangulation::splice_trusted`]: which triangles of the parent it
    /// takes the left side from, and of the one it takes the right side
    /// from, it kept. (`None`: completed otherwise.) What lets a child's
    /// incremental state be derived from its parents'
    /// (`trivolve_criteria::IncrementalCost::splice`).
    pub kept: Option<[Vec<bool>; 2]>,
}

impl Child {
    /// A child with no known provenance.
    pub fn new(tri: Triangulation) -> Self {
        Child { tri, kept: None }
    }
}

/// Attempts at drawing a line with no point on it and points on both sides.
const LINE_ATTEMPTS: usize = 64;

/// Crosses `f` and `m` (two triangulations of the same point set).
pub fn crossover<R: Rng + ?Sized>(
    f: &Triangulation,
    m: &Triangulation,
    kind: CrossoverKind,
    rng: &mut R,
) -> CrossoverOutcome {
    let ps = f.points();
    let Some(left) = draw_split(ps, rng) else {
        return CrossoverOutcome { children: [None, None], incomplete: 0, copied: 0 };
    };
    let vt_f = f.vertex_triangles();
    let vt_m = m.vertex_triangles();
    let lefts = left.iter().filter(|&&l| l).count();
    let (cut_f, cut_m) = (Cut::of(f, &left, lefts), Cut::of(m, &left, lefts));
    // Every triangulation of the points has the same hull.
    let hull = cut_f.hull;
    let a = child(f, m, &vt_f, &vt_m, &cut_f, &cut_m, &left, hull, kind);
    let b = child(m, f, &vt_m, &vt_f, &cut_m, &cut_f, &left, hull, kind);
    let incomplete = u32::from(a.1 != Made::Complete) + u32::from(b.1 != Made::Complete);
    let copied = u32::from(a.1 == Made::Copied) + u32::from(b.1 == Made::Copied);
    CrossoverOutcome { children: [a.0, b.0], incomplete, copied }
}

/// Which points lie left of a random line with no point on it.
fn draw_split<R: Rng + ?Sized>(ps: &PointSet, rng: &mut R) -> Option<Vec<bool>> {
    let (mut lo, mut hi) = (Point::new(f64::INFINITY, f64::INFINITY), Point::new(f64::NEG_INFINITY, f64::NEG_INFINITY));
    for p in ps.points() {
        lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    let random_point = |rng: &mut R| {
        let (u, v): (f64, f64) = (rng.random(), rng.random());
        Point::new(lo.x + u * (hi.x - lo.x), lo.y + v * (hi.y - lo.y))
    };
    for _ in 0..LINE_ATTEMPTS {
        let (l0, l1) = (random_point(rng), random_point(rng));
        if l0 == l1 {
            continue;
        }
        let mut left = Vec::with_capacity(ps.len());
        let mut on_line = false;
        for i in 0..ps.len() as u32 {
            let s = ps.side_of_line(l0, l1, i);
            on_line |= s == 0.0;
            left.push(s > 0.0);
        }
        let lefts = left.iter().filter(|&&l| l).count();
        if !on_line && lefts > 0 && lefts < ps.len() {
            return Some(left);
        }
    }
    None
}

/// A parent's edges against the split line.
#[derive(Debug, PartialEq, Eq)]
struct Cut {
    /// The edges with an end on each side, in the order of
    /// [`Triangulation::edges`] (each as the half-edge that order yields).
    edges: Vec<EdgeRef>,
    /// How many edges lie wholly left, and wholly right.
    left: usize,
    right: usize,
    /// How many hull edges the triangulation has.
    hull: usize,
}

impl Cut {
    /// `t`'s cut, for the sides `left` (`lefts` of them true). On a domain
    /// by classifying every edge: the line may enter and leave it often.
    fn of(t: &Triangulation, left: &[bool], lefts: usize) -> Cut {
        if t.domain().is_some() {
            return Cut::classify(t, left);
        }
        Cut::walk(t, left, lefts).unwrap_or_else(|| Cut::classify(t, left))
    }

    /// The cut found by walking the line across `t`: from a hull edge it
    /// crosses, each triangle is left through its other edge with an end on
    /// each side, up to the hull again. Then, on the left (the right is the
    /// mirror image), with `V` points, `H` hull edges and `K` crossed
    /// triangles having two left corners: the part of the hull left of the
    /// line is a polygon subdivided by the left edges, the left halves of
    /// the cut edges and the line's pieces in the crossed triangles, so
    /// Euler's formula gives `V - E + T = 1` for its `E` left edges and `T`
    /// wholly left triangles; counting left edges by their triangles gives
    /// `2E - H = 3T + K`; so `E = 3V - 3 - H - K`. `None` if the walk does
    /// not close (an invalid triangulation).
    fn walk(t: &Triangulation, left: &[bool], lefts: usize) -> Option<Cut> {
        let (tris, adj) = (t.triangles(), t.adjacency());
        let side = |v: u32| left[v as usize];
        let (mut hull_left, mut hull_right, mut hull, mut start) = (0usize, 0usize, 0usize, None);
        for (k, a) in adj.iter().enumerate() {
            for i in 0..3 {
                if a[i] == NONE {
                    hull += 1;
                    match (side(tris[k][(i + 1) % 3]), side(tris[k][(i + 2) % 3])) {
                        (true, true) => hull_left += 1,
                        (false, false) => hull_right += 1,
                        _ => {
                            start.get_or_insert((k, i));
                        }
                    }
                }
            }
        }
        let (mut k, mut i) = start?;
        let mut edges = vec![EdgeRef::new(k as u32, i as u8)];
        let (mut two_left, mut two_right) = (0usize, 0usize);
        for _ in 0..tris.len() {
            let tri = tris[k];
            if tri.iter().filter(|&&v| side(v)).count() == 2 {
                two_left += 1;
            } else {
                two_right += 1;
            }
            let j = (i + 1) % 3;
            let exit = if side(tri[(j + 1) % 3]) != side(tri[(j + 2) % 3]) { j } else { (i + 2) % 3 };
            let u = adj[k][exit];
            if u == NONE {
                edges.push(EdgeRef::new(k as u32, exit as u8));
                edges.sort_unstable_by_key(|e| e.index());
                let on_side = |v: usize, h: usize, two: usize| (3 * v).checked_sub(3 + h + two);
                return Some(Cut {
                    edges,
                    left: on_side(lefts, hull_left, two_left)?,
                    right: on_side(left.len() - lefts, hull_right, two_right)?,
                    hull,
                });
            }
            let back = adj[u as usize].iter().position(|&w| w == k as u32)?;
            edges.push(if (k as u32) < u { EdgeRef::new(k as u32, exit as u8) } else { EdgeRef::new(u, back as u8) });
            (k, i) = (u as usize, back);
        }
        None
    }

    /// The cut found by looking at every edge (what the walk must agree with).
    fn classify(t: &Triangulation, left: &[bool]) -> Cut {
        let mut cut = Cut { edges: Vec::new(), left: 0, right: 0, hull: t.hull_edge_count() };
        for e in t.edges() {
            let (a, b) = t.edge_vertices(e);
            match (left[a as usize], left[b as usize]) {
                (true, true) => cut.left += 1,
                (false, false) => cut.right += 1,
                _ => cut.edges.push(e),
            }
        }
        cut
    }
}

/// How a child came to be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Made {
    /// Its edge set was complete.
    Complete,
    /// Incomplete: abandoned (reduced) or completed (full).
    Incomplete,
    /// Incomplete, and a copy of the first parent (a domain's completion refused).
    Copied,
}

/// The child taking `x`'s edges left of L and `y`'s right of L. Returns the
/// child (if complete or completed) and how it was made.
#[allow(clippy::too_many_arguments)]
fn child(
    x: &Triangulation,
    y: &Triangulation,
    vt_x: &[u32],
    vt_y: &[u32],
    cut_x: &Cut,
    cut_y: &Cut,
    left: &[bool],
    hull: usize,
    kind: CrossoverKind,
) -> (Option<Child>, Made) {
    // Every triangulation of the region has this many edges (3N - h - 3 on
    // the convex hull).
    let target = (3 * x.num_triangles() + hull) / 2;
    let one_sided = cut_x.left + cut_y.right;
    let (x_cut, y_cut) = (&cut_x.edges, &cut_y.edges);
    // x's cut edges that cross none of y's right edges.
    let mut accepted: Vec<(u32, u32)> = Vec::new();
    let mut x_taken = vec![false; 3 * x.num_triangles()];
    for &e in x_cut {
        let (a, b) = x.edge_vertices(e);
        let walk = y.walk_segment(vt_y, a, b, |_, p, q| left[p as usize] || left[q as usize]);
        if walk == SegmentWalk::Completed {
            accepted.push((a.min(b), a.max(b)));
            x_taken[e.index()] = true;
            if let Some(t) = x.twin(e) {
                x_taken[t.index()] = true;
            }
        }
    }
    accepted.sort_unstable();
    let from_x = accepted.len();
    // y's cut edges that cross none of x's left edges nor an accepted cut edge.
    for &e in y_cut {
        let (a, b) = y.edge_vertices(e);
        let key = (a.min(b), a.max(b));
        if accepted[..from_x].binary_search(&key).is_ok() {
            continue;
        }
        let walk = x.walk_segment(vt_x, a, b, |c, p, q| {
            // Blocked by one of x's left edges or by a cut edge of x already taken.
            let blocked = (left[p as usize] && left[q as usize]) || x_taken[c.index()];
            !blocked
        });
        if walk == SegmentWalk::Completed {
            accepted.push(key);
        }
    }
    let complete = one_sided + accepted.len() == target;
    if complete {
        // On a domain: the sides of the boundary edges the line cuts that
        // face outward (left of `q -> p` for a boundary edge `p -> q`).
        let outside: Vec<(u32, u32)> = match x.domain() {
            None => Vec::new(),
            Some(_) => x_cut
                .iter()
                .filter(|&&e| x.twin(e).is_none())
                .map(|&e| {
                    let (p, q) = x.edge_vertices(e);
                    (q, p)
                })
                .collect(),
        };
        if let Some(t) = assemble(x, y, vt_x, vt_y, left, &outside, &accepted) {
            return (Some(t), Made::Complete);
        }
    }
    match kind {
        CrossoverKind::Reduced => (None, Made::Incomplete),
        CrossoverKind::Full if x.domain().is_some() => match complete_in_domain(x, y, left, &accepted) {
            Some(t) => (Some(Child::new(t)), Made::Incomplete),
            None => (Some(Child::new(x.clone())), Made::Copied),
        },
        CrossoverKind::Full => (complete_with_cdt(x, y, left, &accepted).map(Child::new), Made::Incomplete),
    }
}

/// The neighbours of `v` in triangulation `t`, counter-clockwise.
fn fan(t: &Triangulation, vt: &[u32], v: u32, out: &mut Vec<u32>) {
    let tris = t.triangles();
    let adj = t.adjacency();
    let corner = |tri: u32| tris[tri as usize].iter().position(|&x| x == v).unwrap_or(0);
    // Rewind clockwise to the boundary (or once around).
    let start = vt[v as usize];
    let mut s = start;
    loop {
        let u = adj[s as usize][(corner(s) + 2) % 3];
        if u == NONE || u == start {
            break;
        }
        s = u;
    }
    let mut c = s;
    loop {
        let i = corner(c);
        out.push(tris[c as usize][(i + 1) % 3]);
        let u = adj[c as usize][(i + 1) % 3];
        if u == NONE {
            out.push(tris[c as usize][(i + 2) % 3]);
            break;
        }
        if u == s {
            break;
        }
        c = u;
    }
}

/// Builds the child's triangles from a complete edge set: `x`'s triangles
/// wholly left, `y`'s wholly right, and the triangles across L, found by
/// tracing faces around the accepted cut edges (never on the side `(u, v)`
/// of one listed in `outside`). A child of a domain carries it and is
/// validated against it.
fn assemble(
    x: &Triangulation,
    y: &Triangulation,
    vt_x: &[u32],
    vt_y: &[u32],
    left: &[bool],
    outside: &[(u32, u32)],
    accepted: &[(u32, u32)],
) -> Option<Child> {
    let ps = x.points();
    let side = |v: u32| left[v as usize];
    let keep_x: Vec<bool> = x.triangles().iter().map(|t| t.iter().all(|&v| side(v))).collect();
    let keep_y: Vec<bool> = y.triangles().iter().map(|t| t.iter().all(|&v| !side(v))).collect();
    let kept = keep_x.iter().chain(&keep_y).filter(|&&k| k).count();
    // The child's neighbours of each vertex of a cut edge, counter-clockwise
    // (cyclically: the tracing below reads only a neighbour's predecessor).
    // A vertex keeps its side's parent's fan, minus the cut edges not taken;
    // only when it also gets a cut edge of the other parent are its
    // neighbours ordered by angle.
    let mut partners: Vec<(u32, u32)> = accepted.iter().flat_map(|&(a, b)| [(a, b), (b, a)]).collect();
    partners.sort_unstable();
    let (mut zone, mut flat, mut starts) = (Vec::new(), Vec::new(), Vec::new());
    let mut buf = Vec::new();
    for run in partners.chunk_by(|p, q| p.0 == q.0) {
        let z = run[0].0;
        let (t, vt) = if side(z) { (x, vt_x) } else { (y, vt_y) };
        buf.clear();
        fan(t, vt, z, &mut buf);
        let mut taken = 0;
        buf.retain(|&w| {
            let keep = side(w) == side(z) || run.binary_search(&(z, w)).is_ok();
            taken += usize::from(keep && side(w) != side(z));
            keep
        });
        if taken != run.len() {
            buf.retain(|&w| side(w) == side(z));
            buf.extend(run.iter().map(|&(_, w)| w));
            buf.sort_unstable_by(|&p, &q| ps.angle_cmp(z, p, q));
        }
        zone.push(z);
        starts.push(flat.len());
        flat.extend_from_slice(&buf);
    }
    starts.push(flat.len());
    let list = |v: u32| zone.binary_search(&v).ok().map(|k| &flat[starts[k]..starts[k + 1]]);
    let mut cut_tris: Vec<[u32; 3]> = Vec::with_capacity(2 * accepted.len());
    for &(a, b) in accepted {
        for (u, v) in [(a, b), (b, a)] {
            if outside.contains(&(u, v)) {
                continue;
            }
            // The face left of u -> v continues with the edge of v just before u
            // in counter-clockwise order.
            let lv = list(v)?;
            let k = lv.iter().position(|&w| w == u)?;
            let w = lv[(k + lv.len() - 1) % lv.len()];
            if w == u || ps.orient(u, v, w) <= 0.0 {
                // The outer face (u -> v is a hull edge): no triangle there.
                continue;
            }
            cut_tris.push(rotate_min_first([u, v, w]));
        }
    }
    cut_tris.sort_unstable();
    cut_tris.dedup();
    if kept + cut_tris.len() != x.num_triangles() {
        return None;
    }
    // The kept triangles tile the two sides (each is a face of the child:
    // its edges are all taken and it is empty), so their adjacency carries over.
    let tri = Triangulation::splice_trusted(ps.clone(), &[(x, &keep_x), (y, &keep_y)], cut_tris)
        .ok()?
        .with_domain_trusted(x.domain().cloned());
    if tri.domain().is_some() {
        tri.validate().ok()?;
    }
    Some(Child { tri, kept: Some([keep_x, keep_y]) })
}

fn rotate_min_first(t: [u32; 3]) -> [u32; 3] {
    if t[0] <= t[1] && t[0] <= t[2] {
        t
    } else if t[1] <= t[2] {
        [t[1], t[2], t[0]]
    } else {
        [t[2], t[0], t[1]]
    }
}

/// Completes an incomplete child of a domain: every edge it took (the
/// domain's segments among them) is a segment of the constrained Delaunay
/// triangulation of the domain's holes, whose other edges fill the gaps;
/// the result is validated against the parents' domain. `None` if that is
/// refused.
fn complete_in_domain(
    x: &Triangulation,
    y: &Triangulation,
    left: &[bool],
    accepted: &[(u32, u32)],
) -> Option<Triangulation> {
    let domain = x.domain()?;
    let side = |v: u32| left[v as usize];
    // The domain's own segments too: a cut one the walks missed (at a vertex
    // where a hole touches the boundary) is still an edge of both parents.
    let mut segments: Vec<[u32; 2]> = domain.segments().to_vec();
    segments.extend(accepted.iter().map(|&(a, b)| [a, b]));
    for (t, keep_left) in [(x, true), (y, false)] {
        for e in t.edges() {
            let (a, b) = t.edge_vertices(e);
            if side(a) == keep_left && side(b) == keep_left {
                segments.push([a, b]);
            }
        }
    }
    let spec = DomainSpec { segments, holes: domain.holes().to_vec(), fill: Fill::Enclosed };
    let cdt = constrained_delaunay(x.points(), &spec).ok()?;
    Triangulation::from_triangles_in_domain(x.points().clone(), cdt.triangles().to_vec(), domain.clone()).ok()
}

/// Completes an incomplete child: every edge it took is a constraint of a
/// constrained Delaunay triangulation of all points, whose other edges fill
/// the gaps. `None` if spade refuses the input (coordinates beyond its range).
fn complete_with_cdt(
    x: &Triangulation,
    y: &Triangulation,
    left: &[bool],
    accepted: &[(u32, u32)],
) -> Option<Triangulation> {
    use spade::Triangulation as _;
    let ps = x.points();
    let side = |v: u32| left[v as usize];
    let mut constraints: Vec<[usize; 2]> = accepted.iter().map(|&(a, b)| [a as usize, b as usize]).collect();
    for (t, keep_left) in [(x, true), (y, false)] {
        for e in t.edges() {
            let (a, b) = t.edge_vertices(e);
            if side(a) == keep_left && side(b) == keep_left {
                constraints.push([a as usize, b as usize]);
            }
        }
    }
    let vertices: Vec<spade::Point2<f64>> = ps.points().iter().map(|p| spade::Point2::new(p.x, p.y)).collect();
    let cdt =
        spade::ConstrainedDelaunayTriangulation::<spade::Point2<f64>>::bulk_load_cdt(vertices, constraints).ok()?;
    if cdt.num_vertices() != ps.len() {
        return None;
    }
    let tris: Vec<[u32; 3]> = cdt
        .inner_faces()
        .map(|f| {
            let [a, b, c] = f.vertices().map(|v| v.fix().index() as u32);
            if ps.orient(a, b, c) > 0.0 {
                [a, b, c]
            } else {
                [a, c, b]
            }
        })
        .collect();
    let t = Triangulation::from_triangles_trusted(ps.clone(), tris).ok()?;
    // spade decides with its own predicates; keep only what validates here.
    t.validate().ok()?;
    Some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use trivolve_geom::{generate, random_insertion, FlipPolicy};

    #[test]
    fn children_are_valid_and_mix_both_parents() {
        for (dist, n) in [("uniform", 200), ("gaussian", 300), ("circle", 40), ("grid", 100), ("clusters", 150)] {
            let d: generate::Distribution = dist.parse().unwrap();
            let ps = PointSet::new(d.generate(n, 5)).unwrap().points;
            let mut rng = ChaCha8Rng::seed_from_u64(9);
            let mut made = 0;
            let mut incomplete = 0;
            let trials = 60;
            for _ in 0..trials {
                let f = random_insertion(&ps, &mut rng, FlipPolicy::Delaunay);
                let m = random_insertion(&ps, &mut rng, FlipPolicy::None);
                for kind in [CrossoverKind::Reduced, CrossoverKind::Full] {
                    let out = crossover(&f, &m, kind, &mut rng);
                    incomplete += out.incomplete;
                    for c in out.children.iter().flatten() {
                        c.tri.validate().unwrap_or_else(|e| panic!("{dist}: {e}"));
                        made += 1;
                    }
                    if kind == CrossoverKind::Full {
                        assert!(out.children.iter().all(|c| c.is_some()), "{dist}: full crossover completes");
                    }
                }
            }
            assert!(made > trials, "{dist}: {made} children");
            assert!(incomplete < 4 * trials as u32, "{dist}");
        }
    }

    /// A child's spliced adjacency is the one a full rebuild of its
    /// triangles gives (so deriving it from the parents changes no result).
    #[test]
    fn children_have_the_adjacency_of_a_full_rebuild() {
        for (dist, n) in [("uniform", 300), ("gaussian", 200), ("circle", 50), ("grid", 100)] {
            let d: generate::Distribution = dist.parse().unwrap();
            let ps = PointSet::new(d.generate(n, 8)).unwrap().points;
            let mut rng = ChaCha8Rng::seed_from_u64(4);
            let mut checked = 0;
            for _ in 0..40 {
                // Parents that differ in a few percent of their edges, as an
                // evolving population does (most reduced children of unrelated
                // parents are abandoned).
                let f = random_insertion(&ps, &mut rng, FlipPolicy::Delaunay);
                let mut m = f.clone();
                crate::mutation::mutate(&mut m, 0.05, &mut rng);
                for c in crossover(&f, &m, CrossoverKind::Reduced, &mut rng).children.iter().flatten() {
                    let rebuilt =
                        Triangulation::from_triangles_trusted(ps.clone(), c.tri.triangles().to_vec()).unwrap();
                    assert_eq!(c.tri.adjacency(), rebuilt.adjacency(), "{dist}");
                    c.tri.validate().unwrap();
                    assert!(c.kept.is_some());
                    checked += 1;
                }
            }
            assert!(checked > 10, "{dist}: only {checked} children");
        }
    }

    /// The walk along the line finds exactly the edges a look at every
    /// edge finds, and Euler's formula the same counts on each side.
    #[test]
    fn the_walk_along_the_line_agrees_with_classifying_every_edge() {
        let mut checked = 0;
        for (dist, n) in [("uniform", 300), ("gaussian", 200), ("circle", 40), ("grid", 100), ("clusters", 150)] {
            let d: generate::Distribution = dist.parse().unwrap();
            let ps = PointSet::new(d.generate(n, 3)).unwrap().points;
            let mut rng = ChaCha8Rng::seed_from_u64(11);
            for round in 0..30 {
                let policy = if round % 2 == 0 { FlipPolicy::Delaunay } else { FlipPolicy::None };
                let t = random_insertion(&ps, &mut rng, policy);
                let Some(left) = draw_split(&ps, &mut rng) else { continue };
                let lefts = left.iter().filter(|&&l| l).count();
                let walked = Cut::walk(&t, &left, lefts).expect("a valid triangulation's walk closes");
                assert_eq!(walked, Cut::classify(&t, &left), "{dist} round {round}");
                checked += 1;
            }
        }
        assert!(checked > 100, "{checked}");
    }

    #[test]
    fn crossing_a_triangulation_with_itself_gives_itself() {
        let ps = PointSet::new(generate::uniform(300, 1)).unwrap().points;
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let f = random_insertion(&ps, &mut rng, FlipPolicy::None);
        for _ in 0..20 {
            let out = crossover(&f, &f, CrossoverKind::Reduced, &mut rng);
            assert_eq!(out.incomplete, 0);
            for c in out.children.iter().flatten() {
                assert_eq!(c.tri.canonical_triangles(), f.canonical_triangles());
            }
        }
    }
}
