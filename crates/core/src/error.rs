//! The one error type of the core. Every message is a single line that names the
//! offending parameter (or input) and says what was expected.

use thiserror::Error;

/// Any failure of the core. `Display` gives a one-line message fit for a CLI.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A parameter is out of its valid range (or not finite).
    #[error("invalid {name}: {value} ({expected})")]
    InvalidParameter {
        /// Dotted path of the parameter, e.g. `controller hip_l stiffness`.
        name: String,
        /// The value given.
        value: f64,
        /// What a valid value looks like.
        expected: String,
    },
    /// A structural problem: unknown controller, bad coupling index, size limits.
    #[error("{0}")]
    Invalid(String),
}

/// Result alias for the core.
pub type Result<T> = std::result::Result<T, Error>;

/// Fails unless `value` is finite and strictly positive.
pub(crate) fn positive(name: impl FnOnce() -> String, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: name(), value, expected: "must be finite and > 0".into() })
    }
}

/// Fails unless `value` is finite.
pub(crate) fn finite(name: impl FnOnce() -> String, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: name(), value, expected: "must be finite".into() })
    }
}
