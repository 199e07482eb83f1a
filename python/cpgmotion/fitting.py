"""Fitting controllers to a clip, and model files.

:func:`fit` runs the core's variable projection (``method="vp"``) or one of the paper's
optimisers over the same per-channel objective (:mod:`cpgmotion.optimisers`). Models are
saved as versioned JSON (``docs/model.md``), always atomically.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Optional

from ._native import FitProblem, InvalidInputError, Model, Motion, fit_motion, read_asf_amc, read_bvh
from .files import Mode, atomic_write, atomic_writes, number_text, read_text_input

#: Optimisers of ``fit``: the core's variable projection, and the paper's comparison.
METHODS = ("vp", "ga", "simplex", "anneal")
#: Largest seed of the stochastic optimisers (numpy's and scipy's seeds are 32-bit).
MAX_SEED = 2**32 - 1

Progress = Callable[[int, int], None]


def read_clip(path: Path, asf: Optional[Path] = None) -> Motion:
    """Reads a BVH file, or an AMC file with its ASF skeleton."""
    return read_bvh(str(path)) if asf is None else read_asf_amc(str(asf), str(path))


def fit(
    motion: Motion,
    harmonics: str | int = "auto",
    method: str = "vp",
    paper: bool = False,
    roles: Optional[Path] = None,
    progress: Optional[Progress] = None,
    seed: int = 0,
) -> Model:
    """Fits a model to ``motion``.

    Parameters
    ----------
    harmonics : ``"auto"`` or 1..8
        Modes per channel (``auto``: per channel, see ``docs/fitting.md``).
    method : one of :data:`METHODS`
        ``vp`` is the core's variable projection; ``ga``, ``simplex`` and ``anneal`` are
        scipy's differential evolution, Nelder-Mead and dual annealing on the same
        objective (slower by orders of magnitude; kept to check the paper's comparison).
    paper : bool
        The paper's setting: seven hinge joints with two modes.
    roles : path of a TOML file overriding roles, optional.
    progress : callable(done, total), called after each channel.
    seed : seed of the stochastic optimisers, 0 to :data:`MAX_SEED`.
    """
    if method not in METHODS:
        raise InvalidInputError(f"unknown method '{method}' (expected one of: {', '.join(METHODS)})")
    if not 0 <= seed <= MAX_SEED:
        raise InvalidInputError(f"invalid seed {number_text(seed)} (expected a whole number from 0 to 2^32 - 1)")
    roles_text = None if roles is None else read_text_input(Path(roles), "roles file")
    roles_path = str(roles) if roles is not None else "roles.toml"
    if method == "vp":
        return fit_motion(motion, str(harmonics), paper, roles_text, roles_path, progress)
    from .optimisers import fit_problem

    problem = FitProblem(motion, roles_text, roles_path)
    return fit_problem(problem, method, str(harmonics), paper, seed, progress)


def load_model(path: Path) -> Model:
    """Reads a model file (a regular file within the size limit); errors name the file and
    line: ``FileFormatError`` for its content, ``CpgmotionIOError`` if it cannot be read."""
    return Model.load(str(path))


def save_model(model: Model, path: Path, report: Optional[Path] = None) -> None:
    """Writes ``model`` to ``path`` atomically (a temporary file renamed into place) and,
    with ``report``, its fit report too: both or neither (``cpgmotion.files``)."""
    outputs: list[tuple[Path, Mode]] = [(Path(path), "w")]
    if report is not None:
        outputs.append((Path(report), "w"))
    with atomic_writes(outputs) as files:
        files[0].write(model.to_json())
        if report is not None:
            files[1].write(model.report_json() + "\n")


def save_report(model: Model, path: Path) -> None:
    """Writes the fit report as JSON to ``path`` atomically."""
    with atomic_write(Path(path)) as fh:
        fh.write(model.report_json() + "\n")
