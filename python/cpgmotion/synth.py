"""Controlled takes: a fitted model played under a control script (``docs/control-script.md``)
and written as BVH on the fitted clip's own skeleton (``cpgmotion synth``).

The player and the script's rules are the core's (``synth_take``, ``parse_script``); this
module reads the files, writes the take atomically and says what it did.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional

from ._native import Motion, parse_script, read_bvh, read_path_csv, synth_take, write_gltf, write_take
from .files import atomic_write, read_text_input
from .fitting import load_model

if TYPE_CHECKING:
    from ._native import FloatArray


@dataclass(frozen=True)
class Event:
    """One event of the script: ``time`` s, ``action`` (speed, tonic, push, blend, noise),
    a one-line ``description``, and its ``line`` in the script."""

    time: float
    action: str
    description: str
    line: int


@dataclass(frozen=True)
class Take:
    """A take written, and what it contains.

    Attributes
    ----------
    path : Path
        The file written (BVH, or glTF for :data:`GLTF_SUFFIXES`).
    frames : int
        Frames written, ``round(duration * fps)`` (at least 1).
    joints : int
        Joints of the model's skeleton.
    duration, fps : float
        As asked, s and frames per second.
    speed : float or None
        The speed factor applied at t = 0 (before the script), if any.
    steering : str or None
        The steering from t = 0 (``heading 90 deg``, ``turn rate 30 deg/s``, ``open path
        of 12 points from route.csv``), if any.
    applied : tuple of Event
        The script's events, each applied at the first frame at or after its time (the
        core refuses a script with an event after the take's last frame).
    """

    path: Path
    frames: int
    joints: int
    duration: float
    fps: float
    speed: Optional[float]
    applied: tuple[Event, ...]
    steering: Optional[str] = None

    @property
    def motion(self) -> Motion:
        """The take as written, read back from ``path`` (frames x channels: the model's
        skeleton with the rotations the BVH writer adds); a BVH take only (glTF is not
        read)."""
        return read_bvh(str(self.path))

    def describe(self) -> str:
        """A few lines: frames, duration, fps, the speed and every event applied."""
        head = f"wrote {self.path}: {self.frames} frames, {self.duration:g} s at {self.fps:g} fps, {self.joints} joints"
        if self.speed is not None:
            head += f", speed {self.speed:g} from t = 0"
        if self.steering is not None:
            head += f", {self.steering} from t = 0"
        lines = [
            head
            + f"; {len(self.applied)} event{'s' if len(self.applied) != 1 else ''} applied"
            + (":" if self.applied else "")
        ]
        lines += [f"  {e.time:g} s: {e.description} (line {e.line})" for e in self.applied]
        return "\n".join(lines)


#: Extensions of the outputs written as glTF 2.0 (``docs/gltf.md``): binary, and JSON
#: with the buffer embedded. Any other is written as BVH.
GLTF_SUFFIXES = (".glb", ".gltf")


def read_script(path: Path) -> str:
    """The text of a control script: a regular file of UTF-8 text within the input size
    limit (``cpgmotion.files.read_text_input``), CpgmotionError otherwise."""
    return read_text_input(Path(path), "control script")


def read_path(path: Path) -> FloatArray:
    """The points of a path file (CSV, x,z per line in the clip's units, optional header),
    shape (n, 2): a regular text file within the input size limit, read by the core;
    every error one line naming the file (and line): CpgmotionError."""
    return read_path_csv(read_text_input(Path(path), "path file").encode(), str(path))


def synth(
    model_path: Path,
    out: Path,
    duration: float = 10.0,
    fps: float = 60.0,
    speed: Optional[float] = None,
    script: Optional[Path] = None,
    blend_with: Optional[Path] = None,
    seed: int = 0,
    heading: Optional[float] = None,
    turn_rate: Optional[float] = None,
    path: Optional[Path] = None,
    loop_path: bool = False,
    foot_lock: bool = False,
) -> Take:
    """Plays the model of ``model_path`` for ``duration`` s at ``fps`` under ``script``
    (a control script file), optionally blending toward the model of ``blend_with``, and
    writes the take to ``out`` as BVH while it plays (memory does not grow with the take;
    atomically: nothing is written on an error), or as glTF 2.0 in metres if ``out`` ends
    in ``.glb`` or ``.gltf`` (:data:`GLTF_SUFFIXES`; the take is held whole, then written).

    ``speed`` is applied at t = 0, before the script's events, and so is at most one of
    ``heading`` (deg), ``turn_rate`` (deg/s) and ``path`` (a path file, :func:`read_path`;
    ``loop_path`` joins its last point to its first). Every error (a malformed model,
    ``SCRIPT:LINE: problem``, ``PATH:LINE: problem``, an invalid speed, an event after
    the end) raises CpgmotionError with a one-line message; the caller makes sure
    ``out`` is no input. With ``foot_lock`` the feet are planted (docs/planted-feet.md);
    without it the take is the network's pure output.
    """
    steer: Optional[tuple[Any, ...]] = None
    steering: Optional[str] = None
    if heading is not None:
        steer, steering = ("heading", heading), f"heading {heading:g} deg"
    elif turn_rate is not None:
        steer, steering = ("turn_rate", turn_rate), f"turn rate {turn_rate:g} deg/s"
    elif path is not None:
        points = read_path(path)
        steer = ("path", points, loop_path)
        steering = f"{'looped' if loop_path else 'open'} path of {len(points)} points from {path}"
    model = load_model(Path(model_path))
    other = None if blend_with is None else load_model(Path(blend_with))
    text = None if script is None else read_script(script)
    script_name = str(script) if script is not None else "script.toml"
    events = () if text is None else tuple(Event(*e) for e in parse_script(text, model, script_name))
    suffix = Path(out).suffix.lower()
    if suffix in GLTF_SUFFIXES:
        motion = synth_take(model, duration, fps, text, script_name, other, seed, speed, steer, foot_lock)
        with atomic_write(Path(out), "wb") as fh:
            write_gltf(fh, motion, binary=suffix == ".glb")
        frames, joints = motion.frames, len(motion.joint_names)
    else:
        with atomic_write(Path(out)) as fh:
            frames, joints = write_take(
                fh, model, duration, fps, text, script_name, other, seed, speed, steer, foot_lock
            )
    return Take(Path(out), frames, joints, duration, fps, speed, events, steering)
