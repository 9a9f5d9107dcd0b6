//! A real coordinator and real workers on 127.0.0.1 (ephemeral ports) in the
//! test process. Every wait is bounded; assertions never depend on timing:
//! faults fire at chosen epochs, and a [`Gate`] holds a worker at an epoch
//! until the test lets it go.

use std::path::Path;
use std::thread::sleep;
use std::time::{Duration, Instant};

use trivolve_baselines::{island_members, SeedList};
use trivolve_cluster::auth::{parse_token_file, Token};
use trivolve_cluster::job::{EventKind, IslandMove, JobPage, Progress};
use trivolve_cluster::SeedsFault;
use trivolve_cluster::{
    Client, ClientError, Coordinator, CoordinatorConfig, Dial, Fault, Gate, JobClock, Worker, WorkerConfig,
};
use trivolve_cluster::{JobEvent, JobResult, JobState, JobView, Stop};
use trivolve_criteria::Objective;
use trivolve_evolve::{
    optimize, ArchipelagoSpec, EvolveSpec, LocalRun, OwnedRegion, Region, RunResult, RunSpec, StopFlag, StopReason,
    Termination, Topology, VertexOrder,
};
use trivolve_geom::{generate, DomainSpec, PointSet};
use trivolve_proto::v1;
use trivolve_proto::{job_spec_from_run_spec, points_to_proto};

mod common;
use common::{example_domain, example_terrain};

const LIMIT: Duration = Duration::from_secs(120);

fn points(n: usize, seed: u64) -> PointSet {
    PointSet::new(generate::uniform(n, seed)).unwrap().points
}

fn spec(islands: usize, generations: u64, interval: u64, seed: u64) -> RunSpec {
    RunSpec {
        objective: Objective::parse("0.6*mw + 0.4*mamis; normalize=reference").unwrap(),
        evolve: EvolveSpec { population: 10, ..EvolveSpec::default() },
        archipelago: ArchipelagoSpec { islands, migration_interval: interval, migrants: 2, topology: Topology::Ring },
        termination: Termination::generations(generations),
        seed,
        vertex_order: VertexOrder::Input,
    }
}

fn config(dir: &Path) -> CoordinatorConfig {
    let mut c = CoordinatorConfig::new("127.0.0.1:0".parse().unwrap(), dir);
    c.heartbeat_interval = Duration::from_millis(200);
    c.checkpoint_interval = 2;
    c
}

fn worker(url: &str, name: &str, fault: Option<Fault>) -> Worker {
    let mut c = WorkerConfig::new(url);
    c.threads = 1;
    c.name = name.into();
    c.reconnect_min = Duration::from_millis(20);
    c.reconnect_max = Duration::from_millis(200);
    c.fault = fault;
    Worker::start(c).unwrap()
}

fn request(points: &PointSet, spec: &RunSpec) -> v1::SubmitJobRequest {
    v1::SubmitJobRequest {
        points: Some(points_to_proto(points.points())),
        spec: Some(job_spec_from_run_spec(spec)),
        merge_duplicates: false,
        name: "test".into(),
        geometry: None,
    }
}

fn submit(client: &mut Client, points: &PointSet, spec: &RunSpec) -> String {
    client.submit_request(request(points, spec)).unwrap()
}

fn terminal(state: JobState) -> bool {
    state.is_terminal()
}

/// The coordinator's message of a refused call (panics on any other error).
fn message(e: &ClientError) -> &str {
    match e {
        ClientError::Status { message, .. } => message,
        other => panic!("not the coordinator's answer: {other:?}"),
    }
}

/// The result's mesh is a valid triangulation of exactly `points`.
fn assert_mesh_of(r: &JobResult, points: &PointSet) {
    r.mesh.validate().expect("a valid mesh");
    assert_eq!(r.mesh.points().points(), points.points(), "of the job's points");
}

/// Polls until `cond` holds (panics after `LIMIT`).
fn eventually(what: &str, mut cond: impl FnMut() -> bool) {
    let deadline = Instant::now() + LIMIT;
    while !cond() {
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        sleep(Duration::from_millis(20));
    }
}

fn wait_done(client: &mut Client, id: &str) -> JobView {
    let mut job = None;
    eventually(&format!("{id} to finish"), || {
        let j = client.job(id).unwrap();
        let done = terminal(j.state);
        job = Some(j);
        done
    });
    job.unwrap()
}

/// Waits until every worker is attached (so islands spread over all of them).
fn wait_workers(c: &Coordinator, n: usize) {
    eventually(&format!("{n} workers"), || c.snapshot().workers.len() == n);
}

/// The job's result equals `trivolve optimize`'s, bit for bit.
fn assert_same_as_local(client: &mut Client, id: &str, points: &PointSet, spec: &RunSpec) {
    let (local, _) = optimize(points, spec, |_| {});
    assert_same_as(client, id, &local);
}

/// The job's result equals the local run's `local`, bit for bit.
fn assert_same_as(client: &mut Client, id: &str, local: &RunResult) {
    let job = wait_done(client, id);
    assert_eq!(job.state, JobState::Succeeded, "{job:?}");
    let r = client.result(id).unwrap();
    assert!(r.complete);
    assert_eq!(r.cost.to_bits(), local.best.cost.to_bits(), "cost {} vs local {}", r.cost, local.best.cost);
    assert_eq!(r.mesh.triangles(), local.best.tri.triangles());
    assert_eq!(r.island as usize, local.best_island);
    assert_eq!(r.generation, local.generations);
    assert_eq!(r.stop, Some(Stop::Run(local.stop)));
    assert_eq!(job.generation, local.generations);
    // The stored statistics are the local run's, so `result --plot` draws its curves.
    let with = client.result_with(id, true).unwrap();
    assert!(r.islands.is_empty(), "statistics only when asked");
    assert_eq!(with.islands, local.stats);
}

#[test]
fn cluster_result_equals_local_run_with_three_workers() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let ws: Vec<Worker> = (0..3).map(|i| worker(&c.url(), &format!("w{i}"), None)).collect();
    wait_workers(&c, 3);
    let (pts, s) = (points(60, 1), spec(4, 24, 3, 11));
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &pts, &s);
    assert_same_as_local(&mut client, &id, &pts, &s);
    assert!(ws.iter().all(|w| w.epochs_run() > 0), "every worker ran islands");
    assert_eq!(ws.iter().map(Worker::epochs_run).sum::<u64>(), 4 * 8);
    // The stored events: queued, running, one progress per epoch, succeeded.
    let mut events = Vec::new();
    client
        .watch(&id, 0, |e| {
            events.push(e.clone());
            true
        })
        .unwrap();
    assert_eq!(events.iter().map(|e| e.sequence).collect::<Vec<_>>(), (1..=11).collect::<Vec<_>>());
    let progress: Vec<&Progress> = events
        .iter()
        .filter_map(|e| match &e.kind {
            Some(EventKind::Progress(p)) => Some(p),
            _ => None,
        })
        .collect();
    assert_eq!(progress.len(), 8);
    assert_eq!(progress.last().unwrap().generation, 24);
    assert_eq!(progress.last().unwrap().best_criteria.len(), 16);
    assert_eq!(progress[0].islands.len(), 4);
    assert!(progress.windows(2).all(|w| w[1].best_cost <= w[0].best_cost));
    match &events.last().unwrap().kind {
        Some(EventKind::State { state, .. }) => assert_eq!(*state, JobState::Succeeded),
        other => panic!("last event {other:?}"),
    }
    // Watching from the middle gives the rest.
    let mut rest = 0;
    client
        .watch(&id, 9, |_| {
            rest += 1;
            true
        })
        .unwrap();
    assert_eq!(rest, 2);
    let listed = client.list(10, "", None).unwrap();
    assert_eq!(listed.jobs.len(), 1);
    assert_eq!(listed.jobs[0].id, id);
    // Workers forget a finished job.
    eventually("workers to drop the job", || ws.iter().all(|w| w.islands_held() == 0 && w.jobs_held() == 0));
}

/// A job on `mw` with seeded members (`--initial LIST`), as `trivolve submit` sends it.
fn seeded_job(points: &PointSet, s: &RunSpec, list: &str) -> (RunSpec, SeedList, v1::SubmitJobRequest) {
    let mut s = RunSpec { objective: Objective::parse("mw").unwrap(), ..s.clone() };
    let list = SeedList::parse(list, &s.objective).unwrap();
    s.evolve.seed_delaunay = list.contains(trivolve_baselines::Seed::Delaunay);
    let mut req = request(points, &s);
    req.spec = Some(trivolve_proto::job_spec_from_run_and_initial(&s, &list));
    (s, list, req)
}

/// `trivolve optimize --initial LIST`'s run: every island starts with the same members.
fn local_seeded(points: &PointSet, s: &RunSpec, list: &SeedList) -> RunResult {
    let members: Vec<_> = island_members(points, list).unwrap().into_iter().map(|(_, t)| t).collect();
    let stop = StopFlag::new();
    LocalRun::fresh(points, s, vec![members; s.archipelago.islands], &stop).run(&stop, |_, _| {}).0
}

#[test]
fn cluster_result_equals_local_run_with_greedy_and_mwt_members_after_worker_loss() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.checkpoint_interval = 100; // the lost islands restart fresh elsewhere: their members travel again
    let c = Coordinator::start(cfg).unwrap();
    let a = worker(&c.url(), "a", None);
    let b = worker(&c.url(), "b", Some(Fault::DieBeforeReporting { epoch: 2 }));
    wait_workers(&c, 2);
    let pts = points(50, 8);
    let (s, list, req) = seeded_job(&pts, &spec(3, 12, 3, 4), "delaunay,greedy,mwt");
    let local = local_seeded(&pts, &s, &list);
    assert_eq!(island_members(&pts, &list).unwrap().len(), 2, "greedy and the certified MWT are built");
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = client.submit_request(req).unwrap();
    assert_same_as(&mut client, &id, &local);
    assert!(b.is_dead());
    assert!(a.replays() >= 2, "{} replays", a.replays());
    let job = client.job(&id).unwrap();
    let listed: SeedList = job.spec.unwrap().initial;
    assert_eq!(listed, list, "the job's spec lists its members: {listed:?}");
}

#[test]
fn a_restarted_coordinator_starts_seeded_islands_from_the_stored_members() {
    let dir = tempfile::tempdir().unwrap();
    let seeded_config = || {
        let mut cfg = config(dir.path());
        cfg.checkpoint_interval = 100; // no checkpoint: after the restart every island starts fresh
        cfg
    };
    let first = Coordinator::start(seeded_config()).unwrap();
    let (addr, url) = (first.addr(), first.url());
    let gate = Gate::new();
    let held = worker(&url, "held", Some(Fault::Hold { epoch: 2, gate: gate.clone() }));
    wait_workers(&first, 1);
    let pts = points(45, 9);
    let (s, list, req) = seeded_job(&pts, &spec(2, 12, 3, 7), "greedy,mwt");
    let mut client = Client::connect(&url, None).unwrap();
    let id = client.submit_request(req).unwrap();
    assert!(gate.wait_held(LIMIT), "epoch 2 reached");
    eventually("epoch 1 to be committed", || client.job(&id).unwrap().epoch == 2);
    drop(client);
    first.shutdown();
    // Same address, same store: the islands start with the stored members and replay epochs 0 and 1.
    let mut second = None;
    eventually("the address to be free again", || {
        let mut cfg = seeded_config();
        cfg.listen = addr;
        second = Coordinator::start(cfg).ok();
        second.is_some()
    });
    let second = second.unwrap();
    gate.open();
    let mut client = Client::connect(&second.url(), None).unwrap();
    assert_same_as(&mut client, &id, &local_seeded(&pts, &s, &list));
    assert!(held.replays() >= 2, "{} replays", held.replays());
}

#[test]
fn building_seeds_holds_up_only_its_job_and_a_failed_build_fails_that_job_alone() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    let gate = Gate::new();
    cfg.seeds_fault = Some(SeedsFault::Hold(gate.clone()));
    let c = Coordinator::start(cfg).unwrap();
    let _w = worker(&c.url(), "w", None);
    wait_workers(&c, 1);
    let pts = points(40, 6);
    let (s, list, req) = seeded_job(&pts, &spec(2, 6, 3, 2), "delaunay,greedy");
    let mut client = Client::connect(&c.url(), None).unwrap();
    let seeded = client.submit_request(req).unwrap();
    assert!(gate.wait_held(LIMIT), "the members are being built");
    // Meanwhile the engine runs another job to its end.
    let plain = spec(2, 6, 3, 3);
    let other = submit(&mut client, &pts, &plain);
    assert_same_as_local(&mut client, &other, &pts, &plain);
    assert_eq!(client.job(&seeded).unwrap().state, JobState::Queued);
    gate.open();
    assert_same_as(&mut client, &seeded, &local_seeded(&pts, &s, &list));
    drop(c);

    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.seeds_fault = Some(SeedsFault::Panic);
    let c = Coordinator::start(cfg).unwrap();
    let _w = worker(&c.url(), "w", None);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let (_, _, req) = seeded_job(&pts, &spec(2, 6, 3, 2), "mwt");
    let id = client.submit_request(req).unwrap();
    let failed = wait_done(&mut client, &id);
    assert_eq!(failed.state, JobState::Failed);
    assert!(failed.error.starts_with("initial members: building them panicked"), "{}", failed.error);
    // The coordinator goes on.
    let id = submit(&mut client, &pts, &plain);
    assert_same_as_local(&mut client, &id, &pts, &plain);
}

#[test]
fn cluster_result_equals_local_run_after_worker_loss_mid_epoch() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.checkpoint_interval = 100; // no checkpoint: the lost islands restart fresh and replay everything
    let c = Coordinator::start(cfg).unwrap();
    let a = worker(&c.url(), "a", None);
    let b = worker(&c.url(), "b", Some(Fault::DieBeforeReporting { epoch: 3 }));
    let d = worker(&c.url(), "d", None);
    wait_workers(&c, 3);
    let (pts, s) = (points(50, 2), spec(4, 21, 3, 5));
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &pts, &s);
    assert_same_as_local(&mut client, &id, &pts, &s);
    assert!(b.is_dead(), "the faulty worker died");
    assert_eq!(c.snapshot().workers.len(), 2);
    // Its islands started afresh elsewhere and replayed epochs 0, 1, 2.
    assert_eq!(a.restores() + d.restores(), 0);
    assert!(a.replays() + d.replays() >= 3, "{} replays", a.replays() + d.replays());
}

#[test]
fn cluster_result_equals_local_run_after_losing_a_worker_holding_a_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap(); // checkpoints after epochs 2, 4, ...
    let a = worker(&c.url(), "a", None);
    let b = worker(&c.url(), "b", Some(Fault::DieBeforeReporting { epoch: 5 }));
    wait_workers(&c, 2);
    // Full topology: every island's immigrants come from all the others.
    let mut s = spec(3, 27, 3, 9);
    s.archipelago.topology = Topology::Full;
    let pts = points(45, 3);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &pts, &s);
    assert_same_as_local(&mut client, &id, &pts, &s);
    assert!(b.is_dead());
    // Restored from the checkpoint taken after epoch 3 (4 epochs done), epoch 4 replayed.
    assert!(a.restores() >= 1);
    assert!(a.replays() >= 1);
}

#[test]
fn cluster_result_equals_local_run_after_a_worker_stops_its_heartbeats() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.heartbeat_timeout = Duration::from_secs(1);
    let c = Coordinator::start(cfg).unwrap();
    let _a = worker(&c.url(), "a", None);
    let b = worker(&c.url(), "b", Some(Fault::GoSilent { epoch: 3 }));
    wait_workers(&c, 2);
    let (pts, s) = (points(40, 13), spec(2, 18, 3, 6));
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &pts, &s);
    assert_same_as_local(&mut client, &id, &pts, &s);
    eventually("the silent worker to be dropped and dial again", || b.sessions() >= 2);
}

#[test]
fn cluster_result_equals_local_run_after_a_stalled_epoch_overruns_its_deadline() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.epoch_deadline = Duration::from_secs(2);
    let c = Coordinator::start(cfg).unwrap();
    let _a = worker(&c.url(), "a", None);
    let b = worker(&c.url(), "b", Some(Fault::StallOnce { epoch: 2 }));
    wait_workers(&c, 2);
    let (pts, s) = (points(40, 4), spec(2, 15, 3, 3));
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &pts, &s);
    assert_same_as_local(&mut client, &id, &pts, &s);
    assert!(!b.is_dead());
    eventually("the stalled worker to be dropped and dial again", || b.sessions() >= 2);
}

#[test]
fn cluster_resumes_a_job_after_the_coordinator_is_killed_mid_epoch() {
    let dir = tempfile::tempdir().unwrap();
    let first = Coordinator::start(config(dir.path())).unwrap();
    let addr = first.addr();
    let url = first.url();
    let gate = Gate::new();
    let held = worker(&url, "held", Some(Fault::Hold { epoch: 5, gate: gate.clone() }));
    let other = worker(&url, "other", None);
    wait_workers(&first, 2);
    let (pts, s) = (points(50, 5), spec(3, 30, 3, 21));
    let mut client = Client::connect(&url, None).unwrap();
    let id = submit(&mut client, &pts, &s);
    assert!(gate.wait_held(LIMIT), "a worker reached epoch 5");
    // The coordinator commits epoch 4 while epoch 5 runs; epoch 5 cannot end.
    eventually("epoch 4 to be committed", || client.job(&id).unwrap().epoch == 5);
    let before = client.job(&id).unwrap();
    assert_eq!(before.state, JobState::Running);
    // Best so far while running.
    let partial = client.result(&id).unwrap();
    assert!(!partial.complete);
    let pset = points(50, 5);
    assert_mesh_of(&partial, &pset);
    drop(client);
    first.shutdown(); // abrupt: epoch 5 is lost
                      // A new coordinator on the same data directory and address.
    let mut second = None;
    eventually("the address to be free again", || {
        let mut cfg = config(dir.path());
        cfg.listen = addr;
        second = Coordinator::start(cfg).ok();
        second.is_some()
    });
    let second = second.unwrap();
    gate.open();
    let mut client = Client::connect(&second.url(), None).unwrap();
    assert_same_as_local(&mut client, &id, &pts, &s);
    eventually("both workers to reconnect", || held.sessions() >= 2 && other.sessions() >= 2);
    // Every island came back from its checkpoint after epoch 3 and replayed
    // epoch 4 (and an island that later moves to the worker that reconnected
    // second is restored once more).
    assert!(held.restores() + other.restores() >= 3);
    assert!(held.replays() + other.replays() >= 3);
}

#[test]
fn worker_joining_mid_run_takes_islands() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let gate = Gate::new();
    let _first = worker(&c.url(), "first", Some(Fault::Hold { epoch: 2, gate: gate.clone() }));
    wait_workers(&c, 1);
    let (pts, s) = (points(40, 6), spec(4, 36, 3, 2));
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &pts, &s);
    assert!(gate.wait_held(LIMIT));
    let late = worker(&c.url(), "late", None);
    wait_workers(&c, 2);
    assert_eq!(late.epochs_run(), 0);
    gate.open();
    assert_same_as_local(&mut client, &id, &pts, &s);
    assert!(late.epochs_run() > 0, "the late worker took islands");
}

#[test]
fn cancel_during_a_long_epoch_stops_it_and_frees_the_worker_for_the_next_job() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    // Island 0's epoch 2 stops after one generation until the gate opens,
    // which it never does: only the cancel can end that epoch. Island 1's
    // epoch 2 waits for the worker's one thread meanwhile.
    let gate = Gate::new();
    let w = worker(&c.url(), "w", Some(Fault::HoldMidEpoch { epoch: 2, gate: gate.clone() }));
    wait_workers(&c, 1);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &points(40, 7), &spec(2, 300, 3, 1));
    assert!(gate.wait_held(LIMIT));
    eventually("the held epoch and the waiting one", || w.busy() == 2);
    assert_eq!(w.islands_held(), 1, "the waiting island is in memory");
    let job = client.cancel(&id).unwrap();
    assert_eq!(job.state, JobState::Cancelled);
    eventually("the worker to stop the job's epochs and forget it", || {
        w.busy() == 0 && w.islands_held() == 0 && w.jobs_held() == 0
    });
    assert!(!gate.is_open(), "the held epoch never completed");
    assert_eq!(w.epochs_run(), 4, "epochs 0 and 1 of both islands; nothing after the cancel");
    let after = client.job(&id).unwrap();
    assert_eq!(after.state, JobState::Cancelled);
    assert!(after.epoch < 100, "the job stopped");
    // Cancelling again changes nothing; the best so far stays readable.
    assert_eq!(client.cancel(&id).unwrap().state, JobState::Cancelled);
    assert!(!client.result(&id).unwrap().complete);
    // The worker is free for the next job.
    let (pts, s) = (points(30, 8), spec(2, 6, 3, 1));
    let next = submit(&mut client, &pts, &s);
    assert_same_as_local(&mut client, &next, &pts, &s);
    assert!(c.snapshot().running_jobs.is_empty());
    assert!(!gate.is_open());
}

#[test]
fn a_jobs_time_limit_stops_its_running_epoch_and_keeps_the_best_so_far() {
    let dir = tempfile::tempdir().unwrap();
    // The job's running time stands still until the test moves it: epoch 0
    // ends within the limit however slow the machine is.
    let clock = JobClock::new();
    let mut cfg = config(dir.path());
    cfg.job_clock = Some(clock.clone());
    let c = Coordinator::start(cfg).unwrap();
    let gate = Gate::new();
    let w = worker(&c.url(), "w", Some(Fault::HoldMidEpoch { epoch: 1, gate: gate.clone() }));
    wait_workers(&c, 1);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let mut s = spec(2, 300, 3, 1);
    s.termination.time_limit = Some(Duration::from_millis(300));
    let pts = points(30, 15);
    let id = submit(&mut client, &pts, &s);
    assert!(gate.wait_held(LIMIT));
    assert_eq!(client.job(&id).unwrap().state, JobState::Running, "within its time limit");
    // Epoch 1 never ends by itself: only the time limit can end the job.
    clock.advance(Duration::from_secs(1));
    let job = wait_done(&mut client, &id);
    assert_eq!(job.state, JobState::Succeeded, "{job:?}");
    assert_eq!(job.stop, Some(Stop::Run(StopReason::TimeLimit)));
    assert_eq!(job.generation, 3, "the best of epoch 0");
    let r = client.result(&id).unwrap();
    assert!(r.complete);
    assert_eq!(r.stop, Some(Stop::Run(StopReason::TimeLimit)));
    assert_eq!(Some(r.cost.to_bits()), job.best_cost.map(f64::to_bits));
    assert_mesh_of(&r, &pts);
    eventually("the worker to stop the held epoch", || w.busy() == 0 && w.islands_held() == 0 && w.jobs_held() == 0);
    assert!(!gate.is_open());
}

#[test]
fn fifty_concurrent_small_jobs_all_finish_with_the_local_results() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let _ws: Vec<Worker> = (0..3).map(|i| worker(&c.url(), &format!("w{i}"), None)).collect();
    wait_workers(&c, 3);
    let url = c.url();
    let clients: Vec<_> = (0..50u64)
        .map(|k| {
            let url = url.clone();
            std::thread::spawn(move || {
                let mut client = Client::connect(&url, None).unwrap();
                let (pts, s) = (points(30, 100 + k), spec(1 + (k % 3) as usize, 6, 2, k));
                let id = submit(&mut client, &pts, &s);
                (id, pts, s)
            })
        })
        .collect();
    let jobs: Vec<_> = clients.into_iter().map(|h| h.join().unwrap()).collect();
    let mut client = Client::connect(&url, None).unwrap();
    for (id, pts, s) in &jobs {
        assert_same_as_local(&mut client, id, pts, s);
        let r = client.result(id).unwrap();
        assert_mesh_of(&r, pts);
    }
    let mut seen = 0;
    let mut token = String::new();
    for _ in 0..10 {
        let page = client.list(20, &token, Some(trivolve_cluster::JobState::Succeeded)).unwrap();
        seen += page.jobs.len();
        token = page.next_page_token;
        if token.is_empty() {
            break;
        }
    }
    assert_eq!(seen, 50);
}

fn code_and_message(r: Result<String, ClientError>) -> (Option<tonic::Code>, String) {
    let e = r.unwrap_err();
    (e.code(), message(&e).to_string())
}

#[test]
fn bad_fields_are_refused_naming_the_field_and_nothing_is_stored() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let mut client = Client::connect(&c.url(), None).unwrap();
    let good = request(&points(20, 1), &spec(2, 4, 2, 1));
    let with = |f: &dyn Fn(&mut v1::SubmitJobRequest)| {
        let mut r = good.clone();
        f(&mut r);
        r
    };
    type Edit = Box<dyn Fn(&mut v1::SubmitJobRequest)>;
    let cases: Vec<(&str, Edit)> = vec![
        ("points.xy", Box::new(|r| r.points.as_mut().unwrap().xy[3] = f64::NAN)),
        ("points.xy", Box::new(|r| r.points.as_mut().unwrap().xy.truncate(4))),
        ("points.xy", Box::new(|r| r.points.as_mut().unwrap().xy.pop().map(drop).unwrap_or(()))),
        ("points.xy", Box::new(|r| r.points = Some(v1::Points { xy: (0..20).map(|i| (i / 2) as f64).collect() }))),
        (
            "points.xy",
            Box::new(|r| {
                let p = r.points.as_mut().unwrap();
                let (x, y) = (p.xy[0], p.xy[1]);
                p.xy.extend([x, y]);
            }),
        ),
        ("points", Box::new(|r| r.points = None)),
        ("spec", Box::new(|r| r.spec = None)),
        (
            "spec.objective.text",
            Box::new(|r| {
                r.spec.as_mut().unwrap().objective = Some(v1::Objective {
                    form: Some(v1::objective::Form::Text("0.5*mw + 0.5*nope".into())),
                    normalize: 0,
                })
            }),
        ),
        (
            "spec.evolve.p_mutation",
            Box::new(|r| r.spec.as_mut().unwrap().evolve.as_mut().unwrap().p_mutation = Some(2.0)),
        ),
        (
            "spec.evolve.population",
            Box::new(|r| r.spec.as_mut().unwrap().evolve.as_mut().unwrap().population = Some(0)),
        ),
        (
            "spec.archipelago.islands",
            Box::new(|r| r.spec.as_mut().unwrap().archipelago.as_mut().unwrap().islands = Some(0)),
        ),
        (
            "spec.archipelago.migrants",
            Box::new(|r| r.spec.as_mut().unwrap().archipelago.as_mut().unwrap().migrants = Some(10)),
        ),
        (
            "spec.termination.generations",
            Box::new(|r| r.spec.as_mut().unwrap().termination.as_mut().unwrap().generations = Some(0)),
        ),
    ];
    for (field, edit) in &cases {
        let (code, message) = code_and_message(client.submit_request(with(&**edit)));
        assert_eq!(code, Some(tonic::Code::InvalidArgument), "{field}: {message}");
        assert!(message.starts_with(&format!("{field}: ")), "expected {field}, got: {message}");
    }
    // The NaN is named by its point.
    let (_, m) = code_and_message(client.submit_request(with(&*cases[0].1)));
    assert!(m.contains("point 1"), "{m}");
    assert!(client.list(100, "", None).unwrap().jobs.is_empty(), "nothing was stored");
    // Duplicates are accepted when asked to merge them.
    let dup = with(&|r| {
        let p = r.points.as_mut().unwrap();
        let (x, y) = (p.xy[0], p.xy[1]);
        p.xy.extend([x, y]);
        r.merge_duplicates = true;
    });
    let accepted = client.submit_request(dup).unwrap();
    assert_eq!(client.job(&accepted).unwrap().points, 20);
    let e = client.job("job-x").unwrap_err();
    assert_eq!(e.code(), Some(tonic::Code::InvalidArgument));
    assert!(message(&e).starts_with("job_id: "));
    assert_eq!(client.job("job-999").unwrap_err().code(), Some(tonic::Code::NotFound));
    assert_eq!(client.list(10, "nonsense", None).unwrap_err().code(), Some(tonic::Code::InvalidArgument));
}

fn tokens(cfg: &mut CoordinatorConfig) {
    cfg.client_tokens = parse_token_file("alice:client-a\nbob:client-b\nroot:client-root:admin\n").unwrap();
    cfg.worker_tokens = parse_token_file("worker-a").unwrap();
}

fn worker_with_token(url: &str, name: &str, token: &str) -> Worker {
    let mut wc = WorkerConfig::new(url);
    wc.threads = 1;
    wc.name = name.into();
    wc.reconnect_min = Duration::from_millis(20);
    wc.reconnect_max = Duration::from_millis(200);
    wc.token = Some(token.into());
    Worker::start(wc).unwrap()
}

#[test]
fn requests_without_a_valid_client_token_are_unauthenticated() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    tokens(&mut cfg);
    let c = Coordinator::start(cfg).unwrap();
    let (pts, s) = (points(25, 9), spec(1, 3, 1, 4));
    // No token, a wrong one, and a worker's token: all refused, for every call.
    for token in [None, Some("guess"), Some("worker-a"), Some("client-")] {
        let mut c2 = Client::connect(&c.url(), token).unwrap();
        assert_eq!(c2.list(1, "", None).unwrap_err().code(), Some(tonic::Code::Unauthenticated), "{token:?}");
        assert_eq!(c2.job("job-1").unwrap_err().code(), Some(tonic::Code::Unauthenticated), "{token:?}");
        assert_eq!(c2.result("job-1").unwrap_err().code(), Some(tonic::Code::Unauthenticated), "{token:?}");
        assert_eq!(c2.cancel("job-1").unwrap_err().code(), Some(tonic::Code::Unauthenticated), "{token:?}");
        assert_eq!(c2.watch("job-1", 0, |_| true).unwrap_err().code(), Some(tonic::Code::Unauthenticated));
        let e = c2.submit_request(request(&pts, &s)).unwrap_err();
        assert_eq!(e.code(), Some(tonic::Code::Unauthenticated), "{token:?}");
        assert!(message(&e).contains("client"), "{}", message(&e));
    }
    // Nothing of the refused submissions was stored.
    let mut client = Client::connect(&c.url(), Some("client-b")).unwrap();
    assert!(client.list(10, "", None).unwrap().jobs.is_empty());
    drop(c);
    let store = trivolve_cluster::store::Store::open(dir.path()).unwrap();
    assert!(store.list_jobs(None, 10, None, None).unwrap().is_empty());
}

#[test]
fn a_clients_jobs_are_not_found_by_other_clients_and_visible_to_an_admin() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    tokens(&mut cfg);
    // No workers: the jobs stay unfinished until cancelled.
    let c = Coordinator::start(cfg).unwrap();
    let mut alice = Client::connect(&c.url(), Some("client-a")).unwrap();
    let mut bob = Client::connect(&c.url(), Some("client-b")).unwrap();
    let mut root = Client::connect(&c.url(), Some("client-root")).unwrap();
    let (pts, s) = (points(25, 9), spec(1, 3, 1, 4));
    let id = submit(&mut alice, &pts, &s);
    let job = alice.job(&id).unwrap();
    assert_eq!(job.owner, "alice", "the token's name, never the token");
    // To bob, alice's job does not exist: the same answer as a job that never did.
    let absent = message(&bob.job("job-999").unwrap_err()).replace("job-999", &id);
    let not_found = |what: &str, r: Result<(), ClientError>| {
        let e = r.unwrap_err();
        assert_eq!(e.code(), Some(tonic::Code::NotFound), "{what}: {e:?}");
        assert_eq!(message(&e), absent, "{what}");
    };
    not_found("get", bob.job(&id).map(drop));
    not_found("result", bob.result(&id).map(drop));
    not_found("watch", bob.watch(&id, 0, |_| true).map(drop));
    not_found("cancel", bob.cancel(&id).map(drop));
    not_found("delete", bob.delete(&id).map(drop));
    assert!(bob.list(10, "", None).unwrap().jobs.is_empty());
    // (Queued when submitted, Running once the engine starts it: either, never Cancelled.)
    assert!(!terminal(alice.job(&id).unwrap().state), "bob's cancel did nothing");
    let bobs = submit(&mut bob, &pts, &s);
    let ids = |r: JobPage| r.jobs.into_iter().map(|j| (j.id, j.owner)).collect::<Vec<_>>();
    assert_eq!(ids(alice.list(10, "", None).unwrap()), vec![(id.clone(), "alice".to_string())]);
    assert_eq!(
        ids(root.list(10, "", None).unwrap()),
        vec![(bobs.clone(), "bob".to_string()), (id.clone(), "alice".to_string())],
        "an admin sees every owner's jobs"
    );
    assert_eq!(root.job(&id).unwrap().owner, "alice");
    // An unfinished job is not deleted.
    let e = alice.delete(&id).unwrap_err();
    assert_eq!(e.code(), Some(tonic::Code::FailedPrecondition), "{e:?}");
    assert!(message(&e).contains("cancel it first"), "{}", message(&e));
    assert!(!terminal(alice.job(&id).unwrap().state));
    // The admin cancels alice's job; alice deletes it, and it is gone.
    assert_eq!(root.cancel(&id).unwrap().state, JobState::Cancelled);
    assert_eq!(alice.delete(&id).unwrap(), id);
    assert_eq!(alice.job(&id).unwrap_err().code(), Some(tonic::Code::NotFound));
    assert_eq!(alice.delete(&id).unwrap_err().code(), Some(tonic::Code::NotFound));
    assert_eq!(ids(root.list(10, "", None).unwrap()), vec![(bobs.clone(), "bob".to_string())]);
    // An admin deletes anyone's finished job.
    bob.cancel(&bobs).unwrap();
    root.delete(&bobs).unwrap();
    assert!(root.list(10, "", None).unwrap().jobs.is_empty());
    drop(c);
    let store = trivolve_cluster::store::Store::open(dir.path()).unwrap();
    assert_eq!(store.count_jobs().unwrap(), 0);
}

#[test]
fn without_client_tokens_every_job_has_one_owner() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let mut one = Client::connect(&c.url(), None).unwrap();
    let mut two = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut one, &points(25, 9), &spec(1, 3, 1, 4));
    assert_eq!(two.job(&id).unwrap().owner, "");
    assert_eq!(two.list(10, "", None).unwrap().jobs.len(), 1);
}

#[test]
fn only_worker_tokens_attach_workers_and_a_job_runs_with_both_kinds() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    tokens(&mut cfg);
    let c = Coordinator::start(cfg).unwrap();
    // No token, and a client's token: these workers never attach.
    let _anonymous = worker(&c.url(), "anonymous", None);
    let _client_token = worker_with_token(&c.url(), "client-token", "client-a");
    let _member = worker_with_token(&c.url(), "member", "worker-a");
    wait_workers(&c, 1);
    let mut client = Client::connect(&c.url(), Some("client-a")).unwrap();
    let (pts, s) = (points(25, 9), spec(1, 3, 1, 4));
    let id = submit(&mut client, &pts, &s);
    assert_same_as_local(&mut client, &id, &pts, &s);
    let names: Vec<String> = c.snapshot().workers.iter().map(|w| w.name.clone()).collect();
    assert_eq!(names, vec!["member".to_string()]);
}

#[test]
fn a_non_loopback_address_without_tokens_needs_insecure() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.listen = "0.0.0.0:0".parse().unwrap();
    cfg.insecure = false;
    cfg.client_tokens = vec![Token::new("alice", "client-a")];
    let e = Coordinator::start(cfg.clone()).err().expect("refused");
    assert!(e.to_string().contains("--insecure"), "{e}");
    assert!(e.to_string().contains("worker tokens"), "{e}");
    // Refused before anything was created or bound. (`insecure` lifting the
    // refusal is tested in `auth`, without listening on every interface.)
    assert!(!dir.path().join("trivolve.db").exists());
}

#[test]
fn health_and_reflection_answer_without_a_token() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    tokens(&mut cfg);
    let c = Coordinator::start(cfg).unwrap();
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    rt.block_on(async {
        use tokio_stream::StreamExt;
        use tonic_health::pb::health_client::HealthClient;
        use tonic_health::pb::HealthCheckRequest;
        use tonic_reflection::pb::v1::server_reflection_client::ServerReflectionClient;
        use tonic_reflection::pb::v1::server_reflection_request::MessageRequest;
        use tonic_reflection::pb::v1::server_reflection_response::MessageResponse;
        use tonic_reflection::pb::v1::ServerReflectionRequest;

        let channel = tonic::transport::Endpoint::from_shared(c.url()).unwrap().connect().await.unwrap();
        let mut health = HealthClient::new(channel.clone());
        for service in ["", "trivolve.v1.Jobs", "trivolve.v1.Cluster"] {
            let r = health.check(HealthCheckRequest { service: service.into() }).await.unwrap().into_inner();
            assert_eq!(r.status, 1, "{service} is serving");
        }
        let mut reflection = ServerReflectionClient::new(channel);
        let req = ServerReflectionRequest {
            host: String::new(),
            message_request: Some(MessageRequest::ListServices(String::new())),
        };
        let mut stream = reflection.server_reflection_info(tokio_stream::iter(vec![req])).await.unwrap().into_inner();
        let Some(Ok(resp)) = stream.next().await else { panic!("no reflection answer") };
        let Some(MessageResponse::ListServicesResponse(list)) = resp.message_response else { panic!("{resp:?}") };
        let names: Vec<String> = list.service.into_iter().map(|s| s.name).collect();
        assert!(names.contains(&"trivolve.v1.Jobs".to_string()), "{names:?}");
        assert!(names.contains(&"trivolve.v1.Cluster".to_string()), "{names:?}");
        assert!(names.contains(&"grpc.health.v1.Health".to_string()), "{names:?}");
    });
}

#[test]
fn a_stop_reason_other_than_generations_is_the_local_one() {
    // A target reached early stops the cluster job where the local run stops.
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let _w = worker(&c.url(), "w", None);
    wait_workers(&c, 1);
    let pts = points(40, 12);
    let mut s = spec(2, 60, 2, 8);
    let (probe, _) = optimize(&pts, &s, |_| {});
    // A target between the initial best and the final best.
    s.termination.target = Some((probe.initial_best.cost + probe.best.cost) / 2.0);
    let (local, _) = optimize(&pts, &s, |_| {});
    assert_eq!(local.stop, StopReason::Target);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &pts, &s);
    assert_same_as_local(&mut client, &id, &pts, &s);
}

#[test]
fn a_job_running_past_the_coordinators_wall_time_limit_ends_with_its_best_result() {
    let dir = tempfile::tempdir().unwrap();
    let clock = JobClock::new();
    let mut cfg = config(dir.path());
    cfg.limits.max_job_time = Some(Duration::from_millis(300));
    cfg.job_clock = Some(clock.clone());
    let c = Coordinator::start(cfg).unwrap();
    let gate = Gate::new();
    let w = worker(&c.url(), "w", Some(Fault::HoldMidEpoch { epoch: 1, gate: gate.clone() }));
    wait_workers(&c, 1);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &points(30, 14), &spec(2, 30, 3, 1));
    assert!(gate.wait_held(LIMIT));
    assert_eq!(client.job(&id).unwrap().state, JobState::Running, "within the coordinator's limit");
    clock.advance(Duration::from_secs(1));
    let job = wait_done(&mut client, &id);
    eventually("the worker to stop the held epoch", || w.busy() == 0 && w.jobs_held() == 0);
    assert!(!gate.is_open());
    // Epoch 0 finished (3 generations), epoch 1 was held past the limit.
    assert_eq!(job.state, JobState::Succeeded, "{job:?}");
    assert_eq!(job.stop, Some(Stop::WallTimeLimit));
    assert_eq!(job.generation, 3);
    let r = client.result(&id).unwrap();
    assert!(r.complete);
    assert_eq!(r.stop, Some(Stop::WallTimeLimit));
    assert_eq!(Some(r.cost.to_bits()), job.best_cost.map(f64::to_bits));
    let pts = points(30, 14);
    assert_mesh_of(&r, &pts);
    // The terminal event says so too.
    let last = client.watch(&id, 0, |_| true).unwrap().unwrap();
    let Some(EventKind::State { state, stop, .. }) = last.kind else { panic!("{last:?}") };
    assert_eq!((state, stop), (JobState::Succeeded, Some(Stop::WallTimeLimit)));

    // A longer time limit than the coordinator allows is refused up front.
    let mut s = spec(2, 30, 3, 1);
    s.termination.time_limit = Some(Duration::from_secs(5));
    let e = client.submit_request(request(&points(30, 14), &s)).unwrap_err();
    assert_eq!(e.code(), Some(tonic::Code::InvalidArgument));
    assert!(message(&e).starts_with("spec.termination.time_limit_seconds: "), "{}", message(&e));
    assert!(message(&e).contains("--max-job-seconds"), "{}", message(&e));
}

#[test]
fn a_job_with_no_finished_epoch_at_the_wall_time_limit_fails() {
    let dir = tempfile::tempdir().unwrap();
    let clock = JobClock::new();
    let mut cfg = config(dir.path());
    cfg.limits.max_job_time = Some(Duration::from_millis(300));
    cfg.job_clock = Some(clock.clone());
    let c = Coordinator::start(cfg).unwrap();
    let gate = Gate::new();
    let _w = worker(&c.url(), "w", Some(Fault::Hold { epoch: 0, gate: gate.clone() }));
    wait_workers(&c, 1);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &points(30, 14), &spec(1, 30, 3, 1));
    assert!(gate.wait_held(LIMIT));
    clock.advance(Duration::from_secs(1));
    let job = wait_done(&mut client, &id);
    gate.open();
    assert_eq!(job.state, JobState::Failed, "{job:?}");
    assert!(job.error.contains("--max-job-seconds"), "{}", job.error);
}

#[test]
fn a_full_queue_refuses_submissions_naming_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.max_running_jobs = 1;
    cfg.limits.max_queued_jobs = 2;
    // No worker: the first job runs (waiting for islands), two wait, the fourth is refused.
    let c = Coordinator::start(cfg).unwrap();
    let mut client = Client::connect(&c.url(), None).unwrap();
    let (pts, s) = (points(20, 1), spec(1, 3, 1, 1));
    for _ in 0..3 {
        submit(&mut client, &pts, &s);
    }
    let e = client.submit_request(request(&pts, &s)).unwrap_err();
    assert_eq!(e.code(), Some(tonic::Code::ResourceExhausted), "{e:?}");
    assert!(message(&e).starts_with("jobs queued: ") && message(&e).contains("--max-queued-jobs"), "{}", message(&e));
    assert_eq!(client.list(10, "", None).unwrap().jobs.len(), 3, "the refused job was not stored");
    // A cancelled queued job frees its place.
    client.cancel("job-3").unwrap();
    submit(&mut client, &pts, &s);
}

#[test]
fn too_many_watchers_of_one_job_are_refused_naming_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.limits.max_watchers_per_job = 2;
    let c = Coordinator::start(cfg).unwrap();
    let mut client = Client::connect(&c.url(), None).unwrap();
    // No worker: the job stays running, so its watches stay open.
    let id = submit(&mut client, &points(20, 1), &spec(1, 3, 1, 1));
    let url = c.url();
    let (tx, rx) = std::sync::mpsc::channel();
    let watchers: Vec<_> = (0..2)
        .map(|_| {
            let (url, id, tx) = (url.clone(), id.clone(), tx.clone());
            std::thread::spawn(move || {
                let mut cl = Client::connect(&url, None).unwrap();
                // Returns when the job ends (it is cancelled below).
                cl.watch(&id, 0, |_| {
                    let _ = tx.send(());
                    true
                })
            })
        })
        .collect();
    // Each watch has received the stored events, so both are open.
    for _ in 0..4 {
        rx.recv_timeout(LIMIT).unwrap();
    }
    let e = client.watch(&id, 0, |_| true).unwrap_err();
    assert_eq!(e.code(), Some(tonic::Code::ResourceExhausted), "{e:?}");
    assert!(message(&e).starts_with("watchers per job: ") && message(&e).contains("--max-watchers-per-job"));
    client.cancel(&id).unwrap();
    for w in watchers {
        w.join().unwrap().unwrap();
    }
    // Both streams ended, so their places are free again.
    eventually("the watch slots to be freed", || client.watch(&id, 0, |_| true).is_ok());
}

#[test]
fn an_oversized_message_is_refused_naming_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.limits.max_message_bytes = 64 << 10;
    let c = Coordinator::start(cfg).unwrap();
    let mut client = Client::connect(&c.url(), None).unwrap();
    let e = client.submit_request(request(&points(10_000, 1), &spec(1, 3, 1, 1))).unwrap_err();
    assert_eq!(e.code(), Some(tonic::Code::ResourceExhausted), "{e:?}");
    assert!(message(&e).starts_with("message size: "), "{}", message(&e));
    assert!(message(&e).contains(&format!("the limit is: {} bytes", 64 << 10)), "{}", message(&e));
    assert!(message(&e).contains("--max-message-mib"), "{}", message(&e));
    assert!(client.list(10, "", None).unwrap().jobs.is_empty());
}

/// A fresh CA and a certificate it signed for localhost and 127.0.0.1:
/// (CA PEM, certificate PEM, key PEM). Made at test time; nothing committed.
fn certificates() -> (String, String, String) {
    use rcgen::{BasicConstraints, CertificateParams, CertifiedIssuer, IsCa, KeyPair};
    let mut ca_params = CertificateParams::new(Vec::<String>::new()).unwrap();
    ca_params.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    let ca = CertifiedIssuer::self_signed(ca_params, KeyPair::generate().unwrap()).unwrap();
    let key = KeyPair::generate().unwrap();
    let cert = CertificateParams::new(vec!["localhost".to_string(), "127.0.0.1".to_string()])
        .unwrap()
        .signed_by(&key, &ca)
        .unwrap();
    (ca.pem(), cert.pem(), key.serialize_pem())
}

#[test]
fn a_job_runs_over_tls_and_a_client_trusting_another_ca_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (ca, cert, key) = certificates();
    let mut cfg = config(dir.path());
    tokens(&mut cfg);
    cfg.tls = Some(trivolve_cluster::TlsIdentity { cert_pem: cert.into_bytes(), key_pem: key.into_bytes() });
    let c = Coordinator::start(cfg).unwrap();
    assert!(c.url().starts_with("https://127.0.0.1:"), "{}", c.url());
    let mut wc = WorkerConfig::new(c.url());
    wc.threads = 1;
    wc.token = Some("worker-a".into());
    wc.ca_pem = Some(ca.clone().into_bytes());
    let _w = Worker::start(wc).unwrap();
    wait_workers(&c, 1);
    let mut client =
        Client::connect_with(&c.url(), Some("client-a"), &Dial { ca_pem: Some(ca.as_bytes()), ..Dial::default() })
            .unwrap();
    let (pts, s) = (points(25, 3), spec(2, 4, 2, 6));
    let id = submit(&mut client, &pts, &s);
    assert_same_as_local(&mut client, &id, &pts, &s);

    // Another CA: the handshake fails, so nothing is sent at all.
    let (other_ca, _, _) = certificates();
    let e = Client::connect_with(
        &c.url(),
        Some("client-a"),
        &Dial { ca_pem: Some(other_ca.as_bytes()), ..Dial::default() },
    )
    .err()
    .expect("refused");
    assert!(e.to_string().contains("cannot reach the coordinator"), "{e}");
    // Plain HTTP/2 to the TLS port gets no answer either.
    let plain = c.url().replace("https://", "http://");
    let refused = Client::connect(&plain, Some("client-a")).map_or(true, |mut cl| cl.list(1, "", None).is_err());
    assert!(refused);
    // A CA with an http:// URL is a mistake, said at once.
    let e = Client::connect_with(&plain, None, &Dial { ca_pem: Some(ca.as_bytes()), ..Dial::default() })
        .err()
        .expect("refused");
    assert!(e.to_string().contains("not https://"), "{e}");
}

#[test]
fn a_bad_certificate_or_key_is_refused_at_start() {
    let dir = tempfile::tempdir().unwrap();
    let (_, cert, _) = certificates();
    let mut cfg = config(dir.path());
    cfg.tls = Some(trivolve_cluster::TlsIdentity { cert_pem: cert.into_bytes(), key_pem: b"not a key".to_vec() });
    let e = Coordinator::start(cfg).err().expect("refused");
    assert!(e.to_string().starts_with("TLS: "), "{e}");
    assert!(!dir.path().join("trivolve.db").exists());
}

// ---- hostile workers (issue 13) ----

/// What a scripted hostile worker does to its answer.
#[derive(Clone, Copy, Debug)]
enum Lie {
    /// Every cost NaN.
    NanCost,
    /// Every cost -1e300 beside a valid mesh.
    FalseCost,
    /// Every cost one ulp below the mesh's true cost.
    OneUlp,
    /// The statistics' mean NaN, the members honest.
    NanStats,
    /// `TaskFailed` JOB_ERROR: blames the job.
    JobError,
    /// Honest members, but a checkpoint whose members' costs are false.
    PoisonedCheckpoint,
    /// Its best an edit of a mesh the list does not have (protocol version 4).
    BrokenEdit,
    /// Never answers (claims `u32::MAX` threads).
    Hog,
}

/// A worker speaking cluster.proto by hand over the real stream: it answers
/// every `RunEpoch` with the Delaunay mesh priced correctly, then `lie`s.
/// Returns (on its thread) the number of answers sent when the coordinator
/// closes its stream.
fn hostile_worker(url: String, lie: Lie) -> std::thread::JoinHandle<u32> {
    use trivolve_proto::v1::{coordinator_message, worker_message};
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
        rt.block_on(async move {
            let channel = tonic::transport::Endpoint::from_shared(url).unwrap().connect().await.unwrap();
            let mut client = v1::cluster_client::ClusterClient::new(channel);
            let (tx, rx) = tokio::sync::mpsc::unbounded_channel();
            let send = |m: worker_message::Msg| tx.send(v1::WorkerMessage { msg: Some(m) }).unwrap();
            send(worker_message::Msg::Hello(v1::Hello {
                name: "hostile".into(),
                threads: if matches!(lie, Lie::Hog) { u32::MAX } else { 1 },
                protocol_version: trivolve_proto::PROTOCOL_VERSION,
            }));
            let stream = tokio_stream::wrappers::UnboundedReceiverStream::new(rx);
            let mut inbound = client.attach(stream).await.unwrap().into_inner();
            let mut job = None;
            let mut sent = 0;
            while let Ok(Some(m)) = inbound.message().await {
                match m.msg {
                    Some(coordinator_message::Msg::LoadJob(load)) => {
                        let pts = trivolve_proto::point_set_from_proto(
                            load.points.as_ref().unwrap(),
                            trivolve_geom::DuplicatePolicy::Refuse,
                        )
                        .unwrap();
                        let spec = trivolve_proto::run_spec_from_job_spec(load.spec.as_ref().unwrap()).unwrap();
                        let tri = trivolve_geom::delaunay(&pts);
                        let cost = spec.problem(&tri).cost(&tri);
                        job = Some((trivolve_proto::mesh_to_proto(&tri), cost, spec.archipelago.migrants));
                    }
                    Some(coordinator_message::Msg::RunEpoch(_)) if matches!(lie, Lie::Hog) => {}
                    Some(coordinator_message::Msg::RunEpoch(run)) if matches!(lie, Lie::JobError) => {
                        send(worker_message::Msg::TaskFailed(v1::TaskFailed {
                            job_id: run.job_id,
                            island: run.island,
                            task: run.task,
                            kind: v1::task_failed::Kind::JobError as i32,
                            reason: "the job is at fault, believe me".into(),
                        }));
                        sent += 1;
                    }
                    Some(coordinator_message::Msg::RunEpoch(run)) => {
                        let (mesh, cost, migrants) = job.clone().unwrap();
                        let cost = match lie {
                            Lie::NanCost => f64::NAN,
                            Lie::FalseCost => -1e300,
                            Lie::OneUlp => f64::from_bits(cost.to_bits() - 1),
                            Lie::NanStats | Lie::JobError | Lie::Hog | Lie::PoisonedCheckpoint | Lie::BrokenEdit => {
                                cost
                            }
                        };
                        let member = v1::Member { mesh: Some(mesh), cost };
                        let best = match lie {
                            Lie::BrokenEdit => {
                                let edit = v1::MeshEdit { base: 99, segments: vec![0, 0, 1] };
                                v1::Member { mesh: Some(v1::Mesh { triangles: vec![], edit: Some(edit) }), cost }
                            }
                            _ => member.clone(),
                        };
                        let checkpoint = (matches!(lie, Lie::PoisonedCheckpoint) && run.checkpoint_after).then(|| {
                            let poisoned = v1::Member { cost: cost * 0.5, ..member.clone() };
                            v1::IslandCheckpoint {
                                island: run.island,
                                generation: 1,
                                rng_seed: vec![0; 32],
                                population: vec![poisoned.clone(); 10],
                                best: Some(poisoned),
                                ..Default::default()
                            }
                        });
                        let current = run.current.unwrap();
                        let stats = (0..current.generations)
                            .map(|g| v1::GenerationStats {
                                generation: g + 1,
                                best_ever: cost,
                                best: cost,
                                mean: if matches!(lie, Lie::NanStats) { f64::NAN } else { cost },
                                worst: cost,
                                ..Default::default()
                            })
                            .collect();
                        send(worker_message::Msg::EpochDone(v1::EpochDone {
                            job_id: run.job_id,
                            island: run.island,
                            task: run.task,
                            epoch: current.epoch,
                            elites: vec![member.clone(); migrants],
                            stats,
                            best: Some(best),
                            checkpoint,
                            elapsed_us: 1,
                            ..Default::default()
                        }));
                        sent += 1;
                    }
                    _ => {}
                }
            }
            sent
        })
    })
}

#[test]
fn a_worker_reporting_a_cost_other_than_the_meshs_is_dropped_and_the_job_ends_as_locally() {
    for lie in [Lie::NanCost, Lie::FalseCost, Lie::OneUlp, Lie::NanStats, Lie::PoisonedCheckpoint, Lie::BrokenEdit] {
        let dir = tempfile::tempdir().unwrap();
        let mut cfg = config(dir.path());
        cfg.checkpoint_interval = 1; // a checkpoint with every answer
        let c = Coordinator::start(cfg).unwrap();
        let hostile = hostile_worker(c.url(), lie);
        wait_workers(&c, 1);
        let mut client = Client::connect(&c.url(), None).unwrap();
        let (pts, s) = (points(30, 21), spec(2, 6, 3, 3));
        let id = submit(&mut client, &pts, &s);
        // Its first answer gets it dropped: its stream closes.
        assert!(hostile.join().unwrap() >= 1, "{lie:?}: its stream closed after it answered");
        assert!(c.snapshot().workers.is_empty(), "{lie:?}");
        assert_eq!(client.job(&id).unwrap().epoch, 0, "{lie:?}: nothing of it was stored");
        // Its islands move to an honest worker; the result is the local one.
        let _honest = worker(&c.url(), "honest", None);
        assert_same_as_local(&mut client, &id, &pts, &s);
    }
}

#[test]
fn a_job_error_from_one_worker_moves_the_island_and_the_job_ends_as_locally() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let hostile = hostile_worker(c.url(), Lie::JobError);
    let _honest = worker(&c.url(), "honest", None);
    wait_workers(&c, 2);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let (pts, s) = (points(30, 22), spec(2, 6, 3, 4));
    let id = submit(&mut client, &pts, &s);
    assert_same_as_local(&mut client, &id, &pts, &s);
    // The refused island moved to the honest worker; the liar was not believed.
    assert_eq!(c.snapshot().workers.len(), 2, "a liar with another worker to take its island stays attached");
    drop(c);
    assert!(hostile.join().unwrap() >= 1);
}

#[test]
fn a_job_error_from_the_only_worker_is_checked_by_the_coordinator_which_drops_the_worker() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let hostile = hostile_worker(c.url(), Lie::JobError);
    wait_workers(&c, 1);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let (pts, s) = (points(30, 23), spec(2, 6, 3, 4));
    let id = submit(&mut client, &pts, &s);
    // The coordinator finds what it sent sound: the worker goes, the job waits.
    assert!(hostile.join().unwrap() >= 1);
    assert_eq!(client.job(&id).unwrap().state, JobState::Running);
    let _honest = worker(&c.url(), "honest", None);
    assert_same_as_local(&mut client, &id, &pts, &s);
}

#[test]
fn a_worker_claiming_more_threads_than_the_cap_counts_as_the_cap() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.max_worker_threads = 1;
    let c = Coordinator::start(cfg).unwrap();
    let _hog = hostile_worker(c.url(), Lie::Hog);
    wait_workers(&c, 1);
    let _honest = worker(&c.url(), "honest", None);
    wait_workers(&c, 2);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let _id = submit(&mut client, &points(30, 24), &spec(2, 6, 3, 4));
    eventually("both islands assigned", || c.snapshot().workers.iter().map(|w| w.islands.len()).sum::<usize>() == 2);
    let snap = c.snapshot();
    let hog = snap.workers.iter().find(|w| w.name == "hostile").unwrap();
    assert_eq!(hog.threads, 1, "u32::MAX claimed, the cap believed");
    assert_eq!(hog.islands.len(), 1, "the hog got its share, not every island");
}

#[test]
fn a_worker_name_over_128_bytes_is_refused_and_control_characters_never_reach_the_logs() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let _long = worker(&c.url(), &"x".repeat(129), None);
    let _forger = worker(&c.url(), "w1\nFAKE\u{1b}[2J", None);
    wait_workers(&c, 1);
    sleep(Duration::from_millis(300));
    let names: Vec<String> = c.snapshot().workers.iter().map(|w| w.name.clone()).collect();
    assert_eq!(names, vec!["w1\\nFAKE\\u{1b}[2J".to_string()]);
}

#[test]
fn watchers_that_went_away_free_their_slots_before_the_jobs_next_event() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.limits.max_watchers_per_job = 2;
    let c = Coordinator::start(cfg).unwrap();
    let mut client = Client::connect(&c.url(), None).unwrap();
    // No worker: the job never has another event.
    let id = submit(&mut client, &points(20, 1), &spec(1, 3, 1, 1));
    for round in 0..3 {
        // Two watchers read the stored events and go away (stream dropped).
        for _ in 0..2 {
            let mut cl = Client::connect(&c.url(), None).unwrap();
            eventually(&format!("round {round}: a watcher slot"), || cl.watch(&id, 0, |_| false).is_ok());
        }
    }
    assert_eq!(client.job(&id).unwrap().state, JobState::Running, "no event freed the slots");
}

#[test]
fn an_objective_over_the_size_limits_is_resource_exhausted_naming_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.limits.max_objective_terms = 2;
    cfg.limits.max_objective_bytes = 200;
    let c = Coordinator::start(cfg).unwrap();
    let mut client = Client::connect(&c.url(), None).unwrap();
    let pts = points(20, 1);
    let mut s = spec(1, 3, 1, 1);
    s.objective = Objective::parse("mw + mine + maxe").unwrap();
    let e = client.submit_request(request(&pts, &s)).unwrap_err();
    assert_eq!(e.code(), Some(tonic::Code::ResourceExhausted), "{e:?}");
    assert!(message(&e).contains("3 terms") && message(&e).contains("--max-objective-terms"), "{}", message(&e));
    let mut req = request(&pts, &spec(1, 3, 1, 1));
    req.spec.as_mut().unwrap().objective =
        Some(v1::Objective { form: Some(v1::objective::Form::Text("mw".repeat(200))), normalize: 0 });
    let e = client.submit_request(req).unwrap_err();
    assert_eq!(e.code(), Some(tonic::Code::ResourceExhausted), "{e:?}");
    assert!(message(&e).contains("--max-objective-bytes"), "{}", message(&e));
    assert!(client.list(10, "", None).unwrap().jobs.is_empty(), "nothing stored");
}

#[test]
fn a_url_other_than_http_or_https_is_refused_and_never_dialled() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let port = c.url().rsplit(':').next().unwrap().to_string();
    for scheme in ["grpcs", "tls", "ftp"] {
        let url = format!("{scheme}://127.0.0.1:{port}");
        let e = Client::connect(&url, Some("t")).err().expect("refused");
        assert!(e.to_string().contains("http:// (plaintext) or https://"), "{e}");
        let mut wc = WorkerConfig::new(&url);
        wc.token = Some("t".into());
        let e = Worker::start(wc).err().expect("refused");
        assert!(e.to_string().contains("is not accepted"), "{e}");
    }
    // Any case of the accepted ones.
    let upper = c.url().replacen("http", "HTTP", 1);
    Client::connect(&upper, None).unwrap().list(1, "", None).unwrap();
    assert!(c.snapshot().workers.is_empty(), "no worker ever attached");
}

#[test]
fn a_coordinator_refuses_an_emptied_store_naming_the_file_and_the_way_out() {
    let dir = tempfile::tempdir().unwrap();
    {
        let c = Coordinator::start(config(dir.path())).unwrap();
        let mut client = Client::connect(&c.url(), None).unwrap();
        submit(&mut client, &points(20, 1), &spec(1, 3, 1, 1));
    }
    std::fs::write(dir.path().join("trivolve.db"), b"").unwrap();
    for side in ["trivolve.db-wal", "trivolve.db-shm"] {
        let _ = std::fs::remove_file(dir.path().join(side));
    }
    let e = Coordinator::start(config(dir.path())).err().expect("refused").to_string();
    assert!(e.contains("trivolve.db") && e.contains("empty") && e.contains("--reset-store"), "{e}");
    let mut cfg = config(dir.path());
    cfg.reset_store = true;
    let c = Coordinator::start(cfg).unwrap();
    let mut client = Client::connect(&c.url(), None).unwrap();
    assert!(client.list(10, "", None).unwrap().jobs.is_empty());
}

#[test]
fn a_hog_claiming_every_thread_gets_the_share_its_measured_throughput_supports() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap(); // the default cap: 256 threads
    let hog = hostile_worker(c.url(), Lie::Hog);
    wait_workers(&c, 1);
    let honest = worker(&c.url(), "honest", None);
    wait_workers(&c, 2);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &points(30, 25), &spec(8, 6, 3, 4));
    eventually("every island assigned", || c.snapshot().workers.iter().map(|w| w.islands.len()).sum::<usize>() == 8);
    let snap = c.snapshot();
    let info = |name: &str| snap.workers.iter().find(|w| w.name == name).unwrap().clone();
    assert_eq!(info("hostile").threads, 256, "u32::MAX claimed, the cap believed as a claim");
    assert_eq!(info("hostile").capacity, 1.0, "nothing answered yet: one thread's worth");
    // Believing the claim would pile all 8 islands on it (9/256 < 1/1).
    assert_eq!(info("hostile").islands.len(), 4, "one thread's share, as the one-thread worker's");
    assert_eq!(info("honest").islands.len(), 4);
    // The honest worker runs its share of epoch 0; the hog answers nothing,
    // so it is never believed more, and the job waits only for its 4 islands.
    eventually("the honest worker's islands to finish epoch 0", || honest.epochs_run() == 4);
    let snap = c.snapshot();
    let hog_now = snap.workers.iter().find(|w| w.name == "hostile").unwrap();
    assert_eq!((hog_now.capacity, hog_now.islands.len()), (1.0, 4));
    assert_eq!(client.job(&id).unwrap().epoch, 0);
    drop(c);
    assert_eq!(hog.join().unwrap(), 0, "the hog never answered");
}

#[test]
fn a_job_whose_data_the_store_refuses_fails_alone_and_the_coordinator_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path()); // a checkpoint after every 2 epochs
    cfg.store_max_value_bytes = Some(4000);
    let c = Coordinator::start(cfg).unwrap();
    let w = worker(&c.url(), "w", None);
    wait_workers(&c, 1);
    let mut client = Client::connect(&c.url(), None).unwrap();
    // Points too big to store (400 x 16 bytes): refused, nothing stored.
    let e = client.submit_request(request(&points(400, 31), &spec(1, 3, 3, 1))).unwrap_err();
    assert_eq!(e.code(), Some(tonic::Code::ResourceExhausted), "{e:?}");
    assert!(message(&e).starts_with("cannot store the job: "), "{}", message(&e));
    assert!(client.list(10, "", None).unwrap().jobs.is_empty());
    // Stored, but its first checkpoint (10 meshes of 100 points) is too big:
    // that epoch's commit is rolled back whole and the job fails.
    let big = submit(&mut client, &points(100, 32), &spec(1, 12, 3, 2));
    let job = wait_done(&mut client, &big);
    assert_eq!(job.state, JobState::Failed, "{job:?}");
    assert!(job.error.starts_with("cannot store the epoch: "), "{}", job.error);
    assert_eq!(job.epoch, 1, "epoch 0 was committed, epoch 1 (with the checkpoint) was not");
    eventually("the worker to drop the failed job", || w.jobs_held() == 0);
    // The coordinator serves on, and the next job's result is the local one.
    let (pts, s) = (points(20, 33), spec(2, 3, 3, 3));
    let small = submit(&mut client, &pts, &s);
    assert_same_as_local(&mut client, &small, &pts, &s);
}

#[test]
fn region_polygons_over_the_vertex_limit_are_resource_exhausted_naming_the_flag() {
    use trivolve_criteria::{Combine, Criterion, Normalize, Region, Term};
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.limits.max_region_vertices = 8;
    let c = Coordinator::start(cfg).unwrap();
    let mut client = Client::connect(&c.url(), None).unwrap();
    let ring = |n: usize| Region::Polygon {
        vertices: (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                trivolve_geom::Point { x: 0.5 + 0.4 * a.cos(), y: 0.5 + 0.4 * a.sin() }
            })
            .collect(),
    };
    let with_regions = |regions: &[usize]| {
        let terms = regions.iter().map(|&n| Term::new(Criterion::Mw).within(ring(n))).collect();
        let mut s = spec(1, 3, 3, 1);
        s.objective = Objective::new(Combine::Sum, terms, Normalize::None).unwrap();
        request(&points(20, 34), &s)
    };
    // The vertices of all the job's polygons count, over every term.
    for regions in [&[9][..], &[5, 4][..]] {
        let e = client.submit_request(with_regions(regions)).unwrap_err();
        assert_eq!(e.code(), Some(tonic::Code::ResourceExhausted), "{regions:?}: {e:?}");
        let n: usize = regions.iter().sum();
        assert!(message(&e).starts_with(&format!("spec.objective: {n} region polygon vertices")), "{}", message(&e));
        assert!(message(&e).contains("at most 8 (--max-region-vertices)"), "{}", message(&e));
    }
    assert!(client.list(10, "", None).unwrap().jobs.is_empty(), "nothing stored");
    client.submit_request(with_regions(&[4, 4])).expect("at the limit: accepted");
}

/// A gRPC codec that sends and receives raw bytes, so a test can send what
/// no generated client would: a body that is not the message it claims.
#[derive(Clone, Copy, Default)]
struct RawCodec;

struct RawBytes;

impl tonic::codec::Codec for RawCodec {
    type Encode = Vec<u8>;
    type Decode = Vec<u8>;
    type Encoder = RawBytes;
    type Decoder = RawBytes;
    fn encoder(&mut self) -> RawBytes {
        RawBytes
    }
    fn decoder(&mut self) -> RawBytes {
        RawBytes
    }
}

impl tonic::codec::Encoder for RawBytes {
    type Item = Vec<u8>;
    type Error = tonic::Status;
    fn encode(&mut self, item: Vec<u8>, dst: &mut tonic::codec::EncodeBuf<'_>) -> Result<(), tonic::Status> {
        prost::bytes::BufMut::put_slice(dst, &item);
        Ok(())
    }
}

impl tonic::codec::Decoder for RawBytes {
    type Item = Vec<u8>;
    type Error = tonic::Status;
    fn decode(&mut self, src: &mut tonic::codec::DecodeBuf<'_>) -> Result<Option<Vec<u8>>, tonic::Status> {
        use prost::bytes::Buf;
        let bytes = src.copy_to_bytes(src.remaining());
        Ok(Some(bytes.to_vec()))
    }
}

#[test]
fn a_malformed_protobuf_body_sent_raw_to_submit_job_is_invalid_argument() {
    use prost::Message;
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let url = c.url();
    let answers = rt.block_on(async move {
        let channel = tonic::transport::Endpoint::from_shared(url).unwrap().connect().await.unwrap();
        let mut grpc = tonic::client::Grpc::new(channel);
        let mut answers = Vec::new();
        for body in [
            vec![0x0a, 0xff],                   // field 1 (points), a length that never ends
            vec![0x0f],                         // wire type 7: none exists
            vec![0x12, 0x05, 0x0a, 0x03, 0x01], // spec: a nested length past its end
        ] {
            grpc.ready().await.unwrap();
            let path = http::uri::PathAndQuery::from_static("/trivolve.v1.Jobs/SubmitJob");
            answers.push(grpc.unary(tonic::Request::new(body), path, RawCodec).await.map(|r| r.into_inner()));
        }
        // The same client's well-formed request: the raw path is the one the generated client takes.
        grpc.ready().await.unwrap();
        let path = http::uri::PathAndQuery::from_static("/trivolve.v1.Jobs/ListJobs");
        let listed = grpc.unary(tonic::Request::new(Vec::new()), path, RawCodec).await.map(|r| r.into_inner());
        (answers, listed)
    });
    let (answers, listed) = answers;
    for (k, a) in answers.into_iter().enumerate() {
        let e = a.expect_err("refused");
        assert_eq!(e.code(), tonic::Code::InvalidArgument, "body {k}: {e:?}");
        assert!(e.message().starts_with("malformed request: failed to decode"), "body {k}: {}", e.message());
    }
    let listed = v1::ListJobsResponse::decode(listed.expect("an empty ListJobs is well formed").as_slice()).unwrap();
    assert!(listed.jobs.is_empty(), "nothing was stored");
    let mut client = Client::connect(&c.url(), None).unwrap();
    assert!(client.list(10, "", None).unwrap().jobs.is_empty());
}

// ---- the cluster's events (WatchJob with include_cluster_events) and ListWorkers ----

/// Every stored event of a finished job, the cluster's included or not.
fn all_events(client: &mut Client, id: &str, include_cluster_events: bool) -> Vec<JobEvent> {
    let mut events = Vec::new();
    client
        .watch_with(id, 0, include_cluster_events, |e| {
            events.push(e.clone());
            true
        })
        .unwrap();
    events
}

fn is_cluster(e: &JobEvent) -> bool {
    matches!(
        e.kind,
        Some(EventKind::WorkerLost { .. } | EventKind::IslandsMoved(_) | EventKind::CoordinatorRestarted { .. })
    )
}

/// With the cluster's events every sequence number is sent, 1, 2, ...;
/// without them exactly those of the other events, in the same order.
fn assert_cluster_events_are_counted_and_only_sent_when_asked(client: &mut Client, id: &str) -> Vec<JobEvent> {
    let with = all_events(client, id, true);
    assert_eq!(with.iter().map(|e| e.sequence).collect::<Vec<_>>(), (1..=with.len() as u64).collect::<Vec<_>>());
    let without = all_events(client, id, false);
    assert!(without.iter().all(|e| !is_cluster(e)));
    let expected: Vec<&JobEvent> = with.iter().filter(|e| !is_cluster(e)).collect();
    assert_eq!(without.iter().collect::<Vec<_>>(), expected);
    with
}

fn progress_of(e: &JobEvent) -> Option<&Progress> {
    match &e.kind {
        Some(EventKind::Progress(p)) => Some(p),
        _ => None,
    }
}

#[test]
fn a_lost_worker_is_a_worker_lost_event_naming_the_islands_it_held() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.checkpoint_interval = 100;
    let c = Coordinator::start(cfg).unwrap();
    let _a = worker(&c.url(), "a", None);
    let b = worker(&c.url(), "b", Some(Fault::DieBeforeReporting { epoch: 3 }));
    wait_workers(&c, 2);
    let (pts, s) = (points(40, 2), spec(4, 18, 3, 5));
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &pts, &s);
    assert_same_as_local(&mut client, &id, &pts, &s);
    assert!(b.is_dead());
    let events = assert_cluster_events_are_counted_and_only_sent_when_asked(&mut client, &id);
    let lost: Vec<(usize, &str, &[u32], &str)> = events
        .iter()
        .enumerate()
        .filter_map(|(k, e)| match &e.kind {
            Some(EventKind::WorkerLost { worker, islands, reason }) => {
                Some((k, worker.as_str(), islands.as_slice(), reason.as_str()))
            }
            _ => None,
        })
        .collect();
    assert_eq!(lost.len(), 1, "{events:?}");
    let (at, lost_worker, lost_islands, lost_reason) = lost[0];
    assert_eq!(lost_worker, "b");
    assert!(!lost_reason.is_empty());
    // Its islands: those b answered in the last epoch before it died.
    let before = events[..at].iter().rev().find_map(progress_of).expect("a progress before the loss");
    let held: Vec<u32> = before.islands.iter().filter(|i| i.worker == "b").map(|i| i.island).collect();
    assert!(!held.is_empty(), "{before:?}");
    assert_eq!(lost_islands, held);
    // After it, every island runs on a.
    let after = events[at..].iter().find_map(progress_of).expect("a progress after the loss");
    assert!(after.islands.iter().all(|i| i.worker == "a"), "{after:?}");
}

#[test]
fn a_worker_joining_mid_run_is_an_islands_moved_event() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let gate = Gate::new();
    let _first = worker(&c.url(), "first", Some(Fault::Hold { epoch: 2, gate: gate.clone() }));
    wait_workers(&c, 1);
    let (pts, s) = (points(40, 6), spec(4, 36, 3, 2));
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &pts, &s);
    assert!(gate.wait_held(LIMIT));
    let late = worker(&c.url(), "late", None);
    wait_workers(&c, 2);
    gate.open();
    assert_same_as_local(&mut client, &id, &pts, &s);
    assert!(late.epochs_run() > 0);
    let events = assert_cluster_events_are_counted_and_only_sent_when_asked(&mut client, &id);
    let moved: Vec<(usize, &Vec<IslandMove>)> = events
        .iter()
        .enumerate()
        .filter_map(|(k, e)| match &e.kind {
            Some(EventKind::IslandsMoved(m)) => Some((k, m)),
            _ => None,
        })
        .collect();
    assert!(!moved.is_empty(), "{events:?}");
    let (at, first_move) = moved[0];
    assert!(!first_move.is_empty());
    assert!(first_move.iter().all(|m| m.from_worker == "first" && m.to_worker == "late"), "{first_move:?}");
    // The moved islands' next epoch is answered by the late worker (the
    // progress right after the event is the epoch that was just finished).
    let next = events[at..].iter().filter_map(progress_of).nth(1).expect("two progresses after the move");
    for m in first_move {
        assert_eq!(next.islands[m.island as usize].worker, "late", "{next:?}");
    }
    assert!(events.iter().all(|e| !matches!(e.kind, Some(EventKind::WorkerLost { .. }))));
}

#[test]
fn a_restarted_coordinator_records_coordinator_restarted_with_the_epoch_it_resumed_from() {
    let dir = tempfile::tempdir().unwrap();
    let first = Coordinator::start(config(dir.path())).unwrap();
    let addr = first.addr();
    let gate = Gate::new();
    let _held = worker(&first.url(), "held", Some(Fault::Hold { epoch: 3, gate: gate.clone() }));
    wait_workers(&first, 1);
    let (pts, s) = (points(40, 5), spec(2, 18, 3, 21));
    let mut client = Client::connect(&first.url(), None).unwrap();
    let id = submit(&mut client, &pts, &s);
    assert!(gate.wait_held(LIMIT));
    eventually("epoch 2 to be committed", || client.job(&id).unwrap().epoch == 3);
    drop(client);
    first.shutdown();
    let mut second = None;
    eventually("the address to be free again", || {
        let mut cfg = config(dir.path());
        cfg.listen = addr;
        second = Coordinator::start(cfg).ok();
        second.is_some()
    });
    let second = second.unwrap();
    gate.open();
    let mut client = Client::connect(&second.url(), None).unwrap();
    assert_same_as_local(&mut client, &id, &pts, &s);
    let events = assert_cluster_events_are_counted_and_only_sent_when_asked(&mut client, &id);
    let restarts: Vec<(usize, u64)> = events
        .iter()
        .enumerate()
        .filter_map(|(k, e)| match &e.kind {
            Some(EventKind::CoordinatorRestarted { resumed_epoch }) => Some((k, *resumed_epoch)),
            _ => None,
        })
        .collect();
    assert_eq!(restarts.len(), 1, "{events:?}");
    let (at, epoch) = restarts[0];
    assert_eq!(epoch, 3);
    // Right after the last epoch the first coordinator committed.
    assert_eq!(progress_of(&events[at - 1]).map(|p| p.epoch), Some(3), "{:?}", events[at - 1]);
}

fn held_worker_with_token(url: &str, name: &str, gate: &Gate) -> Worker {
    let mut wc = WorkerConfig::new(url);
    wc.threads = 1;
    wc.name = name.into();
    wc.reconnect_min = Duration::from_millis(20);
    wc.reconnect_max = Duration::from_millis(200);
    wc.token = Some("worker-a".into());
    wc.fault = Some(Fault::Hold { epoch: 1, gate: gate.clone() });
    Worker::start(wc).unwrap()
}

#[test]
fn list_workers_counts_every_island_and_names_only_those_the_caller_may_see() {
    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    tokens(&mut cfg);
    let c = Coordinator::start(cfg).unwrap();
    let gate = Gate::new();
    let _y = held_worker_with_token(&c.url(), "y", &gate);
    let _x = held_worker_with_token(&c.url(), "x", &gate);
    wait_workers(&c, 2);
    let mut alice = Client::connect(&c.url(), Some("client-a")).unwrap();
    let mut bob = Client::connect(&c.url(), Some("client-b")).unwrap();
    let mut root = Client::connect(&c.url(), Some("client-root")).unwrap();
    let pts = points(25, 9);
    let a_job = submit(&mut alice, &pts, &spec(2, 30, 1, 4));
    let b_job = submit(&mut bob, &pts, &spec(3, 30, 1, 4));
    assert!(gate.wait_held(LIMIT));
    eventually("every island assigned", || c.snapshot().workers.iter().map(|w| w.islands.len()).sum::<usize>() == 5);
    eventually("an epoch answered", || root.workers().unwrap().iter().any(|w| w.epochs_done > 0));
    let all = root.workers().unwrap();
    assert_eq!(all.iter().map(|w| w.name.as_str()).collect::<Vec<_>>(), ["x", "y"], "sorted by name");
    assert_eq!(all.iter().map(|w| w.islands_held).sum::<u32>(), 5);
    assert_eq!(all.iter().map(|w| w.islands.len()).sum::<usize>(), 5, "an admin sees every island");
    for w in &all {
        assert_eq!(w.threads, 1);
        assert_eq!(w.islands_held as usize, w.islands.len());
        assert!(w.attached_unix_ms > 0 && w.last_heartbeat_unix_ms >= w.attached_unix_ms, "{w:?}");
    }
    for (client, job, n) in [(&mut alice, &a_job, 2), (&mut bob, &b_job, 3)] {
        let seen = client.workers().unwrap();
        assert_eq!(
            seen.iter().map(|w| w.islands_held).collect::<Vec<_>>(),
            all.iter().map(|w| w.islands_held).collect::<Vec<_>>()
        );
        let named: Vec<&(String, u32)> = seen.iter().flat_map(|w| &w.islands).collect();
        assert_eq!(named.len(), n, "{seen:?}");
        assert!(named.iter().all(|(j, _)| j == job), "only the caller's own job: {seen:?}");
    }
    root.cancel(&a_job).unwrap();
    root.cancel(&b_job).unwrap();
    gate.open();
}

/// The request of a job on `points` (with their heights and check points) in `domain`.
fn request_in(points: &PointSet, domain: Option<&DomainSpec>, spec: &RunSpec) -> v1::SubmitJobRequest {
    v1::SubmitJobRequest { geometry: trivolve_proto::geometry_of(points, domain), ..request(points, spec) }
}

/// `trivolve optimize`'s run of `region` (its islands seed their own Delaunay member).
fn local_in(region: Region<'_>, s: &RunSpec) -> RunResult {
    let stop = StopFlag::new();
    LocalRun::fresh(region, s, vec![Vec::new(); s.archipelago.islands], &stop).run(&stop, |_, _| {}).0
}

/// The job of `req` on one worker, then on two of which one dies mid-job
/// (before reporting epoch 2): both results are `local`'s, bit for bit.
/// Returns the last result.
fn on_one_and_two_workers_and_after_a_loss(req: &v1::SubmitJobRequest, local: &RunResult) -> JobResult {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let _w = worker(&c.url(), "w", None);
    wait_workers(&c, 1);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = client.submit_request(req.clone()).unwrap();
    assert!(client.job(&id).unwrap().has_geometry);
    assert_same_as(&mut client, &id, local);
    drop(c);

    let dir = tempfile::tempdir().unwrap();
    let mut cfg = config(dir.path());
    cfg.checkpoint_interval = 100; // the lost islands restart fresh and replay: the geometry travels again
    let c = Coordinator::start(cfg).unwrap();
    let a = worker(&c.url(), "a", None);
    let b = worker(&c.url(), "b", Some(Fault::DieBeforeReporting { epoch: 2 }));
    wait_workers(&c, 2);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = client.submit_request(req.clone()).unwrap();
    assert_same_as(&mut client, &id, local);
    assert!(b.is_dead(), "the faulty worker died");
    assert!(a.replays() >= 1, "{} replays", a.replays());
    client.result(&id).unwrap()
}

#[test]
fn a_terrain_job_on_a_domain_equals_the_local_run_on_one_and_two_workers_and_keeps_every_constraint() {
    let (points, domain, cdt) = example_domain();
    let s = RunSpec { objective: Objective::parse("0.5*abn + 0.5*mw").unwrap(), ..spec(2, 12, 3, 6) };
    let local = local_in(Region::Domain(&cdt), &s);
    let r = on_one_and_two_workers_and_after_a_loss(&request_in(&points, Some(&domain), &s), &local);
    r.mesh.validate().expect("a valid triangulation of the domain");
    let kept = r.mesh.domain().expect("the result carries its domain");
    assert_eq!(kept.segments(), cdt.domain().unwrap().segments(), "every constrained edge");
    assert_eq!(kept.holes(), cdt.domain().unwrap().holes());
    assert_eq!(r.mesh.points().heights(), points.heights(), "the heights come back");
}

#[test]
fn a_job_with_check_points_equals_the_local_run_on_one_and_two_workers() {
    let points = example_terrain();
    let s = RunSpec { objective: Objective::parse("0.5*ipe + 0.5*mw").unwrap(), ..spec(2, 12, 3, 8) };
    let local = local_in(Region::Hull(&points), &s);
    let r = on_one_and_two_workers_and_after_a_loss(&request_in(&points, None, &s), &local);
    assert_eq!(r.mesh.points().check_points().map(|c| c.len()), Some(100));
}

#[test]
fn a_bad_geometry_is_refused_naming_the_field_and_nothing_is_stored() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let mut client = Client::connect(&c.url(), None).unwrap();
    let (points, domain, _) = example_domain();
    let terrain = RunSpec { objective: Objective::parse("abn").unwrap(), ..spec(2, 6, 3, 1) };
    let refused = |client: &mut Client, req: v1::SubmitJobRequest| {
        let e = client.submit_request(req).unwrap_err();
        assert_eq!(e.code(), Some(tonic::Code::InvalidArgument), "{e}");
        message(&e).to_string()
    };
    // Crossing segments: the square's diagonals (vertices 0-2 and 1-3).
    let mut req = request_in(&points, Some(&domain), &terrain);
    req.geometry.as_mut().unwrap().domain.as_mut().unwrap().segments.extend([0, 2, 1, 3]);
    let m = refused(&mut client, req);
    assert!(m.starts_with("geometry.domain.segments: ") && m.contains("crosses"), "{m}");
    let mut req = request_in(&points, Some(&domain), &terrain);
    req.geometry.as_mut().unwrap().heights.pop();
    let m = refused(&mut client, req);
    assert!(m.starts_with("geometry.heights: "), "{m}");
    // A check point in a hole (the square [2, 4] x [2, 4]) is outside the domain.
    let mut req = request_in(&points, Some(&domain), &terrain);
    req.geometry.as_mut().unwrap().check_points_xyz = vec![3.0, 3.0, 0.0];
    let m = refused(&mut client, req);
    assert!(m.starts_with("geometry.check_points_xyz: ") && m.contains("outside"), "{m}");
    // A terrain criterion without heights.
    let bare = PointSet::new(points.points().to_vec()).unwrap().points;
    let m = refused(&mut client, request(&bare, &terrain));
    assert!(m.starts_with("spec.objective: ") && m.contains("abn"), "{m}");
    // Greedy and MWT members triangulate the hull.
    let (_, _, mut req) = seeded_job(&points, &spec(2, 6, 3, 1), "delaunay,greedy");
    req.geometry = trivolve_proto::geometry_of(&points, Some(&domain));
    let m = refused(&mut client, req);
    assert!(m.starts_with("spec.initial: "), "{m}");
    assert_eq!(client.list(10, "", None).unwrap().jobs.len(), 0, "nothing is stored");
}

#[test]
fn a_renumbered_job_equals_the_local_run_on_one_and_two_workers_and_answers_in_the_numbering_submitted() {
    let points = example_terrain();
    let s = RunSpec {
        objective: Objective::parse("0.4*ipe + 0.3*abn + 0.3*mw").unwrap(),
        vertex_order: VertexOrder::Hilbert,
        ..spec(2, 12, 3, 9)
    };
    // `trivolve optimize` renumbers the same way (`Plan::execute`): the islands
    // work on the renumbered points, the best comes back in the input's numbering.
    let (working, renumbering) = OwnedRegion::hull(points.clone()).numbered(VertexOrder::Hilbert).unwrap();
    let renumbering = renumbering.expect("a renumbering");
    let mut local = local_in(working.region(), &s);
    let internal_best = local.best.tri.clone();
    local.best.tri = renumbering.to_input(local.best.tri, &points).unwrap();
    assert_ne!(local.best.tri.triangles(), internal_best.triangles(), "the numberings differ");
    let r = on_one_and_two_workers_and_after_a_loss(&request_in(&points, None, &s), &local);
    assert_mesh_of(&r, &points);
    assert_eq!(r.mesh.points().heights(), points.heights());
    // The reported cost is the cost of the mesh returned, to the bit.
    let problem = s.problem(&trivolve_geom::delaunay(&points));
    assert_eq!(trivolve_evolve::Problem::cost(&problem, &r.mesh).to_bits(), r.cost.to_bits());
}

#[test]
fn a_renumbered_job_on_a_domain_or_a_front_is_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let mut client = Client::connect(&c.url(), None).unwrap();
    let (points, domain, _) = example_domain();
    let s = RunSpec { vertex_order: VertexOrder::Hilbert, ..spec(2, 6, 3, 1) };
    let e = client.submit_request(request_in(&points, Some(&domain), &s)).unwrap_err();
    assert_eq!(e.code(), Some(tonic::Code::InvalidArgument), "{e}");
    assert!(message(&e).starts_with("spec.vertex_order: HILBERT numbers the points of a convex hull"), "{e}");
    let mut req = request(&points, &s);
    req.spec.as_mut().unwrap().pareto = Some(v1::Pareto {
        criteria: ["mw", "mamis"].iter().map(|c| v1::Term { criterion: c.to_string(), ..Default::default() }).collect(),
        ..Default::default()
    });
    let e = client.submit_request(req).unwrap_err();
    assert!(message(&e).starts_with("spec.vertex_order: not with spec.pareto"), "{e}");
    assert!(client.list(10, "", None).unwrap().jobs.is_empty(), "nothing is stored");
}
