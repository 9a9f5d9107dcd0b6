//! One objective semantics in every command: the expression's own
//! `;normalize=` holds unless `--normalize` is given, which wins; misspelt
//! criteria and flags get a suggestion; `optimize --help` documents the
//! grammar and every default.

mod common;

use std::path::Path;

use common::trivolve;

const PLAIN: &str = "0.5*mw + 0.5*mamis";
const NORMALIZED: &str = "0.5*mw + 0.5*mamis; normalize=reference";

fn points(dir: &Path) {
    let r = trivolve(dir, &["generate", "--dist", "gaussian", "-n", "40", "--seed", "5", "-o", "pts.txt"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
}

/// `optimize` with `args`, writing `best`; (its BEST.json cost, its objective).
fn optimize(dir: &Path, best: &str, args: &[&str]) -> (f64, String) {
    let mut all = vec!["optimize", "pts.txt", "--generations", "5", "--islands", "2", "--quiet", "-o", best];
    all.extend_from_slice(args);
    let r = trivolve(dir, &all);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join(best)).unwrap()).unwrap();
    (json["cost"].as_f64().unwrap(), json["objective"].as_str().unwrap().to_string())
}

/// `eval MESH` with `args`: the cost it prints.
fn eval(dir: &Path, mesh: &str, args: &[&str]) -> f64 {
    let mut all = vec!["eval", mesh, "--json"];
    all.extend_from_slice(args);
    let r = trivolve(dir, &all);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let json: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    json["cost"].as_f64().unwrap()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn optimize_and_eval_honour_the_expressions_normalize_unless_the_flag_is_given() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    points(d);
    // The expression's own normalization: optimize reports the normalized cost, as eval does.
    let (cost, objective) = optimize(d, "normalized.json", &["--objective", NORMALIZED]);
    assert_eq!(objective, NORMALIZED);
    let normalized = eval(d, "normalized.json", &["--objective", NORMALIZED]);
    assert!(close(cost, normalized), "optimize {cost} vs eval {normalized}");
    assert!(close(normalized, eval(d, "normalized.json", &["--objective", PLAIN, "--normalize", "reference"])));
    // An explicit --normalize none overrides it, in both commands.
    let raw = eval(d, "normalized.json", &["--objective", NORMALIZED, "--normalize", "none"]);
    assert!(close(raw, eval(d, "normalized.json", &["--objective", PLAIN])));
    assert!(!close(raw, normalized), "the two semantics differ on this mesh: {raw} vs {normalized}");
    let (cost, objective) = optimize(d, "raw.json", &["--objective", NORMALIZED, "--normalize", "none"]);
    assert_eq!(objective, PLAIN);
    assert!(close(cost, eval(d, "raw.json", &["--objective", PLAIN])));
    // And --normalize reference on a plain expression normalizes.
    let (cost, objective) = optimize(d, "flag.json", &["--objective", PLAIN, "--normalize", "reference"]);
    assert_eq!(objective, NORMALIZED);
    assert!(close(cost, eval(d, "flag.json", &["--objective", NORMALIZED])));
}

#[test]
fn baseline_takes_the_same_rule() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    points(d);
    let cost = |args: &[&str]| {
        let mut all = vec!["baseline", "pts.txt", "--method", "greedy", "-o", "b.json"];
        all.extend_from_slice(args);
        let r = trivolve(d, &all);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("b.json")).unwrap()).unwrap();
        (json["cost"].as_f64().unwrap(), json["objective"].as_str().unwrap().to_string())
    };
    let (normalized, objective) = cost(&["--objective", NORMALIZED]);
    assert_eq!(objective, NORMALIZED);
    assert!(close(normalized, eval(d, "b.json", &["--objective", NORMALIZED])));
    let (raw, objective) = cost(&["--objective", NORMALIZED, "--normalize", "none"]);
    assert_eq!(objective, PLAIN);
    assert!(close(raw, eval(d, "b.json", &["--objective", PLAIN])));
}

#[test]
fn misspelt_criteria_flags_and_commands_get_a_suggestion() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    points(d);
    for (args, suggestion) in [
        (vec!["optimize", "pts.txt", "--objective", "0.5*mw + 0.5*mamiss"], "did you mean 'mamis'?"),
        (vec!["eval", "pts.txt", "--objective", "minheigth"], "did you mean 'minheight'?"),
        (vec!["optimize", "pts.txt", "--populaton", "20"], "--population"),
        (vec!["optimize", "pts.txt", "--normalise", "reference"], "--normalize"),
        (vec!["optimise", "pts.txt"], "optimize"),
    ] {
        let r = trivolve(d, &args);
        assert_eq!(r.code, 2, "{args:?}");
        assert_eq!(r.stderr.trim_end().lines().count(), 1, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(suggestion), "{args:?}: expected {suggestion:?} in {}", r.stderr);
    }
}

#[test]
fn optimize_help_documents_the_grammar_and_the_defaults_of_each_preset() {
    let dir = tempfile::tempdir().unwrap();
    let r = trivolve(dir.path(), &["optimize", "--help"]);
    assert_eq!(r.code, 0);
    let help = r.stdout;
    for text in [
        "objective := (sum | product)",
        "box(",
        "poly(",
        "--objective \"mw[dir=30..50:0.1]\"",
        "Triangulations per island [default: 50]",
        "[default: 1; --preset paper: 0]",
        "[default: 4; --preset paper: 1]",
        "[default: 10; --preset paper: 1]",
        "[default: 2; --preset paper: 0]",
        "[default: reduced]",
        "[default: ring]",
        "[default: 100]",
        "[default: 0.25]",
        "[default: 0.001]",
        "--color-by",
    ] {
        assert!(help.contains(text), "optimize --help lacks {text:?}:\n{help}");
    }
    let short = trivolve(dir.path(), &["optimize", "-h"]).stdout;
    assert!(short.contains("trivolve optimize --help"), "{short}");
}
