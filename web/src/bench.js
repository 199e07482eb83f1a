// ?bench: 100 characters (?bench=N for another count) playing the embedded walk's model,
// stepped at 1/60 s with every character's full pose read each frame (allRotations,
// allRootPositions) and one character's three.js figure updated from it. The result is
// left in window.cpgBench (and shown on the page): ms per frame and us per character-frame.
import { Clip, Model, Player, loadCore } from "./core.js";
import { Figure } from "./skeleton.js";

const FRAME_TIME = 1 / 60;
const WARMUP_FRAMES = 120;
const MEASURED_FRAMES = 1200;

const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const quantile = (xs, q) => [...xs].sort((a, b) => a - b)[Math.min(xs.length - 1, Math.floor(q * xs.length))];

export async function runBench(characters) {
  window.cpgBench = { done: false };
  await loadCore();
  const clip = Clip.syntheticWalk();
  const model = Model.fit(clip, "auto", false);
  const player = new Player(model, null, characters, 1);
  const nJoints = model.jointNames().length;
  const figure = new Figure(model.jointNames(), model.parents(), model.offsets());
  const step = [];
  const poses = [];
  const draw = [];
  for (let frame = 0; frame < WARMUP_FRAMES + MEASURED_FRAMES; frame += 1) {
    const t0 = performance.now();
    player.advance(FRAME_TIME);
    const t1 = performance.now();
    const rotations = player.allRotations();
    const roots = player.allRootPositions();
    const t2 = performance.now();
    figure.setPose(rotations, 0, roots, 0, true);
    figure.group.updateMatrixWorld(true);
    const t3 = performance.now();
    if (frame >= WARMUP_FRAMES) {
      step.push(t1 - t0);
      poses.push(t2 - t1);
      draw.push(t3 - t2);
    }
    if (rotations.length !== characters * nJoints * 4) throw new Error(`allRotations gave ${rotations.length} values`);
    if (frame % 100 === 99) await new Promise((resolve) => setTimeout(resolve, 0)); // let the page breathe
  }
  const total = step.map((s, i) => s + poses[i] + draw[i]);
  const mean = total.reduce((a, b) => a + b, 0) / total.length;
  const result = {
    characters,
    joints: nJoints,
    frames: MEASURED_FRAMES,
    frame_time: FRAME_TIME,
    ms_per_frame: mean,
    ms_per_frame_median: median(total),
    ms_per_frame_p95: quantile(total, 0.95),
    us_per_character_frame: (1000 * mean) / characters,
    step_ms: step.reduce((a, b) => a + b, 0) / step.length,
    pose_ms: poses.reduce((a, b) => a + b, 0) / poses.length,
    three_ms: draw.reduce((a, b) => a + b, 0) / draw.length,
    time: player.time,
  };
  window.cpgBench = { done: true, result, modelJson: model.toJson() };
  document.getElementById("status").textContent = `bench: ${mean.toFixed(3)} ms per frame for ${characters} characters`;
  player.free();
  model.free();
  clip.free();
  return result;
}
