// The wasm player's steering API: headings, turn rates and paths move the character the
// way the core's convention says (degrees from +z toward +x), the read-outs follow, and
// bad paths and values are JS Errors of kind "invalid" with one-line messages, the
// player usable afterwards.

import { test } from "node:test";
import assert from "node:assert/strict";
import { core, thrown } from "./support.mjs";

let fitted;
function model() {
  fitted ??= core.Model.fit(core.Clip.syntheticWalk(), "auto", false);
  return fitted;
}

const wrap = (degrees) => {
  const w = (((degrees + 180) % 360) + 360) % 360;
  return w === 0 ? 180 : w - 180;
};

function advance(player, seconds) {
  for (let i = 0; i < Math.round(seconds * 60); i++) player.advance(1 / 60);
}

test("a heading is reached, a turn rate turns at that rate, and the root travels that way", () => {
  const player = new core.Player(model(), null, 2, 1);
  advance(player, 1);
  const h0 = player.heading(0);
  player.setHeading(0, wrap(h0 + 90));
  player.setTurnRate(1, -30);
  advance(player, 5);
  assert.ok(Math.abs(wrap(player.heading(0) - h0 - 90)) < 5, `heading ${player.heading(0)} (from ${h0})`);
  assert.ok(Math.abs(player.yawRate(0)) < 5, `still turning at ${player.yawRate(0)} deg/s`);
  assert.ok(Math.abs(player.yawRate(1) + 30) < 3, `turn rate ${player.yawRate(1)} deg/s`);
  // The root's travel over a stride (1.1 s) goes along the heading.
  const a = player.rootPosition(0);
  advance(player, 1.1);
  const b = player.rootPosition(0);
  const travel = (Math.atan2(b[0] - a[0], b[2] - a[2]) * 180) / Math.PI;
  assert.ok(Math.abs(wrap(travel - player.heading(0))) < 5, `travel ${travel}, heading ${player.heading(0)}`);
  player.free();
});

test("a path from a Float64Array of x, z pairs is followed to its end", () => {
  const player = new core.Player(model(), null, 1, 1);
  const start = player.rootPosition(0);
  const goal = [start[0] + 3, start[2] + 2];
  player.setPath(0, Float64Array.of(start[0], start[2], ...goal), false);
  let closest = Infinity;
  for (let i = 0; i < 8 * 60; i++) {
    player.advance(1 / 60);
    const r = player.rootPosition(0);
    closest = Math.min(closest, Math.hypot(r[0] - goal[0], r[2] - goal[1]));
  }
  assert.ok(closest < 0.1, `the root came within ${closest} of the path's end`);
  player.free();
});

test("bad paths and values are Errors of kind invalid, in one line, and the player plays on", () => {
  const player = new core.Player(model(), null, 1, 1);
  const fails = (fn, pattern) => {
    const e = thrown(fn);
    assert.equal(e.kind, "invalid", e.message);
    assert.match(e.message, pattern);
    assert.ok(!e.message.includes("\n"), e.message);
  };
  fails(() => player.setPath(0, Float64Array.of(0, 0, 1), false), /^invalid path: 3 numbers \(expected x, z pairs/);
  fails(
    () => player.setPath(0, new Float64Array(0), false),
    /^a path needs at least 2 distinct points \(x, z\), got none$/,
  );
  fails(
    () => player.setPath(0, Float64Array.of(1, 2, 1, 2), true),
    /^a path needs at least 2 distinct points \(x, z\), got 1 distinct$/,
  );
  fails(() => player.setPath(0, Float64Array.of(0, 0, Number.NaN, 1), false), /^path point 2 has coordinate NaN /);
  fails(() => player.setHeading(0, Number.NaN), /^invalid heading: NaN \(must be finite/);
  fails(() => player.setTurnRate(0, Number.POSITIVE_INFINITY), /^invalid turn_rate: inf \(must be finite/);
  fails(() => player.setHeading(1, 0), /^character 1 out of range \(the player has 1\)$/);
  fails(() => player.heading(-1), /^character -1 out of range/);
  player.advance(1 / 60);
  assert.ok(Number.isFinite(player.heading(0)));
  player.free();
});
