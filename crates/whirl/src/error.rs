//! Error values of the library: bad user input ([`InputError`], naming file,
//! field, position and reason) and failures of a numerical method ([`SolveError`]).

use std::fmt;

/// A problem with user input: one clear line naming the file, the field
/// (dotted TOML path such as `disk[1].node`), the line/column where known, and
/// the reason.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// File name (or a label such as `<string>` for in-memory input).
    pub file: String,
    /// Dotted path of the offending field, e.g. `rotor[0].section[2].length`.
    pub field: String,
    /// 1-based line and column in the file, when known.
    pub position: Option<(usize, usize)>,
    /// What is wrong, in words.
    pub reason: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.position {
            Some((l, c)) => write!(f, "{}:{}:{}: ", self.file, l, c)?,
            None => write!(f, "{}: ", self.file)?,
        }
        if self.field.is_empty() {
            write!(f, "{}", self.reason)
        } else {
            write!(f, "field `{}`: {}", self.field, self.reason)
        }
    }
}

impl std::error::Error for InputError {}

impl InputError {
    /// An error about `field` (dotted path) with its reason; the file and
    /// position are filled in by whoever knows the source.
    pub fn field(field: impl Into<String>, reason: impl Into<String>) -> InputError {
        InputError {
            file: String::new(),
            field: field.into(),
            position: None,
            reason: reason.into(),
        }
    }
}

/// Failure of an analysis.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The model is inconsistent in a way only found at assembly.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A matrix that must be invertible is singular (e.g. a free rigid-body
    /// mode: a rotor without supports in a static analysis).
    #[error("singular matrix in {what}: {hint}")]
    Singular {
        /// Which operation failed.
        what: String,
        /// Likely cause.
        hint: String,
    },
    /// An iterative method did not converge.
    #[error("{what} did not converge: {detail}")]
    NoConvergence {
        /// Which method.
        what: String,
        /// Details (iterations, residual).
        detail: String,
    },
    /// Bad analysis arguments (speed range, mode count…).
    #[error("invalid argument `{name}`: {reason}")]
    Argument {
        /// Argument name.
        name: String,
        /// Reason.
        reason: String,
    },
}
