//! What the cluster commands (`coordinator`, `worker`, `submit`, `watch`,
//! `result`, `cancel`, `jobs`) share: the coordinator's address, token files
//! and the token a client or worker presents, logging, gRPC statuses as CLI errors, and writing a job's best mesh with
//! the same code as `trivolve optimize`.

use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::ValueEnum;
use trivolve_cluster::tls::DialError;
use trivolve_cluster::{Client, ClientError, ClusterError, JobResult, JobView, Stop};
use trivolve_evolve::RunSpec;

use crate::commands::optimize::{best_mesh_extra, best_svg_options};
use crate::{output, CliError};

/// The environment variable holding the token itself (when no `--token-file`).
pub const TOKEN_ENV: &str = "TRIVOLVE_TOKEN";

/// What a client or a worker presents to the coordinator.
#[derive(Debug, Clone, clap::Args)]
pub struct Credentials {
    /// A file holding the bearer token to present (one line; # comments
    /// ignored). Without it, the token is read from TRIVOLVE_TOKEN, if set.
    #[arg(long, value_name = "FILE")]
    pub token_file: Option<PathBuf>,
    /// The CA certificate (PEM) that signed the coordinator's certificate,
    /// for an https:// coordinator (default: the system's roots).
    #[arg(long, value_name = "FILE")]
    pub ca: Option<PathBuf>,
    /// Send the token over plaintext http:// to a non-loopback address (a
    /// private network only; without it that is refused: use https://).
    #[arg(long, env = trivolve_cluster::tls::ALLOW_PLAINTEXT_ENV)]
    pub allow_plaintext: bool,
}

impl Credentials {
    /// The `--ca` certificate's bytes.
    pub fn ca_pem(&self) -> Result<Option<Vec<u8>>, CliError> {
        self.ca.as_deref().map(read_pem_file).transpose()
    }

    /// The token: `--token-file`'s, else `TRIVOLVE_TOKEN`'s, else none.
    pub fn token(&self) -> Result<Option<String>, CliError> {
        if let Some(path) = &self.token_file {
            let mut tokens = read_token_file(path)?;
            if tokens.len() != 1 {
                return Err(CliError::input(format!(
                    "{}: holds {} tokens; a client or worker presents exactly one",
                    path.display(),
                    tokens.len()
                )));
            }
            return Ok(tokens.pop().map(|t| t.secret));
        }
        match std::env::var(TOKEN_ENV) {
            Ok(t) if !t.trim().is_empty() => Ok(Some(t.trim().to_string())),
            Ok(_) | Err(std::env::VarError::NotPresent) => Ok(None),
            Err(std::env::VarError::NotUnicode(_)) => {
                Err(CliError::input(format!("{TOKEN_ENV}: the token must be printable ASCII")))
            }
        }
    }
}

/// The tokens of a token file (see `trivolve_cluster::auth::parse_token_file`);
/// an unreadable or empty file is bad input naming it.
pub fn read_token_file(path: &Path) -> Result<Vec<trivolve_cluster::auth::Token>, CliError> {
    let text = crate::input::read_text_file(path)?;
    trivolve_cluster::auth::parse_token_file(&text).map_err(|e| CliError::input(format!("{}: {e}", path.display())))
}

/// A PEM file's bytes; unreadable or not PEM at all is bad input naming it
/// (whether the certificate or key inside is usable, TLS decides).
pub fn read_pem_file(path: &Path) -> Result<Vec<u8>, CliError> {
    let text = crate::input::read_text_file(path)?;
    if !text.contains("-----BEGIN ") {
        return Err(CliError::input(format!("{}: not a PEM file (no -----BEGIN line)", path.display())));
    }
    Ok(text.into_bytes())
}

/// How a client command reaches the coordinator.
#[derive(Debug, Clone, clap::Args)]
pub struct ClientArgs {
    /// The coordinator's URL, e.g. http://127.0.0.1:7070.
    #[arg(long, env = "TRIVOLVE_COORDINATOR")]
    pub coordinator: String,
    #[command(flatten)]
    pub credentials: Credentials,
}

impl ClientArgs {
    pub fn connect(&self) -> Result<Client, CliError> {
        let token = self.credentials.token()?;
        let ca = self.credentials.ca_pem()?;
        let dial = trivolve_cluster::tls::Dial {
            ca_pem: ca.as_deref(),
            token: token.is_some(),
            allow_plaintext: self.credentials.allow_plaintext,
        };
        Client::connect_with(&self.coordinator, token.as_deref(), &dial).map_err(|e| match &e {
            // A URL refused before dialing is the user's input.
            ClusterError::Connect { source: DialError::Url(why), .. } => CliError::input(why.to_string()),
            _ => CliError::check(crate::error::chain(&e)),
        })
    }
}

/// A flag's positive number of seconds.
pub fn seconds(flag: &str, s: f64) -> Result<Duration, CliError> {
    Duration::try_from_secs_f64(s)
        .ok()
        .filter(|d| !d.is_zero())
        .ok_or_else(|| CliError::input(format!("{flag}: must be a positive number of seconds, got {s}")))
}

/// A refused request is bad input (exit 2) when the request was at fault,
/// an internal failure (exit 1) otherwise; a broken connection or an
/// unusable reply is a failure too, with its causes.
pub fn status_error(e: ClientError) -> CliError {
    use trivolve_cluster::Code;
    let ClientError::Status { code, .. } = &e else {
        return CliError::check(crate::error::chain(&e));
    };
    // The coordinator's message, or the code's name without one.
    let message = e.to_string();
    match code {
        Code::InvalidArgument | Code::NotFound | Code::FailedPrecondition | Code::OutOfRange => {
            CliError::input(message)
        }
        Code::Unauthenticated | Code::PermissionDenied => CliError::input(format!("refused: {message}")),
        Code::ResourceExhausted => CliError::input(format!("refused: {message}")),
        code => CliError::check(format!("the coordinator answered {code:?}: {message}")),
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, ValueEnum)]
pub enum LogFormat {
    /// Human-readable lines.
    #[default]
    Text,
    /// One JSON object per line.
    Json,
}

/// Logs to stderr through `tracing`, filtered by RUST_LOG (default: info).
pub fn init_logging(format: LogFormat) {
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info"));
    let ansi = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let builder = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr).with_ansi(ansi);
    // A second initialization (never in the binary) is harmless.
    let _ = match format {
        LogFormat::Text => builder.try_init(),
        LogFormat::Json => builder.json().try_init(),
    };
}

/// A stop reason as people read it (`-`: none), the spelling of `trivolve optimize`.
pub fn stop_name(stop: Option<Stop>) -> &'static str {
    stop.map_or("-", Stop::name)
}

/// A Unix time in milliseconds as `YYYY-MM-DD HH:MM:SS` (UTC); `-` for 0 (not yet).
pub fn utc_time(unix_ms: i64) -> String {
    if unix_ms <= 0 {
        return "-".into();
    }
    let secs = unix_ms.div_euclid(1000);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Days since 1970-01-01 to a proleptic Gregorian date, by 400-year eras.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02}", rem / 3600, rem % 3600 / 60, rem % 60)
}

/// The job's spec as the coordinator runs it.
pub fn run_spec(job: &JobView) -> Result<RunSpec, CliError> {
    job.spec
        .as_ref()
        .map(|s| s.run.clone())
        .ok_or_else(|| CliError::check(format!("{}: the coordinator sent no spec", job.id)))
}

/// Writes the best mesh as `trivolve optimize -o` / `--svg` write theirs.
pub fn write_best(
    r: &JobResult,
    spec: &RunSpec,
    output_path: Option<&Path>,
    svg_path: Option<&Path>,
) -> Result<(), CliError> {
    if output_path.is_none() && svg_path.is_none() {
        return Ok(());
    }
    let tri = &r.mesh;
    let svg = best_svg_options(r.cost, spec);
    if let Some(path) = output_path {
        output::write_mesh(path, tri, best_mesh_extra(tri, r.cost, spec), &svg)?;
    }
    if let Some(path) = svg_path {
        output::write_file(path, &trivolve_geom::svg::render(tri, &svg))?;
    }
    Ok(())
}

/// `--plot` and `--report` of a job's result (fetched with its statistics):
/// the convergence plot drawn by the same code as `trivolve optimize --plot`,
/// and the report with the same fields where the cluster knows them (no
/// initial best; the coordinator keeps at most `MAX_STATS_PER_JOB`
/// generation statistics per job).
pub fn write_curves(
    r: &JobResult,
    job: &JobView,
    spec: &RunSpec,
    plot_path: Option<&Path>,
    report_path: Option<&Path>,
) -> Result<(), CliError> {
    if let Some(path) = plot_path {
        // The Delaunay reference line as in the local plot (a domain's
        // constrained one); the coordinator does not know the initial
        // populations' best, so that line is absent.
        let reference = r.region.region().delaunay();
        let title = spec.objective.to_string();
        let input = crate::plot::PlotInput {
            stats: &r.islands,
            title: &title,
            delaunay: Some(spec.problem(&reference).cost(&reference)),
            initial: None,
        };
        output::write_file(path, &crate::plot::convergence_svg(&input))?;
    }
    if let Some(path) = report_path {
        let report = trivolve_dashboard::export::report(&trivolve_dashboard::export::ReportFields {
            job_id: &r.job_id,
            name: &job.name,
            state: r.state.name(),
            spec,
            stop: stop_name(r.stop),
            generations: r.generation,
            best_cost: r.cost,
            best_island: r.island,
            islands: &r.islands,
        });
        output::write_file(path, &(serde_json::to_string_pretty(&report).unwrap_or_default() + "\n"))?;
    }
    Ok(())
}

/// Writes a Pareto job's front as FRONT.json, the bytes `trivolve optimize
/// --pareto -o` writes for the same run (one writer: `front_json_of`).
pub fn write_front(r: &JobResult, path: Option<&Path>) -> Result<(), CliError> {
    let (Some(path), Some(front)) = (path, &r.front) else { return Ok(()) };
    let members = front.members.iter().map(|m| (m.values.as_slice(), &m.mesh));
    output::write_file(path, &trivolve_run::front_json_of(r.region.region(), &front.criteria, members))
}

/// `-o` of a Pareto job's result: FRONT.json, so a `.json` name.
pub fn check_front_output(path: Option<&Path>) -> Result<(), CliError> {
    match path {
        Some(p) if p.extension().is_none_or(|e| !e.eq_ignore_ascii_case("json")) => Err(CliError::input(format!(
            "{}: -o of a Pareto job writes FRONT.json (expected a .json name)",
            p.display()
        ))),
        _ => Ok(()),
    }
}

/// A few lines about a result, for people (a Pareto job's: its front as a table).
pub fn result_summary(r: &JobResult) -> String {
    if let Some(front) = &r.front {
        let mut s = format!(
            "{} {}: a Pareto front of {} members after {} ({}), seed {}\n",
            r.job_id,
            r.state,
            front.members.len(),
            output::count(r.generation, "generation"),
            output::count(r.epoch, "epoch"),
            r.seed
        );
        s.push_str(&format!("{:<8}", "member"));
        for name in &front.criteria {
            s.push_str(&format!(" {name:>18}"));
        }
        s.push('\n');
        for (i, m) in front.members.iter().enumerate() {
            s.push_str(&format!("{i:<8}"));
            for v in &m.values {
                s.push_str(&format!(" {v:>18.6}"));
            }
            s.push('\n');
        }
        return s;
    }
    let mut s = format!(
        "{} {}{}: cost {} after {} ({}), island {}\n",
        r.job_id,
        r.state,
        if r.complete { "" } else { " (best so far)" },
        r.cost,
        output::count(r.generation, "generation"),
        output::count(r.epoch, "epoch"),
        r.island
    );
    s.push_str(&format!("objective {}  seed {}\n", r.objective, r.seed));
    for c in &r.criteria {
        s.push_str(&format!("{:<16} {:>16.6}\n", c.criterion, c.value));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::{status_error, utc_time};
    use trivolve_cluster::{ClientError, Code};

    #[test]
    fn a_refused_request_is_bad_input_and_an_unusable_answer_a_failure() {
        let status = |code, message: &str| status_error(ClientError::Status { code, message: message.into() });
        let refused = status(Code::InvalidArgument, "spec.evolve.population: must be at least 2");
        assert_eq!(
            (refused.exit_code(), refused.to_string().as_str()),
            (2, "spec.evolve.population: must be at least 2")
        );
        let denied = status(Code::Unauthenticated, "a client bearer token is required");
        assert_eq!(
            (denied.exit_code(), denied.to_string().as_str()),
            (2, "refused: a client bearer token is required")
        );
        let internal = status(Code::Internal, "");
        assert_eq!(
            (internal.exit_code(), internal.to_string().as_str()),
            (1, "the coordinator answered Internal: Internal")
        );
        let bad =
            status_error(ClientError::BadReply { field: "job.state".into(), reason: "unknown job state 9".into() });
        assert_eq!(bad.exit_code(), 1);
        assert_eq!(bad.to_string(), "the coordinator sent an unusable job.state: unknown job state 9");
    }

    #[test]
    fn utc_times_are_calendar_dates() {
        assert_eq!(utc_time(0), "-");
        assert_eq!(utc_time(1), "1970-01-01 00:00:00");
        assert_eq!(utc_time(951_782_400_000), "2000-02-29 00:00:00");
        assert_eq!(utc_time(1_797_435_158_000), "2026-12-16 15:32:38");
    }
}
