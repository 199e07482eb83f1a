"""Wall-clock measurement helpers for the benchmark (time.perf_counter, median of
repeats). Not for tests: timings depend on the machine and its load."""

from __future__ import annotations

import statistics
import time
from typing import Callable

from .._native import CpgmotionError


def _count(value: int, what: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise CpgmotionError(f"invalid {what}: {value!r} (expected a whole number >= {minimum})")
    return value


def median_seconds(run: Callable[[], object], repeats: int = 5, warmup: int = 1) -> float:
    """Median wall time of ``run()`` over ``repeats`` calls, after ``warmup`` untimed
    calls (caches, lazy initialisation), s."""
    _count(repeats, "repeats", 1)
    for _ in range(_count(warmup, "warmup", 0)):
        run()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def time_per_character_frame(
    advance: Callable[[], object], characters: int, frames: int = 600, repeats: int = 5
) -> float:
    """Seconds per character-frame: ``advance()`` computes one frame of ``characters``
    characters (e.g. ``lambda: player.advance(1 / 60)``); the median over ``repeats``
    of ``frames`` calls, divided by ``frames * characters``."""
    _count(characters, "character count", 1)
    _count(frames, "frame count", 1)

    def block() -> None:
        for _ in range(frames):
            advance()

    return median_seconds(block, repeats, warmup=1) / (frames * characters)


def fit_time(fit: Callable[[], object], repeats: int = 3) -> float:
    """Median wall time of ``fit()`` (e.g. ``lambda: cpgmotion.fit(motion)``), s, after
    one untimed call."""
    return median_seconds(fit, repeats, warmup=1)
