//! Default parameters: the oscillator constants every controller starts from, and the
//! paper's seven-controller humanoid network (its section 3.3).
//!
//! How the defaults were chosen (measured with the numpy reference, see
//! `tests/reference_cpg.py` and `docs/engine.md`):
//! - `tau_x = 0.2 s, tau_a = 2.0 s` put the oscillator's free frequency near 0.25 Hz,
//!   below the slowest motion we fit (a slow walk at half speed, about 0.45 Hz), so the
//!   PD resonance sets the frequency. DESIGN's "typical" tau_a/tau_x of 2 to 2.5 puts
//!   the free frequency near 0.5 Hz, where slow motions would no longer entrain.
//! - `h_f = 5` and `b/k = 0.03 s` lock one controller within 3% of sqrt(k)/2pi from
//!   0.5 to 3 Hz. DESIGN's typical h_f of 1 to 2.5 pins the frequency less tightly and,
//!   in the coupled humanoid, loses the clean limit cycle above 2x speed. More damping
//!   bends the sqrt(k) law (b/k is fixed, so the damping ratio grows as sqrt(k); at
//!   0.045 s quadrupling k gives x1.94) and passes more of the neurons' harmonics to the
//!   angle (the fit gets worse); less makes every transient slower (amplitude time
//!   constant 2/b). The fit moves a clip faster than 1 Hz to less b/k
//!   (`fit::calibrate::at_clip_frequency`), so runs keep oscillating at 2x.
//! - Couplings act through the neurons (the paper's, DESIGN section 2), through the
//!   angle and through dampers between the PDs (see [`super::params::Coupling`]). The
//!   neuron path alone locks the gait's phases slowly (Floquet multipliers 0.92 to 0.97
//!   per cycle: the feedback dominates the neurons, docs/engine.md); with the angle path
//!   the slowest is 0.72, a limb following its partner at about the PD's own envelope
//!   decay (0.62 per cycle at 0.83 Hz). Hip to hip takes g = 1.25 (at 1 the pair's
//!   in-phase deviation is invisible to both oscillators, just above it their loop damps
//!   it; at 3 it grows), a hip to its knee and shoulder g = 2, the pelvis 1 from each hip
//!   with the gait's signs. The dampers (hip to hip e = 2, a hip to its followers 1, the
//!   pelvis 0.5 from each) bring every multiplier but the phase and the whole gait's
//!   amplitude (0.58) to 0.45: a push of half the amplitude on a hip is within 5% of the
//!   cycle in the third cycle. Larger follower dampers tie a follower's amplitude to its
//!   hip's and blunt its tonic control. In the gait every fed-back signal is the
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
/// larger candidate fails): 8.5e-5 rad (1/600 s before the dampers, when 1/480 s gave
/// 1.2e-4). It divides every common frame time (1/30, 1/60, 1/120 s).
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
    /// `stiffness`, coupled as DESIGN section 2 lists.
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
