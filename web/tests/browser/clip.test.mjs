// A real clip in the page: `cpgmotion view CLIP` opens it first, the page fits it with
// the wasm core, its period matches `cpgmotion inspect`, the speed slider shortens the
// generated period, a malformed file leaves it playing, and its take exports as BVH
// that `cpgmotion inspect` reads.
import assert from "node:assert/strict";
import { mkdtemp, readFile, rm, writeFile } from "node:fs/promises";
import { tmpdir } from "node:os";
import { basename, join } from "node:path";
import { before, describe, test } from "node:test";
import { NO_MOCAP, cli, hook, launchBrowser, mocapClip, openViewer, startServer, viewerSession } from "./harness.mjs";

const WALK = mocapClip("walk/cmu_02_01_walk.bvh");

describe("a real clip", { skip: WALK ? false : NO_MOCAP }, () => {
  const session = viewerSession(WALK ? [WALK] : []);
  let inspected;

  before(() => {
    const result = cli("inspect", WALK, "--json");
    assert.equal(result.status, 0, result.stderr);
    inspected = JSON.parse(result.stdout);
  });

  test("opens first, fits in the page, and shows the period of cpgmotion inspect (0.5%)", async (t) => {
    const { state, errors } = session.viewer;
    assert.equal(state.clipName, basename(WALK));
    assert.equal(state.error, "");
    assert.deepEqual(state.inspect.segment, inspected.segment);
    assert.equal(state.inspect.cycles, inspected.cycles);
    const shownInspect = Number.parseFloat(state.shown.inspectPeriod);
    const shownModel = Number.parseFloat(state.shown.modelPeriod);
    for (const [what, period] of [
      ["inspect", shownInspect],
      ["model", shownModel],
      ["state", state.modelPeriod],
    ]) {
      const off = Math.abs(period / inspected.period - 1);
      assert.ok(
        off < 0.005,
        `${what} period ${period} against cpgmotion inspect ${inspected.period} (${(100 * off).toFixed(3)}%)`,
      );
    }
    t.diagnostic(
      `inspect ${inspected.period} s, page shows ${state.shown.inspectPeriod} and ${state.shown.modelPeriod}`,
    );
    // The fit report's errors are shown: hip and knee flexions within a few degrees.
    const flexion = Object.values(state.flexion).map((c) => state.report.channels[c].rms_error);
    assert.equal(flexion.length, 4);
    assert.ok(Math.max(...flexion) < 3, `hip and knee rms errors ${flexion}`);
    assert.deepEqual(errors, []);
  });

  test("speed 1.5 shortens the measured period of the generated motion 1.5 times (2%)", async (t) => {
    const dt = 1 / 240; // fine frames: the period is measured to a fraction of a frame
    await hook(session.viewer.page, "step", 2 * 240, dt); // settle, then fill the 6 s window
    await hook(session.viewer.page, "step", 6 * 240, dt);
    const normal = await hook(session.viewer.page, "state");
    await hook(session.viewer.page, "setSlider", "speed", 1.5);
    await hook(session.viewer.page, "step", 8 * 240, dt); // the speed filter settles within 2 s
    const fast = await hook(session.viewer.page, "state");
    assert.equal(fast.controls.speed, 1.5);
    assert.ok(Math.abs(normal.measuredPeriod / normal.modelPeriod - 1) < 0.02, `at speed 1: ${normal.measuredPeriod}`);
    const ratio = normal.measuredPeriod / fast.measuredPeriod;
    assert.ok(
      Math.abs(ratio / 1.5 - 1) < 0.02,
      `periods ${normal.measuredPeriod} and ${fast.measuredPeriod}: ratio ${ratio}`,
    );
    t.diagnostic(
      `measured ${normal.measuredPeriod.toFixed(5)} s at 1x, ${fast.measuredPeriod.toFixed(5)} s at 1.5x: ratio ${ratio.toFixed(5)}`,
    );
    await hook(session.viewer.page, "setSlider", "speed", 1);
  });

  test("the fit panel and the plot show the channels cpgmotion fit prints for the hips and knees", async () => {
    const folder = await mkdtemp(join(tmpdir(), "cpgmotion-fit-"));
    let printed;
    try {
      const result = cli("fit", WALK, "-o", join(folder, "walk.json"));
      assert.equal(result.status, 0, result.stderr);
      printed = result.stdout;
    } finally {
      await rm(folder, { recursive: true, force: true });
    }
    // "  hip_l   LeftUpLeg.rx   1.234 deg (Fourier ...": the channel of each role's line.
    const lines = Object.fromEntries(
      [...printed.matchAll(/^ {2}(\w+)\s+(\S+)\s+[0-9.]+ deg \(Fourier/gm)].map((m) => [m[1], m[2]]),
    );
    assert.deepEqual(Object.keys(lines), ["hip_l", "hip_r", "knee_l", "knee_r"]);
    assert.equal(lines.hip_l, "LeftUpLeg.rx");
    const page = session.viewer.page;
    const state = await hook(page, "state");
    assert.deepEqual(Object.keys(state.flexion), Object.keys(lines));
    const panel = await page.evaluate(() => document.getElementById("fit").textContent);
    for (const [role, name] of Object.entries(lines)) {
      assert.equal(state.report.channels[state.flexion[role]].name, name, role);
      assert.ok(panel.includes(`${role}${name} `), `the fit panel's ${role} line names ${name}: ${panel}`);
    }
    // The plot starts on the left knee's channel, and draws the hip's when chosen.
    assert.equal(state.plotted.label, lines.knee_l);
    assert.equal(state.plotted.channel, state.flexion.knee_l);
    await hook(page, "setSlider", "plotChannel", String(state.flexion.hip_l));
    await hook(page, "step", 3);
    const hip = await hook(page, "state");
    assert.equal(hip.plotted.label, lines.hip_l);
    assert.equal(hip.plotted.unit, "deg");
    // The last sample drawn is that channel's output, in degrees.
    assert.equal(hip.plotted.last[0], hip.time);
    assert.equal(hip.plotted.last[1], hip.pose.outputs[state.flexion.hip_l] * (180 / Math.PI));
    await hook(page, "setSlider", "plotChannel", String(state.flexion.knee_l));
    assert.deepEqual(session.viewer.errors, []);
  });

  test("a malformed file shows the core's error; the clip keeps playing", async () => {
    const text = await readFile(WALK, "utf8");
    const lines = text.split("\n");
    const motion = lines.findIndex((l) => l.startsWith("Frame Time"));
    lines[motion + 3] = lines[motion + 3].replace(/^\S+/, "abc"); // a frame value that is not a number
    const before = await hook(session.viewer.page, "step", 1);
    const beforeState = await hook(session.viewer.page, "state");
    const state = await hook(session.viewer.page, "loadText", "broken.bvh", lines.join("\n"));
    assert.equal(state.error, `broken.bvh:${motion + 4}: channel value is not a number: 'abc'`);
    assert.equal(state.error.split("\n").length, 1);
    assert.equal(state.errorShown, state.error);
    assert.equal(state.clipName, basename(WALK));
    const t = await hook(session.viewer.page, "step", 30);
    const after = await hook(session.viewer.page, "state");
    assert.ok(t > before + 0.49, `time ${before} -> ${t}`);
    assert.notDeepEqual(after.pose.rotations, beforeState.pose.rotations);
    // A clip that parses but is not cyclic: the core's reason, and still the same clip.
    const still = lines.slice(0, motion + 1).concat(Array(300).fill(lines[motion + 1]));
    still[motion - 1] = "Frames: 300";
    const refused = await hook(session.viewer.page, "loadText", "still.bvh", still.join("\n"));
    assert.match(refused.error, /^still\.bvh: .*(not cyclic|static)/);
    assert.equal(refused.clipName, basename(WALK));
    assert.deepEqual(session.viewer.errors, []);
  });

  test("the exported take is BVH that cpgmotion inspect reads", async () => {
    const state = await hook(session.viewer.page, "loadText", basename(WALK), await readFile(WALK, "utf8"));
    assert.equal(state.frames, 0);
    await hook(session.viewer.page, "step", 4 * 60);
    const take = await hook(session.viewer.page, "exportTake");
    const folder = await mkdtemp(join(tmpdir(), "cpgmotion-take-"));
    try {
      const path = join(folder, "take.bvh");
      await writeFile(path, take);
      const result = cli("inspect", path, "--json");
      assert.equal(result.status, 0, result.stderr);
      const report = JSON.parse(result.stdout);
      assert.equal(report.fps, 60);
      assert.equal(report.frames, 4 * 60 + 1); // the first frame is the pose at the start
      assert.deepEqual(report.joints, inspected.joints);
    } finally {
      await rm(folder, { recursive: true, force: true });
    }
  });

  test("cpgmotion view MODEL.json BLEND.bvh opens the model first and the clip as the style to blend with", async (t) => {
    const stride = mocapClip("march/cmu_08_07_walk_exaggerated_stride.bvh");
    if (!stride) return t.skip(NO_MOCAP);
    const folder = await mkdtemp(join(tmpdir(), "cpgmotion-view-"));
    const second = { server: null, browser: null };
    try {
      const modelPath = join(folder, "walk-model.json");
      await writeFile(modelPath, await hook(session.viewer.page, "modelJson", "main"));
      second.server = await startServer([modelPath, stride]);
      second.browser = await launchBrowser();
      const opened = await openViewer(second.browser.context, second.server.url);
      assert.equal(opened.state.error, "");
      assert.equal(opened.state.modelName, "walk-model.json");
      assert.equal(opened.state.inspect, null); // a model file brings no capture
      assert.equal(opened.state.blendName, basename(stride));
      assert.equal(opened.state.modelPeriod, session.viewer.state.modelPeriod);
      await hook(opened.page, "setSlider", "blend", 1);
      await hook(opened.page, "step", 60);
      const state = await hook(opened.page, "state");
      assert.deepEqual(
        state.calls.filter(([m]) => m === "setBlend"),
        [["setBlend", 0, 1, 2]],
      );
      assert.deepEqual(opened.errors, []);
    } finally {
      await second.browser?.close();
      await second.server?.stop();
      await rm(folder, { recursive: true, force: true });
    }
  });
});
