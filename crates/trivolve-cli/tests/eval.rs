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

/// Two triangles meeting at a ridge x = 0 of height 1 over flanks at height
/// 0: normals (-1, 0, 1) and (1, 0, 1), 90 degrees apart; each triangle has
/// planar area 1, lifted sqrt 2.
const TENT: &str = r#"{
  "points": [[-1, 0, 0], [0, -1, 1], [0, 1, 1], [1, 0, 0]],
  "triangles": [[0, 1, 2], [3, 2, 1]]
}"#;

#[test]
fn a_mesh_with_heights_gets_the_terrain_criteria_and_their_cost() {
    let dir = dir_with("tent.json", TENT);
    let r = trivolve(dir.path(), &["eval", "tent.json", "--json", "--objective", "0.5*abn + 0.5*mw"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let close = |key: &str, want: f64| {
        let got = v["criteria"][key].as_f64().unwrap_or_else(|| panic!("no {key}: {v}"));
        assert!((got - want).abs() < 1e-9, "{key}: {got} vs {want}");
    };
    close("abn", 90.0);
    close("maxabn", 90.0);
    close("area3d", 2.0 * 2f64.sqrt());
    close("jnd", 4.0);
    let mw = 4.0 * 2f64.sqrt() + 2.0;
    assert!((v["cost"].as_f64().unwrap() - (45.0 + 0.5 * mw)).abs() < 1e-9, "{v}");
    // A mesh without heights has no terrain rows.
    let dir = dir_with("m.json", SQUARE);
    let r = trivolve(dir.path(), &["eval", "m.json", "--json"]);
    assert!(!r.stdout.contains("abn"), "{}", r.stdout);
}

#[test]
fn a_terrain_objective_on_a_mesh_without_heights_is_a_one_line_error() {
    let dir = dir_with("m.json", SQUARE);
    let r = trivolve(dir.path(), &["eval", "m.json", "--objective", "mw + area3d"]);
    assert_one_line_error(&r, "trivolve: m.json: term 1: 'area3d' is measured on heights, and the points have none");
}

#[test]
fn optimize_measures_an_abn_objective_on_the_heights_of_an_xyz_file() {
    let xyz: String = (0..16)
        .map(|i| {
            let (x, y) = ((i % 4) as f64 + 0.1 * (i / 4) as f64, (i / 4) as f64);
            format!("{x} {y} {}\n", (x - 1.5).abs() * 2.0 + 0.1 * y)
        })
        .collect();
    let dir = dir_with("t.xyz", &xyz);
    let args =
        ["optimize", "t.xyz", "--objective", "0.5*abn + 0.5*mw", "--generations", "5", "--quiet", "-o", "best.json"];
    let r = trivolve(dir.path(), &args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let mesh = std::fs::read_to_string(dir.path().join("best.json")).unwrap();
    let best = read_mesh_json(&mesh).unwrap().into_triangulation().unwrap();
    assert!(best.points().heights().is_some(), "the heights reach the result");
    let eval = trivolve(dir.path(), &["eval", "best.json", "--json", "--objective", "0.5*abn + 0.5*mw"]);
    let v: serde_json::Value = serde_json::from_str(&eval.stdout).unwrap();
    let (abn, mw) = (v["criteria"]["abn"].as_f64().unwrap(), v["criteria"]["mw"].as_f64().unwrap());
    assert!(abn > 0.0, "the points are not coplanar: {v}");
    assert!((v["cost"].as_f64().unwrap() - 0.5 * (abn + mw)).abs() < 1e-9 * (abn + mw));
    // Without heights the same objective is refused before the run.
    let flat: String = xyz.lines().map(|l| l.rsplit_once(' ').unwrap().0.to_string() + "\n").collect();
    std::fs::write(dir.path().join("flat.txt"), flat).unwrap();
    let r = trivolve(dir.path(), &["optimize", "flat.txt", "--objective", "abn", "--quiet", "-o", "b.json"]);
    assert_one_line_error(&r, "trivolve: flat.txt: term 0: 'abn' is measured on heights");
}
