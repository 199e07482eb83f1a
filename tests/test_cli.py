"""The command line, run as a user runs it (a subprocess), outputs and errors."""

import json
import subprocess
import sys

import numpy as np
import pytest

from cpgmotion import DEFAULT_DT, HUMANOID_CONTROLLERS, NetworkSpec, simulate

HEADER = "t," + ",".join(f"theta_{name}" for name in HUMANOID_CONTROLLERS)
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cpgmotion.cli", *args], capture_output=True, text=True, timeout=120)


def read_csv(text: str) -> tuple[str, np.ndarray]:
    header, *rows = text.splitlines()
    return header, np.array([[float(v) for v in row.split(",")] for row in rows])


def test_simulate_writes_the_trace_as_csv(tmp_path):
    out = tmp_path / "run.csv"
    result = cli("simulate", "--stiffness", "80", "--duration", "2", "--out", str(out))
    assert result.returncode == 0, result.stderr
    header, values = read_csv(out.read_text())
    trace = simulate(NetworkSpec.humanoid(80.0), 2.0)
    assert header == HEADER
    assert values.shape == (trace.n_samples, 1 + 7)
    np.testing.assert_array_equal(values[:, 0], trace.time)
    np.testing.assert_array_equal(values[:, 1:], trace.theta)
    assert list(tmp_path.iterdir()) == [out]  # no temporary file left behind


def test_simulate_applies_dt_and_tonic_and_writes_stdout_without_out():
    result = cli("simulate", "--stiffness", "50", "--duration", "1", "--dt", "0.001", "--tonic", "1.2,0.8")
    assert result.returncode == 0, result.stderr
    header, values = read_csv(result.stdout)
    spec = (
        NetworkSpec.humanoid(50.0).with_dt(0.001).with_parameter("*", "tonic1", 1.2).with_parameter("*", "tonic2", 0.8)
    )
    trace = simulate(spec, 1.0)
    assert header == HEADER
    assert values.shape == (1001, 8)
    np.testing.assert_array_equal(values[:, 1:], trace.theta)


@pytest.mark.parametrize(
    ("args", "named"),
    [
        (["--stiffness", "-1"], "stiffness"),
        (["--stiffness", "0"], "stiffness"),
        (["--stiffness", "nan"], "stiffness"),
        (["--stiffness", "40", "--dt", "0"], "dt"),
        (["--stiffness", "40", "--tonic", "a,b"], "tonic"),
        (["--stiffness", "40", "--tonic", "1.2"], "tonic"),
        (["--stiffness", "40", "--tonic", "1,2,3"], "tonic"),
        (["--stiffness", "40", "--tonic", "1,inf"], "tonic"),
        (["--stiffness", "40", "--tonic", "0,1"], "tonic1"),
        (["--stiffness", "40", "--duration", "-3"], "duration"),
    ],
)
def test_simulate_rejects_bad_values_in_one_line(tmp_path, args, named):
    out = tmp_path / "run.csv"
    result = cli("simulate", *args, "--out", str(out))
    assert result.returncode == 2
    assert result.stdout == ""
    assert "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and named in lines[0], result.stderr
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_unwritable_output_is_one_line_error(tmp_path):
    out = tmp_path / "missing" / "run.csv"
    result = cli("simulate", "--stiffness", "40", "--duration", "1", "--out", str(out))
    assert result.returncode == 2
    assert result.stderr.startswith("error: ") and result.stderr.count("\n") == 1, result.stderr
    assert str(out) in result.stderr


def test_figure_2_writes_two_pngs(tmp_path):
    result = cli("figure", "2", "--out", str(tmp_path / "figs"))
    assert result.returncode == 0, result.stderr
    pngs = sorted((tmp_path / "figs").glob("*.png"))
    assert [p.name for p in pngs] == ["figure2a.png", "figure2b.png"]
    for png in pngs:
        data = png.read_bytes()
        assert data.startswith(PNG_SIGNATURE) and len(data) > 10_000
    assert "Hz" in result.stdout


def test_unknown_figure_exits_2(tmp_path):
    result = cli("figure", "7", "--out", str(tmp_path))
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == ["error: no figure 7 (available: 2, 3, 5)"]
    assert list(tmp_path.iterdir()) == []


def test_bench_json_reports_both_speeds_and_the_fit_times():
    result = cli("bench", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    for key in ("ns_per_controller_step_single", "ns_per_controller_step_batch", "fit_ms_auto", "fit_ms_paper"):
        assert isinstance(report[key], float) and report[key] > 0, key
    assert report["n_controllers"] == 7 and report["n_characters"] == 1000


def test_demo_writes_outputs_and_prints_the_summary(tmp_path):
    out = tmp_path / "out"
    result = cli("demo", "--out", str(out))
    assert result.returncode == 0, result.stderr
    names = sorted(p.name for p in out.iterdir())
    assert names == [
        "demo_script.toml",
        "demo_take.bvh",
        "demo_take.png",
        "demo_walk.bvh",
        "demo_walk.model.json",
        "demo_walk.report.json",
        "figure2a.png",
        "figure2b.png",
        "figure3_demo_walk.png",
        "figure5a.png",
        "figure5b.png",
        "humanoid.csv",
        "summary.txt",
    ]
    summary = (out / "summary.txt").read_text()
    assert result.stdout.startswith(summary)
    rows = [line.split() for line in summary.splitlines()]
    table = {row[0]: [float(v) for v in row[1:]] for row in rows if row[:1] and row[0] in HUMANOID_CONTROLLERS}
    assert sorted(table) == sorted(HUMANOID_CONTROLLERS)
    frequencies = [row[0] for row in table.values()]
    assert max(frequencies) / min(frequencies) < 1.001  # one common frequency
    assert abs(abs(table["hip_r"][2]) - 180.0) <= 10.0  # hips in anti-phase
    assert "figure 2a" in summary and "figure 2b" in summary and "figure 3 demo_walk.bvh" in summary
    # The embedded clip is cyclic and its fit reproduces the clip's period.
    report = json.loads((out / "demo_walk.report.json").read_text())
    assert "embedded clip (synthetic walk, seed 1)" in summary and "cyclic: periodicity" in summary
    assert abs(report["network_period"] / report["period"] - 1) < 0.005 and report["harmonics"] == "auto"
    header, values = read_csv((out / "humanoid.csv").read_text())
    assert header == HEADER and values.shape == (round(30.0 / DEFAULT_DT) + 1, 8)
