//! Constrained triangulations of domains: degenerate inputs validate, every
//! constraint is an edge, the constrained Delaunay property holds (exact
//! in-circle), crossing segments are refused naming both, and `validate`
//! catches meshes that leave their domain.

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use trivolve_geom::{
    constrained_delaunay, delaunay, Domain, DomainError, DomainSpec, Fill, Point, PointSet, Triangulation,
    ValidationError,
};

fn set(v: &[(f64, f64)]) -> PointSet {
    PointSet::new(v.iter().map(|&(x, y)| Point::new(x, y)).collect()).unwrap().points
}

fn ring(first: u32, count: u32) -> Vec<[u32; 2]> {
    (0..count).map(|k| [first + k, first + (k + 1) % count]).collect()
}

/// Every segment is an edge, every unconstrained inner edge is locally
/// Delaunay (exact in-circle), and the mesh validates against its domain.
fn check_cdt(t: &Triangulation) {
    t.validate().unwrap();
    let d = t.domain().expect("a domain");
    let edges = t.edge_list();
    for &[a, b] in d.segments() {
        assert!(edges.binary_search(&(a, b)).is_ok(), "segment {a}-{b} missing");
    }
    let ps = t.points();
    for e in t.inner_edges() {
        if t.is_constrained(e) {
            continue;
        }
        let q = t.quad(e).unwrap();
        assert!(ps.incircle(q.a, q.b, q.c, q.d) <= 0.0, "edge {}-{} is not locally Delaunay", q.b, q.c);
    }
}

/// The square [0, 10]^2 with two square holes and a breakline.
fn two_holes() -> (PointSet, DomainSpec) {
    let pts = [
        (0., 0.),
        (10., 0.),
        (10., 10.),
        (0., 10.),
        // hole 1
        (2., 2.),
        (4., 2.),
        (4., 4.),
        (2., 4.),
        // hole 2
        (6., 6.),
        (8., 6.),
        (8., 8.),
        (6., 8.),
        // breakline
        (1., 9.),
        (5., 5.5),
        // free points
        (9., 1.),
        (5., 1.),
    ];
    let mut segments = ring(0, 4);
    segments.extend(ring(4, 4));
    segments.extend(ring(8, 4));
    segments.push([12, 13]);
    let spec = DomainSpec { segments, holes: vec![Point::new(3., 3.), Point::new(7., 7.)], fill: Fill::Enclosed };
    (set(&pts), spec)
}

/// No flip removes a constrained segment: `flip` refuses it (the mesh
/// unchanged) and `is_flippable` says so, while every other flippable edge
/// flips and the mesh stays a triangulation of the domain.
#[test]
fn a_constrained_segment_is_never_flipped() {
    let (ps, spec) = two_holes();
    let mut t = constrained_delaunay(&ps, &spec).unwrap();
    let constrained: Vec<_> = t.inner_edges().filter(|&e| t.is_constrained(e)).collect();
    assert_eq!(constrained.len(), 1, "the breakline is the one inner segment");
    let e = constrained[0];
    assert!(!t.is_flippable(e));
    let before = t.triangles().to_vec();
    assert_eq!(t.flip(e), Err(trivolve_geom::FlipError::Constrained(e)));
    assert_eq!(t.triangles(), &before[..]);
    let mut flipped = 0;
    for _ in 0..3 {
        for e in t.inner_edges().collect::<Vec<_>>() {
            if t.is_flippable(e) {
                t.flip(e).unwrap();
                t.validate().unwrap();
                flipped += 1;
            }
        }
    }
    assert!(flipped > 5, "{flipped}");
}

#[test]
fn square_with_two_holes_and_a_breakline() {
    let (ps, spec) = two_holes();
    let t = constrained_delaunay(&ps, &spec).unwrap();
    check_cdt(&t);
    // Euler with two holes: T = 2 V - B - 2 + 2 H, B = 12 boundary edges.
    assert_eq!(t.num_triangles(), 2 * 16 - 12 - 2 + 2 * 2);
    assert_eq!(t.hull_edge_count(), 12);
    assert_eq!(t.domain().unwrap().segments().len(), 13);
    assert!(t.domain().unwrap().is_constrained(13, 12));
    // Deterministic.
    assert_eq!(constrained_delaunay(&ps, &spec).unwrap().triangles(), t.triangles());
}

#[test]
fn non_convex_boundary_with_a_reflex_chain() {
    // A comb: three teeth, the notches between them are outside.
    let pts = [(0., 0.), (7., 0.), (7., 3.), (6., 3.), (6., 1.), (4., 3.), (3., 1.), (1., 3.), (1., 1.), (0., 3.)];
    let pts_fixed: Vec<(f64, f64)> = pts.to_vec();
    let ps = set(&pts_fixed);
    let spec = DomainSpec { segments: ring(0, 10), holes: vec![], fill: Fill::Enclosed };
    let t = constrained_delaunay(&ps, &spec).unwrap();
    check_cdt(&t);
    assert_eq!(t.num_triangles(), 10 - 2, "a simple polygon of n vertices has n - 2 triangles");
    // Every boundary edge is a polygon side: nothing in the notches.
    assert_eq!(t.hull_edge_count(), 10);
}

#[test]
fn collinear_and_touching_segments_and_points_on_segments() {
    // The bottom side 0-1 has points 4 and 5 on it; segment 6-7 touches the
    // left side at 6's end (a T junction: 6 lies on 0-3); 7-8 continues 6-7
    // collinearly.
    let pts = [(0., 0.), (4., 0.), (4., 4.), (0., 4.), (1., 0.), (2., 0.), (0., 2.), (1., 2.), (2., 2.)];
    let ps = set(&pts);
    let spec = DomainSpec {
        segments: vec![[0, 1], [1, 2], [2, 3], [3, 0], [6, 7], [7, 8]],
        holes: vec![],
        fill: Fill::Enclosed,
    };
    let t = constrained_delaunay(&ps, &spec).unwrap();
    check_cdt(&t);
    let d = t.domain().unwrap();
    for (a, b) in [(0, 4), (4, 5), (1, 5), (0, 6), (3, 6), (6, 7), (7, 8)] {
        assert!(d.is_constrained(a, b), "{a}-{b} should be a constrained piece");
    }
    assert!(!d.is_constrained(0, 1), "0-1 passes through 4 and 5: split there");
}

#[test]
fn a_segment_through_a_vertex_is_split_there() {
    let ps = set(&[(0., 0.), (2., 0.), (2., 2.), (0., 2.), (1., 1.)]);
    let spec = DomainSpec { segments: vec![[0, 2]], holes: vec![], fill: Fill::ConvexHull };
    let t = constrained_delaunay(&ps, &spec).unwrap();
    check_cdt(&t);
    let d = t.domain().unwrap();
    assert!(d.is_constrained(0, 4) && d.is_constrained(4, 2));
}

#[test]
fn a_hole_touching_the_boundary() {
    // The hole 1-4-5 shares corner 1 with the outer boundary (a pinch), and
    // hole 6-7-8 touches the top side 2-3 at vertex 7, which lies on it.
    let pts = [(0., 0.), (6., 0.), (6., 6.), (0., 6.), (4., 1.), (5., 2.), (2., 5.), (3., 6.), (1., 5.), (1., 1.)];
    let ps = set(&pts);
    let mut segments = ring(0, 4);
    segments.extend([[1, 4], [4, 5], [5, 1], [6, 7], [7, 8], [8, 6]]);
    let spec = DomainSpec { segments, holes: vec![Point::new(5., 1.), Point::new(2.2, 5.5)], fill: Fill::Enclosed };
    let t = constrained_delaunay(&ps, &spec).unwrap();
    check_cdt(&t);
    // No triangle uses a hole's three corners.
    for tri in t.canonical_triangles() {
        assert_ne!(tri, [1, 4, 5]);
        assert_ne!(tri, [6, 7, 8]);
    }
}

#[test]
fn crossing_segments_are_refused_naming_both() {
    let ps = set(&[(0., 0.), (2., 0.), (2., 2.), (0., 2.)]);
    let spec = DomainSpec { segments: vec![[0, 1], [0, 2], [1, 3]], holes: vec![], fill: Fill::ConvexHull };
    let e = constrained_delaunay(&ps, &spec).unwrap_err();
    assert_eq!(e, DomainError::SegmentsCross { first: 1, first_ends: [0, 2], second: 2, second_ends: [1, 3] });
    let text = e.to_string();
    assert!(text.contains("segment 1 (0-2)") && text.contains("segment 2 (1-3)"), "{text}");
}

#[test]
fn bad_domains_get_specific_errors() {
    let ps = set(&[(0., 0.), (4., 0.), (4., 4.), (0., 4.), (5., 5.), (2., 2.)]);
    let square = DomainSpec { segments: ring(0, 4), holes: vec![], fill: Fill::Enclosed };
    assert!(matches!(constrained_delaunay(&ps, &square), Err(DomainError::PointOutsideDomain { point: 4, .. })));
    let ps = set(&[(0., 0.), (4., 0.), (4., 4.), (0., 4.), (2., 2.)]);
    let on_seg = DomainSpec { holes: vec![Point::new(2., 0.)], ..square.clone() };
    assert!(matches!(constrained_delaunay(&ps, &on_seg), Err(DomainError::HoleOnSegment { hole: 0, a: 0, b: 1, .. })));
    let on_vertex = DomainSpec { holes: vec![Point::new(2., 2.)], ..square.clone() };
    assert!(matches!(constrained_delaunay(&ps, &on_vertex), Err(DomainError::HoleOnVertex { hole: 0, vertex: 4, .. })));
    let eaten = DomainSpec { holes: vec![Point::new(1., 2.)], ..square.clone() };
    assert_eq!(constrained_delaunay(&ps, &eaten).unwrap_err(), DomainError::Empty);
    // Point 7 lies inside the hole ring 4-5-6.
    let ps7 = set(&[(0., 0.), (4., 0.), (4., 4.), (0., 4.), (1., 1.), (3., 1.), (2., 3.), (2., 1.5)]);
    let mut segments = ring(0, 4);
    segments.extend([[4, 5], [5, 6], [6, 4]]);
    let in_hole = DomainSpec { segments, holes: vec![Point::new(2., 1.2)], fill: Fill::Enclosed };
    assert!(matches!(constrained_delaunay(&ps7, &in_hole), Err(DomainError::PointOutsideDomain { point: 7, .. })));
    let open = DomainSpec { segments: vec![[0, 1]], holes: vec![], fill: Fill::Enclosed };
    assert_eq!(constrained_delaunay(&ps, &open).unwrap_err(), DomainError::Empty);
    let range = DomainSpec { segments: vec![[0, 9]], ..square.clone() };
    assert!(matches!(
        constrained_delaunay(&ps, &range),
        Err(DomainError::SegmentVertexOutOfRange { segment: 0, vertex: 9, points: 5 })
    ));
    let loop_ = DomainSpec { segments: vec![[2, 2]], ..square };
    assert!(matches!(constrained_delaunay(&ps, &loop_), Err(DomainError::DegenerateSegment { segment: 0, vertex: 2 })));
}

#[test]
fn the_convex_hull_domain_of_a_plain_set_is_its_delaunay_triangulation() {
    let ps = set(&[(0., 0.), (3., 0.), (3., 2.), (0., 2.), (1., 1.), (2., 0.5), (2.5, 1.5)]);
    let spec = DomainSpec { segments: vec![], holes: vec![], fill: Fill::ConvexHull };
    let t = constrained_delaunay(&ps, &spec).unwrap();
    check_cdt(&t);
    let plain = delaunay(&ps);
    assert!(plain.domain().is_none());
    assert_eq!(t.canonical_triangles(), plain.canonical_triangles());
}

#[test]
fn validate_catches_meshes_that_leave_their_domain() {
    let (ps, spec) = two_holes();
    let t = constrained_delaunay(&ps, &spec).unwrap();
    let d = t.domain().unwrap().clone();
    // The same triangles validate when read back with their domain.
    Triangulation::from_triangles_in_domain(ps.clone(), t.triangles().to_vec(), d.clone()).unwrap();
    // The Delaunay triangulation of the hull fills the holes: its boundary
    // edges are the square's sides, but the holes' segments and seeds betray it.
    let full = delaunay(&ps);
    let e = Triangulation::from_triangles_in_domain(ps.clone(), full.triangles().to_vec(), d.clone()).unwrap_err();
    assert!(matches!(e, ValidationError::MissingConstraint { .. } | ValidationError::TriangleInHole { .. }), "{e}");
    // Dropping one triangle leaves a boundary edge that is no segment.
    let mut fewer = t.triangles().to_vec();
    let inner = fewer.iter().position(|tri| tri.iter().all(|&v| v >= 12)).unwrap_or(0);
    fewer.remove(inner);
    let e = Triangulation::from_triangles_in_domain(ps.clone(), fewer, d).unwrap_err();
    assert!(
        matches!(
            e,
            ValidationError::BoundaryNotConstrained { .. }
                | ValidationError::UnusedPoint { .. }
                | ValidationError::MissingConstraint { .. }
        ),
        "{e}"
    );
}

#[test]
fn validate_catches_overlapping_fans_at_a_boundary_vertex() {
    // Two triangles at vertex 0, the second inside the wedge of the first.
    let ps = set(&[(0., 0.), (4., 0.), (0., 4.), (2., 0.5), (0.5, 2.)]);
    let tris = vec![[0, 1, 2], [0, 3, 4]];
    let mut segs = vec![[0, 1], [1, 2], [2, 0], [0, 3], [3, 4], [4, 0]];
    segs.sort();
    let d = Arc::new(Domain::new(5, &segs, vec![]).unwrap());
    let e = Triangulation::from_triangles_in_domain(ps, tris, d).unwrap_err();
    assert!(matches!(e, ValidationError::FansOverlap { vertex: 0 }), "{e}");
}

/// Random points on a small grid (many collinear and co-circular ones),
/// random non-crossing segments, random holes: the triangulation, when it is
/// built, validates and is constrained Delaunay; a refusal is one of the
/// documented ones.
#[test]
fn random_domains_validate() {
    let mut built = 0;
    for seed in 0..60u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let n = rng.random_range(6..40);
        let mut pts: Vec<Point> =
            (0..n).map(|_| Point::new(rng.random_range(0..8) as f64, rng.random_range(0..8) as f64)).collect();
        pts.extend([Point::new(-1., -1.), Point::new(9., -1.), Point::new(9., 9.), Point::new(-1., 9.)]);
        let Ok(d) = PointSet::new(pts) else { continue };
        let ps = d.points;
        let m = ps.len() as u32;
        let mut segments: Vec<[u32; 2]> = vec![[m - 4, m - 3], [m - 3, m - 2], [m - 2, m - 1], [m - 1, m - 4]];
        for _ in 0..rng.random_range(0..12) {
            let (a, b) = (rng.random_range(0..m), rng.random_range(0..m));
            if a == b
                || segments.iter().any(|s| ps.segments_cross(a, b, s[0], s[1]) || ps.segments_cross(s[0], s[1], a, b))
            {
                continue;
            }
            segments.push([a, b]);
        }
        let holes = if seed % 3 == 0 {
            vec![Point::new(rng.random_range(0.0..8.0), rng.random_range(0.0..8.0))]
        } else {
            vec![]
        };
        let spec = DomainSpec { segments, holes, fill: if seed % 2 == 0 { Fill::ConvexHull } else { Fill::Enclosed } };
        match constrained_delaunay(&ps, &spec) {
            Ok(t) => {
                check_cdt(&t);
                built += 1;
            }
            Err(
                DomainError::PointOutsideDomain { .. }
                | DomainError::HoleOnSegment { .. }
                | DomainError::HoleOnVertex { .. }
                | DomainError::Empty,
            ) => {}
            Err(e) => panic!("seed {seed}: {e}"),
        }
    }
    assert!(built >= 30, "only {built} of 60 random domains were built");
}
