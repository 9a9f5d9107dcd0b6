//! Reading point sets and meshes from text, and writing meshes as text.
//!
//! Everything here parses a `&str` and writes a `String`: opening files is
//! the caller's business (the CLI), so this module never touches the file
//! system. Readers never panic on any input; they return a [`ParseError`]
//! that names the 1-based line (and, where it helps, the column, the token
//! and the JSON element) and the reason. Every point read carries its
//! [`Origin`], so a caller can later report "file:line" for a point that a
//! [`PointSet`](crate::PointSet) refused or merged.
//!
//! Point formats ([`Format`], [`read_points`]): plain text (`x y` or `x,y` per
//! line), Triangle's `.node`, and GeoJSON (`Point`, `MultiPoint`,
//! `GeometryCollection`, in a bare geometry, a `Feature` or a
//! `FeatureCollection`).
//!
//! Mesh formats (points + counter-clockwise triangles, 0-based indices), each
//! written and read back: the JSON mesh contract ([`mesh_json`],
//! [`read_mesh_json`]), OFF, Triangle's `.node` + `.ele`, and GeoJSON
//! polygons.
//!
//! Floats are written in the shortest form that reads back to the identical
//! `f64` and read with correct rounding, so every writer/reader pair
//! round-trips coordinates bit for bit (except `-0.0`, which is written as is
//! but equals `0.0` for every geometric purpose).

mod error;
mod geojson;
mod json;
mod lines;
mod mesh;
mod mesh_json;
mod off;
mod text;
mod triangle;

pub use error::{Origin, ParseError, Reason};
pub use geojson::{read_geojson, read_geojson_domain, read_geojson_mesh, write_geojson_mesh};
pub use mesh::{MeshData, MeshError};
pub use mesh_json::{mesh_data_json, mesh_json, read_mesh_json, shared_geometry_json, MeshOut};
pub use off::{read_off, write_off};
pub use text::{read_check_points, read_text, write_points_text, write_points_text_z};
pub use triangle::{
    poly_text, read_ele, read_node, read_node_ele, read_poly, read_poly_for_node, write_edge, write_ele, write_neigh,
    write_node, write_node_ele, write_poly, NodeEleError, NodeFile, PolyFile,
};

use crate::{DomainSpec, Fill, Point};

/// Points as read from a source, each with where it came from
/// (`origins[i]` is the origin of `points[i]`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParsedPoints {
    /// The coordinates, in source order (duplicates not yet merged).
    pub points: Vec<Point>,
    /// Where each point came from, one per point.
    pub origins: Vec<Origin>,
    /// One height (`z`) per point, when the source gives them (`x y z` text,
    /// the first attribute of a `.node` or `.poly` vertex, GeoJSON positions
    /// with three coordinates).
    pub heights: Option<Vec<f64>>,
}

/// A domain as read from a source (`.poly`, GeoJSON polygons and lines, or
/// just points): points, segments between them (input indices, before
/// duplicates are merged), hole points and the region rule, each segment and
/// hole with its origin for messages.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParsedDomain {
    /// The points with their origins and heights.
    pub points: ParsedPoints,
    /// Constrained segments, as pairs of input point indices (0-based).
    pub segments: Vec<[u32; 2]>,
    /// Where each segment came from, one per segment.
    pub segment_origins: Vec<Origin>,
    /// Hole points: each marks the region around it (bounded by segments) as removed.
    pub holes: Vec<Point>,
    /// Where each hole point came from, one per hole.
    pub hole_origins: Vec<Origin>,
    /// Which region the segments bound ([`Fill`]).
    pub fill: Fill,
}

impl ParsedDomain {
    /// Points only: no segment, no hole (triangulate the convex hull as always).
    pub fn is_plain(&self) -> bool {
        self.segments.is_empty() && self.holes.is_empty()
    }

    /// The [`DomainSpec`] over the deduplicated points, given the input to
    /// point-set index map ([`crate::Deduplicated::index_map`]). Segment `k`
    /// of the spec is segment `k` here.
    pub fn spec(&self, index_map: &[u32]) -> DomainSpec {
        DomainSpec {
            segments: self.segments.iter().map(|s| s.map(|v| index_map[v as usize])).collect(),
            holes: self.holes.clone(),
            fill: self.fill,
        }
    }
}

impl From<ParsedPoints> for ParsedDomain {
    fn from(points: ParsedPoints) -> Self {
        ParsedDomain { points, fill: Fill::ConvexHull, ..ParsedDomain::default() }
    }
}

impl From<PolyFile> for ParsedDomain {
    /// Triangle's convention: the segments enclose the region (a `.poly`
    /// without segments is its convex hull).
    fn from(poly: PolyFile) -> Self {
        let fill = if poly.segments.is_empty() { Fill::ConvexHull } else { Fill::Enclosed };
        ParsedDomain {
            points: poly.points,
            segments: poly.segments,
            segment_origins: poly.segment_origins,
            holes: poly.holes,
            hole_origins: poly.hole_origins,
            fill,
        }
    }
}

/// Reads a domain: `.poly` ([`read_poly`]), GeoJSON ([`read_geojson_domain`]),
/// or any point format as a plain point set.
pub fn read_domain(text: &str, format: Format) -> Result<ParsedDomain, ParseError> {
    match format {
        Format::Poly => read_poly(text).map(ParsedDomain::from),
        Format::GeoJson => read_geojson_domain(text),
        other => read_points(text, other).map(ParsedDomain::from),
    }
}

/// The point formats [`read_points`] understands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Format {
    /// `x y` or `x,y` per line.
    Text,
    /// Triangle's `.node`.
    Node,
    /// GeoJSON points.
    GeoJson,
    /// Triangle's `.poly` (points, segments, holes; [`read_domain`]).
    Poly,
}

impl Format {
    /// The format a file name's extension stands for (case-insensitive):
    /// `.txt`, `.xy`, `.xyz`, `.csv`, `.pts` are text, `.node` and `.poly` are Triangle's,
    /// `.geojson` and `.json` are GeoJSON. `None` for anything else, or no
    /// extension.
    ///
    /// ```
    /// use trivolve_geom::formats::Format;
    /// assert_eq!(Format::from_path_extension("data/points.CSV"), Some(Format::Text));
    /// assert_eq!(Format::from_path_extension("a.b/mesh.node"), Some(Format::Node));
    /// assert_eq!(Format::from_path_extension("points"), None);
    /// ```
    pub fn from_path_extension(path: &str) -> Option<Format> {
        match extension(path)?.as_str() {
            "txt" | "xy" | "xyz" | "csv" | "pts" => Some(Format::Text),
            "node" => Some(Format::Node),
            "poly" => Some(Format::Poly),
            "geojson" | "json" => Some(Format::GeoJson),
            _ => None,
        }
    }

    /// The format's name as messages show it (`text`, `.node`, `GeoJSON`, `.poly`).
    pub fn name(self) -> &'static str {
        match self {
            Format::Text => "text",
            Format::Node => ".node",
            Format::GeoJson => "GeoJSON",
            Format::Poly => ".poly",
        }
    }
}

/// The mesh formats this module writes and reads back.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MeshFormat {
    /// The JSON mesh contract ([`mesh_json`]).
    Json,
    /// OFF ([`write_off`]).
    Off,
    /// Triangle's `.node` + `.ele` pair ([`write_node_ele`]).
    NodeEle,
    /// GeoJSON triangles ([`write_geojson_mesh`]).
    GeoJson,
}

impl MeshFormat {
    /// `.json`, `.off`, `.ele`, `.geojson` (case-insensitive); `None` otherwise.
    pub fn from_path_extension(path: &str) -> Option<MeshFormat> {
        match extension(path)?.as_str() {
            "json" => Some(MeshFormat::Json),
            "off" => Some(MeshFormat::Off),
            "ele" => Some(MeshFormat::NodeEle),
            "geojson" => Some(MeshFormat::GeoJson),
            _ => None,
        }
    }
}

/// The lower-cased extension of the last component of `path`.
fn extension(path: &str) -> Option<String> {
    let name = path.rsplit(['/', '\\']).next().unwrap_or(path);
    let (stem, ext) = name.rsplit_once('.')?;
    (!stem.is_empty() && !ext.is_empty()).then(|| ext.to_ascii_lowercase())
}

/// Reads points in the given format.
pub fn read_points(text: &str, format: Format) -> Result<ParsedPoints, ParseError> {
    match format {
        Format::Text => read_text(text),
        Format::Node => read_node(text).map(|n| n.points),
        Format::GeoJson => read_geojson(text),
        Format::Poly => read_poly(text).map(|p| p.points),
    }
}

#[cfg(test)]
mod round_trip_tests;
