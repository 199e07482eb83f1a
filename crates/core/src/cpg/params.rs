//! Parameters of a network: oscillators, PD controllers, couplings, and the step.
//!
//! Everything here is plain data with validation; the dynamics live in
//! [`super::dynamics`]. Times are in seconds, stiffness in 1/s^2, damping in 1/s,
//! angles in radians (the controller angle is dimensionless in the paper; we call it
//! radians because the conversion maps it onto joint angles).

use crate::error::{bounded, bounded_positive, positive, Error, Result};

/// Constants of one Matsuoka oscillator (two mutually inhibiting neurons).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    /// Time constant of the firing rates x_j, s.
    pub tau_x: f64,
    /// Time constant of the adaptation a_j, s.
    pub tau_a: f64,
    /// Weight of self-inhibition through adaptation (beta).
    pub beta: f64,
    /// Weight of the mutual inhibition between the two neurons (w_i).
    pub mutual_inhibition: f64,
    /// Gain of the angle feedback into the neurons (h_f).
    pub feedback_gain: f64,
}

/// One controller: an oscillator driving a unit-inertia PD joint whose angle is fed back.
#[derive(Debug, Clone, PartialEq)]
pub struct Controller {
    /// Name, e.g. `hip_l`.
    pub name: String,
    /// Oscillator constants.
    pub oscillator: Oscillator,
    /// PD stiffness k, 1/s^2.
    pub stiffness: f64,
    /// PD damping b, 1/s.
    pub damping: f64,
    /// Tonic inputs (c_1, c_2) of the two neurons.
    pub tonic: [f64; 2],
    /// Imbalance of the two neurons in the start state, as a fraction of the rest
    /// firing rate, in [-1, 1]. Opposite signs start two controllers in anti-phase;
    /// see [`NetworkParams::start_state`].
    pub start_bias: f64,
}

/// A directed coupling from one controller to another, through two paths:
/// - neurons: neuron j of `to` is inhibited by `weight * [x_j of from]+` (the paper's
///   coupling; a negative weight excites);
/// - angle (beyond the paper, docs/engine.md): the angle that `to` feeds back into its
///   neurons becomes `(theta_to - sum g theta_from) / (1 + sum |g|)` over its incoming
///   `angle_weight`s g. A positive g reads the source as a mirror image (anti-phase), a
///   negative one as a copy (in phase). In the locked relation the fed-back signal is the
///   target's own angle, so the limit cycle keeps its shape; off it, the partner's angle
///   pulls the target's neurons back in step, which the neuron path does only weakly;
/// - damper (beyond the paper, docs/engine.md): the velocity the target's PD damps
///   becomes `dtheta_to + sum (|e| dtheta_to + e dtheta_from)` over its incoming
///   `damping_weight`s e, with the same signs as g. In the locked relation each term is
///   zero, so the limit cycle is untouched; off it, the damper removes a limb's
///   deviation from its partner's mirror (or copy) within a cycle, where the PD's own
///   damping takes several.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coupling {
    /// Index of the source controller.
    pub from: usize,
    /// Index of the target controller.
    pub to: usize,
    /// Inhibitory weight w_ik (negative is excitatory).
    pub weight: f64,
    /// Angle-coupling weight g (positive: anti-phase partner; 0: no angle path).
    pub angle_weight: f64,
    /// Damper weight e (positive: anti-phase partner; 0: no damper).
    pub damping_weight: f64,
}

/// A whole network: controllers, coupling graph and the fixed integration step.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkParams {
    /// The controllers, in state order.
    pub controllers: Vec<Controller>,
    /// The coupling graph.
    pub couplings: Vec<Coupling>,
    /// Fixed internal step of the RK4 integrator, s.
    pub dt: f64,
}

/// The parameters that may change while a network runs (per controller and character).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Control {
    /// PD stiffness k.
    Stiffness,
    /// PD damping b.
    Damping,
    /// Tonic input c_1 of neuron 1.
    Tonic1,
    /// Tonic input c_2 of neuron 2.
    Tonic2,
}

impl Control {
    /// All controls, in storage order.
    pub const ALL: [Control; 4] = [Control::Stiffness, Control::Damping, Control::Tonic1, Control::Tonic2];

    /// The name used in schedules, files and error messages.
    pub fn name(self) -> &'static str {
        match self {
            Control::Stiffness => "stiffness",
            Control::Damping => "damping",
            Control::Tonic1 => "tonic1",
            Control::Tonic2 => "tonic2",
        }
    }

    /// Parses a control name (`stiffness`, `damping`, `tonic1`/`c1`, `tonic2`/`c2`).
    pub fn parse(name: &str) -> Result<Control> {
        match name.trim().to_ascii_lowercase().as_str() {
            "stiffness" | "k" => Ok(Control::Stiffness),
            "damping" | "b" => Ok(Control::Damping),
            "tonic1" | "c1" => Ok(Control::Tonic1),
            "tonic2" | "c2" => Ok(Control::Tonic2),
            other => Err(Error::Invalid(format!(
                "unknown parameter '{other}' (expected stiffness, damping, tonic1 or tonic2)"
            ))),
        }
    }
}

/// Largest `dt * sqrt(stiffness)` accepted. RK4 is stable up to about 2.8 on the
/// imaginary axis; we refuse far earlier, where the angle error would be visible.
pub const MAX_DT_TIMES_OMEGA: f64 = 0.5;

impl Oscillator {
    /// Checks the constants and Matsuoka's oscillation condition
    /// `1 + tau_x/tau_a < w < 1 + beta`.
    pub fn validate(&self, who: &str) -> Result<()> {
        bounded_positive(|| format!("tau_x of controller {who}"), self.tau_x)?;
        bounded_positive(|| format!("tau_a of controller {who}"), self.tau_a)?;
        bounded_positive(|| format!("beta of controller {who}"), self.beta)?;
        bounded(|| format!("feedback_gain of controller {who}"), self.feedback_gain)?;
        if self.feedback_gain < 0.0 {
            return Err(Error::InvalidParameter {
                name: format!("feedback_gain of controller {who}"),
                value: self.feedback_gain,
                expected: "must be >= 0".into(),
            });
        }
        let w = self.mutual_inhibition;
        let (lo, hi) = (1.0 + self.tau_x / self.tau_a, 1.0 + self.beta);
        if !(w.is_finite() && w > lo && w < hi) {
            return Err(Error::InvalidParameter {
                name: format!("mutual_inhibition of controller {who}"),
                value: w,
                expected: format!("the oscillation condition needs 1 + tau_x/tau_a = {lo} < w < 1 + beta = {hi}"),
            });
        }
        Ok(())
    }
}

/// Largest dt x (damping x its dampers' spread): the damping rate of the fastest
/// deviation the dampers remove. RK4 is stable on the negative real axis up to 2.78;
/// accuracy of such a deviation matters less, as it is gone within a few steps.
pub const MAX_DT_TIMES_DAMPED_RATE: f64 = 2.0;

/// The largest damping (1/s) a controller with [`NetworkParams::damping_spread`]
/// `damping_spread` may integrate with at step `dt`.
pub fn max_damping(dt: f64, damping_spread: f64) -> f64 {
    (MAX_DT_TIMES_OMEGA / dt).min(MAX_DT_TIMES_DAMPED_RATE / (dt * damping_spread))
}

/// The largest value of `control` a controller with [`NetworkParams::damping_spread`]
/// `damping_spread` may run with at step `dt` (besides [`crate::error::MAX_MAGNITUDE`]): stiffness
/// keeps dt x sqrt(k) within [`MAX_DT_TIMES_OMEGA`], damping within [`max_damping`].
pub fn control_limit(control: Control, dt: f64, damping_spread: f64) -> f64 {
    match control {
        Control::Stiffness => (MAX_DT_TIMES_OMEGA / dt).powi(2),
        Control::Damping => max_damping(dt, damping_spread),
        Control::Tonic1 | Control::Tonic2 => f64::INFINITY,
    }
}

/// Checks a runtime control's value. `damping_spread` is the controller's
/// [`NetworkParams::damping_spread`]. Accepts exactly the values in
/// (0, min([`control_limit`], [`crate::error::MAX_MAGNITUDE`])].
pub(crate) fn validate_control(who: &str, control: Control, value: f64, dt: f64, damping_spread: f64) -> Result<()> {
    let name = || format!("{} of controller {who}", control.name());
    bounded_positive(name, value)?;
    let limit = control_limit(control, dt, damping_spread);
    if value > limit {
        let why = match control {
            Control::Stiffness => format!(" (dt * sqrt(stiffness) <= {MAX_DT_TIMES_OMEGA})"),
            _ => String::new(),
        };
        return Err(Error::InvalidParameter {
            name: name(),
            value,
            expected: format!("with dt = {dt} s it must be at most {limit}{why}"),
        });
    }
    Ok(())
}

impl Controller {
    /// The value of a runtime control.
    pub fn control(&self, control: Control) -> f64 {
        match control {
            Control::Stiffness => self.stiffness,
            Control::Damping => self.damping,
            Control::Tonic1 => self.tonic[0],
            Control::Tonic2 => self.tonic[1],
        }
    }

    /// Sets a runtime control (unchecked; [`NetworkParams::validate`] checks).
    pub fn set_control(&mut self, control: Control, value: f64) {
        match control {
            Control::Stiffness => self.stiffness = value,
            Control::Damping => self.damping = value,
            Control::Tonic1 => self.tonic[0] = value,
            Control::Tonic2 => self.tonic[1] = value,
        }
    }
}

/// Largest number of controllers in one network.
pub const MAX_CONTROLLERS: usize = 4096;

impl NetworkParams {
    /// The couplings into controller `i`, in the order given (the order every sum over
    /// them keeps).
    pub fn incoming(&self, i: usize) -> impl Iterator<Item = &Coupling> {
        self.couplings.iter().filter(move |c| c.to == i)
    }

    /// The factor by which controller `i`'s dampers can multiply the damping its PD
    /// feels, 1 + 2 sum_k |e_ik| (a bound on the damping matrix's row by Gershgorin):
    /// the RK4 step's stability limit on the damping divides by it ([`max_damping`]).
    pub fn damping_spread(&self, i: usize) -> f64 {
        1.0 + 2.0 * self.incoming(i).map(|c| c.damping_weight.abs()).sum::<f64>()
    }

    /// Checks every parameter; the error names the first offending one.
    pub fn validate(&self) -> Result<()> {
        positive(|| "dt".into(), self.dt)?;
        if self.dt > 0.1 {
            return Err(Error::InvalidParameter {
                name: "dt".into(),
                value: self.dt,
                expected: "must be at most 0.1 s".into(),
            });
        }
        let n = self.controllers.len();
        if n == 0 || n > MAX_CONTROLLERS {
            return Err(Error::Invalid(format!("a network needs 1 to {MAX_CONTROLLERS} controllers, got {n}")));
        }
        // Couplings first: a controller's damping check reads their damping weights.
        for (e, cp) in self.couplings.iter().enumerate() {
            if cp.from >= n || cp.to >= n {
                return Err(Error::Invalid(format!(
                    "coupling {e} joins controllers {} -> {}, but the network has {n}",
                    cp.from, cp.to
                )));
            }
            if cp.from == cp.to {
                return Err(Error::Invalid(format!(
                    "coupling {e} joins controller {} to itself (self-inhibition is mutual_inhibition)",
                    self.controllers[cp.from].name
                )));
            }
            let (from, to) = (&self.controllers[cp.from].name, &self.controllers[cp.to].name);
            for (what, value) in
                [("weight", cp.weight), ("angle_weight", cp.angle_weight), ("damping_weight", cp.damping_weight)]
            {
                bounded(|| format!("{what} of coupling {from} -> {to}"), value)?;
            }
        }
        for (i, c) in self.controllers.iter().enumerate() {
            if c.name.is_empty() {
                return Err(Error::Invalid(format!("controller {i} has an empty name")));
            }
            if self.controllers[..i].iter().any(|o| o.name == c.name) {
                return Err(Error::Invalid(format!("controller name '{}' is used twice", c.name)));
            }
            c.oscillator.validate(&c.name)?;
            if c.dt_limited_tau() < self.dt * 4.0 {
                return Err(Error::InvalidParameter {
                    name: "dt".into(),
                    value: self.dt,
                    expected: format!(
                        "must be at most tau_x/4 = {} s for controller {}",
                        c.dt_limited_tau() / 4.0,
                        c.name
                    ),
                });
            }
            for control in Control::ALL {
                validate_control(&c.name, control, c.control(control), self.dt, self.damping_spread(i))?;
            }
            if !(c.start_bias.is_finite() && c.start_bias.abs() <= 1.0) {
                return Err(Error::InvalidParameter {
                    name: format!("start_bias of controller {}", c.name),
                    value: c.start_bias,
                    expected: "must be within -1..=1".into(),
                });
            }
        }
        Ok(())
    }

    /// Index of the controller called `name`.
    pub fn index_of(&self, name: &str) -> Result<usize> {
        self.controllers.iter().position(|c| c.name == name).ok_or_else(|| {
            let known: Vec<&str> = self.controllers.iter().map(|c| c.name.as_str()).collect();
            Error::Invalid(format!("unknown controller '{name}' (known: {})", known.join(", ")))
        })
    }

    /// Names of the controllers, in state order.
    pub fn names(&self) -> Vec<&str> {
        self.controllers.iter().map(|c| c.name.as_str()).collect()
    }
}

impl Controller {
    fn dt_limited_tau(&self) -> f64 {
        self.oscillator.tau_x.min(self.oscillator.tau_a)
    }
}
