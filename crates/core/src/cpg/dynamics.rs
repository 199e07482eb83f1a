//! The equations of the network (docs/engine.md), written once over records of
//! [`V`] lanes, and their fixed-step RK4 integration. A [`Layout`] says what the lanes
//! of a record hold and where a coupling's sources are.
//!
//! Per controller i, neuron j in {1, 2}, with [u]+ = max(u, 0):
//!
//! ```text
//! tau_x x1' = c1 - x1 - w [x2]+ - beta a1 - sum_k w_ik [x_k1]+ - h_f [f]+
//! tau_x x2' = c2 - x2 - w [x1]+ - beta a2 - sum_k w_ik [x_k2]+ - h_f [-f]+
//! f = (theta - sum_k g_ik theta_k) / (1 + sum_k |g_ik|)
//! tau_a a_j' = [x_j]+ - a_j
//! y = [x1]+ - [x2]+
//! v = theta' + sum_k (|e_ik| theta' + e_ik theta_k')
//! theta'' = k (y - theta) - b v
//! ```

use super::lane::{Arith, Pair, Two, V};
use super::params::NetworkParams;

/// Number of state variables per controller (x1, x2, a1, a2, theta, dtheta).
pub const N_VARS: usize = 6;

/// Oscillator constants, with the divisions done once: of one controller (`f64`), or
/// of one controller per lane (`V`).
#[derive(Debug, Clone, Copy)]
pub struct Constants<T> {
    /// 1 / tau_x, 1/s.
    pub inv_tau_x: T,
    /// 1 / tau_a, 1/s.
    pub inv_tau_a: T,
    /// Adaptation gain beta.
    pub beta: T,
    /// Mutual inhibition w.
    pub mutual: T,
    /// h_f / (1 + sum_k |g_ik|): the feedback gain with the angle coupling's normalisation.
    pub feedback: T,
    /// 1 + sum_k |e_ik|: the share of the controller's own velocity in the damped one.
    pub damper: T,
}

impl Constants<f64> {
    /// The constants of controller `i` of validated parameters.
    pub fn of(params: &NetworkParams, i: usize) -> Self {
        let o = &params.controllers[i].oscillator;
        let angle_weights: f64 = params.incoming(i).map(|c| c.angle_weight.abs()).sum();
        let damping_weights: f64 = params.incoming(i).map(|c| c.damping_weight.abs()).sum();
        Constants {
            inv_tau_x: 1.0 / o.tau_x,
            inv_tau_a: 1.0 / o.tau_a,
            beta: o.beta,
            mutual: o.mutual_inhibition,
            feedback: o.feedback_gain / (1.0 + angle_weights),
            damper: 1.0 + damping_weights,
        }
    }

    /// The same constants in every lane.
    #[inline(always)]
    pub fn splat(&self) -> Constants<V> {
        Constants {
            inv_tau_x: V::splat(self.inv_tau_x),
            inv_tau_a: V::splat(self.inv_tau_a),
            beta: V::splat(self.beta),
            mutual: V::splat(self.mutual),
            feedback: V::splat(self.feedback),
            damper: V::splat(self.damper),
        }
    }
}

/// The state of one record: firing rates (x1, x2), adaptations (a1, a2) and the
/// joint (theta, dtheta), each a vector of eight lanes (characters or controllers, as
/// the layout says).
#[derive(Debug, Clone, Copy)]
pub struct Vars {
    /// (x1, x2).
    pub x: Pair,
    /// (a1, a2).
    pub a: Pair,
    /// (theta, dtheta).
    pub joint: Pair,
}

impl Vars {
    /// All zero.
    pub fn zero() -> Self {
        Vars { x: Two::splat(V::ZERO), a: Two::splat(V::ZERO), joint: Two::splat(V::ZERO) }
    }

    /// The six variables in the order x1, x2, a1, a2, theta, dtheta.
    pub fn unpack(&self) -> [V; N_VARS] {
        let (Two([x1, x2]), Two([a1, a2]), Two([th, dth])) = (self.x, self.a, self.joint);
        [x1, x2, a1, a2, th, dth]
    }

    /// The inverse of [`Vars::unpack`].
    pub fn pack([x1, x2, a1, a2, th, dth]: [V; N_VARS]) -> Self {
        Vars { x: Two([x1, x2]), a: Two([a1, a2]), joint: Two([th, dth]) }
    }

    #[inline(always)]
    fn axpy(&self, h: Pair, d: &Self) -> Self {
        Vars { x: self.x + h * d.x, a: self.a + h * d.a, joint: self.joint + h * d.joint }
    }

    #[inline(always)]
    fn accumulate(&mut self, h: Pair, d: &Self) {
        self.x += h * d.x;
        self.a += h * d.a;
        self.joint += h * d.joint;
    }
}

/// The runtime controls of one record: PD (stiffness, damping) and tonic (c1, c2).
#[derive(Debug, Clone, Copy)]
pub struct Controls {
    /// (stiffness k, damping b).
    pub pd: Pair,
    /// (c1, c2).
    pub tonic: Pair,
}

impl Controls {
    /// All zero.
    pub fn zero() -> Self {
        Controls { pd: Two::splat(V::ZERO), tonic: Two::splat(V::ZERO) }
    }
}

/// What a record's couplings read from the others, each summed in the order of the
/// incoming edges.
#[derive(Debug, Clone, Copy)]
pub struct Inputs {
    /// sum_k w_ik ([x_k1]+, [x_k2]+).
    pub inhibition: Pair,
    /// (sum_k g_ik theta_k, sum_k e_ik dtheta_k).
    pub partners: Pair,
}

impl Inputs {
    /// Nothing read yet.
    #[inline(always)]
    pub fn zero() -> Self {
        Inputs { inhibition: Two::splat(V::ZERO), partners: Two::splat(V::ZERO) }
    }

    /// Adds one edge: its weights (w, w), (g, e) times the source's rates and joint.
    #[inline(always)]
    pub fn add(&mut self, weight: Pair, angle_and_damping: Pair, rates: Pair, joint: Pair) {
        self.inhibition += weight * rates;
        self.partners += angle_and_damping * joint;
    }
}

/// The time derivative of one record, given what its couplings read from the others.
/// `rates` = ([x1]+, [x2]+) of the record.
#[inline(always)]
pub fn slope(s: &Vars, ctl: &Controls, c: &Constants<V>, rates: Pair, inputs: &Inputs) -> Vars {
    let Two([theta, dtheta]) = s.joint;
    let Two([partners, partner_velocities]) = inputs.partners;
    let inh = inputs.inhibition;
    // The fed-back angle. With every g zero, partners is +0 (+0 plus any signed zero
    // is +0) and theta - 0 is theta: models without angle coupling keep their bits.
    let fed = theta - partners;
    let Two([p1, p2]) = rates;
    let Two([k, b]) = ctl.pd;
    // Neuron 1 is inhibited by a positive angle, neuron 2 by a negative one.
    let feedback = Two::splat(c.feedback) * Two([fed, V::ZERO - fed]).pos();
    let drive = ctl.tonic - s.x - Two::splat(c.mutual) * rates.swap() - Two::splat(c.beta) * s.a - inh - feedback;
    Vars {
        x: drive * Two::splat(c.inv_tau_x),
        a: (rates - s.a) * Two::splat(c.inv_tau_a),
        // With every e zero, damper is 1 and the partners' velocities +0: the damped
        // velocity is dtheta, and models without dampers keep their bits.
        joint: Two([dtheta, k * ((p1 - p2) - theta) - b * (c.damper * dtheta + partner_velocities)]),
    }
}

/// How a block of records is coupled: a layout computes every record's [`slope`].
pub trait Layout {
    /// Time derivative of one block: calls `emit(r, d_r)` for every record r in order,
    /// so the caller folds each slope into its sums while it is still in registers.
    ///
    /// `state`: the block's records; `rates`: `([x1]+, [x2]+)` of each; `controls`: one
    /// per record.
    fn derivative(&self, controls: &[Controls], state: &[Vars], rates: &[Pair], emit: impl FnMut(usize, Vars));
}

/// Scratch buffers of one RK4 step for a block, allocated once: two stages with their
/// firing rates (each stage is read while the next is written) and the running sum.
#[derive(Debug, Clone)]
pub struct Rk4Scratch {
    stages: [Vec<Vars>; 2],
    rates: [Vec<Pair>; 3],
    sum: Vec<Vars>,
}

impl Rk4Scratch {
    /// Scratch for blocks of `n` records.
    pub fn new(n: usize) -> Self {
        let v = || vec![Vars::zero(); n];
        let r = || vec![Two::splat(V::ZERO); n];
        Rk4Scratch { stages: [v(), v()], rates: [r(), r(), r()], sum: v() }
    }
}

/// `steps` classical RK4 steps of size `h` for a block, in place:
/// `y += h/6 k1 + h/3 k2 + h/3 k3 + h/6 k4` each step. Each slope goes into the running
/// sum and the next stage (with its firing rates) as soon as it is computed, and the
/// last stage leaves the next step's start ready: one pass per stage, none between.
pub fn rk4_steps<L: Layout>(
    layout: &L,
    controls: &[Controls],
    state: &mut [Vars],
    scratch: &mut Rk4Scratch,
    h: f64,
    steps: u64,
) {
    let Rk4Scratch { stages: [a, b], rates: [r0, ra, rb], sum } = scratch;
    // Equal lengths, stated once, let the compiler drop the per-controller bounds checks.
    let n = state.len();
    assert!(controls.len() == n && a.len() == n && b.len() == n && sum.len() == n);
    assert!(r0.len() == n && ra.len() == n && rb.len() == n);
    let splat = |v: f64| Two::splat(V::splat(v));
    let (half, third, sixth, full) = (splat(0.5 * h), splat(h / 3.0), splat(h / 6.0), splat(h));
    for ((r, s), su) in r0.iter_mut().zip(state.iter()).zip(sum.iter_mut()) {
        *r = s.x.pos();
        *su = *s;
    }
    for _ in 0..steps {
        let y0 = &*state;
        layout.derivative(controls, y0, r0, |i, d| {
            a[i] = y0[i].axpy(half, &d);
            ra[i] = a[i].x.pos();
            sum[i].accumulate(sixth, &d);
        });
        layout.derivative(controls, a, ra, |i, d| {
            b[i] = y0[i].axpy(half, &d);
            rb[i] = b[i].x.pos();
            sum[i].accumulate(third, &d);
        });
        layout.derivative(controls, b, rb, |i, d| {
            a[i] = y0[i].axpy(full, &d);
            ra[i] = a[i].x.pos();
            sum[i].accumulate(third, &d);
        });
        layout.derivative(controls, a, ra, |i, d| {
            let y = sum[i].axpy(sixth, &d);
            state[i] = y;
            sum[i] = y;
            r0[i] = y.x.pos();
        });
    }
}
