//! `trivolve optimize --pareto` as a user runs it: FRONT.json's shape, a
//! front of valid, mutually non-dominated meshes, the same bytes on any
//! number of threads, every output written, and clear refusals.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;
use trivolve_geom::{PointSet, Triangulation};

fn trivolve(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trivolve")).args(args).output().expect("run trivolve")
}

fn write_points(dir: &Path) -> String {
    let path = dir.join("points.txt");
    let out = trivolve(&["generate", "--dist", "uniform", "-n", "40", "--seed", "3", "-o", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    path.to_string_lossy().into_owned()
}

const SMALL: [&str; 12] = [
    "--generations",
    "6",
    "--population",
    "10",
    "--islands",
    "2",
    "--migration-interval",
    "3",
    "--windows",
    "2",
    "--seed",
    "2",
];

fn pareto(points: &str, criteria: &str, extra: &[&str]) -> Output {
    let mut args = vec!["optimize", points, "--pareto", criteria];
    args.extend(SMALL);
    args.extend(extra);
    trivolve(&args)
}

/// Whether `a` dominates `b` for the given directions (true: minimized).
fn dominates(a: &[f64], b: &[f64], min: &[bool]) -> bool {
    let o = |x: f64, m: bool| if m { x } else { -x };
    let mut better = false;
    for ((&x, &y), &m) in a.iter().zip(b).zip(min) {
        if o(x, m) > o(y, m) {
            return false;
        }
        better |= o(x, m) < o(y, m);
    }
    better
}

#[test]
fn front_json_has_the_issues_shape_valid_non_dominated_members_and_the_same_bytes_on_1_and_2_threads() {
    let dir = tempfile::tempdir().unwrap();
    let points = write_points(dir.path());
    let mut bytes = Vec::new();
    for threads in ["1", "2"] {
        let front = dir.path().join(format!("front-{threads}.json"));
        let out = pareto(&points, "mw,mamis", &["--threads", threads, "--quiet", "-o", front.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        bytes.push(std::fs::read(&front).unwrap());
    }
    assert_eq!(bytes[0], bytes[1], "FRONT.json differs between 1 and 2 threads");
    let json: Value = serde_json::from_slice(&bytes[0]).unwrap();
    let keys: Vec<&String> = json.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["criteria", "members", "points"], "(serde_json sorts keys)");
    let text = String::from_utf8_lossy(&bytes[0]);
    assert!(text.starts_with("{\n  \"points\": [["), "{}", &text[..40.min(text.len())]);
    assert!(text.contains("{\"criteria\": {\"mw\": "), "criteria in the order given");
    assert_eq!(json["criteria"], serde_json::json!(["mw", "mamis"]));
    let pts: Vec<trivolve_geom::Point> = json["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| trivolve_geom::Point::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect();
    let set = PointSet::new(pts).unwrap().points;
    let members = json["members"].as_array().unwrap();
    assert!(!members.is_empty());
    let mut values = Vec::new();
    for m in members {
        assert_eq!(m.as_object().unwrap().keys().collect::<Vec<_>>(), ["criteria", "triangles"]);
        let tris: Vec<[u32; 3]> = serde_json::from_value(m["triangles"].clone()).unwrap();
        let t = Triangulation::from_triangles(set.clone(), tris).expect("a valid mesh of the points");
        let v = [m["criteria"]["mw"].as_f64().unwrap(), m["criteria"]["mamis"].as_f64().unwrap()];
        assert!((v[0] - trivolve_criteria::Criterion::Mw.evaluate(&t)).abs() <= 1e-9 * v[0]);
        values.push(v);
    }
    for (i, a) in values.iter().enumerate() {
        for (j, b) in values.iter().enumerate() {
            assert!(i == j || !dominates(b, a, &[true, false]), "member {j} dominates member {i}");
        }
    }
    assert!(values.windows(2).all(|w| w[0][0] <= w[1][0]), "members sorted by mw");
}

#[test]
fn every_output_of_a_front_is_written_and_the_table_marks_the_knee() {
    let dir = tempfile::tempdir().unwrap();
    let points = write_points(dir.path());
    let p = |name: &str| dir.path().join(name).to_string_lossy().into_owned();
    let out = pareto(
        &points,
        "mw,mimas,mamis",
        &[
            "--svg-dir",
            &p("members"),
            "--front-plot",
            &p("front.svg"),
            "--plot",
            &p("hv.svg"),
            "--report",
            &p("report.json"),
        ],
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("Pareto front of mw, mimas, mamis") && stderr.contains(" knee "), "{stderr}");
    assert!(std::fs::read_to_string(p("front.svg")).unwrap().starts_with("<svg"));
    assert!(std::fs::read_to_string(p("hv.svg")).unwrap().contains("hypervolume"));
    assert!(Path::new(&p("members")).join("member-000.svg").exists());
    let report: Value = serde_json::from_str(&std::fs::read_to_string(p("report.json")).unwrap()).unwrap();
    let history = report["hypervolume_history"].as_array().unwrap();
    assert_eq!(history.len(), 7, "the initial front and one per generation");
    assert_eq!(history.last().unwrap(), &report["hypervolume"]);
    let members = std::fs::read_dir(p("members")).unwrap().count();
    assert_eq!(members as u64, report["front_size"].as_u64().unwrap());
}

#[test]
fn bad_criteria_lists_and_flags_without_meaning_are_refused_with_their_reason() {
    let dir = tempfile::tempdir().unwrap();
    let points = write_points(dir.path());
    for (criteria, extra, message) in [
        ("mw", &[][..], "--pareto: a Pareto front needs 2 to 4 criteria, got 1"),
        ("mw,mamis,mimas,msr,mine", &[][..], "--pareto: a Pareto front needs 2 to 4 criteria, got 5"),
        ("mw,mamis,mw", &[][..], "--pareto: criterion 'mw' is given twice"),
        ("mw,mamiss", &[][..], "--pareto: 'mamiss': unknown criterion 'mamiss'"),
        ("mw,mamis", &["--elitism", "2"][..], "--elitism: not with --pareto"),
        ("mw,mamis", &["--objective", "mw"][..], "--objective: not with --pareto"),
        ("mw,mamis", &["--svg", "x.svg"][..], "--svg: not with --pareto"),
        ("mw,mamis", &["-o", "front.off"][..], "-o with --pareto writes FRONT.json"),
        // Two-column points have no heights to measure a terrain criterion on.
        ("mw,abn", &[][..], "points.txt: term 1: 'abn' is measured on heights, and the points have none"),
    ] {
        let out = pareto(&points, criteria, extra);
        assert_eq!(out.status.code(), Some(2), "{criteria} {extra:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(message), "{criteria} {extra:?}: {stderr}");
    }
    let out = trivolve(&["optimize", &points, "--front-plot", "f.svg"]);
    assert_eq!(out.status.code(), Some(2), "--front-plot needs --pareto");
}

/// A file of the repository's `examples/`.
fn example(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(rel).to_string_lossy().into_owned()
}

/// Each member of a FRONT.json as the mesh it is: the shared points,
/// segments and holes with its triangles, validated by the mesh reader.
fn front_members(front: &Value) -> Vec<Triangulation> {
    let members = front["members"].as_array().expect("members");
    assert!(!members.is_empty());
    members
        .iter()
        .map(|m| {
            let mut mesh = serde_json::Map::new();
            for key in ["points", "segments", "holes"] {
                if let Some(v) = front.get(key) {
                    mesh.insert(key.into(), v.clone());
                }
            }
            mesh.insert("triangles".into(), m["triangles"].clone());
            let text = serde_json::to_string(&mesh).unwrap();
            trivolve_geom::formats::read_mesh_json(&text).unwrap().into_triangulation().expect("a valid member")
        })
        .collect()
}

/// FRONT.json of a domain carries its segments and holes as BEST.json does,
/// every member triangulates the domain with every segment, and the members'
/// pictures draw the constrained edges; a terrain's points carry their z.
#[test]
fn the_front_json_of_a_domain_has_its_segments_and_holes_and_every_member_keeps_them() {
    let dir = tempfile::tempdir().unwrap();
    let p = |name: &str| dir.path().join(name).to_string_lossy().into_owned();
    let poly = example("domain/square-two-holes.poly");
    let out = pareto(&poly, "mw,mamis", &["-q", "-o", &p("front.json"), "--svg-dir", &p("members")]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(p("front.json")).unwrap();
    assert!(text.starts_with("{\n  \"points\": [[0.0, 0.0], [10.0, 0.0], "), "{}", &text[..60]);
    let front: Value = serde_json::from_str(&text).unwrap();
    let keys: Vec<&String> = front.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["criteria", "holes", "members", "points", "segments"], "(serde_json sorts keys)");
    assert_eq!(front["segments"].as_array().map(Vec::len), Some(13));
    assert_eq!(front["holes"], serde_json::json!([[3.0, 3.0], [7.0, 7.0]]));
    // BEST.json of the same domain writes the same segments and holes.
    let out = trivolve(&["triangulate", &poly, "-o", &p("cdt.json")]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let cdt: Value = serde_json::from_str(&std::fs::read_to_string(p("cdt.json")).unwrap()).unwrap();
    assert_eq!((&front["segments"], &front["holes"]), (&cdt["segments"], &cdt["holes"]));
    for (i, t) in front_members(&front).iter().enumerate() {
        let domain = t.domain().unwrap_or_else(|| panic!("member {i} is read as a mesh of the domain"));
        assert_eq!(domain.segments().len(), 13, "member {i}");
        let svg = std::fs::read_to_string(Path::new(&p("members")).join(format!("member-{i:03}.svg"))).unwrap();
        assert!(svg.contains("#08306b"), "member {i}: the constrained edges drawn heavier");
    }

    let out = pareto(&example("terrain/ridge.xyz"), "mw,abn", &["-q", "-o", &p("ridge.json")]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let front: Value = serde_json::from_str(&std::fs::read_to_string(p("ridge.json")).unwrap()).unwrap();
    assert_eq!(front["criteria"], serde_json::json!(["mw", "abn"]));
    assert!(front["points"].as_array().unwrap().iter().all(|p| p.as_array().map(Vec::len) == Some(3)), "[x, y, z]");
    assert!(front.get("segments").is_none(), "a terrain without segments is no domain");
    for t in front_members(&front) {
        assert!(t.points().heights().is_some());
    }
}
