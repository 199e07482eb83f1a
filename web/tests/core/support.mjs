// Shared by the Node tests of the wasm core's API (web/pkg, built by `make web/pkg`):
// loads the module synchronously, finds the repository's venv and ../shared/mocap, and
// runs native_poses.py (the same plans through the Python binding).

import { existsSync, readFileSync } from "node:fs";
import { spawnSync } from "node:child_process";
import { fileURLToPath } from "node:url";
import path from "node:path";

const here = path.dirname(fileURLToPath(import.meta.url));
export const repo = path.resolve(here, "../../..");
export const mocap = path.resolve(repo, "../shared/mocap");
const pkg = path.join(repo, "web/pkg");
const venvBin = path.join(repo, ".venv/bin");

if (!existsSync(path.join(pkg, "cpgmotion_wasm.js"))) {
  throw new Error(`no wasm core at ${pkg}: build it with \`make web/pkg\``);
}
export const core = await import(path.join(pkg, "cpgmotion_wasm.js"));
core.initSync({ module: readFileSync(path.join(pkg, "cpgmotion_wasm_bg.wasm")) });

/** Why a test needing motion capture must skip, or false when ../shared/mocap is there. */
export function noMocap() {
  return existsSync(mocap) ? false : `no motion capture at ${mocap} (the test needs ../shared/mocap)`;
}

/** Why a test needing the Python front must skip, or false when the venv is there. */
export function noVenv() {
  return existsSync(path.join(venvBin, "python")) ? false : `no ${venvBin}/python (run \`make setup\`)`;
}

/** Runs `.venv/bin/NAME ARGS`, with `input` on stdin; returns its stdout (throws on failure). */
export function runVenv(name, args, input = "") {
  const r = spawnSync(path.join(venvBin, name), args, { input, encoding: "utf8", maxBuffer: 1 << 28 });
  if (r.status !== 0) throw new Error(`${name} ${args.join(" ")} failed (${r.status}): ${r.stderr}`);
  return r.stdout;
}

/** The exact bits of doubles, as hex of their little-endian bytes (numpy's tobytes().hex()). */
export function hex(values) {
  const a = values instanceof Float64Array ? values : Float64Array.from(values);
  return Buffer.from(a.buffer, a.byteOffset, a.byteLength).toString("hex");
}

/** Calls `fn` and returns the Error it throws (fails if it throws none or a non-Error). */
export function thrown(fn) {
  try {
    fn();
  } catch (e) {
    if (!(e instanceof Error)) throw new Error(`threw a non-Error: ${String(e)}`);
    return e;
  }
  throw new Error(`did not throw: ${fn}`);
}

// A BVH small enough to write by hand: a root with position channels and one child.
export const TINY_BVH = [
  "HIERARCHY",
  "ROOT Hips",
  "{",
  "  OFFSET 0 0 0",
  "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
  "  JOINT Knee",
  "  {",
  "    OFFSET 0 -4 0",
  "    CHANNELS 3 Zrotation Xrotation Yrotation",
  "    End Site",
  "    {",
  "      OFFSET 0 -4 0",
  "    }",
  "  }",
  "}",
  "MOTION",
  "Frames: 2",
  "Frame Time: 0.1",
  "1 2 3 0 0 0 0 90 0",
  "1 2 4 0 0 0 0 0 0",
  "",
].join("\n");
