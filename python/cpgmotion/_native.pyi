"""Type stubs of the native module (PyO3 bindings of cpgmotion-core).

Units: time in s, stiffness in 1/s^2, damping in 1/s, angles in rad. State columns are
``STATE_VARIABLES`` = (x1, x2, a1, a2, theta, dtheta).
"""

from typing import IO, Any, Callable, Self, Sequence, final

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

DEFAULT_DT: float
"""Default fixed integration step, s (1/480)."""
DEFAULT_STIFFNESS: float
"""Default stiffness, 1/s^2: the PD resonance at 1 Hz."""
DEFAULT_DAMPING_RATIO: float
"""Default damping / stiffness, s."""
HUMANOID_CONTROLLERS: tuple[str, ...]
"""hip_l hip_r knee_l knee_r pelvis shoulder_l shoulder_r."""
FLEXION_ROLES: tuple[str, ...]
"""hip_l hip_r knee_l knee_r: the roles whose main channel (flexion) the fronts list."""
STATE_VARIABLES: tuple[str, ...]
"""Column order of state arrays: x1, x2, a1, a2, theta, dtheta."""
CONTROLLER_KEYS: tuple[str, ...]
"""Keys of a controller dict: name, stiffness, damping, tonic1, tonic2, tau_x, tau_a,
beta, mutual_inhibition, feedback_gain, start_bias."""
CONTROLS: tuple[str, ...]
"""Runtime controls: stiffness, damping, tonic1, tonic2."""

class CpgmotionError(ValueError):
    """Every error of cpgmotion: a one-line message naming the parameter, or the file (and
    line). What kind of error it is is its subclass."""

class FileFormatError(CpgmotionError):
    """A file's content is malformed or invalid: ``FILE:LINE: problem``, or
    ``FILE: problem`` where no line applies (a model file's field)."""

class InvalidInputError(CpgmotionError):
    """An invalid parameter, control or argument: the message names it and what was
    expected."""

class NotCyclicError(CpgmotionError):
    """The clip has no usable cycle (too short, or not periodic): the message gives the
    reason."""

class CpgmotionIOError(CpgmotionError, OSError):
    """A file could not be read or written: ``FILE: reason`` (``errno`` and ``filename``
    are not set)."""

@final
class NetworkSpec:
    """Parameters of a network: controllers, coupling graph and fixed step.

    ``controllers``: dicts with at least ``name`` and ``stiffness``; missing keys take the
    defaults (damping = DEFAULT_DAMPING_RATIO * stiffness, tonic 1/1, default oscillator).
    ``couplings``: (from, to, weight), optionally followed by angle_weight and then
    damping_weight, by controller name; neuron j of ``to`` is inhibited by
    ``weight * [x_j of from]+`` (a negative weight excites), ``to`` feeds back
    ``(theta_to - sum g theta_from) / (1 + sum |g|)`` over its incoming angle weights g
    (positive: anti-phase partner), and its PD damps the velocity
    ``dtheta_to + sum (|e| dtheta_to + e dtheta_from)`` over its incoming damping weights
    e (same signs; docs/engine.md).
    """

    def __new__(
        cls,
        controllers: Sequence[dict[str, float | str]],
        couplings: Sequence[
            tuple[str, str, float] | tuple[str, str, float, float] | tuple[str, str, float, float, float]
        ] = ...,
        dt: float = ...,
    ) -> Self: ...
    @staticmethod
    def humanoid(stiffness: float = ..., dt: float = ...) -> NetworkSpec:
        """The paper's seven-controller humanoid, every controller at ``stiffness``,
        integrated at ``dt`` s."""
    @staticmethod
    def single(name: str = "joint", stiffness: float = ..., dt: float = ...) -> NetworkSpec:
        """One default controller."""
    @property
    def controller_names(self) -> list[str]: ...
    @property
    def dt(self) -> float: ...
    @property
    def couplings(self) -> list[tuple[str, str, float, float, float]]:
        """Every coupling as (from, to, weight, angle_weight, damping_weight)."""
    def controllers(self) -> list[dict[str, float | str]]:
        """Every controller as a dict with all of CONTROLLER_KEYS."""
    def with_parameter(self, controller: str, parameter: str, value: float) -> NetworkSpec:
        """A copy with one parameter (any CONTROLLER_KEYS but name) changed;
        ``controller='*'`` changes every controller."""
    def with_dt(self, dt: float) -> NetworkSpec: ...
    def start_state(self) -> FloatArray:
        """The state a network starts from, shape (n_controllers, 6)."""

def simulate(
    spec: NetworkSpec,
    duration: float,
    schedule: Sequence[tuple[float, str, str, float]] = ...,
    initial: FloatArray | None = None,
) -> dict[str, FloatArray]:
    """Simulates ``duration`` s under ``schedule`` entries (time, controller or '*',
    control, value). Returns ``time`` (n_samples,) and ``theta dtheta y x1 x2 a1 a2``,
    each (n_samples, n_controllers), sampled every dt from t = 0 (n_samples =
    round(duration / dt) + 1). ``initial``: (n_controllers, 6) or None for the start
    state."""

def measure_oscillation(s: FloatArray, dt: float) -> tuple[float, float, float, int] | None:
    """(frequency Hz, amplitude, mean, whole cycles) of a 1-D signal (any stride) sampled
    every dt s, or None with fewer than two whole cycles."""

def phase_lag(reference: FloatArray, other: FloatArray, dt: float) -> float | None:
    """Phase of ``other`` behind ``reference``, rad in (-pi, pi], or None."""

@final
class Network:
    """One character's network, stepped in real time."""

    def __new__(cls, spec: NetworkSpec) -> Self: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def controller_names(self) -> list[str]: ...
    def step(self, n: int = 1) -> None:
        """Takes ``n`` fixed steps (the GIL is released)."""
    def advance(self, frame_time: float) -> int:
        """Adds a frame time (s); takes the fixed steps now due and returns how many."""
    def state(self) -> FloatArray:
        """Shape (n_controllers, 6), columns STATE_VARIABLES."""
    def set_state(self, state: FloatArray) -> None: ...
    def control(self, controller: str, control: str) -> float: ...
    def set_control(self, controller: str, control: str, value: float) -> None:
        """``controller='*'`` sets every controller."""

@final
class NetworkBatch:
    """Many independent characters of one network, stepped together."""

    def __new__(cls, spec: NetworkSpec, n_characters: int) -> Self: ...
    @property
    def n_characters(self) -> int: ...
    @property
    def time(self) -> float: ...
    def step(self, n: int = 1) -> None: ...
    def advance(self, frame_time: float) -> int: ...
    def state(self) -> FloatArray:
        """Shape (n_characters, n_controllers, 6)."""
    def theta(self) -> FloatArray:
        """Shape (n_characters, n_controllers)."""
    def set_control(self, character: int, controller: str, control: str, value: float) -> None: ...

@final
class Motion:
    """A captured motion: a skeleton and frame-major channel values (file units, degrees)."""

    @property
    def joint_names(self) -> list[str]: ...
    @property
    def parents(self) -> list[int]:
        """Parent index of each joint, -1 for the root; parents come first."""
    @property
    def offsets(self) -> FloatArray:
        """Offset of each joint from its parent, shape (n_joints, 3), file units."""
    @property
    def channels(self) -> list[list[str]]:
        """Each joint's channels in file order, e.g. ['Zrotation', 'Yrotation', 'Xrotation']."""
    @property
    def frame_time(self) -> float:
        """Seconds per frame."""
    @property
    def fps(self) -> float: ...
    @property
    def frames(self) -> int: ...
    @property
    def values(self) -> FloatArray:
        """Shape (frames, n_channels): positions in file units, rotations in degrees."""
    def world_positions(self) -> FloatArray:
        """Forward kinematics: shape (frames, n_joints, 3), file units."""
    def roles(self, overrides: str | None = None, overrides_path: str = "roles.toml") -> list[tuple[str, str]]:
        """(role, joint name) for every role found (pelvis, hip_l, knee_l, ...), decided by
        topology and geometry with names as hints; ``overrides`` is a TOML text with a
        ``[roles]`` table (``knee_l = "LeftLeg"``, ``"" `` clears)."""
    def length_unit(self) -> dict[str, Any] | None:
        """The length unit guessed from the legs: {name, metres per file unit, leg: thigh
        and shin in file units}, or None; without the cycle analysis of ``inspect``."""
    def inspect(self, overrides: str | None = None, overrides_path: str = "roles.toml") -> dict[str, Any]:
        """Summary: fps, frames, duration (s), joints, roles {role: joint}, t_pose
        (dropped first frame), segment (start, end) s, period s, cycles, periodicity,
        cyclic, reason, travel_joint (the joint that carries the travel), in_place (no
        travel: a take plays in place), length_unit (guessed from the legs: {name, metres
        per file unit, leg: thigh and shin in file units}, or None), side_conflicts
        ({role: joint} for joints whose names say the other side from the motion's)."""
    def analyse(self) -> dict[str, Any]:
        """Signals and cycles. Keys: channel_names (list, three per joint ``J.rx ry rz``
        rotation vector in rad relative to the joint's mean rotation, then ``root.height``,
        ``root.sway`` (file units), ``root.forward_speed`` (units/s), ``root.heading_rate``
        (rad/s)); values, shape (frames, channels); frames, (start, end) of the file used
        (a T-pose first frame is dropped); period, s; segment, (start, end) frames of
        ``values``; starts, shape (cycles + 1,), fractional frames of ``values``;
        mean_cycle, shape (100, channels); variability, shape (channels,), RMS over phases of
        the standard deviation across cycles; periodicity; cyclic; reason."""
    def slice(self, start: int, end: int) -> Motion:
        """Frames ``start`` to ``end`` (exclusive) as a motion of their own (at least 2)."""
    def with_values(self, values: FloatArray) -> Motion:
        """The same skeleton and frame time with ``values``, shape (frames, n_channels)."""
    def to_bvh(self) -> str:
        """BVH text that reads back to the same values."""

def read_bvh(path: str) -> Motion:
    """Reads a BVH file; a malformed file raises FileFormatError 'PATH:LINE: problem', one
    that cannot be read CpgmotionIOError 'PATH: reason'."""

def read_asf_amc(asf_path: str, amc_path: str) -> Motion:
    """Reads a CMU ASF skeleton and AMC motion (120 fps) into a Motion with BVH
    conventions; a malformed file raises FileFormatError 'PATH:LINE: problem', one that
    cannot be read CpgmotionIOError 'PATH: reason'."""

def parse_length_unit(text: str) -> float:
    """Metres per file unit: a unit's name (m, ft, cmu, in, cm, mm) or a number of metres
    (> 0); anything else raises InvalidInputError."""

def write_gltf(out: IO[bytes], motion: Motion, binary: bool = True, metres: float | None = None) -> float:
    """Writes ``motion`` as glTF 2.0 into the binary file ``out`` (one ``write`` call):
    binary glTF (``.glb``) if ``binary``, else JSON with the buffer embedded (``.gltf``).
    Lengths are scaled to metres by ``metres`` per file unit, or by the unit guessed from
    the legs when None (InvalidInputError if none can be). Returns the metres per unit
    used."""

def synthetic_walk(
    seed: int = 1, cycles: int = 6, period: float = 1.1, fps: float = 120.0, variation: float = 0.04
) -> Motion:
    """The project's own demo clip: a seeded walk of ``cycles`` strides of ``period`` s on a
    CMU-style skeleton (metres, degrees), with relative cycle-to-cycle ``variation``."""

@final
class Model:
    """A fitted model: skeleton, roles, calibrated network, one conversion per channel,
    the clip's mean cycles and the fit report (file format: docs/model.md)."""

    @staticmethod
    def from_json(text: str, path: str = "model.json") -> Model:
        """Parses a model file; errors read 'PATH:LINE: problem' or 'PATH: invalid model: FIELD: problem'."""
    @staticmethod
    def load(path: str) -> Model:
        """Reads the model file ``path``: a regular file within the size limit
        (docs/mocap.md), UTF-8 text; errors as :meth:`from_json`'s."""
    def to_json(self) -> str: ...
    def report_json(self) -> str:
        """The fit report: method, harmonics, period, network_period (s), stiffness,
        calibration_runs, setup_time and fit_time (s), channels [{name, unit, controller,
        harmonics, rms_error, fourier_rms_error, variability, fit_time}] in report units."""
    def with_source_file(self, file: str) -> Model: ...
    @property
    def source_file(self) -> str: ...
    @property
    def channel_names(self) -> list[str]:
        """Three per joint (``J.rx``, ``J.ry``, ``J.rz``), then the root's four."""
    @property
    def units(self) -> list[str]:
        """Report unit per channel: deg, length, length/s or deg/s."""
    @property
    def unit_factors(self) -> FloatArray:
        """Shape (channels,): model units (rad, rad/s, file lengths) to report units."""
    @property
    def drivers(self) -> list[str]:
        """Driving controller of each channel."""
    @property
    def harmonics(self) -> list[int]: ...
    @property
    def controller_names(self) -> list[str]: ...
    @property
    def tonics(self) -> list[tuple[float, float]]:
        """The fitted tonic inputs (c1, c2) of each controller."""
    @property
    def period(self) -> float:
        """The clip's period, s."""
    @property
    def network_period(self) -> float: ...
    @property
    def stiffness(self) -> float: ...
    @property
    def mean_cycles(self) -> FloatArray:
        """Shape (P, channels), model units."""
    @property
    def variability(self) -> FloatArray:
        """Shape (channels,), model units."""
    def cycle_outputs(self) -> FloatArray:
        """The model's output over its steady cycle, shape (P, channels), model units."""
    @property
    def cycle_theta(self) -> FloatArray:
        """Controller angles over the steady cycle, shape (P, controllers), rad."""
    @property
    def roles(self) -> list[tuple[str, str]]: ...
    def role_channel(self, role: str) -> int | None:
        """Channel of the joint with ``role`` that moves most (its flexion), or None."""
    def view(self) -> dict[str, Any]:
        """What the fronts show of the model (the core's view; the viewer's
        ``model.view()``): ``roles`` {role: joint}, ``controllers`` [{name, tonic: (c1,
        c2)}], ``channels`` [{name, unit, factor}] (factor: model units to the report
        unit), ``main_channels`` {role: channel index} (the channel the fit report names
        for the role: of its joint's rotation components, the one whose mean cycle varies
        most), ``flexion_roles`` [role] (:data:`FLEXION_ROLES`), ``clip_speed`` (the
        clip's forward speed over its mean cycle, file units/s)."""

def fit_motion(
    motion: Motion,
    harmonics: str = "auto",
    paper: bool = False,
    roles: str | None = None,
    roles_path: str = "roles.toml",
    progress: Callable[[int, int], object] | None = None,
) -> Model:
    """Fits by variable projection; a clip that is not cyclic raises NotCyclicError with the reason."""

@final
class FitProblem:
    """The per-channel objectives of a clip, for other optimisers."""

    def __new__(cls, motion: Motion, roles: str | None = None, roles_path: str = "roles.toml") -> Self: ...
    @property
    def channel_names(self) -> list[str]: ...
    def role_channel(self, role: str) -> int | None: ...
    def target(self, c: int) -> FloatArray:
        """Mean cycle of channel c, shape (P,), model units."""
    def unit_factor(self, c: int) -> float: ...
    def plan(self, harmonics: str = "auto", paper: bool = False) -> list[int | None]:
        """Modes per channel (None: held at its mean)."""
    def objective(self, c: int, params: FloatArray) -> FloatArray:
        """Mean squared error of each row of params, shape (S, 2N + 1): phi_1..phi_N then
        a_0..a_N; returns shape (S,)."""
    def fit_vp(self, c: int, harmonics: str) -> tuple[list[float], list[float], float]: ...
    def fourier_rms(self, c: int, n: int) -> float: ...
    def assemble(
        self,
        conversions: list[tuple[list[float], list[float]]],
        method: str,
        harmonics: str,
        times: list[float | None],
        fit_time: float | None,
    ) -> Model: ...

@final
class Player:
    """Many characters playing a fitted model, each with its own controls
    (docs/player.md), stepped together by any frame time (fixed internal step of the model's network).
    Every character starts on the model's limit cycle at phase 0, where the clip's root
    started. ``blend_with``: a second model of the same skeleton to blend toward;
    ``seed`` seeds the natural variation (each character its own sequence);
    ``foot_lock`` plants the feet (docs/planted-feet.md; False: the network's pure
    output). Controls take effect from the current time and are smoothed by the player. Bad values
    (NaN, out of range, an unknown controller or group, a character index out of range)
    raise InvalidInputError with a one-line message."""

    def __new__(
        cls,
        model: Model,
        blend_with: Model | None = None,
        n_characters: int = 1,
        seed: int = 0,
        foot_lock: bool = False,
    ) -> Self: ...
    @property
    def time(self) -> float:
        """Time since the start, s (whole fixed steps)."""
    @property
    def n_characters(self) -> int: ...
    @property
    def channel_names(self) -> list[str]:
        """The model's channels (columns of ``outputs()``)."""
    @property
    def joint_names(self) -> list[str]:
        """The skeleton's joints (rows of ``rotations()``)."""
    def advance(self, frame_time: float) -> None:
        """Advances every character by ``frame_time`` s (0 to 3600) and computes their
        poses; the GIL is released."""
    def set_speed(self, character: int, factor: float, ramp: float = 0.0) -> None:
        """Speed factor 0.5 to 2 (1 plays as captured), reached linearly over ``ramp`` s."""
    def set_tonic(self, character: int, target: str, c1: float, c2: float, ramp: float = 0.0) -> None:
        """Tonic inputs (each > 0 and <= 10) of a controller (``hip_l`` ...) or a group
        (``hips``, ``knees``, ``arms``, ``pelvis``, ``all``), reached over ``ramp`` s."""
    def push(self, character: int, controller: str, theta: float, dtheta: float = 0.0) -> None:
        """An impulse on one controller's state: ``theta`` in units of its amplitude,
        ``dtheta`` in units of amplitude x angular frequency (each |.| <= 5, not both 0)."""
    def set_blend(self, character: int, weight: float, time_constant: float) -> None:
        """Moves toward ``weight`` (0: the model, 1: ``blend_with``), first order with
        ``time_constant`` s (> 0, <= 60); needs ``blend_with``."""
    def set_noise(self, character: int, noise: str | float) -> None:
        """Natural variation of stiffness and tonic: ``"off"``, ``"calibrated"`` (sized to
        the clip's cycle-to-cycle variability) or a relative size from 0 to 1."""
    def set_heading(self, character: int, degrees: float) -> None:
        """Turn toward the world heading ``degrees`` (-360 to 360; the direction of travel
        in the ground plane from +Z toward +X: x += d sin, z += d cos), at most 120 deg/s,
        the shorter way, without overshoot. Replaces a turn rate or path."""
    def set_turn_rate(self, character: int, degrees_per_second: float) -> None:
        """Turn at ``degrees_per_second`` (-120 to 120; positive from +Z toward +X).
        Replaces a heading or path."""
    def set_path(self, character: int, points: npt.ArrayLike, loop: bool = False) -> None:
        """Follow ground points ``points``, shape (n, 2): x, z in file units (at least 2
        distinct, at most 100,000; consecutive duplicates dropped), at the current speed,
        slowing where they bend tighter than the character can turn; ``loop`` joins the
        last to the first, an open path goes on along its last segment. Replaces a
        heading or turn rate."""
    def heading(self) -> FloatArray:
        """Every character's heading, deg in (-180, 180], shape (n_characters,): the world
        direction of travel (steered: the course, the mean over the gait's yaw wiggle)."""
    def yaw_rate(self) -> FloatArray:
        """Every character's yaw rate, deg/s, shape (n_characters,)."""
    def set_foot_lock(self, on: bool) -> None:
        """Planted feet on or off for every character (a model without legs plays
        without); turned off while playing, the root keeps the offset the lock gave it."""
    @property
    def foot_lock(self) -> bool:
        """Whether the feet are planted (False for a model without legs)."""
    def foot_contacts(self) -> npt.NDArray[np.bool_]:
        """Whether each character's left and right foot is in its contact window, shape
        (n_characters, 2), bool (all False without the lock)."""
    def phases(self) -> FloatArray:
        """Each character's phase of its cycle, shape (n_characters,), in [0, 1)."""
    def foot_windows(self) -> tuple[tuple[float, float], tuple[float, float]] | None:
        """The contact windows learned, left and right, each (touchdown phase, share of
        the cycle); None without the lock."""
    def rotations(self) -> FloatArray:
        """Every joint's local rotation, shape (n_characters, n_joints, 4), unit
        quaternions x y z w (the root's includes the heading)."""
    def root_positions(self) -> FloatArray:
        """Shape (n_characters, 3), file units (x, y up, z): the translation of the joint
        that carries the clip's travel (the root, or the hips below a static root) in its
        parent's frame."""
    def outputs(self) -> FloatArray:
        """Every channel's output, shape (n_characters, channels), model units: rad for
        the joints' rotation-vector components ``J.rx ry rz`` (relative to the joint's mean
        rotation), then root.height and root.sway (file units), root.forward_speed
        (units/s), root.heading_rate (rad/s)."""

def synth_take(
    model: Model,
    duration: float = 10.0,
    fps: float = 60.0,
    script: str | None = None,
    script_path: str = "script.toml",
    blend_with: Model | None = None,
    seed: int = 0,
    speed: float | None = None,
    steer: tuple[str, float] | tuple[str, npt.ArrayLike, bool] | None = None,
    foot_lock: bool = False,
) -> Motion:
    """A controlled take: one character played ``duration`` s at ``fps`` under the control
    script ``script`` (TOML text, docs/control-script.md; each event applied at the first
    frame at or after its time), ``speed`` applied at t = 0 before the script. A Motion
    on the model's skeleton with round(duration * fps) frames. ``steer`` steers from
    t = 0: ``("heading", deg)``, ``("turn_rate", deg/s)`` or ``("path", points (n, 2),
    loop)`` (as ``Player.set_heading``, ``set_turn_rate``, ``set_path``); the feet are
    planted if ``foot_lock``. Script errors
    raise FileFormatError 'SCRIPT_PATH:LINE: problem'."""

def take_outputs(
    model: Model,
    duration: float = 10.0,
    fps: float = 60.0,
    script: str | None = None,
    script_path: str = "script.toml",
    blend_with: Model | None = None,
    seed: int = 0,
    speed: float | None = None,
    steer: tuple[str, float] | tuple[str, npt.ArrayLike, bool] | None = None,
) -> FloatArray:
    """The outputs of every frame of the take :func:`synth_take` records with the same
    arguments: shape (round(duration * fps), channels), model units (as
    ``Player.outputs``)."""

def write_take(
    out: IO[str],
    model: Model,
    duration: float = 10.0,
    fps: float = 60.0,
    script: str | None = None,
    script_path: str = "script.toml",
    blend_with: Model | None = None,
    seed: int = 0,
    speed: float | None = None,
    steer: tuple[str, float] | tuple[str, npt.ArrayLike, bool] | None = None,
    foot_lock: bool = False,
) -> tuple[int, int]:
    """:func:`synth_take` written as BVH into the text file ``out`` while it plays (its
    ``write`` called with the header, then chunks of about a megabyte), so memory does not
    grow with the take; the text is ``synth_take(...).to_bvh()``, byte for byte. Returns
    (frames written, joints of the skeleton). Errors as :func:`synth_take`'s; an error of
    ``out.write`` is raised as it is."""

def read_path_csv(data: str | bytes, path: str = "path.csv") -> FloatArray:
    """The points of a path file (CSV, ``x,z`` per line in the clip's file units, an
    optional header line, blank lines skipped), shape (n, 2); errors raise
    FileFormatError 'PATH:LINE: problem' (not text, not two numbers, not finite, fewer
    than 2 distinct points, more than 100,000 points or 16 MiB)."""

def parse_script(text: str, model: Model, path: str = "script.toml") -> list[tuple[float, str, str, int]]:
    """The events of a control script for ``model`` (its names are the model's controllers
    and groups): (time s, action name, description, line) each, in time order; errors
    raise FileFormatError 'PATH:LINE: problem'."""
