//! The take recorder: driven frame by frame it gives the scripted take, and it refuses
//! bad rates, characters and skeletons.

use cpgmotion_core::fit::{fit, FitOptions, Silent};
use cpgmotion_core::mocap::roles::assign_roles;
use cpgmotion_core::mocap::synthetic_walk::{synthetic_walk, WalkOptions};
use cpgmotion_core::model::Model;
use cpgmotion_core::player::controls::Action;
use cpgmotion_core::player::script::Script;
use cpgmotion_core::player::take::{record_take, TakeRecorder};
use cpgmotion_core::player::Player;

fn model() -> Model {
    let walk = synthetic_walk(&WalkOptions::default()).unwrap();
    fit(&walk, assign_roles(&walk), &FitOptions::default(), &mut Silent).unwrap()
}

#[test]
fn a_recorder_driven_frame_by_frame_gives_the_scripted_take() {
    // The viewer's path (controls set, then one frame per advance) against the CLI's.
    let model = model();
    let script = Script::parse("[[event]]\ntime = 0\nspeed = 1.4\nramp = 0.5\n", &model.network).unwrap();
    let fps = 30.0;
    let scripted = record_take(&mut Player::new(&model, None, 2, 5).unwrap(), &script, 2.0, fps).unwrap();
    let mut player = Player::new(&model, None, 2, 5).unwrap();
    player.apply(0, &Action::Speed { factor: 1.4, ramp: 0.5 }).unwrap();
    let mut recorder = TakeRecorder::new(model.skeleton.clone(), fps).unwrap();
    recorder.record(&player, 0).unwrap();
    while recorder.frames() < scripted.frames() {
        player.advance(1.0 / fps).unwrap();
        recorder.record(&player, 0).unwrap();
    }
    assert_eq!(recorder.motion().unwrap(), scripted);
    assert_eq!(
        cpgmotion_core::mocap::bvh::write(&recorder.finish().unwrap()),
        cpgmotion_core::mocap::bvh::write(&scripted)
    );
}

#[test]
fn a_recorder_refuses_bad_rates_characters_and_skeletons() {
    let model = model();
    let player = Player::new(&model, None, 1, 0).unwrap();
    for fps in [0.0, f64::NAN, 1e4] {
        let err = TakeRecorder::new(model.skeleton.clone(), fps).unwrap_err().to_string();
        assert!(err.starts_with("invalid frames per second"), "{err}");
    }
    let mut recorder = TakeRecorder::new(model.skeleton.clone(), 60.0).unwrap();
    let err = recorder.record(&player, 1).unwrap_err().to_string();
    assert_eq!(err, "character 1 out of range (the player has 1)");
    let mut other = model.skeleton.clone();
    other.joints.pop();
    let err = TakeRecorder::new(other, 60.0).unwrap().record(&player, 0).unwrap_err().to_string();
    assert_eq!(err, "the player's skeleton is not the take's");
    assert_eq!(recorder.frames(), 0);
    assert_eq!(recorder.motion().unwrap().frames(), 0);
}
