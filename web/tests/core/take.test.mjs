// The viewer's export: a take recorded from the live player (one frame per advance)
// reads back through Clip.fromBvh with the frames, skeleton and poses recorded.

import { test } from "node:test";
import assert from "node:assert/strict";
import { core } from "./support.mjs";

test("a recorded take reads back with the frames recorded, on the model's skeleton", () => {
  const model = core.Model.fit(core.Clip.syntheticWalk(), "auto", false);
  const player = new core.Player(model, null, 2, 5);
  player.advance(0.3); // recording starts mid-way, from the pose now
  player.setSpeed(0, 1.3, 0.5);
  player.startRecording(30);
  const roots = [Array.from(player.rootPosition(0))];
  const rotations = [player.rotations(0)];
  for (let f = 1; f < 45; f++) {
    player.advance(1 / 30);
    roots.push(Array.from(player.rootPosition(0)));
    rotations.push(player.rotations(0));
  }
  const take = core.Clip.fromBvh(player.takeBvh(), "take.bvh");
  assert.equal(take.frames, 45);
  assert.ok(Math.abs(take.fps - 30) < 1e-9, `fps ${take.fps}`);
  assert.deepStrictEqual(take.jointNames(), model.jointNames());
  assert.deepStrictEqual(Array.from(take.parents()), Array.from(model.parents()));
  assert.deepStrictEqual(Array.from(take.offsets()), Array.from(model.offsets()));
  for (let f = 0; f < 45; f++) {
    assert.deepStrictEqual(Array.from(take.rootPosition(f)), roots[f], `root of frame ${f}`);
    // The same rotation back from the BVH angles (a quaternion or its negative).
    const q = take.localRotations(f);
    for (let j = 0; j < q.length / 4; j++) {
      const dot = [0, 1, 2, 3].reduce((s, k) => s + q[4 * j + k] * rotations[f][4 * j + k], 0);
      assert.ok(Math.abs(Math.abs(dot) - 1) < 1e-9, `frame ${f} joint ${j}: |dot| ${Math.abs(dot)}`);
    }
  }
  // The take goes on growing; a new recording starts afresh.
  player.advance(1 / 30);
  assert.equal(core.Clip.fromBvh(player.takeBvh(), "take.bvh").frames, 46);
  player.startRecording(60);
  assert.equal(core.Clip.fromBvh(player.takeBvh(), "take.bvh").frames, 1);
});

test("the played period follows the speed: measurePeriod of a played hip", () => {
  const model = core.Model.fit(core.Clip.syntheticWalk(), "auto", false);
  const player = new core.Player(model, null, 2, 0);
  player.setSpeed(1, 1.5, 0);
  const hip = model.channelNames().indexOf("LeftUpLeg.rx");
  const dt = 1 / 120;
  const series = [[], []];
  for (let f = 0; f < 12 / dt; f++) {
    player.advance(dt);
    for (const ch of [0, 1]) series[ch].push(player.outputs(ch)[hip]);
  }
  // Past the speed filter's settling (3 s).
  const steady = (s) => Float64Array.from(s.slice(3 / dt));
  const [p1, p15] = series.map((s) => core.measurePeriod(steady(s), 1, dt));
  assert.ok(Math.abs(p1 - model.period) / model.period < 0.005, `period ${p1} vs the model's ${model.period}`);
  assert.ok(Math.abs(p15 - model.period / 1.5) / (model.period / 1.5) < 0.005, `period ${p15} at 1.5x`);
});
