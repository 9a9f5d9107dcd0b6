//! GeoJSON (RFC 7946): points in, triangles out.
//!
//! Reading takes the points of `Point`, `MultiPoint` and `GeometryCollection`
//! geometries, bare or in a `Feature` or `FeatureCollection`; a feature with
//! a `null` geometry has no location and contributes nothing; any other
//! geometry type is an error naming it. A position's altitude, if present,
//! is ignored. Writing gives a `FeatureCollection` of one `Polygon` per
//! triangle (a closed counter-clockwise ring, as RFC 7946 asks of exterior
//! rings) with properties `triangle` (its index) and `vertices` (its three
//! point indices), which is what lets [`read_geojson_mesh`] rebuild the mesh
//! exactly.

use std::fmt::Write;

use super::json::{self, Node};
use super::mesh_json::push_f64;
use super::{MeshData, Origin, ParseError, ParsedPoints, Reason};
use crate::{Point, Triangulation};

/// Reads the points of a GeoJSON text. A point's origin is the line of its
/// position and the index of its feature (0 for a bare geometry).
///
/// ```
/// use trivolve_geom::formats::read_geojson;
/// let text = r#"{"type": "FeatureCollection", "features": [
///   {"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [1, 2]}},
///   {"type": "Feature", "properties": {}, "geometry": {"type": "MultiPoint", "coordinates": [[3, 4], [5, 6]]}}
/// ]}"#;
/// let read = read_geojson(text).unwrap();
/// assert_eq!(read.points.len(), 3);
/// assert_eq!(read.origins[2].feature, Some(1));
/// ```
pub fn read_geojson(text: &str) -> Result<ParsedPoints, ParseError> {
    let doc = json::parse(text)?;
    let root = doc.root();
    let mut read = ParsedPoints::default();
    match type_of(&root, "root")?.as_str() {
        "FeatureCollection" => {
            let features = root.get("features")?.ok_or_else(|| missing(&root, "root", "features"))?;
            let items = features.as_array().ok_or_else(|| features.unexpected("features", "an array of features"))?;
            for (i, feature) in items.iter().enumerate() {
                read_feature(feature, &format!("features[{i}]"), i, &mut read)?;
            }
        }
        "Feature" => read_feature(&root, "feature", 0, &mut read)?,
        _ => read_geometry(&root, "geometry", 0, &mut read)?,
    }
    Ok(read)
}

fn type_of(node: &Node<'_>, element: &str) -> Result<String, ParseError> {
    if !node.is_object() {
        return Err(node.unexpected(element, "a GeoJSON object"));
    }
    let ty = node.get("type")?.ok_or_else(|| missing(node, element, "type"))?;
    ty.as_str().ok_or_else(|| ty.unexpected(&format!("{element}.type"), "a string"))
}

fn missing(node: &Node<'_>, element: &str, key: &str) -> ParseError {
    node.error(element, Reason::Invalid(format!("missing member \"{key}\"")))
}

fn read_feature(node: &Node<'_>, element: &str, index: usize, read: &mut ParsedPoints) -> Result<(), ParseError> {
    let ty = type_of(node, element)?;
    if ty != "Feature" {
        return Err(node.error(element, Reason::Expected { expected: "a Feature".into(), found: ty }));
    }
    let geometry = node.get("geometry")?.ok_or_else(|| missing(node, element, "geometry"))?;
    if geometry.is_null() {
        return Ok(());
    }
    read_geometry(&geometry, &format!("{element}.geometry"), index, read)
}

fn read_geometry(node: &Node<'_>, element: &str, feature: usize, read: &mut ParsedPoints) -> Result<(), ParseError> {
    match type_of(node, element)?.as_str() {
        "Point" => {
            let c = node.get("coordinates")?.ok_or_else(|| missing(node, element, "coordinates"))?;
            push_position(&c, &format!("{element}.coordinates"), feature, read)
        }
        "MultiPoint" => {
            let c = node.get("coordinates")?.ok_or_else(|| missing(node, element, "coordinates"))?;
            let name = format!("{element}.coordinates");
            let items = c.as_array().ok_or_else(|| c.unexpected(&name, "an array of positions"))?;
            for (i, p) in items.iter().enumerate() {
                push_position(p, &format!("{name}[{i}]"), feature, read)?;
            }
            Ok(())
        }
        "GeometryCollection" => {
            let g = node.get("geometries")?.ok_or_else(|| missing(node, element, "geometries"))?;
            let name = format!("{element}.geometries");
            let items = g.as_array().ok_or_else(|| g.unexpected(&name, "an array of geometries"))?;
            for (i, child) in items.iter().enumerate() {
                read_geometry(child, &format!("{name}[{i}]"), feature, read)?;
            }
            Ok(())
        }
        other => Err(node.error(element, Reason::UnsupportedGeometry(other.to_string()))),
    }
}

/// A position `[x, y]` or `[x, y, altitude]`.
fn position(node: &Node<'_>, element: &str) -> Result<Point, ParseError> {
    match node.as_array().as_deref() {
        Some([x, y]) | Some([x, y, _]) => Ok(Point::new(x.coordinate(element)?, y.coordinate(element)?)),
        Some(other) => {
            Err(node.error(element, Reason::ValueCount { expected: "a position [x, y]".into(), found: other.len() }))
        }
        None => Err(node.unexpected(element, "a position [x, y]")),
    }
}

fn push_position(node: &Node<'_>, element: &str, feature: usize, read: &mut ParsedPoints) -> Result<(), ParseError> {
    read.points.push(position(node, element)?);
    read.origins.push(Origin { line: node.line(), feature: Some(feature) });
    Ok(())
}

/// Writes `t` as a FeatureCollection of triangles.
pub fn write_geojson_mesh(t: &Triangulation) -> String {
    geojson_mesh_text(t.points().points(), t.triangles())
}

pub(crate) fn geojson_mesh_text(points: &[Point], tris: &[[u32; 3]]) -> String {
    let mut out = String::with_capacity(200 * tris.len() + 64);
    out.push_str("{\"type\": \"FeatureCollection\", \"features\": [");
    for (i, tri) in tris.iter().enumerate() {
        out.push_str(if i == 0 { "\n" } else { ",\n" });
        out.push_str("{\"type\": \"Feature\", \"geometry\": {\"type\": \"Polygon\", \"coordinates\": [[");
        for (k, &v) in tri.iter().chain(&tri[..1]).enumerate() {
            let p = points[v as usize];
            out.push_str(if k == 0 { "[" } else { ", [" });
            push_f64(&mut out, p.x);
            out.push_str(", ");
            push_f64(&mut out, p.y);
            out.push(']');
        }
        let _ = write!(
            out,
            "]]}}, \"properties\": {{\"triangle\": {i}, \"vertices\": [{}, {}, {}]}}}}",
            tri[0], tri[1], tri[2]
        );
    }
    out.push_str("\n]}\n");
    out
}

/// Reads back a mesh written by [`write_geojson_mesh`]: each feature a
/// triangle `Polygon` whose `vertices` property gives its point indices.
/// Without `vertices`, points are numbered in order of first appearance,
/// identical coordinates being one point.
pub fn read_geojson_mesh(text: &str) -> Result<MeshData, ParseError> {
    let doc = json::parse(text)?;
    let root = doc.root();
    let ty = type_of(&root, "root")?;
    if ty != "FeatureCollection" {
        return Err(root.error("root", Reason::Expected { expected: "a FeatureCollection".into(), found: ty }));
    }
    let features = root.get("features")?.ok_or_else(|| missing(&root, "root", "features"))?;
    let items = features.as_array().ok_or_else(|| features.unexpected("features", "an array of features"))?;

    // Either every feature names its vertices or none does; mixing the two
    // numberings could make one index mean two points.
    let named = match items.first() {
        Some(first) => vertices_of(first)?.is_some(),
        None => false,
    };
    let most = 3 * items.len();
    let mut by_index: Vec<Option<Point>> = Vec::new();
    let mut by_coordinates: std::collections::HashMap<(u64, u64), u32> = std::collections::HashMap::new();
    let mut triangles = Vec::with_capacity(items.len());
    for (i, feature) in items.iter().enumerate() {
        let element = format!("features[{i}]");
        let geometry = feature.get("geometry")?.ok_or_else(|| missing(feature, &element, "geometry"))?;
        let gname = format!("{element}.geometry");
        let gty = type_of(&geometry, &gname)?;
        if gty != "Polygon" {
            return Err(geometry.error(&gname, Reason::Expected { expected: "a Polygon".into(), found: gty }));
        }
        let rings = geometry.get("coordinates")?.ok_or_else(|| missing(&geometry, &gname, "coordinates"))?;
        let cname = format!("{gname}.coordinates");
        let ring = match rings.as_array().as_deref() {
            Some([ring]) => *ring,
            _ => return Err(rings.unexpected(&cname, "one ring")),
        };
        let ring_items = ring.as_array();
        let corners = match ring_items.as_deref() {
            Some(c @ [_, _, _, _]) => c,
            _ => return Err(ring.unexpected(&format!("{cname}[0]"), "a closed ring of 4 positions (a triangle)")),
        };
        let mut ps = [Point::new(0.0, 0.0); 4];
        for (k, (slot, c)) in ps.iter_mut().zip(corners).enumerate() {
            *slot = position(c, &format!("{cname}[0][{k}]"))?;
        }
        if ps[3] != ps[0] {
            return Err(ring.error(&format!("{cname}[0]"), Reason::Invalid("the ring is not closed".into())));
        }
        let mut tri = [0u32; 3];
        match (vertices_of(feature)?, named) {
            (Some(v), true) => {
                let vname = format!("{element}.properties.vertices");
                let id_items = v.as_array();
                let Some(ids @ [_, _, _]) = id_items.as_deref() else {
                    return Err(v.unexpected(&vname, "three point indices"));
                };
                for k in 0..3 {
                    let id = ids[k].index(&vname, most, "points at most")?;
                    if by_index.len() <= id as usize {
                        by_index.resize(id as usize + 1, None);
                    }
                    match by_index[id as usize] {
                        Some(p) if p != ps[k] => {
                            return Err(v.error(
                                &vname,
                                Reason::Invalid(format!("point {id} has other coordinates in an earlier feature")),
                            ))
                        }
                        _ => by_index[id as usize] = Some(ps[k]),
                    }
                    tri[k] = id;
                }
            }
            (None, false) => {
                for k in 0..3 {
                    // -0.0 and 0.0 are the same point.
                    let key = ((ps[k].x + 0.0).to_bits(), (ps[k].y + 0.0).to_bits());
                    let next = by_index.len() as u32;
                    let id = *by_coordinates.entry(key).or_insert(next);
                    if id == next {
                        by_index.push(Some(ps[k]));
                    }
                    tri[k] = id;
                }
            }
            _ => {
                return Err(feature.error(
                    &element,
                    Reason::Invalid("either every feature has a \"vertices\" property or none has".into()),
                ))
            }
        }
        triangles.push(tri);
    }
    let mut points = Vec::with_capacity(by_index.len());
    for (id, p) in by_index.into_iter().enumerate() {
        points.push(p.ok_or_else(|| {
            features.error("features", Reason::Invalid(format!("point {id} is a vertex of no triangle")))
        })?);
    }
    Ok(MeshData { points, triangles, ..MeshData::default() })
}

fn vertices_of<'d>(feature: &Node<'d>) -> Result<Option<Node<'d>>, ParseError> {
    match feature.get("properties")? {
        Some(properties) => properties.get("vertices"),
        None => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> ParseError {
        read_geojson(text).unwrap_err()
    }

    #[test]
    fn reads_every_container_of_points() {
        let bare = read_geojson(r#"{"type": "Point", "coordinates": [1.5, -2]}"#).unwrap();
        assert_eq!(bare.points, vec![Point::new(1.5, -2.0)]);
        assert_eq!(bare.origins, vec![Origin { line: 1, feature: Some(0) }]);

        let feature = read_geojson(
            r#"{"type": "Feature", "properties": null, "geometry": {"type": "MultiPoint", "coordinates": [[0, 0], [1, 0, 9]]}}"#,
        )
        .unwrap();
        assert_eq!(feature.points, vec![Point::new(0.0, 0.0), Point::new(1.0, 0.0)]);

        let collection = "{\"type\": \"FeatureCollection\", \"features\": [\n\
            {\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": [0, 0]}},\n\
            {\"type\": \"Feature\", \"geometry\": null},\n\
            {\"type\": \"Feature\", \"geometry\": {\"type\": \"GeometryCollection\", \"geometries\": [\n\
              {\"type\": \"Point\", \"coordinates\": [1, 1]},\n\
              {\"type\": \"MultiPoint\", \"coordinates\": [[2, 2]]}]}}\n]}";
        let read = read_geojson(collection).unwrap();
        assert_eq!(read.points, vec![Point::new(0.0, 0.0), Point::new(1.0, 1.0), Point::new(2.0, 2.0)]);
        assert_eq!(
            read.origins,
            vec![
                Origin { line: 2, feature: Some(0) },
                Origin { line: 5, feature: Some(2) },
                Origin { line: 6, feature: Some(2) }
            ]
        );
    }

    #[test]
    fn other_geometries_are_refused_by_name() {
        let e = err(
            "{\"type\": \"FeatureCollection\", \"features\": [\n{\"type\": \"Feature\", \"geometry\": {\"type\": \"Point\", \"coordinates\": [0, 0]}},\n{\"type\": \"Feature\", \"geometry\": {\"type\": \"LineString\", \"coordinates\": [[0, 0], [1, 1]]}}]}",
        );
        assert_eq!(
            e.to_string(),
            "line 3: features[1].geometry: unsupported geometry type 'LineString' (expected Point, MultiPoint or GeometryCollection)"
        );
        assert_eq!(e.reason, Reason::UnsupportedGeometry("LineString".into()));
        assert!(matches!(
            err(r#"{"type": "GeometryCollection", "geometries": [{"type": "Polygon", "coordinates": []}]}"#).reason,
            Reason::UnsupportedGeometry(ref t) if t == "Polygon"
        ));
    }

    #[test]
    fn malformed_geojson_is_named() {
        assert_eq!(err("{\"type\": \"Point\"}").detail(), "geometry: missing member \"coordinates\"");
        assert_eq!(err("{\"coordinates\": [0, 0]}").detail(), "root: missing member \"type\"");
        assert_eq!(err("[0, 0]").detail(), "root: expected a GeoJSON object, found 'an array'");
        assert_eq!(err(r#"{"type": 5}"#).detail(), "root.type: expected a string, found '5'");
        assert_eq!(
            err(r#"{"type": "Point", "coordinates": [0]}"#).detail(),
            "geometry.coordinates: expected a position [x, y], found 1 values"
        );
        assert_eq!(
            err(r#"{"type": "MultiPoint", "coordinates": [[0, 0], [1, "y"]]}"#).detail(),
            "geometry.coordinates[1]: expected a number, found '\"y\"'"
        );
        assert_eq!(
            err(r#"{"type": "Point", "coordinates": [0, 1e500]}"#).detail(),
            "geometry.coordinates: coordinate is not finite ('1e500')"
        );
        assert_eq!(
            err(r#"{"type": "FeatureCollection", "features": [{"type": "Point", "coordinates": [0, 0]}]}"#).detail(),
            "features[0]: expected a Feature, found 'Point'"
        );
        assert_eq!(err(r#"{"type": "FeatureCollection"}"#).detail(), "root: missing member \"features\"");
        let e = err("{\"type\": \"Point\",\n \"coordinates\": [0, 0,]}");
        assert_eq!((e.line, e.column), (Some(2), Some(23)));
    }

    #[test]
    fn meshes_without_vertex_numbers_are_numbered_by_first_appearance() {
        let text = r#"{"type": "FeatureCollection", "features": [
            {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]]]}},
            {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, 1], [0, 1], [-0.0, 0]]]}}]}"#;
        let mesh = read_geojson_mesh(text).unwrap();
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(mesh.to_triangulation().unwrap().num_triangles(), 2);
    }

    #[test]
    fn malformed_geojson_meshes_are_named() {
        let feature = |geometry: &str, props: &str| {
            format!(
                r#"{{"type": "FeatureCollection", "features": [{{"type": "Feature", "properties": {props}, "geometry": {geometry}}}]}}"#
            )
        };
        let tri = r#"{"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 0]]]}"#;
        let mesh_err = |text: String| read_geojson_mesh(&text).unwrap_err().detail();
        assert_eq!(
            mesh_err(feature(r#"{"type": "Point", "coordinates": [0, 0]}"#, "{}")),
            "features[0].geometry: expected a Polygon, found 'Point'"
        );
        assert_eq!(
            mesh_err(feature(
                r#"{"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]]}"#,
                "{}"
            )),
            "features[0].geometry.coordinates[0]: expected a closed ring of 4 positions (a triangle), found 'an array'"
        );
        assert_eq!(
            mesh_err(feature(r#"{"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 1]]]}"#, "{}")),
            "features[0].geometry.coordinates[0]: the ring is not closed"
        );
        assert_eq!(
            mesh_err(feature(tri, r#"{"vertices": [0, 1, 99]}"#)),
            "features[0].properties.vertices: index 99 out of range (3 points at most)"
        );
        assert_eq!(
            mesh_err(feature(tri, r#"{"vertices": [0, 2, 2]}"#)),
            "features[0].properties.vertices: point 2 has other coordinates in an earlier feature"
        );
        let tri2 = r#"{"type": "Polygon", "coordinates": [[[0, 0], [1, 1], [0, 1], [0, 0]]]}"#;
        let gap = format!(
            r#"{{"type": "FeatureCollection", "features": [
                {{"type": "Feature", "properties": {{"vertices": [0, 1, 3]}}, "geometry": {tri}}},
                {{"type": "Feature", "properties": {{"vertices": [0, 3, 4]}}, "geometry": {tri2}}}]}}"#
        );
        assert_eq!(read_geojson_mesh(&gap).unwrap_err().detail(), "features: point 2 is a vertex of no triangle");
        let mixed = format!(
            r#"{{"type": "FeatureCollection", "features": [
                {{"type": "Feature", "properties": {{"vertices": [0, 1, 2]}}, "geometry": {tri}}},
                {{"type": "Feature", "properties": {{}}, "geometry": {tri}}}]}}"#
        );
        assert_eq!(
            read_geojson_mesh(&mixed).unwrap_err().to_string(),
            "line 3: features[1]: either every feature has a \"vertices\" property or none has"
        );
        assert_eq!(
            mesh_err(r#"{"type": "Feature", "geometry": null}"#.to_string()),
            "root: expected a FeatureCollection, found 'Feature'"
        );
    }
}

/// A position `[x, y]` or `[x, y, z]`, with its altitude if given.
fn position_z(node: &Node<'_>, element: &str) -> Result<(Point, Option<f64>), ParseError> {
    match node.as_array().as_deref() {
        Some([x, y]) => Ok((Point::new(x.coordinate(element)?, y.coordinate(element)?), None)),
        Some([x, y, z]) => {
            Ok((Point::new(x.coordinate(element)?, y.coordinate(element)?), Some(z.coordinate(element)?)))
        }
        Some(other) => Err(node.error(
            element,
            Reason::ValueCount { expected: "a position [x, y] or [x, y, z]".into(), found: other.len() },
        )),
        None => Err(node.unexpected(element, "a position [x, y]")),
    }
}

/// What [`read_geojson_domain`] collects: points with optional heights, ring
/// and breakline segments (by input point index) with their origins.
#[derive(Default)]
struct DomainParts {
    points: ParsedPoints,
    z: Vec<Option<f64>>,
    /// The element of every point, for an error about a missing altitude.
    lines: Vec<(usize, String)>,
    rings: Vec<[u32; 2]>,
    ring_origins: Vec<Origin>,
    breaklines: Vec<[u32; 2]>,
    breakline_origins: Vec<Origin>,
    polygons: usize,
}

impl DomainParts {
    fn push(&mut self, node: &Node<'_>, element: &str, feature: usize) -> Result<u32, ParseError> {
        let (p, z) = position_z(node, element)?;
        self.points.points.push(p);
        self.points.origins.push(Origin { line: node.line(), feature: Some(feature) });
        self.z.push(z);
        self.lines.push((node.line(), element.to_string()));
        Ok(self.points.points.len() as u32 - 1)
    }

    /// The positions of a LineString (`closed`: a polygon ring, whose last
    /// position repeats the first and is not a new point), as segments.
    fn path(&mut self, node: &Node<'_>, element: &str, feature: usize, ring: bool) -> Result<(), ParseError> {
        let items = node.as_array().ok_or_else(|| node.unexpected(element, "an array of positions"))?;
        let least = if ring { 4 } else { 2 };
        if items.len() < least {
            return Err(node.error(
                element,
                Reason::Invalid(if ring {
                    format!("a ring needs at least 4 positions (closed), found {}", items.len())
                } else {
                    format!("a LineString needs at least 2 positions, found {}", items.len())
                }),
            ));
        }
        let take = if ring { items.len() - 1 } else { items.len() };
        if ring {
            let first = position_z(&items[0], &format!("{element}[0]"))?.0;
            let last = position_z(&items[take], &format!("{element}[{take}]"))?.0;
            if first != last {
                return Err(node.error(
                    element,
                    Reason::Invalid("the ring is not closed (last position differs from the first)".into()),
                ));
            }
        }
        let mut ids = Vec::with_capacity(take);
        for (k, item) in items[..take].iter().enumerate() {
            ids.push(self.push(item, &format!("{element}[{k}]"), feature)?);
        }
        let origin = Origin { line: node.line(), feature: Some(feature) };
        let count = if ring { ids.len() } else { ids.len() - 1 };
        for k in 0..count {
            let seg = [ids[k], ids[(k + 1) % ids.len()]];
            if ring {
                self.rings.push(seg);
                self.ring_origins.push(origin);
            } else {
                self.breaklines.push(seg);
                self.breakline_origins.push(origin);
            }
        }
        Ok(())
    }

    fn polygon(&mut self, node: &Node<'_>, element: &str, feature: usize) -> Result<(), ParseError> {
        let rings = node.as_array().ok_or_else(|| node.unexpected(element, "an array of rings"))?;
        if rings.is_empty() {
            return Err(node.error(element, Reason::Invalid("a Polygon needs an exterior ring".into())));
        }
        self.polygons += 1;
        for (k, ring) in rings.iter().enumerate() {
            self.path(ring, &format!("{element}[{k}]"), feature, true)?;
        }
        Ok(())
    }

    fn geometry(&mut self, node: &Node<'_>, element: &str, feature: usize) -> Result<(), ParseError> {
        let ty = type_of(node, element)?;
        if ty == "GeometryCollection" {
            let g = node.get("geometries")?.ok_or_else(|| missing(node, element, "geometries"))?;
            let name = format!("{element}.geometries");
            let items = g.as_array().ok_or_else(|| g.unexpected(&name, "an array of geometries"))?;
            for (i, child) in items.iter().enumerate() {
                self.geometry(child, &format!("{name}[{i}]"), feature)?;
            }
            return Ok(());
        }
        let c = node.get("coordinates")?.ok_or_else(|| missing(node, element, "coordinates"))?;
        let name = format!("{element}.coordinates");
        let list = |what: &str| c.as_array().ok_or_else(|| c.unexpected(&name, what));
        match ty.as_str() {
            "Point" => self.push(&c, &name, feature).map(|_| ()),
            "MultiPoint" => {
                for (i, p) in list("an array of positions")?.iter().enumerate() {
                    self.push(p, &format!("{name}[{i}]"), feature)?;
                }
                Ok(())
            }
            "LineString" => self.path(&c, &name, feature, false),
            "MultiLineString" => {
                for (i, l) in list("an array of LineStrings")?.iter().enumerate() {
                    self.path(l, &format!("{name}[{i}]"), feature, false)?;
                }
                Ok(())
            }
            "Polygon" => self.polygon(&c, &name, feature),
            "MultiPolygon" => {
                for (i, p) in list("an array of Polygons")?.iter().enumerate() {
                    self.polygon(p, &format!("{name}[{i}]"), feature)?;
                }
                Ok(())
            }
            other => Err(node.error(
                element,
                Reason::Invalid(format!(
                    "unsupported geometry type '{other}' (expected Point, MultiPoint, LineString, \
                     MultiLineString, Polygon, MultiPolygon or GeometryCollection)"
                )),
            )),
        }
    }
}

/// Reads a domain from GeoJSON: `Polygon` and `MultiPolygon` rings (exterior
/// and interior: holes) bound the region, `LineString` and `MultiLineString`
/// are breaklines that must be edges, `Point` and `MultiPoint` add points;
/// bare, in a `Feature` or a `FeatureCollection`. Positions may carry an
/// altitude, which becomes the point's height: then every position must.
/// Without any polygon the region is the convex hull. A ring's closing
/// position is not a new point; positions shared by several geometries are
/// one point once duplicates are merged.
pub fn read_geojson_domain(text: &str) -> Result<super::ParsedDomain, ParseError> {
    let doc = json::parse(text)?;
    let root = doc.root();
    let mut parts = DomainParts::default();
    match type_of(&root, "root")?.as_str() {
        "FeatureCollection" => {
            let features = root.get("features")?.ok_or_else(|| missing(&root, "root", "features"))?;
            let items = features.as_array().ok_or_else(|| features.unexpected("features", "an array of features"))?;
            for (i, feature) in items.iter().enumerate() {
                let element = format!("features[{i}]");
                let ty = type_of(feature, &element)?;
                if ty != "Feature" {
                    return Err(feature.error(&element, Reason::Expected { expected: "a Feature".into(), found: ty }));
                }
                let geometry = feature.get("geometry")?.ok_or_else(|| missing(feature, &element, "geometry"))?;
                if !geometry.is_null() {
                    parts.geometry(&geometry, &format!("{element}.geometry"), i)?;
                }
            }
        }
        "Feature" => {
            let geometry = root.get("geometry")?.ok_or_else(|| missing(&root, "feature", "geometry"))?;
            if !geometry.is_null() {
                parts.geometry(&geometry, "feature.geometry", 0)?;
            }
        }
        _ => parts.geometry(&root, "geometry", 0)?,
    }
    let with_z = parts.z.iter().filter(|z| z.is_some()).count();
    if with_z > 0 && with_z < parts.z.len() {
        let k = parts.z.iter().position(|z| z.is_none()).unwrap_or(0);
        let (line, element) = &parts.lines[k];
        return Err(ParseError::at_line(
            *line,
            Reason::Invalid(format!("{element}: this position has no altitude, but others have (heights need all)")),
        ));
    }
    if with_z > 0 {
        parts.points.heights = Some(parts.z.iter().map(|z| z.unwrap_or(0.0)).collect());
    }
    let rings = parts.rings.len();
    let fill = if parts.polygons > 0 { crate::Fill::EvenOdd { rings } } else { crate::Fill::ConvexHull };
    let mut segments = parts.rings;
    segments.extend(parts.breaklines);
    let mut segment_origins = parts.ring_origins;
    segment_origins.extend(parts.breakline_origins);
    Ok(super::ParsedDomain {
        points: parts.points,
        segments,
        segment_origins,
        holes: Vec::new(),
        hole_origins: Vec::new(),
        fill,
    })
}
