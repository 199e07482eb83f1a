"""Fitting every clip under a folder: ``cpgmotion fit DIR -o OUTDIR``.

Each clip (a ``.bvh`` file, or an ``.amc`` file with the ``.asf`` skeleton beside it) gets
a model at the same relative place under the output folder (``walk/a.bvh`` ->
``OUTDIR/walk/a.json``), fitted on a pool of threads (the core's fit releases the GIL, so
the clips run on all cores at once). A clip that cannot be read or fitted gets its reason
in the summary and never stops the others; a clip whose model is newer than the clip (and
its skeleton) is skipped unless ``force``. The models are the same bits as fitting the
clips one by one (the fit is deterministic and shares nothing between threads).
"""

from __future__ import annotations

import json
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Callable, Optional, TypedDict

from ._native import CpgmotionError, Model
from .files import atomic_write
from .fitting import fit, load_model, read_clip, save_model

#: Version of the summary file's layout.
SUMMARY_VERSION = 1

#: What became of a clip.
FITTED, SKIPPED, REFUSED = "fitted", "skipped", "refused"


class FitSettings(TypedDict):
    """:func:`cpgmotion.fitting.fit`'s settings, the same for every clip of a folder."""

    harmonics: str
    method: str
    paper: bool
    roles: Optional[Path]
    seed: int


@dataclass(frozen=True)
class Clip:
    """A clip of the folder: its file, its ASF skeleton (AMC clips) and its model's path."""

    path: Path
    asf: Optional[Path]
    model: Path
    #: The clip's path relative to the folder, as the summary names it.
    name: str


@dataclass
class Row:
    """One line of the summary: ``verdict`` is fitted, skipped (its model is up to date) or
    refused (``reason`` says why); the figures are None when there is no model."""

    clip: str
    verdict: str
    reason: str
    model: str
    #: The clip's period, s.
    period: Optional[float]
    #: The clip's ground speed, file units/s.
    speed: Optional[float]
    #: RMS error of the hips' and knees' main channels, averaged over the two sides, deg.
    hip_error: Optional[float]
    knee_error: Optional[float]
    #: Wall time of this clip's fit (reading, fitting, writing), s.
    time: float


def find_clips(folder: Path, out: Path) -> list[Clip]:
    """Every clip under ``folder`` (sorted by relative path), with its model's path under
    ``out``. An AMC file's skeleton is the ``.asf`` file beside it whose name starts its
    own (``cmu_01.asf`` for ``cmu_01_01.amc``), or the only one there; without one the clip
    is still listed (its fit is refused with the reason)."""
    files = sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix.lower() in (".bvh", ".amc"))
    relative = [p.relative_to(folder) for p in files]
    # Two clips of one name in one folder (a.bvh and a.amc) keep their extension in the model's name.
    stems = [r.with_suffix("") for r in relative]
    clips = []
    for path, rel, stem in zip(files, relative, stems):
        model = stem.with_suffix(".json") if stems.count(stem) == 1 else rel.with_name(rel.name + ".json")
        asf = skeleton_of(path) if path.suffix.lower() == ".amc" else None
        clips.append(Clip(path, asf, out / model, rel.as_posix()))
    return clips


def skeleton_of(amc: Path) -> Optional[Path]:
    """The ASF skeleton of an AMC clip (see :func:`find_clips`), or None."""
    candidates = sorted(p for p in amc.parent.iterdir() if p.is_file() and p.suffix.lower() == ".asf")
    named = [p for p in candidates if amc.stem.lower().startswith(p.stem.lower())]
    if named:
        return max(named, key=lambda p: len(p.stem))
    return candidates[0] if len(candidates) == 1 else None


def up_to_date(clip: Clip) -> bool:
    """Whether the clip's model is newer than the clip and its skeleton."""
    try:
        built = clip.model.stat().st_mtime
        sources = [clip.path] + ([clip.asf] if clip.asf is not None else [])
        return all(built > s.stat().st_mtime for s in sources)
    except OSError:
        return False


def skipped(clip: Clip) -> Optional[Row]:
    """The row of a clip whose model is up to date (its figures from the model), or None
    when it needs fitting (no model, an older one, or one that does not load)."""
    if not up_to_date(clip):
        return None
    try:
        model = load_model(clip.model)
    except (CpgmotionError, OSError):
        return None
    row = Row(clip.name, SKIPPED, "its model is newer than the clip", str(clip.model), None, None, None, None, 0.0)
    fill_figures(row, model)
    return row


def fit_clip(clip: Clip, options: FitSettings) -> Row:
    """Fits one clip and writes its model; every error of the clip becomes its row's
    reason (one line, naming the file)."""
    start = time.perf_counter()
    row = Row(clip.name, REFUSED, "", str(clip.model), None, None, None, None, 0.0)
    try:
        if clip.path.suffix.lower() == ".amc" and clip.asf is None:
            raise CpgmotionError(f"{clip.path}: no ASF skeleton beside this AMC clip")
        motion = read_clip(clip.path, clip.asf)
        try:
            model = fit(motion, **options)
        except CpgmotionError as exc:
            raise CpgmotionError(f"{clip.path}: {exc}") from None
        model = model.with_source_file(clip.path.name)
        clip.model.parent.mkdir(parents=True, exist_ok=True)
        save_model(model, clip.model)
        row.verdict = FITTED
        fill_figures(row, model)
    except (CpgmotionError, OSError) as exc:
        row.reason = " ".join(str(exc).split())
    row.time = time.perf_counter() - start
    return row


def fill_figures(row: Row, model: Model) -> None:
    """The row's period, speed and hip and knee errors from ``model``."""
    report = json.loads(model.report_json())
    view = model.view()
    row.period = report["period"]
    row.speed = view["clip_speed"]

    def error(joint: str) -> Optional[float]:
        channels = [view["main_channels"].get(f"{joint}_{side}") for side in "lr"]
        found = [report["channels"][c]["rms_error"] for c in channels if c is not None]
        return sum(found) / len(found) if found else None

    row.hip_error, row.knee_error = error("hip"), error("knee")


def fit_folder(
    clips: list[Clip],
    options: FitSettings,
    force: bool = False,
    jobs: Optional[int] = None,
    done: Optional[Callable[[Row], None]] = None,
) -> list[Row]:
    """Fits ``clips`` on ``jobs`` threads (default: every core), skipping those whose model
    is up to date unless ``force``; ``options`` are :func:`cpgmotion.fitting.fit`'s keyword
    arguments; ``done`` is called with each row as it finishes. Rows in ``clips``' order."""
    rows: dict[str, Row] = {}
    todo = []
    for clip in clips:
        row = None if force else skipped(clip)
        if row is None:
            todo.append(clip)
            continue
        rows[clip.name] = row
        if done is not None:
            done(row)
    with ThreadPoolExecutor(max_workers=jobs or os.cpu_count() or 1) as pool:
        for row in pool.map(lambda c: fit_clip(c, options), todo):
            rows[row.clip] = row
            if done is not None:
                done(row)
    return [rows[c.name] for c in clips]


def write_summary(rows: list[Row], path: Path, wall_time: float) -> None:
    """The summary as JSON (``version``, ``wall_time`` s, ``clips``: one object per row),
    written atomically."""
    with atomic_write(path) as fh:
        json.dump(
            {"version": SUMMARY_VERSION, "wall_time": wall_time, "clips": [asdict(r) for r in rows]}, fh, indent=2
        )
        fh.write("\n")
