//! The reference front of two criteria (feature `exact`) against the
//! enumeration oracle: on sets small enough to enumerate every
//! triangulation, the sweep finds every corner of the lower-left convex
//! hull of all criterion vectors, nothing off it, each point a real,
//! non-dominated triangulation, and the front holds each criterion's
//! certified optimum.

#![cfg(feature = "exact")]

use trivolve_baselines::{exact_supported_front, for_each_triangulation, SolveOptions};
use trivolve_criteria::{Combine, Criterion, Evaluator, Normalize, Objective, Term};
use trivolve_geom::{delaunay, generate, PointSet};

/// Every triangulation's oriented, normalized values under `terms`, as
/// `exact_supported_front` normalizes them.
fn all_values(points: &PointSet, terms: &[Term; 2]) -> Vec<[f64; 2]> {
    let objective = Objective::new(Combine::Sum, terms.to_vec(), Normalize::Reference).unwrap();
    let eval = Evaluator::with_reference(&objective, &delaunay(points));
    let c = eval.coefficients().to_vec();
    let mut out = Vec::new();
    for_each_triangulation(points, |t| {
        let v = eval.term_values(t);
        out.push([v[0] * c[0], v[1] * c[1]]);
    })
    .unwrap();
    out
}

/// The corners of the lower-left convex hull of `values`, from the best in
/// the first criterion to the best in the second; a point within `tol` of
/// the chord of its neighbours is not a corner.
fn hull_corners(values: &[[f64; 2]], tol: f64) -> Vec<[f64; 2]> {
    let mut sorted = values.to_vec();
    sorted.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let mut hull: Vec<[f64; 2]> = Vec::new();
    for p in sorted {
        // Only points that improve the second criterion can be on the chain.
        if hull.last().is_some_and(|l| p[1] >= l[1]) {
            continue;
        }
        while hull.len() >= 2 {
            let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
            // b stays a corner only if it lies strictly below the chord a-p.
            let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
            if cross <= tol {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(p);
    }
    hull
}

fn close(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() <= 1e-9 * a[0].abs().max(1.0) && (a[1] - b[1]).abs() <= 1e-9 * a[1].abs().max(1.0)
}

#[test]
fn the_sweep_finds_every_supported_corner_of_the_enumerated_front() {
    for seed in 1..=3 {
        let points = PointSet::new(generate::uniform(9, seed)).unwrap().points;
        for other in [Criterion::Mamis, Criterion::Mimas, Criterion::Msr] {
            let terms = [Term::new(Criterion::Mw), Term::new(other)];
            let front = exact_supported_front(&points, &terms, &SolveOptions::default()).unwrap();
            let case = format!("seed {seed}, mw and {}", other.code());
            assert!(front.certified, "{case}");
            let values = all_values(&points, &terms);
            let found: Vec<[f64; 2]> = front.points.iter().map(|p| p.values).collect();
            // Every point is a triangulation's, none dominated by any triangulation.
            for p in &found {
                assert!(values.iter().any(|v| close(*v, *p)), "{case}: {p:?} is no triangulation's");
                let dominated = values.iter().any(|v| {
                    v[0] <= p[0] - 1e-9 && v[1] <= p[1] + 1e-12 || v[1] <= p[1] - 1e-9 && v[0] <= p[0] + 1e-12
                });
                assert!(!dominated, "{case}: {p:?} is dominated");
            }
            // No front member dominates another, and they are sorted by the first criterion.
            for w in found.windows(2) {
                assert!(w[0][0] < w[1][0] && w[0][1] > w[1][1], "{case}: {found:?}");
            }
            // Every corner of the hull is found (the corners within 1e-7 of a
            // chord are too flat for the solver's 1e-9 gap to tell apart).
            for corner in hull_corners(&values, 1e-7) {
                assert!(found.iter().any(|p| close(*p, corner)), "{case}: corner {corner:?} missing from {found:?}");
            }
            // The extremes are the certified optima of each criterion alone.
            for (c, optimum) in front.optima.iter().enumerate() {
                assert!(optimum.certified, "{case}");
                let best = values.iter().map(|v| v[c]).fold(f64::INFINITY, f64::min);
                assert!((optimum.point.values[c] - best).abs() <= 1e-9 * best.abs(), "{case}: criterion {c}");
            }
            let (first, last) = (found[0], found[found.len() - 1]);
            assert!((first[0] - front.optima[0].point.values[0]).abs() <= 1e-9, "{case}");
            assert!((last[1] - front.optima[1].point.values[1]).abs() <= 1e-9, "{case}");
        }
    }
}
