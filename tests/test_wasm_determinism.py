"""The core gives the same bits natively and compiled to WebAssembly.

`crates/core/examples/trace_digest.rs` prints the exact bits of a humanoid run under a
schedule, a batch stepped by mixed frame times, and the analysis functions. It is built
for this machine (native SIMD) and for wasm32-wasip1 (run by Node's WASI), and the two
outputs must be identical. A seeded steered take must also be the same in the Python
binding and in the browser's wasm core (web/pkg) run by Node.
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


# The browser's wasm core (web/pkg, `make web/pkg`) playing a plan: one JSON object on
# stdin {model (the model file's text), characters, seed, frame_time, frames, calls:
# [{frame, method, args}] (each after the advance of that frame, frame 0 before any)};
# prints the exact bits (hex of little-endian doubles) of every frame's rotations and root
# positions, and the take of character 0 recorded from frame 0.
WASM_PLAYER = """
import { readFileSync } from "node:fs";
const pkg = process.argv[1];
const core = await import(pkg + "/cpgmotion_wasm.js");
core.initSync({ module: readFileSync(pkg + "/cpgmotion_wasm_bg.wasm") });
const plan = JSON.parse(readFileSync(0, "utf8"));
const model = core.Model.fromJson(plan.model, "model.json");
const player = new core.Player(model, null, plan.characters, plan.seed);
const hex = (a) => Buffer.from(Float64Array.from(a).buffer).toString("hex");
const calls = (f) => { for (const c of plan.calls) if (c.frame === f) player[c.method](...c.args); };
calls(0);
player.startRecording(1 / plan.frame_time);
const frames = [[hex(player.allRotations()), hex(player.allRootPositions())]];
for (let f = 1; f < plan.frames; f++) {
  player.advance(plan.frame_time);
  calls(f);
  frames.push([hex(player.allRotations()), hex(player.allRootPositions())]);
}
console.log(JSON.stringify({ frames, take: player.takeBvh() }));
"""


def wasm_package() -> Path:
    """The browser's wasm core, built (or found up to date) by the Makefile's one rule for it."""
    subprocess.run(["make", "--quiet", "web/pkg"], cwd=ROOT, check=True, capture_output=True, text=True)
    return ROOT / "web" / "pkg"


@pytest.mark.skipif(shutil.which("node") is None, reason="Node.js is needed to run the wasm build")
def test_a_seeded_steered_take_is_bit_identical_native_and_wasm():
    """Steered characters (a heading change, an open and a looped path, a turn rate, with
    noise and planted feet) give the same bits per frame in the native Player and the
    browser's; so does the take of character 0 (a path from t = 0, a heading change at
    1.5 s), as `synth_take` records it from a control script."""
    from cpgmotion import Player, fit
    from cpgmotion._native import synth_take, synthetic_walk

    model = fit(synthetic_walk())
    fps, frames, seed = 60.0, 240, 7
    # Ground points in the synthetic walk's units (about metres: it walks 1.3 per second).
    path = [[0.0, 0.0], [1.0, 2.5], [3.0, 3.0], [4.0, 1.0]]
    loop = [[0.0, 0.0], [1.5, 1.5], [0.0, 3.0], [-1.5, 1.5]]
    turn_at = 90  # frame of the heading change: 1.5 s, exact at 60 fps
    calls = [
        {"frame": 0, "method": "setPath", "args": [0, [c for p in path for c in p], False]},
        {"frame": 0, "method": "setNoise", "args": [1, 0.5]},
        {"frame": 0, "method": "setPath", "args": [1, [c for p in loop for c in p], True]},
        {"frame": 0, "method": "setTurnRate", "args": [2, -40.0]},
        {"frame": turn_at, "method": "setHeading", "args": [0, -120.0]},
        {"frame": 150, "method": "setHeading", "args": [2, 75.0]},
    ]
    native_names = {
        "setPath": "set_path",
        "setNoise": "set_noise",
        "setTurnRate": "set_turn_rate",
        "setHeading": "set_heading",
    }

    player = Player(model, None, 3, seed)
    native_frames = []
    for f in range(frames):
        if f > 0:
            player.advance(1 / fps)
        for c in (c for c in calls if c["frame"] == f):
            args = list(c["args"])
            if c["method"] == "setPath":
                args[1] = [args[1][i : i + 2] for i in range(0, len(args[1]), 2)]
            getattr(player, native_names[c["method"]])(*args)
        native_frames.append([player.rotations().tobytes().hex(), player.root_positions().tobytes().hex()])
    script = f"[[event]]\ntime = {turn_at / fps}\nheading = -120\n"
    native_take = synth_take(model, frames / fps, fps, script=script, seed=seed, steer=("path", path, False)).to_bvh()

    plan = {
        "model": model.to_json(),
        "characters": 3,
        "seed": seed,
        "frame_time": 1 / fps,
        "frames": frames,
        "calls": calls,
    }
    out = subprocess.run(
        ["node", "--input-type=module", "-e", WASM_PLAYER, str(wasm_package())],
        input=json.dumps(plan),
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    wasm = json.loads(out)
    differing = [f for f in range(frames) if wasm["frames"][f] != native_frames[f]]
    assert not differing, f"wasm and native poses differ from frame {differing[0]} on"
    # The steering acted: each character ended up heading its own way, and the take turned.
    headings = player.heading()
    assert len({round(float(h)) for h in headings}) == 3, headings
    assert abs(float(headings[0]) + 120) < 5, headings
    assert wasm["take"] == native_take, "the wasm take differs from synth_take's"
