//! `Clip`: a motion-capture clip (BVH) read from a string, its summary, skeleton and
//! per-frame poses.

use crate::{js, numbers, skeleton, Failure, Fallible};
use cpgmotion_core::{
    assign_roles, local_transform, read_bvh, synthetic_walk, travel_joint, world_positions, write_bvh, Motion, Summary,
    WalkOptions,
};
use wasm_bindgen::prelude::*;

/// The name the embedded walk goes by (as `make demo` writes it).
const SYNTHETIC_WALK_NAME: &str = "demo_walk.bvh";

/// A motion-capture clip: skeleton and channel values (file units, degrees).
#[wasm_bindgen]
pub struct Clip {
    pub(crate) motion: Motion,
    /// The file name errors and fitted models name.
    pub(crate) file_name: String,
    /// The joint that carries the clip's translation.
    travel_joint: usize,
}

impl Clip {
    /// Reads BVH `text`; errors read `FILE_NAME:LINE: problem`.
    pub fn read_bvh(text: &str, file_name: &str) -> Fallible<Clip> {
        let motion = read_bvh(text.as_bytes()).map_err(|e| Failure::in_file(file_name, &e))?;
        Ok(Clip { travel_joint: travel_joint(&motion), motion, file_name: file_name.to_string() })
    }

    /// The core's synthetic walk with its default options.
    pub fn synthetic() -> Fallible<Clip> {
        let motion = synthetic_walk(&WalkOptions::default())?;
        Ok(Clip { travel_joint: travel_joint(&motion), motion, file_name: SYNTHETIC_WALK_NAME.to_string() })
    }

    /// The summary JSON of `cpgmotion inspect --json` (roles found, no overrides);
    /// fails on a clip too short to analyse (`FILE_NAME: problem`).
    pub fn summary_json(&self) -> Fallible<String> {
        let summary = Summary::of(&self.motion, &assign_roles(&self.motion));
        Ok(summary.map_err(|e| Failure::in_file(&self.file_name, &e))?.to_json())
    }

    fn frame_index(&self, frame: f64) -> Fallible<usize> {
        numbers::index(frame, "frame", self.motion.frames(), "clip")
    }

    /// Each joint's local rotation in `frame`, shape (n_joints * 4), quaternions x y z w.
    pub fn local_rotations_at(&self, frame: f64) -> Fallible<Vec<f64>> {
        let f = self.frame_index(frame)?;
        Ok(self.local_transforms(f).flat_map(|(_, q)| q.to_array()).collect())
    }

    /// The travel joint's local translation in `frame` (the root's position when the root
    /// carries the travel), shape (3), file units.
    pub fn root_position_at(&self, frame: f64) -> Fallible<Vec<f64>> {
        let f = self.frame_index(frame)?;
        Ok(self.local_transforms(f).nth(self.travel_joint).map_or(vec![0.0; 3], |(t, _)| t.to_array().to_vec()))
    }

    /// Every joint's world position in `frame`, shape (n_joints * 3), file units.
    pub fn world_positions_at(&self, frame: f64) -> Fallible<Vec<f64>> {
        let f = self.frame_index(frame)?;
        Ok(world_positions(&self.motion, f).into_iter().flatten().collect())
    }

    /// Each joint's local (translation, rotation) in frame `f` (checked).
    fn local_transforms(&self, f: usize) -> impl Iterator<Item = (glam::DVec3, glam::DQuat)> + '_ {
        let skeleton = &self.motion.skeleton;
        let starts = skeleton.channel_starts();
        let row = self.motion.frame(f);
        (0..skeleton.joints.len()).map(move |j| {
            let start = starts[j];
            local_transform(skeleton, j, &row[start..start + skeleton.joints[j].channels.len()])
        })
    }
}

#[wasm_bindgen]
impl Clip {
    /// Reads a BVH file's `text`; throws `fileName:LINE: problem`.
    #[wasm_bindgen(js_name = fromBvh)]
    pub fn from_bvh(text: &str, #[wasm_bindgen(js_name = fileName)] file_name: &str) -> Result<Clip, JsValue> {
        js(Clip::read_bvh(text, file_name))
    }

    /// The demo's embedded walk (the core's synthetic walk, default options).
    #[wasm_bindgen(js_name = syntheticWalk)]
    pub fn synthetic_walk() -> Result<Clip, JsValue> {
        js(Clip::synthetic())
    }

    /// JSON with the keys and values of `cpgmotion inspect --json`; throws on a clip
    /// too short to analyse.
    pub fn inspect(&self) -> Result<String, JsValue> {
        js(self.summary_json())
    }

    /// Frames per second.
    #[wasm_bindgen(getter)]
    pub fn fps(&self) -> f64 {
        self.motion.fps()
    }

    /// Frames in the clip.
    #[wasm_bindgen(getter)]
    pub fn frames(&self) -> usize {
        self.motion.frames()
    }

    /// Duration, s (frames x frame time, as inspect reports it).
    #[wasm_bindgen(getter)]
    pub fn duration(&self) -> f64 {
        self.motion.frames() as f64 * self.motion.frame_time
    }

    /// Joint names, in file order.
    #[wasm_bindgen(js_name = jointNames)]
    pub fn joint_names(&self) -> Vec<String> {
        skeleton::joint_names(&self.motion.skeleton)
    }

    /// Parent index of each joint, -1 for the root.
    pub fn parents(&self) -> Vec<i32> {
        skeleton::parents(&self.motion.skeleton)
    }

    /// Each joint's offset from its parent, (n_joints * 3), file units.
    pub fn offsets(&self) -> Vec<f64> {
        skeleton::offsets(&self.motion.skeleton)
    }

    /// Each joint's local rotation in `frame`, (n_joints * 4) quaternions x y z w.
    #[wasm_bindgen(js_name = localRotations)]
    pub fn local_rotations(&self, frame: f64) -> Result<Vec<f64>, JsValue> {
        js(self.local_rotations_at(frame))
    }

    /// Index of the joint that carries the clip's translation (the root, or the first
    /// moving joint below a static one).
    #[wasm_bindgen(getter = travelJoint)]
    pub fn travel_joint_index(&self) -> usize {
        self.travel_joint
    }

    /// The travel joint's local translation in `frame`, (3), file units.
    #[wasm_bindgen(js_name = rootPosition)]
    pub fn root_position(&self, frame: f64) -> Result<Vec<f64>, JsValue> {
        js(self.root_position_at(frame))
    }

    /// Forward kinematics of `frame`: (n_joints * 3) world positions, file units.
    #[wasm_bindgen(js_name = worldPositions)]
    pub fn world_positions(&self, frame: f64) -> Result<Vec<f64>, JsValue> {
        js(self.world_positions_at(frame))
    }

    /// The clip as BVH text.
    #[wasm_bindgen(js_name = toBvh)]
    pub fn to_bvh(&self) -> String {
        write_bvh(&self.motion)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TINY: &str = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT Knee\n  {\n    OFFSET 0 -4 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 -4 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.1\n1 2 3 0 0 0 0 90 0\n1 2 4 0 0 0 0 0 0\n";

    #[test]
    fn a_bvh_string_reads_with_its_poses() {
        let clip = Clip::read_bvh(TINY, "tiny.bvh").unwrap();
        assert_eq!(clip.frames(), 2);
        assert!((clip.fps() - 10.0).abs() < 1e-12);
        assert_eq!(clip.parents(), vec![-1, 0]);
        assert_eq!(clip.root_position_at(1.0).unwrap(), vec![1.0, 2.0, 4.0]);
        // Frame 0 turns the knee 90 degrees about x: (sin 45, 0, 0, cos 45).
        let q = clip.local_rotations_at(0.0).unwrap();
        assert!((q[4] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12 && (q[7] - q[4]).abs() < 1e-12);
        let world = clip.world_positions_at(0.0).unwrap();
        assert_eq!(world.len(), 6);
        assert!((world[4] - -2.0).abs() < 1e-12, "{world:?}"); // the knee 4 below the root at y 2
        let again = Clip::read_bvh(&clip.to_bvh(), "again.bvh").unwrap();
        assert_eq!(again.motion, clip.motion);
    }

    #[test]
    fn below_a_static_root_the_root_position_is_the_hips() {
        // TINY under a root whose position channels are zero in every frame.
        let text = TINY
            .replace(
                "ROOT Hips\n{",
                "ROOT Reference\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\nJOINT Hips\n{",
            )
            .replacen("\n}\nMOTION", "\n}\n}\nMOTION", 1)
            .replace("\n1 2", "\n0 0 0 1 2");
        let clip = Clip::read_bvh(&text, "static_root.bvh").unwrap();
        assert_eq!(clip.parents(), vec![-1, 0, 1]);
        assert_eq!(clip.travel_joint_index(), 1);
        assert_eq!(clip.root_position_at(1.0).unwrap(), vec![1.0, 2.0, 4.0]);
        assert_eq!(Clip::read_bvh(TINY, "tiny.bvh").unwrap().travel_joint_index(), 0);
    }

    #[test]
    fn malformed_and_truncated_bvh_name_the_file_and_line() {
        let bad = TINY.replace("1 2 4 0", "1 2 abc 0");
        let err = Clip::read_bvh(&bad, "walk.bvh").err().unwrap().message;
        assert!(err.starts_with("walk.bvh:20: "), "{err}");
        assert!(!err.contains('\n'));
        let cut = &TINY[..TINY.find("MOTION").unwrap() + 7];
        let err = Clip::read_bvh(cut, "cut.bvh").err().unwrap().message;
        assert!(err.starts_with("cut.bvh:"), "{err}");
    }

    #[test]
    fn frames_out_of_range_are_refused() {
        let clip = Clip::read_bvh(TINY, "tiny.bvh").unwrap();
        assert_eq!(clip.local_rotations_at(2.0).unwrap_err().message, "frame 2 out of range (the clip has 2)");
        assert_eq!(clip.world_positions_at(-1.0).unwrap_err().message, "frame -1 out of range (the clip has 2)");
        assert_eq!(clip.root_position_at(0.5).unwrap_err().message, "invalid frame: 0.5 (must be a whole number)");
    }

    #[test]
    fn a_clip_too_short_to_analyse_is_not_cyclic_and_names_its_file() {
        let one_frame = TINY.replace("Frames: 2", "Frames: 1").replace("1 2 4 0 0 0 0 0 0\n", "");
        let err = Clip::read_bvh(&one_frame, "one.bvh").unwrap().summary_json().unwrap_err();
        assert_eq!(err.kind, cpgmotion_core::ErrorKind::NotCyclic);
        assert_eq!(err.message, "one.bvh: clip too short: 1 frame (the analysis needs 2)");
    }

    #[test]
    fn the_synthetic_walk_inspects_as_cyclic() {
        let clip = Clip::synthetic().unwrap();
        let v: serde_json::Value = serde_json::from_str(&clip.summary_json().unwrap()).unwrap();
        assert_eq!(v["cyclic"], serde_json::Value::Bool(true));
        assert!((v["period"].as_f64().unwrap() - 1.1).abs() < 0.05, "{v}");
        assert_eq!(v["frames"].as_u64().unwrap() as usize, clip.frames());
    }
}
