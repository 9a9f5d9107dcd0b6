//! Where a reader found a problem, and what it was.

use std::fmt;

/// Where a point came from in its source: the 1-based line and, for GeoJSON,
/// the 0-based index of the feature that holds it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Origin {
    /// 1-based line in the source.
    pub line: usize,
    /// 0-based index of the GeoJSON feature that holds it (`None` for the text formats).
    pub feature: Option<usize>,
}

impl Origin {
    /// Line `line` (1-based) of a text format, no feature.
    pub const fn line(line: usize) -> Self {
        Origin { line, feature: None }
    }
}

/// Why a text could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Reason {
    /// A token is not what the format expects there.
    #[error("expected {expected}, found '{found}'")]
    Expected {
        /// What the format expects there, as a phrase (`a Feature`).
        expected: String,
        /// The token found instead.
        found: String,
    },
    /// A line holds the wrong number of values.
    #[error("expected {expected}, found {found} values")]
    ValueCount {
        /// The values expected, as a phrase (`a position [x, y]`).
        expected: String,
        /// How many the line holds.
        found: usize,
    },
    /// A coordinate parses as a number but is NaN or infinite (or overflows).
    #[error("coordinate is not finite ('{token}')")]
    NotFinite {
        /// The token as written.
        token: String,
    },
    /// A header's count does not match what follows it.
    #[error("{header} says {declared} {items} but {found} found")]
    CountMismatch {
        /// Which header gave the count (`.node header`, `segment header`).
        header: &'static str,
        /// The count the header declares.
        declared: usize,
        /// How many items follow it.
        found: usize,
        /// What is counted (`vertices`, `segments`, `holes`).
        items: &'static str,
    },
    /// An index names an element that does not exist (`index` as written).
    #[error("index {index} out of range ({count} {items})")]
    IndexOutOfRange {
        /// The index as written in the source.
        index: String,
        /// How many elements exist.
        count: usize,
        /// What the elements are (`vertices`).
        items: &'static str,
    },
    /// A GeoJSON geometry that holds no points of its own.
    #[error("unsupported geometry type '{0}' (expected Point, MultiPoint or GeometryCollection)")]
    UnsupportedGeometry(String),
    /// The text is not JSON.
    #[error("invalid JSON: {0}")]
    Json(String),
    /// Anything else, phrased for the user.
    #[error("{0}")]
    Invalid(String),
}

/// A reader's error: where (line, column, JSON element) and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ParseError {
    /// 1-based line, when the problem has one.
    pub line: Option<usize>,
    /// 1-based column (in characters) of the offending token, when known.
    pub column: Option<usize>,
    /// The JSON element at fault, e.g. `triangles[4]` or `features[2].geometry`.
    pub element: Option<String>,
    /// Why the text could not be read.
    pub reason: Reason,
}

impl ParseError {
    /// An error on a whole line.
    pub fn at_line(line: usize, reason: Reason) -> Self {
        ParseError { line: Some(line), column: None, element: None, reason }
    }

    /// An error at a token of a line.
    pub fn at(line: usize, column: usize, reason: Reason) -> Self {
        ParseError { line: Some(line), column: Some(column), element: None, reason }
    }

    /// An error with no position (e.g. a missing section at the end of the text).
    pub fn whole(reason: Reason) -> Self {
        ParseError { line: None, column: None, element: None, reason }
    }

    /// Names the JSON element at fault.
    pub fn in_element(mut self, element: impl Into<String>) -> Self {
        self.element = Some(element.into());
        self
    }

    /// The message without the line: `triangles[4]: index 99 out of range (12 points)`.
    /// Callers that prefix "file:line: " themselves use this.
    pub fn detail(&self) -> String {
        match &self.element {
            Some(e) => format!("{e}: {}", self.reason),
            None => self.reason.to_string(),
        }
    }
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(line) = self.line {
            write!(f, "line {line}: ")?;
        }
        f.write_str(&self.detail())
    }
}

impl std::error::Error for ParseError {}
