//! `trivolve optimize` as a user runs it.

use std::path::Path;
use std::process::{Command, Output};

fn trivolve(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_trivolve")).args(args).output().expect("run trivolve")
}

fn write_points(dir: &Path) -> String {
    let path = dir.join("points.txt");
    let out = trivolve(&["generate", "--dist", "gaussian", "-n", "60", "--seed", "4", "-o", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    path.to_string_lossy().into_owned()
}

#[test]
fn the_same_run_gives_byte_identical_best_json_for_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    let points = write_points(dir.path());
    let mut outputs = Vec::new();
    for threads in ["1", "2", "3"] {
        let best = dir.path().join(format!("best-{threads}.json"));
        let out = trivolve(&[
            "optimize",
            &points,
            "--objective",
            "0.6*mw + 0.4*mamis",
            "--generations",
            "30",
            "--islands",
            "3",
            "--migration-interval",
            "5",
            "--threads",
            threads,
            "--quiet",
            "-o",
            best.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        outputs.push(std::fs::read(&best).unwrap());
    }
    assert_eq!(outputs[0], outputs[1]);
    assert_eq!(outputs[0], outputs[2]);
    let json: serde_json::Value = serde_json::from_slice(&outputs[0]).unwrap();
    for key in ["points", "triangles", "cost", "objective", "seed", "criteria"] {
        assert!(json.get(key).is_some(), "BEST.json lacks {key}");
    }
    assert!(json["criteria"]["mamis"].is_f64());
    // The mesh validates with the CLI's own checker.
    let best = dir.path().join("best-1.json");
    let v = trivolve(&["validate", best.to_str().unwrap()]);
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
}

#[test]
fn a_run_in_the_hilbert_numbering_writes_its_outputs_in_the_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let points = write_points(dir.path());
    let run = |order: &str, threads: &str| {
        let best = dir.path().join(format!("best-{order}-{threads}.json"));
        let out = trivolve(&[
            "optimize",
            &points,
            "--objective",
            "0.6*mw + 0.4*mamis",
            "--generations",
            "12",
            "--islands",
            "2",
            "--migration-interval",
            "4",
            "--vertex-order",
            order,
            "--threads",
            threads,
            "--quiet",
            "-o",
            best.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v = trivolve(&["validate", best.to_str().unwrap()]);
        assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
        std::fs::read(&best).unwrap()
    };
    let hilbert = run("hilbert", "1");
    assert_eq!(hilbert, run("hilbert", "2"), "the same bytes on any number of threads");
    let input = run("input", "1");
    let (h, i): (serde_json::Value, serde_json::Value) =
        (serde_json::from_slice(&hilbert).unwrap(), serde_json::from_slice(&input).unwrap());
    assert_eq!(h["points"], i["points"], "the points of the input, in its order");
    assert_ne!(hilbert, input, "the islands worked in another numbering");
    // A front works in the input's numbering: asking for another is refused.
    let out = trivolve(&["optimize", &points, "--pareto", "mw,mamis", "--vertex-order", "hilbert", "--quiet"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--vertex-order: not with --pareto"), "{err}");
}

#[test]
fn every_requested_output_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let points = write_points(dir.path());
    let p = |name: &str| dir.path().join("nested").join(name).to_string_lossy().into_owned();
    let out = trivolve(&[
        "optimize",
        &points,
        "--preset",
        "paper",
        "--generations",
        "10",
        "-o",
        &p("best.off"),
        "--svg",
        &p("best.svg"),
        "--plot",
        &p("conv.svg"),
        "--report",
        &p("report.json"),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(std::fs::read_to_string(p("best.off")).unwrap().starts_with("OFF"));
    assert!(std::fs::read_to_string(p("best.svg")).unwrap().starts_with("<svg"));
    assert!(std::fs::read_to_string(p("conv.svg")).unwrap().contains("island 0"));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p("report.json")).unwrap()).unwrap();
    assert_eq!(report["islands"][0].as_array().unwrap().len(), 10);
    assert_eq!(report["evolve"]["population"], 50);
    // The summary table names every criterion.
    let stderr = String::from_utf8_lossy(&out.stderr);
    for code in ["mw", "mamis", "maxecc", "minminanglesum"] {
        assert!(stderr.contains(code), "summary lacks {code}:\n{stderr}");
    }
}

#[test]
fn bad_options_get_one_line_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let points = write_points(dir.path());
    for (args, needle) in [
        (vec!["--pc", "1.5"], "--pc"),
        (vec!["--population", "1"], "--population"),
        (vec!["--generations", "0"], "--generations"),
        (vec!["--objective", "0.5*mw + 0.5*nosuch"], "--objective"),
        (vec!["--migrants", "60"], "--migrants"),
        (vec!["--time-limit", "-3"], "--time-limit"),
        (vec!["--local-p", "2"], "--local-p"),
        (vec!["--window-size", "30..6"], "--window-size"),
        (vec!["--window-size", "six"], "--window-size"),
    ] {
        let mut all = vec!["optimize", points.as_str(), "--quiet"];
        all.extend(args.iter());
        let out = trivolve(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}

/// The best cost of `trivolve optimize POINTS ARGS -o best.json`.
fn best_cost(dir: &Path, points: &str, args: &[&str]) -> f64 {
    let best = dir.join("best.json");
    let mut all = vec!["optimize", points, "--quiet", "-o", best.to_str().unwrap()];
    all.extend_from_slice(args);
    let out = trivolve(&all);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&best).unwrap()).unwrap();
    json["cost"].as_f64().unwrap()
}

#[test]
fn seeded_initial_members_start_the_run_at_the_mwt_or_the_greedy_triangulation() {
    let dir = tempfile::tempdir().unwrap();
    let points = write_points(dir.path());
    let cost_of = |method: &str| {
        let out_path = dir.path().join(format!("{method}.json"));
        let out = trivolve(&["baseline", &points, "--method", method, "-o", out_path.to_str().unwrap()]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let json: serde_json::Value = serde_json::from_slice(&std::fs::read(&out_path).unwrap()).unwrap();
        json["cost"].as_f64().unwrap()
    };
    let (mwt, greedy) = (cost_of("mwt"), cost_of("greedy"));
    let one = ["--objective", "mw", "--generations", "1"];
    // The certified MWT, seeded: the run can only return it.
    let exact = best_cost(dir.path(), &points, &[&one[..], &["--initial", "delaunay,mwt"]].concat());
    assert!((exact - mwt).abs() <= 1e-9 * mwt, "{exact} vs MWT {mwt}");
    // The default seeds every member that applies: on mw the MWT too.
    let default = best_cost(dir.path(), &points, &one);
    assert!((default - mwt).abs() <= 1e-9 * mwt, "{default} vs MWT {mwt}");
    let seeded = best_cost(dir.path(), &points, &[&one[..], &["--initial", "greedy"]].concat());
    assert!(seeded <= greedy, "{seeded} vs greedy {greedy}");
    let paper = best_cost(dir.path(), &points, &[&one[..], &["--preset", "paper"]].concat());
    assert!(paper > mwt * (1.0 + 1e-9), "the paper preset seeds nothing: {paper} vs {mwt}");
}

#[test]
fn initial_mwt_for_an_objective_without_mw_is_refused_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let points = write_points(dir.path());
    for (args, want) in [
        (
            vec!["--objective", "mamis", "--initial", "delaunay,mwt"],
            "trivolve: --initial: mwt needs an objective that weights mw",
        ),
        (vec!["--initial", "delaunay,best"], "trivolve: --initial: unknown member 'best'"),
    ] {
        let out = trivolve(&[&["optimize", points.as_str()][..], &args[..]].concat());
        assert_eq!(out.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.starts_with(want) && stderr.trim_end().lines().count() == 1, "{stderr}");
    }
}

#[test]
fn submit_refuses_mwt_without_mw_as_optimize_does_before_dialling() {
    let dir = tempfile::tempdir().unwrap();
    let points = write_points(dir.path());
    // Refused before any connection: the coordinator URL is never dialled.
    let out = trivolve(&[
        "submit",
        &points,
        "--objective",
        "mamis",
        "--initial",
        "greedy,mwt",
        "--coordinator",
        "http://127.0.0.1:9",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.starts_with("trivolve: --initial: mwt needs an objective that weights mw"), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
}
