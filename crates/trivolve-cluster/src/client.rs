//! A blocking client of the `Jobs` API, for the command line and for tests:
//! one small tokio runtime inside, nothing async outside.

use std::time::Duration;

use tonic::service::interceptor::InterceptedService;
use tonic::transport::Channel;
use tonic::Status;
use trivolve_proto::v1::jobs_client::JobsClient;
use trivolve_proto::v1::{self, JobState};

use crate::auth::AddToken;
use crate::config::Limits;
use crate::tls::Dial;
use crate::ClusterError;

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
        let endpoint = crate::tls::endpoint(url, &dial)
            .map_err(|e| ClusterError::Connect(url.to_string(), e))?
            .connect_timeout(Duration::from_secs(10));
        let channel = runtime
            .block_on(endpoint.connect())
            .map_err(|e| ClusterError::Connect(url.to_string(), error_chain(&e)))?;
        let max = Limits::default().max_message_bytes;
        let inner = JobsClient::with_interceptor(channel, AddToken::new(token).map_err(ClusterError::Token)?)
            .max_decoding_message_size(max)
            .max_encoding_message_size(max);
        Ok(Client { runtime, inner })
    }

    pub fn submit(&mut self, req: v1::SubmitJobRequest) -> Result<v1::SubmitJobResponse, Status> {
        let inner = &mut self.inner;
        self.runtime.block_on(async { inner.submit_job(req).await.map(|r| r.into_inner()) })
    }

    pub fn job(&mut self, job_id: &str) -> Result<v1::Job, Status> {
        let inner = &mut self.inner;
        let req = v1::GetJobRequest { job_id: job_id.to_string() };
        self.runtime.block_on(async { inner.get_job(req).await.map(|r| r.into_inner()) })
    }

    /// Calls `on_event` for every event of the job after `after_sequence`
    /// until the job ends (or `on_event` returns false); returns the last
    /// event seen.
    pub fn watch(
        &mut self,
        job_id: &str,
        after_sequence: u64,
        on_event: impl FnMut(&v1::JobEvent) -> bool,
    ) -> Result<Option<v1::JobEvent>, Status> {
        self.watch_with(job_id, after_sequence, false, on_event)
    }

    /// [`Client::watch`], with the cluster's events too (`WorkerLost`,
    /// `IslandsMoved`, `CoordinatorRestarted`) when `include_cluster_events`.
    pub fn watch_with(
        &mut self,
        job_id: &str,
        after_sequence: u64,
        include_cluster_events: bool,
        mut on_event: impl FnMut(&v1::JobEvent) -> bool,
    ) -> Result<Option<v1::JobEvent>, Status> {
        let inner = &mut self.inner;
        let req = v1::WatchJobRequest { job_id: job_id.to_string(), after_sequence, include_cluster_events };
        self.runtime.block_on(async {
            let mut stream = inner.watch_job(req).await?.into_inner();
            let mut last = None;
            while let Some(ev) = stream.message().await? {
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
    pub fn wait(&mut self, job_id: &str) -> Result<v1::Job, Status> {
        self.watch(job_id, 0, |_| true)?;
        self.job(job_id)
    }

    pub fn result(&mut self, job_id: &str) -> Result<v1::JobResult, Status> {
        self.result_with(job_id, false)
    }

    /// The result, with every island's per-generation statistics when `include_stats`.
    pub fn result_with(&mut self, job_id: &str, include_stats: bool) -> Result<v1::JobResult, Status> {
        let inner = &mut self.inner;
        let req = v1::GetResultRequest { job_id: job_id.to_string(), include_stats };
        self.runtime.block_on(async { inner.get_result(req).await.map(|r| r.into_inner()) })
    }

    pub fn cancel(&mut self, job_id: &str) -> Result<v1::Job, Status> {
        let inner = &mut self.inner;
        let req = v1::CancelJobRequest { job_id: job_id.to_string() };
        self.runtime.block_on(async { inner.cancel_job(req).await.map(|r| r.into_inner()) })
    }

    /// Removes a finished job and all its data (a queued or running one: FAILED_PRECONDITION).
    pub fn delete(&mut self, job_id: &str) -> Result<v1::DeleteJobResponse, Status> {
        let inner = &mut self.inner;
        let req = v1::DeleteJobRequest { job_id: job_id.to_string() };
        self.runtime.block_on(async { inner.delete_job(req).await.map(|r| r.into_inner()) })
    }

    /// One page of jobs, newest first.
    pub fn list(
        &mut self,
        page_size: u32,
        page_token: &str,
        state: Option<JobState>,
    ) -> Result<v1::ListJobsResponse, Status> {
        let inner = &mut self.inner;
        let req =
            v1::ListJobsRequest { page_size, page_token: page_token.to_string(), state: state.map_or(0, |s| s as i32) };
        self.runtime.block_on(async { inner.list_jobs(req).await.map(|r| r.into_inner()) })
    }

    /// The workers attached now, sorted by name, naming only the islands of
    /// jobs this client may see.
    pub fn workers(&mut self) -> Result<v1::ListWorkersResponse, Status> {
        let inner = &mut self.inner;
        self.runtime.block_on(async { inner.list_workers(v1::ListWorkersRequest {}).await.map(|r| r.into_inner()) })
    }
}

/// Asks the gRPC health service at `url` whether `service` ("": the whole
/// server) is serving; an error says why not (unreachable, not serving, no
/// answer within `timeout`). Health checking needs no token; an `https://`
/// URL is verified against `ca_pem` as [`Client::connect_with`] does.
pub fn check_health(url: &str, ca_pem: Option<&[u8]>, service: &str, timeout: Duration) -> Result<(), ClusterError> {
    use tonic_health::pb::health_check_response::ServingStatus;
    use tonic_health::pb::{health_client::HealthClient, HealthCheckRequest};
    let fail = |why: String| ClusterError::Connect(url.to_string(), why);
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().map_err(ClusterError::Runtime)?;
    let dial = Dial { ca_pem, ..Dial::default() };
    let endpoint = crate::tls::endpoint(url, &dial).map_err(fail)?.connect_timeout(timeout);
    let status = runtime.block_on(async {
        let check = async {
            let channel = endpoint.connect().await.map_err(|e| fail(error_chain(&e)))?;
            let req = HealthCheckRequest { service: service.to_string() };
            HealthClient::new(channel).check(req).await.map_err(|s| fail(format!("health check: {}", s.message())))
        };
        tokio::time::timeout(timeout, check).await.map_err(|_| fail(format!("no answer within {timeout:?}")))?
    })?;
    match status.into_inner().status() {
        ServingStatus::Serving => Ok(()),
        other => Err(fail(format!("health: {}", other.as_str_name()))),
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
