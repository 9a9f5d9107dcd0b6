//! One module per command.
//!
//! To add a command `foo`: write `foo.rs` with `#[derive(clap::Args)] pub struct
//! Args` and `pub fn run(args: Args) -> Result<(), CliError>`, then add
//! `mod foo;`, a `Foo(foo::Args)` variant (its doc comment is the help line) and
//! its arm in [`Command::run`]. Read user files through [`crate::input`] and
//! write them through [`crate::output`], so every command reports errors the
//! same way ("FILE:LINE: reason", exit code 2).

use clap::Subcommand;

use crate::CliError;

mod baseline;
mod bench;
mod cancel;
mod cluster;
mod coordinator;
mod delete;
mod eval;
mod generate;
mod health;
mod jobs;
pub(crate) mod optimize;
mod optimize_pareto;
mod render;
mod result;
mod submit;
mod triangulate;
mod validate;
mod watch;
mod worker;

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Generate a seeded point set (text, one "x y" per line).
    Generate(generate::Args),
    /// Triangulate a point file (Delaunay or the paper's random insertion).
    Triangulate(triangulate::Args),
    /// Render a JSON mesh as SVG.
    Render(render::Args),
    /// Check every invariant of a JSON mesh.
    Validate(validate::Args),
    /// Every criterion of a mesh, and the cost of an objective.
    Eval(eval::Args),
    /// Optimize a triangulation for an objective with the paper's genetic algorithm (local islands).
    Optimize(optimize::Args),
    /// A reference triangulation (greedy, exact MWT, exhaustive, convex-position DP) with its cost and proof.
    Baseline(baseline::Args),
    /// Reproduce the paper's experiments on this implementation.
    Bench(bench::Args),
    /// Run the cluster's coordinator: job store, scheduler, Jobs API.
    Coordinator(coordinator::Args),
    /// Run a cluster worker: host islands for a coordinator.
    Worker(worker::Args),
    /// Submit an optimization job (every optimize option) to a coordinator.
    Submit(submit::Args),
    /// Follow a job's progress until it ends.
    Watch(watch::Args),
    /// Fetch a job's best triangulation (final, or best so far).
    Result(result::Args),
    /// Cancel a queued or running job.
    Cancel(cancel::Args),
    /// Delete a finished job and all its data.
    Delete(delete::Args),
    /// List the coordinator's jobs.
    Jobs(jobs::Args),
    /// Check a coordinator's gRPC health or a metrics endpoint (the images' HEALTHCHECK).
    Health(health::Args),
}

impl Command {
    pub fn run(self) -> Result<(), CliError> {
        match self {
            Command::Generate(args) => generate::run(args),
            Command::Triangulate(args) => triangulate::run(args),
            Command::Render(args) => render::run(args),
            Command::Validate(args) => validate::run(args),
            Command::Eval(args) => eval::run(args),
            Command::Optimize(args) => optimize::run(args),
            Command::Baseline(args) => baseline::run(args),
            Command::Bench(args) => bench::run(args),
            Command::Coordinator(args) => coordinator::run(args),
            Command::Worker(args) => worker::run(args),
            Command::Submit(args) => submit::run(args),
            Command::Watch(args) => watch::run(args),
            Command::Result(args) => result::run(args),
            Command::Cancel(args) => cancel::run(args),
            Command::Delete(args) => delete::run(args),
            Command::Jobs(args) => jobs::run(args),
            Command::Health(args) => health::run(args),
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;
    use trivolve_criteria::Normalize;
    use trivolve_evolve::StopReason;

    use super::Command;

    #[derive(Parser)]
    struct Cli {
        #[command(subcommand)]
        command: Command,
    }

    /// The normalization `trivolve ARGS` runs with (optimize or submit).
    fn normalization(args: &[&str]) -> Normalize {
        let cli = Cli::try_parse_from(args).unwrap();
        let run = match cli.command {
            Command::Optimize(a) => a.run,
            Command::Submit(a) => a.run,
            _ => unreachable!("optimize or submit"),
        };
        run.resolve().unwrap().objective.normalize()
    }

    #[test]
    fn optimize_and_submit_take_the_expressions_normalize_unless_the_flag_is_given() {
        let normalized = "--objective=mw + mamis; normalize=reference";
        for command in
            [&["trivolve", "optimize", "p.txt"][..], &["trivolve", "submit", "p.txt", "--coordinator", "http://h"]]
        {
            let with = |extra: &[&'static str]| [command, extra].concat();
            assert_eq!(normalization(&with(&[normalized])), Normalize::Reference, "{command:?}");
            assert_eq!(normalization(&with(&[normalized, "--normalize", "none"])), Normalize::None, "{command:?}");
            assert_eq!(normalization(&with(&["--objective", "mw"])), Normalize::None, "{command:?}");
            assert_eq!(normalization(&with(&["--normalize", "reference"])), Normalize::Reference, "{command:?}");
        }
    }

    #[test]
    fn a_stop_reason_has_one_spelling_in_the_summary_the_report_and_the_cluster() {
        for r in StopReason::ALL {
            assert_eq!(serde_json::to_value(r).unwrap(), serde_json::json!(r.name()), "REPORT.json's stop");
            let proto = trivolve_proto::stop_reason_to_proto(r) as i32;
            assert_eq!(trivolve_dashboard::export::stop_name(proto), r.name(), "the dashboard");
            assert_eq!(super::cluster::stop_name(Some(trivolve_cluster::Stop::Run(r))), r.name(), "watch and jobs");
        }
    }
}
