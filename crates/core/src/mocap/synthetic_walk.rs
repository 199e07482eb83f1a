//! The project's own demo clip: a deterministic, seeded walk on a CMU-MotionBuilder-like
//! skeleton, made from textbook gait curves (the repository ships no third-party capture:
//! real clips are read from ../shared/mocap).
//!
//! Conventions: metres, degrees (as in BVH), Y up, walking along +Z with the character's
//! left on +X (left = up x forward, as the roles code measures it). The rest pose stands
//! with the arms hanging (not a T-pose), so every sagittal rotation is an X rotation.
//!
//! How the clip is made:
//! 1. **Phase.** The left heel strikes at phase 0; the right side runs half a cycle later.
//!    Every cycle gets its own period and amplitude gains (seeded jitter; the periods are
//!    rescaled so that the clip's cycles last exactly cycles x period). Both are blended
//!    smoothly from cycle to cycle, and the phase integrates the instantaneous frequency,
//!    so nothing jumps.
//! 2. **Joint angles.** Each curve is a table of 20 values over the cycle (textbook
//!    shapes), reduced to its first 6 harmonics: a smooth periodic function of the phase.
//!    Trunk curves keep only the harmonics a left-right symmetric gait allows. A little
//!    slow noise (two seeded sinusoids per curve) is added to the trunk and arms.
//! 3. **Root.** Height and horizontal travel are not curves of their own but follow from
//!    the legs, so the feet neither sink nor skate: every frame the root is placed so the
//!    lowest sole point touches the ground (y = 0), and it moves horizontally by what the
//!    sole points in contact move back relative to it. The vertical bob at twice the gait
//!    frequency (about 3.5 cm), the lateral sway at the gait frequency (about 4.5 cm) and
//!    the speed (a stride of about 1.45 m per period) come out of the curves.
//!
//! Everything transcendental goes through [`crate::math`] and the generator is a
//! hand-written splitmix64, so the same options give the same bits on every target.

use crate::error::{Error, Result};
use crate::math;
use crate::mocap::kinematics::world_transforms;
use crate::mocap::motion::{Axis, Channel, Joint, Motion, Skeleton};
use crate::random::SplitMix64;
use glam::DVec3;
use std::f64::consts::{PI, TAU};

// ---------------------------------------------------------------------------------------
// Options

/// Options of [`synthetic_walk`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkOptions {
    /// Seed of the cycle-to-cycle variation and the noise.
    pub seed: u64,
    /// Gait cycles (strides) in the clip, 1 to 1000.
    pub cycles: usize,
    /// Mean duration of a gait cycle (one stride: two steps), s, 0.5 to 3.
    pub period: f64,
    /// Frames per second, 10 to 1000.
    pub fps: f64,
    /// Relative cycle-to-cycle variation of the period and of the amplitudes (each cycle
    /// draws uniformly within +/- this), and the scale of the noise; 0 to 0.1. With 0
    /// every cycle is the same; above about 0.06 some heel strikes jolt the pace, and
    /// beyond 0.1 the swinging foot may graze the ground.
    pub variation: f64,
}

impl Default for WalkOptions {
    fn default() -> Self {
        WalkOptions { seed: 1, cycles: 6, period: 1.1, fps: 120.0, variation: 0.04 }
    }
}

/// Most frames a clip may have (about 2.3 hours at 120 fps).
pub const MAX_FRAMES: usize = 1_000_000;

fn within(name: &str, value: f64, lo: f64, hi: f64, unit: &str) -> Result<()> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        let expected = format!("must be within {lo} to {hi}{unit}");
        Err(Error::InvalidParameter { name: format!("synthetic walk {name}"), value, expected })
    }
}

impl WalkOptions {
    /// Checks every option; the error names the one at fault.
    pub fn validate(&self) -> Result<()> {
        within("cycles", self.cycles as f64, 1.0, 1000.0, "")?;
        // Outside these it is no longer a walk (the stride is set by the legs, so the
        // period alone sets the speed).
        within("period", self.period, 0.5, 3.0, " s")?;
        within("fps", self.fps, 10.0, 1000.0, "")?;
        within("variation", self.variation, 0.0, 0.1, "")?;
        within("frames (cycles x period x fps)", self.frames() as f64, 1.0, MAX_FRAMES as f64, "")
    }

    /// Number of frames of the clip.
    fn frames(&self) -> usize {
        (self.cycles as f64 * self.period * self.fps).round() as usize
    }
}

// ---------------------------------------------------------------------------------------
// Skeleton

/// (name, parent, offset in m) of the joints below the root: the legs, the spine to the
/// head, the arms; `{S}` is Left or Right, the right side mirrors the left (x negated).
/// Proportions of a 1.75 m adult (hip joint 0.93 m and shoulder 1.45 m above the ground).
const AXIS: [(&str, &str, [f64; 3]); 5] = [
    ("LowerBack", "Hips", [0.0, 0.06, -0.02]),
    ("Spine", "LowerBack", [0.0, 0.12, 0.0]),
    ("Spine1", "Spine", [0.0, 0.14, 0.01]),
    ("Neck", "Spine1", [0.0, 0.22, -0.01]),
    ("Head", "Neck", [0.0, 0.10, 0.02]),
];
const LEG: [(&str, &str, [f64; 3]); 4] = [
    ("{S}UpLeg", "Hips", [0.09, -0.06, 0.0]),
    ("{S}Leg", "{S}UpLeg", [0.0, -0.43, 0.0]),
    ("{S}Foot", "{S}Leg", [0.0, -0.42, 0.0]),
    ("{S}ToeBase", "{S}Foot", [0.0, -0.055, 0.13]),
];
/// `{S}Shoulder` is the clavicle, `{S}Arm` the upper arm, as in the CMU MotionBuilder
/// convention.
const ARM: [(&str, &str, [f64; 3]); 4] = [
    ("{S}Shoulder", "Spine1", [0.03, 0.15, 0.0]),
    ("{S}Arm", "{S}Shoulder", [0.15, 0.0, -0.01]),
    ("{S}ForeArm", "{S}Arm", [0.0, -0.30, 0.0]),
    ("{S}Hand", "{S}ForeArm", [0.0, -0.26, 0.0]),
];
/// End Sites: top of the head, tip of the toes, fingertips.
const END_SITES: [(&str, [f64; 3]); 3] =
    [("Head", [0.0, 0.13, 0.03]), ("{S}ToeBase", [0.0, -0.005, 0.055]), ("{S}Hand", [0.0, -0.16, 0.0])];

/// Sole points that can touch the ground, in the frame of (foot, toe) joint: the heel
/// under the ankle, the ball under the toe joint, the tip of the toes.
const HEEL: [f64; 3] = [0.0, -0.08, -0.05];
const BALL: [f64; 3] = [0.0, -0.025, 0.0];
const TIP: [f64; 3] = [0.0, -0.02, 0.055];

const SIDES: [&str; 2] = ["Left", "Right"];

fn sided(name: &str, side: usize) -> String {
    name.replace("{S}", SIDES[side])
}

fn mirrored(v: [f64; 3], side: usize) -> [f64; 3] {
    if side == 0 {
        v
    } else {
        [-v[0], v[1], v[2]]
    }
}

/// The skeleton, joints in depth-first order (as the BVH writer and reader list them):
/// Hips, the left and right legs, the spine to the head, the left and right arms.
fn skeleton() -> Skeleton {
    let rotations = vec![Channel::Rotation(Axis::Z), Channel::Rotation(Axis::Y), Channel::Rotation(Axis::X)];
    let root_channels =
        [Axis::X, Axis::Y, Axis::Z].map(Channel::Position).into_iter().chain(rotations.clone()).collect();
    let mut rows: Vec<(String, String, [f64; 3])> = Vec::new();
    for side in 0..2 {
        rows.extend(LEG.iter().map(|(n, p, o)| (sided(n, side), sided(p, side), mirrored(*o, side))));
    }
    rows.extend(AXIS.iter().map(|(n, p, o)| (n.to_string(), p.to_string(), *o)));
    for side in 0..2 {
        rows.extend(ARM.iter().map(|(n, p, o)| (sided(n, side), sided(p, side), mirrored(*o, side))));
    }
    let mut joints =
        vec![Joint { name: "Hips".into(), parent: None, offset: [0.0; 3], channels: root_channels, end_site: None }];
    for (name, parent, offset) in rows {
        let parent = joints.iter().position(|j| j.name == parent);
        joints.push(Joint { name, parent, offset, channels: rotations.clone(), end_site: None });
    }
    for (name, end) in END_SITES {
        for side in 0..2 {
            if let Some(j) = joints.iter_mut().find(|j| j.name == sided(name, side)) {
                j.end_site = Some(mirrored(end, side));
            }
        }
    }
    Skeleton { joints }
}

// ---------------------------------------------------------------------------------------
// Gait curves

/// Samples per cycle in the tables: every 5% of the gait cycle, from the left heel strike.
const SAMPLES: usize = 20;
/// Harmonics kept of each table: enough for the knee's two peaks, few enough to be smooth.
const HARMONICS: usize = 6;

type Table = [f64; SAMPLES];

// The shapes are the mean curves of normal walking at natural cadence as the textbooks
// draw them (Winter, "Biomechanics and Motor Control of Human Movement", sagittal angles;
// Perry & Burnfield, "Gait Analysis"; Kadaba, Ramakrishnan & Wootten 1990 for the pelvis
// and hip ab/adduction; Murray, Sepic & Barnard 1967 for the arm swing), read by eye and
// rounded: plausible, not digitised data. Shapes read by eye do not fit together on a
// skeleton, so the leg tables were then adjusted offline, by at most 5 degrees, until
// the chain is consistent on this skeleton: the stance foot lies flat from 10% to 35%,
// the heel strikes at 0% and the toes leave at 60% (both feet down in between), the
// swing foot clears the ground by more than 1 cm, the body progresses steadily (speed
// within about +/-15% over the cycle, as in the CMU walks) and sways over the stance
// foot at mid-stance. Degrees, left side, anatomical signs as named; the BVH signs are in
// `DRIVES`.
//
// Each table runs from the left heel strike in steps of 5% of the cycle: the first row
// is 0% to 45%, the second 50% to 95%.
#[rustfmt::skip]
mod curves {
    use super::{Table, SAMPLES};

    /// Hip flexion + (thigh relative to the pelvis): flexed at heel strike, extends through
    /// stance to -10 at 50%, flexes in swing to a peak before the next heel strike.
    pub(super) const HIP_FLEXION: Table = [
     32.7,   31.9,   29.3,   24.2,   19.3,   13.4,    7.6,    2.8,   -1.9,   -7.3,
    -10.2,   -8.7,   -3.6,    4.4,   14.2,   22.9,   29.9,   35.1,   37.8,   35.4,
    ];

    /// Hip adduction +: adducts under load in stance (so the body sways over the stance foot,
    /// most at mid-stance), abducts just after toe-off.
    pub(super) const HIP_ADDUCTION: Table = [
      4.5,    6.4,    7.3,    7.9,    7.7,    7.2,    6.2,    4.7,    2.9,    1.3,
     -0.4,   -1.9,   -2.7,   -4.0,   -4.5,   -3.7,   -2.2,   -0.5,    1.2,    3.0,
    ];

    /// Knee flexion +: the loading-response bump (~15 at 15%), nearly straight at 40-45%,
    /// the swing peak (~61 at 75%), straight again for the heel strike.
    pub(super) const KNEE_FLEXION: Table = [
      1.6,    8.7,   13.1,   14.9,   14.2,   11.2,    8.1,    6.1,    4.8,    4.4,
      7.1,   16.4,   32.4,   49.6,   59.6,   61.1,   54.2,   38.8,   17.8,    3.1,
    ];

    /// Ankle dorsiflexion +: plantarflexes to foot flat, dorsiflexes as the shank rolls over
    /// the foot (~14 at 45%), plantarflexes hard at push-off (~-17 at 65%), back to neutral
    /// to clear the ground in swing.
    pub(super) const ANKLE_DORSIFLEXION: Table = [
      1.2,   -4.4,   -4.0,   -0.9,    2.4,    5.8,    9.6,   11.2,   13.0,   13.9,
      9.6,   -1.3,  -13.8,  -16.6,   -9.8,   -2.2,    2.9,    5.2,    4.5,    2.9,
    ];

    /// Toe extension + (toes up relative to the foot): nearly flat in stance, bent up at the
    /// heel rise and push-off, lifted in swing and for the heel strike.
    pub(super) const TOE_EXTENSION: Table = [
     10.0,    3.2,    1.1,    2.5,    3.4,    3.6,    3.4,    4.0,    5.7,   11.1,
     21.3,   32.0,   35.3,   24.9,   15.0,   11.9,   13.9,   15.0,   13.9,   12.9,
    ];

    /// Pelvis anterior tilt +: 10 deg on average, +/-1.5 at twice the gait frequency.
    pub(super) const PELVIS_TILT: Table = [
     11.2,   10.5,    9.5,    8.8,    8.5,    8.8,    9.5,   10.5,   11.2,   11.5,
     11.2,   10.5,    9.5,    8.8,    8.5,    8.8,    9.5,   10.5,   11.2,   11.5,
    ];

    /// Pelvis rotation, left side forward +: the left hip leads at the left heel strike.
    pub(super) const PELVIS_ROTATION: Table = [
      4.0,    3.9,    3.5,    2.7,    1.7,    0.5,   -0.7,   -1.9,   -2.9,   -3.6,
     -4.0,   -3.9,   -3.5,   -2.7,   -1.7,   -0.5,    0.7,    1.9,    2.9,    3.6,
    ];

    /// Pelvis obliquity, left side up +: the swing side drops in single support.
    pub(super) const PELVIS_OBLIQUITY: Table = [
      1.9,    2.9,    3.6,    4.0,    3.9,    3.5,    2.7,    1.7,    0.5,   -0.7,
     -1.9,   -2.9,   -3.6,   -4.0,   -3.9,   -3.5,   -2.7,   -1.7,   -0.5,    0.7,
    ];

    /// Trunk flexion + relative to the pelvis (shared by the three spine joints): undoes the
    /// pelvis tilt, leaving the thorax 3 deg forward with a little of the tilt's wobble.
    pub(super) const TRUNK_FLEXION: Table = [
     -8.0,   -7.4,   -6.6,   -6.0,   -5.8,   -6.0,   -6.6,   -7.4,   -8.0,   -8.2,
     -8.0,   -7.4,   -6.6,   -6.0,   -5.8,   -6.0,   -6.6,   -7.4,   -8.0,   -8.2,
    ];

    /// Trunk rotation, left shoulder forward +, relative to the pelvis: the thorax turns
    /// against the pelvis (with the arms), slightly later.
    pub(super) const TRUNK_ROTATION: Table = [
     -6.3,   -6.8,   -6.6,   -5.7,   -4.3,   -2.5,   -0.4,    1.7,    3.6,    5.2,
      6.3,    6.8,    6.6,    5.7,    4.3,    2.5,    0.4,   -1.7,   -3.6,   -5.2,
    ];

    /// Trunk lateral bend, left side up +, relative to the pelvis: keeps the thorax about
    /// level against the pelvis obliquity.
    pub(super) const TRUNK_LIST: Table = [
     -1.3,   -2.2,   -2.9,   -3.3,   -3.4,   -3.2,   -2.6,   -1.8,   -0.8,    0.2,
      1.3,    2.2,    2.9,    3.3,    3.4,    3.2,    2.6,    1.8,    0.8,   -0.2,
    ];

    /// Neck rotation, left forward +: keeps the head facing ahead while the thorax turns.
    pub(super) const NECK_ROTATION: Table = [
      2.0,    2.2,    2.1,    1.9,    1.4,    0.8,    0.1,   -0.5,   -1.2,   -1.7,
     -2.0,   -2.2,   -2.1,   -1.9,   -1.4,   -0.8,   -0.1,    0.5,    1.2,    1.7,
    ];

    /// Head nod, forward +: a small pitch at twice the gait frequency against the bob.
    pub(super) const HEAD_NOD: Table = [
     -1.2,   -1.5,   -1.2,   -0.5,    0.5,    1.2,    1.5,    1.2,    0.5,   -0.5,
     -1.2,   -1.5,   -1.2,   -0.5,    0.5,    1.2,    1.5,    1.2,    0.5,   -0.5,
    ];

    /// Shoulder flexion +: the left arm is back (-20) while the left leg is forward and
    /// forward (+10) while it is back; behind the body on average.
    pub(super) const SHOULDER_FLEXION: Table = [
    -19.7,  -19.9,  -18.6,  -15.9,  -12.2,   -7.8,   -3.1,    1.4,    5.3,    8.1,
      9.7,    9.9,    8.6,    5.9,    2.2,   -2.2,   -6.9,  -11.4,  -15.3,  -18.1,
    ];

    /// Shoulder abduction +: held a little out so the hands clear the hips.
    pub(super) const SHOULDER_ABDUCTION: Table = [6.0; SAMPLES];

    /// Elbow flexion +: bends more as the arm swings forward.
    pub(super) const ELBOW_FLEXION: Table = [
     12.8,   12.0,   12.3,   13.7,   16.0,   19.0,   22.3,   25.7,   28.9,   31.5,
     33.2,   34.0,   33.7,   32.3,   30.0,   27.0,   23.7,   20.3,   17.1,   14.5,
    ];

    /// Wrist flexion +: the hand trails the forearm's swing by a few degrees.
    pub(super) const WRIST_FLEXION: Table = [
      4.0,    4.5,    4.8,    4.9,    4.8,    4.4,    3.8,    3.1,    2.4,    1.8,
      1.2,    0.9,    0.8,    0.9,    1.3,    1.8,    2.4,    3.0,    3.5,    3.8,
    ];
}
use curves::*;

/// Which gain of a cycle scales a curve: the legs, the arms and the trunk vary apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Group {
    Trunk,
    Legs,
    Arms,
}

/// The channels the tables drive: (joint, axis, gain, table, group). The gain turns the
/// anatomical sign into the BVH one and shares the trunk among the spine joints.
///
/// BVH signs: a positive X rotation turns +Y towards +Z, so it swings a hanging segment
/// back (hip and shoulder flexion, elbow flexion are negative, knee flexion positive),
/// tips the foot and toes down (dorsiflexion and toe extension negative) and leans the
/// pelvis, trunk and head forward (positive). A positive Y rotation turns the left side
/// back (left forward is negative). A positive Z rotation raises the left side and swings
/// a hanging left limb out (left abduction positive, adduction negative). The right side
/// is the mirror image: the same X, Y and Z negated, half a cycle later.
const DRIVES: [(&str, Axis, f64, &Table, Group); 25] = [
    ("Hips", Axis::X, 1.0, &PELVIS_TILT, Group::Trunk),
    ("Hips", Axis::Y, -1.0, &PELVIS_ROTATION, Group::Trunk),
    ("Hips", Axis::Z, 1.0, &PELVIS_OBLIQUITY, Group::Trunk),
    ("LowerBack", Axis::X, 0.5, &TRUNK_FLEXION, Group::Trunk),
    ("Spine", Axis::X, 0.3, &TRUNK_FLEXION, Group::Trunk),
    ("Spine1", Axis::X, 0.2, &TRUNK_FLEXION, Group::Trunk),
    ("LowerBack", Axis::Y, -0.4, &TRUNK_ROTATION, Group::Trunk),
    ("Spine", Axis::Y, -0.3, &TRUNK_ROTATION, Group::Trunk),
    ("Spine1", Axis::Y, -0.3, &TRUNK_ROTATION, Group::Trunk),
    ("LowerBack", Axis::Z, 0.5, &TRUNK_LIST, Group::Trunk),
    ("Spine", Axis::Z, 0.3, &TRUNK_LIST, Group::Trunk),
    ("Spine1", Axis::Z, 0.2, &TRUNK_LIST, Group::Trunk),
    ("Neck", Axis::Y, -1.0, &NECK_ROTATION, Group::Trunk),
    ("Head", Axis::X, 1.0, &HEAD_NOD, Group::Trunk),
    ("{S}UpLeg", Axis::X, -1.0, &HIP_FLEXION, Group::Legs),
    ("{S}UpLeg", Axis::Z, -1.0, &HIP_ADDUCTION, Group::Legs),
    // The thigh turns against the pelvis rotation, so the legs swing straight ahead.
    ("{S}UpLeg", Axis::Y, 1.0, &PELVIS_ROTATION, Group::Legs),
    ("{S}Leg", Axis::X, 1.0, &KNEE_FLEXION, Group::Legs),
    ("{S}Foot", Axis::X, -1.0, &ANKLE_DORSIFLEXION, Group::Legs),
    ("{S}ToeBase", Axis::X, -1.0, &TOE_EXTENSION, Group::Legs),
    // The clavicle protracts a little with the arm's forward swing.
    ("{S}Shoulder", Axis::Y, -0.15, &SHOULDER_FLEXION, Group::Arms),
    ("{S}Arm", Axis::X, -1.0, &SHOULDER_FLEXION, Group::Arms),
    ("{S}Arm", Axis::Z, 1.0, &SHOULDER_ABDUCTION, Group::Arms),
    ("{S}ForeArm", Axis::X, -1.0, &ELBOW_FLEXION, Group::Arms),
    ("{S}Hand", Axis::X, -1.0, &WRIST_FLEXION, Group::Arms),
];

/// Which harmonics of a curve to keep. A left-right symmetric gait repeats the trunk's
/// sagittal motion every step (even harmonics) and mirrors its turns and tilts from step
/// to step (odd harmonics, no mean); limbs keep everything.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Parity {
    All,
    Even,
    Odd,
}

/// A table as a truncated Fourier series in the phase theta (rad).
#[derive(Debug, Clone, Copy)]
struct Harmonics {
    mean: f64,
    cos: [f64; HARMONICS],
    sin: [f64; HARMONICS],
}

impl Harmonics {
    /// The first harmonics of `table` (the discrete Fourier transform of its samples).
    fn of(table: &Table, parity: Parity) -> Harmonics {
        let n = SAMPLES as f64;
        let mut h = Harmonics { mean: table.iter().sum::<f64>() / n, cos: [0.0; HARMONICS], sin: [0.0; HARMONICS] };
        for k in 1..=HARMONICS {
            for (i, &v) in table.iter().enumerate() {
                let angle = TAU * (k * i) as f64 / n;
                h.cos[k - 1] += 2.0 / n * v * math::cos(angle);
                h.sin[k - 1] += 2.0 / n * v * math::sin(angle);
            }
            let keep = match parity {
                Parity::All => true,
                Parity::Even => k % 2 == 0,
                Parity::Odd => k % 2 == 1,
            };
            if !keep {
                (h.cos[k - 1], h.sin[k - 1]) = (0.0, 0.0);
            }
        }
        if parity == Parity::Odd {
            h.mean = 0.0;
        }
        h
    }

    /// The curve's departure from its mean at phase `theta`.
    fn deviation(&self, theta: f64) -> f64 {
        (1..=HARMONICS)
            .map(|k| self.cos[k - 1] * math::cos(k as f64 * theta) + self.sin[k - 1] * math::sin(k as f64 * theta))
            .sum()
    }
}

// ---------------------------------------------------------------------------------------
// Variation

/// One value per cycle, blended smoothly between the cycles' middles (smoothstep), as a
/// function of the phase.
struct PerCycle(Vec<f64>);

impl PerCycle {
    /// `cycles + 2` values around 1 (one before the clip and one after, so every phase of
    /// the clip lies between two), each within +/- `variation`.
    fn draw(rng: &mut SplitMix64, cycles: usize, variation: f64) -> PerCycle {
        PerCycle((0..cycles + 2).map(|_| 1.0 + variation * rng.symmetric()).collect())
    }

    /// The mean of [`PerCycle::at`] over the clip's phases (0 to `cycles` turns): the
    /// smoothstep gives the outer values 3/32 of a cycle each, taken from the first and
    /// last cycles' values; the others count fully.
    fn mean_over_clip(&self) -> f64 {
        const TAIL: f64 = 3.0 / 32.0; // the integral of smoothstep over half its run
        let n = self.0.len();
        let weight = |k: usize| {
            if k == 0 || k == n - 1 {
                TAIL
            } else {
                1.0 - TAIL * ((k == 1) as u8 + (k == n - 2) as u8) as f64
            }
        };
        self.0.iter().enumerate().map(|(k, v)| weight(k) * v).sum::<f64>() / (n - 2) as f64
    }

    fn at(&self, phase: f64) -> f64 {
        let c = phase / TAU - 0.5;
        let i = c.floor();
        let f = c - i;
        let s = f * f * (3.0 - 2.0 * f);
        let k = ((i + 1.0).max(0.0) as usize).min(self.0.len() - 2);
        self.0[k] * (1.0 - s) + self.0[k + 1] * s
    }
}

/// Amplitude of the slow noise per unit of variation, deg (0.4 deg at the default).
const NOISE_PER_VARIATION: f64 = 10.0;
/// The noise's frequencies, Hz: slower than the gait, a drift rather than a tremor.
const NOISE_BAND: (f64, f64) = (0.1, 0.5);

/// Two seeded sinusoids (amplitude deg, angular frequency rad/s, phase rad).
type Noise = [(f64, f64, f64); 2];

fn draw_noise(rng: &mut SplitMix64, amplitude: f64) -> Noise {
    std::array::from_fn(|_| (0.5 * amplitude, TAU * rng.uniform(NOISE_BAND.0, NOISE_BAND.1), rng.uniform(0.0, TAU)))
}

fn noise_at(noise: &Noise, t: f64) -> f64 {
    noise.iter().map(|&(a, w, p)| a * math::sin(w * t + p)).sum()
}

// ---------------------------------------------------------------------------------------
// The clip

/// Width of the smooth minimum that finds the lowest sole point, m: rounds the corners
/// where the lowest point passes from one to another (heel to ball, foot to foot).
const SMOOTH_MIN: f64 = 0.01;
/// Sole points within this height of the lowest are in contact, m.
const CONTACT_BAND: f64 = 0.01;

/// One driven channel: where its value goes, and what makes it.
struct Drive {
    index: usize,
    gain: f64,
    harmonics: Harmonics,
    group: Group,
    /// Phase offset, rad: 0 for the left side and the trunk, pi for the right side.
    shift: f64,
    noise: Noise,
}

/// The demo walk: `options.cycles` gait cycles of a CMU-MotionBuilder-like skeleton
/// (22 joints, 69 channels) walking along +Z, at `options.fps`; lengths in metres,
/// angles in degrees. The stride is about 1.45 m whatever the period, so with the
/// defaults (6 cycles of 1.1 s at 120 fps, 792 frames) the speed is about 1.3 m/s.
///
/// # Errors
///
/// [`Error::InvalidParameter`] naming the option (`synthetic walk period`, ...) when one
/// is not finite or out of its range (see [`WalkOptions`]).
pub fn synthetic_walk(options: &WalkOptions) -> Result<Motion> {
    options.validate()?;
    let skeleton = skeleton();
    let width = skeleton.n_channels();
    let starts = skeleton.channel_starts();
    let mut rng = SplitMix64(options.seed);

    // Per-cycle periods, rescaled so that the clip's cycles take cycles x period exactly.
    let mut periods = PerCycle::draw(&mut rng, options.cycles, options.variation);
    let mean = periods.mean_over_clip();
    periods.0.iter_mut().for_each(|p| *p *= options.period / mean);
    let gains: [PerCycle; 3] = std::array::from_fn(|_| PerCycle::draw(&mut rng, options.cycles, options.variation));

    let mut drives = Vec::new();
    for &(name, axis, gain, table, group) in &DRIVES {
        let sides = if name.contains("{S}") { 0..2 } else { 0..1 };
        for side in sides {
            let j = skeleton.index_of(&sided(name, side)).expect("the drives name the skeleton's joints");
            let k = skeleton.joints[j].channels.iter().position(|&c| c == Channel::Rotation(axis)).expect("a rotation");
            let parity = match (name.contains("{S}"), axis) {
                (true, _) => Parity::All,
                (false, Axis::X) => Parity::Even,
                (false, _) => Parity::Odd,
            };
            let mirror = if side == 1 && axis != Axis::X { -1.0 } else { 1.0 };
            drives.push(Drive {
                index: starts[j] + k,
                gain: gain * mirror,
                harmonics: Harmonics::of(table, parity),
                group,
                shift: side as f64 * PI,
                // No noise on the legs: it would break the feet's contact with the ground,
                // which the per-cycle gains already vary.
                noise: draw_noise(
                    &mut rng,
                    if group == Group::Legs { 0.0 } else { NOISE_PER_VARIATION * options.variation },
                ),
            });
        }
    }

    // Joint angles, frame by frame, with the phase integrated at the midpoint.
    let frames = options.frames();
    let dt = 1.0 / options.fps;
    let mut values = vec![0.0; frames * width];
    let mut phases = Vec::with_capacity(frames);
    let mut phase = 0.0;
    for (f, row) in values.chunks_exact_mut(width).enumerate() {
        let t = f as f64 * dt;
        phases.push(phase);
        let g = gains.each_ref().map(|g| g.at(phase));
        for d in &drives {
            let h = &d.harmonics;
            let gain = g[d.group as usize];
            row[d.index] = d.gain * (h.mean + gain * h.deviation(phase + d.shift) + noise_at(&d.noise, t));
        }
        let half = phase + 0.5 * dt * TAU / periods.at(phase);
        phase += dt * TAU / periods.at(half);
    }

    place_root(&skeleton, &mut values, &phases, options.fps);
    Motion::new(skeleton, dt, values)
}

/// The six sole points (heel, ball, tip of each foot) with the root at the origin.
fn sole_points(skeleton: &Skeleton, starts: &[usize], row: &[f64]) -> Vec<DVec3> {
    let world = world_transforms(skeleton, starts, row);
    let mut points = Vec::with_capacity(6);
    for side in SIDES {
        let at = |joint: &str, p: [f64; 3]| {
            let (t, q) = world[skeleton.index_of(&format!("{side}{joint}")).expect("a foot joint")];
            t + q * DVec3::from_array(p)
        };
        points.extend([at("Foot", HEEL), at("ToeBase", BALL), at("ToeBase", TIP)]);
    }
    points
}

/// Minimum, with the corner rounded over `SMOOTH_MIN` (quadratic smooth minimum).
fn smooth_min(a: f64, b: f64) -> f64 {
    let h = (SMOOTH_MIN - (a - b).abs()).max(0.0) / SMOOTH_MIN;
    a.min(b) - 0.25 * SMOOTH_MIN * h * h
}

/// Mid-swing, as fractions of the cycle: toe-off is at 0.6, the heel strike at 1.
const SWING: (f64, f64) = (0.64, 0.96);

/// Whether a foot at gait phase `phase` (rad, 0 at its heel strike) is in mid-swing,
/// where it never counts as in contact even if it grazes the ground.
fn mid_swing(phase: f64) -> bool {
    (SWING.0..SWING.1).contains(&(phase / TAU).rem_euclid(1.0))
}

/// The root's horizontal move between two frames with sole points `a` and `b` (root at
/// the origin) at gait phase `phase`: minus the mean move of the points in contact, each
/// weighted by how close it is to the lowest (1 for the lowest, 0 a contact band above).
/// Points 0-2 are the left foot's, 3-5 the right's, half a cycle later; one foot is always
/// out of mid-swing, so some point counts.
fn contact_step(a: &[DVec3], b: &[DVec3], phase: f64) -> DVec3 {
    let candidates: Vec<(f64, DVec3)> = (0..6)
        .filter(|&i| !mid_swing(phase + PI * (i / 3) as f64))
        .map(|i| (0.5 * (a[i].y + b[i].y), b[i] - a[i]))
        .collect();
    let lowest = candidates.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
    let (mut moved, mut total) = (DVec3::ZERO, 0.0);
    for (h, d) in candidates {
        let closeness = (1.0 - (h - lowest) / CONTACT_BAND).max(0.0);
        let w = closeness * closeness;
        moved += w * d;
        total += w;
    }
    -(moved / total).with_y(0.0)
}

/// The root's moves are averaged over this long around each frame, s: where the foot in
/// contact changes (a heel strike) the two feet need not move alike, and a one-frame jolt
/// becomes a few millimetres of slide.
const STEP_SMOOTHING: f64 = 0.025;

/// Sets the root's position channels (the first three) from the legs: the height puts
/// the lowest sole point on the ground (the smooth minimum leaves it a few millimetres
/// above where points meet); horizontally the root moves by [`contact_step`], so a
/// planted foot stays put. The path starts at z = 0, centred on x = 0. `phases` is the
/// gait phase of every frame.
fn place_root(skeleton: &Skeleton, values: &mut [f64], phases: &[f64], fps: f64) {
    let width = skeleton.n_channels();
    let starts = skeleton.channel_starts();
    let soles: Vec<Vec<DVec3>> = values.chunks_exact(width).map(|row| sole_points(skeleton, &starts, row)).collect();
    let frames = soles.len();
    let steps: Vec<DVec3> = (0..frames)
        .map(|f| match f {
            0 => DVec3::ZERO,
            _ => contact_step(&soles[f - 1], &soles[f], 0.5 * (phases[f - 1] + phases[f])),
        })
        .collect();
    let half = (STEP_SMOOTHING * fps).round() as usize;
    let mut position = DVec3::ZERO;
    for (f, row) in values.chunks_exact_mut(width).enumerate() {
        if f > 0 {
            let window = f.saturating_sub(half).max(1)..(f + half + 1).min(frames);
            position += steps[window.clone()].iter().sum::<DVec3>() / window.len() as f64;
        }
        row[0] = position.x;
        row[1] = -soles[f].iter().map(|p| p.y).fold(f64::INFINITY, smooth_min);
        row[2] = position.z;
    }
    let mean_x = values.chunks_exact(width).map(|r| r[0]).sum::<f64>() / frames as f64;
    values.chunks_exact_mut(width).for_each(|r| r[0] -= mean_x);
}
