"""The core agrees with the plain numpy implementation of the same equations."""

import re

import numpy as np
import pytest
import reference_cpg

from cpgmotion import STATE_VARIABLES, Change, CpgmotionError, NetworkSpec, simulate

TOLERANCE = 1e-9
DURATION = 10.0


def max_differences(spec, duration, schedule=(), initial=None, **overrides):
    """Largest |core - reference| of every recorded variable."""
    core = simulate(spec, duration, schedule, initial)
    reference = reference_cpg.simulate(spec, duration, schedule, initial, **overrides)
    assert set(reference) == {"time", "y", *STATE_VARIABLES}
    return {name: float(np.max(np.abs(getattr(core, name) - values))) for name, values in reference.items()}


def test_humanoid_matches_reference_over_10_s():
    differences = max_differences(NetworkSpec.humanoid(), DURATION)
    assert max(differences.values()) <= TOLERANCE, differences


def test_humanoid_matches_reference_under_a_schedule():
    spec = NetworkSpec.humanoid()
    k = spec.controllers()[0]["stiffness"]
    schedule = [
        Change(3.0, "hip_l", "stiffness", 1.5 * k),
        Change(3.0, "*", "damping", 0.04 * k),
        Change(6.0, "*", "tonic1", 1.3),
        Change(6.0, "knee_r", "tonic2", 0.7),
    ]
    differences = max_differences(spec, DURATION, schedule)
    assert max(differences.values()) <= TOLERANCE, differences
    # The schedule matters: without it the run is far from the scheduled one.
    unscheduled = simulate(spec, DURATION)
    assert np.max(np.abs(unscheduled.theta - simulate(spec, DURATION, schedule).theta)) > 0.1


def test_matches_reference_from_a_given_initial_state():
    spec = NetworkSpec.humanoid()
    initial = spec.start_state() + np.random.default_rng(7).normal(0.0, 0.2, (7, 6))
    differences = max_differences(spec, DURATION, initial=initial)
    assert max(differences.values()) <= TOLERANCE, differences


@pytest.mark.parametrize(
    "override",
    [{"feedback_gain": 5.001}, {"tau_a": 2.001}, {"mutual_inhibition": 2.001}],
)
def test_comparison_fails_when_the_reference_differs(override):
    differences = max_differences(NetworkSpec.humanoid(), DURATION, **override)
    assert differences["theta"] > 1e3 * TOLERANCE, differences


def test_angle_coupling_and_dampers_match_reference_and_matter():
    humanoid = NetworkSpec.humanoid()
    # Both signs, and an edge with only an angle path and a damper.
    couplings = [(f, t, w, 0.7 * g, 0.8 * e) for f, t, w, g, e in humanoid.couplings]
    couplings.append(("knee_l", "knee_r", 0.0, -0.5, -0.3))
    spec = NetworkSpec(humanoid.controllers(), couplings, humanoid.dt)
    initial = spec.start_state() + np.random.default_rng(3).normal(0.0, 0.2, (7, 6))
    differences = max_differences(spec, DURATION, initial=initial)
    assert max(differences.values()) <= TOLERANCE, differences
    neurons_only = NetworkSpec(humanoid.controllers(), [c[:3] for c in couplings], humanoid.dt)
    no_dampers = NetworkSpec(humanoid.controllers(), [c[:4] for c in couplings], humanoid.dt)
    runs = [simulate(s, DURATION, initial=initial).theta for s in (neurons_only, no_dampers, spec)]
    apart = [np.max(np.abs(run - runs[2])) for run in runs[:2]]
    assert min(apart) > 0.1, apart


@pytest.mark.parametrize("n", [8, 11])
def test_networks_of_a_full_vector_and_beyond_match_reference(n):
    # 8 controllers fill one record of the core's controller-per-lane layout; 11 do not
    # fit, and run one character per lane instead.
    template = NetworkSpec.humanoid().controllers()[0]
    controllers = [{**template, "name": f"c{i}", "start_bias": 0.05 * (-1) ** i} for i in range(n)]
    ring = [(f"c{i}", f"c{(i + 1) % n}", 1.5, 0.4, 0.6) for i in range(n)]
    couplings = ring + [(f"c{i}", f"c{(i + 3) % n}", -0.5, 0.0) for i in range(0, n, 2)]
    spec = NetworkSpec(controllers, couplings, NetworkSpec.humanoid().dt)
    initial = spec.start_state() + np.random.default_rng(n).normal(0.0, 0.2, (n, 6))
    differences = max_differences(spec, DURATION, initial=initial)
    assert max(differences.values()) <= TOLERANCE, differences


@pytest.mark.parametrize(
    "coupling, message",
    [
        (("hip_l", "hip_r", 1.0, 2.0, 3.0, 4.0), "a coupling is (from, to, weight), (from, to, weight, angle_weight)"),
        (("hip_l", "hip_r", 1.0, float("nan")), "angle_weight of coupling hip_l -> hip_r"),
        (("hip_l", "hip_r", 1.0, 0.0, float("inf")), "damping_weight of coupling hip_l -> hip_r"),
    ],
)
def test_bad_couplings_are_refused(coupling, message):
    with pytest.raises(CpgmotionError, match=re.escape(message)):
        NetworkSpec(NetworkSpec.humanoid().controllers(), [coupling])
