"""The methods compared, behind one face: fitted to a clip's mean cycle, each plays a
:class:`~cpgmotion.baselines.Timeline` (speed and amplitude changes, pushes) into outputs
of shape (frames, channels) at frames ``k / fps``, in model units (rad for the joints'
rotation-vector components), with the same channels as the clip's analysis.

- ``cpgmotion``: the fitted model played by the core's :class:`~cpgmotion.Player` (speed:
  ``set_speed``; amplitude: every tonic scaled by the factor, which by the network's
  homogeneity scales every controller's amplitude; a push: ``push`` on the controller that
  drives the channel);
- ``DMP``: :class:`~cpgmotion.baselines.MultiChannelDMP`;
- ``Fourier``: :class:`~cpgmotion.baselines.FourierPlayback`;
- ``naive playback``: :class:`~cpgmotion.baselines.NaivePlayback` of the mean cycle.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np
import numpy.typing as npt

from .._native import CpgmotionError, Model, Motion, Player, fit_motion
from ..baselines import FourierPlayback, MultiChannelDMP, NaivePlayback, Timeline, frame_times

FloatArray = npt.NDArray[np.float64]


class Played(Protocol):
    """A fitted method."""

    def play(self, timeline: Timeline, duration: float, fps: float) -> FloatArray: ...


@dataclass(frozen=True)
class Fitted:
    """A method fitted to one clip.

    Attributes
    ----------
    method : its name in the tables.
    played : what plays it.
    parameters_per_channel : fitted numbers per moving channel (see each method's docs).
    period : the period it plays at speed 1, s.
    fit_seconds : wall time of the fit, s.
    """

    method: str
    played: Played
    parameters_per_channel: float
    period: float
    fit_seconds: float


class CpgPlayed:
    """A cpgmotion model played by one character of the core's player."""

    def __init__(self, model: Model) -> None:
        self.model = model
        self.controllers = model.drivers

    def player(self) -> Player:
        return Player(self.model)

    def play(self, timeline: Timeline, duration: float, fps: float) -> FloatArray:
        """Plays ``timeline``; each event acts at the first frame at or after its time."""
        events: list[tuple[float, Callable[..., object]]] = []
        for change in timeline.speed:
            events.append((change.time, lambda p, f=change.value: p.set_speed(0, f)))
        for change in timeline.amplitude:
            tonics = [(c, self._tonic(c)) for c in self.model.controller_names]
            events.append(
                (change.time, lambda p, f=change.value, t=tonics: [p.set_tonic(0, c, f * a, f * b) for c, (a, b) in t])
            )
        for push in timeline.pushes:
            controller = self.controllers[push.channel]
            events.append((push.time, lambda p, q=push, c=controller: p.push(0, c, q.displacement, q.velocity)))
        events.sort(key=lambda e: e[0])
        times = frame_times(duration, fps)
        player = self.player()
        out = np.empty((len(times), len(self.model.channel_names)))
        pending = 0
        for k, t in enumerate(times):
            if k:
                player.advance(1.0 / fps)
            while pending < len(events) and events[pending][0] <= t + 1e-9:
                events[pending][1](player)
                pending += 1
            out[k] = player.outputs()[0]
        return out

    def _tonic(self, controller: str) -> tuple[float, float]:
        return self.model.tonics[self.model.controller_names.index(controller)]


def _timed(fit: Callable[[], object]) -> tuple[object, float]:
    import time

    start = time.perf_counter()
    value = fit()
    return value, time.perf_counter() - start


def fit_cpgmotion(motion: Motion, harmonics: str = "auto") -> Fitted:
    """The core's fit (variable projection); ``harmonics`` "auto" or "1".."8"."""
    model, seconds = _timed(lambda: fit_motion(motion, harmonics, False))
    assert isinstance(model, Model)
    moving = [h for h in model.harmonics if h > 0]
    per_channel = float(np.mean([2 * h + 1 for h in moving])) if moving else 1.0
    label = "cpgmotion" if harmonics == "auto" else f"cpgmotion N={harmonics}"
    return Fitted(label, CpgPlayed(model), per_channel, model.network_period, seconds)


def fit_dmp(cycle: FloatArray, period: float, n_basis: int) -> Fitted:
    """A rhythmic DMP per channel with ``n_basis`` von Mises basis functions."""
    dmp, seconds = _timed(lambda: MultiChannelDMP.fit(cycle, period, n_basis))
    assert isinstance(dmp, MultiChannelDMP)
    return Fitted(f"DMP N={n_basis}", dmp, float(dmp.parameters_per_channel), period, seconds)


def fit_fourier(cycle: FloatArray, period: float, harmonics: int) -> Fitted:
    """A Fourier series of ``harmonics`` per channel, played by a phase variable."""
    series, seconds = _timed(lambda: FourierPlayback.fit(cycle, period, harmonics))
    assert isinstance(series, FourierPlayback)
    return Fitted(f"Fourier H={harmonics}", series, float(2 * harmonics + 1), period, seconds)


def fit_naive(cycle: FloatArray, period: float) -> Fitted:
    """The mean cycle itself, looped at the playback rate (every sample a parameter)."""
    loop, seconds = _timed(lambda: NaivePlayback.from_cycle(cycle, period))
    assert isinstance(loop, NaivePlayback)
    return Fitted("naive playback", loop, float(cycle.shape[0]), period, seconds)


def refused(error: CpgmotionError) -> str:
    """The one-line reason a fit refused a clip."""
    return str(error).splitlines()[0]
