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
  const code =
    "import json; from cpgmotion._native import synthetic_walk; print(json.dumps(synthetic_walk().inspect()))";
  const native = JSON.parse(runVenv("python", ["-c", code]));
  const wasm = JSON.parse(core.Clip.syntheticWalk().inspect());
  assert.deepStrictEqual(wasm, native);
  assert.equal(wasm.cyclic, true);
});

/** The Hamilton product a * b of quaternions x y z w (a's rotation after b's). */
function qmul([ax, ay, az, aw], [bx, by, bz, bw]) {
  return [
    aw * bx + ax * bw + ay * bz - az * by,
    aw * by - ax * bz + ay * bw + az * bx,
    aw * bz + ax * by - ay * bx + az * bw,
    aw * bw - ax * bx - ay * by - az * bz,
  ];
}

/** The vector v rotated by the unit quaternion q (x y z w). */
function rotate([x, y, z, w], v) {
  // v + 2 w (u x v) + 2 u x (u x v), u the vector part.
  const t = [2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])];
  return [
    v[0] + w * t[0] + (y * t[2] - z * t[1]),
    v[1] + w * t[1] + (z * t[0] - x * t[2]),
    v[2] + w * t[2] + (x * t[1] - y * t[0]),
  ];
}

/**
 * World positions (n_joints * 3) composed down the chain from the clip's own local
 * rotations, root position and offsets: each joint at its parent's world position plus
 * the parent's world rotation applied to its offset (BVH's convention).
 */
function composeChain(clip, frame) {
  const parents = clip.parents();
  const offsets = clip.offsets();
  const q = clip.localRotations(frame);
  const rotation = [];
  const position = [];
  for (let j = 0; j < parents.length; j++) {
    const local = Array.from(q.slice(4 * j, 4 * j + 4));
    const p = parents[j];
    if (p < 0) {
      position.push(Array.from(clip.rootPosition(frame)));
      rotation.push(local);
    } else {
      const offset = rotate(rotation[p], Array.from(offsets.slice(3 * j, 3 * j + 3)));
      position.push(position[p].map((x, k) => x + offset[k]));
      rotation.push(qmul(rotation[p], local));
    }
  }
  return position.flat();
}

/** Doubles from hex of their little-endian bytes (numpy's tobytes().hex()). */
const fromHex = (text) => {
  const bytes = Buffer.from(text, "hex");
  return new Float64Array(bytes.buffer, bytes.byteOffset, bytes.length / 8);
};

test("a real clip's skeleton and forward kinematics are the native bits", { skip: needs() }, (t) => {
  const file = path.join(mocap, "walk/cmu_02_01_walk.bvh");
  const clip = core.Clip.fromBvh(readFileSync(file, "utf8"), "walk.bvh");
  const frames = [0, 1, 37, 100, 211, Math.floor(clip.frames / 2), clip.frames - 1];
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
  // The clip's own rotations, root and offsets, composed down the chain here, put every
  // joint where the native forward kinematics does, to rounding: the error of a few
  // dozen products of doubles, far below any visible motion (the figure is ~24 units tall).
  const joints = clip.jointNames().length;
  const tolerance = 1e-11;
  let worst = 0;
  frames.forEach((f, i) => {
    const q = clip.localRotations(f);
    assert.equal(q.length, 4 * joints);
    for (let j = 0; j < joints; j++) {
      const norm = Math.hypot(q[4 * j], q[4 * j + 1], q[4 * j + 2], q[4 * j + 3]);
      assert.ok(Math.abs(norm - 1) < 1e-12, `frame ${f}: joint ${j} quaternion norm ${norm}`);
    }
    const composed = composeChain(clip, f);
    const world = fromHex(native.world[i]);
    assert.equal(composed.length, world.length);
    assert.deepStrictEqual(composed.slice(0, 3), Array.from(world.slice(0, 3)), `frame ${f}: the root`);
    for (let j = 0; j < joints; j++) {
      const off = Math.hypot(...[0, 1, 2].map((k) => composed[3 * j + k] - world[3 * j + k]));
      assert.ok(off < tolerance, `frame ${f}: ${clip.jointNames()[j]} composed ${off} units from its world position`);
      worst = Math.max(worst, off);
    }
  });
  t.diagnostic(`composed chain: worst ${worst.toExponential(2)} units from the native world positions`);
});
