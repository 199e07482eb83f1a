// The page on its own: it starts on the embedded walk without console errors, draws both
// characters (the pixels hiding one changes), draws the core's pose, and refuses files
// over the size limit before reading them.
import assert from "node:assert/strict";
import { test } from "node:test";
import { hook, viewerSession } from "./harness.mjs";

const session = viewerSession();

/**
 * Pixels that differ between two PNG screenshots of the same size (decoded by the
 * browser), counted inside and outside `box` ({left, top, right, bottom}, px).
 */
function changedPixels(page, before, after, box) {
  return page.evaluate(
    async ([pngs, box]) => {
      const pixels = await Promise.all(
        pngs.map(async (base64) => {
          const image = new Image();
          image.src = `data:image/png;base64,${base64}`;
          await image.decode();
          const canvas = Object.assign(document.createElement("canvas"), { width: image.width, height: image.height });
          const ctx = canvas.getContext("2d");
          ctx.drawImage(image, 0, 0);
          return ctx.getImageData(0, 0, image.width, image.height);
        }),
      );
      const [a, b] = pixels;
      let inside = 0;
      let outside = 0;
      for (let i = 0; i < a.data.length; i += 4) {
        if (a.data[i] === b.data[i] && a.data[i + 1] === b.data[i + 1] && a.data[i + 2] === b.data[i + 2]) continue;
        const [x, y] = [(i / 4) % a.width, Math.floor(i / 4 / a.width)];
        if (x >= box.left && x <= box.right && y >= box.top && y <= box.bottom) inside += 1;
        else outside += 1;
      }
      return { inside, outside };
    },
    [[before, after].map((png) => png.toString("base64")), box],
  );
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

test("the characters are drawn: hiding one changes at least its limbs' pixels, only around its joints", async (t) => {
  const page = session.viewer.page;
  await hook(page, "step", 30);
  for (const role of ["generated", "captured"]) {
    const box = await hook(page, "showFigure", role, true);
    const shown = await page.locator("#scene").screenshot();
    await hook(page, "showFigure", role, false);
    const hidden = await page.locator("#scene").screenshot();
    await hook(page, "showFigure", role, true);
    const height = box.bottom - box.top;
    // The figures' limbs are 2 x 1.2% of the walk's height wide and their joints' spheres
    // 1.3 times that: the box around the joints' centres, grown by that and a pixel of
    // antialiasing, holds every pixel of the figure.
    const margin = 0.02 * height + 1;
    const grown = {
      left: box.left - margin,
      top: box.top - margin,
      right: box.right + margin,
      bottom: box.bottom + margin,
    };
    const { inside, outside } = await changedPixels(page, shown, hidden, grown);
    // At least one chain of limbs runs from the head to the feet: the figure's height
    // times a limb's width.
    const least = height * (0.024 * height);
    const size = `${Math.round(box.right - box.left)} x ${Math.round(height)} px`;
    t.diagnostic(
      `${role}: ${inside} pixels changed in its ${size} box (at least ${Math.round(least)}), ${outside} outside`,
    );
    assert.ok(height > 100, `${role}: the figure is ${height.toFixed(1)} px tall on the canvas`);
    assert.ok(
      inside >= least,
      `${role}: hiding it changed ${inside} pixels in its box, fewer than ${Math.round(least)}`,
    );
    assert.equal(outside, 0, `${role}: hiding it changed ${outside} pixels outside its box`);
  }
  assert.deepEqual(session.viewer.errors, []);
});

test("the figure drawn is the core's pose: three.js joint positions equal worldPositions", async () => {
  for (const inPlace of [true, false]) {
    await hook(session.viewer.page, "setSlider", "inPlace", inPlace);
    await hook(session.viewer.page, "step", 37);
    const { pose } = await hook(session.viewer.page, "state");
    const height =
      Math.max(...pose.world.filter((_, i) => i % 3 === 1)) - Math.min(...pose.world.filter((_, i) => i % 3 === 1));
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
    await page.waitForFunction(() => /^\d/.test(document.getElementById("measured-period").textContent), null, {
      timeout: 30_000,
    });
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
