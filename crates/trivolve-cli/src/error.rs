//! The one error type every command returns, and its exit code.

use std::fmt;

/// What went wrong, already phrased for the user (file and line included
/// where there is one); `main` prints it after "trivolve: ".
#[derive(Debug)]
pub enum CliError {
    /// Bad input: a file that cannot be read or parsed, unusable data, a
    /// bad flag value, an output path that cannot be written. Exit code 2.
    Input(String),
    /// The command ran and the answer is "no" (e.g. `validate` found a broken
    /// invariant). Exit code 1.
    Check(String),
    /// A signal stopped the command after it wrote what it had (the best so
    /// far). Exit code 128 + the signal's number (130 for SIGINT, 143 for SIGTERM).
    Interrupted {
        /// The signal's number (2 for SIGINT, 15 for SIGTERM).
        signal: i32,
    },
}

impl CliError {
    /// Bad input, phrased for the user: exit code 2.
    pub fn input(message: impl Into<String>) -> Self {
        CliError::Input(message.into())
    }

    /// A "no" answer, phrased for the user: exit code 1.
    pub fn check(message: impl Into<String>) -> Self {
        CliError::Check(message.into())
    }

    /// The process exit code: 2 for input, 1 for a check, `128 + signal` (clamped to 1..=255) for a
    /// signal.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Check(_) => 1,
            CliError::Interrupted { signal } => (128 + signal).clamp(1, 255) as u8,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) | CliError::Check(m) => f.write_str(m),
            CliError::Interrupted { signal } => {
                write!(f, "interrupted by {}; the best so far is written", crate::run_control::signal_name(*signal))
            }
        }
    }
}

impl std::error::Error for CliError {}

/// An error and its sources on one line, `outer: inner: innermost`: the one
/// place a library's error chain is formatted. A source whose message is
/// already said is left out (hyper's "tcp connect error" wraps another).
pub fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        let m = c.to_string();
        if !s.contains(&m) {
            s.push_str(": ");
            s.push_str(&m);
        }
        cur = c.source();
    }
    s
}

impl From<trivolve_run::RunError> for CliError {
    /// A refused option is bad input (exit 2); seeded members that cannot be
    /// built are a "no" from a command that ran (exit 1).
    fn from(e: trivolve_run::RunError) -> Self {
        match e {
            trivolve_run::RunError::Seeds(_) | trivolve_run::RunError::Internal(_) => CliError::Check(e.to_string()),
            e => CliError::Input(e.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::chain;

    #[derive(Debug)]
    struct Layer(&'static str, Option<Box<Layer>>);

    impl std::fmt::Display for Layer {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str(self.0)
        }
    }

    impl std::error::Error for Layer {
        fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
            self.1.as_deref().map(|l| l as &(dyn std::error::Error + 'static))
        }
    }

    #[test]
    fn a_chain_is_every_source_once_on_one_line() {
        let inner = Layer("connection refused", None);
        let middle = Layer("tcp connect error", Some(Box::new(inner)));
        let outer = Layer("the connection to the coordinator failed", Some(Box::new(middle)));
        assert_eq!(chain(&outer), "the connection to the coordinator failed: tcp connect error: connection refused");
        // A source repeating what is said is left out.
        let twice = Layer("tcp connect error", Some(Box::new(Layer("tcp connect error", None))));
        assert_eq!(chain(&twice), "tcp connect error");
    }
}
