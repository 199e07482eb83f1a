// What the page shows of a model, read once: the core's model view (controllers and
// their fitted tonic, each channel's report unit and factor, each role's main channel,
// the roles listed), the fit report and the clip's mean cycle.

/**
 * @param {Model} model  the core's model
 * @returns {{controllers: {name, tonic}[], channels: string[],
 *   units: string[], factors: number[], mainChannels: Object<string, number>,
 *   flexionRoles: string[], roles: Object<string, string>, report, meanCycle: Float64Array,
 *   phaseSamples: number}}
 *   units and factors: report units per channel and the factor from model units to them;
 *   mainChannels: role -> the channel the fit report names for it; roles: role -> joint name
 */
export function describeModel(model) {
  const view = JSON.parse(model.view());
  return {
    controllers: view.controllers,
    channels: view.channels.map((c) => c.name),
    units: view.channels.map((c) => c.unit),
    factors: view.channels.map((c) => c.factor),
    mainChannels: view.main_channels,
    flexionRoles: view.flexion_roles,
    roles: view.roles,
    report: JSON.parse(model.report()),
    meanCycle: model.meanCycle(),
    phaseSamples: model.phaseSamples,
  };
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
