"""The core gives the same bits natively and compiled to WebAssembly.

`crates/core/examples/trace_digest.rs` prints the exact bits of a humanoid run under a
schedule, a batch stepped by mixed frame times, and the analysis functions. It is built
for this machine (native SIMD) and for wasm32-wasip1 (run by Node's WASI), and the two
outputs must be identical.
"""

import json
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RUNNER = ROOT / "tests" / "wasm" / "run_wasi.mjs"


def build_example(*target: str) -> Path:
    """Builds the trace_digest example and returns the path of its program."""
    cmd = [
        "cargo",
        "build",
        "--release",
        "--locked",
        "-p",
        "cpgmotion-core",
        "--example",
        "trace_digest",
        "--message-format=json-render-diagnostics",
        *target,
    ]
    out = subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        message = json.loads(line)
        if message.get("reason") == "compiler-artifact" and message["target"]["name"] == "trace_digest":
            program = message.get("executable") or next(f for f in message["filenames"] if f.endswith(".wasm"))
            return Path(program)
    raise AssertionError("cargo built no trace_digest program")


@pytest.mark.skipif(shutil.which("node") is None, reason="Node.js is needed to run the wasm build")
def test_native_and_wasm_runs_are_bit_identical():
    native = subprocess.run([build_example()], check=True, capture_output=True, text=True).stdout
    wasm_program = build_example("--target", "wasm32-wasip1")
    wasm = subprocess.run(
        ["node", "--no-warnings", RUNNER, wasm_program], check=True, capture_output=True, text=True
    ).stdout
    native_lines, wasm_lines = native.split(), wasm.split()
    assert len(native_lines) > 900
    differing = [i for i, (a, b) in enumerate(zip(native_lines, wasm_lines)) if a != b]
    assert len(wasm_lines) == len(native_lines) and not differing, f"first differences at {differing[:5]}"


# The browser's wasm core (web/pkg, `make web/pkg`) playing a plan of player calls: one
# JSON object on stdin {model (the model file's text), characters, seed, frame_time,
# frames, calls: [{frame, method, args}] (before the advance of that frame)}; prints the
# exact bits of every frame's rotations and root positions and the take of character 0.
WASM_PLAYER = """
import { readFileSync } from "node:fs";
const pkg = process.argv[1];
const core = await import(pkg + "/cpgmotion_wasm.js");
core.initSync({ module: readFileSync(pkg + "/cpgmotion_wasm_bg.wasm") });
const plan = JSON.parse(readFileSync(0, "utf8"));
const model = core.Model.fromJson(plan.model, "model.json");
const player = new core.Player(model, null, plan.characters, plan.seed);
player.startRecording(1 / plan.frame_time);
const hex = (a) => Buffer.from(Float64Array.from(a).buffer).toString("hex");
const frames = [];
for (let f = 0; f < plan.frames; f++) {
  for (const c of plan.calls) if (c.frame === f) player[c.method](...c.args);
  player.advance(plan.frame_time);
  frames.push([hex(player.allRotations()), hex(player.allRootPositions())]);
}
console.log(JSON.stringify({ frames, take: player.takeBvh() }));
"""


def wasm_package() -> Path:
    """The browser's wasm core, built (or found up to date) by the Makefile's one rule for it."""
    subprocess.run(["make", "--quiet", "web/pkg"], cwd=ROOT, check=True, capture_output=True, text=True)
    return ROOT / "web" / "pkg"
