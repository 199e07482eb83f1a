//! cpgmotion-wasm: the browser's binding of cpgmotion-core (wasm-bindgen), the JavaScript
//! API of `web/pkg/cpgmotion_wasm.js` (the fronts' contract: ARCHITECTURE.md).
//!
//! Thin: every computation is a call into the core. Each fallible operation is a plain
//! Rust function returning `Result<T, Failure>` (unit-tested natively); its
//! `#[wasm_bindgen]` wrapper only turns the failure into a thrown JS `Error` with the
//! one-line message and a `kind` (`file`, `invalid`, `not_cyclic`) to branch on.
//! Bad input never reaches a panic; the panic hook only logs (a panic would end the wasm
//! instance).

mod analysis;
mod clip;
mod model;
mod numbers;
mod player;
mod skeleton;

pub use analysis::measure_period;
pub use clip::Clip;
pub use model::Model;
pub use player::Player;

use cpgmotion_core::{file_error, Error, ErrorKind};
use wasm_bindgen::prelude::*;

/// Why a binding operation failed: the kind of error and its one-line message.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// The core error's kind ([`ErrorKind::Invalid`] for a JS value the binding refuses).
    pub kind: ErrorKind,
    /// One line, as the core words it.
    pub message: String,
}

impl Failure {
    /// A JS argument the binding itself refuses (a number that is no index, say).
    pub fn invalid(message: impl Into<String>) -> Failure {
        Failure { kind: ErrorKind::Invalid, message: message.into() }
    }

    /// A core error about the content of the file called `file_name`:
    /// `FILE_NAME:LINE: problem`, or `FILE_NAME: problem`.
    pub fn in_file(file_name: &str, e: &Error) -> Failure {
        Failure { kind: e.kind(), message: file_error(file_name, e) }
    }
}

impl From<Error> for Failure {
    fn from(e: Error) -> Failure {
        Failure { kind: e.kind(), message: e.to_string() }
    }
}

/// A fallible binding operation.
pub type Fallible<T> = Result<T, Failure>;

/// A binding result as thrown to JS: an `Error` with the message and a `kind` property,
/// the kind's name ([`ErrorKind::name`]).
pub(crate) fn js<T>(result: Fallible<T>) -> Result<T, JsValue> {
    result.map_err(|failure| {
        let error = js_sys::Error::new(&failure.message);
        // Cannot fail: a fresh Error is an ordinary extensible object.
        let _ = js_sys::Reflect::set(&error, &JsValue::from_str("kind"), &JsValue::from_str(failure.kind.name()));
        error.into()
    })
}

#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_namespace = console, js_name = error)]
    fn console_error(message: &str);
}

/// Runs when the module is instantiated: panics are logged to the console (they would
/// otherwise surface as a bare `unreachable` trap).
#[wasm_bindgen(start)]
fn start() {
    std::panic::set_hook(Box::new(|info| console_error(&format!("cpgmotion-wasm panicked: {info}"))));
}

/// The core's version (the workspace's).
#[wasm_bindgen(js_name = coreVersion)]
pub fn core_version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}
