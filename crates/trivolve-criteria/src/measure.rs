//! Measures of one triangle and one edge: the floats every criterion is made of.
//!
//! This module is the only place where lengths, angles, radii, heights, aspect
//! ratios and eccentricities are computed, so the full evaluation and the
//! incremental one see bit-identical values for the same triangle or edge.
//! Two rules make that hold:
//!
//! - a triangle's measures are a function of its vertex *set*: the vertices are
//!   rotated so that the smallest index comes first before anything is computed
//!   (see [`canonical`]), so the slot and rotation a triangle happens to be
//!   stored in never changes a value;
//! - an edge's measures are symmetric in its endpoints (`(p - q)^2` and
//!   `(q - p)^2` are the same float, `p + q` and `q + p` too, and a direction
//!   is folded into [0, 180) by exact negation).
//!
//! It must never produce NaN or infinity: every measure is clamped to
//! `[0, MEASURE_CAP]`, and a triangle whose floating-point area rounds to zero
//! or below (a sliver that the exact predicates still call counter-clockwise)
//! is given the smallest positive area, so it gets large finite radii and
//! aspect ratios and angles near 0 and 180 degrees.
//!
//! Coordinates so small or so large that squared lengths would underflow or
//! overflow are handled by scaling the triangle by a power of two (exact) and
//! scaling the length-like results back.

use trivolve_geom::Point;

/// Every measure, and so every criterion value of a single item, lies in
/// `[0, MEASURE_CAP]`. Sums of up to 10^18 capped items stay finite.
pub const MEASURE_CAP: f64 = 1e290;

/// The area (times two) a triangle is given when its floating-point area
/// rounds to zero or below.
const MIN_CROSS: f64 = f64::MIN_POSITIVE;

/// Squared lengths outside this range take the scaled slow path.
const L2_LOW: f64 = 1.0e-140;
const L2_HIGH: f64 = 1.0e140;

/// `atan(k / 16)` in degrees, `k = 0..=16`.
const ATAN_DEG: [f64; 17] = [
    0.0,
    3.576334374997351,
    7.125016348901798,
    10.619655276155134,
    14.036243467926479,
    17.35402463626132,
    20.556045219583467,
    23.629377730656817,
    26.56505117707799,
    29.357753542791276,
    32.005383208083494,
    34.5085229876684,
    36.86989764584402,
    39.0938588862295,
    41.18592516570965,
    43.15238973400541,
    45.0,
];

const RAD_TO_DEG: f64 = 180.0 / std::f64::consts::PI;

/// `min` and `max` as single instructions (`minsd` / `maxsd`): the standard
/// library's versions handle NaN at the cost of several more. Where an
/// operand could be NaN the caller says what it gets.
#[inline(always)]
pub(crate) fn fmin(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

#[inline(always)]
pub(crate) fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Clamps into `[0, MEASURE_CAP]`; -0.0 and NaN become +0.0.
#[inline(always)]
fn cap(x: f64) -> f64 {
    fmin(fmax(x, 0.0), MEASURE_CAP)
}

/// `|atan2(y, x)|` in degrees, in [0, 180] (meant for the upper half-plane
/// `y >= 0`; a negative `y` is folded onto it). 0 for `(0, 0)` and for NaN.
/// Within 4 ulp of the C library's `atan2` (tested), and much cheaper: two
/// divisions, a 17-entry table (`atan(k/16)`) and a degree-11 odd Taylor
/// polynomial on `|t| <= 1/32` (truncation error below 2^-60 relative), with no
/// data-dependent branch on the finite path.
#[inline]
pub fn atan2_deg(y: f64, x: f64) -> f64 {
    let ax = x.abs();
    let mx = fmax(y, ax);
    if !(mx > 0.0 && mx < f64::INFINITY && y >= 0.0) {
        return atan2_deg_special(y, x);
    }
    atan2_deg_finite(y, x)
}

/// 2^52: adding it to a value in [0, 2^51] rounds that value to an integer
/// held in the low mantissa bits.
const ROUND: f64 = 4503599627370496.0;

/// Reflections by octant (`y > |x|`, `x < 0`): `result = BASE + SIGN * a`.
const OCTANT_BASE: [f64; 4] = [0.0, 90.0, 180.0, 90.0];
const OCTANT_SIGN: [f64; 4] = [1.0, -1.0, -1.0, 1.0];

/// [`atan2_deg`] for finite `y >= 0`, `x`, not both 0: no special cases, no
/// data-dependent branches.
#[inline(always)]
pub(crate) fn atan2_deg_finite(y: f64, x: f64) -> f64 {
    let ax = x.abs();
    let mn = fmin(y, ax);
    let mx = fmax(y, ax);
    let r = mn / mx; // [0, 1]
                     // k = round(16 r) and c = k / 16 without float-int conversions.
    let kf = r * 16.0 + ROUND;
    let k = (kf.to_bits() & 31) as usize;
    let c = (kf - ROUND) * (1.0 / 16.0);
    // atan(r) = atan(c) + atan(t), t = (r - c) / (1 + r c), |t| <= 1/32.
    let t = (mn - c * mx) / (mx + c * mn);
    let t2 = t * t;
    let poly = t2 * (-1.0 / 3.0 + t2 * (1.0 / 5.0 + t2 * (-1.0 / 7.0 + t2 * (1.0 / 9.0 + t2 * (-1.0 / 11.0)))));
    let a = ATAN_DEG[k.min(16)] + RAD_TO_DEG * (t + t * poly);
    let o = usize::from(y > ax) | (usize::from(x < 0.0) << 1);
    OCTANT_BASE[o] + OCTANT_SIGN[o] * a
}

/// [`atan2_deg_finite`] of `(y, x[0])` and `(y, x[1])`, written lane by lane
/// so that the two evaluations share packed instructions.
#[inline(always)]
pub(crate) fn atan2_deg_finite2(y: f64, x: [f64; 2]) -> [f64; 2] {
    let ax = [x[0].abs(), x[1].abs()];
    let mn = [fmin(y, ax[0]), fmin(y, ax[1])];
    let mx = [fmax(y, ax[0]), fmax(y, ax[1])];
    let r = [mn[0] / mx[0], mn[1] / mx[1]];
    let kf = [r[0] * 16.0 + ROUND, r[1] * 16.0 + ROUND];
    let k = [(kf[0].to_bits() & 31) as usize, (kf[1].to_bits() & 31) as usize];
    let c = [(kf[0] - ROUND) * (1.0 / 16.0), (kf[1] - ROUND) * (1.0 / 16.0)];
    let num = [mn[0] - c[0] * mx[0], mn[1] - c[1] * mx[1]];
    let den = [mx[0] + c[0] * mn[0], mx[1] + c[1] * mn[1]];
    let t = [num[0] / den[0], num[1] / den[1]];
    let t2 = [t[0] * t[0], t[1] * t[1]];
    let p = |t2: f64| t2 * (-1.0 / 3.0 + t2 * (1.0 / 5.0 + t2 * (-1.0 / 7.0 + t2 * (1.0 / 9.0 + t2 * (-1.0 / 11.0)))));
    let poly = [p(t2[0]), p(t2[1])];
    let a = [
        ATAN_DEG[k[0].min(16)] + RAD_TO_DEG * (t[0] + t[0] * poly[0]),
        ATAN_DEG[k[1].min(16)] + RAD_TO_DEG * (t[1] + t[1] * poly[1]),
    ];
    let o = [
        usize::from(y > ax[0]) | (usize::from(x[0] < 0.0) << 1),
        usize::from(y > ax[1]) | (usize::from(x[1] < 0.0) << 1),
    ];
    [OCTANT_BASE[o[0]] + OCTANT_SIGN[o[0]] * a[0], OCTANT_BASE[o[1]] + OCTANT_SIGN[o[1]] * a[1]]
}

/// `atan2_deg` where the larger of `|x|`, `y` is 0, infinite or NaN.
#[cold]
fn atan2_deg_special(y: f64, x: f64) -> f64 {
    let ax = x.abs();
    if y.is_nan() || x.is_nan() || (y == 0.0 && ax == 0.0) {
        return 0.0;
    }
    if y < 0.0 {
        // The lower half-plane folds onto the upper one: |atan2(y, x)|.
        return atan2_deg(-y, x);
    }
    // y >= 0 and at least one of y, |x| is infinite.
    let a = if y == f64::INFINITY && ax == f64::INFINITY { 45.0 } else { 0.0 };
    let a = if y > ax || (y == f64::INFINITY && ax < f64::INFINITY) { 90.0 - a } else { a };
    if x < 0.0 {
        180.0 - a
    } else {
        a
    }
}

/// The upward normal of a counter-clockwise triangle `p` lifted to heights
/// `z` (`z[i]` the height of `p[i]`): `(p1 - p0) x (p2 - p0)`, not normalized
/// (its length is twice the triangle's surface area; its `z` component is
/// twice the planar area, positive). Callers pass canonical corners so that a
/// triangle's normal is the same bits however it was stored.
#[inline]
pub fn surface_normal(p: &[Point; 3], z: [f64; 3]) -> [f64; 3] {
    let u = [p[1].x - p[0].x, p[1].y - p[0].y, z[1] - z[0]];
    let v = [p[2].x - p[0].x, p[2].y - p[0].y, z[2] - z[0]];
    [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
}

/// The angle in degrees, in `[0, 180]`, between two (unnormalized) normals:
/// `atan2(|n x m|, n . m)`, well conditioned for small angles, and the same
/// bits for `(n, m)` and `(m, n)` (what lets an edge be measured from either
/// side). 0 when a normal is zero or not finite.
#[inline]
pub fn normal_angle_deg(n: [f64; 3], m: [f64; 3]) -> f64 {
    let c = [n[1] * m[2] - n[2] * m[1], n[2] * m[0] - n[0] * m[2], n[0] * m[1] - n[1] * m[0]];
    let sin = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    let cos = n[0] * m[0] + n[1] * m[1] + n[2] * m[2];
    cap(atan2_deg(sin, cos))
}

/// The squared jump of the normal derivative across an edge between two
/// triangles of (upward, unnormalized) normals `n` and `m`: `|g_n - g_m|^2`
/// with `g = (-n_x / n_z, -n_y / n_z)` a triangle's gradient. The two planes
/// agree along the edge, so the jump of the gradient is normal to the edge
/// and its length is the jump of the normal derivative. Symmetric in `n`,
/// `m`, in `[0, MEASURE_CAP]`.
#[inline]
pub fn normal_jump2(n: [f64; 3], m: [f64; 3]) -> f64 {
    let (gx, gy) = (m[0] / m[2] - n[0] / n[2], m[1] / m[2] - n[1] / n[2]);
    cap(gx * gx + gy * gy)
}

/// The surface area of a triangle from its [`surface_normal`], in `[0, MEASURE_CAP]`.
#[inline]
pub fn surface_area(normal: [f64; 3]) -> f64 {
    let [a, b, c] = normal;
    cap(0.5 * (a * a + b * b + c * c).sqrt())
}

/// The error at check point `q` of height `zq` of the linear interpolation
/// over triangle `p` with heights `z`: the interpolated height minus `zq`,
/// from barycentric coordinates relative to `p[0]` (callers pass canonical
/// corners, so the value does not depend on how the triangle is stored).
/// Finite: a sliver whose floating-point area is not positive interpolates
/// `p[0]`'s height, and an error beyond `MEASURE_CAP` is clamped to it.
#[inline]
pub fn interpolation_error(p: &[Point; 3], z: [f64; 3], q: Point, zq: f64) -> f64 {
    let (ux, uy) = (p[1].x - p[0].x, p[1].y - p[0].y);
    let (vx, vy) = (p[2].x - p[0].x, p[2].y - p[0].y);
    let (wx, wy) = (q.x - p[0].x, q.y - p[0].y);
    let det = ux * vy - uy * vx;
    let at = if det > 0.0 && det.is_finite() {
        let (l1, l2) = ((wx * vy - wy * vx) / det, (ux * wy - uy * wx) / det);
        z[0] + l1 * (z[1] - z[0]) + l2 * (z[2] - z[0])
    } else {
        z[0]
    };
    let e = at - zq;
    if e.is_nan() {
        MEASURE_CAP
    } else {
        e.clamp(-MEASURE_CAP, MEASURE_CAP)
    }
}

/// A check point's item for `ipe` (`e^2`) or `maxipe` (`|e|`), in `[0, MEASURE_CAP]`.
#[inline]
pub(crate) fn error_item(e: f64, squared: bool) -> f64 {
    if squared {
        cap(e * e)
    } else {
        cap(e.abs())
    }
}

/// The length of segment `pq`, symmetric in its endpoints, in `[0, MEASURE_CAP]`.
#[inline]
pub fn length(p: Point, q: Point) -> f64 {
    let (dx, dy) = (q.x - p.x, q.y - p.y);
    let l2 = dx * dx + dy * dy;
    if (L2_LOW..=L2_HIGH).contains(&l2) {
        l2.sqrt()
    } else {
        length_scaled(p, q)
    }
}

#[cold]
fn length_scaled(p: Point, q: Point) -> f64 {
    let s = scale_for(p.x.abs().max(p.y.abs()).max(q.x.abs()).max(q.y.abs()));
    let (p, q) = (scaled(p, s), scaled(q, s));
    let (dx, dy) = (q.x - p.x, q.y - p.y);
    cap((dx * dx + dy * dy).sqrt() / s)
}

/// The midpoint of `pq`, as computed: `0.5 * (p + q)` coordinate-wise
/// (the same float for `qp`).
#[inline]
pub fn midpoint(p: Point, q: Point) -> Point {
    Point::new(0.5 * (p.x + q.x), 0.5 * (p.y + q.y))
}

/// The direction of the line through `p` and `q` in degrees, in [0, 180):
/// the angle of `q - p` or `p - q` (whichever points into the upper half-plane)
/// to the +x axis. Symmetric in its endpoints.
#[inline]
pub fn direction_deg(p: Point, q: Point) -> f64 {
    let (mut dx, mut dy) = (q.x - p.x, q.y - p.y);
    if dy < 0.0 || (dy == 0.0 && dx < 0.0) {
        dx = -dx;
        dy = -dy;
    }
    let a = atan2_deg(dy, dx);
    // A direction just below 180 that rounds to 180 is the +x direction.
    if a >= 180.0 {
        0.0
    } else {
        a
    }
}

/// The centroid of a triangle given in canonical order (see [`canonical`]),
/// as computed: `(a + b + c) / 3` summed in that order.
#[inline]
pub fn centroid(p: &[Point; 3]) -> Point {
    Point::new((p[0].x + p[1].x + p[2].x) / 3.0, (p[0].y + p[1].y + p[2].y) / 3.0)
}

/// Rotates a counter-clockwise triangle (and its adjacency row) so that its
/// lowest point (smallest `x`, then smallest `y`) comes first. Orientation is
/// kept. Canonical corner `k` is stored corner `(k + rotation(pts, v)) % 3`.
///
/// The rule reads coordinates, never vertex numbers: a triangle's measures
/// (and so every criterion's value) are the same bits however its vertices
/// are numbered, which a run that renumbers its points
/// (`trivolve_geom::Renumbering`) relies on to report the cost of the mesh
/// it gives back.
#[inline(always)]
pub fn canonical(pts: &[Point], v: [u32; 3], a: [u32; 3]) -> ([u32; 3], [u32; 3]) {
    let r = rotation(pts, v);
    let at = |k: usize| ROT[r][k];
    ([v[at(0)], v[at(1)], v[at(2)]], [a[at(0)], a[at(1)], a[at(2)]])
}

const ROT: [[usize; 3]; 3] = [[0, 1, 2], [1, 2, 0], [2, 0, 1]];

/// The stored corner that holds the lowest point (smallest `x`, then
/// smallest `y`; the points of a set are distinct, so exactly one).
/// Branch-free: which corner it is has no pattern.
#[inline(always)]
pub fn rotation(pts: &[Point], v: [u32; 3]) -> usize {
    lowest_corner(&v.map(|i| pts[i as usize]))
}

/// Whether `p` comes before `q` in the order of the canonical rotation
/// (smaller `x`, then smaller `y`). Branch-free.
#[inline(always)]
pub(crate) fn lower(p: Point, q: Point) -> bool {
    (p.x < q.x) | ((p.x == q.x) & (p.y < q.y))
}

/// The corner of `p` that holds its lowest point (see [`rotation`]).
#[inline(always)]
pub fn lowest_corner(p: &[Point; 3]) -> usize {
    let below = |i: usize, j: usize| lower(p[i], p[j]);
    // A tournament: two comparisons, selects rather than branches.
    let low = if below(1, 0) { 1 } else { 0 };
    if below(2, low) {
        2
    } else {
        low
    }
}

/// Corner `k` of the canonical rotation `r` (see [`canonical`]) is stored corner `ROT[r][k]`.
#[inline(always)]
pub(crate) fn rotated<T: Copy>(x: [T; 3], r: usize) -> [T; 3] {
    [x[ROT[r][0]], x[ROT[r][1]], x[ROT[r][2]]]
}

/// Which triangle measures a pass needs (the rest are left at 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Needs {
    pub lengths: bool,
    pub angles: bool,
    pub radius: bool,
    pub height: bool,
    pub aspect: bool,
    pub eccentricity: bool,
}

impl Needs {
    pub const ALL: Needs =
        Needs { lengths: true, angles: true, radius: true, height: true, aspect: true, eccentricity: true };

    pub fn union(self, o: Needs) -> Needs {
        Needs {
            lengths: self.lengths || o.lengths,
            angles: self.angles || o.angles,
            radius: self.radius || o.radius,
            height: self.height || o.height,
            aspect: self.aspect || o.aspect,
            eccentricity: self.eccentricity || o.eccentricity,
        }
    }
}

/// Every measure of one triangle. Angles are in degrees; lengths, radius,
/// height and eccentricity in the units of the coordinates; the aspect ratio
/// is dimensionless.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TriangleMeasures {
    /// Lengths of the sides opposite corners 0, 1, 2.
    pub sides: [f64; 3],
    /// The smallest interior angle (opposite the shortest side).
    pub min_angle: f64,
    /// The largest interior angle (opposite the longest side).
    pub max_angle: f64,
    /// Radius of the circumscribed circle, `abc / (4 area)`.
    pub circumradius: f64,
    /// The smallest altitude: `2 area / longest side`.
    pub min_height: f64,
    /// Longest side over the altitude onto it: `longest^2 / (2 area)`.
    pub aspect: f64,
    /// Distance from the circumcentre to the closed triangle: 0 when the
    /// circumcentre lies in the triangle (no angle above 90 degrees), else the
    /// distance to the midpoint of the longest side, `-R cos(max angle)`.
    pub eccentricity: f64,
}

impl TriangleMeasures {
    /// The triangle measures as an array: min angle, max angle, circumradius,
    /// min height, aspect, eccentricity.
    #[inline(always)]
    pub(crate) fn by_slot(&self) -> [f64; 6] {
        [self.min_angle, self.max_angle, self.circumradius, self.min_height, self.aspect, self.eccentricity]
    }

    /// The measures of triangle `(a, b, c)`, which should be counter-clockwise
    /// (its area is taken as the signed cross product, floored at the smallest
    /// positive float). Never NaN, never infinite.
    ///
    /// ```
    /// use trivolve_criteria::TriangleMeasures;
    /// use trivolve_geom::Point;
    /// let m = TriangleMeasures::of(Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(0.0, 1.0));
    /// assert_eq!(m.max_angle, 90.0);
    /// assert!((m.min_angle - 45.0).abs() < 1e-12);
    /// assert!((m.circumradius - 0.5f64.sqrt()).abs() < 1e-15);
    /// assert_eq!(m.eccentricity, 0.0);
    /// ```
    pub fn of(a: Point, b: Point, c: Point) -> TriangleMeasures {
        triangle(&[a, b, c], Needs::ALL)
    }
}

#[inline]
fn scaled(p: Point, s: f64) -> Point {
    Point::new(p.x * s, p.y * s)
}

/// A power of two that brings `m` (a positive magnitude) near 1.
fn scale_for(m: f64) -> f64 {
    if m.is_nan() || m <= 0.0 || !m.is_finite() {
        return 1.0;
    }
    let e = m.log2().floor() as i32;
    let e = (-e).clamp(-1000, 1000);
    // 2^e in two exact steps (each factor is a normal power of two).
    let h = e / 2;
    f64::from_bits(((h + 1023) as u64) << 52) * f64::from_bits((((e - h) + 1023) as u64) << 52)
}

/// The measures of a triangle given in canonical order, computing only what
/// `needs` asks for (and the squared sides always).
#[inline(always)]
pub(crate) fn triangle(p: &[Point; 3], needs: Needs) -> TriangleMeasures {
    let [p0, p1, p2] = *p;
    // Side vectors opposite each corner: e_i runs from p_{i+1} to p_{i+2}.
    let ex = [p2.x - p1.x, p0.x - p2.x, p1.x - p0.x];
    let ey = [p2.y - p1.y, p0.y - p2.y, p1.y - p0.y];
    let l2 = [ex[0] * ex[0] + ey[0] * ey[0], ex[1] * ex[1] + ey[1] * ey[1], ex[2] * ex[2] + ey[2] * ey[2]];
    let lo = fmin(fmin(l2[0], l2[1]), l2[2]);
    let hi = fmax(fmax(l2[0], l2[1]), l2[2]);
    if !(lo >= L2_LOW && hi <= L2_HIGH) {
        return triangle_scaled(p, needs);
    }
    triangle_in_range(ex, ey, l2, hi, needs)
}

#[cold]
fn triangle_scaled(p: &[Point; 3], needs: Needs) -> TriangleMeasures {
    let m = p.iter().map(|q| q.x.abs().max(q.y.abs())).fold(0.0, f64::max);
    let s = scale_for(m);
    let [p0, p1, p2] = [scaled(p[0], s), scaled(p[1], s), scaled(p[2], s)];
    let ex = [p2.x - p1.x, p0.x - p2.x, p1.x - p0.x];
    let ey = [p2.y - p1.y, p0.y - p2.y, p1.y - p0.y];
    let l2 = [ex[0] * ex[0] + ey[0] * ey[0], ex[1] * ex[1] + ey[1] * ey[1], ex[2] * ex[2] + ey[2] * ey[2]];
    let hi = fmax(fmax(l2[0], l2[1]), l2[2]);
    let mut m = triangle_in_range(ex, ey, l2, hi, needs);
    let back = |x: f64| cap(x / s);
    m.sides = m.sides.map(back);
    m.circumradius = back(m.circumradius);
    m.min_height = back(m.min_height);
    m.eccentricity = back(m.eccentricity);
    m
}

#[inline(always)]
fn triangle_in_range(ex: [f64; 3], ey: [f64; 3], l2: [f64; 3], longest2: f64, needs: Needs) -> TriangleMeasures {
    // In range, every component is below 1e70, so the products below are finite.
    // Twice the signed area, at corner 0: (p1 - p0) x (p2 - p0) = e2 x (-e1),
    // floored for slivers whose float area rounds to zero or below.
    let cross = fmax(ex[1] * ey[2] - ey[1] * ex[2], MIN_CROSS);
    // Dot product of the two sides meeting at corner i: -(e_{i+1} . e_{i+2}).
    let dots = [-(ex[1] * ex[2] + ey[1] * ey[2]), -(ex[2] * ex[0] + ey[2] * ey[0]), -(ex[0] * ex[1] + ey[0] * ey[1])];
    // Every corner's angle is atan2(cross, dot) with the same cross > 0, which
    // decreases with dot: the smallest angle has the largest dot (it is
    // opposite the shortest side), the largest angle the smallest dot.
    let dot_of_min_angle = fmax(fmax(dots[0], dots[1]), dots[2]);
    let dot_of_max_angle = fmin(fmin(dots[0], dots[1]), dots[2]);
    let mut m = TriangleMeasures::default();
    if needs.angles {
        [m.min_angle, m.max_angle] = atan2_deg_finite2(cross, [dot_of_min_angle, dot_of_max_angle]);
    }
    if needs.lengths || needs.radius || needs.height || needs.eccentricity {
        m.sides = [l2[0].sqrt(), l2[1].sqrt(), l2[2].sqrt()];
        let longest = longest2.sqrt();
        if needs.radius {
            m.circumradius = cap(m.sides[0] * m.sides[1] * m.sides[2] / (2.0 * cross));
        }
        if needs.height {
            m.min_height = cross / longest;
        }
        if needs.eccentricity {
            // -R cos(gamma) = -c (a^2 + b^2 - c^2) / (4 area), with a^2 + b^2 - c^2 = 2 dot.
            m.eccentricity = cap(-longest * dot_of_max_angle / (2.0 * cross));
        }
    }
    if needs.aspect {
        m.aspect = cap(longest2 / cross);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    #[test]
    fn fast_atan2_agrees_with_libm_within_a_few_ulp() {
        let mut s: u64 = 0x1234_5678;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst = 0;
        for i in 0..400_000 {
            let scale = [1e-30, 1e-3, 1.0, 1e3, 1e30][i % 5];
            let y = next() * scale;
            let x = (next() - 0.5) * scale * [1.0, 1e-9, 1e9][i % 3];
            let want = y.atan2(x).to_degrees();
            let got = atan2_deg(y, x);
            let err = if want.abs() < 1e-300 { 0 } else { ulps(got, want) };
            worst = worst.max(err);
            assert!(err <= 4 || (got - want).abs() <= 4.0 * f64::EPSILON * want.abs(), "{y} {x}: {got} vs {want}");
        }
        assert!(worst <= 4, "worst {worst} ulp");
    }

    #[test]
    fn fast_atan2_hits_exact_landmarks() {
        assert_eq!(atan2_deg(1.0, 0.0), 90.0);
        assert_eq!(atan2_deg(0.0, 1.0), 0.0);
        assert_eq!(atan2_deg(0.0, -1.0), 180.0);
        assert_eq!(atan2_deg(1.0, 1.0), 45.0);
        assert_eq!(atan2_deg(1.0, -1.0), 135.0);
        assert_eq!(atan2_deg(f64::INFINITY, 1.0), 90.0);
        assert_eq!(atan2_deg(f64::NAN, 1.0), 0.0);
    }

    #[test]
    fn scale_for_brings_magnitudes_near_one() {
        for m in [1e-300, 1e-150, 1.0, 3.0, 1e150, 1e300] {
            let v = m * scale_for(m);
            assert!((0.5..=2.0).contains(&v), "{m} -> {v}");
        }
    }
}
