"""The clips of the evaluation: every clip in ``../shared/mocap`` with the kind of motion
it holds, and the window of it that is cyclic where only part is (the jumping jacks).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from .._native import Motion, read_bvh

#: Where the shared clips are, relative to the repository.
MOCAP = Path(__file__).resolve().parents[3].parent / "shared" / "mocap"


@dataclass(frozen=True)
class Clip:
    """One clip of the catalogue.

    Attributes
    ----------
    path : file, relative to the mocap folder.
    kind : the motion (walk, march, run, jumping jacks, ...).
    window : (start, end) s of the file to use, or None for all of it.
    """

    path: str
    kind: str
    window: tuple[float, float] | None = None

    @property
    def name(self) -> str:
        """The file's stem, with the window if there is one."""
        stem = Path(self.path).stem
        return stem if self.window is None else f"{stem} [{self.window[0]:g}-{self.window[1]:g} s]"

    def load(self, mocap: Path = MOCAP) -> Motion:
        """The clip's motion (its window only, if it has one)."""
        motion = read_bvh(str(mocap / self.path))
        if self.window is None:
            return motion
        start, end = (round(t * motion.fps) for t in self.window)
        return motion.slice(start, min(end, motion.frames))


#: Walks: the headline's clips.
WALKS = tuple(
    Clip(f"walk/{f}", "walk")
    for f in (
        "cmu_02_01_walk.bvh",
        "cmu_05_01_walk.bvh",
        "cmu_06_01_walk.bvh",
        "cmu_07_01_walk.bvh",
        "cmu_104_02_walk_neutral.bvh",
    )
)

#: Every cyclic kind of motion the shared clips hold (the paper's open question).
CYCLIC = WALKS + (
    Clip("march/cmu_138_01_march.bvh", "march"),
    Clip("march/cmu_08_07_walk_exaggerated_stride.bvh", "exaggerated walk"),
    Clip("run/cmu_02_03_run_jog.bvh", "run"),
    Clip("run/cmu_09_01_run.bvh", "run"),
    Clip("run/cmu_09_06_run.bvh", "run"),
    # SOURCES.md: jumping jacks from 0 to about 3.8 s, then other exercises.
    Clip("other/cmu_13_29_jumping_jacks_twists_squats.bvh", "jumping jacks", (0.0, 3.8)),
    Clip("other/cmu_79_04_digging.bvh", "digging"),
    Clip("other/cmu_02_05_punch_strike.bvh", "punching"),
    Clip("other/cmu_01_01_forward_hops_turn.bvh", "hopping"),
    Clip("other/cmu_141_16_wave_hello.bvh", "waving"),
)

#: The clips SOURCES.md files as non-cyclic (turning, start/stop, near-idle, non-periodic):
#: the analysis refuses those without a steady cycle, with the reason, and fits the cyclic
#: stretch of the others (a figure-8 walk's legs keep their cycle while it turns).
NON_CYCLIC = tuple(
    Clip(f"noncyclic/{f}", kind)
    for f, kind in (
        ("cmu_05_02_dance_expressive_nonperiodic.bvh", "expressive dance"),
        ("cmu_09_12_navigate_walk_fwd_back_sideways.bvh", "navigating walk"),
        ("cmu_62_07_hammering_nearly_static.bvh", "hammering"),
        ("cmu_91_62_walk_figure8.bvh", "figure-8 walk"),
    )
)
