//! A blocking client of the `Jobs` API, for the command line and for tests:
//! one small tokio runtime inside, nothing async outside. It speaks the
//! cluster's own types ([`crate::job`]): replies are converted and checked
//! at this edge, and a failure is a [`ClientError`].

use std::time::Duration;

use tonic::service::interceptor::InterceptedService;
use tonic::transport::Channel;
use tonic::{Code, Status};
use trivolve_proto::v1::jobs_client::JobsClient;
use trivolve_proto::{v1, FieldError};

use crate::auth::AddToken;
use crate::config::Limits;
use crate::job::{JobEvent, JobPage, JobResult, JobState, JobView, NewJob, WorkerView};
use crate::tls::Dial;
use crate::{wire, ClusterError};

/// A connection to a coordinator's `Jobs` service.
pub struct Client {
    runtime: tokio::runtime::Runtime,
    inner: JobsClient<InterceptedService<Channel, AddToken>>,
}

impl Client {
    /// Connects to `url` (`http://HOST:PORT`), with a bearer token if given
    /// (over plaintext only to a loopback address).
    pub fn connect(url: &str, token: Option<&str>) -> Result<Client, ClusterError> {
        Client::connect_with(url, token, &Dial::default())
    }

    /// Connects to `url` (see [`crate::tls::check_url`]); an `https://` URL is
    /// verified against `dial.ca_pem` (PEM), or the system's roots without one.
    pub fn connect_with(url: &str, token: Option<&str>, dial: &Dial<'_>) -> Result<Client, ClusterError> {
        let runtime =
            tokio::runtime::Builder::new_current_thread().enable_all().build().map_err(ClusterError::Runtime)?;
        let dial = Dial { token: token.is_some(), ..*dial };
        let connect = |source| ClusterError::Connect { url: url.to_string(), source };
        let endpoint = crate::tls::endpoint(url, &dial).map_err(connect)?.connect_timeout(Duration::from_secs(10));
        let channel = runtime.block_on(endpoint.connect()).map_err(|e| connect(crate::tls::DialError::Transport(e)))?;
        let max = Limits::default().max_message_bytes;
        let inner = JobsClient::with_interceptor(channel, AddToken::new(token)?)
            .max_decoding_message_size(max)
            .max_encoding_message_size(max);
        Ok(Client { runtime, inner })
    }

    /// Submits `job`; returns its id once the coordinator has stored it.
    pub fn submit(&mut self, job: &NewJob<'_>) -> Result<String, ClientError> {
        self.submit_request(wire::new_job_to_wire(job))
    }

    /// Submits a request already in its wire form, as a client in another
    /// language builds it (the coordinator's checks of what arrives are
    /// tested through this); returns the job's id.
    /// A coordinator that does not know `geometry` (older than protocol
    /// version 3) would run the convex hull of the bare points: such a job is
    /// cancelled at once and refused with [`ClientError::BadReply`].
    pub fn submit_request(&mut self, req: v1::SubmitJobRequest) -> Result<String, ClientError> {
        let sent_geometry = req.geometry.is_some();
        let inner = &mut self.inner;
        let reply = self.runtime.block_on(async { inner.submit_job(req).await.map(|r| r.into_inner()) })?;
        if sent_geometry && !reply.job.as_ref().is_some_and(|j| j.has_geometry) {
            let cancelled = self.cancel(&reply.job_id).is_ok();
            return Err(ClientError::BadReply {
                field: "job.has_geometry".into(),
                reason: format!(
                    "the coordinator ignored the job's domain, heights and check points (it is older than this \
                     client); job {} {}",
                    reply.job_id,
                    if cancelled { "was cancelled" } else { "could not be cancelled: cancel it" }
                ),
            });
        }
        Ok(reply.job_id)
    }

    /// The job's state and progress, with its spec.
    pub fn job(&mut self, job_id: &str) -> Result<JobView, ClientError> {
        let inner = &mut self.inner;
        let req = v1::GetJobRequest { job_id: job_id.to_string() };
        let reply = self.runtime.block_on(async { inner.get_job(req).await.map(|r| r.into_inner()) })?;
        Ok(wire::job_from_wire(reply)?)
    }

    /// Calls `on_event` for every event of the job after `after_sequence`
    /// until the job ends (or `on_event` returns false); returns the last
    /// event seen.
    pub fn watch(
        &mut self,
        job_id: &str,
        after_sequence: u64,
        on_event: impl FnMut(&JobEvent) -> bool,
    ) -> Result<Option<JobEvent>, ClientError> {
        self.watch_with(job_id, after_sequence, false, on_event)
    }

    /// [`Client::watch`], with the cluster's events too (`WorkerLost`,
    /// `IslandsMoved`, `CoordinatorRestarted`) when `include_cluster_events`.
    pub fn watch_with(
        &mut self,
        job_id: &str,
        after_sequence: u64,
        include_cluster_events: bool,
        mut on_event: impl FnMut(&JobEvent) -> bool,
    ) -> Result<Option<JobEvent>, ClientError> {
        let inner = &mut self.inner;
        let req = v1::WatchJobRequest { job_id: job_id.to_string(), after_sequence, include_cluster_events };
        self.runtime.block_on(async {
            let mut stream = inner.watch_job(req).await?.into_inner();
            let mut last = None;
            while let Some(ev) = stream.message().await? {
                let ev = wire::event_from_wire(ev)?;
                let go_on = on_event(&ev);
                last = Some(ev);
                if !go_on {
                    break;
                }
            }
            Ok(last)
        })
    }

    /// Watches until the job ends; returns its final state.
    pub fn wait(&mut self, job_id: &str) -> Result<JobView, ClientError> {
        self.watch(job_id, 0, |_| true)?;
        self.job(job_id)
    }

    /// The job's best triangulation (final once it has succeeded, the best so far before).
    pub fn result(&mut self, job_id: &str) -> Result<JobResult, ClientError> {
        self.result_with(job_id, false)
    }

    /// The result, with every island's per-generation statistics when `include_stats`.
    pub fn result_with(&mut self, job_id: &str, include_stats: bool) -> Result<JobResult, ClientError> {
        let inner = &mut self.inner;
        let req = v1::GetResultRequest { job_id: job_id.to_string(), include_stats };
        let reply = self.runtime.block_on(async { inner.get_result(req).await.map(|r| r.into_inner()) })?;
        Ok(wire::result_from_wire(reply)?)
    }

    /// Stops a queued or running job (a finished one is left as it is); returns its state after.
    pub fn cancel(&mut self, job_id: &str) -> Result<JobView, ClientError> {
        let inner = &mut self.inner;
        let req = v1::CancelJobRequest { job_id: job_id.to_string() };
        let reply = self.runtime.block_on(async { inner.cancel_job(req).await.map(|r| r.into_inner()) })?;
        Ok(wire::job_from_wire(reply)?)
    }

    /// Removes a finished job and all its data (a queued or running one:
    /// FAILED_PRECONDITION); returns its id.
    pub fn delete(&mut self, job_id: &str) -> Result<String, ClientError> {
        let inner = &mut self.inner;
        let req = v1::DeleteJobRequest { job_id: job_id.to_string() };
        let reply = self.runtime.block_on(async { inner.delete_job(req).await.map(|r| r.into_inner()) })?;
        Ok(reply.job_id)
    }

    /// One page of jobs, newest first.
    pub fn list(&mut self, page_size: u32, page_token: &str, state: Option<JobState>) -> Result<JobPage, ClientError> {
        let inner = &mut self.inner;
        let req = v1::ListJobsRequest {
            page_size,
            page_token: page_token.to_string(),
            state: state.map_or(0, |s| v1::JobState::from(s) as i32),
        };
        let reply = self.runtime.block_on(async { inner.list_jobs(req).await.map(|r| r.into_inner()) })?;
        Ok(wire::page_from_wire(reply)?)
    }

    /// The workers attached now, sorted by name, naming only the islands of
    /// jobs this client may see.
    pub fn workers(&mut self) -> Result<Vec<WorkerView>, ClientError> {
        let inner = &mut self.inner;
        let reply = self
            .runtime
            .block_on(async { inner.list_workers(v1::ListWorkersRequest {}).await.map(|r| r.into_inner()) })?;
        Ok(reply.workers.into_iter().map(wire::worker_from_wire).collect())
    }
}

/// Why a [`Client`] call failed.
#[derive(Debug, thiserror::Error)]
pub enum ClientError {
    /// No answer came: the connection could not be made or broke (its
    /// cause is the source).
    #[error("the connection to the coordinator failed")]
    Transport(#[source] TransportError),
    /// The coordinator answered with an error.
    #[error("{}", if message.is_empty() { format!("{code:?}") } else { message.clone() })]
    Status {
        /// The gRPC status code (NOT_FOUND, INVALID_ARGUMENT, ...).
        code: Code,
        /// The coordinator's message (it names the field of a refused request).
        message: String,
    },
    /// The coordinator answered something this client cannot use (a newer
    /// coordinator's state, a mesh that is no triangulation of its points).
    #[error("the coordinator sent an unusable {field}: {reason}")]
    BadReply {
        /// The field's path in the reply (`job.state`, `result.mesh.triangles`).
        field: String,
        /// What is wrong with it.
        reason: String,
    },
}

impl ClientError {
    /// The gRPC status code of a failed call (UNAVAILABLE and the like for
    /// a broken connection); `None` for an unusable reply.
    pub fn code(&self) -> Option<Code> {
        match self {
            ClientError::Transport(t) => Some(t.0.code()),
            ClientError::Status { code, .. } => Some(*code),
            ClientError::BadReply { .. } => None,
        }
    }
}

impl From<Status> for ClientError {
    /// A status tonic made from a local failure (it has a source: an I/O or
    /// HTTP/2 error) is a transport failure; any other is the coordinator's answer.
    fn from(s: Status) -> Self {
        if std::error::Error::source(&s).is_some() {
            ClientError::Transport(TransportError(s))
        } else {
            ClientError::Status { code: s.code(), message: s.message().to_string() }
        }
    }
}

impl From<FieldError> for ClientError {
    fn from(e: FieldError) -> Self {
        ClientError::BadReply { field: e.field, reason: e.reason }
    }
}

/// A connection failure as tonic reports it: its message, and the I/O or
/// HTTP/2 error under it as its source.
#[derive(Debug)]
pub struct TransportError(Status);

impl std::fmt::Display for TransportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.0.message().is_empty() {
            write!(f, "{:?}", self.0.code())
        } else {
            f.write_str(self.0.message())
        }
    }
}

impl std::error::Error for TransportError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        std::error::Error::source(&self.0)
    }
}

/// Asks the gRPC health service at `url` whether `service` ("": the whole
/// server) is serving; an error says why not (unreachable, not serving, no
/// answer within `timeout`). Health checking needs no token; an `https://`
/// URL is verified against `ca_pem` as [`Client::connect_with`] does.
pub fn check_health(url: &str, ca_pem: Option<&[u8]>, service: &str, timeout: Duration) -> Result<(), ClusterError> {
    use crate::tls::DialError;
    use tonic_health::pb::health_check_response::ServingStatus;
    use tonic_health::pb::{health_client::HealthClient, HealthCheckRequest};
    let fail = |source: DialError| ClusterError::Connect { url: url.to_string(), source };
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().map_err(ClusterError::Runtime)?;
    let dial = Dial { ca_pem, ..Dial::default() };
    let endpoint = crate::tls::endpoint(url, &dial).map_err(fail)?.connect_timeout(timeout);
    let status = runtime.block_on(async {
        let check = async {
            let channel = endpoint.connect().await.map_err(|e| fail(DialError::Transport(e)))?;
            let req = HealthCheckRequest { service: service.to_string() };
            HealthClient::new(channel).check(req).await.map_err(|s| fail(DialError::HealthCheck(s)))
        };
        tokio::time::timeout(timeout, check).await.map_err(|_| fail(DialError::Timeout(timeout)))?
    })?;
    match status.into_inner().status() {
        ServingStatus::Serving => Ok(()),
        other => Err(fail(DialError::NotServing(other.as_str_name()))),
    }
}

/// An error and its sources, on one line (tonic's own message is often just "transport error").
/// A source saying what is already said is left out (hyper's "tcp connect
/// error" wraps another "tcp connect error").
pub(crate) fn error_chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        let m = c.to_string();
        if !s.contains(&m) {
            s.push_str(": ");
            s.push_str(&m);
        }
        cur = c.source();
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_local_failure_is_transport_and_an_answer_keeps_its_code_and_message() {
        let answered = ClientError::from(Status::not_found("job-9: no such job"));
        assert_eq!(answered.code(), Some(Code::NotFound));
        assert_eq!(answered.to_string(), "job-9: no such job");
        assert_eq!(ClientError::from(Status::unavailable("")).to_string(), "Unavailable", "no message: the code");
        let io = std::io::Error::new(std::io::ErrorKind::ConnectionRefused, "connection refused");
        let local = ClientError::from(Status::from_error(Box::new(io)));
        assert!(matches!(local, ClientError::Transport(_)), "{local:?}");
        assert!(local.code().is_some());
        // The cause is the source, not part of the message.
        let source = std::error::Error::source(&local).expect("the transport error");
        assert!(std::error::Error::source(source).is_some_and(|io| io.to_string() == "connection refused"));
        let bad = ClientError::from(FieldError::new("job.state", "unknown job state 9"));
        assert_eq!(bad.code(), None);
        assert_eq!(bad.to_string(), "the coordinator sent an unusable job.state: unknown job state 9");
    }
}
