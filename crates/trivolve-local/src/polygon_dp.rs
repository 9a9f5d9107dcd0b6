//! The `O(k^3)` dynamic program over triangulations of a simple polygon.
//!
//! The polygon's vertices are `0..k` in counter-clockwise order; the caller
//! says which diagonals `(i, j)` may be used and what each triangle and each
//! diagonal costs, so the same program serves the convex-position optimum
//! (every diagonal usable; a triangle is usable when it is not degenerate)
//! and the faces of the LMT-skeleton (diagonals from the surviving candidate
//! edges that lie inside the face). The triangle on the base edge
//! `(0, k - 1)` has some apex `m`, which splits the polygon into the
//! sub-polygons `0..=m` and `m..=k-1`; recursively, `best(i, j)` is the best
//! triangulation of the sub-polygon `i..=j` cut off by diagonal `(i, j)`.
//!
//! Two cost algebras:
//! - [`additive`]: the cost is a sum over triangles and diagonals (any sum of
//!   sum-criteria: weight, angle sums, radius sums, weighted, in regions);
//! - [`bottleneck`]: the cost is the largest "badness" over the items a
//!   criterion counts (an extreme criterion: min-max angle, max-min angle as
//!   the max of negated angles, ...), where items outside the criterion's
//!   region do not count and a triangulation that counts no item at all has
//!   badness 0 (the criteria crate's "an empty extreme is 0"). That rule is
//!   not monotone, so each sub-polygon keeps two values: the best over all its
//!   triangulations (empty counting as -infinity) and the best over those that
//!   count at least one item.
//!
//! Ties keep the smallest apex, so the result is deterministic.

/// The best triangulation of polygon `0..k` under an additive cost.
///
/// `chord(i, j)` (for `i < j` not adjacent, `(i, j) != (0, k - 1)`) is the
/// cost of diagonal `(i, j)`, or `None` when it cannot be used; `tri(i, m, j)`
/// (for `i < m < j`) is the cost of triangle `(i, m, j)`, or `None` when it
/// cannot be used. Returns the minimum total of the diagonals and triangles
/// used and the triangles, as polygon positions in counter-clockwise order;
/// `None` when no triangulation uses only usable pieces.
pub fn additive(
    k: usize,
    chord: impl Fn(usize, usize) -> Option<f64>,
    tri: impl Fn(usize, usize, usize) -> Option<f64>,
) -> Option<(f64, Vec<[usize; 3]>)> {
    if k < 3 {
        return None;
    }
    let idx = |i: usize, j: usize| i * k + j;
    let mut cc = vec![f64::NAN; k * k];
    for i in 0..k {
        for j in i + 2..k {
            if (i, j) != (0, k - 1) {
                if let Some(c) = chord(i, j) {
                    cc[idx(i, j)] = c;
                }
            }
        }
    }
    let mut best = vec![f64::INFINITY; k * k];
    let mut apex = vec![u32::MAX; k * k];
    for i in 0..k - 1 {
        best[idx(i, i + 1)] = 0.0;
    }
    for len in 2..k {
        for i in 0..k - len {
            let j = i + len;
            if (i, j) != (0, k - 1) && cc[idx(i, j)].is_nan() {
                continue;
            }
            let (mut b, mut arg) = (f64::INFINITY, u32::MAX);
            for m in i + 1..j {
                let left = if m == i + 1 { 0.0 } else { best[idx(i, m)] + cc[idx(i, m)] };
                let right = if j == m + 1 { 0.0 } else { best[idx(m, j)] + cc[idx(m, j)] };
                // NaN (unusable diagonal) and infinity (no triangulation) both fail.
                if !(left + right).is_finite() {
                    continue;
                }
                let Some(t) = tri(i, m, j) else { continue };
                let total = left + right + t;
                if total < b {
                    b = total;
                    arg = m as u32;
                }
            }
            best[idx(i, j)] = b;
            apex[idx(i, j)] = arg;
        }
    }
    let total = best[idx(0, k - 1)];
    if !total.is_finite() {
        return None;
    }
    let mut tris = Vec::with_capacity(k - 2);
    let mut stack = vec![(0usize, k - 1)];
    while let Some((i, j)) = stack.pop() {
        if j <= i + 1 {
            continue;
        }
        let m = apex[idx(i, j)] as usize;
        tris.push([i, m, j]);
        stack.push((i, m));
        stack.push((m, j));
    }
    Some((total, tris))
}

/// The best triangulation of polygon `0..k` with one more point, position
/// `k`, strictly inside it, under an additive cost, in `O(k^3)`.
///
/// The inner point's neighbours `u_1 < ... < u_d` (polygon positions) cut
/// the polygon into fans: each consecutive pair (cyclically) spans the
/// triangle `(u_a, u_{a+1}, k)` and the pocket of positions `u_a ..= u_{a+1}`
/// (counter-clockwise, wrapping past `k - 1`) cut off by the chord
/// `(u_a, u_{a+1})`, triangulated like [`additive`]'s sub-polygons. A table
/// over the cyclic intervals holds every pocket's optimum; a chain DP over
/// the neighbours, started at each possible smallest neighbour, picks them.
///
/// `chord(i, j)` (`i < j < k`, not adjacent on the cycle) is the cost of
/// diagonal `(i, j)` or `None`; `spoke(i)` the cost of the edge from `i` to
/// the inner point or `None`; `tri(a, b, c)` (counter-clockwise positions,
/// the inner point as `k`) the cost of a triangle or `None`. Returns the
/// total of the diagonals, spokes and triangles used, and the triangles.
/// Ties keep the smallest choice, so the result is deterministic.
pub fn additive_around(
    k: usize,
    chord: impl Fn(usize, usize) -> Option<f64>,
    spoke: impl Fn(usize) -> Option<f64>,
    tri: impl Fn(usize, usize, usize) -> Option<f64>,
) -> Option<(f64, Vec<[usize; 3]>)> {
    if k < 3 {
        return None;
    }
    // A cyclic interval: its first position and its length (1..k).
    let at = |i: usize, len: usize| i * k + len;
    let pos = |i: usize, d: usize| (i + d) % k;
    // Chord costs by cyclic pair; NaN: unusable.
    let mut cc = vec![f64::NAN; k * k];
    for i in 0..k {
        for j in i + 2..k {
            if (i, j) != (0, k - 1) {
                if let Some(c) = chord(i, j) {
                    cc[i * k + j] = c;
                    cc[j * k + i] = c;
                }
            }
        }
    }
    let chord_of = |i: usize, j: usize| cc[i * k + j];
    // pocket[at(i, len)]: best triangulation of positions i..=i+len (cyclic)
    // under the chord (i, i + len), the chord not counted; +inf if none.
    let mut pocket = vec![f64::INFINITY; k * (k + 1)];
    let mut apex = vec![u32::MAX; k * (k + 1)];
    for i in 0..k {
        pocket[at(i, 1)] = 0.0;
    }
    // A piece from i to j (cyclic length len): 0 for a side, else the pocket
    // and its chord; NaN or inf when unusable.
    let piece = |pocket: &[f64], i: usize, len: usize| -> f64 {
        if len == 1 {
            0.0
        } else {
            pocket[at(i, len)] + chord_of(i, pos(i, len))
        }
    };
    for len in 2..k - 1 {
        for i in 0..k {
            let j = pos(i, len);
            if chord_of(i, j).is_nan() {
                continue;
            }
            let (mut b, mut arg) = (f64::INFINITY, u32::MAX);
            for d in 1..len {
                let m = pos(i, d);
                let lr = piece(&pocket, i, d) + piece(&pocket, m, len - d);
                if !lr.is_finite() {
                    continue;
                }
                let Some(t) = tri(i, m, j) else { continue };
                if lr + t < b {
                    b = lr + t;
                    arg = m as u32;
                }
            }
            pocket[at(i, len)] = b;
            apex[at(i, len)] = arg;
        }
    }
    // fan(i, len): the triangle (i, i + len, inner) with the pocket behind it.
    let fan = |pocket: &[f64], i: usize, len: usize| -> f64 {
        let p = piece(pocket, i, len);
        if !p.is_finite() {
            return f64::INFINITY;
        }
        match tri(i, pos(i, len), k) {
            Some(t) => p + t,
            None => f64::INFINITY,
        }
    };
    let spokes: Vec<f64> = (0..k).map(|i| spoke(i).unwrap_or(f64::NAN)).collect();
    let (mut best, mut best_chain): (f64, Vec<usize>) = (f64::INFINITY, Vec::new());
    let mut g = vec![f64::INFINITY; k];
    let mut from = vec![usize::MAX; k];
    for s in 0..k {
        if spokes[s].is_nan() {
            continue;
        }
        // g[j]: the best chain of neighbours s < ... < j (positions), spokes included.
        g[s] = spokes[s];
        for j in s + 1..k {
            g[j] = f64::INFINITY;
            from[j] = usize::MAX;
            if spokes[j].is_nan() {
                continue;
            }
            for i in s..j {
                if !g[i].is_finite() {
                    continue;
                }
                let v = g[i] + fan(&pocket, i, j - i) + spokes[j];
                if v < g[j] {
                    g[j] = v;
                    from[j] = i;
                }
            }
        }
        for (j, &gj) in g.iter().enumerate().skip(s + 1) {
            if !gj.is_finite() {
                continue;
            }
            let total = gj + fan(&pocket, j, k - (j - s));
            if total < best {
                best = total;
                let mut chain = vec![j];
                let mut at_j = j;
                while at_j != s {
                    at_j = from[at_j];
                    chain.push(at_j);
                }
                chain.reverse();
                best_chain = chain;
            }
        }
    }
    if !best.is_finite() {
        return None;
    }
    let mut tris = Vec::with_capacity(k);
    let mut stack: Vec<(usize, usize)> = Vec::new();
    for (a, &i) in best_chain.iter().enumerate() {
        let j = best_chain[(a + 1) % best_chain.len()];
        tris.push([i, j, k]);
        stack.push((i, (j + k - i) % k));
    }
    while let Some((i, len)) = stack.pop() {
        if len <= 1 {
            continue;
        }
        let m = apex[at(i, len)] as usize;
        tris.push([i, m, pos(i, len)]);
        let d = (m + k - i) % k;
        stack.push((i, d));
        stack.push((m, len - d));
    }
    Some((best, tris))
}

/// The badness of a piece (a triangle with its new diagonals, or the fixed
/// boundary): the largest badness of the items it counts, or `None` when it
/// counts no item.
pub type Badness = Option<f64>;

#[derive(Clone, Copy)]
struct Two {
    /// Best over all triangulations; -inf when one counts nothing.
    any: f64,
    /// Best over the triangulations that count at least one item; +inf if none.
    ne: f64,
}

impl Two {
    const EMPTY: Two = Two { any: f64::NEG_INFINITY, ne: f64::INFINITY };
    const INFEASIBLE: Two = Two { any: f64::INFINITY, ne: f64::INFINITY };

    fn of(b: Badness) -> Two {
        match b {
            Some(v) => Two { any: v, ne: v },
            None => Two::EMPTY,
        }
    }

    /// Several independent parts together: which part is forced non-empty
    /// when the whole must be (`Some(index)`), for the `ne` value.
    fn combine(parts: &[Two]) -> (Two, usize) {
        let any = parts.iter().fold(f64::NEG_INFINITY, |m, p| m.max(p.any));
        let (mut ne, mut which) = (f64::INFINITY, 0);
        for (x, p) in parts.iter().enumerate() {
            let others =
                parts.iter().enumerate().filter(|&(y, _)| y != x).fold(f64::NEG_INFINITY, |m, (_, q)| m.max(q.any));
            let v = p.ne.max(others);
            if v < ne {
                ne = v;
                which = x;
            }
        }
        (Two { any, ne }, which)
    }
}

/// The best triangulation of polygon `0..k` under a bottleneck cost: the
/// largest badness over the counted items, 0 when nothing is counted.
///
/// `chord(i, j)` says whether diagonal `(i, j)` is usable; `local(i, m, j)`
/// is the badness of triangle `(i, m, j)` together with whichever of its
/// sides `(i, m)`, `(m, j)` are diagonals (`Some(None)`: usable, counts
/// nothing; `None`: unusable); `fixed` is the badness of what every
/// triangulation has (the polygon's sides). Returns the optimal value and the
/// triangles.
pub fn bottleneck(
    k: usize,
    chord: impl Fn(usize, usize) -> bool,
    local: impl Fn(usize, usize, usize) -> Option<Badness>,
    fixed: Badness,
) -> Option<(f64, Vec<[usize; 3]>)> {
    if k < 3 {
        return None;
    }
    let idx = |i: usize, j: usize| i * k + j;
    let mut ok = vec![false; k * k];
    for i in 0..k {
        for j in i + 1..k {
            ok[idx(i, j)] = j == i + 1 || (i, j) == (0, k - 1) || chord(i, j);
        }
    }
    let mut val = vec![Two::INFEASIBLE; k * k];
    // Per cell: the apex for `any`, and the apex and forced part for `ne`.
    let mut arg_any = vec![u32::MAX; k * k];
    let mut arg_ne = vec![(u32::MAX, 0u8); k * k];
    for i in 0..k - 1 {
        val[idx(i, i + 1)] = Two::EMPTY;
    }
    for len in 2..k {
        for i in 0..k - len {
            let j = i + len;
            if !ok[idx(i, j)] {
                continue;
            }
            let mut cell = Two::INFEASIBLE;
            let (mut a_any, mut a_ne) = (u32::MAX, (u32::MAX, 0u8));
            for m in i + 1..j {
                if !ok[idx(i, m)] || !ok[idx(m, j)] {
                    continue;
                }
                let (l, r) = (val[idx(i, m)], val[idx(m, j)]);
                if l.any == f64::INFINITY || r.any == f64::INFINITY {
                    continue;
                }
                let Some(b) = local(i, m, j) else { continue };
                let (c, which) = Two::combine(&[l, r, Two::of(b)]);
                if c.any < cell.any {
                    cell.any = c.any;
                    a_any = m as u32;
                }
                if c.ne < cell.ne {
                    cell.ne = c.ne;
                    a_ne = (m as u32, which as u8);
                }
            }
            val[idx(i, j)] = cell;
            arg_any[idx(i, j)] = a_any;
            arg_ne[idx(i, j)] = a_ne;
        }
    }
    let root = val[idx(0, k - 1)];
    if root.any == f64::INFINITY {
        return None;
    }
    let (total, which) = Two::combine(&[root, Two::of(fixed)]);
    // The empty choice has badness 0; a non-empty one its `ne` value.
    let (value, root_needs_ne) =
        if total.any == f64::NEG_INFINITY && total.ne >= 0.0 { (0.0, false) } else { (total.ne, which == 0) };
    let mut tris = Vec::with_capacity(k - 2);
    let mut stack = vec![(0usize, k - 1, root_needs_ne)];
    while let Some((i, j, need_ne)) = stack.pop() {
        if j <= i + 1 {
            continue;
        }
        let (m, forced) = if need_ne {
            let (m, w) = arg_ne[idx(i, j)];
            (m as usize, Some(w))
        } else {
            (arg_any[idx(i, j)] as usize, None)
        };
        tris.push([i, m, j]);
        stack.push((i, m, forced == Some(0)));
        stack.push((m, j, forced == Some(1)));
    }
    Some((value, tris))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn additive_dp_counts_catalan_many_choices_and_finds_the_cheapest() {
        // Hexagon, every diagonal usable; diagonal cost i + j, triangles free:
        // the cheapest uses the fan from vertex 0 (diagonals 0-2, 0-3, 0-4).
        let (cost, tris) = additive(6, |i, j| Some((i + j) as f64), |_, _, _| Some(0.0)).unwrap();
        assert_eq!(cost, 9.0);
        assert_eq!(tris.len(), 4);
        assert!(tris.iter().all(|t| t.contains(&0)));
    }

    #[test]
    fn bottleneck_prefers_a_counted_item_over_an_empty_count_only_when_better() {
        // Square 0..4, diagonals 0-2 (badness -1) or 1-3 (counts nothing).
        let local = |i: usize, m: usize, j: usize| -> Option<Badness> {
            Some(if (i, m, j) == (0, 1, 2) || (i, m, j) == (0, 2, 3) { Some(-1.0) } else { None })
        };
        let (v, tris) = bottleneck(4, |_, _| true, local, None).unwrap();
        assert_eq!(v, -1.0);
        assert!(tris.contains(&[0, 1, 2]));
        // With positive badness, counting nothing (value 0) is better.
        let local = |i: usize, m: usize, j: usize| -> Option<Badness> {
            Some(if (i, m, j) == (0, 1, 2) || (i, m, j) == (0, 2, 3) { Some(1.0) } else { None })
        };
        let (v, tris) = bottleneck(4, |_, _| true, local, None).unwrap();
        assert_eq!(v, 0.0);
        assert!(tris.contains(&[0, 1, 3]));
    }
}
