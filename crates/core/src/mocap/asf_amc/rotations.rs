//! Rotations: the continuous ZYX decomposition of each bone's local rotation.

use super::asf::*;
use super::skeleton::*;
use crate::math;
use crate::mocap::kinematics::axis_rotation;
use glam::{DMat3, DQuat};
use std::f64::consts::{PI, TAU};

// ---------------------------------------------------------------------------------------
// Rotations

/// Intrinsic Z-Y-X Euler angles (radians) of `q`: `q = Rz(a) * Ry(b) * Rx(c)` with `b` in
/// [-pi/2, pi/2]. `c` is solved from what `a` and `b` leave, so even near `b = +/-pi/2`,
/// where `a` and `c` are ill-determined, the three angles give back `q` to rounding.
pub(super) fn euler_zyx(q: DQuat) -> [f64; 3] {
    let m = DMat3::from_quat(q.normalize());
    let r = |i: usize, j: usize| m.col(j)[i];
    let a = math::atan2(r(1, 0), r(0, 0));
    let (sa, ca) = (math::sin(a), math::cos(a));
    let b = math::atan2(-r(2, 0), ca * r(0, 0) + sa * r(1, 0));
    let c = math::atan2(sa * r(0, 2) - ca * r(1, 2), ca * r(1, 1) - sa * r(0, 1));
    [a, b, c]
}

/// `x` shifted by whole turns to lie nearest `near`.
pub(super) fn follow(x: f64, near: f64) -> f64 {
    x + TAU * ((near - x) / TAU).round()
}

/// Of the Z-Y-X triples equal as rotations to `e` (its twin `(a + pi, pi - b, c + pi)`
/// and whole-turn shifts of either), the one nearest `prev`.
pub(super) fn nearest(e: [f64; 3], prev: [f64; 3]) -> [f64; 3] {
    let twin = [e[0] + PI, PI - e[1], e[2] + PI];
    let shifted = |t: [f64; 3]| [follow(t[0], prev[0]), follow(t[1], prev[1]), follow(t[2], prev[2])];
    let distance = |t: [f64; 3]| (0..3).map(|i| (t[i] - prev[i]).abs()).sum::<f64>();
    let (a, b) = (shifted(e), shifted(twin));
    if distance(a) <= distance(b) {
        a
    } else {
        b
    }
}

impl Segment {
    /// Appends this segment's channel values for one frame. `raw` holds the AMC values in
    /// dof order (translations in file units, rotations in degrees); `prev` the previous
    /// frame's Euler angles (radians) of a decomposed rotation.
    pub(super) fn emit(&self, raw: &[f64], prev: &mut Option<[f64; 3]>, out: &mut Vec<f64>) {
        for (d, &v) in self.dofs.iter().zip(raw) {
            if let Dof::T(a) = d {
                out.push(self.position[a.index()] + v);
            }
        }
        let rotations =
            || self.dofs.iter().zip(raw).filter_map(|(d, &v)| if let Dof::R(a) = d { Some((*a, v)) } else { None });
        if self.exact {
            let start = out.len();
            out.extend(rotations().map(|(_, v)| v));
            out[start..].reverse();
        } else if rotations().next().is_some() {
            // M applies the dofs in order about fixed axes: each later one multiplies on the left.
            let m = rotations().fold(DQuat::IDENTITY, |m, (a, v)| axis_rotation(a, v) * m);
            let e = euler_zyx(self.c * m * self.c.conjugate());
            let e = prev.map_or(e, |p| nearest(e, p));
            *prev = Some(e);
            out.extend(e.map(f64::to_degrees));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mocap::kinematics::axis_rotation;
    use crate::mocap::motion::Axis;
    use glam::DQuat;
    use std::f64::consts::PI;

    fn zyx(e: [f64; 3]) -> DQuat {
        axis_rotation(Axis::Z, e[0].to_degrees())
            * axis_rotation(Axis::Y, e[1].to_degrees())
            * axis_rotation(Axis::X, e[2].to_degrees())
    }

    fn same_rotation(p: DQuat, q: DQuat) -> bool {
        p.dot(q).abs() > 1.0 - 1e-13
    }

    #[test]
    fn euler_zyx_gives_back_the_rotation_even_at_gimbal_lock() {
        for e in
            [[0.3, -0.2, 1.1], [-2.9, 1.2, 3.0], [0.5, PI / 2.0, -0.4], [1.0, -PI / 2.0 + 1e-9, 2.0], [0.0, 0.0, 0.0]]
        {
            let q = zyx(e);
            let back = euler_zyx(q);
            assert!(same_rotation(zyx(back), q), "{e:?} -> {back:?}");
            assert!(back[1].abs() <= PI / 2.0 + 1e-12);
        }
    }

    #[test]
    fn nearest_keeps_the_rotation_and_follows_the_previous_angles() {
        let e = [3.1, 0.2, -3.1];
        let prev = [-3.1, 0.25, 3.1];
        let n = nearest(e, prev);
        assert!(same_rotation(zyx(n), zyx(e)));
        assert!((0..3).all(|i| (n[i] - prev[i]).abs() < 0.2), "{n:?}");
        // The twin triple is taken when it is the nearer one.
        let twin_prev = [e[0] + PI, PI - e[1], e[2] + PI];
        let t = nearest(e, twin_prev);
        assert!(same_rotation(zyx(t), zyx(e)));
        assert!((0..3).all(|i| (t[i] - twin_prev[i]).abs() < 1e-12), "{t:?}");
    }
}
