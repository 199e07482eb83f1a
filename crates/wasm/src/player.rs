//! `Player`: many characters playing a model (and blending toward a second), each with
//! its own controls, and the recording of character 0 as a BVH take.

use crate::model::Model;
use crate::{js, numbers, Failure, Fallible};
use cpgmotion_core::{
    check_controller, noise_scale, noise_type_error, parse_noise, parse_target, pose_world_positions, write_bvh,
    Action, Noise, TakeRecorder, TargetKind, MAX_CHARACTERS,
};
use wasm_bindgen::convert::TryFromJsValue;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// A noise setting as JS gave it.
#[derive(Debug, Clone, PartialEq)]
pub enum NoiseInput {
    /// A string: `off` or `calibrated`.
    Text(String),
    /// A number: 0 (off) to 1.
    Number(f64),
    /// Anything else, described (`a boolean`) when known.
    Other(Option<&'static str>),
}

/// Many characters playing a model, stepped together by any frame time.
#[wasm_bindgen]
pub struct Player {
    inner: cpgmotion_core::Player,
    /// The take of character 0 being recorded, one frame per advance.
    recorder: Option<TakeRecorder>,
}

impl Player {
    /// `n_characters` (a whole number, 1 to 1,000,000) playing `model`, able to blend
    /// toward `blend_with`; `seed` (a whole number, 0 to 2^53) seeds the natural variation.
    /// The feet slide as the network moves them until `setFootLock(true)` plants them.
    pub fn create(model: &Model, blend_with: Option<&Model>, n_characters: f64, seed: f64) -> Fallible<Player> {
        let seed = numbers::seed(seed)?;
        let n = numbers::whole(n_characters)
            .and_then(|n| usize::try_from(n).ok())
            .ok_or_else(|| Failure::invalid(format!("{n_characters} characters (expected 1 to {MAX_CHARACTERS})")))?;
        let inner = cpgmotion_core::Player::new(&model.inner, blend_with.map(|m| &*m.inner), n, seed)?;
        Ok(Player { inner, recorder: None })
    }

    fn character(&self, ch: f64) -> Fallible<usize> {
        numbers::index(ch, "character", self.inner.n_characters(), "player")
    }

    /// Carries out `action` for character `ch` from now (the core checks its values).
    pub fn apply_to(&mut self, ch: f64, action: &Action) -> Fallible<()> {
        let ch = self.character(ch)?;
        Ok(self.inner.apply(ch, action)?)
    }

    /// The tonic action for `target` (a group or controller name of the model's network).
    pub fn tonic(&self, target: &str, c1: f64, c2: f64, ramp: f64) -> Fallible<Action> {
        let network = &self.inner.model().network;
        let target = parse_target(target, TargetKind::Any, network)?;
        Ok(Action::Tonic { target, c1, c2, ramp })
    }

    /// The push action on `controller` (of the model's network).
    pub fn push_action(&self, controller: &str, theta: f64, dtheta: f64) -> Fallible<Action> {
        check_controller(controller, &self.inner.model().network)?;
        Ok(Action::Push { controller: controller.to_string(), theta, dtheta })
    }

    /// The noise setting `input` names.
    pub fn noise_setting(input: NoiseInput) -> Fallible<Noise> {
        match input {
            NoiseInput::Text(text) => parse_noise(&text),
            NoiseInput::Number(scale) => Ok(noise_scale(scale)),
            NoiseInput::Other(kind) => Err(noise_type_error(kind)),
        }
        .map_err(Failure::from)
    }

    /// Advances every character by `frame_time` s, then records character 0's pose if
    /// recording (a full take of an hour stops growing).
    pub fn step(&mut self, frame_time: f64) -> Fallible<()> {
        self.inner.advance(frame_time)?;
        match &mut self.recorder {
            Some(r) if !r.is_full() => Ok(r.record(&self.inner, 0)?),
            _ => Ok(()),
        }
    }

    /// Starts a new take of character 0 at `fps` frames per second, its first frame the
    /// pose now.
    pub fn begin_recording(&mut self, fps: f64) -> Fallible<()> {
        let mut recorder = TakeRecorder::new(self.inner.model().skeleton.clone(), fps)?;
        recorder.record(&self.inner, 0)?;
        self.recorder = Some(recorder);
        Ok(())
    }

    /// The take recorded so far as BVH on the model's skeleton (recording goes on).
    pub fn take(&self) -> Fallible<String> {
        let recorder =
            self.recorder.as_ref().ok_or_else(|| Failure::invalid("no take recorded (call startRecording first)"))?;
        Ok(write_bvh(&recorder.motion()?))
    }

    /// Local rotations of character `ch`, (n_joints * 4) quaternions x y z w.
    pub fn rotations_of(&self, ch: f64) -> Fallible<Vec<f64>> {
        let ch = self.character(ch)?;
        Ok(self.inner.rotations(ch).iter().flat_map(|q| q.to_array()).collect())
    }

    /// Root position of character `ch`, (3), file units.
    pub fn root_position_of(&self, ch: f64) -> Fallible<Vec<f64>> {
        let ch = self.character(ch)?;
        Ok(self.inner.root_position(ch).to_array().to_vec())
    }

    /// Every channel's output of character `ch`, (n_channels), model units.
    pub fn outputs_of(&self, ch: f64) -> Fallible<Vec<f64>> {
        let ch = self.character(ch)?;
        Ok(self.inner.outputs(ch).to_vec())
    }

    /// Whether character `ch`'s left and right foot are in their contact windows, (2)
    /// as 0 or 1.
    pub fn foot_contacts_of(&self, ch: f64) -> Fallible<Vec<u8>> {
        let ch = self.character(ch)?;
        Ok(self.inner.foot_contacts(ch).map(u8::from).to_vec())
    }

    /// World positions of character `ch`'s joints, (n_joints * 3), file units.
    pub fn world_positions_of(&self, ch: f64) -> Fallible<Vec<f64>> {
        let ch = self.character(ch)?;
        let skeleton = &self.inner.model().skeleton;
        let translation = |j| self.inner.translation(ch, j);
        Ok(pose_world_positions(skeleton, translation, self.inner.rotations(ch)).into_iter().flatten().collect())
    }

    // Steering: direction controls and their read-outs.

    /// The path action through `points`, ground x, z pairs one after the other (file
    /// units), looped back to the first if `looped` (the core checks the points).
    pub fn path_action(points: &[f64], looped: bool) -> Fallible<Action> {
        if points.len() % 2 != 0 {
            return Err(Failure::invalid(format!(
                "invalid path: {} numbers (expected x, z pairs, an even count)",
                points.len()
            )));
        }
        Ok(Action::Path { points: points.chunks_exact(2).map(|p| [p[0], p[1]]).collect(), looped })
    }

    /// Direction of travel of character `ch`, degrees from +z toward +x.
    pub fn heading_of(&self, ch: f64) -> Fallible<f64> {
        let ch = self.character(ch)?;
        Ok(self.inner.heading(ch))
    }

    /// Yaw rate of character `ch`, degrees per second (positive: turning toward +x).
    pub fn yaw_rate_of(&self, ch: f64) -> Fallible<f64> {
        let ch = self.character(ch)?;
        Ok(self.inner.yaw_rate(ch))
    }
}

/// The optional second model of the constructor, without taking the caller's object:
/// wasm-bindgen can take an optional exported object only by value, which would free the
/// page's `Model`, so the player takes a copy (`Model.clone()`, sharing the model).
fn second_model(value: JsValue) -> Fallible<Option<Model>> {
    if value.is_undefined() || value.is_null() {
        return Ok(None);
    }
    let not_a_model = || Failure::invalid("blendWith is not a Model (expected a Model, undefined or null)");
    let clone = js_sys::Reflect::get(&value, &JsValue::from_str("clone")).map_err(|_| not_a_model())?;
    let clone = clone.dyn_into::<js_sys::Function>().map_err(|_| not_a_model())?;
    let copy = clone.call0(&value).map_err(|_| not_a_model())?;
    Model::try_from_js_value(copy).map(Some).map_err(|_| not_a_model())
}

/// Turns a binding result into the JS result of a control (`()` or a thrown Error).
fn done(result: Fallible<()>) -> Result<(), JsValue> {
    js(result)
}

#[wasm_bindgen]
impl Player {
    /// `nCharacters` characters playing `model` (blending toward `blendWith` if given),
    /// natural variation seeded by `seed` (a whole number, 0 to 2^53).
    #[wasm_bindgen(constructor)]
    pub fn new(
        model: &Model,
        #[wasm_bindgen(js_name = blendWith, unchecked_param_type = "Model | undefined | null")] blend_with: JsValue,
        #[wasm_bindgen(js_name = nCharacters)] n_characters: f64,
        seed: f64,
    ) -> Result<Player, JsValue> {
        let other = js(second_model(blend_with))?;
        js(Player::create(model, other.as_ref(), n_characters, seed))
    }

    /// Advances every character by `frameTime` s (fixed internal step; the rest carries
    /// over) and computes their poses.
    pub fn advance(&mut self, #[wasm_bindgen(js_name = frameTime)] frame_time: f64) -> Result<(), JsValue> {
        done(self.step(frame_time))
    }

    /// Time since the start, s (whole internal steps).
    #[wasm_bindgen(getter)]
    pub fn time(&self) -> f64 {
        self.inner.time()
    }

    /// Number of characters.
    #[wasm_bindgen(getter = nCharacters)]
    pub fn n_characters(&self) -> usize {
        self.inner.n_characters()
    }

    /// Speed factor (0.5 to 2) of character `ch`, reached linearly over `ramp` s.
    #[wasm_bindgen(js_name = setSpeed)]
    pub fn set_speed(&mut self, ch: f64, factor: f64, ramp: f64) -> Result<(), JsValue> {
        done(self.apply_to(ch, &Action::Speed { factor, ramp }))
    }

    /// Tonic inputs (c1, c2) of a group (hips, knees, arms, pelvis, all) or controller.
    #[wasm_bindgen(js_name = setTonic)]
    pub fn set_tonic(&mut self, ch: f64, target: &str, c1: f64, c2: f64, ramp: f64) -> Result<(), JsValue> {
        done(self.tonic(target, c1, c2, ramp).and_then(|a| self.apply_to(ch, &a)))
    }

    /// An impulse on `controller`: theta in units of its amplitude, dtheta in units of
    /// amplitude x angular frequency.
    pub fn push(&mut self, ch: f64, controller: &str, theta: f64, dtheta: f64) -> Result<(), JsValue> {
        done(self.push_action(controller, theta, dtheta).and_then(|a| self.apply_to(ch, &a)))
    }

    /// Moves toward the blend `weight` (0: the model, 1: blendWith), first order with
    /// `timeConstant` s.
    #[wasm_bindgen(js_name = setBlend)]
    pub fn set_blend(
        &mut self,
        ch: f64,
        weight: f64,
        #[wasm_bindgen(js_name = timeConstant)] time_constant: f64,
    ) -> Result<(), JsValue> {
        done(self.apply_to(ch, &Action::Blend { weight, time_constant }))
    }

    /// Natural variation: "off", "calibrated" or a relative size from 0 to 1 (the first
    /// "calibrated" runs the calibration, a fraction of a second).
    #[wasm_bindgen(js_name = setNoise)]
    pub fn set_noise(
        &mut self,
        ch: f64,
        #[wasm_bindgen(unchecked_param_type = "string | number")] noise: JsValue,
    ) -> Result<(), JsValue> {
        let input = if let Some(text) = noise.as_string() {
            NoiseInput::Text(text)
        } else if let Some(scale) = noise.as_f64() {
            NoiseInput::Number(scale)
        } else if noise.as_bool().is_some() {
            NoiseInput::Other(Some("a boolean"))
        } else {
            NoiseInput::Other(None)
        };
        done(Player::noise_setting(input).and_then(|n| self.apply_to(ch, &Action::Noise(n))))
    }

    /// Local rotations of character `ch`, (n_joints * 4) quaternions x y z w.
    pub fn rotations(&self, ch: f64) -> Result<Vec<f64>, JsValue> {
        js(self.rotations_of(ch))
    }

    /// Every character's local rotations in one copy, (nCharacters * n_joints * 4).
    #[wasm_bindgen(js_name = allRotations)]
    pub fn all_rotations(&self) -> Vec<f64> {
        (0..self.inner.n_characters())
            .flat_map(|ch| self.inner.rotations(ch).iter().flat_map(|q| q.to_array()))
            .collect()
    }

    /// Root position of character `ch`, (3), file units.
    #[wasm_bindgen(js_name = rootPosition)]
    pub fn root_position(&self, ch: f64) -> Result<Vec<f64>, JsValue> {
        js(self.root_position_of(ch))
    }

    /// Every character's root position, (nCharacters * 3), file units.
    #[wasm_bindgen(js_name = allRootPositions)]
    pub fn all_root_positions(&self) -> Vec<f64> {
        (0..self.inner.n_characters()).flat_map(|ch| self.inner.root_position(ch).to_array()).collect()
    }

    /// Every channel's output of character `ch`, (n_channels), model units.
    pub fn outputs(&self, ch: f64) -> Result<Vec<f64>, JsValue> {
        js(self.outputs_of(ch))
    }

    /// World positions of character `ch`'s joints, (n_joints * 3), file units.
    #[wasm_bindgen(js_name = worldPositions)]
    pub fn world_positions(&self, ch: f64) -> Result<Vec<f64>, JsValue> {
        js(self.world_positions_of(ch))
    }

    /// Planted feet on or off for every character (on from the start; off, the network's
    /// pure output; a model without legs plays without).
    #[wasm_bindgen(js_name = setFootLock)]
    pub fn set_foot_lock(&mut self, on: bool) {
        self.inner.set_foot_lock(on)
    }

    /// Whether the feet are planted.
    #[wasm_bindgen(getter = footLock)]
    pub fn foot_lock(&self) -> bool {
        self.inner.foot_lock()
    }

    /// Whether character `ch`'s left and right foot are in their contact windows, (2) as
    /// 0 or 1 (both 0 without the lock).
    #[wasm_bindgen(js_name = footContacts)]
    pub fn foot_contacts(&self, ch: f64) -> Result<Vec<u8>, JsValue> {
        js(self.foot_contacts_of(ch))
    }

    /// Every character's foot contacts in one copy, (nCharacters * 2) as 0 or 1.
    #[wasm_bindgen(js_name = allFootContacts)]
    pub fn all_foot_contacts(&self) -> Vec<u8> {
        (0..self.inner.n_characters()).flat_map(|ch| self.inner.foot_contacts(ch).map(u8::from)).collect()
    }

    /// The model's channel names (the entries of `outputs`).
    #[wasm_bindgen(js_name = channelNames)]
    pub fn channel_names(&self) -> Vec<String> {
        self.inner.model().channels.iter().map(|c| c.name.clone()).collect()
    }

    /// The skeleton's joint names (the rows of `rotations`).
    #[wasm_bindgen(js_name = jointNames)]
    pub fn joint_names(&self) -> Vec<String> {
        crate::skeleton::joint_names(&self.inner.model().skeleton)
    }

    // Steering: direction controls and their read-outs.

    /// Turns character `ch` toward the heading `degrees` (from +z toward +x), with a
    /// bounded turn rate.
    #[wasm_bindgen(js_name = setHeading)]
    pub fn set_heading(&mut self, ch: f64, degrees: f64) -> Result<(), JsValue> {
        done(self.apply_to(ch, &Action::Heading { degrees }))
    }

    /// Turns character `ch` at `degreesPerSecond` (positive: toward +x).
    #[wasm_bindgen(js_name = setTurnRate)]
    pub fn set_turn_rate(
        &mut self,
        ch: f64,
        #[wasm_bindgen(js_name = degreesPerSecond)] degrees_per_second: f64,
    ) -> Result<(), JsValue> {
        done(self.apply_to(ch, &Action::TurnRate { degrees_per_second }))
    }

    /// Character `ch` follows the ground polyline `points` (x, z pairs one after the
    /// other, file units) at its speed, back to the first point and on if `looped`.
    #[wasm_bindgen(js_name = setPath)]
    pub fn set_path(&mut self, ch: f64, points: &[f64], looped: bool) -> Result<(), JsValue> {
        done(Player::path_action(points, looped).and_then(|a| self.apply_to(ch, &a)))
    }

    /// Direction of travel of character `ch`, degrees from +z toward +x.
    pub fn heading(&self, ch: f64) -> Result<f64, JsValue> {
        js(self.heading_of(ch))
    }

    /// Yaw rate of character `ch`, degrees per second (positive: turning toward +x).
    #[wasm_bindgen(js_name = yawRate)]
    pub fn yaw_rate(&self, ch: f64) -> Result<f64, JsValue> {
        js(self.yaw_rate_of(ch))
    }

    /// The speed factors the player's models play, [lowest, highest].
    #[wasm_bindgen(getter = speedRange)]
    pub fn speed_range(&self) -> Vec<f64> {
        let (lo, hi) = self.inner.speed_range();
        vec![lo, hi]
    }

    /// Records character 0 from now on at `fps` frames per second, one frame per advance.
    #[wasm_bindgen(js_name = startRecording)]
    pub fn start_recording(&mut self, fps: f64) -> Result<(), JsValue> {
        done(self.begin_recording(fps))
    }

    /// The recorded take as BVH on the model's skeleton.
    #[wasm_bindgen(js_name = takeBvh)]
    pub fn take_bvh(&self) -> Result<String, JsValue> {
        js(self.take())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clip::Clip;
    use cpgmotion_core::Silent;
    use std::sync::OnceLock;

    fn model() -> Model {
        // Fitted once for every test (a Model holds an Rc, so the static keeps the core's).
        static MODEL: OnceLock<cpgmotion_core::Model> = OnceLock::new();
        let fitted = MODEL.get_or_init(|| {
            (*Model::fit_clip(&Clip::synthetic().unwrap(), "auto", false, &mut Silent).unwrap().inner).clone()
        });
        Model { inner: std::rc::Rc::new(fitted.clone()) }
    }

    fn player(n: f64) -> Player {
        Player::create(&model(), None, n, 3.0).unwrap()
    }

    #[test]
    fn seeds_and_counts_are_checked() {
        let m = &model();
        assert_eq!(
            Player::create(m, None, 1.0, -1.0).err().unwrap().message,
            "invalid seed: -1 (must be a whole number from 0 to 2^53)"
        );
        assert_eq!(Player::create(m, None, 0.0, 0.0).err().unwrap().message, "0 characters (expected 1 to 1000000)");
        assert_eq!(Player::create(m, None, 2.5, 0.0).err().unwrap().message, "2.5 characters (expected 1 to 1000000)");
    }

    #[test]
    fn controls_out_of_range_and_unknown_names_are_refused() {
        let mut p = player(2.0);
        let err = p.apply_to(2.0, &Action::Speed { factor: 1.0, ramp: 0.0 }).unwrap_err().message;
        assert_eq!(err, "character 2 out of range (the player has 2)");
        let err = p.apply_to(0.0, &Action::Speed { factor: 9.0, ramp: 0.0 }).unwrap_err();
        assert_eq!(err.kind, cpgmotion_core::ErrorKind::Invalid);
        assert!(err.message.starts_with("invalid speed: 9 (must be a factor from 0.5 to 2"), "{err:?}");
        assert!(p.tonic("toes", 1.0, 1.0, 0.0).unwrap_err().message.starts_with("unknown controller or group `toes`"));
        assert!(p.push_action("elbow", 0.5, 0.0).unwrap_err().message.starts_with("unknown controller `elbow`"));
        assert!(p
            .apply_to(0.0, &Action::Blend { weight: 1.0, time_constant: 1.0 })
            .unwrap_err()
            .message
            .contains("second model"));
        assert_eq!(Player::noise_setting(NoiseInput::Number(0.0)), Ok(Noise::Off));
        let err = Player::noise_setting(NoiseInput::Text("loud".into())).unwrap_err().message;
        assert!(err.starts_with("invalid noise `loud`"), "{err}");
        let err = p
            .apply_to(0.0, &Action::Noise(Player::noise_setting(NoiseInput::Number(3.0)).unwrap()))
            .unwrap_err()
            .message;
        assert!(err.starts_with("invalid noise: 3"), "{err}");
        assert!(p.step(f64::NAN).unwrap_err().message.starts_with("invalid frame time: NaN"));
        assert_eq!(p.rotations_of(-1.0).unwrap_err().message, "character -1 out of range (the player has 2)");
    }

    #[test]
    fn characters_with_other_controls_move_apart_and_poses_have_their_shapes() {
        let mut p = player(2.0);
        p.apply_to(1.0, &Action::Speed { factor: 1.5, ramp: 0.0 }).unwrap();
        for _ in 0..60 {
            p.step(1.0 / 60.0).unwrap();
        }
        let joints = p.joint_names().len();
        assert_eq!(p.all_rotations().len(), 2 * joints * 4);
        assert_eq!(p.all_root_positions().len(), 6);
        assert_eq!(p.world_positions_of(0.0).unwrap().len(), joints * 3);
        assert_eq!(p.outputs_of(1.0).unwrap().len(), p.channel_names().len());
        assert_ne!(p.rotations_of(0.0).unwrap(), p.rotations_of(1.0).unwrap());
        // The root of the pose is where the world positions put the root joint.
        assert_eq!(p.world_positions_of(1.0).unwrap()[..3], p.root_position_of(1.0).unwrap()[..]);
    }

    #[test]
    fn paths_come_from_x_z_pairs_and_steering_reads_out() {
        let err = Player::path_action(&[0.0, 0.0, 1.0], false).unwrap_err();
        assert_eq!(err.kind, cpgmotion_core::ErrorKind::Invalid);
        assert_eq!(err.message, "invalid path: 3 numbers (expected x, z pairs, an even count)");
        assert_eq!(
            Player::path_action(&[0.0, 1.0, 2.0, 3.0], true),
            Ok(Action::Path { points: vec![[0.0, 1.0], [2.0, 3.0]], looped: true })
        );
        let mut p = player(2.0);
        let one_point = Player::path_action(&[1.0, 1.0], false).unwrap();
        assert_eq!(p.apply_to(0.0, &one_point).unwrap_err().kind, cpgmotion_core::ErrorKind::Invalid);
        assert_eq!(p.heading_of(2.0).unwrap_err().message, "character 2 out of range (the player has 2)");
        assert_eq!(p.yaw_rate_of(-1.0).unwrap_err().message, "character -1 out of range (the player has 2)");
        let start = p.heading_of(0.0).unwrap();
        p.apply_to(0.0, &Action::TurnRate { degrees_per_second: 60.0 }).unwrap();
        for _ in 0..120 {
            p.step(1.0 / 60.0).unwrap();
        }
        // Turning toward +x raises the heading; the other character keeps its own.
        assert!(p.yaw_rate_of(0.0).unwrap() > 30.0, "{}", p.yaw_rate_of(0.0).unwrap());
        assert!(p.heading_of(0.0).unwrap() > start + 30.0);
        assert!((p.heading_of(1.0).unwrap() - start).abs() < 5.0);
    }

    #[test]
    fn a_recorded_take_reads_back_with_its_frames() {
        let mut p = player(1.0);
        assert!(p.take().unwrap_err().message.starts_with("no take recorded"));
        assert!(p.begin_recording(0.0).unwrap_err().message.starts_with("invalid frames per second"));
        p.begin_recording(30.0).unwrap();
        for _ in 0..44 {
            p.step(1.0 / 30.0).unwrap();
        }
        let take = Clip::read_bvh(&p.take().unwrap(), "take.bvh").unwrap();
        assert_eq!(take.frames(), 45);
        assert!((take.fps() - 30.0).abs() < 1e-6);
        assert_eq!(take.joint_names(), p.joint_names());
    }

    #[test]
    fn the_feet_are_planted_when_asked_and_their_contacts_read_out() {
        let mut p = player(2.0);
        assert!(!p.foot_lock());
        p.set_foot_lock(true);
        assert!(p.foot_lock());
        assert_eq!(p.foot_contacts_of(2.0).unwrap_err().message, "character 2 out of range (the player has 2)");
        let mut seen = [[false; 2]; 2];
        for _ in 0..90 {
            p.step(1.0 / 60.0).unwrap();
            let all = p.all_foot_contacts();
            assert_eq!(all[..2], p.foot_contacts_of(0.0).unwrap()[..]);
            for (f, c) in all[..2].iter().enumerate() {
                seen[f][usize::from(*c)] = true;
            }
        }
        // Over a cycle and a half each foot is planted and free.
        assert_eq!(seen, [[true; 2]; 2]);
        p.set_foot_lock(false);
        assert!(!p.foot_lock());
        assert_eq!(p.all_foot_contacts(), vec![0; 4]);
    }
}
