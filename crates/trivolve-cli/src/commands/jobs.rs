//! `trivolve jobs`: the coordinator's jobs, newest first.

use clap::ValueEnum;
use trivolve_cluster::JobState;

use super::cluster::{status_error, stop_name, utc_time, ClientArgs};
use crate::{output, CliError};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum StateArg {
    Queued,
    Running,
    Succeeded,
    Failed,
    Cancelled,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub client: ClientArgs,
    /// Only jobs in this state.
    #[arg(long, value_enum)]
    pub state: Option<StateArg>,
    /// At most this many jobs.
    #[arg(long, default_value_t = 50)]
    pub limit: usize,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let state = args.state.map(|s| match s {
        StateArg::Queued => JobState::Queued,
        StateArg::Running => JobState::Running,
        StateArg::Succeeded => JobState::Succeeded,
        StateArg::Failed => JobState::Failed,
        StateArg::Cancelled => JobState::Cancelled,
    });
    let mut client = args.client.connect()?;
    let mut jobs = Vec::new();
    let mut token = String::new();
    while jobs.len() < args.limit {
        let page = client.list((args.limit - jobs.len()).min(1000) as u32, &token, state).map_err(status_error)?;
        jobs.extend(page.jobs);
        token = page.next_page_token;
        if token.is_empty() {
            break;
        }
    }
    let mut s = format!(
        "{:<12} {:<10} {:>7} {:>17} {:>16} {:>7} {:>8} {:<11} {:<19} {:<19} {:<19} {:<16} {}\n",
        "job",
        "state",
        "epoch",
        "generation",
        "best",
        "points",
        "workers",
        "stopped by",
        "submitted (UTC)",
        "started",
        "ended",
        "owner",
        "name"
    );
    for j in &jobs {
        s.push_str(&format!(
            "{:<12} {:<10} {:>7} {:>17} {:>16} {:>7} {:>8} {:<11} {:<19} {:<19} {:<19} {:<16} {}\n",
            j.id,
            j.state.name(),
            j.epoch,
            format!("{}/{}", j.generation, j.total_generations),
            j.best_cost.map_or_else(|| "-".to_string(), |c| format!("{c:.6}")),
            j.points,
            j.workers,
            stop_name(j.stop),
            utc_time(j.created_unix_ms),
            utc_time(j.started_unix_ms),
            utc_time(j.finished_unix_ms),
            // A token name (the coordinator's file restricts its characters); "-" without tokens.
            if j.owner.is_empty() { "-".to_string() } else { trivolve_cluster::text::printable(&j.owner, 64) },
            // Client-chosen: escaped, so it can forge no row and send no terminal codes.
            trivolve_cluster::text::printable(&j.name, 200)
        ));
    }
    output::write_or_stdout(None, &s)
}
