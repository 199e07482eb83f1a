//! The value the equations compute with: [`V`], eight `f64` lanes in one SIMD vector
//! (one AVX-512 register; wide splits it into two AVX, four SSE2 or wasm ones, or plain
//! arrays, where the machine has less). What a lane holds, a character or a controller,
//! is the layout's choice ([`super::layout`]). Every lane does the same IEEE operations
//! in the same order, so results do not depend on the lane a value sits in, on the
//! layout or on the target.

use std::ops::{Add, AddAssign, Mul, Sub};
use wide::f64x8;

/// Eight lanes.
pub type V = f64x8;

/// Lanes per [`V`].
pub const WIDTH: usize = 8;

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

impl Arith for V {
    #[inline(always)]
    fn pos(self) -> Self {
        // A mask, not max: NaN and -0.0 give +0.0 exactly as the scalar `pos`. The
        // comparison's lanes are all ones or all zeros, so `&` selects.
        self.simd_gt(V::ZERO) & self
    }
}

/// Lane `l` of `v`.
pub fn lane(v: V, l: usize) -> f64 {
    v.as_array()[l]
}

/// Replaces lane `l` of `v` by `x` in place.
pub fn set_lane(v: &mut V, l: usize, x: f64) {
    v.as_mut_array()[l] = x;
}

/// `v` with lane `l` replaced by `x`.
pub fn with_lane(v: V, l: usize, x: f64) -> V {
    let mut a = v.to_array();
    a[l] = x;
    V::new(a)
}

/// Two values side by side: the two neurons of an oscillator, or a joint's angle and
/// velocity, which keeps the equations short.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Two<T>(pub [T; 2]);

/// A pair of lane vectors.
pub type Pair = Two<V>;

impl<T: Copy> Two<T> {
    /// `(v, v)`.
    #[inline(always)]
    pub fn splat(v: T) -> Self {
        Two([v, v])
    }

    /// `(b, a)` from `(a, b)`.
    #[inline(always)]
    pub fn swap(self) -> Self {
        Two([self.0[1], self.0[0]])
    }
}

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
