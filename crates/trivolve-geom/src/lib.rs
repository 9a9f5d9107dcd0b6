//! `trivolve-geom`: the exact geometric core of trivolve.
//!
//! Validated point sets ([`PointSet`]), triangulations as flat arrays with O(1)
//! edge flips and full validation ([`Triangulation`]), the paper's random-order
//! incremental insertion ([`random_insertion`]), Delaunay triangulation
//! ([`delaunay`]), triangulations from edge sets ([`Triangulation::from_edges`]),
//! the check points of a terrain and which triangle holds each ([`check_points`]),
//! generators, file formats and SVG rendering.
//!
//! Every geometric decision (orientation, in-circle, segment crossing) is made
//! with the adaptive exact predicates of crate `robust`; measures (lengths,
//! angles) are plain floats and belong to `trivolve-criteria`.
//!
//! This crate does no I/O: readers parse `&str`, writers produce `String`s;
//! opening files is the caller's business.

pub mod check_points;
pub mod domain;
pub mod formats;
mod from_edges;
pub mod generate;
mod hull;
mod insertion;
mod point;
pub mod predicates;
mod renumber;
pub mod svg;
mod triangulation;

pub use check_points::{CheckPointError, CheckPoints};
pub use domain::{constrained_delaunay, Domain, DomainError, DomainSpec, Fill};
pub use from_edges::FromEdgesError;
pub use hull::convex_hull;
pub use insertion::{check_delaunay, delaunay, hilbert_order, random_insertion, FlipPolicy};
pub use point::{Deduplicated, Duplicate, DuplicatePolicy, Point, PointSet, PointSetError};
pub use renumber::{RenumberError, Renumbering};
pub use triangulation::{EdgeRef, FlipError, Quad, SegmentWalk, Triangulation, ValidationError, NONE};
