// The wasm core (web/pkg, built from crates/wasm): one place that loads it, for the page
// and the fit worker. Every method that can fail throws an Error with a one-line message.
import init, { Clip, Model } from "../pkg/cpgmotion_wasm.js";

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

/**
 * One fit job, for the fit worker and the page alike: `text` (a BVH file called `name`;
 * null: the embedded walk) fitted with `harmonics` / `paper`, `onProgress(done, total)`
 * following the channels. Returns {json} (the model file) or {error} (one line); the
 * core's objects are freed either way.
 */
export function fitJob({ name, text, harmonics, paper }, onProgress) {
  let clip = null;
  let model = null;
  try {
    clip = text === null ? Clip.syntheticWalk() : Clip.fromBvh(text, name);
    model = Model.fit(clip, harmonics, paper, onProgress);
    return { json: model.toJson() };
  } catch (error) {
    return { error: messageOf(error) };
  } finally {
    model?.free();
    clip?.free();
  }
}
