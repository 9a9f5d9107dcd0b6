//! What the dashboard's end-to-end and browser tests share: a real
//! coordinator with client tokens and a real worker on 127.0.0.1, the
//! dashboard in front of it, jobs submitted over gRPC, and a plain HTTP/1.1
//! client on a `TcpStream` (nothing between the test and the bytes served).

#![allow(dead_code)]

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::path::Path;
use std::time::{Duration, Instant};

use trivolve_cluster::auth::parse_token_file;
use trivolve_cluster::{Coordinator, CoordinatorConfig, Worker, WorkerConfig};
use trivolve_criteria::Objective;
use trivolve_dashboard::{Dashboard, DashboardConfig};
use trivolve_evolve::{ArchipelagoSpec, EvolveSpec, RunSpec, Termination, Topology};
use trivolve_geom::{generate, PointSet};
use trivolve_proto::v1::{self, jobs_client::JobsClient};

/// Every wait is bounded by this (a guard against hangs, never an assertion on speed).
pub const LIMIT: Duration = Duration::from_secs(180);

pub const ALICE: &str = "client-a";
pub const BOB: &str = "client-b";

pub struct Cluster {
    pub coordinator: Coordinator,
    pub worker: Worker,
    pub dashboard: Dashboard,
    pub runtime: tokio::runtime::Runtime,
}

impl Cluster {
    /// A coordinator with client tokens (alice, bob), one one-thread worker, the dashboard.
    pub fn start(dir: &Path) -> Cluster {
        let mut cfg = CoordinatorConfig::new("127.0.0.1:0".parse().unwrap(), dir);
        cfg.heartbeat_interval = Duration::from_millis(200);
        cfg.checkpoint_interval = 2;
        cfg.client_tokens = parse_token_file(&format!("alice:{ALICE}\nbob:{BOB}\n")).unwrap();
        cfg.worker_tokens = parse_token_file("worker-a").unwrap();
        let coordinator = Coordinator::start(cfg).unwrap();
        let mut wc = WorkerConfig::new(coordinator.url());
        wc.threads = 1;
        wc.name = "worker-one".into();
        wc.token = Some("worker-a".into());
        wc.reconnect_min = Duration::from_millis(20);
        wc.reconnect_max = Duration::from_millis(200);
        let worker = Worker::start(wc).unwrap();
        let mut ui = DashboardConfig::new("127.0.0.1:0".parse().unwrap(), coordinator.url());
        ui.tokens_required = true;
        let dashboard = Dashboard::start(ui).unwrap();
        let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
        Cluster { coordinator, worker, dashboard, runtime }
    }

    pub fn addr(&self) -> SocketAddr {
        self.dashboard.addr()
    }

    fn jobs(&self) -> JobsClient<tonic::transport::Channel> {
        let url = self.coordinator.url();
        let channel = self.runtime.block_on(tonic::transport::Endpoint::from_shared(url).unwrap().connect()).unwrap();
        JobsClient::new(channel)
    }

    fn authed<T>(msg: T, token: &str) -> tonic::Request<T> {
        let mut r = tonic::Request::new(msg);
        r.metadata_mut().insert("authorization", format!("Bearer {token}").parse().unwrap());
        r
    }

    /// Submits a job of `n` points running `generations` generations in epochs of 5.
    pub fn submit(&self, token: &str, name: &str, n: usize, generations: u64) -> String {
        let points = PointSet::new(generate::uniform(n, 7)).unwrap().points;
        let spec = RunSpec {
            objective: Objective::parse("0.6*mw + 0.4*mamis; normalize=reference").unwrap(),
            evolve: EvolveSpec { population: 10, ..EvolveSpec::default() },
            archipelago: ArchipelagoSpec { islands: 2, migration_interval: 5, migrants: 2, topology: Topology::Ring },
            termination: Termination::generations(generations),
            seed: 3,
            vertex_order: trivolve_evolve::VertexOrder::Input,
        };
        let req = v1::SubmitJobRequest {
            points: Some(trivolve_proto::points_to_proto(points.points())),
            spec: Some(trivolve_proto::job_spec_from_run_spec(&spec)),
            merge_duplicates: false,
            name: name.into(),
            geometry: None,
        };
        let mut c = self.jobs();
        self.runtime.block_on(c.submit_job(Self::authed(req, token))).unwrap().into_inner().job_id
    }

    pub fn job(&self, token: &str, id: &str) -> v1::Job {
        let mut c = self.jobs();
        self.runtime
            .block_on(c.get_job(Self::authed(v1::GetJobRequest { job_id: id.into() }, token)))
            .unwrap()
            .into_inner()
    }

    pub fn result(&self, token: &str, id: &str) -> v1::JobResult {
        let mut c = self.jobs();
        let req = v1::GetResultRequest { job_id: id.into(), include_stats: false };
        self.runtime.block_on(c.get_result(Self::authed(req, token))).unwrap().into_inner()
    }

    /// Polls until the job is in `state` (panics after `LIMIT`).
    pub fn wait_state(&self, token: &str, id: &str, state: v1::JobState) {
        eventually(&format!("{id} {state:?}"), || self.job(token, id).state == state as i32);
    }
}

/// Polls until `cond` holds (panics after `LIMIT`).
pub fn eventually(what: &str, mut cond: impl FnMut() -> bool) {
    let deadline = Instant::now() + LIMIT;
    while !cond() {
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[derive(Debug)]
pub struct Reply {
    pub status: u16,
    pub headers: Vec<(String, String)>,
    pub body: String,
}

impl Reply {
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }

    pub fn set_cookies(&self) -> Vec<&str> {
        self.headers.iter().filter(|(k, _)| k.eq_ignore_ascii_case("set-cookie")).map(|(_, v)| v.as_str()).collect()
    }

    /// `name=value` of the cookie this reply sets.
    pub fn cookie(&self, name: &str) -> Option<String> {
        self.set_cookies()
            .into_iter()
            .filter_map(|c| c.split(';').next())
            .find(|kv| kv.split_once('=').is_some_and(|(k, _)| k == name))
            .map(str::to_string)
    }
}

/// One HTTP/1.1 request (Connection: close), its whole reply.
pub fn http(addr: SocketAddr, method: &str, path: &str, headers: &[(&str, &str)], body: &str) -> Reply {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(LIMIT)).unwrap();
    let mut req = format!("{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n");
    for (k, v) in headers {
        req.push_str(&format!("{k}: {v}\r\n"));
    }
    if !body.is_empty() || method == "POST" {
        req.push_str(&format!("Content-Type: application/x-www-form-urlencoded\r\nContent-Length: {}\r\n", body.len()));
    }
    req.push_str("\r\n");
    req.push_str(body);
    s.write_all(req.as_bytes()).unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).unwrap();
    parse(&raw)
}

fn parse(raw: &[u8]) -> Reply {
    let text = String::from_utf8_lossy(raw).into_owned();
    let (head, rest) = text.split_once("\r\n\r\n").expect("a complete HTTP head");
    let mut lines = head.split("\r\n");
    let status = lines.next().unwrap().split(' ').nth(1).unwrap().parse().unwrap();
    let headers: Vec<(String, String)> =
        lines.filter_map(|l| l.split_once(':')).map(|(k, v)| (k.trim().to_string(), v.trim().to_string())).collect();
    let chunked = headers.iter().any(|(k, v)| k.eq_ignore_ascii_case("transfer-encoding") && v.contains("chunked"));
    let body = if chunked { dechunk(rest) } else { rest.to_string() };
    Reply { status, headers, body }
}

fn dechunk(mut s: &str) -> String {
    let mut out = String::new();
    while let Some((size, rest)) = s.split_once("\r\n") {
        let n = usize::from_str_radix(size.trim(), 16).unwrap_or(0);
        if n == 0 || rest.len() < n {
            break;
        }
        out.push_str(&rest[..n]);
        s = rest[n..].strip_prefix("\r\n").unwrap_or(&rest[n..]);
    }
    out
}

/// Logs in through the form as a browser does: the CSRF cookie from the
/// login page, then the POST. The `Cookie` header to send afterwards.
pub fn login(addr: SocketAddr, token: &str) -> String {
    let page = http(addr, "GET", "/login", &[("Accept", "text/html")], "");
    assert_eq!(page.status, 200, "{page:?}");
    let csrf_cookie = page.cookie("trivolve_csrf").expect("a CSRF cookie");
    let csrf = csrf_cookie.split_once('=').unwrap().1.to_string();
    assert!(page.body.contains(&format!(r#"name="csrf" value="{csrf}""#)), "the form embeds it");
    let origin = format!("http://{addr}");
    let r = http(
        addr,
        "POST",
        "/login",
        &[("Cookie", &csrf_cookie), ("Origin", &origin), ("Accept", "text/html")],
        &format!("token={token}&csrf={csrf}"),
    );
    assert_eq!(r.status, 303, "{r:?}");
    assert_eq!(r.header("location"), Some("/jobs"));
    let token_cookie = r.cookie("trivolve_token").expect("the token cookie");
    let set = r.set_cookies().into_iter().find(|c| c.starts_with("trivolve_token=")).unwrap();
    assert!(set.contains("HttpOnly") && set.contains("SameSite=Strict"), "{set}");
    format!("{csrf_cookie}; {token_cookie}")
}

/// The CSRF value in a `Cookie` header made by [`login`].
pub fn csrf_of(cookies: &str) -> String {
    cookies
        .split(';')
        .filter_map(|kv| kv.trim().split_once('='))
        .find(|(k, _)| *k == "trivolve_csrf")
        .map(|(_, v)| v.to_string())
        .unwrap()
}

/// Reads a server-sent event stream until `until` appears in it (bounded).
pub fn read_events(addr: SocketAddr, path: &str, headers: &[(&str, &str)], until: &str) -> String {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
    let mut req = format!("GET {path} HTTP/1.1\r\nHost: {addr}\r\nAccept: text/event-stream\r\n");
    for (k, v) in headers {
        req.push_str(&format!("{k}: {v}\r\n"));
    }
    req.push_str("\r\n");
    s.write_all(req.as_bytes()).unwrap();
    let deadline = Instant::now() + LIMIT;
    let mut raw = Vec::new();
    let mut buf = [0u8; 8192];
    while !String::from_utf8_lossy(&raw).contains(until) {
        assert!(
            Instant::now() < deadline,
            "timed out waiting for {until:?} in the events: {}",
            String::from_utf8_lossy(&raw)
        );
        match s.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => raw.extend_from_slice(&buf[..n]),
            Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {}
            Err(e) => panic!("reading the events: {e}"),
        }
    }
    String::from_utf8_lossy(&raw).into_owned()
}
