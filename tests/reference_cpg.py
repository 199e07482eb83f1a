"""A pure numpy implementation of the network's equations, to check the core against.

The same model as crates/core/src/cpg/dynamics.rs (docs/engine.md), written
independently and plainly. Per controller i, neuron j in {1, 2}, [u]+ = max(u, 0):

    tau_x x1' = c1 - x1 - w [x2]+ - beta a1 - sum_k w_ik [x_k1]+ - h_f [f]+
    tau_x x2' = c2 - x2 - w [x1]+ - beta a2 - sum_k w_ik [x_k2]+ - h_f [-f]+
    f = (theta - sum_k g_ik theta_k) / (1 + sum_k |g_ik|)
    tau_a aj' = [xj]+ - aj
    y = [x1]+ - [x2]+
    v = theta' + sum_k (|e_ik| theta' + e_ik theta_k')
    theta'' = k (y - theta) - b v

integrated by classical RK4 at the spec's fixed step. A schedule change at time t takes
effect from step ceil(t / dt - 1/2), the step starting nearest to t (the core's rule).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from cpgmotion import NetworkSpec

CONTROLS = ("stiffness", "damping", "tonic1", "tonic2")


def pos(u: np.ndarray) -> np.ndarray:
    """[u]+, elementwise."""
    return np.maximum(u, 0.0)


@dataclass(frozen=True)
class Model:
    """Parameters as arrays of shape (n,); coupling matrices (n, n) indexed [to, from]:
    ``inhibition`` (w_ik), ``angle`` (g_ik) and ``damper`` (e_ik)."""

    names: tuple[str, ...]
    tau_x: np.ndarray
    tau_a: np.ndarray
    beta: np.ndarray
    mutual: np.ndarray
    feedback: np.ndarray
    inhibition: np.ndarray
    angle: np.ndarray
    damper: np.ndarray
    dt: float

    @classmethod
    def from_spec(cls, spec: NetworkSpec, **overrides: float) -> Model:
        """Reads the spec's controllers and couplings; ``overrides`` replace one
        oscillator constant for every controller (to show a mismatch is caught)."""
        controllers = spec.controllers()
        names = tuple(c["name"] for c in controllers)

        def column(key: str) -> np.ndarray:
            return np.array([float(overrides.get(key, c[key])) for c in controllers])

        inhibition = np.zeros((len(names), len(names)))
        angle = np.zeros((len(names), len(names)))
        damper = np.zeros((len(names), len(names)))
        for source, target, weight, angle_weight, damping_weight in spec.couplings:
            inhibition[names.index(target), names.index(source)] += weight
            angle[names.index(target), names.index(source)] += angle_weight
            damper[names.index(target), names.index(source)] += damping_weight
        return cls(
            names,
            column("tau_x"),
            column("tau_a"),
            column("beta"),
            column("mutual_inhibition"),
            column("feedback_gain"),
            inhibition,
            angle,
            damper,
            spec.dt,
        )


def derivative(model: Model, controls: dict[str, np.ndarray], state: np.ndarray) -> np.ndarray:
    """Time derivative of ``state`` (n, 6), columns x1 x2 a1 a2 theta dtheta."""
    x1, x2, a1, a2, theta, dtheta = state.T
    p1, p2 = pos(x1), pos(x2)
    y = p1 - p2
    fed = (theta - model.angle @ theta) / (1.0 + np.abs(model.angle).sum(axis=1))
    dx1 = (
        controls["tonic1"]
        - x1
        - model.mutual * p2
        - model.beta * a1
        - model.inhibition @ p1
        - model.feedback * pos(fed)
    ) / model.tau_x
    dx2 = (
        controls["tonic2"]
        - x2
        - model.mutual * p1
        - model.beta * a2
        - model.inhibition @ p2
        - model.feedback * pos(-fed)
    ) / model.tau_x
    da1 = (p1 - a1) / model.tau_a
    da2 = (p2 - a2) / model.tau_a
    damped = dtheta * (1.0 + np.abs(model.damper).sum(axis=1)) + model.damper @ dtheta
    ddtheta = controls["stiffness"] * (y - theta) - controls["damping"] * damped
    return np.column_stack([dx1, dx2, da1, da2, dtheta, ddtheta])


def rk4(model: Model, controls: dict[str, np.ndarray], state: np.ndarray) -> np.ndarray:
    """One classical RK4 step of size ``model.dt``."""
    h = model.dt
    k1 = derivative(model, controls, state)
    k2 = derivative(model, controls, state + 0.5 * h * k1)
    k3 = derivative(model, controls, state + 0.5 * h * k2)
    k4 = derivative(model, controls, state + h * k3)
    return state + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def simulate(
    spec: NetworkSpec,
    duration: float,
    schedule: Sequence[tuple[float, str, str, float]] = (),
    initial: np.ndarray | None = None,
    **overrides: float,
) -> dict[str, np.ndarray]:
    """Like ``cpgmotion.simulate``: ``time`` (n_samples,) and ``x1 x2 a1 a2 theta dtheta
    y``, each (n_samples, n), with n_samples = round(duration / dt) + 1."""
    model = Model.from_spec(spec, **overrides)
    controls = {key: np.array([float(c[key]) for c in spec.controllers()]) for key in CONTROLS}
    state = np.array(spec.start_state() if initial is None else initial, dtype=float)
    steps = round(duration / model.dt)
    due: dict[int, list[tuple[str, str, float]]] = {}
    for time, controller, parameter, value in schedule:
        due.setdefault(math.ceil(time / model.dt - 0.5), []).append((controller, parameter, value))
    states = [state]
    for step in range(steps):
        for controller, parameter, value in due.get(step, []):
            if controller == "*":
                controls[parameter][:] = value
            else:
                controls[parameter][model.names.index(controller)] = value
        state = rk4(model, controls, state)
        states.append(state)
    stacked = np.array(states)
    out = {name: stacked[:, :, i] for i, name in enumerate(("x1", "x2", "a1", "a2", "theta", "dtheta"))}
    out["y"] = pos(out["x1"]) - pos(out["x2"])
    out["time"] = np.arange(steps + 1) * model.dt
    return out


def converted_cycle(channel: dict, theta: np.ndarray, dtheta: np.ndarray, gain: float = 1.0) -> np.ndarray:
    """A channel's conversion (docs/model.md) of its controller's recorded cycle ``theta``
    (rad), ``dtheta`` (rad/s), shape (P,), scaled by ``gain``, with the player's soft limit
    on modes 3 and up (docs/player.md: beyond 1% past the largest argument of the fitted
    cycle, ``limit + e tanh((|z| - limit) / e)``, e = 10% of the limit). Shape (P,), the
    channel's unit. ``channel`` is the model file's entry (phases, coefficients, scale,
    omega)."""
    out = np.full_like(theta, channel["coefficients"][0])
    for h, (phase, a) in enumerate(zip(channel["phases"], channel["coefficients"][1:]), 1):
        fitted = (theta * math.cos(phase) + dtheta / channel["omega"] * math.sin(phase)) / channel["scale"]
        z = gain * fitted
        if h >= 3:
            limit = 1.01 * np.abs(fitted).max()
            e = 0.1 * limit
            z = np.where(np.abs(z) <= limit, z, np.sign(z) * (limit + e * np.tanh((np.abs(z) - limit) / e)))
        out += a * np.polynomial.chebyshev.chebval(z, [0] * h + [1])
    return out
