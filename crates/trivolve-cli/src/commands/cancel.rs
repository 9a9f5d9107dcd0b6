//! `trivolve cancel`: stops a queued or running job (its islands stop and
//! the workers are freed); a finished job is left as it is.

use super::cluster::{status_error, ClientArgs};
use crate::{output, CliError};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The job id.
    pub job: String,
    #[command(flatten)]
    pub client: ClientArgs,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let mut client = args.client.connect()?;
    let job = client.cancel(&args.job).map_err(status_error)?;
    output::write_or_stdout(None, &format!("{} {}\n", job.id, job.state))
}
