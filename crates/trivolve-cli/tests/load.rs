//! Load: many small jobs from concurrent clients while watchers stream, on
//! 127.0.0.1, against the real `trivolve coordinator` process (so its memory
//! can be read from /proc) and two `trivolve worker`s.
//!
//! The full run (500 jobs, 20 clients) is `#[ignore]`d and prints the
//! coordinator's peak resident memory (VmHWM) and the p50/p99 latency of
//! SubmitJob and GetJob:
//!
//! ```sh
//! cargo test --release -p trivolve-cli --test load -- --ignored --nocapture
//! ```
//!
//! The reduced run in the normal tests (40 jobs, 4 clients) asserts only what
//! does not depend on timing: every job completes with a valid result, every
//! watcher sees its job end. Both stop by themselves (every wait is bounded).

use std::sync::mpsc;
use std::time::{Duration, Instant};

use trivolve_cluster::job::EventKind;
use trivolve_cluster::{Client, JobEvent, JobState};
use trivolve_proto::v1;

mod common;

use common::{bin, small_job, start_coordinator, start_worker, Children};

/// No run may take longer than this.
const LIMIT: Duration = Duration::from_secs(300);

fn request(i: u64) -> v1::SubmitJobRequest {
    small_job(i, "0.6*mw + 0.4*mamis", 4, &format!("load-{i}"))
}

/// The `VmHWM` line of /proc/PID/status, in KiB (None where there is no /proc).
fn peak_rss_kib(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn percentile(sorted: &[Duration], p: f64) -> Duration {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

struct Report {
    submit: Vec<Duration>,
    get: Vec<Duration>,
    peak_kib: Option<u64>,
    events: u64,
}

/// Runs `jobs` jobs from `clients` client threads, each with a watcher
/// thread that streams every job its client submitted until it ends.
fn run(jobs: u64, clients: u64) -> Report {
    let dir = tempfile::tempdir().unwrap();
    let mut coord = bin();
    coord.args(["coordinator", "--listen", "127.0.0.1:0", "--data-dir"]).arg(dir.path().join("data")).args([
        "--max-running-jobs",
        "32",
        "--heartbeat-interval",
        "0.5",
    ]);
    let (coord, url) = start_coordinator(coord);
    let pid = coord.id();
    let mut children = Children(vec![coord]);
    for name in ["wa", "wb"] {
        children.0.push(start_worker(&url, name, &[], dir.path()));
    }
    let deadline = Instant::now() + LIMIT;
    let threads: Vec<_> = (0..clients)
        .map(|c| {
            let url = url.clone();
            std::thread::spawn(move || {
                let mut client = Client::connect(&url, None).expect("connect");
                let (ids_tx, ids_rx) = mpsc::channel::<String>();
                let watcher = {
                    let url = url.clone();
                    std::thread::spawn(move || {
                        let mut w = Client::connect(&url, None).expect("connect the watcher");
                        let mut events = 0u64;
                        for id in ids_rx {
                            let last = w
                                .watch(&id, 0, |_| {
                                    events += 1;
                                    true
                                })
                                .expect("watch")
                                .expect("an event");
                            assert!(succeeded(&last), "{id}: the stream ended early: {last:?}");
                        }
                        events
                    })
                };
                let (mut submit, mut get) = (Vec::new(), Vec::new());
                let mine: Vec<u64> = (0..jobs).filter(|i| i % clients == c).collect();
                let mut ids = Vec::new();
                for &i in &mine {
                    let t = Instant::now();
                    let id = client.submit_request(request(i)).expect("submit");
                    submit.push(t.elapsed());
                    ids_tx.send(id.clone()).unwrap();
                    ids.push((i, id));
                }
                drop(ids_tx);
                for (i, id) in &ids {
                    loop {
                        let t = Instant::now();
                        let job = client.job(id).expect("get");
                        get.push(t.elapsed());
                        if job.state == JobState::Succeeded {
                            break;
                        }
                        assert!(matches!(job.state, JobState::Queued | JobState::Running), "{id}: {job:?}");
                        assert!(Instant::now() < deadline, "{id} did not finish in time");
                        std::thread::sleep(Duration::from_millis(10));
                    }
                    let r = client.result(id).expect("result");
                    assert!(r.complete, "{id}");
                    // The client rebuilt the mesh on the result's points and validated it.
                    assert_eq!(r.mesh.points().len(), 20, "{id} (job {i})");
                    assert_eq!(r.mesh.validate(), Ok(()));
                    assert_eq!(r.generation, 4);
                }
                let events = watcher.join().expect("the watcher");
                (submit, get, events)
            })
        })
        .collect();
    let mut report = Report { submit: Vec::new(), get: Vec::new(), peak_kib: None, events: 0 };
    for t in threads {
        let (s, g, e) = t.join().expect("a client");
        report.submit.extend(s);
        report.get.extend(g);
        report.events += e;
    }
    report.peak_kib = peak_rss_kib(pid);
    let mut client = Client::connect(&url, None).unwrap();
    let listed = client.list(1000, "", Some(trivolve_cluster::JobState::Succeeded)).unwrap().jobs.len() as u64;
    assert_eq!(listed, jobs, "every job succeeded");
    report.submit.sort();
    report.get.sort();
    report
}

fn succeeded(ev: &JobEvent) -> bool {
    matches!(&ev.kind, Some(EventKind::State { state: JobState::Succeeded, .. }))
}

#[test]
fn forty_jobs_from_four_clients_all_complete_while_watched() {
    let r = run(40, 4);
    assert_eq!(r.submit.len(), 40);
    // Each job: queued, running, 1 progress per epoch, succeeded (at least 3).
    assert!(r.events >= 3 * 40, "{} events", r.events);
}

#[test]
#[ignore = "a load test of a few minutes at most; run it with --ignored --nocapture"]
fn load_500_jobs_from_20_clients() {
    let t = Instant::now();
    let r = run(500, 20);
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    println!("500 jobs, 20 clients, 20 watchers: {:.1} s, {} watch events", t.elapsed().as_secs_f64(), r.events);
    println!(
        "SubmitJob: p50 {:.2} ms, p99 {:.2} ms ({} calls)",
        ms(percentile(&r.submit, 0.5)),
        ms(percentile(&r.submit, 0.99)),
        r.submit.len()
    );
    println!(
        "GetJob:    p50 {:.2} ms, p99 {:.2} ms ({} calls)",
        ms(percentile(&r.get, 0.5)),
        ms(percentile(&r.get, 0.99)),
        r.get.len()
    );
    match r.peak_kib {
        Some(k) => println!("coordinator peak RSS (VmHWM): {:.1} MiB", k as f64 / 1024.0),
        None => println!("coordinator peak RSS: no /proc here"),
    }
}
