// Fitting in wasm is fitting natively: the model file of a clip fitted in the page is the
// native one (all but the timings and the clip's name), and progress is reported per
// channel.

import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import path from "node:path";
import { core, mocap, noMocap, noVenv, runVenv } from "./support.mjs";

/** A model file's content without what legitimately differs: timings and the clip's name. */
function comparable(text) {
  const m = JSON.parse(text);
  delete m.source.file;
  delete m.report.setup_time;
  delete m.report.fit_time;
  for (const c of m.report.channels) delete c.fit_time;
  return m;
}

function nativeModel(clipExpr) {
  const code = `from cpgmotion import fit, read_bvh\nfrom cpgmotion._native import synthetic_walk\nprint(fit(${clipExpr}).to_json())`;
  return runVenv("python", ["-c", code]);
}

test("the embedded walk fitted in wasm is the natively fitted model", { skip: noVenv() }, () => {
  const calls = [];
  const clip = core.Clip.syntheticWalk();
  const model = core.Model.fit(clip, "auto", false, (done, total) => calls.push([done, total]));
  assert.deepStrictEqual(comparable(model.toJson()), comparable(nativeModel("synthetic_walk()")));
  // Progress: once per channel, in order, ending at the total.
  const total = model.channelNames().length;
  assert.deepStrictEqual(calls, Array.from({ length: total }, (_, i) => [i + 1, total]));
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
  const paper = core.Model.fit(clip, "auto", true);
  assert.ok(paper.channelNames().length === model.channelNames().length);
});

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
