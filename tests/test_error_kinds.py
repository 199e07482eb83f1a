"""Each kind of error is its own exception class under CpgmotionError, from the native
module and from the package's own file reading, with the core's one-line message; the
CLI exits 2 with that line whatever the kind."""

import pickle
import subprocess
import sys
from pathlib import Path

import pytest

import cpgmotion
from cpgmotion import (
    CpgmotionError,
    CpgmotionIOError,
    FileFormatError,
    InvalidInputError,
    NotCyclicError,
    Player,
    fit,
    load_model,
    read_bvh,
)
from cpgmotion import _native
from cpgmotion.files import FileError, atomic_write, read_text_input
from cpgmotion.fitting import save_model

MOCAP = Path(__file__).resolve().parents[2] / "shared" / "mocap"
NON_CYCLIC = MOCAP / "noncyclic" / "cmu_62_07_hammering_nearly_static.bvh"

KINDS = (FileFormatError, InvalidInputError, NotCyclicError, CpgmotionIOError)

TINY_BVH = (
    "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  End Site\n  {\n    OFFSET 0 -4 0\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n1 2 3 0 0 0\n1 2 4 0 0 0\n"
)


@pytest.fixture(scope="module")
def model() -> cpgmotion.Model:
    return fit(_native.synthetic_walk())


def raised(cls: type[CpgmotionError], call) -> str:
    """The one-line message of the `cls` that `call()` raises, which is a CpgmotionError
    and of no other kind."""
    with pytest.raises(cls) as info:
        call()
    error = info.value
    assert isinstance(error, CpgmotionError) and isinstance(error, ValueError)
    assert [kind for kind in KINDS if isinstance(error, kind)] == [cls]
    message = str(error)
    assert message and "\n" not in message
    return message


def test_the_classes_are_one_hierarchy_exported_from_both_modules():
    for cls in KINDS:
        assert issubclass(cls, CpgmotionError)
        assert getattr(_native, cls.__name__) is cls
        assert cls.__name__ in cpgmotion.__all__
    assert issubclass(CpgmotionIOError, OSError) and not issubclass(FileFormatError, OSError)
    assert issubclass(FileError, CpgmotionIOError)
    # Importable by their module's name, so a traceback names them and they pickle.
    for cls in (CpgmotionError, *KINDS):
        assert cls.__module__ == "cpgmotion._native"
        again = pickle.loads(pickle.dumps(cls("walk.bvh: problem")))
        assert type(again) is cls and str(again) == "walk.bvh: problem"


def test_a_malformed_bvh_is_a_file_format_error_naming_file_and_line(tmp_path):
    bad = tmp_path / "walk.bvh"
    bad.write_text(TINY_BVH.replace("1 2 4 0", "1 2 abc 0"))
    message = raised(FileFormatError, lambda: read_bvh(str(bad)))
    assert message.startswith(f"{bad}:15: "), message
    assert "abc" in message


def test_a_bad_model_file_is_a_file_format_error(tmp_path, model):
    spoiled = tmp_path / "spoiled.json"
    spoiled.write_text(model.to_json().replace('"period": ', '"period": -', 1))
    message = raised(FileFormatError, lambda: load_model(spoiled))
    assert message.startswith(f"{spoiled}: invalid model: "), message
    binary = tmp_path / "binary.json"
    binary.write_bytes(b"{\xff}")
    assert "not UTF-8" in raised(FileFormatError, lambda: load_model(binary))
    assert "not UTF-8" in raised(FileFormatError, lambda: read_text_input(binary, "control script"))


def test_bad_controls_and_parameters_are_invalid_input(model):
    player = Player(model)
    message = raised(InvalidInputError, lambda: player.set_speed(0, 9.0))
    assert message.startswith("invalid speed: 9 (must be a factor from 0.5 to 2"), message
    assert raised(InvalidInputError, lambda: player.set_speed(3, 1.0)) == "character 3 out of range (the player has 1)"
    assert (
        raised(InvalidInputError, lambda: player.set_speed(-1, 1.0)) == "character -1 out of range (the player has 1)"
    )
    assert raised(InvalidInputError, lambda: player.set_tonic(0, "toes", 1.0, 1.0)).startswith("unknown controller")
    assert raised(InvalidInputError, lambda: _native.NetworkSpec.humanoid(stiffness=-1.0)).startswith("invalid ")


def test_the_packages_own_argument_checks_are_invalid_input():
    motion = _native.synthetic_walk()
    assert raised(InvalidInputError, lambda: fit(motion, method="newton")).startswith("unknown method 'newton'")
    assert raised(InvalidInputError, lambda: fit(motion, method="ga", seed=-1)).startswith("invalid seed -1")
    trace = cpgmotion.simulate(_native.NetworkSpec.single(), 0.1)
    assert raised(InvalidInputError, lambda: trace.column("knee")).startswith("unknown controller 'knee'")
    assert raised(InvalidInputError, lambda: trace.column("joint", "speed")).startswith("unknown variable 'speed'")


def test_the_binding_asks_the_core_whether_a_channel_exists():
    problem = _native.FitProblem(_native.synthetic_walk())
    n = len(problem.channel_names)
    for call in (problem.target, problem.unit_factor, lambda c: problem.fourier_rms(c, 2)):
        assert raised(InvalidInputError, lambda: call(n)) == f"no channel {n}: the clip has {n}"


@pytest.mark.skipif(not NON_CYCLIC.is_file(), reason=f"no motion capture at {MOCAP}")
def test_a_clip_without_a_cycle_is_not_cyclic():
    motion = read_bvh(str(NON_CYCLIC))
    message = raised(NotCyclicError, lambda: fit(motion))
    assert message.startswith("the clip is not cyclic: "), message


def test_a_clip_too_short_to_analyse_is_not_cyclic(tmp_path):
    one = tmp_path / "one.bvh"
    one.write_text(TINY_BVH.replace("Frames: 2", "Frames: 1").replace("1 2 4 0 0 0\n", ""))
    message = raised(NotCyclicError, lambda: read_bvh(str(one)).inspect())
    assert message == f"{one}: clip too short: 1 frame (the analysis needs 2)"


def test_files_that_cannot_be_read_are_io_errors_and_os_errors(tmp_path):
    missing = tmp_path / "missing.bvh"
    for call in (
        lambda: read_bvh(str(missing)),
        lambda: load_model(missing),
        lambda: _native.read_asf_amc(str(missing), str(missing)),
        lambda: read_text_input(missing, "roles file"),
    ):
        message = raised(CpgmotionIOError, call)
        assert message.startswith(f"{missing}: "), message
    with pytest.raises(OSError):
        read_bvh(str(missing))
    assert raised(CpgmotionIOError, lambda: read_bvh(str(tmp_path))).startswith(f"{tmp_path}: is a directory")
    assert raised(CpgmotionIOError, lambda: read_text_input(tmp_path, "roles file")).startswith(f"{tmp_path}: not a")


def test_an_output_that_cannot_be_written_is_an_io_error(tmp_path, model):
    nowhere = tmp_path / "no such folder" / "model.json"
    message = raised(CpgmotionIOError, lambda: save_model(model, nowhere))
    assert message.startswith(f"{nowhere}: cannot be written"), message
    with pytest.raises(FileError):
        with atomic_write(tmp_path):
            pass


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cpgmotion.cli", *args], capture_output=True, text=True, timeout=120)


@pytest.mark.skipif(not NON_CYCLIC.is_file(), reason=f"no motion capture at {MOCAP}")
def test_the_cli_exits_2_with_one_line_for_every_kind(tmp_path):
    bad = tmp_path / "bad.bvh"
    bad.write_text(TINY_BVH.replace("1 2 4 0", "1 2 abc 0"))
    out = tmp_path / "m.json"
    for args, line in (
        (["inspect", str(bad)], f"error: {bad}:15: "),
        (["fit", str(NON_CYCLIC), "--out", str(out)], f"error: {NON_CYCLIC}: the clip is not cyclic: "),
        (["inspect", str(tmp_path / "missing.bvh")], f"error: {tmp_path / 'missing.bvh'}: "),
    ):
        r = cli(*args)
        assert r.returncode == 2, (args, r.stderr)
        assert r.stderr.startswith(line) and r.stderr.count("\n") == 1, (args, r.stderr)
        assert "Traceback" not in r.stderr
    assert not out.exists()
