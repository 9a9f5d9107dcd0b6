//! What the process-level CLI tests share: the `trivolve` binary with a
//! clean environment, one finished run's exit code and output, child
//! processes killed however a test ends, and starting a coordinator (waiting
//! for the URL it prints) and workers, and the rows of the benchmarks'
//! Markdown tables.

#![allow(dead_code)] // each test file uses its own subset

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

/// Child processes, killed (by their id) when the test ends, however it ends.
pub struct Children(pub Vec<Child>);

impl Drop for Children {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// The `trivolve` binary, without the cluster's environment variables.
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_trivolve"));
    c.env_remove("TRIVOLVE_COORDINATOR")
        .env_remove("TRIVOLVE_TOKEN")
        .env_remove("TRIVOLVE_CLIENT_TOKENS")
        .env_remove("TRIVOLVE_WORKER_TOKENS");
    c
}

/// A finished `trivolve` run.
pub struct Run {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

/// Runs `trivolve ARGS` in `dir` to completion; a panic in it fails the test.
pub fn trivolve(dir: &Path, args: &[&str]) -> Run {
    let out = bin().args(args).current_dir(dir).output().expect("run trivolve");
    let run = Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(!run.stderr.contains("panicked"), "panic: {}", run.stderr);
    run
}

/// Spawns `coordinator` (a `trivolve coordinator ...` command) and waits for
/// the URL it prints on its first line: (the process, the URL).
pub fn start_coordinator(mut coordinator: Command) -> (Child, String) {
    let mut child = coordinator.stdout(Stdio::piped()).stderr(Stdio::null()).spawn().expect("start the coordinator");
    let stdout = child.stdout.take().expect("coordinator stdout");
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = BufReader::new(stdout).read_line(&mut line);
        let _ = tx.send(line);
    });
    let url = rx.recv_timeout(Duration::from_secs(60)).expect("the coordinator printed its URL").trim().to_string();
    assert!(url.starts_with("http://127.0.0.1:") || url.starts_with("https://127.0.0.1:"), "{url}");
    (child, url)
}

/// Spawns `trivolve worker` for `url` with one thread, named `name`, plus `extra` arguments.
pub fn start_worker(url: &str, name: &str, extra: &[&str], dir: &std::path::Path) -> Child {
    bin()
        .args(["worker", "--coordinator", url, "--threads", "1", "--name", name])
        .args(extra)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("start a worker")
}

/// A small job (20 uniform points of seed `i`, population 8, one island)
/// named `name`, stopping after `generations`.
pub fn small_job(i: u64, objective: &str, generations: u64, name: &str) -> trivolve_proto::v1::SubmitJobRequest {
    use trivolve_evolve::{EvolveSpec, RunSpec, Termination};
    let mut spec = RunSpec::paper(trivolve_criteria::Objective::parse(objective).expect("an objective"), i);
    spec.evolve = EvolveSpec { population: 8, ..EvolveSpec::default() };
    spec.termination = Termination::generations(generations);
    trivolve_proto::v1::SubmitJobRequest {
        points: Some(trivolve_proto::points_to_proto(&trivolve_geom::generate::uniform(20, i))),
        spec: Some(trivolve_proto::job_spec_from_run_spec(&spec)),
        merge_duplicates: true,
        name: name.to_string(),
        geometry: None,
    }
}

/// The rows of the first Markdown table in `md`, after its header and
/// alignment lines, as trimmed cells.
pub fn table_rows(md: &str) -> Vec<Vec<String>> {
    md.lines()
        .filter(|l| l.starts_with('|'))
        .skip(2)
        .map(|l| l.trim_matches('|').split('|').map(|c| c.trim().to_string()).collect())
        .collect()
}
