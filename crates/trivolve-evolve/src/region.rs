//! What an island's members triangulate: the convex hull of a point set (the
//! paper), or a domain (constrained segments, a boundary that need not be
//! convex, holes) given by its constrained Delaunay triangulation.
//!
//! Every way an island makes a member from nothing goes through here: the
//! normalization reference, the random initial members and the members of a
//! checkpoint. On a domain the random members are the constrained Delaunay
//! triangulation randomized by legal flips (see [`Region::random_member`]):
//! a flip never removes a constrained edge (`Triangulation::flip` refuses
//! them) and never changes the region its two triangles cover, so every
//! member is a triangulation of the same domain, decided by the same exact
//! predicates as any flip; an insertion that respects segments would need
//! segment recovery, a second constrained triangulator.

use rand::Rng;
use trivolve_geom::{
    constrained_delaunay, delaunay, random_insertion, CheckPointError, DomainError, DomainSpec, FlipPolicy, Point,
    PointSet, RenumberError, Renumbering, Triangulation, ValidationError,
};

use crate::mutation::mutate;
use crate::VertexOrder;

/// The region an island's members cover. `From<&PointSet>` makes the convex
/// hull, so every constructor taking `impl Into<Region>` also takes points.
#[derive(Clone, Copy, Debug)]
pub enum Region<'a> {
    /// Triangulations of the convex hull of these points.
    Hull(&'a PointSet),
    /// Triangulations of the domain this constrained Delaunay triangulation
    /// carries (`Triangulation::domain` is `Some`).
    Domain(&'a Triangulation),
}

impl<'a> From<&'a PointSet> for Region<'a> {
    fn from(points: &'a PointSet) -> Self {
        Region::Hull(points)
    }
}

/// On a domain, how many passes of random flips make a random member from
/// the constrained Delaunay triangulation, each inner edge tried with
/// probability [`DOMAIN_SHUFFLE_P`] per pass: far enough from Delaunay that
/// the population is diverse, as random insertion is on the hull.
pub const DOMAIN_SHUFFLE_PASSES: usize = 3;
/// See [`DOMAIN_SHUFFLE_PASSES`].
pub const DOMAIN_SHUFFLE_P: f64 = 0.5;

impl<'a> Region<'a> {
    /// A region: the domain of `tri` when it has one, else the hull of its points.
    pub fn of(tri: &'a Triangulation) -> Self {
        match tri.domain() {
            Some(_) => Region::Domain(tri),
            None => Region::Hull(tri.points()),
        }
    }

    /// The points the region is over (a domain's include its segments' ends).
    pub fn points(&self) -> &'a PointSet {
        match self {
            Region::Hull(points) => points,
            Region::Domain(cdt) => cdt.points(),
        }
    }

    /// The Delaunay triangulation of the region: of the points, or the
    /// domain's constrained Delaunay triangulation (the normalization
    /// reference and the `seed_delaunay` member).
    pub fn delaunay(&self) -> Triangulation {
        match self {
            Region::Hull(points) => delaunay(points),
            Region::Domain(cdt) => (*cdt).clone(),
        }
    }

    /// A random member: on the hull the paper's random insertion (with
    /// `flips`); on a domain the constrained Delaunay triangulation after
    /// [`DOMAIN_SHUFFLE_PASSES`] passes of random legal flips (`flips` does
    /// not apply: there is no insertion to flip after).
    pub fn random_member<R: Rng + ?Sized>(&self, flips: FlipPolicy, rng: &mut R) -> Triangulation {
        match self {
            Region::Hull(points) => random_insertion(points, rng, flips),
            Region::Domain(cdt) => {
                let mut t = (*cdt).clone();
                for _ in 0..DOMAIN_SHUFFLE_PASSES {
                    mutate(&mut t, DOMAIN_SHUFFLE_P, rng);
                }
                t
            }
        }
    }

    /// A member from its triangles (a checkpoint, an immigrant), validated
    /// against the region: a triangulation of the hull, or of the domain.
    pub fn member(&self, tris: Vec<[u32; 3]>) -> Result<Triangulation, ValidationError> {
        match self {
            Region::Hull(points) => {
                let t = Triangulation::from_triangles_trusted((*points).clone(), tris)?;
                t.validate()?;
                Ok(t)
            }
            Region::Domain(cdt) => match cdt.domain() {
                Some(domain) => Triangulation::from_triangles_in_domain(cdt.points().clone(), tris, domain.clone()),
                None => Region::Hull(cdt.points()).member(tris),
            },
        }
    }
}

/// What a run triangulates, owned: the points (with their heights and check
/// points) and, for a domain, its spec and constrained Delaunay triangulation
/// (over those same points). A cluster job keeps one for its whole life, on
/// the coordinator and on every worker, built by [`OwnedRegion::build`] from
/// the same parts `trivolve optimize` reads, so both see the same region.
#[derive(Clone, Debug)]
pub struct OwnedRegion {
    points: PointSet,
    domain: Option<(DomainSpec, Triangulation)>,
}

/// Why [`OwnedRegion::build`] refused its parts.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RegionError {
    /// The domain cannot be triangulated (crossing segments, a point outside, ...).
    #[error(transparent)]
    Domain(#[from] DomainError),
    /// A check point is not finite (or the list is empty).
    #[error(transparent)]
    CheckPoints(#[from] CheckPointError),
    /// A check point lies outside the region (the hull, the domain's boundary, a hole).
    #[error(
        "check point {index} ({x}, {y}) lies outside the {region}: the interpolation error is measured inside it only"
    )]
    CheckPointOutside {
        /// Its index in the list given.
        index: usize,
        /// Its coordinates.
        x: f64,
        /// See `x`.
        y: f64,
        /// "convex hull of the points" or "domain (its boundary and holes)".
        region: &'static str,
    },
}

impl OwnedRegion {
    /// The convex hull of `points`.
    pub fn hull(points: PointSet) -> OwnedRegion {
        OwnedRegion { points, domain: None }
    }

    /// The region of `points` (with their heights, if any): the domain of
    /// `spec` (its segments index `points`) or, without one, their convex
    /// hull; with `check_points` (none: an empty list) attached to the
    /// points, each of which must lie in the region. The checks are those of
    /// `trivolve optimize` on the same inputs.
    pub fn build(
        points: PointSet,
        spec: Option<DomainSpec>,
        check_points: &[(Point, f64)],
    ) -> Result<OwnedRegion, RegionError> {
        let domain = spec.map(|spec| constrained_delaunay(&points, &spec).map(|cdt| (spec, cdt))).transpose()?;
        if check_points.is_empty() {
            return Ok(OwnedRegion { points, domain });
        }
        match domain {
            Some((spec, cdt)) => {
                let cdt = cdt.with_check_points(check_points)?;
                if let Some(i) = cdt.first_check_point_outside() {
                    return Err(outside(check_points, i, "domain (its boundary and holes)"));
                }
                Ok(OwnedRegion { points: cdt.points().clone(), domain: Some((spec, cdt)) })
            }
            None => {
                let tri = delaunay(&points).with_check_points(check_points)?;
                if let Some(i) = tri.first_check_point_outside() {
                    return Err(outside(check_points, i, "convex hull of the points"));
                }
                Ok(OwnedRegion { points: tri.points().clone(), domain: None })
            }
        }
    }

    /// The region, borrowed (what islands take).
    pub fn region(&self) -> Region<'_> {
        match &self.domain {
            Some((_, cdt)) => Region::Domain(cdt),
            None => Region::Hull(&self.points),
        }
    }

    /// The points, with their heights and check points.
    pub fn points(&self) -> &PointSet {
        &self.points
    }

    /// The domain's spec, when the region is one.
    pub fn domain_spec(&self) -> Option<&DomainSpec> {
        self.domain.as_ref().map(|(spec, _)| spec)
    }

    /// The domain's constrained Delaunay triangulation, when the region is one.
    pub fn domain(&self) -> Option<&Triangulation> {
        self.domain.as_ref().map(|(_, cdt)| cdt)
    }

    /// The region a run of vertex order `order` works on, and the
    /// renumbering from this region's numbering (`None`: the same). Hilbert
    /// order on a domain is refused ([`RenumberError::Domain`]): its
    /// constrained edges keep the input's numbering.
    pub fn numbered(&self, order: VertexOrder) -> Result<(OwnedRegion, Option<Renumbering>), RenumberError> {
        match (order, &self.domain) {
            (VertexOrder::Input, _) => Ok((self.clone(), None)),
            (VertexOrder::Hilbert, Some(_)) => Err(RenumberError::Domain),
            (VertexOrder::Hilbert, None) => {
                let renumbering = Renumbering::hilbert(&self.points);
                let points = renumbering.points(&self.points)?;
                Ok((OwnedRegion::hull(points), Some(renumbering)))
            }
        }
    }
}

fn outside(check_points: &[(Point, f64)], i: u32, region: &'static str) -> RegionError {
    let p = check_points[i as usize].0;
    RegionError::CheckPointOutside { index: i as usize, x: p.x, y: p.y, region }
}

impl<'a> From<&'a OwnedRegion> for Region<'a> {
    fn from(r: &'a OwnedRegion) -> Self {
        r.region()
    }
}
