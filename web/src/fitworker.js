// The fit worker: fits a clip with the core off the page's thread, so the page keeps
// playing and drawing while it runs. Messages in: {id, name, text, harmonics, paper}
// (text null: the embedded walk); out: {id, progress: [done, total]}, then {id, json}
// (the model file) or {id, error} (the core's one-line message).
import { fitJob, loadCore, messageOf } from "./core.js";

const ready = loadCore();

self.onmessage = async ({ data }) => {
  const { id } = data;
  try {
    await ready;
  } catch (error) {
    self.postMessage({ id, error: messageOf(error) });
    return;
  }
  const progress = (done, total) => self.postMessage({ id, progress: [done, total] });
  self.postMessage({ id, ...fitJob(data, progress) });
};
