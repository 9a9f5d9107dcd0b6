//! `trivolve result`: a job's best triangulation, final once the job has
//! succeeded and the best so far before. `-o BEST.json` and `--svg` write it
//! with the same code as `trivolve optimize -o` / `--svg`.

use std::path::PathBuf;

use super::cluster::{result_summary, run_spec, status_error, write_best, ClientArgs};
use crate::{output, CliError};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The job id.
    pub job: String,
    #[command(flatten)]
    pub client: ClientArgs,
    /// The best mesh (format by extension: .json, .off, .ele, .geojson, .svg).
    #[arg(short = 'o', long)]
    pub output: Option<PathBuf>,
    /// The best mesh as SVG.
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    output::OutputPlan::new()
        .file("-o", args.output.as_deref(), output::FileKind::Mesh)
        .file("--svg", args.svg.as_deref(), output::FileKind::Svg)
        .check()?;
    let mut client = args.client.connect()?;
    let result = client.result(&args.job).map_err(status_error)?;
    let job = client.job(&args.job).map_err(status_error)?;
    write_best(&result, &run_spec(&job)?, args.output.as_deref(), args.svg.as_deref())?;
    output::write_or_stdout(None, &result_summary(&result))
}
