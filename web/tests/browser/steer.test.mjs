// Steering in the page, with real input: the turn and speed keys, a click on the floor
// (the character walks there), the feet's contact display and the foot-lock toggle, and
// the crowd mode (characters on looping paths stay on them). No input crashes the page.
import assert from "node:assert/strict";
import { test } from "node:test";
import { hook, viewerSession } from "./harness.mjs";

const session = viewerSession();

/** `degrees` wrapped into (-180, 180]. */
const wrap = (degrees) => {
  const w = (((degrees + 180) % 360) + 360) % 360;
  return w === 0 ? 180 : w - 180;
};

/** Direction of travel (degrees, from +z toward +x) between two root positions (x, y, z). */
const travel = (from, to) => (Math.atan2(to[0] - from[0], to[2] - from[2]) * 180) / Math.PI;

/** The walk's height (file units): the character's joints' vertical extent. */
const heightOf = (world) => {
  const ys = world.filter((_, i) => i % 3 === 1);
  return Math.max(...ys) - Math.min(...ys);
};

/** Travel direction over the next `frames` frames (stepping them). */
async function travelOver(page, frames) {
  const before = (await hook(page, "state")).pose.root;
  await hook(page, "step", frames);
  const after = (await hook(page, "state")).pose.root;
  return travel(before, after);
}

test("the turn keys move the target heading and the character turns that way", async () => {
  const { page } = session.viewer;
  await hook(page, "step", 60);
  // Over a whole stride (1.1 s), so the sway of the gait averages out of the direction.
  const before = await travelOver(page, 66);
  const h0 = (await hook(page, "state")).steering.heading;
  await page.keyboard.press("ArrowLeft");
  await page.keyboard.press("a");
  await page.keyboard.press("ArrowLeft");
  let state = await hook(page, "state");
  assert.equal(state.error, "");
  assert.equal(state.controls.inPlace, false, "steering shows the figure walking through the scene");
  assert.ok(Math.abs(wrap(state.steering.targetHeading - (h0 + 45))) < 1e-9, `target ${state.steering.targetHeading}`);
  assert.deepEqual(
    state.calls.filter(([m]) => m === "setHeading").map(([, , d]) => d),
    [1, 2, 3].map((k) => wrap(h0 + 15 * k)),
  );
  await hook(page, "step", 240);
  const after = await travelOver(page, 66);
  state = await hook(page, "state");
  const turned = wrap(state.steering.heading - h0);
  assert.ok(Math.abs(turned - 45) < 5, `heading turned ${turned} degrees for a target of +45`);
  assert.ok(Math.abs(wrap(after - before - 45)) < 10, `the root's travel turned ${wrap(after - before)} degrees`);
  assert.match(state.steering.headingShown, new RegExp(`^${state.steering.heading.toFixed(1)}°`));
  // A key in a form control is the control's: the focused speed slider takes the arrow.
  const headings = state.calls.filter(([m]) => m === "setHeading").length;
  await page.focus("#speed");
  await page.keyboard.press("ArrowLeft");
  await page.locator("#speed").blur();
  state = await hook(page, "state");
  assert.equal(state.calls.filter(([m]) => m === "setHeading").length, headings);
  assert.ok(state.controls.speed < 1, `the slider holds ${state.controls.speed}`);
  await hook(page, "setSlider", "speed", 1);
  // The right keys turn the other way.
  await page.keyboard.press("ArrowRight");
  await page.keyboard.press("d");
  await hook(page, "step", 240);
  state = await hook(page, "state");
  assert.ok(Math.abs(wrap(state.steering.heading - h0 - 15)) < 5, `heading ${state.steering.heading} (start ${h0})`);
  assert.deepEqual(session.viewer.errors, []);
});

test("the speed keys step the speed within the model's range", async () => {
  const { page } = session.viewer;
  const start = (await hook(page, "state")).controls.speed;
  await page.keyboard.press("ArrowUp");
  await page.keyboard.press("w");
  let state = await hook(page, "state");
  assert.ok(Math.abs(state.controls.speed - (start + 0.2)) < 1e-9, `speed ${state.controls.speed}`);
  assert.equal(state.calls.filter(([m]) => m === "setSpeed").at(-1)[2], state.controls.speed);
  for (let i = 0; i < 30; i += 1) await page.keyboard.press("ArrowDown");
  state = await hook(page, "state");
  const [lo, hi] = state.steering.speedRange;
  assert.ok(lo >= 0.5 && hi <= 2 && lo < hi, `range ${lo} to ${hi}`);
  assert.equal(state.controls.speed, lo);
  assert.equal(state.error, "");
  await page.keyboard.press("s"); // at the bottom: nothing changes, nothing breaks
  assert.equal((await hook(page, "state")).controls.speed, lo);
  await hook(page, "setSlider", "speed", 1);
});

test("a click on the floor sends the character there", async () => {
  const { page } = session.viewer;
  await hook(page, "step", 30);
  let state = await hook(page, "state");
  const height = heightOf(state.pose.world);
  const root = state.pose.root;
  // About 3 m away for a character drawn 1.7 m tall, on the far side of it from the
  // camera (which looks from +x, +z), where the floor is in view.
  const goal = [root[0] - 1.2 * height, root[2] - 1.2 * height];
  const [x, y] = await hook(page, "pageAtGround", ...goal);
  await page.mouse.click(x, y);
  state = await hook(page, "state");
  assert.equal(state.error, "");
  // The page's goal is the floor point under the click: within half a pixel of it, which
  // the view's low angle stretches to a few centimetres on the floor.
  const picked = Math.hypot(state.steering.goal[0] - goal[0], state.steering.goal[1] - goal[1]);
  assert.ok(picked < 0.03 * height, `clicked ${goal}, the page took ${state.steering.goal}`);
  const path = state.calls.filter(([m]) => m === "setPath").at(-1);
  assert.deepEqual(path.slice(1), [0, [root[0], root[2], ...state.steering.goal], false]);
  const distance = () => Math.hypot(state.pose.root[0] - goal[0], state.pose.root[2] - goal[1]);
  const initial = distance();
  let closest = initial;
  for (let k = 0; k < 180; k += 1) {
    await hook(page, "step", 2);
    state = await hook(page, "state");
    closest = Math.min(closest, distance());
  }
  // 10 cm of a 1.7 m character.
  assert.ok(closest < (0.1 / 1.7) * height, `closest ${closest} of ${initial} (height ${height})`);
  // A drag (an orbit of the camera) is no click: no new path.
  const paths = state.calls.filter(([m]) => m === "setPath").length;
  await page.mouse.move(x, y);
  await page.mouse.down();
  await page.mouse.move(x + 60, y + 10, { steps: 4 });
  await page.mouse.up();
  state = await hook(page, "state");
  assert.equal(state.calls.filter(([m]) => m === "setPath").length, paths);
  assert.deepEqual(session.viewer.errors, []);
});

test("each foot's marker and the text show the core's contact state; the foot lock toggles", async () => {
  const { page } = session.viewer;
  // Off by default: the network's pure output until the lock is asked for.
  let state = await hook(page, "state");
  assert.deepEqual(state.steering.contacts, [false, false]);
  state = await hook(page, "setSlider", "footLock", true);
  assert.deepEqual(state.calls.at(-1), ["setFootLock", true]);
  const seen = { left: new Set(), right: new Set() };
  for (let k = 0; k < 40; k += 1) {
    await hook(page, "step", 3);
    const { steering } = await hook(page, "state");
    const [l, r] = steering.contacts;
    seen.left.add(l);
    seen.right.add(r);
    // Planted is green, swinging grey; the text says the same.
    assert.deepEqual(
      steering.markers,
      steering.contacts.map((c) => (c ? 0x2a9d4a : 0xb8bec6)),
    );
    assert.equal(steering.feetShown, `left ${l ? "planted" : "swinging"}, right ${r ? "planted" : "swinging"}`);
  }
  // Two seconds of walking: each foot both planted and swinging.
  assert.deepEqual([...seen.left].sort(), [false, true]);
  assert.deepEqual([...seen.right].sort(), [false, true]);
  state = await hook(page, "setSlider", "footLock", false);
  assert.deepEqual(state.calls.at(-1), ["setFootLock", false]);
  await hook(page, "step", 2);
  state = await hook(page, "state");
  assert.deepEqual(state.steering.contacts, [false, false]);
  assert.deepEqual(state.steering.markers, [0xb8bec6, 0xb8bec6]);
  state = await hook(page, "setSlider", "footLock", true);
  assert.deepEqual(state.calls.at(-1), ["setFootLock", true]);
  assert.equal(state.error, "");
});

test("the crowd mode: characters on their own looping paths stay on them", async () => {
  const { page } = session.viewer;
  const main = await hook(page, "state");
  const height = heightOf(main.pose.world);
  await hook(page, "setSlider", "crowdCount", 6);
  let state = await hook(page, "setSlider", "crowd", true);
  assert.equal(state.error, "");
  assert.equal(state.crowd.count, 6);
  assert.equal(state.crowd.figures, 6);
  assert.deepEqual(
    state.crowd.paths.map((p) => p.shape),
    ["circle", "ellipse", "rounded rectangle", "circle", "ellipse", "rounded rectangle"],
  );
  const offPath = (s) => s.crowd.paths.map(({ points }, ch) => distanceToLoop(points, s.crowd.roots, ch));
  const starts = state.crowd.roots;
  let worst = 0;
  let least = Infinity; // the least distance any character has gone from its start
  for (let k = 0; k < 16; k += 1) {
    await hook(page, "step", 60);
    state = await hook(page, "state");
    if (k >= 2) worst = Math.max(worst, ...offPath(state)); // once on the loop after the start
    const gone = state.crowd.paths.map((_, ch) =>
      Math.hypot(state.crowd.roots[3 * ch] - starts[3 * ch], state.crowd.roots[3 * ch + 2] - starts[3 * ch + 2]),
    );
    if (k === 3) least = Math.min(...gone);
  }
  assert.equal(state.time, main.time, "the generated character waits while the crowd plays");
  assert.ok(least > 0.5 * height, `a character has gone only ${least} from its start`);
  // Within 0.25 heights (42 cm of a 1.7 m character) on curves of 0.6 to 2 heights'
  // radius: the root's sway, the follower's look-ahead across a bend and the root kept
  // over the planted foot take up to 0.2 (0.12 without the foot lock), not growing with time.
  assert.ok(worst < 0.25 * height, `a character was ${worst} off its path (height ${height})`);
  // A count the crowd cannot have is shown as an error; the crowd keeps playing.
  state = await hook(page, "setSlider", "crowdCount", 0);
  assert.match(state.error, /^crowd of 0 characters \(expected a whole number from 1 to 200\)$/);
  assert.equal(state.errorShown, state.error);
  assert.equal(state.crowd.count, 6);
  await hook(page, "step", 5);
  state = await hook(page, "setSlider", "crowd", false);
  assert.equal(state.crowd, null);
  assert.equal(state.error, "");
  await hook(page, "setSlider", "crowdCount", 24);
  assert.deepEqual(session.viewer.errors, []);
});

/** Distance from character `ch`'s root (in `roots`, x y z each) to its closed path (x, z pairs). */
function distanceToLoop(points, roots, ch) {
  const [x, z] = [roots[3 * ch], roots[3 * ch + 2]];
  const n = points.length / 2;
  let best = Infinity;
  for (let k = 0; k < n; k += 1) {
    const next = (k + 1) % n;
    const [ax, az, bx, bz] = [points[2 * k], points[2 * k + 1], points[2 * next], points[2 * next + 1]];
    const [dx, dz] = [bx - ax, bz - az];
    const t = Math.min(1, Math.max(0, ((x - ax) * dx + (z - az) * dz) / (dx * dx + dz * dz)));
    best = Math.min(best, Math.hypot(x - (ax + t * dx), z - (az + t * dz)));
  }
  return best;
}
