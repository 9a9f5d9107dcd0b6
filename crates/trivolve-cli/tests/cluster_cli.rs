//! The cluster commands as a user runs them: a `trivolve coordinator` and two
//! `trivolve worker`s as child processes on 127.0.0.1, jobs submitted,
//! watched, fetched, listed and cancelled with the client commands, and
//! `trivolve result -o` writing the very bytes `trivolve optimize -o` writes.

use std::path::Path;
use std::process::Output;

mod common;

use common::{bin, start_coordinator, start_worker, Children};

struct Run {
    code: i32,
    stdout: String,
    stderr: String,
}

fn run(dir: &Path, url: Option<&str>, args: &[&str]) -> Run {
    run_with(dir, url, &[], args)
}

fn run_with(dir: &Path, url: Option<&str>, env: &[(&str, &str)], args: &[&str]) -> Run {
    let mut c = bin();
    c.args(args).current_dir(dir);
    for (k, v) in env {
        c.env(k, v);
    }
    if let Some(u) = url {
        c.env("TRIVOLVE_COORDINATOR", u);
    }
    let out: Output = c.output().expect("run trivolve");
    let r = Run {
        code: out.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    };
    assert!(!r.stderr.contains("panicked"), "panic: {}", r.stderr);
    r
}

/// A coordinator on an ephemeral port and two workers; returns its URL.
fn cluster(dir: &Path, children: &mut Children) -> String {
    cluster_with(dir, children, &[], &[])
}

/// [`cluster`] with more arguments for the coordinator and for the workers.
fn cluster_with(dir: &Path, children: &mut Children, coordinator: &[&str], workers: &[&str]) -> String {
    let mut coord = bin();
    coord
        .args(["coordinator", "--listen", "127.0.0.1:0", "--data-dir"])
        .arg(dir.join("data"))
        .args(["--log-format", "json"])
        .args(coordinator)
        .current_dir(dir);
    let (coord, url) = start_coordinator(coord);
    children.0.push(coord);
    for name in ["wa", "wb"] {
        children.0.push(start_worker(&url, name, workers, dir));
    }
    url
}

const FLAGS: [&str; 10] =
    ["--generations", "24", "--islands", "3", "--migration-interval", "4", "--population", "12", "--seed", "5"];

#[test]
fn cluster_commands_give_the_bytes_of_trivolve_optimize() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut children = Children(Vec::new());
    let url = cluster(d, &mut children);
    let g = run(d, None, &["generate", "--dist", "uniform", "-n", "60", "--seed", "2", "-o", "pts.txt"]);
    assert_eq!(g.code, 0, "{}", g.stderr);

    let mut args = vec![
        "submit",
        "pts.txt",
        "--wait",
        "-o",
        "cluster.json",
        "--svg",
        "cluster.svg",
        "--plot",
        "cluster-plot.svg",
        "--report",
        "cluster-report.json",
        "-q",
    ];
    args.extend(FLAGS);
    let s = run(d, Some(&url), &args);
    assert_eq!(s.code, 0, "{}", s.stderr);
    assert_eq!(s.stdout.lines().last(), Some("job-1"), "the job id is the last line: {:?}", s.stdout);

    let mut args = vec![
        "optimize",
        "pts.txt",
        "-o",
        "local.json",
        "--svg",
        "local.svg",
        "--plot",
        "local-plot.svg",
        "--report",
        "local-report.json",
        "-q",
    ];
    args.extend(FLAGS);
    assert_eq!(run(d, None, &args).code, 0);
    let read = |name: &str| std::fs::read(d.join(name)).unwrap();
    assert_eq!(read("cluster.json"), read("local.json"), "BEST.json is byte-identical");
    assert_eq!(read("cluster.svg"), read("local.svg"));
    // The same curves and Delaunay line; only the local plot knows the best
    // initial member's cost.
    let text = |name: &str| String::from_utf8(read(name)).unwrap();
    let delaunay_label = |svg: &str| svg.lines().find(|l| l.contains(">Delaunay ")).map(str::to_owned);
    let (cluster_plot, local_plot) = (text("cluster-plot.svg"), text("local-plot.svg"));
    assert!(delaunay_label(&local_plot).is_some());
    assert_eq!(delaunay_label(&cluster_plot), delaunay_label(&local_plot), "the same Delaunay reference");
    assert!(local_plot.contains(">best initial ") && !cluster_plot.contains(">best initial "));
    let json = |name: &str| -> serde_json::Value { serde_json::from_slice(&read(name)).unwrap() };
    let (cluster_report, local_report) = (json("cluster-report.json"), json("local-report.json"));
    assert_eq!(cluster_report["islands"], local_report["islands"]);
    assert_eq!(cluster_report["best_cost"], local_report["best_cost"]);
    assert_eq!(cluster_report["trivolve_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(json("local.json")["trivolve_version"], env!("CARGO_PKG_VERSION"));
    let r = run(d, Some(&url), &["result", "job-1", "--plot", "again-plot.svg"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(read("again-plot.svg"), read("cluster-plot.svg"));
    // --threads is the worker's.
    let t = run(d, Some(&url), &["submit", "pts.txt", "--threads", "2"]);
    assert_eq!(t.code, 2);
    assert!(
        t.stderr.starts_with("trivolve: --threads: ") && t.stderr.contains("trivolve worker --threads"),
        "{}",
        t.stderr
    );
    // A scheme other than http(s) is refused before dialling.
    let g = run(d, Some(&url.replacen("http", "grpcs", 1)), &["jobs"]);
    assert_eq!(g.code, 2, "{}", g.stderr);
    assert!(g.stderr.contains("http:// (plaintext) or https://"), "{}", g.stderr);

    let r = run(d, Some(&url), &["result", "job-1", "-o", "again.json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.starts_with("job-1 succeeded: cost "), "{}", r.stdout);
    assert_eq!(read("again.json"), read("local.json"));
    let w = run(d, Some(&url), &["watch", "job-1"]);
    assert_eq!(w.code, 0, "{}", w.stderr);
    assert!(w.stderr.contains("job-1 succeeded: 24 of 24 generations"), "{}", w.stderr);

    // A long job, cancelled: watch then exits 1.
    let s = run(d, Some(&url), &["submit", "pts.txt", "--generations", "100000", "--name", "long"]);
    assert_eq!(s.code, 0, "{}", s.stderr);
    let id = s.stdout.lines().last().unwrap().to_string();
    let c = run(d, Some(&url), &["cancel", &id]);
    assert_eq!(c.stdout.trim(), format!("{id} cancelled"));
    assert_eq!(run(d, Some(&url), &["watch", &id, "-q"]).code, 1);
    let j = run(d, Some(&url), &["jobs"]);
    assert_eq!(j.code, 0);
    assert!(j.stdout.lines().any(|l| l.starts_with("job-1 ") && l.contains("succeeded")), "{}", j.stdout);
    assert!(j.stdout.lines().any(|l| l.starts_with(&format!("{id} ")) && l.contains("cancelled")), "{}", j.stdout);
    let only = run(d, Some(&url), &["jobs", "--state", "cancelled"]);
    assert_eq!(only.stdout.lines().count(), 2, "{}", only.stdout);

    // The service's own validation: a field named, exit 2, nothing stored.
    let bad = run(d, Some(&url), &["submit", "pts.txt", "--population", "5000", "--generations", "1"]);
    assert_eq!(bad.code, 2, "{}", bad.stderr);
    assert!(bad.stderr.starts_with("trivolve: spec.evolve.population: "), "{}", bad.stderr);
    assert_eq!(run(d, Some(&url), &["jobs"]).stdout.lines().count(), 3);
    let missing = run(d, Some(&url), &["result", "job-99"]);
    assert_eq!(missing.code, 2);
    assert!(missing.stderr.contains("job_id: there is no job job-99"), "{}", missing.stderr);
}

/// A file of the repository's `examples/`.
fn example(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples").join(rel).to_string_lossy().into_owned()
}

#[test]
fn submit_and_result_of_a_domain_and_of_a_terrain_give_the_bytes_of_trivolve_optimize() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut children = Children(Vec::new());
    let url = cluster(d, &mut children);
    let (poly, ridge, check) =
        (example("domain/square-two-holes.poly"), example("terrain/ridge.xyz"), example("terrain/ridge-check.xyz"));
    let cases: [(&str, Vec<&str>); 2] = [
        ("domain", vec![&poly, "--objective", "0.6*mw + 0.4*mamis"]),
        ("terrain", vec![&ridge, "--check-points", &check, "--objective", "0.4*ipe + 0.3*abn + 0.3*mw"]),
    ];
    for (k, (name, input)) in cases.iter().enumerate() {
        let (cluster_json, local_json) = (format!("{name}-cluster.json"), format!("{name}-local.json"));
        let s =
            run(d, Some(&url), &[&["submit"][..], &input[..], &["--wait", "-q", "-o", &cluster_json], &FLAGS].concat());
        assert_eq!(s.code, 0, "{name}: {}", s.stderr);
        let o = run(d, None, &[&["optimize"][..], &input[..], &["-q", "-o", &local_json], &FLAGS].concat());
        assert_eq!(o.code, 0, "{name}: {}", o.stderr);
        let read = |file: &str| std::fs::read(d.join(file)).unwrap();
        assert_eq!(read(&cluster_json), read(&local_json), "{name}: BEST.json is byte-identical");
        let again = format!("{name}-again.json");
        let r = run(d, Some(&url), &["result", &format!("job-{}", k + 1), "-o", &again]);
        assert_eq!(r.code, 0, "{name}: {}", r.stderr);
        assert_eq!(read(&again), read(&local_json), "{name}: trivolve result writes the same bytes");
    }
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("domain-local.json")).unwrap()).unwrap();
    assert_eq!(json["segments"].as_array().map(Vec::len), Some(13), "the domain's segments are in BEST.json");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("terrain-local.json")).unwrap()).unwrap();
    assert_eq!(json["points"][0].as_array().map(Vec::len), Some(3), "the heights are in BEST.json");
    // What the coordinator refuses, as `trivolve optimize` does: a terrain criterion without heights.
    let r = run(d, Some(&url), &[&["submit", &poly, "--objective", "abn"][..], &FLAGS].concat());
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("abn"), "{}", r.stderr);
}

#[test]
fn submit_pareto_and_result_write_the_front_json_of_trivolve_optimize_pareto() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut children = Children(Vec::new());
    let url = cluster(d, &mut children);
    let g = run(d, None, &["generate", "--dist", "uniform", "-n", "30", "--seed", "4", "-o", "pts.txt"]);
    assert_eq!(g.code, 0, "{}", g.stderr);
    let flags =
        ["--generations", "6", "--islands", "2", "--migration-interval", "3", "--population", "10", "--seed", "3"];
    for (k, selection) in ["crowding", "hypervolume"].into_iter().enumerate() {
        let (front, local, again) = (format!("cluster-{k}.json"), format!("local-{k}.json"), format!("again-{k}.json"));
        let mut args =
            vec!["submit", "pts.txt", "--pareto", "mw,mamis", "--pareto-selection", selection, "--wait", "-o", &front];
        args.extend(flags);
        let s = run(d, Some(&url), &args);
        assert_eq!(s.code, 0, "{}", s.stderr);
        let id = s.stdout.lines().last().unwrap().to_string();
        assert!(s.stderr.contains("front") && s.stderr.contains("a Pareto front of"), "{}", s.stderr);
        let mut args =
            vec!["optimize", "pts.txt", "--pareto", "mw,mamis", "--pareto-selection", selection, "-o", &local];
        args.extend(flags);
        args.push("-q");
        let o = run(d, None, &args);
        assert_eq!(o.code, 0, "{}", o.stderr);
        let read = |name: &str| std::fs::read(d.join(name)).unwrap();
        assert_eq!(read(&front), read(&local), "FRONT.json is byte-identical ({selection})");
        let r = run(d, Some(&url), &["result", &id, "-o", &again]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        assert!(r.stdout.contains("a Pareto front of"), "{}", r.stdout);
        assert_eq!(read(&again), read(&local));
        // The members' pictures, as `optimize --pareto --svg-dir` draws them.
        let (local_dir, cluster_dir) = (format!("local-svg-{k}"), format!("cluster-svg-{k}"));
        let mut args = vec!["optimize", "pts.txt", "--pareto", "mw,mamis", "--pareto-selection", selection];
        args.extend(["--svg-dir", &local_dir, "-q"]);
        args.extend(flags);
        assert_eq!(run(d, None, &args).code, 0);
        let r = run(d, Some(&url), &["result", &id, "--svg-dir", &cluster_dir]);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let listing = |dir: &str| {
            let mut names: Vec<String> = std::fs::read_dir(d.join(dir))
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            names
        };
        let names = listing(&local_dir);
        assert_eq!(listing(&cluster_dir), names);
        assert!(names.first().is_some_and(|n| n == "member-000.svg"), "{names:?}");
        for name in &names {
            assert_eq!(read(&format!("{cluster_dir}/{name}")), read(&format!("{local_dir}/{name}")), "{name}");
        }
        let bad = run(d, Some(&url), &["result", &id, "-o", "front.off"]);
        assert_eq!(bad.code, 2);
        assert!(bad.stderr.contains("-o of a Pareto job writes FRONT.json"), "{}", bad.stderr);
    }
    // The flags `optimize --pareto` refuses, refused by name before anything is sent.
    let e = run(d, Some(&url), &["submit", "pts.txt", "--pareto", "mw,mamis", "--elitism", "2"]);
    assert_eq!(e.code, 2);
    assert!(e.stderr.starts_with("trivolve: --elitism: not with --pareto"), "{}", e.stderr);
    let e = run(d, Some(&url), &["submit", "pts.txt", "--pareto", "mw"]);
    assert_eq!(e.code, 2);
    assert!(e.stderr.contains("--pareto: a Pareto front needs 2 to 4 criteria, got 1"), "{}", e.stderr);
    let e = run(d, Some(&url), &["submit", "pts.txt", "--pareto", "mw,mamis", "--pareto-selection", "best"]);
    assert_eq!(e.code, 2);
    assert!(e.stderr.contains("--pareto-selection: 'best' is not one of crowding, hypervolume"), "{}", e.stderr);
    let jobs = run(d, Some(&url), &["jobs"]);
    assert_eq!(jobs.stdout.lines().count(), 3, "two jobs and the header: {}", jobs.stdout);
}

/// `submit --pareto` of a domain (`.poly`) and of a terrain (`x y z`, a
/// height criterion): `-o` and `result -o` write the FRONT.json bytes of
/// `optimize --pareto -o` (segments, holes, z included), and `result
/// --svg-dir` the local pictures.
#[test]
fn submit_pareto_of_a_domain_and_of_a_terrain_give_the_front_json_of_trivolve_optimize_pareto() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut children = Children(Vec::new());
    let url = cluster(d, &mut children);
    let (poly, ridge) = (example("domain/square-two-holes.poly"), example("terrain/ridge.xyz"));
    let flags =
        ["--generations", "6", "--islands", "2", "--migration-interval", "3", "--population", "10", "--seed", "3"];
    let read = |name: &str| std::fs::read(d.join(name)).unwrap();
    for (name, points, criteria) in [("domain", &poly, "mw,mamis"), ("terrain", &ridge, "mw,abn")] {
        let (front, local, again) =
            (format!("{name}-cluster.json"), format!("{name}-local.json"), format!("{name}-again.json"));
        let s = run(
            d,
            Some(&url),
            &[&["submit", points, "--pareto", criteria, "--wait", "-q", "-o", &front][..], &flags].concat(),
        );
        assert_eq!(s.code, 0, "{name}: {}", s.stderr);
        let id = s.stdout.lines().last().unwrap().to_string();
        let local_svg = format!("{name}-local-svg");
        let o = run(
            d,
            None,
            &[&["optimize", points, "--pareto", criteria, "-q", "-o", &local, "--svg-dir", &local_svg][..], &flags]
                .concat(),
        );
        assert_eq!(o.code, 0, "{name}: {}", o.stderr);
        assert_eq!(read(&front), read(&local), "{name}: FRONT.json is byte-identical");
        let r = run(d, Some(&url), &["result", &id, "-o", &again, "--svg-dir", &format!("{name}-cluster-svg")]);
        assert_eq!(r.code, 0, "{name}: {}", r.stderr);
        assert_eq!(read(&again), read(&local), "{name}: trivolve result writes the same bytes");
        let member = |dir: &str| read(&format!("{dir}/member-000.svg"));
        assert_eq!(member(&format!("{name}-cluster-svg")), member(&local_svg), "{name}: the same pictures");
    }
    let json: serde_json::Value = serde_json::from_slice(&read("domain-local.json")).unwrap();
    assert_eq!(json["segments"].as_array().map(Vec::len), Some(13), "the domain's segments are in FRONT.json");
    assert_eq!(json["holes"].as_array().map(Vec::len), Some(2));
    let json: serde_json::Value = serde_json::from_slice(&read("terrain-local.json")).unwrap();
    assert_eq!(json["points"][0].as_array().map(Vec::len), Some(3), "the heights are in FRONT.json");
    // Refused before anything is sent, as `optimize --pareto` refuses it: a height criterion without heights.
    let r = run(d, Some(&url), &[&["submit", &poly, "--pareto", "mw,abn"][..], &flags].concat());
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("square-two-holes.poly: term 1: 'abn' is measured on heights"), "{}", r.stderr);
    assert_eq!(run(d, Some(&url), &["jobs"]).stdout.lines().count(), 3, "two jobs and the header");
}

#[test]
fn client_commands_need_a_reachable_coordinator() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let none = run(d, None, &["jobs"]);
    assert_eq!(none.code, 2);
    assert!(none.stderr.contains("--coordinator"), "{}", none.stderr);
    // A port nobody listens on (bound, then released).
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let down = run(d, Some(&format!("http://127.0.0.1:{port}")), &["jobs"]);
    assert_eq!(down.code, 1);
    assert!(down.stderr.starts_with("trivolve: cannot reach the coordinator at http://127.0.0.1:"), "{}", down.stderr);
}

#[test]
fn token_files_separate_clients_from_workers() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("clients.txt"), "# client tokens\nalice:client-a\n\nclient-b\nroot:client-root:admin\n")
        .unwrap();
    std::fs::write(d.join("workers.txt"), "worker-a\n").unwrap();
    std::fs::write(d.join("my-token"), "client-b\n").unwrap();
    std::fs::write(d.join("worker-token"), "# the worker's\nworker-a\n").unwrap();
    let mut children = Children(Vec::new());
    let url = cluster_with(
        d,
        &mut children,
        &["--client-tokens", "clients.txt", "--worker-tokens", "workers.txt"],
        &["--token-file", "worker-token"],
    );
    let g = run(d, None, &["generate", "--dist", "uniform", "-n", "20", "--seed", "2", "-o", "pts.txt"]);
    assert_eq!(g.code, 0, "{}", g.stderr);
    // No token, a worker's token: refused, exit 2, nothing stored.
    let anonymous = run(d, Some(&url), &["submit", "pts.txt", "--generations", "4"]);
    assert_eq!(anonymous.code, 2, "{}", anonymous.stderr);
    assert!(
        anonymous.stderr.starts_with("trivolve: refused: a client bearer token is required"),
        "{}",
        anonymous.stderr
    );
    let as_worker = run_with(d, Some(&url), &[("TRIVOLVE_TOKEN", "worker-a")], &["jobs"]);
    assert_eq!(as_worker.code, 2, "{}", as_worker.stderr);
    assert!(as_worker.stderr.contains("not a valid client token"), "{}", as_worker.stderr);
    // The token from TRIVOLVE_TOKEN, or from --token-file (which wins).
    let env = [("TRIVOLVE_TOKEN", "client-a")];
    let s = run_with(d, Some(&url), &env, &["submit", "pts.txt", "--wait", "-q", "--generations", "4", "--seed", "1"]);
    assert_eq!(s.code, 0, "{}", s.stderr);
    let env = [("TRIVOLVE_TOKEN", "wrong")];
    let j = run_with(d, Some(&url), &env, &["jobs", "--token-file", "my-token"]);
    assert_eq!(j.code, 0, "{}", j.stderr);
    let rows = |r: &Run| r.stdout.lines().filter(|l| l.starts_with("job-")).count();
    assert_eq!(rows(&j), 0, "client-b (token-4) sees none of alice's jobs: {}", j.stdout);
    // The owner is shown by its name, never by its token.
    for token in ["client-a", "client-root"] {
        let j = run_with(d, Some(&url), &[("TRIVOLVE_TOKEN", token)], &["jobs"]);
        assert_eq!((j.code, rows(&j)), (0, 1), "{token}: {}{}", j.stdout, j.stderr);
        assert!(j.stdout.contains(" owner ") && j.stdout.contains(" alice "), "{}", j.stdout);
        assert!(!j.stdout.contains("client-"), "no token shown: {}", j.stdout);
    }
    // Another client cannot delete it (no such job, for it); its owner can.
    let d2 = run(d, Some(&url), &["delete", "job-1", "--token-file", "my-token"]);
    assert_eq!(d2.code, 2, "{}", d2.stderr);
    assert!(d2.stderr.contains("there is no job job-1"), "{}", d2.stderr);
    let del = run_with(d, Some(&url), &[("TRIVOLVE_TOKEN", "client-a")], &["delete", "job-1"]);
    assert_eq!((del.code, del.stdout.as_str()), (0, "job-1 deleted\n"), "{}", del.stderr);
    let j = run_with(d, Some(&url), &[("TRIVOLVE_TOKEN", "client-root")], &["jobs"]);
    assert_eq!(rows(&j), 0, "deleted: {}", j.stdout);
}

#[test]
fn bad_token_files_and_open_non_loopback_addresses_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("empty.txt"), "# nothing\n\n").unwrap();
    std::fs::write(d.join("two.txt"), "a\nb\n").unwrap();
    std::fs::write(d.join("ok.txt"), "a\n").unwrap();
    let coordinator = |extra: &[&str]| {
        let mut args = vec!["coordinator", "--data-dir", "data"];
        args.extend(extra);
        run(d, None, &args)
    };
    let empty = coordinator(&["--client-tokens", "empty.txt"]);
    assert_eq!(empty.code, 2);
    assert!(empty.stderr.starts_with("trivolve: empty.txt: holds no token"), "{}", empty.stderr);
    let missing = coordinator(&["--worker-tokens", "missing.txt"]);
    assert_eq!(missing.code, 2);
    assert!(missing.stderr.starts_with("trivolve: missing.txt: cannot read: "), "{}", missing.stderr);
    let open = coordinator(&["--listen", "0.0.0.0:0", "--client-tokens", "ok.txt"]);
    assert_eq!(open.code, 2);
    assert!(open.stderr.contains("without worker tokens") && open.stderr.contains("--insecure"), "{}", open.stderr);
    let two = run(d, Some("http://127.0.0.1:1"), &["jobs", "--token-file", "two.txt"]);
    assert_eq!(two.code, 2);
    assert!(two.stderr.starts_with("trivolve: two.txt: holds 2 tokens"), "{}", two.stderr);
}

/// A CA and a certificate it signed for 127.0.0.1, written as ca.pem,
/// cert.pem and key.pem in `dir` (made at test time; nothing committed).
fn write_certificates(dir: &Path, prefix: &str) {
    use rcgen::{BasicConstraints, CertificateParams, CertifiedIssuer, IsCa, KeyPair};
    let mut ca_params = CertificateParams::new(Vec::<String>::new()).unwrap();
    ca_params.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    let ca = CertifiedIssuer::self_signed(ca_params, KeyPair::generate().unwrap()).unwrap();
    let key = KeyPair::generate().unwrap();
    let cert = CertificateParams::new(vec!["127.0.0.1".to_string()]).unwrap().signed_by(&key, &ca).unwrap();
    std::fs::write(dir.join(format!("{prefix}ca.pem")), ca.pem()).unwrap();
    std::fs::write(dir.join(format!("{prefix}cert.pem")), cert.pem()).unwrap();
    std::fs::write(dir.join(format!("{prefix}key.pem")), key.serialize_pem()).unwrap();
}

#[test]
fn the_cluster_commands_speak_tls() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write_certificates(d, "");
    write_certificates(d, "other-");
    let mut children = Children(Vec::new());
    let url = cluster_with(d, &mut children, &["--tls-cert", "cert.pem", "--tls-key", "key.pem"], &["--ca", "ca.pem"]);
    assert!(url.starts_with("https://"), "{url}");
    let g = run(d, None, &["generate", "--dist", "uniform", "-n", "20", "--seed", "2", "-o", "pts.txt"]);
    assert_eq!(g.code, 0, "{}", g.stderr);
    let s = run(d, Some(&url), &["submit", "pts.txt", "--wait", "-q", "--generations", "4", "--ca", "ca.pem"]);
    assert_eq!(s.code, 0, "{}", s.stderr);
    assert_eq!(run(d, None, &["health", "--grpc", &url, "--ca", "ca.pem"]).code, 0);
    assert_eq!(run(d, None, &["health", "--grpc", &url, "--ca", "other-ca.pem"]).code, 1);
    let wrong = run(d, Some(&url), &["jobs", "--ca", "other-ca.pem"]);
    assert_eq!(wrong.code, 1, "{}", wrong.stderr);
    assert!(wrong.stderr.contains("certificate"), "{}", wrong.stderr);
    let not_pem = run(d, Some(&url), &["jobs", "--ca", "pts.txt"]);
    assert_eq!(not_pem.code, 2, "{}", not_pem.stderr);
    assert!(not_pem.stderr.starts_with("trivolve: pts.txt: not a PEM file"), "{}", not_pem.stderr);
    let half = run(d, None, &["coordinator", "--data-dir", "data2", "--tls-cert", "cert.pem"]);
    assert_eq!(half.code, 2, "{}", half.stderr);
    assert!(half.stderr.contains("--tls-key"), "{}", half.stderr);
}

#[test]
fn health_checks_a_coordinator_and_its_metrics_endpoint() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut children = Children(Vec::new());
    // A port nobody listens on (bound, then released) for the metrics.
    let free = || std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let metrics = format!("127.0.0.1:{}", free());
    let url = cluster_with(d, &mut children, &["--metrics", &metrics], &[]);
    assert_eq!(run(d, None, &["health", "--grpc", &url]).code, 0);
    // As the image's HEALTHCHECK runs it: the target from the environment.
    assert_eq!(run_with(d, None, &[("TRIVOLVE_HEALTH_GRPC", &url)], &["health"]).code, 0);
    assert_eq!(run(d, None, &["health", "--http", &format!("http://{metrics}/healthz")]).code, 0);
    let missing = run(d, None, &["health", "--http", &format!("http://{metrics}/nothing")]);
    assert_eq!(missing.code, 1);
    assert!(missing.stderr.contains("404 Not Found"), "{}", missing.stderr);
    let down = run(d, None, &["health", "--grpc", &format!("http://127.0.0.1:{}", free()), "--timeout", "2"]);
    assert_eq!(down.code, 1);
    assert!(down.stderr.starts_with("trivolve: cannot reach the coordinator at http://127.0.0.1:"), "{}", down.stderr);
    let out = bin()
        .arg("health")
        .env_remove("TRIVOLVE_HEALTH_GRPC")
        .env_remove("TRIVOLVE_HEALTH_HTTP")
        .output()
        .expect("run trivolve");
    assert_eq!(out.status.code(), Some(2), "no target is bad input");
}
