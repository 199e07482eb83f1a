"""Offline simulation: the core's ``simulate`` with typed schedules and results.

No maths here: the core integrates; this module only names its inputs and outputs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple, Sequence, cast

import numpy as np
import numpy.typing as npt

from . import _native
from ._native import STATE_VARIABLES, InvalidInputError, NetworkSpec

FloatArray = npt.NDArray[np.float64]

#: Recorded variables of a :class:`Trace`, each of shape (n_samples, n_controllers).
TRACE_VARIABLES = ("theta", "dtheta", "y", "x1", "x2", "a1", "a2")


class Change(NamedTuple):
    """One entry of a schedule: set ``parameter`` of ``controller`` to ``value`` at ``time``.

    Attributes
    ----------
    time : float
        When the change applies, s. The core applies it from the step starting at the
        nearest multiple of dt.
    controller : str
        Controller name, or ``'*'`` for every controller.
    parameter : str
        A runtime control: ``stiffness`` (1/s^2), ``damping`` (1/s), ``tonic1`` or
        ``tonic2`` (dimensionless).
    value : float
        The new value.
    """

    time: float
    controller: str
    parameter: str
    value: float


@dataclass(frozen=True, eq=False)
class Trace:
    """Every state of a simulation, sampled every ``dt`` s from t = 0.

    All arrays are read-only. With ``n_samples = round(duration / dt) + 1``:

    Attributes
    ----------
    time : ndarray, shape (n_samples,)
        Sample times, s.
    theta : ndarray, shape (n_samples, n_controllers)
        Joint angles, rad.
    dtheta : ndarray, shape (n_samples, n_controllers)
        Joint velocities, rad/s.
    y : ndarray, shape (n_samples, n_controllers)
        Oscillator outputs ``[x1]+ - [x2]+`` (the PD rest positions), rad.
    x1, x2 : ndarray, shape (n_samples, n_controllers)
        Firing rates of neurons 1 and 2.
    a1, a2 : ndarray, shape (n_samples, n_controllers)
        Adaptations of neurons 1 and 2.
    controller_names : tuple of str, length n_controllers
        Column order of the arrays.
    dt : float
        Sampling step (the network's fixed step), s.
    """

    time: FloatArray
    theta: FloatArray
    dtheta: FloatArray
    y: FloatArray
    x1: FloatArray
    x2: FloatArray
    a1: FloatArray
    a2: FloatArray
    controller_names: tuple[str, ...]
    dt: float

    def __post_init__(self) -> None:
        for name in ("time", *TRACE_VARIABLES):
            getattr(self, name).setflags(write=False)

    @property
    def n_samples(self) -> int:
        """Number of samples (rows)."""
        return len(self.time)

    @property
    def n_controllers(self) -> int:
        """Number of controllers (columns)."""
        return len(self.controller_names)

    def column(self, controller: str, variable: str = "theta") -> FloatArray:
        """One controller's samples of one variable.

        Parameters
        ----------
        controller : str
            Controller name, e.g. ``'hip_l'``.
        variable : str
            One of ``theta dtheta y x1 x2 a1 a2``.

        Returns
        -------
        ndarray, shape (n_samples,)
            A contiguous copy (what the core's measuring functions take).

        Raises
        ------
        InvalidInputError
            If the controller or variable is unknown.
        """
        if controller not in self.controller_names:
            known = ", ".join(self.controller_names)
            raise InvalidInputError(f"unknown controller '{controller}' (known: {known})")
        if variable not in TRACE_VARIABLES:
            raise InvalidInputError(f"unknown variable '{variable}' (expected one of {', '.join(TRACE_VARIABLES)})")
        values: FloatArray = getattr(self, variable)
        return np.ascontiguousarray(values[:, self.controller_names.index(controller)])

    def final_state(self) -> FloatArray:
        """The last sample as a state, to continue a run from.

        Returns
        -------
        ndarray, shape (n_controllers, 6)
            Columns ``STATE_VARIABLES`` (x1, x2, a1, a2, theta, dtheta).
        """
        return np.stack([getattr(self, name)[-1] for name in STATE_VARIABLES], axis=1)


def simulate(
    spec: NetworkSpec,
    duration: float,
    schedule: Sequence[Change | tuple[float, str, str, float]] = (),
    initial: npt.ArrayLike | None = None,
) -> Trace:
    """Simulates a network for ``duration`` s under a schedule of parameter changes.

    Parameters
    ----------
    spec : NetworkSpec
        The network: controllers, couplings and fixed step ``spec.dt`` (s).
    duration : float
        Simulated time, s (> 0).
    schedule : sequence of Change or (time, controller, parameter, value)
        Changes of runtime controls (see :class:`Change`), in any order.
    initial : array_like, shape (n_controllers, 6), optional
        Start state, columns ``STATE_VARIABLES`` (x1, x2, a1, a2, theta, dtheta);
        default ``spec.start_state()``.

    Returns
    -------
    Trace
        ``round(duration / spec.dt) + 1`` samples of every state variable.

    Raises
    ------
    InvalidInputError
        For any invalid parameter, schedule entry or initial state; the message names it.
    """
    state = None if initial is None else np.ascontiguousarray(initial, dtype=np.float64)
    # The core checks each entry's length and types.
    entries = cast("list[tuple[float, str, str, float]]", [tuple(change) for change in schedule])
    arrays = _native.simulate(spec, duration, entries, state)
    return Trace(**arrays, controller_names=tuple(spec.controller_names), dt=spec.dt)
