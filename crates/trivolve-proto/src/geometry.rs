//! A job's geometry on the wire (`JobGeometry`): the domain (segments, holes,
//! which region they bound), the points' heights and the check points, and
//! the region they make with the job's points ([`OwnedRegion`]).
//!
//! [`region_from_proto`] is the one place a job's region is rebuilt from the
//! wire: the coordinator at submission (points as sent, duplicates merged or
//! refused), from its store, and on every worker from `LoadJob`, and a client
//! from `JobResult`. It makes the checks `trivolve optimize` makes
//! ([`OwnedRegion::build`]), so a job the coordinator accepts is the region a
//! local run on the same file triangulates, bit for bit. Errors name the field
//! (`points.xy`, `geometry.domain.segments`, `geometry.heights`,
//! `geometry.check_points_xyz`), relative to the message holding both.

use trivolve_evolve::{OwnedRegion, RegionError};
use trivolve_geom::{DomainError, DomainSpec, DuplicatePolicy, Fill, Point, PointSet};

use crate::{mesh::points_from_proto, v1, FieldError};

/// The geometry of `region` (indices into its points), or `None` for bare
/// points in their convex hull.
pub fn geometry_to_proto(region: &OwnedRegion) -> Option<v1::JobGeometry> {
    geometry_of(region.points(), region.domain_spec())
}

/// The geometry of `points` (their heights and check points) and `domain`
/// (over their indices), or `None` when there is none of these.
pub fn geometry_of(points: &PointSet, domain: Option<&DomainSpec>) -> Option<v1::JobGeometry> {
    let heights = points.heights().map(<[f64]>::to_vec).unwrap_or_default();
    let check_points_xyz: Vec<f64> = points
        .check_points()
        .map(|cp| {
            (0..cp.len() as u32)
                .flat_map(|i| {
                    let p = cp.point(i);
                    [p.x, p.y, cp.height(i)]
                })
                .collect()
        })
        .unwrap_or_default();
    let domain = domain.map(domain_to_proto);
    if domain.is_none() && heights.is_empty() && check_points_xyz.is_empty() {
        return None;
    }
    Some(v1::JobGeometry { domain, heights, check_points_xyz })
}

/// A domain's segments, holes and fill.
pub fn domain_to_proto(spec: &DomainSpec) -> v1::Domain {
    let (fill, ring_segments) = match spec.fill {
        Fill::Enclosed => (v1::DomainFill::Enclosed, 0),
        Fill::ConvexHull => (v1::DomainFill::ConvexHull, 0),
        Fill::EvenOdd { rings } => (v1::DomainFill::EvenOdd, rings as u32),
    };
    v1::Domain {
        segments: spec.segments.iter().flatten().copied().collect(),
        holes_xy: spec.holes.iter().flat_map(|p| [p.x, p.y]).collect(),
        fill: fill as i32,
        ring_segments,
    }
}

/// A domain over `points` points, its segments as sent (checked to index
/// them); errors name `segments`, `holes_xy`, `fill` or `ring_segments`.
pub fn domain_from_proto(d: &v1::Domain, points: usize) -> Result<DomainSpec, FieldError> {
    if !d.segments.len().is_multiple_of(2) {
        return Err(FieldError::new(
            "segments",
            format!("holds pairs of point indices, so its length must be even, got {} indices", d.segments.len()),
        ));
    }
    let segments: Vec<[u32; 2]> = d.segments.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
    if let Some((k, v)) =
        segments.iter().enumerate().find_map(|(k, s)| s.iter().find(|&&v| v as usize >= points).map(|&v| (k, v)))
    {
        return Err(FieldError::new(
            "segments",
            DomainError::SegmentVertexOutOfRange { segment: k, vertex: v, points }.to_string(),
        ));
    }
    if !d.holes_xy.len().is_multiple_of(2) {
        return Err(FieldError::new(
            "holes_xy",
            format!("holds x, y pairs, so its length must be even, got {} values", d.holes_xy.len()),
        ));
    }
    let holes: Vec<Point> = d.holes_xy.chunks_exact(2).map(|c| Point::new(c[0], c[1])).collect();
    let fill = match v1::DomainFill::try_from(d.fill) {
        Ok(v1::DomainFill::Unspecified | v1::DomainFill::Enclosed) => Fill::Enclosed,
        Ok(v1::DomainFill::ConvexHull) => Fill::ConvexHull,
        Ok(v1::DomainFill::EvenOdd) => {
            let rings = d.ring_segments as usize;
            if rings > segments.len() {
                return Err(FieldError::new(
                    "ring_segments",
                    format!("{rings} ring segments, but the domain has {} segments", segments.len()),
                ));
            }
            Fill::EvenOdd { rings }
        }
        Err(_) => return Err(FieldError::new("fill", format!("unknown value {}", d.fill))),
    };
    if d.ring_segments != 0 && !matches!(fill, Fill::EvenOdd { .. }) {
        return Err(FieldError::new("ring_segments", "only with fill DOMAIN_FILL_EVEN_ODD"));
    }
    Ok(DomainSpec { segments, holes, fill })
}

/// The check points `(position, height)` of `xyz`; errors name `check_points_xyz`.
fn check_points_from_proto(xyz: &[f64]) -> Result<Vec<(Point, f64)>, FieldError> {
    if !xyz.len().is_multiple_of(3) {
        return Err(FieldError::new(
            "check_points_xyz",
            format!("holds x, y, z triples, so its length must be a multiple of 3, got {} values", xyz.len()),
        ));
    }
    Ok(xyz.chunks_exact(3).map(|c| (Point::new(c[0], c[1]), c[2])).collect())
}

/// The region of `points` (duplicates merged or refused by `policy`) and
/// `geometry` (indices and heights per point as sent): heights on the
/// distinct points (a merged duplicate keeps its first occurrence's), the
/// domain's segments re-indexed to them, its constrained Delaunay
/// triangulation, the check points inside it. Errors name `points.xy` or a
/// field under `geometry`.
pub fn region_from_proto(
    points: &v1::Points,
    geometry: Option<&v1::JobGeometry>,
    policy: DuplicatePolicy,
) -> Result<OwnedRegion, FieldError> {
    let sent = points_from_proto(points).map_err(|e| e.under("points"))?;
    let count = sent.len();
    let set = PointSet::with_policy(sent, policy).map_err(|e| FieldError::new("points.xy", e.to_string()))?;
    let Some(g) = geometry else { return Ok(OwnedRegion::hull(set.points)) };
    let at = |field: &str, reason: String| FieldError::new(format!("geometry.{field}"), reason);
    let with_heights = if g.heights.is_empty() {
        set.points.clone()
    } else {
        set.with_input_heights(&g.heights).map_err(|e| at("heights", e.to_string()))?
    };
    let spec = g
        .domain
        .as_ref()
        .map(|d| {
            let mut spec = domain_from_proto(d, count).map_err(|e| e.under("geometry.domain"))?;
            for s in &mut spec.segments {
                *s = s.map(|v| set.index_map[v as usize]);
            }
            Ok(spec)
        })
        .transpose()?;
    let check_points = check_points_from_proto(&g.check_points_xyz).map_err(|e| e.under("geometry"))?;
    OwnedRegion::build(with_heights, spec, &check_points).map_err(|e| match e {
        RegionError::Domain(ref d) => at(domain_field(d), e.to_string()),
        RegionError::CheckPoints(_) | RegionError::CheckPointOutside { .. } => at("check_points_xyz", e.to_string()),
    })
}

/// The field of `JobGeometry` a domain error is about.
fn domain_field(e: &DomainError) -> &'static str {
    match e {
        DomainError::HoleNotFinite { .. } | DomainError::HoleOnSegment { .. } | DomainError::HoleOnVertex { .. } => {
            "domain.holes_xy"
        }
        DomainError::SegmentVertexOutOfRange { .. }
        | DomainError::DegenerateSegment { .. }
        | DomainError::SegmentsCross { .. }
        | DomainError::SegmentNotInserted { .. } => "domain.segments",
        DomainError::PointOutsideDomain { .. }
        | DomainError::Empty
        | DomainError::CoordinateRange { .. }
        | DomainError::Internal(_) => "domain",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::points_to_proto;

    /// The unit square with an inner point (on neither diagonal) and a breakline from it to a corner.
    fn square() -> (v1::Points, v1::JobGeometry) {
        let pts = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.4, 0.5)].map(|(x, y)| Point::new(x, y));
        let spec = DomainSpec { segments: vec![[4, 2]], holes: vec![], fill: Fill::ConvexHull };
        let g = v1::JobGeometry {
            domain: Some(domain_to_proto(&spec)),
            heights: vec![0.0, 1.0, 2.0, 1.0, 3.0],
            check_points_xyz: vec![0.25, 0.5, 1.0],
        };
        (points_to_proto(&pts), g)
    }

    #[test]
    fn a_region_goes_to_the_wire_and_back_unchanged() {
        let (points, g) = square();
        let region = region_from_proto(&points, Some(&g), DuplicatePolicy::Refuse).unwrap();
        assert!(region.domain().and_then(|t| t.domain()).is_some_and(|d| d.is_constrained(2, 4)));
        assert_eq!(region.points().heights(), Some(&g.heights[..]));
        assert_eq!(geometry_to_proto(&region), Some(g.clone()));
        let again = region_from_proto(&points, geometry_to_proto(&region).as_ref(), DuplicatePolicy::Refuse).unwrap();
        assert_eq!(again.domain().map(|t| t.triangles().to_vec()), region.domain().map(|t| t.triangles().to_vec()));
        let bare = region_from_proto(&points, None, DuplicatePolicy::Refuse).unwrap();
        assert!(bare.domain().is_none() && geometry_to_proto(&bare).is_none());
    }

    #[test]
    fn merged_duplicates_keep_the_first_height_and_segments_follow_their_points() {
        let (mut points, mut g) = square();
        // Point 5 duplicates point 2; the segment names the duplicate.
        points.xy.extend([1.0, 1.0]);
        g.heights.push(9.0);
        g.domain.as_mut().unwrap().segments = vec![4, 5];
        let region = region_from_proto(&points, Some(&g), DuplicatePolicy::Merge).unwrap();
        assert_eq!(region.points().len(), 5);
        assert_eq!(region.points().heights().unwrap()[2], 2.0);
        assert_eq!(region.domain_spec().unwrap().segments, vec![[4, 2]]);
    }

    #[test]
    fn bad_geometry_is_refused_naming_the_field() {
        let refuse = |edit: &dyn Fn(&mut v1::JobGeometry)| {
            let (points, mut g) = square();
            edit(&mut g);
            region_from_proto(&points, Some(&g), DuplicatePolicy::Refuse).unwrap_err()
        };
        let e = refuse(&|g| g.domain.as_mut().unwrap().segments = vec![0, 7]);
        assert_eq!(e.field, "geometry.domain.segments");
        assert!(e.reason.contains("vertex 7"), "{e}");
        assert_eq!(refuse(&|g| g.domain.as_mut().unwrap().segments = vec![0]).field, "geometry.domain.segments");
        // The diagonals cross at the centre, which is no point of the set.
        let e = refuse(&|g| g.domain.as_mut().unwrap().segments = vec![0, 2, 1, 3]);
        assert_eq!(e.field, "geometry.domain.segments");
        assert!(e.reason.contains("crosses"), "{e}");
        let e = refuse(&|g| {
            g.heights.pop();
        });
        assert_eq!(e.field, "geometry.heights");
        let e = refuse(&|g| g.heights[1] = f64::NAN);
        assert_eq!(e.field, "geometry.heights");
        let e = refuse(&|g| g.check_points_xyz = vec![2.0, 0.5, 1.0]);
        assert_eq!(e.field, "geometry.check_points_xyz");
        assert!(e.reason.contains("outside"), "{e}");
        let e = refuse(&|g| g.check_points_xyz.push(1.0));
        assert_eq!(e.field, "geometry.check_points_xyz");
        let e = refuse(&|g| g.domain.as_mut().unwrap().holes_xy = vec![0.5]);
        assert_eq!(e.field, "geometry.domain.holes_xy");
        let e = refuse(&|g| g.domain.as_mut().unwrap().holes_xy = vec![f64::NAN, 0.5]);
        assert_eq!(e.field, "geometry.domain.holes_xy");
        let e = refuse(&|g| g.domain.as_mut().unwrap().fill = 9);
        assert_eq!(e.field, "geometry.domain.fill");
        let e = refuse(&|g| g.domain.as_mut().unwrap().ring_segments = 3);
        assert_eq!(e.field, "geometry.domain.ring_segments");
    }
}
