//! `trivolve delete`: removes a finished (succeeded, failed, cancelled) job
//! and all its data from the coordinator; a queued or running job is refused
//! (cancel it first).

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
    let deleted = client.delete(&args.job).map_err(status_error)?;
    output::write_or_stdout(None, &format!("{deleted} deleted\n"))
}
