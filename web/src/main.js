// The page's entry: loads the core, then runs the viewer (live, or with ?test the
// deterministic test mode, or with ?bench the benchmark).
import { runBench } from "./bench.js";
import { coreVersion, loadCore, messageOf } from "./core.js";
import { bindFileInputs, commandLineFiles, download, readFile } from "./files.js";
import { Stage } from "./scene.js";
import { installTestHooks } from "./testhooks.js";
import { FRAME_TIME, Viewer } from "./viewer.js";

const params = new URLSearchParams(location.search);
const testMode = params.has("test");

/** Frames the live loop may catch up in one animation frame (after a stall it skips ahead). */
const MAX_CATCH_UP = 8;

/** Runs the viewer on requestAnimationFrame time, in whole frames of FRAME_TIME. */
function runLive(viewer) {
  let last = null;
  let owed = 0;
  let sinceMeasure = 0;
  const frame = (now) => {
    owed += last === null ? 0 : Math.min((now - last) / 1000, 0.25);
    last = now;
    const n = Math.min(Math.floor(owed / FRAME_TIME), MAX_CATCH_UP);
    owed = n === MAX_CATCH_UP ? 0 : owed - n * FRAME_TIME;
    try {
      viewer.step(n);
      sinceMeasure += n;
      if (sinceMeasure >= 30) {
        viewer.showMeasuredPeriod();
        sinceMeasure = 0;
      }
      viewer.draw();
    } catch (error) {
      viewer.showError(messageOf(error));
    }
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
}

/** A click moves the pointer less than this (CSS px) between press and release; more is an orbit. */
const CLICK_SLOP = 4;

/** The keys steer the generated character (not while a form control has them); a click on the floor sends it there. */
function bindSteering(viewer, canvas) {
  window.addEventListener("keydown", (event) => {
    if (event.ctrlKey || event.metaKey || event.altKey || event.target.closest?.("input, select, textarea")) return;
    if (viewer.key(event.key)) event.preventDefault();
  });
  let pressed = null;
  canvas.addEventListener("pointerdown", (event) => (pressed = [event.clientX, event.clientY]));
  canvas.addEventListener("click", (event) => {
    const moved = pressed ? Math.hypot(event.clientX - pressed[0], event.clientY - pressed[1]) : 0;
    if (moved <= CLICK_SLOP) viewer.walkTo(event.clientX, event.clientY);
  });
}

async function openFirst(viewer) {
  let files = [];
  try {
    files = await commandLineFiles();
  } catch (error) {
    viewer.showError(messageOf(error));
  }
  const [first, second] = files;
  // The embedded walk plays whenever the named file cannot (the error stays shown).
  if (!first || !(await viewer.open(first.name, first.text))) {
    const error = viewer.error;
    await viewer.openEmbeddedWalk();
    if (error) viewer.showError(error);
  }
  if (second) await viewer.open(second.name, second.text, "blend");
}

async function startViewer() {
  await loadCore();
  document.getElementById("version").textContent = `core ${coreVersion()}${testMode ? " · test mode" : ""}`;
  const stage = new Stage(document.getElementById("scene"), { keepBuffer: testMode });
  const viewer = new Viewer({ stage, seed: Number(params.get("seed") ?? 1), logCalls: testMode });
  const ready = openFirst(viewer);
  if (testMode) installTestHooks(viewer, ready);
  bindFileInputs({
    inputs: { main: document.getElementById("open"), blend: document.getElementById("open-blend") },
    dropTarget: document.getElementById("view"),
    onFile: async (file, role) => {
      try {
        await viewer.open(file.name, await readFile(file), role);
      } catch (error) {
        viewer.showError(messageOf(error)); // refused by size: nothing read
      }
    },
  });
  bindSteering(viewer, document.getElementById("scene"));
  document.getElementById("push").addEventListener("click", () => viewer.push());
  document.getElementById("export").addEventListener("click", () => {
    try {
      download(viewer.takeName, viewer.takeBvh());
    } catch (error) {
      viewer.showError(messageOf(error));
    }
  });
  await ready;
  if (!testMode) runLive(viewer);
  else viewer.draw();
}

async function start() {
  if (params.has("bench")) return runBench(Number(params.get("bench")) || 100);
  return startViewer();
}

// Hooks exist from the first moment so a test can wait on them; ready settles after loading.
if (testMode) window.cpgTest = { pending: true };
start().catch((error) => {
  const message = `the viewer could not start: ${messageOf(error)}`;
  document.getElementById("error").textContent = message;
  if (testMode) window.cpgTest = { failed: message };
  if (params.has("bench")) window.cpgBench = { failed: message };
  console.error(message);
});
