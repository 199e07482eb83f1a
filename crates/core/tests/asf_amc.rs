//! The ASF/AMC reader: the real CMU pair reads with the right frames, channels and
//! geometry, its forward kinematics equals a direct evaluation of the ASF/AMC definition,
//! and malformed input gives a line-numbered error, never a panic.
//!
//! The real data is `../shared/mocap/other/asf_amc` relative to the repository root; the
//! tests that need only it are ignored when it is absent (the build script's
//! `mocap_missing`), and those that also check the small pair check that alone.

use cpgmotion_core::mocap::asf_amc::{self, Limits, CMU_FRAME_TIME};
use cpgmotion_core::mocap::kinematics::{self, axis_rotation};
use cpgmotion_core::mocap::{Axis, Channel, Motion};
use cpgmotion_core::Error;
use glam::{DMat3, DQuat, DVec3};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::OnceLock;

// ---------------------------------------------------------------------------------------
// Data

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mocap")
}

struct Real {
    asf: String,
    amc: String,
    motion: Motion,
}

/// The CMU pair and its motion, read once.
fn real() -> &'static Real {
    static REAL: OnceLock<Real> = OnceLock::new();
    REAL.get_or_init(|| {
        let dir = data_dir().join("other/asf_amc");
        let read = |name: &str| {
            std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(name).display()))
        };
        let (asf, amc) = (read("cmu_01.asf"), read("cmu_01_01_forward_hops_turn.amc"));
        let motion = asf_amc::read(asf.as_bytes(), amc.as_bytes()).expect("the CMU pair reads");
        Real { asf, amc, motion }
    })
}

/// The CMU pair where the shared clips are there; without them the small pair is checked
/// alone.
fn real_if_present() -> Option<&'static Real> {
    (!cfg!(mocap_missing)).then(real)
}

/// A small skeleton that exercises what the CMU file does not: a non-zero root position,
/// a multi-angle axis, a dof order that is not xyz, an End Site on a branch, comments and
/// tabs.
const MINI_ASF: &str = "# a small skeleton
:version 1.10
:name mini
:units
  mass 1.0
  length 0.45
  angle deg
:documentation
   free text, ignored
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 1 -2 0.5
   orientation 0 0 0
:bonedata
  begin
     id 1
     name hip
     direction 1 0 0
     length 2
     axis 0 0 0 XYZ
  end
  begin
     id 2
     name femur
     direction 0.2 -1 0
     length 4
     axis 0 0 20 XYZ
\tdof rx ry rz
\tlimits (-160.0 20.0)
\t       (-70.0 70.0)
\t       (-60.0 70.0)
  end
  begin
     id 3
     name tibia
     direction 0 -1 0.1
     length 4.5
     axis 10 -30 20 XYZ
    dof rx
    limits (-10.0 170.0)
  end
  begin
     id 4
     name spine
     direction 0 1 0
     length 3
     axis 0 0 0 XYZ
    dof rz ry  # not in xyz order
    limits (-30 30) (-40 40)
  end
:hierarchy
  begin
    root hip spine
    hip femur
    femur tibia
  end
";

const MINI_AMC: &str = "# a few frames
:FULLY-SPECIFIED
:DEGREES
1
root 0.5 17 -3 10 -20 30
femur 5 -6 7
tibia 40
spine 3 -4
2
root 0.6 17.1 -3.2 12 -25 35
femur -80 30 -50
tibia 120
spine 25 -35
3
root 0.7 17.2 -3.4 400 -89.99 -190
femur 170 89.9 -175
tibia -179
spine -170 95
";

fn mini() -> Motion {
    asf_amc::read(MINI_ASF.as_bytes(), MINI_AMC.as_bytes()).expect("the small pair reads")
}

/// 1-based line of frame `n`'s number in an AMC.
fn frame_line(amc: &str, n: usize) -> usize {
    1 + amc.lines().position(|l| l.trim() == n.to_string()).expect("the frame is there")
}

/// 1-based line of the first line containing `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    1 + text.lines().position(|l| l.contains(needle)).unwrap_or_else(|| panic!("{needle:?} not in the text"))
}

// ---------------------------------------------------------------------------------------
// An independent reading of the ASF/AMC definition (for the well-formed files above)

struct RefBone {
    name: String,
    direction: DVec3,
    length: f64,
    axis: [f64; 3],
    dofs: Vec<String>,
}

struct RefAsf {
    root_order: Vec<String>,
    root_position: DVec3,
    bones: HashMap<String, RefBone>,
    children: HashMap<String, Vec<String>>,
}

fn tokens(line: &str) -> Vec<&str> {
    let line = line.split('#').next().unwrap_or("");
    line.split(|c: char| c.is_whitespace() || "(),".contains(c)).filter(|w| !w.is_empty()).collect()
}

fn nums(w: &[&str]) -> Vec<f64> {
    w.iter().map(|s| s.parse::<f64>().expect("a number")).collect()
}

fn ref_asf(text: &str) -> RefAsf {
    let mut asf =
        RefAsf { root_order: vec![], root_position: DVec3::ZERO, bones: HashMap::new(), children: HashMap::new() };
    let mut section = String::new();
    let mut bone: Option<RefBone> = None;
    for line in text.lines() {
        let w = tokens(line);
        if w.is_empty() {
            continue;
        }
        if w[0].starts_with(':') {
            section = w[0].to_string();
            continue;
        }
        match (section.as_str(), w[0]) {
            (":units", "angle") => assert_eq!(w[1], "deg", "the reference reads degrees only"),
            (":root", "order") => asf.root_order = w[1..].iter().map(|s| s.to_lowercase()).collect(),
            (":root", "position") => asf.root_position = DVec3::from_slice(&nums(&w[1..4])),
            (":root", "orientation") => assert_eq!(nums(&w[1..4]), [0.0; 3], "the reference has no root orientation"),
            (":bonedata", "begin") => {
                bone = Some(RefBone {
                    name: String::new(),
                    direction: DVec3::ZERO,
                    length: 0.0,
                    axis: [0.0; 3],
                    dofs: vec![],
                })
            }
            (":bonedata", "end") => {
                let b = bone.take().expect("end after begin");
                asf.bones.insert(b.name.clone(), b);
            }
            (":bonedata", key) => {
                let Some(b) = bone.as_mut() else { continue };
                match key {
                    "name" => b.name = w[1].to_string(),
                    "direction" => b.direction = DVec3::from_slice(&nums(&w[1..4])),
                    "length" => b.length = nums(&w[1..2])[0],
                    "axis" => {
                        assert_eq!(w[4], "XYZ", "the reference reads XYZ axes only");
                        b.axis = nums(&w[1..4]).try_into().unwrap();
                    }
                    "dof" => b.dofs = w[1..].iter().map(|s| s.to_string()).collect(),
                    _ => {}
                }
            }
            (":hierarchy", "begin" | "end") => {}
            (":hierarchy", parent) => {
                asf.children.entry(parent.to_string()).or_default().extend(w[1..].iter().map(|s| s.to_string()))
            }
            _ => {}
        }
    }
    asf
}

/// Every frame of an AMC: bone name to values.
fn ref_amc(text: &str) -> Vec<HashMap<String, Vec<f64>>> {
    let mut frames: Vec<HashMap<String, Vec<f64>>> = Vec::new();
    for line in text.lines() {
        let w = tokens(line);
        if w.is_empty() || w[0].starts_with(':') {
            continue;
        }
        if w.len() == 1 && w[0].bytes().all(|b| b.is_ascii_digit()) {
            frames.push(HashMap::new());
        } else {
            frames.last_mut().expect("a frame number first").insert(w[0].to_string(), nums(&w[1..]));
        }
    }
    frames
}

fn rot(axis: char, degrees: f64) -> DMat3 {
    let r = degrees.to_radians();
    match axis {
        'x' => DMat3::from_rotation_x(r),
        'y' => DMat3::from_rotation_y(r),
        'z' => DMat3::from_rotation_z(r),
        _ => panic!("axis {axis}"),
    }
}

/// The AMC rotation of a bone: the dofs applied in order about fixed axes.
fn amc_rotation(dofs: &[String], values: &[f64]) -> DMat3 {
    dofs.iter().zip(values).fold(DMat3::IDENTITY, |m, (d, &v)| rot(d.chars().nth(1).unwrap(), v) * m)
}

/// Start and end of every bone in world coordinates, straight from the ASF/AMC definition
/// in the per-bone local frames (the CMU viewer's form): the frame of bone b is
/// `F_b = F_parent * C_parent^-1 * C_b * M_b`, its start the parent's end, and its end
/// `start + F_b * C_b^-1 * (L_b * d_b)` with `C = Rz * Ry * Rx` from `axis ax ay az XYZ`.
/// The root, with no length, starts and ends at `position + t`.
fn ref_pose(asf: &RefAsf, frame: &HashMap<String, Vec<f64>>) -> HashMap<String, (DVec3, DVec3)> {
    let root = &frame["root"];
    let mut t = asf.root_position;
    let mut m_root = DMat3::IDENTITY;
    for (d, &v) in asf.root_order.iter().zip(root) {
        let axis = d.chars().nth(1).unwrap();
        match d.chars().next().unwrap() {
            't' => t[(axis as u8 - b'x') as usize] += v,
            _ => m_root = rot(axis, v) * m_root,
        }
    }
    let mut pose = HashMap::from([("root".to_string(), (t, t))]);
    // (bone, parent frame F_p, parent axis C_p, parent end)
    let mut stack = vec![("root".to_string(), m_root, DMat3::IDENTITY, t)];
    while let Some((name, f_p, c_p, end_p)) = stack.pop() {
        for child in asf.children.get(&name).into_iter().flatten() {
            let b = &asf.bones[child];
            let c = rot('z', b.axis[2]) * rot('y', b.axis[1]) * rot('x', b.axis[0]);
            let no_values = Vec::new();
            let m = amc_rotation(&b.dofs, frame.get(child).unwrap_or(&no_values));
            let f = f_p * c_p.transpose() * c * m;
            let end = end_p + f * (c.transpose() * (b.length * b.direction.normalize()));
            pose.insert(child.clone(), (end_p, end));
            stack.push((child.clone(), f, c, end));
        }
    }
    pose
}

/// World translation and rotation of every joint of `motion` in frame `f`.
fn world_transforms(motion: &Motion, f: usize) -> Vec<(DVec3, DQuat)> {
    let skeleton = &motion.skeleton;
    let starts = skeleton.channel_starts();
    let values = motion.frame(f);
    let mut world: Vec<(DVec3, DQuat)> = Vec::new();
    for (j, joint) in skeleton.joints.iter().enumerate() {
        let (t, q) = kinematics::local_transform(skeleton, j, &values[starts[j]..starts[j] + joint.channels.len()]);
        world.push(match joint.parent {
            None => (t, q),
            Some(p) => (world[p].0 + world[p].1 * t, world[p].1 * q),
        });
    }
    world
}

/// The largest distance between the motion's joints (and End Sites) and the definition's
/// bone starts (and leaf ends), over every frame.
fn max_deviation_from_definition(asf_text: &str, amc_text: &str, motion: &Motion) -> f64 {
    let asf = ref_asf(asf_text);
    let frames = ref_amc(amc_text);
    assert_eq!(frames.len(), motion.frames());
    let mut worst: f64 = 0.0;
    for (f, frame) in frames.iter().enumerate() {
        let pose = ref_pose(&asf, frame);
        let positions = kinematics::world_positions(motion, f);
        let world = world_transforms(motion, f);
        assert_eq!(pose.len(), motion.skeleton.joints.len());
        for (j, joint) in motion.skeleton.joints.iter().enumerate() {
            let (start, end) = pose[&joint.name];
            worst = worst.max((DVec3::from_array(positions[j]) - start).length());
            if let Some(site) = joint.end_site {
                let (t, q) = world[j];
                worst = worst.max((t + q * DVec3::from_array(site) - end).length());
            }
        }
    }
    worst
}

// ---------------------------------------------------------------------------------------
// The real CMU pair

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn cmu_pair_has_every_amc_frame_at_the_documented_120_fps() {
    let real = real();
    let frame_lines =
        real.amc.lines().filter(|l| !l.trim().is_empty() && l.trim().bytes().all(|b| b.is_ascii_digit())).count();
    assert_eq!(frame_lines, 2751);
    assert_eq!(real.motion.frames(), 2751);
    assert_eq!(real.motion.frame_time, CMU_FRAME_TIME);
    assert!((real.motion.fps() - 120.0).abs() < 1e-9);
    // Joint names are the ASF bone names (and root), parents before children.
    let asf = ref_asf(&real.asf);
    let mut names: Vec<&str> = real.motion.skeleton.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names[0], "root");
    for (j, joint) in real.motion.skeleton.joints.iter().enumerate() {
        assert!(joint.parent.is_none_or(|p| p < j), "{} comes before its parent", joint.name);
    }
    names.sort_unstable();
    let mut expected: Vec<&str> = asf.bones.keys().map(String::as_str).chain(["root"]).collect();
    expected.sort_unstable();
    assert_eq!(names, expected);
    // A given frame time is used instead of the CMU one.
    let at_30 = asf_amc::read_with(real.asf.as_bytes(), real.amc.as_bytes(), 1.0 / 30.0, &Limits::default()).unwrap();
    assert_eq!(at_30.fps(), 30.0);
    assert_eq!(at_30.values, real.motion.values);
}

/// The channels a joint should have by the documented mapping.
fn expected_channels(name: &str, asf: &RefAsf) -> Vec<Channel> {
    let axis_of = |d: &str| match d.chars().nth(1).unwrap() {
        'x' => Axis::X,
        'y' => Axis::Y,
        _ => Axis::Z,
    };
    if name == "root" {
        let (t, r): (Vec<&String>, Vec<&String>) = asf.root_order.iter().partition(|d| d.starts_with('t'));
        return t
            .iter()
            .map(|d| Channel::Position(axis_of(d)))
            .chain(r.iter().rev().map(|d| Channel::Rotation(axis_of(d))))
            .collect();
    }
    let b = &asf.bones[name];
    if b.dofs.is_empty() {
        vec![]
    } else if b.axis == [0.0; 3] {
        b.dofs.iter().rev().map(|d| Channel::Rotation(axis_of(d))).collect()
    } else {
        vec![Channel::Rotation(Axis::Z), Channel::Rotation(Axis::Y), Channel::Rotation(Axis::X)]
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn channels_follow_the_asf_dofs() {
    let real = real();
    let asf = ref_asf(&real.asf);
    let skeleton = &real.motion.skeleton;
    for joint in &skeleton.joints {
        assert_eq!(joint.channels, expected_channels(&joint.name, &asf), "{}", joint.name);
    }
    assert_eq!(
        skeleton.joints[0].channels,
        ["Xposition", "Yposition", "Zposition", "Zrotation", "Yrotation", "Xrotation"]
            .map(|n| Channel::parse_bvh(n).unwrap())
    );
    // 62 AMC values a frame: 6 root + 18 spine/neck/head + 4 clavicles + 34 limbs; the
    // 20 limb bones with a tilted axis carry 3 channels each, the rest their own dofs.
    let amc_width: usize = ref_amc(&real.amc)[0].values().map(Vec::len).sum();
    assert_eq!(amc_width, 62);
    assert_eq!(skeleton.n_channels(), 6 + 18 + 4 + 20 * 3);
    assert_eq!(real.motion.values.len(), 2751 * skeleton.n_channels());
    // Where the axis is zero the AMC values pass through bit for bit, in reverse dof order.
    let amc = ref_amc(&real.amc);
    let starts = skeleton.channel_starts();
    for name in ["root", "lowerback", "head", "lclavicle", "rclavicle"] {
        let j = skeleton.index_of(name).unwrap();
        for (f, frame) in amc.iter().enumerate() {
            let got = &real.motion.frame(f)[starts[j]..starts[j] + skeleton.joints[j].channels.len()];
            let v = &frame[name];
            let want: Vec<f64> = if name == "root" {
                vec![v[0], v[1], v[2], v[5], v[4], v[3]]
            } else {
                v.iter().rev().copied().collect()
            };
            assert_eq!(got, &want[..], "{name} frame {f}");
        }
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn both_feet_are_below_the_pelvis_in_frame_1() {
    let real = real();
    let p = kinematics::world_positions(&real.motion, 0);
    let y = |name: &str| p[real.motion.skeleton.index_of(name).unwrap()][1];
    for foot in ["lfoot", "rfoot", "ltoes", "rtoes"] {
        assert!(y(foot) < y("root") - 5.0, "{foot} at y {} is not well below the root at {}", y(foot), y("root"));
    }
    // And y is up: the head is above the pelvis.
    assert!(y("head") > y("root") + 5.0);
}

#[test]
fn rest_pose_bone_lengths_and_directions_are_the_asf_ones() {
    for (asf_text, motion) in
        real_if_present().map(|r| (r.asf.as_str(), r.motion.clone())).into_iter().chain([(MINI_ASF, mini())])
    {
        let asf = ref_asf(asf_text);
        let rest =
            Motion::new(motion.skeleton.clone(), CMU_FRAME_TIME, vec![0.0; motion.skeleton.n_channels()]).unwrap();
        let p: Vec<DVec3> = kinematics::world_positions(&rest, 0).into_iter().map(DVec3::from_array).collect();
        let skeleton = &rest.skeleton;
        let mut checked = 0;
        for (j, joint) in skeleton.joints.iter().enumerate().skip(1) {
            let bone = &asf.bones[&joint.name];
            let mut ends: Vec<DVec3> = skeleton.children(j).map(|c| p[c]).collect();
            if let Some(site) = joint.end_site {
                assert_eq!(ends.len(), 0, "{} has children and an End Site", joint.name);
                ends.push(p[j] + DVec3::from_array(site));
            }
            assert!(!ends.is_empty(), "{} has neither children nor an End Site", joint.name);
            for end in ends {
                let v = end - p[j];
                assert!(
                    (v.length() - bone.length).abs() <= 1e-12 * bone.length.max(1.0),
                    "{}: {} vs {}",
                    joint.name,
                    v.length(),
                    bone.length
                );
                if bone.length > 0.0 {
                    assert!(
                        (v / bone.length - bone.direction.normalize()).length() < 1e-12,
                        "{} direction",
                        joint.name
                    );
                }
                checked += 1;
            }
        }
        assert!(checked >= asf.bones.len());
    }
}

#[test]
fn forward_kinematics_equals_the_asf_amc_definition_in_every_frame() {
    let mini_error = max_deviation_from_definition(MINI_ASF, MINI_AMC, &mini());
    assert!(mini_error < 1e-9, "small pair: {mini_error}");
    let Some(real) = real_if_present() else { return };
    let error = max_deviation_from_definition(&real.asf, &real.amc, &real.motion);
    assert!(error < 1e-9, "CMU pair: {error}");
}

#[test]
fn the_reference_is_sensitive_to_the_conventions() {
    // Guards the test above: a wrong convention (here the dofs composed in the opposite
    // order) must move the joints far more than the tolerance.
    let mut reversed = ref_asf(MINI_ASF);
    reversed.bones.values_mut().for_each(|b| b.dofs.reverse());
    let right = ref_asf(MINI_ASF);
    let frame = &ref_amc(MINI_AMC)[1];
    let (a, b) = (ref_pose(&right, frame), ref_pose(&reversed, frame));
    let moved = a.iter().map(|(k, v)| (v.1 - b[k].1).length()).fold(0.0, f64::max);
    assert!(moved > 0.1, "{moved}");
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn decomposed_channels_do_not_wrap_between_frames() {
    let real = real();
    let skeleton = &real.motion.skeleton;
    let starts = skeleton.channel_starts();
    let asf = ref_asf(&real.asf);
    let mut worst: f64 = 0.0;
    for (j, joint) in skeleton.joints.iter().enumerate().skip(1) {
        if asf.bones[&joint.name].axis == [0.0; 3] {
            continue;
        }
        for c in starts[j]..starts[j] + joint.channels.len() {
            for f in 1..real.motion.frames() {
                worst = worst.max((real.motion.frame(f)[c] - real.motion.frame(f - 1)[c]).abs());
            }
        }
    }
    // At 120 Hz a joint turns a few degrees a frame; a wrap would jump by about 360.
    assert!(worst < 30.0, "largest step between frames: {worst} degrees");
}

#[test]
fn a_rotation_through_180_degrees_gives_continuous_channels() {
    // Femur and tibia (tilted axes, so decomposed) turn steadily through +/-180 degrees,
    // where the principal Euler angles would jump by 360.
    let mut amc = String::from(":FULLY-SPECIFIED\n:DEGREES\n");
    for k in 0..40 {
        let a = 100.0 + 5.0 * k as f64;
        amc += &format!("{}\nroot 0 0 0 0 0 0\nfemur {a} 10 -5\ntibia {}\nspine 0 0\n", k + 1, -a);
    }
    let m = read_pair(MINI_ASF, &amc).unwrap();
    let starts = m.skeleton.channel_starts();
    for name in ["femur", "tibia"] {
        let j = m.skeleton.index_of(name).unwrap();
        for c in starts[j]..starts[j] + 3 {
            for f in 1..m.frames() {
                let step = (m.frame(f)[c] - m.frame(f - 1)[c]).abs();
                assert!(step < 15.0, "{name} channel {c} steps {step} degrees at frame {f}");
            }
        }
    }
    let error = max_deviation_from_definition(MINI_ASF, &amc, &m);
    assert!(error < 1e-9, "{error}");
}

/// BVH joint names of the cgspeed conversion and the ASF bones they stand for.
const CGSPEED_NAMES: [(&str, &str); 23] = [
    ("Hips", "root"),
    ("LeftUpLeg", "lfemur"),
    ("LeftLeg", "ltibia"),
    ("LeftFoot", "lfoot"),
    ("LeftToeBase", "ltoes"),
    ("RightUpLeg", "rfemur"),
    ("RightLeg", "rtibia"),
    ("RightFoot", "rfoot"),
    ("RightToeBase", "rtoes"),
    ("LowerBack", "lowerback"),
    ("Spine", "upperback"),
    ("Spine1", "thorax"),
    ("Neck", "lowerneck"),
    ("Neck1", "upperneck"),
    ("Head", "head"),
    ("LeftShoulder", "lclavicle"),
    ("LeftArm", "lhumerus"),
    ("LeftForeArm", "lradius"),
    ("LeftHand", "lwrist"),
    ("RightShoulder", "rclavicle"),
    ("RightArm", "rhumerus"),
    ("RightForeArm", "rradius"),
    ("RightHand", "rwrist"),
];

/// The cgspeed BVH: each joint's first channel index, and the frame rows.
fn cgspeed_bvh(text: &str) -> (HashMap<String, usize>, Vec<Vec<f64>>) {
    let mut starts = HashMap::new();
    let mut words = text.split_whitespace();
    let (mut name, mut next) = (String::new(), 0);
    while let Some(w) = words.next() {
        match w {
            "ROOT" | "JOINT" => name = words.next().unwrap().to_string(),
            "CHANNELS" => {
                let n: usize = words.next().unwrap().parse().unwrap();
                starts.insert(name.clone(), next);
                next += n;
            }
            "MOTION" => break,
            _ => {}
        }
    }
    let rows = text
        .lines()
        .skip_while(|l| !l.starts_with("Frame Time"))
        .skip(1)
        .map(|l| l.split_whitespace().map(|v| v.parse::<f64>().unwrap()).collect::<Vec<f64>>())
        .filter(|r| !r.is_empty())
        .collect();
    (starts, rows)
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn local_rotations_agree_with_the_cgspeed_bvh_conversion_of_the_same_trial() {
    let real = real();
    let bvh = std::fs::read_to_string(data_dir().join("other/cmu_01_01_forward_hops_turn.bvh")).unwrap();
    let (bvh_starts, rows) = cgspeed_bvh(&bvh);
    // The conversion puts a synthetic T-pose before the AMC's frames.
    assert_eq!(rows.len(), real.motion.frames() + 1);
    let skeleton = &real.motion.skeleton;
    let starts = skeleton.channel_starts();
    let mut worst: f64 = 0.0;
    for f in 0..real.motion.frames() {
        let row = &rows[f + 1];
        for (bvh_name, bone) in CGSPEED_NAMES {
            let j = skeleton.index_of(bone).unwrap();
            let joint = &skeleton.joints[j];
            let (_, ours) = kinematics::local_transform(
                skeleton,
                j,
                &real.motion.frame(f)[starts[j]..starts[j] + joint.channels.len()],
            );
            let s = bvh_starts[bvh_name] + if bone == "root" { 3 } else { 0 };
            let theirs = axis_rotation(Axis::Z, row[s])
                * axis_rotation(Axis::Y, row[s + 1])
                * axis_rotation(Axis::X, row[s + 2]);
            let angle = 2.0 * ours.dot(theirs).abs().min(1.0).acos().to_degrees();
            worst = worst.max(angle);
        }
    }
    // The BVH prints 4 decimals, so its angles are off by up to 5e-5 degrees each.
    assert!(worst < 2e-4, "largest disagreement: {worst} degrees");
}

// ---------------------------------------------------------------------------------------
// The small pair: units, syntax

#[test]
fn small_pair_places_the_root_at_position_plus_translation() {
    let m = mini();
    assert_eq!(m.frames(), 3);
    assert_eq!(m.skeleton.joints[0].offset, [1.0, -2.0, 0.5]);
    assert_eq!(&m.frame(0)[..3], &[1.5, 15.0, -2.5]);
    assert_eq!(kinematics::world_positions(&m, 1)[0], [1.0 + 0.6, -2.0 + 17.1, 0.5 - 3.2]);
    // `dof rz ry` with a zero axis: channels Yrotation Zrotation, values reversed.
    let spine = m.skeleton.index_of("spine").unwrap();
    assert_eq!(m.skeleton.joints[spine].channels, vec![Channel::Rotation(Axis::Y), Channel::Rotation(Axis::Z)]);
    let s = m.skeleton.channel_starts()[spine];
    assert_eq!(&m.frame(0)[s..s + 2], &[-4.0, 3.0]);
    // The hip has no dofs, so no channels; the leaves carry End Sites at L * d.
    let hip = m.skeleton.index_of("hip").unwrap();
    assert!(m.skeleton.joints[hip].channels.is_empty() && m.skeleton.joints[hip].end_site.is_none());
    assert_eq!(m.skeleton.joints[spine].end_site, Some([0.0, 3.0, 0.0]));
}

fn to_radians_text(asf: &str, amc: &str, amc_header: &str) -> (String, String) {
    let convert = |w: &[&str], from: usize, to: usize| -> String {
        let mut out: Vec<String> = w.iter().map(|s| s.to_string()).collect();
        for v in out.iter_mut().take(to).skip(from) {
            *v = format!("{:e}", v.parse::<f64>().unwrap().to_radians());
        }
        out.join(" ")
    };
    let asf: Vec<String> = asf
        .lines()
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            match w.first() {
                Some(&"angle") => "  angle rad".to_string(),
                Some(&"axis") if w.len() == 5 => convert(&w, 1, 4),
                _ => l.to_string(),
            }
        })
        .collect();
    let amc: Vec<String> = amc
        .lines()
        .map(|l| {
            let w: Vec<&str> = l.split_whitespace().collect();
            match w.first() {
                Some(&":DEGREES") => amc_header.to_string(),
                Some(&"root") if amc_header == ":RADIANS" => convert(&w, 4, 7),
                Some(&"femur" | &"tibia" | &"spine") if amc_header == ":RADIANS" => convert(&w, 1, w.len()),
                _ => l.to_string(),
            }
        })
        .collect();
    (asf.join("\n"), amc.join("\n"))
}

#[test]
fn radians_are_read_per_units_and_amc_header() {
    let degrees = mini();
    // ASF in radians, AMC in radians.
    let (asf, amc) = to_radians_text(MINI_ASF, MINI_AMC, ":RADIANS");
    let radians = asf_amc::read(asf.as_bytes(), amc.as_bytes()).unwrap();
    // ASF in radians, AMC saying :DEGREES.
    let (asf2, amc2) = to_radians_text(MINI_ASF, MINI_AMC, ":DEGREES");
    let mixed = asf_amc::read(asf2.as_bytes(), amc2.as_bytes()).unwrap();
    for m in [&radians, &mixed] {
        for f in 0..3 {
            let (a, b) = (kinematics::world_positions(&degrees, f), kinematics::world_positions(m, f));
            for (p, q) in a.iter().zip(&b) {
                assert!((DVec3::from_array(*p) - DVec3::from_array(*q)).length() < 1e-12, "{p:?} vs {q:?}");
            }
        }
        // Output angles are degrees whatever the input's unit.
        assert!(m.values.iter().zip(&degrees.values).all(|(a, b)| (a - b).abs() < 1e-9));
    }
    // Without an AMC header the ASF's unit applies to the AMC.
    let no_header = amc.replace(":RADIANS", "");
    let implied = asf_amc::read(asf.as_bytes(), no_header.as_bytes()).unwrap();
    assert_eq!(implied.values, radians.values);
}

#[test]
fn crlf_bom_tabs_and_commas_read_the_same() {
    let plain = mini();
    let crlf_asf = format!("\u{feff}{}", MINI_ASF.replace('\n', "\r\n").replace("     ", "\t"));
    let crlf_amc = MINI_AMC.replace('\n', "\r\n").replace("femur 5 -6 7", "femur 5,\t-6, 7");
    assert_eq!(asf_amc::read(crlf_asf.as_bytes(), crlf_amc.as_bytes()).unwrap(), plain);
}

// ---------------------------------------------------------------------------------------
// Malformed input

/// Asserts a parse error on `line` of the named file whose message contains `needle`.
#[track_caller]
fn assert_parse_error(result: cpgmotion_core::Result<Motion>, file: &str, line: usize, needle: &str) {
    match result {
        Err(Error::Parse { line: got, message }) => {
            assert!(message.starts_with(&format!("{file}: ")), "{message}");
            assert!(message.contains(needle), "{message:?} does not say {needle:?}");
            assert!(!message.contains('\n'));
            assert_eq!(got, line, "{message}");
        }
        other => panic!("expected a parse error ({needle}), got {other:?}"),
    }
}

fn read_pair(asf: &str, amc: &str) -> cpgmotion_core::Result<Motion> {
    asf_amc::read(asf.as_bytes(), amc.as_bytes())
}

#[test]
fn truncated_asf_is_refused_at_its_last_line() {
    let cut = &MINI_ASF[..MINI_ASF.find("axis 10 -30 20").unwrap()];
    assert_parse_error(read_pair(cut, MINI_AMC), "asf", cut.lines().count(), "no 'end'");
    let cut = &MINI_ASF[..MINI_ASF.find("femur tibia").unwrap()];
    assert_parse_error(read_pair(cut, MINI_AMC), "asf", cut.lines().count(), ":hierarchy block");
    let cut = &MINI_ASF[..MINI_ASF.find(":hierarchy").unwrap()];
    assert_parse_error(read_pair(cut, MINI_AMC), "asf", cut.lines().count(), "no :hierarchy");
}

#[test]
fn missing_root_is_refused() {
    let start = MINI_ASF.find(":root").unwrap();
    let end = MINI_ASF.find(":bonedata").unwrap();
    let asf = format!("{}{}", &MINI_ASF[..start], &MINI_ASF[end..]);
    assert_parse_error(read_pair(&asf, MINI_AMC), "asf", asf.lines().count(), "no :root");
    let no_order = MINI_ASF.replace("   order TX TY TZ RX RY RZ\n", "");
    assert_parse_error(read_pair(&no_order, MINI_AMC), "asf", line_of(&no_order, ":root"), "no order");
    assert_parse_error(read_pair("", MINI_AMC), "asf", 1, "no :root");
}

#[test]
fn unknown_bone_in_amc_is_refused() {
    let amc = MINI_AMC.replace("tibia 120", "knee 120");
    assert_parse_error(read_pair(MINI_ASF, &amc), "amc", line_of(&amc, "knee 120"), "unknown bone \"knee\"");
}

#[test]
fn wrong_value_count_is_refused() {
    let amc = MINI_AMC.replace("femur -80 30 -50", "femur -80 30");
    assert_parse_error(
        read_pair(MINI_ASF, &amc),
        "amc",
        line_of(&amc, "femur -80 30"),
        "frame 2 has 2 values for femur, expected 3",
    );
    let amc = MINI_AMC.replace("root 0.5 17 -3 10 -20 30", "root 0.5 17 -3 10 -20 30 1");
    assert_parse_error(read_pair(MINI_ASF, &amc), "amc", 5, "has 7 values for root, expected 6");
}

#[test]
fn non_finite_and_non_numeric_values_are_refused() {
    for (bad, needle) in
        [("NaN", "not finite"), ("inf", "not finite"), ("-1e999", "not finite"), ("4O", "not a number")]
    {
        let amc = MINI_AMC.replace("tibia 40", &format!("tibia {bad}"));
        assert_parse_error(read_pair(MINI_ASF, &amc), "amc", line_of(&amc, "tibia "), needle);
        let asf = MINI_ASF.replace("length 4.5", &format!("length {bad}"));
        assert_parse_error(read_pair(&asf, MINI_AMC), "asf", line_of(&asf, &format!("length {bad}")), needle);
    }
}

#[test]
fn malformed_frames_are_refused() {
    let cases: [(String, &str, &str); 6] = [
        (MINI_AMC.replace("\n2\n", "\n4\n"), "4", "frame number 4 follows 1, expected 2"),
        (MINI_AMC.replace("tibia 120\n", ""), "2", "frame 2 has no line for tibia"),
        (MINI_AMC.replace("tibia 120\n", "tibia 120\ntibia 121\n"), "tibia 121", "lists \"tibia\" twice"),
        (
            MINI_AMC.replace(":DEGREES\n", ":DEGREES\nroot 1 2 3 4 5 6\n"),
            "root 1 2 3 4 5 6",
            "before the first frame number",
        ),
        (MINI_AMC.replace("\n3\n", "\n3\n:RADIANS\n"), ":RADIANS", "after the first frame"),
        (MINI_AMC.replace("\n2\n", "\n99999999999999999999999\n"), "99999999999999999999999", "too large"),
    ];
    for (amc, at, needle) in &cases {
        let line = 1 + amc.lines().position(|l| l.trim() == *at || l.starts_with(at)).unwrap();
        assert_parse_error(read_pair(MINI_ASF, amc), "amc", line, needle);
    }
    assert_parse_error(read_pair(MINI_ASF, ":FULLY-SPECIFIED\n:DEGREES\n"), "amc", 2, "no frames");
    assert_parse_error(read_pair(MINI_ASF, ""), "amc", 1, "no frames");
}

#[test]
fn malformed_skeletons_are_refused() {
    let at = |needle: &str| line_of(MINI_ASF, needle);
    let exact = |whole: &str| 1 + MINI_ASF.lines().position(|l| l.trim() == whole).unwrap();
    let cases: [(String, usize, &str); 12] = [
        (MINI_ASF.replace("name spine", "name femur"), at("name spine"), "used twice"),
        (MINI_ASF.replace("femur tibia", "femur shin"), at("femur tibia"), "unknown bone \"shin\""),
        (MINI_ASF.replace("femur tibia", "femur tibia\n    spine tibia"), at("femur tibia") + 1, "second parent"),
        (MINI_ASF.replace("hip femur", "hip femur\n    spine root"), at("hip femur") + 1, "cannot be a child"),
        (MINI_ASF.replace("hip femur", "tibia femur"), at(":hierarchy"), "not connected to the root"),
        (MINI_ASF.replace("dof rx\n", "dof rx tx\n"), exact("dof rx"), "not supported"),
        (MINI_ASF.replace("dof rx\n", "dof rx rw\n"), exact("dof rx"), "unknown dof"),
        (MINI_ASF.replace("axis 10 -30 20 XYZ", "axis 10 -30 20 XXY"), at("axis 10 -30 20"), "permutation of XYZ"),
        (MINI_ASF.replace("direction 0 -1 0.1", "direction 0 0 0"), at("direction 0 -1 0.1"), "direction is zero"),
        (MINI_ASF.replace("length 4.5", "length -4.5"), at("length 4.5"), "must be >= 0"),
        (MINI_ASF.replace("     id 3\n", "     id 3\n     colour red\n"), at("id 3") + 1, "unknown bone field"),
        (MINI_ASF.replace("  angle deg", "  angle grad"), at("angle deg"), "'deg' or 'rad'"),
    ];
    for (asf, line, needle) in &cases {
        let line = *line;
        assert_parse_error(read_pair(asf, MINI_AMC), "asf", line, needle);
    }
}

#[test]
fn binary_garbage_is_refused_as_not_text() {
    let mut asf = MINI_ASF.as_bytes().to_vec();
    asf.splice(30..30, [0xff, 0xfe, 0x00, 0x80]);
    let line = 1 + MINI_ASF.as_bytes()[..30].iter().filter(|&&b| b == b'\n').count();
    assert_parse_error(asf_amc::read(&asf, MINI_AMC.as_bytes()), "asf", line, "not text");
    let garbage: Vec<u8> = (0..4096u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8).collect();
    assert!(matches!(asf_amc::read(MINI_ASF.as_bytes(), &garbage), Err(Error::Parse { .. })));
    assert!(matches!(asf_amc::read(&garbage, MINI_AMC.as_bytes()), Err(Error::Parse { .. })));
}

/// An ASF whose bones form one chain `b0 -> b1 -> ...` under the root.
fn chain_asf(bones: usize) -> String {
    let mut s = String::from(":root\n order TX TY TZ RX RY RZ\n:bonedata\n");
    for i in 0..bones {
        s += &format!(" begin\n  name b{i}\n  direction 0 1 0\n  length 1\n  axis 0 0 0 XYZ\n end\n");
    }
    s += ":hierarchy\n begin\n  root b0\n";
    for i in 1..bones {
        s += &format!("  b{} b{i}\n", i - 1);
    }
    s + " end\n"
}

#[test]
fn size_limits_are_enforced() {
    let amc = "1\nroot 0 0 0 0 0 0\n";
    // 10,000 bones are allowed; the 10,001st is refused at its `begin`.
    let many = chain_asf(10_001);
    let begin_line = 3 + 6 * 10_000 + 1;
    let limits = Limits { max_depth: 20_000, ..Limits::default() };
    assert_parse_error(
        asf_amc::read_with(many.as_bytes(), amc.as_bytes(), CMU_FRAME_TIME, &limits),
        "asf",
        begin_line,
        "more than 10000 bones",
    );
    assert!(asf_amc::read_with(chain_asf(10_000).as_bytes(), amc.as_bytes(), CMU_FRAME_TIME, &limits).is_ok());
    // A chain deeper than the default 256 is refused where the deep bone is attached.
    let deep = chain_asf(300);
    assert_parse_error(read_pair(&deep, amc), "asf", line_of(&deep, "  b255 b256"), "deeper than 256");
    // Frames and values.
    let small = Limits { max_frames: 2, ..Limits::default() };
    assert_parse_error(
        asf_amc::read_with(MINI_ASF.as_bytes(), MINI_AMC.as_bytes(), CMU_FRAME_TIME, &small),
        "amc",
        frame_line(MINI_AMC, 3),
        "more than 2 frames",
    );
    let small = Limits { max_values: 15, ..Limits::default() };
    assert_parse_error(
        asf_amc::read_with(MINI_ASF.as_bytes(), MINI_AMC.as_bytes(), CMU_FRAME_TIME, &small),
        "amc",
        frame_line(MINI_AMC, 2),
        "more than 15 values",
    );
    // The frame time is a parameter, checked.
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let r = asf_amc::read_with(MINI_ASF.as_bytes(), MINI_AMC.as_bytes(), bad, &Limits::default());
        assert!(matches!(r, Err(Error::InvalidParameter { .. })), "{bad}: {r:?}");
    }
}

/// Small deterministic generator for the mutation test.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        self.0 >> 33
    }
}

/// Either a motion or a one-line parse error within the file's lines; anything else fails.
fn check_outcome(result: cpgmotion_core::Result<Motion>, asf: &[u8], amc: &[u8]) -> bool {
    let lines = |b: &[u8]| 1 + b.iter().filter(|&&c| c == b'\n').count();
    match result {
        Ok(m) => {
            assert!(m.values.iter().all(|v| v.is_finite()));
            true
        }
        Err(Error::Parse { line, message }) => {
            let max = if message.starts_with("asf: ") { lines(asf) } else { lines(amc) };
            assert!(message.starts_with("asf: ") || message.starts_with("amc: "), "{message}");
            assert!(line >= 1 && line <= max, "line {line} of {max}: {message}");
            assert!(!message.contains('\n'), "{message}");
            false
        }
        Err(e) => panic!("unexpected error kind: {e:?}"),
    }
}

#[test]
fn every_truncation_and_random_mutation_is_read_or_refused_without_panic() {
    // The real ASF when present (else the small one), with the first frames of an AMC.
    let asf: Vec<u8> = real_if_present().map_or(MINI_ASF.as_bytes().to_vec(), |r| r.asf.as_bytes().to_vec());
    let amc: Vec<u8> = match real_if_present() {
        Some(r) => {
            let end = r.amc.find("\n4\r\n").or_else(|| r.amc.find("\n4\n")).unwrap();
            r.amc.as_bytes()[..end + 1].to_vec()
        }
        None => MINI_AMC.as_bytes().to_vec(),
    };
    assert!(check_outcome(asf_amc::read(&asf, &amc), &asf, &amc));
    let (mut ok, mut refused) = (0, 0);
    let mut tally = |accepted: bool| if accepted { ok += 1 } else { refused += 1 };
    for cut in 0..asf.len() {
        tally(check_outcome(asf_amc::read(&asf[..cut], &amc), &asf[..cut], &amc));
    }
    for cut in 0..amc.len() {
        tally(check_outcome(asf_amc::read(&asf, &amc[..cut]), &asf, &amc[..cut]));
    }
    let mut rng = Lcg(12345);
    let alphabet = b" \t\r\n#:-.0123456789eE(),abcdefrxyzXYZ\xff";
    for _ in 0..3000 {
        let (mut a, mut m) = (asf.clone(), amc.clone());
        for _ in 0..1 + rng.next() % 4 {
            let target = if rng.next() % 2 == 0 { &mut a } else { &mut m };
            let at = (rng.next() as usize) % target.len();
            let byte = alphabet[(rng.next() as usize) % alphabet.len()];
            match rng.next() % 3 {
                0 => target[at] = byte,
                1 => target.insert(at, byte),
                _ => {
                    target.remove(at);
                }
            }
        }
        tally(check_outcome(asf_amc::read(&a, &m), &a, &m));
    }
    // Both outcomes happened: the mutations are neither all harmless nor all fatal.
    assert!(ok > 100 && refused > 1000, "read {ok}, refused {refused}");
}

/// The writer for Blender: every joint but the root is written with three rotations
/// (Blender's importer refuses one or two; ASF joints have 0 to 3), the added ones at 0,
/// so the pose is the same and the captured values come back exactly.
#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn written_as_bvh_every_joint_has_three_rotations_and_the_same_pose() {
    let real = real();
    let m = &real.motion;
    let again = cpgmotion_core::mocap::bvh::read(cpgmotion_core::mocap::bvh::write(m).as_bytes()).unwrap();
    let rotations = |c: &[Channel]| c.iter().filter(|c| matches!(c, Channel::Rotation(_))).count();
    assert!(m.skeleton.joints.iter().skip(1).any(|j| rotations(&j.channels) < 3), "the clip has no joint to pad");
    for (a, b) in m.skeleton.joints.iter().zip(&again.skeleton.joints).skip(1) {
        assert_eq!(rotations(&b.channels), 3, "{}: {:?}", b.name, b.channels);
        assert_eq!(&b.channels[..a.channels.len()], &a.channels[..], "{}: its own channels first", b.name);
    }
    let starts = (m.skeleton.channel_starts(), again.skeleton.channel_starts());
    for f in [0, m.frames() / 2, m.frames() - 1] {
        for (j, joint) in m.skeleton.joints.iter().enumerate() {
            let (own, written) = (&m.frame(f)[starts.0[j]..], &again.frame(f)[starts.1[j]..]);
            let n = joint.channels.len();
            assert_eq!(&written[..n], &own[..n], "frame {f}, {}", joint.name);
            let padded = again.skeleton.joints[j].channels.len() - n;
            assert!(written[n..n + padded].iter().all(|&v| v == 0.0), "frame {f}, {}", joint.name);
        }
        let (p, q) = (kinematics::world_positions(m, f), kinematics::world_positions(&again, f));
        for (a, b) in p.iter().zip(&q) {
            assert!(
                a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-12 * (1.0 + x.abs())),
                "frame {f}: {a:?} vs {b:?}"
            );
        }
    }
}
