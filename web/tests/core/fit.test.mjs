// Fitting in wasm is fitting natively: the model file of a clip fitted in the page is the
// native one (all but the timings and the clip's name), paper mode is the paper's setting,
// and progress is reported per channel.

import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import path from "node:path";
import { core, mocap, noMocap, noVenv, repo, runVenv } from "./support.mjs";

/** A model file's content without what legitimately differs: timings and the clip's name. */
function comparable(text) {
  const m = JSON.parse(text);
  delete m.source.file;
  delete m.report.setup_time;
  delete m.report.fit_time;
  for (const c of m.report.channels) delete c.fit_time;
  return m;
}

/** The model file of `cpgmotion.fit(CLIP_EXPR, ARGS)` through the Python binding. */
function nativeModel(clipExpr, args = "") {
  const code = `from cpgmotion import fit, read_bvh\nfrom cpgmotion._native import synthetic_walk\nprint(fit(${clipExpr}${args}).to_json())`;
  return runVenv("python", ["-c", code]);
}

test("the embedded walk fitted in wasm is the natively fitted model", { skip: noVenv() }, () => {
  const calls = [];
  const clip = core.Clip.syntheticWalk();
  const model = core.Model.fit(clip, "auto", false, (done, total) => calls.push([done, total]));
  assert.deepStrictEqual(comparable(model.toJson()), comparable(nativeModel("synthetic_walk()")));
  // Progress: once per channel, in order, ending at the total.
  const total = model.channelNames().length;
  assert.deepStrictEqual(
    calls,
    Array.from({ length: total }, (_, i) => [i + 1, total]),
  );
  const report = JSON.parse(model.report());
  assert.equal(report.channels.length, total);
  assert.ok(report.fit_time > 0, "the fit is timed with performance.now()");
  assert.equal(JSON.parse(model.toJson()).source.file, "demo_walk.bvh");
});

test("a real walk fitted in wasm is the natively fitted model", { skip: noVenv() || noMocap() }, () => {
  const file = path.join(mocap, "walk/cmu_02_01_walk.bvh");
  const clip = core.Clip.fromBvh(readFileSync(file, "utf8"), "cmu_02_01_walk.bvh");
  const model = core.Model.fit(clip, "auto", false);
  assert.deepStrictEqual(comparable(model.toJson()), comparable(nativeModel(`read_bvh(${JSON.stringify(file)})`)));
  assert.ok(Math.abs(model.period - JSON.parse(clip.inspect()).period) < 1e-12);
});

/** Modes of each channel the paper's setting moves, by role: the seven hinges, and the elbows. */
const PAPER_MODES = {
  hip_l: 2,
  hip_r: 2,
  knee_l: 2,
  knee_r: 2,
  pelvis: 2,
  shoulder_l: 2,
  shoulder_r: 2,
  elbow_l: 1,
  elbow_r: 1,
};

/** Variance of an array of numbers. */
function variance(values) {
  const mean = values.reduce((a, b) => a + b, 0) / values.length;
  return values.reduce((a, v) => a + (v - mean) ** 2, 0) / values.length;
}

/** The paper-mode column (hips, knees: hip_l hip_r knee_l knee_r, degrees) of docs/fitting.md's table for `clip`. */
function documentedPaperErrors(clip) {
  const doc = path.join(repo, "docs/fitting.md");
  const row = readFileSync(doc, "utf8")
    .split("\n")
    .find((line) => line.includes(`\`${clip}\``));
  assert.ok(row, `${doc}: no row for ${clip} in the table of what was measured`);
  const cells = row.split("|").map((cell) => cell.trim());
  const errors = cells[cells.length - 2].split(/\s+/).map(Number);
  assert.equal(errors.length, 4, `${doc}: the paper-mode cell of ${clip} is "${cells[cells.length - 2]}"`);
  return errors;
}

const needs = () => noVenv() || noMocap();

test(
  "a real walk fitted in wasm in paper mode moves the paper's hinges with two modes, as natively",
  { skip: needs() },
  () => {
    const file = path.join(mocap, "walk/cmu_02_01_walk.bvh");
    const clip = core.Clip.fromBvh(readFileSync(file, "utf8"), "cmu_02_01_walk.bvh");
    const paper = core.Model.fit(clip, "auto", true);
    const text = paper.toJson();
    assert.deepStrictEqual(
      comparable(text),
      comparable(nativeModel(`read_bvh(${JSON.stringify(file)})`, ", paper=True")),
    );
    const m = JSON.parse(text);
    const report = m.report;
    assert.equal(report.harmonics, "paper");
    assert.deepStrictEqual(
      m.network.controllers.map((c) => c.name),
      ["hip_l", "hip_r", "knee_l", "knee_r", "pelvis", "shoulder_l", "shoulder_r"],
    );
    // Each role's joint moves about its main axis: of its three rotation-vector channels,
    // the one whose mean cycle varies most.
    const byName = new Map(m.channels.map((ch, c) => [ch.name, c]));
    const moved = new Map();
    for (const [role, modes] of Object.entries(PAPER_MODES)) {
      const joint = m.roles[role];
      assert.ok(joint, `the walk has no ${role}: roles ${JSON.stringify(m.roles)}`);
      const axes = ["rx", "ry", "rz"].map((a) => byName.get(`${joint}.${a}`));
      const spread = (c) => variance(m.channels[c].mean_cycle);
      const main = axes.reduce((best, c) => (spread(c) > spread(best) ? c : best));
      moved.set(main, { role, modes });
    }
    assert.equal(moved.size, Object.keys(PAPER_MODES).length);
    m.channels.forEach((ch, c) => {
      const modes = moved.get(c)?.modes ?? 0;
      assert.equal(
        ch.phases.length,
        modes,
        `${ch.name}: ${ch.phases.length} modes, the paper's setting gives it ${modes}`,
      );
      assert.equal(ch.coefficients.length, modes + 1, `${ch.name}: ${ch.coefficients.length} coefficients`);
      assert.equal(report.channels[c].harmonics, modes, `${ch.name}: the report's modes`);
      if (modes === 0) {
        // Every other channel holds its mean cycle's mean.
        const mean = ch.mean_cycle.reduce((a, b) => a + b, 0) / ch.mean_cycle.length;
        const held = ch.coefficients[0];
        assert.ok(Math.abs(held - mean) <= 1e-12 * (1 + Math.abs(mean)), `${ch.name}: held at ${held}, mean ${mean}`);
      }
    });
    // Each hinge is driven by its own controller; each elbow by its shoulder's (the paper's
    // elbow proportional to the shoulder).
    for (const [c, { role }] of moved) {
      const driver = role.startsWith("elbow") ? role.replace("elbow", "shoulder") : role;
      assert.equal(m.channels[c].controller, driver, `${m.channels[c].name} (${role})`);
    }
    // The hip and knee flexions' errors are the figures docs/fitting.md states for this
    // clip (to their two decimals), and two modes cost at most the documented worst of
    // 1.38 times the best two-harmonic Fourier series.
    const documented = documentedPaperErrors("cmu_02_01");
    ["hip_l", "hip_r", "knee_l", "knee_r"].forEach((role, i) => {
      const c = [...moved].find(([, v]) => v.role === role)[0];
      const line = report.channels[c];
      assert.equal(line.unit, "deg");
      const { name, rms_error: error, fourier_rms_error: fourier } = line;
      assert.equal(error.toFixed(2), documented[i].toFixed(2), `${name} (${role}): RMS error ${error} deg`);
      assert.ok(
        error <= 1.38 * fourier,
        `${name} (${role}): RMS error ${error} deg, ${error / fourier} x Fourier's ${fourier}`,
      );
    });
  },
);

test("a model's arrays have their documented shapes", () => {
  const model = core.Model.fit(core.Clip.syntheticWalk(), "2", false);
  const joints = model.jointNames().length;
  const channels = model.channelNames();
  assert.equal(channels.length, 3 * joints + 4);
  assert.deepStrictEqual(channels.slice(-4), ["root.height", "root.sway", "root.forward_speed", "root.heading_rate"]);
  assert.equal(model.meanCycle().length, model.phaseSamples * channels.length);
  assert.equal(model.offsets().length, 3 * joints);
  assert.equal(model.parents()[0], -1);
  assert.ok(model.period > 1 && model.period < 1.2, `period ${model.period}`);
});

test("an exception in the progress callback is rethrown and the core goes on", () => {
  const clip = core.Clip.syntheticWalk();
  const boom = new Error("stop at channel 3");
  const e = (() => {
    try {
      core.Model.fit(clip, "auto", false, (done) => {
        if (done === 3) throw boom;
      });
    } catch (err) {
      return err;
    }
  })();
  assert.equal(e, boom);
  assert.ok(core.Model.fit(clip, "1", false).channelNames().length > 0);
});
