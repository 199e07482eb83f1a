"""Fitting and playing need neither scipy nor matplotlib (the extras cpgmotion[eval] and
cpgmotion[plots]); what needs one says which extra to install, in one line."""

import json
import subprocess
import sys

import pytest

from cpgmotion import load_model, synth_take
from cpgmotion._native import synthetic_walk

# Run first in each subprocess: an import hook before every other finder, so importing
# scipy or matplotlib (or any of their modules) fails as where they are not installed.
BLOCK = """
import sys

class Uninstalled:
    def find_spec(self, name, path=None, target=None):
        if name.partition(".")[0] in ("scipy", "matplotlib"):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)

sys.meta_path.insert(0, Uninstalled())
"""


def run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", BLOCK + code], capture_output=True, text=True, timeout=300)


def cli(*args: str) -> subprocess.CompletedProcess:
    """The ``cpgmotion`` script's entry point without scipy and matplotlib."""
    return run(f"sys.argv = ['cpgmotion', *{list(args)!r}]\nfrom cpgmotion.cli import main\nmain()\n")


@pytest.fixture(scope="module")
def clip(tmp_path_factory):
    path = tmp_path_factory.mktemp("clip") / "walk.bvh"
    path.write_text(synthetic_walk(seed=3, cycles=5).to_bvh())
    return path


def test_the_block_hides_both_packages():
    result = run("import scipy\n")
    assert result.returncode == 1
    assert "ModuleNotFoundError: No module named 'scipy'" in result.stderr
    result = run("from matplotlib.figure import Figure\n")
    assert result.returncode == 1
    assert "ModuleNotFoundError: No module named 'matplotlib'" in result.stderr


def test_the_python_api_fits_and_plays_without_them(clip):
    result = run(
        f"""
import json
import cpgmotion
model = cpgmotion.fit(cpgmotion.read_clip({str(clip)!r}))
player = cpgmotion.Player(model, n_characters=2, seed=1)
player.set_speed(0, 1.5, ramp=0.5)
for _ in range(60):
    player.advance(1 / 60)
take = cpgmotion.synth_take(model, duration=2.0, fps=30.0, speed=1.2)
loaded = [name for name in sys.modules if name.split('.')[0] in ('scipy', 'matplotlib')]
print(json.dumps({{"frames": take.frames, "finite": bool((abs(player.rotations()) <= 1).all()), "loaded": loaded}}))
"""
    )
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report == {"frames": 60, "finite": True, "loaded": []}


def test_the_cli_fits_and_synthesises_without_them(clip, tmp_path):
    model, take = tmp_path / "walk.json", tmp_path / "take.bvh"
    result = cli("fit", str(clip), "-o", str(model))
    assert result.returncode == 0, result.stderr
    result = cli("synth", str(model), "-o", str(take), "--duration", "3", "--fps", "30", "--speed", "1.3")
    assert result.returncode == 0, result.stderr
    # The same take as with every package installed.
    assert take.read_text() == synth_take(load_model(model), duration=3.0, fps=30.0, speed=1.3).to_bvh()


PLOTS = "matplotlib is not installed (needed by the figures): pip install 'cpgmotion[plots]'"
OPTIMISERS = "scipy is not installed (needed by the optimisers ga, simplex and anneal): pip install 'cpgmotion[eval]'"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["figure", "2", "--out", "{out}"], PLOTS),
        (["demo", "--out", "{out}"], PLOTS),
        (
            ["evaluate", "--out", "{out}/benchmarks.md"],
            "scipy is not installed (needed by the evaluation): pip install 'cpgmotion[eval]'",
        ),
        (["compare-optimisers", "{clip}", "--seeds", "1", "--out", "{out}/optimisers.md"], OPTIMISERS),
        (["fit", "{clip}", "-o", "{out}/walk.json", "--method", "ga"], OPTIMISERS),
    ],
)
def test_a_command_that_needs_an_extra_names_it_in_one_line(clip, tmp_path, args, message):
    out = tmp_path / "out"
    out.mkdir()
    result = cli(*[a.format(out=out, clip=clip) for a in args])
    assert result.returncode == 2, result.stderr
    assert result.stderr.splitlines() == [f"error: {message}"]
    assert list(out.iterdir()) == []  # nothing written


def test_the_library_raises_missing_extra_naming_it(clip):
    result = run(
        f"""
import cpgmotion
from cpgmotion.extras import MissingExtra
try:
    import cpgmotion.figures.take
except MissingExtra as exc:
    print(type(exc).__name__, isinstance(exc, ModuleNotFoundError), exc.name, exc)
try:
    cpgmotion.fit(cpgmotion.read_clip({str(clip)!r}), method="simplex")
except MissingExtra as exc:
    print(exc)
"""
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines() == [
        "MissingExtra True matplotlib matplotlib is not installed (needed by the figures): "
        "pip install 'cpgmotion[plots]'",
        "scipy is not installed (needed by the optimisers ga, simplex and anneal): pip install 'cpgmotion[eval]'",
    ]
