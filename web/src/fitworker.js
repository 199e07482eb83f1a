// The fit worker: fits a clip with the core off the page's thread, so the page keeps
// playing and drawing while it runs. Messages in: {id, name, text, harmonics, paper}
// (text null: the embedded walk); out: {id, progress: [done, total]}, then {id, json}
// (the model file) or {id, error} (the core's one-line message).
import { Clip, Model, loadCore, messageOf } from "./core.js";

const ready = loadCore();

self.onmessage = async ({ data }) => {
  const { id, name, text, harmonics, paper } = data;
  let clip = null;
  let model = null;
  try {
    await ready;
    clip = text === null ? Clip.syntheticWalk() : Clip.fromBvh(text, name);
    model = Model.fit(clip, harmonics, paper, (done, total) => self.postMessage({ id, progress: [done, total] }));
    self.postMessage({ id, json: model.toJson() });
  } catch (error) {
    self.postMessage({ id, error: messageOf(error) });
  } finally {
    model?.free();
    clip?.free();
  }
};
