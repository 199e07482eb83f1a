//! The BVH reader and writer on every real clip of ../shared/mocap.

use cpgmotion_core::mocap::roles::{assign_roles, Role};
use cpgmotion_core::mocap::{bvh, world_positions, Motion};
use std::path::Path;

mod support;
use support::{bvh_files as clips, mocap_dir};

/// Frames and channels counted straight from the text: lines after "Frame Time:", and
/// CHANNELS counts.
fn counted(text: &str) -> (usize, usize) {
    let mut channels = 0;
    let mut frames = 0;
    let mut in_motion = false;
    for line in text.lines() {
        let t = line.trim();
        if in_motion {
            if !t.is_empty() {
                frames += 1;
            }
        } else if let Some(rest) = t.strip_prefix("CHANNELS") {
            channels += rest.split_whitespace().next().unwrap().parse::<usize>().unwrap();
        } else if t.starts_with("Frame Time") {
            in_motion = true;
        }
    }
    (frames, channels)
}

fn read(path: &Path) -> Motion {
    bvh::read(&std::fs::read(path).unwrap()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn every_clip_reads_with_the_counts_of_its_file() {
    let dir = mocap_dir();
    let all = clips(&dir);
    assert!(all.len() >= 19, "found {} clips", all.len());
    for path in all {
        let text = std::fs::read_to_string(&path).unwrap();
        let m = read(&path);
        let (frames, channels) = counted(&text);
        assert_eq!(m.frames(), frames, "{}", path.display());
        assert_eq!(m.skeleton.n_channels(), channels, "{}", path.display());
        assert!((m.fps() - 120.0).abs() < 0.01, "{}: {} fps", path.display(), m.fps());
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn in_frame_1_both_feet_are_below_the_pelvis() {
    let dir = mocap_dir();
    for path in clips(&dir) {
        let m = read(&path);
        // By role, not by name: the clips come in several naming conventions.
        let roles = assign_roles(&m);
        let joint = |role: Role| roles.get(role).unwrap_or_else(|| panic!("{}: no {role}", path.display()));
        let pos = world_positions(&m, 1);
        let pelvis = pos[joint(Role::Pelvis)][1];
        for foot in [Role::AnkleL, Role::AnkleR] {
            assert!(
                pos[joint(foot)][1] < pelvis - 1.0,
                "{}: {foot} at y {} vs pelvis {pelvis}",
                path.display(),
                pos[joint(foot)][1]
            );
        }
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn every_clip_survives_write_and_read_again() {
    let dir = mocap_dir();
    for path in clips(&dir) {
        let m = read(&path);
        let again = bvh::read(bvh::write(&m).as_bytes()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(again.skeleton, m.skeleton, "{}", path.display());
        assert_eq!(again.frame_time, m.frame_time);
        // The writer prints shortest round-trip decimals: every value comes back exactly.
        assert!(again.values.iter().zip(&m.values).all(|(a, b)| a == b), "{}", path.display());
    }
}
