// A clip read in wasm reports what the CLI reports: `Clip.inspect()` is the JSON of
// `cpgmotion inspect --json`, and its poses are the native forward kinematics' bits.

import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import path from "node:path";
import { core, hex, mocap, noMocap, noVenv, runVenv } from "./support.mjs";

const needs = () => noVenv() || noMocap();

for (const rel of ["walk/cmu_02_01_walk.bvh", "noncyclic/cmu_62_07_hammering_nearly_static.bvh"]) {
  test(`${rel} inspects in wasm as \`cpgmotion inspect --json\` does`, { skip: needs() }, () => {
    const file = path.join(mocap, rel);
    const clip = core.Clip.fromBvh(readFileSync(file, "utf8"), path.basename(file));
    const native = JSON.parse(runVenv("cpgmotion", ["inspect", file, "--json"]));
    const wasm = JSON.parse(clip.inspect());
    assert.deepStrictEqual(wasm, native);
    assert.deepStrictEqual(Object.keys(wasm), Object.keys(native));
    assert.equal(clip.frames, native.frames);
    assert.equal(clip.fps, native.fps);
    assert.equal(clip.duration, native.duration);
    assert.deepStrictEqual(clip.jointNames(), native.joints);
  });
}

test("the embedded walk inspects as the Python binding's synthetic walk", { skip: noVenv() }, () => {
  const code = "import json; from cpgmotion._native import synthetic_walk; print(json.dumps(synthetic_walk().inspect()))";
  const native = JSON.parse(runVenv("python", ["-c", code]));
  const wasm = JSON.parse(core.Clip.syntheticWalk().inspect());
  assert.deepStrictEqual(wasm, native);
  assert.equal(wasm.cyclic, true);
});

test("a real clip's skeleton and forward kinematics are the native bits", { skip: needs() }, () => {
  const file = path.join(mocap, "walk/cmu_02_01_walk.bvh");
  const clip = core.Clip.fromBvh(readFileSync(file, "utf8"), "walk.bvh");
  const frames = [0, 100, clip.frames - 1];
  const code = [
    "import json, sys",
    "from cpgmotion import read_bvh",
    `m = read_bvh(${JSON.stringify(file)})`,
    "w = m.world_positions()",
    `print(json.dumps({"world": [w[f].tobytes().hex() for f in ${JSON.stringify(frames)}],`,
    '  "offsets": m.offsets.tobytes().hex(), "parents": list(m.parents)}))',
  ].join("\n");
  const native = JSON.parse(runVenv("python", ["-c", code]));
  frames.forEach((f, i) => assert.equal(hex(clip.worldPositions(f)), native.world[i], `frame ${f}`));
  assert.equal(hex(clip.offsets()), native.offsets);
  assert.deepStrictEqual(Array.from(clip.parents()), native.parents);
  // The clip's own rotations and root give the same world positions (within rounding).
  const q = clip.localRotations(100);
  assert.equal(q.length, 4 * clip.jointNames().length);
  for (let j = 0; j < q.length / 4; j++) {
    const norm = Math.hypot(q[4 * j], q[4 * j + 1], q[4 * j + 2], q[4 * j + 3]);
    assert.ok(Math.abs(norm - 1) < 1e-12, `joint ${j} quaternion norm ${norm}`);
  }
  assert.deepStrictEqual(Array.from(clip.rootPosition(100)), Array.from(clip.worldPositions(100).slice(0, 3)));
});
