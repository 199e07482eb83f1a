// What the page needs to know about a model beyond the core's accessors, read once from
// its file (JSON) and report: roles, controllers and their fitted tonic, channel units.

const TO_DEGREES = 180 / Math.PI;

/**
 * @param {Model} model    the core's model
 * @param {string} json    its file (model.toJson() or the file loaded)
 * @returns {{roles, controllers: {name, tonic}[], channels: string[], units: string[],
 *   factors: number[], report, meanCycle: Float64Array, phaseSamples: number}}
 *   units and factors: report units per channel and the factor from model units to them
 */
export function describeModel(model, json) {
  const file = JSON.parse(json);
  const report = JSON.parse(model.report());
  const channels = model.channelNames();
  const units = report.channels.map((c) => c.unit);
  return {
    roles: file.roles ?? {},
    controllers: file.network.controllers.map(({ name, tonic }) => ({ name, tonic })),
    sourceFile: file.source?.file ?? "",
    channels,
    units,
    factors: units.map((u) => (u.startsWith("deg") ? TO_DEGREES : 1)),
    report,
    meanCycle: model.meanCycle(),
    phaseSamples: model.phaseSamples,
  };
}

/** Column `c` of the mean cycle (phaseSamples values, model units). */
export function meanColumn(info, c) {
  const width = info.channels.length;
  return Float64Array.from({ length: info.phaseSamples }, (_, s) => info.meanCycle[s * width + c]);
}

/** The mean cycle of channel `c` at `phase` (cycles; wraps), linear between samples, model units. */
export function meanCycleAt(info, c, phase) {
  const p = info.phaseSamples;
  const width = info.channels.length;
  const x = (((phase % 1) + 1) % 1) * p;
  const s = Math.floor(x);
  const f = x - s;
  const a = info.meanCycle[(s % p) * width + c];
  const b = info.meanCycle[((s + 1) % p) * width + c];
  return a + f * (b - a);
}

/** The channel of the joint playing `role` (e.g. "knee_l") that moves most in the mean cycle, or -1. */
export function roleChannel(info, role) {
  const joint = info.roles[role];
  if (!joint) return -1;
  let best = -1;
  let bestRange = -1;
  for (const axis of ["rx", "ry", "rz"]) {
    const c = info.channels.indexOf(`${joint}.${axis}`);
    if (c < 0) continue;
    const column = meanColumn(info, c);
    const range = Math.max(...column) - Math.min(...column);
    if (range > bestRange) [best, bestRange] = [c, range];
  }
  return best;
}
