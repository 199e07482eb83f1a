// Bad input to the wasm core: every failure is a JS Error with a one-line message
// (naming the file and line for file contents), nothing panics (the panic hook would
// write to console.error), and the objects stay usable afterwards.

import { test, beforeEach, afterEach } from "node:test";
import assert from "node:assert/strict";
import { core, thrown, TINY_BVH } from "./support.mjs";

let logged;
const consoleError = console.error;
beforeEach(() => {
  logged = [];
  console.error = (...args) => logged.push(args.join(" "));
});
afterEach(() => {
  console.error = consoleError;
  assert.deepEqual(logged, [], "the wasm core logged an error (a panic?)");
});

/** The one-line message of the Error `fn` throws, checked against `pattern`. */
function fails(fn, pattern) {
  const e = thrown(fn);
  assert.match(e.message, pattern);
  assert.ok(!e.message.includes("\n"), `not one line: ${JSON.stringify(e.message)}`);
  return e.message;
}

let fitted;
function model() {
  fitted ??= core.Model.fit(core.Clip.syntheticWalk(), "auto", false);
  return fitted;
}

test("a malformed BVH string names the file and the line", () => {
  fails(() => core.Clip.fromBvh(TINY_BVH.replace("1 2 4 0", "1 2 abc 0"), "walk.bvh"), /^walk\.bvh:20: .*abc/);
  fails(() => core.Clip.fromBvh(TINY_BVH.replace("CHANNELS 3", "CHANNELS 9"), "walk.bvh"), /^walk\.bvh:9: /);
  fails(() => core.Clip.fromBvh("", "empty.bvh"), /^empty\.bvh:1: /);
});

test("a truncated BVH string names the file and the line where it stops", () => {
  const lines = TINY_BVH.split("\n");
  fails(() => core.Clip.fromBvh(lines.slice(0, 8).join("\n"), "cut.bvh"), /^cut\.bvh:\d+: /);
  // Cut inside the last frame: the frame line has too few values.
  fails(() => core.Clip.fromBvh(TINY_BVH.slice(0, TINY_BVH.length - 12), "cut.bvh"), /^cut\.bvh:20: /);
});

test("a bad model file names the file (and the line where there is one)", () => {
  fails(() => core.Model.fromJson('{"format": "cpgmotion-model",\n oops', "bad.json"), /^bad\.json:2: /);
  fails(() => core.Model.fromJson("[1, 2]", "list.json"), /^list\.json:1: .*JSON object/);
  fails(() => core.Model.fromJson("{}", "empty.json"), /^empty\.json: .*not a cpgmotion model/);
  // A real model file with one number spoiled.
  const text = model()
    .toJson()
    .replace(/"period": [0-9.]+/, '"period": -1');
  fails(() => core.Model.fromJson(text, "spoiled.json"), /^spoiled\.json(:\d+)?: .*period/);
});

test("a clip that is not cyclic cannot be fitted, and harmonics must be auto or 1..8", () => {
  const clip = core.Clip.fromBvh(TINY_BVH, "tiny.bvh");
  fails(() => core.Model.fit(clip, "auto", false), /not cyclic/);
  fails(() => core.Model.fit(core.Clip.syntheticWalk(), "9", false), /harmonics/);
});

test("controls out of range and unknown names are refused", () => {
  const p = new core.Player(model(), null, 1, 0);
  fails(() => p.setSpeed(0, 9, 0), /^invalid speed: 9 \(must be a factor from 0\.5 to 2/);
  fails(() => p.setSpeed(0, 1.5, -1), /^invalid ramp: -1/);
  fails(() => p.setTonic(0, "hips", 0, 1, 0), /^invalid tonic c1: 0/);
  fails(() => p.setTonic(0, "toes", 1, 1, 0), /^unknown controller or group `toes` \(controllers: hip_l, /);
  fails(() => p.push(0, "hip_l", 6, 0), /^invalid push theta: 6/);
  fails(() => p.push(0, "elbow", 0.5, 0), /^unknown controller `elbow`/);
  fails(() => p.setBlend(0, 1, 1), /needs a second model/);
  fails(() => p.setNoise(0, 3), /^invalid noise: 3/);
  fails(() => p.setNoise(0, "loud"), /^invalid noise `loud` \(must be "off", "calibrated" or a number from 0 to 1\)/);
  fails(() => p.setNoise(0, true), /^invalid noise: a boolean/);
  fails(() => p.setNoise(0, {}), /^invalid noise \(must be/);
  fails(() => p.startRecording(0), /^invalid frames per second: 0/);
  fails(() => p.takeBvh(), /^no take recorded/);
  const blend = new core.Player(model(), model(), 1, 0);
  fails(() => blend.setBlend(0, 2, 1), /^invalid blend weight: 2/);
  fails(() => blend.setBlend(0, 1, 0), /^invalid blend time_constant: 0/);
  // Still playing.
  p.advance(0.5);
  assert.ok(p.time > 0.49 && p.time <= 0.5);
});

test("character and frame indices out of range are refused", () => {
  const one = new core.Player(model(), null, 1, 0);
  assert.equal(thrown(() => one.setSpeed(3, 1, 0)).message, "character 3 out of range (the player has 1)");
  fails(() => one.rotations(-1), /^character -1 out of range \(the player has 1\)$/);
  fails(() => one.outputs(1.5), /^invalid character: 1\.5 \(must be a whole number\)$/);
  fails(() => one.worldPositions(NaN), /^invalid character: NaN/);
  fails(() => one.rootPosition(1), /^character 1 out of range/);
  fails(() => one.push(2, "hip_l", 0.5, 0), /^character 2 out of range/);
  const clip = core.Clip.fromBvh(TINY_BVH, "tiny.bvh");
  fails(() => clip.localRotations(2), /^frame 2 out of range \(the clip has 2\)$/);
  fails(() => clip.worldPositions(-1), /^frame -1 out of range/);
  fails(() => clip.rootPosition(0.5), /^invalid frame: 0\.5/);
});

test("a NaN, negative or endless frame time is refused and the player goes on", () => {
  const p = new core.Player(model(), null, 2, 0);
  for (const bad of [NaN, -1, Infinity]) fails(() => p.advance(bad), /^invalid frame time: /);
  assert.equal(p.time, 0);
  p.advance(1 / 60);
  assert.ok(p.time > 0);
});

test("bad seeds, counts and second models are refused", () => {
  const m = model();
  fails(() => new core.Player(m, null, 1, -1), /^invalid seed: -1 \(must be a whole number from 0 to 2\^53\)$/);
  fails(() => new core.Player(m, null, 1, 0.5), /^invalid seed: 0\.5/);
  fails(() => new core.Player(m, null, 1, 2 ** 54), /^invalid seed: /);
  fails(() => new core.Player(m, null, 0, 0), /^0 characters \(expected 1 to 1000000\)$/);
  fails(() => new core.Player(m, null, 1.5, 0), /^1\.5 characters/);
  fails(() => new core.Player(m, {}, 1, 0), /^blendWith is not a Model/);
  fails(() => new core.Player(m, core.Clip.syntheticWalk(), 1, 0), /^blendWith is not a Model/);
  // The second model stays the page's: still usable after the player took it.
  const other = core.Model.fromJson(m.toJson(), "other.json");
  const p = new core.Player(m, other, 2, 2 ** 53);
  assert.equal(other.jointNames().length, p.jointNames().length);
  p.setBlend(1, 0.5, 0.2);
  p.advance(0.2);
});

test("measurePeriod refuses signals that are not (frames x width) finite values", () => {
  fails(() => core.measurePeriod(new Float64Array(5), 2, 0.01), /^5 values do not fill frames of 2 columns$/);
  fails(() => core.measurePeriod(new Float64Array(4), 0, 0.01), /^invalid width: 0/);
  fails(() => core.measurePeriod(new Float64Array(4), 1, NaN), /^invalid frame time: NaN/);
  fails(() => core.measurePeriod(Float64Array.of(0, NaN), 1, 0.01), /^value 1 is not finite$/);
  assert.ok(Number.isNaN(core.measurePeriod(new Float64Array(500), 1, 0.01)));
});
