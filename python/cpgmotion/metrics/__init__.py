"""Metrics of the evaluation: each a function on numpy arrays.

- :mod:`.fit_error`: RMS error against the mean cycle per channel, and its table against
  the number of parameters;
- :mod:`.smoothness`: peak angular jerk (central five-point stencil), the jerk around a
  sudden change against the steady state, the largest frame-to-frame jump;
- :mod:`.recovery`: cycles until a pushed run is back within 5% of the phase-aligned
  limit cycle, and the limbs' phase relation afterwards;
- :mod:`.skate`: horizontal foot speed while in contact;
- :mod:`.feet`: foot metrics by their published definitions (weighted foot sliding,
  skating ratio, physical foot contact, foot penetration), in metres, of arrays or of a
  BVH file;
- :mod:`.turning`: turning measurements of a walk (speed, turn radius and yaw rate per
  turning stretch, pelvis yaw amplitude, lean into the turn, inner/outer stride ratio),
  in metres, of arrays or of a BVH file;
- :mod:`.timing`: time per character-frame and fit time (benchmark helpers).
"""

from .feet import (
    FootMetrics,
    bvh_foot_metrics,
    floor_height,
    foot_metrics,
    foot_penetration,
    foot_sliding,
    motion_foot_metrics,
    physical_foot_contact,
    skating_ratio,
)
from .fit_error import FitErrorRow, fit_error_table, rms_error
from .recovery import Recovery, phase_relation_change, phase_relations, recovery
from .skate import FootSkate, foot_contacts, foot_skate
from .smoothness import SuddenChange, angular_jerk, largest_jump, peak_jerk, sudden_change
from .timing import fit_time, median_seconds, time_per_character_frame
from .turning import Stretch, TurningMetrics, bvh_turning_metrics, motion_turning_metrics, turning_metrics

__all__ = [
    "FitErrorRow",
    "FootMetrics",
    "FootSkate",
    "Recovery",
    "Stretch",
    "SuddenChange",
    "TurningMetrics",
    "angular_jerk",
    "bvh_foot_metrics",
    "bvh_turning_metrics",
    "fit_error_table",
    "fit_time",
    "floor_height",
    "foot_contacts",
    "foot_metrics",
    "foot_penetration",
    "foot_skate",
    "foot_sliding",
    "largest_jump",
    "median_seconds",
    "motion_foot_metrics",
    "motion_turning_metrics",
    "peak_jerk",
    "phase_relation_change",
    "phase_relations",
    "physical_foot_contact",
    "recovery",
    "rms_error",
    "skating_ratio",
    "sudden_change",
    "time_per_character_frame",
    "turning_metrics",
]
