//! The `trivolve` binary as a user runs it: the generate -> triangulate ->
//! validate -> render pipeline, every output format, and the contract for
//! bad input (one line "trivolve: FILE[:LINE]: reason" on stderr, exit 2)
//! and for invalid meshes (exit 1).

use std::path::{Path, PathBuf};

mod common;
use common::{trivolve, Run};

/// Asserts exit code `code` and exactly one stderr line, starting "trivolve: " and containing `expected`.
fn assert_one_line_error(run: &Run, code: i32, expected: &str) {
    assert_eq!(run.code, code, "stderr: {}", run.stderr);
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "expected one line, got: {:?}", run.stderr);
    assert!(lines[0].starts_with("trivolve: "), "{}", lines[0]);
    assert!(lines[0].contains(expected), "expected {expected:?} in {:?}", lines[0]);
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap()
}

#[test]
fn generate_triangulate_validate_render_pipeline() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let r = trivolve(d, &["generate", "--dist", "uniform", "-n", "60", "--seed", "3", "-o", "pts.txt"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(read(d, "pts.txt").lines().count(), 60);

    let r = trivolve(d, &["triangulate", "pts.txt", "-o", "mesh.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    // One summary line on stderr.
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(r.stderr.contains("60 points") && r.stderr.contains("triangles") && r.stderr.contains("hull edges"));

    let r = trivolve(d, &["validate", "mesh.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.starts_with("valid: 60 points, "), "{}", r.stdout);

    for color in ["area", "min-angle", "none"] {
        let r =
            trivolve(d, &["render", "mesh.json", "-o", "mesh.svg", "--color-by", color, "--title", "Sixty <points>"]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let svg = read(d, "mesh.svg");
        assert!(svg.starts_with("<svg"));
        assert!(svg.contains("Sixty &lt;points&gt;"));
        assert!(!svg.contains("NaN"));
        assert_eq!(svg.contains("linearGradient"), color != "none");
    }
}

#[test]
fn generate_is_deterministic_and_writes_stdout_without_o() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for dist in ["uniform", "gaussian", "circle", "grid", "clusters", "polygon-inner", "concentric"] {
        let a = trivolve(d, &["generate", "--dist", dist, "-n", "25", "--seed", "9"]);
        let b = trivolve(d, &["generate", "--dist", dist, "-n", "25", "--seed", "9", "-o", "g.txt"]);
        assert_eq!((a.code, b.code), (0, 0), "{dist}: {}", a.stderr);
        assert_eq!(a.stdout, read(d, "g.txt"), "{dist}");
        assert!(a.stdout.lines().count() >= 25);
    }
}

#[test]
fn triangulate_writes_json_to_stdout_by_default() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "sq.txt", "x,y\n0,0\n1,0\n1,1\n0,1\n0.5,0.25\n");
    let r = trivolve(d, &["triangulate", "sq.txt"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(v["points"].as_array().unwrap().len(), 5);
    assert_eq!(v["triangles"].as_array().unwrap().len(), 4);
    assert_eq!(v["method"], "delaunay");
}

#[test]
fn every_output_format_is_written_and_reads_back_valid() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert_eq!(trivolve(d, &["generate", "--dist", "gaussian", "-n", "40", "--seed", "1", "-o", "p.xy"]).code, 0);
    for out in ["m.json", "m.off", "m.ele", "m.geojson"] {
        let r = trivolve(d, &["triangulate", "p.xy", "--method", "random-insertion", "--seed", "5", "-o", out]);
        assert_eq!(r.code, 0, "{out}: {}", r.stderr);
        let r = trivolve(d, &["validate", out]);
        assert_eq!(r.code, 0, "{out}: {}", r.stderr);
        assert!(r.stdout.starts_with("valid: 40 points"), "{out}: {}", r.stdout);
        let r = trivolve(d, &["render", out, "-o", "m.svg"]);
        assert_eq!(r.code, 0, "{out}: {}", r.stderr);
    }
    assert!(read(d, "m.node").lines().count() > 40);
    assert!(read(d, "m.off").starts_with("OFF\n"));
    let r = trivolve(d, &["triangulate", "p.xy", "-o", "direct.svg"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(read(d, "direct.svg").starts_with("<svg"));
    // The .node written beside the .ele is itself a point file.
    assert_eq!(trivolve(d, &["triangulate", "m.node", "-o", "again.json"]).code, 0);
}

#[test]
fn random_insertion_depends_only_on_the_seed() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    assert_eq!(trivolve(d, &["generate", "--dist", "uniform", "-n", "200", "--seed", "2", "-o", "p.txt"]).code, 0);
    let run = |seed: &str, flips: &str| {
        let r =
            trivolve(d, &["triangulate", "p.txt", "--method", "random-insertion", "--seed", seed, "--flips", flips]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        r.stdout
    };
    assert_eq!(run("7", "none"), run("7", "none"));
    assert_ne!(run("7", "none"), run("8", "none"));
    assert_eq!(run("7", "delaunay"), run("7", "delaunay"));
}

#[test]
fn duplicates_are_merged_with_a_warning_naming_lines_or_refused_with_strict() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "dup.txt", "# header comment\n0 0\n1 0\n0 1\n\n1 0\n1 1\n");
    let r = trivolve(d, &["triangulate", "dup.txt", "-o", "m.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stderr.contains("warning: dup.txt:6 duplicates dup.txt:3; merged"), "{}", r.stderr);
    assert!(r.stderr.contains("4 points (1 duplicate merged), 2 triangles"), "{}", r.stderr);
    let r = trivolve(d, &["triangulate", "dup.txt", "--strict"]);
    assert_one_line_error(&r, 2, "dup.txt:6: duplicates dup.txt:3");
    assert!(r.stdout.is_empty());
}

#[test]
fn bad_point_files_give_one_line_with_file_and_line_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: &[(&str, &str, &str)] = &[
        ("word.txt", "0 0\n1 0\nabc 1\n", "word.txt:3: expected two numbers, found 'abc'"),
        ("nan.txt", "0 0\nnan 1\n1 1\n", "nan.txt:2: coordinate is not finite"),
        ("inf.csv", "x,y\n0,0\n1,inf\n", "inf.csv:3: coordinate is not finite"),
        ("three.txt", "0 0\n1 0 5\n", "three.txt:2: expected two numbers (x y), found 3 values"),
        ("few.txt", "0 0\n1 1\n0 0\n", "few.txt: a triangulation needs at least 3 distinct points, found 2"),
        ("empty.txt", "", "empty.txt: a triangulation needs at least 3 distinct points, found 0"),
        ("line.txt", "0 0\n1 1\n2 2\n3 3\n", "line.txt: all 4 distinct points lie on one line"),
        ("short.node", "4 2 0 0\n0 0 0\n1 1 0\n2 0 1\n", "short.node:1: .node header says 4 vertices but 3 found"),
        (
            "lines.geojson",
            "{\"type\": \"FeatureCollection\", \"features\": [\n{\"type\": \"Feature\", \"geometry\": {\"type\": \"LineString\", \"coordinates\": []}}]}",
            // A LineString is a breakline now (issue 20); an empty one is refused.
            "lines.geojson:2: features[0].geometry.coordinates: a LineString needs at least 2 positions, found 0",
        ),
        ("broken.json", "{\"type\": \"Point\",\n \"coordinates\": [0, ]}", "broken.json:2: invalid JSON"),
        ("tiny.txt", "1e300 0\n0 1e300\n1e-300 1e-300\n-1e300 -1e300\n", "tiny.txt:3: this point is too close to zero"),
    ];
    for (name, text, expected) in cases {
        write(d, name, text);
        let r = trivolve(d, &["triangulate", name]);
        assert_one_line_error(&r, 2, expected);
    }
    assert_one_line_error(&trivolve(d, &["triangulate", "missing.txt"]), 2, "missing.txt: cannot read");
    std::fs::write(d.join("binary.txt"), [0x30, 0x20, 0xff, 0xfe]).unwrap();
    assert_one_line_error(&trivolve(d, &["triangulate", "binary.txt"]), 2, "binary.txt: not UTF-8 text");
}

#[test]
fn bad_flags_and_outputs_give_one_line_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "p.txt", "0 0\n1 0\n0 1\n");
    assert_one_line_error(&trivolve(d, &["triangulate", "p.txt", "--method", "greedy"]), 2, "invalid value 'greedy'");
    assert_one_line_error(&trivolve(d, &["triangulate", "p.txt", "--flips", "x"]), 2, "invalid value 'x'");
    assert_one_line_error(
        &trivolve(d, &["triangulate", "p.txt", "--flips", "none"]),
        2,
        "--flips applies to --method random-insertion only",
    );
    assert_one_line_error(&trivolve(d, &["triangulate", "p.txt", "-o", "m.xyz"]), 2, "m.xyz: unknown output format");
    // A file where a directory should be: the output cannot be created.
    assert_one_line_error(
        &trivolve(d, &["triangulate", "p.txt", "-o", "p.txt/m.json"]),
        2,
        "p.txt/m.json: cannot write",
    );
    assert_one_line_error(&trivolve(d, &["generate", "--dist", "spiral", "-n", "5"]), 2, "invalid value 'spiral'");
    assert_one_line_error(&trivolve(d, &["generate", "--dist", "uniform", "-n", "-5"]), 2, "-5");
    assert_one_line_error(&trivolve(d, &["generate", "--dist", "uniform"]), 2, "required");
    assert_one_line_error(&trivolve(d, &["render", "m.json", "-o", "x.svg", "--color-by", "beauty"]), 2, "beauty");
    assert_one_line_error(&trivolve(d, &["frobnicate"]), 2, "frobnicate");
}

const SQUARE_POINTS: &str = "[[0, 0], [1, 0], [1, 1], [0, 1]]";

#[test]
fn validate_exits_1_naming_the_broken_invariant() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "ok.json", &format!("{{\"points\": {SQUARE_POINTS}, \"triangles\": [[0, 1, 2], [0, 2, 3]]}}"));
    let r = trivolve(d, &["validate", "ok.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(r.stdout.trim(), "valid: 4 points, 2 triangles, 4 hull edges");

    write(d, "cw.json", "{\"points\": [[0, 0], [1, 0], [0, 1]], \"triangles\": [[0, 2, 1]]}");
    assert_one_line_error(
        &trivolve(d, &["validate", "cw.json"]),
        1,
        "cw.json: invalid: triangle 0 [0, 2, 1] is not counter-clockwise",
    );

    // One clockwise triangle among counter-clockwise ones.
    write(d, "flipped.json", &format!("{{\"points\": {SQUARE_POINTS}, \"triangles\": [[0, 1, 2], [0, 3, 2]]}}"));
    assert_one_line_error(&trivolve(d, &["validate", "flipped.json"]), 1, "flipped.json: invalid: ");

    write(d, "hole.json", &format!("{{\"points\": {SQUARE_POINTS}, \"triangles\": [[0, 1, 2]]}}"));
    assert_one_line_error(&trivolve(d, &["validate", "hole.json"]), 1, "hole.json: invalid: ");

    write(d, "dup.json", "{\"points\": [[0, 0], [1, 0], [0, 1], [1, 0]], \"triangles\": [[0, 1, 2]]}");
    assert_one_line_error(&trivolve(d, &["validate", "dup.json"]), 1, "dup.json: invalid: point 3 duplicates point 1");
}

#[test]
fn validate_and_render_refuse_unreadable_meshes_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "range.json", &format!("{{\"points\": {SQUARE_POINTS},\n\"triangles\": [[0, 1, 2],\n[0, 2, 99]]}}"));
    assert_one_line_error(
        &trivolve(d, &["validate", "range.json"]),
        2,
        "range.json:3: triangles[1]: index 99 out of range (4 points)",
    );
    write(d, "trunc.json", "{\"points\": [[0, 0],\n");
    assert_one_line_error(&trivolve(d, &["validate", "trunc.json"]), 2, "trunc.json:2: invalid JSON");
    assert_one_line_error(&trivolve(d, &["validate", "nothing.json"]), 2, "nothing.json: cannot read");
    write(d, "lonely.ele", "1 3 0\n0 0 1 2\n");
    assert_one_line_error(&trivolve(d, &["validate", "lonely.ele"]), 2, "lonely.node: cannot read");
    write(d, "cw.json", &format!("{{\"points\": {SQUARE_POINTS}, \"triangles\": [[0, 1, 2], [0, 3, 2]]}}"));
    assert_one_line_error(
        &trivolve(d, &["render", "cw.json", "-o", "cw.svg"]),
        2,
        "cw.json: not a valid triangulation",
    );
    assert!(!d.join("cw.svg").exists());
}
