// The live plot (canvas 2D): one channel over the last few seconds, the generated
// output against the captured mean cycle, in report units (degrees for rotations).

const COLORS = { generated: "#e07020", captured: "rgba(58, 110, 165, 0.55)", axis: "#667", grid: "#dde" };
// The captured cycle is drawn wide under the generated output: where the fit is good they overlap.
const WIDTHS = { generated: 1.5, captured: 5 };

export class LivePlot {
  /** @param {HTMLCanvasElement} canvas  @param {number} seconds  width of the time window, s */
  constructor(canvas, seconds = 4) {
    this.canvas = canvas;
    this.seconds = seconds;
    this.label = "";
    this.unit = "";
    this.samples = []; // [t s, generated, captured] in report units
  }

  /** Starts over on channel `label` (values in `unit`). */
  setChannel(label, unit) {
    this.label = label;
    this.unit = unit;
    this.samples = [];
  }

  /** Adds the values at time `t`, s (report units; captured may be NaN: no capture). */
  push(t, generated, captured) {
    this.samples.push([t, generated, captured]);
    const start = t - this.seconds;
    let drop = 0;
    while (drop < this.samples.length && this.samples[drop][0] < start) drop += 1;
    if (drop > 256) this.samples.splice(0, drop); // amortised: splice rarely
  }

  draw() {
    const { canvas } = this;
    const ctx = canvas.getContext("2d");
    const w = (canvas.width = canvas.clientWidth * devicePixelRatio);
    const h = (canvas.height = canvas.clientHeight * devicePixelRatio);
    if (w === 0 || h === 0) return;
    ctx.scale(devicePixelRatio, devicePixelRatio);
    const cw = canvas.clientWidth;
    const ch = canvas.clientHeight;
    ctx.clearRect(0, 0, cw, ch);
    const end = this.samples.length ? this.samples[this.samples.length - 1][0] : 0;
    const shown = this.samples.filter(([t]) => t >= end - this.seconds);
    const values = shown.flatMap(([, g, c]) => [g, c]).filter(Number.isFinite);
    let lo = Math.min(...values);
    let hi = Math.max(...values);
    if (!(hi > lo)) [lo, hi] = [(lo || 0) - 1, (hi || 0) + 1];
    const pad = 0.08 * (hi - lo);
    [lo, hi] = [lo - pad, hi + pad];
    const left = 52;
    const x = (t) => left + ((t - (end - this.seconds)) / this.seconds) * (cw - left - 8);
    const y = (v) => 8 + ((hi - v) / (hi - lo)) * (ch - 28);
    ctx.font = "11px system-ui, sans-serif";
    ctx.strokeStyle = COLORS.grid;
    ctx.fillStyle = COLORS.axis;
    ctx.lineWidth = 1;
    for (const v of [lo + pad, (lo + hi) / 2, hi - pad]) {
      ctx.beginPath();
      ctx.moveTo(left, y(v));
      ctx.lineTo(cw - 8, y(v));
      ctx.stroke();
      ctx.fillText(v.toFixed(1), 4, y(v) + 4);
    }
    ctx.fillText(`${this.label} (${this.unit}), last ${this.seconds} s`, left, ch - 6);
    for (const [index, name] of [
      [2, "captured"],
      [1, "generated"],
    ]) {
      ctx.strokeStyle = COLORS[name];
      ctx.lineWidth = WIDTHS[name];
      ctx.beginPath();
      let drawing = false;
      for (const s of shown) {
        if (!Number.isFinite(s[index])) {
          drawing = false;
          continue;
        }
        if (drawing) ctx.lineTo(x(s[0]), y(s[index]));
        else ctx.moveTo(x(s[0]), y(s[index]));
        drawing = true;
      }
      ctx.stroke();
    }
    const legend = [
      ["generated", "generated output"],
      ["captured", "captured mean cycle"],
    ];
    legend.forEach(([name, text], i) => {
      const width = ctx.measureText(text).width;
      ctx.fillStyle = COLORS[name];
      ctx.fillRect(cw - width - 34, 12 + 16 * i, 18, WIDTHS[name]);
      ctx.fillStyle = COLORS.axis;
      ctx.fillText(text, cw - width - 10, 17 + 16 * i);
    });
  }
}
