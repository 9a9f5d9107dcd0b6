//! Progress bars on stderr: shown only on a terminal, silent with `--quiet`.

use std::io::IsTerminal;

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
