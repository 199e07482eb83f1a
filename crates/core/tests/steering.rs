//! Steering (docs/player.md#steering) on a fitted walk: heading steps reached without
//! overshoot and without a jerk, a circle at a turn rate, a path of straight stretches
//! and arcs, slowing for a bend too tight, the lean into the turn, frame-rate
//! independence and determinism; the rules of the direction controls, their script
//! events and the path file.

mod support;

use cpgmotion_core::error::Error;
use cpgmotion_core::fit::{fit, FitOptions, Silent};
use cpgmotion_core::mocap::bvh;
use cpgmotion_core::mocap::roles::{assign_roles, Role};
use cpgmotion_core::model::Model;
use cpgmotion_core::player::controls::{path_points, Action, Noise, MAX_PATH_POINTS};
use cpgmotion_core::player::script::Script;
use cpgmotion_core::player::steering::LEAN_GAIN;
use cpgmotion_core::player::Player;
use cpgmotion_core::{parse_path_csv, MAX_PATH_FILE_BYTES};
use glam::{DQuat, DVec3};
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Metres per unit of the CMU clips.
const METRES: f64 = 0.056444;
const FPS: f64 = 120.0;

fn walk() -> &'static Model {
    static WALK: OnceLock<Model> = OnceLock::new();
    WALK.get_or_init(|| {
        let path = support::mocap_dir().join("walk/cmu_05_01_walk.bvh");
        let motion = bvh::read(&std::fs::read(path).unwrap()).unwrap();
        fit(&motion, assign_roles(&motion), &FitOptions::default(), &mut Silent).unwrap()
    })
}

/// What a take gave per frame: the travel joint's position (world: the CMU root) and
/// rotation, every joint's rotation, the heading read-out (deg).
#[derive(Default)]
struct Take {
    positions: Vec<DVec3>,
    travel: Vec<DQuat>,
    rotations: Vec<Vec<DQuat>>,
    headings: Vec<f64>,
}

fn play(p: &mut Player, seconds: f64, take: &mut Take) {
    let j = p.model().travel_joint;
    for _ in 0..(seconds * FPS).round() as usize {
        p.advance(1.0 / FPS).unwrap();
        take.positions.push(p.root_position(0));
        take.travel.push(p.rotations(0)[j]);
        take.rotations.push(p.rotations(0).to_vec());
        take.headings.push(p.heading(0));
    }
}

/// Frames in one cycle.
fn cycle_frames(m: &Model) -> usize {
    (m.network_period * FPS).round() as usize
}

/// Positions on the ground (x, z), each the mean over the cycle centred on it (the
/// gait's sway and yaw wiggle averaged out); the ends, where no whole cycle is centred,
/// are left out (index i of the result is frame i + n / 2).
fn cycle_means(positions: &[DVec3], n: usize) -> Vec<[f64; 2]> {
    positions
        .windows(n)
        .map(|w| {
            let s = w.iter().fold(DVec3::ZERO, |a, p| a + *p) / n as f64;
            [s.x, s.z]
        })
        .collect()
}

/// The direction of the displacement over each cycle ending at each frame from `n` on, deg.
fn courses(positions: &[DVec3], n: usize) -> Vec<f64> {
    (n..positions.len())
        .map(|i| {
            let d = positions[i] - positions[i - n];
            d.x.atan2(d.z).to_degrees()
        })
        .collect()
}

/// `a` wrapped into (-180, 180], deg.
fn wrap_degrees(a: f64) -> f64 {
    let w = (a + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 {
        180.0
    } else {
        w
    }
}

/// `angles` (deg) relative to `from`, unwrapped (continuous from frame to frame).
fn unwrapped(angles: &[f64], from: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(angles.len());
    let mut last = 0.0;
    for &a in angles {
        let x = last + wrap_degrees(a - from - last);
        out.push(x);
        last = x;
    }
    out
}

/// A walk played straight for `seconds`: the player and its take.
fn walking(seconds: f64) -> (Player, Take) {
    let mut p = Player::new(walk(), None, 1, 0).unwrap();
    let mut take = Take::default();
    play(&mut p, seconds, &mut take);
    (p, take)
}

/// Mean forward speed of `take`'s last `cycles` cycles, file units/s.
fn speed(take: &Take, n: usize, cycles: usize) -> f64 {
    let k = take.positions.len();
    let d = take.positions[k - 1] - take.positions[k - 1 - cycles * n];
    (d.x * d.x + d.z * d.z).sqrt() * FPS / (cycles * n) as f64
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn heading_steps_are_reached_without_overshoot_or_a_jerk() {
    let m = walk();
    let n = cycle_frames(m);
    for step in [45.0, 90.0, 180.0] {
        let (mut p, mut take) = walking(4.0 * m.network_period);
        let change = take.positions.len();
        let before = *courses(&take.positions, n).last().unwrap();
        let target = wrap_degrees(before + step);
        p.apply(0, &Action::Heading { degrees: target }).unwrap();
        play(&mut p, 8.0, &mut take);
        // The course measured: the direction of the root's displacement over each cycle.
        let measured = unwrapped(&courses(&take.positions[change - n..], n), before);
        let read = unwrapped(&take.headings[change..], before);
        // A half turn goes either way: the way it went.
        let way = read[read.len() - 1].signum();
        assert!(step == 180.0 || way == 1.0, "{step}: turned the wrong way");
        let overshoot = measured.iter().map(|x| way * x).fold(f64::MIN, f64::max) - step;
        let read_overshoot = read.iter().map(|x| way * x).fold(f64::MIN, f64::max) - step;
        let tail = &measured[measured.len() - 2 * n..];
        let settled = tail.iter().sum::<f64>() / tail.len() as f64;
        let reached = read.iter().position(|x| (way * x - step).abs() < 1.0).unwrap() as f64 / FPS;
        // Peak angular jerk of every joint (the root's heading and lean included): before,
        // during the turn and its 2 cycles after, and after it.
        let velocities = support::angular_velocities(&take.rotations, FPS);
        let turn_end = change + ((reached + 2.0 * m.network_period) * FPS) as usize;
        let steady = support::peak_second_difference(&velocities, FPS, change - 2 * n, change);
        let turning = support::peak_second_difference(&velocities, FPS, change, turn_end);
        let after = support::peak_second_difference(&velocities, FPS, turn_end, velocities.len());
        eprintln!(
            "step {step}: heading read-out within 1 deg after {reached:.2} s, overshoot {read_overshoot:.3} deg; \
             measured course overshoot {overshoot:.2} deg, settled {:.2} deg off; peak jerk {steady:.0} before, \
             {turning:.0} turning, {after:.0} after (rad/s^3)",
            way * settled - step
        );
        assert!(overshoot <= 5.0, "{step}: the course overshoots by {overshoot:.2} deg");
        assert!(read_overshoot <= 5.0, "{step}: the heading overshoots by {read_overshoot:.2} deg");
        assert!((way * settled - step).abs() <= 2.0, "{step}: the course settles {settled:.2} deg from the start");
        assert!((way * read[read.len() - 1] - step).abs() < 0.1, "{step}: the heading is not reached");
        assert!(turning <= 2.0 * steady.max(after), "{step}: jerk {turning:.0} against {steady:.0} / {after:.0}");
    }
}

/// The circle through `points` (x, z) by least squares (Kasa): centre and radius.
fn fit_circle(points: &[[f64; 2]]) -> ([f64; 2], f64) {
    // x^2 + z^2 = 2 a x + 2 b z + c, solved by the normal equations.
    let mut ata = [[0.0; 3]; 3];
    let mut atb = [0.0; 3];
    for &[x, z] in points {
        let row = [2.0 * x, 2.0 * z, 1.0];
        for i in 0..3 {
            for j in 0..3 {
                ata[i][j] += row[i] * row[j];
            }
            atb[i] += row[i] * (x * x + z * z);
        }
    }
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(ata);
    let solve = |k: usize| {
        let mut m = ata;
        for i in 0..3 {
            m[i][k] = atb[i];
        }
        det(m) / d
    };
    let (a, b, c) = (solve(0), solve(1), solve(2));
    ([a, b], (c + a * a + b * b).sqrt())
}

/// The travel joint's lean toward the side a positive turn turns to, deg, per frame: its
/// up axis's tilt along the normal (cos h, -sin h) of the heading h read out.
fn lean_toward_turn(take: &Take) -> Vec<f64> {
    take.travel
        .iter()
        .zip(&take.headings)
        .map(|(q, h)| {
            let up = *q * DVec3::Y;
            let h = h.to_radians();
            (up.x * h.cos() - up.z * h.sin()).asin().to_degrees()
        })
        .collect()
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn a_turn_rate_of_speed_over_radius_walks_a_circle_of_that_radius_leaning_in() {
    let m = walk();
    let n = cycle_frames(m);
    let (mut p, take) = walking(6.0 * m.network_period);
    let v = speed(&take, n, 4) * METRES;
    let radius = 2.0;
    let omega = v / radius;
    let straight_lean = lean_toward_turn(&take);
    let straight_lean = straight_lean.iter().sum::<f64>() / straight_lean.len() as f64;
    p.apply(0, &Action::TurnRate { degrees_per_second: omega.to_degrees() }).unwrap();
    play(&mut p, 4.0, &mut Take::default());
    let mut circle = Take::default();
    let lap = 2.0 * PI / omega;
    play(&mut p, lap, &mut circle);
    let ground: Vec<[f64; 2]> = circle.positions.iter().map(|p| [p.x * METRES, p.z * METRES]).collect();
    let (centre, r) = fit_circle(&ground);
    let spread = ground.iter().map(|g| ((g[0] - centre[0]).hypot(g[1] - centre[1]) - r).abs()).fold(0.0, f64::max);
    let lean = lean_toward_turn(&circle);
    let lean = lean.iter().sum::<f64>() / lean.len() as f64 - straight_lean;
    let expected = (LEAN_GAIN * v * omega / 9.81).atan().to_degrees();
    eprintln!(
        "circle at {v:.3} m/s, {:.2} deg/s: radius {r:.4} m (asked {radius}), the root within {spread:.3} m of it; \
         lean {lean:.2} deg into the turn (atan(k v omega / g) = {expected:.2}, k = {LEAN_GAIN})",
        omega.to_degrees()
    );
    assert!((r - radius).abs() < 0.03 * radius, "radius {r:.3} m");
    assert!((lean - expected).abs() < 0.15 * expected, "lean {lean:.2} deg against {expected:.2}");
}

/// A path drawn by a turtle: straight stretches and arcs, sampled every 5 cm, with its
/// waypoints (each stretch's and arc's ends and middle), in metres.
struct Turtle {
    at: [f64; 2],
    heading: f64,
    points: Vec<[f64; 2]>,
    waypoints: Vec<[f64; 2]>,
    /// Each straight stretch: the indices in `points` of its first and last point.
    straights: Vec<(usize, usize)>,
}

const SAMPLE: f64 = 0.05;

impl Turtle {
    fn new(at: [f64; 2], heading: f64) -> Turtle {
        Turtle { at, heading, points: vec![at], waypoints: vec![at], straights: Vec::new() }
    }

    fn straight(&mut self, length: f64) -> &mut Turtle {
        let (start, first) = (self.at, self.points.len() - 1);
        let k = (length / SAMPLE).round() as usize;
        for i in 1..=k {
            let d = length * i as f64 / k as f64;
            self.points.push([start[0] + d * self.heading.sin(), start[1] + d * self.heading.cos()]);
            if i == k / 2 {
                self.waypoints.push(*self.points.last().unwrap());
            }
        }
        self.at = *self.points.last().unwrap();
        self.waypoints.push(self.at);
        self.straights.push((first, self.points.len() - 1));
        self
    }

    /// An arc of `radius` m turning by `angle` rad (positive: the heading grows).
    fn arc(&mut self, radius: f64, angle: f64) -> &mut Turtle {
        let k = (radius * angle.abs() / SAMPLE).round() as usize;
        let step = angle / k as f64;
        for i in 1..=k {
            // The chord of each step, along its middle heading.
            let chord = 2.0 * radius * (0.5 * step.abs()).sin();
            let h = self.heading + 0.5 * step;
            self.at = [self.at[0] + chord * h.sin(), self.at[1] + chord * h.cos()];
            self.heading += step;
            self.points.push(self.at);
            if i == k / 2 {
                self.waypoints.push(self.at);
            }
        }
        self.waypoints.push(self.at);
        self
    }
}

/// Distance from `p` to segment `a`-`b`.
fn to_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dz) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dz) / (dx * dx + dz * dz)).clamp(0.0, 1.0);
    (a[0] + t * dx - p[0]).hypot(a[1] + t * dz - p[1])
}

/// The walk's course (deg) and where it is on the ground (m: the mean over its last
/// cycle, half a cycle on) after walking straight for four cycles, its speed (m/s), and
/// the player.
fn start_of_path() -> (Player, f64, [f64; 2], f64) {
    let m = walk();
    let n = cycle_frames(m);
    let (p, take) = walking(4.0 * m.network_period);
    let course = *courses(&take.positions, n).last().unwrap();
    let k = take.positions.len();
    let mean = cycle_means(&take.positions[k - n..], n)[0];
    let (v, h) = (speed(&take, n, 1), course.to_radians());
    let half = 0.5 * v * m.network_period;
    let at = [(mean[0] + half * h.sin()) * METRES, (mean[1] + half * h.cos()) * METRES];
    (p, course, at, v * METRES)
}

/// The walk's speed range (speed factors).
fn walk_speed_range() -> (f64, f64) {
    Player::new(walk(), None, 1, 0).unwrap().speed_range()
}

fn in_file_units(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    points.iter().map(|p| [p[0] / METRES, p[1] / METRES]).collect()
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn a_path_of_straight_stretches_and_arcs_is_followed_within_centimetres() {
    let m = walk();
    let n = cycle_frames(m);
    let (mut p, course, at, _) = start_of_path();
    // Straight stretches joined by arcs of 1 to 1.5 m turning both ways.
    let mut turtle = Turtle::new(at, course.to_radians());
    turtle
        .straight(3.0)
        .arc(1.0, 0.5 * PI)
        .straight(2.5)
        .arc(1.5, -0.5 * PI)
        .straight(2.5)
        .arc(1.0, 2.0 * PI / 3.0)
        .straight(4.0);
    p.apply(0, &Action::Path { points: in_file_units(&turtle.points), looped: false }).unwrap();
    let mut take = Take::default();
    play(&mut p, 21.0, &mut take);
    let ground: Vec<[f64; 2]> = take.positions.iter().map(|p| [p.x * METRES, p.z * METRES]).collect();
    let means: Vec<[f64; 2]> = cycle_means(&take.positions, n).iter().map(|p| [p[0] * METRES, p[1] * METRES]).collect();
    // The nearest segment of the path to `q`: (its index, the distance).
    let nearest = |q: [f64; 2]| {
        turtle
            .points
            .windows(2)
            .map(|w| to_segment(q, w[0], w[1]))
            .enumerate()
            .fold((0, f64::INFINITY), |best, (i, d)| if d < best.1 { (i, d) } else { best })
    };
    // On each straight stretch from 1.5 m after its start (the first: from its start) to
    // half a metre before its end (where the cycle mean, half a metre either way, reaches
    // into the arc after): the lateral error of the cycle-mean position, and of the root.
    let (settle, before) = ((1.5 / SAMPLE).round() as usize, (0.5 / SAMPLE).round() as usize);
    let on_straight = |i: usize| {
        turtle
            .straights
            .iter()
            .enumerate()
            .any(|(k, &(a, b))| i >= a + if k == 0 { 0 } else { settle } && i + before < b)
    };
    // (Up to the end: beyond it every point is nearest the last segment.)
    let last_segment = turtle.points.len() - 2;
    let lateral = |qs: &[[f64; 2]]| {
        qs.iter()
            .map(|q| nearest(*q))
            .filter(|&(i, _)| on_straight(i) && i < last_segment)
            .map(|(_, d)| d)
            .fold(0.0, f64::max)
    };
    let worst = (lateral(&means), lateral(&ground));
    let passed: Vec<f64> = turtle
        .waypoints
        .iter()
        .map(|w| ground.iter().map(|q| (q[0] - w[0]).hypot(q[1] - w[1])).fold(f64::INFINITY, f64::min))
        .collect();
    let curved = means.iter().map(|q| nearest(*q)).filter(|&(i, _)| i < last_segment);
    let anywhere = curved.map(|(_, d)| d).fold(0.0, f64::max);
    eprintln!(
        "path: lateral error on the straight stretches {:.1} cm (cycle mean; the root itself {:.1} cm), \
         anywhere before the end {:.1} cm; waypoints passed within {:.1?} cm",
        100.0 * worst.0,
        100.0 * worst.1,
        100.0 * anywhere,
        passed.iter().map(|d| 100.0 * d).collect::<Vec<_>>()
    );
    assert!(worst.0 < 0.05, "lateral error {:.3} m on a straight stretch", worst.0);
    assert!(passed.iter().all(|&d| d < 0.10), "a waypoint missed: {passed:.3?} m");
    let end = turtle.points[turtle.points.len() - 1];
    // Past the end it goes on along the last stretch: on its line, beyond its end.
    let (a, b) = (turtle.points[turtle.points.len() - 2], end);
    let (ux, uz) = ((b[0] - a[0]) / SAMPLE, (b[1] - a[1]) / SAMPLE);
    let mean = means[means.len() - 1];
    let (along, across) =
        ((mean[0] - end[0]) * ux + (mean[1] - end[1]) * uz, (mean[0] - end[0]) * uz - (mean[1] - end[1]) * ux);
    eprintln!("past the end: {along:.2} m on, {:.1} cm off the line", 100.0 * across);
    assert!(along > 0.5 && across.abs() < 0.05, "past the end: {along:.2} m on, {across:.3} m off its line");
}

/// The slowest speed factor of the gait following `points` (m) for `seconds` s: the
/// fitted period over the longest time between rising crossings of the left hip's
/// flexion through its mean. (The root's own speed is less in a tight turn: leaning in,
/// the pelvis takes a tighter line than the feet.)
fn slowest_on_path(points: Vec<[f64; 2]>, seconds: f64) -> f64 {
    let m = walk();
    let (mut p, _, _, _) = start_of_path();
    p.apply(0, &Action::Path { points: in_file_units(&points), looped: false }).unwrap();
    let c = m.role_channel(Role::HipL).unwrap();
    let hip: Vec<f64> = (0..(seconds * FPS) as usize)
        .map(|_| {
            p.advance(1.0 / FPS).unwrap();
            p.outputs(0)[c]
        })
        .collect();
    let mean = hip.iter().sum::<f64>() / hip.len() as f64;
    let rising: Vec<usize> = (1..hip.len()).filter(|&i| hip[i - 1] < mean && hip[i] >= mean).collect();
    let longest = rising.windows(2).map(|w| w[1] - w[0]).max().unwrap() as f64 / FPS;
    m.network_period / longest
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn a_bend_too_tight_slows_the_walk_and_a_wide_one_does_not() {
    let (_, course, at, _) = start_of_path();
    let lowest = walk_speed_range().0;
    let h = course.to_radians();
    // A hairpin: 5 m, a corner of 150 degrees, 5 m back.
    let corner = [at[0] + 5.0 * h.sin(), at[1] + 5.0 * h.cos()];
    let back = h + 150f64.to_radians();
    let hairpin = vec![at, corner, [corner[0] + 5.0 * back.sin(), corner[1] + 5.0 * back.cos()]];
    let slowest = slowest_on_path(hairpin, 12.0);
    let mut wide = Turtle::new(at, h);
    wide.straight(2.0).arc(3.0, 0.5 * PI).straight(3.0);
    let wide_slowest = slowest_on_path(wide.points, 10.0);
    eprintln!(
        "slowest speed factor of the gait: {slowest:.3} at a hairpin (the speed range's lowest {lowest:.3}); \
         {wide_slowest:.3} on an arc of 3 m"
    );
    assert!(slowest < 0.8, "the hairpin does not slow the walk: {slowest:.3}");
    assert!(slowest > 0.95 * lowest, "slower than the speed range allows: {slowest:.3}");
    assert!(wide_slowest > 0.97, "a wide bend slows the walk: {wide_slowest:.3}");
}

/// A steered take at `fps`: a heading step at 1 s, a path at 4 s, noise; the root
/// position and every rotation at each 1/30 s.
fn steered(fps: f64, seed: u64) -> Vec<(DVec3, Vec<DQuat>)> {
    let mut p = Player::new(walk(), None, 1, seed).unwrap();
    p.apply(0, &Action::Noise(Noise::Scale(0.5))).unwrap();
    let per = (fps / 30.0).round() as usize;
    let mut out = Vec::new();
    for frame in 0..(8.0 * fps) as usize {
        if frame == fps as usize {
            p.apply(0, &Action::Heading { degrees: 70.0 }).unwrap();
        }
        if frame == 4 * fps as usize {
            let at = p.root_position(0);
            let points = vec![[at.x, at.z], [at.x + 30.0, at.z + 10.0], [at.x + 40.0, at.z - 30.0]];
            p.apply(0, &Action::Path { points, looped: true }).unwrap();
        }
        p.advance(1.0 / fps).unwrap();
        if (frame + 1) % per == 0 {
            out.push((p.root_position(0), p.rotations(0).to_vec()));
        }
    }
    out
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn steering_is_frame_rate_independent_and_deterministic() {
    let (a, b) = (steered(30.0, 1), steered(60.0, 1));
    assert_eq!(a.len(), b.len());
    let mut worst = (0.0f64, 0.0f64);
    for ((pa, ra), (pb, rb)) in a.iter().zip(&b) {
        worst.0 = worst.0.max((*pa - *pb).length());
        for (x, y) in ra.iter().zip(rb) {
            worst.1 = worst.1.max((*x - *y).length());
        }
    }
    eprintln!("30 against 60 fps: root within {:.1e} units, rotations within {:.1e} (quaternion)", worst.0, worst.1);
    assert!(worst.0 < 1e-9 && worst.1 < 1e-9, "30 and 60 fps differ: {worst:?}");
    let again = steered(60.0, 1);
    let same = b.iter().zip(&again).all(|(x, y)| {
        x.0.to_array().map(f64::to_bits) == y.0.to_array().map(f64::to_bits)
            && x.1.iter().zip(&y.1).all(|(q, r)| q.to_array().map(f64::to_bits) == r.to_array().map(f64::to_bits))
    });
    assert!(same, "the same seed gives other bits");
    assert_ne!(steered(60.0, 2).last().unwrap().0, b.last().unwrap().0, "another seed gives the same take");
}

#[test]
fn direction_controls_are_checked() {
    let network = humanoid();
    let check = |a: Action| a.check(&network).map_err(|e| e.to_string());
    assert!(check(Action::Heading { degrees: -270.0 }).is_ok());
    assert!(check(Action::TurnRate { degrees_per_second: 120.0 }).is_ok());
    for (action, message) in [
        (Action::Heading { degrees: f64::NAN }, "invalid heading: NaN"),
        (Action::Heading { degrees: 400.0 }, "invalid heading: 400"),
        (Action::TurnRate { degrees_per_second: f64::INFINITY }, "invalid turn_rate: inf"),
        (Action::TurnRate { degrees_per_second: -121.0 }, "invalid turn_rate: -121"),
        (Action::Path { points: vec![], looped: false }, "a path needs at least 2 distinct points (x, z), got none"),
        (Action::Path { points: vec![[1.0, 2.0]], looped: false }, "got 1 distinct"),
        (Action::Path { points: vec![[1.0, 2.0]; 5], looped: true }, "got 1 distinct"),
        (Action::Path { points: vec![[0.0, 0.0], [1.0, f64::NAN]], looped: false }, "path point 2 has coordinate NaN"),
        (Action::Path { points: vec![[0.0, 0.0], [1e10, 0.0]], looped: false }, "path point 2 has coordinate"),
        (Action::Path { points: vec![[0.0, 1.0]; MAX_PATH_POINTS + 1], looped: false }, "at most 100000"),
    ] {
        let e = check(action).unwrap_err();
        assert!(e.contains(message), "{e}");
        assert!(!e.contains('\n'));
    }
    // Consecutive duplicates are dropped, a point met again later is kept.
    let kept = path_points(&[[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 0.0]]).unwrap();
    assert_eq!(kept, vec![[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]);
}

fn humanoid() -> cpgmotion_core::cpg::NetworkParams {
    cpgmotion_core::cpg::NetworkParams::humanoid(cpgmotion_core::cpg::DEFAULT_STIFFNESS)
}

/// The script's error as `LINE: message`.
fn script_error(text: &str) -> String {
    match Script::parse(text, &humanoid()).unwrap_err() {
        Error::Parse { line, message } => format!("{line}: {message}"),
        e => panic!("not a parse error: {e}"),
    }
}

#[test]
fn scripts_steer_by_heading_turn_rate_and_path() {
    let text = "[[event]]\ntime = 1\nheading = 90\n\n[[event]]\ntime = 2\nturn_rate = -30.5\n\n\
                [[event]]\ntime = 3\npath = [\n  [0, 0],\n  [10.5, 0],\n  [10.5, 10],\n]\nloop = true\n\n\
                [[event]]\ntime = 4\npath = [[1, 1], [2, 2]]\n";
    let script = Script::parse(text, &humanoid()).unwrap();
    let actions: Vec<Action> = script.events.into_iter().map(|e| e.action).collect();
    assert_eq!(
        actions,
        vec![
            Action::Heading { degrees: 90.0 },
            Action::TurnRate { degrees_per_second: -30.5 },
            Action::Path { points: vec![[0.0, 0.0], [10.5, 0.0], [10.5, 10.0]], looped: true },
            Action::Path { points: vec![[1.0, 1.0], [2.0, 2.0]], looped: false },
        ]
    );
    for (text, expected) in [
        ("[[event]]\ntime = 1\nheading = nan\n", "3: invalid heading: NaN"),
        ("[[event]]\ntime = 1\nturn_rate = 200\n", "3: invalid turn_rate: 200"),
        ("[[event]]\ntime = 1\nspeed = 1\nloop = true\n", "4: `loop` is not allowed on `speed` (only on `path`)"),
        ("[[event]]\ntime = 1\npath = [[0, 0], [1, 0]]\nloop = 1\n", "4: `loop` must be true or false, not an integer"),
        ("[[event]]\ntime = 1\npath = [[0, 0], [1, 0]]\nramp = 1\n", "4: `ramp` is not allowed on `path`"),
        ("[[event]]\ntime = 1\npath = \"route.csv\"\n", "3: `path` must be an array of [x, z] points"),
        (
            "[[event]]\ntime = 1\npath = [\n  [0, 0],\n  [1, 0, 2],\n]\n",
            "5: each `path` point must be an array of two numbers [x, z], not an array of 3",
        ),
        ("[[event]]\ntime = 1\npath = [\n  [0, 0],\n  [1, nan],\n]\n", "5: path point 2 has coordinate NaN"),
        ("[[event]]\ntime = 1\npath = [\n  [0, 0],\n  [\"a\", 1],\n]\n", "5: `path x` must be a number, not a string"),
        (
            "[[event]]\ntime = 1\npath = [[3, 4], [3, 4]]\n",
            "3: a path needs at least 2 distinct points (x, z), got 1 distinct",
        ),
        ("[[event]]\ntime = 1\npath = []\n", "3: a path needs at least 2 distinct points (x, z), got none"),
        ("[[event]]\ntime = 1\nheading = 10\nturn_rate = 5\n", "4: event has two actions, `heading` and `turn_rate`"),
    ] {
        let e = script_error(text);
        assert!(e.starts_with(expected), "{e:?} should start with {expected:?}");
        assert!(!e.contains('\n'), "{e:?}");
    }
}

/// The path file's error as `LINE: message`.
fn csv_error(bytes: &[u8]) -> String {
    match parse_path_csv(bytes).unwrap_err() {
        Error::Parse { line, message } => format!("{line}: {message}"),
        e => panic!("not a parse error: {e}"),
    }
}

#[test]
fn path_files_are_read_with_a_header_and_refused_in_one_line() {
    let points = parse_path_csv(b"x,z\r\n0,0\r\n\r\n 10.5 , -2\r\n10.5,-2\r\n1e1,3\n").unwrap();
    assert_eq!(points, vec![[0.0, 0.0], [10.5, -2.0], [10.0, 3.0]]);
    assert_eq!(parse_path_csv(b"0,0\n1,1").unwrap(), vec![[0.0, 0.0], [1.0, 1.0]]);
    let big = "0,0\n".repeat(MAX_PATH_FILE_BYTES / 4 + 1);
    let many: String = (0..=MAX_PATH_POINTS).map(|i| format!("{i},0\n")).collect();
    for (bytes, expected) in [
        (&b""[..], "1: no points"),
        (b"x,z\n\n", "1: no points"),
        (b"0,0\n", "1: a path needs at least 2 distinct points (x, z), got 1 distinct"),
        (b"0,0\n0,0\n\n", "2: a path needs at least 2 distinct points"),
        (b"0,0\nnan,1\n", "2: path point 2 has coordinate NaN"),
        (b"0,0\n1,inf\n", "2: path point 2 has coordinate inf"),
        (b"0,0\n1,1e300\n", "2: path point 2 has coordinate 1e300"),
        (b"0,0\n1,abc\n", "2: z `abc` is not a number"),
        (b"x,z\ny,w\n", "2: x `y` is not a number"),
        (b"0,0\n1,2,3\n", "2: expected two values x,z separated by a comma, found 3 in `1,2,3`"),
        (b"0;0\n1;2\n", "1: expected two values x,z separated by a comma, found 1"),
        (b"HIERARCHY\nROOT Hips\n{\n", "1: expected two values x,z separated by a comma, found 1 in `HIERARCHY`"),
        (b"0,0\n1,1\n\x89PNG\x00\x01", "3: not a text file (a NUL byte)"),
        (b"0,0\n\xff\xfe1,1\n", "2: not a text file (invalid UTF-8)"),
        (big.as_bytes(), "1: path file is"),
        (many.as_bytes(), "100001: more than 100000 points"),
    ] {
        let e = csv_error(bytes);
        assert!(e.starts_with(expected), "{e:?} should start with {expected:?}");
        assert!(!e.contains('\n'), "{e:?}");
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn a_loop_closed_by_hand_and_a_two_point_loop_play_finite() {
    let mut p = Player::new(walk(), None, 2, 0).unwrap();
    let at = p.root_position(0);
    let square = vec![[at.x, at.z], [at.x + 40.0, at.z], [at.x + 40.0, at.z + 40.0], [at.x, at.z]];
    p.apply(0, &Action::Path { points: square, looped: true }).unwrap();
    p.apply(1, &Action::Path { points: vec![[at.x, at.z], [at.x + 40.0, at.z]], looped: true }).unwrap();
    p.advance(20.0).unwrap();
    for ch in 0..2 {
        assert!(p.root_position(ch).is_finite() && p.heading(ch).is_finite(), "character {ch}");
        assert!(p.rotations(ch).iter().all(|q| q.is_finite()));
    }
}
