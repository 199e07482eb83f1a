//! One character's lock: per foot the weight, pivot and anchor of the last frame, and
//! the root's offset that keeps it consistent with the stance feet.

use glam::DVec3;

/// One foot's lock at the last control tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FootState {
    /// The lock's weight (0: free, 1: planted), also the share of the root's motion the
    /// foot carries.
    pub weight: f64,
    /// Where along the foot it pivots (0: ankle, 1: toe).
    pub pivot: f64,
    /// Where the pivot is held, world, file units (meaningful while `weight` > 0).
    pub anchor: DVec3,
    /// The unlocked ankle's position less the root's offset, world.
    pub raw_ankle: DVec3,
    /// The unlocked ankle's position, world (with the offset of its frame).
    pub ankle: DVec3,
    /// From the ankle to the toe, world (the foot as the unlocked pose has it).
    pub toe: DVec3,
}

/// One character's feet.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FeetState {
    /// Added to the root's world position: the integral of the stance feet's would-be
    /// slip, taken out (ground plane only), file units.
    pub offset: DVec3,
    /// The phase at the last tick.
    pub phase: f64,
    /// Whether a frame has been posed with the lock (the slips start from it).
    pub started: bool,
    /// Left and right.
    pub feet: [FootState; 2],
}

/// The root's shift that cancels the stance feet's slips (`slips`, ground plane) at
/// lock weights `weights` (each in [0, 1], each foot's mean over the frame): a foot planted
/// alone carries the root; two share it. The shares are `c_f / (1 + c_l c_r)`, whose sum
/// never exceeds 1 and is smooth in both (normalising by `max(1, c_l + c_r)` has a kink
/// where the sum crosses 1, a step in the root's acceleration).
pub fn root_shift(slips: [DVec3; 2], weights: [f64; 2]) -> DVec3 {
    let total = 1.0 + weights[0] * weights[1];
    -(slips[0] * weights[0] + slips[1] * weights[1]) / total
}

/// The anchor caught at touchdown: the pivot's position between the frame before
/// (`before`, at phase `p0`) and now (`now`, at `p1`), where the phase crossed the
/// window's `start`, so that the frame rate does not move where the foot lands (linear
/// in phase; `now` when there is no frame before or the phase went back).
pub fn caught(before: Option<DVec3>, now: DVec3, p0: f64, p1: f64, start: f64) -> DVec3 {
    let Some(before) = before else { return now };
    let step = super::contacts::wrap(p1 - p0);
    if step <= 0.0 || step >= 0.5 {
        return now;
    }
    let a = (super::contacts::wrap(start - p0) / step).clamp(0.0, 1.0);
    before + (now - before) * a
}
