// The read-only panels: what inspect says about the clip, and the fit's period and errors.

function rows(list, entries) {
  list.replaceChildren(
    ...entries.flatMap(([term, value, id]) => {
      const dt = Object.assign(document.createElement("dt"), { textContent: term });
      const dd = document.createElement("dd");
      if (value instanceof Node) dd.append(value);
      else dd.textContent = value;
      if (id) dd.id = id;
      return [dt, dd];
    }),
  );
}

/** Fills `list` (a <dl>) with the clip's inspect summary (the JSON of `cpgmotion inspect`). */
export function showInspect(list, name, inspect) {
  if (!inspect) {
    rows(list, [["clip", `${name}: a model file, no capture`]]);
    return;
  }
  const [start, end] = inspect.segment;
  const found = Object.entries(inspect.roles ?? {});
  const roles = document.createElement("details");
  roles.append(
    Object.assign(document.createElement("summary"), { textContent: `${found.length} found` }),
    found.map(([role, joint]) => `${role}=${joint}`).join(", "),
  );
  rows(list, [
    ["clip", name, "clip-name"],
    [
      "frames",
      `${inspect.frames} at ${+inspect.fps.toFixed(3)} fps (${inspect.duration.toFixed(2)} s), ${inspect.joints.length} joints${inspect.t_pose ? ", T-pose dropped" : ""}`,
    ],
    ["segment", `${start.toFixed(2)} to ${end.toFixed(2)} s`],
    ["period", `${inspect.period.toFixed(4)} s`, "inspect-period"],
    ["cycles", `${inspect.cycles}, periodicity ${inspect.periodicity.toFixed(2)}`],
    ["verdict", `${inspect.cyclic ? "cyclic" : "not cyclic"}: ${inspect.reason}`, "verdict"],
    ["roles", roles],
  ]);
}

/**
 * Fills `list` with the model's period and fit errors (report units: degrees for
 * rotations); `flexion` maps hip and knee roles to their channel (index).
 */
export function showFit(list, info, fitMs, flexion) {
  const r = info.report;
  const rotations = r.channels.filter((c) => c.unit === "deg");
  const sorted = rotations.map((c) => c.rms_error).sort((a, b) => a - b);
  const median = sorted.length ? sorted[Math.floor(sorted.length / 2)] : NaN;
  const worst = rotations.reduce((w, c) => (w && w.rms_error >= c.rms_error ? w : c), null);
  const entries = [
    ["period", `${r.period.toFixed(4)} s`, "model-period"],
    ["network", `${r.network_period.toFixed(4)} s at stiffness ${r.stiffness.toFixed(3)} 1/s²`],
    [
      "fit",
      `${r.method}, harmonics ${r.harmonics}${fitMs === null ? " (loaded)" : `, ${fitMs.toFixed(0)} ms in the page`}`,
    ],
    [
      "rms error",
      `median ${median.toFixed(3)}°, worst ${worst ? `${worst.rms_error.toFixed(3)}° (${worst.name})` : "-"}`,
    ],
  ];
  for (const [role, index] of Object.entries(flexion)) {
    const c = r.channels[index];
    if (c) {
      entries.push([
        role,
        `${c.name} ${c.rms_error.toFixed(3)}° (Fourier ${c.fourier_rms_error.toFixed(3)}°, variability ${c.variability.toFixed(3)}°)`,
      ]);
    }
  }
  rows(list, entries);
}
