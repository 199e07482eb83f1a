"""Speed of the engine, in nanoseconds per controller-step (one RK4 step of one controller).

Each measurement times one native ``step(n)`` call with ``time.perf_counter``, so Python
overhead is excluded; ``n`` is chosen so a call lasts about ``target_seconds``, and the
best of ``repeats`` calls is kept.
"""

from __future__ import annotations

import math
import os
import platform
import time
from pathlib import Path
from typing import Callable

import numpy as np

from ._native import Network, NetworkBatch, NetworkSpec, fit_motion, synthetic_walk

#: Characters in the batched measurement.
N_CHARACTERS = 1000


def _seconds(step: Callable[[int], None], n: int) -> float:
    start = time.perf_counter()
    step(n)
    return time.perf_counter() - start


def _best_seconds_per_step(step: Callable[[int], None], target_seconds: float, repeats: int) -> tuple[float, int]:
    """Best seconds per ``step(1)`` over ``repeats`` calls of ``step(n)``, and ``n``."""
    n = 1
    while (elapsed := _seconds(step, n)) < 0.05 * target_seconds:
        n *= 4
    n = max(1, round(n * target_seconds / elapsed))
    return min(_seconds(step, n) for _ in range(repeats)) / n, n


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def engine_benchmark(target_seconds: float = 0.5, repeats: int = 3) -> dict[str, float | int | str]:
    """Measures the engine on the default humanoid network.

    Parameters
    ----------
    target_seconds : float
        Approximate duration of each timed call, s.
    repeats : int
        Timed calls per measurement; the fastest counts.

    Returns
    -------
    dict
        ``ns_per_controller_step_single`` (one character, ns) and
        ``ns_per_controller_step_batch`` (``N_CHARACTERS`` characters stepped together, ns
        per controller of one character), the step counts timed, and the context:
        ``n_controllers``, ``n_characters``, ``dt`` (s), ``repeats``, ``python``,
        ``numpy``, ``machine``, ``cpu``, ``cpu_count``, ``platform``.
    """
    spec = NetworkSpec.humanoid()
    n_controllers = len(spec.controller_names)
    single, steps_single = _best_seconds_per_step(Network(spec).step, target_seconds, repeats)
    batch, steps_batch = _best_seconds_per_step(NetworkBatch(spec, N_CHARACTERS).step, target_seconds, repeats)
    return {
        "ns_per_controller_step_single": single * 1e9 / n_controllers,
        "ns_per_controller_step_batch": batch * 1e9 / (n_controllers * N_CHARACTERS),
        "steps_single": steps_single,
        "steps_batch": steps_batch,
        "n_controllers": n_controllers,
        "n_characters": N_CHARACTERS,
        "dt": spec.dt,
        "repeats": repeats,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
        "cpu": _cpu_model(),
        "cpu_count": os.cpu_count() or 1,
        "platform": platform.platform(),
    }


def fit_benchmark(repeats: int = 5) -> dict[str, float]:
    """Fit time of the embedded clip (the synthetic walk, seed 1), best of ``repeats``.

    Returns ``fit_ms_auto`` (full body, auto harmonics) and ``fit_ms_paper`` (the paper's
    seven hinge joints, two modes), ms, from the read clip to the model.
    """
    motion = synthetic_walk()
    out = {}
    for key, paper in (("fit_ms_auto", False), ("fit_ms_paper", True)):
        best = math.inf
        for _ in range(repeats):
            start = time.perf_counter()
            fit_motion(motion, "auto", paper)
            best = min(best, time.perf_counter() - start)
        out[key] = best * 1e3
    return out


def fit_folder_benchmark(folder: Path) -> dict[str, float | int]:
    """Wall time of fitting every clip under ``folder`` (``cpgmotion fit DIR``) on one
    thread and on every core, in the same run, models written to a temporary folder.

    Returns ``fit_folder_clips``, ``fit_folder_fitted``, ``fit_folder_jobs`` (cores),
    ``fit_folder_serial_s``, ``fit_folder_parallel_s`` and ``fit_folder_speedup``.
    """
    import tempfile

    from .batch import FITTED, FitSettings, find_clips, fit_folder

    options = FitSettings(harmonics="auto", method="vp", paper=False, roles=None, seed=0)
    jobs = os.cpu_count() or 1
    times = {}
    with tempfile.TemporaryDirectory() as out:
        clips = find_clips(Path(folder), Path(out))
        for key, n in (("serial", 1), ("parallel", jobs)):
            start = time.perf_counter()
            rows = fit_folder(clips, options, force=True, jobs=n)
            times[key] = time.perf_counter() - start
    return {
        "fit_folder_clips": len(clips),
        "fit_folder_fitted": sum(r.verdict == FITTED for r in rows),
        "fit_folder_jobs": jobs,
        "fit_folder_serial_s": times["serial"],
        "fit_folder_parallel_s": times["parallel"],
        "fit_folder_speedup": times["serial"] / times["parallel"],
    }


#: What makes the figures: a change here makes a figure's commit not the whole story.
CODE = ("crates", "python", "web", "Makefile", "Cargo.lock", "pyproject.toml", "requirements.lock")


def provenance() -> str:
    """One line saying when, where and from which commit a figure was made."""
    import datetime
    import subprocess

    here = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=here, check=True, timeout=10
        ).stdout.strip()
        # Figures made from uncommitted code must not pass for the commit's (the documents
        # the figures are written into do not count).
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no", "--", *CODE],
            capture_output=True,
            text=True,
            cwd=here.parents[1],
            check=True,
            timeout=10,
        ).stdout.strip()
        if dirty:
            commit += " with uncommitted changes"
    except (OSError, subprocess.SubprocessError):
        commit = "unknown"
    when = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return f"Measured {when} on {_cpu_model()} ({os.cpu_count() or 1} cores, {platform.machine()}), commit {commit}."
