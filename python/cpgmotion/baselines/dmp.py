"""Rhythmic dynamic movement primitives (Ijspeert, Nakanishi, Hoffmann, Pastor and Schaal
2013, "Dynamical movement primitives: learning attractor models for motor behaviors",
Neural Computation 25, section on rhythmic DMPs).

The model, one transformation system per channel, all driven by one phase:

    canonical system        tau dphi/dt = 1                      (phi in rad)
    transformation system   tau dz/dt = alpha_z (beta_z (g - y) - z) + f(phi)
                            tau dy/dt = z
    forcing term            f(phi) = r sum_i psi_i(phi) w_i / sum_i psi_i(phi)
    von Mises basis         psi_i(phi) = exp(h (cos(phi - c_i) - 1)),  c_i = 2 pi i / N

``g`` is the anchor (the baseline the channel oscillates about: the cycle's mean), ``r``
the amplitude parameter (1 as fitted; the amplitude control multiplies it, and since the
system is linear in ``y - g`` the limit cycle's deviation from ``g`` scales by exactly
``r``), ``tau = period / (2 pi speed)`` the period parameter. alpha_z = 25 and beta_z =
alpha_z / 4 (critically damped: the double root -alpha_z / 2 of s^2 + alpha_z s +
alpha_z beta_z), the paper's values. The width ``h`` is the same for every basis
function; by default neighbours cross at half their height,
``h = ln 2 / (1 - cos(pi / N))`` (about 0.14 N^2).

Fitting (locally weighted regression, the paper's): from the demonstrated cycle y(t) of
period T (its mean cycle), with derivatives computed spectrally (or by periodic central
differences) and tau = T / (2 pi), the target forcing is

    f_target = tau^2 ddy - alpha_z (beta_z (g - y) - tau dy),

and each weight is the psi_i-weighted mean of f_target / r over the cycle's samples,
``w_i = sum_s psi_i f_target / (r sum_s psi_i)`` (r = 1).

Playing: the phase is integrated exactly (tau is constant between control changes) and
(y, z) by classical fourth-order Runge-Kutta with a fixed step: each frame time 1 / fps
is split into the fewest equal steps of at most ``max_step`` (default the core's fixed
step, ``DEFAULT_DT``). Controls (speed: tau; amplitude: r; pushes on y and z) take
effect at the first step boundary at or after their time; a speed change leaves z
continuous, so the velocity ``z / tau`` jumps by the speed ratio, as the model
prescribes.

Parameters (for equal-parameter comparisons): per channel N weights and the anchor g
(N + 1); shared by the channels, the period. alpha_z, beta_z, the centres and the width
follow from N and are not fitted; r is a control (1 as fitted).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import numpy.typing as npt

from .._native import DEFAULT_DT, CpgmotionError
from .controls import Push, Timeline, frame_times
from .cycle import amplitudes, as_cycle, as_period, as_positive

FloatArray = npt.NDArray[np.float64]

ALPHA_Z = 25.0
"""Gain of the transformation system (Ijspeert et al. 2013)."""
BETA_Z = ALPHA_Z / 4.0
"""alpha_z / 4: critically damped."""
DERIVATIVES = ("spectral", "differences")
"""How the demonstration's derivatives are taken, the default first."""
DEFAULT_MAX_STEP = DEFAULT_DT
"""Largest integration step, s (the core's fixed step)."""


def basis_centres(n_basis: int) -> FloatArray:
    """Centres c_i = 2 pi i / N of the von Mises basis, rad, shape (N,)."""
    return 2.0 * np.pi * np.arange(n_basis) / n_basis


def half_height_width(n_basis: int) -> float:
    """The width h at which neighbouring basis functions cross at half their height:
    exp(h (cos(pi / N) - 1)) = 1/2."""
    return math.log(2.0) / (1.0 - math.cos(math.pi / n_basis))


def von_mises(phases: FloatArray, n_basis: int, width: float) -> FloatArray:
    """psi_i(phi) = exp(h (cos(phi - c_i) - 1)) at ``phases`` (M,) rad: shape (M, N)."""
    return np.exp(width * (np.cos(np.subtract.outer(phases, basis_centres(n_basis))) - 1.0))


def cycle_derivatives(cycle: FloatArray, period: float, method: str = "spectral") -> tuple[FloatArray, FloatArray]:
    """First and second time derivatives of a periodic cycle (P, C) sampled at s / P of
    ``period`` s: two arrays (P, C), units per s and per s^2.

    ``spectral``: multiplication of the discrete Fourier series by (i omega_k)
    (omega_k = 2 pi k / period; the first derivative of an even P's Nyquist term is
    dropped, being undefined on the samples). ``differences``: periodic second-order
    central differences."""
    samples = cycle.shape[0]
    if method == "spectral":
        spectrum = np.fft.rfft(cycle, axis=0)
        omega = (2.0 * np.pi / period * np.arange(spectrum.shape[0]))[:, None]
        first = 1j * omega * spectrum
        if samples % 2 == 0:
            first[-1] = 0.0
        return np.fft.irfft(first, n=samples, axis=0), np.fft.irfft(-(omega**2) * spectrum, n=samples, axis=0)
    if method == "differences":
        step = period / samples
        ahead, behind = np.roll(cycle, -1, axis=0), np.roll(cycle, 1, axis=0)
        return (ahead - behind) / (2.0 * step), (ahead - 2.0 * cycle + behind) / step**2
    raise CpgmotionError(f"unknown derivative method '{method}' (expected one of: {', '.join(DERIVATIVES)})")


def _basis_count(n_basis: int, samples: int) -> int:
    if isinstance(n_basis, bool) or not isinstance(n_basis, (int, np.integer)) or n_basis < 1:
        raise CpgmotionError(f"invalid number of basis functions: {n_basis!r} (expected a whole number >= 1)")
    if n_basis > samples:
        raise CpgmotionError(f"invalid number of basis functions: {n_basis} is more than the cycle's {samples} samples")
    return int(n_basis)


@dataclass(frozen=True)
class RhythmicDMP:
    """One channel's rhythmic DMP, fitted to a demonstrated cycle.

    Attributes
    ----------
    weights : ndarray, shape (N,)
        w_i, the forcing term's weights (units of the channel, per rad^2 of phase).
    anchor : float
        g, the baseline of the oscillation (the cycle's mean), channel units.
    width : float
        h of every basis function.
    period : float
        Period of the demonstration, s (tau = period / (2 pi) at speed 1).
    amplitude : float
        Half the demonstration's peak-to-peak range: the unit of a push.
    """

    weights: FloatArray
    anchor: float
    width: float
    period: float
    amplitude: float

    @classmethod
    def fit(
        cls,
        cycle: npt.ArrayLike,
        period: float,
        n_basis: int,
        width: float | None = None,
        derivatives: str = "spectral",
    ) -> "RhythmicDMP":
        """Fits the weights by locally weighted regression to ``cycle`` (P,), one period
        of ``period`` s sampled at s / P, with ``n_basis`` basis functions (at most P)
        of ``width`` (default :func:`half_height_width`)."""
        y = as_cycle(cycle)
        if y.shape[1] != 1:
            raise CpgmotionError(f"invalid cycle: {y.shape[1]} channels (a RhythmicDMP has one; use MultiChannelDMP)")
        period = as_period(period)
        n_basis = _basis_count(n_basis, y.shape[0])
        width = half_height_width(n_basis) if width is None else as_positive(width, "basis width h")
        dy, ddy = cycle_derivatives(y, period, derivatives)
        tau = period / (2.0 * np.pi)
        anchor = float(y.mean())
        target = tau**2 * ddy[:, 0] - ALPHA_Z * (BETA_Z * (anchor - y[:, 0]) - tau * dy[:, 0])
        psi = von_mises(2.0 * np.pi * np.arange(y.shape[0]) / y.shape[0], n_basis, width)
        mass = psi.sum(axis=0)
        if np.any(mass < 1e-12):
            raise CpgmotionError(
                f"invalid basis width h = {width:g}: basis function {int(np.argmin(mass))} covers none of the "
                f"{y.shape[0]} samples"
            )
        weights = psi.T @ target / mass
        return cls(weights, anchor, float(width), period, float(amplitudes(y)[0]))

    @property
    def n_basis(self) -> int:
        return len(self.weights)

    @property
    def n_parameters(self) -> int:
        """N weights and the anchor (the period is counted once per set of channels)."""
        return self.n_basis + 1

    def forcing(self, phases: npt.ArrayLike) -> FloatArray:
        """f(phi) at r = 1 for ``phases`` (M,) rad: shape (M,)."""
        return _forcing(np.atleast_1d(np.asarray(phases, dtype=float)), self.weights[None, :], self.width)[:, 0]


def _forcing(phases: FloatArray, weights: FloatArray, width: float) -> FloatArray:
    """f at r = 1 of every channel: ``weights`` (C, N), ``phases`` (M,) rad -> (M, C)."""
    psi = von_mises(phases, weights.shape[1], width)
    return (psi @ weights.T) / psi.sum(axis=1, keepdims=True)


class MultiChannelDMP:
    """Rhythmic DMPs of every channel of a cycle, sharing one canonical system (phase),
    basis and period.

    Parameters
    ----------
    channels : sequence of RhythmicDMP
        The same N, width and period each.
    """

    def __init__(self, channels: Sequence[RhythmicDMP]) -> None:
        if not channels:
            raise CpgmotionError("a MultiChannelDMP needs at least one channel")
        first = channels[0]
        for c, dmp in enumerate(channels):
            if (dmp.n_basis, dmp.width, dmp.period) != (first.n_basis, first.width, first.period):
                raise CpgmotionError(f"channel {c} has another basis or period than channel 0")
        self.channels = tuple(channels)
        self.weights = np.array([d.weights for d in channels])  # (C, N)
        self.anchor = np.array([d.anchor for d in channels])  # (C,)
        self.amplitude = np.array([d.amplitude for d in channels])  # (C,)
        self.width = first.width
        self.period = first.period
        self._spectrum: tuple[FloatArray, npt.NDArray[np.complex128]] | None = None

    @classmethod
    def fit(
        cls,
        cycle: npt.ArrayLike,
        period: float,
        n_basis: int,
        width: float | None = None,
        derivatives: str = "spectral",
    ) -> "MultiChannelDMP":
        """One :meth:`RhythmicDMP.fit` per column of ``cycle`` (P, channels)."""
        cycle = as_cycle(cycle)
        return cls([RhythmicDMP.fit(cycle[:, c], period, n_basis, width, derivatives) for c in range(cycle.shape[1])])

    @property
    def n_channels(self) -> int:
        return len(self.channels)

    @property
    def n_basis(self) -> int:
        return self.weights.shape[1]

    @property
    def parameters_per_channel(self) -> int:
        """N weights and the anchor."""
        return self.n_basis + 1

    @property
    def n_parameters(self) -> int:
        """Every channel's weights and anchor, plus the shared period."""
        return self.n_channels * self.parameters_per_channel + 1

    def forcing(self, phases: npt.ArrayLike) -> FloatArray:
        """f at r = 1 for ``phases`` (M,) rad: shape (M, channels)."""
        return _forcing(np.atleast_1d(np.asarray(phases, dtype=float)), self.weights, self.width)

    def _limit_cycle_spectrum(self) -> tuple[FloatArray, npt.NDArray[np.complex128]]:
        """Harmonics k = 0..K (K + 1,) and amplitudes (K + 1, C) of the periodic solution
        y(phi) = Re sum_k c_k Y_k exp(i k phi), the factors c_k (1 for k = 0 and the
        Nyquist term, else 2) folded in."""
        if self._spectrum is None:
            # f is smooth (Gaussian-like bumps of width 1 / sqrt(h)); 32 samples per basis
            # function resolve it far below the integrator's error.
            samples = 1 << max(10, math.ceil(math.log2(32 * self.n_basis)))
            spectrum = np.fft.rfft(self.forcing(2.0 * np.pi * np.arange(samples) / samples), axis=0) / samples
            k = np.arange(spectrum.shape[0])[:, None]
            # In phase units (' = d/dphi = tau d/dt): y'' + alpha y' + alpha beta y = alpha beta g + f,
            # independent of tau: the limit cycle is the same at every speed.
            response = spectrum / (ALPHA_Z * BETA_Z + 1j * ALPHA_Z * k - k**2)
            response[0] += self.anchor
            response[1:] *= 2.0
            if samples % 2 == 0:
                response[-1] *= 0.5
            self._spectrum = (k[:, 0].astype(float), response)
        return self._spectrum

    def limit_cycle(self, phases: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """The attractor at r = 1: y and z = dy/dphi (= tau dy/dt) at ``phases`` (M,)
        rad, each shape (M, channels), solved exactly in the frequency domain."""
        k, response = self._limit_cycle_spectrum()
        rotation = np.exp(1j * np.outer(np.atleast_1d(np.asarray(phases, dtype=float)), k))
        return (rotation @ response).real, (rotation @ (1j * k[:, None] * response)).real

    def reproduce(self, samples: int) -> FloatArray:
        """The attractor at phases 2 pi s / samples: shape (samples, channels), to compare
        with the mean cycle it was fitted to."""
        return self.limit_cycle(2.0 * np.pi * np.arange(samples) / samples)[0]

    def play(
        self,
        timeline: Timeline,
        duration: float,
        fps: float,
        max_step: float = DEFAULT_MAX_STEP,
        initial: tuple[npt.ArrayLike, npt.ArrayLike] | None = None,
    ) -> FloatArray:
        """y of every channel under ``timeline`` at frames ``k / fps`` over ``duration``
        s: shape (frames, channels).

        Starts at phase 0 on the limit cycle (or at ``initial`` = (y, z), each shape
        (channels,), z = tau dy/dt). A frame shows the state after every control due at
        or before its time."""
        times = frame_times(duration, fps)
        timeline.check_channels(self.n_channels, "the DMP")
        max_step = as_positive(max_step, "integration step (s)")
        steps_per_frame = max(1, math.ceil(1.0 / (fps * max_step) - 1e-9))
        step = 1.0 / (fps * steps_per_frame)
        if initial is None:
            y0, z0 = self.limit_cycle([0.0])
            y, z = y0[0], z0[0]
        else:
            y, z = (np.array(v, dtype=float).reshape(self.n_channels) for v in initial)
        events = _events(timeline)
        tau0 = self.period / (2.0 * np.pi)
        state = _State(phi=0.0, tau=tau0, r=1.0, y=y, z=z)
        out = np.empty((len(times), self.n_channels))
        pending = 0
        for frame in range(len(times)):
            for sub in range(steps_per_frame if frame else 0):
                if sub:  # controls due within the frame, at step boundaries
                    pending = state.apply(events, pending, (frame - 1) / fps + sub * step, tau0, self.amplitude)
                self._rk4(state, step)
            pending = state.apply(events, pending, times[frame], tau0, self.amplitude)
            out[frame] = state.y
        return out

    def _rk4(self, s: "_State", h: float) -> None:
        """One classical Runge-Kutta step of (y, z) over h s; the phase exactly."""
        rate = 1.0 / s.tau
        f0, f_half, f1 = s.r * self.forcing(s.phi + h * rate * np.array([0.0, 0.5, 1.0]))

        def derivative(y: FloatArray, z: FloatArray, f: FloatArray) -> tuple[FloatArray, FloatArray]:
            return z * rate, (ALPHA_Z * (BETA_Z * (self.anchor - y) - z) + f) * rate

        k1y, k1z = derivative(s.y, s.z, f0)
        k2y, k2z = derivative(s.y + 0.5 * h * k1y, s.z + 0.5 * h * k1z, f_half)
        k3y, k3z = derivative(s.y + 0.5 * h * k2y, s.z + 0.5 * h * k2z, f_half)
        k4y, k4z = derivative(s.y + h * k3y, s.z + h * k3z, f1)
        s.y = s.y + h / 6.0 * (k1y + 2.0 * k2y + 2.0 * k3y + k4y)
        s.z = s.z + h / 6.0 * (k1z + 2.0 * k2z + 2.0 * k3z + k4z)
        s.phi = (s.phi + h * rate) % (2.0 * np.pi)


@dataclass
class _State:
    """The DMP's state while it plays: phase (rad), tau (s), r, y and z (channels,)."""

    phi: float
    tau: float
    r: float
    y: FloatArray
    z: FloatArray

    def apply(
        self, events: list[tuple[float, str, object]], pending: int, now: float, tau0: float, amplitude: FloatArray
    ) -> int:
        """Applies the events due at ``now`` (s, to 1e-9) from index ``pending``; returns
        the index of the next event."""
        while pending < len(events) and events[pending][0] <= now + 1e-9:
            _, kind, value = events[pending]
            if kind == "speed":
                self.tau = tau0 / float(value)  # type: ignore[arg-type]
            elif kind == "amplitude":
                self.r = float(value)  # type: ignore[arg-type]
            else:
                push: Push = value  # type: ignore[assignment]
                self.y = self.y.copy()
                self.z = self.z.copy()
                self.y[push.channel] += push.displacement * amplitude[push.channel]
                # z = tau dy/dt, and the push's velocity unit is amplitude x (1 / tau).
                self.z[push.channel] += push.velocity * amplitude[push.channel]
            pending += 1
        return pending


def _events(timeline: Timeline) -> list[tuple[float, str, object]]:
    """Every control of ``timeline`` as (time, kind, value), in time order (a stable sort:
    speed before amplitude before pushes at the same time)."""
    events: list[tuple[float, str, object]] = [(c.time, "speed", c.value) for c in timeline.speed]
    events += [(c.time, "amplitude", c.value) for c in timeline.amplitude]
    events += [(p.time, "push", p) for p in timeline.pushes]
    return sorted(events, key=lambda e: e[0])
