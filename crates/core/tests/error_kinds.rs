//! The kind of each error a caller can branch on, from the checks that make them: a
//! malformed or invalid file, an invalid control, a clip without a usable cycle.

use cpgmotion_core::fit::{fit, FitOptions, Silent};
use cpgmotion_core::mocap::roles::assign_roles;
use cpgmotion_core::mocap::synthetic_walk::{synthetic_walk, WalkOptions};
use cpgmotion_core::mocap::{bvh, Motion};
use cpgmotion_core::model::Model;
use cpgmotion_core::player::controls::Action;
use cpgmotion_core::player::script::Script;
use cpgmotion_core::player::Player;
use cpgmotion_core::signals::inspect::analyse_motion;
use cpgmotion_core::{Error, ErrorKind};

/// One joint with three rotation channels, `frames` rows of the same pose.
fn still_clip(frames: usize) -> Motion {
    let mut text = String::from(
        "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation \
         Yrotation\n\tEnd Site\n\t{\n\t\tOFFSET 0 -1 0\n\t}\n}\nMOTION\n",
    );
    text.push_str(&format!("Frames: {frames}\nFrame Time: 0.01\n"));
    text.push_str(&"0 90 0 10 20 30\n".repeat(frames));
    bvh::read(text.as_bytes()).unwrap()
}

fn fitted() -> Model {
    let motion = synthetic_walk(&WalkOptions::default()).unwrap();
    fit(&motion, assign_roles(&motion), &FitOptions::default(), &mut Silent).unwrap()
}

#[test]
fn malformed_and_invalid_files_are_file_errors_with_their_messages() {
    let e = bvh::read(b"HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 abc\n").unwrap_err();
    assert_eq!(e.kind(), ErrorKind::File);
    assert!(matches!(e, Error::Parse { line: 4, .. }), "{e:?}");
    assert_eq!(
        Script::parse(
            "version = 1\n[[event]]\ntime = \"x\"\n",
            &cpgmotion_core::cpg::NetworkParams::humanoid(cpgmotion_core::DEFAULT_STIFFNESS)
        )
        .unwrap_err()
        .kind(),
        ErrorKind::File
    );
    let e = Model::from_json("{}").unwrap_err();
    assert_eq!(
        (e.kind(), e.to_string().as_str()),
        (
            ErrorKind::File,
            "invalid model: format: missing: not a cpgmotion model (expected \"format\": \"cpgmotion-model\")"
        )
    );
    // A value the network's own check refuses is still the file's error, message unchanged.
    let spoiled = fitted().to_json().replacen("\"stiffness\": ", "\"stiffness\": -", 1);
    let e = Model::from_json(&spoiled).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::File, "{e}");
    assert!(e.to_string().starts_with("invalid model: network: invalid stiffness of controller hip_l: -"), "{e}");
}

#[test]
fn bad_controls_and_parameters_are_invalid_input() {
    let mut player = Player::new(&fitted(), None, 1, 0).unwrap();
    let e = player.apply(0, &Action::Speed { factor: 9.0, ramp: 0.0 }).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Invalid);
    assert!(e.to_string().starts_with("invalid speed: 9 (must be a factor from 0.5 to 2"), "{e}");
    let e = player.apply(3, &Action::Speed { factor: 1.0, ramp: 0.0 }).unwrap_err();
    assert_eq!((e.kind(), e.to_string().as_str()), (ErrorKind::Invalid, "character 3 out of range (the player has 1)"));
    assert_eq!(player.advance(f64::NAN).unwrap_err().kind(), ErrorKind::Invalid);
}

#[test]
fn a_clip_without_a_usable_cycle_is_not_cyclic() {
    let still = still_clip(400);
    let e = fit(&still, assign_roles(&still), &FitOptions::default(), &mut Silent).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::NotCyclic);
    assert!(e.to_string().starts_with("the clip is not cyclic: "), "{e}");
    let e = analyse_motion(&still_clip(1)).unwrap_err();
    assert_eq!(
        (e.kind(), e.to_string().as_str()),
        (ErrorKind::NotCyclic, "clip too short: 1 frame (the analysis needs 2)")
    );
    assert_eq!(analyse_motion(&still_clip(0)).unwrap_err().to_string(), "the clip has no frames");
    assert_eq!(analyse_motion(&still_clip(0)).unwrap_err().kind(), ErrorKind::NotCyclic);
}
