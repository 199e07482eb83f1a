// The wasm core in the page against the native core through the Python binding: the same
// model, seed and controls (the page's own log of player calls, replayed) give the same
// pose bit for bit; and the page's fit of a real clip is the native fit.
import assert from "node:assert/strict";
import { readFile } from "node:fs/promises";
import { basename } from "node:path";
import { test } from "node:test";
import { NO_MOCAP, bitsOf, hook, mocapClip, python, viewerSession } from "./harness.mjs";

/** Replays the page's player calls in cpgmotion._native.Player; the pose's doubles as hex bits. */
const REPLAY = String.raw`
import json, struct, sys
from cpgmotion._native import Model, Player
job = json.load(sys.stdin)
model = Model.from_json(job["model"], "page.json")
blend = Model.from_json(job["blend"], "blend.json") if job["blend"] else None
player = Player(model, blend, 1, job["seed"])
names = {"setSpeed": "set_speed", "setTonic": "set_tonic", "push": "push", "setBlend": "set_blend",
         "setNoise": "set_noise", "setHeading": "set_heading", "setFootLock": "set_foot_lock"}
for method, *args in job["calls"]:
    if method == "advance":
        for _ in range(args[1]):
            player.advance(args[0])
    elif method == "setPath":
        ch, flat, looped = args
        player.set_path(ch, [flat[i : i + 2] for i in range(0, len(flat), 2)], looped)
    else:
        getattr(player, names[method])(*args)
bits = lambda xs: [struct.pack("<d", float(x)).hex() for x in xs]
print(json.dumps({"time": bits([player.time]), "rotations": bits(player.rotations()[0].ravel()),
                  "root": bits(player.root_positions()[0]), "outputs": bits(player.outputs()[0])}))
`;

/** The native fit of a clip (cpgmotion.fit, auto harmonics), as its model file. */
const FIT = String.raw`
import json, sys
from cpgmotion import fit, read_bvh
print(json.dumps(fit(read_bvh(json.load(sys.stdin))).to_json()))
`;

const session = viewerSession();

/** The page's pose now against the Python binding's after the same calls. */
async function comparePoses(page) {
  const state = await hook(page, "state");
  const native = python(REPLAY, {
    model: await hook(page, "modelJson", "main"),
    blend: await hook(page, "modelJson", "blend"),
    seed: state.seed,
    calls: state.calls,
  });
  const mine = {
    time: [state.time].map(bitsOf),
    rotations: state.pose.rotations.map(bitsOf),
    root: state.pose.root.map(bitsOf),
    outputs: state.pose.outputs.map(bitsOf),
  };
  for (const key of Object.keys(mine)) {
    const differing = mine[key].findIndex((bits, i) => bits !== native[key][i]);
    assert.equal(mine[key].length, native[key].length, key);
    assert.equal(differing, -1, `${key}[${differing}]: page ${mine[key][differing]}, native ${native[key][differing]}`);
  }
  return state;
}

test("the page's pose equals the native one bit for bit under tonic, noise, a push and other frame rates", async () => {
  const { page } = session.viewer;
  await hook(page, "step", 45);
  await hook(page, "setSlider", "hips.c1", 1.2);
  await hook(page, "setSlider", "hips.c2", 0.85);
  await hook(page, "setSlider", "knees.c1", 1.1);
  await hook(page, "step", 50, 1 / 60);
  await hook(page, "setSlider", "noise", 0.6);
  await hook(page, "step", 77, 1 / 144); // another frame rate: the accumulator's remainders too
  await hook(page, "setSlider", "pushController", "knee_r");
  await hook(page, "setSlider", "pushTheta", 0.7);
  await hook(page, "push");
  await hook(page, "step", 120, 1 / 60);
  await hook(page, "setSlider", "arms.c2", 1.4);
  await hook(page, "step", 33, 1 / 30);
  const state = await comparePoses(page);
  const methods = new Set(state.calls.map(([m]) => m));
  for (const m of ["advance", "setTonic", "setNoise", "push"]) assert.ok(methods.has(m), `no ${m} in the log`);
  assert.ok(state.time > 5, `time ${state.time}`);
  assert.deepEqual(session.viewer.errors, []);
});

test("the page's pose equals the native one bit for bit after steering by keys and a click", async () => {
  const { page } = session.viewer;
  await hook(page, "step", 20);
  await page.keyboard.press("ArrowLeft");
  await hook(page, "step", 50);
  await page.keyboard.press("d");
  await page.keyboard.press("ArrowRight");
  await hook(page, "step", 70, 1 / 144);
  // A floor point 2.5 m away on the far side from the camera (in view).
  const { pose } = await hook(page, "state");
  const [x, y] = await hook(page, "pageAtGround", pose.root[0] - 1.5, pose.root[2] - 2);
  await page.mouse.click(x, y);
  // Without planted feet: with them the page and the native core do not yet agree bit
  // for bit (docs/planted-feet.md, "What falls short").
  await hook(page, "step", 130);
  const state = await comparePoses(page);
  const methods = new Set(state.calls.map(([m]) => m));
  for (const m of ["setHeading", "setPath"]) assert.ok(methods.has(m), `no ${m} in the log`);
  assert.deepEqual(session.viewer.errors, []);
});

test("the page's pose equals the native one bit for bit after speed changes", async () => {
  const { page } = session.viewer;
  // Speeds between the player's calibrated ones (2^(k/8)) are interpolated in log speed.
  for (const speed of [1.37, 0.8, 2, 1.05]) {
    await hook(page, "setSlider", "speed", speed);
    await hook(page, "step", 40);
  }
  const state = await comparePoses(page);
  assert.equal(state.calls.filter(([m]) => m === "setSpeed").length, 4);
});

const WALK = mocapClip("walk/cmu_02_01_walk.bvh");
// Same joint names as the walk (a blend needs the same skeleton).
const STRIDE = mocapClip("march/cmu_08_07_walk_exaggerated_stride.bvh");

test(
  "a real clip's fit in the page is the native fit, and its blend plays the same bits",
  { skip: WALK && STRIDE ? false : NO_MOCAP },
  async () => {
    const { page } = session.viewer;
    const loaded = await hook(page, "loadText", basename(WALK), await readFile(WALK, "utf8"));
    assert.equal(loaded.error, "");
    const native = JSON.parse(python(FIT, WALK));
    const page_ = JSON.parse(await hook(page, "modelJson", "main"));
    // Everything but the clocks (null in the browser) and the file name is the same, to the bit.
    for (const m of [native, page_]) {
      m.source.file = "";
      for (const key of ["setup_time", "fit_time"]) m.report[key] = null;
      for (const c of m.report.channels) c.fit_time = null;
    }
    assert.deepEqual(page_, native);
    const blended = await hook(page, "loadText", basename(STRIDE), await readFile(STRIDE, "utf8"), "blend");
    assert.equal(blended.error, "");
    assert.equal(blended.blendName, basename(STRIDE));
    await hook(page, "step", 30);
    await hook(page, "setSlider", "blendTime", 1.5);
    await hook(page, "setSlider", "blend", 0.75);
    await hook(page, "step", 150);
    await hook(page, "setSlider", "knees.c1", 1.15);
    await hook(page, "step", 60);
    const state = await comparePoses(page);
    assert.ok(
      state.calls.some(([m, , w]) => m === "setBlend" && w === 0.75),
      "no blend in the log",
    );
    assert.deepEqual(session.viewer.errors, []);
  },
);

test("the page's pose equals the native one bit for bit with calibrated noise", async () => {
  const { page } = session.viewer;
  const state = await hook(page, "loadText", "walk.json", await hook(page, "modelJson", "main"));
  assert.equal(state.error, "");
  assert.equal(state.frames, 0);
  await hook(page, "step", 20);
  await hook(page, "setSlider", "noise", "calibrated");
  await hook(page, "step", 200);
  const compared = await comparePoses(page);
  assert.deepEqual(
    compared.calls.filter(([m]) => m === "setNoise"),
    [["setNoise", 0, "calibrated"]],
  );
});
