// Fits clips in the fit worker (fitworker.js), or on the page's thread where a worker
// cannot start. Both run the same core, so the model is the same either way.
import { fitJob } from "./core.js";

/** Fits one clip at a time; results of superseded requests are dropped by the caller. */
export class Fitter {
  constructor({ useWorker = true } = {}) {
    this.pending = new Map(); // id -> {resolve, reject, onProgress, request}
    this.nextId = 1;
    this.worker = null;
    if (useWorker && typeof Worker !== "undefined") {
      try {
        this.worker = new Worker(new URL("./fitworker.js", import.meta.url), { type: "module" });
        this.worker.onmessage = ({ data }) => this.answer(data);
        this.worker.onerror = (event) => this.abandonWorker(event);
      } catch {
        this.worker = null;
      }
    }
  }

  /**
   * The model file (JSON text) fitted to `text` (a BVH file called `name`; null: the
   * embedded walk). `onProgress(done, total)` follows the channels. Rejects with the
   * core's one-line message.
   */
  fit({ name, text, harmonics = "auto", paper = false }, onProgress = () => {}) {
    const id = this.nextId++;
    const request = { id, name, text, harmonics, paper };
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject, onProgress, request });
      if (this.worker) this.worker.postMessage(request);
      else queueMicrotask(() => this.fitHere(id));
    });
  }

  answer({ id, progress, json, error }) {
    const job = this.pending.get(id);
    if (!job) return;
    if (progress) return job.onProgress(...progress);
    this.pending.delete(id);
    if (error !== undefined) job.reject(new Error(error));
    else job.resolve(json);
  }

  /** The worker failed to load (e.g. a browser without module workers): fit here instead. */
  abandonWorker(event) {
    event.preventDefault?.();
    this.worker?.terminate();
    this.worker = null;
    for (const id of this.pending.keys()) queueMicrotask(() => this.fitHere(id));
  }

  fitHere(id) {
    const job = this.pending.get(id);
    if (!job) return;
    this.answer({ id, ...fitJob(job.request, job.onProgress) });
  }
}
