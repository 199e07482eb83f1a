// The page on its own: it starts on the embedded walk without console errors, draws
// something (pixel variance of a screenshot), draws the core's pose, and refuses files
// over the size limit before reading them.
import assert from "node:assert/strict";
import { test } from "node:test";
import { hook, viewerSession } from "./harness.mjs";

const session = viewerSession();

/** Variance of the grey levels of a PNG screenshot (0..255 squared), decoded by the browser. */
function pixelVariance(page, png) {
  return page.evaluate(async (base64) => {
    const image = new Image();
    image.src = `data:image/png;base64,${base64}`;
    await image.decode();
    const canvas = Object.assign(document.createElement("canvas"), { width: image.width, height: image.height });
    const ctx = canvas.getContext("2d");
    ctx.drawImage(image, 0, 0);
    const { data } = ctx.getImageData(0, 0, image.width, image.height);
    let sum = 0;
    let sumSq = 0;
    const n = data.length / 4;
    for (let i = 0; i < data.length; i += 4) {
      const grey = 0.299 * data[i] + 0.587 * data[i + 1] + 0.114 * data[i + 2];
      sum += grey;
      sumSq += grey * grey;
    }
    return sumSq / n - (sum / n) ** 2;
  }, png.toString("base64"));
}

test("the page starts on the embedded walk, fitted in the page, with no console errors", async () => {
  const { state, errors } = session.viewer;
  assert.equal(state.clipName, "embedded walk (synthetic)");
  assert.equal(state.error, "");
  assert.equal(state.fitsIn, "worker"); // the page's thread stays free while fitting
  assert.equal(state.inspect.cyclic, true);
  // The embedded walk is made with a 1.1 s stride; the fit locks to the clip's period.
  assert.ok(Math.abs(state.inspect.period - 1.1) < 0.011, `inspect period ${state.inspect.period}`);
  assert.ok(Math.abs(state.modelPeriod / state.inspect.period - 1) < 0.001, `model ${state.modelPeriod}`);
  assert.equal(state.shown.modelPeriod, `${state.modelPeriod.toFixed(4)} s`);
  assert.match(state.shown.verdict, /^cyclic: periodicity/);
  assert.equal(state.pose.rotations.length, 4 * (state.pose.world.length / 3));
  await hook(session.viewer.page, "step", 90);
  assert.deepEqual(errors, []);
});

test("the canvas is not blank: a screenshot's pixel variance is well above a flat image's", async (t) => {
  await hook(session.viewer.page, "step", 30);
  const png = await session.viewer.page.locator("#scene").screenshot();
  const variance = await pixelVariance(session.viewer.page, png);
  // A flat background has variance 0; the floor grid alone gives a little, the figures more.
  assert.ok(variance > 20, `pixel variance ${variance.toFixed(2)}`);
  t.diagnostic(`pixel variance ${variance.toFixed(1)}`);
  assert.deepEqual(session.viewer.errors, []);
});

test("the figure drawn is the core's pose: three.js joint positions equal worldPositions", async () => {
  for (const inPlace of [true, false]) {
    await hook(session.viewer.page, "setSlider", "inPlace", inPlace);
    await hook(session.viewer.page, "step", 37);
    const { pose } = await hook(session.viewer.page, "state");
    const height = Math.max(...pose.world.filter((_, i) => i % 3 === 1)) - Math.min(...pose.world.filter((_, i) => i % 3 === 1));
    const worst = Math.max(...pose.world.map((w, i) => Math.abs(w - pose.drawn[i])));
    assert.ok(worst < 1e-9 * height, `in place ${inPlace}: drawn joints off by ${worst} (height ${height})`);
  }
});

test("a file over 64 MiB is refused before it is read, and the walk keeps playing", async () => {
  const before = await hook(session.viewer.page, "state");
  // Dropped on the view as a user would; a sparse 65 MiB file of zeros.
  await session.viewer.page.evaluate(() => {
    const file = new File([new Uint8Array(65 * 2 ** 20)], "huge.bvh");
    const transfer = new DataTransfer();
    transfer.items.add(file);
    document.getElementById("view").dispatchEvent(new DragEvent("drop", { dataTransfer: transfer, bubbles: true }));
  });
  await session.viewer.page.waitForFunction(() => document.getElementById("error").textContent !== "");
  await hook(session.viewer.page, "step", 20);
  const after = await hook(session.viewer.page, "state");
  assert.equal(after.error, "huge.bvh: 65.0 MiB, over the viewer's limit of 64 MiB (not read)");
  assert.equal(after.errorShown, after.error);
  assert.equal(after.clipName, before.clipName);
  assert.ok(after.time > before.time);
  assert.notDeepEqual(after.pose.rotations, before.pose.rotations);
});

test("a bad control value is reported in the page, not thrown", async () => {
  await assert.rejects(hook(session.viewer.page, "setSlider", "speed", 7), /control "speed" cannot take 7/);
  await hook(session.viewer.page, "setSlider", "pushTheta", 9);
  const state = await hook(session.viewer.page, "push");
  assert.equal(state.error, "invalid push theta: 9 (must be finite, from -5 to 5)");
  assert.equal(state.errorShown, state.error);
});

test("live mode (no ?test) plays on animation frames: the measured period appears and matches the model's", async () => {
  const page = await session.browser.context.newPage();
  const errors = [];
  page.on("console", (message) => message.type() === "error" && errors.push(message.text()));
  page.on("pageerror", (error) => errors.push(error.message));
  try {
    await page.goto(session.server.url);
    // The window needs a few cycles of the 1.1 s walk before the core finds a period.
    await page.waitForFunction(() => /^\d/.test(document.getElementById("measured-period").textContent), null, { timeout: 30_000 });
    const [measured, model] = await page.evaluate(() =>
      ["measured-period", "model-period"].map((id) => Number.parseFloat(document.getElementById(id).textContent)),
    );
    assert.ok(Math.abs(measured / model - 1) < 0.02, `measured ${measured} s, model ${model} s`);
    assert.equal(await page.evaluate(() => window.cpgTest), undefined); // no hooks outside ?test
    assert.deepEqual(errors, []);
  } finally {
    await page.close();
  }
});
