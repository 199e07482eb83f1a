// The measured period of the generated motion: a window of recent outputs (the hip and
// knee flexion channels) handed to the core's cycle analysis (measurePeriod).
import { measurePeriod } from "./core.js";

export class PeriodMeter {
  /**
   * @param {number[]} channels  output columns to analyse (model units, rad)
   * @param {number} seconds     length of the window, s
   */
  constructor(channels, seconds = 6) {
    this.channels = channels;
    this.seconds = seconds;
    this.reset();
  }

  /** Forgets the window (e.g. on a new player, or when the frame time changes). */
  reset() {
    this.frameTime = 0;
    this.rows = []; // one Float64Array(width) per frame, oldest first
  }

  /** Adds one frame's outputs (Float64Array, n_channels) after a frame of `frameTime` s. */
  push(outputs, frameTime) {
    if (frameTime !== this.frameTime) {
      this.reset();
      this.frameTime = frameTime;
    }
    this.rows.push(Float64Array.from(this.channels, (c) => outputs[c]));
    const keep = Math.ceil(this.seconds / frameTime);
    if (this.rows.length > keep + 512) this.rows.splice(0, this.rows.length - keep);
  }

  /** The period of the window, s, by the core (NaN: none found, or not enough frames yet). */
  measure() {
    const keep = Math.ceil(this.seconds / this.frameTime);
    const rows = this.rows.slice(-keep);
    if (this.channels.length === 0 || rows.length < 8) return NaN;
    const width = this.channels.length;
    const values = new Float64Array(rows.length * width);
    rows.forEach((row, t) => values.set(row, t * width));
    return measurePeriod(values, width, this.frameTime);
  }

  /** Frames in the window now. */
  get frames() {
    return Math.min(this.rows.length, Math.ceil(this.seconds / (this.frameTime || 1)));
  }
}
