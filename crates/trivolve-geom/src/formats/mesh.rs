//! [`MeshData`]: a mesh as a file holds it, before it is trusted, and the
//! step that turns it into a validated [`Triangulation`].

use std::sync::Arc;

use crate::{Domain, DomainError, DuplicatePolicy, Point, PointSet, PointSetError, Triangulation, ValidationError};

/// Points and triangles (0-based, meant to be counter-clockwise) as read from
/// a mesh file, plus the JSON mesh's other top-level keys. Nothing about the
/// geometry has been checked yet; [`MeshData::into_triangulation`] does that.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    /// The points, in file order.
    pub points: Vec<Point>,
    /// The triangles, as 0-based indices into `points`.
    pub triangles: Vec<[u32; 3]>,
    /// Top-level keys other than `points`, `triangles`, `segments` and
    /// `holes` (JSON mesh only).
    pub extra: serde_json::Map<String, serde_json::Value>,
    /// One height (`z`) per point, when the mesh is a terrain.
    pub heights: Option<Vec<f64>>,
    /// Constrained segments (point index pairs) of a domain's mesh.
    pub segments: Vec<[u32; 2]>,
    /// Hole points of a domain's mesh.
    pub holes: Vec<Point>,
}

/// Why a [`MeshData`] is not a triangulation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The points are not a point set (too few, collinear, duplicated, ...).
    /// Indices in the error are positions in the mesh's point list.
    #[error("{0}")]
    Points(PointSetError),
    /// The triangles break an invariant of a triangulation.
    #[error("{0}")]
    Triangles(ValidationError),
    /// The segments or holes do not make a domain.
    #[error("{0}")]
    Domain(DomainError),
    /// The heights are not one finite number per point.
    #[error("{0}")]
    Heights(PointSetError),
}

impl MeshData {
    /// The data of an existing triangulation (no extra keys).
    pub fn from_triangulation(t: &Triangulation) -> Self {
        let (segments, holes) =
            t.domain().map_or((Vec::new(), Vec::new()), |d| (d.segments().to_vec(), d.holes().to_vec()));
        MeshData {
            points: t.points().points().to_vec(),
            triangles: t.triangles().to_vec(),
            extra: serde_json::Map::new(),
            heights: t.points().heights().map(<[f64]>::to_vec),
            segments,
            holes,
        }
    }

    /// Validates the mesh: the points must form a [`PointSet`] *without*
    /// merging (a mesh that repeats a point is refused, since merging would
    /// renumber the vertices its triangles name), and the triangles must form a
    /// valid triangulation of them: of their convex hull, or, with segments
    /// or holes, of that domain (see [`Triangulation::validate`]).
    pub fn into_triangulation(self) -> Result<Triangulation, MeshError> {
        let set = PointSet::with_policy(self.points, DuplicatePolicy::Refuse).map_err(MeshError::Points)?;
        let mut points = set.points;
        if let Some(z) = self.heights {
            points = points.with_heights(z).map_err(MeshError::Heights)?;
        }
        if self.segments.is_empty() && self.holes.is_empty() {
            return Triangulation::from_triangles(points, self.triangles).map_err(MeshError::Triangles);
        }
        let domain = Domain::new(points.len(), &self.segments, self.holes).map_err(MeshError::Domain)?;
        Triangulation::from_triangles_in_domain(points, self.triangles, Arc::new(domain)).map_err(MeshError::Triangles)
    }

    /// [`Self::into_triangulation`] on a copy.
    pub fn to_triangulation(&self) -> Result<Triangulation, MeshError> {
        self.clone().into_triangulation()
    }
}
