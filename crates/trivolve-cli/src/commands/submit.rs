//! `trivolve submit`: sends a point file and every option of `trivolve
//! optimize` to a coordinator as a job. The job id is the last line of
//! stdout; with `--wait` the command then follows the job like `trivolve
//! watch` and fetches its result like `trivolve result`.

use std::io::Write;
use std::path::PathBuf;

use trivolve_proto::v1;

use super::cluster::{result_summary, run_spec, status_error, write_best, ClientArgs};
use super::optimize::RunOptions;
use super::watch::follow;
use crate::{input, CliError};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Point file: text "x y" lines, Triangle .node, or GeoJSON.
    pub points: PathBuf,
    #[command(flatten)]
    pub run: RunOptions,
    #[command(flatten)]
    pub client: ClientArgs,
    /// Refuse duplicate points instead of merging them.
    #[arg(long)]
    pub strict: bool,
    /// A label for the job (shown by `trivolve jobs`).
    #[arg(long, default_value = "")]
    pub name: String,
    /// Follow the job until it ends, then fetch its result.
    #[arg(long)]
    pub wait: bool,
    /// With --wait: the best mesh (format by extension: .json, .off, .ele, .geojson, .svg).
    #[arg(short = 'o', long, requires = "wait")]
    pub output: Option<PathBuf>,
    /// With --wait: the best mesh as SVG.
    #[arg(long, requires = "wait")]
    pub svg: Option<PathBuf>,
    /// No progress bar and no summary.
    #[arg(long, short = 'q')]
    pub quiet: bool,
}

pub fn run(args: Args) -> Result<(), CliError> {
    // Bad flags are refused before the points are read.
    args.run.resolve()?;
    let points = input::read_point_set(&args.points, args.strict, args.quiet)?;
    let spec = args.run.resolve_for(points.len())?;
    let request = v1::SubmitJobRequest {
        points: Some(trivolve_proto::points_to_proto(points.points())),
        spec: Some(trivolve_proto::job_spec_from_run_spec(&spec)),
        merge_duplicates: false,
        name: if args.name.is_empty() { args.points.display().to_string() } else { args.name.clone() },
    };
    let mut client = args.client.connect()?;
    let id = client.submit(request).map_err(status_error)?.job_id;
    if args.wait {
        let job = follow(&mut client, &id, args.quiet)?;
        let result = client.result(&id).map_err(status_error)?;
        write_best(&result, &run_spec(&job)?, args.output.as_deref(), args.svg.as_deref())?;
        if !args.quiet {
            eprint!("{}", result_summary(&result));
        }
        print_id(&id)?;
        return super::watch::outcome(&job);
    }
    print_id(&id)
}

fn print_id(id: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{id}").and_then(|()| out.flush()).map_err(|e| CliError::check(format!("stdout: {e}")))
}
