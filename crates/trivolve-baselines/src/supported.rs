//! The reference front of two criteria: the supported points of the exact
//! Pareto front (every extreme point of its convex hull facing the origin),
//! found by the exact solver on a sweep of weights, plus the certified
//! optimum of each criterion alone.
//!
//! **The sweep** ([`supported_points`], Aneja and Nair's dichotomic method):
//! solve the two lexicographic extremes, then, for two neighbouring known
//! points `a` and `b`, the weighting normal to the segment between them; a
//! solution strictly below the segment is a new supported point and splits
//! it in two, otherwise the segment is an edge of the hull. Every supported
//! extreme point is found, each by one solve, and one more solve per hull
//! edge proves there is nothing between: `2k - 1` solves for `k` points.
//! Supported points that lie on a hull edge without being its corners are
//! not reported (no weighting prefers them strictly).
//!
//! **Lexicographic extremes** by a tiny weight: the extreme of criterion 1
//! is the optimum of `f1 + TIE_WEIGHT * f2` (and the other way round), so of
//! two triangulations with the same `f1` the one better in `f2` wins, which
//! keeps the extreme non-dominated. One solve each instead of a second solve
//! constrained to the optimum of `f1`, which the integer program does not
//! offer. The price: the tie-broken extreme may lose up to `TIE_WEIGHT`
//! times the front's range of `f2` in `f1`, so [`exact_supported_front`]
//! also solves each criterion alone (certified) and keeps those optima in
//! the front where the tie-broken extreme does not dominate them.
//!
//! **Normalization** as `trivolve_evolve::pareto` does it: each criterion
//! divided by its absolute value on the Delaunay triangulation and oriented
//! for minimization (`-f / |f_Delaunay|` for a max-criterion), so the
//! weights of the sweep are comparable.
//!
//! Deterministic: the solves run in a fixed order on a deterministic solver.

use trivolve_criteria::{Combine, Criterion, Evaluator, Normalize, Objective, Term};
use trivolve_geom::{delaunay, PointSet, Triangulation};

use crate::{solve_with, BaselineError, Method, SolveOptions};

/// The weight of the other criterion in the solve of a lexicographic
/// extreme (on normalized criteria: a term of about 1 weighs 1e-5).
pub const TIE_WEIGHT: f64 = 1e-5;

/// A solution strictly below a hull edge must improve the weighted sum by
/// more than this fraction of its magnitude (the solver's relative gap is
/// 1e-9; a smaller improvement is not a proof of a new point).
const NEW_POINT_TOLERANCE: f64 = 1e-8;

/// A point of the sweep: its two criterion values (minimized) and what gave them.
#[derive(Clone, Debug)]
pub struct SweepPoint<T> {
    /// The two criterion values, both to minimize.
    pub values: [f64; 2],
    /// What the solver returned for them (e.g. the triangulation).
    pub solution: T,
}

/// The supported extreme points of a two-criteria minimization, by the
/// dichotomic sweep (module documentation). `solve(w)` must return a
/// minimizer of `w[0] * f1 + w[1] * f2` (weights `>= 0`, summing to 1)
/// with its values `[f1, f2]`. Returns the points sorted by `f1`
/// (increasing, so `f2` decreasing), and the number of solves.
///
/// ```
/// use trivolve_baselines::supported_points;
/// // Candidates: (0, 4), (1, 1.5), (4, 0) are the hull's corners; (2, 2) is
/// // not supported (above the segment from (1, 1.5) to (4, 0)).
/// let set = [[0.0, 4.0], [1.0, 1.5], [2.0, 2.0], [4.0, 0.0]];
/// let best = |w: [f64; 2]| -> Result<((), [f64; 2]), ()> {
///     let cost = |v: &[f64; 2]| w[0] * v[0] + w[1] * v[1];
///     let v = set.iter().min_by(|a, b| cost(a).total_cmp(&cost(b))).ok_or(())?;
///     Ok(((), *v))
/// };
/// let (front, _) = supported_points(best).unwrap();
/// let values: Vec<[f64; 2]> = front.iter().map(|p| p.values).collect();
/// assert_eq!(values, vec![[0.0, 4.0], [1.0, 1.5], [4.0, 0.0]]);
/// ```
pub fn supported_points<T, E>(
    mut solve: impl FnMut([f64; 2]) -> Result<(T, [f64; 2]), E>,
) -> Result<(Vec<SweepPoint<T>>, usize), E> {
    let t = TIE_WEIGHT / (1.0 + TIE_WEIGHT);
    let mut solve_point = |w: [f64; 2]| solve(w).map(|(solution, values)| SweepPoint { values, solution });
    let first = solve_point([1.0 - t, t])?;
    let second = solve_point([t, 1.0 - t])?;
    let mut solves = 2;
    // Strictly apart in both criteria, or the front is one point.
    if !(first.values[0] < second.values[0] && first.values[1] > second.values[1]) {
        return Ok((vec![first], solves));
    }
    let mut found = vec![first, second];
    // Hull edges still to test, as indices into `found`.
    let mut edges = vec![(0usize, 1usize)];
    while let Some((i, j)) = edges.pop() {
        let (a, b) = (found[i].values, found[j].values);
        let (w0, w1) = (a[1] - b[1], b[0] - a[0]);
        let w = [w0 / (w0 + w1), w1 / (w0 + w1)];
        let c = solve_point(w)?;
        solves += 1;
        let weighted = |v: [f64; 2]| w[0] * v[0] + w[1] * v[1];
        let magnitude = w[0] * a[0].abs() + w[1] * a[1].abs();
        let below = weighted(c.values) < weighted(a) - NEW_POINT_TOLERANCE * magnitude.max(f64::MIN_POSITIVE);
        let between = a[0] < c.values[0] && c.values[0] < b[0] && b[1] < c.values[1] && c.values[1] < a[1];
        if below && between {
            found.push(c);
            let k = found.len() - 1;
            // Right part first on the stack, so the left is tested first.
            edges.push((k, j));
            edges.push((i, k));
        }
    }
    found.sort_by(|p, q| p.values[0].total_cmp(&q.values[0]));
    Ok((found, solves))
}

/// A triangulation of the reference front, with its criteria.
#[derive(Clone, Debug)]
pub struct FrontPoint {
    /// The triangulation.
    pub triangulation: Triangulation,
    /// Each criterion's raw value.
    pub raw: [f64; 2],
    /// Normalized by Delaunay and oriented for minimization.
    pub values: [f64; 2],
}

/// The optimum of one criterion alone.
#[derive(Clone, Debug)]
pub struct CriterionOptimum {
    /// The optimum, with both criteria's values.
    pub point: FrontPoint,
    /// Whether the method proved it optimal.
    pub certified: bool,
    /// The method that found it.
    pub method: Method,
}

/// The reference front of two criteria on one point set.
#[derive(Clone, Debug)]
pub struct ReferenceFront {
    /// The normalization divisor of each criterion (`|f|` on Delaunay, or 1 where that is 0).
    pub scales: [f64; 2],
    /// The supported points and the single-criterion optima that they do
    /// not dominate, sorted by the first oriented value: no member
    /// dominates another.
    pub points: Vec<FrontPoint>,
    /// Each criterion alone.
    pub optima: [CriterionOptimum; 2],
    /// Whether every solve of the sweep and both optima were certified
    /// (else a time limit stopped a solve, and a point may be missing or off).
    pub certified: bool,
    /// Solves done by the sweep (the optima not counted).
    pub solves: usize,
}

/// The reference front of `terms` (two criteria, each a term of the
/// objective grammar, weights ignored) on `points`: the supported points
/// of the exact front by the integer program (`Method::Exact`, feature
/// `exact`; else [`BaselineError::NotEnabled`]) on the sweep of
/// [`supported_points`], and each criterion's optimum alone (plain `mw` by
/// the exact MWT, the criteria of a polynomial method by it, the others by
/// the integer program). `options.time_limit_seconds` bounds each solve.
pub fn exact_supported_front(
    points: &PointSet,
    terms: &[Term; 2],
    options: &SolveOptions,
) -> Result<ReferenceFront, BaselineError> {
    let unit: Vec<Term> = terms.iter().map(|t| t.clone().with_weight(1.0)).collect();
    let bad = |e: trivolve_criteria::ObjectiveError| BaselineError::BadOption(e.to_string());
    let normalized = Objective::new(Combine::Sum, unit.clone(), Normalize::Reference).map_err(bad)?;
    let all = Evaluator::with_reference(&normalized, &delaunay(points));
    let scales = [all.scales()[0], all.scales()[1]];
    let evaluate = |triangulation: Triangulation| {
        let v = all.term_values(&triangulation);
        let c = all.coefficients();
        FrontPoint { raw: [v[0], v[1]], values: [v[0] * c[0], v[1] * c[1]], triangulation }
    };
    let mut certified = true;
    let (sweep, solves) = supported_points(|w| -> Result<(FrontPoint, [f64; 2]), BaselineError> {
        // w_i * oriented_i = w_i / scale_i * (the term's own signed cost).
        let weighted: Vec<Term> =
            unit.iter().zip(w).zip(scales).map(|((t, w), s)| t.clone().with_weight(w / s)).collect();
        let objective = Objective::new(Combine::Sum, weighted, Normalize::None).map_err(bad)?;
        let s = solve_with(Method::Exact, points, &objective, options)?;
        certified &= s.certified;
        let p = evaluate(s.triangulation);
        let values = p.values;
        Ok((p, values))
    })?;
    let optimum = |term: &Term| -> Result<CriterionOptimum, BaselineError> {
        let s = single_optimum(points, term, options)?;
        Ok(CriterionOptimum { certified: s.certified, method: s.method, point: evaluate(s.triangulation) })
    };
    let optima = [optimum(&unit[0])?, optimum(&unit[1])?];
    certified &= optima.iter().all(|o| o.certified);
    let mut candidates: Vec<FrontPoint> = sweep.into_iter().map(|p| p.solution).collect();
    candidates.extend(optima.iter().map(|o| o.point.clone()));
    let mut front: Vec<FrontPoint> = Vec::new();
    for (i, p) in candidates.iter().enumerate() {
        let beaten = candidates
            .iter()
            .enumerate()
            .any(|(j, q)| weakly_dominates(&q.values, &p.values) && (q.values != p.values || j < i));
        if !beaten {
            front.push(p.clone());
        }
    }
    front.sort_by(|p, q| p.values[0].total_cmp(&q.values[0]));
    Ok(ReferenceFront { scales, points: front, optima, certified, solves })
}

/// No worse in either criterion.
fn weakly_dominates(a: &[f64; 2], b: &[f64; 2]) -> bool {
    a[0] <= b[0] && a[1] <= b[1]
}

/// The optimum of `term` alone: plain `mw` by the exact MWT (the integer
/// program when the MWT does not certify), a criterion with a polynomial
/// exact method by it, anything else by the integer program.
fn single_optimum(points: &PointSet, term: &Term, options: &SolveOptions) -> Result<crate::Solution, BaselineError> {
    let objective = Objective::new(Combine::Sum, vec![term.clone()], Normalize::None)
        .map_err(|e| BaselineError::BadOption(e.to_string()))?;
    let plain = term.region.is_empty() && term.edge_weights.is_empty();
    let direct = match term.criterion {
        Criterion::Mw if plain => Some(Method::Mwt),
        c if plain => Method::ALL.into_iter().find(|m| m.solves_only() == Some(c)),
        _ => None,
    };
    if let Some(method) = direct {
        let s = solve_with(method, points, &objective, options)?;
        if s.certified {
            return Ok(s);
        }
    }
    solve_with(Method::Exact, points, &objective, options)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The minimizer of the weighted sum over a fixed set of candidate
    /// values (ties: the first), counting the calls.
    fn oracle(set: &[[f64; 2]]) -> impl FnMut([f64; 2]) -> Result<(usize, [f64; 2]), ()> + '_ {
        move |w| {
            let cost = |v: &[f64; 2]| w[0] * v[0] + w[1] * v[1];
            let (k, v) =
                set.iter().enumerate().min_by(|a, b| cost(a.1).total_cmp(&cost(b.1)).then(a.0.cmp(&b.0))).ok_or(())?;
            Ok((k, *v))
        }
    }

    #[test]
    fn the_sweep_finds_exactly_the_supported_extreme_points_of_a_hand_made_set() {
        // The lower-left hull of these is (0, 10), (1, 6), (3, 3), (6, 1), (10, 0).
        let set = [
            [5.0, 5.0],  // dominated
            [3.0, 3.0],  // hull corner
            [0.0, 11.0], // same f1 as the extreme, worse f2: the tie weight skips it
            [2.0, 4.5],  // on the segment (1, 6) - (3, 3): supported, not extreme
            [10.0, 0.0], // extreme
            [4.0, 2.6],  // non-dominated, above the segment (3, 3) - (6, 1): not supported
            [1.0, 6.0],  // hull corner
            [0.0, 10.0], // extreme
            [6.0, 1.0],  // hull corner
            [10.0, 0.5], // same f2 as the extreme, worse f1
        ];
        let (front, solves) = supported_points(oracle(&set)).unwrap();
        let indices: Vec<usize> = front.iter().map(|p| p.solution).collect();
        assert_eq!(indices, vec![7, 6, 1, 8, 4]);
        // One solve per point and one per hull edge: 5 + 4.
        assert_eq!(solves, 9);
    }

    #[test]
    fn a_front_of_one_point_takes_two_solves() {
        let set = [[1.0, 1.0], [2.0, 1.0], [1.0, 3.0]];
        let (front, solves) = supported_points(oracle(&set)).unwrap();
        assert_eq!((front.len(), front[0].solution, solves), (1, 0, 2));
    }

    #[test]
    fn collinear_points_give_only_the_two_extremes() {
        let set = [[0.0, 2.0], [1.0, 1.0], [2.0, 0.0]];
        let (front, solves) = supported_points(oracle(&set)).unwrap();
        let values: Vec<[f64; 2]> = front.iter().map(|p| p.values).collect();
        assert_eq!(values, vec![[0.0, 2.0], [2.0, 0.0]]);
        assert_eq!(solves, 3);
    }
}
