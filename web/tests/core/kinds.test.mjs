// Every Error the wasm core throws has a `kind` to branch on: "file" for a file's
// content (named, with its line where there is one), "invalid" for an argument or a
// control, "not_cyclic" for a clip without a usable cycle; the message is the one line.

import { test } from "node:test";
import assert from "node:assert/strict";
import { core, thrown, TINY_BVH } from "./support.mjs";

/** The kind and message of the Error `fn` throws. */
function failure(fn) {
  const e = thrown(fn);
  assert.ok(!e.message.includes("\n"), `not one line: ${JSON.stringify(e.message)}`);
  return { kind: e.kind, message: e.message };
}

let fitted;
function model() {
  fitted ??= core.Model.fit(core.Clip.syntheticWalk(), "auto", false);
  return fitted;
}

test("a malformed or invalid file is a file error naming the file", () => {
  let e = failure(() => core.Model.fromJson('{"format": "cpgmotion-model",\n oops', "bad.json"));
  assert.equal(e.kind, "file");
  assert.match(e.message, /^bad\.json:2: /);
  e = failure(() => core.Model.fromJson("{}", "empty.json"));
  assert.equal(e.kind, "file");
  assert.match(e.message, /^empty\.json: invalid model: format: missing/);
  // A value the network's own check refuses is still the file's fault.
  e = failure(() => core.Model.fromJson(model().toJson().replace('"stiffness": ', '"stiffness": -'), "neg.json"));
  assert.deepEqual([e.kind, /^neg\.json: invalid model: network: invalid stiffness/.test(e.message)], ["file", true]);
  e = failure(() => core.Clip.fromBvh(TINY_BVH.replace("1 2 4 0", "1 2 abc 0"), "walk.bvh"));
  assert.equal(e.kind, "file");
  assert.match(e.message, /^walk\.bvh:20: /);
});

test("a bad control or argument is invalid", () => {
  const p = new core.Player(model(), null, 1, 0);
  for (const [fn, pattern] of [
    [() => p.setSpeed(0, 9, 0), /^invalid speed: 9 \(must be a factor from 0\.5 to 2/],
    [() => p.setTonic(0, "toes", 1, 1, 0), /^unknown controller or group `toes`/],
    [() => p.setNoise(0, "loud"), /^invalid noise `loud`/],
    [() => p.setBlend(0, 1, 1), /needs a second model/],
    [() => p.rotations(5), /^character 5 out of range \(the player has 1\)$/],
    [() => p.advance(NaN), /^invalid frame time: NaN/],
    [() => new core.Player(model(), null, 0, 0), /^0 characters/],
    [() => new core.Player(model(), {}, 1, 0), /^blendWith is not a Model/],
    [() => core.Model.fit(core.Clip.syntheticWalk(), "9", false), /harmonics/],
    [() => core.measurePeriod(new Float64Array(5), 2, 0.01), /^5 values do not fill frames of 2 columns$/],
  ]) {
    const e = failure(fn);
    assert.equal(e.kind, "invalid", e.message);
    assert.match(e.message, pattern);
  }
});

test("a clip without a usable cycle is not_cyclic", () => {
  let e = failure(() => core.Model.fit(core.Clip.fromBvh(TINY_BVH, "tiny.bvh"), "auto", false));
  assert.equal(e.kind, "not_cyclic");
  assert.match(e.message, /^the clip is not cyclic: /);
  const oneFrame = TINY_BVH.replace("Frames: 2", "Frames: 1").replace("1 2 4 0 0 0 0 0 0\n", "");
  e = failure(() => core.Clip.fromBvh(oneFrame, "one.bvh").inspect());
  assert.deepEqual(e, { kind: "not_cyclic", message: "one.bvh: clip too short: 1 frame (the analysis needs 2)" });
});
