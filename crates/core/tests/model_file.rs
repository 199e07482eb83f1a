//! The model file: saving and loading give the same model and output, and a
//! malformed file gives one clear line that names the line or the field.

mod support;

use cpgmotion_core::fit::{fit, FitOptions, Silent};
use cpgmotion_core::mocap::bvh;
use cpgmotion_core::mocap::roles::assign_roles;
use cpgmotion_core::model::Model;
use serde_json::Value;
use std::sync::OnceLock;

fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| {
        let path = support::mocap_dir().join("walk/cmu_07_01_walk.bvh");
        let motion = bvh::read(&std::fs::read(path).unwrap()).unwrap();
        fit(&motion, assign_roles(&motion), &FitOptions::default(), &mut Silent).unwrap()
    })
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn a_saved_model_loads_identical_with_identical_output() {
    let model = model();
    let text = model.to_json();
    let loaded = Model::from_json(&text).unwrap();
    assert_eq!(loaded.source, model.source);
    assert_eq!(loaded.skeleton, model.skeleton);
    assert_eq!(loaded.roles, model.roles);
    assert_eq!(loaded.network, model.network);
    assert_eq!(loaded.start_state, model.start_state);
    assert_eq!(loaded.mean_rotations, model.mean_rotations);
    assert_eq!(loaded.channels, model.channels);
    assert_eq!(loaded.report, model.report);
    assert_eq!(&loaded, model);
    assert_eq!(loaded.cycle_outputs(), model.cycle_outputs());
    assert_eq!(loaded.to_json(), text, "saving again gives the same bytes");
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["format"], "cpgmotion-model");
    assert_eq!(v["version"], 4);
    assert_eq!(v["channels"].as_array().unwrap().len(), 3 * model.skeleton.joints.len() + 4);
}

/// Files of version 1 (before the angle coupling) and 2 (before the dampers) load
/// without what they lacked, and their networks then run without it.
#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn older_files_load_without_the_couplings_they_lacked() {
    let model = model();
    let older = |version: u64, removed: &[&str]| {
        let mut v: Value = serde_json::from_str(&model.to_json()).unwrap();
        v["version"] = version.into();
        for c in v["network"]["couplings"].as_array_mut().unwrap() {
            for key in removed {
                c.as_object_mut().unwrap().remove(*key).unwrap();
            }
        }
        Model::from_json(&serde_json::to_string_pretty(&v).unwrap()).unwrap().network
    };
    assert!(model.network.couplings.iter().any(|c| c.angle_weight != 0.0 && c.damping_weight != 0.0));
    let mut without = model.network.clone();
    without.couplings.iter_mut().for_each(|c| c.damping_weight = 0.0);
    assert_eq!(older(2, &["damping_weight"]), without);
    without.couplings.iter_mut().for_each(|c| c.angle_weight = 0.0);
    assert_eq!(older(1, &["angle_weight", "damping_weight"]), without);
}

/// A change to a model file's JSON.
type Edit = Box<dyn FnOnce(&mut Value)>;

/// Loads the model after `edit` of its JSON and returns the error's message.
fn error_after(edit: impl FnOnce(&mut Value)) -> String {
    let mut v: Value = serde_json::from_str(&model().to_json()).unwrap();
    edit(&mut v);
    let text = serde_json::to_string_pretty(&v).unwrap();
    let message = Model::from_json(&text).unwrap_err().to_string();
    assert!(!message.contains('\n'), "one line: {message}");
    message
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn malformed_model_files_give_clear_errors() {
    let cases: Vec<(Edit, &str)> = vec![
        (
            Box::new(|v| v["version"] = 5.into()),
            "version: unsupported version 5 (this cpgmotion reads versions 1 to 4)",
        ),
        (Box::new(|v| v["version"] = "one".into()), "version: missing or not a whole number"),
        (Box::new(|v| v["format"] = "something-else".into()), "format: `something-else` is not `cpgmotion-model`"),
        (
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("format");
            }),
            "format: missing",
        ),
        (
            Box::new(|v| {
                v.as_object_mut().unwrap().remove("network");
            }),
            "missing field `network`",
        ),
        (Box::new(|v| v["extra"] = 1.into()), "unknown field `extra`"),
        (Box::new(|v| v["ex\rtra\n"] = 1.into()), "unknown field `ex\\rtra\\n`"),
        (Box::new(|v| v["network"]["dt"] = (-1.0).into()), "invalid model: network: invalid dt"),
        (Box::new(|v| v["network"]["controllers"][0]["stiffness"] = 0.0.into()), "stiffness"),
        (
            Box::new(|v| v["network"]["couplings"][0]["damping_weight"] = 1e7.into()),
            "damping_weight of coupling hip_l -> hip_r: 10000000 (must be finite, within +/-1e6)",
        ),
        (
            Box::new(|v| v["network"]["couplings"][0]["from"] = "tail".into()),
            "network.couplings[0]: no controller `tail`",
        ),
        (
            Box::new(|v| v["channels"][0]["phases"] = serde_json::json!([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])),
            "channels[0]",
        ),
        (Box::new(|v| v["channels"][5]["coefficients"] = serde_json::json!([])), "coefficients"),
        (Box::new(|v| v["channels"][3]["scale"] = 0.0.into()), "scale: 0 must be > 0"),
        (Box::new(|v| v["channels"][3]["omega"] = 1e300.into()), "omega: 1e300 rad/s is outside the range"),
        (
            Box::new(|v| v["channels"][3]["mean_cycle"] = serde_json::json!([1.0, 2.0])),
            "mean cycle of 2 samples, expected 100",
        ),
        (Box::new(|v| v["channels"][3]["unit"] = "furlong".into()), "unknown unit `furlong`"),
        (Box::new(|v| v["channels"][3]["controller"] = "tail".into()), "no controller `tail`"),
        (
            Box::new(|v| {
                v["channels"].as_array_mut().unwrap().pop();
            }),
            "channels: 96 channels, the skeleton has 97",
        ),
        (Box::new(|v| v["channels"][0]["name"] = "Hips.rq".into()), "expected channel `Hips.rx` here"),
        (Box::new(|v| v["skeleton"][1]["parent"] = "Nowhere".into()), "parent `Nowhere` is not an earlier joint"),
        (Box::new(|v| v["skeleton"][1]["name"] = "Hips".into()), "joint names must be unique"),
        (Box::new(|v| v["skeleton"][0]["channels"][0] = "Wrotation".into()), "unknown channel `Wrotation`"),
        (Box::new(|v| v["roles"]["tail"] = "Hips".into()), "roles: unknown role `tail`"),
        (Box::new(|v| v["roles"]["pelvis"] = "Nobody".into()), "roles: pelvis: no joint `Nobody`"),
        (
            Box::new(|v| v["mean_rotations"][0] = serde_json::json!([0.0, 0.0, 0.0, 2.0])),
            "mean_rotations[0]: not a unit quaternion",
        ),
        (
            Box::new(|v| v["cycle"]["start_state"] = serde_json::json!([])),
            "cycle.start_state: 0 states for 7 controllers",
        ),
        (
            Box::new(|v| v["cycle"]["theta"][0] = serde_json::json!([0.0])),
            "cycle.theta: expected 7 controllers x 100 phase samples",
        ),
        (Box::new(|v| v["cycle"]["period"] = (-1.0).into()), "cycle.period: -1 must be > 0"),
        (Box::new(|v| v["channels"][3]["variability"] = "big".into()), "invalid type"),
        // Timing fields beyond their physical range: the range in the message, numbers short.
        (Box::new(|v| v["network"]["dt"] = 1e-6.into()), "network.dt: 1e-6 s is outside the range 0.0005 to 0.01 s"),
        (Box::new(|v| v["network"]["dt"] = 0.05.into()), "network.dt: 0.05 s is outside the range"),
        (
            Box::new(|v| v["cycle"]["network_period"] = 1e6.into()),
            "cycle.network_period: 1000000 s is outside the range 0.1 to 10 s",
        ),
        (Box::new(|v| v["cycle"]["period"] = 0.01.into()), "cycle.period: 0.01 s is outside the range"),
        (Box::new(|v| v["report"]["network_period"] = 100.0.into()), "report.network_period: 100 s is outside"),
        (Box::new(|v| v["network"]["controllers"][2]["tau_a"] = 1e5.into()), "tau_a: 100000 s is outside the range"),
        (Box::new(|v| v["channels"][3]["omega"] = 1e5.into()), "omega: 100000 rad/s is outside the range"),
        (Box::new(|v| v["source"]["fps"] = 1e-4.into()), "source.fps: 0.0001 frames/s is outside the range"),
        // Joint names a take could not carry.
        (Box::new(|v| v["skeleton"][1]["name"] = "Left\nLeg".into()), "holds '\\n'"),
        (Box::new(|v| v["skeleton"][1]["name"] = "Le\0g".into()), "holds '\\0'"),
        (Box::new(|v| v["skeleton"][1]["name"] = "Le{g".into()), "holds '{'"),
        (Box::new(|v| v["skeleton"][1]["name"] = " Leg".into()), "space at an end or two in a row"),
        (Box::new(|v| v["skeleton"][1]["name"] = "".into()), "a joint name is empty"),
    ];
    for (edit, want) in cases {
        let message = error_after(edit);
        assert!(message.contains(want), "expected `{want}` in: {message}");
    }
}

#[test]
fn text_that_is_not_a_model_names_the_line() {
    for (text, want) in [
        ("", "line 1: EOF while parsing"),
        ("{\n  \"format\": \"cpgmotion-model\",\n  \"version\": 1,\n  oops\n}", "line 4: key must be a string"),
        ("\n[1, 2, 3]", "line 2: not a cpgmotion model: expected a JSON object"),
        ("{\"format\": \"cpgmotion-model\", \"version\": 1}", "missing field `source`"),
    ] {
        let message = Model::from_json(text).unwrap_err().to_string();
        assert!(message.contains(want), "expected `{want}` in: {message}");
    }
}
