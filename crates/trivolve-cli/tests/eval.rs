//! `trivolve eval`: the criteria table, the JSON object with exactly the
//! criterion codes, the cost of an objective (raw and normalized), and the
//! one-line errors with exit code 2.

use trivolve_criteria::{Criterion, Objective};
use trivolve_geom::formats::read_mesh_json;

mod common;
use common::{trivolve, Run};

/// A 2 x 2 square with its centre: four right isosceles triangles. By hand:
/// mw = 8 + 4 sqrt 2 (four sides of 2, four half-diagonals of sqrt 2), every
/// smallest angle 45 degrees, every largest 90.
const SQUARE: &str = r#"{
  "points": [[0, 0], [2, 0], [2, 2], [0, 2], [1, 1]],
  "triangles": [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
}"#;

fn dir_with(name: &str, text: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(name), text).unwrap();
    dir
}

fn assert_one_line_error(run: &Run, expected: &str) {
    assert_eq!(run.code, 2, "stderr: {}", run.stderr);
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{:?}", run.stderr);
    assert!(lines[0].starts_with(expected), "expected {expected:?}, got {:?}", lines[0]);
}

#[test]
fn table_lists_every_criterion_with_name_direction_and_value() {
    let dir = dir_with("m.json", SQUARE);
    let r = trivolve(dir.path(), &["eval", "m.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    for c in Criterion::ALL {
        let line = r
            .stdout
            .lines()
            .find(|l| l.split_whitespace().next() == Some(c.code()))
            .unwrap_or_else(|| panic!("no row for {c}"));
        assert!(line.contains(c.name()), "{line}");
        assert!(line.contains(&format!(" {} ", c.direction().name())), "{line}");
    }
    // mw: the four sides (8) and four half-diagonals (4 * sqrt 2).
    let mw = r.stdout.lines().find(|l| l.starts_with("mw ")).unwrap();
    assert!(mw.trim_end().ends_with(&format!("{:.6}", 8.0 + 4.0 * 2f64.sqrt())), "{mw}");
    assert!(!r.stdout.contains("cost"), "no cost without an objective");
}

#[test]
fn json_has_exactly_the_criterion_codes_and_the_cost() {
    let dir = dir_with("m.json", SQUARE);
    let r = trivolve(dir.path(), &["eval", "m.json", "--json", "--objective", "0.6*mw + 0.4*mamis"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let obj = v.as_object().unwrap();
    assert_eq!(obj.keys().collect::<Vec<_>>(), ["cost", "criteria"]);
    let criteria = v["criteria"].as_object().unwrap();
    let mut codes: Vec<&str> = criteria.keys().map(|k| k.as_str()).collect();
    codes.sort_unstable();
    let mut want: Vec<&str> = Criterion::ALL.iter().map(|c| c.code()).collect();
    want.sort_unstable();
    assert_eq!(codes, want);
    // The values are the library's.
    let t = read_mesh_json(SQUARE).unwrap().into_triangulation().unwrap();
    for c in Criterion::ALL {
        assert_eq!(criteria[c.code()].as_f64().unwrap(), c.evaluate(&t), "{c}");
    }
    let cost = v["cost"].as_f64().unwrap();
    assert_eq!(cost, Objective::parse("0.6*mw + 0.4*mamis").unwrap().cost(&t));
    // By hand: 0.6 * (8 + 4 sqrt 2) - 0.4 * (4 * 45).
    assert!((cost - (0.6 * (8.0 + 4.0 * 2f64.sqrt()) - 0.4 * 180.0)).abs() < 1e-9, "{cost}");
    let r = trivolve(dir.path(), &["eval", "m.json", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert!(v["cost"].is_null());
}

#[test]
fn table_prints_the_cost_of_a_product_objective() {
    let dir = dir_with("m.json", SQUARE);
    let r = trivolve(dir.path(), &["eval", "m.json", "--objective", "mw*mimas*mamis"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let line = r.stdout.lines().find(|l| l.starts_with("cost ")).unwrap();
    // (8 + 4 sqrt 2) * (4 * 90) / (4 * 45)
    let want = (8.0 + 4.0 * 2f64.sqrt()) * 2.0;
    assert!(line.contains(&format!("{want:.6}")) && line.contains("(objective mw*mimas*mamis)"), "{line}");
}

#[test]
fn normalized_cost_of_the_delaunay_mesh_is_the_signed_weight_sum() {
    // The square mesh is its own Delaunay triangulation (up to the co-circular
    // choice, which does not change these criteria): every normalized term is 1.
    let dir = dir_with("m.json", SQUARE);
    let r = trivolve(
        dir.path(),
        &["eval", "m.json", "--json", "--objective", "0.6*mw + 0.4*mamis", "--normalize", "reference"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert!((v["cost"].as_f64().unwrap() - 0.2).abs() < 1e-12, "{}", r.stdout);
    // The text form of the option means the same.
    let r2 =
        trivolve(dir.path(), &["eval", "m.json", "--json", "--objective", "0.6*mw + 0.4*mamis; normalize=reference"]);
    assert_eq!(r2.stdout, r.stdout);
}

#[test]
fn a_bad_objective_is_one_line_and_exit_2() {
    let dir = dir_with("m.json", SQUARE);
    let r = trivolve(dir.path(), &["eval", "m.json", "--objective", "0.6*mw + 0.4*mamiss"]);
    assert_one_line_error(
        &r,
        "trivolve: --objective: unknown criterion 'mamiss' at byte 13 (did you mean 'mamis'? valid criteria: mw, mine,",
    );
    let r = trivolve(dir.path(), &["eval", "m.json", "--objective", "-1*mw"]);
    assert_one_line_error(&r, "trivolve: --objective: negative weight at byte 0");
    assert!(r.stdout.is_empty());
}

#[test]
fn bad_flags_and_bad_meshes_are_one_line_and_exit_2() {
    let dir = dir_with("m.json", SQUARE);
    let r = trivolve(dir.path(), &["eval", "m.json", "--normalize", "reference"]);
    assert_one_line_error(&r, "trivolve: ");
    assert!(r.stderr.contains("--objective"), "{}", r.stderr);
    let r = trivolve(dir.path(), &["eval", "m.json", "--objective", "mw", "--normalize", "delaunay"]);
    assert_one_line_error(&r, "trivolve: ");
    let r = trivolve(dir.path(), &["eval", "missing.json"]);
    assert_one_line_error(&r, "trivolve: missing.json: ");
    // Clockwise triangle: read fine, but not a triangulation.
    std::fs::write(dir.path().join("cw.json"), r#"{"points": [[0,0],[1,0],[0,1]], "triangles": [[0,2,1]]}"#).unwrap();
    let r = trivolve(dir.path(), &["eval", "cw.json"]);
    assert_one_line_error(&r, "trivolve: cw.json: not a valid triangulation: ");
}
