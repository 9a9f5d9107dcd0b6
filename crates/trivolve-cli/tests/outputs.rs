//! Every output a command is asked to write is checked before any work:
//! a bad extension or an unwritable place is one line `trivolve: PATH:
//! reason`, exit code 2, nothing created. The order is documented in README:
//! outputs first, then flag values, then the input files. So a points file
//! that does not exist, named together with a bad output, reports the output:
//! proof that the check comes before the points are even read (no timing).

mod common;

use std::path::Path;

use common::{trivolve, Run};

/// The names in `dir`, sorted.
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    names.sort();
    names
}

/// `trivolve ARGS` in `dir` fails with exit 2 and one line starting with
/// `trivolve: PATH: ` and containing `reason`, creating nothing.
fn refused(dir: &Path, args: &[&str], path: &str, reason: &str) -> Run {
    let before = entries(dir);
    let run = trivolve(dir, args);
    assert_eq!(run.code, 2, "{args:?}: {}", run.stderr);
    assert_eq!(run.stderr.trim_end().lines().count(), 1, "{args:?}: {}", run.stderr);
    assert!(run.stderr.starts_with(&format!("trivolve: {path}: ")), "{args:?}: {}", run.stderr);
    assert!(run.stderr.contains(reason), "{args:?}: expected {reason:?} in {}", run.stderr);
    assert_eq!(entries(dir), before, "{args:?} created something");
    run
}

fn with_points(dir: &Path) {
    let r = trivolve(dir, &["generate", "--dist", "uniform", "-n", "30", "--seed", "2", "-o", "pts.txt"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let r = trivolve(dir, &["triangulate", "pts.txt", "-o", "mesh.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    std::fs::create_dir(dir.join("taken.json")).unwrap();
}

#[test]
fn optimize_checks_every_output_before_reading_the_points() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    with_points(d);
    // The points file does not exist: the output's error comes first.
    let run = refused(d, &["optimize", "missing.txt", "-o", "best.txt"], "best.txt", "unknown output format for -o");
    assert!(run.stderr.contains(".json, .off, .ele, .geojson or .svg"), "{}", run.stderr);
    assert!(!run.stderr.contains("missing.txt"));
    refused(d, &["optimize", "missing.txt", "--svg", "best.png"], "best.png", "--svg writes an SVG picture");
    refused(d, &["optimize", "missing.txt", "--plot", "conv.png"], "conv.png", "--plot writes an SVG picture");
    refused(d, &["optimize", "missing.txt", "--report", "report.txt"], "report.txt", "--report writes JSON");
    refused(d, &["optimize", "missing.txt", "-o", "a.svg", "--svg", "a.svg"], "a.svg", "named by both -o and --svg");
    // Unwritable places: a file where a directory should be, a directory where the file should be.
    refused(
        d,
        &["optimize", "missing.txt", "-o", "pts.txt/best.json"],
        "pts.txt/best.json",
        "pts.txt is not a directory",
    );
    refused(d, &["optimize", "missing.txt", "--report", "taken.json"], "taken.json", "cannot write: it is a directory");
    // An .ele mesh also writes the .node beside it.
    std::fs::create_dir(d.join("best.node")).unwrap();
    refused(d, &["optimize", "missing.txt", "-o", "best.ele"], "best.node", "cannot write");
    // Outputs are checked before flag values too.
    refused(d, &["optimize", "pts.txt", "--pc", "7", "-o", "best.txt"], "best.txt", "unknown output format");
    // Good names pass the check, and the run then reports the missing points.
    let run = trivolve(d, &["optimize", "missing.txt", "-o", "out/best.json", "--svg", "out/best.svg"]);
    assert_eq!(run.code, 2);
    assert!(run.stderr.starts_with("trivolve: missing.txt: cannot read"), "{}", run.stderr);
    assert!(!d.join("out").exists(), "a checked output's directory is created only when written");
}

#[test]
fn every_command_that_writes_files_checks_them_first() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    with_points(d);
    refused(d, &["triangulate", "missing.txt", "-o", "m.txt"], "m.txt", "unknown output format for -o");
    refused(d, &["triangulate", "missing.txt", "-o", "taken.json"], "taken.json", "it is a directory");
    refused(d, &["render", "missing.json", "-o", "m.png"], "m.png", "-o writes an SVG picture");
    refused(d, &["baseline", "missing.txt", "--method", "greedy", "-o", "b.png"], "b.png", "unknown output format");
    refused(d, &["generate", "--dist", "uniform", "-n", "5", "-o", "p.json"], "p.json", "names another format");
    refused(d, &["bench", "paper", "--quick", "-o", "paper.txt"], "paper.txt", "-o writes Markdown");
    refused(d, &["bench", "quality", "--quick", "-o", "pts.txt/q.md"], "pts.txt/q.md", "is not a directory");
    // The cluster commands check before they connect (nothing listens on port 1) or read.
    let unreachable = "http://127.0.0.1:1";
    refused(d, &["result", "j1", "--coordinator", unreachable, "-o", "best.txt"], "best.txt", "unknown output format");
    refused(d, &["result", "j1", "--coordinator", unreachable, "--svg", "best.png"], "best.png", "--svg writes");
    refused(
        d,
        &["submit", "missing.txt", "--coordinator", unreachable, "--wait", "-o", "best.txt"],
        "best.txt",
        "unknown output format",
    );
    // Good names: the commands run.
    for args in [
        vec!["triangulate", "pts.txt", "-o", "t.ele"],
        vec!["render", "mesh.json", "-o", "m.SVG"],
        vec!["baseline", "pts.txt", "--method", "greedy", "-o", "b.off"],
        vec!["generate", "--dist", "uniform", "-n", "5", "-o", "p.xy"],
    ] {
        let run = trivolve(d, &args);
        assert_eq!(run.code, 0, "{args:?}: {}", run.stderr);
    }
    assert!(d.join("t.node").exists() && d.join("m.SVG").exists() && d.join("b.off").exists());
}
