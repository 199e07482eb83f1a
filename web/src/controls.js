// The controls panel: sliders, selects and checkboxes of index.html, read as one set of
// values. A user's change and a test's `set(name, value)` go through the same handler.

/** The tonic groups with sliders (c1 and c2 each), and the controller whose fitted tonic they start from. */
export const TONIC_GROUPS = { hips: "hip_l", knees: "knee_l", arms: "shoulder_l" };

/** Control name -> [element id, kind]; kinds: range and number (numbers), select (text), check (boolean). */
const ELEMENTS = {
  speed: ["speed", "range"],
  ...Object.fromEntries(
    Object.keys(TONIC_GROUPS).flatMap((g) => [
      [`${g}.c1`, [`${g}-c1`, "range"]],
      [`${g}.c2`, [`${g}-c2`, "range"]],
    ]),
  ),
  noise: ["noise", "range"],
  noiseCalibrated: ["noise-calibrated", "check"],
  blend: ["blend", "range"],
  blendTime: ["blend-time", "range"],
  pushController: ["push-controller", "select"],
  pushTheta: ["push-theta", "number"],
  plotChannel: ["plot-channel", "select"],
  inPlace: ["in-place", "check"],
  footLock: ["foot-lock", "check"],
  crowd: ["crowd", "check"],
  crowdCount: ["crowd-count", "number"],
};

export class ControlPanel {
  /** @param {(name: string, values: object) => any} onChange  called after each change (may return a promise) */
  constructor(onChange) {
    this.onChange = onChange;
    this.elements = {};
    for (const [name, [id, kind]] of Object.entries(ELEMENTS)) {
      const element = document.getElementById(id);
      this.elements[name] = { element, kind };
      const event = kind === "range" ? "input" : "change";
      element.addEventListener(event, () => this.changed(name));
    }
    this.showValues();
  }

  read(name) {
    const { element, kind } = this.elements[name];
    if (kind === "check") return element.checked;
    if (kind === "select") return element.value;
    return Number(element.value);
  }

  /** Every control's value: speed, tonic {group: [c1, c2]}, noise (0..1 or "calibrated"), blend, blendTime, ... */
  values() {
    const tonic = Object.fromEntries(
      Object.keys(TONIC_GROUPS).map((g) => [g, [this.read(`${g}.c1`), this.read(`${g}.c2`)]]),
    );
    return {
      speed: this.read("speed"),
      tonic,
      noise: this.read("noiseCalibrated") ? "calibrated" : this.read("noise"),
      blend: this.read("blend"),
      blendTime: this.read("blendTime"),
      pushController: this.read("pushController"),
      pushTheta: this.read("pushTheta"),
      plotChannel: this.read("plotChannel"),
      inPlace: this.read("inPlace"),
      footLock: this.read("footLock"),
      crowd: this.read("crowd"),
      crowdCount: this.read("crowdCount"),
    };
  }

  write(name, value) {
    const { element, kind } = this.elements[name];
    if (kind === "check") element.checked = Boolean(value);
    else element.value = String(value);
  }

  /**
   * Sets a control as a user would and runs its handler; `noise` also takes "calibrated"
   * and "off". Throws for an unknown name or a value the control cannot hold.
   */
  set(name, value) {
    if (name === "noise" && (value === "calibrated" || value === "off")) {
      this.write("noiseCalibrated", value === "calibrated");
      if (value === "off") this.write("noise", 0);
      return this.changed(value === "calibrated" ? "noiseCalibrated" : "noise");
    }
    const control = this.elements[name];
    if (!control) throw new Error(`no control "${name}" (controls: ${Object.keys(this.elements).join(", ")})`);
    this.write(name, value);
    if (control.kind !== "check" && this.read(name) !== (control.kind === "select" ? String(value) : Number(value))) {
      throw new Error(`control "${name}" cannot take ${JSON.stringify(value)} (it holds ${this.read(name)})`);
    }
    if (name === "noise") this.write("noiseCalibrated", false);
    return this.changed(name);
  }

  changed(name) {
    this.showValues();
    return this.onChange(name, this.values());
  }

  /** Puts every control to `values` (same shape as values(), partial) without running handlers. */
  reset({ speed = 1, tonic = {}, noise = 0, blend = 0 } = {}) {
    this.write("speed", speed);
    for (const g of Object.keys(TONIC_GROUPS)) {
      const [c1, c2] = tonic[g] ?? [1, 1];
      this.write(`${g}.c1`, c1);
      this.write(`${g}.c2`, c2);
    }
    this.write("noise", noise === "calibrated" ? 0 : noise);
    this.write("noiseCalibrated", noise === "calibrated");
    this.write("blend", blend);
    this.showValues();
  }

  /** Replaces the options of select `name` with `options` ([value, label]), selecting `selected`. */
  setOptions(name, options, selected) {
    const { element } = this.elements[name];
    element.replaceChildren(...options.map(([value, label]) => new Option(label, value, false, value === selected)));
  }

  /** Limits slider `name` to [min, max] (its value kept inside). */
  setRange(name, min, max) {
    const { element } = this.elements[name];
    Object.assign(element, { min: String(min), max: String(max) });
    this.showValues();
  }

  /** Enables the blend sliders once a second model is loaded. */
  enableBlend(enabled) {
    document.getElementById("blend-controls").disabled = !enabled;
  }

  showValues() {
    for (const [name, { element, kind }] of Object.entries(this.elements)) {
      if (kind !== "range") continue;
      const output = element.parentElement.querySelector("output");
      if (!output) continue;
      const v = Number(element.value);
      output.textContent =
        name === "speed" ? `${v.toFixed(2)}x` : name === "blendTime" ? `${v.toFixed(1)} s` : v.toFixed(2);
    }
  }
}
