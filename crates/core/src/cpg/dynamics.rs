//! The equations of the network (DESIGN section 2), evaluated for `L` independent
//! characters at once ("lanes"). The same code serves one character (`L = 1`, plain
//! scalars) and batches (`L = 8`, which the compiler vectorises), so single and batched
//! runs are bit-identical.
//!
//! Per controller i, neuron j in {1, 2}, with [u]+ = max(u, 0):
//!
//! ```text
//! tau_x x1' = c1 - x1 - w [x2]+ - beta a1 - sum_k w_ik [x_k1]+ - h_f [theta]+
//! tau_x x2' = c2 - x2 - w [x1]+ - beta a2 - sum_k w_ik [x_k2]+ - h_f [-theta]+
//! tau_a a_j' = [x_j]+ - a_j
//! y = [x1]+ - [x2]+
//! theta'' = k (y - theta) - b theta'
//! ```

use super::params::{Control, NetworkParams};

/// Number of state variables per controller.
pub const N_VARS: usize = 6;
/// Index of the firing rate x_1 in a controller's state.
pub const X1: usize = 0;
/// Index of the firing rate x_2.
pub const X2: usize = 1;
/// Index of the adaptation a_1.
pub const A1: usize = 2;
/// Index of the adaptation a_2.
pub const A2: usize = 3;
/// Index of the joint angle theta, rad.
pub const THETA: usize = 4;
/// Index of the joint velocity dtheta/dt, rad/s.
pub const DTHETA: usize = 5;
/// Number of runtime controls per controller.
pub const N_CONTROLS: usize = 4;

/// `[u]+`. Written as a comparison (not `f64::max`) so that native and wasm agree
/// on every input, signed zeros included.
#[inline(always)]
pub fn pos(u: f64) -> f64 {
    if u > 0.0 {
        u
    } else {
        0.0
    }
}

/// Oscillator constants of one controller, with the divisions done once.
#[derive(Debug, Clone, Copy)]
struct Constants {
    inv_tau_x: f64,
    inv_tau_a: f64,
    beta: f64,
    mutual: f64,
    feedback: f64,
}

/// What all characters of a batch share: oscillator constants and the coupling graph,
/// stored as incoming edges per controller (compressed rows) so a step allocates nothing.
#[derive(Debug, Clone)]
pub struct Topology {
    constants: Vec<Constants>,
    /// Incoming edges of controller i are `edges[row_start[i]..row_start[i + 1]]`.
    row_start: Vec<usize>,
    edges: Vec<(usize, f64)>,
}

impl Topology {
    /// Builds the shared part from validated parameters.
    pub fn new(params: &NetworkParams) -> Topology {
        let n = params.controllers.len();
        let constants = params
            .controllers
            .iter()
            .map(|c| Constants {
                inv_tau_x: 1.0 / c.oscillator.tau_x,
                inv_tau_a: 1.0 / c.oscillator.tau_a,
                beta: c.oscillator.beta,
                mutual: c.oscillator.mutual_inhibition,
                feedback: c.oscillator.feedback_gain,
            })
            .collect();
        let mut row_start = Vec::with_capacity(n + 1);
        let mut edges = Vec::with_capacity(params.couplings.len());
        row_start.push(0);
        for i in 0..n {
            // Edges keep the order in which they were given, so sums are reproducible.
            edges.extend(params.couplings.iter().filter(|c| c.to == i).map(|c| (c.from, c.weight)));
            row_start.push(edges.len());
        }
        Topology { constants, row_start, edges }
    }

    /// Number of controllers.
    pub fn len(&self) -> usize {
        self.constants.len()
    }

    /// Whether the network has no controller (never true for a validated one).
    pub fn is_empty(&self) -> bool {
        self.constants.is_empty()
    }
}

/// Index of variable `var` of controller `ctrl` in a lane block of `n` controllers.
#[inline(always)]
pub fn slot(var: usize, ctrl: usize, n: usize) -> usize {
    var * n + ctrl
}

/// Time derivative of a block of `L` characters.
///
/// `state` and `out`: `N_VARS * n` lane vectors, variable-major (`slot`).
/// `controls`: `N_CONTROLS * n` lane vectors (stiffness, damping, tonic1, tonic2).
/// `rates`: scratch of `2 * n` lane vectors for the rectified firing rates.
#[inline(always)]
pub fn derivative<const L: usize>(
    topo: &Topology,
    controls: &[[f64; L]],
    state: &[[f64; L]],
    rates: &mut [[f64; L]],
    out: &mut [[f64; L]],
) {
    let n = topo.len();
    let (pos1, pos2) = rates.split_at_mut(n);
    for i in 0..n {
        let (x1, x2) = (&state[slot(X1, i, n)], &state[slot(X2, i, n)]);
        for l in 0..L {
            pos1[i][l] = pos(x1[l]);
            pos2[i][l] = pos(x2[l]);
        }
    }
    for i in 0..n {
        let c = topo.constants[i];
        let mut inh1 = [0.0; L];
        let mut inh2 = [0.0; L];
        for &(from, weight) in &topo.edges[topo.row_start[i]..topo.row_start[i + 1]] {
            for l in 0..L {
                inh1[l] += weight * pos1[from][l];
                inh2[l] += weight * pos2[from][l];
            }
        }
        let k = &controls[slot(Control::Stiffness.index(), i, n)];
        let b = &controls[slot(Control::Damping.index(), i, n)];
        let c1 = &controls[slot(Control::Tonic1.index(), i, n)];
        let c2 = &controls[slot(Control::Tonic2.index(), i, n)];
        for l in 0..L {
            let x1 = state[slot(X1, i, n)][l];
            let x2 = state[slot(X2, i, n)][l];
            let a1 = state[slot(A1, i, n)][l];
            let a2 = state[slot(A2, i, n)][l];
            let theta = state[slot(THETA, i, n)][l];
            let dtheta = state[slot(DTHETA, i, n)][l];
            let (p1, p2) = (pos1[i][l], pos2[i][l]);
            let fb1 = c.feedback * pos(theta);
            let fb2 = c.feedback * pos(-theta);
            out[slot(X1, i, n)][l] = (c1[l] - x1 - c.mutual * p2 - c.beta * a1 - inh1[l] - fb1) * c.inv_tau_x;
            out[slot(X2, i, n)][l] = (c2[l] - x2 - c.mutual * p1 - c.beta * a2 - inh2[l] - fb2) * c.inv_tau_x;
            out[slot(A1, i, n)][l] = (p1 - a1) * c.inv_tau_a;
            out[slot(A2, i, n)][l] = (p2 - a2) * c.inv_tau_a;
            out[slot(THETA, i, n)][l] = dtheta;
            out[slot(DTHETA, i, n)][l] = k[l] * ((p1 - p2) - theta) - b[l] * dtheta;
        }
    }
}

/// Scratch buffers of one RK4 step for a block of `L` characters, allocated once.
#[derive(Debug, Clone)]
pub struct Rk4Scratch<const L: usize> {
    k: [Vec<[f64; L]>; 4],
    stage: Vec<[f64; L]>,
    rates: Vec<[f64; L]>,
}

impl<const L: usize> Rk4Scratch<L> {
    /// Scratch for `n` controllers.
    pub fn new(n: usize) -> Self {
        let v = || vec![[0.0; L]; N_VARS * n];
        Rk4Scratch { k: [v(), v(), v(), v()], stage: v(), rates: vec![[0.0; L]; 2 * n] }
    }
}

/// One classical RK4 step of size `h` for a block, in place.
pub fn rk4_step<const L: usize>(
    topo: &Topology,
    controls: &[[f64; L]],
    state: &mut [[f64; L]],
    scratch: &mut Rk4Scratch<L>,
    h: f64,
) {
    let Rk4Scratch { k, stage, rates } = scratch;
    let [k1, k2, k3, k4] = k;
    let half = 0.5 * h;
    derivative(topo, controls, state, rates, k1);
    combine(stage, state, k1, half);
    derivative(topo, controls, stage, rates, k2);
    combine(stage, state, k2, half);
    derivative(topo, controls, stage, rates, k3);
    combine(stage, state, k3, h);
    derivative(topo, controls, stage, rates, k4);
    let sixth = h / 6.0;
    for s in 0..state.len() {
        for l in 0..L {
            state[s][l] += sixth * (k1[s][l] + 2.0 * k2[s][l] + 2.0 * k3[s][l] + k4[s][l]);
        }
    }
}

/// `out = base + h * slope`, lane-wise.
#[inline(always)]
fn combine<const L: usize>(out: &mut [[f64; L]], base: &[[f64; L]], slope: &[[f64; L]], h: f64) {
    for ((o, b), d) in out.iter_mut().zip(base).zip(slope) {
        for l in 0..L {
            o[l] = b[l] + h * d[l];
        }
    }
}
