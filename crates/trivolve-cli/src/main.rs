//! `trivolve`: the command-line front end of the trivolve workspace.
//!
//! This binary is the only place that knows about terminals, exit codes and
//! files named by the user. Each command lives in its own module under
//! [`commands`]; `main` parses the arguments, dispatches, and turns a
//! [`CliError`] into one line on stderr and an exit code:
//!
//! * 0: success (for `validate`: the mesh is valid);
//! * 1: the command ran but the answer is "no" (`validate` found a broken
//!   invariant) or an internal failure;
//! * 2: bad input: an unreadable or malformed file, bad data (NaN, too few or
//!   collinear points, refused duplicates) or a bad flag value.

mod args;
mod checkpoint;
mod commands;
mod error;
mod input;
mod output;
mod peers;
mod plot;
mod progress;
mod run_control;

use std::process::ExitCode;

/// mimalloc instead of the system allocator: a generation at a million
/// points frees and reallocates arrays of tens of megabytes per member, and
/// glibc's malloc keeps such freed arrays (its mmap threshold grows with
/// them), so the peak resident set stood well above the live heap
/// (docs/scale.md).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use clap::Parser;

pub use error::CliError;

/// Multicriteria-optimized triangulations of planar point sets.
#[derive(Debug, Parser)]
#[command(name = "trivolve", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: commands::Command,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return report_clap_error(&e),
    };
    match cli.command.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("trivolve: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// `--help` and `--version` print as clap renders them; every other argument
/// error becomes the one-line form all our errors take, with exit code 2.
fn report_clap_error(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match e.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            // Printing help can only fail on a closed stdout; nothing useful to do then.
            let _ = e.print();
            if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            }
        }
        _ => {
            eprintln!("trivolve: {}", one_line_clap_message(e));
            ExitCode::from(2)
        }
    }
}

/// Clap's message joined into one line, without the "error: " prefix and
/// without the usage and "--help" hints that follow it.
fn one_line_clap_message(e: &clap::Error) -> String {
    let rendered = e.render().to_string();
    let parts: Vec<&str> = rendered
        .lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .collect();
    let joined = parts.join(" ");
    let message = joined.strip_prefix("error: ").unwrap_or(&joined);
    if message.is_empty() {
        "invalid arguments".to_string()
    } else {
        message.to_string()
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    use super::Cli;

    /// Every argument of `command` and of its subcommands, by path.
    fn arguments(command: &clap::Command, path: &str, out: &mut Vec<(String, clap::Arg)>) {
        for arg in command.get_arguments() {
            out.push((format!("{path} {}", arg.get_id()), arg.clone()));
        }
        for sub in command.get_subcommands() {
            arguments(sub, &format!("{path} {}", sub.get_name()), out);
        }
    }

    #[test]
    fn every_flag_of_every_command_has_help_text() {
        let mut cli = Cli::command();
        cli.build();
        let mut all = Vec::new();
        arguments(&cli, "trivolve", &mut all);
        assert!(all.len() > 100, "{} arguments", all.len());
        let missing: Vec<&str> = all
            .iter()
            .filter(|(_, a)| a.get_help().is_none_or(|h| h.to_string().trim().is_empty()))
            .map(|(p, _)| p.as_str())
            .collect();
        assert!(missing.is_empty(), "arguments without help: {missing:?}");
    }

    #[test]
    fn every_command_has_a_help_line() {
        let cli = Cli::command();
        for sub in cli.get_subcommands() {
            assert!(sub.get_about().is_some(), "{} has no help line", sub.get_name());
        }
    }
}
