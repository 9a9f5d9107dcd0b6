//! Domains and heights through the formats: `.poly` in and out, GeoJSON
//! polygons with holes and breaklines, `x y z`, mesh JSON with `[x, y, z]`,
//! `"segments"` and `"holes"`, OFF with z, `.edge` / `.neigh`; specific
//! errors (line and reason) for bad `.poly` and GeoJSON.

use trivolve_geom::formats::{
    self, mesh_json, read_domain, read_geojson_domain, read_mesh_json, read_off, read_poly, read_poly_for_node,
    write_edge, write_neigh, write_node, write_off, write_poly, Format, MeshData,
};
use trivolve_geom::{constrained_delaunay, Fill, PointSet, Triangulation};

const POLY: &str = include_str!("../../../examples/domain/square-two-holes.poly");
const GEOJSON: &str = include_str!("../../../examples/domain/square-two-holes.geojson");
const TERRAIN: &str = include_str!("../../../examples/terrain/ridge.xyz");

fn triangulate(domain: &formats::ParsedDomain) -> Triangulation {
    let d = PointSet::new(domain.points.points.clone()).unwrap();
    let mut set = d.points.clone();
    if let Some(z) = &domain.points.heights {
        set = d.with_input_heights(z).unwrap();
    }
    constrained_delaunay(&set, &domain.spec(&d.index_map)).unwrap()
}

#[test]
fn the_example_poly_triangulates_and_round_trips() {
    let poly = read_poly(POLY).unwrap();
    assert_eq!((poly.points.points.len(), poly.segments.len(), poly.holes.len()), (21, 13, 2));
    assert_eq!(poly.first_index, 1);
    assert_eq!(poly.segments[0], [0, 1]);
    assert_eq!(poly.segment_origins[0].line, 26);
    let domain = read_domain(POLY, Format::Poly).unwrap();
    assert_eq!(domain.fill, Fill::Enclosed);
    let t = triangulate(&domain);
    t.validate().unwrap();
    // Euler: T = 2 V - B - 2 + 2 H with 12 boundary edges and 2 holes.
    assert_eq!(t.num_triangles(), 2 * 21 - 12 - 2 + 4);
    // .poly out and in: the same points, segments and holes.
    let back = read_poly(&write_poly(&t)).unwrap();
    assert_eq!(back.points.points, t.points().points());
    assert_eq!(back.segments, t.domain().unwrap().segments());
    assert_eq!(back.holes, t.domain().unwrap().holes());
    // .node + .ele + the .poly beside them read back as the same mesh.
    let (node, ele) = formats::write_node_ele(&t);
    let n = formats::read_node(&node).unwrap();
    let (tris, _) = formats::read_ele(&ele, n.first_index, n.points.points.len()).unwrap();
    let p = read_poly_for_node(&write_poly(&t), n.first_index, n.points.points.len()).unwrap();
    let mesh = MeshData {
        points: n.points.points,
        triangles: tris,
        segments: p.segments,
        holes: p.holes,
        ..MeshData::default()
    };
    let again = mesh.into_triangulation().unwrap();
    assert_eq!(again.triangles(), t.triangles());
    assert!(again.domain().is_some());
}

#[test]
fn a_poly_of_triangles_output_uses_the_node_numbering() {
    // Triangle writes "0 2 0 1" vertex headers in the .poly of its output.
    let p = read_poly_for_node("0 2 0 1\n3 1\n1 1 2 1\n2 2 3 1\n3 3 1 1\n0\n", 1, 3).unwrap();
    assert_eq!(p.segments, vec![[0, 1], [1, 2], [2, 0]]);
    assert!(p.points.points.is_empty());
}

#[test]
fn the_example_geojson_is_the_same_domain() {
    let domain = read_geojson_domain(GEOJSON).unwrap();
    assert_eq!(domain.fill, Fill::EvenOdd { rings: 12 });
    assert_eq!(domain.segments.len(), 13);
    let t = triangulate(&domain);
    t.validate().unwrap();
    assert_eq!(t.num_triangles(), 2 * 21 - 12 - 2 + 4);
    let d = t.domain().unwrap();
    assert_eq!(d.segments().len(), 13);
    // Hole points derived for the two rings, inside them.
    assert_eq!(d.holes().len(), 2);
    for h in d.holes() {
        assert!(
            (2.0 < h.x && h.x < 4.0 && 2.0 < h.y && h.y < 4.0) || (6.0 < h.x && h.x < 8.0 && 6.0 < h.y && h.y < 8.0)
        );
    }
}

#[test]
fn multipolygons_with_shared_edges_and_islands() {
    // Two squares side by side sharing the edge x = 1, the right one with a
    // hole that holds an island.
    let text = r#"{"type": "MultiPolygon", "coordinates": [
      [[[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]],
      [[[1, 0], [4, 0], [4, 3], [1, 3], [1, 1], [1, 0]], [[1.5, 0.5], [1.5, 2.5], [3.5, 2.5], [3.5, 0.5], [1.5, 0.5]]],
      [[[2, 1], [3, 1], [3, 2], [2, 2], [2, 1]]]
    ]}"#;
    let domain = read_geojson_domain(text).unwrap();
    let t = triangulate(&domain);
    t.validate().unwrap();
    // The union of the squares around its hole (V = 11, B = 11, one hole):
    // 2 V - B - 2 + 2 = 11 triangles; the island 2; nothing between them.
    assert_eq!(t.num_triangles(), 11 + 2, "{:?}", t.canonical_triangles());
    assert_eq!(t.domain().unwrap().holes().len(), 1);
}

#[test]
fn geojson_altitudes_are_heights_and_lines_are_breaklines() {
    let text = r#"{"type": "GeometryCollection", "geometries": [
      {"type": "MultiPoint", "coordinates": [[0, 0, 1], [4, 0, 2], [4, 4, 3], [0, 4, 4]]},
      {"type": "LineString", "coordinates": [[1, 1, 5], [3, 3, 6]]}
    ]}"#;
    let domain = read_geojson_domain(text).unwrap();
    assert_eq!(domain.fill, Fill::ConvexHull);
    assert_eq!(domain.points.heights, Some(vec![1., 2., 3., 4., 5., 6.]));
    let t = triangulate(&domain);
    assert!(t.domain().unwrap().is_constrained(4, 5));
    assert_eq!(t.points().heights().unwrap()[5], 6.0);
}

#[test]
fn bad_geojson_domains_name_line_and_element() {
    let e = read_geojson_domain("{\"type\": \"Polygon\",\n \"coordinates\": [\n [[0, 0], [1, 0], [1, 1], [0, 1]]]}")
        .unwrap_err();
    assert_eq!(e.line, Some(3));
    assert!(e.to_string().contains("the ring is not closed"), "{e}");
    assert!(e.to_string().contains("coordinates[0]"), "{e}");
    let e = read_geojson_domain("{\"type\": \"Polygon\", \"coordinates\": [[[0, 0], [1, 0], [0, 0]]]}").unwrap_err();
    assert!(e.to_string().contains("a ring needs at least 4 positions (closed), found 3"), "{e}");
    let e = read_geojson_domain("{\"type\": \"MultiPoint\", \"coordinates\": [[0, 0, 1],\n [1, 0]]}").unwrap_err();
    assert_eq!(e.line, Some(2));
    assert!(e.to_string().contains("no altitude"), "{e}");
    let e = read_geojson_domain("{\"type\": \"LineString\", \"coordinates\": [[0, 0]]}").unwrap_err();
    assert!(e.to_string().contains("at least 2 positions"), "{e}");
    let e = read_geojson_domain("{\"type\": \"Circle\", \"coordinates\": []}").unwrap_err();
    assert!(e.to_string().contains("unsupported geometry type 'Circle'"), "{e}");
}

#[test]
fn bad_poly_files_name_the_line() {
    let err = |t: &str| read_poly(t).unwrap_err().to_string();
    let head = "3 2 0 0\n0 0 0\n1 1 0\n2 0 1\n";
    assert_eq!(err(""), "empty .poly file (no header)");
    assert!(err("0 2 0 0\n0 0\n0\n").starts_with("line 1: the .poly lists no vertices"));
    assert_eq!(err(head), "line 4: the file ends before the segment header");
    assert_eq!(err(&format!("{head}1 0\n0 0 3\n0\n")), "line 6: index 3 out of range (3 vertices in the .poly)");
    assert_eq!(err(&format!("{head}2 0\n0 0 1\n")), "line 5: segment header says 2 segments but 1 found");
    assert_eq!(err(&format!("{head}1 0\n0 0 1\n")), "line 6: the file ends before the hole header");
    assert_eq!(err(&format!("{head}1 0\n0 0 1\n1\n0 0.5\n")), "line 8: expected 3 values (index x y), found 2 values");
    assert_eq!(err(&format!("{head}1 0\n0 0 1\n1\n0 0.5 nan\n")), "line 8: coordinate is not finite ('nan')");
    assert!(err(&format!("{head}1 0\n0 0 1\n0\n1\n0 0.2 0.2 1 0.5\n"))
        .starts_with("line 8: 1 regional attribute(s) / area constraint(s): not supported"));
    assert_eq!(err(&format!("{head}1 0\n0 0 1\n0\n0\nextra\n")), "line 9: unexpected line after the region section");
    assert_eq!(err(&format!("{head}1 0\n5 0 1\n0\n")), "line 6: segment number 5, expected 0");
    assert_eq!(
        err(&format!("{head}1 1\n0 0 1\n0\n")),
        "line 6: expected 4 values (index a b, 1 markers), found 3 values"
    );
    // An empty region section is fine, and vertex attributes are heights.
    let p = read_poly("3 2 1 0\n1 0 0 5\n2 1 0 6\n3 0 1 7\n1 1\n1 1 2 0\n0\n0\n").unwrap();
    assert_eq!(p.points.heights, Some(vec![5., 6., 7.]));
    assert_eq!(p.segments, vec![[0, 1]]);
}

#[test]
fn terrains_keep_their_heights_in_every_mesh_format() {
    let domain = read_domain(TERRAIN, Format::Text).unwrap();
    assert!(domain.is_plain());
    let z = domain.points.heights.clone().unwrap();
    let d = PointSet::new(domain.points.points.clone()).unwrap();
    let set = d.with_input_heights(&z).unwrap();
    let t = trivolve_geom::delaunay(&set);
    assert_eq!(t.points().heights().unwrap(), &z[..]);
    // mesh JSON: [x, y, z].
    let json = mesh_json(&t, serde_json::Map::new());
    assert!(json.contains("[0.0, 0.0, 0.000019]"), "{}", &json[..200]);
    let back = read_mesh_json(&json).unwrap().into_triangulation().unwrap();
    assert_eq!(back.points().heights().unwrap(), &z[..]);
    assert_eq!(back.triangles(), t.triangles());
    // OFF: z column.
    let off = read_off(&write_off(&t)).unwrap();
    assert_eq!(off.heights.as_deref(), Some(&z[..]));
    // .node: the height attribute.
    assert_eq!(formats::read_node(&write_node(&t)).unwrap().points.heights.as_deref(), Some(&z[..]));
    // A mesh JSON whose later point lacks z is refused with its element.
    let e = read_mesh_json("{\"points\": [[0, 0, 1], [1, 0]], \"triangles\": []}").unwrap_err();
    assert!(e.to_string().contains("points[1]") && e.to_string().contains("[x, y, z]"), "{e}");
}

#[test]
fn domain_meshes_round_trip_through_mesh_json() {
    let t = triangulate(&read_domain(POLY, Format::Poly).unwrap());
    let json = mesh_json(&t, serde_json::Map::new());
    assert!(json.contains("\"segments\": [[0, 1], "), "{json}");
    assert!(json.contains("\"holes\": [[3.0, 3.0], [7.0, 7.0]]"), "{json}");
    let mesh = read_mesh_json(&json).unwrap();
    assert!(mesh.extra.is_empty());
    let back = mesh.into_triangulation().unwrap();
    assert_eq!(back.triangles(), t.triangles());
    assert_eq!(back.domain().unwrap().segments(), t.domain().unwrap().segments());
    assert_eq!(back.domain().unwrap().holes(), t.domain().unwrap().holes());
    // Without its segments the same triangles are no triangulation of the hull.
    let mut bare = read_mesh_json(&json).unwrap();
    bare.segments.clear();
    bare.holes.clear();
    assert!(bare.into_triangulation().is_err());
    // Bad segments are named.
    let e =
        read_mesh_json("{\"points\": [[0, 0], [1, 0], [0, 1]], \"triangles\": [[0, 1, 2]],\n \"segments\": [[0, 7]]}")
            .unwrap_err();
    assert_eq!(e.line, Some(2));
    assert!(e.to_string().contains("segments[0]"), "{e}");
}

#[test]
fn edge_and_neigh_files_describe_the_mesh() {
    let t = triangulate(&read_domain(POLY, Format::Poly).unwrap());
    let edge = write_edge(&t);
    let lines: Vec<&str> = edge.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(lines[0], format!("{} 1", t.num_edges()));
    let marked = lines[1..].iter().filter(|l| l.ends_with(" 1")).count();
    assert_eq!(marked, t.domain().unwrap().segments().len());
    let neigh = write_neigh(&t);
    let lines: Vec<&str> = neigh.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(lines[0], format!("{} 3", t.num_triangles()));
    assert_eq!(lines.iter().map(|l| l.matches("-1").count()).sum::<usize>(), t.hull_edge_count());
}
