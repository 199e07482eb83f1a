"""The other benchmarks `make bench` runs, read back for docs/benchmarks.md: criterion's
estimates (the Rust core, natively), the browser bench's JSON (the wasm core in headless
Chromium beside the native player) and ``cpgmotion bench --json`` (the engine)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ..files import read_text_input


@dataclass(frozen=True)
class CriterionResult:
    """One criterion benchmark: its id and the median time per iteration with its 95%
    confidence interval, s."""

    name: str
    median: float
    low: float
    high: float


def criterion_results(folder: Path) -> list[CriterionResult]:
    """Every benchmark under criterion's output ``folder`` (its ``new`` estimates), by name."""
    out = []
    for meta in sorted(folder.glob("**/new/benchmark.json")):
        estimates = json.loads(read_text_input(meta.parent / "estimates.json", "criterion estimate"))["median"]
        interval = estimates["confidence_interval"]
        out.append(
            CriterionResult(
                json.loads(read_text_input(meta, "criterion benchmark"))["full_id"],
                estimates["point_estimate"] * 1e-9,
                interval["lower_bound"] * 1e-9,
                interval["upper_bound"] * 1e-9,
            )
        )
    return out


def read_json(path: Path) -> dict | None:
    """A bench's JSON output, or None when that bench did not run (no file)."""
    return json.loads(read_text_input(path, "bench result")) if path.is_file() else None
