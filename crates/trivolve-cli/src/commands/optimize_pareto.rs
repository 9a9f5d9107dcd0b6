//! `trivolve optimize --pareto CRITERIA`: a Pareto front instead of one best
//! (the run itself is `trivolve_run::ParetoPlan`). This module only checks
//! the flags, reads the points, shows progress, and writes FRONT.json, the
//! members' pictures, the front plot, the hypervolume plot, the report and
//! the terminal table.

use std::path::Path;
use std::time::{Duration, Instant};

use trivolve_criteria::Direction;
use trivolve_evolve::{StopFlag, StopReason};
use trivolve_run::{
    front_json, pareto_report, parse_selection, single_criterion_optima, ParetoOutcome, ParetoPlan, TimeLimit,
};

use super::optimize::Args;
use crate::args::ColorBy;
use crate::output::{FileKind, OutputPlan};
use crate::progress::{Display, RunProgress};
use crate::{input, output, plot, run_control, CliError};

/// The flags of `trivolve optimize` a front has no use for, refused by name.
fn refuse_flags(args: &Args) -> Result<(), CliError> {
    let refused = [
        ("--svg", args.svg.is_some(), "one picture per member: --svg-dir"),
        ("--checkpoint", args.checkpoint.is_some(), "a front is not checkpointed"),
        ("--resume", args.resume.is_some(), "a front is not checkpointed"),
        ("--init", args.init.is_some(), "a warm start is one mesh"),
    ];
    for (flag, given, why) in refused {
        if given {
            return Err(CliError::input(format!("{flag}: not with --pareto ({why})")));
        }
    }
    if let Some(path) = &args.output {
        if path.extension().is_none_or(|e| !e.eq_ignore_ascii_case("json")) {
            return Err(CliError::input(format!(
                "{}: -o with --pareto writes FRONT.json (expected a .json name)",
                path.display()
            )));
        }
    }
    Ok(())
}

pub fn run(args: Args, criteria: &str) -> Result<(), CliError> {
    refuse_flags(&args)?;
    OutputPlan::new()
        .file("-o", args.output.as_deref(), FileKind::Json)
        .file("--plot", args.plot.as_deref(), FileKind::Svg)
        .file("--front-plot", args.front_plot.as_deref(), FileKind::Svg)
        .file("--report", args.report.as_deref(), FileKind::Json)
        .check()?;
    let started = Instant::now();
    // Bad options are refused before the points are read (the point count
    // only decides the initial members' kind).
    let selection = args.pareto_selection.as_deref().map(parse_selection).transpose()?.unwrap_or_default();
    let early = ParetoPlan::new(&args.run, criteria, 0)?;
    // The limit bounds the whole run, reading the points included.
    let stop = StopFlag::new();
    let _time_limit = early.time_limit.map(|limit| TimeLimit::arm(&stop, limit));
    let (input, plan) = read_input_and_plan(&args.points, args.strict, args.quiet, &args.run, criteria)?;
    let plan = plan.with_selection(selection);
    let interrupts = run_control::Interrupts::install(&stop)?;
    let display = Display::choose(args.quiet, args.log_format == super::cluster::LogFormat::Json);
    let progress = RunProgress::start(display, plan.spec.generations, plan.time_limit, started);
    // The progress line shows generations only: a front has no one best cost.
    let outcome = plan.execute(input.region(), args.threads, &stop, |p| progress.epoch(p.generation, f64::INFINITY));
    progress.finish();
    let outcome = outcome?;
    let elapsed = started.elapsed();
    write_outputs(&args, &plan, &outcome, &input, elapsed)?;
    if !args.quiet {
        eprint!("{}", summary(&plan, &outcome, elapsed));
    }
    match interrupts.error() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// What a front triangulates, as `optimize --pareto` and `submit --pareto`
/// read and check it: the points (with the heights of an `x y z` file) and a
/// domain (a .poly, GeoJSON polygons), whose segments every member keeps;
/// and the plan for them. A criterion the points cannot measure (`abn`
/// without heights) is refused naming the file, as `optimize` refuses it.
pub(crate) fn read_input_and_plan(
    points: &Path,
    strict: bool,
    quiet: bool,
    run: &trivolve_run::RunOptions,
    criteria: &str,
) -> Result<(input::RunInput, ParetoPlan), CliError> {
    let input = input::read_run_input(points, strict, quiet)?;
    let plan = ParetoPlan::new(run, criteria, input.points.len())?;
    trivolve_evolve::pareto::check_measurable(&plan.terms, &input.points)
        .map_err(|e| CliError::input(format!("{}: {e}", points.display())))?;
    Ok((input, plan))
}

fn write_outputs(
    args: &Args,
    plan: &ParetoPlan,
    outcome: &ParetoOutcome,
    input: &input::RunInput,
    elapsed: Duration,
) -> Result<(), CliError> {
    let points = &input.points;
    let interrupted = outcome.result.stop == StopReason::Interrupted;
    let mark = |title: String| if interrupted { format!("{title} (interrupted)") } else { title };
    let names = outcome.criteria.names();
    if let Some(path) = &args.output {
        output::write_file(path, &front_json(input.region(), outcome))?;
    }
    if let Some(dir) = &args.svg_dir {
        let members = outcome.result.front.iter().map(|m| (m.raw.as_slice(), &m.tri));
        write_members(dir, members, outcome.knee, &names, args.color_by)?;
    }
    if let Some(path) = &args.front_plot {
        let axes: Vec<String> =
            outcome.criteria.terms().iter().map(|t| format!("{t} ({})", t.criterion.direction().name())).collect();
        let mut marks: Vec<(String, Vec<f64>)> =
            outcome.references.iter().map(|(n, m)| (n.clone(), m.raw.clone())).collect();
        // The exact single-criterion methods triangulate the convex hull, not a domain.
        if input.domain.is_none() {
            for (i, method, m) in single_criterion_optima(points, &outcome.criteria) {
                marks.push((format!("optimum of {} ({method}, certified)", names[i]), m.raw));
            }
        }
        let front: Vec<Vec<f64>> = outcome.result.front.iter().map(|m| m.raw.clone()).collect();
        let title = mark(format!("Pareto front: {}", names.join(", ")));
        let input = plot::FrontPlot { title: &title, names: &axes, front: &front, knee: outcome.knee, marks: &marks };
        output::write_file(path, &plot::front_svg(&input))?;
    }
    if let Some(path) = &args.plot {
        let title = mark(format!("hypervolume of the front: {}", names.join(", ")));
        output::write_file(path, &plot::hypervolume_svg(&outcome.hypervolume_history, &title))?;
    }
    if let Some(path) = &args.report {
        let mut report = pareto_report(plan, outcome);
        if let Some(map) = report.as_object_mut() {
            map.insert("points".into(), serde_json::json!(args.points.display().to_string()));
            map.insert("elapsed_seconds".into(), serde_json::json!(elapsed.as_secs_f64()));
        }
        output::write_file(path, &(serde_json::to_string_pretty(&report).unwrap_or_default() + "\n"))?;
    }
    Ok(())
}

/// `--svg-dir DIR`: `member-000.svg`, ... in front order, titled by their
/// raw values (the knee marked); `trivolve result --svg-dir` draws a
/// cluster job's front with it too.
pub fn write_members<'a>(
    dir: &Path,
    members: impl IntoIterator<Item = (&'a [f64], &'a trivolve_geom::Triangulation)>,
    knee: Option<usize>,
    names: &[String],
    color_by: ColorBy,
) -> Result<(), CliError> {
    for (i, (raw, tri)) in members.into_iter().enumerate() {
        let values: Vec<String> = names.iter().zip(raw).map(|(n, v)| format!("{n} {v:.6}")).collect();
        let knee = if knee == Some(i) { "  (knee)" } else { "" };
        let options = trivolve_geom::svg::SvgOptions {
            title: Some(format!("member {i}: {}{knee}", values.join(", "))),
            ..Default::default()
        };
        let fill = color_by.fill(tri);
        let svg = fill.apply(options);
        output::write_file(&dir.join(format!("member-{i:03}.svg")), &trivolve_geom::svg::render(tri, &svg))?;
    }
    Ok(())
}

/// The front as a table, the knee marked, with the references and the hypervolume.
fn summary(plan: &ParetoPlan, outcome: &ParetoOutcome, elapsed: Duration) -> String {
    let names = outcome.criteria.names();
    let r = &outcome.result;
    let mut s = format!(
        "Pareto front of {}: {} members, hypervolume {:.6} (normalized by Delaunay, reference point {})\n",
        names.join(", "),
        r.front.len(),
        outcome.hypervolume,
        outcome.reference_point.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(", ")
    );
    let dirs: Vec<&str> = outcome.criteria.terms().iter().map(|t| t.criterion.direction().name()).collect();
    s.push_str(&format!("{:<10}", "member"));
    for (n, d) in names.iter().zip(&dirs) {
        s.push_str(&format!(" {:>18}", format!("{n} ({d})")));
    }
    s.push('\n');
    let row = |s: &mut String, label: &str, raw: &[f64]| {
        s.push_str(&format!("{label:<10}"));
        for v in raw {
            s.push_str(&format!(" {v:>18.6}"));
        }
        s.push('\n');
    };
    for (i, m) in r.front.iter().enumerate() {
        let label = if outcome.knee == Some(i) { format!("{i:>3} knee") } else { format!("{i:>3}") };
        row(&mut s, &label, &m.raw);
    }
    for (name, m) in &outcome.references {
        row(&mut s, name, &m.raw);
    }
    let best: Vec<String> = dirs
        .iter()
        .enumerate()
        .map(|(c, d)| {
            let vals = r.front.iter().map(|m| m.raw[c]);
            let v = if *d == Direction::Min.name() {
                vals.fold(f64::INFINITY, f64::min)
            } else {
                vals.fold(f64::NEG_INFINITY, f64::max)
            };
            format!("{} {v:.6}", names[c])
        })
        .collect();
    s.push_str(&format!(
        "extremes: {}; knee: the member farthest below the line (plane) through the extremes in normalized space\n",
        best.join(", ")
    ));
    s.push_str(&format!(
        "{} on {}, stopped by {}, {:.3} s\n",
        output::count(r.generations, "generation"),
        output::count(plan.spec.archipelago.islands as u64, "island"),
        r.stop.name(),
        elapsed.as_secs_f64()
    ));
    s
}
