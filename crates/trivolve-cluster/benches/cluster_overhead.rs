//! The cluster's overhead against the local run, measured in the same
//! process: `trivolve_evolve::optimize` (what `trivolve optimize` runs) and a
//! job on a coordinator with one local worker using every core, on the same
//! points and spec, alternately, `--reps` times each. Reports the wall-time
//! ratio (medians), the bytes sent per epoch per island, and the epoch round
//! trip (coordinator sends an island's epoch -> receives its answer) split
//! into compute and everything else; checks that both runs found the same
//! triangulation bit for bit.
//!
//! `cargo bench -p trivolve-cluster --bench cluster_overhead -- [--points 2000] [--generations 100] [--reps 2]`

use std::time::{Duration, Instant};

use prost::Message;
use trivolve_cluster::JobState;
use trivolve_cluster::{Client, Coordinator, CoordinatorConfig, Worker, WorkerConfig};
use trivolve_criteria::Objective;
use trivolve_evolve::{optimize, ArchipelagoSpec, EvolveSpec, RunSpec, Termination};
use trivolve_geom::{generate, PointSet};
use trivolve_proto::v1;
use trivolve_proto::{job_spec_from_run_spec, points_to_proto};

fn arg(name: &str, default: u64) -> u64 {
    let args: Vec<String> = std::env::args().collect();
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// This process's CPU time (user + system), from /proc (Linux); 0 elsewhere.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which is in parentheses): utime is the 12th, stime the 13th.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(0.0);
    // Clock ticks are 100 per second on Linux.
    (tick(11) + tick(12)) / 100.0
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    // RUST_LOG=trivolve_cluster=debug shows every epoch sent and finished, with times.
    if std::env::var_os("RUST_LOG").is_some() {
        let _ = tracing_subscriber::fmt().with_env_filter(tracing_subscriber::EnvFilter::from_default_env()).try_init();
    }
    let n = arg("--points", 2000) as usize;
    let generations = arg("--generations", 100);
    let reps = arg("--reps", 2).max(1);
    let points = PointSet::new(generate::uniform(n, 1)).expect("points").points;
    let spec = RunSpec {
        objective: Objective::parse("0.33*mw + 0.33*mimas + 0.33*mamis").expect("objective"),
        evolve: EvolveSpec::default(),
        archipelago: ArchipelagoSpec::default(),
        termination: Termination::generations(generations),
        seed: 1,
        vertex_order: trivolve_evolve::VertexOrder::Input,
    };
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
    println!(
        "cluster overhead: N = {n}, {} islands x {} members, {generations} generations, migration every {} \
         (ring, {} migrants), {threads} cores",
        spec.archipelago.islands,
        spec.evolve.population,
        spec.archipelago.migration_interval,
        spec.archipelago.migrants
    );
    let dir = tempfile::tempdir().expect("tempdir");
    let mut cfg = CoordinatorConfig::new("127.0.0.1:0".parse().expect("addr"), dir.path());
    cfg.checkpoint_interval = 5;
    let coordinator = Coordinator::start(cfg).expect("coordinator");
    let mut wc = WorkerConfig::new(coordinator.url());
    wc.threads = threads;
    let worker = Worker::start(wc).expect("worker");
    while coordinator.snapshot().workers.is_empty() {
        std::thread::sleep(Duration::from_millis(10));
    }
    let mut client = Client::connect(&coordinator.url(), None).expect("client");
    let request = v1::SubmitJobRequest {
        points: Some(points_to_proto(points.points())),
        spec: Some(job_spec_from_run_spec(&spec)),
        merge_duplicates: false,
        name: "bench".into(),
        geometry: None,
    };
    let (mut local_s, mut cluster_s) = (Vec::new(), Vec::new());
    let (mut local_cpu, mut cluster_cpu) = (Vec::new(), Vec::new());
    for rep in 0..reps {
        let (t, cpu) = (Instant::now(), cpu_seconds());
        let (local, _) = optimize(&points, &spec, |_| {});
        local_s.push(t.elapsed().as_secs_f64());
        local_cpu.push(cpu_seconds() - cpu);

        let (t, cpu) = (Instant::now(), cpu_seconds());
        let id = client.submit_request(request.clone()).expect("submit");
        let job = client.wait(&id).expect("wait");
        let result = client.result(&id).expect("result");
        cluster_s.push(t.elapsed().as_secs_f64());
        cluster_cpu.push(cpu_seconds() - cpu);
        assert_eq!(job.state, JobState::Succeeded);
        let best = &local.best;
        assert_eq!(result.cost.to_bits(), best.cost.to_bits(), "same cost");
        assert_eq!(result.mesh.triangles(), best.tri.triangles(), "same mesh");
        println!(
            "  rep {rep}: local {:.3} s, cluster {:.3} s (same best: cost {})",
            local_s[rep as usize], cluster_s[rep as usize], result.cost
        );
    }
    let (l, c) = (median(local_s), median(cluster_s));
    let (lc, cc) = (median(local_cpu), median(cluster_cpu));
    let t = coordinator.snapshot().timings;
    let epochs = t.epochs.max(1);
    let load = v1::LoadJob {
        job_id: "job-1".into(),
        points: Some(points_to_proto(points.points())),
        spec: Some(job_spec_from_run_spec(&spec)),
        initial: Vec::new(),
        geometry: None,
    };
    println!(
        "wall time (median of {reps}): local {l:.3} s, cluster {c:.3} s, ratio {:.3} (overhead {:+.1} %)",
        c / l,
        (c / l - 1.0) * 100.0
    );
    println!(
        "CPU time (median, this process: coordinator + worker + client): local {lc:.2} s, cluster {cc:.2} s, ratio {:.3}",
        cc / lc.max(1e-9)
    );
    println!(
        "bytes per island epoch (mean): {} to the worker (RunEpoch: {} immigrants), {} back (EpochDone: {} elites, \
         statistics, best when improved: {}; checkpoints every 5th epoch: {}), {} in all; points and spec once per job \
         per worker: {} bytes",
        t.bytes_to_workers / epochs,
        spec.archipelago.migrants,
        t.bytes_from_workers / epochs,
        spec.archipelago.migrants,
        (t.bytes_from_workers - t.checkpoint_bytes) / epochs,
        t.checkpoint_bytes / epochs,
        (t.bytes_to_workers + t.bytes_from_workers) / epochs,
        load.encoded_len()
    );
    let per = |d: Duration| d.as_secs_f64() * 1e3 / epochs as f64;
    println!(
        "island epochs: {} of {:.1} ms compute each (mean); sent -> answered {:.1} ms (includes waiting for one of the \
         worker's {threads} threads: {} islands share them)",
        t.epochs,
        per(t.compute),
        per(t.round_trip),
        spec.archipelago.islands
    );
    println!(
        "coordinator turnaround at the epoch barrier (last answer in -> next epoch out): {:.2} ms mean, {:.2} ms at most, \
         over {} boundaries",
        t.turnaround.as_secs_f64() * 1e3 / t.boundaries.max(1) as f64,
        t.max_turnaround.as_secs_f64() * 1e3,
        t.boundaries
    );
    println!(
        "store: {} epoch commits, {:.2} ms each (one SQLite transaction, synchronous=FULL; overlapped with the next epoch)",
        t.commits,
        t.commit_time.as_secs_f64() * 1e3 / t.commits.max(1) as f64
    );
    // An epoch with next to nothing to compute: the latency of the loop itself
    // (send, evolve one generation of 2 members of 20 points, answer, commit).
    let tiny = PointSet::new(generate::uniform(20, 2)).expect("points").points;
    let tiny_spec = RunSpec {
        evolve: EvolveSpec { population: 2, elitism: 0, ..EvolveSpec::default() },
        archipelago: ArchipelagoSpec { islands: 1, migration_interval: 1, migrants: 0, ..ArchipelagoSpec::default() },
        termination: Termination::generations(200),
        ..spec.clone()
    };
    let tiny_req = v1::SubmitJobRequest {
        points: Some(points_to_proto(tiny.points())),
        spec: Some(job_spec_from_run_spec(&tiny_spec)),
        merge_duplicates: false,
        name: "latency".into(),
        geometry: None,
    };
    let t0 = Instant::now();
    let id = client.submit_request(tiny_req).expect("submit");
    let job = client.wait(&id).expect("wait");
    let t = t0.elapsed();
    let local = optimize(&tiny, &tiny_spec, |_| {}).0;
    assert_eq!(job.best_cost.map(f64::to_bits), Some(local.best.cost.to_bits()));
    println!(
        "empty-epoch round trip: {:.2} ms per epoch ({} epochs of one island, submit to end: dispatch, evolve, answer, commit)",
        t.as_secs_f64() * 1e3 / job.epoch.max(1) as f64,
        job.epoch
    );
    drop(worker);
    coordinator.shutdown();
}
