//! Joint rotations four at a time: a left rotation times the exponential of a rotation
//! vector, `left * exp(r)`, in the four lanes of a `wide::f64x4`, with the same IEEE
//! operations per lane as [`rotations::exp`] and glam's quaternion product, so the same
//! bits as the scalar `left * rotations::exp(r)`. A joint's libm sine and cosine, square
//! root and division made up about a third of the player's pose.

use crate::signals::rotations::{self, half_angle_series, SERIES_MAX_SQUARED};
use glam::{DQuat, DVec3};
use wide::f64x4;

/// Joints evaluated side by side, one per lane.
const LANES: usize = 4;

/// `left * exp(r)` in every lane (left: x, y, z, w; r: x, y, z), or None if some lane's
/// rotation vector is beyond half a turn or not finite (its exponential then needs libm).
#[inline(always)]
fn multiply_exp_lanes(left: [f64x4; 4], r: [f64x4; 3]) -> Option<[f64x4; 4]> {
    // Glam's length_squared: (x x + y y) + z z.
    let squared = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    if !squared.simd_le(f64x4::splat(SERIES_MAX_SQUARED)).all() {
        return None;
    }
    let (w1, s) = half_angle_series(squared, f64x4::splat);
    let (x1, y1, z1) = (r[0] * s, r[1] * s, r[2] * s);
    let [x0, y0, z0, w0] = left;
    // Glam's DQuat::mul_quat, term by term.
    Some([
        w0 * x1 + x0 * w1 + y0 * z1 - z0 * y1,
        w0 * y1 - x0 * z1 + y0 * w1 + z0 * x1,
        w0 * z1 + x0 * y1 - y0 * x1 + z0 * w1,
        w0 * w1 - x0 * x1 - y0 * y1 - z0 * z1,
    ])
}

/// Lanes of four quaternions (x, y, z, w).
fn quaternion_lanes(q: [DQuat; LANES]) -> [f64x4; 4] {
    [f64x4::new(q.map(|q| q.x)), f64x4::new(q.map(|q| q.y)), f64x4::new(q.map(|q| q.z)), f64x4::new(q.map(|q| q.w))]
}

/// Lanes of four vectors (x, y, z).
fn vector_lanes(r: [DVec3; LANES]) -> [f64x4; 3] {
    [f64x4::new(r.map(|r| r.x)), f64x4::new(r.map(|r| r.y)), f64x4::new(r.map(|r| r.z))]
}

/// The group's `used` lanes of `left * exp(r)` into `out(lane, q)`: four at a time,
/// or lane by lane through the scalar functions where some lane needs libm.
#[inline(always)]
fn multiply_exp_group(
    left: [f64x4; 4],
    r: [DVec3; LANES],
    used: usize,
    scalar_left: impl Fn(usize) -> DQuat,
    mut out: impl FnMut(usize, DQuat),
) {
    match multiply_exp_lanes(left, vector_lanes(r)) {
        Some(q) => {
            let [x, y, z, w] = q.map(|v| v.to_array());
            for l in 0..used {
                out(l, DQuat::from_xyzw(x[l], y[l], z[l], w[l]));
            }
        }
        None => {
            for (l, &r) in r.iter().enumerate().take(used) {
                out(l, scalar_left(l) * rotations::exp(r));
            }
        }
    }
}

/// Up to [`LANES`] joints with their fixed left rotations.
#[derive(Debug, Clone)]
struct JointGroup {
    /// Joint of each used lane (`len` of them; padding lanes repeat lane 0's).
    joints: [usize; LANES],
    len: usize,
    /// The joints' left rotations, (x, y, z, w) lanes.
    left: [f64x4; 4],
    /// The same, for the lanes that fall back to the scalar product.
    scalar: [DQuat; LANES],
}

/// A fixed set of joints with fixed left rotations (a rig's moving joints and their mean
/// rotations), laid out four at a time.
#[derive(Debug, Clone)]
pub struct JointLanes {
    groups: Vec<JointGroup>,
}

impl JointLanes {
    /// Joints `joints` (indices into `left`, shape (n_joints,)) with left rotations
    /// `left[j]`.
    pub fn new(left: &[DQuat], joints: &[usize]) -> JointLanes {
        let groups = joints
            .chunks(LANES)
            .map(|chunk| {
                let joints: [usize; LANES] = std::array::from_fn(|l| chunk[l.min(chunk.len() - 1)]);
                let scalar = joints.map(|j| left[j]);
                JointGroup { joints, len: chunk.len(), left: quaternion_lanes(scalar), scalar }
            })
            .collect();
        JointLanes { groups }
    }

    /// `rotations[j] = left_j * exp(r_j)` for every joint j of the set, r_j the rotation
    /// vector in `outputs[3 j..3 j + 3]` (three channels per joint, in joint order).
    pub fn evaluate(&self, outputs: &[f64], rotations: &mut [DQuat]) {
        for g in &self.groups {
            let r = g.joints.map(|j| DVec3::new(outputs[3 * j], outputs[3 * j + 1], outputs[3 * j + 2]));
            multiply_exp_group(g.left, r, g.len, |l| g.scalar[l], |l, q| rotations[g.joints[l]] = q);
        }
    }
}

/// `rotations[j] = rotations[j] * exp(vectors[j])` for every j, four at a time (both
/// shape (n_joints,)).
pub fn multiply_exp_in_place(rotations: &mut [DQuat], vectors: &[DVec3]) {
    for (q, r) in rotations.chunks_mut(LANES).zip(vectors.chunks(LANES)) {
        let last = q.len() - 1;
        let left: [DQuat; LANES] = std::array::from_fn(|l| q[l.min(last)]);
        let r: [DVec3; LANES] = std::array::from_fn(|l| r[l.min(last)]);
        multiply_exp_group(quaternion_lanes(left), r, q.len(), |l| left[l], |l, x| q[l] = x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;

    fn random_rotation(rng: &mut SplitMix64) -> DQuat {
        DQuat::from_xyzw(rng.symmetric(), rng.symmetric(), rng.symmetric(), rng.symmetric()).normalize()
    }

    /// Mostly within half a turn; sometimes beyond it, or NaN (the lanes' scalar path).
    fn random_vector(rng: &mut SplitMix64, i: usize) -> DVec3 {
        let spread = if i % 7 == 0 { 3.0 } else { 1.2 };
        let r = DVec3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * spread;
        if i == 40 {
            DVec3::new(f64::NAN, 0.0, 0.0)
        } else {
            r
        }
    }

    fn same_bits(a: DQuat, b: DQuat) -> bool {
        a.to_array().iter().zip(b.to_array()).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    #[test]
    fn the_lanes_give_every_joint_the_bits_of_the_scalar_product() {
        let mut rng = SplitMix64(11);
        // 23 joints: groups of four and a partly filled last one; 17 of them in the set.
        let left: Vec<DQuat> = (0..23).map(|_| random_rotation(&mut rng)).collect();
        let moving: Vec<usize> = (0..23).filter(|j| j % 4 != 1).collect();
        let lanes = JointLanes::new(&left, &moving);
        let mut beyond = 0;
        for trial in 0..200 {
            let vectors: Vec<DVec3> = (0..23).map(|j| random_vector(&mut rng, trial * 23 + j)).collect();
            beyond += vectors
                .iter()
                .filter(|r| r.length_squared().is_nan() || r.length_squared() > SERIES_MAX_SQUARED)
                .count();
            let outputs: Vec<f64> = vectors.iter().flat_map(|r| r.to_array()).collect();
            let mut rotations = vec![DQuat::IDENTITY; 23];
            lanes.evaluate(&outputs, &mut rotations);
            let mut in_place = left.clone();
            multiply_exp_in_place(&mut in_place, &vectors);
            for j in 0..23 {
                let want = left[j] * rotations::exp(vectors[j]);
                let expected = if moving.contains(&j) { want } else { DQuat::IDENTITY };
                assert!(same_bits(rotations[j], expected), "joint {j}: {} vs {expected}", rotations[j]);
                assert!(same_bits(in_place[j], want), "joint {j} in place: {} vs {want}", in_place[j]);
            }
        }
        assert!(beyond > 100, "only {beyond} vectors beyond half a turn");
    }
}
