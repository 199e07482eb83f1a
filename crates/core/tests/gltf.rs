//! The glTF writer: what a file holds, read back here by hand from the JSON and the
//! buffer (not through the writer's code): one node and skin joint per joint, one sample
//! per frame at the frame's time, and world joint positions (the nodes composed with the
//! animation's samples) equal to the BVH take's forward kinematics in metres to 1e-4 m.
//! The Khronos validator and three.js read the files in tests/test_gltf.py.

use base64::Engine;
use cpgmotion_core::{
    all_world_positions, metres_per_unit, read_bvh, synthetic_walk, write_bvh, write_gltf, GltfFormat, Motion,
    WalkOptions,
};
use glam::{DQuat, DVec3};
use gltf::json;
use std::path::PathBuf;

/// A file's JSON tree and its buffer, from either container.
fn open(bytes: &[u8], format: GltfFormat) -> (json::Root, Vec<u8>) {
    match format {
        GltfFormat::Binary => {
            let glb = gltf::binary::Glb::from_slice(bytes).expect("a GLB");
            let root = json::deserialize::from_slice(&glb.json).expect("its JSON");
            (root, glb.bin.expect("its buffer").into_owned())
        }
        GltfFormat::Embedded => {
            let root: json::Root = json::deserialize::from_slice(bytes).expect("glTF JSON");
            let uri = root.buffers[0].uri.clone().expect("an embedded buffer");
            let data = uri.strip_prefix("data:application/octet-stream;base64,").expect("a data URI");
            let bin = base64::engine::general_purpose::STANDARD.decode(data).expect("base64");
            (root, bin)
        }
    }
}

/// The f32 values of accessor `a`, flat.
fn floats(root: &json::Root, bin: &[u8], a: json::Index<json::Accessor>) -> Vec<f32> {
    let accessor = &root.accessors[a.value()];
    let view = &root.buffer_views[accessor.buffer_view.expect("a view").value()];
    let start = view.byte_offset.map_or(0, |o| o.0 as usize) + accessor.byte_offset.map_or(0, |o| o.0 as usize);
    let n = accessor.count.0 as usize * accessor.type_.unwrap().multiplicity();
    bin[start..start + 4 * n].chunks_exact(4).map(|c| f32::from_le_bytes(c.try_into().unwrap())).collect()
}

/// Per frame, the world position of every node that is a joint, m: the glTF's rest
/// translations with its animation's samples in place, composed down the node tree.
fn gltf_world_positions(root: &json::Root, bin: &[u8]) -> (usize, Vec<Vec<DVec3>>) {
    let joints: Vec<usize> = root.skins[0].joints.iter().map(|j| j.value()).collect();
    let animation = &root.animations[0];
    let times = floats(root, bin, animation.samplers[0].input);
    let frames = times.len();
    let mut translation: Vec<Vec<DVec3>> = root
        .nodes
        .iter()
        .map(|n| vec![DVec3::from_array(n.translation.unwrap_or([0.0; 3]).map(f64::from)); frames])
        .collect();
    let mut rotation = vec![vec![DQuat::IDENTITY; frames]; root.nodes.len()];
    for channel in &animation.channels {
        let sampler = &animation.samplers[channel.sampler.value()];
        assert_eq!(sampler.input, animation.samplers[0].input, "one time line");
        let out = floats(root, bin, sampler.output);
        let node = channel.target.node.value();
        match channel.target.path.unwrap() {
            json::animation::Property::Translation => {
                for (f, v) in out.chunks_exact(3).enumerate() {
                    translation[node][f] = DVec3::new(v[0].into(), v[1].into(), v[2].into());
                }
            }
            json::animation::Property::Rotation => {
                for (f, v) in out.chunks_exact(4).enumerate() {
                    let q = DQuat::from_xyzw(v[0].into(), v[1].into(), v[2].into(), v[3].into());
                    assert!((q.length() - 1.0).abs() < 1e-6, "unit quaternions");
                    rotation[node][f] = q;
                }
            }
            other => panic!("unexpected path {other:?}"),
        }
    }
    let mut parent = vec![None; root.nodes.len()];
    for (i, n) in root.nodes.iter().enumerate() {
        for c in n.children.iter().flatten() {
            parent[c.value()] = Some(i);
        }
    }
    let positions = (0..frames)
        .map(|f| {
            let mut world: Vec<Option<(DVec3, DQuat)>> = vec![None; root.nodes.len()];
            // Parents come before children in our node order (joint order).
            for &j in &joints {
                let local = (translation[j][f], rotation[j][f]);
                world[j] = Some(match parent[j] {
                    None => local,
                    Some(p) => {
                        let (t, q) = world[p].expect("parent first");
                        (t + q * local.0, q * local.1)
                    }
                });
            }
            joints.iter().map(|&j| world[j].unwrap().0).collect()
        })
        .collect();
    (frames, positions)
}

/// The largest distance between the glTF's joints and the BVH take's (read back from
/// its text), m.
fn worst_distance(motion: &Motion, metres: f64, format: GltfFormat) -> f64 {
    let bytes = write_gltf(motion, metres, format).unwrap();
    let (root, bin) = open(&bytes, format);
    let n = motion.skeleton.joints.len();
    assert_eq!(root.skins.len(), 1);
    assert_eq!(root.skins[0].joints.len(), n, "one skin joint per joint");
    let names: Vec<&str> =
        root.skins[0].joints.iter().map(|j| root.nodes[j.value()].name.as_deref().unwrap()).collect();
    let expected: Vec<&str> = motion.skeleton.joints.iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, expected);
    let times = floats(&root, &bin, root.animations[0].samplers[0].input);
    assert_eq!(times.len(), motion.frames(), "one sample per frame");
    for (f, t) in times.iter().enumerate() {
        assert!((*t as f64 - f as f64 * motion.frame_time).abs() < 1e-6 * (1.0 + f as f64 * motion.frame_time));
    }
    let (frames, gltf) = gltf_world_positions(&root, &bin);
    let take = read_bvh(write_bvh(motion).as_bytes()).unwrap();
    let bvh = all_world_positions(&take);
    let mut worst: f64 = 0.0;
    for f in 0..frames {
        for j in 0..n {
            let ours = DVec3::from_array(bvh[f * n + j]) * metres;
            worst = worst.max((gltf[f][j] - ours).length());
        }
    }
    worst
}

#[test]
fn the_synthetic_walk_has_the_bvh_takes_joints_in_both_containers() {
    let walk = synthetic_walk(&WalkOptions::default()).unwrap();
    let metres = metres_per_unit(&walk, None).unwrap();
    for format in [GltfFormat::Binary, GltfFormat::Embedded] {
        let worst = worst_distance(&walk, metres, format);
        assert!(worst < 1e-4, "{format:?}: {worst} m");
    }
}

#[test]
fn both_containers_hold_the_same_tree_and_buffer() {
    let walk = synthetic_walk(&WalkOptions::default()).unwrap();
    let (glb_root, glb_bin) = open(&write_gltf(&walk, 1.0, GltfFormat::Binary).unwrap(), GltfFormat::Binary);
    let (mut root, bin) = open(&write_gltf(&walk, 1.0, GltfFormat::Embedded).unwrap(), GltfFormat::Embedded);
    assert_eq!(bin, glb_bin[..bin.len()]);
    assert_eq!(root.buffers[0].byte_length, glb_root.buffers[0].byte_length);
    root.buffers[0].uri = None;
    assert_eq!(json::serialize::to_string(&root).unwrap(), json::serialize::to_string(&glb_root).unwrap());
}

fn mocap() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mocap")
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn real_clips_in_their_guessed_units_match_their_bvh_to_a_tenth_of_a_millimetre() {
    for name in
        ["walk/cmu_02_01_walk.bvh", "conventions/cmu_131_01_maxfriendly.bvh", "walk/cmu_104_02_walk_neutral.bvh"]
    {
        let text = std::fs::read(mocap().join(name)).unwrap();
        let clip = read_bvh(&text).unwrap();
        // A few hundred frames keep the test short; the whole path is the same per frame.
        let clip = clip.slice(0..clip.frames().min(600));
        let metres = metres_per_unit(&clip, None).unwrap();
        let worst = worst_distance(&clip, metres, GltfFormat::Binary);
        assert!(worst < 1e-4, "{name}: {worst} m");
    }
}

#[test]
fn a_take_whose_unit_cannot_be_guessed_or_an_invalid_unit_is_refused_in_one_line() {
    let walk = synthetic_walk(&WalkOptions::default()).unwrap();
    let mut tiny = walk.clone();
    for j in &mut tiny.skeleton.joints {
        j.offset = j.offset.map(|v| v * 0.3);
    }
    let e = metres_per_unit(&tiny, None).unwrap_err().to_string();
    assert!(e.contains("length unit cannot be guessed") && !e.contains('\n'), "{e}");
    assert_eq!(metres_per_unit(&tiny, Some(0.5)).unwrap(), 0.5);
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        for e in
            [metres_per_unit(&walk, Some(bad)).unwrap_err(), write_gltf(&walk, bad, GltfFormat::Binary).unwrap_err()]
        {
            let e = e.to_string();
            assert!(e.starts_with("invalid metres per file unit") && !e.contains('\n'), "{e}");
        }
    }
}

#[test]
fn a_long_rotation_flip_keeps_quaternions_on_the_short_way() {
    // A joint turning steadily through several full turns: consecutive samples must stay
    // within the hemisphere of the one before, or LINEAR interpolation would spin back.
    let walk = synthetic_walk(&WalkOptions::default()).unwrap();
    let mut motion = walk.clone();
    let w = motion.skeleton.n_channels();
    let starts = motion.skeleton.channel_starts();
    let j = motion.skeleton.joints.iter().position(|j| j.parent.is_some() && !j.channels.is_empty()).unwrap();
    for f in 0..motion.frames() {
        motion.values[f * w + starts[j]] = f as f64 * 7.0;
    }
    let bytes = write_gltf(&motion, 1.0, GltfFormat::Binary).unwrap();
    let (root, bin) = open(&bytes, GltfFormat::Binary);
    let channel = root.animations[0].channels.iter().find(|c| c.target.node.value() == j).unwrap();
    let out = floats(&root, &bin, root.animations[0].samplers[channel.sampler.value()].output);
    for pair in out.chunks_exact(4).collect::<Vec<_>>().windows(2) {
        let dot: f32 = pair[0].iter().zip(pair[1]).map(|(a, b)| a * b).sum();
        assert!(dot > 0.0, "{dot}");
    }
}

#[test]
fn names_with_quotes_and_takes_of_one_or_no_frame_are_written() {
    let walk = synthetic_walk(&WalkOptions::default()).unwrap();
    let mut named = walk.slice(0..1);
    named.skeleton.joints[1].name = "a \"uri\":\"\" \\ é".into();
    for format in [GltfFormat::Binary, GltfFormat::Embedded] {
        let (root, bin) = open(&write_gltf(&named, 1.0, format).unwrap(), format);
        assert_eq!(root.nodes[1].name.as_deref(), Some(named.skeleton.joints[1].name.as_str()));
        let length = root.buffers[0].byte_length.0 as usize;
        assert!((length..length + 4).contains(&bin.len()), "{length} {}", bin.len());
        assert_eq!(floats(&root, &bin, root.animations[0].samplers[0].input), vec![0.0]);
    }
    let (root, _) = open(&write_gltf(&walk.slice(0..0), 1.0, GltfFormat::Embedded).unwrap(), GltfFormat::Embedded);
    assert!(root.animations.is_empty());
    assert_eq!(root.skins[0].joints.len(), walk.skeleton.joints.len());
}
