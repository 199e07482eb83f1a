"""The paper's optimiser comparison (its section 3.3), on the core's objective.

The paper fitted each joint's conversion with a genetic algorithm, the simplex method and
simulated annealing, and found only the genetic algorithm reliable. Here scipy's
``differential_evolution`` (``ga``), ``minimize(method="Nelder-Mead")`` (``simplex``) and
``dual_annealing`` (``anneal``) minimise the same objective as the core's variable
projection (``vp``): the mean squared error of a channel's conversion against the clip's
mean cycle, over the parameters ``(phi_1..phi_N, a_0..a_N)``, evaluated by the core
(many parameter vectors per call for the genetic algorithm).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

from ._native import FitProblem, Model
from .extras import needs

with needs("eval", "the optimisers ga, simplex and anneal"):
    from scipy.optimize import differential_evolution, dual_annealing, minimize

#: The stochastic optimisers, in the paper's order.
STOCHASTIC = ("ga", "simplex", "anneal")

#: Function evaluations allowed to the simplex and annealing runs (the genetic algorithm
#: runs to its own convergence within 1000 generations).
MAX_EVALUATIONS = 20_000


def bounds(problem: FitProblem, channel: int, harmonics: int) -> list[tuple[float, float]]:
    """Search box of channel ``channel`` with ``harmonics`` modes.

    Phases lie in [0, 2 pi]; with modes normalised to the unit range, a coefficient never
    needs to exceed twice the channel's peak-to-peak range R, and a_0 lies within R of
    the cycle's range. Returns 2 N + 1 (low, high) pairs.
    """
    target = problem.target(channel)
    lo, hi = float(target.min()), float(target.max())
    spread = max(hi - lo, 1e-9)
    return [(0.0, 2 * math.pi)] * harmonics + [(lo - spread, hi + spread)] + [(-2 * spread, 2 * spread)] * harmonics


@dataclass(frozen=True)
class Run:
    """One optimisation of one channel."""

    params: np.ndarray  #: (2 N + 1,) phases then coefficients
    cost: float  #: mean squared error, model units squared
    seconds: float  #: wall time


def minimise(problem: FitProblem, channel: int, harmonics: int, method: str, seed: int) -> Run:
    """Fits channel ``channel`` with ``harmonics`` modes by ``method`` (``vp`` or one of
    :data:`STOCHASTIC`), seeded by ``seed``."""
    box = bounds(problem, channel, harmonics)
    start = time.perf_counter()
    if method == "vp":
        phases, coefficients, _ = problem.fit_vp(channel, str(harmonics))
        params = np.array([*phases, *coefficients])
    else:
        params = _stochastic(problem, channel, box, method, seed)
    seconds = time.perf_counter() - start
    cost = float(problem.objective(channel, params[None, :])[0])
    return Run(params, cost, seconds)


def _stochastic(
    problem: FitProblem, channel: int, box: list[tuple[float, float]], method: str, seed: int
) -> np.ndarray:
    def one(x: np.ndarray) -> float:
        return float(problem.objective(channel, np.ascontiguousarray(x)[None, :])[0])

    if method == "ga":

        def many(x: np.ndarray) -> np.ndarray:  # x: (2N + 1, S) with vectorized=True
            return problem.objective(channel, np.ascontiguousarray(x.T))

        result = differential_evolution(
            many, box, seed=seed, vectorized=True, updating="deferred", maxiter=1000, tol=1e-10, polish=False
        )
    elif method == "simplex":
        rng = np.random.default_rng(seed)
        x0 = np.array([rng.uniform(lo, hi) for lo, hi in box])
        result = minimize(
            one,
            x0,
            method="Nelder-Mead",
            options={"maxfev": MAX_EVALUATIONS, "xatol": 1e-10, "fatol": 1e-16, "adaptive": True},
        )
    elif method == "anneal":
        result = dual_annealing(one, box, seed=seed, maxfun=MAX_EVALUATIONS)
    else:
        raise ValueError(f"unknown optimiser '{method}'")
    return np.asarray(result.x, dtype=float)


def fit_problem(
    problem: FitProblem,
    method: str,
    harmonics: str,
    paper: bool,
    seed: int,
    progress: Optional[Callable[[int, int], None]] = None,
) -> Model:
    """The model of every channel fitted by ``method`` (modes as :meth:`FitProblem.plan`
    gives them; held channels keep their mean)."""
    plan = problem.plan(harmonics, paper)
    conversions: list[tuple[list[float], list[float]]] = []
    times: list[Optional[float]] = []
    start = time.perf_counter()
    for channel, n in enumerate(plan):
        if n is None or n == 0:
            conversions.append(([], [float(problem.target(channel).mean())]))
            times.append(0.0)
        else:
            run = minimise(problem, channel, n, method, seed)
            conversions.append((run.params[:n].tolist(), run.params[n:].tolist()))
            times.append(run.seconds)
        if progress is not None:
            progress(channel + 1, len(plan))
    label = "paper" if paper else harmonics
    return problem.assemble(conversions, method, label, times, time.perf_counter() - start)


@dataclass(frozen=True)
class Row:
    """One line of the comparison: a method on a channel over all seeds."""

    channel: str
    method: str
    success_rate: float  #: share of runs within 5% of the best cost found by any method
    median_seconds: float
    median_rms: float  #: report units (degrees)
    best_rms: float


def compare(problem: FitProblem, channels: Sequence[int], harmonics: int = 2, seeds: int = 20) -> list[Row]:
    """Runs every method ``seeds`` times on each channel and tabulates success and time.

    A run succeeds when its cost is within 5% of the best cost any run of any method
    found on that channel.
    """
    rows: list[Row] = []
    for channel in channels:
        runs = {
            m: [minimise(problem, channel, harmonics, m, seed) for seed in range(seeds)] for m in (*STOCHASTIC, "vp")
        }
        best = min(r.cost for rs in runs.values() for r in rs)
        factor = problem.unit_factor(channel)
        for method, rs in runs.items():
            costs = np.array([r.cost for r in rs])
            rows.append(
                Row(
                    channel=problem.channel_names[channel],
                    method=method,
                    success_rate=float(np.mean(costs <= 1.05 * best)),
                    median_seconds=float(np.median([r.seconds for r in rs])),
                    median_rms=float(np.sqrt(np.median(costs)) * factor),
                    best_rms=float(np.sqrt(costs.min()) * factor),
                )
            )
    return rows


NAMES = {
    "ga": "genetic algorithm (differential_evolution)",
    "simplex": "simplex (Nelder-Mead)",
    "anneal": "simulated annealing (dual_annealing)",
    "vp": "variable projection (cpgmotion)",
}


def comparison_markdown(rows: Sequence[Row], clip: str, seeds: int, harmonics: int, provenance: str) -> str:
    """The comparison as a Markdown table with how it was made."""
    lines = [
        "# The paper's optimiser comparison",
        "",
        "The paper (section 3.3) fitted each joint's conversion with a genetic algorithm, the simplex",
        "method and simulated annealing, found that only the genetic algorithm stably finds good",
        "solutions, and reports 200 to 400 s per joint on a Pentium III 650 MHz. Here scipy's",
        '`differential_evolution`, `minimize(method="Nelder-Mead")` and `dual_annealing` minimise the',
        "same objective as cpgmotion's variable projection (the mean squared error of the conversion",
        "against the clip's mean cycle, evaluated by the core), on the hip and knee flexion channels.",
        "Regenerate with `make optimisers`",
        "(`cpgmotion compare-optimisers CLIP --out docs/optimisers.md`).",
        "",
        f"Clip `{clip}`, N_h = {harmonics}, {seeds} seeds per method and channel; a run succeeds when its",
        "cost is within 5% of the best cost found by any run of any method on that channel.",
        provenance,
        "",
        "| channel | method | success | median time | median RMS error | best RMS error |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r.channel} | {NAMES[r.method]} | {100 * r.success_rate:.0f}% | {1e3 * r.median_seconds:.2f} ms "
            f"| {r.median_rms:.3f} deg | {r.best_rms:.3f} deg |"
        )
    return "\n".join(lines) + "\n"
