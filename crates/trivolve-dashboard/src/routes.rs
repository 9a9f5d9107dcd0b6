//! The pages and endpoints, each one or two gRPC calls made with the
//! request's own token, and how a gRPC status becomes an HTTP answer
//! (UNAUTHENTICATED: the login page for a browser, 401 for a script;
//! NOT_FOUND: 404; INVALID_ARGUMENT: 400; ...). A request never panics the
//! server: a bad path, id, form or coordinator answer is a 4xx/5xx with text.

use std::collections::HashMap;
use std::convert::Infallible;
use std::sync::{Arc, Mutex};
use std::time::{SystemTime, UNIX_EPOCH};

use axum::extract::{Form, Path, Query, State};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use http::header::{CACHE_CONTROL, CONTENT_DISPOSITION, CONTENT_TYPE, LOCATION, SET_COOKIE, WWW_AUTHENTICATE};
use http::{HeaderMap, HeaderValue, StatusCode};
use serde_json::{json, Value};
use tonic::{Code, Status};
use trivolve_evolve::RunSpec;
use trivolve_proto::v1::{self, job_event};

use crate::export::{self, state_from_name, state_name, stop_name};
use crate::html::{self, Nav};
use crate::session::{self, Caller, CSRF_COOKIE, TOKEN_COOKIE};
use crate::upstream::{request, Upstream};

const SCRIPT: &str = include_str!("../assets/dashboard.js");

/// Scripts only from the dashboard itself, no inline script, no framing.
const CSP: &str = "default-src 'none'; script-src 'self'; style-src 'unsafe-inline'; img-src 'self' data:; \
                   connect-src 'self'; form-action 'self'; frame-ancestors 'none'; base-uri 'none'";

/// Jobs listed per page of `/jobs`.
const JOBS_SHOWN: u32 = 200;

/// Delaunay criteria cached (per job id; the points of a job never change).
const DELAUNAY_CACHE: usize = 256;

type DelaunayRow = (&'static str, &'static str, f64);

#[derive(Clone)]
struct App(Arc<Inner>);

struct Inner {
    upstream: Upstream,
    tokens_required: bool,
    /// Served over TLS: cookies are Secure.
    secure: bool,
    delaunay: Mutex<HashMap<String, Arc<Vec<DelaunayRow>>>>,
}

pub(crate) fn router(upstream: Upstream, tokens_required: bool, secure: bool) -> Router {
    let app = App(Arc::new(Inner { upstream, tokens_required, secure, delaunay: Mutex::new(HashMap::new()) }));
    Router::new()
        .route("/", get(jobs_page))
        .route("/jobs", get(jobs_page))
        .route("/jobs/{id}", get(job_page))
        .route("/jobs/{id}/cancel", post(cancel))
        .route("/jobs/{id}/events", get(events))
        .route("/jobs/{id}/mesh.bin", get(mesh))
        .route("/jobs/{id}/criteria.json", get(criteria))
        .route("/jobs/{id}/BEST.json", get(best_json))
        .route("/jobs/{id}/best.svg", get(best_svg))
        .route("/jobs/{id}/REPORT.json", get(report))
        .route("/workers", get(workers_page))
        .route("/login", get(login_page).post(login))
        .route("/logout", post(logout))
        .route("/assets/dashboard.js", get(script))
        .fallback(not_found)
        .with_state(app)
}

impl App {
    fn nav<'a>(&self, caller: &'a Caller) -> Nav<'a> {
        Nav { logout: self.0.tokens_required, csrf: &caller.csrf, script: true }
    }

    /// An HTML page with the headers every page has.
    fn page(&self, caller: &Caller, status: StatusCode, body: String) -> Response {
        let mut r = (status, body).into_response();
        let h = r.headers_mut();
        h.insert(CONTENT_TYPE, HeaderValue::from_static("text/html; charset=utf-8"));
        self.common_headers(caller, h);
        r
    }

    fn common_headers(&self, caller: &Caller, h: &mut HeaderMap) {
        h.insert("content-security-policy", HeaderValue::from_static(CSP));
        h.insert("x-content-type-options", HeaderValue::from_static("nosniff"));
        h.insert("referrer-policy", HeaderValue::from_static("same-origin"));
        h.insert(CACHE_CONTROL, HeaderValue::from_static("no-store"));
        if caller.new_csrf {
            if let Ok(v) = HeaderValue::from_str(&session::set_cookie(CSRF_COOKIE, &caller.csrf, self.0.secure, None)) {
                h.append(SET_COOKIE, v);
            }
        }
    }

    /// The login page (for a browser) or 401 (for a script), when the
    /// coordinator needs a token and the request has none.
    fn login_required(&self, caller: &Caller) -> Option<Response> {
        (self.0.tokens_required && caller.token.is_none())
            .then(|| self.unauthenticated(caller, "Log in with a client token.", false))
    }

    fn unauthenticated(&self, caller: &Caller, message: &str, clear_cookie: bool) -> Response {
        if caller.wants_html {
            let mut r = self.page(caller, StatusCode::UNAUTHORIZED, html::login(Some(message), &caller.csrf));
            if clear_cookie {
                if let Ok(v) = HeaderValue::from_str(&session::set_cookie(TOKEN_COOKIE, "", self.0.secure, Some(0))) {
                    r.headers_mut().append(SET_COOKIE, v);
                }
            }
            return r;
        }
        let mut r = text(StatusCode::UNAUTHORIZED, format!("unauthenticated: {message}\n"));
        r.headers_mut().insert(WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        r
    }

    /// A gRPC refusal as an HTTP answer.
    fn refusal(&self, caller: &Caller, s: &Status) -> Response {
        let message = if s.message().is_empty() { format!("{:?}", s.code()) } else { s.message().to_string() };
        let status = match s.code() {
            Code::Unauthenticated => {
                return self.unauthenticated(caller, &format!("The coordinator refused the token: {message}"), true)
            }
            Code::NotFound => StatusCode::NOT_FOUND,
            Code::InvalidArgument | Code::OutOfRange => StatusCode::BAD_REQUEST,
            Code::FailedPrecondition => StatusCode::CONFLICT,
            Code::PermissionDenied => StatusCode::FORBIDDEN,
            Code::ResourceExhausted => StatusCode::TOO_MANY_REQUESTS,
            Code::Unimplemented => StatusCode::NOT_IMPLEMENTED,
            Code::Unavailable => StatusCode::BAD_GATEWAY,
            _ => StatusCode::BAD_GATEWAY,
        };
        let message = match s.code() {
            Code::Unavailable => format!("the coordinator is unreachable: {message}"),
            Code::NotFound | Code::InvalidArgument | Code::OutOfRange | Code::FailedPrecondition => message,
            code => format!("the coordinator answered {code:?}: {message}"),
        };
        self.failure(caller, status, &message)
    }

    fn failure(&self, caller: &Caller, status: StatusCode, message: &str) -> Response {
        if caller.wants_html {
            self.page(caller, status, html::error(status.as_u16(), message, &self.nav(caller)))
        } else {
            text(status, format!("{message}\n"))
        }
    }

    /// The request's job id, if it can be one (`job-12`); 400 otherwise.
    fn job_id(&self, caller: &Caller, id: &str) -> Result<String, Response> {
        let ok =
            !id.is_empty() && id.len() <= 64 && id.bytes().all(|b| b.is_ascii_alphanumeric() || b"-_.".contains(&b));
        if ok {
            Ok(id.to_string())
        } else {
            let shown: String = id.chars().take(64).collect();
            Err(self.failure(
                caller,
                StatusCode::BAD_REQUEST,
                &format!("not a job id: {shown:?} (job ids look like job-12)"),
            ))
        }
    }

    async fn get_job(&self, caller: &Caller, id: &str) -> Result<v1::Job, Response> {
        let req = request(v1::GetJobRequest { job_id: id.into() }, caller.token.as_deref())
            .map_err(|s| self.refusal(caller, &s))?;
        self.0.upstream.jobs().get_job(req).await.map(|r| r.into_inner()).map_err(|s| self.refusal(caller, &s))
    }

    async fn get_result(&self, caller: &Caller, id: &str, include_stats: bool) -> Result<v1::JobResult, Response> {
        let req = request(v1::GetResultRequest { job_id: id.into(), include_stats }, caller.token.as_deref())
            .map_err(|s| self.refusal(caller, &s))?;
        self.0.upstream.jobs().get_result(req).await.map(|r| r.into_inner()).map_err(|s| self.refusal(caller, &s))
    }

    /// The token works (a cheap call the coordinator authenticates).
    async fn check_token(&self, caller: &Caller) -> Result<(), Response> {
        let req =
            request(v1::ListJobsRequest { page_size: 1, ..v1::ListJobsRequest::default() }, caller.token.as_deref())
                .map_err(|s| self.refusal(caller, &s))?;
        self.0.upstream.jobs().list_jobs(req).await.map(|_| ()).map_err(|s| self.refusal(caller, &s))
    }

    fn bad_result(&self, caller: &Caller, e: &export::ResultError) -> Response {
        self.failure(caller, StatusCode::BAD_GATEWAY, &e.to_string())
    }

    /// Where a browser goes after a form, or a line for a script.
    fn after_post(&self, caller: &Caller, location: &str, line: String) -> Response {
        if caller.by_header {
            return text(StatusCode::OK, line);
        }
        let mut r = StatusCode::SEE_OTHER.into_response();
        if let Ok(v) = HeaderValue::from_str(location) {
            r.headers_mut().insert(LOCATION, v);
        }
        self.common_headers(caller, r.headers_mut());
        r
    }
}

fn text(status: StatusCode, body: String) -> Response {
    let mut r = (status, body).into_response();
    r.headers_mut().insert(CONTENT_TYPE, HeaderValue::from_static("text/plain; charset=utf-8"));
    r.headers_mut().insert(CACHE_CONTROL, HeaderValue::from_static("no-store"));
    r
}

fn download(content_type: &'static str, filename: &str, body: Vec<u8>) -> Response {
    let mut r = (StatusCode::OK, body).into_response();
    let h = r.headers_mut();
    h.insert(CONTENT_TYPE, HeaderValue::from_static(content_type));
    h.insert(CACHE_CONTROL, HeaderValue::from_static("no-store"));
    h.insert("x-content-type-options", HeaderValue::from_static("nosniff"));
    if let Ok(v) = HeaderValue::from_str(&format!("attachment; filename=\"{filename}\"")) {
        h.insert(CONTENT_DISPOSITION, v);
    }
    r
}

fn now_ms() -> i64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| i64::try_from(d.as_millis()).unwrap_or(i64::MAX))
}

async fn jobs_page(State(app): State<App>, headers: HeaderMap, Query(q): Query<HashMap<String, String>>) -> Response {
    let caller = Caller::from_headers(&headers);
    if let Some(r) = app.login_required(&caller) {
        return r;
    }
    let filter = q.get("state").map_or("all", String::as_str);
    let state = match (filter, state_from_name(filter)) {
        ("all", _) => v1::JobState::Unspecified,
        (_, Some(s)) => s,
        (other, None) => {
            let shown: String = other.chars().take(40).collect();
            let msg = format!("state: expected one of {}, got {shown:?}", html::STATE_FILTERS.join(", "));
            return app.failure(&caller, StatusCode::BAD_REQUEST, &msg);
        }
    };
    let req = v1::ListJobsRequest { page_size: JOBS_SHOWN, page_token: String::new(), state: state as i32 };
    let req = match request(req, caller.token.as_deref()) {
        Ok(r) => r,
        Err(s) => return app.refusal(&caller, &s),
    };
    match app.0.upstream.jobs().list_jobs(req).await {
        Ok(r) => {
            let r = r.into_inner();
            let body = html::jobs(&r.jobs, filter, !r.next_page_token.is_empty(), now_ms(), &app.nav(&caller));
            app.page(&caller, StatusCode::OK, body)
        }
        Err(s) => app.refusal(&caller, &s),
    }
}

async fn job_page(State(app): State<App>, headers: HeaderMap, Path(id): Path<String>) -> Response {
    let caller = Caller::from_headers(&headers);
    if let Some(r) = app.login_required(&caller) {
        return r;
    }
    let run = async {
        let id = app.job_id(&caller, &id)?;
        let job = app.get_job(&caller, &id).await?;
        Ok::<_, Response>(app.page(&caller, StatusCode::OK, html::job(&job, now_ms(), &app.nav(&caller))))
    };
    run.await.unwrap_or_else(|r| r)
}

#[derive(serde::Deserialize)]
struct CsrfForm {
    #[serde(default)]
    csrf: String,
    /// `list`: back to the jobs list; otherwise the job's page.
    #[serde(default)]
    back: String,
}

async fn cancel(
    State(app): State<App>,
    headers: HeaderMap,
    Path(id): Path<String>,
    Form(form): Form<CsrfForm>,
) -> Response {
    let caller = Caller::from_headers(&headers);
    if let Some(r) = app.login_required(&caller) {
        return r;
    }
    if let Some(why) = caller.csrf_refusal(&headers, &form.csrf) {
        return app.failure(&caller, StatusCode::FORBIDDEN, &format!("refused: {why}"));
    }
    let run = async {
        let id = app.job_id(&caller, &id)?;
        let req = request(v1::CancelJobRequest { job_id: id.clone() }, caller.token.as_deref())
            .map_err(|s| app.refusal(&caller, &s))?;
        let job = app.0.upstream.jobs().cancel_job(req).await.map_err(|s| app.refusal(&caller, &s))?.into_inner();
        let location = if form.back == "list" { "/jobs".to_string() } else { format!("/jobs/{id}") };
        Ok::<_, Response>(app.after_post(&caller, &location, format!("{id}: {}\n", state_name(job.state))))
    };
    run.await.unwrap_or_else(|r| r)
}

/// One event as the page's script reads it (`event:` is the kind, `data:` JSON, `id:` the sequence).
/// The page asks for the cluster's events too (worker lost, islands moved,
/// coordinator restarted): it knows them all.
fn event_json(ev: &v1::JobEvent) -> (&'static str, Value) {
    let (kind, body) = match &ev.event {
        Some(job_event::Event::State(s)) => {
            ("state", json!({"state": state_name(s.state), "stop_reason": stop_name(s.stop_reason), "error": s.error}))
        }
        Some(job_event::Event::Progress(p)) => {
            let islands: Vec<Value> = p
                .islands
                .iter()
                .map(|i| {
                    json!({"island": i.island, "generation": i.generation, "best_ever": i.best_ever, "best": i.best,
                           "mean": i.mean, "worst": i.worst, "worker": i.worker})
                })
                .collect();
            let criteria: Vec<Value> = p.best_criteria.iter().map(|c| json!([c.criterion, c.value])).collect();
            (
                "progress",
                json!({"epoch": p.epoch, "generation": p.generation, "total_generations": p.total_generations,
                       "best_cost": p.best_cost, "best_criteria": criteria, "islands": islands,
                       "islands_running": p.islands_running, "workers": p.workers,
                       "front_size": p.front_size, "hypervolume": p.hypervolume}),
            )
        }
        Some(job_event::Event::WorkerLost(w)) => {
            ("worker_lost", json!({"worker": w.worker, "islands": w.islands, "reason": w.reason}))
        }
        Some(job_event::Event::IslandsMoved(m)) => {
            let moves: Vec<Value> = m
                .moves
                .iter()
                .map(|x| json!({"island": x.island, "from_worker": x.from_worker, "to_worker": x.to_worker}))
                .collect();
            ("islands_moved", json!({"moves": moves}))
        }
        Some(job_event::Event::CoordinatorRestarted(r)) => {
            ("coordinator_restarted", json!({"resumed_epoch": r.resumed_epoch}))
        }
        None => ("other", json!({})),
    };
    let mut body = body;
    if let Value::Object(m) = &mut body {
        m.insert("sequence".into(), json!(ev.sequence));
        m.insert("unix_ms".into(), json!(ev.unix_ms));
    }
    (kind, body)
}

async fn events(
    State(app): State<App>,
    headers: HeaderMap,
    Path(id): Path<String>,
    Query(q): Query<HashMap<String, String>>,
) -> Response {
    let caller = Caller::from_headers(&headers);
    if let Some(r) = app.login_required(&caller) {
        return r;
    }
    let id = match app.job_id(&caller, &id) {
        Ok(id) => id,
        Err(r) => return r,
    };
    // A reconnecting EventSource sends the last sequence it saw.
    let after = headers
        .get("last-event-id")
        .and_then(|v| v.to_str().ok())
        .or(q.get("after").map(String::as_str))
        .and_then(|v| v.trim().parse::<u64>().ok())
        .unwrap_or(0);
    let req = v1::WatchJobRequest { job_id: id, after_sequence: after, include_cluster_events: true };
    let req = match request(req, caller.token.as_deref()) {
        Ok(r) => r,
        Err(s) => return app.refusal(&caller, &s),
    };
    let mut stream = match app.0.upstream.jobs().watch_job(req).await {
        Ok(r) => r.into_inner(),
        Err(s) => return app.refusal(&caller, &s),
    };
    let (tx, rx) = tokio::sync::mpsc::channel::<Result<Event, Infallible>>(64);
    tokio::spawn(async move {
        loop {
            let event = match stream.message().await {
                Ok(Some(ev)) => {
                    let (kind, body) = event_json(&ev);
                    Event::default().id(ev.sequence.to_string()).event(kind).data(body.to_string())
                }
                // The coordinator ends the stream after the terminal state:
                // "end" tells the page not to reconnect.
                Ok(None) => {
                    let _ = tx.send(Ok(Event::default().event("end").data("{}"))).await;
                    return;
                }
                // Cut off (coordinator restarting, ...): the page's
                // EventSource reconnects from its last sequence.
                Err(s) => {
                    let _ = tx
                        .send(Ok(Event::default().event("failure").data(json!({"message": s.message()}).to_string())))
                        .await;
                    return;
                }
            };
            if tx.send(Ok(event)).await.is_err() {
                return; // The page went away: drop the watch.
            }
        }
    });
    let mut r =
        Sse::new(tokio_stream::wrappers::ReceiverStream::new(rx)).keep_alive(KeepAlive::default()).into_response();
    r.headers_mut().insert(CACHE_CONTROL, HeaderValue::from_static("no-store"));
    r
}

async fn mesh(State(app): State<App>, headers: HeaderMap, Path(id): Path<String>) -> Response {
    let caller = Caller::from_headers(&headers);
    if let Some(r) = app.login_required(&caller) {
        return r;
    }
    let run = async {
        let id = app.job_id(&caller, &id)?;
        let r = app.get_result(&caller, &id, false).await?;
        let bytes = export::mesh_binary(&r).map_err(|e| app.bad_result(&caller, &e))?;
        let mut resp = download("application/octet-stream", "mesh.bin", bytes);
        resp.headers_mut().remove(CONTENT_DISPOSITION);
        if let Ok(v) = HeaderValue::from_str(&r.cost.to_string()) {
            resp.headers_mut().insert("x-trivolve-cost", v);
        }
        Ok::<_, Response>(resp)
    };
    run.await.unwrap_or_else(|r| r)
}

async fn criteria(State(app): State<App>, headers: HeaderMap, Path(id): Path<String>) -> Response {
    let caller = Caller::from_headers(&headers);
    if let Some(r) = app.login_required(&caller) {
        return r;
    }
    let run = async {
        let id = app.job_id(&caller, &id)?;
        // The result first: the caller may see this job (the cache is only read after).
        let r = app.get_result(&caller, &id, false).await?;
        let cached = app.0.delaunay.lock().ok().and_then(|c| c.get(&id).cloned());
        let delaunay = match cached {
            Some(d) => d,
            None => {
                let r2 = r.clone();
                let computed = tokio::task::spawn_blocking(move || {
                    export::result_mesh(&r2).map(|t| export::criteria_table(&trivolve_geom::delaunay(t.points())))
                })
                .await
                .map_err(|_| {
                    app.failure(
                        &caller,
                        StatusCode::INTERNAL_SERVER_ERROR,
                        "the Delaunay criteria could not be computed",
                    )
                })?
                .map_err(|e| app.bad_result(&caller, &e))?;
                let d = Arc::new(computed);
                if let Ok(mut cache) = app.0.delaunay.lock() {
                    if cache.len() >= DELAUNAY_CACHE {
                        cache.clear();
                    }
                    cache.insert(id.clone(), Arc::clone(&d));
                }
                d
            }
        };
        let best: HashMap<&str, f64> = r.criteria.iter().map(|c| (c.criterion.as_str(), c.value)).collect();
        let rows: Vec<Value> = delaunay
            .iter()
            .map(|(code, name, value)| json!({"code": code, "name": name, "best": best.get(code), "delaunay": value}))
            .collect();
        let body = json!({"job_id": id, "cost": r.cost, "epoch": r.epoch, "criteria": rows}).to_string();
        let mut resp = (StatusCode::OK, body).into_response();
        resp.headers_mut().insert(CONTENT_TYPE, HeaderValue::from_static("application/json"));
        resp.headers_mut().insert(CACHE_CONTROL, HeaderValue::from_static("no-store"));
        Ok::<_, Response>(resp)
    };
    run.await.unwrap_or_else(|r| r)
}

/// What every download of a job's result needs: its result (with the
/// generation statistics when `stats`), the job, and the spec it ran.
async fn job_result(
    app: &App,
    caller: &Caller,
    id: &str,
    stats: bool,
) -> Result<(v1::JobResult, v1::Job, RunSpec), Response> {
    let id = app.job_id(caller, id)?;
    let r = app.get_result(caller, &id, stats).await?;
    let job = app.get_job(caller, &id).await?;
    let spec = export::job_run_spec(&job).map_err(|e| app.bad_result(caller, &e))?;
    Ok((r, job, spec))
}

/// A download of a job's result: `make` builds the file from the result,
/// the job and its spec (an error is the answer itself).
async fn download_result(
    app: App,
    headers: &HeaderMap,
    id: &str,
    stats: bool,
    make: impl FnOnce(&App, &Caller, v1::JobResult, v1::Job, RunSpec) -> Result<Response, Response>,
) -> Response {
    let caller = Caller::from_headers(headers);
    if let Some(r) = app.login_required(&caller) {
        return r;
    }
    match job_result(&app, &caller, id, stats).await {
        Ok((r, job, spec)) => make(&app, &caller, r, job, spec).unwrap_or_else(|r| r),
        Err(r) => r,
    }
}

async fn best_json(State(app): State<App>, headers: HeaderMap, Path(id): Path<String>) -> Response {
    download_result(app, &headers, &id, false, |app, caller, r, _, spec| {
        let tri = export::result_mesh(&r).map_err(|e| app.bad_result(caller, &e))?;
        let body = trivolve_geom::formats::mesh_json(&tri, export::best_mesh_extra(&tri, r.cost, &spec));
        Ok(download("application/json", "BEST.json", body.into_bytes()))
    })
    .await
}

async fn best_svg(State(app): State<App>, headers: HeaderMap, Path(id): Path<String>) -> Response {
    download_result(app, &headers, &id, false, |app, caller, r, _, spec| {
        let tri = export::result_mesh(&r).map_err(|e| app.bad_result(caller, &e))?;
        let body = trivolve_geom::svg::render(&tri, &export::best_svg_options(r.cost, &spec));
        Ok(download("image/svg+xml", "BEST.svg", body.into_bytes()))
    })
    .await
}

async fn report(State(app): State<App>, headers: HeaderMap, Path(id): Path<String>) -> Response {
    download_result(app, &headers, &id, true, |_, _, r, job, spec| {
        let body = serde_json::to_string_pretty(&export::job_report(&r, &job, &spec)).unwrap_or_default() + "\n";
        Ok(download("application/json", "REPORT.json", body.into_bytes()))
    })
    .await
}

async fn workers_page(State(app): State<App>, headers: HeaderMap) -> Response {
    let caller = Caller::from_headers(&headers);
    if let Some(r) = app.login_required(&caller) {
        return r;
    }
    let req = match request(v1::ListWorkersRequest {}, caller.token.as_deref()) {
        Ok(r) => r,
        Err(s) => return app.refusal(&caller, &s),
    };
    match app.0.upstream.jobs().list_workers(req).await {
        Ok(r) => app.page(&caller, StatusCode::OK, html::workers(&r.into_inner().workers, now_ms(), &app.nav(&caller))),
        Err(s) => app.refusal(&caller, &s),
    }
}

async fn login_page(State(app): State<App>, headers: HeaderMap) -> Response {
    let caller = Caller { wants_html: true, ..Caller::from_headers(&headers) };
    if !app.0.tokens_required {
        return app.after_post(&Caller { by_header: false, ..caller }, "/jobs", String::new());
    }
    app.page(&caller, StatusCode::OK, html::login(None, &caller.csrf))
}

#[derive(serde::Deserialize)]
struct LoginForm {
    #[serde(default)]
    token: String,
    #[serde(default)]
    csrf: String,
}

async fn login(State(app): State<App>, headers: HeaderMap, Form(form): Form<LoginForm>) -> Response {
    // The form's token, never a cookie's or a header's: this is a person logging in.
    let caller = Caller { token: None, by_header: false, wants_html: true, ..Caller::from_headers(&headers) };
    if let Some(why) = caller.csrf_refusal(&headers, &form.csrf) {
        return app.page(&caller, StatusCode::FORBIDDEN, html::login(Some(&format!("Refused: {why}")), &caller.csrf));
    }
    let token = form.token.trim().to_string();
    if token.is_empty() {
        return app.page(&caller, StatusCode::UNAUTHORIZED, html::login(Some("Enter a client token."), &caller.csrf));
    }
    let with_token = Caller { token: Some(token.clone()), ..caller.clone() };
    if let Err(r) = app.check_token(&with_token).await {
        return r;
    }
    let mut r = app.after_post(&caller, "/jobs", String::new());
    let cookie = session::set_cookie(TOKEN_COOKIE, &session::encode_hex(&token), app.0.secure, None);
    if let Ok(v) = HeaderValue::from_str(&cookie) {
        r.headers_mut().append(SET_COOKIE, v);
    }
    r
}

async fn logout(State(app): State<App>, headers: HeaderMap, Form(form): Form<CsrfForm>) -> Response {
    let caller = Caller::from_headers(&headers);
    if let Some(why) = caller.csrf_refusal(&headers, &form.csrf) {
        return app.failure(&caller, StatusCode::FORBIDDEN, &format!("refused: {why}"));
    }
    let mut r = app.after_post(&caller, "/login", "logged out\n".into());
    if let Ok(v) = HeaderValue::from_str(&session::set_cookie(TOKEN_COOKIE, "", app.0.secure, Some(0))) {
        r.headers_mut().append(SET_COOKIE, v);
    }
    r
}

async fn script(State(app): State<App>, headers: HeaderMap) -> Response {
    let caller = Caller::from_headers(&headers);
    if let Some(r) = app.login_required(&caller) {
        return r;
    }
    if let Err(r) = app.check_token(&caller).await {
        return r;
    }
    let mut r = (StatusCode::OK, SCRIPT).into_response();
    r.headers_mut().insert(CONTENT_TYPE, HeaderValue::from_static("text/javascript; charset=utf-8"));
    r.headers_mut().insert(CACHE_CONTROL, HeaderValue::from_static("no-store"));
    r.headers_mut().insert("x-content-type-options", HeaderValue::from_static("nosniff"));
    r
}

async fn not_found(State(app): State<App>, headers: HeaderMap, uri: http::Uri) -> Response {
    let caller = Caller::from_headers(&headers);
    if let Some(r) = app.login_required(&caller) {
        return r;
    }
    let path: String = uri.path().chars().take(200).collect();
    app.failure(&caller, StatusCode::NOT_FOUND, &format!("no such page: {path}"))
}

#[cfg(test)]
mod tests {
    use axum::body::Body;
    use http::Request;
    use http_body_util::BodyExt;
    use tower::ServiceExt;

    use super::*;
    use crate::DashboardConfig;

    /// A router whose coordinator is nowhere: every test here must be
    /// answered before any gRPC call (a call would fail with 502).
    fn app(tokens_required: bool) -> Router {
        let listen = "127.0.0.1:0".parse().unwrap();
        let cfg = DashboardConfig::new(listen, "http://127.0.0.1:9");
        router(Upstream::new(&cfg).unwrap(), tokens_required, false)
    }

    async fn send(app: Router, req: Request<Body>) -> (StatusCode, HeaderMap, String) {
        let r = app.oneshot(req).await.unwrap();
        let (parts, body) = r.into_parts();
        let bytes = body.collect().await.unwrap().to_bytes();
        (parts.status, parts.headers, String::from_utf8_lossy(&bytes).into_owned())
    }

    fn get(path: &str, accept_html: bool) -> Request<Body> {
        let b = Request::get(path);
        let b = if accept_html { b.header("accept", "text/html") } else { b };
        b.body(Body::empty()).unwrap()
    }

    #[tokio::test]
    async fn every_page_and_endpoint_needs_a_token_when_the_coordinator_has_tokens() {
        for path in [
            "/",
            "/jobs",
            "/jobs/job-1",
            "/jobs/job-1/events",
            "/jobs/job-1/mesh.bin",
            "/jobs/job-1/BEST.json",
            "/jobs/job-1/REPORT.json",
            "/jobs/job-1/best.svg",
            "/jobs/job-1/criteria.json",
            "/workers",
            "/assets/dashboard.js",
            "/no/such/page",
        ] {
            let (status, headers, body) = send(app(true), get(path, false)).await;
            assert_eq!(status, StatusCode::UNAUTHORIZED, "{path}: {body}");
            assert_eq!(headers.get(WWW_AUTHENTICATE).unwrap(), "Bearer", "{path}");
            assert!(body.starts_with("unauthenticated:"), "{path}: {body}");
            // A browser gets the login form instead, with a CSRF cookie for it.
            let (status, headers, body) = send(app(true), get(path, true)).await;
            assert_eq!(status, StatusCode::UNAUTHORIZED, "{path}");
            assert!(body.contains(r#"id="login-form""#) && body.contains("Log in with a client token"), "{path}");
            let cookie = headers.get(SET_COOKIE).unwrap().to_str().unwrap();
            assert!(cookie.starts_with("trivolve_csrf=") && cookie.contains("HttpOnly"), "{cookie}");
            assert!(!body.contains("dashboard.js"), "the login page loads no script");
        }
    }

    #[tokio::test]
    async fn a_cookie_post_without_the_csrf_value_is_refused_before_the_coordinator_is_called() {
        let token =
            format!("{TOKEN_COOKIE}={}; {CSRF_COOKIE}=0123456789abcdef0123456789abcdef", session::encode_hex("t"));
        for (path, form) in [
            ("/jobs/job-1/cancel", "csrf="),
            ("/jobs/job-1/cancel", "csrf=ffffffffffffffffffffffffffffffff"),
            ("/logout", ""),
        ] {
            let req = Request::post(path)
                .header("cookie", &token)
                .header("content-type", "application/x-www-form-urlencoded")
                .body(Body::from(form))
                .unwrap();
            let (status, _, body) = send(app(true), req).await;
            assert_eq!(status, StatusCode::FORBIDDEN, "{path}: {body}");
            assert!(body.contains("CSRF"), "{body}");
        }
        // The right value from another site: refused by its Origin.
        let req = Request::post("/jobs/job-1/cancel")
            .header("cookie", &token)
            .header("host", "127.0.0.1:1")
            .header("origin", "http://evil.example")
            .header("content-type", "application/x-www-form-urlencoded")
            .body(Body::from("csrf=0123456789abcdef0123456789abcdef"))
            .unwrap();
        let (status, _, body) = send(app(true), req).await;
        assert_eq!(status, StatusCode::FORBIDDEN);
        assert!(body.contains("Origin"), "{body}");
        // A login from another site as well (login CSRF).
        let req = Request::post("/login")
            .header("cookie", &token)
            .header("host", "127.0.0.1:1")
            .header("origin", "http://evil.example")
            .header("content-type", "application/x-www-form-urlencoded")
            .body(Body::from("token=x&csrf=0123456789abcdef0123456789abcdef"))
            .unwrap();
        let (status, _, body) = send(app(true), req).await;
        assert_eq!(status, StatusCode::FORBIDDEN);
        assert!(body.contains("Origin"), "{body}");
    }

    #[tokio::test]
    async fn bad_ids_and_filters_are_400_with_the_reason() {
        let bearer = |path: &str| Request::get(path).header("authorization", "Bearer t").body(Body::empty()).unwrap();
        let (status, _, body) = send(app(true), bearer("/jobs/job%3Cx%3E")).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{body}");
        assert!(body.contains("not a job id"), "{body}");
        let (status, _, body) = send(app(true), bearer("/jobs?state=sleeping")).await;
        assert_eq!(status, StatusCode::BAD_REQUEST);
        assert!(body.contains("state: expected one of all, queued, running"), "{body}");
        let long = format!("/jobs/{}", "a".repeat(65));
        assert_eq!(send(app(true), bearer(&long)).await.0, StatusCode::BAD_REQUEST);
    }

    #[tokio::test]
    async fn an_unreachable_coordinator_is_a_502_naming_it() {
        let req = Request::get("/jobs").header("authorization", "Bearer t").body(Body::empty()).unwrap();
        let (status, _, body) = send(app(true), req).await;
        assert_eq!(status, StatusCode::BAD_GATEWAY, "{body}");
        assert!(body.contains("coordinator"), "{body}");
    }

    #[test]
    fn events_carry_their_kind_and_sequence() {
        let ev = v1::JobEvent {
            job_id: "job-1".into(),
            sequence: 7,
            unix_ms: 1000,
            event: Some(job_event::Event::Progress(v1::Progress {
                epoch: 2,
                generation: 20,
                total_generations: 100,
                best_cost: 1.5,
                islands: vec![v1::IslandProgress {
                    island: 1,
                    generation: 20,
                    best: 1.5,
                    mean: 2.0,
                    worker: "w".into(),
                    ..Default::default()
                }],
                ..Default::default()
            })),
        };
        let (kind, body) = event_json(&ev);
        assert_eq!(kind, "progress");
        assert_eq!(body["sequence"], 7);
        assert_eq!(body["islands"][0]["worker"], "w");
        assert_eq!(body["islands"][0]["mean"], 2.0);
        let st = v1::JobEvent {
            sequence: 8,
            event: Some(job_event::Event::State(v1::StateChange {
                state: v1::JobState::Cancelled as i32,
                ..Default::default()
            })),
            ..Default::default()
        };
        let (kind, body) = event_json(&st);
        assert_eq!((kind, body["state"].as_str()), ("state", Some("cancelled")));
        let lost = v1::JobEvent {
            sequence: 9,
            event: Some(job_event::Event::WorkerLost(v1::WorkerLost {
                worker: "w2".into(),
                islands: vec![0, 3],
                reason: "missed heartbeats".into(),
            })),
            ..Default::default()
        };
        let (kind, body) = event_json(&lost);
        assert_eq!((kind, &body["islands"]), ("worker_lost", &json!([0, 3])));
        let moved = v1::JobEvent {
            event: Some(job_event::Event::IslandsMoved(v1::IslandsMoved {
                moves: vec![v1::IslandMove { island: 1, from_worker: String::new(), to_worker: "w1".into() }],
            })),
            ..Default::default()
        };
        let (kind, body) = event_json(&moved);
        assert_eq!((kind, body["moves"][0]["to_worker"].as_str()), ("islands_moved", Some("w1")));
        let restarted = v1::JobEvent {
            event: Some(job_event::Event::CoordinatorRestarted(v1::CoordinatorRestarted { resumed_epoch: 4 })),
            ..Default::default()
        };
        assert_eq!(event_json(&restarted).1["resumed_epoch"], 4);
    }
}
