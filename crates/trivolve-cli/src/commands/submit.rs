//! `trivolve submit`: sends a point file and every option of `trivolve
//! optimize` to a coordinator as a job. The job id is the last line of
//! stdout; with `--wait` the command then follows the job like `trivolve
//! watch` and fetches its result like `trivolve result`. With `--pareto` the
//! job is a Pareto front, resolved and refused exactly as `trivolve optimize
//! --pareto` resolves its options (`trivolve_run::ParetoPlan`).

use std::io::Write;
use std::path::PathBuf;

use trivolve_cluster::{Client, JobSpec, NewJob, ParetoCriteria};
use trivolve_run::{parse_selection, ParetoPlan, RunOptions};

use super::cluster::{
    check_front_output, result_summary, run_spec, status_error, write_best, write_curves, write_front, ClientArgs,
};
use super::optimize::read_input_and_plan;
use super::watch::follow;
use crate::{output, CliError};

#[derive(Debug, clap::Args)]
#[command(
    after_help = "The run options are trivolve optimize's; the objective grammar and examples: trivolve optimize --help"
)]
pub struct Args {
    /// Point file: text "x y" (or "x y z") lines, Triangle .node or .poly, or GeoJSON; a
    /// domain (segments, holes), heights and check points go with the job, as `trivolve
    /// optimize` reads them.
    pub points: PathBuf,
    #[command(flatten)]
    pub run: RunOptions,
    /// Check points of a terrain, "x y z" per line, for the interpolation-error criteria
    /// (ipe, maxipe), as `trivolve optimize --check-points` (not with --pareto).
    #[arg(long, value_name = "FILE", conflicts_with = "pareto")]
    pub check_points: Option<PathBuf>,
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
    /// With --wait: the best mesh (format by extension: .json, .off, .ele, .geojson, .svg);
    /// with --pareto, FRONT.json.
    #[arg(short = 'o', long, requires = "wait")]
    pub output: Option<PathBuf>,
    /// A Pareto front of 2 to 4 criteria instead of one best, as `trivolve
    /// optimize --pareto` (e.g. "mw,mamis"); the same options, the same front.
    #[arg(long, value_name = "CRITERIA")]
    pub pareto: Option<String>,
    /// With --pareto: how survival truncates a front, crowding (NSGA-II, the
    /// default) or hypervolume (SMS-EMOA's contributions).
    #[arg(long, value_name = "SELECTION", requires = "pareto")]
    pub pareto_selection: Option<String>,
    /// With --wait: the best mesh as SVG.
    #[arg(long, requires = "wait")]
    pub svg: Option<PathBuf>,
    /// With --wait: the convergence plot (SVG), as `trivolve optimize --plot`.
    #[arg(long, requires = "wait")]
    pub plot: Option<PathBuf>,
    /// With --wait: the run report (JSON), as `trivolve result --report`.
    #[arg(long, requires = "wait")]
    pub report: Option<PathBuf>,
    /// No progress bar and no summary.
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// Not for submit: a job runs on the threads of the workers it is given
    /// (`trivolve worker --threads`); refused with that explanation.
    #[arg(long, hide_short_help = true, value_name = "N")]
    pub threads: Option<usize>,
}

pub fn run(args: Args) -> Result<(), CliError> {
    if args.pareto.is_some() {
        check_front_output(args.output.as_deref())?;
    }
    output::OutputPlan::new()
        .file("-o", args.output.as_deref(), output::FileKind::Mesh)
        .file("--svg", args.svg.as_deref(), output::FileKind::Svg)
        .check()?;
    if args.threads.is_some() {
        return Err(CliError::input(
            "--threads: not a job option; a job runs on its workers' threads (trivolve worker --threads N), \
             and the result is the same for any number",
        ));
    }
    if let Some(criteria) = args.pareto.clone() {
        return submit_pareto(args, &criteria);
    }
    // Bad flags are refused before the points are read.
    let spec = args.run.resolve()?;
    // `--initial` is checked before the points are read; the list sent is
    // `trivolve optimize`'s for this many points, and the coordinator builds
    // its greedy and MWT members once for the job.
    args.run.initial(&spec.objective)?;
    // The points, domain, heights and check points as `trivolve optimize` reads and checks them.
    let (input, plan) =
        read_input_and_plan(&args.points, args.check_points.as_deref(), args.strict, args.quiet, &args.run)?;
    let points = &input.points;
    if let (Some(scaling), false) = (args.run.scaling_for(points.len())?, args.quiet) {
        eprintln!("{scaling}");
    }
    let spec = JobSpec { run: plan.spec, initial: plan.initial, pareto: None };
    let (mut client, id) = send(&args, points, input.domain_spec.as_ref(), &spec)?;
    if args.wait {
        let job = follow(&mut client, &id, args.quiet)?;
        let result = client.result_with(&id, args.plot.is_some() || args.report.is_some()).map_err(status_error)?;
        let spec = run_spec(&job)?;
        write_best(&result, &spec, args.output.as_deref(), args.svg.as_deref())?;
        write_curves(&result, &job, &spec, args.plot.as_deref(), args.report.as_deref())?;
        if !args.quiet {
            eprint!("{}", result_summary(&result));
        }
        print_id(&id)?;
        return super::watch::outcome(&job);
    }
    print_id(&id)
}

/// Submits the job (named after its point file unless `--name` says); with
/// `--wait`, Ctrl-C from now on stops only the watching. The client and the job id.
fn send(
    args: &Args,
    points: &trivolve_geom::PointSet,
    domain: Option<&trivolve_geom::DomainSpec>,
    spec: &JobSpec,
) -> Result<(Client, String), CliError> {
    let name = if args.name.is_empty() { args.points.display().to_string() } else { args.name.clone() };
    let new_job = NewJob { points, domain, spec, merge_duplicates: false, name: &name };
    let mut client = args.client.connect()?;
    let id = client.submit(&new_job).map_err(status_error)?;
    if args.wait {
        say_on_ctrl_c_the_job_keeps_running(id.clone());
    }
    Ok((client, id))
}

/// `submit --pareto`: the options resolved and refused by `ParetoPlan` (as
/// `trivolve optimize --pareto`), the job's seeded members its list.
fn submit_pareto(args: Args, criteria: &str) -> Result<(), CliError> {
    let refused = [("--svg", args.svg.is_some()), ("--plot", args.plot.is_some()), ("--report", args.report.is_some())];
    if let Some((flag, _)) = refused.iter().find(|(_, given)| *given) {
        return Err(CliError::input(format!(
            "{flag}: not with --pareto (-o FRONT.json writes the front; trivolve optimize --pareto draws its \
             pictures and plots locally)"
        )));
    }
    let selection = args.pareto_selection.as_deref().map(parse_selection).transpose()?.unwrap_or_default();
    // Bad flags are refused before the points are read.
    ParetoPlan::new(&args.run, criteria, 0)?;
    // The points, a domain and heights as `trivolve optimize --pareto` reads and checks them.
    let (input, plan) =
        super::optimize_pareto::read_input_and_plan(&args.points, args.strict, args.quiet, &args.run, criteria)?;
    let points = &input.points;
    let plan = plan.with_selection(selection);
    let run = args.run.resolve_for(points.len())?;
    let spec = JobSpec {
        run,
        initial: plan.seed_list(input.region()),
        pareto: Some(ParetoCriteria { terms: plan.terms.clone(), selection }),
    };
    let (mut client, id) = send(&args, points, input.domain_spec.as_ref(), &spec)?;
    if args.wait {
        let job = follow(&mut client, &id, args.quiet)?;
        if job.state == trivolve_cluster::JobState::Succeeded {
            let result = client.result(&id).map_err(status_error)?;
            write_front(&result, args.output.as_deref())?;
            if !args.quiet {
                eprint!("{}", result_summary(&result));
            }
        }
        print_id(&id)?;
        return super::watch::outcome(&job);
    }
    print_id(&id)
}

/// With `--wait`, Ctrl-C stops only the watching: say so, and print the id
/// (exit 130, as an interrupted command).
fn say_on_ctrl_c_the_job_keeps_running(id: String) {
    std::thread::spawn(move || {
        let Ok(rt) = tokio::runtime::Builder::new_current_thread().enable_io().build() else { return };
        if rt.block_on(tokio::signal::ctrl_c()).is_ok() {
            eprintln!(
                "\ntrivolve: stopped watching; {id} keeps running on the coordinator \
                 (trivolve watch {id} to follow it again, trivolve cancel {id} to stop it)"
            );
            let _ = print_id(&id);
            std::process::exit(130);
        }
    });
}

fn print_id(id: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    writeln!(out, "{id}").and_then(|()| out.flush()).map_err(|e| CliError::check(format!("stdout: {e}")))
}
