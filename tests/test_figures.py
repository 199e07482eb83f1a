"""Figure 2 behaviour, from the panels the figure is drawn from."""

import math

import numpy as np
import pytest

from cpgmotion.figures import TRANSIENT, Figure2, figure2


@pytest.fixture(scope="module")
def figure(tmp_path_factory) -> Figure2:
    return figure2(tmp_path_factory.mktemp("figure2"))


def test_segments_follow_the_schedules(figure):
    stiffness, tonic = figure.panels
    assert [(s.start, s.end) for s in stiffness.segments] == [(0.0, 10.0), (10.0, 20.0), (20.0, 30.0)]
    assert [(s.start, s.end) for s in tonic.segments] == [(0.0, 15.0), (15.0, 30.0)]
    assert all(path.stat().st_size > 0 for path in figure.paths)


def test_each_doubling_raises_the_frequency_by_sqrt2(figure):
    segments = figure.panels[0].segments
    for before, after in zip(segments, segments[1:]):
        assert after.frequency / before.frequency == pytest.approx(math.sqrt(2.0), rel=0.03), (before, after)


def test_doubling_makes_no_jump(figure):
    """The largest step-to-step change of theta in the transition (TRANSIENT s after a
    change) is at most 1.5x the larger of those in the measured steady states around it."""
    panel = figure.panels[0]
    trace = panel.trace
    steps = np.abs(np.diff(trace.theta, axis=0))  # (n_samples - 1, n_controllers)

    def largest(start: float, end: float) -> np.ndarray:
        return steps[round(start / trace.dt) : round(end / trace.dt)].max(axis=0)

    for before, after in zip(panel.segments, panel.segments[1:]):
        steady = np.maximum(largest(before.start + TRANSIENT, before.end), largest(after.start + TRANSIENT, after.end))
        transition = largest(after.start, after.start + TRANSIENT)
        assert np.all(transition <= 1.5 * steady), (after.start, transition / steady)


def test_tonic_change_keeps_the_frequency(figure):
    before, after = figure.panels[1].segments
    assert after.frequency == pytest.approx(before.frequency, rel=0.03)
    # The asymmetric tonic (neuron 1 driven harder) shifts the angle's mean up.
    assert after.mean - before.mean > 0.02
