//! Renumbering a point set's vertices along the Hilbert curve, and moving
//! triangulations between the two numberings.
//!
//! A million-point mesh whose vertices are numbered as the input gave them
//! reads its coordinates in random order: every triangle's three points are
//! three cache misses. Numbered along the Hilbert curve
//! ([`hilbert_order`]), neighbours in the plane are neighbours in memory
//! (issue 17 measured 20 % less time per generation at 1,000,000 points).
//! A run renumbers its points once, works in the internal numbering, and
//! maps what it gives back ([`Renumbering::to_input`]).
//!
//! Moving a triangulation relabels its vertices and nothing else: the
//! triangle array keeps its order, every triangle its rotation, the
//! adjacency is the same array. So a moved triangulation is valid whenever
//! the original was (the geometry is the same), and an evaluation that
//! visits triangles in array order and measures each from its own rotation
//! gives the same bits in either numbering.
//!
//! Only the convex hull of points is renumbered: a domain's constrained
//! edges name vertices too, and its triangulation is rebuilt from them on
//! every worker of a cluster, so a renumbered domain would need its own
//! rebuild everywhere; domains keep the input numbering.

use std::sync::Arc;

use crate::{hilbert_order, PointSet, Triangulation};

/// A numbering of a point set's vertices other than the input's, and its
/// inverse. Made by [`Renumbering::hilbert`], a pure function of the
/// coordinates, so a coordinator and a local run that renumber the same
/// points get the same numbering.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Renumbering {
    /// `input[v]`: the input index of internal vertex `v`.
    input: Vec<u32>,
    /// `internal[i]`: the internal index of input vertex `i`.
    internal: Vec<u32>,
}

/// Why a triangulation could not be moved between numberings.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RenumberError {
    /// The triangulation is over a different number of points.
    #[error("a triangulation of {found} points, the renumbering is of {expected}")]
    Size {
        /// The renumbering's points.
        expected: usize,
        /// The triangulation's.
        found: usize,
    },
    /// The triangulation is of a domain, which keeps the input numbering.
    #[error("a triangulation of a domain keeps the input numbering")]
    Domain,
}

impl Renumbering {
    /// The vertices of `points` numbered along the Hilbert curve over their
    /// bounding box (ties by input index).
    pub fn hilbert(points: &PointSet) -> Renumbering {
        let input = hilbert_order(points.points());
        let mut internal = vec![0u32; input.len()];
        for (v, &i) in input.iter().enumerate() {
            internal[i as usize] = v as u32;
        }
        Renumbering { input, internal }
    }

    /// How many points it numbers.
    pub fn len(&self) -> usize {
        self.input.len()
    }

    /// Always false: a point set has at least three points.
    pub fn is_empty(&self) -> bool {
        self.input.is_empty()
    }

    /// The input index of internal vertex `v`.
    pub fn input_vertex(&self, v: u32) -> u32 {
        self.input[v as usize]
    }

    /// The internal index of input vertex `i`.
    pub fn internal_vertex(&self, i: u32) -> u32 {
        self.internal[i as usize]
    }

    /// The points of `input` (the set this numbering was made of) in the
    /// internal numbering, with their heights and check points.
    pub fn points(&self, input: &PointSet) -> Result<PointSet, RenumberError> {
        if input.len() != self.len() {
            return Err(RenumberError::Size { expected: self.len(), found: input.len() });
        }
        let points: Arc<[crate::Point]> = self.input.iter().map(|&i| input.point(i)).collect();
        let heights = input.heights().map(|z| self.input.iter().map(|&i| z[i as usize]).collect::<Arc<[f64]>>());
        let check_points = input.check_points.as_ref().map(|cp| Arc::new(cp.renumbered(&self.internal)));
        Ok(input.with_parts(points, heights, check_points))
    }

    /// `t`, a triangulation in the input numbering, in the internal one,
    /// over `internal` (the points of [`Renumbering::points`]). Its arrays
    /// are reused: a million-point mesh is moved without a copy.
    pub fn to_internal(&self, t: Triangulation, internal: &PointSet) -> Result<Triangulation, RenumberError> {
        self.relabel(t, internal, &self.internal)
    }

    /// `t`, a triangulation in the internal numbering, in the input one,
    /// over `input` (the points this numbering was made of); its arrays reused.
    pub fn to_input(&self, t: Triangulation, input: &PointSet) -> Result<Triangulation, RenumberError> {
        self.relabel(t, input, &self.input)
    }

    fn relabel(&self, t: Triangulation, onto: &PointSet, map: &[u32]) -> Result<Triangulation, RenumberError> {
        if t.domain().is_some() {
            return Err(RenumberError::Domain);
        }
        for found in [t.points().len(), onto.len()] {
            if found != self.len() {
                return Err(RenumberError::Size { expected: self.len(), found });
            }
        }
        let (mut tris, adj) = t.into_arrays();
        for v in &mut tris {
            *v = v.map(|v| map[v as usize]);
        }
        Ok(Triangulation::from_parts(onto.clone(), tris, adj))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{delaunay, generate, random_insertion, FlipPolicy, Point};
    use rand::SeedableRng;

    fn set(n: usize, seed: u64) -> PointSet {
        PointSet::new(generate::uniform(n, seed)).unwrap().points
    }

    #[test]
    fn the_numbering_is_a_permutation_and_its_inverse() {
        let ps = set(500, 3);
        let r = Renumbering::hilbert(&ps);
        let mut seen = vec![false; 500];
        for v in 0..500u32 {
            let i = r.input_vertex(v);
            assert!(!std::mem::replace(&mut seen[i as usize], true));
            assert_eq!(r.internal_vertex(i), v);
        }
        let internal = r.points(&ps).unwrap();
        for v in 0..500u32 {
            assert_eq!(internal.point(v), ps.point(r.input_vertex(v)));
        }
    }

    #[test]
    fn the_hilbert_numbering_puts_neighbours_in_the_plane_next_to_each_other() {
        let ps = set(2000, 3);
        let internal = Renumbering::hilbert(&ps).points(&ps).unwrap();
        let walk = |s: &PointSet| s.points().windows(2).map(|w| w[0].distance(w[1])).sum::<f64>();
        assert!(walk(&internal) * 10.0 < walk(&ps), "{} against {}", walk(&internal), walk(&ps));
    }

    #[test]
    fn a_moved_triangulation_is_valid_and_comes_back_the_same() {
        let ps = set(400, 9);
        let r = Renumbering::hilbert(&ps);
        let internal = r.points(&ps).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        for t in [delaunay(&ps), random_insertion(&ps, &mut rng, FlipPolicy::None)] {
            let moved = r.to_internal(t.clone(), &internal).unwrap();
            moved.validate().unwrap();
            assert!(moved.points().ptr_eq(&internal));
            assert_ne!(moved.triangles(), t.triangles());
            let back = r.to_input(moved, &ps).unwrap();
            assert_eq!(back.triangles(), t.triangles());
            assert_eq!(back.adjacency(), t.adjacency());
            assert!(back.points().ptr_eq(&ps));
        }
    }

    #[test]
    fn heights_and_check_points_follow_their_vertices() {
        let base = set(200, 4);
        let z: Vec<f64> = (0..200).map(|i| i as f64 * 0.5).collect();
        // Check points: one on vertex 7, one at the middle of a Delaunay edge.
        let t = delaunay(&base);
        let [a, b, _] = t.triangles()[0];
        let (pa, pb) = (base.point(a), base.point(b));
        let samples = [(base.point(7), 1.0), (Point::new((pa.x + pb.x) / 2.0, (pa.y + pb.y) / 2.0), 2.0)];
        let ps = base.with_heights(z).unwrap().with_check_points(&samples).unwrap();
        let r = Renumbering::hilbert(&ps);
        let internal = r.points(&ps).unwrap();
        for v in 0..200u32 {
            assert_eq!(internal.heights().unwrap()[v as usize], ps.heights().unwrap()[r.input_vertex(v) as usize]);
        }
        let cp = internal.check_points().unwrap();
        assert_eq!(cp.vertex(0), Some(r.internal_vertex(7)));
        assert_eq!(cp.vertex(1), None);
        // The check point on an edge is held by the same triangle slot in both numberings.
        let t = delaunay(&ps);
        let moved = r.to_internal(t.clone(), &internal).unwrap();
        let (mut here, mut there) = (Vec::new(), Vec::new());
        for s in 0..t.triangles().len() as u32 {
            t.check_points_in(s, &mut here);
            moved.check_points_in(s, &mut there);
            assert_eq!(here, there, "triangle slot {s}");
        }
    }

    #[test]
    fn a_mismatched_triangulation_is_refused() {
        let r = Renumbering::hilbert(&set(100, 1));
        let other = set(101, 1);
        let e = r.to_input(delaunay(&other), &other).unwrap_err();
        assert_eq!(e, RenumberError::Size { expected: 100, found: 101 });
        assert!(r.points(&other).is_err());
    }
}
