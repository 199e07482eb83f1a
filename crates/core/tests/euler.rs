//! `player::euler::bvh_angles` against `mocap::kinematics::local_transform`: the
//! convention (and glam's), exactness for every order including at gimbal lock, the two
//! branches, continuity along paths, the best fits for one and two axes, and no
//! allocation.

use cpgmotion_core::mocap::kinematics::{axis_rotation, local_transform};
use cpgmotion_core::mocap::{Axis, Channel, Joint, Skeleton};
use cpgmotion_core::player::euler::bvh_angles;
use glam::{DQuat, DVec3, EulerRot};

use Axis::{X, Y, Z};

const TAIT_BRYAN: [[Axis; 3]; 6] = [[X, Y, Z], [X, Z, Y], [Y, X, Z], [Y, Z, X], [Z, X, Y], [Z, Y, X]];
const PROPER: [[Axis; 3]; 6] = [[X, Y, X], [X, Z, X], [Y, X, Y], [Y, Z, Y], [Z, X, Z], [Z, Y, Z]];

fn all_orders() -> impl Iterator<Item = [Axis; 3]> {
    TAIT_BRYAN.into_iter().chain(PROPER)
}

/// The rotation `local_transform` gives a joint with rotation channels `axes` set to
/// `angles` (degrees): the definition `bvh_angles` inverts.
fn rotation(axes: &[Axis], angles: &[f64]) -> DQuat {
    let joint = Joint {
        name: "j".into(),
        parent: None,
        offset: [0.0; 3],
        channels: axes.iter().map(|&a| Channel::Rotation(a)).collect(),
        end_site: None,
    };
    local_transform(&Skeleton { joints: vec![joint] }, 0, angles).1
}

/// Largest component of q - r, up to the sign of r.
fn quat_error(q: DQuat, r: DQuat) -> f64 {
    let d = |r: DQuat| (q - r).to_array().iter().fold(0.0f64, |m, x| m.max(x.abs()));
    d(r).min(d(-r))
}

/// Rotation angle (degrees) between q and r.
fn distance(q: DQuat, r: DQuat) -> f64 {
    2.0 * q.dot(r).abs().min(1.0).acos().to_degrees()
}

fn angles(q: DQuat, axes: &[Axis], previous: Option<&[f64]>) -> Vec<f64> {
    let mut out = vec![0.0; axes.len()];
    bvh_angles(q, axes, previous, &mut out);
    out
}

/// A small deterministic generator (no dependency): uniform in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    /// A uniformly distributed rotation (Shoemake's method).
    fn rotation(&mut self) -> DQuat {
        let (u, a, b) = (self.next(), self.range(0.0, std::f64::consts::TAU), self.range(0.0, std::f64::consts::TAU));
        let (r1, r2) = ((1.0 - u).sqrt(), u.sqrt());
        DQuat::from_xyzw(r1 * a.sin(), r1 * a.cos(), r2 * b.sin(), r2 * b.cos())
    }
    fn unit_vector(&mut self) -> DVec3 {
        let z = self.range(-1.0, 1.0);
        let a = self.range(0.0, std::f64::consts::TAU);
        let r = (1.0 - z * z).sqrt();
        DVec3::new(r * a.cos(), r * a.sin(), z)
    }
}

fn glam_order(axes: [Axis; 3]) -> EulerRot {
    let name: String = axes.iter().map(|a| a.letter()).collect();
    match name.as_str() {
        "XYZ" => EulerRot::XYZ,
        "XZY" => EulerRot::XZY,
        "YXZ" => EulerRot::YXZ,
        "YZX" => EulerRot::YZX,
        "ZXY" => EulerRot::ZXY,
        "ZYX" => EulerRot::ZYX,
        "XYX" => EulerRot::XYX,
        "XZX" => EulerRot::XZX,
        "YXY" => EulerRot::YXY,
        "YZY" => EulerRot::YZY,
        "ZXZ" => EulerRot::ZXZ,
        "ZYZ" => EulerRot::ZYZ,
        _ => unreachable!(),
    }
}

#[test]
fn glam_euler_orders_are_bvh_intrinsic_channel_order() {
    // glam 0.34's EulerRot::XYZ etc. (without `Ex`) are intrinsic: from_euler(XYZ, a, b, c)
    // is Rx(a) * Ry(b) * Rz(c), which is local_transform's channel-order product, and
    // to_euler returns the angles in that same order.
    let mut rng = Rng(7);
    for axes in all_orders() {
        for _ in 0..100 {
            let a = [rng.range(-180.0, 180.0), rng.range(-80.0, 80.0), rng.range(-180.0, 180.0)];
            let a = if axes[0] == axes[2] { [a[0], a[1] + 90.0, a[2]] } else { a }; // (10, 170)
            let q = rotation(&axes, &a);
            let r = a.map(f64::to_radians);
            let g = DQuat::from_euler(glam_order(axes), r[0], r[1], r[2]);
            assert!(quat_error(q, g) < 1e-12, "{axes:?}: glam from_euler differs");
            // For Tait-Bryan orders glam returns the same angles; for proper orders it may
            // return the other branch (a1 + 180, -a2, a3 + 180), still in channel order.
            let (x, y, z) = q.to_euler(glam_order(axes));
            let back = [x, y, z].map(f64::to_degrees);
            assert!(quat_error(q, rotation(&axes, &back)) < 1e-12, "{axes:?}: glam to_euler {back:?}");
            if axes[0] != axes[2] {
                assert!(
                    back.iter().zip(a).all(|(b, a)| (b - a).abs() < 1e-8),
                    "{axes:?}: glam to_euler {back:?} for {a:?}"
                );
            }
            // And bvh_angles, started on glam's solution, stays on it.
            let ours = angles(q, &axes, Some(&back));
            for (o, b) in ours.iter().zip(back) {
                assert!((o - b).abs() < 1e-9, "{axes:?}: ours {ours:?}, glam {back:?}");
            }
        }
    }
}

#[test]
fn exact_for_every_order_on_random_rotations() {
    let mut rng = Rng(11);
    let mut worst: f64 = 0.0;
    for axes in all_orders() {
        for _ in 0..2000 {
            let q = rng.rotation();
            let q = if rng.next() < 0.5 { q } else { -q };
            let previous = [rng.range(-1000.0, 1000.0), rng.range(-1000.0, 1000.0), rng.range(-1000.0, 1000.0)];
            for p in [None, Some(&previous[..])] {
                let a = angles(q, &axes, p);
                let e = quat_error(q, rotation(&axes, &a));
                worst = worst.max(e);
                assert!(e < 1e-12, "{axes:?} {q:?} -> {a:?}: error {e:e}");
                if p.is_none() {
                    assert!(a.iter().all(|x| x.abs() <= 180.0), "{axes:?}: {a:?} not in [-180, 180]");
                }
            }
        }
    }
    eprintln!("random rotations: worst component error {worst:e}");
}

#[test]
fn exact_at_and_near_gimbal_lock() {
    let mut rng = Rng(13);
    let mut worst: f64 = 0.0;
    let mut worst_glam = [0.0f64; 7];
    for axes in all_orders() {
        let locks: &[f64] = if axes[0] == axes[2] { &[0.0, 180.0] } else { &[90.0, -90.0] };
        for &lock in locks {
            for offset in [0.0, 1e-15, 1e-12, 1e-9, 1e-6, 1e-3, 1.0] {
                for sign in [1.0, -1.0] {
                    let a = [rng.range(-180.0, 180.0), lock + sign * offset, rng.range(-180.0, 180.0)];
                    let q = rotation(&axes, &a);
                    for p in [None, Some(&a[..]), Some(&[33.0, -20.0, 400.0][..])] {
                        let back = angles(q, &axes, p);
                        let e = quat_error(q, rotation(&axes, &back));
                        worst = worst.max(e);
                        assert!(e < 1e-12, "{axes:?} {a:?} -> {back:?}: error {e:e}");
                    }
                    let (x, y, z) = q.to_euler(glam_order(axes));
                    let g = DQuat::from_euler(glam_order(axes), x, y, z);
                    let i = [0.0, 1e-15, 1e-12, 1e-9, 1e-6, 1e-3, 1.0].iter().position(|&o| o == offset).unwrap();
                    worst_glam[i] = worst_glam[i].max(quat_error(q, g));
                }
            }
        }
    }
    // For the record (not a requirement on glam): its matrix path near the lock.
    eprintln!(
        "gimbal lock: worst component error {worst:e}; glam to_euler's at 0, 1e-15 ... 1 degree: {:?}",
        worst_glam.map(|e| format!("{e:.0e}"))
    );
}

#[test]
fn at_gimbal_lock_the_free_angles_follow_the_previous_frame() {
    // Tait-Bryan at +90, proper at 0: only a1 + a3 or a1 - a3 is fixed (which one
    // depends on the order); the other stays the previous frame's, so the outer angles
    // move as little as possible.
    for axes in all_orders() {
        let lock = if axes[0] == axes[2] { 0.0 } else { 90.0 };
        let q = rotation(&axes, &[40.0, lock, 25.0]);
        let previous = [50.0, lock, 10.0];
        let a = angles(q, &axes, Some(&previous));
        assert!(quat_error(q, rotation(&axes, &a)) < 1e-12);
        // One combination of (40, 25) is fixed; the other is the previous frame's.
        let fixed_sum = (a[0] + a[2] - 65.0).abs() < 1e-9;
        let fixed_diff = (a[0] - a[2] - 15.0).abs() < 1e-9;
        assert!(fixed_sum ^ fixed_diff, "{axes:?}: {a:?}");
        if fixed_sum {
            assert!((a[0] - a[2] - 40.0).abs() < 1e-9, "{axes:?}: {a:?}");
        } else {
            assert!((a[0] + a[2] - 60.0).abs() < 1e-9, "{axes:?}: {a:?}");
        }
        assert!((a[1] - lock).abs() < 1e-9);
        // Without a previous frame the two share it equally.
        let a = angles(q, &axes, None);
        assert!(quat_error(q, rotation(&axes, &a)) < 1e-12);
        assert!((a[0].abs() - a[2].abs()).abs() < 1e-9, "{axes:?}: {a:?}");
    }
}

#[test]
fn the_other_branch_and_whole_turns_are_chosen_when_nearer() {
    let mut rng = Rng(17);
    for axes in all_orders() {
        let proper = axes[0] == axes[2];
        for _ in 0..200 {
            let a = [rng.range(-170.0, 170.0), rng.range(10.0, 80.0), rng.range(-170.0, 170.0)];
            let q = rotation(&axes, &a);
            // The second branch, as documented, gives the same rotation.
            let other =
                if proper { [a[0] + 180.0, -a[1], a[2] + 180.0] } else { [a[0] + 180.0, 180.0 - a[1], a[2] + 180.0] };
            assert!(quat_error(q, rotation(&axes, &other)) < 1e-12, "{axes:?}: branch {other:?} of {a:?}");
            // Each branch, shifted by whole turns, is found from a previous frame near it.
            for target in [a, other] {
                let k = [rng.range(-3.0, 3.0).round(), rng.range(-3.0, 3.0).round(), rng.range(-3.0, 3.0).round()];
                let shifted: Vec<f64> = target.iter().zip(k).map(|(t, k)| t + 360.0 * k).collect();
                let previous: Vec<f64> = shifted.iter().map(|t| t + rng.range(-5.0, 5.0)).collect();
                let got = angles(q, &axes, Some(&previous));
                for (g, s) in got.iter().zip(&shifted) {
                    assert!((g - s).abs() < 1e-9, "{axes:?}: {got:?}, want {shifted:?}");
                }
            }
        }
    }
}

#[test]
fn without_previous_the_solution_nearest_zero() {
    // A 100-degree turn about the middle axis is (0, 100, 0), not (180, 80, 180).
    for axes in TAIT_BRYAN {
        let q = axis_rotation(axes[1], 100.0);
        let a = angles(q, &axes, None);
        assert!(a.iter().zip([0.0, 100.0, 0.0]).all(|(a, b)| (a - b).abs() < 1e-12), "{axes:?}: {a:?}");
    }
    // Exact zeros stay exact zeros (the usual unused channels of a file); for a proper
    // order a rotation about the outer axis is a gimbal lock, shared by the outer two.
    for axes in TAIT_BRYAN {
        let a = angles(axis_rotation(axes[0], 30.0), &axes, None);
        assert!((a[0] - 30.0).abs() < 1e-12 && a[1] == 0.0 && a[2] == 0.0, "{axes:?}: {a:?}");
    }
    for axes in PROPER {
        let a = angles(axis_rotation(axes[0], 30.0), &axes, None);
        assert!((a[0] - 15.0).abs() < 1e-12 && a[1] == 0.0 && (a[2] - 15.0).abs() < 1e-12, "{axes:?}: {a:?}");
    }
    assert_eq!(angles(DQuat::IDENTITY, &[Z, X, Y], None), [0.0, 0.0, 0.0]);
}

#[test]
fn the_sign_of_q_does_not_matter() {
    let mut rng = Rng(19);
    for axes in all_orders() {
        for _ in 0..200 {
            let q = rng.rotation();
            let p = [rng.range(-400.0, 400.0), rng.range(-400.0, 400.0), rng.range(-400.0, 400.0)];
            let (a, b) = (angles(q, &axes, Some(&p)), angles(-q, &axes, Some(&p)));
            assert!(a.iter().zip(&b).all(|(a, b)| (a - b).abs() < 1e-9), "{axes:?}: {a:?} vs {b:?}");
        }
    }
}

/// Walks `path` (frames of rotations) with each frame's previous angles, checks every
/// frame reproduces its rotation and returns the largest frame-to-frame step (degrees).
fn walk(axes: &[Axis], path: &[DQuat], first_previous: Option<&[f64]>) -> (f64, Vec<Vec<f64>>) {
    let mut out: Vec<Vec<f64>> = Vec::new();
    let mut largest: f64 = 0.0;
    for (f, &q) in path.iter().enumerate() {
        let previous = out.last().map(|p| &p[..]).or(first_previous);
        let a = angles(q, axes, previous);
        let e = quat_error(q, rotation(axes, &a));
        assert!(e < 1e-12, "{axes:?} frame {f}: error {e:e}");
        if let Some(p) = out.last() {
            largest = a.iter().zip(p).fold(largest, |m, (a, p)| m.max((a - p).abs()));
        }
        out.push(a);
    }
    (largest, out)
}

#[test]
fn continuous_along_a_path_across_180_and_through_gimbal_lock() {
    // Smooth angles: a1 crosses 180, a3 crosses -180 the other way, and the middle angle
    // passes through the lock (exactly at frame 100) to the other side, where the other
    // branch is the continuous one. At most 1.2 degrees of rotation per frame.
    for axes in all_orders() {
        let lock = if axes[0] == axes[2] { 0.0 } else { 90.0 };
        let generating: Vec<[f64; 3]> = (0..=200)
            .map(|f| f as f64)
            .map(|f| [150.0 + 0.4 * f, lock + 0.5 * (f - 100.0), -150.0 - 0.3 * f])
            .collect();
        let path: Vec<DQuat> = generating.iter().map(|a| rotation(&axes, a)).collect();
        for pair in path.windows(2) {
            assert!(distance(pair[0], pair[1]) < 2.0);
        }
        // Started on the generating angles, it follows them (but for the locked frame,
        // where only one combination of the outer angles is determined).
        let (largest, got) = walk(&axes, &path, Some(&generating[0]));
        assert!(largest < 1.0, "{axes:?}: step {largest}");
        for (f, (g, a)) in got.iter().zip(&generating).enumerate() {
            let tolerance = if f == 100 { 1.0 } else { 1e-6 };
            assert!(g.iter().zip(a).all(|(g, a)| (g - a).abs() < tolerance), "{axes:?} frame {f}: {g:?} vs {a:?}");
        }
        // From no previous frame: another branch or turn maybe, but as continuous.
        let (largest, _) = walk(&axes, &path, None);
        assert!(largest < 1.0, "{axes:?}: step {largest} from no previous frame");
    }
}

#[test]
fn continuous_along_a_turn_about_a_fixed_axis_near_gimbal_lock() {
    // For every order (e1 e2 e3, e3 = e1 for proper ones) the lock is where q e3 = +/-e1,
    // and the middle angle's distance from it is the angle between q e3 and the e1 line.
    // A whole turn at 1.5 degrees per frame about e2 (perpendicular to e1) carries q e3
    // round a cone of half-angle 70 degrees about e2: it passes 20 degrees from the lock,
    // where the outer angles turn fastest, and they wrap past 180.
    let unit = |a: Axis| {
        let mut v = DVec3::ZERO;
        v[a.index()] = 1.0;
        v
    };
    for axes in all_orders() {
        let (e1, e2, e3) = (unit(axes[0]), unit(axes[1]), unit(axes[2]));
        let side = (e3 - 0.5 * e1).reject_from(e2).normalize();
        let v0 = 70f64.to_radians().cos() * e2 + 70f64.to_radians().sin() * side;
        let start = DQuat::from_rotation_arc(e3, v0) * axis_rotation(axes[2], 35.0);
        let path: Vec<DQuat> =
            (0..=240).map(|f| DQuat::from_axis_angle(e2, (1.5 * f as f64).to_radians()) * start).collect();
        let (largest, got) = walk(&axes, &path, None);
        let closest = got
            .iter()
            .map(|a| {
                let m = a[1].rem_euclid(180.0); // the lock is at 0 or 90 modulo 180
                if axes[0] == axes[2] {
                    m.min(180.0 - m)
                } else {
                    (m - 90.0).abs()
                }
            })
            .fold(f64::INFINITY, f64::min);
        let span = |c: usize| {
            got.iter().map(|a| a[c]).fold(f64::NEG_INFINITY, f64::max)
                - got.iter().map(|a| a[c]).fold(f64::INFINITY, f64::min)
        };
        eprintln!(
            "{axes:?}: largest step {largest:.2}, closest to lock {closest:.2}, outer spans {:.0} {:.0}",
            span(0),
            span(2)
        );
        assert!((closest - 20.0).abs() < 0.1, "{axes:?}: closest {closest}");
        assert!(got.iter().any(|a| a[0].abs() > 180.0 || a[2].abs() > 180.0), "{axes:?}: no wrap past 180");
        assert!(largest < 10.0, "{axes:?}: step {largest}");
    }
}

#[test]
fn one_axis_is_the_twist() {
    let mut rng = Rng(23);
    for axis in [X, Y, Z] {
        // Exact: every angle, kept continuous with the previous frame across 180.
        for a in [0.0, 1e-9, 45.0, -179.0, 179.999, 180.0, 250.0, -720.5] {
            let q = axis_rotation(axis, a);
            let got = angles(q, &[axis], Some(&[a + 3.0]))[0];
            assert!((got - a).abs() < 1e-12, "{axis:?} {a}: {got}");
            assert!(quat_error(q, rotation(&[axis], &[got])) < 1e-12);
        }
        // Off-axis rotation of d degrees: the angle moves by at most d, the result is at
        // most d from q, and exactly d when the off-axis rotation is perpendicular.
        for _ in 0..500 {
            let a = rng.range(-180.0, 180.0);
            let d = rng.range(0.0, 5.0);
            let v = rng.unit_vector();
            let q = axis_rotation(axis, a) * DQuat::from_axis_angle(v, d.to_radians());
            let got = angles(q, &[axis], Some(&[a]))[0];
            assert!((got - a).abs() <= d + 1e-9, "{axis:?}: {got} for {a} off by {d}");
            assert!(distance(q, rotation(&[axis], &[got])) <= d + 1e-6);
            let mut perpendicular = DVec3::ZERO;
            perpendicular[(axis.index() + 1) % 3] = 1.0;
            let q = axis_rotation(axis, a) * DQuat::from_axis_angle(perpendicular, d.to_radians());
            let got = angles(q, &[axis], None)[0];
            assert!((got - a).abs() < 1e-9 && (distance(q, rotation(&[axis], &[got])) - d).abs() < 1e-6);
        }
    }
    // A half turn about a perpendicular axis has no twist: the previous angle stays.
    let q = axis_rotation(Y, 180.0);
    assert_eq!(angles(q, &[X], Some(&[12.5])), [12.5]);
    assert_eq!(angles(q, &[X], None), [0.0]);
}

#[test]
fn two_axes_are_the_closest_product() {
    let mut rng = Rng(29);
    let pairs = [[X, Y], [Y, X], [X, Z], [Z, X], [Y, Z], [Z, Y]];
    for axes in pairs {
        for _ in 0..1000 {
            let a = [rng.range(-180.0, 180.0), rng.range(-180.0, 180.0)];
            // Exact when q is such a product; whole turns follow the previous frame.
            let q = rotation(&axes, &a);
            let got = angles(q, &axes, Some(&a));
            assert!(got.iter().zip(a).all(|(g, a)| (g - a).abs() < 1e-9), "{axes:?}: {got:?} for {a:?}");
            let got = angles(q, &axes, None);
            assert!(quat_error(q, rotation(&axes, &got)) < 1e-12, "{axes:?}: {got:?} for {a:?}");
            // Off-axis rotation of d degrees: at most d from q, and no product nearby is
            // closer (a local check of the closed-form optimum).
            let d = rng.range(0.0, 5.0);
            let q = q * DQuat::from_axis_angle(rng.unit_vector(), d.to_radians());
            let got = angles(q, &axes, Some(&a));
            let best = distance(q, rotation(&axes, &got));
            assert!(best <= d + 1e-6, "{axes:?}: {best} > {d}");
            for (h1, h2) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0), (0.7, 0.7), (0.7, -0.7)] {
                let near = rotation(&axes, &[got[0] + 0.01 * h1, got[1] + 0.01 * h2]);
                assert!(q.dot(near).abs() <= q.dot(rotation(&axes, &got)).abs() + 1e-15);
            }
            // The angles themselves move little: an exact product is as far as can be
            // from the rotations where a1 + a2 or a1 - a2 is undetermined.
            let moved = got.iter().zip(a).fold(0.0f64, |m, (g, a)| m.max((g - a).abs()));
            assert!(moved <= 2.0 * d + 1e-9, "{axes:?}: moved {moved} for {d} at {a:?}");
        }
    }
    // A half turn about the diagonal of X and Y: every a1 - a2 fits as well; the
    // previous frame's is kept.
    let q = DQuat::from_axis_angle(DVec3::new(1.0, 1.0, 0.0).normalize(), std::f64::consts::PI);
    let got = angles(q, &[X, Y], Some(&[100.0, 30.0]));
    let best = distance(q, rotation(&[X, Y], &got));
    assert!((got[0] - got[1] - 70.0).abs() < 1e-9, "{got:?}");
    assert!((best - distance(q, rotation(&[X, Y], &[90.0, 90.0]))).abs() < 1e-9);
}

#[test]
fn consecutive_repeats_and_extra_channels() {
    // X X: one rotation, on the first channel (continuous with the run's previous sum).
    let q = axis_rotation(X, 35.0);
    assert!((angles(q, &[X, X], None)[0] - 35.0).abs() < 1e-12);
    let got = angles(q, &[X, X], Some(&[300.0, 60.0]));
    assert!((got[0] - 395.0).abs() < 1e-12 && got[1] == 0.0, "{got:?}");
    // X X Y and Z Y Y: the two distinct axes fitted, the repeat 0.
    let q = rotation(&[X, Y], &[30.0, 20.0]);
    let got = angles(q, &[X, X, Y], None);
    assert!((got[0] - 30.0).abs() < 1e-12 && got[1] == 0.0 && (got[2] - 20.0).abs() < 1e-12, "{got:?}");
    let q = rotation(&[Z, Y], &[-70.0, 10.0]);
    let got = angles(q, &[Z, Y, Y], None);
    assert!((got[0] + 70.0).abs() < 1e-12 && (got[1] - 10.0).abs() < 1e-12 && got[2] == 0.0, "{got:?}");
    // More than three rotations: the first three fitted exactly, the rest 0.
    let mut rng = Rng(31);
    let q = rng.rotation();
    let axes = [Y, X, Z, X, Y];
    let got = angles(q, &axes, None);
    assert!(quat_error(q, rotation(&axes, &got)) < 1e-12 && got[3] == 0.0 && got[4] == 0.0, "{got:?}");
    // No rotation channel: nothing.
    let mut none: [f64; 0] = [];
    bvh_angles(q, &[], None, &mut none);
}
