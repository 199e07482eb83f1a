//! The equations of the network (DESIGN section 2), written once over a [`Lane`]: a
//! plain `f64` for one character, or a SIMD vector of four independent characters for
//! batches. The two neurons of an oscillator, and the angle with its velocity, travel
//! as [`Lane::Pair`]s, which keeps the equations short. Every lane does
//! the same IEEE operations in the same order, so single and batched runs are
//! bit-identical.
//!
//! Per controller i, neuron j in {1, 2}, with [u]+ = max(u, 0):
//!
//! ```text
//! tau_x x1' = c1 - x1 - w [x2]+ - beta a1 - sum_k w_ik [x_k1]+ - h_f [f]+
//! tau_x x2' = c2 - x2 - w [x1]+ - beta a2 - sum_k w_ik [x_k2]+ - h_f [-f]+
//! f = (theta - sum_k g_ik theta_k) / (1 + sum_k |g_ik|)
//! tau_a a_j' = [x_j]+ - a_j
//! y = [x1]+ - [x2]+
//! theta'' = k (y - theta) - b theta'
//! ```

use super::params::NetworkParams;
use std::ops::{Add, AddAssign, Mul, Sub};
use wide::f64x4;

/// Number of state variables per controller (x1, x2, a1, a2, theta, dtheta).
pub const N_VARS: usize = 6;

/// `[u]+`. Written as a comparison (not `f64::max`) so that every target agrees on
/// every input, signed zeros and NaN included.
#[inline(always)]
pub fn pos(u: f64) -> f64 {
    if u > 0.0 {
        u
    } else {
        0.0
    }
}

/// Arithmetic on the values the equations use.
pub trait Arith:
    Copy + std::fmt::Debug + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + AddAssign
{
    /// `[u]+` element-wise, with [`pos`]'s semantics.
    fn pos(self) -> Self;
}

/// A value per character: `f64` (one) or `f64x4` (four, in SIMD registers).
pub trait Lane: Arith {
    /// Two lanes side by side (neuron 1 and 2, or angle and velocity).
    type Pair: Arith;
    /// Characters per value.
    const WIDTH: usize;
    /// The same number in every lane.
    fn splat(v: f64) -> Self;
    /// Lane `l`.
    fn get(&self, l: usize) -> f64;
    /// Sets lane `l`.
    fn set(&mut self, l: usize, v: f64);
    /// `(a, b)`.
    fn pair(a: Self, b: Self) -> Self::Pair;
    /// The two halves of a pair.
    fn unpair(p: Self::Pair) -> (Self, Self);
    /// `(v, v)`.
    fn splat_pair(v: f64) -> Self::Pair {
        Self::pair(Self::splat(v), Self::splat(v))
    }
    /// `(b, a)` from `(a, b)`.
    fn swap(p: Self::Pair) -> Self::Pair {
        let (a, b) = Self::unpair(p);
        Self::pair(b, a)
    }
}

impl Arith for f64 {
    #[inline(always)]
    fn pos(self) -> Self {
        pos(self)
    }
}

impl Arith for f64x4 {
    #[inline(always)]
    fn pos(self) -> Self {
        // A mask, not max: NaN and -0.0 give +0.0 exactly as the scalar `pos`. The
        // comparison's lanes are all ones or all zeros, so `&` selects with one instruction
        // fewer than `select` (which tests only the sign bit).
        self.simd_gt(f64x4::ZERO) & self
    }
}

impl Lane for f64 {
    type Pair = Two<f64>;
    const WIDTH: usize = 1;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    fn get(&self, _: usize) -> f64 {
        *self
    }
    fn set(&mut self, _: usize, v: f64) {
        *self = v;
    }
    #[inline(always)]
    fn pair(a: f64, b: f64) -> Two<f64> {
        Two([a, b])
    }
    #[inline(always)]
    fn unpair(p: Two<f64>) -> (f64, f64) {
        (p.0[0], p.0[1])
    }
}

/// Two lane values side by side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Two<T>([T; 2]);

impl<T: Arith> Add for Two<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, r: Self) -> Self {
        Two([self.0[0] + r.0[0], self.0[1] + r.0[1]])
    }
}

impl<T: Arith> Sub for Two<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, r: Self) -> Self {
        Two([self.0[0] - r.0[0], self.0[1] - r.0[1]])
    }
}

impl<T: Arith> Mul for Two<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, r: Self) -> Self {
        Two([self.0[0] * r.0[0], self.0[1] * r.0[1]])
    }
}

impl<T: Arith> AddAssign for Two<T> {
    #[inline(always)]
    fn add_assign(&mut self, r: Self) {
        *self = *self + r;
    }
}

impl<T: Arith> Arith for Two<T> {
    #[inline(always)]
    fn pos(self) -> Self {
        Two([self.0[0].pos(), self.0[1].pos()])
    }
}

impl Lane for f64x4 {
    type Pair = Two<f64x4>;
    const WIDTH: usize = 4;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        f64x4::splat(v)
    }
    fn get(&self, l: usize) -> f64 {
        self.as_array()[l]
    }
    fn set(&mut self, l: usize, v: f64) {
        let mut a = self.to_array();
        a[l] = v;
        *self = f64x4::new(a);
    }
    #[inline(always)]
    fn pair(a: f64x4, b: f64x4) -> Two<f64x4> {
        Two([a, b])
    }
    #[inline(always)]
    fn unpair(p: Two<f64x4>) -> (f64x4, f64x4) {
        (p.0[0], p.0[1])
    }
}

/// Oscillator constants of one controller, with the divisions done once.
#[derive(Debug, Clone, Copy)]
struct Constants {
    inv_tau_x: f64,
    inv_tau_a: f64,
    beta: f64,
    mutual: f64,
    /// h_f / (1 + sum_k |g_ik|): the feedback gain with the angle coupling's normalisation.
    feedback: f64,
}

/// What all characters of a batch share: oscillator constants and the coupling graph,
/// stored as incoming edges per controller (compressed rows) so a step allocates nothing.
#[derive(Debug, Clone)]
pub struct Topology {
    constants: Vec<Constants>,
    /// Incoming edges (source, w_ik, g_ik) of controller i are `edges[rows[i].0..rows[i].1]`.
    /// One list for both paths: a second loop costs more than a multiply by a zero g.
    rows: Vec<(usize, usize)>,
    edges: Vec<(usize, f64, f64)>,
}

impl Topology {
    /// Builds the shared part from validated parameters.
    pub fn new(params: &NetworkParams) -> Topology {
        let n = params.controllers.len();
        // Edges keep the order in which they were given, so sums are reproducible.
        let incoming = |i: usize| params.couplings.iter().filter(move |c| c.to == i);
        let constants = params
            .controllers
            .iter()
            .enumerate()
            .map(|(i, c)| Constants {
                inv_tau_x: 1.0 / c.oscillator.tau_x,
                inv_tau_a: 1.0 / c.oscillator.tau_a,
                beta: c.oscillator.beta,
                mutual: c.oscillator.mutual_inhibition,
                feedback: c.oscillator.feedback_gain / (1.0 + incoming(i).map(|e| e.angle_weight.abs()).sum::<f64>()),
            })
            .collect();
        let mut rows = Vec::with_capacity(n);
        let mut edges = Vec::with_capacity(params.couplings.len());
        for i in 0..n {
            let start = edges.len();
            edges.extend(incoming(i).map(|c| (c.from, c.weight, c.angle_weight)));
            rows.push((start, edges.len()));
        }
        Topology { constants, rows, edges }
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

/// The state of one controller: firing rates (x1, x2), adaptations (a1, a2) and the
/// joint (theta, dtheta).
#[derive(Debug, Clone, Copy)]
pub struct Vars<T: Lane> {
    /// (x1, x2).
    pub x: T::Pair,
    /// (a1, a2).
    pub a: T::Pair,
    /// (theta, dtheta).
    pub joint: T::Pair,
}

impl<T: Lane> Vars<T> {
    /// All zero.
    pub fn zero() -> Self {
        Vars { x: T::splat_pair(0.0), a: T::splat_pair(0.0), joint: T::splat_pair(0.0) }
    }

    /// The six variables in the order x1, x2, a1, a2, theta, dtheta.
    pub fn unpack(&self) -> [T; N_VARS] {
        let ((x1, x2), (a1, a2), (th, dth)) = (T::unpair(self.x), T::unpair(self.a), T::unpair(self.joint));
        [x1, x2, a1, a2, th, dth]
    }

    /// The inverse of [`Vars::unpack`].
    pub fn pack([x1, x2, a1, a2, th, dth]: [T; N_VARS]) -> Self {
        Vars { x: T::pair(x1, x2), a: T::pair(a1, a2), joint: T::pair(th, dth) }
    }

    #[inline(always)]
    fn axpy(&self, h: T::Pair, d: &Self) -> Self {
        Vars { x: self.x + h * d.x, a: self.a + h * d.a, joint: self.joint + h * d.joint }
    }

    #[inline(always)]
    fn accumulate(&mut self, h: T::Pair, d: &Self) {
        self.x += h * d.x;
        self.a += h * d.a;
        self.joint += h * d.joint;
    }
}

/// The runtime controls of one controller: PD (stiffness, damping) and tonic (c1, c2).
#[derive(Debug, Clone, Copy)]
pub struct Controls<T: Lane> {
    /// (stiffness k, damping b).
    pub pd: T::Pair,
    /// (c1, c2).
    pub tonic: T::Pair,
}

impl<T: Lane> Controls<T> {
    /// All zero.
    pub fn zero() -> Self {
        Controls { pd: T::splat_pair(0.0), tonic: T::splat_pair(0.0) }
    }
}

/// Time derivative of one block: calls `emit(i, d_i)` for every controller i in order,
/// so the caller folds each slope into its sums while it is still in registers.
///
/// `state`: one [`Vars`] per controller; `rates`: `([x1]+, [x2]+)` of each;
/// `controls`: one [`Controls`] per controller.
#[inline(always)]
pub fn derivative<T: Lane>(
    topo: &Topology,
    controls: &[Controls<T>],
    state: &[Vars<T>],
    rates: &[T::Pair],
    mut emit: impl FnMut(usize, Vars<T>),
) {
    let per_controller = state.iter().zip(controls).zip(&topo.constants).zip(&topo.rows).zip(rates);
    for (i, ((((s, ctl), c), &(e0, e1)), &p)) in per_controller.enumerate() {
        let mut inh = T::splat_pair(0.0);
        let mut partners = T::splat(0.0);
        for &(from, weight, g) in &topo.edges[e0..e1] {
            inh += T::splat_pair(weight) * rates[from];
            partners += T::splat(g) * T::unpair(state[from].joint).0;
        }
        let (theta, dtheta) = T::unpair(s.joint);
        // The fed-back angle. With every g zero, partners is +0 (+0 plus any signed zero
        // is +0) and theta - 0 is theta: models without angle coupling keep their bits.
        let fed = theta - partners;
        let (p1, p2) = T::unpair(p);
        let (k, b) = T::unpair(ctl.pd);
        let zero = T::splat(0.0);
        // Neuron 1 is inhibited by a positive angle, neuron 2 by a negative one.
        let feedback = T::splat_pair(c.feedback) * T::pair(fed, zero - fed).pos();
        let drive =
            ctl.tonic - s.x - T::splat_pair(c.mutual) * T::swap(p) - T::splat_pair(c.beta) * s.a - inh - feedback;
        emit(
            i,
            Vars {
                x: drive * T::splat_pair(c.inv_tau_x),
                a: (p - s.a) * T::splat_pair(c.inv_tau_a),
                joint: T::pair(dtheta, k * ((p1 - p2) - theta) - b * dtheta),
            },
        );
    }
}

/// Scratch buffers of one RK4 step for a block, allocated once: two stages with their
/// firing rates (each stage is read while the next is written) and the running sum.
#[derive(Debug, Clone)]
pub struct Rk4Scratch<T: Lane> {
    stages: [Vec<Vars<T>>; 2],
    rates: [Vec<T::Pair>; 3],
    sum: Vec<Vars<T>>,
}

impl<T: Lane> Rk4Scratch<T> {
    /// Scratch for `n` controllers.
    pub fn new(n: usize) -> Self {
        let v = || vec![Vars::zero(); n];
        let r = || vec![T::splat_pair(0.0); n];
        Rk4Scratch { stages: [v(), v()], rates: [r(), r(), r()], sum: v() }
    }
}

/// `steps` classical RK4 steps of size `h` for a block, in place:
/// `y += h/6 k1 + h/3 k2 + h/3 k3 + h/6 k4` each step. Each slope goes into the running
/// sum and the next stage (with its firing rates) as soon as it is computed, and the
/// last stage leaves the next step's start ready: one pass per stage, none between.
pub fn rk4_steps<T: Lane>(
    topo: &Topology,
    controls: &[Controls<T>],
    state: &mut [Vars<T>],
    scratch: &mut Rk4Scratch<T>,
    h: f64,
    steps: u64,
) {
    let Rk4Scratch { stages: [a, b], rates: [r0, ra, rb], sum } = scratch;
    // Equal lengths, stated once, let the compiler drop the per-controller bounds checks.
    let n = state.len();
    assert!(controls.len() == n && topo.len() == n && a.len() == n && b.len() == n && sum.len() == n);
    assert!(r0.len() == n && ra.len() == n && rb.len() == n);
    let (half, third, sixth, full) =
        (T::splat_pair(0.5 * h), T::splat_pair(h / 3.0), T::splat_pair(h / 6.0), T::splat_pair(h));
    for ((r, s), su) in r0.iter_mut().zip(state.iter()).zip(sum.iter_mut()) {
        *r = s.x.pos();
        *su = *s;
    }
    for _ in 0..steps {
        let y0 = &*state;
        derivative(topo, controls, y0, r0, |i, d| {
            a[i] = y0[i].axpy(half, &d);
            ra[i] = a[i].x.pos();
            sum[i].accumulate(sixth, &d);
        });
        derivative(topo, controls, a, ra, |i, d| {
            b[i] = y0[i].axpy(half, &d);
            rb[i] = b[i].x.pos();
            sum[i].accumulate(third, &d);
        });
        derivative(topo, controls, b, rb, |i, d| {
            a[i] = y0[i].axpy(full, &d);
            ra[i] = a[i].x.pos();
            sum[i].accumulate(third, &d);
        });
        derivative(topo, controls, a, ra, |i, d| {
            let y = sum[i].axpy(sixth, &d);
            state[i] = y;
            sum[i] = y;
            r0[i] = y.x.pos();
        });
    }
}
