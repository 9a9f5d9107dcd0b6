//! `trivolve bench islands`: does a job go faster on more machines? One job
//! of 8 islands runs on a coordinator with 1, 2 and 4 workers (processes of
//! this binary on 127.0.0.1, `--threads 1` each), and the same job runs once
//! as `trivolve optimize --threads 1`, the reference every time is divided
//! by (issue 17, item 4).
//!
//! Each row reports the island-generations per second, the speed-up over
//! the first row, and the bytes the coordinator sent and received per job
//! epoch (its Prometheus counters), which is what checkpoint traffic costs.
//! Every cluster run's BEST.json must be byte-identical to the local run's:
//! a difference is a reproducibility bug and stops the benchmark.
//!
//! Workers on one machine share its cores: past
//! [`std::thread::available_parallelism`] workers the speed-up cannot grow,
//! and the table says how many cores there were.

use std::fmt::Write as _;
use std::io::{BufRead, BufReader, Read, Write as _};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::{output, CliError};

#[derive(Debug, clap::Args)]
pub struct IslandsArgs {
    /// A small job on 1 and 2 workers (seconds): checks the machinery, measures little.
    #[arg(long)]
    pub quick: bool,
    /// The worker counts to run, comma-separated (default 1,2,4).
    #[arg(long, value_name = "LIST", value_delimiter = ',', conflicts_with = "quick")]
    pub workers: Option<Vec<usize>>,
    /// Uniform points of the job (seed 1).
    #[arg(short = 'n', long, value_name = "N", default_value_t = 2000)]
    pub points: usize,
    /// Islands of the job.
    #[arg(long, value_name = "K", default_value_t = 8)]
    pub islands: usize,
    /// Generations of every island.
    #[arg(long, value_name = "G", default_value_t = 40)]
    pub generations: u64,
    /// Members of every island (default: the preset's).
    #[arg(long, value_name = "M")]
    pub population: Option<usize>,
    /// The job's objective.
    #[arg(long, value_name = "EXPR", default_value = trivolve_run::PAPER_OBJECTIVE, allow_hyphen_values = true)]
    pub objective: String,
    /// The coordinator's `--checkpoint-interval` (islands send a checkpoint every K epochs).
    #[arg(long, value_name = "K", default_value_t = 5)]
    pub checkpoint_interval: u64,
    /// Also write the table (Markdown) to this file.
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
}

/// The worker counts of a full run.
const WORKERS: [usize; 3] = [1, 2, 4];

/// What `--quick` runs instead of the defaults.
const QUICK: Quick = Quick { workers: &[1, 2], points: 200, generations: 6, population: 8 };

struct Quick {
    workers: &'static [usize],
    points: usize,
    generations: u64,
    population: usize,
}

/// The job every run is given.
#[derive(Clone, Debug, PartialEq)]
struct Job {
    points: usize,
    islands: usize,
    generations: u64,
    population: Option<usize>,
    objective: String,
    checkpoint_interval: u64,
}

impl Job {
    /// The optimizer flags `optimize` and `submit` both take (the seed is fixed).
    fn flags(&self) -> Vec<String> {
        let mut f = vec![
            "--objective".to_string(),
            self.objective.clone(),
            "--islands".to_string(),
            self.islands.to_string(),
            "--generations".to_string(),
            self.generations.to_string(),
            "--seed".to_string(),
            "1".to_string(),
        ];
        if let Some(m) = self.population {
            f.extend(["--population".to_string(), m.to_string()]);
        }
        f
    }
}

/// One run of the job.
#[derive(Clone, Debug, PartialEq)]
struct Row {
    /// `None`: the local reference (`trivolve optimize --threads 1`).
    workers: Option<usize>,
    seconds: f64,
    /// Job epochs the coordinator finished, and the bytes it sent and received (cluster runs).
    traffic: Option<Traffic>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Traffic {
    epochs: f64,
    sent: f64,
    received: f64,
    /// The part of `received` that is island checkpoints.
    checkpoints: f64,
}

impl Traffic {
    fn bytes_per_epoch(&self) -> f64 {
        (self.sent + self.received) / self.epochs.max(1.0)
    }
}

pub fn run(args: IslandsArgs) -> Result<(), CliError> {
    let (workers, job) = plan(&args)?;
    output::OutputPlan::new().file("-o", args.output.as_deref(), output::FileKind::Markdown).check()?;
    trivolve_run::objective(&job.objective, None).map_err(|e| CliError::check(format!("bench islands: {e}")))?;
    let exe =
        std::env::current_exe().map_err(|e| CliError::input(format!("bench islands: this program's path: {e}")))?;
    let scratch = Scratch::new()?;
    let dir = scratch.0.as_path();

    let pts = dir.join("points.txt");
    let n = job.points.to_string();
    run_child(&exe, dir, &["generate", "--dist", "uniform", "-n", &n, "--seed", "1", "-o"], Some(&pts), None)?;

    eprintln!("bench islands: the local reference (trivolve optimize --threads 1) ...");
    let local = dir.join("local.json");
    let mut args_local = vec!["optimize".to_string(), pts.display().to_string(), "--threads".into(), "1".into()];
    args_local.extend(job.flags());
    args_local.extend(["-q".to_string(), "-o".to_string()]);
    let strs: Vec<&str> = args_local.iter().map(String::as_str).collect();
    let local_seconds = run_child(&exe, dir, &strs, Some(&local), None)?;
    let expected =
        std::fs::read(&local).map_err(|e| CliError::input(format!("bench islands: {}: {e}", local.display())))?;
    let mut rows = vec![Row { workers: None, seconds: local_seconds, traffic: None }];
    // A run that takes far longer than the local one has hung.
    let deadline = Duration::from_secs_f64(120.0 + 20.0 * local_seconds);

    for &w in &workers {
        eprintln!("bench islands: {w} worker(s) ...");
        let row = cluster_run(&exe, dir, &pts, &job, w, &expected, deadline)?;
        eprintln!(
            "bench islands: {w} worker(s): {:.2} s ({:.2} x the local run)",
            row.seconds,
            row.seconds / local_seconds
        );
        rows.push(row);
    }
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let md = table(&job, cores, &rows);
    print!("{md}");
    if let Some(path) = &args.output {
        output::write_file(path, &md)?;
    }
    Ok(())
}

/// The worker counts and the job the arguments ask for, checked.
fn plan(args: &IslandsArgs) -> Result<(Vec<usize>, Job), CliError> {
    let mut job = Job {
        points: args.points,
        islands: args.islands,
        generations: args.generations,
        population: args.population,
        objective: args.objective.clone(),
        checkpoint_interval: args.checkpoint_interval,
    };
    let workers = if args.quick {
        job.points = QUICK.points;
        job.generations = QUICK.generations;
        job.population = Some(args.population.unwrap_or(QUICK.population));
        QUICK.workers.to_vec()
    } else {
        args.workers.clone().unwrap_or_else(|| WORKERS.to_vec())
    };
    if workers.is_empty() || workers.contains(&0) {
        return Err(CliError::check("bench islands: --workers: every count must be at least 1"));
    }
    if job.points < 3 {
        return Err(CliError::check(format!(
            "bench islands: -n: {} points cannot be triangulated (at least 3)",
            job.points
        )));
    }
    if job.islands == 0 || job.generations == 0 || job.checkpoint_interval == 0 {
        return Err(CliError::check(
            "bench islands: --islands, --generations and --checkpoint-interval must be at least 1",
        ));
    }
    Ok((workers, job))
}

/// The job on a fresh coordinator with `workers` workers: its time from
/// submission to result, and the coordinator's traffic.
fn cluster_run(
    exe: &Path,
    dir: &Path,
    pts: &Path,
    job: &Job,
    workers: usize,
    expected: &[u8],
    deadline: Duration,
) -> Result<Row, CliError> {
    let data = dir.join(format!("data-{workers}"));
    let metrics = free_port()?;
    let mut children = Children(Vec::new());
    let mut coordinator = trivolve(exe);
    coordinator
        .args(["coordinator", "--listen", "127.0.0.1:0", "--data-dir"])
        .arg(&data)
        .args(["--metrics", &format!("127.0.0.1:{metrics}")])
        .args(["--checkpoint-interval", &job.checkpoint_interval.to_string()])
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::null());
    let mut child = coordinator
        .spawn()
        .map_err(|e| CliError::input(format!("bench islands: cannot start the coordinator: {e}")))?;
    let url = first_line(&mut child)?;
    children.0.push(child);
    for i in 0..workers {
        let worker = trivolve(exe)
            .args(["worker", "--coordinator", &url, "--threads", "1", "--name", &format!("w{i}")])
            .current_dir(dir)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| CliError::input(format!("bench islands: cannot start a worker: {e}")))?;
        children.0.push(worker);
    }
    let best = dir.join(format!("cluster-{workers}.json"));
    let mut submit =
        vec!["submit".to_string(), pts.display().to_string(), "--coordinator".into(), url, "--wait".into()];
    submit.extend(job.flags());
    submit.extend(["-q".to_string(), "-o".to_string()]);
    let strs: Vec<&str> = submit.iter().map(String::as_str).collect();
    let seconds = run_child(exe, dir, &strs, Some(&best), Some(deadline))?;
    let got = std::fs::read(&best).map_err(|e| CliError::input(format!("bench islands: {}: {e}", best.display())))?;
    if got != expected {
        return Err(CliError::input(format!(
            "bench islands: the cluster's BEST.json on {workers} worker(s) differs from trivolve optimize's \
             (a reproducibility bug; both are in {})",
            dir.display()
        )));
    }
    let text = scrape(metrics)?;
    let traffic = Traffic {
        epochs: counter(&text, "trivolve_coordinator_job_epochs")?,
        sent: counter(&text, "trivolve_coordinator_sent")?,
        received: counter(&text, "trivolve_coordinator_received_bytes")?,
        checkpoints: counter(&text, "trivolve_coordinator_received_checkpoints")?,
    };
    Ok(Row { workers: Some(workers), seconds, traffic: Some(traffic) })
}

/// This binary, without the cluster's environment variables: the
/// benchmark's own coordinator is local and needs no token.
fn trivolve(exe: &Path) -> Command {
    let mut c = Command::new(exe);
    for var in ["TRIVOLVE_COORDINATOR", "TRIVOLVE_TOKEN", "TRIVOLVE_CLIENT_TOKENS", "TRIVOLVE_WORKER_TOKENS"] {
        c.env_remove(var);
    }
    c
}

/// Runs this binary with `args` (then `out`, if any) in `dir`, and returns
/// its wall time; a failure, or a run past `deadline`, is an error.
fn run_child(
    exe: &Path,
    dir: &Path,
    args: &[&str],
    out: Option<&Path>,
    deadline: Option<Duration>,
) -> Result<f64, CliError> {
    let mut cmd = trivolve(exe);
    cmd.args(args).current_dir(dir).stdout(Stdio::null()).stderr(Stdio::piped());
    if let Some(o) = out {
        cmd.arg(o);
    }
    let what = args.first().copied().unwrap_or("");
    let started = Instant::now();
    let mut child = cmd.spawn().map_err(|e| CliError::input(format!("bench islands: cannot run {what}: {e}")))?;
    // Read stderr on a thread so a chatty child never blocks on a full pipe.
    let stderr = child.stderr.take();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        if let Some(mut e) = stderr {
            let _ = e.read_to_string(&mut s);
        }
        s
    });
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if deadline.is_some_and(|d| started.elapsed() > d) => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(CliError::input(format!(
                    "bench islands: `{what}` did not finish within {:.0} s",
                    deadline.map_or(0.0, |d| d.as_secs_f64())
                )));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(20)),
            Err(e) => return Err(CliError::input(format!("bench islands: waiting for {what}: {e}"))),
        }
    };
    let seconds = started.elapsed().as_secs_f64();
    let stderr = reader.join().unwrap_or_default();
    if !status.success() {
        return Err(CliError::input(format!("bench islands: `{what}` failed ({status}): {}", stderr.trim())));
    }
    Ok(seconds)
}

/// The coordinator's first line of output: the URL it serves on.
fn first_line(child: &mut Child) -> Result<String, CliError> {
    let stdout = child.stdout.take().ok_or_else(|| CliError::input("bench islands: the coordinator has no output"))?;
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = BufReader::new(stdout).read_line(&mut line);
        let _ = tx.send(line);
    });
    let line = rx
        .recv_timeout(Duration::from_secs(60))
        .map_err(|_| CliError::input("bench islands: the coordinator printed no URL within 60 s"))?;
    let url = line.trim().to_string();
    if !url.starts_with("http") {
        return Err(CliError::input(format!("bench islands: the coordinator printed {url:?}, not its URL")));
    }
    Ok(url)
}

/// A port that was free a moment ago, for the coordinator's metrics.
fn free_port() -> Result<u16, CliError> {
    let l =
        TcpListener::bind("127.0.0.1:0").map_err(|e| CliError::input(format!("bench islands: a free port: {e}")))?;
    l.local_addr().map(|a| a.port()).map_err(|e| CliError::input(format!("bench islands: a free port: {e}")))
}

/// GET /metrics of the coordinator's metrics server.
fn scrape(port: u16) -> Result<String, CliError> {
    let fail = |e: std::io::Error| CliError::input(format!("bench islands: the coordinator's metrics: {e}"));
    let mut s = TcpStream::connect(("127.0.0.1", port)).map_err(fail)?;
    s.set_read_timeout(Some(Duration::from_secs(30))).map_err(fail)?;
    s.write_all(b"GET /metrics HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n").map_err(fail)?;
    let mut body = String::new();
    s.read_to_string(&mut body).map_err(fail)?;
    Ok(body)
}

/// The value of the counter whose name starts with `name` (the exposition
/// adds its unit and `_total`).
fn counter(text: &str, name: &str) -> Result<f64, CliError> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .find_map(|l| {
            let (metric, value) = l.rsplit_once(' ')?;
            let rest = metric.strip_prefix(name)?;
            (rest.is_empty() || rest.starts_with('_')).then(|| value.trim().parse::<f64>().ok())?
        })
        .ok_or_else(|| CliError::input(format!("bench islands: the coordinator's metrics have no {name}")))
}

/// The Markdown table of `rows` (the first is the local reference).
fn table(job: &Job, cores: usize, rows: &[Row]) -> String {
    let mut md = String::new();
    let most = rows.iter().filter_map(|r| r.workers).max().unwrap_or(1);
    let _ = writeln!(md, "# One job of {} islands on 1 to {most} workers\n", job.islands);
    let population = job.population.map_or("the preset's".to_string(), |m| m.to_string());
    let _ = writeln!(
        md,
        "Objective `{}`, {} uniform points (seed 1), {} islands of {population} members, {} generations, \
         `--preset default`, seed 1, a checkpoint every {} epochs. Workers are processes on this machine \
         ({cores} cores), `--threads 1` each; times run from `submit --wait` to its result (LoadJob and the seeded \
         members included). Every cluster result was byte-identical to the local run's. Island-generations per \
         second = islands x generations / time. Bytes are the encoded messages the coordinator sent and received.\n",
        job.objective, job.points, job.islands, job.generations, job.checkpoint_interval,
    );
    let _ = writeln!(
        md,
        "| run | s | / local | island-generations per s | speed-up over 1 worker | job epochs | \
         bytes sent per epoch | bytes received per epoch | of which checkpoints | bytes per epoch |"
    );
    let _ = writeln!(md, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let local = rows.first().map_or(1.0, |r| r.seconds);
    let one = rows.iter().find(|r| r.workers.is_some()).map_or(1.0, |r| r.seconds);
    let island_generations = (job.islands as u64 * job.generations) as f64;
    for r in rows {
        let name = r.workers.map_or("local, 1 thread".to_string(), |w| format!("{w} worker(s)"));
        let speed_up = r.workers.map_or("-".to_string(), |_| format!("{:.2}", one / r.seconds));
        let traffic = r.traffic.map_or_else(
            || "- | - | - | - | -".to_string(),
            |t| {
                let e = t.epochs.max(1.0);
                format!(
                    "{:.0} | {:.0} | {:.0} | {:.0} | {:.0}",
                    t.epochs,
                    t.sent / e,
                    t.received / e,
                    t.checkpoints / e,
                    t.bytes_per_epoch()
                )
            },
        );
        let _ = writeln!(
            md,
            "| {name} | {:.2} | {:.2} | {:.1} | {speed_up} | {traffic} |",
            r.seconds,
            r.seconds / local,
            island_generations / r.seconds,
        );
    }
    md
}

/// A scratch directory under the system's temporary directory, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new() -> Result<Scratch, CliError> {
        let p = std::env::temp_dir().join(format!("trivolve-bench-islands-{}", std::process::id()));
        std::fs::create_dir_all(&p).map_err(|e| CliError::input(format!("bench islands: {}: {e}", p.display())))?;
        Ok(Scratch(p))
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Child processes killed when dropped (the coordinator and its workers).
struct Children(Vec<Child>);

impl Drop for Children {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args() -> IslandsArgs {
        IslandsArgs {
            quick: false,
            workers: None,
            points: 2000,
            islands: 8,
            generations: 40,
            population: None,
            objective: "mw".into(),
            checkpoint_interval: 5,
            output: None,
        }
    }

    #[test]
    fn the_plan_takes_the_defaults_quick_or_the_flags_and_refuses_zero() {
        let (w, job) = plan(&args()).unwrap();
        assert_eq!(w, vec![1, 2, 4]);
        assert_eq!((job.points, job.islands, job.generations, job.population), (2000, 8, 40, None));
        let (w, job) = plan(&IslandsArgs { quick: true, ..args() }).unwrap();
        assert_eq!(w, vec![1, 2]);
        assert_eq!((job.points, job.generations, job.population), (200, 6, Some(8)));
        let e = plan(&IslandsArgs { workers: Some(vec![1, 0]), ..args() }).unwrap_err();
        assert!(e.to_string().contains("at least 1"), "{e}");
        assert!(plan(&IslandsArgs { points: 2, ..args() }).is_err());
        assert!(plan(&IslandsArgs { generations: 0, ..args() }).is_err());
        assert!(plan(&IslandsArgs { checkpoint_interval: 0, ..args() }).is_err());
        assert!(job.flags().windows(2).any(|w| w == ["--population", "8"]));
    }

    #[test]
    fn counters_are_read_by_name_prefix_with_their_unit_and_total() {
        let text = "# HELP trivolve_coordinator_sent Encoded bytes.\n\
                    # TYPE trivolve_coordinator_sent counter\n\
                    trivolve_coordinator_sent_bytes_total 1234\n\
                    trivolve_coordinator_received_bytes_total 80\n\
                    trivolve_coordinator_received_checkpoints_bytes_total 40\n\
                    trivolve_coordinator_sentinel_total 9\n\
                    trivolve_coordinator_job_epochs_total 4\n";
        assert_eq!(counter(text, "trivolve_coordinator_sent").unwrap(), 1234.0);
        assert_eq!(counter(text, "trivolve_coordinator_job_epochs").unwrap(), 4.0);
        assert_eq!(counter(text, "trivolve_coordinator_received_bytes").unwrap(), 80.0);
        assert_eq!(counter(text, "trivolve_coordinator_received_checkpoints").unwrap(), 40.0);
        assert!(counter(text, "trivolve_coordinator_lost").is_err());
    }

    #[test]
    fn the_table_divides_by_the_local_run_and_the_first_cluster_run() {
        let job = plan(&args()).unwrap().1;
        let t = Traffic { epochs: 4.0, sent: 4000.0, received: 8000.0, checkpoints: 2000.0 };
        let rows = [
            Row { workers: None, seconds: 10.0, traffic: None },
            Row { workers: Some(1), seconds: 12.0, traffic: Some(t) },
            Row { workers: Some(2), seconds: 6.0, traffic: Some(t) },
        ];
        let md = table(&job, 2, &rows);
        assert!(md.starts_with("# One job of 8 islands on 1 to 2 workers"), "{md}");
        // 8 x 40 island-generations in 6 s; twice as fast as 1 worker; 3,000 bytes per epoch.
        assert!(md.contains("| 2 worker(s) | 6.00 | 0.60 | 53.3 | 2.00 | 4 | 1000 | 2000 | 500 | 3000 |"), "{md}");
        assert!(md.contains("| local, 1 thread | 10.00 | 1.00 | 32.0 | - | - | - | - | - | - |"), "{md}");
    }
}
