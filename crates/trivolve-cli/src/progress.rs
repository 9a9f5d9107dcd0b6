//! Progress on stderr: bars shown only on a terminal, silent with `--quiet`;
//! for `optimize`, plain or JSON lines every few seconds when stderr is not a
//! terminal ([`RunProgress`]).

use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A bar over `total` generations with the best cost as its message and an ETA.
pub fn bar(total: u64, quiet: bool) -> ProgressBar {
    counted("generation", total, quiet)
}

/// A bar over `total` steps named `unit` ("generation", "run"), with a message and an ETA.
pub fn counted(unit: &str, total: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    let template = format!("{{spinner}} {unit} {{pos}}/{{len}} [{{bar:30}}] {{msg}} (eta {{eta}})");
    let style =
        ProgressStyle::with_template(&template).unwrap_or_else(|_| ProgressStyle::default_bar()).progress_chars("=> ");
    bar.set_style(style);
    bar
}

/// How a run's progress is shown on stderr.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Display {
    Quiet,
    /// A bar redrawn in place (stderr is a terminal).
    Bar,
    /// One plain line every [`LINE_EVERY`] (stderr is a file or a pipe).
    Lines,
    /// One JSON object per line, as often as [`Display::Lines`].
    Json,
}

impl Display {
    /// The bar on a terminal, lines (or JSON lines) elsewhere, nothing when quiet.
    pub fn choose(quiet: bool, json: bool) -> Self {
        match (quiet, json, std::io::stderr().is_terminal()) {
            (true, _, _) => Display::Quiet,
            (false, true, _) => Display::Json,
            (false, false, true) => Display::Bar,
            (false, false, false) => Display::Lines,
        }
    }
}

/// How often a line is printed when stderr is not a terminal.
pub const LINE_EVERY: Duration = Duration::from_secs(5);

/// What the run is doing, as the optimizer last said.
#[derive(Clone, Debug)]
struct State {
    /// Set once the initial populations are built.
    evolving_since: Option<Instant>,
    generation: u64,
    best: f64,
    done: bool,
}

/// The progress of one `trivolve optimize` run, from its start (the
/// initialization is its own phase): a thread redraws the bar or prints a
/// line every few seconds, so a long initialization or a long generation
/// still shows that the run is alive.
pub struct RunProgress {
    state: Arc<Mutex<State>>,
    ticker: Option<std::thread::JoinHandle<()>>,
    bar: ProgressBar,
}

impl RunProgress {
    /// Starts showing a run of `total` generations bounded by `limit` (if
    /// any), begun at `started`.
    pub fn start(display: Display, total: u64, limit: Option<Duration>, started: Instant) -> Self {
        let state =
            Arc::new(Mutex::new(State { evolving_since: None, generation: 0, best: f64::INFINITY, done: false }));
        let bar = if display == Display::Bar {
            let bar = ProgressBar::with_draw_target(Some(PERMILLE), ProgressDrawTarget::stderr());
            let style = ProgressStyle::with_template("{spinner} [{bar:30}] {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> ");
            bar.set_style(style);
            bar
        } else {
            ProgressBar::hidden()
        };
        let ticker = (display != Display::Quiet).then(|| {
            let (state, bar) = (state.clone(), bar.clone());
            std::thread::spawn(move || tick(display, &state, &bar, total, limit, started))
        });
        RunProgress { state, ticker, bar }
    }

    /// The initial populations are built.
    pub fn evolving(&self) {
        if let Ok(mut s) = self.state.lock() {
            s.evolving_since.get_or_insert_with(Instant::now);
        }
    }

    /// An epoch ended at `generation` with best cost `best`.
    pub fn epoch(&self, generation: u64, best: f64) {
        if let Ok(mut s) = self.state.lock() {
            s.evolving_since.get_or_insert_with(Instant::now);
            s.generation = generation;
            s.best = best;
        }
    }

    /// Stops the display (a final line when stderr is not a terminal).
    pub fn finish(mut self) {
        if let Ok(mut s) = self.state.lock() {
            s.done = true;
        }
        if let Some(t) = self.ticker.take() {
            t.thread().unpark();
            let _ = t.join();
        }
        self.bar.finish_and_clear();
    }
}

/// The bar's length: it shows a fraction, of generations or of the time limit.
const PERMILLE: u64 = 1000;

fn tick(
    display: Display,
    state: &Mutex<State>,
    bar: &ProgressBar,
    total: u64,
    limit: Option<Duration>,
    started: Instant,
) {
    let every = if display == Display::Bar { Duration::from_millis(200) } else { LINE_EVERY };
    loop {
        let Ok(s) = state.lock().map(|s| s.clone()) else { return };
        let now = Instant::now();
        let line =
            Line::of(&s, total, limit, now.duration_since(started), s.evolving_since.map(|t| now.duration_since(t)));
        match display {
            Display::Bar => {
                bar.set_position((line.fraction * PERMILLE as f64) as u64);
                bar.set_message(line.text());
                bar.tick();
            }
            Display::Lines => eprintln!("progress: {}", line.text()),
            Display::Json => eprintln!("{}", line.json()),
            Display::Quiet => return,
        }
        if s.done {
            return;
        }
        std::thread::park_timeout(every);
        if state.lock().map(|s| s.done).unwrap_or(true) && display == Display::Bar {
            return;
        }
    }
}

/// One progress report.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    pub phase: &'static str,
    pub generation: u64,
    pub total: u64,
    pub best: f64,
    pub elapsed: Duration,
    /// Of the run: the generations done or the time limit used, whichever is further.
    pub fraction: f64,
    pub eta: Option<Duration>,
}

impl Line {
    fn of(s: &State, total: u64, limit: Option<Duration>, elapsed: Duration, evolving: Option<Duration>) -> Self {
        let phase = match (s.done, evolving) {
            (true, _) => "done",
            (false, None) => "initializing",
            (false, Some(_)) => "evolving",
        };
        let (fraction, eta) = estimate(s.generation, total, limit, elapsed, evolving);
        let eta = eta.filter(|_| !s.done);
        Line { phase, generation: s.generation, total, best: s.best, elapsed, fraction, eta }
    }

    pub fn text(&self) -> String {
        let best = if self.best.is_finite() { format!("  best {:.6}", self.best) } else { String::new() };
        let eta = self.eta.map(|e| format!("  eta {}", seconds(e))).unwrap_or_default();
        format!(
            "{}  generation {}/{}{best}  elapsed {}{eta}",
            self.phase,
            self.generation,
            self.total,
            seconds(self.elapsed)
        )
    }

    pub fn json(&self) -> String {
        serde_json::json!({
            "phase": self.phase,
            "generation": self.generation,
            "total": self.total,
            "best": if self.best.is_finite() { serde_json::json!(self.best) } else { serde_json::Value::Null },
            "elapsed_seconds": (self.elapsed.as_secs_f64() * 10.0).round() / 10.0,
            "eta_seconds": self.eta.map(|e| e.as_secs()),
        })
        .to_string()
    }
}

fn seconds(d: Duration) -> String {
    format!("{:.0} s", d.as_secs_f64())
}

/// The run's fraction done and its remaining time: by generations (from the
/// time per generation so far) or by the time limit, whichever ends first.
/// During initialization only the time limit can say.
pub fn estimate(
    generation: u64,
    total: u64,
    limit: Option<Duration>,
    elapsed: Duration,
    evolving: Option<Duration>,
) -> (f64, Option<Duration>) {
    let by_generations = if total > 0 { generation as f64 / total as f64 } else { 0.0 };
    let by_time = limit.map(|l| (elapsed.as_secs_f64() / l.as_secs_f64().max(1e-9)).min(1.0)).unwrap_or(0.0);
    let eta_generations = evolving.filter(|_| generation > 0).map(|t| {
        let per = t.as_secs_f64() / generation as f64;
        Duration::from_secs_f64(per * total.saturating_sub(generation) as f64)
    });
    let eta_time = limit.map(|l| l.saturating_sub(elapsed));
    let eta = match (eta_generations, eta_time) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    (by_generations.max(by_time).min(1.0), eta)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eta_follows_the_time_limit_when_it_ends_first() {
        let s = Duration::from_secs;
        // 10 of 100 generations in 10 s: 90 s to go by generations, 5 s by the limit.
        let (f, eta) = estimate(10, 100, Some(s(20)), s(15), Some(s(10)));
        assert_eq!(eta, Some(s(5)));
        assert!((f - 0.75).abs() < 1e-9);
        // No limit: by generations.
        let (f, eta) = estimate(10, 100, None, s(15), Some(s(10)));
        assert_eq!(eta, Some(s(90)));
        assert!((f - 0.1).abs() < 1e-9);
        // Initializing: only the limit knows.
        assert_eq!(estimate(0, 100, None, s(3), None), (0.0, None));
        assert_eq!(estimate(0, 100, Some(s(10)), s(3), None).1, Some(s(7)));
    }
}
