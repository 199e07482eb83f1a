// The wasm core (web/pkg, built from crates/wasm): one place that loads it, for the page
// and the fit worker. Every method that can fail throws an Error with a one-line message.
import init from "../pkg/cpgmotion_wasm.js";

export { Clip, Model, Player, measurePeriod, coreVersion } from "../pkg/cpgmotion_wasm.js";

let loading = null;

/** Loads and instantiates the core once; the .wasm sits beside the bundle in dist/. */
export function loadCore() {
  loading ??= init({ module_or_path: new URL("./cpgmotion_wasm_bg.wasm", import.meta.url) });
  return loading;
}

/** The one-line message of anything thrown (the core's errors are already one line). */
export function messageOf(error) {
  const text = error instanceof Error ? error.message : String(error);
  return text.split("\n")[0];
}
