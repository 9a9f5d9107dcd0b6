//! A data directory written by an earlier release opens, and its running
//! job resumes to the result of the same job run without interruption;
//! a data directory of a newer release is refused.
//!
//! `fixtures/v3-sigkilled/` is a store of schema version 3 (blobs without
//! envelopes, the driver postcard-encoded), taken from a coordinator of the
//! commit its README names that was SIGKILLed while job-2 ran; job-1, the
//! same job, had finished uninterrupted before. `fixtures/v4/` is a store of
//! schema version 4 (before the `geometry` table) holding the same two jobs,
//! made by `fixtures/make-v4.sh` (its README says how). Every wait is
//! bounded; nothing asserted depends on timing.

use std::path::{Path, PathBuf};
use std::thread::sleep;
use std::time::{Duration, Instant};

use prost::Message;
use rusqlite::Connection;
use trivolve_baselines::island_members;
use trivolve_cluster::store::{BlobKind, NewerPart, StoreError, SCHEMA_VERSION};
use trivolve_cluster::{Client, ClusterError, Coordinator, CoordinatorConfig, JobState, JobView, Worker, WorkerConfig};
use trivolve_evolve::{LocalRun, StopFlag};
use trivolve_geom::DuplicatePolicy;
use trivolve_proto::v1;
use trivolve_proto::{point_set_from_proto, triangles_from_proto};

const LIMIT: Duration = Duration::from_secs(120);

const V3: &str = "v3-sigkilled";
const V4: &str = "v4";

/// A copy of fixture `name`'s store files in `to` (the fixture stays as committed).
fn copy_fixture_of(name: &str, to: &Path) {
    let fixture = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name);
    std::fs::create_dir_all(to).unwrap();
    for file in ["trivolve.db", "trivolve.db-wal", "trivolve.db-shm", "trivolve.store"] {
        let from = fixture.join(file);
        if from.exists() {
            std::fs::copy(&from, to.join(file)).unwrap();
        }
    }
}

/// A copy of the version-3 fixture in `to`.
fn copy_fixture(to: &Path) {
    copy_fixture_of(V3, to);
}

fn config(dir: &Path) -> CoordinatorConfig {
    let mut c = CoordinatorConfig::new("127.0.0.1:0".parse().unwrap(), dir);
    c.heartbeat_interval = Duration::from_millis(200);
    c.checkpoint_interval = 2;
    c
}

fn worker(url: &str) -> Worker {
    let mut c = WorkerConfig::new(url);
    c.threads = 1;
    c.name = "upgrade".into();
    c.reconnect_min = Duration::from_millis(20);
    c.reconnect_max = Duration::from_millis(200);
    Worker::start(c).unwrap()
}

fn wait_done(client: &mut Client, id: &str) -> JobView {
    let deadline = Instant::now() + LIMIT;
    loop {
        let job = client.job(id).unwrap();
        if job.state.is_terminal() {
            return job;
        }
        assert!(Instant::now() < deadline, "{id} did not finish: {job:?}");
        sleep(Duration::from_millis(20));
    }
}

/// `GetResult` with the statistics, as the coordinator sends it.
fn wire_result(url: &str, id: &str) -> v1::JobResult {
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    rt.block_on(async {
        let mut jobs = v1::jobs_client::JobsClient::connect(url.to_string()).await.unwrap();
        let req = v1::GetResultRequest { job_id: id.to_string(), include_stats: true };
        jobs.get_result(req).await.unwrap().into_inner()
    })
}

/// The fixture as committed: schema version 3, job-1 finished, job-2 running
/// after some epochs (what the test below relies on, checked first).
/// Every job of a store as (id, state code, epochs done, whether a driver is stored).
fn jobs_of(conn: &Connection) -> Vec<(i64, i32, i64, bool)> {
    conn.prepare("SELECT id, state, epoch, driver IS NOT NULL FROM jobs ORDER BY id")
        .unwrap()
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap()
}

#[test]
fn the_fixture_is_a_version_3_store_killed_while_its_second_job_ran() {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture(dir.path());
    let conn = Connection::open(dir.path().join("trivolve.db")).unwrap();
    let version: i64 = conn.pragma_query_value(None, "user_version", |r| r.get(0)).unwrap();
    assert_eq!(version, 3);
    let jobs = jobs_of(&conn);
    assert_eq!(jobs.len(), 2, "{jobs:?}");
    assert_eq!(jobs[0].1, JobState::Succeeded.code(), "{jobs:?}");
    assert_eq!(jobs[1].1, JobState::Running.code(), "{jobs:?}");
    assert!(jobs[1].2 >= 1 && jobs[1].3, "job-2 has finished epochs and a stored driver: {jobs:?}");
    let checkpoints: i64 =
        conn.query_row("SELECT COUNT(*) FROM checkpoints WHERE job_id = 2", [], |r| r.get(0)).unwrap();
    assert!(checkpoints > 0, "job-2 has checkpoints to resume from");
}

#[test]
fn a_job_running_when_an_earlier_release_was_sigkilled_resumes_to_its_uninterrupted_result() {
    resumes_to_the_uninterrupted_result(V3);
}

/// Fixture `name` opened by this build: job-2 resumes from its checkpoints
/// (no epoch run again) to job-1's result, the same bytes on the wire, which
/// are `trivolve optimize`'s; the store is then of this build's schema.
fn resumes_to_the_uninterrupted_result(name: &str) {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture_of(name, dir.path());
    let coordinator = Coordinator::start(config(dir.path())).unwrap();
    let worker = worker(&coordinator.url());
    let mut client = Client::connect(&coordinator.url(), None).unwrap();

    let resumed = wait_done(&mut client, "job-2");
    assert_eq!(resumed.state, JobState::Succeeded, "{resumed:?}");
    // Resumed, not restarted: both islands came back from their checkpoints
    // after epoch 2, and no epoch before them ran again.
    assert_eq!(worker.restores(), 2);
    assert_eq!(worker.replays(), 0);
    let uninterrupted = client.job("job-1").unwrap();
    assert_eq!(resumed.spec, uninterrupted.spec, "the same job");
    assert_eq!(resumed.generation, uninterrupted.generation);

    // The results, statistics included, are the same bytes.
    // As sent, so the comparison is of the bytes on the wire.
    let unbroken = wire_result(&coordinator.url(), "job-1");
    let mut after = wire_result(&coordinator.url(), "job-2");
    assert!(client.result_with("job-2", true).is_ok(), "a result the client accepts");
    assert!(unbroken.complete && after.complete);
    assert!(!after.islands.is_empty(), "statistics of every generation");
    after.job_id = unbroken.job_id.clone();
    assert_eq!(after.cost.to_bits(), unbroken.cost.to_bits(), "cost {} vs {}", after.cost, unbroken.cost);
    assert_eq!(after, unbroken);
    assert_eq!(after.encode_to_vec(), unbroken.encode_to_vec());

    // And they are `trivolve optimize`'s, run here from the stored points and spec.
    let job_spec = resumed.spec.clone().unwrap();
    let (spec, initial) = (job_spec.run, job_spec.initial);
    let points = point_set_from_proto(after.points.as_ref().unwrap(), DuplicatePolicy::Refuse).unwrap();
    let members: Vec<_> = island_members(&points, &initial).unwrap().into_iter().map(|(_, t)| t).collect();
    let stop = StopFlag::new();
    let (local, _) =
        LocalRun::fresh(&points, &spec, vec![members; spec.archipelago.islands], &stop).run(&stop, |_, _| {});
    assert_eq!(after.cost.to_bits(), local.best.cost.to_bits());
    assert_eq!(triangles_from_proto(after.mesh.as_ref().unwrap()).unwrap(), local.best.tri.triangles());
    assert_eq!(after.island as usize, local.best_island);
    assert_eq!(after.generation, local.generations);
    coordinator.shutdown();

    // The store is now of this build's schema.
    let conn = Connection::open(dir.path().join("trivolve.db")).unwrap();
    let version: i64 = conn.pragma_query_value(None, "user_version", |r| r.get(0)).unwrap();
    assert_eq!(version, SCHEMA_VERSION);
}

/// The store error a coordinator refused to start with.
fn refusal(dir: &Path) -> StoreError {
    match Coordinator::start(config(dir)) {
        Err(ClusterError::Store(e)) => e,
        Err(e) => panic!("refused for another reason: {e}"),
        Ok(_) => panic!("a newer store was opened"),
    }
}

#[test]
fn a_data_directory_of_a_newer_release_is_refused_and_left_as_it_is() {
    // The fixture, upgraded by this build, then as a newer one would leave it.
    let dir = tempfile::tempdir().unwrap();
    copy_fixture(dir.path());
    Coordinator::start(config(dir.path())).unwrap().shutdown();
    let db = dir.path().join("trivolve.db");

    let conn = Connection::open(&db).unwrap();
    conn.pragma_update(None, "user_version", SCHEMA_VERSION + 1).unwrap();
    drop(conn);
    let e = refusal(dir.path());
    let msg = e.to_string();
    assert!(matches!(e, StoreError::Newer { found: NewerPart::Schema { .. }, .. }), "{msg}");
    assert!(msg.contains(&format!("schema version {} is newer than this build's {SCHEMA_VERSION}", SCHEMA_VERSION + 1)));
    assert!(msg.contains("trivolve.db") && msg.contains("written by a newer trivolve"), "{msg}");

    // The schema this build knows, but one blob in an encoding it does not.
    let conn = Connection::open(&db).unwrap();
    conn.pragma_update(None, "user_version", SCHEMA_VERSION).unwrap();
    let newer = BlobKind::Checkpoint.current() + 1;
    let mut blob: Vec<u8> =
        conn.query_row("SELECT data FROM checkpoints WHERE job_id = 2 LIMIT 1", [], |r| r.get(0)).unwrap();
    assert_eq!(&blob[..4], b"TVB\x04", "the migration put the checkpoint in its envelope");
    blob[4] = newer;
    conn.execute("UPDATE checkpoints SET data = ?1 WHERE job_id = 2", [&blob]).unwrap();
    drop(conn);
    let before = std::fs::read(&db).unwrap();
    let e = refusal(dir.path());
    let msg = e.to_string();
    assert!(matches!(e, StoreError::Newer { found: NewerPart::Blob(_), .. }), "{msg}");
    assert!(
        msg.contains(&format!(
            "job-2: the stored island checkpoint is in encoding version {newer}, newer than this build's"
        )),
        "{msg}"
    );
    assert_eq!(std::fs::read(&db).unwrap(), before, "left as it was");
}

/// Every blob of the store in `dir`, by table and key, read as stored.
fn blobs(dir: &Path) -> Vec<(String, String, Vec<u8>)> {
    let conn = Connection::open(dir.join("trivolve.db")).unwrap();
    let mut out = Vec::new();
    for (table, key, column) in [
        ("jobs", "id", "spec"),
        ("jobs", "id", "driver"),
        ("points", "job_id", "xy"),
        ("checkpoints", "job_id || '/' || island", "data"),
        ("inputs", "job_id || '/' || island || '/' || epoch", "data"),
        ("island_best", "job_id || '/' || island", "member"),
        ("events", "job_id || '/' || seq", "data"),
        ("stats", "job_id || '/' || island || '/' || epoch", "data"),
        ("seeds", "job_id || '/' || member", "mesh"),
        ("results", "job_id", "member"),
    ] {
        let sql = format!("SELECT CAST({key} AS TEXT), {column} FROM {table} WHERE {column} IS NOT NULL ORDER BY 1");
        let mut st = conn.prepare(&sql).unwrap();
        let rows = st.query_map([], |r| Ok((format!("{table}.{column}"), r.get(0)?, r.get(1)?))).unwrap();
        out.extend(rows.map(Result::unwrap));
    }
    out
}

/// The committed schema-4 fixture as `make-v4.sh` describes it: version 4,
/// no `geometry` table, job-1 finished with a result, job-2 running with a
/// driver and checkpoints.
#[test]
fn the_v4_fixture_is_a_version_4_store_with_a_finished_job_and_a_running_one() {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture_of(V4, dir.path());
    let conn = Connection::open(dir.path().join("trivolve.db")).unwrap();
    let version: i64 = conn.pragma_query_value(None, "user_version", |r| r.get(0)).unwrap();
    assert_eq!(version, 4);
    let tables: i64 =
        conn.query_row("SELECT COUNT(*) FROM sqlite_master WHERE name = 'geometry'", [], |r| r.get(0)).unwrap();
    assert_eq!(tables, 0, "schema 4 has no geometry table");
    let jobs = jobs_of(&conn);
    assert_eq!(jobs.len(), 2, "{jobs:?}");
    assert_eq!(jobs[0].1, JobState::Succeeded.code(), "{jobs:?}");
    assert_eq!(jobs[1].1, JobState::Running.code(), "{jobs:?}");
    assert!(jobs[1].2 >= 1 && jobs[1].3, "job-2 has finished epochs and a stored driver: {jobs:?}");
    let results: i64 = conn.query_row("SELECT COUNT(*) FROM results WHERE job_id = 1", [], |r| r.get(0)).unwrap();
    assert_eq!(results, 1, "job-1's result");
    drop(conn);
    let stored = blobs(dir.path());
    assert!(stored.iter().all(|(_, _, b)| b.starts_with(b"TVB")), "schema 4 seals every blob in its envelope");
}

/// Today's store opens the schema-4 fixture: schema 5, every blob the same
/// bytes, the jobs, results and seeds read back, no geometry; and job-2
/// resumes to job-1's result.
#[test]
fn a_version_4_store_opens_with_every_job_result_and_blob_intact_and_its_running_job_resumes() {
    let dir = tempfile::tempdir().unwrap();
    copy_fixture_of(V4, dir.path());
    let before = blobs(dir.path());
    let store = trivolve_cluster::store::Store::open_checked(dir.path(), false, 0).unwrap();
    let jobs = store.list_jobs(None, 10, None, None).unwrap();
    assert_eq!(
        jobs.iter().map(|j| (j.id, j.state)).collect::<Vec<_>>(),
        [(2, JobState::Running), (1, JobState::Succeeded)]
    );
    for j in &jobs {
        assert!(!j.has_geometry, "a job of schema 4 has bare points");
        assert_eq!(store.geometry(j.id).unwrap(), None);
        assert_eq!(store.points(j.id).unwrap().len(), 30);
    }
    assert!(!store.seeds(2).unwrap().is_empty(), "job-2's seeded members (Delaunay, greedy, MWT)");
    let result = store.result(1).unwrap().expect("job-1's result");
    let member = v1::Member::decode(result.member.as_slice()).unwrap();
    assert_eq!(member.cost.to_bits(), result.cost.to_bits(), "the stored result reads back");
    assert!(store.result(2).unwrap().is_none(), "job-2 has not finished");
    drop(store);
    assert_eq!(blobs(dir.path()), before, "the migration leaves every blob as it was");
    let conn = Connection::open(dir.path().join("trivolve.db")).unwrap();
    let version: i64 = conn.pragma_query_value(None, "user_version", |r| r.get(0)).unwrap();
    assert_eq!(version, SCHEMA_VERSION);
    drop(conn);
    resumes_to_the_uninterrupted_result(V4);
}
