//! The one error type of the core. Every message is a single line that names the
//! offending parameter (or input) and says what was expected.

use thiserror::Error;

/// Any failure of the core. `Display` gives a one-line message fit for a CLI.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Error {
    /// A parameter is out of its valid range (or not finite).
    #[error("invalid {name}: {} ({expected})", Short(*value))]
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
    /// Malformed input text (a motion-capture file), with the 1-based line it is on.
    /// The caller that knows the file name prefixes it: `FILE:LINE: message`.
    #[error("line {line}: {message}")]
    Parse {
        /// 1-based line number.
        line: usize,
        /// What is wrong there.
        message: String,
    },
}

/// A number as an error message shows it: the shortest round-trip decimal while it is
/// short (magnitudes from 1e-5 to below 1e15, and 0), scientific notation beyond, so
/// 1e308 is `1e308`, not 309 digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Short(pub f64);

impl std::fmt::Display for Short {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || !a.is_finite() || (1e-5..1e15).contains(&a) {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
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

/// Largest magnitude accepted for any parameter: far beyond every sensible value, and
/// small enough that no product in the equations can overflow.
pub const MAX_MAGNITUDE: f64 = 1e6;

/// Fails unless `value` is finite, strictly positive and at most [`MAX_MAGNITUDE`].
pub(crate) fn bounded_positive(name: impl FnOnce() -> String, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 && value <= MAX_MAGNITUDE {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: name(), value, expected: format!("must be > 0 and <= {MAX_MAGNITUDE:e}") })
    }
}

/// Fails unless `value` is finite with magnitude at most [`MAX_MAGNITUDE`].
pub(crate) fn bounded(name: impl FnOnce() -> String, value: f64) -> Result<()> {
    if value.is_finite() && value.abs() <= MAX_MAGNITUDE {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name: name(),
            value,
            expected: format!("must be finite, within +/-{MAX_MAGNITUDE:e}"),
        })
    }
}
