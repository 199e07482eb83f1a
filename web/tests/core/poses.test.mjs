// The wasm core plays a model fitted through the Python binding bit for bit as the
// native core does: same model file, controls and seed give the same rotations, root
// positions and outputs (compared as exact hex of the doubles, no tolerance), and the
// recorded take is the same BVH text as `synth_take`.

import { test } from "node:test";
import assert from "node:assert/strict";
import path from "node:path";
import { core, hex, mocap, noMocap, noVenv, runVenv, repo } from "./support.mjs";

const script = path.join(repo, "web/tests/core/native_poses.py");

// Every control, on its own character; a push and a change of speed mid-way.
const CONTROLS = [
  { frame: 0, call: "set_speed", args: [0, 1.5, 1.0] },
  { frame: 0, call: "set_tonic", args: [1, "hips", 1.2, 0.8, 0.5] },
  { frame: 0, call: "set_noise", args: [2, 0.5] },
  { frame: 0, call: "set_noise", args: [3, "calibrated"] },
  { frame: 60, call: "push", args: [1, "hip_l", 0.5, -0.3] },
  { frame: 90, call: "set_speed", args: [2, 0.7, 0.0] },
  { frame: 120, call: "set_tonic", args: [0, "knee_r", 1.1, 1.3, 0.0] },
];
const BLEND = { frame: 30, call: "set_blend", args: [4, 1.0, 0.5] };

/** Plays `plan` in wasm on the model files `models` (texts); the poses as the native side's. */
function playInWasm(plan, modelTexts) {
  const models = modelTexts.map((text, i) => core.Model.fromJson(text, `model${i}.json`));
  const player = new core.Player(models[0], models[1] ?? null, plan.characters, plan.seed);
  const camel = (name) => name.replace(/_([a-z])/g, (_, c) => c.toUpperCase());
  const poses = [];
  for (let frame = 0; frame < plan.frames; frame++) {
    for (const c of plan.controls) if (c.frame === frame) player[camel(c.call)](...c.args);
    player.advance(plan.frame_time);
    const outputs = [];
    for (let ch = 0; ch < plan.characters; ch++) outputs.push(...player.outputs(ch));
    poses.push({ rotations: hex(player.allRotations()), roots: hex(player.allRootPositions()), outputs: hex(outputs) });
  }
  let take = null;
  if (plan.take) {
    const t = plan.take;
    const recorder = new core.Player(models[0], undefined, 1, t.seed);
    recorder.setSpeed(0, t.speed, 0);
    recorder.startRecording(t.fps);
    const frames = Math.max(1, Math.round(t.seconds * t.fps));
    for (let f = 1; f < frames; f++) recorder.advance(1 / t.fps);
    take = recorder.takeBvh();
  }
  return { poses, take };
}

function compare(plan) {
  const native = JSON.parse(runVenv("python", [script], JSON.stringify(plan)));
  const wasm = playInWasm(plan, native.models);
  assert.equal(wasm.poses.length, plan.frames);
  for (let f = 0; f < plan.frames; f++) {
    for (const key of ["rotations", "roots", "outputs"]) {
      if (wasm.poses[f][key] !== native.poses[f][key]) {
        assert.fail(`frame ${f}: ${key} differ between wasm and native`);
      }
    }
  }
  // The characters did play differently (the comparison is not of idle copies).
  const last = wasm.poses[plan.frames - 1].rotations;
  const perCharacter = last.length / plan.characters;
  const chunks = new Set(
    Array.from({ length: plan.characters }, (_, c) => last.slice(c * perCharacter, (c + 1) * perCharacter)),
  );
  assert.equal(chunks.size, plan.characters);
  if (plan.take) assert.equal(wasm.take, native.take, "the recorded take differs from synth_take's");
}

test("the synthetic walk plays bit for bit as natively, with every control", { skip: noVenv() }, () => {
  compare({
    models: [null],
    characters: 4,
    seed: 7,
    frame_time: 1 / 60,
    frames: 180,
    controls: CONTROLS,
    take: { seconds: 2, fps: 30, speed: 1.5, seed: 7 },
  });
});

test("a real walk blending into a march plays bit for bit as natively", { skip: noVenv() || noMocap() }, () => {
  compare({
    models: [path.join(mocap, "walk/cmu_05_01_walk.bvh"), path.join(mocap, "march/cmu_138_01_march.bvh")],
    characters: 5,
    seed: 11,
    frame_time: 1 / 60,
    frames: 180,
    controls: [...CONTROLS, BLEND],
    take: { seconds: 3, fps: 60, speed: 0.8, seed: 3 },
  });
});
