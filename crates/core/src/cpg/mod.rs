//! The pattern generator: Matsuoka oscillators driving PD controllers with angle
//! feedback, coupled over any graph, integrated by fixed-step RK4.

pub mod analysis;
pub mod calibrate;
pub mod clock;
pub mod dynamics;
pub mod humanoid;
pub mod lane;
pub mod layout;
pub mod network;
pub mod params;
pub mod simulate;

pub use analysis::{measure, phase_lag, Oscillation};
pub use calibrate::{calibrate, Calibration};
pub use clock::Accumulator;
pub use humanoid::{DEFAULT_DT, DEFAULT_OSCILLATOR, DEFAULT_STIFFNESS, HUMANOID_CONTROLLERS};
pub use network::{ControllerState, Network, NetworkBatch};
pub use params::{Control, Controller, Coupling, NetworkParams, Oscillator};
pub use simulate::{simulate, ParameterChange, Trace};
