//! What can go wrong in resolving and running a run, phrased as the CLI
//! prints it (after "trivolve: "); the Python bindings raise the same text.

/// A refused option or a run that could not be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// A bad option value. `option` is the CLI flag (`--pc`, `--objective`);
    /// [`RunError::option_name`] gives the keyword (`pc`) for Python.
    #[error("{option}: {reason}")]
    Option {
        /// The CLI flag at fault, with its dashes (`--pc`).
        option: String,
        /// What is wrong with the value.
        reason: String,
    },
    /// The seeded initial members could not be built (`--initial`).
    #[error("--initial: {0}")]
    Seeds(String),
    /// The run could not continue from its checkpoint.
    #[error("{0}")]
    Resume(String),
    /// A bug: an invariant of the run did not hold.
    #[error("internal error: {0}")]
    Internal(String),
}

impl RunError {
    pub(crate) fn option(option: impl Into<String>, reason: impl Into<String>) -> Self {
        RunError::Option { option: option.into(), reason: reason.into() }
    }

    /// The option at fault as a keyword argument: `--time-limit` is
    /// `time_limit` (None when the error is not about one option).
    pub fn option_name(&self) -> Option<String> {
        match self {
            RunError::Option { option, .. } => Some(option.trim_start_matches('-').replace('-', "_")),
            RunError::Seeds(_) => Some("initial".into()),
            RunError::Resume(_) | RunError::Internal(_) => None,
        }
    }

    /// The message with the option named as a keyword argument
    /// (`time_limit: must be ...`), the reason word for word the CLI's.
    pub fn keyword_message(&self) -> String {
        match self {
            RunError::Option { reason, .. } => format!("{}: {reason}", self.option_name().unwrap_or_default()),
            RunError::Seeds(reason) => format!("initial: {reason}"),
            RunError::Resume(m) => m.clone(),
            RunError::Internal(_) => self.to_string(),
        }
    }
}
