//! `trivolve-proto`: the gRPC protocol of trivolve (`proto/trivolve/v1/`), as
//! generated tonic/prost code ([`v1`]), and the conversions between its
//! messages and the core types of `trivolve-geom`, `-criteria` and `-evolve`.
//!
//! - [`v1`]: the generated messages, the `Jobs` service (the client API) and
//!   the `Cluster` service (the coordinator–worker stream), clients and servers.
//! - [`spec`]: `JobSpec` <-> [`RunSpec`](trivolve_evolve::RunSpec), with every
//!   invalid field reported as a [`FieldError`] naming the field's path, and
//!   a job's Pareto part (`JobSpec.pareto`: its criteria and selection).
//! - [`mesh`]: points, meshes, members (an `Individual`), checkpoints (of
//!   single- and multi-objective islands) and statistics. Points travel as one packed `repeated double`, meshes as one
//!   packed `repeated uint32`; whatever arrives is validated before use.
//! - [`edit`]: lists of meshes whose members are edits of earlier ones (the
//!   coordinator–worker stream's elites, immigrants and checkpoints).
//! - [`geometry`]: a job's domain, heights and check points (`JobGeometry`)
//!   and the region they make with its points, checked as `trivolve
//!   optimize` checks them.
//! - [`FILE_DESCRIPTOR_SET`]: the encoded descriptors, for server reflection.
//!
//! **Architecture invariant:** this is the only crate that knows protobuf
//! types. It does no I/O and holds no state; the cluster crate and the CLI
//! talk to the core types through the functions here, never by hand.

pub mod edit;
pub mod geometry;
pub mod mesh;
pub mod spec;

/// The generated code of package `trivolve.v1`.
#[allow(clippy::all, clippy::pedantic, missing_docs)]
pub mod v1 {
    tonic::include_proto!("trivolve.v1");
}

/// The encoded `FileDescriptorSet` of `trivolve/v1/*.proto` (for
/// `tonic-reflection`).
pub const FILE_DESCRIPTOR_SET: &[u8] = tonic::include_file_descriptor_set!("trivolve_descriptor");

/// The version of the coordinator–worker protocol this build speaks
/// (`Hello.protocol_version`); a coordinator refuses workers of another.
/// Version 2: `LoadJob.initial` (the seeded members a fresh island starts
/// with); a version-1 worker would ignore it and start islands differently.
/// Version 3: Pareto islands (`RunEpoch.start.pareto_checkpoint`,
/// `EpochInput.pareto_immigrants`, `EpochDone.pareto_*`), which a version-2
/// worker would run as single-objective islands; and `LoadJob.geometry` (a
/// job's domain, heights and check points), which a version-2 worker would
/// ignore, running the convex hull of bare points.
/// Version 4: meshes of a list as edits of an earlier one (`Mesh.edit`:
/// elites and best, immigrants, checkpoints, Pareto emigrants), which a
/// version-3 build would read as empty meshes.
pub const PROTOCOL_VERSION: u32 = 4;

/// A message field that is missing or out of range. `field` is the field's
/// path from the message the caller converted (`evolve.p_mutation`,
/// `objective.structure.terms[1].weight`); [`FieldError::under`] prefixes it
/// with the enclosing field (`spec.`).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct FieldError {
    /// The field's path from the converted message (`evolve.p_mutation`).
    pub field: String,
    /// What is wrong with its value, phrased for the user.
    pub reason: String,
}

impl FieldError {
    /// The error for the field at path `field`, with `reason` saying what is wrong.
    pub fn new(field: impl Into<String>, reason: impl Into<String>) -> Self {
        FieldError { field: field.into(), reason: reason.into() }
    }

    /// The same error with `prefix.` in front of its field.
    pub fn under(self, prefix: &str) -> Self {
        FieldError { field: format!("{prefix}.{}", self.field), reason: self.reason }
    }
}

impl From<FieldError> for tonic::Status {
    /// INVALID_ARGUMENT, the message starting with the field's path.
    /// The reply echoes at most 1,000 characters of the reason (which may
    /// quote the input: an objective, an identifier).
    fn from(e: FieldError) -> Self {
        let message = e.to_string();
        let message = match message.char_indices().nth(1000) {
            Some((cut, _)) => format!("{}…", &message[..cut]),
            None => message,
        };
        tonic::Status::invalid_argument(message)
    }
}

pub use geometry::{domain_from_proto, domain_to_proto, geometry_of, geometry_to_proto, region_from_proto};
pub use mesh::{
    checkpoint_from_proto, checkpoint_to_proto, member_from_proto, member_to_proto, members_from_proto,
    members_to_proto, mesh_from_proto, mesh_to_proto, meshes_from_proto, meshes_to_proto, pareto_checkpoint_from_proto,
    pareto_checkpoint_to_proto, pareto_generation_from_proto, pareto_generation_to_proto, point_set_from_proto,
    points_from_proto, points_to_proto, raw_members_from_proto, stats_from_proto, stats_to_proto, triangles_from_proto,
    triangles_to_proto, triangulations_from_proto, MeshForm, RawMember,
};
pub use spec::{
    job_spec_from_run_and_initial, job_spec_from_run_spec, pareto_from_proto, pareto_to_proto,
    run_and_initial_from_job_spec, run_spec_from_job_spec, stop_reason_from_proto, stop_reason_to_proto,
};
