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
