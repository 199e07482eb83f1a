//! Joint rotations four at a time: a left rotation times the exponential of a rotation
//! vector, `left * exp(r)`, in the four lanes of a `wide::f64x4`, with the same IEEE
//! operations per lane as [`rotations::exp`] and glam's quaternion product, so the same
//! bits as the scalar `left * rotations::exp(r)`. [`JointLanes`] poses a rig's moving
//! joints, [`BlendLanes`] every joint of a blend. A joint's libm sine and cosine, square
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

/// `left * exp(r)` in every lane: four at a time, or lane by lane through the scalar
/// functions where some lane needs libm.
#[inline(always)]
fn multiply_exp(left: [f64x4; 4], r: [f64x4; 3]) -> [f64x4; 4] {
    if let Some(q) = multiply_exp_lanes(left, r) {
        return q;
    }
    let ([x, y, z, w], [rx, ry, rz]) = (left.map(|v| v.to_array()), r.map(|v| v.to_array()));
    let q: [DQuat; LANES] = std::array::from_fn(|l| {
        DQuat::from_xyzw(x[l], y[l], z[l], w[l]) * rotations::exp(DVec3::new(rx[l], ry[l], rz[l]))
    });
    quaternion_lanes(q)
}

/// Lanes of four quaternions (x, y, z, w).
fn quaternion_lanes(q: [DQuat; LANES]) -> [f64x4; 4] {
    [f64x4::new(q.map(|q| q.x)), f64x4::new(q.map(|q| q.y)), f64x4::new(q.map(|q| q.z)), f64x4::new(q.map(|q| q.w))]
}

/// Lanes of four vectors (x, y, z).
fn vector_lanes(r: [DVec3; LANES]) -> [f64x4; 3] {
    [f64x4::new(r.map(|r| r.x)), f64x4::new(r.map(|r| r.y)), f64x4::new(r.map(|r| r.z))]
}

/// The rotation vectors of `joints` in a pose's `outputs` (three channels per joint, in
/// joint order), as lanes.
#[inline(always)]
fn rotation_vector_lanes(outputs: &[f64], joints: &[usize; LANES]) -> [f64x4; 3] {
    [0, 1, 2].map(|axis| f64x4::new(joints.map(|j| outputs[3 * j + axis])))
}

/// The first `used` lanes of `q` into `rotations` at `joints`.
#[inline(always)]
fn store(q: [f64x4; 4], joints: &[usize; LANES], used: usize, rotations: &mut [DQuat]) {
    let [x, y, z, w] = q.map(|v| v.to_array());
    for (l, &j) in joints.iter().enumerate().take(used) {
        rotations[j] = DQuat::from_xyzw(x[l], y[l], z[l], w[l]);
    }
}

/// Up to [`LANES`] joints (padding lanes repeat lane 0's).
#[derive(Debug, Clone)]
struct Joints {
    joints: [usize; LANES],
    len: usize,
}

/// `joints` in groups of [`LANES`].
fn groups(joints: &[usize]) -> impl Iterator<Item = Joints> + '_ {
    joints
        .chunks(LANES)
        .map(|chunk| Joints { joints: std::array::from_fn(|l| chunk[l.min(chunk.len() - 1)]), len: chunk.len() })
}

/// A fixed set of joints with fixed left rotations (a rig's moving joints and their mean
/// rotations), four at a time.
#[derive(Debug, Clone)]
pub struct JointLanes {
    /// Each group with its joints' left rotations, (x, y, z, w) lanes.
    groups: Vec<(Joints, [f64x4; 4])>,
}

impl JointLanes {
    /// Joints `joints` (indices into `left`, shape (n_joints,)) with left rotations
    /// `left[j]`.
    pub fn new(left: &[DQuat], joints: &[usize]) -> JointLanes {
        JointLanes {
            groups: groups(joints).map(|g| (g.clone(), quaternion_lanes(g.joints.map(|j| left[j])))).collect(),
        }
    }

    /// `rotations[j] = left_j * exp(r_j)` for every joint j of the set, r_j its rotation
    /// vector in `outputs` (three channels per joint, in joint order).
    pub fn evaluate(&self, outputs: &[f64], rotations: &mut [DQuat]) {
        for (g, left) in &self.groups {
            let q = multiply_exp(*left, rotation_vector_lanes(outputs, &g.joints));
            store(q, &g.joints, g.len, rotations);
        }
    }
}

/// Every joint of a blend between two rigs, four at a time: its first rig's mean rotation
/// moved along the fixed arc to the second's, times its motion about it blended linearly.
#[derive(Debug, Clone)]
pub struct BlendLanes {
    groups: Vec<BlendGroup>,
}

#[derive(Debug, Clone)]
struct BlendGroup {
    joints: Joints,
    /// The first rig's mean rotations, (x, y, z, w) lanes.
    left: [f64x4; 4],
    /// The arcs to the second rig's (rotation vectors), (x, y, z) lanes.
    arc: [f64x4; 3],
    /// Per rig, 1 in the lanes whose joint moves in it, 0 where it is fixed (its
    /// rotation is then the mean and its channels' constants are not a motion about it).
    moving: [f64x4; 2],
}

impl BlendLanes {
    /// All `left.len()` joints, with the first rig's mean rotations `left`, the arcs
    /// `arcs` from them to the second rig's, and whether each moves in each rig
    /// (`moving[r][j]`); all shape (n_joints,).
    pub fn new(left: &[DQuat], arcs: &[DVec3], moving: [&[bool]; 2]) -> BlendLanes {
        let all: Vec<usize> = (0..left.len()).collect();
        let groups = groups(&all)
            .map(|g| {
                let mask = |rig: &[bool]| f64x4::new(g.joints.map(|j| if rig[j] { 1.0 } else { 0.0 }));
                BlendGroup {
                    left: quaternion_lanes(g.joints.map(|j| left[j])),
                    arc: vector_lanes(g.joints.map(|j| arcs[j])),
                    moving: moving.map(mask),
                    joints: g,
                }
            })
            .collect();
        BlendLanes { groups }
    }

    /// `rotations[j] = left_j exp(w arc_j) exp((1 - w) m_j + w n_j)` for every joint j,
    /// m_j and n_j its rotation vectors in the two rigs' `outputs` (zero where it is fixed),
    /// at blend weight `w`.
    pub fn evaluate(&self, w: f64, outputs: [&[f64]; 2], rotations: &mut [DQuat]) {
        let (w, rest) = (f64x4::splat(w), f64x4::splat(1.0 - w));
        for g in &self.groups {
            let mean = multiply_exp(g.left, g.arc.map(|v| v * w));
            let [m, n] = [0, 1].map(|r| rotation_vector_lanes(outputs[r], &g.joints.joints).map(|v| v * g.moving[r]));
            let motion = [0, 1, 2].map(|axis| rest * m[axis] + w * n[axis]);
            store(multiply_exp(mean, motion), &g.joints.joints, g.joints.len, rotations);
        }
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
            for j in 0..23 {
                let want = if moving.contains(&j) { left[j] * rotations::exp(vectors[j]) } else { DQuat::IDENTITY };
                assert!(same_bits(rotations[j], want), "joint {j}: {} vs {want}", rotations[j]);
            }
        }
        assert!(beyond > 100, "only {beyond} vectors beyond half a turn");
    }

    #[test]
    fn a_blend_gives_every_joint_the_bits_of_the_scalar_products() {
        let mut rng = SplitMix64(12);
        let n = 14;
        let left: Vec<DQuat> = (0..n).map(|_| random_rotation(&mut rng)).collect();
        let arcs: Vec<DVec3> = (0..n).map(|j| random_vector(&mut rng, j + 1)).collect();
        let moving: [Vec<bool>; 2] = [(0..n).map(|j| j % 3 != 0).collect(), (0..n).map(|j| j % 5 != 2).collect()];
        let lanes = BlendLanes::new(&left, &arcs, [&moving[0], &moving[1]]);
        for trial in 0..200 {
            let w = [0.0, 1.0, 0.37, rng.uniform(0.0, 1.0)][trial % 4];
            let vectors: [Vec<DVec3>; 2] =
                [0, 1].map(|r| (0..n).map(|j| random_vector(&mut rng, trial * 2 * n + r * n + j)).collect());
            let outputs = vectors.each_ref().map(|v| v.iter().flat_map(|r| r.to_array()).collect::<Vec<f64>>());
            let mut rotations = vec![DQuat::IDENTITY; n];
            lanes.evaluate(w, [&outputs[0], &outputs[1]], &mut rotations);
            for j in 0..n {
                let masked = |r: usize| vectors[r][j] * if moving[r][j] { 1.0 } else { 0.0 };
                let motion = (1.0 - w) * masked(0) + w * masked(1);
                let want = left[j] * rotations::exp(w * arcs[j]) * rotations::exp(motion);
                assert!(same_bits(rotations[j], want), "trial {trial}, joint {j}: {} vs {want}", rotations[j]);
            }
        }
    }
}
