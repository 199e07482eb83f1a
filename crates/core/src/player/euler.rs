//! Joint rotations back to BVH channel angles, for writing takes: the inverse of the
//! rotation part of [`local_transform`](crate::mocap::kinematics::local_transform).
//!
//! A joint's local rotation is `q = R(e1, a1) * R(e2, a2) * R(e3, a3)`: its rotation
//! channels in file order, applied as intrinsic rotations, angles in degrees. glam's
//! `EulerRot::XYZ` (and the other five Tait-Bryan and six proper orders without `Ex`) is
//! the same convention (`tests/euler.rs` pins it), but `DQuat::to_euler` is not used:
//! glam is built without its `libm` feature, so it calls std's `f64::atan2`, whose bits
//! differ between native and wasm targets, and it goes through a rotation matrix, whose
//! small entries near gimbal lock lose the first and third angles: its angles give `q`
//! back only to 1e-8 at 1e-6 degrees from the lock, 1e-2 at 1e-12 degrees (measured in
//! `tests/euler.rs`; here 2e-14 at worst). Here every angle is one [`math::atan2`] of
//! sums of quaternion components (after Bernardes and Viollet, "Quaternion to Euler
//! angles conversion: a direct, general and computationally efficient method", PLoS ONE
//! 2022): one formula per family, exact to rounding up to and at the lock, the same bits
//! on every target.

use crate::math;
use crate::mocap::motion::Axis;
use glam::DQuat;

/// Length of a pair of quaternion components below which the angle they carry is taken
/// as free (gimbal lock, or no twist to find) and chosen to stay nearest the previous
/// frame. Far above rounding noise (about 1e-16), so a rotation built at exactly 90
/// degrees is recognised as locked, and small enough that ignoring the pair moves `q` by
/// at most 2e-13.
const LOCK: f64 = 1e-13;

/// Angles in degrees of `q` for the rotation axes `axes` (the joint's rotation channels in
/// file order, 0 to 3 of them, an axis may not repeat consecutively), written into `out`
/// (len == axes.len()), choosing among the equivalent solutions the one nearest `previous`
/// (the same joint's angles in the previous frame, if any) so a take never jumps by 360
/// degrees or flips to the other Euler branch.
///
/// `q` is a unit quaternion (its sign does not matter). Nearest means: each angle shifted
/// by a multiple of 360 to be nearest its previous value, and of the two Euler branches,
/// `(a1, a2, a3)` and `(a1 + 180, 180 - a2, a3 + 180)` for three distinct axes or
/// `(a1 + 180, -a2, a3 + 180)` for proper orders, the one with the smaller sum of squared
/// differences. Without `previous` the solution nearest all-zero angles is returned (each
/// angle in [-180, 180]), so e.g. a pure 100-degree turn about the middle axis comes out
/// as `(0, 100, 0)`, not `(180, 80, 180)`.
///
/// - Three distinct axes (XYZ, XZY, YXZ, YZX, ZXY, ZYX) and proper orders (first and
///   third axis equal: XYX, ZXZ, ...): exact, `local_transform` of `out` gives `q` back
///   to rounding. At gimbal lock (middle angle +/-90, or 0 and 180 for proper orders)
///   only the sum or the difference of the outer angles is determined; the other is taken
///   from `previous`, and without it the two share the rotation equally.
/// - Two axes: the closest product `R(e1, a1) * R(e2, a2)` to `q` (largest `|<q, p>|`,
///   i.e. smallest rotation angle between them), in closed form, exact when `q` is such a
///   product; an off-axis rotation of `d` degrees costs at most `d`.
/// - One axis: the twist of `q` about it (swing-twist decomposition), which is the closest
///   rotation about that axis.
/// - No axis: nothing to do.
/// - A consecutive repeat (X X) is one rotation about that axis: the first of the run gets
///   its angle (continuous with the sum of the run's previous angles), the others 0.
/// - Beyond three rotations (more channels than BVH needs): the first three are fitted,
///   exactly, and the rest set to 0.
///
/// Allocates nothing. Panics if `out` or `previous` is not as long as `axes`.
pub fn bvh_angles(q: DQuat, axes: &[Axis], previous: Option<&[f64]>, out: &mut [f64]) {
    assert_eq!(out.len(), axes.len(), "one output angle per rotation channel");
    if let Some(p) = previous {
        assert_eq!(p.len(), axes.len(), "one previous angle per rotation channel");
    }
    // Group runs of one axis (at most three groups): `axis[g]` is fitted, its angle goes
    // to channel `slot[g]`, continuous with `prev[g]`, the run's previous total.
    let mut axis = [0usize; 3];
    let mut slot = [0usize; 3];
    let mut prev = [0.0; 3];
    let mut n = 0;
    let mut run = None;
    for (s, &a) in axes.iter().enumerate() {
        out[s] = 0.0;
        let p = previous.map_or(0.0, |p| p[s]);
        match run {
            Some(g) if axes[s - 1] == a => prev[g] += p,
            _ if n < 3 => {
                (axis[n], slot[n], prev[n]) = (a.index(), s, p);
                run = Some(n);
                n += 1;
            }
            _ => run = None,
        }
    }
    let c = q.to_array(); // x, y, z, w: c[axis] is the component on that axis, c[3] = w
    let angles = match n {
        0 => return,
        1 => [twist(&c, axis[0], prev[0]), 0.0, 0.0],
        2 => {
            let (a1, a2) = pair(&c, axis[0], axis[1], prev[0], prev[1]);
            [a1, a2, 0.0]
        }
        _ => triple(&c, axis, prev),
    };
    for g in 0..n {
        out[slot[g]] = angles[g];
    }
}

/// The angle (degrees) of the rotation about axis `i` nearest `q` = (x, y, z, w), shifted
/// to be nearest `p`.
fn twist(c: &[f64; 4], i: usize, p: f64) -> f64 {
    // The twist's quaternion is (w, c[i]) normalised; a half turn about a perpendicular
    // axis has none, and every angle is as close: keep the previous one.
    match arg(c[i], c[3]) {
        Some(h) => near(2.0 * h, p),
        None => p,
    }
}

/// `(a1, a2)` in degrees with `R(i, a1) * R(j, a2)` nearest `q`, shifted to be nearest
/// `(p1, p2)`.
fn pair(c: &[f64; 4], i: usize, j: usize, p1: f64, p2: f64) -> (f64, f64) {
    // With (c1, s1) = cos, sin(a1 / 2), likewise for a2, and qk below the k component
    // times the parity e, <q, R(i, a1) R(j, a2)> is the bilinear form
    // (c1, s1) [[w, qj], [qi, qk]] (c2, s2), which equals
    // |u| cos((a1 + a2) / 2 - arg u) + |v| cos((a1 - a2) / 2 - arg v) with
    // u = (w - qk, qi + qj), v = (w + qk, qi - qj). Both cosines reach 1 at once, so the
    // maximum is closed-form (it is the largest singular value of the 2x2 matrix), and
    // |<q, p>| = 1 when q is such a product.
    let e = parity(i, j);
    let (w, qi, qj, qk) = (c[3], c[i], c[j], e * c[3 - i - j]);
    split(arg(qi + qj, w - qk), arg(qi - qj, w + qk), p1, p2)
}

/// `(a1, a2, a3)` in degrees with `R(axis[0], a1) * R(axis[1], a2) * R(axis[2], a3) = q`,
/// of the two branches and their 360-degree shifts the nearest `prev`.
fn triple(c: &[f64; 4], axis: [usize; 3], prev: [f64; 3]) -> [f64; 3] {
    let [i, j, k] = axis;
    let e = parity(i, j);
    // Expanding the product, two pairs of q's components are the points at angles
    // (a1 + a3) / 2 and (a1 - a3) / 2, scaled by functions of the middle angle alone.
    let (sum, diff, mid, mid_other) = if i == k {
        // Proper, with qk below the remaining axis's component times the parity e:
        // (w, qi) = cos(a2/2) (cos, sin)((a1 + a3)/2),
        // (qj, qk) = sin(a2/2) (cos, sin)((a1 - a3)/2).
        let (w, qi, qj, qk) = (c[3], c[i], c[j], e * c[3 - i - j]);
        let mid = 2.0 * math::atan2(math::hypot(qj, qk), math::hypot(qi, w)).to_degrees();
        (arg(qi, w), arg(qk, qj), mid, -mid)
    } else {
        // Tait-Bryan, with qj below the j component times the parity e and b = e a2:
        // (w + qj, qi + qk) = (cos(b/2) + sin(b/2)) (cos, sin)((a1 + a3)/2),
        // (w - qj, qi - qk) = (cos(b/2) - sin(b/2)) (cos, sin)((a1 - a3)/2);
        // the product of the scales is cos b, and sin b = 2 (w qj + qi qk).
        let (w, qi, qj, qk) = (c[3], c[i], e * c[j], c[k]);
        let scales = math::hypot(w + qj, qi + qk) * math::hypot(w - qj, qi - qk);
        let mid = e * math::atan2(2.0 * (w * qj + qi * qk), scales).to_degrees();
        (arg(qi + qk, w + qj), arg(qi - qk, w - qj), mid, 180.0 - mid)
    };
    let [p1, p2, p3] = prev;
    let (a1, a3) = split(sum, diff, p1, p3);
    let a2 = near(mid, p2);
    // The other branch: both outer angles half a turn on (the half-sum by 180).
    let (b1, b3) = split(sum.map(|s| s + 180.0), diff, p1, p3);
    let b2 = near(mid_other, p2);
    let distance = |x: f64, y: f64, z: f64| (x - p1) * (x - p1) + (y - p2) * (y - p2) + (z - p3) * (z - p3);
    if distance(b1, b2, b3) < distance(a1, a2, a3) {
        [b1, b2, b3]
    } else {
        [a1, a2, a3]
    }
}

/// `x = s + d` and `y = s - d` (degrees) nearest `(px, py)`, from the half-sum `s` and the
/// half-difference `d`, either `None` when free (gimbal lock). A free one leaves only the
/// other combination fixed, modulo 360: the previous angles are moved onto that line.
fn split(s: Option<f64>, d: Option<f64>, px: f64, py: f64) -> (f64, f64) {
    match (s, d) {
        (Some(s), Some(d)) => (near(s + d, px), near(s - d, py)),
        (Some(s), None) => {
            let shift = 0.5 * (near(2.0 * s, px + py) - (px + py));
            (px + shift, py + shift)
        }
        (None, Some(d)) => {
            let shift = 0.5 * (near(2.0 * d, px - py) - (px - py));
            (px + shift, py - shift)
        }
        // Both free only for a zero quaternion: keep the previous angles.
        (None, None) => (px, py),
    }
}

/// The angle (degrees) of the point (x, y), `None` if it is too near the origin to have
/// one (see [`LOCK`]).
fn arg(y: f64, x: f64) -> Option<f64> {
    (math::hypot(x, y) >= LOCK).then(|| math::atan2(y, x).to_degrees())
}

/// `angle` shifted by a multiple of 360 degrees to be nearest `target`.
fn near(angle: f64, target: f64) -> f64 {
    angle + 360.0 * ((target - angle) / 360.0).round()
}

/// +1 if the axes i, j, k (k the third) are a cyclic permutation of x, y, z, else -1:
/// `e_i * e_j = parity * e_k` for the quaternion units.
fn parity(i: usize, j: usize) -> f64 {
    if j == (i + 1) % 3 {
        1.0
    } else {
        -1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_near_shifts_by_whole_turns() {
        assert_eq!(near(170.0, -170.0), -190.0);
        assert_eq!(near(-350.0, 0.0), 10.0);
        assert_eq!(near(30.0, 30.0 + 720.0), 750.0);
    }

    #[test]
    fn euler_split_keeps_the_free_combination_nearest_previous() {
        // Both known: plain unwrapping.
        assert_eq!(split(Some(10.0), Some(5.0), 0.0, 360.0), (15.0, 365.0));
        // Difference free: the sum 2 s = 40 is reached by moving both equally.
        let (x, y) = split(Some(20.0), None, 100.0, -50.0);
        assert!((x + y - 40.0).abs() < 1e-12 && (x - y - 150.0).abs() < 1e-12);
        // Sum free: the difference 2 d = 30 (mod 360) nearest the previous 350.
        let (x, y) = split(None, Some(15.0), 200.0, -150.0);
        assert!((x - y - 390.0).abs() < 1e-12 && (x + y - 50.0).abs() < 1e-12);
    }

    #[test]
    fn euler_parity_is_cyclic() {
        assert_eq!((parity(0, 1), parity(1, 2), parity(2, 0)), (1.0, 1.0, 1.0));
        assert_eq!((parity(1, 0), parity(2, 1), parity(0, 2)), (-1.0, -1.0, -1.0));
    }
}
