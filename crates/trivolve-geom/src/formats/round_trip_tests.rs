//! Every mesh writer against its reader: points come back bit for bit and
//! triangles unchanged, including coordinates at the edges of `f64`.

use super::*;
use crate::{delaunay, generate, Point, PointSet, Triangulation};

/// A writer on raw data followed by its reader.
type RoundTrip = fn(&MeshData) -> MeshData;

/// Each writer on raw data, for meshes that are not (or cannot yet be)
/// triangulations, paired with its reader.
fn writers() -> Vec<(&'static str, RoundTrip)> {
    vec![
        ("json", |m| read_mesh_json(&mesh_data_json(m)).unwrap()),
        ("off", |m| read_off(&off::off_text(&m.points, &m.triangles)).unwrap()),
        ("node+ele", |m| read_node_ele(&triangle::node_text(&m.points), &triangle::ele_text(&m.triangles)).unwrap()),
        ("geojson", |m| read_geojson_mesh(&geojson::geojson_mesh_text(&m.points, &m.triangles)).unwrap()),
    ]
}

fn mesh_of(points: Vec<Point>) -> Triangulation {
    delaunay(&PointSet::new(points).unwrap().points)
}

fn p(x: f64, y: f64) -> Point {
    Point::new(x, y)
}

/// Meshes whose coordinates are hard to print and read back exactly.
fn tricky_meshes() -> Vec<Triangulation> {
    let max = f64::MAX;
    vec![
        mesh_of(generate::uniform(300, 11)),
        mesh_of(generate::gaussian(100, 12)),
        mesh_of(vec![p(0.1, 0.2), p(0.3, 0.1), p(0.7, 0.9), p(0.2, 0.8), p(0.4, 0.4)]),
        mesh_of(vec![p(0.0, 0.0), p(1e-300, 0.0), p(0.0, 1e-300), p(3e-300, 2e-300)]),
        mesh_of(vec![p(0.0, 0.0), p(max, 0.0), p(0.0, max), p(-max, -max)]),
        mesh_of(vec![p(-1.0 / 3.0, 2.0 / 3.0), p(1e16, 1.0), p(1e21, 1e21), p(123456789.12345679, -1e16)]),
    ]
}

fn assert_same(t: &Triangulation, back: &MeshData, format: &str) {
    let pts = t.points().points();
    assert_eq!(back.points.len(), pts.len(), "{format}");
    for (i, (a, b)) in pts.iter().zip(&back.points).enumerate() {
        assert_eq!(
            (a.x.to_bits(), a.y.to_bits()),
            (b.x.to_bits(), b.y.to_bits()),
            "{format}: point {i}: {a:?} vs {b:?}"
        );
    }
    assert_eq!(back.triangles, t.triangles(), "{format}");
    let rebuilt = back.to_triangulation().unwrap();
    assert_eq!(rebuilt.canonical_triangles(), t.canonical_triangles(), "{format}");
}

#[test]
fn json_mesh_round_trips_bitwise() {
    for t in tricky_meshes() {
        assert_same(&t, &read_mesh_json(&mesh_json(&t, serde_json::Map::new())).unwrap(), "json");
    }
}

#[test]
fn off_round_trips_bitwise() {
    for t in tricky_meshes() {
        assert_same(&t, &read_off(&write_off(&t)).unwrap(), "off");
    }
}

#[test]
fn node_ele_round_trips_bitwise() {
    for t in tricky_meshes() {
        let (node, ele) = write_node_ele(&t);
        assert_same(&t, &read_node_ele(&node, &ele).unwrap(), "node+ele");
        // The .node alone is a point file.
        let pts = read_points(&node, Format::Node).unwrap().points;
        assert_eq!(pts, t.points().points());
    }
}

#[test]
fn geojson_mesh_round_trips_bitwise() {
    for t in tricky_meshes() {
        assert_same(&t, &read_geojson_mesh(&write_geojson_mesh(&t)).unwrap(), "geojson");
    }
}

#[test]
fn text_points_of_a_mesh_round_trip_bitwise() {
    for t in tricky_meshes() {
        let back = read_text(&write_points_text(t.points().points())).unwrap().points;
        assert_eq!(back, t.points().points());
    }
}

#[test]
fn subnormal_and_signed_zero_coordinates_round_trip_through_every_writer() {
    // Raw data: a triangulation of subnormal points cannot be built today
    // (see the report), and a PointSet turns -0.0 into 0.0.
    let mesh = MeshData {
        points: vec![p(-0.0, 0.0), p(5e-324, -0.0), p(0.0, 5e-324), p(1e-323, 1e-323), p(0.1, f64::MAX)],
        triangles: vec![[0, 1, 3], [0, 3, 2]],
        extra: serde_json::Map::new(),
        ..MeshData::default()
    };
    for (name, round_trip) in writers() {
        let back = round_trip(&mesh);
        let bits = |m: &MeshData| m.points.iter().map(|q| (q.x.to_bits(), q.y.to_bits())).collect::<Vec<_>>();
        if name == "geojson" {
            // Point 4 is a vertex of no triangle, so GeoJSON cannot carry it.
            assert_eq!(bits(&back), bits(&mesh)[..4], "{name}");
        } else {
            assert_eq!(bits(&back), bits(&mesh), "{name}");
        }
        assert_eq!(back.triangles, mesh.triangles, "{name}");
    }
}

#[test]
fn negative_zero_survives_json_and_text() {
    let mesh = MeshData {
        points: vec![p(-0.0, 0.0), p(1.0, -0.0), p(0.0, 1.0)],
        triangles: vec![[0, 1, 2]],
        extra: serde_json::Map::new(),
        ..MeshData::default()
    };
    let back = read_mesh_json(&mesh_data_json(&mesh)).unwrap();
    assert_eq!(back.points[0].x.to_bits(), (-0.0f64).to_bits());
    assert_eq!(back.points[1].y.to_bits(), (-0.0f64).to_bits());
    let text = read_text(&write_points_text(&mesh.points)).unwrap().points;
    assert_eq!(text[0].x.to_bits(), (-0.0f64).to_bits());
    assert_eq!(back.to_triangulation().unwrap().num_triangles(), 1);
}

#[test]
fn extensions_name_formats() {
    for (path, f) in [
        ("a.txt", Some(Format::Text)),
        ("a.XY", Some(Format::Text)),
        ("dir.v2/a.csv", Some(Format::Text)),
        ("a.pts", Some(Format::Text)),
        ("a.node", Some(Format::Node)),
        ("a.geojson", Some(Format::GeoJson)),
        ("a.json", Some(Format::GeoJson)),
        ("a.off", None),
        ("noext", None),
        ("dir.d/noext", None),
        (".txt", None),
    ] {
        assert_eq!(Format::from_path_extension(path), f, "{path}");
    }
    assert_eq!(MeshFormat::from_path_extension("m.json"), Some(MeshFormat::Json));
    assert_eq!(MeshFormat::from_path_extension("m.OFF"), Some(MeshFormat::Off));
    assert_eq!(MeshFormat::from_path_extension("m.ele"), Some(MeshFormat::NodeEle));
    assert_eq!(MeshFormat::from_path_extension("m.geojson"), Some(MeshFormat::GeoJson));
    assert_eq!(MeshFormat::from_path_extension("m.svg"), None);
}

#[test]
fn read_points_dispatches_on_format() {
    assert_eq!(read_points("0 0\n1 0\n", Format::Text).unwrap().points.len(), 2);
    assert_eq!(read_points("2 2 0 0\n0 0 0\n1 1 0\n", Format::Node).unwrap().points.len(), 2);
    let g = r#"{"type": "MultiPoint", "coordinates": [[0, 0], [1, 0]]}"#;
    assert_eq!(read_points(g, Format::GeoJson).unwrap().points.len(), 2);
}
