//! Domains and terrains from the command line: `triangulate` of a `.poly`,
//! of GeoJSON polygons and of `x y z`; `validate`, `eval`, `render` of the
//! meshes; the errors for crossing segments (both named with their lines);
//! `optimize` on a domain (segments kept, thread-count independent bytes,
//! resume, `--pareto`) and what refuses one.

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
    for by in ["height", "slope", "abn"] {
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

/// `optimize` on a domain: every member keeps the segments, BEST.json
/// carries them and the holes and validates against them, and the bytes do
/// not depend on the thread count.
#[test]
fn optimize_keeps_every_segment_of_a_domain_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let poly = example("domain/square-two-holes.poly");
    let mut outputs = Vec::new();
    for threads in ["1", "2"] {
        let best = format!("best-{threads}.json");
        let r = trivolve(
            d,
            &[
                "optimize",
                &poly,
                "--objective",
                "0.6*mw + 0.4*mamis",
                "--generations",
                "12",
                "--islands",
                "3",
                "--migration-interval",
                "4",
                "--threads",
                threads,
                "-q",
                "-o",
                &best,
            ],
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        outputs.push(std::fs::read(d.join(&best)).unwrap());
    }
    assert_eq!(outputs[0], outputs[1]);
    let json: serde_json::Value = serde_json::from_slice(&outputs[0]).unwrap();
    assert_eq!(json["segments"].as_array().map(Vec::len), Some(13));
    assert_eq!(json["holes"].as_array().map(Vec::len), Some(2));
    let r = trivolve(d, &["validate", "best-1.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(r.stdout.trim(), "valid: 21 points, 32 triangles, 12 boundary edges, 13 constrained segments, 2 holes");
    // GeoJSON polygons with holes, and the mesh as a warm start.
    let r = trivolve(
        d,
        &["optimize", &example("domain/square-two-holes.geojson"), "--generations", "5", "-q", "-o", "g.json"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(trivolve(d, &["validate", "g.json"]).code, 0);
    let r = trivolve(d, &["optimize", &poly, "--generations", "3", "-q", "--init", "best-1.json", "-o", "warm.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
}

#[test]
fn a_domain_run_resumed_from_its_checkpoint_ends_with_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let poly = example("domain/square-two-holes.poly");
    let common = ["--generations", "9", "--islands", "2", "--population", "10", "--migration-interval", "3", "-q"];
    let whole =
        trivolve(d, &[&["optimize", &poly, "-o", "whole.json", "--checkpoint", "run.ckpt"][..], &common].concat());
    assert_eq!(whole.code, 0, "{}", whole.stderr);
    let resumed =
        trivolve(d, &[&["optimize", &poly, "-o", "resumed.json", "--resume", "run.ckpt"][..], &common].concat());
    assert_eq!(resumed.code, 0, "{}", resumed.stderr);
    assert_eq!(std::fs::read(d.join("resumed.json")).unwrap(), std::fs::read(d.join("whole.json")).unwrap());
}

#[test]
fn what_triangulates_the_hull_refuses_a_domain_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let poly = example("domain/square-two-holes.poly");
    let r = trivolve(d, &["optimize", &poly, "--initial", "delaunay,greedy"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("--initial: greedy and mwt members triangulate the convex hull"), "{}", r.stderr);
    let r = trivolve(d, &["baseline", &poly, "--method", "greedy"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("which this command does not take"), "{}", r.stderr);
}

#[test]
fn a_pareto_front_of_a_domain_is_the_same_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let poly = example("domain/square-two-holes.poly");
    let mut fronts = Vec::new();
    for threads in ["1", "2"] {
        let front = format!("front-{threads}.json");
        let r = trivolve(
            d,
            &[
                "optimize",
                &poly,
                "--pareto",
                "mw,mamis",
                "--generations",
                "6",
                "--islands",
                "2",
                "--population",
                "10",
                "--threads",
                threads,
                "-q",
                "-o",
                &front,
            ],
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        fronts.push(std::fs::read(d.join(&front)).unwrap());
    }
    assert_eq!(fronts[0], fronts[1]);
    let json: serde_json::Value = serde_json::from_slice(&fronts[0]).unwrap();
    let members = json["members"].as_array().unwrap();
    assert!(!members.is_empty());
    // Every member has the constrained Delaunay triangulation's triangle count (a domain's is fixed).
    assert!(members.iter().all(|m| m["triangles"].as_array().map(Vec::len) == Some(32)), "{json}");
}

/// `--check-points`: `eval` adds ipe and maxipe and prices an objective
/// with them, `optimize` minimizes one (the same bytes for any thread count,
/// its reported cost the one `eval` recomputes), `baseline --method
/// hill-climb` never does worse than Delaunay; bad check point files are
/// refused naming the line.
#[test]
fn check_points_price_the_interpolation_error_in_eval_optimize_and_baseline() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (ridge, check) = (example("terrain/ridge.xyz"), example("terrain/ridge-check.xyz"));
    let r = trivolve(d, &["triangulate", &ridge, "-o", "ridge.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let eval = |mesh: &str, objective: &str| -> serde_json::Value {
        let r = trivolve(d, &["eval", mesh, "--check-points", &check, "--objective", objective, "--json"]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        serde_json::from_str(&r.stdout).unwrap()
    };
    let del = eval("ridge.json", "0.5*ipe + 0.5*mw");
    let (ipe, maxipe) = (del["criteria"]["ipe"].as_f64().unwrap(), del["criteria"]["maxipe"].as_f64().unwrap());
    let mw = del["criteria"]["mw"].as_f64().unwrap();
    assert!(ipe > 0.0 && maxipe > 0.0 && maxipe * maxipe <= ipe, "{del}");
    assert!((del["cost"].as_f64().unwrap() - 0.5 * (ipe + mw)).abs() <= 1e-9 * (ipe + mw), "{del}");
    let r = trivolve(d, &["eval", "ridge.json"]);
    assert!(r.stdout.contains("abn") && !r.stdout.contains("ipe"), "{}", r.stdout);

    let mut bests = Vec::new();
    for threads in ["1", "2"] {
        let best = format!("best-{threads}.json");
        let r = trivolve(
            d,
            &[
                "optimize",
                &ridge,
                "--objective",
                "ipe",
                "--check-points",
                &check,
                "--generations",
                "6",
                "--islands",
                "2",
                "--migration-interval",
                "3",
                "--threads",
                threads,
                "-q",
                "-o",
                &best,
            ],
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        bests.push(std::fs::read(d.join(&best)).unwrap());
    }
    assert_eq!(bests[0], bests[1]);
    let best: serde_json::Value = serde_json::from_slice(&bests[0]).unwrap();
    let again = eval("best-1.json", "ipe")["cost"].as_f64().unwrap();
    assert!((best["cost"].as_f64().unwrap() - again).abs() <= 1e-9 * again, "{} vs {again}", best["cost"]);

    let r = trivolve(
        d,
        &["baseline", &ridge, "--method", "hill-climb", "--objective", "ipe", "--check-points", &check, "-o", "h.json"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let climbed = eval("h.json", "ipe")["cost"].as_f64().unwrap();
    assert!(climbed <= ipe, "hill-climbing from Delaunay: {climbed} > {ipe}");

    // Refusals: no check points for ipe, a line without z, a point outside the hull.
    let r = trivolve(d, &["eval", "ridge.json", "--objective", "ipe"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--check-points"), "{}", r.stderr);
    write(d, "flat.xyz", "# x y z\n1 1 0.5\n2 2\n");
    let r = trivolve(d, &["eval", "ridge.json", "--check-points", "flat.xyz"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("flat.xyz:3") && r.stderr.contains("three numbers (x y z)"), "{}", r.stderr);
    write(d, "two.xyz", "1 1\n");
    let r = trivolve(d, &["optimize", &ridge, "--objective", "ipe", "--check-points", "two.xyz", "-q"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("two.xyz:1") && r.stderr.contains("for a check point"), "{}", r.stderr);
    write(d, "out.xyz", "1 1 0.5\n\n40 1 2\n");
    let r = trivolve(d, &["optimize", &ridge, "--objective", "ipe", "--check-points", "out.xyz", "-q"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("out.xyz:3") && r.stderr.contains("outside the convex hull"), "{}", r.stderr);
    let r = trivolve(d, &["eval", "ridge.json", "--check-points", "out.xyz"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("out.xyz:3") && r.stderr.contains("outside the region"), "{}", r.stderr);
}

/// A checkpoint's hash covers the domain (segments, holes), the heights and
/// the check points: resuming with the same coordinates but another of them
/// is refused with one clear line.
#[test]
fn resuming_with_another_domain_heights_or_check_points_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let common = ["--generations", "4", "--islands", "2", "--population", "8", "--migration-interval", "2", "-q"];
    let refused = |input: &str, ckpt: &str, extra: &[&str]| {
        let r = trivolve(d, &[&["optimize", input, "--resume", ckpt][..], extra, &common].concat());
        assert_eq!(r.code, 2, "{input}: {}", r.stderr);
        assert!(
            r.stderr.contains(ckpt) && r.stderr.contains("other points, heights, check points or domain"),
            "{}",
            r.stderr
        );
        assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    };
    // The same points without the breakline (12 segments), and with a hole moved within its square.
    let poly = std::fs::read_to_string(example("domain/square-two-holes.poly")).unwrap();
    write(d, "holes.poly", &poly);
    write(d, "no-breakline.poly", &poly.replace("13 0\n", "12 0\n").replace("13 13 14\n", ""));
    write(d, "moved-hole.poly", &poly.replace("1 3 3\n", "1 3.5 3\n"));
    let r = trivolve(d, &[&["optimize", "holes.poly", "--checkpoint", "holes.ckpt"][..], &common].concat());
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = trivolve(d, &[&["optimize", "holes.poly", "--resume", "holes.ckpt"][..], &common].concat());
    assert_eq!(r.code, 0, "the same domain resumes: {}", r.stderr);
    refused("no-breakline.poly", "holes.ckpt", &[]);
    refused("moved-hole.poly", "holes.ckpt", &[]);
    // Heights: the same (x, y) with one z changed; check points: another file, or none.
    let ridge = std::fs::read_to_string(example("terrain/ridge.xyz")).unwrap();
    write(d, "ridge.xyz", &ridge);
    write(d, "bumped.xyz", &ridge.replace("5.0 0.0 5.000000", "5.0 0.0 5.5"));
    write(d, "check.xyz", "5 5 1\n");
    write(d, "other-check.xyz", "5 5 2\n");
    let with_check = ["--check-points", "check.xyz", "--objective", "0.5*ipe + 0.5*abn"];
    let r = trivolve(d, &[&["optimize", "ridge.xyz", "--checkpoint", "ridge.ckpt"][..], &with_check, &common].concat());
    assert_eq!(r.code, 0, "{}", r.stderr);
    refused("bumped.xyz", "ridge.ckpt", &with_check);
    refused("ridge.xyz", "ridge.ckpt", &["--check-points", "other-check.xyz", "--objective", "0.5*ipe + 0.5*abn"]);
    let r = trivolve(d, &[&["optimize", "ridge.xyz", "--resume", "ridge.ckpt"][..], &with_check, &common].concat());
    assert_eq!(r.code, 0, "the same input resumes: {}", r.stderr);
}
