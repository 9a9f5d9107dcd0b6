//! Pareto dominance, NSGA-II's fast non-dominated sorting and crowding
//! distance, over vectors of criterion values each oriented for minimization.
//!
//! Pure functions of the values: no randomness, ties broken by index, so the
//! selection built on them is deterministic.

use std::cmp::Ordering;

use crate::pareto::hypervolume::{hypervolume, reference_point};

/// Whether `a` dominates `b`: no worse in every criterion and better in one
/// (all criteria minimized).
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    let mut better = false;
    for (x, y) in a.iter().zip(b) {
        match x.total_cmp(y) {
            Ordering::Greater => return false,
            Ordering::Less => better = true,
            Ordering::Equal => {}
        }
    }
    better
}

/// Deb et al.'s fast non-dominated sort: the fronts in order, front 0 the
/// non-dominated vectors; each front's indices ascending. O(M N^2).
pub fn non_dominated_sort(values: &[Vec<f64>]) -> Vec<Vec<usize>> {
    let n = values.len();
    let mut dominated_by_me: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut count = vec![0usize; n];
    for i in 0..n {
        for j in i + 1..n {
            if dominates(&values[i], &values[j]) {
                dominated_by_me[i].push(j);
                count[j] += 1;
            } else if dominates(&values[j], &values[i]) {
                dominated_by_me[j].push(i);
                count[i] += 1;
            }
        }
    }
    let mut fronts = Vec::new();
    let mut current: Vec<usize> = (0..n).filter(|&i| count[i] == 0).collect();
    while !current.is_empty() {
        let mut next = Vec::new();
        for &i in &current {
            for &j in &dominated_by_me[i] {
                count[j] -= 1;
                if count[j] == 0 {
                    next.push(j);
                }
            }
        }
        next.sort_unstable();
        fronts.push(std::mem::replace(&mut current, next));
    }
    fronts
}

/// The rank (front number) of every vector, from [`non_dominated_sort`].
pub fn ranks(fronts: &[Vec<usize>], n: usize) -> Vec<usize> {
    let mut rank = vec![0; n];
    for (r, front) in fronts.iter().enumerate() {
        for &i in front {
            rank[i] = r;
        }
    }
    rank
}

/// NSGA-II's crowding distance of each member of `front` (indices into
/// `values`), in `front`'s order: per criterion, the extremes get infinity
/// and the others the normalized gap between their neighbours, summed.
pub fn crowding_distance(values: &[Vec<f64>], front: &[usize]) -> Vec<f64> {
    let n = front.len();
    let mut distance = vec![0.0; n];
    if n == 0 {
        return distance;
    }
    let m = values[front[0]].len();
    // Per criterion (a closure: the index serves every member's vector).
    (0..m).for_each(|c| {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| values[front[a]][c].total_cmp(&values[front[b]][c]).then(a.cmp(&b)));
        let (lo, hi) = (values[front[order[0]]][c], values[front[order[n - 1]]][c]);
        distance[order[0]] = f64::INFINITY;
        distance[order[n - 1]] = f64::INFINITY;
        if hi > lo {
            for k in 1..n.saturating_sub(1) {
                let gap = values[front[order[k + 1]]][c] - values[front[order[k - 1]]][c];
                distance[order[k]] += gap / (hi - lo);
            }
        }
    });
    distance
}

/// The indices of the non-dominated vectors among `values`, with
/// duplicates (equal to 1e-9 relative) kept once (the first), ascending.
/// A copy that differs in the last bits does not dominate its original:
/// else a vector and its slightly better copy would remove each other.
pub fn non_dominated(values: &[Vec<f64>]) -> Vec<usize> {
    (0..values.len())
        .filter(|&i| {
            !values.iter().enumerate().any(|(j, v)| {
                let copy = same(v, &values[i]);
                (dominates(v, &values[i]) && !copy) || (j < i && copy)
            })
        })
        .collect()
}

/// Vectors equal to 1e-9 relative in every criterion (the tolerance of
/// `trivolve_baselines::costs_agree`): the same triangulation with its
/// triangles in another order sums its criteria in another order, and
/// differs in the last bits; such copies count once.
pub(crate) fn same(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1e-3))
}

/// How survival truncates the first front that does not fit whole.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Selection {
    /// NSGA-II: the members of largest crowding distance stay.
    #[default]
    Crowding,
    /// Indicator-based, in the manner of SMS-EMOA (Beume, Naujoks and Emmerich
    /// 2007): the member whose exclusive hypervolume contribution is least
    /// leaves, one at a time, the contributions measured afresh after each;
    /// the best member of each criterion always stays.
    Hypervolume,
}

impl Selection {
    /// Every selection, the default first.
    pub const ALL: [Selection; 2] = [Selection::Crowding, Selection::Hypervolume];

    /// Its name, as specs spell it (`crowding`, `hypervolume`).
    pub fn name(self) -> &'static str {
        match self {
            Selection::Crowding => "crowding",
            Selection::Hypervolume => "hypervolume",
        }
    }
}

/// NSGA-II's survival: the `keep` best of `values` by (rank, crowding
/// distance descending, index), with bit-for-bit copies of an earlier vector
/// placed after every distinct one (so copies never crowd out diversity).
/// Copies that differ in the last bits stay (unlike [`non_dominated`]'s):
/// measured on 100 uniform points under (mw, mamis), treating them as
/// copies here too gave a smaller front for ten times the local search work.
/// Returns the chosen indices in that order.
pub fn survivors(values: &[Vec<f64>], keep: usize) -> Vec<usize> {
    survivors_by(values, keep, Selection::Crowding)
}

/// [`survivors`] with the first front that does not fit whole truncated as
/// `selection` says ([`Selection::Crowding`]: that very function). Under
/// [`Selection::Hypervolume`] the truncated front's survivors are ordered by
/// their exclusive contribution, largest first (the criteria's best first).
pub fn survivors_by(values: &[Vec<f64>], keep: usize, selection: Selection) -> Vec<usize> {
    let n = values.len();
    let identical = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| x.total_cmp(y) == Ordering::Equal);
    let duplicate: Vec<bool> = (0..n).map(|i| (0..i).any(|j| identical(&values[j], &values[i]))).collect();
    let distinct: Vec<usize> = (0..n).filter(|&i| !duplicate[i]).collect();
    let distinct_values: Vec<Vec<f64>> = distinct.iter().map(|&i| values[i].clone()).collect();
    let mut chosen = Vec::with_capacity(keep);
    for front in non_dominated_sort(&distinct_values) {
        if chosen.len() >= keep {
            break;
        }
        let room = keep - chosen.len();
        if selection == Selection::Hypervolume && front.len() > room {
            chosen.extend(hypervolume_truncation(&distinct_values, &front, room).into_iter().map(|i| distinct[i]));
            break;
        }
        let crowd = crowding_distance(&distinct_values, &front);
        let mut order: Vec<usize> = (0..front.len()).collect();
        order.sort_by(|&a, &b| crowd[b].total_cmp(&crowd[a]).then(front[a].cmp(&front[b])));
        chosen.extend(order.into_iter().map(|k| distinct[front[k]]).take(room));
    }
    chosen.extend((0..n).filter(|&i| duplicate[i]).take(keep.saturating_sub(chosen.len())));
    chosen
}

/// The `room` members of `front` (indices into `values`, one non-dominated
/// front) that SMS-EMOA's truncation keeps: while too many, the member with
/// the least exclusive hypervolume contribution leaves (ties: the later
/// index), against the reference point of the front's worst values
/// ([`reference_point`]); each criterion's best member (the first on ties)
/// is never removed. Returned by contribution, largest first, then index.
/// Each round computes every contribution exactly, `O(n)` hypervolumes.
fn hypervolume_truncation(values: &[Vec<f64>], front: &[usize], room: usize) -> Vec<usize> {
    let Some(&first) = front.first() else { return Vec::new() };
    let dims = values[first].len();
    let point = reference_point(front.iter().map(|&i| values[i].as_slice()), dims);
    let protected: Vec<usize> = (0..dims)
        .filter_map(|c| front.iter().copied().min_by(|&a, &b| values[a][c].total_cmp(&values[b][c]).then(a.cmp(&b))))
        .collect();
    let mut alive: Vec<usize> = front.to_vec();
    let contributions = |alive: &[usize]| -> Vec<f64> {
        let all: Vec<Vec<f64>> = alive.iter().map(|&i| values[i].clone()).collect();
        let total = hypervolume(&all, &point);
        (0..alive.len())
            .map(|k| {
                if protected.contains(&alive[k]) {
                    return f64::INFINITY;
                }
                let without: Vec<Vec<f64>> =
                    all.iter().enumerate().filter(|&(j, _)| j != k).map(|(_, v)| v.clone()).collect();
                total - hypervolume(&without, &point)
            })
            .collect()
    };
    while alive.len() > room {
        let c = contributions(&alive);
        // The least contribution; on ties the later member leaves.
        let worst = (0..alive.len()).min_by(|&a, &b| c[a].total_cmp(&c[b]).then(b.cmp(&a))).unwrap_or(0);
        alive.remove(worst);
    }
    let c = contributions(&alive);
    let mut order: Vec<usize> = (0..alive.len()).collect();
    order.sort_by(|&a, &b| c[b].total_cmp(&c[a]).then(alive[a].cmp(&alive[b])));
    order.into_iter().map(|k| alive[k]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dominance_needs_one_strict_improvement() {
        assert!(dominates(&[1.0, 2.0], &[1.0, 3.0]));
        assert!(!dominates(&[1.0, 2.0], &[1.0, 2.0]));
        assert!(!dominates(&[1.0, 4.0], &[2.0, 3.0]));
    }

    #[test]
    fn crowding_marks_extremes_infinite_and_sums_normalized_gaps() {
        let v = vec![vec![0.0, 4.0], vec![1.0, 2.0], vec![4.0, 0.0]];
        let d = crowding_distance(&v, &[0, 1, 2]);
        assert!(d[0].is_infinite() && d[2].is_infinite());
        assert!((d[1] - 2.0).abs() < 1e-12, "{d:?}");
    }

    #[test]
    fn copies_that_differ_in_the_last_bits_count_once() {
        // Neither dominates the other, yet they are one triangulation.
        let v = vec![
            vec![33.563872, -5162.0],
            vec![33.563872 * (1.0 - 1e-15), -5162.0 * (1.0 - 1e-15)],
            vec![34.0, -5163.0],
        ];
        assert!(!dominates(&v[0], &v[1]) && !dominates(&v[1], &v[0]));
        assert_eq!(non_dominated(&v), vec![0, 2]);
        // A copy better in the last bits, after its original: the original stays, alone.
        let w = vec![vec![1.0, 1.0], vec![1.0 - 1e-15, 1.0]];
        assert!(dominates(&w[1], &w[0]));
        assert_eq!(non_dominated(&w), vec![0]);
        assert!(!same(&[1.0, 2.0], &[1.0 + 1e-6, 2.0]));
    }

    #[test]
    fn hypervolume_truncation_drops_the_least_exclusive_contribution_and_keeps_the_extremes() {
        // One front: (0, 10), (1, 5), (1.1, 4.9), (5, 1), (10, 0). (1.1, 4.9)
        // adds the least area beside (1, 5); the extremes stay.
        let v = vec![vec![0.0, 10.0], vec![1.0, 5.0], vec![1.1, 4.9], vec![5.0, 1.0], vec![10.0, 0.0]];
        let kept = survivors_by(&v, 4, Selection::Hypervolume);
        assert_eq!(kept.len(), 4);
        assert!(!kept.contains(&2), "{kept:?}");
        assert_eq!(&kept[..2], &[0, 4], "the extremes first: {kept:?}");
        // Down to two: only the extremes.
        let mut two = survivors_by(&v, 2, Selection::Hypervolume);
        two.sort_unstable();
        assert_eq!(two, vec![0, 4]);
        // A front that fits whole, and dominated members after it, as NSGA-II orders them.
        let mut w = v.clone();
        w.push(vec![11.0, 11.0]);
        assert_eq!(survivors_by(&w, 6, Selection::Hypervolume), survivors(&w, 6));
    }

    #[test]
    fn survivors_prefer_distinct_members() {
        let v = vec![vec![0.0, 1.0], vec![0.0, 1.0], vec![1.0, 0.0], vec![2.0, 2.0]];
        assert_eq!(survivors(&v, 3), vec![0, 2, 3]);
        assert_eq!(survivors(&v, 4), vec![0, 2, 3, 1]);
    }
}
