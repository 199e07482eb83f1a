//! Skeleton roles on the real clips (CMU MotionBuilder-friendly BVH, CMU ASF/AMC) and on
//! synthetic skeletons of the other conventions; left and right by geometry; TOML
//! overrides.

use cpgmotion_core::error::Error;
use cpgmotion_core::mocap::roles::{assign_roles, assign_roles_in_pose, roles_from_toml, Role, RoleMap};
use cpgmotion_core::mocap::{asf_amc, bvh, world_positions, Axis, Channel, Joint, Motion, Skeleton};

mod support;
use support::{bvh_files, mocap_dir};

// ---------------------------------------------------------------------------------------
// Helpers

/// The joint name of each role, "-" where none.
fn role_names(map: &RoleMap, skeleton: &Skeleton) -> Vec<(&'static str, String)> {
    Role::ALL
        .iter()
        .map(|&r| (r.name(), map.get(r).map_or("-".to_string(), |j| skeleton.joints[j].name.clone())))
        .collect()
}

/// (role, joint name) for every role: `axis` gives pelvis, spine, chest, neck, head;
/// `limb(role, side)` the joint of a limb role (`role` as in `knee`, `side` "l" or "r");
/// "-" for no joint.
fn expect(axis: [&str; 5], limb: impl Fn(&str, &str) -> String) -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = ["pelvis", "spine", "chest", "neck", "head"]
        .iter()
        .zip(axis)
        .map(|(r, j)| (r.to_string(), j.to_string()))
        .collect();
    for side in ["l", "r"] {
        for role in ["hip", "knee", "ankle", "toe", "clavicle", "shoulder", "elbow", "wrist"] {
            v.push((format!("{role}_{side}"), limb(role, side)));
        }
    }
    v
}

/// Asserts the joint of every role.
fn assert_roles(what: &str, map: &RoleMap, skeleton: &Skeleton, expected: &[(String, String)]) {
    assert_eq!(expected.len(), Role::COUNT, "{what}: the expectation must list every role");
    let got = role_names(map, skeleton);
    for (role, joint) in expected {
        let found = got.iter().find(|(r, _)| r == role).map(|(_, j)| j);
        assert_eq!(found, Some(joint), "{what}: role {role}; all roles: {got:?}");
    }
}

/// Builds a skeleton from (name, parent, offset) rows, parents first; the root has six
/// channels, the others three rotations. End Sites are given separately.
fn skeleton(rows: &[(String, String, [f64; 3])], ends: &[(&str, [f64; 3])]) -> Skeleton {
    let mut joints: Vec<Joint> = Vec::new();
    for (name, parent, offset) in rows {
        let parent = (!parent.is_empty())
            .then(|| joints.iter().position(|j| &j.name == parent).unwrap_or_else(|| panic!("no parent {parent}")));
        let rot = vec![Channel::Rotation(Axis::Z), Channel::Rotation(Axis::Y), Channel::Rotation(Axis::X)];
        let channels = if parent.is_none() {
            [vec![Channel::Position(Axis::X), Channel::Position(Axis::Y), Channel::Position(Axis::Z)], rot].concat()
        } else {
            rot
        };
        joints.push(Joint { name: name.clone(), parent, offset: *offset, channels, end_site: None });
    }
    for (name, e) in ends {
        let j = joints.iter_mut().find(|j| j.name == *name).unwrap_or_else(|| panic!("no joint {name}"));
        j.end_site = Some(*e);
    }
    Skeleton { joints }
}

/// One frame of zeros: the rest pose.
fn motion(skeleton: Skeleton) -> Motion {
    let n = skeleton.n_channels();
    Motion::new(skeleton, 1.0 / 120.0, vec![0.0; n]).unwrap()
}

/// Rows for a body: `center` rows as given; `side` rows for the left side (positive x)
/// and mirrored for the right (x negated), with the placeholders `{Side}` (Left/Right),
/// `{side}` (left/right), `{S}` (L/R) and `{s}` (l/r) filled in.
fn body(center: &[(&str, &str, [f64; 3])], side: &[(&str, &str, [f64; 3])]) -> Vec<(String, String, [f64; 3])> {
    let fill = |t: &str, left: bool| {
        let [a, b, c, d] = if left { ["Left", "left", "L", "l"] } else { ["Right", "right", "R", "r"] };
        t.replace("{Side}", a).replace("{side}", b).replace("{S}", c).replace("{s}", d)
    };
    let mut rows: Vec<_> = center.iter().map(|(n, p, o)| (n.to_string(), p.to_string(), *o)).collect();
    for left in [true, false] {
        let sign = if left { 1.0 } else { -1.0 };
        rows.extend(side.iter().map(|(n, p, o)| (fill(n, left), fill(p, left), [sign * o[0], o[1], o[2]])));
    }
    rows
}

/// End Sites on both sides, mirrored like [`body`].
fn side_ends(center: &[(&str, [f64; 3])], side: &[(&'static str, [f64; 3])]) -> Vec<(String, [f64; 3])> {
    let mut out: Vec<_> = center.iter().map(|(n, e)| (n.to_string(), *e)).collect();
    for (a, b, c, d, sign) in [("Left", "left", "L", "l", 1.0), ("Right", "right", "R", "r", -1.0)] {
        for (n, e) in side {
            let name = n.replace("{Side}", a).replace("{side}", b).replace("{S}", c).replace("{s}", d);
            out.push((name, [sign * e[0], e[1], e[2]]));
        }
    }
    out
}

fn build(rows: &[(String, String, [f64; 3])], ends: &[(String, [f64; 3])]) -> Skeleton {
    let ends: Vec<(&str, [f64; 3])> = ends.iter().map(|(n, e)| (n.as_str(), *e)).collect();
    skeleton(rows, &ends)
}

type Rows = Vec<(&'static str, &'static str, [f64; 3])>;
type Ends = Vec<(&'static str, [f64; 3])>;

/// The CMU MotionBuilder-friendly skeleton (the offsets of cmu_02_01_walk.bvh).
fn cmu_mb() -> Skeleton {
    cmu_mb_with(|_, _| {})
}

/// The CMU-MB skeleton after `edit` changed its left-side rows and End Sites (mirrored to
/// the right).
fn cmu_mb_with(edit: impl FnOnce(&mut Rows, &mut Ends)) -> Skeleton {
    let center: Rows = vec![
        ("Hips", "", [0.0, 0.0, 0.0]),
        ("LowerBack", "Hips", [0.0, 0.0, 0.0]),
        ("Spine", "LowerBack", [0.0196, 2.0545, -0.1411]),
        ("Spine1", "Spine", [0.0102, 2.0644, -0.0592]),
        ("Neck", "Spine1", [0.0, 0.0, 0.0]),
        ("Neck1", "Neck", [0.0071, 1.5671, 0.1497]),
        ("Head", "Neck1", [0.0343, 1.5604, -0.1001]),
    ];
    let mut side: Rows = vec![
        ("{S}HipJoint", "Hips", [0.0, 0.0, 0.0]),
        ("{Side}UpLeg", "{S}HipJoint", [1.6567, -1.8028, 0.6248]),
        ("{Side}Leg", "{Side}UpLeg", [2.5972, -7.1358, 0.0]),
        ("{Side}Foot", "{Side}Leg", [2.4924, -6.8477, 0.0]),
        ("{Side}ToeBase", "{Side}Foot", [0.1970, -0.5414, 2.1458]),
        ("{Side}Shoulder", "Spine1", [0.0, 0.0, 0.0]),
        ("{Side}Arm", "{Side}Shoulder", [3.5421, 0.9044, -0.1736]),
        ("{Side}ForeArm", "{Side}Arm", [4.8651, 0.0, 0.0]),
        ("{Side}Hand", "{Side}ForeArm", [3.3555, 0.0, 0.0]),
        ("{Side}FingerBase", "{Side}Hand", [0.0, 0.0, 0.0]),
        ("{Side}HandIndex1", "{Side}FingerBase", [0.6612, 0.0, 0.0]),
        ("{S}Thumb", "{Side}Hand", [0.0, 0.0, 0.0]),
    ];
    let mut ends: Ends = vec![
        ("{Side}ToeBase", [0.0, 0.0, 1.1125]),
        ("{Side}HandIndex1", [0.5331, 0.0, 0.0]),
        ("{S}Thumb", [0.5412, 0.0, 0.5412]),
    ];
    edit(&mut side, &mut ends);
    build(&body(&center, &side), &side_ends(&[("Head", [0.0131, 1.6256, -0.0527])], &ends))
}

/// What a CMU-MB skeleton must give; `left` is the name prefix ("Left" or "Right") of
/// the joints on the character's left (swapped for a mirrored skeleton).
fn cmu_mb_expected(left: &str, right: &str) -> Vec<(String, String)> {
    expect(["Hips", "LowerBack", "Spine1", "Neck", "Head"], |role, side| {
        let prefix = if side == "l" { left } else { right };
        let bone = match role {
            "hip" => "UpLeg",
            "knee" => "Leg",
            "ankle" => "Foot",
            "toe" => "ToeBase",
            "clavicle" => "Shoulder",
            "shoulder" => "Arm",
            "elbow" => "ForeArm",
            _ => "Hand",
        };
        format!("{prefix}{bone}")
    })
}

// ---------------------------------------------------------------------------------------
// Role names and the map

#[test]
fn role_names_are_the_controller_names_and_parse_back() {
    let names: Vec<&str> = Role::ALL.iter().map(|r| r.name()).collect();
    let expected = "pelvis spine chest neck head hip_l knee_l ankle_l toe_l clavicle_l shoulder_l elbow_l wrist_l \
                    hip_r knee_r ankle_r toe_r clavicle_r shoulder_r elbow_r wrist_r";
    assert_eq!(names.join(" "), expected);
    for r in Role::ALL {
        assert_eq!(Role::parse(r.name()), Some(r));
        assert_eq!(r.name().parse::<Role>(), Ok(r));
        assert_eq!(Role::parse(&r.name().to_uppercase()), Some(r), "parsing ignores case");
        assert_eq!(r.mirrored().mirrored(), r);
    }
    assert_eq!(Role::KneeL.mirrored(), Role::KneeR);
    assert_eq!(Role::Head.mirrored(), Role::Head);
    assert_eq!(Role::parse("knee"), None);
    let err = "kne_l".parse::<Role>().unwrap_err().to_string();
    assert!(err.contains("unknown role `kne_l`") && !err.contains('\n'), "{err}");
}

#[test]
fn role_map_keeps_one_joint_per_role_and_one_role_per_joint() {
    let mut map = RoleMap::new();
    assert!(map.is_empty());
    map.set(Role::KneeL, Some(3));
    map.set(Role::Pelvis, Some(0));
    map.set(Role::HipL, Some(2));
    assert_eq!(
        map.iter().collect::<Vec<_>>(),
        vec![(Role::Pelvis, 0), (Role::HipL, 2), (Role::KneeL, 3)],
        "listed in the fixed order"
    );
    assert_eq!(map.role_of(3), Some(Role::KneeL));
    map.set(Role::AnkleL, Some(3));
    assert_eq!(map.get(Role::KneeL), None, "joint 3 moved to ankle_l, so knee_l lost it");
    assert_eq!(map.role_of(3), Some(Role::AnkleL));
    map.set(Role::HipL, Some(4));
    assert_eq!(map.role_of(2), None);
    map.set(Role::HipL, None);
    assert_eq!(map.len(), 2);
}

// ---------------------------------------------------------------------------------------
// Real clips

/// A copy of `motion` whose joints are called j0, j1, ...: no name hints at all.
fn anonymous(motion: &Motion) -> Motion {
    let mut m = motion.clone();
    for (i, joint) in m.skeleton.joints.iter_mut().enumerate() {
        joint.name = format!("j{i}");
    }
    m
}

/// Roles from the joint positions of every `step`-th frame, with the names and without
/// any, must equal `expected` (from the rest pose and names).
fn assert_same_in_every_pose(what: &str, motion: &Motion, expected: &RoleMap, step: usize) -> usize {
    let anon = anonymous(motion);
    let mut checked = 0;
    for frame in (0..motion.frames()).step_by(step) {
        let positions = world_positions(motion, frame);
        let named = assign_roles_in_pose(&motion.skeleton, &positions);
        assert_eq!(named, *expected, "{what}: frame {frame}: {:?}", role_names(&named, &motion.skeleton));
        let unnamed = assign_roles_in_pose(&anon.skeleton, &positions);
        assert_eq!(
            unnamed,
            *expected,
            "{what}: frame {frame} without names: {:?}",
            role_names(&unnamed, &motion.skeleton)
        );
        checked += 1;
    }
    checked
}

/// Every BVH clip (all CMU MotionBuilder-friendly): the roles from names and rest pose;
/// the same from the rest pose without names; and the same from the posed joints of every
/// fifth frame (walking, running, turning, dancing, bending, twisting), with and without
/// names.
#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn cmu_motionbuilder_clips() {
    let dir = mocap_dir();
    // conventions/ holds the same captures on other skeletons (below).
    let files: Vec<_> = bvh_files(&dir).into_iter().filter(|p| !p.starts_with(dir.join("conventions"))).collect();
    assert!(files.len() >= 19, "expected the shared BVH clips, found {}", files.len());
    let expected = cmu_mb_expected("Left", "Right");
    let mut frames = 0;
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let motion = bvh::read(&std::fs::read(path).unwrap()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let map = assign_roles(&motion);
        assert_roles(&name, &map, &motion.skeleton, &expected);
        let unnamed = assign_roles(&anonymous(&motion));
        assert_eq!(unnamed, map, "{name} without names: {:?}", role_names(&unnamed, &motion.skeleton));
        frames += assert_same_in_every_pose(&name, &motion, &map, 5);
    }
    println!("{} clips, {frames} posed frames checked", files.len());
}

/// The same CMU captures as exported for Daz and for 3dsMax: the names mean other bones
/// there ("LeftShoulder" is the upper arm in 3dsMax's), and every pose keeps the roles.
#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn cmu_captures_on_the_daz_and_3dsmax_skeletons() {
    let dir = mocap_dir().join("conventions");
    for (file, expected) in [
        ("cmu_05_01_walk_dazfriendly.bvh", daz_expected()),
        ("cmu_131_01_maxfriendly.bvh", max_expected(["Hips", "lowerback", "Chest2", "lowerneck", "Head"])),
    ] {
        let motion = bvh::read(&std::fs::read(dir.join(file)).unwrap()).unwrap_or_else(|e| panic!("{file}: {e}"));
        let map = assign_roles(&motion);
        assert_roles(file, &map, &motion.skeleton, &expected);
        assert_same_in_every_pose(file, &motion, &map, 25);
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn cmu_asf_amc_clip() {
    let dir = mocap_dir();
    let asf = std::fs::read(dir.join("other/asf_amc/cmu_01.asf")).unwrap();
    let amc = std::fs::read(dir.join("other/asf_amc/cmu_01_01_forward_hops_turn.amc")).unwrap();
    let motion = asf_amc::read(&asf, &amc).unwrap();
    let map = assign_roles(&motion);
    assert_roles("cmu_01 ASF/AMC", &map, &motion.skeleton, &asf_expected());
    assert_eq!(assign_roles(&anonymous(&motion)), map, "without names");
    assert_same_in_every_pose("cmu_01 ASF/AMC", &motion, &map, 25);
}

fn asf_expected() -> Vec<(String, String)> {
    expect(["root", "lowerback", "thorax", "lowerneck", "head"], |role, side| {
        let bone = match role {
            "hip" => "femur",
            "knee" => "tibia",
            "ankle" => "foot",
            "toe" => "toes",
            "clavicle" => "clavicle",
            "shoulder" => "humerus",
            "elbow" => "radius",
            _ => "wrist",
        };
        format!("{side}{bone}")
    })
}

/// The ASF skeleton of CMU subject 1 (joints at the bones' starts, offsets = the parent
/// bone's length x direction).
fn asf_by_hand() -> Skeleton {
    let rows = body(
        &[
            ("root", "", [0.0, 0.0, 0.0]),
            ("lowerback", "root", [0.0, 0.0, 0.0]),
            ("upperback", "lowerback", [0.0283, 2.0356, -0.1934]),
            ("thorax", "upperback", [0.0567, 2.0489, -0.0427]),
            ("lowerneck", "thorax", [0.0408, 2.0639, 0.0483]),
            ("upperneck", "lowerneck", [-0.0542, 1.7463, 0.1720]),
            ("head", "upperneck", [0.1041, 1.7614, -0.1240]),
        ],
        &[
            ("{s}hipjoint", "root", [0.0, 0.0, 0.0]),
            ("{s}femur", "{s}hipjoint", [1.3631, -1.7946, 0.8393]),
            ("{s}tibia", "{s}femur", [2.4481, -6.7261, 0.0]),
            ("{s}foot", "{s}tibia", [2.5622, -7.0396, 0.0]),
            ("{s}toes", "{s}foot", [0.1576, -0.4331, 2.3225]),
            ("{s}clavicle", "thorax", [0.0408, 2.0639, 0.0483]),
            ("{s}humerus", "{s}clavicle", [3.3624, 1.2009, -0.3112]),
            ("{s}radius", "{s}humerus", [4.983, 0.0, 0.0]),
            ("{s}wrist", "{s}radius", [3.4836, 0.0, 0.0]),
            ("{s}hand", "{s}wrist", [1.7418, 0.0, 0.0]),
            ("{s}fingers", "{s}hand", [0.7153, 0.0, 0.0]),
            ("{s}thumb", "{s}wrist", [1.7418, 0.0, 0.0]),
        ],
    );
    let ends = side_ends(
        &[("head", [0.0372, 1.7705, -0.0624])],
        &[("{s}toes", [0.0, 0.0, 1.1897]), ("{s}fingers", [0.5767, 0.0, 0.0]), ("{s}thumb", [0.5855, 0.0, 0.5855])],
    );
    build(&rows, &ends)
}

/// The ASF skeleton of CMU subject 1 built by hand (joints at the bones' starts, offsets
/// = the parent bone's length x direction), independent of the ASF reader.
#[test]
fn asf_bone_names_by_hand() {
    let skel = asf_by_hand();
    let map = assign_roles(&motion(skel.clone()));
    assert_roles("ASF by hand", &map, &skel, &asf_expected());
}

// ---------------------------------------------------------------------------------------
// Synthetic skeletons of the other conventions

#[test]
fn cmu_motionbuilder_synthetic_helpers_get_no_role() {
    let skel = cmu_mb();
    let map = assign_roles(&motion(skel.clone()));
    assert_roles("CMU-MB", &map, &skel, &cmu_mb_expected("Left", "Right"));
    for helper in ["LHipJoint", "RHipJoint", "LeftFingerBase", "LeftHandIndex1", "LThumb", "Neck1"] {
        assert_eq!(map.role_of(skel.index_of(helper).unwrap()), None, "{helper} must not take a role");
    }
}

/// The Daz-friendly skeleton.
fn daz() -> Skeleton {
    let rows = body(
        &[
            ("hip", "", [0.0, 0.0, 0.0]),
            ("abdomen", "hip", [0.0, 8.0, -1.0]),
            ("chest", "abdomen", [0.0, 20.0, 0.5]),
            ("neck", "chest", [0.0, 22.0, -1.5]),
            ("head", "neck", [0.0, 8.5, 1.0]),
            ("leftEye", "head", [3.0, 8.0, 8.0]),
            ("rightEye", "head", [-3.0, 8.0, 8.0]),
        ],
        &[
            ("{s}Buttock", "hip", [8.7782, 4.3508, 1.2192]),
            ("{s}Thigh", "{s}Buttock", [0.0, -1.7069, -2.1946]),
            ("{s}Shin", "{s}Thigh", [0.0, -36.8199, 0.7315]),
            ("{s}Foot", "{s}Shin", [-0.7315, -45.1104, -5.1206]),
            ("{s}Collar", "chest", [3.5, 19.0, -1.0]),
            ("{s}Shldr", "{s}Collar", [13.0, 0.0, 0.0]),
            ("{s}ForeArm", "{s}Shldr", [27.0, 0.0, 0.0]),
            ("{s}Hand", "{s}ForeArm", [26.0, 0.0, 0.0]),
            ("{s}Thumb1", "{s}Hand", [2.0, -1.0, 3.0]),
            ("{s}Thumb2", "{s}Thumb1", [3.0, 0.0, 1.0]),
            ("{s}Index1", "{s}Hand", [9.0, 0.0, 2.0]),
            ("{s}Index2", "{s}Index1", [4.0, 0.0, 0.0]),
            ("{s}Mid1", "{s}Hand", [9.0, 0.0, 0.0]),
            ("{s}Mid2", "{s}Mid1", [4.0, 0.0, 0.0]),
        ],
    );
    let ends = side_ends(&[], &[("{s}Foot", [1.1221, -3.6996, 12.103])]);
    build(&rows, &ends)
}

/// Daz-friendly: `hip` is the pelvis, collars and buttocks, no toes, fingers on the hand.
/// The roles of the Daz-friendly skeleton: `lThigh` is the hip, `lShldr` the upper arm,
/// and it has no toe joint.
fn daz_expected() -> Vec<(String, String)> {
    expect(["hip", "abdomen", "chest", "neck", "head"], |role, side| match role {
        "hip" => format!("{side}Thigh"),
        "knee" => format!("{side}Shin"),
        "ankle" => format!("{side}Foot"),
        "toe" => "-".to_string(),
        "clavicle" => format!("{side}Collar"),
        "shoulder" => format!("{side}Shldr"),
        "elbow" => format!("{side}ForeArm"),
        _ => format!("{side}Hand"),
    })
}

#[test]
fn daz_friendly() {
    let skel = daz();
    let map = assign_roles(&motion(skel.clone()));
    let expected = daz_expected();
    assert_roles("Daz", &map, &skel, &expected);
}

/// The CMU 3dsMax-friendly skeleton.
fn max_friendly() -> Skeleton {
    let rows = body(
        &[
            ("Hips", "", [0.0, 0.0, 0.0]),
            ("LowerBack", "Hips", [0.0, 0.0, 0.0]),
            ("Spine", "LowerBack", [0.0196, 2.0545, -0.1411]),
            ("Spine1", "Spine", [0.0102, 2.0644, -0.0592]),
            ("Neck", "Spine1", [0.0, 0.0, 0.0]),
            ("Neck1", "Neck", [0.0071, 1.5671, 0.1497]),
            ("Head", "Neck1", [0.0343, 1.5604, -0.1001]),
        ],
        &[
            ("{S}HipJoint", "Hips", [0.0, 0.0, 0.0]),
            ("{Side}Hip", "{S}HipJoint", [1.6567, -1.8028, 0.6248]),
            ("{Side}Knee", "{Side}Hip", [2.5972, -7.1358, 0.0]),
            ("{Side}Ankle", "{Side}Knee", [2.4924, -6.8477, 0.0]),
            ("{Side}Toe", "{Side}Ankle", [0.1970, -0.5414, 2.1458]),
            ("{Side}Collar", "Spine1", [0.0, 0.0, 0.0]),
            ("{Side}Shoulder", "{Side}Collar", [3.5421, 0.9044, -0.1736]),
            ("{Side}Elbow", "{Side}Shoulder", [4.8651, 0.0, 0.0]),
            ("{Side}Wrist", "{Side}Elbow", [3.3555, 0.0, 0.0]),
            ("{S}Fingers", "{Side}Wrist", [0.6612, 0.0, 0.0]),
            ("{S}Thumb", "{Side}Wrist", [0.0, 0.0, 0.0]),
        ],
    );
    let ends = side_ends(
        &[("Head", [0.0, 1.6, 0.0])],
        &[("{Side}Toe", [0.0, 0.0, 1.1]), ("{S}Fingers", [0.5, 0.0, 0.0]), ("{S}Thumb", [0.5, 0.0, 0.5])],
    );
    build(&rows, &ends)
}

/// The roles of a 3dsMax-friendly skeleton with the axis joints `axis`: `LeftCollar` is
/// the clavicle and `LeftShoulder` the upper arm.
fn max_expected(axis: [&str; 5]) -> Vec<(String, String)> {
    expect(axis, |role, side| {
        let prefix = if side == "l" { "Left" } else { "Right" };
        let bone = match role {
            "hip" => "Hip",
            "knee" => "Knee",
            "ankle" => "Ankle",
            "toe" => "Toe",
            "clavicle" => "Collar",
            "shoulder" => "Shoulder",
            "elbow" => "Elbow",
            _ => "Wrist",
        };
        format!("{prefix}{bone}")
    })
}

/// 3dsMax-friendly CMU: `LeftCollar` is the clavicle and `LeftShoulder` the upper arm.
#[test]
fn max_friendly_left_shoulder_is_the_upper_arm() {
    let skel = max_friendly();
    let map = assign_roles(&motion(skel.clone()));
    let expected = max_expected(["Hips", "LowerBack", "Spine1", "Neck", "Head"]);
    assert_roles("3dsMax", &map, &skel, &expected);
}

/// Mixamo: `mixamorig:` prefix, three spine joints, `LeftShoulder` is the clavicle, end
/// joints (`HeadTop_End`, `LeftToe_End`) that must not take the head or the toe.
#[test]
fn mixamo() {
    let rows = body(
        &[
            ("mixamorig:Hips", "", [0.0, 100.0, 0.0]),
            ("mixamorig:Spine", "mixamorig:Hips", [0.0, 9.9, 0.5]),
            ("mixamorig:Spine1", "mixamorig:Spine", [0.0, 11.6, 0.0]),
            ("mixamorig:Spine2", "mixamorig:Spine1", [0.0, 13.2, 0.0]),
            ("mixamorig:Neck", "mixamorig:Spine2", [0.0, 14.9, 0.0]),
            ("mixamorig:Head", "mixamorig:Neck", [0.0, 9.4, 2.9]),
            ("mixamorig:HeadTop_End", "mixamorig:Head", [0.0, 18.5, 5.7]),
        ],
        &[
            ("mixamorig:{Side}UpLeg", "mixamorig:Hips", [9.1, -6.6, -0.3]),
            ("mixamorig:{Side}Leg", "mixamorig:{Side}UpLeg", [0.0, -42.6, -0.5]),
            ("mixamorig:{Side}Foot", "mixamorig:{Side}Leg", [0.0, -40.9, -2.7]),
            ("mixamorig:{Side}ToeBase", "mixamorig:{Side}Foot", [0.0, -6.5, 12.5]),
            ("mixamorig:{Side}Toe_End", "mixamorig:{Side}ToeBase", [0.0, 0.0, 7.6]),
            ("mixamorig:{Side}Shoulder", "mixamorig:Spine2", [6.1, 12.5, 0.0]),
            ("mixamorig:{Side}Arm", "mixamorig:{Side}Shoulder", [12.9, 0.0, 0.0]),
            ("mixamorig:{Side}ForeArm", "mixamorig:{Side}Arm", [27.4, 0.0, 0.0]),
            ("mixamorig:{Side}Hand", "mixamorig:{Side}ForeArm", [27.6, 0.0, 0.0]),
            ("mixamorig:{Side}HandIndex1", "mixamorig:{Side}Hand", [9.5, 0.0, 2.8]),
            ("mixamorig:{Side}HandIndex2", "mixamorig:{Side}HandIndex1", [3.9, 0.0, 0.0]),
            ("mixamorig:{Side}HandIndex3", "mixamorig:{Side}HandIndex2", [3.0, 0.0, 0.0]),
            ("mixamorig:{Side}HandIndex4", "mixamorig:{Side}HandIndex3", [2.6, 0.0, 0.0]),
            ("mixamorig:{Side}HandThumb1", "mixamorig:{Side}Hand", [3.0, -1.0, 3.0]),
        ],
    );
    let skel = build(&rows, &[]);
    let map = assign_roles(&motion(skel.clone()));
    let axis = ["mixamorig:Hips", "mixamorig:Spine", "mixamorig:Spine2", "mixamorig:Neck", "mixamorig:Head"];
    let expected = expect(axis, |role, side| {
        let prefix = if side == "l" { "Left" } else { "Right" };
        let bone = match role {
            "hip" => "UpLeg",
            "knee" => "Leg",
            "ankle" => "Foot",
            "toe" => "ToeBase",
            "clavicle" => "Shoulder",
            "shoulder" => "Arm",
            "elbow" => "ForeArm",
            _ => "Hand",
        };
        format!("mixamorig:{prefix}{bone}")
    });
    assert_roles("Mixamo", &map, &skel, &expected);
}

/// `UpperLeg_L` style with an in-chain twist joint between forearm and hand: the twist
/// is a helper and must not become the elbow.
#[test]
fn upper_leg_underscore_side_style_with_twist_joints() {
    let rows = body(
        &[
            ("Pelvis", "", [0.0, 95.0, 0.0]),
            ("Spine", "Pelvis", [0.0, 10.0, 0.0]),
            ("Chest", "Spine", [0.0, 25.0, 0.0]),
            ("Neck", "Chest", [0.0, 20.0, 0.0]),
            ("Head", "Neck", [0.0, 10.0, 0.0]),
        ],
        &[
            ("UpperLeg_{S}", "Pelvis", [9.0, -5.0, 0.0]),
            ("LowerLeg_{S}", "UpperLeg_{S}", [0.0, -42.0, 0.0]),
            ("Foot_{S}", "LowerLeg_{S}", [0.0, -42.0, 0.0]),
            ("Toes_{S}", "Foot_{S}", [0.0, -6.0, 12.0]),
            ("Shoulder_{S}", "Chest", [5.0, 17.0, 0.0]),
            ("UpperArm_{S}", "Shoulder_{S}", [13.0, 0.0, 0.0]),
            ("LowerArm_{S}", "UpperArm_{S}", [27.0, 0.0, 0.0]),
            ("LowerArmTwist_{S}", "LowerArm_{S}", [14.0, 0.0, 0.0]),
            ("Hand_{S}", "LowerArmTwist_{S}", [13.0, 0.0, 0.0]),
        ],
    );
    let ends =
        side_ends(&[("Head", [0.0, 18.0, 0.0])], &[("Toes_{S}", [0.0, 0.0, 7.0]), ("Hand_{S}", [18.0, 0.0, 0.0])]);
    let skel = build(&rows, &ends);
    let map = assign_roles(&motion(skel.clone()));
    let expected = expect(["Pelvis", "Spine", "Chest", "Neck", "Head"], |role, side| {
        let bone = match role {
            "hip" => "UpperLeg",
            "knee" => "LowerLeg",
            "ankle" => "Foot",
            "toe" => "Toes",
            "clavicle" => "Shoulder",
            "shoulder" => "UpperArm",
            "elbow" => "LowerArm",
            _ => "Hand",
        };
        format!("{bone}_{}", side.to_uppercase())
    });
    assert_roles("UpperLeg_L", &map, &skel, &expected);
}

/// Plain English names, with a "left shoulder" that is the upper-arm joint and a
/// "left hip" that is the thigh.
#[test]
fn plain_english() {
    let rows = body(
        &[
            ("pelvis", "", [0.0, 0.0, 0.0]),
            ("spine", "pelvis", [0.0, 10.0, 0.0]),
            ("chest", "spine", [0.0, 25.0, 0.0]),
            ("neck", "chest", [0.0, 20.0, 0.0]),
            ("head", "neck", [0.0, 10.0, 0.0]),
        ],
        &[
            ("{side} hip", "pelvis", [9.0, -5.0, 0.0]),
            ("{side} knee", "{side} hip", [0.0, -42.0, 0.0]),
            ("{side} ankle", "{side} knee", [0.0, -42.0, 0.0]),
            ("{side} toe", "{side} ankle", [0.0, -6.0, 12.0]),
            ("{side} collarbone", "chest", [5.0, 17.0, 0.0]),
            ("{side} shoulder", "{side} collarbone", [13.0, 0.0, 0.0]),
            ("{side} elbow", "{side} shoulder", [27.0, 0.0, 0.0]),
            ("{side} wrist", "{side} elbow", [26.0, 0.0, 0.0]),
            ("{side} hand", "{side} wrist", [8.0, 0.0, 0.0]),
        ],
    );
    let skel = build(&rows, &side_ends(&[], &[("{side} toe", [0.0, 0.0, 6.0]), ("{side} hand", [10.0, 0.0, 0.0])]));
    let map = assign_roles(&motion(skel.clone()));
    let expected = expect(["pelvis", "spine", "chest", "neck", "head"], |role, side| {
        let word = if side == "l" { "left" } else { "right" };
        let bone = if role == "clavicle" { "collarbone" } else { role };
        format!("{word} {bone}")
    });
    assert_roles("plain English", &map, &skel, &expected);
}

/// 3ds Max Biped names (`Bip01 ` prefix): the arms hang from the joint named neck.
#[test]
fn biped_prefix() {
    let rows = body(
        &[
            ("Bip01", "", [0.0, 0.0, 0.0]),
            ("Bip01 Pelvis", "Bip01", [0.0, 0.0, 0.0]),
            ("Bip01 Spine", "Bip01 Pelvis", [0.0, 10.0, 0.0]),
            ("Bip01 Spine1", "Bip01 Spine", [0.0, 15.0, 0.0]),
            ("Bip01 Neck", "Bip01 Spine1", [0.0, 25.0, 0.0]),
            ("Bip01 Head", "Bip01 Neck", [0.0, 8.0, 0.0]),
            ("Bip01 HeadNub", "Bip01 Head", [0.0, 18.0, 0.0]),
        ],
        &[
            ("Bip01 {S} Thigh", "Bip01 Spine", [9.0, -15.0, 0.0]),
            ("Bip01 {S} Calf", "Bip01 {S} Thigh", [0.0, -42.0, 0.0]),
            ("Bip01 {S} Foot", "Bip01 {S} Calf", [0.0, -42.0, 0.0]),
            ("Bip01 {S} Toe0", "Bip01 {S} Foot", [0.0, -6.0, 12.0]),
            ("Bip01 {S} Toe0Nub", "Bip01 {S} Toe0", [0.0, 0.0, 6.0]),
            ("Bip01 {S} Clavicle", "Bip01 Neck", [3.0, 0.0, 0.0]),
            ("Bip01 {S} UpperArm", "Bip01 {S} Clavicle", [14.0, 0.0, 0.0]),
            ("Bip01 {S} Forearm", "Bip01 {S} UpperArm", [27.0, 0.0, 0.0]),
            ("Bip01 {S} Hand", "Bip01 {S} Forearm", [26.0, 0.0, 0.0]),
            ("Bip01 {S} Finger0", "Bip01 {S} Hand", [3.0, 0.0, 3.0]),
            ("Bip01 {S} Finger1", "Bip01 {S} Hand", [9.0, 0.0, 1.0]),
        ],
    );
    let skel = build(&rows, &[]);
    let map = assign_roles(&motion(skel.clone()));
    let expected = expect(["Bip01 Pelvis", "Bip01 Spine", "Bip01 Spine1", "Bip01 Neck", "Bip01 Head"], |role, side| {
        let bone = match role {
            "hip" => "Thigh",
            "knee" => "Calf",
            "ankle" => "Foot",
            "toe" => "Toe0",
            "clavicle" => "Clavicle",
            "shoulder" => "UpperArm",
            "elbow" => "Forearm",
            _ => "Hand",
        };
        format!("Bip01 {} {bone}", side.to_uppercase())
    });
    assert_roles("Biped", &map, &skel, &expected);
}

/// No names at all (j0, j1, ...): the CMU-MB, Daz, 3dsMax and ASF skeletons renamed;
/// topology and geometry alone must give the same joints as with the names.
#[test]
fn no_names_topology_and_geometry_only() {
    for (what, named) in [("CMU-MB", cmu_mb()), ("Daz", daz()), ("3dsMax", max_friendly()), ("ASF", asf_by_hand())] {
        let by_name = assign_roles(&motion(named.clone()));
        let by_shape = assign_roles(&anonymous(&motion(named.clone())));
        assert!(by_shape.len() >= Role::COUNT - 2, "{what}: roles found: {:?}", role_names(&by_shape, &named));
        assert_eq!(by_shape, by_name, "{what} without names: {:?}", role_names(&by_shape, &named));
    }
}

/// Subject 05's arm proportions (forearm 2.44, under half the upper arm's 5.42) and no
/// fingers: bone lengths would put the wrist at the forearm, the name `LeftHand` must
/// anchor it.
#[test]
fn hand_name_anchors_the_wrist_where_lengths_mislead() {
    let skel = cmu_mb_with(|rows, ends| {
        for (name, _, offset) in rows.iter_mut() {
            match *name {
                "{Side}Arm" => *offset = [3.449, 0.503, 0.219],
                "{Side}ForeArm" => *offset = [5.419, 0.0, 0.0],
                "{Side}Hand" => *offset = [2.444, 0.0, 0.0],
                _ => {}
            }
        }
        rows.retain(|(name, _, _)| !["{Side}FingerBase", "{Side}HandIndex1", "{S}Thumb"].contains(name));
        *ends = vec![("{Side}ToeBase", [0.0, 0.0, 1.1]), ("{Side}Hand", [1.5, 0.0, 0.0])];
    });
    let map = assign_roles(&motion(skel.clone()));
    assert_roles("short forearm, no fingers", &map, &skel, &cmu_mb_expected("Left", "Right"));
}

/// Unnamed joints at the same place as the knee and the elbow (zero offsets) make one
/// point with them: the knee and elbow stay `LeftLeg` and `LeftForeArm`, not the extra
/// joint right above the ankle or wrist; the same without any names.
#[test]
fn coincident_joints_count_as_one_point() {
    let skel = cmu_mb_with(|rows, _| {
        for (name, parent, _) in rows.iter_mut() {
            match *name {
                "{Side}Foot" => *parent = "j{Side}Knee2",
                "{Side}Hand" => *parent = "j{Side}Elbow2",
                _ => {}
            }
        }
        let at = |rows: &Rows, name: &str| rows.iter().position(|r| r.0 == name).unwrap();
        let knee = at(rows, "{Side}Leg");
        rows.insert(knee + 1, ("j{Side}Knee2", "{Side}Leg", [0.0; 3]));
        let elbow = at(rows, "{Side}ForeArm");
        rows.insert(elbow + 1, ("j{Side}Elbow2", "{Side}ForeArm", [0.0; 3]));
    });
    let map = assign_roles(&motion(skel.clone()));
    assert_roles("extra coincident joints", &map, &skel, &cmu_mb_expected("Left", "Right"));
    let unnamed = assign_roles(&anonymous(&motion(skel.clone())));
    assert_eq!(unnamed, map, "without names: {:?}", role_names(&unnamed, &skel));
}

/// Where a point holds several joints, the one whose name fits the role takes it: an
/// unnamed joint at the wrist above `LeftHand` (which then has a zero offset) must not
/// become the wrist.
#[test]
fn a_fitting_name_picks_the_joint_within_a_point() {
    let skel = cmu_mb_with(|rows, _| {
        for (name, parent, offset) in rows.iter_mut() {
            if *name == "{Side}Hand" {
                *parent = "j{Side}Wrist0";
                *offset = [0.0; 3];
            }
        }
        let elbow = rows.iter().position(|r| r.0 == "{Side}ForeArm").unwrap();
        rows.insert(elbow + 1, ("j{Side}Wrist0", "{Side}ForeArm", [3.3555, 0.0, 0.0]));
    });
    let map = assign_roles(&motion(skel.clone()));
    assert_roles("joint above the hand at the wrist", &map, &skel, &cmu_mb_expected("Left", "Right"));
}

/// An upper-body skeleton: the chest has three long branches (two arms and neck-head),
/// which must not be taken for a spine and two legs, because the arm and the neck are not
/// a matched pair.
#[test]
fn upper_body_only() {
    let rows = body(
        &[
            ("Hips", "", [0.0, 0.0, 0.0]),
            ("Spine", "Hips", [0.0, 10.0, 0.0]),
            ("Chest", "Spine", [0.0, 25.0, 0.0]),
            ("Neck", "Chest", [0.0, 20.0, 0.0]),
            ("Head", "Neck", [0.0, 10.0, 0.0]),
            ("HeadTop", "Head", [0.0, 18.0, 0.0]),
        ],
        &[
            ("{Side}Shoulder", "Chest", [5.0, 17.0, 0.0]),
            ("{Side}Arm", "{Side}Shoulder", [13.0, 0.0, 0.0]),
            ("{Side}ForeArm", "{Side}Arm", [27.0, 0.0, 0.0]),
            ("{Side}Hand", "{Side}ForeArm", [26.0, 0.0, 0.0]),
            ("{Side}HandIndex1", "{Side}Hand", [9.0, 0.0, 1.0]),
            ("{Side}HandThumb1", "{Side}Hand", [3.0, 0.0, 3.0]),
        ],
    );
    let skel = build(&rows, &[]);
    let map = assign_roles(&motion(skel.clone()));
    let expected = expect(["Hips", "Spine", "Chest", "Neck", "Head"], |role, side| {
        let prefix = if side == "l" { "Left" } else { "Right" };
        match role {
            "clavicle" => format!("{prefix}Shoulder"),
            "shoulder" => format!("{prefix}Arm"),
            "elbow" => format!("{prefix}ForeArm"),
            "wrist" => format!("{prefix}Hand"),
            _ => "-".to_string(),
        }
    });
    assert_roles("upper body", &map, &skel, &expected);
    // Without feet, forward is unknown and geometry cannot tell left from right: the
    // names decide (here against x, in a mirrored copy) ...
    let mut mirrored = skel.clone();
    for joint in &mut mirrored.joints {
        joint.offset[0] = -joint.offset[0];
    }
    assert_eq!(
        assign_roles(&motion(mirrored.clone())),
        map,
        "mirrored: {:?}",
        role_names(&assign_roles(&motion(mirrored.clone())), &mirrored)
    );
    // ... and without names the arm on the +x side is the left one (BVH's usual axes).
    let unnamed = assign_roles(&anonymous(&motion(mirrored.clone())));
    assert_eq!(unnamed.get(Role::WristL), mirrored.index_of("RightHand"), "{:?}", role_names(&unnamed, &mirrored));
    assert_eq!(unnamed.get(Role::ShoulderR), mirrored.index_of("LeftArm"));
}

/// Mirror the CMU-MB offsets (x negated): the joints named "Left" now lie on the
/// character's right, and geometry must win over the names.
#[test]
fn mirrored_skeleton_geometry_beats_names() {
    let mut mirrored = cmu_mb();
    for joint in &mut mirrored.joints {
        joint.offset[0] = -joint.offset[0];
        if let Some(e) = &mut joint.end_site {
            e[0] = -e[0];
        }
    }
    let map = assign_roles(&motion(mirrored.clone()));
    assert_roles("mirrored CMU-MB", &map, &mirrored, &cmu_mb_expected("Right", "Left"));
}

/// Turn the skeleton 180 degrees about the vertical (x and z negated): the names agree
/// with geometry again, so the side is not read off the sign of x.
#[test]
fn turned_skeleton_keeps_its_sides() {
    let mut turned = cmu_mb();
    for joint in &mut turned.joints {
        joint.offset = [-joint.offset[0], joint.offset[1], -joint.offset[2]];
        if let Some(e) = &mut joint.end_site {
            *e = [-e[0], e[1], -e[2]];
        }
    }
    let map = assign_roles(&motion(turned.clone()));
    assert_roles("turned CMU-MB", &map, &turned, &cmu_mb_expected("Left", "Right"));
}

/// Geometry even when the names say nothing of sides and the file is Z-up (Blender
/// style: up +z, facing -y).
#[test]
fn z_up_skeleton_without_side_names() {
    let mut z_up = cmu_mb();
    for joint in &mut z_up.joints {
        let [x, y, z] = joint.offset;
        joint.offset = [x, -z, y];
        if let Some([x, y, z]) = joint.end_site {
            joint.end_site = Some([x, -z, y]);
        }
    }
    let left_names: Vec<String> = z_up.joints.iter().map(|j| j.name.clone()).collect();
    for (i, joint) in z_up.joints.iter_mut().enumerate() {
        joint.name = format!("bone{i}");
    }
    let map = assign_roles(&motion(z_up.clone()));
    let knee_l = left_names.iter().position(|n| n == "LeftLeg").unwrap();
    let wrist_r = left_names.iter().position(|n| n == "RightHand").unwrap();
    assert_eq!(map.get(Role::KneeL), Some(knee_l), "{:?}", role_names(&map, &z_up));
    assert_eq!(map.get(Role::WristR), Some(wrist_r));
    assert_eq!(map.len(), Role::COUNT);
}

// ---------------------------------------------------------------------------------------
// TOML overrides

#[test]
fn toml_overrides_replace_single_roles() {
    let skel = cmu_mb();
    let mut map = assign_roles(&motion(skel.clone()));
    let before = map.clone();
    map.apply_toml("# user mapping\n[roles]\nneck = \"Neck1\"\nspine = \"\"\n", &skel).unwrap();
    assert_eq!(map.get(Role::Neck), skel.index_of("Neck1"));
    assert_eq!(map.get(Role::Spine), None, "an empty joint name removes the role");
    for r in Role::ALL.into_iter().filter(|r| ![Role::Neck, Role::Spine].contains(r)) {
        assert_eq!(map.get(r), before.get(r), "{r} must not change");
    }
    // Moving a joint to another role takes it from its old one.
    map.apply_toml("[roles]\nknee_l = \"LeftFoot\"\n", &skel).unwrap();
    assert_eq!(map.get(Role::KneeL), skel.index_of("LeftFoot"));
    assert_eq!(map.get(Role::AnkleL), None);
    // The inspect JSON's view: role name to joint name.
    assert!(map.named(&skel).contains(&(Role::KneeL, "LeftFoot")));
    // An empty file changes nothing.
    assert!(roles_from_toml("", &skel).unwrap().is_empty());
}

#[test]
fn toml_errors_are_one_line_with_the_line_number() {
    let skel = cmu_mb();
    let cases: [(&str, usize, &str); 7] = [
        ("[roles]\nknee_l = \"LeftLeg\"\nkne_l = \"LeftLeg\"\n", 3, "unknown role `kne_l`"),
        ("[roles]\n\nknee_l = \"LeftLegg\"\n", 3, "unknown joint `LeftLegg`"),
        ("[roles]\nknee_l = \"LeftLeg\"\nhip_l = \"LeftLeg\"\n", 3, "given to both"),
        ("[roles]\nknee_l = LeftLeg\n", 2, "roles file:"),
        ("[roles]\nknee_l = 3\n", 2, "roles file:"),
        ("\n[role]\nknee_l = \"LeftLeg\"\n", 2, "roles file:"),
        ("[roles\n", 1, "roles file:"),
    ];
    for (text, line, needle) in cases {
        let err = roles_from_toml(text, &skel).unwrap_err();
        let Error::Parse { line: got, message } = err.clone() else { panic!("{text:?}: not a parse error: {err:?}") };
        assert_eq!(got, line, "{text:?}: {message}");
        let shown = err.to_string();
        assert!(shown.contains(needle), "{text:?}: {shown}");
        assert!(!shown.contains('\n'), "{text:?}: one line: {shown:?}");
    }
    // A failed file leaves the map as it was.
    let mut map = assign_roles(&motion(skel.clone()));
    let before = map.clone();
    assert!(map.apply_toml("[roles]\nneck = \"Neck1\"\nbogus = \"Head\"\n", &skel).is_err());
    assert_eq!(map, before);
}

// ---------------------------------------------------------------------------------------
// Degenerate input

#[test]
fn degenerate_skeletons_give_partial_or_empty_maps_without_panicking() {
    let empty = Skeleton { joints: vec![] };
    assert!(assign_roles_in_pose(&empty, &[]).is_empty());
    let one = skeleton(&[("Hips".to_string(), String::new(), [0.0; 3])], &[]);
    assert!(assign_roles(&motion(one.clone())).is_empty(), "one joint: no geometry, no roles");
    assert!(assign_roles_in_pose(&one, &[[0.0; 3], [1.0; 3]]).is_empty(), "wrong number of positions");
    let walk = cmu_mb();
    let mut positions: Vec<[f64; 3]> = (0..walk.joints.len()).map(|i| [i as f64, 0.0, 0.0]).collect();
    positions[5] = [f64::NAN; 3];
    assert!(assign_roles_in_pose(&walk, &positions).is_empty(), "non-finite positions");
    // Every joint at the same place: the names say "Hips", "LeftUpLeg"..., but with no
    // geometry to confirm them nothing is assigned.
    let mut flat = cmu_mb();
    for joint in &mut flat.joints {
        joint.offset = [0.0; 3];
        joint.end_site = None;
    }
    assert!(assign_roles(&motion(flat)).is_empty());
    // A chain without branches (a tail, a rope): no trunk, no roles.
    let rope: Vec<(String, String, [f64; 3])> = (0..6)
        .map(|i| (format!("j{i}"), if i == 0 { String::new() } else { format!("j{}", i - 1) }, [0.0, 1.0, 0.0]))
        .collect();
    assert!(assign_roles(&motion(skeleton(&rope, &[]))).is_empty());
}
