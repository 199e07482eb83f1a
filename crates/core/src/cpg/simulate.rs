//! Offline simulation under a schedule of parameter changes, recording every state.

use super::network::{ControllerState, Network};
use super::params::{Control, NetworkParams};
use crate::error::{Error, Result};

/// A change of one runtime control at a given time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterChange {
    /// When the change applies, s: from the step whose start time is nearest to it
    /// (a change half-way between two step starts applies at the earlier one).
    pub time: f64,
    /// The controller, or `None` for every controller.
    pub controller: Option<usize>,
    /// Which control changes.
    pub control: Control,
    /// Its new value.
    pub value: f64,
}

/// Largest number of recorded values per variable (`samples * controllers`).
pub const MAX_TRACE_VALUES: usize = 20_000_000;

/// Every state of a simulation, sampled at each fixed step including t = 0.
///
/// Each variable is row-major with shape (n_samples, n_controllers).
#[derive(Debug, Clone, PartialEq)]
pub struct Trace {
    /// Number of controllers (columns).
    pub n_controllers: usize,
    /// Sample times, s, shape (n_samples,).
    pub time: Vec<f64>,
    /// Firing rates of neuron 1.
    pub x1: Vec<f64>,
    /// Firing rates of neuron 2.
    pub x2: Vec<f64>,
    /// Adaptations of neuron 1.
    pub a1: Vec<f64>,
    /// Adaptations of neuron 2.
    pub a2: Vec<f64>,
    /// Joint angles, rad.
    pub theta: Vec<f64>,
    /// Joint velocities, rad/s.
    pub dtheta: Vec<f64>,
    /// Oscillator outputs y = [x1]+ - [x2]+.
    pub y: Vec<f64>,
}

impl Trace {
    /// Number of samples (rows).
    pub fn n_samples(&self) -> usize {
        self.time.len()
    }

    /// Column `ctrl` of a variable, e.g. `trace.column(&trace.theta, 0)`.
    pub fn column(&self, values: &[f64], ctrl: usize) -> Vec<f64> {
        values.iter().skip(ctrl).step_by(self.n_controllers).copied().collect()
    }

    /// Appends the network's current state as one sample.
    fn record(&mut self, net: &Network) -> Result<()> {
        self.time.push(net.time());
        for i in 0..self.n_controllers {
            let s: ControllerState = net.state(i)?;
            self.x1.push(s.x1);
            self.x2.push(s.x2);
            self.a1.push(s.a1);
            self.a2.push(s.a2);
            self.theta.push(s.theta);
            self.dtheta.push(s.dtheta);
            self.y.push(s.y());
        }
        Ok(())
    }
}

/// Simulates `params` for `duration` seconds from `initial` (or the start state),
/// applying `schedule` on the way. Returns round(duration / dt) + 1 samples.
pub fn simulate(
    params: &NetworkParams,
    initial: Option<&[ControllerState]>,
    duration: f64,
    schedule: &[ParameterChange],
) -> Result<Trace> {
    let mut net = Network::new(params)?;
    let n = params.controllers.len();
    if !(duration.is_finite() && duration > 0.0) {
        return Err(Error::InvalidParameter {
            name: "duration".into(),
            value: duration,
            expected: "must be finite and > 0".into(),
        });
    }
    let steps = (duration / params.dt).round();
    if steps < 1.0 || (steps + 1.0) * n as f64 > MAX_TRACE_VALUES as f64 {
        return Err(Error::Invalid(format!(
            "duration {duration} s at dt {} s gives {steps} steps of {n} controllers; the limit is {MAX_TRACE_VALUES} recorded values",
            params.dt
        )));
    }
    let steps = steps as usize;
    if let Some(init) = initial {
        net.set_states(init)?;
    }
    let mut changes = schedule.to_vec();
    for c in &changes {
        if !(c.time.is_finite() && c.time >= 0.0 && c.time <= duration) {
            return Err(Error::InvalidParameter {
                name: format!("time of the {} change", c.control.name()),
                value: c.time,
                expected: format!("must be within 0..={duration} s"),
            });
        }
        if let Some(i) = c.controller {
            if i >= n {
                return Err(Error::Invalid(format!("schedule names controller {i}, the network has {n}")));
            }
        }
    }
    changes.sort_by(|a, b| a.time.total_cmp(&b.time));
    let mut trace = Trace {
        n_controllers: n,
        time: Vec::with_capacity(steps + 1),
        x1: Vec::with_capacity((steps + 1) * n),
        x2: Vec::with_capacity((steps + 1) * n),
        a1: Vec::with_capacity((steps + 1) * n),
        a2: Vec::with_capacity((steps + 1) * n),
        theta: Vec::with_capacity((steps + 1) * n),
        dtheta: Vec::with_capacity((steps + 1) * n),
        y: Vec::with_capacity((steps + 1) * n),
    };
    trace.record(&net)?;
    let mut next = 0;
    for step in 0..steps {
        // A change at time t applies to the step starting at the first multiple of dt >= t.
        let start = step as f64 * params.dt;
        while next < changes.len() && changes[next].time <= start + 0.5 * params.dt {
            let c = changes[next];
            match c.controller {
                Some(i) => net.set_control(i, c.control, c.value)?,
                None => (0..n).try_for_each(|i| net.set_control(i, c.control, c.value))?,
            }
            next += 1;
        }
        net.step(1);
        trace.record(&net)?;
    }
    Ok(trace)
}
