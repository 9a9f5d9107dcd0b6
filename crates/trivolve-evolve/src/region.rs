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
use trivolve_geom::{delaunay, random_insertion, FlipPolicy, PointSet, Triangulation, ValidationError};

use crate::mutation::mutate;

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
