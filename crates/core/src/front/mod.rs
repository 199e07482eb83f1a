//! What every front (the Python bindings, the browser's wasm core) does the same way with
//! its user's input, written once so their checks and messages cannot drift apart:
//! errors about a named file, noise settings given as text ([`controls`]), the clip
//! summary behind `cpgmotion inspect` ([`summary`]), the world positions of a played pose
//! ([`pose`]), and what they show of a model ([`view`]).

pub mod controls;
pub mod pose;
pub mod summary;
pub mod view;

use crate::error::Error;

/// A core error about the content of the file a front calls `path`, as one line:
/// `PATH:LINE: message` for a parse error (the core knows the line, the front the name),
/// `PATH: message` for any other.
pub fn file_error(path: &str, e: &Error) -> String {
    match e {
        Error::Parse { line, message } => format!("{path}:{line}: {message}"),
        other => format!("{path}: {other}"),
    }
}

/// At most the first 40 characters of user text, escaped, for an error message (a wrong
/// argument may be a whole file, or hold control characters).
pub(crate) fn shown(text: &str) -> String {
    text.chars().take(40).collect::<String>().escape_debug().to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_errors_put_the_file_before_the_line() {
        let parse = Error::Parse { line: 12, message: "expected a number, found \"abc\"".into() };
        assert_eq!(file_error("walk.bvh", &parse), "walk.bvh:12: expected a number, found \"abc\"");
        assert_eq!(file_error("m.json", &Error::Invalid("no channels".into())), "m.json: no channels");
    }

    #[test]
    fn shown_text_is_short_and_on_one_line() {
        assert_eq!(shown("a\nb"), "a\\nb");
        assert_eq!(shown(&"x".repeat(100)).len(), 40);
    }
}
