//! `trivolve optimize` stopped from outside, as a user does it: a time limit,
//! SIGINT / SIGTERM (the real binary, the real signal), a checkpoint resumed,
//! a warm start. Gates, never clocks: a signal is sent once the run has shown
//! its first progress line or written its first checkpoint.

mod common;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::Duration;

use common::{bin, trivolve, Children};

fn generate(dir: &Path, n: &str, seed: &str) -> String {
    let path = dir.join(format!("points-{n}-{seed}.txt"));
    let r = trivolve(dir, &["generate", "--dist", "uniform", "-n", n, "--seed", seed, "-o", path.to_str().unwrap()]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    path.to_string_lossy().into_owned()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn outputs(dir: &Path) -> Vec<String> {
    ["best.json", "best.svg", "plot.svg", "report.json"]
        .iter()
        .map(|f| dir.join(f).to_string_lossy().into_owned())
        .collect()
}

/// `optimize POINTS ARGS -o best.json --svg best.svg --plot plot.svg --report report.json`, spawned.
fn spawn_long_run(dir: &Path, points: &str, extra: &[&str]) -> Child {
    let o = outputs(dir);
    bin()
        .args(["optimize", points, "--generations", "100000", "--islands", "2", "--population", "20"])
        .args(["-o", &o[0], "--svg", &o[1], "--plot", &o[2], "--report", &o[3]])
        .args(extra)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start trivolve optimize")
}

/// Waits for the child's first stderr line (its first progress line); the
/// rest of stderr is drained so the child never blocks on it.
fn first_line(child: &mut Child) -> String {
    let stderr = child.stderr.take().expect("stderr piped");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut lines = BufReader::new(stderr).lines();
        let _ = tx.send(lines.next().and_then(Result::ok).unwrap_or_default());
        for _ in lines {}
    });
    rx.recv_timeout(Duration::from_secs(120)).expect("a first progress line")
}

fn signal(child: &Child, name: &str) {
    let ok = std::process::Command::new("kill").args([&format!("-{name}"), &child.id().to_string()]).status();
    assert!(ok.expect("run kill").success());
}

fn wait(child: &mut Child) -> i32 {
    for _ in 0..1200 {
        if let Some(status) = child.try_wait().expect("wait") {
            return status.code().unwrap_or(-1);
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    panic!("the interrupted run did not end within two minutes");
}

fn assert_interrupted_outputs(dir: &Path) {
    let o = outputs(dir);
    let best = json(Path::new(&o[0]));
    assert_eq!(best["stop"], "interrupted");
    assert!(best["triangles"].as_array().is_some_and(|t| !t.is_empty()));
    let v = trivolve(dir, &["validate", &o[0]]);
    assert_eq!(v.code, 0, "{}", v.stderr);
    for svg in [&o[1], &o[2]] {
        let text = std::fs::read_to_string(svg).unwrap();
        assert!(text.starts_with("<svg") && text.contains("(interrupted)"), "{svg}");
    }
    assert_eq!(json(Path::new(&o[3]))["stop"], "interrupted");
}

#[test]
fn sigint_writes_the_best_so_far_marked_interrupted_and_exits_130() {
    let dir = tempfile::tempdir().unwrap();
    let points = generate(dir.path(), "300", "1");
    let mut children = Children(vec![spawn_long_run(dir.path(), &points, &[])]);
    let line = first_line(&mut children.0[0]);
    assert!(line.starts_with("progress: initializing"), "{line}");
    signal(&children.0[0], "INT");
    assert_eq!(wait(&mut children.0[0]), 130);
    assert_interrupted_outputs(dir.path());
}

#[test]
fn sigterm_writes_the_best_so_far_marked_interrupted_and_exits_143() {
    let dir = tempfile::tempdir().unwrap();
    let points = generate(dir.path(), "300", "2");
    let mut children = Children(vec![spawn_long_run(dir.path(), &points, &["--log-format", "json"])]);
    let line = first_line(&mut children.0[0]);
    let first: serde_json::Value = serde_json::from_str(&line).unwrap_or_else(|e| panic!("{line}: {e}"));
    assert_eq!(first["phase"], "initializing");
    signal(&children.0[0], "TERM");
    assert_eq!(wait(&mut children.0[0]), 143);
    assert_interrupted_outputs(dir.path());
}

#[test]
fn a_tiny_time_limit_ends_with_time_limit_and_writes_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let points = generate(dir.path(), "3000", "3");
    let o = outputs(dir.path());
    let r = trivolve(
        dir.path(),
        &[
            "optimize",
            &points,
            "--generations",
            "100000",
            "--time-limit",
            "0.001",
            "-q",
            "-o",
            &o[0],
            "--report",
            &o[3],
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let report = json(Path::new(&o[3]));
    assert_eq!(report["stop"], "time-limit");
    assert!(report["generations"].as_u64().unwrap() < 100000);
    assert_eq!(trivolve(dir.path(), &["validate", &o[0]]).code, 0);
}

#[test]
fn a_resumed_run_ends_with_the_same_best_json_as_one_never_stopped() {
    let dir = tempfile::tempdir().unwrap();
    let points = generate(dir.path(), "400", "4");
    let d = |f: &str| dir.path().join(f).to_string_lossy().into_owned();
    let common = ["--generations", "60", "--islands", "2", "--population", "16", "--migration-interval", "3", "-q"];
    let whole = trivolve(dir.path(), &[&["optimize", &points, "-o", &d("whole.json")][..], &common].concat());
    assert_eq!(whole.code, 0, "{}", whole.stderr);

    // Interrupted once the first checkpoint is on disk (or finished before
    // the signal came: resuming a finished run must give the same bytes too).
    let mut child = bin()
        .args([&["optimize", &points, "-o", &d("cut.json"), "--checkpoint", &d("run.ckpt")][..], &common].concat())
        .current_dir(dir.path())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let ckpt = dir.path().join("run.ckpt");
    while !ckpt.exists() && child.try_wait().unwrap().is_none() {
        std::thread::sleep(Duration::from_millis(5));
    }
    let _ = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status();
    let code = wait(&mut child);
    assert!(code == 130 || code == 0, "exit {code}");

    let resumed = trivolve(
        dir.path(),
        &[&["optimize", &points, "-o", &d("resumed.json"), "--resume", &d("run.ckpt")][..], &common].concat(),
    );
    assert_eq!(resumed.code, 0, "{}", resumed.stderr);
    assert_eq!(std::fs::read(d("resumed.json")).unwrap(), std::fs::read(d("whole.json")).unwrap());

    // Another spec or other points are refused with one line naming the difference.
    let other = trivolve(
        dir.path(),
        &[&["optimize", &points, "--resume", &d("run.ckpt"), "--seed", "2"][..], &common].concat(),
    );
    assert_eq!(other.code, 2);
    assert!(other.stderr.contains("run.ckpt") && other.stderr.contains("seed"), "{}", other.stderr);
    assert_eq!(other.stderr.lines().count(), 1, "{}", other.stderr);
    let elsewhere = generate(dir.path(), "400", "5");
    let moved = trivolve(dir.path(), &[&["optimize", &elsewhere, "--resume", &d("run.ckpt")][..], &common].concat());
    assert_eq!(moved.code, 2);
    assert!(moved.stderr.contains("other points"), "{}", moved.stderr);
    std::fs::write(d("junk.ckpt"), b"TRVCKPT\n\x07\x00\x00\x00").unwrap();
    let junk = trivolve(dir.path(), &[&["optimize", &points, "--resume", &d("junk.ckpt")][..], &common].concat());
    assert_eq!(junk.code, 2);
    assert!(junk.stderr.contains("version 7"), "{}", junk.stderr);
}

#[test]
fn a_warm_start_is_never_worse_than_its_mesh_and_a_mesh_of_other_points_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let points = generate(dir.path(), "200", "6");
    let d = |f: &str| dir.path().join(f).to_string_lossy().into_owned();
    let objective = "0.6*mw + 0.4*mamis";
    let first = trivolve(
        dir.path(),
        &["optimize", &points, "--objective", objective, "--generations", "5", "-q", "-o", &d("a.json")],
    );
    assert_eq!(first.code, 0, "{}", first.stderr);
    let second = trivolve(
        dir.path(),
        &[
            "optimize",
            &points,
            "--objective",
            objective,
            "--generations",
            "3",
            "--seed",
            "9",
            "--preset",
            "paper",
            "-q",
        ]
        .iter()
        .copied()
        .chain(["--init", &d("a.json"), "-o", &d("b.json")])
        .collect::<Vec<_>>(),
    );
    assert_eq!(second.code, 0, "{}", second.stderr);
    let (a, b) = (json(Path::new(&d("a.json"))), json(Path::new(&d("b.json"))));
    assert!(b["cost"].as_f64().unwrap() <= a["cost"].as_f64().unwrap(), "{} > {}", b["cost"], a["cost"]);

    let elsewhere = generate(dir.path(), "200", "7");
    let refused = trivolve(dir.path(), &["optimize", &elsewhere, "--init", &d("a.json"), "-q"]);
    assert_eq!(refused.code, 2);
    assert!(refused.stderr.starts_with("trivolve: ") && refused.stderr.contains("a.json"), "{}", refused.stderr);
    assert_eq!(refused.stderr.lines().count(), 1, "{}", refused.stderr);
}
