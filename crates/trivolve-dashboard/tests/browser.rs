//! The dashboard in a real browser: headless Debian chromium driven over
//! WebDriver (chromedriver, fantoccini). A coordinator with client tokens and
//! a worker run a job; the test logs in (a wrong token first), finds the job,
//! watches the convergence chart gain points while it runs, checks that the
//! mesh canvas is drawn (and redrawn on zoom), cancels the job through the
//! confirmation dialog, and saves screenshots under
//! `target/browser-screenshots/`.
//!
//! It runs when `TRIVOLVE_BROWSER_TEST=1` (CI's `.ci/browser-test` sets it
//! after installing chromium and chromium-driver) and then fails loudly when
//! the browser is missing; without it, it says that it is skipped.

mod common;

use std::net::TcpStream;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use common::{Cluster, ALICE, LIMIT};
use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{json, Value};
use trivolve_proto::v1::JobState;

/// chromedriver, stopped when the test ends however it ends.
struct Driver(Child);

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn screenshots_dir() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../target"));
    let dir = target.join("browser-screenshots");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn start_driver() -> (Driver, u16) {
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let program = std::env::var("CHROMEDRIVER").unwrap_or_else(|_| "chromedriver".into());
    let child = Command::new(&program)
        .arg(format!("--port={port}"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| {
            panic!("TRIVOLVE_BROWSER_TEST=1 but {program} cannot start ({e}): apt-get install chromium chromium-driver")
        });
    let driver = Driver(child);
    let deadline = Instant::now() + LIMIT;
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(Instant::now() < deadline, "chromedriver did not listen on port {port}");
        std::thread::sleep(Duration::from_millis(50));
    }
    (driver, port)
}

/// Polls `probe` (a script returning a value) until `ok` holds; returns the value.
async fn until(browser: &Client, what: &str, script: &str, ok: impl Fn(&Value) -> bool) -> Value {
    let deadline = Instant::now() + LIMIT;
    loop {
        let v = browser.execute(script, vec![]).await.unwrap_or(Value::Null);
        if ok(&v) {
            return v;
        }
        assert!(Instant::now() < deadline, "timed out waiting for {what} (last value {v})");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

async fn shot(browser: &Client, name: &str) {
    let png = browser.screenshot().await.unwrap();
    std::fs::write(screenshots_dir().join(name), png).unwrap();
}

fn number(v: &Value) -> f64 {
    v.as_str().and_then(|s| s.parse().ok()).or_else(|| v.as_f64()).unwrap_or(0.0)
}

#[test]
fn a_person_logs_in_watches_a_job_converge_and_cancels_it_in_chromium() {
    if std::env::var("TRIVOLVE_BROWSER_TEST").as_deref() != Ok("1") {
        eprintln!("skipped: set TRIVOLVE_BROWSER_TEST=1 (with chromium and chromium-driver installed) to run the browser test");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let cluster = Cluster::start(dir.path());
    let id = cluster.submit(ALICE, "in the browser", 300, 1_000_000);
    cluster.wait_state(ALICE, &id, JobState::Running);
    let base = format!("http://{}", cluster.addr());

    let (_driver, port) = start_driver();
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    let browser = rt.block_on(async {
        let mut caps = serde_json::Map::new();
        let binary = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
        // Scripts get the test's own bound (the 100,000-point draw under load).
        caps.insert("timeouts".into(), json!({"script": LIMIT.as_millis() as u64}));
        caps.insert(
            "goog:chromeOptions".into(),
            json!({"binary": binary, "args": ["--headless=new", "--no-sandbox", "--disable-gpu",
                  "--disable-dev-shm-usage", "--window-size=1400,2300"]}),
        );
        ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
            .capabilities(caps)
            .connect(&format!("http://127.0.0.1:{port}"))
            .await
            .expect("a chromium session (is chromium installed?)")
    });

    rt.block_on(async {
        // Not logged in: the login form, and no job.
        browser.goto(&format!("{base}/jobs")).await.unwrap();
        browser.find(Locator::Css("#login-form")).await.unwrap();
        assert!(!browser.source().await.unwrap().contains(&id));
        shot(&browser, "01-login.png").await;

        // A wrong token is refused with a clear message.
        browser.find(Locator::Css("#token")).await.unwrap().send_keys("not-a-token").await.unwrap();
        browser.find(Locator::Css("#login-submit")).await.unwrap().click().await.unwrap();
        let error = "const e = document.getElementById('login-error'); return e && e.textContent";
        until(&browser, "the refusal", error, |v| v.as_str().is_some_and(|s| s.contains("refused the token"))).await;
        assert!(!browser.source().await.unwrap().contains(&id));
        shot(&browser, "02-wrong-token.png").await;

        // The right one: the jobs list with the job.
        browser.find(Locator::Css("#token")).await.unwrap().send_keys(ALICE).await.unwrap();
        browser.find(Locator::Css("#login-submit")).await.unwrap().click().await.unwrap();
        let row_exists = format!("return document.getElementById('row-{id}') !== null");
        until(&browser, "the job in the list", &row_exists, |v| v.as_bool() == Some(true)).await;
        let row = browser.find(Locator::Css(&format!("#row-{id}"))).await.unwrap();
        assert_eq!(row.attr("data-state").await.unwrap().as_deref(), Some("running"));
        shot(&browser, "03-jobs.png").await;

        // The job: the chart gains points while it runs, without a reload.
        row.find(Locator::Css("a")).await.unwrap().click().await.unwrap();
        let points = "return document.getElementById('chart').dataset.points";
        let first = number(&until(&browser, "chart points", points, |v| number(v) > 0.0).await);
        let later = number(&until(&browser, "more chart points", points, |v| number(v) > first).await);
        assert!(later > first);
        // The mesh canvas is drawn: every triangle of a 300-point mesh, pixels on it.
        let tris = "return document.getElementById('mesh').dataset.triangles";
        let t = number(&until(&browser, "the mesh", tris, |v| number(v) > 0.0).await);
        assert!(t > 500.0, "a triangulation of 300 points has about 2n triangles, got {t}");
        let inked = "const c = document.getElementById('mesh'); const d = c.getContext('2d').getImageData(0, 0, \
                     c.width, c.height).data; let n = 0; for (let i = 3; i < d.length; i += 4) if (d[i]) n++; return n;";
        let ink = number(&until(&browser, "ink on the mesh canvas", inked, |v| number(v) > 1000.0).await);
        assert!(ink > 1000.0);
        // Zoom redraws it.
        let draws = "return Number(document.getElementById('mesh').dataset.draws)";
        let before = number(&browser.execute(draws, vec![]).await.unwrap());
        browser
            .execute(
                "const c = document.getElementById('mesh'); const r = c.getBoundingClientRect(); \
                 c.dispatchEvent(new WheelEvent('wheel', {deltaY: -400, clientX: r.left + r.width / 2, \
                 clientY: r.top + r.height / 2, bubbles: true, cancelable: true}));",
                vec![],
            )
            .await
            .unwrap();
        until(&browser, "a redraw after zoom", draws, |v| number(v) > before).await;
        // The criteria beside Delaunay's, and the worker holding each island.
        until(&browser, "the criteria table", "return document.querySelectorAll('#criteria tbody tr').length", |v| {
            number(v) == 16.0
        })
        .await;
        let islands = until(&browser, "the islands table", "return document.querySelector('#islands tbody').innerText", |v| {
            v.as_str().is_some_and(|s| s.contains("worker-one"))
        })
        .await;
        assert!(islands.as_str().unwrap_or("").contains("worker-one"));
        shot(&browser, "04-job-running.png").await;

        // 100,000 points: the page's own mesh view on a synthetic mesh of a
        // jittered grid (about 200,000 triangles), drawn whole, then zoomed.
        let big = browser
            .execute(
                concat!(
                    "const side = 317, n = side * side, m = 2 * (side - 1) * (side - 1);",
                    "const buf = new ArrayBuffer(8 + 16 * n + 12 * m); const head = new DataView(buf, 0, 8);",
                    "head.setUint32(0, n, true); head.setUint32(4, m, true);",
                    "const xy = new Float64Array(buf, 8, 2 * n);",
                    "for (let i = 0; i < n; i++) { xy[2 * i] = i % side + 0.3 * Math.sin(i);",
                    "  xy[2 * i + 1] = Math.floor(i / side) + 0.3 * Math.cos(i); }",
                    "const t = new Uint32Array(buf, 8 + 16 * n, 3 * m); let k = 0;",
                    "for (let r = 0; r + 1 < side; r++) for (let c = 0; c + 1 < side; c++) { const a = r * side + c;",
                    "  t.set([a, a + 1, a + side + 1], k); t.set([a, a + side + 1, a + side], k + 3); k += 6; }",
                    "const canvas = document.createElement('canvas'); canvas.width = 640; canvas.height = 560;",
                    "document.body.appendChild(canvas);",
                    "const view = new MeshView(canvas, '/nowhere');",
                    "const t0 = performance.now(); view.take(buf); const whole = performance.now() - t0;",
                    "const t2 = performance.now(); view.view.tx += 40; view.draw(true); const panned = performance.now() - t2;",
                    "view.view.s *= 8; const t1 = performance.now(); view.draw(); const zoomed = performance.now() - t1;",
                    "return {points: n, triangles: Number(canvas.dataset.triangles), visible: Number(canvas.dataset.visible),",
                    "  whole_ms: whole, panned_ms: panned, zoomed_ms: zoomed};",
                ),
                vec![],
            )
            .await
            .unwrap();
        eprintln!("100,000-point mesh in chromium: {big}");
        assert!(big["points"].as_f64().unwrap_or(0.0) >= 100_000.0, "{big}");
        assert_eq!(big["triangles"].as_f64(), Some(2.0 * 316.0 * 316.0), "{big}");
        let visible = big["visible"].as_f64().unwrap_or(0.0);
        assert!(visible > 0.0 && visible < 199_712.0 / 10.0, "zoomed in, most triangles are skipped: {big}");

        // The workers, while the job runs: the worker holds both its islands.
        browser.goto(&format!("{base}/workers")).await.unwrap();
        let held = "return document.getElementById('workers')?.innerText ?? ''";
        until(&browser, "the islands on the workers page", held, |v| {
            v.as_str().is_some_and(|s| s.contains("worker-one") && s.contains(&format!("{id}#0")) && s.contains(&format!("{id}#1")))
        })
        .await;
        shot(&browser, "05-workers.png").await;
        browser.goto(&format!("{base}/jobs/{id}")).await.unwrap();
        until(&browser, "the job page again", "return document.querySelector('form.cancel button') !== null", |v| {
            v.as_bool() == Some(true)
        })
        .await;

        // Cancel, through the confirmation.
        browser.find(Locator::Css("form.cancel button")).await.unwrap().click().await.unwrap();
        let question = browser.get_alert_text().await.unwrap();
        assert!(question.contains(&format!("Cancel {id}?")), "{question}");
        browser.accept_alert().await.unwrap();
        until(&browser, "the cancelled state", "const s = document.getElementById('state'); return s && s.textContent", |v| {
            v.as_str() == Some("cancelled")
        })
        .await;
        // The page after the cancel rebuilds everything from the stored events.
        until(&browser, "the cancel in the event log", "return document.getElementById('log').innerText", |v| {
            v.as_str().is_some_and(|s| s.contains("state cancelled"))
        })
        .await;
        until(&browser, "the chart again", points, |v| number(v) >= later).await;
        until(&browser, "the criteria again", "return document.querySelectorAll('#criteria tbody tr').length", |v| {
            number(v) == 16.0
        })
        .await;
        assert!(browser.find_all(Locator::Css("form.cancel")).await.unwrap().is_empty(), "no cancel button any more");
        shot(&browser, "06-job-cancelled.png").await;
    });
    assert_eq!(cluster.job(ALICE, &id).state, JobState::Cancelled as i32);
    rt.block_on(async { browser.close().await.unwrap() });
}
