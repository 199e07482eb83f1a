"""cpgmotion: Matsuoka neural oscillators driving PD controllers.

The engine is the Rust core (``cpgmotion._native``); this package gives it a typed
Python face (:func:`simulate` returning a :class:`Trace`, :func:`fit` returning a
:class:`Model`, :class:`Player` playing it under controls, :func:`synth_take` recording a
controlled take), a CLI, figures and benchmarks. Units: time in s, stiffness in 1/s^2, damping in 1/s, angles in rad.
"""

from importlib.metadata import version

from ._native import (
    DEFAULT_DT,
    DEFAULT_STIFFNESS,
    HUMANOID_CONTROLLERS,
    STATE_VARIABLES,
    CpgmotionError,
    CpgmotionIOError,
    FileFormatError,
    FitProblem,
    InvalidInputError,
    Model,
    Motion,
    Network,
    NetworkBatch,
    NetworkSpec,
    NotCyclicError,
    Player,
    measure_oscillation,
    parse_script,
    phase_lag,
    read_asf_amc,
    read_bvh,
    synth_take,
)
from .engine import Change, Trace, simulate
from .fitting import METHODS, fit, load_model, read_clip, save_model, save_report

__version__ = version("cpgmotion")

__all__ = [
    "METHODS",
    "FitProblem",
    "Model",
    "Motion",
    "fit",
    "load_model",
    "read_clip",
    "save_model",
    "save_report",
    "read_asf_amc",
    "read_bvh",
    "DEFAULT_DT",
    "DEFAULT_STIFFNESS",
    "HUMANOID_CONTROLLERS",
    "STATE_VARIABLES",
    "Change",
    "CpgmotionError",
    "CpgmotionIOError",
    "FileFormatError",
    "InvalidInputError",
    "NotCyclicError",
    "Network",
    "NetworkBatch",
    "NetworkSpec",
    "Player",
    "Trace",
    "__version__",
    "measure_oscillation",
    "parse_script",
    "phase_lag",
    "simulate",
    "synth_take",
]
