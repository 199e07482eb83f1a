// npm run bench: the page's ?bench in headless Chromium (100 characters stepped at 1/60 s,
// every character's full pose read each frame, one three.js figure updated), beside the
// native player doing the same through the Python binding. Prints one JSON object.
import process from "node:process";
import { launchBrowser, python, startServer } from "../tests/browser/harness.mjs";

const CHARACTERS = 100;
const TARGET_MS = 4;

/** The native player on the same model: advance(1/60) then the full poses, per frame. */
const NATIVE = String.raw`
import json, sys, time
from cpgmotion._native import Model, Player
job = json.load(sys.stdin)
player = Player(Model.from_json(job["model"], "bench.json"), None, job["characters"], 1)
for _ in range(120):
    player.advance(1 / 60); player.rotations(); player.root_positions()
times = []
for _ in range(job["frames"]):
    t0 = time.perf_counter()
    player.advance(1 / 60); player.rotations(); player.root_positions()
    times.append(time.perf_counter() - t0)
mean = sum(times) / len(times)
print(json.dumps({"ms_per_frame": 1e3 * mean, "ms_per_frame_median": 1e3 * sorted(times)[len(times) // 2],
                  "us_per_character_frame": 1e6 * mean / job["characters"]}))
`;

const server = await startServer();
const browser = await launchBrowser();
try {
  const page = await browser.context.newPage();
  await page.goto(`${server.url}?bench=${CHARACTERS}`);
  await page.waitForFunction(() => window.cpgBench?.done || window.cpgBench?.failed, null, { timeout: 300_000 });
  const bench = await page.evaluate(() => window.cpgBench);
  if (bench.failed) throw new Error(bench.failed);
  const native = python(NATIVE, { model: bench.modelJson, characters: CHARACTERS, frames: bench.result.frames });
  const timerResolution = await page.evaluate(() => (crossOriginIsolated ? "5 us (cross-origin isolated)" : "100 us"));
  const { result } = bench;
  console.log(
    JSON.stringify(
      {
        characters: CHARACTERS,
        frames: result.frames,
        wasm: {
          ms_per_frame: result.ms_per_frame,
          ms_per_frame_median: result.ms_per_frame_median,
          ms_per_frame_p95: result.ms_per_frame_p95,
          us_per_character_frame: result.us_per_character_frame,
          step_ms: result.step_ms,
          pose_ms: result.pose_ms,
          three_ms: result.three_ms,
          timer_resolution: timerResolution,
        },
        native,
        wasm_over_native: result.ms_per_frame / native.ms_per_frame,
        target_ms_per_frame: TARGET_MS,
        met: result.ms_per_frame < TARGET_MS,
        browser: await page.evaluate(() => navigator.userAgent.match(/Chrome\/[\d.]+/)?.[0] ?? navigator.userAgent),
      },
      null,
      2,
    ),
  );
} catch (error) {
  console.error(`bench failed: ${error.message}`);
  process.exitCode = 1;
} finally {
  await browser.close();
  await server.stop();
}
