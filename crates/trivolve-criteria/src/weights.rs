//! Edge weights (the paper's `s_i`, as direction preferences) and regions
//! (the part of the plane a term applies to).
//!
//! Both are decisions about one representative float: the direction of an
//! edge (degrees in [0, 180), computed by [`direction_deg`]), the midpoint
//! of an edge or the centroid of a triangle (computed by [`midpoint`] /
//! [`centroid`]). Region membership is decided *exactly for that computed
//! point*: coordinates are compared with the region's constants by plain
//! float comparison (exact), and a polygon test uses the exact orientation
//! predicate of crate `robust`, never a rounded sign. Points that a rounding
//! of the midpoint moves across a boundary are therefore classified by where
//! the computed point lies, consistently in every evaluation.
//!
//! [`direction_deg`]: crate::measure::direction_deg
//! [`midpoint`]: crate::measure::midpoint
//! [`centroid`]: crate::measure::centroid

use std::fmt;

use serde::{Deserialize, Serialize};
use trivolve_geom::Point;

/// A direction preference: an edge whose direction (its angle to the +x axis,
/// folded into [0, 180) degrees) lies in the closed range `[from_deg, to_deg]`
/// has its value multiplied by `factor`. Several preferences multiply.
///
/// The paper's Fig. 19 is `EdgeWeight { from_deg: 30.0, to_deg: 50.0, factor: 0.1 }`,
/// written `mw[dir=30..50:0.1]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EdgeWeight {
    /// Start of the direction range, in degrees to the +x axis (0 to 180).
    pub from_deg: f64,
    /// End of the direction range, in degrees (`from_deg <= to_deg <= 180`); the range is closed.
    pub to_deg: f64,
    /// What an edge in the range has its value multiplied by (>= 0; below 1 favours such edges in a
    /// min-criterion).
    pub factor: f64,
}

impl EdgeWeight {
    /// Whether a direction (degrees in [0, 180)) is in the range.
    #[inline]
    pub fn applies(&self, direction_deg: f64) -> bool {
        self.from_deg <= direction_deg && direction_deg <= self.to_deg
    }

    /// `None` when the weight is usable, else what is wrong with it.
    pub fn problem(&self) -> Option<&'static str> {
        if !(self.from_deg.is_finite() && self.to_deg.is_finite() && self.factor.is_finite()) {
            Some("direction range and factor must be finite numbers")
        } else if self.from_deg < 0.0 || self.to_deg > 180.0 || self.from_deg > self.to_deg {
            Some("a direction range a..b needs 0 <= a <= b <= 180 (degrees to the +x axis)")
        } else if self.factor < 0.0 {
            Some("a direction factor must be >= 0")
        } else {
            None
        }
    }
}

impl fmt::Display for EdgeWeight {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "dir={}..{}:{}", Num(self.from_deg), Num(self.to_deg), Num(self.factor))
    }
}

/// A coordinate axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// The horizontal coordinate `x`.
    X,
    /// The vertical coordinate `y`.
    Y,
}

/// A comparison of a coordinate with a constant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Cmp {
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
}

impl Cmp {
    /// The operator as the text grammar writes it (`<`, `<=`, `>`, `>=`).
    pub fn symbol(self) -> &'static str {
        match self {
            Cmp::Lt => "<",
            Cmp::Le => "<=",
            Cmp::Gt => ">",
            Cmp::Ge => ">=",
        }
    }

    #[inline]
    fn holds(self, a: f64, b: f64) -> bool {
        match self {
            Cmp::Lt => a < b,
            Cmp::Le => a <= b,
            Cmp::Gt => a > b,
            Cmp::Ge => a >= b,
        }
    }
}

/// A part of the plane. A term's region is a list of these, all of which must
/// hold (their intersection); an empty list is the whole plane.
///
/// An edge belongs to a term's region when its computed midpoint
/// (`0.5 * (p + q)`) does, a triangle when its computed centroid (the three
/// vertices summed in canonical order, smallest index first, divided by 3)
/// does. Membership is decided exactly for that float point: plain float
/// comparisons for half-planes and boxes, the exact orientation predicate
/// for polygons; the rounding of the midpoint itself is where the decision
/// can differ from the real midpoint, and it is the same in every evaluation.
///
/// Text forms: `x<0`, `y>=1.5`, `box(x0,y0,x1,y1)`, `poly((0,0),(1,0),(0,1))`,
/// joined by `&`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Region {
    /// `axis op value`, e.g. `x < 0`.
    HalfPlane {
        /// The coordinate compared.
        axis: Axis,
        /// The comparison.
        op: Cmp,
        /// The constant it is compared with, in the points' units.
        value: f64,
    },
    /// The closed axis-aligned box `[x_min, x_max] x [y_min, y_max]`.
    Box {
        /// Left edge.
        x_min: f64,
        /// Bottom edge.
        y_min: f64,
        /// Right edge (`>= x_min`).
        x_max: f64,
        /// Top edge (`>= y_min`).
        y_max: f64,
    },
    /// The closed polygon through `vertices` (either orientation; a
    /// self-intersecting one by the even-odd rule). Its boundary is inside.
    Polygon {
        /// The polygon's corners in order (at least three, all finite), closed implicitly.
        vertices: Vec<Point>,
    },
}

impl Region {
    /// Whether `p` lies in the region, decided exactly for the float point `p`.
    #[inline]
    pub fn contains(&self, p: Point) -> bool {
        match self {
            Region::HalfPlane { axis, op, value } => {
                let c = match axis {
                    Axis::X => p.x,
                    Axis::Y => p.y,
                };
                op.holds(c, *value)
            }
            Region::Box { x_min, y_min, x_max, y_max } => {
                *x_min <= p.x && p.x <= *x_max && *y_min <= p.y && p.y <= *y_max
            }
            Region::Polygon { vertices } => polygon_contains(vertices, p),
        }
    }

    /// `None` when the region is usable, else what is wrong with it.
    pub fn problem(&self) -> Option<&'static str> {
        match self {
            Region::HalfPlane { value, .. } => (!value.is_finite()).then_some("a half-plane bound must be finite"),
            Region::Box { x_min, y_min, x_max, y_max } => {
                if ![x_min, y_min, x_max, y_max].iter().all(|v| v.is_finite()) {
                    Some("box bounds must be finite")
                } else if x_min > x_max || y_min > y_max {
                    Some("box(x0,y0,x1,y1) needs x0 <= x1 and y0 <= y1")
                } else {
                    None
                }
            }
            Region::Polygon { vertices } => {
                if vertices.len() < 3 {
                    Some("a polygon needs at least 3 vertices")
                } else if !vertices.iter().all(|v| v.x.is_finite() && v.y.is_finite()) {
                    Some("polygon vertices must be finite")
                } else {
                    None
                }
            }
        }
    }
}

impl fmt::Display for Region {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Region::HalfPlane { axis, op, value } => {
                let a = match axis {
                    Axis::X => "x",
                    Axis::Y => "y",
                };
                write!(f, "{a}{}{}", op.symbol(), Num(*value))
            }
            Region::Box { x_min, y_min, x_max, y_max } => {
                write!(f, "box({},{},{},{})", Num(*x_min), Num(*y_min), Num(*x_max), Num(*y_max))
            }
            Region::Polygon { vertices } => {
                write!(f, "poly(")?;
                for (i, v) in vertices.iter().enumerate() {
                    if i > 0 {
                        write!(f, ",")?;
                    }
                    write!(f, "({},{})", Num(v.x), Num(v.y))?;
                }
                write!(f, ")")
            }
        }
    }
}

/// Whether every region of `regions` contains `p` (true for an empty list).
#[inline]
pub(crate) fn all_contain(regions: &[Region], p: Point) -> bool {
    regions.iter().all(|r| r.contains(p))
}

#[inline]
fn c(p: Point) -> robust::Coord<f64> {
    robust::Coord { x: p.x, y: p.y }
}

/// Closed polygon membership with exact orientations: on an edge counts as
/// inside; otherwise the even-odd rule with the half-open crossing convention.
fn polygon_contains(vertices: &[Point], p: Point) -> bool {
    let n = vertices.len();
    let mut inside = false;
    for i in 0..n {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        let o = robust::orient2d(c(a), c(b), c(p));
        if o == 0.0 && a.x.min(b.x) <= p.x && p.x <= a.x.max(b.x) && a.y.min(b.y) <= p.y && p.y <= a.y.max(b.y) {
            return true;
        }
        if (a.y > p.y) != (b.y > p.y) {
            // The edge crosses the horizontal line through p; the crossing is to
            // the right of p when p is left of the upward-directed edge.
            if (b.y > a.y) == (o > 0.0) {
                inside = !inside;
            }
        }
    }
    inside
}

/// Formats a float so that parsing gives the same float back: plain decimal
/// in a readable range, exponent notation outside it.
pub(crate) struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v == 0.0 {
            // -0.0 prints as "0": the parser reads it back as +0.0, which
            // compares equal and behaves identically in every comparison.
            write!(f, "0")
        } else if (1e-5..1e16).contains(&a) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(x: f64, y: f64) -> Point {
        Point::new(x, y)
    }

    #[test]
    fn polygon_membership_is_closed_and_even_odd() {
        let sq = Region::Polygon { vertices: vec![pt(0., 0.), pt(2., 0.), pt(2., 2.), pt(0., 2.)] };
        assert!(sq.contains(pt(1., 1.)));
        assert!(sq.contains(pt(0., 1.)), "edge");
        assert!(sq.contains(pt(2., 2.)), "vertex");
        assert!(!sq.contains(pt(3., 1.)));
        assert!(!sq.contains(pt(1., -1e-300)));
        // A concave L shape.
        let l =
            Region::Polygon { vertices: vec![pt(0., 0.), pt(2., 0.), pt(2., 1.), pt(1., 1.), pt(1., 2.), pt(0., 2.)] };
        assert!(l.contains(pt(0.5, 1.5)));
        assert!(!l.contains(pt(1.5, 1.5)));
        // Clockwise order gives the same answers.
        let cw = Region::Polygon { vertices: vec![pt(0., 2.), pt(2., 2.), pt(2., 0.), pt(0., 0.)] };
        assert!(cw.contains(pt(1., 1.)) && !cw.contains(pt(3., 1.)));
    }

    #[test]
    fn half_planes_and_boxes_compare_exactly() {
        let h = Region::HalfPlane { axis: Axis::X, op: Cmp::Lt, value: 0.0 };
        assert!(h.contains(pt(-1e-300, 5.)));
        assert!(!h.contains(pt(0., 5.)));
        let h = Region::HalfPlane { axis: Axis::Y, op: Cmp::Ge, value: 1.5 };
        assert!(h.contains(pt(0., 1.5)) && !h.contains(pt(0., 1.4999999999999998)));
        let b = Region::Box { x_min: 0., y_min: 0., x_max: 1., y_max: 1. };
        assert!(b.contains(pt(1., 0.)) && !b.contains(pt(1.0000000000000002, 0.5)));
    }

    #[test]
    fn numbers_print_so_that_they_parse_back() {
        for v in [0.1, 1.0, 30.0, 1e-7, 1e300, 123456.789, -2.5, 5e-324, f64::MAX] {
            let s = Num(v).to_string();
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
        }
    }
}
