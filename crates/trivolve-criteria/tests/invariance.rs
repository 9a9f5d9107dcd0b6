//! The documented invariances of every criterion.
//!
//! | transformation | invariant | changes |
//! |---|---|---|
//! | translation | every criterion, direction weights | regions (they are fixed in the plane) |
//! | rotation | every plain criterion | direction-weighted terms (except by 180 degrees), regions |
//! | uniform scale by s | angles (degrees), `maxaspect` | length criteria (`mw`, `mine`, `maxe`, `mamir`, `mimar`, `msr`, `minheight`, `maxecc`, `maxweight`) scale by s |
//! | scale by a power of two | as above, and *exactly* (bit for bit), even at scales where squared lengths would underflow or overflow | |

mod common;

use common::{assert_close, random_tri};
use trivolve_criteria::{evaluate_all, Criterion, Objective, Unit};
use trivolve_geom::{Point, PointSet, Triangulation};

/// The same combinatorial triangulation on transformed points.
fn mapped(t: &Triangulation, f: impl Fn(Point) -> Point) -> Triangulation {
    let pts: Vec<Point> = t.points().points().iter().map(|&p| f(p)).collect();
    let set = PointSet::new(pts).unwrap().points;
    Triangulation::from_triangles(set, t.triangles().to_vec()).unwrap()
}

fn samples() -> Vec<Triangulation> {
    (0..4).map(|s| random_tri(80, 100 + s)).collect()
}

#[test]
fn every_criterion_is_invariant_under_translation() {
    for t in samples() {
        let moved = mapped(&t, |p| Point::new(p.x + 3.25, p.y - 7.5));
        for ((c, a), (_, b)) in evaluate_all(&t).into_iter().zip(evaluate_all(&moved)) {
            assert_close(b, a, 1e-9, c.code());
        }
    }
}

#[test]
fn every_criterion_is_invariant_under_rotation() {
    for t in samples() {
        let (s, c) = 0.7f64.sin_cos();
        let turned = mapped(&t, |p| Point::new(c * p.x - s * p.y, s * p.x + c * p.y));
        for ((cr, a), (_, b)) in evaluate_all(&t).into_iter().zip(evaluate_all(&turned)) {
            assert_close(b, a, 1e-9, cr.code());
        }
    }
}

#[test]
fn uniform_scaling_scales_lengths_and_keeps_angles_and_aspect() {
    let s = 3.7;
    for t in samples() {
        let big = mapped(&t, |p| Point::new(s * p.x, s * p.y));
        for ((c, a), (_, b)) in evaluate_all(&t).into_iter().zip(evaluate_all(&big)) {
            let want = match c.unit() {
                Unit::Length => s * a,
                Unit::Area => s * s * a,
                Unit::Degrees | Unit::Dimensionless => a,
            };
            assert_close(b, want, 1e-9, c.code());
        }
    }
}

#[test]
fn power_of_two_scaling_is_exact_even_at_extreme_magnitudes() {
    let t = random_tri(80, 7);
    let base = evaluate_all(&t);
    for e in [-600i32, -20, 20, 600] {
        let s = 2f64.powi(e);
        let scaled = mapped(&t, |p| Point::new(s * p.x, s * p.y));
        for ((c, a), (_, b)) in base.iter().zip(evaluate_all(&scaled)) {
            let want = match c.unit() {
                Unit::Length => s * a,
                Unit::Area => s * s * a,
                Unit::Degrees | Unit::Dimensionless => *a,
            };
            assert_eq!(b, want, "{c} at scale 2^{e}");
        }
    }
}

#[test]
fn direction_weights_follow_the_edges_not_the_position() {
    let o = Objective::parse("mw[dir=30..50:0.1]").unwrap();
    for t in samples() {
        let a = o.cost(&t);
        // Translation and scaling keep every edge's direction.
        let moved = mapped(&t, |p| Point::new(p.x + 3.25, p.y - 7.5));
        assert_close(o.cost(&moved), a, 1e-9, "translated");
        let big = mapped(&t, |p| Point::new(2.5 * p.x, 2.5 * p.y));
        assert_close(o.cost(&big), 2.5 * a, 1e-9, "scaled");
        // A half turn maps each direction to itself (directions live in [0, 180)).
        // Not to the bit: a triangle's measures start from its lowest point,
        // which the turn moves (the numbering of the vertices never matters).
        let half = mapped(&t, |p| Point::new(-p.x, -p.y));
        assert_close(o.cost(&half), a, 1e-12, "half turn");
        // A quarter turn moves the favoured directions to 120..140.
        let quarter = mapped(&t, |p| Point::new(-p.y, p.x));
        let rotated = Objective::parse("mw[dir=120..140:0.1]").unwrap();
        assert_close(rotated.cost(&quarter), a, 1e-12, "quarter turn, range turned with it");
        assert!((o.cost(&quarter) - a).abs() > 1e-6, "a quarter turn changes the weighted weight");
    }
}

#[test]
fn regions_are_fixed_in_the_plane() {
    let o = Objective::parse("mw{x>=0.5} + maxweight{x<0.5}").unwrap();
    let t = random_tri(80, 9);
    let a = o.cost(&t);
    let moved = mapped(&t, |p| Point::new(p.x + 0.25, p.y));
    assert!((o.cost(&moved) - a).abs() > 1e-6, "translation moves edges across x = 0.5");
    // The two halves add up to the plain criteria.
    let left = Objective::parse("mw{x<0.5}").unwrap().cost(&t);
    let right = Objective::parse("mw{x>=0.5}").unwrap().cost(&t);
    assert_close(left + right, Criterion::Mw.evaluate(&t), 1e-12, "halves");
    assert_close(a, right - left, 1e-12, "mixed objective");
}
