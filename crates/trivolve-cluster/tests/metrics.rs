//! The metrics endpoints as Prometheus sees them: a coordinator and a worker
//! in the test process, each serving `--metrics` on an ephemeral 127.0.0.1
//! port, scraped over HTTP after a small job and parsed as text.

use std::collections::HashMap;
use std::thread::sleep;
use std::time::{Duration, Instant};

use trivolve_cluster::metrics::{check_http, HttpCheckError};
use trivolve_cluster::{Client, Coordinator, CoordinatorConfig, JobState, Worker, WorkerConfig};
use trivolve_criteria::Objective;
use trivolve_evolve::{ArchipelagoSpec, EvolveSpec, RunSpec, Termination, Topology};
use trivolve_geom::{generate, PointSet};
use trivolve_proto::v1;
use trivolve_proto::{job_spec_from_run_spec, points_to_proto};

const TIMEOUT: Duration = Duration::from_secs(10);

/// A scrape: the declared `# TYPE`s and every sample by `name{labels}`.
struct Scrape {
    types: HashMap<String, String>,
    samples: HashMap<String, f64>,
}

impl Scrape {
    fn parse(text: &str) -> Scrape {
        let mut types = HashMap::new();
        let mut samples = HashMap::new();
        for line in text.lines() {
            if let Some(rest) = line.strip_prefix("# TYPE ") {
                let (name, kind) = rest.split_once(' ').expect("# TYPE name kind");
                types.insert(name.to_string(), kind.to_string());
            } else if !line.starts_with('#') && !line.is_empty() {
                let (key, value) = line.rsplit_once(' ').expect("a sample is `name value`");
                let value: f64 = value.parse().unwrap_or_else(|_| panic!("a number in {line:?}"));
                assert!(samples.insert(key.to_string(), value).is_none(), "{key} appears twice");
            }
        }
        Scrape { types, samples }
    }

    fn get(&self, key: &str) -> f64 {
        *self.samples.get(key).unwrap_or_else(|| panic!("no sample {key}"))
    }

    fn kind(&self, family: &str) -> &str {
        self.types.get(family).unwrap_or_else(|| panic!("no family {family}"))
    }
}

fn scrape(addr: std::net::SocketAddr) -> Scrape {
    Scrape::parse(&check_http(&format!("http://{addr}/metrics"), TIMEOUT).unwrap())
}

fn spec() -> RunSpec {
    RunSpec {
        objective: Objective::parse("mw").unwrap(),
        evolve: EvolveSpec { population: 8, ..EvolveSpec::default() },
        archipelago: ArchipelagoSpec { islands: 3, migration_interval: 3, migrants: 1, topology: Topology::Ring },
        termination: Termination::generations(12),
        seed: 4,
        vertex_order: trivolve_evolve::VertexOrder::Input,
    }
}

#[test]
fn metrics_count_a_finished_job_and_its_epochs() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = CoordinatorConfig::new("127.0.0.1:0".parse().unwrap(), dir.path());
    cfg.metrics = Some("127.0.0.1:0".parse().unwrap());
    cfg.heartbeat_interval = Duration::from_millis(200);
    let coordinator = Coordinator::start(cfg).unwrap();
    let cm = coordinator.metrics_addr().expect("the coordinator serves metrics");
    let mut wcfg = WorkerConfig::new(coordinator.url());
    wcfg.threads = 1;
    wcfg.name = "metered".into();
    wcfg.metrics = Some("127.0.0.1:0".parse().unwrap());
    let worker = Worker::start(wcfg).unwrap();
    let wm = worker.metrics_addr().expect("the worker serves metrics");

    let points = PointSet::new(generate::uniform(40, 1)).unwrap().points;
    let mut client = Client::connect(&coordinator.url(), None).unwrap();
    let id = client
        .submit_request(v1::SubmitJobRequest {
            points: Some(points_to_proto(points.points())),
            spec: Some(job_spec_from_run_spec(&spec())),
            merge_duplicates: false,
            name: "metrics".into(),
            geometry: None,
        })
        .unwrap();
    let job = client.wait(&id).unwrap();
    assert_eq!(job.state, JobState::Succeeded);

    let c = scrape(cm);
    assert_eq!(c.kind("trivolve_coordinator_jobs"), "gauge");
    assert_eq!(c.get(r#"trivolve_coordinator_jobs{state="succeeded"}"#), 1.0);
    assert_eq!(c.get(r#"trivolve_coordinator_jobs{state="running"}"#), 0.0);
    assert_eq!(c.get(r#"trivolve_coordinator_jobs{state="queued"}"#), 0.0);
    assert_eq!(c.get("trivolve_coordinator_workers_connected"), 1.0);
    assert_eq!(c.get("trivolve_coordinator_islands_running"), 0.0, "the job is over");
    // 12 generations in epochs of 3 on 3 islands.
    assert_eq!(c.kind("trivolve_coordinator_job_epochs_total"), "counter");
    assert_eq!(c.get("trivolve_coordinator_job_epochs_total"), 4.0);
    assert_eq!(c.get("trivolve_coordinator_island_epochs_total"), 12.0);
    assert_eq!(c.kind("trivolve_coordinator_island_epoch_seconds"), "histogram");
    assert_eq!(c.get("trivolve_coordinator_island_epoch_seconds_count"), 12.0);
    assert_eq!(c.get(r#"trivolve_coordinator_island_epoch_seconds_bucket{le="+Inf"}"#), 12.0);
    // A ring of 3 islands, 1 migrant each, at the 3 boundaries before the last.
    assert_eq!(c.get("trivolve_coordinator_migrants_total"), 9.0);
    assert!(c.get("trivolve_coordinator_sent_bytes_total") > 0.0);
    assert!(c.get("trivolve_coordinator_received_bytes_total") > 0.0);
    assert_eq!(c.get("trivolve_coordinator_workers_lost_total"), 0.0);

    let w = scrape(wm);
    assert_eq!(w.get("trivolve_worker_connected"), 1.0);
    assert_eq!(w.get("trivolve_worker_threads"), 1.0);
    assert_eq!(w.get("trivolve_worker_island_epochs_total"), 12.0, "every epoch the coordinator counted");
    assert_eq!(w.get("trivolve_worker_epoch_compute_seconds_count"), 12.0);
    assert_eq!(w.get("trivolve_worker_sessions_total"), 1.0);
    assert!(w.get("trivolve_worker_sent_bytes_total") > 0.0);
    assert_eq!(w.kind("trivolve_worker_restores_total"), "counter");

    assert_eq!(check_http(&format!("http://{wm}/healthz"), TIMEOUT).unwrap(), "ok\n");
    assert_eq!(check_http(&format!("http://{wm}/readyz"), TIMEOUT).unwrap(), "ready\n");
    assert_eq!(check_http(&format!("http://{cm}/readyz"), TIMEOUT).unwrap(), "ready\n");
    let missing = check_http(&format!("http://{cm}/nothing"), TIMEOUT).unwrap_err();
    assert!(matches!(missing, HttpCheckError::Status { status: http::StatusCode::NOT_FOUND, .. }), "{missing}");
    assert!(missing.to_string().contains("404"), "{missing}");

    // Without its coordinator the worker is alive but not ready.
    coordinator.shutdown();
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        match check_http(&format!("http://{wm}/readyz"), TIMEOUT) {
            Err(HttpCheckError::Status { status: http::StatusCode::SERVICE_UNAVAILABLE, .. }) => break,
            r => assert!(Instant::now() < deadline, "still ready: {r:?}"),
        }
        sleep(Duration::from_millis(20));
    }
    assert!(check_http(&format!("http://{wm}/healthz"), TIMEOUT).is_ok());
    assert_eq!(scrape(wm).get("trivolve_worker_connected"), 0.0);
}
