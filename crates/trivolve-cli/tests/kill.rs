//! The coordinator survives SIGKILL: the real `trivolve coordinator` process
//! is killed at seeded random moments while 20 jobs are being submitted,
//! restarted on the same data directory and port each time, and every job a
//! client got an id for is then present and finishes (SQLite WAL with
//! synchronous commits: a job is stored before `SubmitJob` answers).
//!
//! Where the kills land depends on the machine's speed; what is asserted does
//! not: only acknowledged jobs are checked, and each must exist and succeed.

use std::path::Path;
use std::process::Child;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use trivolve_cluster::{Client, JobState};
use trivolve_proto::v1;

const LIMIT: Duration = Duration::from_secs(120);

mod common;

use common::{bin, small_job, start_coordinator, start_worker, Children};

/// Starts the coordinator on `port` and waits for its URL line.
fn coordinator(data: &Path, port: u16) -> Child {
    let mut c = bin();
    c.args(["coordinator", "--listen", &format!("127.0.0.1:{port}"), "--data-dir"]).arg(data).args([
        "--heartbeat-interval",
        "0.2",
        "--heartbeat-timeout",
        "2",
        "--checkpoint-interval",
        "1",
    ]);
    let (child, url) = start_coordinator(c);
    assert_eq!(url, format!("http://127.0.0.1:{port}"));
    child
}

fn request(i: u64) -> v1::SubmitJobRequest {
    small_job(i, "mw", 6, &format!("kill-{i}"))
}

/// Connects, retrying while the coordinator restarts.
fn connect(url: &str) -> Client {
    let deadline = Instant::now() + LIMIT;
    loop {
        match Client::connect(url, None) {
            Ok(c) => return c,
            Err(e) => assert!(Instant::now() < deadline, "cannot reconnect: {e}"),
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn every_acknowledged_job_survives_sigkill_and_finishes() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let url = format!("http://127.0.0.1:{port}");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut children = Children(vec![coordinator(&data, port)]);
    children.0.push(start_worker(&url, "w", &[], dir.path()));

    // The submitter: 20 acknowledged jobs, retrying through every kill.
    let (done_tx, done_rx) = mpsc::channel();
    let submitter = {
        let url = url.clone();
        std::thread::spawn(move || {
            let mut acked = Vec::new();
            let mut attempts = 0u32;
            let mut client = connect(&url);
            let mut i = 0;
            while acked.len() < 20 {
                attempts += 1;
                assert!(attempts < 1000, "too many failed submissions");
                match client.submit_request(request(i)) {
                    Ok(id) => {
                        acked.push(id);
                        i += 1;
                    }
                    Err(_) => client = connect(&url),
                }
            }
            let _ = done_tx.send(());
            (acked, attempts)
        })
    };

    // The killer: SIGKILL after a seeded random delay, restart, repeat.
    let mut kills = 0;
    while done_rx.try_recv().is_err() && kills < 10 {
        std::thread::sleep(Duration::from_millis(rng.random_range(0..60)));
        let c = &mut children.0[0];
        c.kill().expect("SIGKILL the coordinator");
        c.wait().unwrap();
        kills += 1;
        children.0[0] = coordinator(&data, port);
    }
    let (acked, attempts) = submitter.join().expect("the submitter");
    assert_eq!(acked.len(), 20);
    eprintln!("{kills} kills during {attempts} submission attempts");
    assert!(kills > 0);

    // Every acknowledged job is there, and finishes.
    let mut client = connect(&url);
    let deadline = Instant::now() + LIMIT;
    for id in &acked {
        loop {
            let job = client.job(id).unwrap_or_else(|e| panic!("{id} is missing after the kills: {e}"));
            if job.state == JobState::Succeeded {
                assert_eq!(job.generation, 6, "{job:?}");
                break;
            }
            assert!(matches!(job.state, JobState::Queued | JobState::Running), "{id}: {job:?}");
            assert!(Instant::now() < deadline, "{id} did not finish: {job:?}");
            std::thread::sleep(Duration::from_millis(20));
        }
        let r = client.result(id).unwrap();
        assert!(r.complete);
    }
    // Ids are distinct: no job was acknowledged twice.
    let mut sorted = acked.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), 20);
}
