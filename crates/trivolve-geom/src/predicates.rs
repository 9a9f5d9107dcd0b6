//! Exact geometric decisions built on the adaptive predicates of crate `robust`.
//!
//! Every sign the library acts on comes from here or from
//! [`PointSet::orient`](crate::PointSet::orient) / [`PointSet::incircle`](crate::PointSet::incircle);
//! no decision is taken on a raw floating-point sign.

use robust::Coord;

/// Whether `c`, known to be collinear with `a` and `b`, lies strictly between them.
#[inline]
pub(crate) fn strictly_between(a: Coord<f64>, b: Coord<f64>, c: Coord<f64>) -> bool {
    let same = |p: Coord<f64>, q: Coord<f64>| p.x == q.x && p.y == q.y;
    !same(a, c)
        && !same(b, c)
        && a.x.min(b.x) <= c.x
        && c.x <= a.x.max(b.x)
        && a.y.min(b.y) <= c.y
        && c.y <= a.y.max(b.y)
}

/// Whether segments `ab` and `cd` cannot both be edges of one triangulation:
/// they meet at a point that is not an endpoint shared by both. Proper crossings,
/// an endpoint of one lying inside the other, and collinear overlaps all count;
/// two edges that only share an endpoint do not.
pub fn segments_cross(a: Coord<f64>, b: Coord<f64>, c: Coord<f64>, d: Coord<f64>) -> bool {
    let o1 = robust::orient2d(a, b, c);
    let o2 = robust::orient2d(a, b, d);
    let o3 = robust::orient2d(c, d, a);
    let o4 = robust::orient2d(c, d, b);
    if ((o1 > 0.0 && o2 < 0.0) || (o1 < 0.0 && o2 > 0.0)) && ((o3 > 0.0 && o4 < 0.0) || (o3 < 0.0 && o4 > 0.0)) {
        return true;
    }
    (o1 == 0.0 && strictly_between(a, b, c))
        || (o2 == 0.0 && strictly_between(a, b, d))
        || (o3 == 0.0 && strictly_between(c, d, a))
        || (o4 == 0.0 && strictly_between(c, d, b))
}

/// The half of the plane a direction `(dx, dy)` points into, for exact angular
/// order: 0 for angles in [0, pi), 1 for [pi, 2 pi). Decided by comparisons, not
/// arithmetic, so it is exact when the direction is `q - p` with `dy` computed
/// as the comparison of `q.y` with `p.y`.
#[inline]
pub(crate) fn half_plane(p: Coord<f64>, q: Coord<f64>) -> u8 {
    if q.y > p.y || (q.y == p.y && q.x > p.x) {
        0
    } else {
        1
    }
}

/// Exact counter-clockwise angular order of the directions `a - o` and `b - o`,
/// starting at the direction of the +x axis.
#[inline]
pub(crate) fn angle_cmp(o: Coord<f64>, a: Coord<f64>, b: Coord<f64>) -> std::cmp::Ordering {
    let (ha, hb) = (half_plane(o, a), half_plane(o, b));
    if ha != hb {
        return ha.cmp(&hb);
    }
    // Same half plane: a comes first when b is to its left.
    let s = robust::orient2d(o, a, b);
    if s > 0.0 {
        std::cmp::Ordering::Less
    } else if s < 0.0 {
        std::cmp::Ordering::Greater
    } else {
        std::cmp::Ordering::Equal
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(x: f64, y: f64) -> Coord<f64> {
        Coord { x, y }
    }

    #[test]
    fn crossing_cases() {
        assert!(segments_cross(c(0., 0.), c(2., 2.), c(0., 2.), c(2., 0.)));
        assert!(!segments_cross(c(0., 0.), c(1., 1.), c(1., 1.), c(2., 0.)), "shared endpoint");
        assert!(segments_cross(c(0., 0.), c(2., 0.), c(1., 0.), c(1., 1.)), "T junction");
        assert!(segments_cross(c(0., 0.), c(2., 0.), c(1., 0.), c(3., 0.)), "collinear overlap");
        assert!(segments_cross(c(0., 0.), c(2., 0.), c(0., 0.), c(1., 0.)), "overlap from shared end");
        assert!(!segments_cross(c(0., 0.), c(1., 0.), c(2., 0.), c(3., 0.)), "collinear apart");
        assert!(!segments_cross(c(0., 0.), c(1., 0.), c(0., 1.), c(1., 1.)));
        // One ulp off the line: decided exactly.
        let y = f64::EPSILON;
        assert!(segments_cross(c(0., 0.), c(2., 0.), c(1., -y), c(1., y)));
        assert!(!segments_cross(c(0., 0.), c(2., 0.), c(1., y), c(1., 2. * y)));
    }

    #[test]
    fn angular_order_is_counter_clockwise_from_x_axis() {
        let o = c(0., 0.);
        let dirs = [c(1., 0.), c(1., 1.), c(0., 1.), c(-1., 0.), c(-1., -1.), c(0., -1.), c(1., -1.)];
        for w in dirs.windows(2) {
            assert_eq!(angle_cmp(o, w[0], w[1]), std::cmp::Ordering::Less);
        }
    }
}
