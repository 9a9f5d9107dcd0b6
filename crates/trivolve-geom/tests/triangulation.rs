//! Properties of the triangulation core, as specifications.

use std::collections::HashSet;

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spade::Triangulation as _;
use trivolve_geom::{
    check_delaunay, delaunay, generate, random_insertion, FlipPolicy, FromEdgesError, Point, PointSet, Triangulation,
    ValidationError, NONE,
};

fn set(points: Vec<Point>) -> PointSet {
    PointSet::new(points).expect("valid point set").points
}

fn spade_triangles(ps: &PointSet) -> Vec<[u32; 3]> {
    let pts: Vec<spade::Point2<f64>> = ps.points().iter().map(|p| spade::Point2::new(p.x, p.y)).collect();
    let dt = spade::DelaunayTriangulation::<spade::Point2<f64>>::bulk_load_stable(pts).expect("spade");
    let mut v: Vec<[u32; 3]> = dt
        .inner_faces()
        .map(|f| {
            let [a, b, c] = f.vertices().map(|v| v.fix().index() as u32);
            rotate([a, b, c])
        })
        .collect();
    v.sort_unstable();
    v
}

fn rotate(t: [u32; 3]) -> [u32; 3] {
    let m = (0..3).min_by_key(|&i| t[i]).unwrap_or(0);
    [t[m], t[(m + 1) % 3], t[(m + 2) % 3]]
}

#[test]
fn delaunay_agrees_with_spade_on_points_in_general_position() {
    for seed in 0..20 {
        for n in [3usize, 4, 10, 100, 1000] {
            let ps = set(generate::uniform(n, seed));
            let ours = delaunay(&ps);
            ours.validate().unwrap();
            assert_eq!(ours.canonical_triangles(), spade_triangles(&ps), "n = {n}, seed = {seed}");
        }
    }
    for seed in 0..5 {
        let ps = set(generate::gaussian(2000, seed));
        assert_eq!(delaunay(&ps).canonical_triangles(), spade_triangles(&ps));
    }
}

#[test]
fn delaunay_is_valid_and_empty_circle_on_degenerate_sets() {
    let cases: Vec<(&str, Vec<Point>)> = vec![
        ("grid", generate::grid(30, 20)),
        ("circle", generate::circle(200, 1)),
        ("collinear runs", (0..50).map(|i| Point::new(i as f64, 0.0)).chain([Point::new(3.0, 1.0)]).collect()),
        ("two lines", (0..40).flat_map(|i| [Point::new(i as f64, 0.0), Point::new(i as f64 * 0.5, 7.0)]).collect()),
        (
            "co-circular octagon with centre",
            (0..8)
                .map(|k| {
                    [(1., 0.), (0., 1.), (-1., 0.), (0., -1.), (0.6, 0.8), (-0.6, 0.8), (0.6, -0.8), (-0.6, -0.8)][k]
                })
                .map(|(x, y)| Point::new(x, y))
                .chain([Point::new(0.0, 0.0)])
                .collect(),
        ),
    ];
    for (name, pts) in cases {
        let ps = set(pts);
        let t = delaunay(&ps);
        t.validate().unwrap_or_else(|e| panic!("{name}: {e}"));
        check_delaunay(&t).unwrap_or_else(|e| panic!("{name}: edge {e:?} not locally Delaunay"));
    }
}

#[test]
fn random_insertion_is_diverse() {
    let ps = set(generate::uniform(50, 11));
    let distinct: HashSet<Vec<[u32; 3]>> = (0..20u64)
        .map(|seed| random_insertion(&ps, &mut ChaCha8Rng::seed_from_u64(seed), FlipPolicy::None).canonical_triangles())
        .collect();
    assert!(distinct.len() >= 15, "only {} distinct triangulations of 20", distinct.len());
}

#[test]
fn random_insertion_is_reproducible() {
    let ps = set(generate::uniform(300, 2));
    for policy in [FlipPolicy::None, FlipPolicy::Delaunay] {
        let a = random_insertion(&ps, &mut ChaCha8Rng::seed_from_u64(5), policy);
        let b = random_insertion(&ps, &mut ChaCha8Rng::seed_from_u64(5), policy);
        assert_eq!(a.triangles(), b.triangles());
    }
}

#[test]
fn random_insertion_on_circle_data_is_varied_without_flips_and_a_star_with_them() {
    // All but one point on the hull: diversity must come from the hull triangulation.
    let ps = set(generate::circle(40, 0));
    let centre = 39u32;
    let mut distinct = HashSet::new();
    for seed in 0..10u64 {
        let t = random_insertion(&ps, &mut ChaCha8Rng::seed_from_u64(seed), FlipPolicy::None);
        t.validate().unwrap();
        distinct.insert(t.canonical_triangles());
        // The centre lies inside every circumcircle, so Lawson's cascade joins it to every point.
        let t = random_insertion(&ps, &mut ChaCha8Rng::seed_from_u64(seed), FlipPolicy::Delaunay);
        t.validate().unwrap();
        assert_eq!(t.triangles().iter().filter(|tri| tri.contains(&centre)).count(), 39);
    }
    assert!(distinct.len() >= 8, "only {} distinct", distinct.len());
}

#[test]
fn flip_twice_is_identity() {
    let ps = set(generate::uniform(200, 4));
    let mut t = random_insertion(&ps, &mut ChaCha8Rng::seed_from_u64(1), FlipPolicy::None);
    let before = t.canonical_triangles();
    let edges: Vec<_> = t.inner_edges().collect();
    let mut flipped = 0;
    for e in edges {
        if let Ok(ne) = t.flip(e) {
            t.flip(ne).expect("the flipped-in edge can always be flipped back");
            flipped += 1;
            assert_eq!(t.canonical_triangles(), before);
        }
    }
    assert!(flipped > 100);
    t.validate().unwrap();
}

#[test]
fn flips_keep_the_triangulation_valid() {
    let ps = set(generate::gaussian(300, 9));
    let mut t = delaunay(&ps);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut done = 0;
    for _ in 0..5000 {
        let e = trivolve_geom::EdgeRef::new(rng.random_range(0..t.num_triangles() as u32), rng.random_range(0..3));
        if t.flip(e).is_ok() {
            done += 1;
        }
    }
    assert!(done > 1000);
    t.validate().unwrap();
}

#[test]
fn flip_refuses_hull_and_non_convex_quadrilaterals() {
    // A "dart": the inner edge 1-3 of a non-convex quadrilateral can't be flipped.
    let ps = set(vec![Point::new(0., 0.), Point::new(2., 0.), Point::new(1., 0.3), Point::new(1., 2.)]);
    let t = delaunay(&ps);
    for e in t.edges() {
        match t.twin(e) {
            None => assert!(!t.is_flippable(e)),
            Some(_) => assert!(!t.is_flippable(e), "point 2 is inside the hull: every quad is non-convex"),
        }
    }
    let mut t = t;
    let hull = t.edges().find(|&e| t.twin(e).is_none()).unwrap();
    assert!(matches!(t.flip(hull), Err(trivolve_geom::FlipError::HullEdge(_))));
}

#[test]
fn validate_names_the_broken_invariant() {
    let ps = set(vec![Point::new(0., 0.), Point::new(1., 0.), Point::new(1., 1.), Point::new(0., 1.)]);
    assert!(matches!(
        Triangulation::from_triangles(ps.clone(), vec![[0, 2, 1], [0, 3, 2]]),
        Err(ValidationError::NotCounterClockwise { tri: 0, .. })
    ));
    assert!(matches!(
        Triangulation::from_triangles(ps.clone(), vec![[0, 1, 2]]),
        Err(ValidationError::UnusedPoint { point: 3 })
    ));
    assert!(Triangulation::from_triangles(ps.clone(), vec![[0, 1, 2], [0, 2, 3], [0, 1, 3]]).is_err());
    // Overlapping triangles with the right count: a point inside, fan folded.
    let ps5 =
        set(vec![Point::new(0., 0.), Point::new(4., 0.), Point::new(4., 4.), Point::new(0., 4.), Point::new(1., 1.)]);
    let good = Triangulation::from_triangles(ps5.clone(), vec![[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]).unwrap();
    good.validate().unwrap();
    assert!(Triangulation::from_triangles(ps5, vec![[0, 1, 2], [0, 2, 3], [0, 1, 4], [1, 2, 4]]).is_err());
}

#[test]
fn from_edges_rebuilds_every_triangulation() {
    for seed in 0..10 {
        let ps = set(generate::uniform(150, seed));
        let t = random_insertion(&ps, &mut ChaCha8Rng::seed_from_u64(seed), FlipPolicy::None);
        let mut edges = t.edge_list();
        // Order and direction must not matter.
        edges.reverse();
        let swapped: Vec<(u32, u32)> = edges.iter().map(|&(a, b)| if a % 2 == 0 { (b, a) } else { (a, b) }).collect();
        let back = Triangulation::from_edges(ps.clone(), &swapped).unwrap();
        assert_eq!(back.canonical_triangles(), t.canonical_triangles());
    }
}

#[test]
fn from_edges_reports_crossing_and_incomplete_sets() {
    let ps = set(vec![Point::new(0., 0.), Point::new(1., 0.), Point::new(1., 1.), Point::new(0., 1.)]);
    let square = [(0, 1), (1, 2), (2, 3), (3, 0)];
    let err = Triangulation::from_edges(ps.clone(), &square).unwrap_err();
    assert!(matches!(err, FromEdgesError::Incomplete { ref face } if face.len() == 4), "{err}");
    let both = [(0, 1), (1, 2), (2, 3), (3, 0), (0, 2), (1, 3)];
    let err = Triangulation::from_edges(ps.clone(), &both).unwrap_err();
    assert!(matches!(err, FromEdgesError::Crossing(..)), "{err}");
    assert!(matches!(
        Triangulation::from_edges(ps.clone(), &[(0, 9)]),
        Err(FromEdgesError::VertexOutOfRange { edge: 0, vertex: 9, .. })
    ));
    let ok = Triangulation::from_edges(ps, &[(0, 1), (1, 2), (2, 3), (3, 0), (1, 3)]).unwrap();
    assert_eq!(ok.num_triangles(), 2);
}

#[test]
fn hull_edges_have_the_sentinel() {
    let ps = set(generate::uniform(100, 8));
    let t = delaunay(&ps);
    let hull = trivolve_geom::convex_hull(&ps).len();
    assert_eq!(t.hull_edge_count(), hull);
    assert_eq!(t.adjacency().iter().flatten().filter(|&&n| n == NONE).count(), hull);
    assert_eq!(t.num_triangles(), 2 * 100 - hull - 2);
    assert_eq!(t.edges().count(), t.num_edges());
    assert_eq!(t.inner_edges().count(), t.num_edges() - hull);
}

fn degenerate_points() -> impl Strategy<Value = Vec<Point>> {
    let uniform = prop::collection::vec((-1.0e3..1.0e3f64, -1.0e3..1.0e3f64), 3..80)
        .prop_map(|v| v.into_iter().map(|(x, y)| Point::new(x, y)).collect::<Vec<_>>());
    let grid = (2usize..12, 2usize..12).prop_map(|(c, r)| generate::grid(c, r));
    let collinear = (3usize..60, 1usize..5).prop_map(|(n, off)| {
        let mut v: Vec<Point> = (0..n).map(|i| Point::new(i as f64 * 0.1, i as f64 * 0.3)).collect();
        for k in 0..off {
            v.push(Point::new(k as f64, -1.0 - k as f64));
        }
        v
    });
    let perturbed = (5usize..60).prop_map(|n| {
        let mut v: Vec<Point> =
            (0..n).map(|i| Point::new(i as f64, if i % 3 == 0 { 1e-12 } else { 0.0 } * (i as f64))).collect();
        v.push(Point::new(0.5, -1e-12));
        v
    });
    let cocircular = (4usize..40).prop_map(|n| {
        // Pythagorean points on the circle of radius 5 and 25 are exactly co-circular.
        let base = [
            (5., 0.),
            (4., 3.),
            (3., 4.),
            (0., 5.),
            (-3., 4.),
            (-4., 3.),
            (-5., 0.),
            (-4., -3.),
            (-3., -4.),
            (0., -5.),
            (3., -4.),
            (4., -3.),
        ];
        let mut v: Vec<Point> = base.iter().cycle().take(n.min(12)).map(|&(x, y)| Point::new(x, y)).collect();
        v.extend(base.iter().take(n.saturating_sub(12)).map(|&(x, y)| Point::new(5.0 * x, 5.0 * y)));
        v.push(Point::new(0.0, 0.0));
        v
    });
    let with_duplicates = prop::collection::vec((0i32..6, 0i32..6), 8..60)
        .prop_map(|v| v.into_iter().map(|(x, y)| Point::new(x as f64, y as f64)).collect());
    prop_oneof![uniform, grid, collinear, perturbed, cocircular, with_duplicates]
}

fn scaled(points: Vec<Point>, exp: i32) -> Vec<Point> {
    let s = 10f64.powi(exp);
    points.into_iter().map(|p| Point::new(p.x * s, p.y * s)).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn every_construction_validates(points in degenerate_points(), exp in -190i32..190, seed in 0u64..1000) {
        let Ok(d) = PointSet::new(scaled(points, exp)) else { return Ok(()); };
        let ps = d.points;
        let dt = delaunay(&ps);
        prop_assert!(dt.validate().is_ok(), "delaunay: {:?}", dt.validate());
        prop_assert!(check_delaunay(&dt).is_ok());
        for policy in [FlipPolicy::None, FlipPolicy::Delaunay] {
            let t = random_insertion(&ps, &mut ChaCha8Rng::seed_from_u64(seed), policy);
            prop_assert!(t.validate().is_ok(), "{:?}: {:?}", policy, t.validate());
        }
        let back = Triangulation::from_edges(ps.clone(), &dt.edge_list());
        prop_assert!(back.is_ok(), "{:?}", back.err());
    }

    #[test]
    fn random_flips_keep_validity(points in degenerate_points(), seed in 0u64..1000) {
        let Ok(d) = PointSet::new(points) else { return Ok(()); };
        let mut t = random_insertion(&d.points, &mut ChaCha8Rng::seed_from_u64(seed), FlipPolicy::None);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..200 {
            let e = trivolve_geom::EdgeRef::new(rng.random_range(0..t.num_triangles() as u32), rng.random_range(0..3));
            let _ = t.flip(e);
        }
        prop_assert!(t.validate().is_ok());
    }
}

#[test]
fn subnormal_and_near_overflow_sets_triangulate() {
    let tiny = 5e-324;
    let huge = f64::MAX / 8.0;
    for pts in [
        vec![Point::new(0.0, 0.0), Point::new(tiny, 0.0), Point::new(0.0, tiny), Point::new(2.0 * tiny, 2.0 * tiny)],
        vec![
            Point::new(0.0, 0.0),
            Point::new(huge, 0.0),
            Point::new(0.0, huge),
            Point::new(huge, huge),
            Point::new(-huge, huge / 3.0),
        ],
    ] {
        let ps = set(pts);
        let t = delaunay(&ps);
        t.validate().unwrap();
        check_delaunay(&t).unwrap();
        random_insertion(&ps, &mut ChaCha8Rng::seed_from_u64(1), FlipPolicy::None).validate().unwrap();
    }
}

/// Splicing kept triangles and new ones gives the arrays a full rebuild of
/// the same triangles gives: a random subset of one triangulation's
/// triangles is kept, the rest come back as new triangles (reversed, so their
/// order differs), and a second source keeps nothing.
#[test]
fn splice_gives_the_arrays_of_a_full_rebuild() {
    for (n, seed) in [(3, 1), (10, 2), (200, 3), (500, 4)] {
        let ps = set(generate::uniform(n, seed));
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let whole = random_insertion(&ps, &mut rng, FlipPolicy::None);
        let other = random_insertion(&ps, &mut rng, FlipPolicy::Delaunay);
        for _ in 0..10 {
            let keep: Vec<bool> = (0..whole.num_triangles()).map(|_| rng.random_bool(0.7)).collect();
            let new: Vec<[u32; 3]> =
                whole.triangles().iter().zip(&keep).filter(|(_, &k)| !k).map(|(t, _)| *t).rev().collect();
            // A second source keeping nothing must change nothing.
            let none = vec![false; other.num_triangles()];
            let spliced = Triangulation::splice_trusted(ps.clone(), &[(&whole, &keep), (&other, &none)], new.clone())
                .expect("the pieces tile");
            let mut tris: Vec<[u32; 3]> =
                whole.triangles().iter().zip(&keep).filter(|(_, &k)| k).map(|(t, _)| *t).collect();
            tris.extend(new);
            let rebuilt = Triangulation::from_triangles_trusted(ps.clone(), tris).expect("valid");
            assert_eq!(spliced.triangles(), rebuilt.triangles());
            assert_eq!(spliced.adjacency(), rebuilt.adjacency(), "n = {n}");
            spliced.validate().expect("valid");
        }
    }
}

#[test]
fn splice_refuses_an_edge_used_three_times() {
    let ps = set(generate::uniform(30, 7));
    let whole = random_insertion(&ps, &mut ChaCha8Rng::seed_from_u64(1), FlipPolicy::None);
    let keep = vec![false; whole.num_triangles()];
    let mut new = whole.triangles().to_vec();
    // A triangle twice: each of its inner edges is now used three times.
    new.push(new[0]);
    let err = Triangulation::splice_trusted(ps.clone(), &[(&whole, &keep)], new).unwrap_err();
    assert!(
        matches!(err, ValidationError::EdgeOverused { .. } | ValidationError::AdjacencyAsymmetric { .. }),
        "{err:?}"
    );
}
