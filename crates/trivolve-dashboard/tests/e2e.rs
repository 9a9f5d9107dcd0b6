//! The dashboard in front of a real coordinator and worker (127.0.0.1,
//! ephemeral ports), fetched with a plain HTTP client: login, the jobs list
//! and its filter, another owner's job, the events stream, the downloads
//! (the same bytes as the CLI's writers) and cancel.

mod common;

use common::{csrf_of, eventually, http, login, read_events, Cluster, ALICE, BOB};
use trivolve_proto::v1::JobState;

#[test]
fn a_person_logs_in_follows_a_job_downloads_its_result_and_cancels_another() {
    let dir = tempfile::tempdir().unwrap();
    let c = Cluster::start(dir.path());
    let addr = c.addr();
    let done = c.submit(ALICE, "short <run>", 30, 20);
    c.wait_state(ALICE, &done, JobState::Succeeded);

    // No token, a wrong token: nothing of the jobs.
    let r = http(addr, "GET", "/jobs", &[], "");
    assert_eq!(r.status, 401);
    let r = http(addr, "GET", "/jobs", &[("Authorization", "Bearer wrong")], "");
    assert_eq!(r.status, 401, "{r:?}");
    assert!(!r.body.contains(&done), "{}", r.body);
    let r = http(addr, "GET", "/jobs", &[("Accept", "text/html"), ("Cookie", "trivolve_token=77726f6e67")], "");
    assert_eq!(r.status, 401);
    assert!(r.body.contains("The coordinator refused the token"), "{}", r.body);
    assert!(r.set_cookies().iter().any(|c| c.starts_with("trivolve_token=;") && c.contains("Max-Age=0")), "cleared");

    // A wrong token through the login form: the form again, with the reason.
    let page = http(addr, "GET", "/login", &[("Accept", "text/html")], "");
    let csrf_cookie = page.cookie("trivolve_csrf").unwrap();
    let csrf = csrf_cookie.split_once('=').unwrap().1.to_string();
    let r = http(addr, "POST", "/login", &[("Cookie", &csrf_cookie)], &format!("token=wrong&csrf={csrf}"));
    assert_eq!(r.status, 401);
    assert!(r.body.contains("refused the token") && r.body.contains("login-form"), "{}", r.body);
    assert!(r.cookie("trivolve_token").is_none_or(|c| c == "trivolve_token="), "no token cookie set");

    let cookies = login(addr, ALICE);
    let list = http(addr, "GET", "/jobs", &[("Cookie", &cookies), ("Accept", "text/html")], "");
    assert_eq!(list.status, 200);
    assert!(list.body.contains(&format!(r#"id="row-{done}" data-state="succeeded""#)), "{}", list.body);
    assert!(list.body.contains("short &lt;run&gt;"), "the name is escaped");
    assert!(list.body.contains("<td>alice</td>"), "the owner's name");
    assert!(list.header("content-security-policy").is_some_and(|p| p.contains("script-src 'self'")));

    // The filter: a running job is listed under running, not under succeeded.
    let running = c.submit(ALICE, "long", 40, 1_000_000);
    c.wait_state(ALICE, &running, JobState::Running);
    let only = |state: &str| http(addr, "GET", &format!("/jobs?state={state}"), &[("Cookie", &cookies)], "").body;
    let (r, s) = (only("running"), only("succeeded"));
    assert!(r.contains(&format!("row-{running}\"")) && !r.contains(&format!("row-{done}\"")), "{r}");
    assert!(s.contains(&format!("row-{done}\"")) && !s.contains(&format!("row-{running}\"")), "{s}");

    // Bob sees neither, and alice's job page is a 404 for him (the coordinator decides).
    let r = http(addr, "GET", "/jobs", &[("Authorization", &format!("Bearer {BOB}"))], "");
    assert_eq!(r.status, 200);
    assert!(!r.body.contains(&done) && !r.body.contains(&running), "{}", r.body);
    let r = http(addr, "GET", &format!("/jobs/{done}/BEST.json"), &[("Authorization", &format!("Bearer {BOB}"))], "");
    assert_eq!(r.status, 404, "{r:?}");

    // The events of the finished job: progress per epoch, the terminal state, then "end".
    let events = read_events(addr, &format!("/jobs/{done}/events"), &[("Cookie", &cookies)], "event: end");
    assert!(events.contains("content-type: text/event-stream"), "{events}");
    assert_eq!(events.matches("event: progress").count(), 4, "20 generations in epochs of 5: {events}");
    assert!(events.contains("event: state") && events.contains(r#""state":"succeeded""#), "{events}");
    assert!(events.contains("id: 1\n") && events.contains(r#""worker":"worker-one""#), "{events}");
    // From a sequence on (what a reconnecting EventSource asks for).
    let rest = read_events(
        addr,
        &format!("/jobs/{done}/events"),
        &[("Cookie", &cookies), ("Last-Event-ID", "3")],
        "event: end",
    );
    assert!(!rest.contains("id: 3\n") && rest.contains("id: 4\n"), "{rest}");

    // Downloads: the mesh-JSON contract of `trivolve result -o BEST.json`.
    let best = http(addr, "GET", &format!("/jobs/{done}/BEST.json"), &[("Cookie", &cookies)], "");
    assert_eq!(best.status, 200);
    assert!(best.header("content-disposition").is_some_and(|d| d.contains("BEST.json")));
    let result = c.result(ALICE, &done);
    let job = c.job(ALICE, &done);
    let tri = trivolve_dashboard::export::result_mesh(&result).unwrap();
    let spec = trivolve_dashboard::export::job_run_spec(&job).unwrap();
    let expected =
        trivolve_geom::formats::mesh_json(&tri, trivolve_dashboard::export::best_mesh_extra(&tri, result.cost, &spec));
    assert_eq!(best.body, expected);
    let mesh = trivolve_geom::formats::read_mesh_json(&best.body).unwrap();
    assert_eq!(mesh.triangles, tri.triangles());
    let svg = http(addr, "GET", &format!("/jobs/{done}/best.svg"), &[("Cookie", &cookies)], "");
    assert!(
        svg.status == 200 && svg.body.starts_with("<svg") || svg.body.starts_with("<?xml"),
        "{}",
        &svg.body[..80.min(svg.body.len())]
    );
    let report = http(addr, "GET", &format!("/jobs/{done}/REPORT.json"), &[("Cookie", &cookies)], "");
    let report: serde_json::Value = serde_json::from_str(&report.body).unwrap();
    assert_eq!(report["job_id"], done.as_str());
    assert_eq!(report["islands"].as_array().map(Vec::len), Some(2));
    assert_eq!(report["islands"][0].as_array().map(Vec::len), Some(20), "every generation's statistics");
    let crit = http(addr, "GET", &format!("/jobs/{done}/criteria.json"), &[("Cookie", &cookies)], "");
    let crit: serde_json::Value = serde_json::from_str(&crit.body).unwrap();
    let mw = crit["criteria"].as_array().unwrap().iter().find(|r| r["code"] == "mw").unwrap().clone();
    assert!(mw["best"].as_f64().unwrap() <= mw["delaunay"].as_f64().unwrap() * 1.5, "{mw}");
    let bin = http(addr, "GET", &format!("/jobs/{done}/mesh.bin"), &[("Cookie", &cookies)], "");
    assert_eq!(bin.status, 200);

    // The job page, then cancel: without the CSRF value refused, with it done.
    let page = http(addr, "GET", &format!("/jobs/{running}"), &[("Cookie", &cookies)], "");
    assert!(page.body.contains(r#"id="mesh""#) && page.body.contains(r#"id="chart""#) && page.body.contains("cancel"));
    let r = http(addr, "POST", &format!("/jobs/{running}/cancel"), &[("Cookie", &cookies)], "csrf=");
    assert_eq!(r.status, 403, "{r:?}");
    assert_eq!(c.job(ALICE, &running).state, JobState::Running as i32);
    let csrf = csrf_of(&cookies);
    let r = http(
        addr,
        "POST",
        &format!("/jobs/{running}/cancel"),
        &[("Cookie", &cookies)],
        &format!("csrf={csrf}&back=list"),
    );
    assert_eq!(r.status, 303, "{r:?}");
    assert_eq!(r.header("location"), Some("/jobs"));
    eventually("the cancel", || c.job(ALICE, &running).state == JobState::Cancelled as i32);

    // The workers: the one worker, its threads and epochs; alice's islands named.
    let w = http(addr, "GET", "/workers", &[("Cookie", &cookies)], "");
    assert_eq!(w.status, 200, "{w:?}");
    assert!(w.body.contains("<td>worker-one</td><td>1</td>"), "{}", w.body);
    assert!(w.body.contains("ago</td>"), "a last heartbeat: {}", w.body);

    // Log out: the cookie is cleared.
    let r = http(addr, "POST", "/logout", &[("Cookie", &cookies)], &format!("csrf={csrf}"));
    assert_eq!(r.status, 303);
    assert!(r.set_cookies().iter().any(|c| c.starts_with("trivolve_token=;")), "{r:?}");
}

#[test]
fn scripts_use_a_bearer_header_and_need_no_csrf() {
    let dir = tempfile::tempdir().unwrap();
    let c = Cluster::start(dir.path());
    let id = c.submit(BOB, "curl", 30, 1_000_000);
    c.wait_state(BOB, &id, JobState::Running);
    let bearer = format!("Bearer {BOB}");
    let r = http(c.addr(), "POST", &format!("/jobs/{id}/cancel"), &[("Authorization", &bearer)], "");
    assert_eq!(r.status, 200, "{r:?}");
    assert_eq!(r.body, format!("{id}: cancelled\n"));
    let r = http(c.addr(), "GET", "/jobs/job-999999", &[("Authorization", &bearer)], "");
    assert_eq!(r.status, 404, "{r:?}");
    let r = http(c.addr(), "GET", "/nothing-here", &[("Authorization", &bearer)], "");
    assert_eq!(r.status, 404);
}
