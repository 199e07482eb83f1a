//! cpgmotion-core: the single source of truth for cpgmotion's motion.
//!
//! Pure Rust with no operating-system dependency (it builds for
//! `wasm32-unknown-unknown`); the Python and browser fronts are thin bindings over it.
//! See the repository's ARCHITECTURE.md for the map of the modules and the determinism
//! rules.
//!
//! # The public API
//!
//! The fronts (the Python and wasm bindings) use only what this root re-exports: reading
//! and writing clips, the engine, the fit, the model and its file, the player and its
//! controls, and the helpers both bindings share (errors about a named file, controls
//! given as text). The modules stay public for the crate's own tests and benchmarks,
//! which may reach deeper, but their paths are not a promise to the fronts.
//!
//! The modules depend one way, each on those before it:
//!
//! ```text
//! error, math, random -> mocap -> signals -> cpg -> conversion -> model -> {fit, player} -> front
//! ```
//!
//! (`fit` and `player` do not use each other; `crates/core/tests/module_chain.rs`
//! checks the chain and that the bindings stay on this root.)

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod conversion;
pub mod cpg;
pub mod error;
pub mod fit;
pub mod front;
pub mod math;
pub mod mocap;
pub mod model;
pub mod player;
pub mod random;
pub mod signals;

pub use error::{Error, ErrorKind, Result};

// Clips: the motion type, its readers and writer, the skeleton's roles.
pub use mocap::asf_amc::read as read_asf_amc;
pub use mocap::bvh::{read as read_bvh, read_from as read_bvh_from, write as write_bvh, Writer as BvhWriter};
pub use mocap::gltf::{metres_per_unit, write as write_gltf, Format as GltfFormat};
pub use mocap::kinematics::{all_world_positions, local_transform, world_positions};
pub use mocap::limits::MAX_FILE_BYTES;
pub use mocap::roles::{assign_roles, Role, RoleMap};
pub use mocap::synthetic_walk::{synthetic_walk, WalkOptions};
pub use mocap::units::{guess_length_unit, parse_length_unit, LengthUnit, KNOWN_UNITS};
pub use mocap::{Limits, Motion, Skeleton};

// A clip's signals and cycles.
pub use signals::cycles::{analyse as analyse_cycles, CycleOptions, Cycles};
pub use signals::inspect::{analyse_motion, Analysis};
pub use signals::root::travel_joint;

// The engine.
pub use cpg::humanoid::DEFAULT_DAMPING_RATIO;
pub use cpg::{
    measure, phase_lag, simulate, Control, Controller, ControllerState, Coupling, Network, NetworkBatch, NetworkParams,
    Oscillation, ParameterChange, Trace, DEFAULT_DT, DEFAULT_STIFFNESS, HUMANOID_CONTROLLERS,
};

// The conversion.
pub use conversion::{Conversion, MAX_HARMONICS};

// The model and its file.
pub use model::schema::report_json;
pub use model::{ChannelReport, FitReport, Model, Unit};

// Fitting.
pub use fit::fourier::rms_error as fourier_rms_error;
pub use fit::projection::{ChannelFit, Projection};
pub use fit::{fit, FitOptions, Harmonics, Observer, Problem, Silent};

// Playing, its controls and takes.
pub use player::controls::{check_controller, parse_target, Action, Event, Group, Noise, Target, TargetKind};
pub use player::noise::calibrate_noise;
pub use player::script::Script;
pub use player::steering::{parse_path_csv, MAX_PATH_FILE_BYTES};
pub use player::take::{check_work, play_frames, play_take, record_take, TakeRecorder};
pub use player::{Player, MAX_CHARACTERS};

// What both bindings parse and show alike.
pub use front::controls::{noise_scale, noise_type_error, parse_noise};
pub use front::file_error;
pub use front::pose::world_positions as pose_world_positions;
pub use front::summary::Summary;
pub use front::view::{ModelView, FLEXION_ROLES};
