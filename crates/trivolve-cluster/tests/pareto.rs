//! Pareto jobs on a real coordinator and real workers on 127.0.0.1: the
//! front a job returns is, bit for bit, `optimize_pareto`'s with the same
//! spec and seed, on any number of workers, after a worker dies mid-job and
//! after the coordinator restarts mid-job; a worker that forges a Pareto
//! answer is dropped. Every wait is bounded; faults fire at chosen epochs.

use std::path::Path;
use std::sync::Arc;
use std::thread::sleep;
use std::time::{Duration, Instant};

use trivolve_baselines::{greedy, Seed, SeedList};
use trivolve_cluster::job::EventKind;
use trivolve_cluster::{
    Client, Coordinator, CoordinatorConfig, Fault, Front, Gate, JobSpec, JobState, NewJob, ParetoCriteria, Worker,
    WorkerConfig,
};
use trivolve_criteria::{Criterion, Objective, Term};
use trivolve_evolve::pareto::{optimize_pareto, Criteria, ParetoMember, ParetoSpec, Selection};
use trivolve_evolve::{ArchipelagoSpec, EvolveSpec, Region, RunSpec, StopFlag, Termination, Topology};
use trivolve_geom::{delaunay, generate, DomainSpec, PointSet};
use trivolve_proto::v1;

mod common;

const LIMIT: Duration = Duration::from_secs(180);

fn points(n: usize, seed: u64) -> PointSet {
    PointSet::new(generate::uniform(n, seed)).unwrap().points
}

fn terms() -> Vec<Term> {
    vec![Term::new(Criterion::Mw), Term::new(Criterion::Mamis)]
}

/// A Pareto job of `islands` islands, `generations` in epochs of `interval`,
/// Delaunay and greedy seeded (as `--preset default` seeds a front).
fn job_spec(islands: usize, generations: u64, interval: u64, seed: u64, selection: Selection) -> JobSpec {
    job_spec_of(terms(), &[Seed::Delaunay, Seed::Greedy], islands, generations, interval, seed, selection)
}

/// A Pareto job of `criteria` with the seeded members `seeds` (on a domain
/// Delaunay alone, as `trivolve optimize --pareto` seeds it there).
fn job_spec_of(
    criteria: Vec<Term>,
    seeds: &[Seed],
    islands: usize,
    generations: u64,
    interval: u64,
    seed: u64,
    selection: Selection,
) -> JobSpec {
    let run = RunSpec {
        objective: Objective::parse("0.6*mw + 0.4*mamis").unwrap(),
        evolve: EvolveSpec { population: 10, seed_delaunay: true, ..EvolveSpec::default() },
        archipelago: ArchipelagoSpec { islands, migration_interval: interval, migrants: 2, topology: Topology::Ring },
        termination: Termination::generations(generations),
        seed,
        vertex_order: trivolve_evolve::VertexOrder::Input,
    };
    let initial = SeedList::new(seeds.to_vec(), &run.objective).unwrap();
    JobSpec { run, initial, pareto: Some(ParetoCriteria { terms: criteria, selection }) }
}

/// `optimize_pareto` of the job, as `trivolve optimize --pareto` runs it:
/// each front member's raw values (bits) and triangles.
fn local_front(points: &PointSet, spec: &JobSpec) -> Vec<(Vec<u64>, Vec<[u32; 3]>)> {
    local_front_in(Region::Hull(points), spec)
}

/// [`local_front`] on `region`: the criteria normalized by its Delaunay
/// triangulation (a domain's constrained one), greedy seeded when the job
/// lists it (on a hull only).
fn local_front_in(region: Region<'_>, spec: &JobSpec) -> Vec<(Vec<u64>, Vec<[u32; 3]>)> {
    let p: ParetoSpec = spec.pareto_spec().unwrap();
    let terms = spec.pareto.as_ref().unwrap().terms.clone();
    let criteria = Arc::new(Criteria::new(terms, &region.delaunay()).unwrap());
    let seeded = match spec.initial.contains(Seed::Greedy) {
        true => vec![greedy(region.points()).unwrap()],
        false => Vec::new(),
    };
    let r = optimize_pareto(region, criteria, &p, &seeded, &StopFlag::new(), |_| {});
    r.front.iter().map(key).collect()
}

fn key(m: &ParetoMember) -> (Vec<u64>, Vec<[u32; 3]>) {
    (m.raw.iter().map(|v| v.to_bits()).collect(), m.tri.triangles().to_vec())
}

fn config(dir: &Path) -> CoordinatorConfig {
    let mut c = CoordinatorConfig::new("127.0.0.1:0".parse().unwrap(), dir);
    c.heartbeat_interval = Duration::from_millis(200);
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

fn eventually(what: &str, mut cond: impl FnMut() -> bool) {
    let deadline = Instant::now() + LIMIT;
    while !cond() {
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        sleep(Duration::from_millis(20));
    }
}

fn submit(client: &mut Client, points: &PointSet, spec: &JobSpec) -> String {
    submit_in(client, points, None, spec)
}

fn submit_in(client: &mut Client, points: &PointSet, domain: Option<&DomainSpec>, spec: &JobSpec) -> String {
    client.submit(&NewJob { points, domain, spec, merge_duplicates: false, name: "front" }).unwrap()
}

/// Waits for the job to succeed; its front.
fn cluster_result(client: &mut Client, id: &str) -> Front {
    eventually(&format!("{id} to finish"), || client.job(id).unwrap().state.is_terminal());
    let job = client.job(id).unwrap();
    assert_eq!(job.state, JobState::Succeeded, "{job:?}");
    let r = client.result(id).unwrap();
    assert!(r.complete);
    r.front.expect("a Pareto job's result is a front")
}

/// Waits for the job to succeed; its front, keyed as [`local_front`].
fn cluster_front(client: &mut Client, id: &str) -> Vec<(Vec<u64>, Vec<[u32; 3]>)> {
    let front = cluster_result(client, id);
    assert_eq!(front.criteria, ["mw", "mamis"]);
    keys(&front)
}

fn keys(front: &Front) -> Vec<(Vec<u64>, Vec<[u32; 3]>)> {
    front
        .members
        .iter()
        .map(|m| (m.values.iter().map(|v| v.to_bits()).collect(), m.mesh.triangles().to_vec()))
        .collect()
}

/// The Pareto job `spec` on `points` in `domain`, on one worker and then on
/// two of which one dies before reporting epoch 2: both fronts are
/// `local`'s bit for bit. Returns the last front.
fn front_on_one_and_two_workers_and_after_a_loss(
    points: &PointSet,
    domain: Option<&DomainSpec>,
    spec: &JobSpec,
    local: &[(Vec<u64>, Vec<[u32; 3]>)],
) -> Front {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let _w = worker(&c.url(), "w", None);
    eventually("the worker", || c.snapshot().workers.len() == 1);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit_in(&mut client, points, domain, spec);
    assert!(client.job(&id).unwrap().has_geometry);
    assert_eq!(keys(&cluster_result(&mut client, &id)), local, "on one worker");
    drop(c);

    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let a = worker(&c.url(), "a", None);
    let b = worker(&c.url(), "b", Some(Fault::DieBeforeReporting { epoch: 2 }));
    eventually("both workers", || c.snapshot().workers.len() == 2);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit_in(&mut client, points, domain, spec);
    let front = cluster_result(&mut client, &id);
    assert_eq!(keys(&front), local, "on two workers, one lost");
    assert!(b.is_dead(), "the faulty worker died");
    assert!(a.restores() + a.replays() >= 1, "the lost islands came back");
    front
}

#[test]
fn a_pareto_job_on_a_domain_is_the_local_front_on_one_and_two_workers_and_keeps_every_constraint() {
    let (points, domain, cdt) = common::example_domain();
    let spec = job_spec_of(terms(), &[Seed::Delaunay], 2, 8, 3, 11, Selection::Crowding);
    let local = local_front_in(Region::Domain(&cdt), &spec);
    let front = front_on_one_and_two_workers_and_after_a_loss(&points, Some(&domain), &spec, &local);
    assert_eq!(front.criteria, ["mw", "mamis"]);
    let wanted = cdt.domain().unwrap();
    for (i, m) in front.members.iter().enumerate() {
        // Against its domain: every segment an edge, no triangle in a hole or outside.
        m.mesh.validate().unwrap_or_else(|e| panic!("member {i}: {e}"));
        let kept = m.mesh.domain().unwrap_or_else(|| panic!("member {i} carries its domain"));
        assert_eq!(kept.segments(), wanted.segments(), "member {i}: every constrained edge");
        assert_eq!(kept.holes(), wanted.holes(), "member {i}");
    }
}

#[test]
fn a_pareto_job_on_a_terrain_with_a_height_criterion_is_the_local_front_on_one_and_two_workers() {
    let points = common::ridge();
    let criteria = vec![Term::new(Criterion::Mw), Term::new(Criterion::Abn)];
    let spec = job_spec_of(criteria, &[Seed::Delaunay, Seed::Greedy], 2, 8, 3, 12, Selection::Crowding);
    let local = local_front(&points, &spec);
    let front = front_on_one_and_two_workers_and_after_a_loss(&points, None, &spec, &local);
    assert_eq!(front.criteria, ["mw", "abn"]);
    for m in &front.members {
        assert_eq!(m.mesh.points().heights(), points.heights(), "the heights come back");
    }
}

#[test]
fn a_height_criterion_without_heights_is_refused_naming_the_criterion() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let mut client = Client::connect(&c.url(), None).unwrap();
    let criteria = vec![Term::new(Criterion::Mw), Term::new(Criterion::Abn)];
    let spec = job_spec_of(criteria, &[Seed::Delaunay], 1, 4, 2, 7, Selection::Crowding);
    let bare = points(20, 1);
    let e = client
        .submit(&NewJob { points: &bare, domain: None, spec: &spec, merge_duplicates: false, name: "x" })
        .unwrap_err()
        .to_string();
    assert!(e.contains("spec.pareto.criteria[1].criterion: ") && e.contains("'abn' is measured on heights"), "{e}");
    assert_eq!(client.list(10, "", None).unwrap().jobs.len(), 0, "nothing is stored");
}

#[test]
fn a_pareto_jobs_front_on_one_and_on_two_workers_is_the_local_runs_bit_for_bit() {
    let pts = points(40, 3);
    for (workers, selection) in [(1, Selection::Crowding), (2, Selection::Hypervolume)] {
        let spec = job_spec(3, 8, 3, 17, selection);
        let local = local_front(&pts, &spec);
        let dir = tempfile::tempdir().unwrap();
        let c = Coordinator::start(config(dir.path())).unwrap();
        let ws: Vec<Worker> = (0..workers).map(|i| worker(&c.url(), &format!("w{i}"), None)).collect();
        eventually("the workers", || c.snapshot().workers.len() == workers);
        let mut client = Client::connect(&c.url(), None).unwrap();
        let id = submit(&mut client, &pts, &spec);
        assert_eq!(cluster_front(&mut client, &id), local, "{workers} workers, {selection:?}");
        assert!(ws.iter().all(|w| w.epochs_run() > 0), "every worker ran islands");
        // The progress events carry the front's size and hypervolume.
        let mut progress = Vec::new();
        client
            .watch(&id, 0, |e| {
                if let Some(EventKind::Progress(p)) = &e.kind {
                    progress.push(p.clone());
                }
                true
            })
            .unwrap();
        assert_eq!(progress.len(), 3, "epochs of 3, 3 and 2 generations");
        assert_eq!(progress.last().unwrap().generation, 8);
        assert!(progress.iter().all(|p| p.front_size > 0 && p.hypervolume.is_some_and(|h| h > 0.0)));
        let stored = client.job(&id).unwrap();
        assert_eq!(stored.spec.and_then(|s| s.pareto).map(|p| p.selection), Some(selection));
        assert_eq!(stored.best_cost, None, "a front has no one best cost");
    }
}

#[test]
fn a_pareto_jobs_front_is_the_local_runs_after_a_worker_dies_mid_job() {
    let pts = points(35, 8);
    let spec = job_spec(3, 12, 3, 5, Selection::Crowding);
    let local = local_front(&pts, &spec);
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let a = worker(&c.url(), "a", None);
    let b = worker(&c.url(), "b", Some(Fault::DieBeforeReporting { epoch: 2 }));
    eventually("both workers", || c.snapshot().workers.len() == 2);
    let mut client = Client::connect(&c.url(), None).unwrap();
    let id = submit(&mut client, &pts, &spec);
    assert_eq!(cluster_front(&mut client, &id), local);
    assert!(b.is_dead(), "the faulty worker died");
    assert!(a.restores() >= 1, "its islands came back from their checkpoints");
}

#[test]
fn a_pareto_job_resumes_after_the_coordinator_restarts_mid_job() {
    let pts = points(35, 9);
    let spec = job_spec(2, 15, 3, 23, Selection::Crowding);
    let local = local_front(&pts, &spec);
    let dir = tempfile::tempdir().unwrap();
    let first = Coordinator::start(config(dir.path())).unwrap();
    let (addr, url) = (first.addr(), first.url());
    let gate = Gate::new();
    let held = worker(&url, "held", Some(Fault::Hold { epoch: 3, gate: gate.clone() }));
    eventually("the worker", || first.snapshot().workers.len() == 1);
    let mut client = Client::connect(&url, None).unwrap();
    let id = submit(&mut client, &pts, &spec);
    assert!(gate.wait_held(LIMIT), "the worker reached epoch 3");
    eventually("epoch 2 to be committed", || client.job(&id).unwrap().epoch == 3);
    let running = client.result(&id).unwrap_err().to_string();
    assert!(running.contains("is a Pareto job: its front is its result once it has succeeded"), "{running}");
    drop(client);
    first.shutdown(); // abrupt: epoch 3 is lost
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
    assert_eq!(cluster_front(&mut client, &id), local);
    assert!(held.restores() >= 1, "the islands came back from the stored checkpoints");
}

/// What a forging worker changes in its answers to a Pareto job.
#[derive(Clone, Copy, Debug)]
enum Forgery {
    /// A single-objective answer (elites, statistics) to a Pareto task.
    SingleObjective,
    /// Values of three criteria for a job of two.
    CriteriaCount,
    /// The last front's values nudged by one ulp.
    FrontValues,
    /// No checkpoint.
    NoCheckpoint,
    /// A checkpoint member that is not a triangulation of the points.
    BrokenMesh,
}

/// A worker that answers every Pareto epoch with a forged report: honest
/// numbers where it can (a fresh island of the job run for real), then the
/// forgery. Returns how many answers it sent before its stream closed.
fn forging_worker(url: String, forgery: Forgery) -> std::thread::JoinHandle<u32> {
    use trivolve_proto::v1::{coordinator_message, run_epoch, worker_message};
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
        rt.block_on(async move {
            let channel = tonic::transport::Endpoint::from_shared(url).unwrap().connect().await.unwrap();
            let mut client = v1::cluster_client::ClusterClient::new(channel);
            let (tx, rx) = tokio::sync::mpsc::unbounded_channel();
            let send = |m: worker_message::Msg| tx.send(v1::WorkerMessage { msg: Some(m) }).unwrap();
            send(worker_message::Msg::Hello(v1::Hello {
                name: "forger".into(),
                threads: 1,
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
                        let criteria = Arc::new(Criteria::new(terms(), &delaunay(&pts)).unwrap());
                        let initial: Vec<_> =
                            load.initial.iter().map(|m| trivolve_proto::mesh_from_proto(&pts, m).unwrap()).collect();
                        job = Some((pts, spec, criteria, initial));
                    }
                    Some(coordinator_message::Msg::RunEpoch(run)) => {
                        let (pts, spec, criteria, initial) = job.as_ref().unwrap();
                        assert!(matches!(run.start, Some(run_epoch::Start::Fresh(_))), "the first epoch is fresh");
                        let mut island = trivolve_evolve::pareto::ParetoIsland::new(
                            pts,
                            criteria.clone(),
                            spec.evolve.clone(),
                            spec.seed,
                            run.island,
                            initial.clone(),
                            &StopFlag::new(),
                        );
                        let current = run.current.unwrap();
                        let e = island.run_epoch(&[], current.generations, run.emigrants as usize, &StopFlag::new());
                        let mut generations: Vec<v1::ParetoGeneration> = e
                            .stats
                            .iter()
                            .zip(&e.fronts)
                            .map(|(s, f)| trivolve_proto::pareto_generation_to_proto(s, f))
                            .collect();
                        let mut checkpoint = Some(trivolve_proto::pareto_checkpoint_to_proto(
                            &island.checkpoint(),
                            trivolve_proto::MeshForm::Edits,
                        ));
                        let mut done = v1::EpochDone {
                            job_id: run.job_id,
                            island: run.island,
                            task: run.task,
                            epoch: current.epoch,
                            pareto_emigrants: e
                                .emigrants
                                .iter()
                                .map(|m| trivolve_proto::triangles_to_proto(m.tri.triangles()))
                                .collect(),
                            elapsed_us: 1,
                            ..Default::default()
                        };
                        match forgery {
                            Forgery::SingleObjective => {
                                done.stats = vec![v1::GenerationStats::default(); current.generations as usize];
                            }
                            Forgery::CriteriaCount => {
                                for g in &mut generations {
                                    for v in &mut g.front {
                                        v.values.push(0.5);
                                    }
                                }
                            }
                            Forgery::FrontValues => {
                                if let Some(v) = generations.last_mut().and_then(|g| g.front.first_mut()) {
                                    v.values[0] = f64::from_bits(v.values[0].to_bits() - 1);
                                }
                            }
                            Forgery::NoCheckpoint => checkpoint = None,
                            Forgery::BrokenMesh => {
                                if let Some(cp) = checkpoint.as_mut() {
                                    cp.population[0].triangles.truncate(3);
                                }
                            }
                        }
                        done.pareto_generations = generations;
                        done.pareto_checkpoint = checkpoint;
                        send(worker_message::Msg::EpochDone(done));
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
fn a_forged_pareto_answer_drops_its_worker_and_the_front_is_the_local_one() {
    let pts = points(25, 4);
    let spec = job_spec(1, 4, 2, 7, Selection::Crowding);
    let local = local_front(&pts, &spec);
    for forgery in [
        Forgery::SingleObjective,
        Forgery::CriteriaCount,
        Forgery::FrontValues,
        Forgery::NoCheckpoint,
        Forgery::BrokenMesh,
    ] {
        let dir = tempfile::tempdir().unwrap();
        let c = Coordinator::start(config(dir.path())).unwrap();
        let forger = forging_worker(c.url(), forgery);
        eventually("the forger", || c.snapshot().workers.len() == 1);
        let mut client = Client::connect(&c.url(), None).unwrap();
        let id = submit(&mut client, &pts, &spec);
        // Its first answer gets it dropped: its stream closes, nothing is stored.
        assert_eq!(forger.join().unwrap(), 1, "{forgery:?}");
        assert!(c.snapshot().workers.is_empty(), "{forgery:?}");
        assert_eq!(client.job(&id).unwrap().epoch, 0, "{forgery:?}");
        let _honest = worker(&c.url(), "honest", None);
        assert_eq!(cluster_front(&mut client, &id), local, "{forgery:?}");
    }
}

#[test]
fn a_pareto_job_with_a_stagnation_rule_is_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let c = Coordinator::start(config(dir.path())).unwrap();
    let mut client = Client::connect(&c.url(), None).unwrap();
    let mut spec = job_spec(1, 4, 2, 7, Selection::Crowding);
    spec.run.termination.target = Some(1.0);
    let pts = points(20, 1);
    let e = client
        .submit(&NewJob { points: &pts, domain: None, spec: &spec, merge_duplicates: false, name: "x" })
        .unwrap_err()
        .to_string();
    assert!(e.contains("spec.termination.target: not with spec.pareto"), "{e}");
}
