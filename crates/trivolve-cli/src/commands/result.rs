//! `trivolve result`: a job's best triangulation, final once the job has
//! succeeded and the best so far before. `-o BEST.json` and `--svg` write it
//! with the same code as `trivolve optimize -o` / `--svg`. A Pareto job's
//! result is its front, once it has succeeded: `-o FRONT.json` writes the
//! bytes `trivolve optimize --pareto -o FRONT.json` writes.

use std::path::{Path, PathBuf};

use super::cluster::{
    check_front_output, result_summary, run_spec, status_error, write_best, write_curves, write_front, ClientArgs,
};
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
    /// The convergence plot (SVG) of every island, as `trivolve optimize --plot`.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// The run report (JSON) with every island's per-generation statistics.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// A Pareto job's front: a picture per member, DIR/member-000.svg, ... in
    /// front order, as `trivolve optimize --pareto --svg-dir` draws them.
    #[arg(long, value_name = "DIR")]
    pub svg_dir: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    output::OutputPlan::new()
        .file("-o", args.output.as_deref(), output::FileKind::Mesh)
        .file("--svg", args.svg.as_deref(), output::FileKind::Svg)
        .check()?;
    let mut client = args.client.connect()?;
    let curves = args.plot.is_some() || args.report.is_some();
    let result = client.result_with(&args.job, curves).map_err(status_error)?;
    if result.front.is_some() {
        check_front_output(args.output.as_deref())?;
        let refused =
            [("--svg", args.svg.is_some()), ("--plot", args.plot.is_some()), ("--report", args.report.is_some())];
        if let Some((flag, _)) = refused.iter().find(|(_, given)| *given) {
            return Err(CliError::input(format!(
                "{flag}: not for a Pareto job's result (-o FRONT.json writes its front; \
                 trivolve optimize --pareto draws pictures and plots locally)"
            )));
        }
        write_front(&result, args.output.as_deref())?;
        if let Some(dir) = &args.svg_dir {
            let job = client.job(&args.job).map_err(status_error)?;
            write_front_members(&result, &job, dir)?;
        }
        return output::write_or_stdout(None, &result_summary(&result));
    }
    if args.svg_dir.is_some() {
        return Err(CliError::input(format!(
            "--svg-dir: {} is not a Pareto job (--svg draws its best mesh)",
            result.job_id
        )));
    }
    let job = client.job(&args.job).map_err(status_error)?;
    let spec = run_spec(&job)?;
    write_best(&result, &spec, args.output.as_deref(), args.svg.as_deref())?;
    write_curves(&result, &job, &spec, args.plot.as_deref(), args.report.as_deref())?;
    output::write_or_stdout(None, &result_summary(&result))
}

/// `--svg-dir` of a Pareto job's front: its members drawn as `optimize
/// --pareto --svg-dir` draws them, the knee found from the values
/// normalized as the run normalized them (the job's criteria on its region).
fn write_front_members(
    result: &trivolve_cluster::JobResult,
    job: &trivolve_cluster::JobView,
    dir: &Path,
) -> Result<(), CliError> {
    let Some(front) = &result.front else { return Ok(()) };
    let terms = job
        .spec
        .as_ref()
        .and_then(|s| s.pareto.as_ref())
        .map(|p| p.terms.clone())
        .ok_or_else(|| CliError::check(format!("{}: the coordinator sent no Pareto criteria", job.id)))?;
    // Normalized by the region's Delaunay triangulation (a domain's constrained one), as the run was.
    let criteria = trivolve_evolve::pareto::Criteria::new(terms, &result.region.region().delaunay())
        .map_err(|e| CliError::check(format!("{}: the job's criteria: {e}", job.id)))?;
    let oriented: Vec<Vec<f64>> = front.members.iter().map(|m| criteria.oriented(&m.values)).collect();
    let members = front.members.iter().map(|m| (m.values.as_slice(), &m.mesh));
    super::optimize_pareto::write_members(
        dir,
        members,
        trivolve_run::knee(&oriented),
        &front.criteria,
        Default::default(),
    )
}
