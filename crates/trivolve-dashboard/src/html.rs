//! The server-rendered pages. Every value a client or worker chose (job
//! names, owners, worker names, errors) goes through [`escape`]; the pages
//! load no inline script (the Content-Security-Policy allows only
//! `/assets/dashboard.js`), which draws the charts and follows the events.

use std::fmt::Write;

use trivolve_proto::v1;

use crate::export::{state_name, stop_name};

const STYLE: &str = include_str!("../assets/style.css");

/// What the header shows.
pub(crate) struct Nav<'a> {
    /// Show the logout button (the coordinator has client tokens).
    pub logout: bool,
    pub csrf: &'a str,
    /// Load the dashboard's script (not on the login page: it needs a token).
    pub script: bool,
}

/// Text for HTML content and attribute values (`&apos;` is HTML5's too).
pub(crate) use trivolve_geom::svg::escape;

pub(crate) fn layout(title: &str, nav: &Nav<'_>, body: &str) -> String {
    let logout = if nav.logout {
        format!(
            r#"<form method="post" action="/logout" class="logout"><input type="hidden" name="csrf" value="{}"><button type="submit" id="logout">Log out</button></form>"#,
            escape(nav.csrf)
        )
    } else {
        String::new()
    };
    let script = if nav.script { r#"<script src="/assets/dashboard.js" defer></script>"# } else { "" };
    format!(
        r#"<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title} · trivolve</title><style>{STYLE}</style>{script}</head>
<body><header><a class="brand" href="/jobs">trivolve</a><nav><a href="/jobs">Jobs</a><a href="/workers">Workers</a></nav>{logout}</header>
<main>{body}</main></body></html>
"#,
        title = escape(title)
    )
}

pub(crate) fn login(message: Option<&str>, csrf: &str) -> String {
    let message =
        message.map(|m| format!(r#"<p class="error" id="login-error">{}</p>"#, escape(m))).unwrap_or_default();
    let body = format!(
        r#"<h1>Log in</h1>{message}
<form method="post" action="/login" id="login-form" class="login">
<label for="token">Client token</label>
<input type="password" id="token" name="token" autocomplete="current-password" required autofocus>
<input type="hidden" name="csrf" value="{csrf}">
<button type="submit" id="login-submit">Log in</button>
</form>
<p class="hint">The token is one of the coordinator's <code>--client-tokens</code>. It is kept in an HttpOnly cookie of this browser only; scripts may send <code>Authorization: Bearer TOKEN</code> instead.</p>"#,
        csrf = escape(csrf)
    );
    layout("Log in", &Nav { logout: false, csrf, script: false }, &body)
}

pub(crate) fn error(status: u16, message: &str, nav: &Nav<'_>) -> String {
    let body = format!(r#"<h1>{status}</h1><p class="error" id="error">{}</p>"#, escape(message));
    layout(&format!("{status}"), nav, &body)
}

/// `1h 02m 03s`.
pub(crate) fn duration(ms: i64) -> String {
    if ms <= 0 {
        return "-".into();
    }
    let s = ms / 1000;
    match (s / 3600, s % 3600 / 60, s % 60) {
        (0, 0, s) => format!("{s}s"),
        (0, m, s) => format!("{m}m {s:02}s"),
        (h, m, s) => format!("{h}h {m:02}m {s:02}s"),
    }
}

fn elapsed(job: &v1::Job, now_ms: i64) -> String {
    if job.started_unix_ms <= 0 {
        return "-".into();
    }
    let end = if job.finished_unix_ms > 0 { job.finished_unix_ms } else { now_ms };
    duration(end - job.started_unix_ms)
}

fn cost(c: Option<f64>) -> String {
    c.map_or_else(|| "-".into(), |c| format!("{c:.6}"))
}

fn is_terminal(state: i32) -> bool {
    matches!(state_name(state), "succeeded" | "failed" | "cancelled")
}

fn cancel_form(job_id: &str, csrf: &str, back: &str) -> String {
    format!(
        r#"<form method="post" action="/jobs/{id}/cancel" class="cancel" data-confirm="Cancel {id}? It stops with its best mesh so far."><input type="hidden" name="csrf" value="{csrf}"><input type="hidden" name="back" value="{back}"><button type="submit" class="danger">Cancel</button></form>"#,
        id = escape(job_id),
        csrf = escape(csrf),
    )
}

/// The filter's choices, in order.
pub(crate) const STATE_FILTERS: [&str; 6] = ["all", "queued", "running", "succeeded", "failed", "cancelled"];

pub(crate) fn jobs(jobs: &[v1::Job], filter: &str, more: bool, now_ms: i64, nav: &Nav<'_>) -> String {
    let mut body = String::from(r#"<h1>Jobs</h1><p class="filter" id="filter">State: "#);
    for f in STATE_FILTERS {
        let class = if f == filter { r#" class="current""# } else { "" };
        let _ = write!(body, r#"<a href="/jobs?state={f}"{class}>{f}</a> "#);
    }
    body.push_str("</p>");
    if jobs.is_empty() {
        body.push_str(r#"<p id="no-jobs">No jobs.</p>"#);
        return layout("Jobs", nav, &body);
    }
    body.push_str(
        r#"<table id="jobs"><thead><tr><th>job</th><th>name</th><th>state</th><th>epoch</th><th>generation</th><th>elapsed</th><th>best cost</th><th>stop reason</th><th>owner</th><th></th></tr></thead><tbody>"#,
    );
    for j in jobs {
        let id = escape(&j.job_id);
        let state = state_name(j.state);
        let action = if is_terminal(j.state) { String::new() } else { cancel_form(&j.job_id, nav.csrf, "list") };
        let error =
            if j.error.is_empty() { String::new() } else { format!(r#"<br><small>{}</small>"#, escape(&j.error)) };
        let _ = write!(
            body,
            r#"<tr id="row-{id}" data-state="{state}"><td><a href="/jobs/{id}">{id}</a></td><td>{name}</td><td class="state {state}">{state}{error}</td><td>{epoch}</td><td>{generation} / {total}</td><td>{elapsed}</td><td>{cost}</td><td>{stop}</td><td>{owner}</td><td>{action}</td></tr>"#,
            name = escape(&j.name),
            epoch = j.epoch,
            generation = j.generation,
            total = j.total_generations,
            elapsed = elapsed(j, now_ms),
            cost = cost(j.best_cost),
            stop = stop_name(j.stop_reason),
            owner = escape(if j.owner.is_empty() { "-" } else { &j.owner }),
        );
    }
    body.push_str("</tbody></table>");
    if more {
        body.push_str(r#"<p class="hint">Only the newest jobs are shown; filter by state to see others.</p>"#);
    }
    layout("Jobs", nav, &body)
}

pub(crate) fn job(j: &v1::Job, now_ms: i64, nav: &Nav<'_>) -> String {
    let id = escape(&j.job_id);
    let state = state_name(j.state);
    let cancel = if is_terminal(j.state) { String::new() } else { cancel_form(&j.job_id, nav.csrf, "job") };
    let error =
        if j.error.is_empty() { String::new() } else { format!(r#"<p class="error">{}</p>"#, escape(&j.error)) };
    let body = format!(
        r#"<div id="job-page" data-job="{id}" data-state="{state}">
<h1>{id} <small>{name}</small></h1>
<section class="summary">
<dl>
<dt>state</dt><dd id="state" class="state {state}">{state}</dd>
<dt>epoch</dt><dd id="epoch">{epoch}</dd>
<dt>generation</dt><dd><span id="generation">{generation}</span> / <span id="total">{total}</span></dd>
<dt>best cost</dt><dd id="best">{cost}</dd>
<dt>elapsed</dt><dd id="elapsed">{elapsed}</dd>
<dt>stop reason</dt><dd id="stop">{stop}</dd>
<dt>points</dt><dd>{points}</dd>
<dt>owner</dt><dd>{owner}</dd>
</dl>{error}
<p class="downloads">Download: <a href="/jobs/{id}/BEST.json" download>BEST.json</a> · <a href="/jobs/{id}/best.svg" download>SVG</a> · <a href="/jobs/{id}/REPORT.json" download>REPORT.json</a></p>
{cancel}
</section>
<section><h2>Convergence</h2>
<p class="hint">Best (solid) and mean (dotted) cost of every island per generation; a colour per island.</p>
<canvas id="chart" width="900" height="360" data-points="0"></canvas></section>
<section class="pair">
<div><h2>Best mesh</h2><p class="hint">Wheel: zoom · drag: pan · double-click: fit.</p>
<canvas id="mesh" width="640" height="560" data-triangles="0" data-draws="0"></canvas></div>
<div><h2>Criteria</h2><table id="criteria"><thead><tr><th>criterion</th><th>best</th><th>Delaunay</th></tr></thead><tbody></tbody></table></div>
</section>
<section class="pair">
<div><h2>Islands</h2><table id="islands"><thead><tr><th>island</th><th>generation</th><th>best</th><th>mean</th><th>worker</th></tr></thead><tbody></tbody></table></div>
<div><h2>Events</h2><ol id="log" data-events="0"></ol></div>
</section>
</div>"#,
        name = escape(&j.name),
        epoch = j.epoch,
        generation = j.generation,
        total = j.total_generations,
        cost = cost(j.best_cost),
        elapsed = elapsed(j, now_ms),
        stop = stop_name(j.stop_reason),
        points = j.points,
        owner = escape(if j.owner.is_empty() { "-" } else { &j.owner }),
    );
    layout(&j.job_id, nav, &body)
}

pub(crate) fn workers(workers: &[v1::WorkerInfo], now_ms: i64, nav: &Nav<'_>) -> String {
    let mut body = String::from("<h1>Workers</h1>");
    if workers.is_empty() {
        body.push_str(r#"<p id="no-workers">No worker is attached.</p>"#);
        return layout("Workers", nav, &body);
    }
    body.push_str(
        r#"<table id="workers"><thead><tr><th>name</th><th>threads</th><th>islands held</th><th>your islands</th><th>epochs done</th><th>last heartbeat</th><th>attached</th></tr></thead><tbody>"#,
    );
    for w in workers {
        let mut yours: Vec<String> = w
            .islands
            .iter()
            .map(|i| format!(r#"<a href="/jobs/{id}">{id}</a>#{n}"#, id = escape(&i.job_id), n = i.island))
            .collect();
        if yours.is_empty() {
            yours.push("-".into());
        }
        let ago = |ms: i64| if ms <= 0 { "-".to_string() } else { format!("{} ago", duration((now_ms - ms).max(1))) };
        let _ = write!(
            body,
            r#"<tr class="worker"><td>{name}</td><td>{threads}</td><td>{held}</td><td>{yours}</td><td>{epochs}</td><td>{beat}</td><td>{attached}</td></tr>"#,
            name = escape(&w.name),
            threads = w.threads,
            held = w.islands_held,
            yours = yours.join(", "),
            epochs = w.epochs_done,
            beat = ago(w.last_heartbeat_unix_ms),
            attached = ago(w.attached_unix_ms),
        );
    }
    body.push_str("</tbody></table>");
    layout("Workers", nav, &body)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn client_text_cannot_open_a_tag() {
        assert_eq!(
            escape(r#"<script>"a"&'b'</script>"#),
            "&lt;script&gt;&quot;a&quot;&amp;&apos;b&apos;&lt;/script&gt;"
        );
        let nav = Nav { logout: true, csrf: "c", script: true };
        let job = v1::Job { job_id: "job-1".into(), name: "<img src=x onerror=alert(1)>".into(), ..v1::Job::default() };
        let page = jobs(&[job], "all", false, 0, &nav);
        assert!(!page.contains("<img") && page.contains("&lt;img"), "{page}");
    }

    #[test]
    fn durations_read_as_people_write_them() {
        assert_eq!(duration(0), "-");
        assert_eq!(duration(4_999), "4s");
        assert_eq!(duration(62_000), "1m 02s");
        assert_eq!(duration(3_723_000), "1h 02m 03s");
    }
}
