//! The hypervolume indicator of a front of minimized criterion vectors: the
//! measure of the region each member dominates, bounded by a reference point.
//!
//! Exact: a sweep in two dimensions (O(N log N)); in three and four, slicing
//! along the last criterion (HSO: Hypervolume by Slicing Objectives) down to
//! the two-dimensional sweep, O(N^(d-1) log N), which is ample for fronts of
//! a few hundred members. Members that do not strictly dominate the reference
//! point contribute nothing in the dimensions where they reach it.

use crate::pareto::sort::dominates;

/// The hypervolume of `front` (each vector of the reference's dimension,
/// minimized) against `reference`. Dominated and duplicate vectors may be
/// present; they add nothing.
pub fn hypervolume(front: &[Vec<f64>], reference: &[f64]) -> f64 {
    let pts: Vec<&[f64]> =
        front.iter().map(Vec::as_slice).filter(|p| p.iter().zip(reference).all(|(x, r)| x < r)).collect();
    slice(&pts, reference)
}

fn slice(pts: &[&[f64]], reference: &[f64]) -> f64 {
    let d = reference.len();
    if pts.is_empty() || d == 0 {
        return 0.0;
    }
    match d {
        1 => reference[0] - pts.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min),
        2 => sweep_2d(pts, reference),
        _ => {
            // Slices between consecutive values of the last criterion: in each,
            // the members at or below it, projected on the other criteria.
            let mut order: Vec<&[f64]> = pts.to_vec();
            order.sort_by(|a, b| a[d - 1].total_cmp(&b[d - 1]));
            let mut total = 0.0;
            let mut active: Vec<&[f64]> = Vec::with_capacity(order.len());
            for (k, p) in order.iter().enumerate() {
                let projected = &p[..d - 1];
                if !active.iter().any(|a| dominates(a, projected) || *a == projected) {
                    active.retain(|a| !dominates(projected, a));
                    active.push(projected);
                }
                let top = order.get(k + 1).map_or(reference[d - 1], |q| q[d - 1]);
                let depth = top - p[d - 1];
                if depth > 0.0 {
                    total += depth * slice(&active, &reference[..d - 1]);
                }
            }
            total
        }
    }
}

/// Two criteria: sorted by the first, each member adds the rectangle between
/// its second value and the lowest second value seen so far.
fn sweep_2d(pts: &[&[f64]], reference: &[f64]) -> f64 {
    let mut order: Vec<(f64, f64)> = pts.iter().map(|p| (p[0], p[1])).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut total = 0.0;
    let mut floor = reference[1];
    for (x, y) in order {
        if y < floor {
            total += (reference[0] - x) * (floor - y);
            floor = y;
        }
    }
    total
}

/// The reference point of trivolve's hypervolume: per criterion, the worst
/// (largest) value `w` over `values` moved out by a tenth of its magnitude,
/// `w + 0.1 |w|` (that is 1.1 x w for a positive value; by 0.1 when w is 0).
pub fn reference_point<'a>(values: impl IntoIterator<Item = &'a [f64]>, dims: usize) -> Vec<f64> {
    let mut worst = vec![f64::NEG_INFINITY; dims];
    for v in values {
        for (w, x) in worst.iter_mut().zip(v) {
            *w = w.max(*x);
        }
    }
    worst
        .into_iter()
        .map(|w| {
            if !w.is_finite() {
                1.0
            } else if w == 0.0 {
                0.1
            } else {
                w + 0.1 * w.abs()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// Inclusion-exclusion over every subset: the union of the boxes
    /// [p, r] measured exactly (small fronts only).
    fn brute_force(front: &[Vec<f64>], r: &[f64]) -> f64 {
        let n = front.len();
        let mut total = 0.0;
        for mask in 1u32..(1 << n) {
            let mut corner = vec![f64::NEG_INFINITY; r.len()];
            for (i, p) in front.iter().enumerate() {
                if mask & (1 << i) != 0 {
                    for (c, x) in corner.iter_mut().zip(p) {
                        *c = c.max(*x);
                    }
                }
            }
            let vol: f64 = corner.iter().zip(r).map(|(c, r)| (r - c).max(0.0)).product();
            total += if mask.count_ones() % 2 == 1 { vol } else { -vol };
        }
        total
    }

    #[test]
    fn hand_computed_fronts_in_two_and_three_dimensions() {
        // Staircase (1,3), (2,2), (3,1) against (4,4): 3 + 2 + 1 = 6.
        let f2 = vec![vec![1.0, 3.0], vec![2.0, 2.0], vec![3.0, 1.0]];
        assert_eq!(hypervolume(&f2, &[4.0, 4.0]), 6.0);
        // A dominated member and one beyond the reference add nothing.
        let mut more = f2.clone();
        more.push(vec![3.0, 3.0]);
        more.push(vec![0.5, 5.0]);
        assert_eq!(hypervolume(&more, &[4.0, 4.0]), 6.0);
        // (1,1,1) alone against (2,2,2): 1; with (0,0,1.5): 1 + 4*0.5 - 1*0.5 = 2.5.
        assert_eq!(hypervolume(&[vec![1.0, 1.0, 1.0]], &[2.0, 2.0, 2.0]), 1.0);
        let f3 = vec![vec![1.0, 1.0, 1.0], vec![0.0, 0.0, 1.5]];
        assert_eq!(hypervolume(&f3, &[2.0, 2.0, 2.0]), 2.5);
    }

    #[test]
    fn exact_hypervolume_equals_inclusion_exclusion_on_random_small_fronts() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for case in 0..300 {
            let d = 2 + case % 3;
            let n = rng.random_range(1..=9);
            // Coarse values make ties and duplicates common.
            let front: Vec<Vec<f64>> =
                (0..n).map(|_| (0..d).map(|_| rng.random_range(0..8) as f64 * 0.25 - 0.5).collect()).collect();
            let r = vec![1.5; d];
            let (fast, slow) = (hypervolume(&front, &r), brute_force(&front, &r));
            assert!((fast - slow).abs() <= 1e-9 * slow.abs().max(1.0), "case {case}: {fast} vs {slow}: {front:?}");
        }
    }

    #[test]
    fn the_reference_point_is_a_tenth_beyond_the_worst_value() {
        let v = [vec![1.0, -1.0], vec![2.0, -0.5]];
        assert_eq!(reference_point(v.iter().map(Vec::as_slice), 2), vec![2.2, -0.45]);
    }
}
