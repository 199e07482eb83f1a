"""Controlled takes: a fitted model played under a control script (``docs/control-script.md``)
and written as BVH on the fitted clip's own skeleton (``cpgmotion synth``).

The player and the script's rules are the core's (``synth_take``, ``parse_script``); this
module reads the files, writes the take atomically and says what it did.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from ._native import Motion, parse_script, read_bvh, synth_take, write_gltf, write_take
from .files import atomic_write, read_text_input
from .fitting import load_model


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


def synth(
    model_path: Path,
    out: Path,
    duration: float = 10.0,
    fps: float = 60.0,
    speed: Optional[float] = None,
    script: Optional[Path] = None,
    blend_with: Optional[Path] = None,
    seed: int = 0,
) -> Take:
    """Plays the model of ``model_path`` for ``duration`` s at ``fps`` under ``script``
    (a control script file), optionally blending toward the model of ``blend_with``, and
    writes the take to ``out`` as BVH while it plays (memory does not grow with the take;
    atomically: nothing is written on an error), or as glTF 2.0 in metres if ``out`` ends
    in ``.glb`` or ``.gltf`` (:data:`GLTF_SUFFIXES`; the take is held whole, then written).

    ``speed`` is applied at t = 0, before the script's events. Every error (a malformed
    model, ``SCRIPT:LINE: problem``, an invalid speed, an event after the end) raises
    CpgmotionError with a one-line message; the caller makes sure ``out`` is no input.
    """
    model = load_model(Path(model_path))
    other = None if blend_with is None else load_model(Path(blend_with))
    text = None if script is None else read_script(script)
    script_name = str(script) if script is not None else "script.toml"
    events = () if text is None else tuple(Event(*e) for e in parse_script(text, model, script_name))
    suffix = Path(out).suffix.lower()
    if suffix in GLTF_SUFFIXES:
        motion = synth_take(model, duration, fps, text, script_name, other, seed, speed)
        with atomic_write(Path(out), "wb") as fh:
            write_gltf(fh, motion, binary=suffix == ".glb")
        frames, joints = motion.frames, len(motion.joint_names)
    else:
        with atomic_write(Path(out)) as fh:
            frames, joints = write_take(fh, model, duration, fps, text, script_name, other, seed, speed)
    return Take(Path(out), frames, joints, duration, fps, speed, events)
