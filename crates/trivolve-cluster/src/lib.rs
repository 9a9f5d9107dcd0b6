//! `trivolve-cluster`: the distributed island model of trivolve. One [`Coordinator`] keeps jobs in a SQLite store and drives
//! their islands in epochs; any number of [`Worker`]s dial it, hold one
//! bidirectional stream each, and run island epochs on their cores. The
//! protocol is `proto/trivolve/v1/` (crate `trivolve-proto`).
//!
//! # The properties, and where they come from
//!
//! - **Determinism.** A job's result is bit-identical to
//!   `trivolve_evolve::optimize` with the same points and spec, whatever the
//!   number of workers, their speed or their failures: workers run the same
//!   `Island` type; the coordinator takes the local archipelago's decisions
//!   with the same `EpochDriver`, in island order, after every island of an
//!   epoch has reported; meshes cross the network as triangle arrays that
//!   rebuild identical structures; costs travel bit for bit.
//! - **Recovery.** An island lost with its worker (stream closed, heartbeats
//!   stopped, epoch deadline overrun) restarts on another worker from its
//!   last checkpoint, and the epochs since are replayed from stored inputs.
//!   A restarted coordinator resumes every job from the store.
//! - **Durability.** A job is stored before `SubmitJob` answers; every epoch
//!   is committed in one transaction; a finished result is never rewritten.
//!
//! # Modules
//!
//! - [`coordinator`]: the gRPC services (`Jobs`, `Cluster`, health,
//!   reflection) and the [`Coordinator`] handle.
//! - [`job`]: the cluster's own model of a job (its state, view, events,
//!   result and spec, as the client returns them); `wire`: its
//!   conversions to and from protobuf, for the gRPC edge only.
//! - `task`: what the engine and a worker say to each other (epochs to
//!   run, their reports), in the cluster's own types; `wire` converts them.
//! - `engine`: the single thread that owns jobs, islands and workers, and
//!   runs the epochs (see its docs for the scheduling rules).
//! - `lifecycle`: how a job ends (cancelled, failed, past a time limit) and
//!   which workers a tick finds gone, pure functions the engine applies.
//! - `running`: a running job in memory and the pure decisions on it (an
//!   epoch's end, a worker lost, islands placed and moved), effects out for
//!   the engine to apply.
//! - `schedule`: where islands run (placing, rebalancing at epoch
//!   boundaries), pure functions of loads and capacities.
//! - `placement`: how many islands each worker is given, from its claim and
//!   its measured throughput (a pure state machine the engine feeds).
//! - [`store`]: the SQLite job store.
//! - [`worker`]: the [`Worker`].
//! - [`client`]: a blocking `Jobs` client speaking the types of [`job`].
//! - [`config`]: what an operator sets.
//! - [`auth`]: bearer tokens; [`tls`]: TLS for both services and the URLs
//!   clients and workers accept; [`text`]: client-chosen text made printable.
//! - [`metrics`]: Prometheus metrics and health over HTTP (`--metrics`).
//!
//! **Architecture invariant:** this crate never reimplements an operator or
//! a migration rule: islands are `trivolve_evolve::Island`, epochs and
//! migration are `trivolve_evolve::EpochDriver`. It knows protobuf types
//! only through `trivolve-proto`, and nothing of terminals or user files.

pub mod auth;
pub mod client;
pub mod config;
pub mod coordinator;
mod engine;
#[cfg(feature = "fault-injection")]
mod fault;
pub mod job;
mod lifecycle;
pub mod metrics;
mod placement;
mod running;
mod schedule;
pub mod store;
mod task;
pub mod text;
pub mod tls;
mod wire;
pub mod worker;

pub use client::{check_health, Client, ClientError, TransportError};
pub use config::{CoordinatorConfig, Limits, WorkerConfig};
pub use coordinator::Coordinator;
pub use engine::{EpochTimings, Snapshot, WorkerId, WorkerInfo};
#[cfg(feature = "fault-injection")]
pub use fault::{Fault, Gate, JobClock, SeedsFault};
pub use job::{Front, FrontMember, JobEvent, JobResult, JobSpec, JobState, JobView, NewJob, ParetoCriteria, Stop};
pub use tls::{Dial, TlsIdentity};
/// The gRPC status code of a failed [`Client`] call ([`ClientError::code`]).
pub use tonic::Code;
pub use worker::Worker;

/// Why a coordinator, worker or client could not start or run.
#[derive(Debug, thiserror::Error)]
pub enum ClusterError {
    /// The job store cannot be opened, read or written.
    #[error(transparent)]
    Store(#[from] store::StoreError),
    /// The listen address cannot be bound (in use, or not this host's).
    #[error("cannot listen on {addr}")]
    Listen {
        /// The address asked for.
        addr: std::net::SocketAddr,
        /// Why binding it failed.
        #[source]
        source: std::io::Error,
    },
    /// The tokio runtime could not start.
    #[error("cannot start the runtime")]
    Runtime(#[source] std::io::Error),
    /// The worker's rayon pool could not start.
    #[error("cannot start the thread pool: {0}")]
    Pool(#[source] rayon::ThreadPoolBuildError),
    /// The gRPC reflection service could not be built.
    #[error("server reflection: {0}")]
    Reflection(#[source] tonic_reflection::server::Error),
    /// A worker or client could not reach the coordinator.
    #[error("cannot reach the coordinator at {url}: {source}")]
    Connect {
        /// The coordinator's URL as given.
        url: String,
        /// Why the dial failed.
        source: tls::DialError,
    },
    /// A worker's or client's own token cannot be sent.
    #[error("the token: {0}")]
    Token(#[from] auth::TokenError),
    /// A non-loopback address without tokens and without `insecure`.
    #[error(transparent)]
    Insecure(#[from] auth::InsecureListen),
    /// The TLS certificate or key cannot be used (the cause is the source).
    #[error("TLS: the certificate or key is unusable")]
    Tls(#[source] tonic::transport::Error),
    /// The engine task panicked (a bug); the coordinator stops rather than serve from a lost state.
    #[error("the coordinator's engine panicked")]
    EnginePanicked,
}

#[cfg(test)]
mod tests {
    /// The modules that decide, and the engine's state, see only the
    /// cluster's own types: protobuf is converted at the gRPC edge (`wire`,
    /// the service handlers, the worker, the client) and nowhere else.
    #[test]
    fn only_the_grpc_edge_names_protobuf_types() {
        let deciding = [
            ("engine.rs", include_str!("engine.rs")),
            ("running.rs", include_str!("running.rs")),
            ("task.rs", include_str!("task.rs")),
            ("lifecycle.rs", include_str!("lifecycle.rs")),
            ("schedule.rs", include_str!("schedule.rs")),
            ("placement.rs", include_str!("placement.rs")),
            ("job.rs", include_str!("job.rs")),
        ];
        for (file, text) in deciding {
            let before_tests = text.split("#[cfg(test)]").next().unwrap_or(text);
            // Code only: docs may say where protobuf is converted.
            let code: Vec<&str> = before_tests.lines().filter(|l| !l.trim_start().starts_with("//")).collect();
            for needle in ["v1::", "trivolve_proto::v1", "prost::"] {
                assert!(
                    !code.iter().any(|l| l.contains(needle)),
                    "{file} names `{needle}`: convert in wire.rs instead"
                );
            }
        }
    }
}
