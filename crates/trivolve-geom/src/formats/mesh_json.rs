//! The JSON mesh contract shared by every trivolve tool:
//!
//! ```json
//! {"points": [[x, y], ...], "triangles": [[a, b, c], ...], "cost": 12.5, ...}
//! ```
//!
//! `points` are coordinates, `triangles` 0-based counter-clockwise vertex
//! triples; any other top-level key is kept as is ([`MeshData::extra`]), so
//! other tools can add results ("cost", "objective", "criteria") without a
//! new format. A terrain's points are `[x, y, z]`; the mesh of a domain adds
//! `"segments": [[a, b], ...]` (its constrained edges) and `"holes": [[x, y],
//! ...]`. A plain mesh is written exactly as before.

use std::fmt::Write;

use super::json;
use super::{MeshData, ParseError, Reason};
use crate::{Domain, Point, PointSet, Triangulation};

/// Writes `t` as a JSON mesh, followed by the `extra` keys (in the map's
/// order, which is sorted by key). Keys named `points` or `triangles` in `extra` are skipped: the mesh
/// itself always wins.
///
/// One point and one triangle per line; coordinates in the shortest form
/// that reads back to the identical `f64`.
///
/// ```
/// use trivolve_geom::{delaunay, formats, generate, PointSet};
/// let t = delaunay(&PointSet::new(generate::uniform(10, 1)).unwrap().points);
/// let mut extra = serde_json::Map::new();
/// extra.insert("cost".into(), 1.5.into());
/// let text = formats::mesh_json(&t, extra);
/// let back = formats::read_mesh_json(&text).unwrap();
/// assert_eq!(back.triangles, t.triangles());
/// assert_eq!(back.extra["cost"], 1.5);
/// ```
pub fn mesh_json(t: &Triangulation, extra: serde_json::Map<String, serde_json::Value>) -> String {
    write_mesh_json(&Parts::of(t), &extra)
}

/// Writes a [`MeshData`] (points, triangles and its extra keys) as a JSON mesh.
pub fn mesh_data_json(mesh: &MeshData) -> String {
    let parts = Parts {
        points: &mesh.points,
        heights: mesh.heights.as_deref(),
        triangles: &mesh.triangles,
        domain: (!mesh.segments.is_empty() || !mesh.holes.is_empty()).then_some((&mesh.segments[..], &mesh.holes[..])),
    };
    write_mesh_json(&parts, &mesh.extra)
}

/// What a JSON mesh holds besides the extra keys.
struct Parts<'a> {
    points: &'a [Point],
    heights: Option<&'a [f64]>,
    triangles: &'a [[u32; 3]],
    domain: Option<(&'a [[u32; 2]], &'a [Point])>,
}

impl<'a> Parts<'a> {
    fn of(t: &'a Triangulation) -> Self {
        Parts {
            points: t.points().points(),
            heights: t.points().heights(),
            triangles: t.triangles(),
            domain: t.domain().map(|d| (d.segments(), d.holes())),
        }
    }
}

/// A JSON mesh being assembled: the triangulation plus result keys that
/// other crates add one at a time.
///
/// ```
/// use trivolve_geom::{delaunay, formats::MeshOut, generate, PointSet};
/// let t = delaunay(&PointSet::new(generate::uniform(10, 1)).unwrap().points);
/// let text = MeshOut::new(&t).with("objective", "0.6*mw + 0.4*mamis").with("cost", 3.25).to_json();
/// assert!(text.contains("\"cost\": 3.25"));
/// ```
#[derive(Clone, Debug)]
pub struct MeshOut<'a> {
    triangulation: &'a Triangulation,
    extra: serde_json::Map<String, serde_json::Value>,
}

impl<'a> MeshOut<'a> {
    /// A writer for `triangulation`, with no extra keys yet.
    pub fn new(triangulation: &'a Triangulation) -> Self {
        MeshOut { triangulation, extra: serde_json::Map::new() }
    }

    /// Adds (or replaces) top-level key `key`.
    pub fn with(mut self, key: impl Into<String>, value: impl Into<serde_json::Value>) -> Self {
        self.insert(key, value);
        self
    }

    /// Adds (or replaces) top-level key `key`.
    pub fn insert(&mut self, key: impl Into<String>, value: impl Into<serde_json::Value>) -> &mut Self {
        self.extra.insert(key.into(), value.into());
        self
    }

    /// The keys added so far.
    pub fn extra(&self) -> &serde_json::Map<String, serde_json::Value> {
        &self.extra
    }

    /// The mesh as a JSON text: `points`, `triangles`, the domain's `segments` and `holes` when it
    /// has them, and the extra keys.
    pub fn to_json(&self) -> String {
        write_mesh_json(&Parts::of(self.triangulation), &self.extra)
    }
}

/// Appends `x` as JSON: serde_json's shortest round-trip form ("0.1",
/// "1e-300", "-0.0"). Non-finite values cannot occur in a point set.
pub(crate) fn push_f64(out: &mut String, x: f64) {
    match serde_json::to_string(&x) {
        Ok(s) => out.push_str(&s),
        Err(_) => out.push_str("null"),
    }
}

/// The keys the mesh itself writes, never taken from the extra keys.
const MESH_KEYS: [&str; 4] = ["points", "triangles", "segments", "holes"];

/// Appends point `p` as a JSON mesh writes it: `[x, y]`, or `[x, y, z]`.
fn push_point(out: &mut String, p: Point, z: Option<f64>) {
    out.push('[');
    push_f64(out, p.x);
    out.push_str(", ");
    push_f64(out, p.y);
    if let Some(z) = z {
        out.push_str(", ");
        push_f64(out, z);
    }
    out.push(']');
}

/// Appends a domain's `"segments"` and `"holes"` values, each on one line,
/// after `sep` and its key.
fn push_domain(out: &mut String, segments: &[[u32; 2]], holes: &[Point], sep: &str) {
    let _ = write!(out, "{sep}\"segments\": [");
    for (i, [a, b]) in segments.iter().enumerate() {
        let _ = write!(out, "{}[{a}, {b}]", if i == 0 { "" } else { ", " });
    }
    let _ = write!(out, "]{sep}\"holes\": [");
    for (i, h) in holes.iter().enumerate() {
        out.push_str(if i == 0 { "" } else { ", " });
        push_point(out, *h, None);
    }
    out.push(']');
}

/// The keys of a JSON mesh of `points` (in `domain`, when given) besides
/// its triangles, for a document that holds several triangulations of the
/// same points and writes them once (FRONT.json): `"points"` on one line
/// (`[x, y, z]` with heights) and, for a domain, `"segments"` and
/// `"holes"`, written by the code that writes them in a JSON mesh, one key
/// per line, each line ending with `,` and a newline.
///
/// ```
/// use trivolve_geom::{formats, Point, PointSet};
/// let corners = vec![Point::new(0.0, 0.0), Point::new(1.0, 0.5), Point::new(0.0, 1.0)];
/// let points = PointSet::new(corners).unwrap().points;
/// assert_eq!(formats::shared_geometry_json(&points, None), "  \"points\": [[0.0, 0.0], [1.0, 0.5], [0.0, 1.0]],\n");
/// ```
pub fn shared_geometry_json(points: &PointSet, domain: Option<&Domain>) -> String {
    let mut out = String::with_capacity(24 * points.len() + 32);
    out.push_str("  \"points\": [");
    for (i, p) in points.points().iter().enumerate() {
        out.push_str(if i == 0 { "" } else { ", " });
        push_point(&mut out, *p, points.heights().and_then(|h| h.get(i)).copied());
    }
    out.push(']');
    if let Some(d) = domain {
        push_domain(&mut out, d.segments(), d.holes(), ",\n  ");
    }
    out.push_str(",\n");
    out
}

fn write_mesh_json(parts: &Parts<'_>, extra: &serde_json::Map<String, serde_json::Value>) -> String {
    let (points, triangles) = (parts.points, parts.triangles);
    let mut out = String::with_capacity(48 * points.len() + 24 * triangles.len() + 64);
    out.push_str("{\n  \"points\": [");
    for (i, p) in points.iter().enumerate() {
        out.push_str(if i == 0 { "\n    " } else { ",\n    " });
        push_point(&mut out, *p, parts.heights.and_then(|h| h.get(i)).copied());
    }
    out.push_str(if points.is_empty() { "],\n" } else { "\n  ],\n" });
    out.push_str("  \"triangles\": [");
    for (i, t) in triangles.iter().enumerate() {
        let sep = if i == 0 { "\n    " } else { ",\n    " };
        let _ = write!(out, "{sep}[{}, {}, {}]", t[0], t[1], t[2]);
    }
    out.push_str(if triangles.is_empty() { "]" } else { "\n  ]" });
    if let Some((segments, holes)) = parts.domain {
        push_domain(&mut out, segments, holes, ",\n  ");
    }
    for (key, value) in extra {
        if MESH_KEYS.contains(&key.as_str()) {
            continue;
        }
        // Serializing a String key and a Value cannot fail.
        let key = serde_json::to_string(key).unwrap_or_default();
        let value = serde_json::to_string(value).unwrap_or_else(|_| "null".into());
        let _ = write!(out, ",\n  {key}: {value}");
    }
    out.push_str("\n}\n");
    out
}

/// Reads a JSON mesh. Errors name the line and the element at fault, e.g.
/// `line 40: triangles[4]: index 99 out of range (12 points)`. Only the
/// shape is checked here (numbers, integer indices in range); the geometry
/// is checked by [`MeshData::into_triangulation`].
pub fn read_mesh_json(text: &str) -> Result<MeshData, ParseError> {
    let doc = json::parse(text)?;
    let root = doc.root();
    let Some(members) = root.members()? else {
        return Err(root.unexpected("mesh", "a JSON object with \"points\" and \"triangles\""));
    };
    // The last of a repeated key wins, as in serde_json.
    let field = |key: &str| {
        members.iter().rev().find(|(k, _)| k == key).map(|(_, v)| *v).ok_or_else(|| {
            ParseError::at_line(root.line(), Reason::Invalid(format!("missing key \"{key}\""))).in_element("mesh")
        })
    };
    let points_node = field("points")?;
    let triangles_node = field("triangles")?;

    let point_items = points_node.as_array().ok_or_else(|| points_node.unexpected("points", "an array of [x, y]"))?;
    let mut points = Vec::with_capacity(point_items.len());
    // The first point decides: [x, y] everywhere, or [x, y, z] everywhere.
    let mut heights: Option<Vec<f64>> = None;
    for (i, item) in point_items.iter().enumerate() {
        let name = format!("points[{i}]");
        let with_z = i == 0 && matches!(item.as_array().as_deref(), Some([_, _, _])) || heights.is_some();
        match (item.as_array().as_deref(), with_z) {
            (Some([x, y]), false) => points.push(Point::new(x.coordinate(&name)?, y.coordinate(&name)?)),
            (Some([x, y, z]), true) => {
                points.push(Point::new(x.coordinate(&name)?, y.coordinate(&name)?));
                heights.get_or_insert_with(Vec::new).push(z.coordinate(&name)?);
            }
            (Some(other), _) => {
                let expected = if with_z { "[x, y, z] (as points[0])" } else { "[x, y]" };
                return Err(item.error(&name, Reason::ValueCount { expected: expected.into(), found: other.len() }));
            }
            (None, _) => return Err(item.unexpected(&name, "[x, y]")),
        }
    }

    let triangle_items =
        triangles_node.as_array().ok_or_else(|| triangles_node.unexpected("triangles", "an array of [a, b, c]"))?;
    let mut triangles = Vec::with_capacity(triangle_items.len());
    for (i, item) in triangle_items.iter().enumerate() {
        let name = format!("triangles[{i}]");
        let corners = match item.as_array() {
            Some(c) if c.len() == 3 => c,
            Some(other) => {
                return Err(item.error(&name, Reason::ValueCount { expected: "[a, b, c]".into(), found: other.len() }))
            }
            None => return Err(item.unexpected(&name, "[a, b, c]")),
        };
        let mut tri = [0u32; 3];
        for (slot, corner) in tri.iter_mut().zip(&corners) {
            *slot = corner.index(&name, points.len(), "points")?;
        }
        triangles.push(tri);
    }

    let last = |key: &str| members.iter().rev().find(|(k, _)| k == key).map(|(_, v)| *v);
    let mut segments = Vec::new();
    if let Some(node) = last("segments") {
        let items = node.as_array().ok_or_else(|| node.unexpected("segments", "an array of [a, b]"))?;
        for (i, item) in items.iter().enumerate() {
            let name = format!("segments[{i}]");
            match item.as_array().as_deref() {
                Some([a, b]) => {
                    segments.push([a.index(&name, points.len(), "points")?, b.index(&name, points.len(), "points")?])
                }
                Some(other) => {
                    return Err(item.error(&name, Reason::ValueCount { expected: "[a, b]".into(), found: other.len() }))
                }
                None => return Err(item.unexpected(&name, "[a, b]")),
            }
        }
    }
    let mut holes = Vec::new();
    if let Some(node) = last("holes") {
        let items = node.as_array().ok_or_else(|| node.unexpected("holes", "an array of [x, y]"))?;
        for (i, item) in items.iter().enumerate() {
            let name = format!("holes[{i}]");
            match item.as_array().as_deref() {
                Some([x, y]) => holes.push(Point::new(x.coordinate(&name)?, y.coordinate(&name)?)),
                Some(other) => {
                    return Err(item.error(&name, Reason::ValueCount { expected: "[x, y]".into(), found: other.len() }))
                }
                None => return Err(item.unexpected(&name, "[x, y]")),
            }
        }
    }
    let mut extra = serde_json::Map::new();
    for (key, value) in &members {
        if !MESH_KEYS.contains(&key.as_str()) {
            extra.insert(key.clone(), value.to_serde(key)?);
        }
    }
    Ok(MeshData { points, triangles, extra, heights, segments, holes })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::MeshError;
    use crate::{delaunay, generate, PointSet};

    fn square() -> Triangulation {
        let pts = vec![Point::new(0.0, 0.0), Point::new(1.0, 0.0), Point::new(1.0, 1.0), Point::new(0.0, 1.0)];
        delaunay(&PointSet::new(pts).unwrap().points)
    }

    fn err(text: &str) -> ParseError {
        read_mesh_json(text).unwrap_err()
    }

    #[test]
    fn extra_keys_are_written_and_read_back() {
        let t = delaunay(&PointSet::new(generate::uniform(12, 3)).unwrap().points);
        let criteria = serde_json::json!({"mw": 12.5, "mamia": 31.25, "names": ["a", "b"]});
        let text = MeshOut::new(&t)
            .with("cost", 0.1)
            .with("objective", "0.6*mw + 0.4*mamis")
            .with("criteria", criteria.clone())
            .with("generations", 100u64)
            .to_json();
        let back = read_mesh_json(&text).unwrap();
        assert_eq!(back.extra["cost"], 0.1);
        assert_eq!(back.extra["objective"], "0.6*mw + 0.4*mamis");
        assert_eq!(back.extra["criteria"], criteria);
        assert_eq!(back.extra["generations"], 100);
        assert_eq!(back.points, t.points().points());
        // The whole text is plain JSON for any other reader.
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["triangles"].as_array().unwrap().len(), t.num_triangles());
        // Rewriting the data gives the same text.
        assert_eq!(mesh_data_json(&back), text);
    }

    #[test]
    fn extra_keys_cannot_replace_the_mesh() {
        let t = square();
        let mut extra = serde_json::Map::new();
        extra.insert("points".into(), serde_json::json!([]));
        extra.insert("triangles".into(), serde_json::json!("no"));
        let back = read_mesh_json(&mesh_json(&t, extra)).unwrap();
        assert_eq!(back.points.len(), 4);
        assert!(back.extra.is_empty());
    }

    #[test]
    fn bad_elements_are_named_with_their_line() {
        let text = "{\n\"points\": [[0, 0], [1, 0], [1, 1]],\n\"triangles\": [\n[0, 1, 2],\n[0, 1, 99]\n]\n}";
        let e = err(text);
        assert_eq!(e.to_string(), "line 5: triangles[1]: index 99 out of range (3 points)");
        assert_eq!(e.detail(), "triangles[1]: index 99 out of range (3 points)");
        assert_eq!(
            err(r#"{"points": [[0, 0], [1]], "triangles": []}"#).to_string(),
            "line 1: points[1]: expected [x, y], found 1 values"
        );
        assert_eq!(
            err(r#"{"points": [[0, "a"]], "triangles": []}"#).detail(),
            "points[0]: expected a number, found '\"a\"'"
        );
        assert_eq!(
            err(r#"{"points": [[0, 1e999]], "triangles": []}"#).detail(),
            "points[0]: coordinate is not finite ('1e999')"
        );
        assert_eq!(
            err(r#"{"points": [[0, 0]], "triangles": [[0, 0]]}"#).detail(),
            "triangles[0]: expected [a, b, c], found 2 values"
        );
        assert_eq!(
            err(r#"{"points": [[0, 0]], "triangles": [[0, -1, 0]]}"#).detail(),
            "triangles[0]: index -1 out of range (1 points)"
        );
        assert_eq!(
            err(r#"{"points": [[0, 0]], "triangles": [[0, 0.5, 0]]}"#).detail(),
            "triangles[0]: expected an integer vertex index, found '0.5'"
        );
        assert_eq!(err(r#"{"points": []}"#).detail(), "mesh: missing key \"triangles\"");
        assert_eq!(
            err(r#"{"points": {}, "triangles": []}"#).detail(),
            "points: expected an array of [x, y], found 'an object'"
        );
        assert_eq!(
            err("[1, 2]").detail(),
            "mesh: expected a JSON object with \"points\" and \"triangles\", found 'an array'"
        );
        let e = err("{\"points\": [[0, 0],\n [1, 0]\n");
        assert_eq!((e.line, e.reason.clone()), (Some(3), Reason::Json("EOF while parsing a list".into())));
    }

    #[test]
    fn duplicate_points_are_an_error_not_merged() {
        let mesh = read_mesh_json(r#"{"points": [[0, 0], [1, 0], [0, 1], [1, 0]], "triangles": [[0, 1, 2]]}"#).unwrap();
        assert_eq!(
            mesh.into_triangulation().unwrap_err(),
            MeshError::Points(crate::PointSetError::DuplicateRefused { kept: 1, dropped: 3 })
        );
    }

    #[test]
    fn invalid_triangles_are_reported_by_validation() {
        let cw = read_mesh_json(r#"{"points": [[0, 0], [1, 0], [0, 1]], "triangles": [[0, 2, 1]]}"#).unwrap();
        assert!(matches!(
            cw.into_triangulation(),
            Err(MeshError::Triangles(crate::ValidationError::NotCounterClockwise { tri: 0, .. }))
        ));
        let flipped =
            read_mesh_json(r#"{"points": [[0, 0], [1, 0], [1, 1], [0, 1]], "triangles": [[0, 1, 2], [0, 3, 2]]}"#)
                .unwrap();
        assert!(matches!(flipped.into_triangulation(), Err(MeshError::Triangles(_))));
        let missing =
            read_mesh_json(r#"{"points": [[0, 0], [1, 0], [1, 1], [0, 1]], "triangles": [[0, 1, 2]]}"#).unwrap();
        assert!(matches!(missing.into_triangulation(), Err(MeshError::Triangles(_))));
    }

    #[test]
    fn an_empty_mesh_writes_valid_json() {
        let text = mesh_data_json(&MeshData::default());
        let back = read_mesh_json(&text).unwrap();
        assert_eq!(back, MeshData::default());
    }
}
