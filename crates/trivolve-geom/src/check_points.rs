//! Check points of a terrain: samples `(x, y, z)` of the surface besides the
//! vertices, at which the piecewise-linear interpolation error of a
//! triangulation is measured (the criteria `ipe` and `maxipe` of
//! `trivolve-criteria`). This module makes the one geometric decision they
//! need, *which triangle holds a check point*, exactly and canonically.
//!
//! # Which triangle holds a check point
//!
//! A check point `p` that coincides with a vertex is held by no triangle: its
//! interpolated height is the vertex's in every triangulation
//! ([`CheckPoints::vertex`]). Any other check point is held by exactly one
//! triangle of every triangulation of the region that contains it, decided by
//! simulation of simplicity: `p` is moved by `(e, e^2)` for an infinitely
//! small `e > 0`; the moved point lies on no line through two points of the
//! set, so it is strictly inside exactly one triangle, and that triangle holds
//! `p`. Where the moved point leaves the region (`p` on a boundary edge: a hull
//! edge or a domain's boundary), `p` is held by the triangle on that edge,
//! which contains `p` moved by `(-e, -e^2)`. The rule depends only on the
//! triangle and its boundary edges, never on slot numbers or a walk's
//! history, so a full location ([`Triangulation::check_points_in`]) and the
//! update of one flip ([`PointSet::check_point_left_of`] on the new
//! diagonal) always agree. Every orientation is `robust`'s exact one (on the
//! set's exactly scaled coordinates); the perturbation's sign is a comparison
//! of coordinates, also exact.
//!
//! A check point outside the region (outside the hull or the domain's
//! boundary, or in a hole) is held by no triangle
//! ([`Triangulation::check_point_owners`] finds them, for an error).

use std::collections::HashMap;
use std::sync::Arc;

use crate::{Point, PointSet, Triangulation, NONE};

/// Why a list of check points was refused. Indices are positions in the list given.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CheckPointError {
    /// A coordinate or height is NaN or infinite.
    #[error("check point {index} is not three finite numbers ({x}, {y}, {z})")]
    NotFinite {
        /// The check point's index.
        index: usize,
        /// Its `x` as given.
        x: f64,
        /// Its `y` as given.
        y: f64,
        /// Its height as given.
        z: f64,
    },
    /// The list is empty.
    #[error("no check points given")]
    Empty,
}

/// A uniform grid of the check points, for finding the ones near a triangle
/// (compressed rows: the points of cell `c` are `items[start[c]..start[c + 1]]`,
/// ascending).
#[derive(Clone, Debug)]
struct Grid {
    x0: f64,
    y0: f64,
    /// Cells per unit of `x` and of `y`.
    fx: f64,
    fy: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    fn new(points: &[Point], candidates: impl Iterator<Item = u32> + Clone) -> Grid {
        let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        let mut n = 0usize;
        for i in candidates.clone() {
            let p = points[i as usize];
            (x0, y0, x1, y1) = (x0.min(p.x), y0.min(p.y), x1.max(p.x), y1.max(p.y));
            n += 1;
        }
        if n == 0 {
            return Grid { x0: 0.0, y0: 0.0, fx: 0.0, fy: 0.0, nx: 1, ny: 1, start: vec![0, 0], items: Vec::new() };
        }
        // About one point per cell, the cells about square.
        let (w, h) = ((x1 - x0).max(f64::MIN_POSITIVE), (y1 - y0).max(f64::MIN_POSITIVE));
        let side = (w * h / n as f64).sqrt().max(f64::MIN_POSITIVE);
        let nx = ((w / side).ceil() as usize).clamp(1, n.max(1));
        // At most 4n cells, whatever rounding did to the two counts.
        let ny = ((h / side).ceil() as usize).clamp(1, (4 * n / nx).max(1));
        let (fx, fy) = (nx as f64 / w, ny as f64 / h);
        let mut grid = Grid { x0, y0, fx, fy, nx, ny, start: vec![0; nx * ny + 1], items: vec![0; n] };
        for i in candidates.clone() {
            let c = grid.cell(points[i as usize]);
            grid.start[c + 1] += 1;
        }
        for c in 0..nx * ny {
            grid.start[c + 1] += grid.start[c];
        }
        let mut fill = grid.start.clone();
        // In ascending order of index, so each cell lists its points ascending.
        for i in candidates {
            let c = grid.cell(points[i as usize]);
            grid.items[fill[c] as usize] = i;
            fill[c] += 1;
        }
        grid
    }

    /// Column of `x`: monotone in `x`, so a box's columns hold every point in it.
    #[inline]
    fn col(&self, x: f64) -> usize {
        (((x - self.x0) * self.fx) as usize).min(self.nx - 1)
    }

    #[inline]
    fn row(&self, y: f64) -> usize {
        (((y - self.y0) * self.fy) as usize).min(self.ny - 1)
    }

    #[inline]
    fn cell(&self, p: Point) -> usize {
        self.row(p.y) * self.nx + self.col(p.x)
    }

    /// Every point in a cell that meets the closed box `lo..hi` (and maybe others).
    fn near(&self, lo: Point, hi: Point, mut f: impl FnMut(u32)) {
        if self.items.is_empty() || hi.x < self.x0 || hi.y < self.y0 {
            return;
        }
        for r in self.row(lo.y)..=self.row(hi.y) {
            let row = r * self.nx;
            let (a, b) = (self.start[row + self.col(lo.x)], self.start[row + self.col(hi.x) + 1]);
            for &i in &self.items[a as usize..b as usize] {
                f(i);
            }
        }
    }
}

/// The check points of a terrain, with their heights; see the
/// [module documentation](self) for which triangle holds one. Shared by
/// [`PointSet::check_points`] (cheap to clone).
#[derive(Clone, Debug)]
pub struct CheckPoints {
    points: Vec<Point>,
    z: Vec<f64>,
    /// The vertex a check point coincides with, `NONE` for the others.
    vertex: Vec<u32>,
    /// The check points that coincide with no vertex.
    grid: Grid,
}

impl CheckPoints {
    /// How many check points there are.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are none (never, for a set built by [`PointSet::with_check_points`]).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Check point `i`'s position.
    #[inline]
    pub fn point(&self, i: u32) -> Point {
        self.points[i as usize]
    }

    /// Check point `i`'s height.
    #[inline]
    pub fn height(&self, i: u32) -> f64 {
        self.z[i as usize]
    }

    /// The vertex (point of the set) check point `i` coincides with, if any.
    #[inline]
    pub fn vertex(&self, i: u32) -> Option<u32> {
        Some(self.vertex[i as usize]).filter(|&v| v != NONE)
    }

    /// The same check points over the same points numbered anew: vertex `i`
    /// is now `internal[i]` ([`crate::Renumbering`]). Positions, heights and
    /// the grid are unchanged (they name no vertex).
    pub(crate) fn renumbered(&self, internal: &[u32]) -> CheckPoints {
        let vertex = self.vertex.iter().map(|&v| if v == NONE { NONE } else { internal[v as usize] }).collect();
        CheckPoints { points: self.points.clone(), z: self.z.clone(), vertex, grid: self.grid.clone() }
    }

    /// The check points at vertices, as `(check point, vertex)`, ascending.
    pub fn at_vertices(&self) -> impl Iterator<Item = (u32, u32)> + '_ {
        self.vertex.iter().enumerate().filter(|(_, &v)| v != NONE).map(|(i, &v)| (i as u32, v))
    }
}

/// A coordinate key: `-0.0` and `0.0` are the same point.
fn key(p: Point) -> (u64, u64) {
    ((p.x + 0.0).to_bits(), (p.y + 0.0).to_bits())
}

impl PointSet {
    /// The same points (and heights) with these check points `(position,
    /// height)`, in the order given (their indices), replacing any it had.
    /// Every number must be finite; the list not empty. Which are inside the
    /// region a triangulation covers is its business
    /// ([`Triangulation::check_point_owners`]).
    pub fn with_check_points(&self, samples: &[(Point, f64)]) -> Result<PointSet, CheckPointError> {
        if samples.is_empty() {
            return Err(CheckPointError::Empty);
        }
        if let Some(index) = samples.iter().position(|(p, z)| !(p.x.is_finite() && p.y.is_finite() && z.is_finite())) {
            let (p, z) = samples[index];
            return Err(CheckPointError::NotFinite { index, x: p.x, y: p.y, z });
        }
        let at: HashMap<(u64, u64), u32> = self.points().iter().enumerate().map(|(i, &p)| (key(p), i as u32)).collect();
        let points: Vec<Point> = samples.iter().map(|s| s.0).collect();
        let vertex: Vec<u32> = points.iter().map(|&p| at.get(&key(p)).copied().unwrap_or(NONE)).collect();
        let grid = Grid::new(&points, (0..points.len() as u32).filter(|&i| vertex[i as usize] == NONE));
        let z = samples.iter().map(|s| s.1).collect();
        let mut set = self.clone();
        set.check_points = Some(Arc::new(CheckPoints { points, z, vertex, grid }));
        Ok(set)
    }

    /// The check points, when given ([`PointSet::with_check_points`]).
    pub fn check_points(&self) -> Option<&CheckPoints> {
        self.check_points.as_deref()
    }

    /// Whether check point `i`, moved by `(e, e^2)` (see the
    /// [module documentation](crate::check_points)), lies strictly to the left
    /// of the directed line `a -> b`: the exact orientation, and on the line
    /// the sign of the perturbation. `false` without check points.
    #[inline]
    pub fn check_point_left_of(&self, a: u32, b: u32, i: u32) -> bool {
        self.check_side(a, b, i, 1.0)
    }

    /// [`PointSet::check_point_left_of`] for the point moved by `s * (e, e^2)`.
    fn check_side(&self, a: u32, b: u32, i: u32, s: f64) -> bool {
        let Some(cp) = self.check_points() else { return false };
        let o = robust::orient2d(self.pred(a), self.pred(b), self.pred_of(cp.point(i)));
        if o != 0.0 {
            return o > 0.0;
        }
        // d/de of the orientation is (a.y - b.y), then d/de^2 is (b.x - a.x).
        let (pa, pb) = (self.point(a), self.point(b));
        let lead = if pa.y != pb.y { pa.y - pb.y } else { pb.x - pa.x };
        s * lead > 0.0
    }
}

impl Triangulation {
    /// The same triangulation whose points carry these check points
    /// ([`PointSet::with_check_points`]; the coordinates are unchanged, so the
    /// triangles stay valid).
    pub fn with_check_points(mut self, samples: &[(Point, f64)]) -> Result<Triangulation, CheckPointError> {
        self.points = self.points.with_check_points(samples)?;
        Ok(self)
    }

    /// The check points held by triangle slot `t` (those at no vertex), into
    /// `out` (cleared first), ascending. Nothing without check points.
    pub fn check_points_in(&self, t: u32, out: &mut Vec<u32>) {
        out.clear();
        let set = self.points();
        let Some(cp) = set.check_points() else { return };
        let v = self.triangles()[t as usize];
        let adj = self.adjacency()[t as usize];
        let p = v.map(|i| set.point(i));
        let lo = Point::new(p[0].x.min(p[1].x).min(p[2].x), p[0].y.min(p[1].y).min(p[2].y));
        let hi = Point::new(p[0].x.max(p[1].x).max(p[2].x), p[0].y.max(p[1].y).max(p[2].y));
        cp.grid.near(lo, hi, |i| {
            let q = cp.point(i);
            if q.x < lo.x || q.x > hi.x || q.y < lo.y || q.y > hi.y {
                return;
            }
            let inside = |s: f64| (0..3).all(|e| set.check_side(v[(e + 1) % 3], v[(e + 2) % 3], i, s));
            if inside(1.0) {
                out.push(i);
                return;
            }
            // On a boundary edge, where the moved point leaves the region.
            let on_boundary = (0..3).any(|e| {
                adj[e] == NONE
                    && robust::orient2d(set.pred(v[(e + 1) % 3]), set.pred(v[(e + 2) % 3]), set.pred_of(q)) == 0.0
            });
            if on_boundary && inside(-1.0) {
                out.push(i);
            }
        });
        // Cells are visited row by row: one row's points may precede another's.
        out.sort_unstable();
    }

    /// The triangle slot holding each check point (see
    /// [`Triangulation::check_points_in`]); `NONE` for one at a vertex and for
    /// one outside the region the triangulation covers. Empty without check points.
    pub fn check_point_owners(&self) -> Vec<u32> {
        let Some(cp) = self.points().check_points() else { return Vec::new() };
        let mut owner = vec![NONE; cp.len()];
        let mut buf = Vec::new();
        for t in 0..self.num_triangles() as u32 {
            self.check_points_in(t, &mut buf);
            for &i in &buf {
                owner[i as usize] = t;
            }
        }
        owner
    }

    /// The first check point outside the region this triangulation covers
    /// (held by no triangle and at no vertex), by its index; `None` when every
    /// one is inside, or there are none. The interpolation error is measured
    /// inside the region only, so a run refuses such a check point.
    pub fn first_check_point_outside(&self) -> Option<u32> {
        let cp = self.points().check_points()?;
        let owners = self.check_point_owners();
        (0..owners.len() as u32).find(|&i| owners[i as usize] == NONE && cp.vertex(i).is_none())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{delaunay, generate};

    fn square() -> PointSet {
        let pts = vec![Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(1.0, 1.0), Point::new(0.0, 1.0)];
        PointSet::new(pts).unwrap().points
    }

    #[test]
    fn every_check_point_inside_is_held_by_exactly_one_triangle() {
        // Inside, on the diagonal, on every side, at every corner, outside.
        let samples: Vec<(Point, f64)> = [
            (0.25, 0.5),
            (0.5, 0.5),
            (0.5, 0.0),
            (1.0, 0.5),
            (0.5, 1.0),
            (0.0, 0.5),
            (0.0, 0.0),
            (1.0, 1.0),
            (2.0, 0.5),
            (0.5, -1e-300),
        ]
        .iter()
        .map(|&(x, y)| (Point::new(x, y), 0.0))
        .collect();
        let set = square().with_check_points(&samples).unwrap();
        let tri = delaunay(&set);
        let owners = tri.check_point_owners();
        let cp = set.check_points().unwrap();
        assert_eq!(owners.len(), samples.len());
        for (i, &owner) in owners.iter().enumerate() {
            let held = (0..tri.num_triangles() as u32)
                .filter(|&t| {
                    let mut buf = Vec::new();
                    tri.check_points_in(t, &mut buf);
                    buf.contains(&(i as u32))
                })
                .count();
            let at_vertex = cp.vertex(i as u32).is_some();
            let outside = i >= 8;
            assert_eq!(held, usize::from(!at_vertex && !outside), "check point {i}");
            assert_eq!(owner == NONE, at_vertex || outside, "check point {i}");
        }
        assert_eq!(cp.vertex(6), Some(0));
        assert_eq!(tri.first_check_point_outside(), Some(8));
        let inside = square().with_check_points(&samples[..8]).unwrap();
        assert_eq!(delaunay(&inside).first_check_point_outside(), None);
    }

    #[test]
    fn a_flip_moves_a_check_point_to_the_side_of_the_new_diagonal() {
        let mut samples = Vec::new();
        for k in 0..=20 {
            for j in 0..=20 {
                samples.push((Point::new(k as f64 / 20.0, j as f64 / 20.0), 0.0));
            }
        }
        let base = PointSet::new(generate::uniform(30, 3)).unwrap().points;
        let set = base.with_check_points(&samples).unwrap();
        let mut tri = delaunay(&set);
        let mut flips = 0;
        for e in tri.inner_edges().collect::<Vec<_>>() {
            let Ok(q) = tri.quad(e) else { continue };
            let before = tri.check_point_owners();
            if tri.flip(e).is_err() {
                continue;
            }
            flips += 1;
            let after = tri.check_point_owners();
            for (i, (&b, &a)) in before.iter().zip(&after).enumerate() {
                if b == q.t || b == q.u {
                    let want = if set.check_point_left_of(q.d, q.a, i as u32) { q.t } else { q.u };
                    assert_eq!(a, want, "check point {i}");
                } else {
                    assert_eq!(a, b, "check point {i} is outside the quad");
                }
            }
        }
        assert!(flips > 10);
    }
}
