//! cpgmotion-wasm: the browser's binding of cpgmotion-core (wasm-bindgen), the JavaScript
//! API of `web/pkg/cpgmotion_wasm.js` (the fronts' contract: ARCHITECTURE.md).
//!
//! Thin: every computation is a call into the core. Each fallible operation is a plain
//! Rust function returning `Result<T, String>` (unit-tested natively); its
//! `#[wasm_bindgen]` wrapper only turns the one-line message into a thrown JS `Error`.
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

use wasm_bindgen::prelude::*;

/// A fallible binding operation: the error is the one-line message thrown to JS.
pub type Fallible<T> = Result<T, String>;

/// A binding result as thrown to JS: the message becomes an `Error`'s.
pub(crate) fn js<T>(result: Fallible<T>) -> Result<T, JsError> {
    result.map_err(|message| JsError::new(&message))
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
