"""The core's model view is what every front shows: the channel the CLI's fit report
prints for a hip or knee is the view's main channel of that role (the one the page
plots), the view holds the model's own roles, tonics and units, and the roles the fronts
list are the core's."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cpgmotion import load_model
from cpgmotion._native import FLEXION_ROLES, fit_motion, synthetic_walk

MOCAP = Path(__file__).resolve().parents[1].parent / "shared" / "mocap"
WALK = MOCAP / "walk" / "cmu_02_01_walk.bvh"
#: A role's line of `cpgmotion fit`'s summary: "  hip_l   LeftUpLeg.rx   1.234 deg ...".
REPORT_LINE = re.compile(r"^  (\w+)\s+(\S+)\s+[0-9.]+ deg \(Fourier")


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cpgmotion.cli", *args], capture_output=True, text=True, timeout=300)


@pytest.mark.skipif(not WALK.is_file(), reason=f"no motion capture at {MOCAP}")
def test_the_views_main_channel_of_each_role_is_the_one_the_fit_report_prints(tmp_path):
    out = tmp_path / "walk.json"
    result = cli("fit", str(WALK), "-o", str(out))
    assert result.returncode == 0, result.stderr
    printed = dict(m.groups() for m in map(REPORT_LINE.match, result.stdout.splitlines()) if m)
    # The report prints a line for each of the core's flexion roles, in their order.
    assert list(printed) == list(FLEXION_ROLES), result.stdout
    assert printed["hip_l"] == "LeftUpLeg.rx"
    model = load_model(out)
    view = model.view()
    names = [c["name"] for c in view["channels"]]
    for role, channel in printed.items():
        assert names[view["main_channels"][role]] == channel, role
        assert view["main_channels"][role] == model.role_channel(role)
        assert channel.startswith(view["roles"][role] + ".r"), role


def test_the_view_holds_the_models_roles_tonics_and_units():
    model = fit_motion(synthetic_walk())
    view = model.view()
    assert view["roles"] == dict(model.roles)
    assert list(view["roles"]) == [r for r, _ in model.roles]  # role order
    assert [(c["name"], c["tonic"]) for c in view["controllers"]] == list(zip(model.controller_names, model.tonics))
    assert [c["name"] for c in view["channels"]] == model.channel_names
    assert [c["unit"] for c in view["channels"]] == model.units
    assert np.array_equal([c["factor"] for c in view["channels"]], model.unit_factors)
    assert view["flexion_roles"] == list(FLEXION_ROLES) == ["hip_l", "hip_r", "knee_l", "knee_r"]
    assert set(view["main_channels"]) == set(view["roles"])
    for role, c in view["main_channels"].items():
        joint = model.channel_names.index(view["roles"][role] + ".rx")
        # Of the joint's three rotation components, the one whose mean cycle varies most.
        spread = np.var(np.asarray(model.mean_cycles)[:, joint : joint + 3], axis=0)
        assert c == joint + int(np.argmax(spread)), role


def test_the_view_of_a_loaded_model_is_that_of_the_fitted_one(tmp_path):
    model = fit_motion(synthetic_walk())
    path = tmp_path / "m.json"
    path.write_text(model.to_json())
    # Exact numbers: the JSON of both views is the same text.
    assert json.dumps(load_model(path).view()) == json.dumps(model.view())
