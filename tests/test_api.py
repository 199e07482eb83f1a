"""The Python API: shapes of a Trace, schedules, real-time and batched networks, and
errors naming their parameter."""

import dataclasses
import math

import numpy as np
import pytest

from cpgmotion import (
    DEFAULT_DT,
    DEFAULT_STIFFNESS,
    HUMANOID_CONTROLLERS,
    Change,
    CpgmotionError,
    Network,
    NetworkBatch,
    NetworkSpec,
    simulate,
)
from cpgmotion.engine import TRACE_VARIABLES


@pytest.mark.parametrize("duration", [2.0, 1.001])
def test_trace_shapes(duration):
    trace = simulate(NetworkSpec.humanoid(), duration)
    n_samples = round(duration / DEFAULT_DT) + 1
    assert trace.time.shape == (n_samples,)
    for name in TRACE_VARIABLES:
        assert getattr(trace, name).shape == (n_samples, 7), name
    assert trace.controller_names == HUMANOID_CONTROLLERS
    assert trace.dt == DEFAULT_DT
    assert trace.time[0] == 0.0
    assert trace.time[-1] == pytest.approx((n_samples - 1) * DEFAULT_DT, abs=1e-12)


def test_trace_is_immutable_and_columns_select_controllers():
    trace = simulate(NetworkSpec.humanoid(), 1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        trace.dt = 0.1
    with pytest.raises(ValueError):
        trace.theta[1, 0] = 1.0
    np.testing.assert_array_equal(trace.column("knee_r"), trace.theta[:, 3])
    np.testing.assert_array_equal(trace.column("pelvis", "x2"), trace.x2[:, 4])
    with pytest.raises(CpgmotionError, match="elbow"):
        trace.column("elbow")
    with pytest.raises(CpgmotionError, match="velocity"):
        trace.column("hip_l", "velocity")


def test_change_and_plain_tuple_schedules_agree_and_take_effect():
    spec = NetworkSpec.humanoid()
    typed = simulate(spec, 3.0, [Change(1.0, "*", "tonic1", 1.5)])
    plain = simulate(spec, 3.0, [(1.0, "*", "tonic1", 1.5)])
    unchanged = simulate(spec, 3.0)
    np.testing.assert_array_equal(typed.theta, plain.theta)
    # Identical up to the change, different after it.
    before = round(1.0 / spec.dt)
    np.testing.assert_array_equal(typed.x1[: before + 1], unchanged.x1[: before + 1])
    assert np.max(np.abs(typed.x1[before + 2 :] - unchanged.x1[before + 2 :])) > 1e-3


@pytest.mark.parametrize("stiffness", [-1.0, 0.0, math.nan, math.inf])
def test_invalid_stiffness_is_named(stiffness):
    with pytest.raises(CpgmotionError, match="stiffness"):
        simulate(NetworkSpec.humanoid(stiffness), 1.0)
    with pytest.raises(CpgmotionError, match="stiffness"):
        simulate(NetworkSpec.humanoid(), 1.0, [Change(0.5, "hip_l", "stiffness", stiffness)])


@pytest.mark.parametrize("dt", [0.0, -0.001, math.nan])
def test_invalid_dt_is_named(dt):
    with pytest.raises(CpgmotionError, match="dt"):
        simulate(NetworkSpec.humanoid().with_dt(dt), 1.0)


@pytest.mark.parametrize("w", [1.05, 1.1, 3.5, 4.0])
def test_mutual_inhibition_outside_the_oscillation_condition_is_named(w):
    # Defaults tau_x/tau_a = 0.1 and beta = 2.5: oscillation needs 1.1 < w < 3.5.
    with pytest.raises(CpgmotionError, match="mutual_inhibition"):
        simulate(NetworkSpec.humanoid().with_parameter("hip_l", "mutual_inhibition", w), 1.0)


def test_unknown_controller_is_named():
    with pytest.raises(CpgmotionError, match="elbow"):
        NetworkSpec.humanoid().with_parameter("elbow", "stiffness", 10.0)
    with pytest.raises(CpgmotionError, match="elbow"):
        simulate(NetworkSpec.humanoid(), 1.0, [Change(0.5, "elbow", "stiffness", 10.0)])


def test_unknown_parameter_is_named():
    with pytest.raises(CpgmotionError, match="mass"):
        NetworkSpec.humanoid().with_parameter("hip_l", "mass", 1.0)
    with pytest.raises(CpgmotionError, match="mass"):
        simulate(NetworkSpec.humanoid(), 1.0, [Change(0.5, "hip_l", "mass", 1.0)])


def test_invalid_duration_and_initial_state_are_named():
    with pytest.raises(CpgmotionError, match="duration"):
        simulate(NetworkSpec.humanoid(), 0.0)
    initial = NetworkSpec.humanoid().start_state()
    initial[2, 4] = math.nan
    with pytest.raises(CpgmotionError, match="theta"):
        simulate(NetworkSpec.humanoid(), 1.0, initial=initial)


@pytest.mark.parametrize(
    ("factor", "tonic"),
    [(0.25, (1.0, 1.0)), (1.0, (1.2, 0.8)), (4.0, (1.0, 1.0)), (6.25, (0.5, 2.0)), (100.0, (3.0, 3.0))],
)
def test_valid_input_never_gives_nan(factor, tonic):
    spec = (
        NetworkSpec.humanoid(factor * DEFAULT_STIFFNESS)
        .with_parameter("*", "tonic1", tonic[0])
        .with_parameter("*", "tonic2", tonic[1])
    )
    trace = simulate(spec, 20.0, [Change(10.0, "*", "stiffness", 2.0 * factor * DEFAULT_STIFFNESS)])
    for name in ("time", *TRACE_VARIABLES):
        assert np.all(np.isfinite(getattr(trace, name))), name
    # Finite and not trivially so: every controller moves.
    assert np.all(np.ptp(trace.theta[len(trace.time) // 2 :], axis=0) > 1e-3)


def test_real_time_network_matches_the_offline_simulation_bit_for_bit():
    spec = NetworkSpec.humanoid()
    trace = simulate(spec, 2.0)
    net = Network(spec)
    for _ in range(120):  # 2 s at 60 fps through the accumulator
        net.advance(1.0 / 60.0)
    assert net.steps == trace.n_samples - 1
    assert np.array_equal(net.state(), trace.final_state())


def test_a_rejected_state_leaves_the_network_as_it_was():
    net = Network(NetworkSpec.humanoid())
    net.step(100)
    before = net.state()
    bad = before.copy()
    bad[3, 4] = np.nan
    with pytest.raises(CpgmotionError, match="theta of controller knee_r"):
        net.set_state(bad)
    assert np.array_equal(net.state(), before)
    with pytest.raises(CpgmotionError, match="shape"):
        net.set_state(before[:2])


def test_batch_characters_follow_their_own_controls():
    spec = NetworkSpec.humanoid()
    batch = NetworkBatch(spec, 5)
    batch.set_control(2, "*", "tonic1", 2.0)
    batch.set_control(2, "*", "tonic2", 2.0)
    batch.step(3000)
    theta = batch.theta()
    assert theta.shape == (5, 7) and batch.state().shape == (5, 7, 6)
    single = Network(spec)
    single.step(3000)
    for character in (0, 1, 3, 4):
        assert np.array_equal(theta[character], single.state()[:, 4])
    assert np.abs(theta[2] - theta[0]).max() > 0.1
    with pytest.raises(CpgmotionError, match="character 5 out of range"):
        batch.set_control(5, "hip_l", "tonic1", 1.0)
