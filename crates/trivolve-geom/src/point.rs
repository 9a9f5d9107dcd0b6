//! Points and validated point sets.
//!
//! A [`PointSet`] is the immutable input of every triangulation: at least three
//! distinct, finite, not-all-collinear points, shared cheaply (`Arc`) by every
//! individual of a job. Construction is the one place where input is judged;
//! everything downstream may assume the invariants hold.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

/// A point of the plane.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Horizontal coordinate, in the input's units.
    pub x: f64,
    /// Vertical coordinate, in the input's units.
    pub y: f64,
}

impl Point {
    /// The point `(x, y)` (not validated: [`PointSet::new`] checks finiteness).
    pub const fn new(x: f64, y: f64) -> Self {
        Point { x, y }
    }

    /// Euclidean distance to `other`, without intermediate overflow.
    pub fn distance(self, other: Point) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }
}

impl From<[f64; 2]> for Point {
    fn from([x, y]: [f64; 2]) -> Self {
        Point { x, y }
    }
}

impl From<Point> for [f64; 2] {
    fn from(p: Point) -> Self {
        [p.x, p.y]
    }
}

/// What to do with points that occur more than once.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum DuplicatePolicy {
    /// Keep the first occurrence, drop the others, and report them.
    #[default]
    Merge,
    /// Refuse the whole set.
    Refuse,
}

/// One dropped duplicate: input index `dropped` had the same coordinates as
/// input index `kept`, which stays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Duplicate {
    /// The input index of the first occurrence, which stays.
    pub kept: usize,
    /// The input index of the repeat, which is dropped.
    pub dropped: usize,
}

/// Why a list of points is not a triangulable point set. Indices are positions
/// in the input list as given, before duplicates were merged.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PointSetError {
    /// A coordinate is NaN or infinite.
    #[error("point {index} has a coordinate that is not a finite number ({x}, {y})")]
    NotFinite {
        /// The point's input index.
        index: usize,
        /// Its `x` as given.
        x: f64,
        /// Its `y` as given.
        y: f64,
    },
    /// Fewer than three distinct points remain after merging duplicates.
    #[error("a triangulation needs at least 3 distinct points, found {found}")]
    TooFewPoints {
        /// How many distinct points there are.
        found: usize,
    },
    /// Every point lies on one line (exact orientation test): no triangle exists.
    #[error("all {count} points lie on one line; there is no triangle")]
    AllCollinear {
        /// How many distinct points there are.
        count: usize,
    },
    /// Two points coincide and the policy is [`DuplicatePolicy::Refuse`].
    #[error("point {dropped} duplicates point {kept} (duplicates are refused)")]
    DuplicateRefused {
        /// The input index of the first occurrence.
        kept: usize,
        /// The input index of its repeat.
        dropped: usize,
    },
    /// A height (`z`) is NaN or infinite.
    #[error("height {index} is not a finite number ({z})")]
    HeightNotFinite {
        /// The height's index (a point index or an input index, as the caller gave them).
        index: usize,
        /// The height as given.
        z: f64,
    },
    /// The number of heights is not the number of points.
    #[error("{found} heights given for {points} points")]
    HeightCount {
        /// How many heights were given.
        found: usize,
        /// How many were expected.
        points: usize,
    },
    /// A point's magnitude is so small next to the set's largest coordinate that the exact
    /// predicates would underflow on it.
    #[error(
        "point {index} is too close to zero relative to the extent of the set \
         (the largest coordinate magnitude exceeds it by far more than 2^110): \
         the geometric predicates could not decide exactly"
    )]
    DynamicRange {
        /// The point's input index.
        index: usize,
    },
}

/// A validated point set: at least 3 distinct finite points, not all collinear.
///
/// Cloning is cheap (the coordinates are shared).
///
/// ```
/// use trivolve_geom::{Point, PointSet};
/// let pts = vec![Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(0.0, 1.0), Point::new(1.0, 0.0)];
/// let set = PointSet::new(pts).unwrap();
/// assert_eq!(set.points.len(), 3);
/// assert_eq!(set.duplicates[0].dropped, 3);
/// ```
#[derive(Clone, Debug)]
pub struct PointSet {
    points: Arc<[Point]>,
    /// A power of two that brings the coordinates into a range where the exact
    /// predicates can neither overflow nor underflow; 1 for ordinary data.
    /// Multiplying by a power of two is exact, so predicate signs are unchanged.
    pred_scale: f64,
    /// Optional heights (`z`), one per point, for terrains: the geometry is
    /// planar and never reads them; criteria and renderers may.
    heights: Option<Arc<[f64]>>,
    /// Optional check points of a terrain (`x y z` samples besides the
    /// vertices), for the interpolation-error criteria.
    pub(crate) check_points: Option<Arc<crate::CheckPoints>>,
}

/// The result of building a [`PointSet`] with duplicates merged.
#[derive(Clone, Debug)]
pub struct Deduplicated {
    /// The validated points, duplicates removed.
    pub points: PointSet,
    /// Dropped duplicates, in input order of the dropped point.
    pub duplicates: Vec<Duplicate>,
    /// For every input index, its index in `points`.
    pub index_map: Vec<u32>,
}

const SAFE_EXP: i32 = 60;
/// After scaling, no nonzero coordinate may be smaller than 2^MIN_EXP: then
/// every product the in-circle expansion forms stays in the normal range.
const MIN_EXP: i32 = -170;

impl PointSet {
    /// Validates `points`, merging exact duplicates (first occurrence kept).
    #[allow(clippy::new_ret_no_self)]
    pub fn new(points: Vec<Point>) -> Result<Deduplicated, PointSetError> {
        Self::with_policy(points, DuplicatePolicy::Merge)
    }

    /// Validates `points` with the given duplicate policy.
    pub fn with_policy(mut points: Vec<Point>, policy: DuplicatePolicy) -> Result<Deduplicated, PointSetError> {
        for (index, p) in points.iter_mut().enumerate() {
            if !p.x.is_finite() || !p.y.is_finite() {
                return Err(PointSetError::NotFinite { index, x: p.x, y: p.y });
            }
            // -0.0 and 0.0 are the same point.
            p.x += 0.0;
            p.y += 0.0;
        }
        if points.len() > u32::MAX as usize / 4 {
            return Err(PointSetError::TooFewPoints { found: 0 });
        }
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        order.sort_unstable_by(|&a, &b| {
            let (pa, pb) = (points[a as usize], points[b as usize]);
            pa.x.total_cmp(&pb.x).then(pa.y.total_cmp(&pb.y)).then(a.cmp(&b))
        });
        let mut first_of = vec![u32::MAX; points.len()];
        let mut duplicates = Vec::new();
        for w in 0..order.len() {
            let i = order[w] as usize;
            if w > 0 {
                let prev = order[w - 1] as usize;
                if points[prev] == points[i] {
                    let kept = if first_of[prev] == u32::MAX { prev } else { first_of[prev] as usize };
                    first_of[i] = kept as u32;
                    duplicates.push(Duplicate { kept, dropped: i });
                }
            }
        }
        duplicates.sort_unstable_by_key(|d| d.dropped);
        if let (DuplicatePolicy::Refuse, Some(d)) = (policy, duplicates.first()) {
            // The first duplicate in input order, as a reader of the file would find it.
            return Err(PointSetError::DuplicateRefused { kept: d.kept, dropped: d.dropped });
        }
        let mut index_map = vec![0u32; points.len()];
        let mut kept_points = Vec::with_capacity(points.len() - duplicates.len());
        for (i, p) in points.iter().enumerate() {
            if first_of[i] == u32::MAX {
                index_map[i] = kept_points.len() as u32;
                kept_points.push(*p);
            }
        }
        for d in &duplicates {
            index_map[d.dropped] = index_map[d.kept];
        }
        if kept_points.len() < 3 {
            return Err(PointSetError::TooFewPoints { found: kept_points.len() });
        }
        let pred_scale = predicate_scale(&kept_points, &index_map_inverse(&index_map, kept_points.len()))?;
        let set = PointSet { points: kept_points.into(), pred_scale, heights: None, check_points: None };
        if set.all_collinear() {
            return Err(PointSetError::AllCollinear { count: set.len() });
        }
        Ok(Deduplicated { points: set, duplicates, index_map })
    }

    /// Number of (distinct) points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false: a point set has at least three points.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The coordinates, in their original units.
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// Point `i` in original units.
    #[inline]
    pub fn point(&self, i: u32) -> Point {
        self.points[i as usize]
    }

    /// The heights (`z`) of the points, when the input gave them.
    pub fn heights(&self) -> Option<&[f64]> {
        self.heights.as_deref()
    }

    /// The same points with heights `z[i]` for point `i` (one per point, all
    /// finite), replacing any heights it had. The coordinates stay shared.
    pub fn with_heights(&self, z: Vec<f64>) -> Result<PointSet, PointSetError> {
        if z.len() != self.len() {
            return Err(PointSetError::HeightCount { found: z.len(), points: self.len() });
        }
        if let Some(index) = z.iter().position(|h| !h.is_finite()) {
            return Err(PointSetError::HeightNotFinite { index, z: z[index] });
        }
        Ok(PointSet { heights: Some(z.into()), ..self.clone() })
    }

    /// A set of the same extent (so the same predicate scale) from new parts:
    /// the points of `self` in another order ([`crate::Renumbering`]).
    pub(crate) fn with_parts(
        &self,
        points: Arc<[Point]>,
        heights: Option<Arc<[f64]>>,
        check_points: Option<Arc<crate::CheckPoints>>,
    ) -> PointSet {
        debug_assert_eq!(points.len(), self.len());
        PointSet { points, pred_scale: self.pred_scale, heights, check_points }
    }

    /// An arbitrary point as the predicates see it (same exact scaling as
    /// the set's own points), for tests against points outside the set.
    #[inline]
    pub(crate) fn pred_of(&self, p: Point) -> robust::Coord<f64> {
        robust::Coord { x: p.x * self.pred_scale, y: p.y * self.pred_scale }
    }

    /// Whether two sets share the same coordinate storage.
    pub fn ptr_eq(&self, other: &PointSet) -> bool {
        Arc::ptr_eq(&self.points, &other.points)
    }

    /// Point `i` as the predicates see it (scaled by an exact power of two).
    #[inline]
    pub(crate) fn pred(&self, i: u32) -> robust::Coord<f64> {
        let p = self.points[i as usize];
        robust::Coord { x: p.x * self.pred_scale, y: p.y * self.pred_scale }
    }

    /// Exact orientation of `(a, b, c)`: positive when counter-clockwise,
    /// negative when clockwise, zero when collinear.
    #[inline]
    pub fn orient(&self, a: u32, b: u32, c: u32) -> f64 {
        robust::orient2d(self.pred(a), self.pred(b), self.pred(c))
    }

    /// Whether point `p` lies on the closed segment `ab`: exactly collinear
    /// (`orient`), and within the segment's bounding box (comparisons of the
    /// input coordinates, exact too).
    pub fn on_segment(&self, a: u32, b: u32, p: u32) -> bool {
        let (pa, pb, pp) = (self.point(a), self.point(b), self.point(p));
        self.orient(a, b, p) == 0.0
            && pp.x >= pa.x.min(pb.x)
            && pp.x <= pa.x.max(pb.x)
            && pp.y >= pa.y.min(pb.y)
            && pp.y <= pa.y.max(pb.y)
    }

    /// Exact in-circle test: positive when `d` lies strictly inside the circle
    /// through the counter-clockwise triangle `(a, b, c)`, zero when co-circular.
    #[inline]
    pub fn incircle(&self, a: u32, b: u32, c: u32, d: u32) -> f64 {
        robust::incircle(self.pred(a), self.pred(b), self.pred(c), self.pred(d))
    }

    /// Whether the closed segments `ab` and `cd` cross at a point interior to
    /// both (sharing an endpoint or touching at an endpoint does not count as
    /// crossing when the segments are otherwise disjoint; collinear overlap does).
    pub fn segments_cross(&self, a: u32, b: u32, c: u32, d: u32) -> bool {
        crate::predicates::segments_cross(self.pred(a), self.pred(b), self.pred(c), self.pred(d))
    }

    /// Exact counter-clockwise angular order of the directions from point `o`
    /// to points `a` and `b`, starting at the +x axis.
    #[inline]
    pub fn angle_cmp(&self, o: u32, a: u32, b: u32) -> std::cmp::Ordering {
        crate::predicates::angle_cmp(self.pred(o), self.pred(a), self.pred(b))
    }

    /// Exact side of point `i` relative to the directed line through `l0` and
    /// `l1` (arbitrary points, not members of the set): positive when `i` lies
    /// to the left, zero on the line.
    #[inline]
    pub fn side_of_line(&self, l0: Point, l1: Point, i: u32) -> f64 {
        let s = self.pred_scale;
        robust::orient2d(
            robust::Coord { x: l0.x * s, y: l0.y * s },
            robust::Coord { x: l1.x * s, y: l1.y * s },
            self.pred(i),
        )
    }

    fn all_collinear(&self) -> bool {
        // Points are distinct, so 0 and 1 define a line.
        (2..self.len() as u32).all(|c| self.orient(0, 1, c) == 0.0)
    }
}

impl Deduplicated {
    /// The point set with heights given per *input* point (`z[i]` for input
    /// index `i`): a merged duplicate keeps the height of its first occurrence.
    pub fn with_input_heights(&self, z: &[f64]) -> Result<PointSet, PointSetError> {
        if z.len() != self.index_map.len() {
            return Err(PointSetError::HeightCount { found: z.len(), points: self.index_map.len() });
        }
        if let Some(index) = z.iter().position(|h| !h.is_finite()) {
            return Err(PointSetError::HeightNotFinite { index, z: z[index] });
        }
        let mut kept = vec![f64::NAN; self.points.len()];
        let mut set = vec![false; self.points.len()];
        for (i, &k) in self.index_map.iter().enumerate() {
            if !set[k as usize] {
                set[k as usize] = true;
                kept[k as usize] = z[i];
            }
        }
        self.points.with_heights(kept)
    }
}

/// For error messages: from a kept index back to the first input index.
fn index_map_inverse(index_map: &[u32], kept: usize) -> Vec<usize> {
    let mut inv = vec![usize::MAX; kept];
    for (input, &k) in index_map.iter().enumerate() {
        if inv[k as usize] == usize::MAX {
            inv[k as usize] = input;
        }
    }
    inv
}

fn predicate_scale(points: &[Point], input_index: &[usize]) -> Result<f64, PointSetError> {
    let max = points.iter().map(|p| p.x.abs().max(p.y.abs())).fold(0.0f64, f64::max);
    if max == 0.0 {
        return Ok(1.0);
    }
    let exp = exponent(max);
    // Clamped so that the factor itself stays a finite power of two: a set
    // whose largest coordinate is subnormal scales up to about 2^-74, still exact.
    let scale_exp = if (-SAFE_EXP..=SAFE_EXP).contains(&exp) { 0 } else { (-exp).clamp(-1000, 1000) };
    let scale = pow2(scale_exp);
    for (i, p) in points.iter().enumerate() {
        for c in [p.x, p.y] {
            if c != 0.0 && exponent(c.abs()) + scale_exp < MIN_EXP {
                return Err(PointSetError::DynamicRange { index: input_index[i] });
            }
        }
    }
    Ok(scale)
}

/// The binary exponent `e` with `2^e <= v < 2^(e+1)` for finite positive `v`.
fn exponent(v: f64) -> i32 {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    if biased == 0 {
        // Subnormal: 2^-1074 * mantissa.
        -1074 + (63 - (bits & ((1u64 << 52) - 1)).leading_zeros() as i32)
    } else {
        biased - 1023
    }
}

fn pow2(e: i32) -> f64 {
    // Built in two steps so that exponents beyond the normal range stay exact.
    let half = e / 2;
    f64::from_bits(((half + 1023) as u64) << 52) * f64::from_bits((((e - half) + 1023) as u64) << 52)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(v: &[(f64, f64)]) -> Vec<Point> {
        v.iter().map(|&(x, y)| Point::new(x, y)).collect()
    }

    #[test]
    fn duplicates_are_merged_and_named() {
        let d = PointSet::new(pts(&[(0., 0.), (1., 0.), (0., 0.), (0., 1.), (-0.0, 0.)])).unwrap();
        assert_eq!(d.points.len(), 3);
        assert_eq!(d.duplicates, vec![Duplicate { kept: 0, dropped: 2 }, Duplicate { kept: 0, dropped: 4 }]);
        assert_eq!(d.index_map, vec![0, 1, 0, 2, 0]);
    }

    #[test]
    fn duplicates_refused_when_strict() {
        let e =
            PointSet::with_policy(pts(&[(0., 0.), (1., 0.), (0., 1.), (1., 0.)]), DuplicatePolicy::Refuse).unwrap_err();
        assert_eq!(e, PointSetError::DuplicateRefused { kept: 1, dropped: 3 });
    }

    #[test]
    fn bad_sets_are_refused_with_the_reason() {
        assert!(matches!(
            PointSet::new(pts(&[(0., 0.), (1., f64::NAN), (0., 1.)])),
            Err(PointSetError::NotFinite { index: 1, .. })
        ));
        assert!(matches!(
            PointSet::new(pts(&[(0., 0.), (1., f64::INFINITY), (0., 1.)])),
            Err(PointSetError::NotFinite { index: 1, .. })
        ));
        assert!(matches!(
            PointSet::new(pts(&[(0., 0.), (1., 1.), (0., 0.)])),
            Err(PointSetError::TooFewPoints { found: 2 })
        ));
        assert!(matches!(
            PointSet::new(pts(&[(0., 0.), (1., 1.), (2., 2.), (3., 3.)])),
            Err(PointSetError::AllCollinear { count: 4 })
        ));
        assert!(matches!(
            PointSet::new(pts(&[(0., 0.), (1., 0.), (0., 1.), (1e-60, 0.)])),
            Err(PointSetError::DynamicRange { index: 3 })
        ));
    }

    #[test]
    fn extreme_scales_keep_exact_orientation() {
        for s in [1e-200, 1e-100, 1.0, 1e100, 1e200] {
            let set = PointSet::new(pts(&[(0., 0.), (s, 0.), (0., s), (s * 0.5, s * 0.5)])).unwrap().points;
            assert!(set.orient(0, 1, 2) > 0.0, "scale {s}");
            assert_eq!(set.orient(1, 2, 3), 0.0, "scale {s}");
        }
    }

    #[test]
    fn subnormal_and_huge_sets_are_decided_exactly() {
        let tiny = 5e-324;
        let set = PointSet::new(pts(&[(0., 0.), (tiny, 0.), (0., tiny), (2. * tiny, 2. * tiny)])).unwrap().points;
        assert!(set.orient(0, 1, 2) > 0.0);
        assert!(set.orient(1, 2, 3) < 0.0);
        let huge = f64::MAX / 4.0;
        let set = PointSet::new(pts(&[(0., 0.), (huge, 0.), (0., huge), (huge / 2.0, huge / 2.0)])).unwrap().points;
        assert_eq!(set.orient(1, 2, 3), 0.0);
    }

    #[test]
    fn strict_mode_names_the_first_duplicate_in_input_order() {
        let e = PointSet::with_policy(
            pts(&[(5., 5.), (0., 0.), (1., 0.), (0., 1.), (5., 5.), (0., 0.)]),
            DuplicatePolicy::Refuse,
        )
        .unwrap_err();
        assert_eq!(e, PointSetError::DuplicateRefused { kept: 0, dropped: 4 });
    }

    #[test]
    fn pow2_and_exponent_agree() {
        for e in [-1074, -1030, -1022, -500, -1, 0, 1, 500, 1023] {
            assert_eq!(exponent(pow2(e)), e);
        }
    }
}
