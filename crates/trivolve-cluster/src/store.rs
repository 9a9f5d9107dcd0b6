//! The coordinator's durable state: one SQLite database (`trivolve.db`, WAL,
//! `synchronous=FULL`) in the data directory.
//!
//! What is kept, and why it is enough to resume any job after a crash:
//!
//! | table | holds |
//! |---|---|
//! | `jobs` | the job's canonical `JobSpec` (protobuf), state, counters, and the `EpochDriver` (a Pareto job's `ParetoEpochDriver`) after its last finished epoch |
//! | `points` | the job's distinct points, once (little-endian f64 pairs) |
//! | `checkpoints` | each island's latest checkpoint (`IslandCheckpoint` protobuf; a Pareto job's `ParetoCheckpoint`, every epoch) and the epoch it was taken after |
//! | `inputs` | each island's `EpochInput` (immigrants, generations) for every epoch since its checkpoint: what a replay needs |
//! | `island_best` | each island's best member so far |
//! | `events` | every `JobEvent` of every job, numbered from 1 (what `WatchJob` replays) |
//! | `results` | the final best member of a succeeded job (a Pareto job's front); never changed after |
//! | `stats` | each island's per-generation statistics of each epoch (`IslandStats` protobuf), at most [`MAX_STATS_PER_JOB`] generations per job |
//! | `seeds` | the seeded initial members the coordinator built for a running job (`Mesh` protobuf, in `JobSpec.initial` order), written when it starts |
//! | `geometry` | a job's domain, heights and check points (`JobGeometry` protobuf, indices into its distinct points); no row for bare points |
//!
//! Everything an epoch changes is written in one transaction, so the store
//! always holds the state after some whole number of epochs. Blobs are the
//! protocol's own messages (exact doubles), the points and the driver, each
//! in a versioned envelope ([`envelope`]: magic, kind, encoding version):
//! callers hand in and get back the bare messages, the store seals and
//! opens them, and the driver is stored in the store's own format.
//!
//! Only the coordinator's engine writes (one connection); readers open their
//! own connection and see committed states only (WAL).
//!
//! # Integrity and the schema version
//!
//! The engine opens the store with [`Store::open_checked`]: `PRAGMA
//! quick_check` must say `ok`, and `PRAGMA user_version` must be
//! [`SCHEMA_VERSION`] (a store older than versioning, 0 with tables, is
//! stamped). The data directory also holds a marker file
//! ([`MARKER_FILE`]) written with the database: a missing or empty
//! database beside the marker is a store that was lost, not a new one, and
//! is refused like a damaged one. Either refusal names the file and the way
//! out: restore a backup, or `--reset-store` (the old files are kept aside,
//! renamed). Later schema changes are migrations from `user_version`: one
//! mechanism (`MIGRATIONS`, run by `open_checked` in one transaction).
//! Version 2 added `jobs.owner`, the name of the client token that
//! submitted the job (`''` for jobs of a version-1 store and without tokens).
//! Version 3 added the table `seeds` (empty for the jobs of older stores,
//! which seeded Delaunay alone, built by each island). Version 4 put every
//! blob in its envelope (the migration marks each blob of an older store
//! with the version it was written in: 1 for all, the driver's being the
//! postcard of the whole `EpochDriver`). Version 5 added the table
//! `geometry` (empty for the jobs of older stores, which had bare points).
//!
//! A store written by a newer trivolve is refused, nothing changed, with
//! [`StoreError::Newer`]: a `user_version` above [`SCHEMA_VERSION`], or any
//! blob whose encoding version is above what this build writes (every
//! blob's header is checked when the store opens, so such a store never
//! gets as far as failing a job it cannot read).

use std::path::{Path, PathBuf};
use std::time::Duration;

use rusqlite::{params, Connection, OptionalExtension, Row};
use trivolve_evolve::pareto::{ParetoEpochDriver, ParetoSpec};
use trivolve_evolve::{EpochDriver, RunSpec};
use trivolve_geom::Point;

use crate::job::JobState;

pub mod envelope;

use envelope::{seal, unseal};
pub use envelope::{BlobKind, EnvelopeError};

/// A job's number in the store; shown as `job-<n>`.
pub type JobId = i64;

/// `job-<n>`.
pub fn format_job_id(id: JobId) -> String {
    format!("job-{id}")
}

/// The number in `job-<n>` (or a bare `<n>`).
pub fn parse_job_id(s: &str) -> Option<JobId> {
    let n = s.trim().strip_prefix("job-").unwrap_or(s.trim());
    n.parse::<JobId>().ok().filter(|&n| n > 0)
}

/// Why the job store cannot be opened, read or written.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The data directory could not be created.
    #[error("{path}: cannot create the data directory: {source}")]
    DataDir {
        /// The directory.
        path: PathBuf,
        /// The file system's error.
        source: std::io::Error,
    },
    /// SQLite refused an operation (a full disk, a locked file, a constraint).
    #[error("job store: {0}")]
    Sqlite(#[from] rusqlite::Error),
    /// A stored value has an impossible shape (a point blob of a length no encoder writes); the
    /// text says which.
    #[error("job store: {0}")]
    Corrupt(String),
    /// The store cannot be trusted; one line with the way out.
    #[error(
        "{}: {why}; restore the data directory from a backup (SECURITY.md: The job store), or start on an \
         empty store knowingly with --reset-store (the old files are kept aside)",
        path.display()
    )]
    Damaged {
        /// The database file.
        path: PathBuf,
        /// What is wrong with it.
        why: String,
    },
    /// A stored blob cannot be read (see [`envelope`]).
    #[error("job store: {0}")]
    Envelope(#[from] EnvelopeError),
    /// The store was written by a newer trivolve; it is left as it is.
    #[error(
        "{}: {found}; this data directory was written by a newer trivolve: run that release (or a newer one) on it",
        path.display()
    )]
    Newer {
        /// The database file.
        path: PathBuf,
        /// Which part is newer, and its version.
        found: NewerPart,
    },
}

/// What a newer trivolve wrote.
#[derive(Debug, thiserror::Error)]
pub enum NewerPart {
    /// The database's schema version is above [`SCHEMA_VERSION`].
    #[error("schema version {found} is newer than this build's {SCHEMA_VERSION}")]
    Schema {
        /// The stored `user_version`.
        found: i64,
    },
    /// A blob is in an encoding version newer than this build's.
    #[error(transparent)]
    Blob(EnvelopeError),
}

impl StoreError {
    /// Whether the write failed because of what was written (a constraint,
    /// a value too big), not because of the store: that job fails, the
    /// coordinator goes on.
    pub fn caused_by_input(&self) -> bool {
        match self {
            StoreError::Sqlite(rusqlite::Error::SqliteFailure(e, _)) => {
                matches!(e.code, rusqlite::ErrorCode::ConstraintViolation | rusqlite::ErrorCode::TooBig)
            }
            StoreError::Sqlite(rusqlite::Error::ToSqlConversionFailure(_)) => true,
            _ => false,
        }
    }
}

/// One row of `jobs`.
#[derive(Clone, Debug, PartialEq)]
pub struct JobRow {
    /// The job's number (`job-<n>`).
    pub id: JobId,
    /// The name the client gave (may be empty).
    pub name: String,
    /// The submitting client token's name (`''` without client tokens).
    pub owner: String,
    /// Where the job is in its life.
    pub state: JobState,
    /// The canonical `JobSpec`, protobuf-encoded.
    pub spec: Vec<u8>,
    /// How many points the job triangulates.
    pub points: u32,
    /// How many islands it runs.
    pub islands: u32,
    /// The generation count its termination allows
    /// ([`Termination::generations`](trivolve_evolve::Termination::generations)).
    pub total_generations: u64,
    /// Epochs and generations finished.
    pub epoch: u64,
    /// Generations finished so far.
    pub generation: u64,
    /// The best cost so far (`None` before the first epoch).
    pub best_cost: Option<f64>,
    /// Why the job stopped, as the protocol's `StopReason` number (0 while it runs).
    pub stop_reason: i32,
    /// Why the job failed (empty unless it did).
    pub error: String,
    /// When it was submitted, in milliseconds since the Unix epoch.
    pub created_ms: i64,
    /// When it first started running, in milliseconds since the Unix epoch (0 until then).
    pub started_ms: i64,
    /// When it ended, in milliseconds since the Unix epoch (0 until then).
    pub finished_ms: i64,
    /// Running wall time accumulated over coordinator restarts.
    pub run_ms: u64,
    /// Whether it has a stored geometry (a domain, heights or check points).
    pub has_geometry: bool,
}

/// What `SubmitJob` stores.
pub struct NewJob {
    /// The name the client gave (may be empty).
    pub name: String,
    /// The submitting client token's name (`''` without client tokens).
    pub owner: String,
    /// The canonical `JobSpec`, protobuf-encoded.
    pub spec: Vec<u8>,
    /// The job's points, in input order.
    pub points: Vec<Point>,
    /// Its `JobGeometry` (protobuf, indices into `points`), `None` for bare points.
    pub geometry: Option<Vec<u8>>,
    /// How many islands it runs.
    pub islands: u32,
    /// The generation count its termination allows.
    pub total_generations: u64,
}

/// A terminal state and, for a success, the result.
pub struct Finish {
    /// The terminal state (succeeded, failed or cancelled).
    pub state: JobState,
    /// Why the run stopped, as the protocol's `StopReason` number (0 when it did not run to a
    /// rule).
    pub stop_reason: i32,
    /// Why the job failed (empty unless it did).
    pub error: String,
    /// The best member, for a success.
    pub result: Option<StoredBest>,
    /// A Pareto job's front, for a success (`crate::wire::front_bytes`).
    pub front: Option<Vec<u8>>,
}

/// A job's epoch driver, in its kind's own format (see `store::envelope`).
#[derive(Clone, Debug, PartialEq)]
pub enum StoredDriver {
    /// A single-objective job's.
    Single(EpochDriver),
    /// A Pareto job's.
    Pareto(ParetoEpochDriver),
}

impl StoredDriver {
    fn seal(&self) -> Vec<u8> {
        match self {
            StoredDriver::Single(d) => envelope::seal_driver(d),
            StoredDriver::Pareto(d) => envelope::seal_pareto_driver(d),
        }
    }

    /// The kind of the job's island checkpoints.
    fn checkpoint_kind(&self) -> BlobKind {
        match self {
            StoredDriver::Single(_) => BlobKind::Checkpoint,
            StoredDriver::Pareto(_) => BlobKind::ParetoCheckpoint,
        }
    }
}

/// An island's best member (`Member` protobuf) and its cost.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredBest {
    /// The island that found it.
    pub island: u32,
    /// Its cost under the job's objective.
    pub cost: f64,
    /// The member, protobuf-encoded.
    pub member: Vec<u8>,
}

/// Everything one finished epoch of one job changes.
pub struct EpochCommit {
    /// The job the epoch belongs to.
    pub job: JobId,
    /// Epochs finished (the driver's count after this epoch).
    pub epoch: u64,
    /// Generations finished after this epoch.
    pub generation: u64,
    /// The best cost over all islands after this epoch (`None`: a Pareto job's).
    pub best_cost: Option<f64>,
    /// The epoch driver after this epoch (history, epoch count); its kind
    /// also says the checkpoints' (a Pareto job's are `ParetoCheckpoint`s).
    pub driver: StoredDriver,
    /// Running wall time accumulated so far, in milliseconds.
    pub run_ms: u64,
    /// `(island, epochs finished when taken, IslandCheckpoint)`: replaces the
    /// island's checkpoint and drops the inputs it makes unnecessary.
    pub checkpoints: Vec<(u32, u64, Vec<u8>)>,
    /// `(island, epoch, EpochInput)` for the next epoch.
    pub inputs: Vec<(u32, u64, Vec<u8>)>,
    /// The islands' best members after the epoch.
    pub bests: Vec<StoredBest>,
    /// `(sequence number, JobEvent)` of the events the epoch publishes, protobuf-encoded.
    pub events: Vec<(u64, Vec<u8>)>,
    /// `(island, epoch, IslandStats)` of the epoch.
    pub stats: Vec<(u32, u64, Vec<u8>)>,
    /// Set when the epoch ends the job: its terminal state and result.
    pub finish: Option<Finish>,
}

const SCHEMA: &str = "
CREATE TABLE IF NOT EXISTS jobs (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    name TEXT NOT NULL,
    owner TEXT NOT NULL DEFAULT '',
    state INTEGER NOT NULL,
    spec BLOB NOT NULL,
    points INTEGER NOT NULL,
    islands INTEGER NOT NULL,
    total_generations INTEGER NOT NULL,
    epoch INTEGER NOT NULL DEFAULT 0,
    generation INTEGER NOT NULL DEFAULT 0,
    best_cost REAL,
    stop_reason INTEGER NOT NULL DEFAULT 0,
    error TEXT NOT NULL DEFAULT '',
    created_ms INTEGER NOT NULL,
    started_ms INTEGER NOT NULL DEFAULT 0,
    finished_ms INTEGER NOT NULL DEFAULT 0,
    run_ms INTEGER NOT NULL DEFAULT 0,
    driver BLOB
);
CREATE INDEX IF NOT EXISTS jobs_by_state ON jobs (state, id);
CREATE TABLE IF NOT EXISTS points (
    job_id INTEGER PRIMARY KEY REFERENCES jobs (id),
    xy BLOB NOT NULL
);
CREATE TABLE IF NOT EXISTS checkpoints (
    job_id INTEGER NOT NULL REFERENCES jobs (id),
    island INTEGER NOT NULL,
    epoch INTEGER NOT NULL,
    data BLOB NOT NULL,
    PRIMARY KEY (job_id, island)
);
CREATE TABLE IF NOT EXISTS inputs (
    job_id INTEGER NOT NULL REFERENCES jobs (id),
    island INTEGER NOT NULL,
    epoch INTEGER NOT NULL,
    data BLOB NOT NULL,
    PRIMARY KEY (job_id, island, epoch)
);
CREATE TABLE IF NOT EXISTS island_best (
    job_id INTEGER NOT NULL REFERENCES jobs (id),
    island INTEGER NOT NULL,
    cost REAL NOT NULL,
    member BLOB NOT NULL,
    PRIMARY KEY (job_id, island)
);
CREATE TABLE IF NOT EXISTS events (
    job_id INTEGER NOT NULL REFERENCES jobs (id),
    seq INTEGER NOT NULL,
    data BLOB NOT NULL,
    PRIMARY KEY (job_id, seq)
);
CREATE TABLE IF NOT EXISTS stats (
    job_id INTEGER NOT NULL REFERENCES jobs (id),
    island INTEGER NOT NULL,
    epoch INTEGER NOT NULL,
    data BLOB NOT NULL,
    PRIMARY KEY (job_id, island, epoch)
);
CREATE TABLE IF NOT EXISTS seeds (
    job_id INTEGER NOT NULL REFERENCES jobs (id),
    member INTEGER NOT NULL,
    kind TEXT NOT NULL,
    mesh BLOB NOT NULL,
    PRIMARY KEY (job_id, member)
);
CREATE TABLE IF NOT EXISTS geometry (
    job_id INTEGER PRIMARY KEY REFERENCES jobs (id),
    data BLOB NOT NULL
);
CREATE TABLE IF NOT EXISTS results (
    job_id INTEGER PRIMARY KEY REFERENCES jobs (id),
    island INTEGER NOT NULL,
    cost REAL NOT NULL,
    member BLOB NOT NULL
);
";

/// Generation statistics kept per job, over all its islands (each island
/// keeps its first `MAX_STATS_PER_JOB / islands` generations).
pub const MAX_STATS_PER_JOB: u64 = 1_000_000;

/// The schema this build reads and writes (`PRAGMA user_version`).
pub const SCHEMA_VERSION: i64 = 5;

/// One migration step.
enum Step {
    Sql(&'static str),
    /// A rewrite SQL cannot say (blobs are rewritten in Rust, byte-exact).
    Rust(fn(&rusqlite::Transaction<'_>) -> Result<(), StoreError>),
}

/// `(version, step)`: what turns a store of `version - 1` into `version`.
/// A store created by this build already has every column; each step
/// applies only to a store whose `user_version` is below its version.
const MIGRATIONS: &[(i64, Step)] = &[
    (2, Step::Sql("ALTER TABLE jobs ADD COLUMN owner TEXT NOT NULL DEFAULT ''")),
    // `Store::open` creates the table already (CREATE TABLE IF NOT EXISTS);
    // the step says when it came.
    (
        3,
        Step::Sql(
            "CREATE TABLE IF NOT EXISTS seeds (job_id INTEGER NOT NULL REFERENCES jobs (id), member INTEGER NOT NULL, \
             kind TEXT NOT NULL, mesh BLOB NOT NULL, PRIMARY KEY (job_id, member))",
        ),
    ),
    (4, Step::Rust(envelope_every_blob)),
    (
        5,
        Step::Sql(
            "CREATE TABLE IF NOT EXISTS geometry (job_id INTEGER PRIMARY KEY REFERENCES jobs (id), data BLOB NOT NULL)",
        ),
    ),
];

/// `(table, its job id column, blob column, kind)`: every blob the store keeps.
/// (The first kind of a column is the one schema version 4 marked its blobs with.)
const BLOB_COLUMNS: &[(&str, &str, &str, &[BlobKind])] = &[
    ("jobs", "id", "spec", &[BlobKind::Spec]),
    ("jobs", "id", "driver", &[BlobKind::Driver, BlobKind::ParetoDriver]),
    ("points", "job_id", "xy", &[BlobKind::Points]),
    ("checkpoints", "job_id", "data", &[BlobKind::Checkpoint, BlobKind::ParetoCheckpoint]),
    ("inputs", "job_id", "data", &[BlobKind::Input]),
    ("island_best", "job_id", "member", &[BlobKind::Member]),
    ("events", "job_id", "data", &[BlobKind::Event]),
    ("stats", "job_id", "data", &[BlobKind::Stats]),
    ("seeds", "job_id", "mesh", &[BlobKind::Mesh]),
    ("results", "job_id", "member", &[BlobKind::Member, BlobKind::Front]),
    ("geometry", "job_id", "data", &[BlobKind::Geometry]),
];

/// Version 4: every blob of a version-3 store, in its envelope marked
/// version 1 (what each kind's encoding was until then).
fn envelope_every_blob(tx: &rusqlite::Transaction<'_>) -> Result<(), StoreError> {
    for &(table, _, column, kinds) in BLOB_COLUMNS {
        let kind = kinds[0];
        let rowids: Vec<i64> = tx
            .prepare(&format!("SELECT rowid FROM {table} WHERE {column} IS NOT NULL"))?
            .query_map([], |r| r.get(0))?
            .collect::<Result<_, _>>()?;
        let mut read = tx.prepare(&format!("SELECT {column} FROM {table} WHERE rowid = ?1"))?;
        let mut write = tx.prepare(&format!("UPDATE {table} SET {column} = ?2 WHERE rowid = ?1"))?;
        for rowid in rowids {
            let blob: Vec<u8> = read.query_row(params![rowid], |r| r.get(0))?;
            write.execute(params![rowid, envelope::seal_version(kind, 1, &blob)])?;
        }
    }
    Ok(())
}

/// Every blob's header is one this build reads: the first that is not,
/// as [`StoreError::Newer`] (a newer trivolve wrote it) or
/// [`StoreError::Damaged`].
fn check_blob_headers(conn: &Connection, db: &Path) -> Result<(), StoreError> {
    for &(table, job_column, column, kinds) in BLOB_COLUMNS {
        let mut st = conn.prepare(&format!(
            "SELECT {job_column}, substr({column}, 1, {len}) AS h FROM {table} WHERE {column} IS NOT NULL \
             GROUP BY h ORDER BY h",
            len = envelope::HEADER_LEN
        ))?;
        let headers = st.query_map([], |r| Ok((r.get::<_, JobId>(0)?, r.get::<_, Vec<u8>>(1)?)))?;
        for row in headers {
            let (job, header) = row?;
            match envelope::open_any(kinds, job, &header) {
                Ok(_) => {}
                Err(e) if e.is_newer() => {
                    return Err(StoreError::Newer { path: db.to_path_buf(), found: NewerPart::Blob(e) })
                }
                Err(e) => {
                    return Err(StoreError::Damaged { path: db.to_path_buf(), why: format!("{table}.{column}: {e}") })
                }
            }
        }
    }
    Ok(())
}

/// The marker file that says the data directory holds a job store.
pub const MARKER_FILE: &str = "trivolve.store";

/// A connection to the job store.
pub struct Store {
    conn: Connection,
}

/// The database file in `dir`.
pub fn database_path(dir: &Path) -> PathBuf {
    dir.join("trivolve.db")
}

fn encode_points(points: &[Point]) -> Vec<u8> {
    let xy: Vec<u8> = points.iter().flat_map(|p| p.x.to_le_bytes().into_iter().chain(p.y.to_le_bytes())).collect();
    seal(BlobKind::Points, &xy)
}

fn decode_points(bytes: &[u8]) -> Result<Vec<Point>, StoreError> {
    if !bytes.len().is_multiple_of(16) {
        return Err(StoreError::Corrupt(format!("a point blob of {} bytes", bytes.len())));
    }
    let f = |b: &[u8]| {
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        f64::from_le_bytes(a)
    };
    Ok(bytes.chunks_exact(16).map(|c| Point::new(f(&c[..8]), f(&c[8..]))).collect())
}

fn state_from_i32(v: i32) -> Result<JobState, rusqlite::Error> {
    JobState::from_code(v).ok_or(rusqlite::Error::IntegralValueOutOfRange(2, i64::from(v)))
}

const JOB_COLUMNS: &str =
    "id, name, owner, state, spec, points, islands, total_generations, epoch, generation, best_cost, \
                           stop_reason, error, created_ms, started_ms, finished_ms, run_ms, \
                           EXISTS (SELECT 1 FROM geometry WHERE geometry.job_id = jobs.id)";

fn job_row(r: &Row<'_>) -> Result<JobRow, rusqlite::Error> {
    Ok(JobRow {
        id: r.get(0)?,
        name: r.get(1)?,
        owner: r.get(2)?,
        state: state_from_i32(r.get(3)?)?,
        spec: r.get(4)?,
        points: r.get(5)?,
        islands: r.get(6)?,
        total_generations: r.get::<_, i64>(7)? as u64,
        epoch: r.get::<_, i64>(8)? as u64,
        generation: r.get::<_, i64>(9)? as u64,
        best_cost: r.get(10)?,
        stop_reason: r.get(11)?,
        error: r.get(12)?,
        created_ms: r.get(13)?,
        started_ms: r.get(14)?,
        finished_ms: r.get(15)?,
        run_ms: r.get::<_, i64>(16)? as u64,
        has_geometry: r.get(17)?,
    })
}

/// The row with its spec out of the envelope.
fn opened(mut row: JobRow) -> Result<JobRow, StoreError> {
    row.spec = unseal(BlobKind::Spec, row.id, std::mem::take(&mut row.spec))?;
    Ok(row)
}

fn opened_best(id: JobId, mut b: StoredBest) -> Result<StoredBest, StoreError> {
    b.member = unseal(BlobKind::Member, id, std::mem::take(&mut b.member))?;
    Ok(b)
}

impl Store {
    /// Opens (creating if needed) the store in `dir`.
    /// Opens the store for the engine, refusing a damaged or lost one (see
    /// the module docs); `reset`: set such files aside (renamed
    /// `*.reset-<unix ms>`) and start empty.
    pub fn open_checked(dir: &Path, reset: bool, now_ms: i64) -> Result<Store, StoreError> {
        std::fs::create_dir_all(dir).map_err(|source| StoreError::DataDir { path: dir.to_path_buf(), source })?;
        let db = database_path(dir);
        let marker = dir.join(MARKER_FILE);
        let damaged = |why: String| StoreError::Damaged { path: db.clone(), why };
        // Damage can be set aside (--reset-store); a newer store cannot: it
        // is another release's, not broken.
        let problem = match Self::check(dir).and_then(|store| store.stamp(&db, &marker)) {
            Ok(store) => return Ok(store),
            Err(StoreError::Damaged { why, .. }) => why,
            Err(e) => return Err(e),
        };
        if !reset {
            return Err(damaged(problem));
        }
        tracing::warn!(path = %db.display(), why = %problem, "--reset-store: the store is set aside, starting empty");
        for suffix in ["", "-wal", "-shm"] {
            let from = PathBuf::from(format!("{}{suffix}", db.display()));
            if from.exists() {
                let to = PathBuf::from(format!("{}{suffix}.reset-{now_ms}", db.display()));
                std::fs::rename(&from, &to).map_err(|e| damaged(format!("cannot set it aside: {e}")))?;
            }
        }
        let _ = std::fs::remove_file(&marker);
        Self::open(dir)?.stamp(&db, &marker)
    }

    /// The store in `dir`, or why it cannot be used as it is
    /// ([`StoreError::Damaged`], [`StoreError::Newer`]).
    fn check(dir: &Path) -> Result<Store, StoreError> {
        let db = database_path(dir);
        let damaged = |why: String| StoreError::Damaged { path: db.clone(), why };
        let size = std::fs::metadata(&db).map(|m| m.len()).ok();
        let marked = dir.join(MARKER_FILE).exists();
        match size {
            None if marked => {
                return Err(damaged("the database is missing, yet this data directory held a job store".into()))
            }
            Some(0) if marked => {
                return Err(damaged("the database is empty, yet this data directory held a job store".into()))
            }
            None | Some(0) => return Self::open(dir).map_err(|e| damaged(e.to_string())),
            Some(_) => {}
        }
        let conn = Connection::open(&db).map_err(|e| damaged(e.to_string()))?;
        let check: Result<Vec<String>, rusqlite::Error> = conn
            .prepare("PRAGMA quick_check")
            .and_then(|mut st| st.query_map([], |r| r.get::<_, String>(0))?.collect());
        match check {
            Ok(rows) if rows.len() == 1 && rows[0] == "ok" => {}
            Ok(rows) => {
                let first: String = rows.first().map_or("", String::as_str).chars().take(200).collect();
                return Err(damaged(format!("the integrity check failed ({} problems, first: {first})", rows.len())));
            }
            Err(e) => return Err(damaged(format!("the integrity check failed: {e}"))),
        }
        let version: i64 =
            conn.pragma_query_value(None, "user_version", |r| r.get(0)).map_err(|e| damaged(e.to_string()))?;
        if version > SCHEMA_VERSION {
            return Err(StoreError::Newer { path: db, found: NewerPart::Schema { found: version } });
        }
        drop(conn);
        Self::open(dir).map_err(|e| damaged(e.to_string()))
    }

    /// Migrates the schema to [`SCHEMA_VERSION`], checks every blob's
    /// header (before committing: a refused store is left as it was), writes
    /// the version and the marker.
    fn stamp(mut self, db: &Path, marker: &Path) -> Result<Store, StoreError> {
        let version: i64 = self.conn.pragma_query_value(None, "user_version", |r| r.get(0))?;
        let tx = self.conn.transaction()?;
        // Version 0: a store just created from SCHEMA (it has the newest
        // column) or one that predates versioning (a version-1 store).
        let version = match version {
            0 if has_column(&tx, "jobs", "owner")? => SCHEMA_VERSION,
            0 => 1,
            v => v,
        };
        for (to, step) in MIGRATIONS.iter().filter(|(to, _)| *to > version) {
            match step {
                Step::Sql(sql) => tx.execute_batch(sql)?,
                Step::Rust(f) => f(&tx)?,
            }
            tracing::info!(to, "job store schema migrated");
        }
        check_blob_headers(&tx, db)?;
        tx.pragma_update(None, "user_version", SCHEMA_VERSION)?;
        tx.commit()?;
        if !marker.exists() {
            std::fs::write(marker, "trivolve job store; see SECURITY.md: The job store\n")
                .map_err(|source| StoreError::DataDir { path: marker.to_path_buf(), source })?;
        }
        Ok(self)
    }

    /// Opens (or creates) the store in `dir` without the checks of
    /// [`Store::open_checked`] (readers, once the engine has opened it).
    pub fn open(dir: &Path) -> Result<Store, StoreError> {
        std::fs::create_dir_all(dir).map_err(|source| StoreError::DataDir { path: dir.to_path_buf(), source })?;
        let conn = Connection::open(database_path(dir))?;
        conn.busy_timeout(Duration::from_secs(30))?;
        conn.pragma_update(None, "journal_mode", "WAL")?;
        conn.pragma_update(None, "synchronous", "FULL")?;
        conn.pragma_update(None, "foreign_keys", "ON")?;
        conn.execute_batch(SCHEMA)?;
        Ok(Store { conn })
    }

    /// Bounds every value (string, blob, row) this connection writes to
    /// `bytes` (SQLite's `SQLITE_LIMIT_LENGTH`): a write above it fails with
    /// an error that [`StoreError::caused_by_input`].
    pub fn limit_value_bytes(&self, bytes: u32) -> Result<(), StoreError> {
        let bytes = i32::try_from(bytes).unwrap_or(i32::MAX);
        self.conn.set_limit(rusqlite::limits::Limit::SQLITE_LIMIT_LENGTH, bytes)?;
        Ok(())
    }

    /// Stores a new queued job with its first event (built from its id).
    pub fn insert_job(
        &mut self,
        job: &NewJob,
        now_ms: i64,
        first_event: impl FnOnce(JobId) -> Vec<u8>,
    ) -> Result<JobId, StoreError> {
        let tx = self.conn.transaction()?;
        tx.execute(
            "INSERT INTO jobs (name, state, spec, points, islands, total_generations, created_ms, owner)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)",
            params![
                job.name,
                JobState::Queued.code(),
                seal(BlobKind::Spec, &job.spec),
                job.points.len() as i64,
                job.islands,
                job.total_generations as i64,
                now_ms,
                job.owner
            ],
        )?;
        let id = tx.last_insert_rowid();
        tx.execute("INSERT INTO points (job_id, xy) VALUES (?1, ?2)", params![id, encode_points(&job.points)])?;
        if let Some(g) = &job.geometry {
            tx.execute(
                "INSERT INTO geometry (job_id, data) VALUES (?1, ?2)",
                params![id, seal(BlobKind::Geometry, g)],
            )?;
        }
        tx.execute(
            "INSERT INTO events (job_id, seq, data) VALUES (?1, 1, ?2)",
            params![id, seal(BlobKind::Event, &first_event(id))],
        )?;
        tx.commit()?;
        Ok(id)
    }

    /// Marks a queued job running and stores its seeded initial members
    /// (`(kind, Mesh)`, in order) and its first epoch's inputs.
    pub fn start_job(
        &mut self,
        id: JobId,
        now_ms: i64,
        seeds: &[(String, Vec<u8>)],
        inputs: &[(u32, u64, Vec<u8>)],
        event: (u64, Vec<u8>),
    ) -> Result<(), StoreError> {
        let tx = self.conn.transaction()?;
        tx.execute(
            "UPDATE jobs SET state = ?2, started_ms = ?3 WHERE id = ?1",
            params![id, JobState::Running.code(), now_ms],
        )?;
        tx.execute("DELETE FROM seeds WHERE job_id = ?1", params![id])?;
        {
            let mut ins =
                tx.prepare_cached("INSERT INTO seeds (job_id, member, kind, mesh) VALUES (?1, ?2, ?3, ?4)")?;
            for (member, (kind, mesh)) in seeds.iter().enumerate() {
                ins.execute(params![id, member as i64, kind, seal(BlobKind::Mesh, mesh)])?;
            }
        }
        {
            let mut ins = tx.prepare_cached(
                "INSERT OR REPLACE INTO inputs (job_id, island, epoch, data) VALUES (?1, ?2, ?3, ?4)",
            )?;
            for (island, epoch, data) in inputs {
                ins.execute(params![id, island, *epoch as i64, seal(BlobKind::Input, data)])?;
            }
        }
        tx.execute(
            "INSERT INTO events (job_id, seq, data) VALUES (?1, ?2, ?3)",
            params![id, event.0 as i64, seal(BlobKind::Event, &event.1)],
        )?;
        tx.commit()?;
        Ok(())
    }

    /// Writes everything one epoch changed, atomically.
    pub fn commit_epoch(&mut self, c: &EpochCommit, now_ms: i64) -> Result<(), StoreError> {
        let tx = self.conn.transaction()?;
        tx.execute(
            "UPDATE jobs SET epoch = ?2, generation = ?3, best_cost = ?4, driver = ?5, run_ms = ?6 WHERE id = ?1",
            params![c.job, c.epoch as i64, c.generation as i64, c.best_cost, c.driver.seal(), c.run_ms as i64],
        )?;
        {
            let mut cp = tx.prepare_cached(
                "INSERT OR REPLACE INTO checkpoints (job_id, island, epoch, data) VALUES (?1, ?2, ?3, ?4)",
            )?;
            let mut prune = tx.prepare_cached("DELETE FROM inputs WHERE job_id = ?1 AND island = ?2 AND epoch < ?3")?;
            for (island, epoch, data) in &c.checkpoints {
                cp.execute(params![c.job, island, *epoch as i64, seal(c.driver.checkpoint_kind(), data)])?;
                prune.execute(params![c.job, island, *epoch as i64])?;
            }
            let mut ins = tx.prepare_cached(
                "INSERT OR REPLACE INTO inputs (job_id, island, epoch, data) VALUES (?1, ?2, ?3, ?4)",
            )?;
            for (island, epoch, data) in &c.inputs {
                ins.execute(params![c.job, island, *epoch as i64, seal(BlobKind::Input, data)])?;
            }
            let mut best = tx.prepare_cached(
                "INSERT OR REPLACE INTO island_best (job_id, island, cost, member) VALUES (?1, ?2, ?3, ?4)",
            )?;
            for b in &c.bests {
                best.execute(params![c.job, b.island, b.cost, seal(BlobKind::Member, &b.member)])?;
            }
            let mut ev = tx.prepare_cached("INSERT INTO events (job_id, seq, data) VALUES (?1, ?2, ?3)")?;
            for (seq, data) in &c.events {
                ev.execute(params![c.job, *seq as i64, seal(BlobKind::Event, data)])?;
            }
            let mut st = tx
                .prepare_cached("INSERT OR REPLACE INTO stats (job_id, island, epoch, data) VALUES (?1, ?2, ?3, ?4)")?;
            for (island, epoch, data) in &c.stats {
                st.execute(params![c.job, island, *epoch as i64, seal(BlobKind::Stats, data)])?;
            }
        }
        if let Some(f) = &c.finish {
            finish(&tx, c.job, f, now_ms)?;
        }
        tx.commit()?;
        Ok(())
    }

    /// Drops the bulky data of jobs that finished before `before_ms` (their
    /// per-generation statistics, every event but the last, every island's
    /// best but the lowest), keeping what `GetJob`, `GetResult` and
    /// `WatchJob` need to answer: the row, spec, points, result and final
    /// event. Idempotent; returns the rows removed.
    pub fn prune_finished(&mut self, before_ms: i64) -> Result<usize, StoreError> {
        let tx = self.conn.transaction()?;
        let old = "SELECT id FROM jobs WHERE finished_ms > 0 AND finished_ms < ?1";
        let mut n = tx.execute(&format!("DELETE FROM stats WHERE job_id IN ({old})"), params![before_ms])?;
        n += tx.execute(
            &format!(
                "DELETE FROM events WHERE job_id IN ({old})
                 AND seq < (SELECT MAX(seq) FROM events AS e WHERE e.job_id = events.job_id)"
            ),
            params![before_ms],
        )?;
        n += tx.execute(
            &format!(
                "DELETE FROM island_best WHERE job_id IN ({old})
                 AND island != (SELECT b.island FROM island_best AS b WHERE b.job_id = island_best.job_id
                                ORDER BY b.cost, b.island LIMIT 1)"
            ),
            params![before_ms],
        )?;
        tx.commit()?;
        Ok(n)
    }

    /// Every stored `(island, IslandStats)` of a job, by island then epoch.
    pub fn stats(&self, id: JobId) -> Result<Vec<(u32, Vec<u8>)>, StoreError> {
        let mut st =
            self.conn.prepare_cached("SELECT island, data FROM stats WHERE job_id = ?1 ORDER BY island, epoch")?;
        let rows = st.query_map(params![id], |r| Ok((r.get(0)?, r.get(1)?)))?;
        let rows: Vec<(u32, Vec<u8>)> = rows.collect::<Result<_, _>>()?;
        Ok(rows
            .into_iter()
            .map(|(i, b)| Ok((i, unseal(BlobKind::Stats, id, b)?)))
            .collect::<Result<_, EnvelopeError>>()?)
    }

    /// Stores one event of a job that goes on (a cluster event: a worker
    /// lost, a coordinator restarted), outside an epoch commit.
    pub fn append_event(&mut self, id: JobId, event: (u64, Vec<u8>)) -> Result<(), StoreError> {
        self.conn.execute(
            "INSERT INTO events (job_id, seq, data) VALUES (?1, ?2, ?3)",
            params![id, event.0 as i64, seal(BlobKind::Event, &event.1)],
        )?;
        Ok(())
    }

    /// Ends a job outside an epoch commit (cancelled, failed) with its event.
    pub fn finish_job(&mut self, id: JobId, f: &Finish, now_ms: i64, event: (u64, Vec<u8>)) -> Result<(), StoreError> {
        let tx = self.conn.transaction()?;
        tx.execute(
            "INSERT INTO events (job_id, seq, data) VALUES (?1, ?2, ?3)",
            params![id, event.0 as i64, seal(BlobKind::Event, &event.1)],
        )?;
        finish(&tx, id, f, now_ms)?;
        tx.commit()?;
        Ok(())
    }

    /// The job's row, or `None` when no job has this id.
    pub fn job(&self, id: JobId) -> Result<Option<JobRow>, StoreError> {
        let sql = format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = ?1");
        self.conn.query_row(&sql, params![id], job_row).optional()?.map(opened).transpose()
    }

    /// Jobs with ids below `before` (all when `None`), newest first, at most
    /// `limit`; only `owner`'s when it is given.
    pub fn list_jobs(
        &self,
        before: Option<JobId>,
        limit: usize,
        state: Option<JobState>,
        owner: Option<&str>,
    ) -> Result<Vec<JobRow>, StoreError> {
        let sql = format!(
            "SELECT {JOB_COLUMNS} FROM jobs WHERE id < ?1 AND (?2 = 0 OR state = ?2) AND (?4 IS NULL OR owner = ?4)
             ORDER BY id DESC LIMIT ?3"
        );
        let mut stmt = self.conn.prepare_cached(&sql)?;
        let rows = stmt.query_map(
            params![before.unwrap_or(i64::MAX), state.map_or(0, JobState::code), limit as i64, owner],
            job_row,
        )?;
        rows.map(|r| opened(r?)).collect()
    }

    /// Queued and running jobs, oldest first.
    pub fn unfinished_jobs(&self) -> Result<Vec<JobRow>, StoreError> {
        let sql = format!("SELECT {JOB_COLUMNS} FROM jobs WHERE state IN (?1, ?2) ORDER BY id");
        let mut stmt = self.conn.prepare(&sql)?;
        let rows = stmt.query_map(params![JobState::Queued.code(), JobState::Running.code()], job_row)?;
        rows.map(|r| opened(r?)).collect()
    }

    /// The job's points, in input order. An error when the job has none stored.
    pub fn points(&self, id: JobId) -> Result<Vec<Point>, StoreError> {
        let blob: Vec<u8> =
            self.conn.query_row("SELECT xy FROM points WHERE job_id = ?1", params![id], |r| r.get(0))?;
        decode_points(&unseal(BlobKind::Points, id, blob)?)
    }

    /// The job's `JobGeometry` (protobuf), `None` for bare points.
    pub fn geometry(&self, id: JobId) -> Result<Option<Vec<u8>>, StoreError> {
        let blob: Option<Vec<u8>> =
            self.conn.query_row("SELECT data FROM geometry WHERE job_id = ?1", params![id], |r| r.get(0)).optional()?;
        Ok(blob.map(|b| unseal(BlobKind::Geometry, id, b)).transpose()?)
    }

    /// The seeded initial members of a running job (`(kind, Mesh)`), in order.
    pub fn seeds(&self, id: JobId) -> Result<Vec<(String, Vec<u8>)>, StoreError> {
        let mut stmt = self.conn.prepare_cached("SELECT kind, mesh FROM seeds WHERE job_id = ?1 ORDER BY member")?;
        let rows = stmt.query_map(params![id], |r| Ok((r.get(0)?, r.get(1)?)))?;
        let rows: Vec<(String, Vec<u8>)> = rows.collect::<Result<_, _>>()?;
        Ok(rows
            .into_iter()
            .map(|(k, b)| Ok((k, unseal(BlobKind::Mesh, id, b)?)))
            .collect::<Result<_, EnvelopeError>>()?)
    }

    /// The driver after the job's last finished epoch (`None` before the
    /// first), rebuilt with the job's `spec`.
    pub fn driver(&self, id: JobId, spec: &RunSpec) -> Result<Option<EpochDriver>, StoreError> {
        let blob: Option<Vec<u8>> =
            self.conn.query_row("SELECT driver FROM jobs WHERE id = ?1", params![id], |r| r.get(0))?;
        Ok(blob.map(|b| envelope::open_driver(id, &b, spec)).transpose()?)
    }

    /// A Pareto job's driver after its last finished epoch (`None` before
    /// the first), rebuilt with the job's `spec`.
    pub fn pareto_driver(&self, id: JobId, spec: &ParetoSpec) -> Result<Option<ParetoEpochDriver>, StoreError> {
        let blob: Option<Vec<u8>> =
            self.conn.query_row("SELECT driver FROM jobs WHERE id = ?1", params![id], |r| r.get(0))?;
        Ok(blob.map(|b| envelope::open_pareto_driver(id, &b, spec)).transpose()?)
    }

    /// A Pareto island's checkpoint and the epochs finished when it was taken.
    pub fn pareto_checkpoint(&self, id: JobId, island: u32) -> Result<Option<(u64, Vec<u8>)>, StoreError> {
        self.checkpoint_of(id, island, BlobKind::ParetoCheckpoint)
    }

    /// `(island, epochs finished when taken)` of every stored checkpoint.
    pub fn checkpoint_epochs(&self, id: JobId) -> Result<Vec<(u32, u64)>, StoreError> {
        let mut stmt = self.conn.prepare_cached("SELECT island, epoch FROM checkpoints WHERE job_id = ?1")?;
        let rows = stmt.query_map(params![id], |r| Ok((r.get(0)?, r.get::<_, i64>(1)? as u64)))?;
        Ok(rows.collect::<Result<Vec<_>, _>>()?)
    }

    /// The island's checkpoint and the epochs finished when it was taken.
    pub fn checkpoint(&self, id: JobId, island: u32) -> Result<Option<(u64, Vec<u8>)>, StoreError> {
        self.checkpoint_of(id, island, BlobKind::Checkpoint)
    }

    fn checkpoint_of(&self, id: JobId, island: u32, kind: BlobKind) -> Result<Option<(u64, Vec<u8>)>, StoreError> {
        let row: Option<(u64, Vec<u8>)> = self
            .conn
            .query_row(
                "SELECT epoch, data FROM checkpoints WHERE job_id = ?1 AND island = ?2",
                params![id, island],
                |r| Ok((r.get::<_, i64>(0)? as u64, r.get(1)?)),
            )
            .optional()?;
        Ok(row.map(|(e, b)| Ok::<_, EnvelopeError>((e, unseal(kind, id, b)?))).transpose()?)
    }

    /// The island's inputs for epochs `from..=to`, in order; an error if one is missing.
    pub fn inputs(&self, id: JobId, island: u32, from: u64, to: u64) -> Result<Vec<Vec<u8>>, StoreError> {
        let mut stmt = self.conn.prepare_cached(
            "SELECT epoch, data FROM inputs WHERE job_id = ?1 AND island = ?2 AND epoch >= ?3 AND epoch <= ?4 ORDER BY epoch",
        )?;
        let rows = stmt.query_map(params![id, island, from as i64, to as i64], |r| {
            Ok((r.get::<_, i64>(0)? as u64, r.get::<_, Vec<u8>>(1)?))
        })?;
        let rows = rows.collect::<Result<Vec<_>, _>>()?;
        if rows.len() as u64 != to + 1 - from || rows.iter().zip(from..).any(|((e, _), want)| *e != want) {
            return Err(StoreError::Corrupt(format!(
                "{} island {island}: the inputs of epochs {from}..={to} are not all stored",
                format_job_id(id)
            )));
        }
        Ok(rows.into_iter().map(|(_, d)| unseal(BlobKind::Input, id, d)).collect::<Result<_, _>>()?)
    }

    /// Every island's best so far, by island.
    pub fn bests(&self, id: JobId) -> Result<Vec<StoredBest>, StoreError> {
        let mut stmt = self
            .conn
            .prepare_cached("SELECT island, cost, member FROM island_best WHERE job_id = ?1 ORDER BY island")?;
        let rows =
            stmt.query_map(params![id], |r| Ok(StoredBest { island: r.get(0)?, cost: r.get(1)?, member: r.get(2)? }))?;
        rows.map(|b| opened_best(id, b?)).collect()
    }

    /// The final result of a succeeded job.
    pub fn result(&self, id: JobId) -> Result<Option<StoredBest>, StoreError> {
        self.conn
            .query_row("SELECT island, cost, member FROM results WHERE job_id = ?1", params![id], |r| {
                Ok(StoredBest { island: r.get(0)?, cost: r.get(1)?, member: r.get(2)? })
            })
            .optional()?
            .map(|b| opened_best(id, b))
            .transpose()
    }

    /// The front of a succeeded Pareto job (`crate::wire::front_bytes`).
    pub fn front(&self, id: JobId) -> Result<Option<Vec<u8>>, StoreError> {
        let blob: Option<Vec<u8>> = self
            .conn
            .query_row("SELECT member FROM results WHERE job_id = ?1", params![id], |r| r.get(0))
            .optional()?;
        Ok(blob.map(|b| unseal(BlobKind::Front, id, b)).transpose()?)
    }

    /// Up to `limit` events after `seq`, in order.
    pub fn events_after(&self, id: JobId, seq: u64, limit: usize) -> Result<Vec<(u64, Vec<u8>)>, StoreError> {
        let mut stmt = self
            .conn
            .prepare_cached("SELECT seq, data FROM events WHERE job_id = ?1 AND seq > ?2 ORDER BY seq LIMIT ?3")?;
        let rows =
            stmt.query_map(params![id, seq as i64, limit as i64], |r| Ok((r.get::<_, i64>(0)? as u64, r.get(1)?)))?;
        let rows: Vec<(u64, Vec<u8>)> = rows.collect::<Result<_, _>>()?;
        Ok(rows
            .into_iter()
            .map(|(q, b)| Ok((q, unseal(BlobKind::Event, id, b)?)))
            .collect::<Result<_, EnvelopeError>>()?)
    }

    /// The sequence number of the job's last event (0 when it has none).
    pub fn last_event(&self, id: JobId) -> Result<u64, StoreError> {
        let seq: Option<i64> =
            self.conn.query_row("SELECT MAX(seq) FROM events WHERE job_id = ?1", params![id], |r| r.get(0))?;
        Ok(seq.unwrap_or(0) as u64)
    }

    /// Removes a finished job and everything stored for it. `Ok(false)`: no
    /// such job; an unfinished one is the caller's to refuse (this refuses
    /// it too, as a corrupt request).
    pub fn delete_job(&mut self, id: JobId) -> Result<bool, StoreError> {
        let tx = self.conn.transaction()?;
        let state: Option<i32> =
            tx.query_row("SELECT state FROM jobs WHERE id = ?1", params![id], |r| r.get(0)).optional()?;
        let Some(state) = state else { return Ok(false) };
        if !state_from_i32(state)?.is_terminal() {
            return Err(StoreError::Corrupt(format!("{} is not finished; it cannot be deleted", format_job_id(id))));
        }
        for table in
            ["points", "checkpoints", "inputs", "island_best", "events", "stats", "results", "seeds", "geometry"]
        {
            tx.execute(&format!("DELETE FROM {table} WHERE job_id = ?1"), params![id])?;
        }
        tx.execute("DELETE FROM jobs WHERE id = ?1", params![id])?;
        tx.commit()?;
        Ok(true)
    }

    /// Jobs per state (states without jobs left out), for the metrics.
    pub fn jobs_by_state(&self) -> Result<Vec<(JobState, u64)>, StoreError> {
        let mut stmt = self.conn.prepare_cached("SELECT state, COUNT(*) FROM jobs GROUP BY state")?;
        let rows = stmt.query_map([], |r| Ok((state_from_i32(r.get(0)?)?, r.get::<_, i64>(1)? as u64)))?;
        Ok(rows.collect::<Result<Vec<_>, _>>()?)
    }

    /// Number of jobs (for tests and `ListJobs` totals).
    pub fn count_jobs(&self) -> Result<u64, StoreError> {
        Ok(self.conn.query_row("SELECT COUNT(*) FROM jobs", [], |r| r.get::<_, i64>(0))? as u64)
    }
}

fn has_column(conn: &Connection, table: &str, column: &str) -> Result<bool, StoreError> {
    let mut st = conn.prepare(&format!("PRAGMA table_info({table})"))?;
    let names = st.query_map([], |r| r.get::<_, String>(1))?.collect::<Result<Vec<_>, _>>()?;
    Ok(names.iter().any(|n| n == column))
}

fn finish(tx: &rusqlite::Transaction<'_>, id: JobId, f: &Finish, now_ms: i64) -> Result<(), StoreError> {
    debug_assert!(f.state.is_terminal());
    tx.execute(
        "UPDATE jobs SET state = ?2, stop_reason = ?3, error = ?4, finished_ms = ?5 WHERE id = ?1",
        params![id, f.state.code(), f.stop_reason, f.error, now_ms],
    )?;
    if let Some(r) = &f.result {
        tx.execute(
            "INSERT INTO results (job_id, island, cost, member) VALUES (?1, ?2, ?3, ?4)",
            params![id, r.island, r.cost, seal(BlobKind::Member, &r.member)],
        )?;
    }
    if let Some(front) = &f.front {
        // A front has no island and no cost: the row's columns hold 0.
        tx.execute(
            "INSERT INTO results (job_id, island, cost, member) VALUES (?1, 0, 0.0, ?2)",
            params![id, seal(BlobKind::Front, front)],
        )?;
    }
    // What only a running job needs.
    tx.execute("DELETE FROM checkpoints WHERE job_id = ?1", params![id])?;
    tx.execute("DELETE FROM inputs WHERE job_id = ?1", params![id])?;
    tx.execute("DELETE FROM seeds WHERE job_id = ?1", params![id])?;
    tx.execute("UPDATE jobs SET driver = NULL WHERE id = ?1", params![id])?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use trivolve_criteria::Objective;
    use trivolve_evolve::{ArchipelagoSpec, EvolveSpec, Termination};

    fn run_spec() -> RunSpec {
        RunSpec {
            objective: Objective::parse("mw").unwrap(),
            evolve: EvolveSpec::default(),
            archipelago: ArchipelagoSpec::default(),
            termination: Termination::generations(40),
            seed: 3,
            vertex_order: trivolve_evolve::VertexOrder::Input,
        }
    }

    /// `run_spec()`'s driver after `epochs` epochs of 5 generations.
    fn driver(epochs: u64) -> EpochDriver {
        let s = run_spec();
        let history = (0..epochs * 5).map(|g| 1.0 / (g + 1) as f64).collect();
        EpochDriver::resume(s.archipelago, s.termination, s.seed, epochs, history)
    }

    /// A store in `dir` holding three jobs of 2,000 points, closed (its WAL
    /// folded into the database file).
    fn store_with_jobs(dir: &Path) {
        let mut s = Store::open_checked(dir, false, 0).unwrap();
        for _ in 0..3 {
            s.insert_job(&job(2000), 0, |_| vec![7; 100]).unwrap();
        }
    }

    fn damaged(e: StoreError, what: &str) {
        let msg = e.to_string();
        assert!(matches!(e, StoreError::Damaged { .. }), "{msg}");
        assert!(msg.contains("trivolve.db") && msg.contains("--reset-store") && msg.contains(what), "{msg}");
        assert!(!msg.contains('\n'), "one line: {msg}");
    }

    #[test]
    fn a_store_with_garbage_pages_is_refused_naming_the_file_and_reset_sets_it_aside() {
        let dir = tempfile::tempdir().unwrap();
        store_with_jobs(dir.path());
        let db = database_path(dir.path());
        let mut bytes = std::fs::read(&db).unwrap();
        assert!(bytes.len() > 8 * 4096, "{} bytes", bytes.len());
        for b in &mut bytes[4096..6 * 4096] {
            *b = 0xA5;
        }
        std::fs::write(&db, &bytes).unwrap();
        damaged(Store::open_checked(dir.path(), false, 0).err().expect("refused"), "integrity check");
        // Knowingly: the damaged file is kept aside, the new store is empty.
        let s = Store::open_checked(dir.path(), true, 42).unwrap();
        assert!(s.unfinished_jobs().unwrap().is_empty());
        assert_eq!(std::fs::read(dir.path().join("trivolve.db.reset-42")).unwrap(), bytes);
        drop(s);
        assert!(Store::open_checked(dir.path(), false, 0).is_ok(), "the new store is sound");
    }

    #[test]
    fn an_emptied_or_missing_database_beside_the_marker_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        store_with_jobs(dir.path());
        let db = database_path(dir.path());
        std::fs::write(&db, b"").unwrap();
        damaged(Store::open_checked(dir.path(), false, 0).err().expect("refused"), "empty");
        std::fs::remove_file(&db).unwrap();
        damaged(Store::open_checked(dir.path(), false, 0).err().expect("refused"), "missing");
        // A new data directory is no lost store.
        let fresh = tempfile::tempdir().unwrap();
        Store::open_checked(fresh.path(), false, 0).unwrap();
        assert!(fresh.path().join(MARKER_FILE).exists());
    }

    #[test]
    fn the_schema_version_is_written_and_a_newer_one_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        store_with_jobs(dir.path());
        let s = Store::open(dir.path()).unwrap();
        let v: i64 = s.conn.pragma_query_value(None, "user_version", |r| r.get(0)).unwrap();
        assert_eq!(v, SCHEMA_VERSION);
        s.conn.pragma_update(None, "user_version", SCHEMA_VERSION + 1).unwrap();
        drop(s);
        let bytes = std::fs::read(database_path(dir.path())).unwrap();
        // Refused even with --reset-store: it is another release's store, not a damaged one.
        for reset in [false, true] {
            let e = Store::open_checked(dir.path(), reset, 0).err().expect("refused");
            let msg = e.to_string();
            assert!(matches!(e, StoreError::Newer { found: NewerPart::Schema { found: 6 }, .. }), "{msg}");
            assert!(msg.contains("trivolve.db: schema version 6 is newer than this build's 5"), "{msg}");
            assert!(msg.contains("written by a newer trivolve") && !msg.contains('\n'), "{msg}");
        }
        assert_eq!(std::fs::read(database_path(dir.path())).unwrap(), bytes, "left as it was");
    }

    #[test]
    fn a_store_holding_a_blob_of_a_newer_encoding_version_is_refused_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = Store::open_checked(dir.path(), false, 0).unwrap();
        let id = s.insert_job(&job(3), 0, |_| vec![]).unwrap();
        s.start_job(id, 1, &[], &[(0, 0, vec![1])], (2, vec![])).unwrap();
        s.conn
            .execute(
                "UPDATE inputs SET data = ?2 WHERE job_id = ?1",
                params![id, envelope::seal_version(BlobKind::Input, 9, &[1])],
            )
            .unwrap();
        drop(s);
        let e = Store::open_checked(dir.path(), true, 0).err().expect("refused");
        let msg = e.to_string();
        assert!(matches!(&e, StoreError::Newer { found: NewerPart::Blob(b), .. } if b.is_newer()), "{msg}");
        assert!(
            msg.contains(
                "trivolve.db: job-1: the stored epoch input is in encoding version 9, newer than this build's 1"
            ),
            "{msg}"
        );
        assert!(!dir.path().join("trivolve.db.reset-0").exists(), "not set aside");
    }

    #[test]
    fn a_blob_without_its_envelope_is_damage() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = Store::open_checked(dir.path(), false, 0).unwrap();
        let id = s.insert_job(&job(3), 0, |_| vec![5]).unwrap();
        s.conn.execute("UPDATE events SET data = x'0805' WHERE job_id = ?1", params![id]).unwrap();
        drop(s);
        damaged(
            Store::open_checked(dir.path(), false, 0).err().expect("refused"),
            "events.data: job-1: the stored job event has no version header",
        );
    }

    #[test]
    fn a_version_3_store_is_migrated_every_blob_reads_back_bare_and_its_driver_resumes() {
        let dir = tempfile::tempdir().unwrap();
        let legacy = envelope::tests::unhex(envelope::tests::LEGACY_DRIVER);
        {
            // A version-3 store: today's tables, every blob bare.
            let conn = Connection::open(database_path(dir.path())).unwrap();
            conn.execute_batch(SCHEMA).unwrap();
            conn.execute(
                "INSERT INTO jobs (name, state, spec, points, islands, total_generations, created_ms, driver)
                 VALUES ('old', 2, x'0a01', 1, 3, 40, 0, ?1)",
                params![legacy],
            )
            .unwrap();
            let xy: Vec<u8> = [0.5f64, -1.25].iter().flat_map(|v| v.to_le_bytes()).collect();
            conn.execute("INSERT INTO points (job_id, xy) VALUES (1, ?1)", params![xy]).unwrap();
            for (table, cols) in [
                ("checkpoints", "(job_id, island, epoch, data) VALUES (1, 0, 2, x'c0')"),
                ("inputs", "(job_id, island, epoch, data) VALUES (1, 0, 2, x'01')"),
                ("island_best", "(job_id, island, cost, member) VALUES (1, 0, 0.5, x'b0')"),
                ("events", "(job_id, seq, data) VALUES (1, 1, x'e1')"),
                ("stats", "(job_id, island, epoch, data) VALUES (1, 0, 1, x'50')"),
                ("seeds", "(job_id, member, kind, mesh) VALUES (1, 0, 'greedy', x'00ff00')"),
            ] {
                conn.execute(&format!("INSERT INTO {table} {cols}"), []).unwrap();
            }
            conn.pragma_update(None, "user_version", 3).unwrap();
        }
        let s = Store::open_checked(dir.path(), false, 0).unwrap();
        let v: i64 = s.conn.pragma_query_value(None, "user_version", |r| r.get(0)).unwrap();
        assert_eq!(v, SCHEMA_VERSION);
        let raw: Vec<u8> = s.conn.query_row("SELECT driver FROM jobs", [], |r| r.get(0)).unwrap();
        assert_eq!(raw, envelope::seal_version(BlobKind::Driver, 1, &legacy), "marked as what it is");
        assert_eq!(s.job(1).unwrap().unwrap().spec, vec![0x0a, 0x01]);
        assert_eq!(s.points(1).unwrap(), vec![Point::new(0.5, -1.25)]);
        assert_eq!(s.checkpoint(1, 0).unwrap(), Some((2, vec![0xc0])));
        assert_eq!(s.inputs(1, 0, 2, 2).unwrap(), vec![vec![0x01]]);
        assert_eq!(s.bests(1).unwrap()[0].member, vec![0xb0]);
        assert_eq!(s.events_after(1, 0, 10).unwrap(), vec![(1, vec![0xe1])]);
        assert_eq!(s.stats(1).unwrap(), vec![(0, vec![0x50])]);
        assert_eq!(s.seeds(1).unwrap(), vec![("greedy".to_string(), vec![0, 0xff, 0])]);
        let resumed = s.driver(1, &envelope::tests::spec()).unwrap();
        assert_eq!(resumed, Some(envelope::tests::legacy_driver()));
        drop(s);
        // Opening again wraps nothing twice.
        let s = Store::open_checked(dir.path(), false, 0).unwrap();
        assert_eq!(s.events_after(1, 0, 10).unwrap(), vec![(1, vec![0xe1])]);
    }

    fn job(n: usize) -> NewJob {
        NewJob {
            name: "t".into(),
            owner: "alice".into(),
            spec: vec![1, 2, 3],
            points: (0..n).map(|i| Point::new(i as f64 * 0.1, -(i as f64))).collect(),
            geometry: None,
            islands: 2,
            total_generations: 10,
        }
    }

    #[test]
    fn every_connection_writes_ahead_and_syncs_each_commit() {
        // Every state change (insert_job, start_job, commit_epoch, finish_job)
        // is one transaction on such a connection: durable once it returns.
        let dir = tempfile::tempdir().unwrap();
        let s = Store::open(dir.path()).unwrap();
        let mode: String = s.conn.pragma_query_value(None, "journal_mode", |r| r.get(0)).unwrap();
        let sync: i64 = s.conn.pragma_query_value(None, "synchronous", |r| r.get(0)).unwrap();
        assert_eq!(mode, "wal");
        assert_eq!(sync, 2, "synchronous = FULL");
    }

    #[test]
    fn job_ids_print_and_parse() {
        assert_eq!(parse_job_id(&format_job_id(42)), Some(42));
        assert_eq!(parse_job_id("7"), Some(7));
        assert_eq!(parse_job_id("job-0"), None);
        assert_eq!(parse_job_id("job-x"), None);
    }

    #[test]
    fn a_job_survives_reopening_with_its_points_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let j = job(5);
        let id = {
            let mut s = Store::open(dir.path()).unwrap();
            s.insert_job(&j, 1000, |_| vec![9]).unwrap()
        };
        let s = Store::open(dir.path()).unwrap();
        let row = s.job(id).unwrap().unwrap();
        assert_eq!(row.state, JobState::Queued);
        assert_eq!(row.spec, j.spec);
        assert_eq!(s.points(id).unwrap(), j.points);
        assert_eq!(s.unfinished_jobs().unwrap().len(), 1);
        assert_eq!(s.events_after(id, 0, 10).unwrap(), vec![(1, vec![9])]);
    }

    #[test]
    fn epoch_commits_keep_only_inputs_since_the_checkpoint_and_finishing_clears_them() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = Store::open(dir.path()).unwrap();
        let id = s.insert_job(&job(3), 0, |_| vec![]).unwrap();
        s.start_job(id, 1, &[], &[(0, 0, vec![0]), (1, 0, vec![10])], (2, vec![])).unwrap();
        for e in 1..=4u64 {
            let checkpoints = if e == 3 { vec![(0, 3, vec![33])] } else { vec![] };
            let c = EpochCommit {
                job: id,
                epoch: e,
                generation: e * 5,
                best_cost: Some(1.0 / e as f64),
                driver: StoredDriver::Single(driver(e)),
                run_ms: e,
                checkpoints,
                inputs: vec![(0, e, vec![e as u8]), (1, e, vec![10 + e as u8])],
                bests: vec![StoredBest { island: 1, cost: 1.0 / e as f64, member: vec![e as u8] }],
                events: vec![(2 + e, vec![])],
                stats: vec![(1, e, vec![e as u8]), (0, e, vec![100 + e as u8])],
                finish: None,
            };
            s.commit_epoch(&c, 5).unwrap();
        }
        let stats = s.stats(id).unwrap();
        assert_eq!(stats.len(), 8);
        assert_eq!(stats[0], (0, vec![101]));
        assert_eq!(stats[4], (1, vec![1]), "by island, then epoch");
        assert_eq!(s.prune_finished(i64::MAX).unwrap(), 0, "a running job is never pruned");
        assert_eq!(s.checkpoint(id, 0).unwrap(), Some((3, vec![33])));
        assert_eq!(s.inputs(id, 0, 3, 4).unwrap(), vec![vec![3], vec![4]]);
        assert!(s.inputs(id, 0, 2, 4).is_err(), "pruned below the checkpoint");
        assert_eq!(s.inputs(id, 1, 0, 4).unwrap().len(), 5);
        assert_eq!(s.driver(id, &run_spec()).unwrap(), Some(driver(4)));
        assert_eq!(s.job(id).unwrap().unwrap().generation, 20);
        assert_eq!(s.last_event(id).unwrap(), 6);
        let result = StoredBest { island: 1, cost: 0.25, member: vec![4] };
        let f = Finish {
            state: JobState::Succeeded,
            stop_reason: 1,
            error: String::new(),
            result: Some(result.clone()),
            front: None,
        };
        s.finish_job(id, &f, 9, (7, vec![])).unwrap();
        assert_eq!(s.result(id).unwrap(), Some(result.clone()));
        assert!(s.checkpoint(id, 0).unwrap().is_none());
        assert!(s.inputs(id, 1, 4, 4).is_err());
        assert!(s.unfinished_jobs().unwrap().is_empty());
        assert_eq!(s.job(id).unwrap().unwrap().state, JobState::Succeeded);
        // Past --retain-finished: statistics and all but the last event go, the result stays.
        assert_eq!(s.prune_finished(9).unwrap(), 0, "finished at 9: not before 9");
        assert!(s.prune_finished(10).unwrap() > 0);
        assert!(s.stats(id).unwrap().is_empty());
        assert_eq!(s.events_after(id, 0, 100).unwrap().len(), 1);
        assert_eq!(s.last_event(id).unwrap(), 7);
        assert_eq!(s.result(id).unwrap(), Some(result));
        assert_eq!(s.bests(id).unwrap().len(), 1);
        assert_eq!(s.prune_finished(10).unwrap(), 0, "idempotent");
    }

    #[test]
    fn listing_pages_newest_first_and_filters_by_state() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = Store::open(dir.path()).unwrap();
        let ids: Vec<JobId> = (0..5).map(|_| s.insert_job(&job(3), 0, |_| vec![]).unwrap()).collect();
        s.start_job(ids[1], 0, &[], &[], (2, vec![])).unwrap();
        let page = s.list_jobs(None, 2, None, None).unwrap();
        assert_eq!(page.iter().map(|r| r.id).collect::<Vec<_>>(), vec![ids[4], ids[3]]);
        let next = s.list_jobs(Some(ids[3]), 10, None, None).unwrap();
        assert_eq!(next.iter().map(|r| r.id).collect::<Vec<_>>(), vec![ids[2], ids[1], ids[0]]);
        let running = s.list_jobs(None, 10, Some(JobState::Running), None).unwrap();
        assert_eq!(running.iter().map(|r| r.id).collect::<Vec<_>>(), vec![ids[1]]);
        assert_eq!(s.list_jobs(None, 10, None, Some("alice")).unwrap().len(), 5);
        assert!(s.list_jobs(None, 10, None, Some("bob")).unwrap().is_empty());
    }

    #[test]
    fn deleting_a_finished_job_removes_all_its_rows_and_an_unfinished_one_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = Store::open(dir.path()).unwrap();
        let id = s.insert_job(&job(3), 0, |_| vec![]).unwrap();
        let other = s.insert_job(&job(3), 0, |_| vec![]).unwrap();
        assert!(s.delete_job(id).is_err(), "queued");
        let f = Finish { state: JobState::Cancelled, stop_reason: 0, error: String::new(), result: None, front: None };
        s.finish_job(id, &f, 1, (2, vec![])).unwrap();
        assert!(s.delete_job(id).unwrap());
        assert!(s.job(id).unwrap().is_none());
        assert!(s.events_after(id, 0, 10).unwrap().is_empty());
        assert!(!s.delete_job(id).unwrap(), "gone");
        assert!(s.job(other).unwrap().is_some(), "other jobs stay");
        let left: i64 = s.conn.query_row("SELECT COUNT(*) FROM points", [], |r| r.get(0)).unwrap();
        assert_eq!(left, 1);
    }

    #[test]
    fn a_version_1_store_is_migrated_and_its_jobs_have_no_owner() {
        let dir = tempfile::tempdir().unwrap();
        {
            // A version-1 store: the jobs table without `owner`.
            let conn = Connection::open(database_path(dir.path())).unwrap();
            let v1 = SCHEMA.replace("    owner TEXT NOT NULL DEFAULT '',\n", "");
            assert_ne!(v1, SCHEMA);
            conn.execute_batch(&v1).unwrap();
            conn.execute(
                "INSERT INTO jobs (name, state, spec, points, islands, total_generations, created_ms)
                 VALUES ('old', 1, x'00', 3, 1, 10, 0)",
                [],
            )
            .unwrap();
            conn.pragma_update(None, "user_version", 1).unwrap();
        }
        let s = Store::open_checked(dir.path(), false, 0).unwrap();
        let v: i64 = s.conn.pragma_query_value(None, "user_version", |r| r.get(0)).unwrap();
        assert_eq!(v, SCHEMA_VERSION);
        let rows = s.list_jobs(None, 10, None, None).unwrap();
        assert_eq!((rows.len(), rows[0].name.as_str(), rows[0].owner.as_str()), (1, "old", ""));
        drop(s);
        // Opening again migrates nothing twice.
        Store::open_checked(dir.path(), false, 0).unwrap();
    }

    #[test]
    fn a_jobs_seeds_are_stored_in_order_when_it_starts_kept_over_restarts_and_dropped_when_it_ends() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = Store::open_checked(dir.path(), false, 0).unwrap();
        let id = s.insert_job(&job(10), 0, |_| vec![1]).unwrap();
        let seeds = vec![("mwt".to_string(), vec![3, 4]), ("greedy".to_string(), vec![1])];
        s.start_job(id, 1, &seeds, &[], (2, vec![])).unwrap();
        assert_eq!(s.seeds(id).unwrap(), seeds);
        drop(s);
        let mut s = Store::open_checked(dir.path(), false, 0).unwrap();
        assert_eq!(s.seeds(id).unwrap(), seeds, "a restarted coordinator reads the same members");
        let f = Finish { state: JobState::Failed, stop_reason: 0, error: "x".into(), result: None, front: None };
        s.finish_job(id, &f, 2, (3, vec![])).unwrap();
        assert!(s.seeds(id).unwrap().is_empty(), "only a running job needs them");
        assert!(s.delete_job(id).unwrap());
    }

    #[test]
    fn a_version_2_store_is_migrated_with_no_seeds() {
        let dir = tempfile::tempdir().unwrap();
        {
            let conn = Connection::open(database_path(dir.path())).unwrap();
            let start = SCHEMA.find("CREATE TABLE IF NOT EXISTS seeds").unwrap();
            let end = start + SCHEMA[start..].find(");").unwrap() + 2;
            let v2 = format!("{}{}", &SCHEMA[..start], &SCHEMA[end..]);
            conn.execute_batch(&v2).unwrap();
            conn.execute(
                "INSERT INTO jobs (name, state, spec, points, islands, total_generations, created_ms)
                 VALUES ('old', 2, x'00', 3, 1, 10, 0)",
                [],
            )
            .unwrap();
            conn.pragma_update(None, "user_version", 2).unwrap();
        }
        let s = Store::open_checked(dir.path(), false, 0).unwrap();
        let v: i64 = s.conn.pragma_query_value(None, "user_version", |r| r.get(0)).unwrap();
        assert_eq!(v, SCHEMA_VERSION);
        let id = s.list_jobs(None, 10, None, None).unwrap()[0].id;
        assert!(s.seeds(id).unwrap().is_empty(), "a job from before the table seeded Delaunay alone");
    }

    #[test]
    fn a_jobs_geometry_is_stored_with_it_and_deleted_with_it() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = Store::open_checked(dir.path(), false, 0).unwrap();
        let with = s.insert_job(&NewJob { geometry: Some(vec![7, 8, 9]), ..job(5) }, 0, |_| vec![1]).unwrap();
        let without = s.insert_job(&job(5), 0, |_| vec![1]).unwrap();
        drop(s);
        let mut s = Store::open_checked(dir.path(), false, 0).unwrap();
        assert_eq!(s.geometry(with).unwrap(), Some(vec![7, 8, 9]));
        assert_eq!(s.geometry(without).unwrap(), None);
        assert!(s.job(with).unwrap().unwrap().has_geometry);
        assert!(!s.job(without).unwrap().unwrap().has_geometry);
        let f = Finish { state: JobState::Cancelled, stop_reason: 0, error: String::new(), result: None, front: None };
        s.finish_job(with, &f, 2, (2, vec![])).unwrap();
        assert_eq!(s.geometry(with).unwrap(), Some(vec![7, 8, 9]), "a finished job's result is rebuilt on it");
        assert!(s.delete_job(with).unwrap());
        let left: i64 = s.conn.query_row("SELECT COUNT(*) FROM geometry", [], |r| r.get(0)).unwrap();
        assert_eq!(left, 0);
    }

    #[test]
    fn a_version_4_store_is_migrated_with_no_geometry() {
        let dir = tempfile::tempdir().unwrap();
        {
            let conn = Connection::open(database_path(dir.path())).unwrap();
            let start = SCHEMA.find("CREATE TABLE IF NOT EXISTS geometry").unwrap();
            let end = start + SCHEMA[start..].find(");").unwrap() + 2;
            let v4 = format!("{}{}", &SCHEMA[..start], &SCHEMA[end..]);
            conn.execute_batch(&v4).unwrap();
            conn.execute(
                "INSERT INTO jobs (name, state, spec, points, islands, total_generations, created_ms)
                 VALUES ('old', 2, ?1, 3, 1, 10, 0)",
                params![seal(BlobKind::Spec, &[0])],
            )
            .unwrap();
            conn.pragma_update(None, "user_version", 4).unwrap();
        }
        let s = Store::open_checked(dir.path(), false, 0).unwrap();
        let v: i64 = s.conn.pragma_query_value(None, "user_version", |r| r.get(0)).unwrap();
        assert_eq!(v, SCHEMA_VERSION);
        let row = &s.list_jobs(None, 10, None, None).unwrap()[0];
        assert!(!row.has_geometry, "a job from before the table has bare points");
        assert_eq!(s.geometry(row.id).unwrap(), None);
    }
}
