//! `trivolve coordinator --ui ADDR` as a user runs it: the dashboard served
//! beside the gRPC API, and an open address refused without client tokens.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::{Duration, Instant};

mod common;

use common::{bin, start_coordinator, Children};

#[test]
fn the_dashboard_refuses_a_non_loopback_address_without_client_tokens() {
    let dir = tempfile::tempdir().unwrap();
    let out = bin()
        .args(["coordinator", "--listen", "127.0.0.1:0", "--data-dir", "data", "--ui", "0.0.0.0:0"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--ui 0.0.0.0:0") && stderr.contains("--client-tokens"), "{stderr}");
    assert!(!dir.path().join("data").exists() || std::fs::read_dir(dir.path().join("data")).unwrap().next().is_none());
}

#[test]
fn the_coordinator_serves_the_dashboard_on_its_ui_address() {
    let dir = tempfile::tempdir().unwrap();
    // A free port for --ui (the coordinator prints only its gRPC URL on stdout).
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let ui = format!("127.0.0.1:{port}");
    let mut coord = bin();
    coord.args(["coordinator", "--listen", "127.0.0.1:0", "--data-dir", "data", "--ui", &ui]).current_dir(dir.path());
    let (child, _url) = start_coordinator(coord);
    let _children = Children(vec![child]);
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut stream = loop {
        match TcpStream::connect(&ui) {
            Ok(s) => break s,
            Err(e) => {
                assert!(Instant::now() < deadline, "the dashboard did not listen on {ui}: {e}");
                std::thread::sleep(Duration::from_millis(50));
            }
        }
    };
    stream.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    stream.write_all(format!("GET /jobs HTTP/1.1\r\nHost: {ui}\r\nConnection: close\r\n\r\n").as_bytes()).unwrap();
    let mut reply = String::new();
    stream.read_to_string(&mut reply).unwrap();
    assert!(reply.starts_with("HTTP/1.1 200"), "{reply}");
    assert!(reply.contains("No jobs."), "{reply}");
}
