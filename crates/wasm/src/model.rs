//! `Model`: a fitted model, fitted in the page or read from its JSON file.

use crate::clip::Clip;
use crate::{js, skeleton, Failure, Fallible};
use cpgmotion_core::{assign_roles, report_json, FitOptions, Harmonics, ModelView, Observer};
use std::rc::Rc;
use wasm_bindgen::prelude::*;

/// A fitted model (docs/model.md).
#[wasm_bindgen]
pub struct Model {
    /// Shared: `clone()` and the players hand the same model around.
    pub(crate) inner: Rc<cpgmotion_core::Model>,
}

impl Model {
    /// Fits `clip` by variable projection: `harmonics` is `auto` or 1..8, `paper` the
    /// paper's seven hinge joints with two modes. The model names the clip's file (as
    /// `cpgmotion fit` does).
    pub fn fit_clip(clip: &Clip, harmonics: &str, paper: bool, observer: &mut dyn Observer) -> Fallible<Model> {
        let harmonics = Harmonics::parse(harmonics)?;
        let options = FitOptions { harmonics, paper, ..Default::default() };
        let mut inner = cpgmotion_core::fit(&clip.motion, assign_roles(&clip.motion), &options, observer)?;
        inner.source.file = clip.file_name.clone();
        Ok(Model { inner: Rc::new(inner) })
    }

    /// Parses a model file's `text`; errors read `FILE_NAME:LINE: problem`.
    pub fn read_json(text: &str, file_name: &str) -> Fallible<Model> {
        let inner = cpgmotion_core::Model::from_json(text).map_err(|e| Failure::in_file(file_name, &e))?;
        Ok(Model { inner: Rc::new(inner) })
    }
}

#[wasm_bindgen]
extern "C" {
    /// `performance.now()`, ms; an error where there is no `performance`.
    #[wasm_bindgen(catch, js_namespace = performance, js_name = now)]
    fn performance_now() -> Result<f64, JsValue>;
}

/// Times the fit with `performance.now()` and forwards progress to an optional JS
/// callback `(done, total)`; the callback's first exception is kept and rethrown.
struct JsProgress<'a> {
    callback: Option<&'a js_sys::Function>,
    error: Option<JsValue>,
}

impl Observer for JsProgress<'_> {
    fn now(&mut self) -> Option<f64> {
        performance_now().ok().map(|ms| ms / 1000.0)
    }

    fn progress(&mut self, done: usize, total: usize) {
        if let (Some(cb), None) = (self.callback, &self.error) {
            if let Err(e) = cb.call2(&JsValue::NULL, &JsValue::from(done as f64), &JsValue::from(total as f64)) {
                self.error = Some(e);
            }
        }
    }
}

#[wasm_bindgen]
impl Model {
    /// Fits `clip` (`harmonics`: "auto" or "1".."8"; `paper`: the paper's setting);
    /// `progress(done, total)` is called after each channel. Throws "not cyclic: ..." etc.
    pub fn fit(
        clip: &Clip,
        harmonics: &str,
        paper: bool,
        progress: Option<js_sys::Function>,
    ) -> Result<Model, JsValue> {
        let mut observer = JsProgress { callback: progress.as_ref(), error: None };
        let result = Model::fit_clip(clip, harmonics, paper, &mut observer);
        if let Some(e) = observer.error {
            return Err(e);
        }
        js(result)
    }

    /// Reads a model file's `text`; throws `fileName:LINE: problem`.
    #[wasm_bindgen(js_name = fromJson)]
    pub fn from_json(text: &str, #[wasm_bindgen(js_name = fileName)] file_name: &str) -> Result<Model, JsValue> {
        js(Model::read_json(text, file_name))
    }

    /// Another handle on the same model (freeing one leaves the other usable).
    #[wasm_bindgen(js_name = clone)]
    pub fn share(&self) -> Model {
        Model { inner: Rc::clone(&self.inner) }
    }

    /// The model file's text (JSON, current schema version).
    #[wasm_bindgen(js_name = toJson)]
    pub fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// The fit report JSON (that of `cpgmotion fit --report`).
    pub fn report(&self) -> String {
        report_json(&self.inner.report)
    }

    /// What the page shows of the model, the core's view (the Python binding's
    /// `Model.view()`) as JSON: roles {role: joint}, controllers [{name, tonic: [c1, c2]}],
    /// channels [{name, unit, factor}] (factor: model units to the report unit),
    /// main_channels {role: channel index}, flexion_roles [role].
    pub fn view(&self) -> String {
        ModelView::of(&self.inner).to_json()
    }

    /// The clip's period, s.
    #[wasm_bindgen(getter)]
    pub fn period(&self) -> f64 {
        self.inner.period
    }

    /// Joint names of the model's skeleton.
    #[wasm_bindgen(js_name = jointNames)]
    pub fn joint_names(&self) -> Vec<String> {
        skeleton::joint_names(&self.inner.skeleton)
    }

    /// Parent index of each joint, -1 for the root.
    pub fn parents(&self) -> Vec<i32> {
        skeleton::parents(&self.inner.skeleton)
    }

    /// Each joint's offset from its parent, (n_joints * 3), file units.
    pub fn offsets(&self) -> Vec<f64> {
        skeleton::offsets(&self.inner.skeleton)
    }

    /// Index of the joint the played root position moves (the clip's travel joint).
    #[wasm_bindgen(getter = travelJoint)]
    pub fn travel_joint(&self) -> usize {
        self.inner.travel_joint
    }

    /// Channel names: `JOINT.rx|ry|rz` per joint, then the four root channels.
    #[wasm_bindgen(js_name = channelNames)]
    pub fn channel_names(&self) -> Vec<String> {
        self.inner.channels.iter().map(|c| c.name.clone()).collect()
    }

    /// The clip's mean cycle, (phase_samples * n_channels) phase-major, model units.
    #[wasm_bindgen(js_name = meanCycle)]
    pub fn mean_cycle(&self) -> Vec<f64> {
        let channels = &self.inner.channels;
        (0..self.inner.phase_samples()).flat_map(|s| channels.iter().map(move |c| c.mean_cycle[s])).collect()
    }

    /// Samples per cycle of `meanCycle`.
    #[wasm_bindgen(getter = phaseSamples)]
    pub fn phase_samples(&self) -> usize {
        self.inner.phase_samples()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cpgmotion_core::ErrorKind;
    use cpgmotion_core::Silent;

    #[test]
    fn a_fitted_model_round_trips_through_its_json() {
        let clip = Clip::synthetic().unwrap();
        let model = Model::fit_clip(&clip, "auto", false, &mut Silent).unwrap();
        assert_eq!(model.inner.source.file, "demo_walk.bvh");
        assert!((model.period() - 1.1).abs() < 0.05);
        let n = model.channel_names().len();
        assert_eq!(model.mean_cycle().len(), model.phase_samples() * n);
        let again = Model::read_json(&model.to_json(), "walk.json").unwrap();
        assert_eq!(again.to_json(), model.to_json());
        let report: serde_json::Value = serde_json::from_str(&model.report()).unwrap();
        assert!(report.is_object());
    }

    #[test]
    fn the_view_names_the_channel_the_report_lists_for_each_flexion_role() {
        let clip = Clip::synthetic().unwrap();
        let model = Model::fit_clip(&clip, "auto", false, &mut Silent).unwrap();
        let view: serde_json::Value = serde_json::from_str(&model.view()).unwrap();
        let names = model.channel_names();
        for role in view["flexion_roles"].as_array().unwrap() {
            let role = role.as_str().unwrap();
            let c = view["main_channels"][role].as_u64().unwrap() as usize;
            let expected = model.inner.role_channel(role.parse().unwrap()).unwrap();
            assert_eq!(c, expected, "{role}");
            let joint = view["roles"][role].as_str().unwrap();
            assert!(names[c].starts_with(&format!("{joint}.r")), "{role}: {}", names[c]);
        }
        assert_eq!(view["channels"].as_array().unwrap().len(), names.len());
    }

    #[test]
    fn bad_harmonics_and_bad_model_files_are_one_line_errors() {
        let clip = Clip::synthetic().unwrap();
        let err = Model::fit_clip(&clip, "9", false, &mut Silent).err().unwrap();
        assert_eq!(err.kind, ErrorKind::Invalid);
        assert!(err.message.contains("harmonics"), "{err:?}");
        let err = Model::read_json("{\n  \"version\": 1,\n  oops\n}", "bad.json").err().unwrap();
        assert_eq!(err.kind, ErrorKind::File);
        assert!(err.message.starts_with("bad.json:3: "), "{err:?}");
        assert!(!err.message.contains('\n'));
        let err = Model::read_json("{}", "empty.json").err().unwrap();
        assert_eq!(err.kind, ErrorKind::File);
        assert!(err.message.starts_with("empty.json: invalid model: format: missing"), "{err:?}");
    }
}
