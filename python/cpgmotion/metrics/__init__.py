"""Metrics of the evaluation: each a function on numpy arrays.

- :mod:`.fit_error`: RMS error against the mean cycle per channel, and its table against
  the number of parameters;
- :mod:`.smoothness`: peak angular jerk (central five-point stencil), the jerk around a
  sudden change against the steady state, the largest frame-to-frame jump;
- :mod:`.recovery`: cycles until a pushed run is back within 5% of the phase-aligned
  limit cycle, and the limbs' phase relation afterwards;
- :mod:`.skate`: horizontal foot speed while in contact;
- :mod:`.timing`: time per character-frame and fit time (benchmark helpers).
"""

from .fit_error import FitErrorRow, fit_error_table, rms_error
from .recovery import Recovery, phase_relation_change, phase_relations, recovery
from .skate import FootSkate, foot_contacts, foot_skate
from .smoothness import SuddenChange, angular_jerk, largest_jump, peak_jerk, sudden_change
from .timing import fit_time, median_seconds, time_per_character_frame

__all__ = [
    "FitErrorRow",
    "FootSkate",
    "Recovery",
    "SuddenChange",
    "angular_jerk",
    "fit_error_table",
    "fit_time",
    "foot_contacts",
    "foot_skate",
    "largest_jump",
    "median_seconds",
    "peak_jerk",
    "phase_relation_change",
    "phase_relations",
    "recovery",
    "rms_error",
    "sudden_change",
    "time_per_character_frame",
]
