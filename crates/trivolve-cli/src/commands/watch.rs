//! `trivolve watch`: follows a job's progress (epoch, best cost, islands
//! running, workers) until it ends; exits 0 if it succeeded, 1 otherwise.

use std::thread::sleep;
use std::time::Duration;

use trivolve_cluster::job::EventKind;
use trivolve_cluster::{Client, JobState, JobView};

use super::cluster::{status_error, stop_name, ClientArgs};
use crate::CliError;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The job id (as `trivolve submit` printed it).
    pub job: String,
    #[command(flatten)]
    pub client: ClientArgs,
    /// No progress bar; only the final line.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let mut client = args.client.connect()?;
    let job = follow(&mut client, &args.job, args.quiet)?;
    outcome(&job)
}

/// Exit 0 for a job that succeeded, 1 for one that failed or was cancelled.
pub fn outcome(job: &JobView) -> Result<(), CliError> {
    match job.state {
        JobState::Succeeded => Ok(()),
        _ if job.error.is_empty() => Err(CliError::check(format!("{} {}", job.id, job.state))),
        _ => Err(CliError::check(format!("{} {}: {}", job.id, job.state, job.error))),
    }
}

/// Seconds a broken stream is retried for (once a second).
const RETRIES: u32 = 120;

fn transient(code: trivolve_cluster::Code) -> bool {
    use trivolve_cluster::Code;
    matches!(code, Code::Unavailable | Code::Unknown | Code::Cancelled | Code::DeadlineExceeded | Code::Aborted)
}

/// Shows the job's progress until it ends; returns its final state. A
/// dropped stream (a restarting coordinator) is resumed where it stopped.
pub fn follow(client: &mut Client, job_id: &str, quiet: bool) -> Result<JobView, CliError> {
    let job = client.job(job_id).map_err(status_error)?;
    let bar = crate::progress::bar(job.total_generations, quiet);
    bar.set_position(job.generation);
    let mut last = 0;
    let mut retries = 0;
    let job = loop {
        let before = last;
        let watched = client.watch(job_id, last, |ev| {
            last = ev.sequence;
            if let Some(EventKind::Progress(p)) = &ev.kind {
                bar.set_position(p.generation);
                // A Pareto job has a front, not one best: its size and hypervolume.
                let quality = match p.hypervolume {
                    Some(hv) => format!("front {}  hypervolume {hv:.6}", p.front_size),
                    None => format!("best {:.6}", p.best_cost),
                };
                bar.set_message(format!(
                    "epoch {}  {quality}  islands {}  workers {}",
                    p.epoch, p.islands_running, p.workers
                ));
            }
            true
        });
        match watched {
            Ok(_) => {
                let j = client.job(job_id).map_err(status_error)?;
                if j.state.is_terminal() {
                    break j;
                }
                // The stream ended before the job did (a coordinator stopping).
                retries += 1;
                if retries >= RETRIES {
                    return Err(CliError::check(format!("{job_id}: the coordinator keeps closing the stream")));
                }
                sleep(Duration::from_secs(1));
            }
            // The stream broke (a coordinator restarting): wait, and go on where it stopped.
            Err(e) if e.code().is_some_and(transient) && retries < RETRIES => {
                // Only failures in a row count: a stream that delivered events made progress.
                retries = if last > before { 1 } else { retries + 1 };
                sleep(Duration::from_secs(1));
                if let Ok(j) = client.job(job_id) {
                    if j.state.is_terminal() {
                        break j;
                    }
                }
            }
            Err(e) => return Err(status_error(e)),
        }
    };
    bar.finish_and_clear();
    if !quiet {
        let best = job.best_cost.map_or_else(|| "-".to_string(), |c| format!("{c:.6}"));
        eprintln!(
            "{} {}: {} of {}, best {best}, stopped by {}",
            job.id,
            job.state,
            job.generation,
            crate::output::count(job.total_generations, "generation"),
            stop_name(job.stop)
        );
    }
    Ok(job)
}
