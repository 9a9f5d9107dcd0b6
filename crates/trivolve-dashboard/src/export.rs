//! The files a job's result is downloaded as, and the names of its states:
//! one implementation for the dashboard and the CLI (`trivolve optimize -o`,
//! `trivolve result -o/--svg/--report` call these), so BEST.json, the SVG and
//! REPORT.json are the same bytes whichever wrote them.

use serde_json::{json, Value};
use trivolve_criteria::Criterion;
use trivolve_evolve::RunSpec;
use trivolve_geom::{DuplicatePolicy, Triangulation};
use trivolve_proto::v1::{self, JobState};

/// The result keys of a BEST.json and the best mesh's SVG options: the ones
/// `trivolve optimize` writes (one implementation, in trivolve-run).
pub use trivolve_run::{best_mesh_extra, best_svg_options};

/// The report of a cluster job (REPORT.json): the fields of `trivolve
/// optimize --report` the cluster knows (no initial best; the coordinator
/// keeps a bounded number of generation statistics per job). `r` must have
/// been fetched with its statistics.
pub fn job_report(r: &v1::JobResult, job: &v1::Job, spec: &RunSpec) -> Value {
    let stats: Vec<Vec<trivolve_evolve::GenerationStats>> =
        r.islands.iter().map(|i| i.generations.iter().map(trivolve_proto::stats_from_proto).collect()).collect();
    report(&ReportFields {
        job_id: &r.job_id,
        name: &job.name,
        state: state_name(r.state),
        spec,
        stop: stop_name(r.stop_reason),
        generations: r.generation,
        best_cost: r.cost,
        best_island: r.island,
        islands: &stats,
    })
}

/// What REPORT.json says of a cluster job, from whichever source holds it
/// (the dashboard's protobuf replies, the CLI's domain types).
pub struct ReportFields<'a> {
    /// The job's id.
    pub job_id: &'a str,
    /// Its label.
    pub name: &'a str,
    /// Its state's name ([`state_name`]).
    pub state: &'a str,
    /// Its spec.
    pub spec: &'a RunSpec,
    /// Why it stopped, as `trivolve optimize` spells it ([`stop_name`]).
    pub stop: &'a str,
    /// Generations run.
    pub generations: u64,
    /// The best cost and the island that found it.
    pub best_cost: f64,
    /// See [`ReportFields::best_cost`].
    pub best_island: u32,
    /// Per island, its generation statistics.
    pub islands: &'a [Vec<trivolve_evolve::GenerationStats>],
}

/// REPORT.json of a cluster job: one implementation for the dashboard and
/// `trivolve result --report`.
pub fn report(f: &ReportFields<'_>) -> Value {
    let spec = f.spec;
    json!({
        "trivolve_version": env!("CARGO_PKG_VERSION"),
        "job_id": f.job_id,
        "name": f.name,
        "state": f.state,
        "objective": spec.objective.to_string(),
        "seed": spec.seed,
        "evolve": spec.evolve,
        "archipelago": spec.archipelago,
        "termination": spec.termination,
        // A stop reason's serde name is its `name()` (a CLI test holds them equal).
        "stop": f.stop,
        "generations": f.generations,
        "best_cost": f.best_cost,
        "best_island": f.best_island,
        "islands": f.islands,
    })
}

/// A job state as people read it (`running`).
pub fn state_name(state: i32) -> &'static str {
    match JobState::try_from(state) {
        Ok(JobState::Queued) => "queued",
        Ok(JobState::Running) => "running",
        Ok(JobState::Succeeded) => "succeeded",
        Ok(JobState::Failed) => "failed",
        Ok(JobState::Cancelled) => "cancelled",
        _ => "unknown",
    }
}

/// A state name back (`all`: none).
pub fn state_from_name(name: &str) -> Option<JobState> {
    [JobState::Queued, JobState::Running, JobState::Succeeded, JobState::Failed, JobState::Cancelled]
        .into_iter()
        .find(|s| state_name(*s as i32) == name)
}

/// A proto stop reason as `trivolve optimize` names it
/// ([`StopReason::name`](trivolve_evolve::StopReason::name)); the
/// coordinator's own wall-time limit in the same style, "-" for none.
pub fn stop_name(reason: i32) -> &'static str {
    match trivolve_proto::stop_reason_from_proto(reason) {
        Some(r) => r.name(),
        None if reason == v1::StopReason::WallTimeLimit as i32 => "wall-time-limit",
        None => "-",
    }
}

/// Why a result from the coordinator cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ResultError {
    /// A field is missing or invalid.
    #[error("{job}: the coordinator sent {what}")]
    Invalid {
        /// The job id.
        job: String,
        /// What was wrong.
        what: String,
    },
    /// The job's spec is unusable.
    #[error("{job}: spec.{error}")]
    Spec {
        /// The job id.
        job: String,
        /// The field and what is wrong with it.
        error: String,
    },
}

/// The result's mesh, rebuilt on its points and geometry (a domain,
/// heights, check points) and validated.
pub fn result_mesh(r: &v1::JobResult) -> Result<Triangulation, ResultError> {
    let bad = |what: String| ResultError::Invalid { job: r.job_id.clone(), what };
    let points = r.points.as_ref().ok_or_else(|| bad("no points".into()))?;
    let region = trivolve_proto::region_from_proto(points, r.geometry.as_ref(), DuplicatePolicy::Refuse)
        .map_err(|e| bad(format!("unusable points or geometry: {e}")))?;
    let mesh = r.mesh.as_ref().ok_or_else(|| bad("no mesh".into()))?;
    trivolve_proto::mesh_from_proto(&region, mesh).map_err(|e| bad(format!("an invalid mesh: {e}")))
}

/// The job's spec as the coordinator runs it.
pub fn job_run_spec(job: &v1::Job) -> Result<RunSpec, ResultError> {
    let spec =
        job.spec.as_ref().ok_or_else(|| ResultError::Invalid { job: job.job_id.clone(), what: "no spec".into() })?;
    trivolve_proto::run_spec_from_job_spec(spec)
        .map_err(|e| ResultError::Spec { job: job.job_id.clone(), error: e.to_string() })
}

/// The mesh as the page's canvas reads it: little-endian `u32` point count,
/// `u32` triangle count, the points as `f64` x, y pairs, then three `u32`
/// vertex indices per triangle. Checked so the page never indexes past
/// the points.
pub fn mesh_binary(r: &v1::JobResult) -> Result<Vec<u8>, ResultError> {
    let bad = |what: &str| ResultError::Invalid { job: r.job_id.clone(), what: what.into() };
    let xy = r.points.as_ref().map(|p| p.xy.as_slice()).unwrap_or(&[]);
    let tris = r.mesh.as_ref().map(|m| m.triangles.as_slice()).unwrap_or(&[]);
    if !xy.len().is_multiple_of(2) || !tris.len().is_multiple_of(3) {
        return Err(bad("a mesh with a partial point or triangle"));
    }
    let n = xy.len() / 2;
    let (Ok(n32), Ok(m32)) = (u32::try_from(n), u32::try_from(tris.len() / 3)) else {
        return Err(bad("a mesh too large to draw"));
    };
    if tris.iter().any(|&v| v as usize >= n) {
        return Err(bad("a mesh whose triangles name missing points"));
    }
    let mut out = Vec::with_capacity(8 + xy.len() * 8 + tris.len() * 4);
    out.extend_from_slice(&n32.to_le_bytes());
    out.extend_from_slice(&m32.to_le_bytes());
    for v in xy {
        out.extend_from_slice(&v.to_le_bytes());
    }
    for v in tris {
        out.extend_from_slice(&v.to_le_bytes());
    }
    Ok(out)
}

/// Every criterion on `t`, in [`Criterion::ALL`] order: (code, paper's name, value).
pub fn criteria_table(t: &Triangulation) -> Vec<(&'static str, &'static str, f64)> {
    Criterion::ALL.iter().map(|c| (c.code(), c.name(), c.evaluate(t))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_names_round_trip() {
        for s in ["queued", "running", "succeeded", "failed", "cancelled"] {
            assert_eq!(state_from_name(s).map(|s| state_name(s as i32)), Some(s));
        }
        assert_eq!(state_from_name("all"), None);
        assert_eq!(state_name(99), "unknown");
    }

    #[test]
    fn the_binary_mesh_refuses_indices_past_the_points() {
        let mut r = v1::JobResult {
            job_id: "job-1".into(),
            points: Some(v1::Points { xy: vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0] }),
            mesh: Some(v1::Mesh { triangles: vec![0, 1, 2], edit: None }),
            ..v1::JobResult::default()
        };
        let b = mesh_binary(&r).unwrap();
        assert_eq!(b.len(), 8 + 6 * 8 + 3 * 4);
        assert_eq!(&b[..8], &[3, 0, 0, 0, 1, 0, 0, 0]);
        r.mesh = Some(v1::Mesh { triangles: vec![0, 1, 3], edit: None });
        assert!(mesh_binary(&r).unwrap_err().to_string().contains("missing points"));
        r.mesh = Some(v1::Mesh { triangles: vec![0, 1], edit: None });
        assert!(mesh_binary(&r).is_err());
    }
}
