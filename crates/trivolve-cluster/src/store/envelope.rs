//! The versioned envelope around every blob the job store keeps, and the
//! store's own encoding of the epoch driver.
//!
//! A blob is a 5-byte header, then its payload:
//!
//! | bytes | holds |
//! |---|---|
//! | 0..3 | `TVB`, the magic: a blob written without the envelope never passes for one |
//! | 3 | what the blob holds ([`BlobKind`]): a blob in the wrong column is caught |
//! | 4 | the payload's encoding version, per kind |
//!
//! Every kind but the driver holds a `trivolve.v1` protobuf message (version
//! 1; the proto's own rules keep it readable, checked by trivolve-proto's
//! descriptor test) or the job's points (version 1: little-endian f64
//! pairs). The driver is the exception that needed the envelope: version 1 is
//! the postcard encoding of `trivolve_evolve::EpochDriver` as schema
//! versions 1 to 3 stored it (read here through a frozen copy of that
//! layout, `LegacyDriver`, so a change to the driver's private fields
//! cannot make old stores unreadable); version 2, written since, holds only
//! what the driver learned (its epoch count and best-cost history, exact
//! doubles) and takes everything else from the job's spec, so it no longer
//! depends on the driver's fields at all.
//!
//! A Pareto job keeps its own kinds in the same columns: its driver
//! ([`BlobKind::ParetoDriver`]: the epoch count and the joint front's values
//! per generation, exact doubles, the rest from the job's spec), its
//! islands' checkpoints (`trivolve.v1.ParetoCheckpoint`) and its front
//! (`trivolve.v1.JobResult` holding only `front_criteria` and `front`).
//!
//! A version above what this build writes is refused, naming the job, the
//! kind and both versions ([`EnvelopeError::Newer`]); the store refuses a
//! whole data directory holding one when it opens (see `Store::open_checked`).
//! This module never touches SQLite: it turns payloads into blobs and back.

use serde::Deserialize;
use trivolve_evolve::pareto::{ParetoEpochDriver, ParetoSpec};
use trivolve_evolve::{EpochDriver, RunSpec};

use super::{format_job_id, JobId};

/// The first bytes of every blob.
pub const MAGIC: [u8; 3] = *b"TVB";

/// The header's length: the magic, the kind, the version.
pub const HEADER_LEN: usize = MAGIC.len() + 2;

/// What a blob holds (its header's fourth byte). The numbers are stored:
/// never renumber one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum BlobKind {
    /// `trivolve.v1.JobSpec`.
    Spec = 1,
    /// The job's distinct points.
    Points = 2,
    /// The epoch driver after the job's last finished epoch.
    Driver = 3,
    /// `trivolve.v1.IslandCheckpoint`.
    Checkpoint = 4,
    /// `trivolve.v1.EpochInput`.
    Input = 5,
    /// `trivolve.v1.Member` (an island's best, a job's result).
    Member = 6,
    /// `trivolve.v1.JobEvent`.
    Event = 7,
    /// `trivolve.v1.IslandStats`.
    Stats = 8,
    /// `trivolve.v1.Mesh` (a seeded initial member).
    Mesh = 9,
    /// A Pareto job's epoch driver after its last finished epoch.
    ParetoDriver = 10,
    /// `trivolve.v1.ParetoCheckpoint`.
    ParetoCheckpoint = 11,
    /// A Pareto job's front: `trivolve.v1.JobResult` with `front_criteria` and `front` only.
    Front = 12,
    /// `trivolve.v1.JobGeometry` (a job's domain, heights and check points; schema version 5).
    Geometry = 13,
}

impl BlobKind {
    /// Every kind, in header order.
    pub const ALL: [BlobKind; 13] = [
        BlobKind::Spec,
        BlobKind::Points,
        BlobKind::Driver,
        BlobKind::Checkpoint,
        BlobKind::Input,
        BlobKind::Member,
        BlobKind::Event,
        BlobKind::Stats,
        BlobKind::Mesh,
        BlobKind::ParetoDriver,
        BlobKind::ParetoCheckpoint,
        BlobKind::Front,
        BlobKind::Geometry,
    ];

    /// The version this build writes, and the newest it reads.
    pub const fn current(self) -> u8 {
        match self {
            BlobKind::Driver => DRIVER_RECORD,
            _ => 1,
        }
    }

    /// The oldest version this build reads (every version since the first).
    pub const fn oldest(self) -> u8 {
        1
    }

    fn from_byte(b: u8) -> Option<BlobKind> {
        BlobKind::ALL.into_iter().find(|k| *k as u8 == b)
    }

    /// What the blob holds, for messages.
    pub fn name(self) -> &'static str {
        match self {
            BlobKind::Spec => "job spec",
            BlobKind::Points => "points",
            BlobKind::Driver => "epoch driver",
            BlobKind::Checkpoint => "island checkpoint",
            BlobKind::Input => "epoch input",
            BlobKind::Member => "member",
            BlobKind::Event => "job event",
            BlobKind::Stats => "island statistics",
            BlobKind::Mesh => "initial member",
            BlobKind::ParetoDriver => "Pareto epoch driver",
            BlobKind::ParetoCheckpoint => "Pareto island checkpoint",
            BlobKind::Front => "Pareto front",
            BlobKind::Geometry => "geometry",
        }
    }
}

impl std::fmt::Display for BlobKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The driver's version 1: postcard of the whole `EpochDriver` (schema versions 1-3).
const DRIVER_LEGACY: u8 = 1;
/// The driver's version 2: the epoch count and the best-cost history.
const DRIVER_RECORD: u8 = 2;

/// Why a stored blob cannot be read; each names the job and what the blob holds.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EnvelopeError {
    /// The blob lacks the envelope's version header.
    #[error("{}: the stored {kind} has no version header (not written by trivolve, or damaged)", format_job_id(*job))]
    Unversioned {
        /// The job it belongs to.
        job: JobId,
        /// What it should hold.
        kind: BlobKind,
    },
    /// The blob's header names another kind than the column holds.
    #[error("{}: the stored {expected} holds a blob of kind {found}", format_job_id(*job))]
    WrongKind {
        /// The job it belongs to.
        job: JobId,
        /// The kind the column holds.
        expected: BlobKind,
        /// The kind byte in the header.
        found: u8,
    },
    /// The blob is in an encoding version newer than this build's (written by a newer trivolve).
    #[error(
        "{}: the stored {kind} is in encoding version {version}, newer than this build's {}",
        format_job_id(*job),
        kind.current()
    )]
    Newer {
        /// The job it belongs to.
        job: JobId,
        /// What it holds.
        kind: BlobKind,
        /// Its encoding version.
        version: u8,
    },
    /// The blob's encoding version is not one this build reads (below the oldest it knows).
    #[error(
        "{}: the stored {kind} is in encoding version {version}; this build reads versions {} to {}",
        format_job_id(*job),
        kind.oldest(),
        kind.current()
    )]
    Unknown {
        /// The job it belongs to.
        job: JobId,
        /// What it holds.
        kind: BlobKind,
        /// Its encoding version.
        version: u8,
    },
    /// The blob's header is fine but its payload does not decode.
    #[error("{}: the stored {kind} (encoding version {version}) does not decode: {reason}", format_job_id(*job))]
    Payload {
        /// The job it belongs to.
        job: JobId,
        /// What it holds.
        kind: BlobKind,
        /// Its encoding version.
        version: u8,
        /// The decoder's error.
        reason: String,
    },
}

impl EnvelopeError {
    /// Whether the blob was written by a newer trivolve (rather than damaged).
    pub fn is_newer(&self) -> bool {
        matches!(self, EnvelopeError::Newer { .. })
    }
}

/// The header of `kind`'s blobs of `version`.
pub fn header(kind: BlobKind, version: u8) -> [u8; HEADER_LEN] {
    [MAGIC[0], MAGIC[1], MAGIC[2], kind as u8, version]
}

/// `payload` as a blob of `kind`, in the version this build writes.
pub fn seal(kind: BlobKind, payload: &[u8]) -> Vec<u8> {
    seal_version(kind, kind.current(), payload)
}

/// `payload` as a blob of `kind` and `version` (the schema migration marks
/// blobs of older builds with the version they were written in).
pub fn seal_version(kind: BlobKind, version: u8, payload: &[u8]) -> Vec<u8> {
    let mut blob = Vec::with_capacity(HEADER_LEN + payload.len());
    blob.extend_from_slice(&header(kind, version));
    blob.extend_from_slice(payload);
    blob
}

/// The version and payload of job `job`'s blob of `kind`, or why it cannot
/// be read by this build.
pub fn open(kind: BlobKind, job: JobId, blob: &[u8]) -> Result<(u8, &[u8]), EnvelopeError> {
    if blob.len() < HEADER_LEN || blob[..MAGIC.len()] != MAGIC {
        return Err(EnvelopeError::Unversioned { job, kind });
    }
    let (found, version) = (blob[3], blob[4]);
    if BlobKind::from_byte(found) != Some(kind) {
        return Err(EnvelopeError::WrongKind { job, expected: kind, found });
    }
    if version > kind.current() {
        return Err(EnvelopeError::Newer { job, kind, version });
    }
    if version < kind.oldest() {
        return Err(EnvelopeError::Unknown { job, kind, version });
    }
    Ok((version, &blob[HEADER_LEN..]))
}

/// [`open`] for a column that holds any of `kinds` (the first is the one
/// named when the header holds another).
pub fn open_any<'a>(kinds: &[BlobKind], job: JobId, blob: &'a [u8]) -> Result<(u8, &'a [u8]), EnvelopeError> {
    let found = blob.get(3).and_then(|&b| BlobKind::from_byte(b));
    let kind = found.filter(|k| kinds.contains(k)).unwrap_or(kinds[0]);
    open(kind, job, blob)
}

/// The payload of a blob of a kind that has one version (every kind but
/// the driver), taken out of `blob` without copying it.
pub fn unseal(kind: BlobKind, job: JobId, mut blob: Vec<u8>) -> Result<Vec<u8>, EnvelopeError> {
    debug_assert_eq!(kind.oldest(), kind.current(), "{kind} has versions to tell apart");
    open(kind, job, &blob)?;
    blob.drain(..HEADER_LEN);
    Ok(blob)
}

/// The driver as a blob: version 2, what it learned (the epochs finished,
/// then one best-ever cost per generation, little-endian); the rest is the
/// job's spec.
pub fn seal_driver(driver: &EpochDriver) -> Vec<u8> {
    let mut payload = Vec::with_capacity(8 + 8 * driver.history().len());
    payload.extend_from_slice(&driver.epoch().to_le_bytes());
    for cost in driver.history() {
        payload.extend_from_slice(&cost.to_le_bytes());
    }
    seal(BlobKind::Driver, &payload)
}

/// Job `job`'s driver from its blob and the job's spec (what a version-2
/// blob leaves out, and what a version-1 blob must agree with).
pub fn open_driver(job: JobId, blob: &[u8], spec: &RunSpec) -> Result<EpochDriver, EnvelopeError> {
    let kind = BlobKind::Driver;
    let (version, payload) = open(kind, job, blob)?;
    let bad = |reason: String| EnvelopeError::Payload { job, kind, version, reason };
    let (epoch, history) = match version {
        DRIVER_LEGACY => legacy_progress(payload, spec).map_err(bad)?,
        DRIVER_RECORD => {
            if payload.len() < 8 || !(payload.len() - 8).is_multiple_of(8) {
                return Err(bad(format!("{} bytes, not an epoch count and whole costs", payload.len())));
            }
            let (epoch, costs) = payload.split_at(8);
            (u64::from_le_bytes(le8(epoch)), costs.chunks_exact(8).map(|c| f64::from_le_bytes(le8(c))).collect())
        }
        _ => return Err(EnvelopeError::Unknown { job, kind, version }),
    };
    Ok(EpochDriver::resume(spec.archipelago.clone(), spec.termination.clone(), spec.seed, epoch, history))
}

/// A Pareto job's driver as a blob (version 1): the epochs finished and the
/// number of criteria (u64, u32), then per generation of the history its
/// member count (u32) and their values (f64 each), little-endian; the rest
/// is the job's spec.
pub fn seal_pareto_driver(driver: &ParetoEpochDriver) -> Vec<u8> {
    let history = driver.history();
    let criteria = history.iter().flatten().next().map_or(0, Vec::len);
    let mut payload = Vec::new();
    payload.extend_from_slice(&driver.epoch().to_le_bytes());
    payload.extend_from_slice(&(criteria as u32).to_le_bytes());
    for front in history {
        payload.extend_from_slice(&(front.len() as u32).to_le_bytes());
        for v in front.iter().flatten() {
            payload.extend_from_slice(&v.to_le_bytes());
        }
    }
    seal(BlobKind::ParetoDriver, &payload)
}

/// Job `job`'s Pareto driver from its blob and the job's spec.
pub fn open_pareto_driver(job: JobId, blob: &[u8], spec: &ParetoSpec) -> Result<ParetoEpochDriver, EnvelopeError> {
    let kind = BlobKind::ParetoDriver;
    let (version, payload) = open(kind, job, blob)?;
    let bad = |reason: String| EnvelopeError::Payload { job, kind, version, reason };
    if payload.len() < 12 {
        return Err(bad(format!("{} bytes, not an epoch count and a number of criteria", payload.len())));
    }
    let epoch = u64::from_le_bytes(le8(&payload[..8]));
    let criteria = u32::from_le_bytes(le4(&payload[8..12])) as usize;
    let mut history: Vec<Vec<Vec<f64>>> = Vec::new();
    let mut at = 12;
    while at < payload.len() {
        if payload.len() < at + 4 {
            return Err(bad(format!("{} bytes, cut short in generation {}", payload.len(), history.len())));
        }
        let members = u32::from_le_bytes(le4(&payload[at..at + 4])) as usize;
        at += 4;
        if criteria == 0 && members > 0 {
            return Err(bad(format!("{members} members of no criteria in generation {}", history.len())));
        }
        let len = members.saturating_mul(criteria).saturating_mul(8);
        if payload.len() - at < len {
            return Err(bad(format!("{} bytes, cut short in generation {}", payload.len(), history.len())));
        }
        let values: Vec<f64> = payload[at..at + len].chunks_exact(8).map(|c| f64::from_le_bytes(le8(c))).collect();
        at += len;
        history.push(values.chunks(criteria.max(1)).map(<[f64]>::to_vec).collect());
    }
    if history.is_empty() {
        return Err(bad("no history (not even the initial front)".into()));
    }
    Ok(ParetoEpochDriver::resume(spec, epoch, history))
}

fn le4(bytes: &[u8]) -> [u8; 4] {
    let mut a = [0u8; 4];
    a.copy_from_slice(bytes);
    a
}

fn le8(bytes: &[u8]) -> [u8; 8] {
    let mut a = [0u8; 8];
    a.copy_from_slice(bytes);
    a
}

/// `trivolve_evolve::EpochDriver`'s serde layout when schema versions 1-3
/// stored it with postcard, frozen here: postcard is not self-describing,
/// so reading the history means reading every field before it.
#[derive(Deserialize)]
struct LegacyDriver {
    spec: LegacyArchipelago,
    termination: LegacyTermination,
    seed: u64,
    generation: u64,
    epoch: u64,
    history: Vec<f64>,
}

#[derive(Deserialize)]
struct LegacyArchipelago {
    islands: u64,
    migration_interval: u64,
    migrants: u64,
    topology: LegacyTopology,
}

#[derive(Deserialize)]
enum LegacyTopology {
    Ring,
    Full,
    Random,
}

#[derive(Deserialize)]
struct LegacyTermination {
    generations: u64,
    stagnation: Option<(f64, f64)>,
    time_limit: Option<std::time::Duration>,
    target: Option<f64>,
}

/// The epoch count and history of a version-1 driver, checked against the
/// spec it was stored beside (a mismatch would resume another run).
fn legacy_progress(payload: &[u8], spec: &RunSpec) -> Result<(u64, Vec<f64>), String> {
    let d: LegacyDriver = postcard::from_bytes(payload).map_err(|e| e.to_string())?;
    let a = &spec.archipelago;
    let topology = match d.spec.topology {
        LegacyTopology::Ring => trivolve_evolve::Topology::Ring,
        LegacyTopology::Full => trivolve_evolve::Topology::Full,
        LegacyTopology::Random => trivolve_evolve::Topology::Random,
    };
    let t = &spec.termination;
    let same = d.spec.islands == a.islands as u64
        && d.spec.migration_interval == a.migration_interval
        && d.spec.migrants == a.migrants as u64
        && topology == a.topology
        && d.termination.generations == t.generations
        && d.termination.stagnation == t.stagnation.map(|s| (s.window, s.min_improvement))
        && d.termination.time_limit == t.time_limit
        && d.termination.target == t.target
        && d.seed == spec.seed;
    if !same {
        return Err("its archipelago, termination or seed differ from the job's spec".into());
    }
    if d.generation != d.history.len() as u64 {
        return Err(format!("{} generations with {} best costs", d.generation, d.history.len()));
    }
    Ok((d.epoch, d.history))
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use trivolve_criteria::Objective;
    use trivolve_evolve::{ArchipelagoSpec, EvolveSpec, GenerationStats, Stagnation, Termination, Topology};

    pub(crate) fn spec() -> RunSpec {
        RunSpec {
            objective: Objective::parse("mw").unwrap(),
            evolve: EvolveSpec::default(),
            archipelago: ArchipelagoSpec { islands: 3, migration_interval: 4, migrants: 1, topology: Topology::Random },
            termination: Termination {
                generations: 40,
                stagnation: Some(Stagnation { window: 0.5, min_improvement: 0.001 }),
                time_limit: Some(std::time::Duration::from_millis(90_500)),
                target: Some(-1.5),
            },
            seed: 99,
            vertex_order: trivolve_evolve::VertexOrder::Input,
        }
    }

    /// A driver of `spec()` after three epochs with awkward doubles.
    fn driver() -> EpochDriver {
        let s = spec();
        let mut d = EpochDriver::new(s.archipelago, s.termination, s.seed);
        let mut best = 10.0_f64;
        for _ in 0..3 {
            let stats: Vec<Vec<GenerationStats>> = (0..3)
                .map(|i| {
                    (0..4)
                        .map(|g| {
                            best = best * 0.9 - f64::EPSILON * f64::from(i + g);
                            GenerationStats { best_ever: best, ..GenerationStats::default() }
                        })
                        .collect()
                })
                .collect();
            let refs: Vec<&[GenerationStats]> = stats.iter().map(Vec::as_slice).collect();
            d.finish_epoch(&refs, &[vec![1.0, 2.0], vec![3.0, 4.0], vec![5.0, 6.0]], std::time::Duration::ZERO);
        }
        d
    }

    #[test]
    fn a_driver_survives_its_blob_bit_for_bit() {
        let d = driver();
        let blob = seal_driver(&d);
        assert_eq!(&blob[..HEADER_LEN], b"TVB\x03\x02");
        let back = open_driver(5, &blob, &spec()).unwrap();
        assert_eq!(back, d);
        assert_eq!(back.epoch(), 3);
        assert!(back.history().iter().zip(d.history()).all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    /// A driver of `spec()` as schema versions 1-3 stored it: postcard of
    /// the whole `EpochDriver` after 2 epochs of 2 generations (best costs
    /// 3.5, 2.25, 2.25, 1), written out byte for byte so that it stays what
    /// old stores hold whatever the driver becomes.
    pub(crate) const LEGACY_DRIVER: &str =
        "030401022801000000000000e03ffca9f1d24d62503f015a80cab5ee0101000000000000f8bf6304020400000000\
                                 00000c4000000000000002400000000000000240000000000000f03f";

    pub(crate) fn unhex(s: &str) -> Vec<u8> {
        (0..s.len()).step_by(2).map(|i| u8::from_str_radix(&s[i..i + 2], 16).unwrap()).collect()
    }

    /// What [`LEGACY_DRIVER`] holds.
    pub(crate) fn legacy_driver() -> EpochDriver {
        let s = spec();
        EpochDriver::resume(s.archipelago, s.termination, s.seed, 2, vec![3.5, 2.25, 2.25, 1.0])
    }

    #[test]
    fn a_version_1_driver_of_an_older_store_is_read_through_the_frozen_layout() {
        let want = legacy_driver();
        let old = seal_version(BlobKind::Driver, 1, &unhex(LEGACY_DRIVER));
        assert_eq!(open_driver(5, &old, &spec()).unwrap(), want);
        // A legacy driver of another run is refused, not resumed.
        let mut other = spec();
        other.seed = 100;
        let e = open_driver(5, &old, &other).unwrap_err();
        assert!(e.to_string().contains("job-5: the stored epoch driver (encoding version 1) does not decode"), "{e}");
        assert!(e.to_string().contains("differ from the job's spec"), "{e}");
    }

    #[test]
    fn a_newer_or_unknown_version_is_refused_naming_the_job_the_kind_and_the_versions() {
        let blob = seal_version(BlobKind::Driver, 3, &[0; 8]);
        let e = open_driver(7, &blob, &spec()).unwrap_err();
        assert!(e.is_newer());
        assert_eq!(e.to_string(), "job-7: the stored epoch driver is in encoding version 3, newer than this build's 2");
        let e = unseal(BlobKind::Checkpoint, 7, seal_version(BlobKind::Checkpoint, 2, b"x")).unwrap_err();
        assert!(e.is_newer() && e.to_string().contains("island checkpoint is in encoding version 2"), "{e}");
        let e = unseal(BlobKind::Event, 7, seal_version(BlobKind::Event, 0, b"x")).unwrap_err();
        assert!(matches!(e, EnvelopeError::Unknown { version: 0, .. }), "{e}");
    }

    #[test]
    fn a_blob_without_the_header_or_of_another_kind_is_refused() {
        let e = unseal(BlobKind::Spec, 1, vec![0x0a, 0x03, 1, 2, 3]).unwrap_err();
        assert_eq!(e, EnvelopeError::Unversioned { job: 1, kind: BlobKind::Spec });
        let e = unseal(BlobKind::Spec, 1, b"TV".to_vec()).unwrap_err();
        assert_eq!(e, EnvelopeError::Unversioned { job: 1, kind: BlobKind::Spec });
        let e = unseal(BlobKind::Spec, 1, seal(BlobKind::Event, b"")).unwrap_err();
        assert_eq!(e, EnvelopeError::WrongKind { job: 1, expected: BlobKind::Spec, found: 7 });
        assert_eq!(unseal(BlobKind::Event, 1, seal(BlobKind::Event, b"abc")).unwrap(), b"abc");
    }

    #[test]
    fn a_truncated_driver_record_is_refused() {
        let mut blob = seal_driver(&driver());
        blob.pop();
        let e = open_driver(2, &blob, &spec()).unwrap_err();
        assert!(matches!(e, EnvelopeError::Payload { version: 2, .. }), "{e}");
    }

    #[test]
    fn kinds_have_distinct_stored_numbers() {
        for (i, k) in BlobKind::ALL.into_iter().enumerate() {
            assert_eq!(k as u8, i as u8 + 1);
            assert_eq!(BlobKind::from_byte(k as u8), Some(k));
        }
        assert_eq!(BlobKind::from_byte(0), None);
    }

    #[test]
    fn a_pareto_driver_comes_back_bit_for_bit_and_a_cut_one_is_refused_naming_the_job() {
        use trivolve_evolve::pareto::{ParetoEpoch, ParetoGenerationStats, Selection};
        let s = spec();
        let p = ParetoSpec {
            evolve: s.evolve,
            archipelago: s.archipelago,
            generations: 40,
            seed: 99,
            selection: Selection::Hypervolume,
        };
        let mut d = ParetoEpochDriver::new(&p, &[]);
        let front = vec![vec![0.1 + f64::EPSILON, -2.5], vec![f64::MIN_POSITIVE, 7.0]];
        let e =
            ParetoEpoch { stats: vec![ParetoGenerationStats::default(); 4], fronts: vec![front; 4], emigrants: vec![] };
        d.finish_epoch(&[&e, &e, &e]);
        let blob = seal_pareto_driver(&d);
        assert_eq!(blob[..HEADER_LEN], header(BlobKind::ParetoDriver, 1));
        assert_eq!(open_pareto_driver(4, &blob, &p).unwrap(), d);
        let e = open_pareto_driver(4, &blob[..blob.len() - 3], &p).unwrap_err().to_string();
        assert!(e.starts_with("job-4: the stored Pareto epoch driver (encoding version 1) does not decode"), "{e}");
        // A single-objective driver is not read as a Pareto one, nor the other way round.
        let single = open_driver(4, &blob, &spec()).unwrap_err();
        assert!(matches!(single, EnvelopeError::WrongKind { expected: BlobKind::Driver, .. }), "{single:?}");
        let wrong = open_pareto_driver(4, &seal_driver(&driver()), &p).unwrap_err();
        assert!(matches!(wrong, EnvelopeError::WrongKind { expected: BlobKind::ParetoDriver, .. }), "{wrong:?}");
        // A column of two kinds reads either, and names its first for any other.
        assert!(open_any(&[BlobKind::Driver, BlobKind::ParetoDriver], 4, &blob).is_ok());
        let other = open_any(&[BlobKind::Checkpoint, BlobKind::ParetoCheckpoint], 4, &blob).unwrap_err();
        assert!(matches!(other, EnvelopeError::WrongKind { expected: BlobKind::Checkpoint, .. }), "{other:?}");
    }
}
