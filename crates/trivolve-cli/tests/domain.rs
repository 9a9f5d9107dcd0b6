//! Domains and terrains from the command line: `triangulate` of a `.poly`,
//! of GeoJSON polygons and of `x y z`; `validate`, `eval`, `render` of the
//! meshes; the errors for crossing segments (both named with their lines)
//! and for `optimize` on a domain.

use std::path::{Path, PathBuf};

mod common;
use common::trivolve;

fn example(rel: &str) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(rel);
    root.to_string_lossy().into_owned()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_poly_domain_triangulates_validates_evaluates_and_renders() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let poly = example("domain/square-two-holes.poly");
    let r = trivolve(d, &["triangulate", &poly, "-o", "holes.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("constrained delaunay") && r.stderr.contains("13 constrained segments"), "{}", r.stderr);
    let r = trivolve(d, &["validate", "holes.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(r.stdout.trim(), "valid: 21 points, 32 triangles, 12 boundary edges, 13 constrained segments, 2 holes");
    let r = trivolve(d, &["eval", "holes.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = trivolve(d, &["render", "holes.json", "-o", "holes.svg"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let svg = std::fs::read_to_string(d.join("holes.svg")).unwrap();
    assert!(svg.contains("#08306b"), "constrained edges drawn");
    // Triangle's formats out, and read back with the .poly beside the .ele.
    let r = trivolve(d, &["triangulate", &poly, "-o", "holes.ele"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    for ext in ["node", "poly", "edge", "neigh"] {
        assert!(d.join(format!("holes.{ext}")).exists(), "{ext}");
    }
    let r = trivolve(d, &["validate", "holes.ele"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("2 holes"), "{}", r.stdout);
}

#[test]
fn a_geojson_domain_triangulates() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let r = trivolve(d, &["triangulate", &example("domain/square-two-holes.geojson"), "-o", "g.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = trivolve(d, &["validate", "g.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("32 triangles") && r.stdout.contains("2 holes"), "{}", r.stdout);
}

#[test]
fn a_terrain_keeps_its_heights() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let r = trivolve(d, &["triangulate", &example("terrain/ridge.xyz"), "-o", "ridge.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let mesh = std::fs::read_to_string(d.join("ridge.json")).unwrap();
    assert!(mesh.contains("[0.0, 0.0, 0.000019]"), "{}", &mesh[..200]);
    let r = trivolve(d, &["validate", "ridge.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    for by in ["height", "slope"] {
        let r = trivolve(d, &["render", "ridge.json", "-o", "ridge.svg", "--color-by", by]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let svg = std::fs::read_to_string(d.join("ridge.svg")).unwrap();
        assert!(svg.contains("linearGradient") && svg.contains(by), "{by}");
    }
    // A plain two-column file still writes [x, y] points.
    write(d, "flat.txt", "0 0\n1 0\n0 1\n1 1\n");
    let r = trivolve(d, &["triangulate", "flat.txt"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("[0.0, 0.0],") && !r.stdout.contains("segments"), "{}", r.stdout);
    std::fs::write(d.join("flat.json"), &r.stdout).unwrap();
    let r = trivolve(d, &["render", "flat.json", "-o", "flat.svg", "--color-by", "slope"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("--color-by slope needs heights"), "{}", r.stderr);
}

#[test]
fn crossing_segments_are_refused_naming_both_lines() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "x.poly", "4 2 0 0\n1 0 0\n2 2 0\n3 2 2\n4 0 2\n2 0\n1 1 3\n2 2 4\n0\n");
    let r = trivolve(d, &["triangulate", "x.poly"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    let line = r.stderr.trim();
    assert!(line.contains("segment 0 (") && line.contains("x.poly:7)"), "{line}");
    assert!(line.contains("crosses segment 1 (") && line.contains("x.poly:8)"), "{line}");
}

#[test]
fn optimize_refuses_a_domain_for_now() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let r = trivolve(d, &["optimize", &example("domain/square-two-holes.poly"), "--objective", "mw"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("optimizing under constraints is not supported yet"), "{}", r.stderr);
}
