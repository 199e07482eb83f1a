//! The one error type of the core. Every message is a single line that names the
//! offending parameter (or input) and says what was expected; [`Error::kind`] sorts it
//! into the few [`ErrorKind`]s a caller branches on (the fronts map each kind to one
//! Python exception class and to the `kind` of a JS `Error`).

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
    /// A file's content refused where no line applies (a model file's field that parses
    /// but is not valid); the caller prefixes the file name: `FILE: message`.
    #[error("{0}")]
    Format(String),
    /// The analysis finds no usable cycle in a clip (too short, or not periodic).
    #[error("{0}")]
    NotCyclic(String),
}

/// What kind of failure an [`Error`] is: what a caller can branch on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// A file's content is malformed or invalid (with its line where there is one).
    File,
    /// A parameter, control or argument is invalid.
    Invalid,
    /// The clip has no usable cycle.
    NotCyclic,
    /// A file could not be read or written. The core has no operating-system access and
    /// never returns it; it is the kind the fronts give their own file failures.
    Io,
}

impl ErrorKind {
    /// The kind's stable name: `file`, `invalid`, `not_cyclic` or `io` (a JS `Error`'s
    /// `kind`).
    pub fn name(self) -> &'static str {
        match self {
            ErrorKind::File => "file",
            ErrorKind::Invalid => "invalid",
            ErrorKind::NotCyclic => "not_cyclic",
            ErrorKind::Io => "io",
        }
    }
}

impl std::fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Error {
    /// The kind of this error.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Parse { .. } | Error::Format(_) => ErrorKind::File,
            Error::InvalidParameter { .. } | Error::Invalid(_) => ErrorKind::Invalid,
            Error::NotCyclic(_) => ErrorKind::NotCyclic,
        }
    }

    /// The same error as one about a file's content, with the same message: any refusal
    /// by a file's reader is the file's fault, also when a shared check (a network's
    /// parameters) found it.
    pub(crate) fn in_file(self) -> Error {
        match self.kind() {
            ErrorKind::File => self,
            _ => Error::Format(self.to_string()),
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variant_has_its_kind_and_keeps_its_message_in_a_file() {
        let parameter = Error::InvalidParameter { name: "speed".into(), value: 9.0, expected: "0.5 to 2".into() };
        let cases = [
            (parameter, ErrorKind::Invalid),
            (Error::Invalid("unknown controller `x`".into()), ErrorKind::Invalid),
            (Error::Parse { line: 3, message: "expected a number".into() }, ErrorKind::File),
            (Error::Format("invalid model: version: missing".into()), ErrorKind::File),
            (Error::NotCyclic("the clip is not cyclic: no repeating pattern".into()), ErrorKind::NotCyclic),
        ];
        for (e, kind) in cases {
            assert_eq!(e.kind(), kind, "{e:?}");
            let message = e.to_string();
            let in_file = e.in_file();
            assert_eq!((in_file.kind(), in_file.to_string()), (ErrorKind::File, message));
        }
    }

    #[test]
    fn kinds_have_distinct_lowercase_names() {
        let kinds = [ErrorKind::File, ErrorKind::Invalid, ErrorKind::NotCyclic, ErrorKind::Io];
        let names: Vec<&str> = kinds.iter().map(|k| k.name()).collect();
        assert_eq!(names, ["file", "invalid", "not_cyclic", "io"]);
        assert_eq!(ErrorKind::NotCyclic.to_string(), "not_cyclic");
    }
}
