"""Baselines cpgmotion is measured against (docs/benchmarks.md), fitted to the same mean
cycles and played under the same controls.

- :mod:`.dmp`: rhythmic dynamic movement primitives (Ijspeert et al. 2013), fitted by
  locally weighted regression (:class:`RhythmicDMP` per channel, :class:`MultiChannelDMP`
  for a whole cycle sharing one phase);
- :mod:`.fourier`: a truncated Fourier series per channel played by a phase variable
  (:class:`FourierPlayback`);
- :mod:`.playback`: the captured samples replayed at a variable rate
  (:class:`NaivePlayback`).

Each takes a mean cycle of shape (P, channels) sampled at phases s / P of its period
(``Motion.analyse()["mean_cycle"]``, model units: rad for rotation-vector channels) and
plays a :class:`Timeline` (speed and amplitude changes, pushes) into outputs of shape
(frames, channels) at frames ``k / fps``, comparable with ``Player.outputs()``.
"""

from .controls import Change, Push, Timeline, frame_times
from .dmp import ALPHA_Z, BETA_Z, MultiChannelDMP, RhythmicDMP, half_height_width
from .fourier import FourierPlayback
from .playback import INTERPOLATIONS, NaivePlayback

__all__ = [
    "ALPHA_Z",
    "BETA_Z",
    "INTERPOLATIONS",
    "Change",
    "FourierPlayback",
    "MultiChannelDMP",
    "NaivePlayback",
    "Push",
    "RhythmicDMP",
    "Timeline",
    "frame_times",
    "half_height_width",
]
