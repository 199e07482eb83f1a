//! Default parameters: the oscillator constants every controller starts from, and the
//! paper's seven-controller humanoid network (its section 3.3).
//!
//! How the defaults were chosen (measured with the numpy reference,
//! `tests/reference_cpg.py`; the figures are in `docs/engine.md`, the sweeps behind them
//! in `docs/decisions.md`):
//! - `tau_x = 0.2 s, tau_a = 2.0 s` put the oscillator's free frequency near 0.25 Hz,
//!   below the slowest motion we fit (a slow walk at half speed, about 0.45 Hz), so the
//!   PD resonance sets the frequency; the usual tau_a/tau_x of 2 to 2.5 puts it near
//!   0.5 Hz, where slow motions would no longer entrain.
//! - `h_f = 5` and `b/k = 0.03 s` lock one controller within 3% of sqrt(k)/2pi from
//!   0.5 to 3 Hz. The usual h_f of 1 to 2.5 loses the coupled humanoid's clean limit
//!   cycle above 2x speed; more damping bends the sqrt(k) law and passes more of the
//!   neurons' harmonics to the angle, less makes every transient slower (amplitude time
//!   constant 2/b). The fit moves a clip faster than 1 Hz to less b/k
//!   (`fit::cycle::at_clip_frequency`), so runs keep oscillating at 2x.
//! - Couplings act through the neurons (the paper's), through the angle and through
//!   dampers between the PDs (see [`super::params::Coupling`]): the feedback dominates
//!   the neurons, so the neuron path alone locks the gait's phases slowly. The angle
//!   weights are the best of a sweep; the dampers bring a push of half the amplitude on
//!   a hip within 5% of the cycle in the third cycle, and larger follower dampers would
//!   blunt a follower's own tonic control. In the gait every fed-back signal is the
//!   controller's own angle and every damper term is zero, so the limit cycle is that of
//!   the neuron path alone.
//! - Neuron couplings are inhibitory and mirror-consistent: every controller's input is
//!   that of a hip, so the anti-phase gait (left side mirrored on the right) is an exact
//!   solution with one common frequency. A hip drives its knee with the full hip-hip
//!   weight, a shoulder takes 3/4 of it from its hip and 1/4 from the other shoulder. The
//!   pelvis takes the left hip's at the full weight, i.e. the right hip's input: it
//!   moves as the left hip's mirror, so its dampers vanish in the gait too.

use super::params::{Controller, Coupling, NetworkParams, Oscillator};

/// Names of the humanoid controllers, in state order.
pub const HUMANOID_CONTROLLERS: [&str; 7] =
    ["hip_l", "hip_r", "knee_l", "knee_r", "pelvis", "shoulder_l", "shoulder_r"];

/// Default oscillator constants.
pub const DEFAULT_OSCILLATOR: Oscillator =
    Oscillator { tau_x: 0.2, tau_a: 2.0, beta: 2.5, mutual_inhibition: 2.0, feedback_gain: 5.0 };

/// Default ratio of PD damping to stiffness, s.
pub const DEFAULT_DAMPING_RATIO: f64 = 0.03;

/// Default stiffness: the PD resonance at 1 Hz, a walking stride.
pub const DEFAULT_STIFFNESS: f64 = 4.0 * std::f64::consts::PI * std::f64::consts::PI;

/// Default fixed step, s: the largest of 1/n s (n = 120, 240, 360, ..., 960) whose angle
/// error against a 1e-5 s reference stays under 1e-4 rad over 30 s of the figure-2(a)
/// scenario and of a 2.5 Hz run (`tests/step_size.rs` checks both, and that every
/// larger candidate fails): 8.5e-5 rad (the step before the dampers: docs/decisions.md).
/// It divides every common frame time (1/30, 1/60, 1/120 s).
pub const DEFAULT_DT: f64 = 1.0 / 480.0;

/// Magnitude of the start imbalance of the neurons (see `Controller::start_bias`).
const START_BIAS: f64 = 0.1;

/// Hip-to-hip inhibition; the other weights are fractions of it.
pub const HIP_COUPLING: f64 = 6.0;

/// Angle coupling between the hips.
pub const HIP_ANGLE_COUPLING: f64 = 1.25;

/// Angle coupling from a hip to the controllers that follow it (knee, shoulder; the
/// pelvis takes half from each hip).
pub const FOLLOWER_ANGLE_COUPLING: f64 = 2.0;

/// Damper between the hips.
pub const HIP_DAMPER: f64 = 2.0;

/// Damper from a hip to the controllers that follow it (as the angle coupling: the
/// pelvis takes half from each hip).
pub const FOLLOWER_DAMPER: f64 = 1.0;

impl Controller {
    /// A controller with the default oscillator at `stiffness`, damping at the default
    /// ratio and tonic 1/1.
    pub fn with_defaults(name: &str, stiffness: f64) -> Controller {
        Controller {
            name: name.to_string(),
            oscillator: DEFAULT_OSCILLATOR,
            stiffness,
            damping: DEFAULT_DAMPING_RATIO * stiffness,
            tonic: [1.0, 1.0],
            start_bias: START_BIAS,
        }
    }
}

impl NetworkParams {
    /// A single default controller named `name`.
    pub fn single(name: &str, stiffness: f64) -> NetworkParams {
        NetworkParams {
            controllers: vec![Controller::with_defaults(name, stiffness)],
            couplings: vec![],
            dt: DEFAULT_DT,
        }
    }

    /// The paper's humanoid: hips, knees, pelvis and shoulders, every controller at
    /// `stiffness`, coupled as the paper's humanoid graph (docs/engine.md, "The
    /// equations").
    pub fn humanoid(stiffness: f64) -> NetworkParams {
        // Start imbalance: the left leg and the right arm one way, their mirrors the other,
        // so the network starts in the anti-phase gait it locks to.
        let sides = [1.0, -1.0, -1.0, 1.0, -1.0, -1.0, 1.0];
        let controllers = HUMANOID_CONTROLLERS
            .iter()
            .zip(sides)
            .map(|(name, side)| Controller {
                start_bias: side * START_BIAS,
                ..Controller::with_defaults(name, stiffness)
            })
            .collect();
        let idx = |name: &str| HUMANOID_CONTROLLERS.iter().position(|n| *n == name).expect("humanoid name");
        let (w, g, f) = (HIP_COUPLING, HIP_ANGLE_COUPLING, FOLLOWER_ANGLE_COUPLING);
        let (dh, df) = (HIP_DAMPER, FOLLOWER_DAMPER);
        // (from, to, neuron weight, angle weight, damper weight)
        let edges = [
            ("hip_l", "hip_r", w, g, dh),
            ("hip_r", "hip_l", w, g, dh),
            ("hip_l", "knee_l", w, f, df),
            ("hip_r", "knee_r", w, f, df),
            ("hip_l", "shoulder_l", 0.75 * w, f, df),
            ("shoulder_r", "shoulder_l", 0.25 * w, 0.0, 0.0),
            ("hip_r", "shoulder_r", 0.75 * w, f, df),
            ("shoulder_l", "shoulder_r", 0.25 * w, 0.0, 0.0),
            ("hip_l", "pelvis", w, 0.5 * f, 0.5 * df),
            ("hip_r", "pelvis", 0.0, -0.5 * f, -0.5 * df),
        ];
        let couplings = edges
            .iter()
            .map(|&(f, t, weight, angle_weight, damping_weight)| Coupling {
                from: idx(f),
                to: idx(t),
                weight,
                angle_weight,
                damping_weight,
            })
            .collect();
        NetworkParams { controllers, couplings, dt: DEFAULT_DT }
    }
}
