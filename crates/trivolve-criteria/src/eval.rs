//! Full evaluation: one pass over the triangles computing every term of an
//! objective, each triangle's geometry computed once and shared by all terms.
//!
//! Edges are visited from their triangles: a triangle owns the edges it is
//! the lower-numbered side of (and its hull edges), so every edge is counted
//! once. This module never changes a triangulation and keeps no state between
//! calls; the incremental counterpart is [`crate::incremental`].

use trivolve_geom::{delaunay, CheckPoints, Point, PointSet, Triangulation, NONE};

use crate::criterion::{Criterion, Direction, Extreme, Kind, Measure};
use crate::measure::{
    self, canonical, centroid, direction_deg, fmax, fmin, midpoint, Needs, TriangleMeasures, MEASURE_CAP,
};
use crate::objective::{Combine, Normalize, Objective, ObjectiveError, Term};
use crate::weights::{all_contain, EdgeWeight, Region};

/// How a term aggregates its items.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Agg {
    Sum,
    Min,
    Max,
}

/// A term prepared for evaluation.
#[derive(Clone, Debug)]
pub(crate) struct Compiled {
    pub measure: Measure,
    pub agg: Agg,
    pub on_edges: bool,
    /// Index into [`TriangleMeasures::by_slot`] (triangle terms).
    pub slot: usize,
    /// No region, no edge weights and no heights: every item counts with its
    /// plain value from the shared accumulators.
    pub plain: bool,
    /// Measured on the triangles' upward normals (a terrain criterion): an
    /// edge term's item depends on both triangles at the edge.
    pub surface: bool,
    /// Measured at the check points a triangle holds (`ipe`, `maxipe`): the
    /// region selects check points by their position.
    pub samples: bool,
    pub edge_weights: Box<[EdgeWeight]>,
    pub region: Box<[Region]>,
}

impl Compiled {
    pub fn plain(c: Criterion) -> Compiled {
        Compiled::from_parts(c, &[], &[])
    }

    pub fn new(t: &Term) -> Compiled {
        Compiled::from_parts(t.criterion, &t.edge_weights, &t.region)
    }

    fn from_parts(c: Criterion, w: &[EdgeWeight], r: &[Region]) -> Compiled {
        let agg = match c.kind() {
            Kind::EdgeSum | Kind::TriangleSum => Agg::Sum,
            Kind::EdgeExtreme(Extreme::Min) | Kind::TriangleExtreme(Extreme::Min) => Agg::Min,
            Kind::EdgeExtreme(Extreme::Max) | Kind::TriangleExtreme(Extreme::Max) => Agg::Max,
        };
        Compiled {
            measure: c.measure(),
            agg,
            on_edges: c.kind().on_edges(),
            slot: match c.measure() {
                Measure::MinAngle => 0,
                Measure::MaxAngle => 1,
                Measure::Circumradius => 2,
                Measure::MinHeight => 3,
                Measure::Aspect => 4,
                Measure::Eccentricity => 5,
                Measure::EdgeLength
                | Measure::NormalAngle
                | Measure::NormalJump
                | Measure::SurfaceArea
                | Measure::SquaredError
                | Measure::AbsError => 0,
            },
            plain: w.is_empty() && r.is_empty() && !c.needs_heights(),
            surface: matches!(c.measure(), Measure::NormalAngle | Measure::NormalJump | Measure::SurfaceArea),
            samples: c.needs_check_points(),
            edge_weights: w.into(),
            region: r.into(),
        }
    }

    pub fn needs(&self) -> Needs {
        self.measure.needs()
    }

    /// The value of edge `pq` of length `len` for this term, or `None` when
    /// the edge's midpoint is outside the term's region.
    #[inline]
    pub fn edge_value(&self, p: Point, q: Point, len: f64) -> Option<f64> {
        if !self.region.is_empty() && !all_contain(&self.region, midpoint(p, q)) {
            return None;
        }
        if self.edge_weights.is_empty() {
            return Some(len);
        }
        let d = direction_deg(p, q);
        let mut v = len;
        for w in self.edge_weights.iter() {
            if w.applies(d) {
                v *= w.factor;
            }
        }
        Some(v.min(MEASURE_CAP))
    }

    /// The value of a triangle (canonical points `p`, measures `m`) for this
    /// term, or `None` when its centroid is outside the term's region.
    #[inline]
    pub fn tri_value(&self, m: &TriangleMeasures, p: &[Point; 3]) -> Option<f64> {
        self.tri_value_of(&m.by_slot(), p)
    }

    /// [`Compiled::tri_value`] from [`TriangleMeasures::by_slot`], built once per triangle.
    #[inline]
    pub fn tri_value_of(&self, slots: &[f64; 6], p: &[Point; 3]) -> Option<f64> {
        if !self.region.is_empty() && !all_contain(&self.region, centroid(p)) {
            return None;
        }
        // An array index, not a `match`: a jump table per term mispredicts.
        Some(slots[self.slot])
    }

    /// The value of a triangle for any triangle term: [`Compiled::tri_value_of`],
    /// or for a surface term the area from the triangle's `normal`.
    #[inline]
    pub fn tri_item(&self, slots: &[f64; 6], p: &[Point; 3], normal: [f64; 3]) -> Option<f64> {
        if self.surface {
            self.tri_value_of(&[measure::surface_area(normal); 6], p)
        } else {
            self.tri_value_of(slots, p)
        }
    }

    /// The value of the inner edge `pq` between triangles of normals `n` and
    /// `m` for a surface edge term (`s_i` times the angle between the normals,
    /// or the squared jump of the normal derivative),
    /// or `None` outside the term's region.
    #[inline]
    pub fn pair_value(&self, p: Point, q: Point, n: [f64; 3], m: [f64; 3]) -> Option<f64> {
        let v = match self.measure {
            Measure::NormalJump => measure::normal_jump2(n, m),
            _ => measure::normal_angle_deg(n, m),
        };
        self.edge_value(p, q, v)
    }
}

impl Compiled {
    /// The value of a triangle (canonical corners `p`, heights `z`) for a
    /// check-point term: the squared errors (summed) or absolute errors (their
    /// maximum) at the check points it holds, `held` ascending, that lie in
    /// the term's region; `None` when there is none.
    pub fn samples_value(&self, cp: &CheckPoints, p: &[Point; 3], z: [f64; 3], held: &[u32]) -> Option<f64> {
        let squared = self.agg == Agg::Sum;
        let mut acc: Option<f64> = None;
        for &i in held {
            let q = cp.point(i);
            if !self.region.is_empty() && !all_contain(&self.region, q) {
                continue;
            }
            let v = measure::error_item(measure::interpolation_error(p, z, q, cp.height(i)), squared);
            acc = Some(match acc {
                None => v,
                Some(a) if squared => a + v,
                Some(a) => fmax(a, v),
            });
        }
        acc.map(|a| a.min(MEASURE_CAP))
    }

    /// The part of a check-point term no triangulation changes: the check
    /// points at vertices (error `z_vertex - z`) in the term's region,
    /// aggregated; `None` when there is none.
    pub fn vertex_samples_value(&self, set: &PointSet) -> Option<f64> {
        let cp = set.check_points()?;
        let squared = self.agg == Agg::Sum;
        let z = set.heights();
        let mut acc: Option<f64> = None;
        for (i, v) in cp.at_vertices() {
            let q = cp.point(i);
            if !self.region.is_empty() && !all_contain(&self.region, q) {
                continue;
            }
            let zv = z.map_or(0.0, |z| z[v as usize]);
            let e = measure::error_item((zv - cp.height(i)).clamp(-MEASURE_CAP, MEASURE_CAP), squared);
            acc = Some(match acc {
                None => e,
                Some(a) if squared => a + e,
                Some(a) => fmax(a, e),
            });
        }
        acc.map(|a| a.min(MEASURE_CAP))
    }
}

/// The heights of canonical corners `v` (all 0 without heights).
#[inline]
pub(crate) fn heights_of(heights: Option<&[f64]>, v: [u32; 3]) -> [f64; 3] {
    heights.map_or([0.0; 3], |z| v.map(|i| z[i as usize]))
}

/// A term's value with its fixed part (check points at vertices) folded in;
/// `None` for the value: the term counted no triangle.
#[inline]
pub(crate) fn with_fixed(agg: Agg, value: Option<f64>, fixed: Option<f64>) -> Option<f64> {
    match (value, fixed) {
        (v, None) => v,
        (None, f) => f,
        (Some(v), Some(f)) => Some(match agg {
            Agg::Sum => v + f,
            Agg::Max => fmax(v, f),
            Agg::Min => fmin(v, f),
        }),
    }
}

/// The upward normal of triangle `v` over `heights` (all 0 without heights:
/// a flat triangle, see [`Evaluator::try_new`]), from its canonical corners.
#[inline]
pub(crate) fn normal_of(pts: &[Point], heights: Option<&[f64]>, v: [u32; 3]) -> [f64; 3] {
    let (v, _) = canonical(pts, v, [0; 3]);
    let p = [pts[v[0] as usize], pts[v[1] as usize], pts[v[2] as usize]];
    let z = heights.map_or([0.0; 3], |z| v.map(|i| z[i as usize]));
    measure::surface_normal(&p, z)
}

/// Every triangle slot's upward normal, or nothing when no term is a surface term.
pub(crate) fn normals_of(terms: &[Compiled], tri: &Triangulation) -> Vec<[f64; 3]> {
    if !terms.iter().any(|t| t.surface) {
        return Vec::new();
    }
    let (pts, z) = (tri.points().points(), tri.points().heights());
    tri.triangles().iter().map(|&v| normal_of(pts, z, v)).collect()
}

/// The union of what the terms need from each triangle.
pub(crate) fn needs_of(terms: &[Compiled]) -> Needs {
    terms.iter().fold(Needs::default(), |n, t| n.union(t.needs()))
}

#[inline]
fn agg_init(a: Agg) -> f64 {
    match a {
        Agg::Sum => 0.0,
        Agg::Min => f64::INFINITY,
        Agg::Max => f64::NEG_INFINITY,
    }
}

#[inline]
fn agg_add(a: Agg, acc: &mut f64, v: f64) {
    match a {
        Agg::Sum => *acc += v,
        Agg::Min => *acc = fmin(*acc, v),
        Agg::Max => *acc = fmax(*acc, v),
    }
}

/// The canonical points of triangle slot `t`, with its canonical adjacency row.
#[inline(always)]
pub(crate) fn tri_points(pts: &[Point], v: [u32; 3], a: [u32; 3]) -> ([Point; 3], [u32; 3], [u32; 3]) {
    let (p, v, a, _) = tri_points_rotated(pts, v, a);
    (p, v, a)
}

/// [`tri_points`] with the rotation it applied ([`measure::rotation`]), for
/// the callers that map canonical corners back to stored ones.
#[inline(always)]
pub(crate) fn tri_points_rotated(pts: &[Point], v: [u32; 3], a: [u32; 3]) -> ([Point; 3], [u32; 3], [u32; 3], usize) {
    // The points are loaded once and rotated in registers: reading them
    // again by the rotated indices would wait on the comparison.
    let p = v.map(|i| pts[i as usize]);
    let r = measure::lowest_corner(&p);
    (measure::rotated(p, r), measure::rotated(v, r), measure::rotated(a, r), r)
}

/// What the plain terms (no region, no edge weights) of a pass accumulate:
/// each distinct (measure, aggregate) once, whatever the number of terms
/// asking for it. Triangle measures are named by their slot in
/// [`TriangleMeasures::by_slot`]; `sums[..n_sums]` lists the slots summed, etc.
#[derive(Clone, Copy, Debug, Default)]
struct Plan {
    edge_sum: bool,
    edge_min: bool,
    edge_max: bool,
    sums: [usize; 6],
    n_sums: usize,
    mins: [usize; 6],
    n_mins: usize,
    maxs: [usize; 6],
    n_maxs: usize,
}

impl Plan {
    fn of(terms: &[Compiled]) -> Plan {
        let mut p = Plan::default();
        let add = |list: &mut [usize; 6], n: &mut usize, slot: usize| {
            if !list[..*n].contains(&slot) {
                list[*n] = slot;
                *n += 1;
            }
        };
        for t in terms.iter().filter(|t| t.plain) {
            match (t.on_edges, t.agg) {
                (true, Agg::Sum) => p.edge_sum = true,
                (true, Agg::Min) => p.edge_min = true,
                (true, Agg::Max) => p.edge_max = true,
                (false, Agg::Sum) => add(&mut p.sums, &mut p.n_sums, t.slot),
                (false, Agg::Min) => add(&mut p.mins, &mut p.n_mins, t.slot),
                (false, Agg::Max) => add(&mut p.maxs, &mut p.n_maxs, t.slot),
            }
        }
        p
    }
}

/// Raw term values `f_i` (unweighted, unnormalized) of `tri`, into `out`.
///
/// Plain terms share accumulators filled by a branch-light loop; terms with a
/// region or edge weights are visited one by one.
pub(crate) fn raw_values(terms: &[Compiled], needs: Needs, tri: &Triangulation, out: &mut [f64]) {
    debug_assert_eq!(terms.len(), out.len());
    let pts = tri.points().points();
    let any_edges = terms.iter().any(|t| t.on_edges);
    let needs = Needs { lengths: needs.lengths || any_edges, ..needs };
    let plan = Plan::of(terms);
    let (mut edge_sum, mut edge_min, mut edge_max) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
    let (mut sums, mut mins, mut maxs) = ([0.0; 6], [f64::INFINITY; 6], [f64::NEG_INFINITY; 6]);
    let special: Vec<usize> = (0..terms.len()).filter(|&k| !terms[k].plain).collect();
    for &k in &special {
        out[k] = agg_init(terms[k].agg);
    }
    let normals = normals_of(terms, tri);
    let samples = terms.iter().any(|t| t.samples);
    let check_points = tri.points().check_points().filter(|_| samples);
    let heights = tri.points().heights();
    let mut held = Vec::new();
    for (t, (tv, av)) in tri.triangles().iter().zip(tri.adjacency()).enumerate() {
        let (p, cv, a) = tri_points(pts, *tv, *av);
        if check_points.is_some() {
            tri.check_points_in(t as u32, &mut held);
        }
        let m = measure::triangle(&p, needs);
        let s = &m.sides;
        if plan.edge_sum {
            // The edges this triangle owns, as 0/1 factors (no branches: the
            // pattern is data-dependent). NONE is u32::MAX: a hull edge is owned.
            let own = a.map(|n| f64::from(u8::from((t as u32) < n)));
            edge_sum += own[0] * s[0] + own[1] * s[1] + own[2] * s[2];
        }
        // An extreme may see an inner edge from both sides.
        if plan.edge_min {
            edge_min = fmin(fmin(fmin(edge_min, s[0]), s[1]), s[2]);
        }
        if plan.edge_max {
            edge_max = fmax(fmax(fmax(edge_max, s[0]), s[1]), s[2]);
        }
        let v = m.by_slot();
        for &i in &plan.sums[..plan.n_sums] {
            sums[i] += v[i];
        }
        for &i in &plan.mins[..plan.n_mins] {
            mins[i] = fmin(mins[i], v[i]);
        }
        for &i in &plan.maxs[..plan.n_maxs] {
            maxs[i] = fmax(maxs[i], v[i]);
        }
        for &k in &special {
            let term = &terms[k];
            let o = &mut out[k];
            if term.on_edges && term.surface {
                // An inner edge, once, from its lower-numbered triangle.
                for e in 0..3 {
                    if (t as u32) < a[e] && a[e] != NONE {
                        let (n, m) = (normals[t], normals[a[e] as usize]);
                        if let Some(v) = term.pair_value(p[(e + 1) % 3], p[(e + 2) % 3], n, m) {
                            agg_add(term.agg, o, v);
                        }
                    }
                }
            } else if term.on_edges {
                for e in 0..3 {
                    if (t as u32) < a[e] {
                        if let Some(v) = term.edge_value(p[(e + 1) % 3], p[(e + 2) % 3], s[e]) {
                            agg_add(term.agg, o, v);
                        }
                    }
                }
            } else if term.samples {
                if let Some(cp) = check_points {
                    if let Some(v) = term.samples_value(cp, &p, heights_of(heights, cv), &held) {
                        agg_add(term.agg, o, v);
                    }
                }
            } else if let Some(v) = term.tri_item(&v, &p, normals.get(t).copied().unwrap_or_default()) {
                agg_add(term.agg, o, v);
            }
        }
    }
    for &k in special.iter().filter(|&&k| terms[k].samples) {
        // An extreme over no triangle is still at its +-infinity start.
        let counted = Some(out[k]).filter(|v| v.is_finite());
        if let Some(v) = with_fixed(terms[k].agg, counted, terms[k].vertex_samples_value(tri.points())) {
            out[k] = v;
        }
    }
    for (o, term) in out.iter_mut().zip(terms) {
        if term.plain {
            *o = match (term.on_edges, term.agg) {
                (true, Agg::Sum) => edge_sum,
                (true, Agg::Min) => edge_min,
                (true, Agg::Max) => edge_max,
                (false, Agg::Sum) => sums[term.slot],
                (false, Agg::Min) => mins[term.slot],
                (false, Agg::Max) => maxs[term.slot],
            };
        }
        *o = finish(*o);
    }
}

/// An empty extreme is 0; sums stay finite.
#[inline]
pub(crate) fn finish(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else if v.is_infinite() {
        // Only an extreme over no item stays at its +-infinity start
        // (every item is capped finite, and no sum of capped items overflows).
        0.0
    } else {
        MEASURE_CAP
    }
}

/// An [`Objective`] prepared for one point set: compiled terms, the shared
/// per-triangle needs, and the normalization divisors (all 1 without
/// normalization). Cheap to clone; thread-safe to share.
///
/// ```
/// use trivolve_criteria::{Evaluator, Objective};
/// use trivolve_geom::{delaunay, generate, PointSet};
/// let set = PointSet::new(generate::uniform(200, 1)).unwrap().points;
/// let reference = delaunay(&set);
/// let objective = Objective::parse("0.6*mw + 0.4*mamis; normalize=reference").unwrap();
/// let eval = objective.normalized_against(&reference); // once per point set
/// // On the reference itself every normalized term is +-1: 0.6 * 1 - 0.4 * 1.
/// assert!((eval.cost(&reference) - 0.2).abs() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct Evaluator {
    objective: Objective,
    pub(crate) compiled: Vec<Compiled>,
    pub(crate) needs: Needs,
    scales: Vec<f64>,
    /// Sum: `sign * w / scale` per term.
    pub(crate) coef: Vec<f64>,
    /// Product: whether the term is in the denominator (a max-criterion).
    pub(crate) denominator: Vec<bool>,
}

impl Evaluator {
    /// Prepares `objective` for triangulations of `points`. With
    /// [`Normalize::Reference`] this computes the Delaunay triangulation of
    /// `points` once, for the divisors.
    pub fn new(objective: &Objective, points: &PointSet) -> Evaluator {
        match objective.normalize() {
            Normalize::None => Evaluator::with_scales(objective, vec![1.0; objective.terms().len()]),
            Normalize::Reference => Evaluator::with_reference(objective, &delaunay(points)),
        }
    }

    /// [`Evaluator::new`], refusing an objective with a terrain criterion
    /// ([`Criterion::needs_heights`]) when `points` has no heights
    /// ([`ObjectiveError::NeedsHeights`]). The unchecked constructors measure
    /// such a point set as flat (every height 0); anything that takes points
    /// from input should prepare through this one (or
    /// [`Objective::check_points`]).
    pub fn try_new(objective: &Objective, points: &PointSet) -> Result<Evaluator, ObjectiveError> {
        objective.check_points(points)?;
        Ok(Evaluator::new(objective, points))
    }

    /// Prepares `objective` with divisors taken from `reference` (when the
    /// objective asks for normalization; ignored otherwise): each term is
    /// divided by its absolute value on `reference`, or by 1 where that is 0.
    pub fn with_reference(objective: &Objective, reference: &Triangulation) -> Evaluator {
        let n = objective.terms().len();
        if objective.normalize() == Normalize::None {
            return Evaluator::with_scales(objective, vec![1.0; n]);
        }
        let plain = Evaluator::with_scales(objective, vec![1.0; n]);
        let scales = plain.term_values(reference).into_iter().map(|v| if v == 0.0 { 1.0 } else { v.abs() }).collect();
        Evaluator::with_scales(objective, scales)
    }

    fn with_scales(objective: &Objective, scales: Vec<f64>) -> Evaluator {
        let compiled: Vec<Compiled> = objective.terms().iter().map(Compiled::new).collect();
        let needs = needs_of(&compiled);
        let coef =
            objective.terms().iter().zip(&scales).map(|(t, s)| Objective::sign(t.criterion) * t.weight / s).collect();
        let denominator = objective.terms().iter().map(|t| t.criterion.direction() == Direction::Max).collect();
        Evaluator { objective: objective.clone(), compiled, needs, scales, coef, denominator }
    }

    /// The objective this evaluator was prepared for.
    pub fn objective(&self) -> &Objective {
        &self.objective
    }

    /// The divisor of each term (1 without normalization).
    pub fn scales(&self) -> &[f64] {
        &self.scales
    }

    /// The raw value `f_i` of each term on `tri` (unweighted, unnormalized).
    pub fn term_values(&self, tri: &Triangulation) -> Vec<f64> {
        let mut out = vec![0.0; self.compiled.len()];
        raw_values(&self.compiled, self.needs, tri, &mut out);
        out
    }

    /// The cost of `tri`: one pass over its triangles.
    pub fn cost(&self, tri: &Triangulation) -> f64 {
        let mut buf = [0.0; 8];
        if self.compiled.len() <= buf.len() {
            let out = &mut buf[..self.compiled.len()];
            raw_values(&self.compiled, self.needs, tri, out);
            self.cost_of(out)
        } else {
            self.cost_of(&self.term_values(tri))
        }
    }

    /// The cost from raw term values (as [`Evaluator::term_values`] returns them).
    /// Always finite: overflowing sums are clamped to `+-f64::MAX`; a product
    /// with a max-criterion of 0 is `f64::MAX`, one with a min-criterion of 0 is 0,
    /// and a product that would overflow is computed through logarithms.
    pub fn cost_of(&self, values: &[f64]) -> f64 {
        match self.objective.combine() {
            Combine::Sum => {
                let mut acc = 0.0f64;
                for (c, v) in self.coef.iter().zip(values) {
                    acc = (acc + (c * v).clamp(-f64::MAX, f64::MAX)).clamp(-f64::MAX, f64::MAX);
                }
                acc
            }
            Combine::Product => {
                let norm = values.iter().zip(&self.scales).map(|(v, s)| v / s);
                product_ratio(norm.zip(self.denominator.iter().copied()))
            }
        }
    }
}

/// Per-item values, for solvers that build a triangulation item by item (the
/// integer program of `trivolve-baselines`): a sum objective's cost is
/// `sum_k coefficients()[k] * f_k`, where `f_k` aggregates (by the term's
/// [`Kind`]) the values below over the triangulation's edges or triangles,
/// an item outside the term's region not counting. The values are the ones
/// [`Evaluator::term_values`] aggregates (the same measures, weights and
/// region decisions).
impl Evaluator {
    /// `sign * weight / scale` of each term (meaningful for a sum objective).
    pub fn coefficients(&self) -> &[f64] {
        &self.coef
    }

    /// The value of edge `pq` for term `k`: `None` when term `k` is not an
    /// edge term, is a terrain term (whose item depends on the two triangles
    /// at the edge, not on the edge alone) or the edge's midpoint is outside
    /// its region.
    pub fn edge_item(&self, k: usize, p: Point, q: Point) -> Option<f64> {
        let c = &self.compiled[k];
        if !c.on_edges || c.surface {
            return None;
        }
        c.edge_value(p, q, measure::length(p, q))
    }

    /// The value of triangle `tri` (indices into `points`, counter-clockwise)
    /// for every term, into `out`: `None` for edge terms, for terrain and
    /// check-point terms (the points here carry no heights) and where the triangle's centroid
    /// is outside the term's region.
    pub fn triangle_items(&self, points: &[Point], tri: [u32; 3], out: &mut [Option<f64>]) {
        let (p, _, _) = tri_points(points, tri, [0; 3]);
        let m = measure::triangle(&p, self.needs);
        let slots = m.by_slot();
        for (o, c) in out.iter_mut().zip(&self.compiled) {
            *o = if c.on_edges || c.surface || c.samples { None } else { c.tri_value_of(&slots, &p) };
        }
    }
}

/// `prod(numerator) / prod(denominator)` for non-negative factors, finite.
fn product_ratio(factors: impl Iterator<Item = (f64, bool)> + Clone) -> f64 {
    let (mut num, mut den) = (1.0f64, 1.0f64);
    let (mut zero_num, mut zero_den) = (false, false);
    for (v, in_den) in factors.clone() {
        if in_den {
            den *= v;
            zero_den |= v == 0.0;
        } else {
            num *= v;
            zero_num |= v == 0.0;
        }
    }
    if zero_den {
        return f64::MAX;
    }
    if zero_num {
        return 0.0;
    }
    let normal = |x: f64| x.is_finite() && x >= f64::MIN_POSITIVE;
    if normal(num) && normal(den) {
        let r = num / den;
        if r.is_finite() {
            return r;
        }
    }
    let ln: f64 = factors.map(|(v, in_den)| if in_den { -v.ln() } else { v.ln() }).sum();
    ln.exp().min(f64::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A run renumbers its points (`trivolve_geom::Renumbering`) and maps its
    /// best back: the cost it reports must be the cost of the mesh it gives,
    /// to the bit. Relabeling keeps the triangle array, each triangle's
    /// rotation and the adjacency, and every evaluation visits triangles in
    /// array order, measures each from its own rotation and owns an inner
    /// edge by triangle slot, so no value may depend on the vertex numbers.
    #[test]
    fn every_value_is_the_same_bits_in_any_vertex_numbering() {
        use rand::SeedableRng;
        use trivolve_geom::{random_insertion, FlipPolicy, Point, Renumbering};
        let base = PointSet::new(trivolve_geom::generate::uniform(150, 6)).unwrap().points;
        let z: Vec<f64> = base.points().iter().map(|p| (3.0 * p.x).sin() + p.y * p.y).collect();
        let samples: Vec<(Point, f64)> = (0..80)
            .map(|k| {
                let (x, y) = (0.1 + 0.8 * (k % 9) as f64 / 8.0, 0.1 + 0.8 * (k / 9) as f64 / 8.0);
                (Point::new(x, y), x - y)
            })
            .chain([(base.point(3), 0.5)])
            .collect();
        let set = base.with_heights(z).unwrap().with_check_points(&samples).unwrap();
        let r = Renumbering::hilbert(&set);
        let internal = r.points(&set).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let text = "0.3*mw[dir=30..50:0.1] + mimas{x<0.5} + mamia + maxe + msr{y>=0.4} + abn + jnd + ipe + maxipe \
                    + area3d + minheight";
        let o = Objective::parse(text).unwrap();
        for t in [delaunay(&set), random_insertion(&set, &mut rng, FlipPolicy::None)] {
            let moved = r.to_internal(t.clone(), &internal).unwrap();
            for c in Criterion::ALL {
                assert_eq!(c.evaluate(&t).to_bits(), c.evaluate(&moved).to_bits(), "{}", c.code());
            }
            let (here, there) = (Evaluator::new(&o, &set), Evaluator::new(&o, &internal));
            assert_eq!(here.cost(&t).to_bits(), there.cost(&moved).to_bits());
            let (a, b) = (crate::IncrementalCost::new(&here, &t), crate::IncrementalCost::new(&there, &moved));
            assert_eq!(a.cost().to_bits(), b.cost().to_bits());
        }
    }

    #[test]
    fn per_item_values_aggregate_to_the_term_values() {
        use crate::Kind;
        let set = PointSet::new(trivolve_geom::generate::uniform(60, 9)).unwrap().points;
        let tri = delaunay(&set);
        let text = "0.3*mw[dir=30..50:0.1] + mimas{x<0.5} + mamia + maxe{box(0.1,0.1,0.9,0.9)} + mine + msr{y>=0.4} \
                    + maxaspect + minheight{x>0.2}; normalize=reference";
        let o = Objective::parse(text).unwrap();
        let eval = Evaluator::new(&o, &set);
        let want = eval.term_values(&tri);
        let pts = set.points();
        let mut buf = vec![None; o.terms().len()];
        let mut tri_items: Vec<Vec<f64>> = vec![Vec::new(); o.terms().len()];
        for &t in tri.triangles() {
            eval.triangle_items(pts, t, &mut buf);
            for (k, v) in buf.iter().enumerate() {
                tri_items[k].extend(*v);
            }
        }
        for (k, term) in o.terms().iter().enumerate() {
            let items: Vec<f64> = if term.criterion.kind().on_edges() {
                tri.edge_list()
                    .iter()
                    .filter_map(|&(a, b)| eval.edge_item(k, pts[a as usize], pts[b as usize]))
                    .collect()
            } else {
                assert!(tri
                    .edge_list()
                    .iter()
                    .all(|&(a, b)| eval.edge_item(k, pts[a as usize], pts[b as usize]).is_none()));
                tri_items[k].clone()
            };
            let got = match term.criterion.kind() {
                Kind::EdgeSum | Kind::TriangleSum => items.iter().sum(),
                Kind::EdgeExtreme(Extreme::Min) | Kind::TriangleExtreme(Extreme::Min) => {
                    items.iter().copied().fold(f64::INFINITY, f64::min)
                }
                Kind::EdgeExtreme(Extreme::Max) | Kind::TriangleExtreme(Extreme::Max) => {
                    items.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                }
            };
            assert!(!items.is_empty(), "{term}");
            assert!((got - want[k]).abs() <= 1e-12 * want[k].abs(), "{term}: items {got} vs {}", want[k]);
        }
        let cost: f64 = eval.coefficients().iter().zip(&want).map(|(c, v)| c * v).sum();
        assert!((cost - eval.cost(&tri)).abs() <= 1e-12 * cost.abs().max(1.0));
    }

    #[test]
    fn products_stay_finite_at_the_extremes() {
        let f = |v: &[(f64, bool)]| product_ratio(v.iter().copied());
        assert_eq!(f(&[(2.0, false), (4.0, true)]), 0.5);
        assert_eq!(f(&[(1e200, false), (1e200, false), (1e-200, true)]), f64::MAX);
        let r = f(&[(1e200, false), (1e200, false), (1e200, true), (1e150, true)]);
        assert!((r / 1e50 - 1.0).abs() < 1e-12, "{r}");
        assert_eq!(f(&[(0.0, false), (0.0, true)]), f64::MAX);
        assert_eq!(f(&[(0.0, false), (3.0, true)]), 0.0);
    }
}
