//! What a front shows of a model, taken from the model by the core so the CLI, the Python
//! package and the browser viewer cannot show it differently: the roles, the
//! controllers with their fitted tonic, each channel's report unit and the factor to it,
//! each role's main channel (the one the fit report's lines name), and which roles the
//! fronts list (the hips' and knees' flexion).

use crate::mocap::roles::Role;
use crate::model::Model;
use serde::{Serialize, Serializer};

/// The roles whose main channel (their flexion) the fronts list, in this order: the fit
/// summary prints a line for each, the viewer measures the period on them and shows them
/// in its fit panel, the figures and the evaluation plot and measure them.
pub const FLEXION_ROLES: [Role; 4] = [Role::HipL, Role::HipR, Role::KneeL, Role::KneeR];

/// One controller of the model's network.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerView {
    /// Its name (`hip_l`, ...).
    pub name: String,
    /// Its fitted tonic inputs (c1, c2).
    pub tonic: [f64; 2],
}

/// One output channel of the model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelView {
    /// Its name (`LeftUpLeg.rx`, `root.height`, ...).
    pub name: String,
    /// Its report unit: `deg`, `length`, `length/s` or `deg/s`.
    pub unit: &'static str,
    /// The factor from its model units (rad, rad/s, file lengths) to the report unit.
    pub factor: f64,
}

/// What the fronts show of a model ([`ModelView::of`]); its JSON
/// ([`to_json`](ModelView::to_json)) has these fields as keys.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelView {
    /// (role name, joint name) for every role found, in role order (a JSON object).
    #[serde(serialize_with = "ordered_map")]
    pub roles: Vec<(String, String)>,
    /// The network's controllers, in state order.
    pub controllers: Vec<ControllerView>,
    /// Every channel, in the model's order (the columns of the player's outputs).
    pub channels: Vec<ChannelView>,
    /// (role name, index in `channels`) for every role found: the rotation component of
    /// its joint that moves most over the mean cycle (largest variance), as
    /// [`Model::role_channel`] picks it (a JSON object).
    #[serde(serialize_with = "ordered_map")]
    pub main_channels: Vec<(String, usize)>,
    /// The names of [`FLEXION_ROLES`], found or not.
    pub flexion_roles: Vec<&'static str>,
    /// The clip's ground speed, file units/s ([`Model::clip_speed`]).
    pub clip_speed: f64,
}

impl ModelView {
    /// The view of `model`.
    pub fn of(model: &Model) -> ModelView {
        let named = model.roles.named(&model.skeleton);
        ModelView {
            roles: named.iter().map(|(r, j)| (r.name().to_string(), j.to_string())).collect(),
            controllers: model
                .network
                .controllers
                .iter()
                .map(|c| ControllerView { name: c.name.clone(), tonic: c.tonic })
                .collect(),
            channels: model
                .channels
                .iter()
                .map(|c| ChannelView { name: c.name.clone(), unit: c.unit.report_name(), factor: c.unit.to_report() })
                .collect(),
            main_channels: named
                .iter()
                .filter_map(|&(r, _)| model.role_channel(r).map(|c| (r.name().to_string(), c)))
                .collect(),
            flexion_roles: FLEXION_ROLES.map(Role::name).to_vec(),
            clip_speed: model.clip_speed(),
        }
    }

    /// The main channel of the role named `role`, if the model has that role.
    pub fn main_channel(&self, role: &str) -> Option<usize> {
        self.main_channels.iter().find(|(r, _)| r == role).map(|&(_, c)| c)
    }

    /// One JSON object: roles {role: joint}, controllers [{name, tonic: [c1, c2]}],
    /// channels [{name, unit, factor}], main_channels {role: channel index},
    /// flexion_roles [role], clip_speed (file units/s). Numbers read back to the same doubles.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a model view always serialises")
    }
}

/// Pairs as a JSON object, in their order.
fn ordered_map<S: Serializer, V: Serialize>(pairs: &[(String, V)], serializer: S) -> Result<S::Ok, S::Error> {
    serializer.collect_map(pairs.iter().map(|(k, v)| (k, v)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::{fit, FitOptions, Silent};
    use crate::mocap::roles::assign_roles;
    use crate::mocap::synthetic_walk::{synthetic_walk, WalkOptions};

    fn walk_model() -> Model {
        let walk = synthetic_walk(&WalkOptions::default()).unwrap();
        fit(&walk, assign_roles(&walk), &FitOptions::default(), &mut Silent).unwrap()
    }

    #[test]
    fn the_view_holds_the_models_roles_controllers_units_and_main_channels() {
        let model = walk_model();
        let view = ModelView::of(&model);
        assert_eq!(view.channels.len(), model.channels.len());
        assert_eq!(view.controllers.len(), model.network.controllers.len());
        for (c, ch) in view.channels.iter().enumerate() {
            let degrees = ch.unit.starts_with("deg");
            assert_eq!(ch.factor, if degrees { 180.0 / std::f64::consts::PI } else { 1.0 }, "{}", ch.name);
            // Rotation components are in degrees, the four root channels after them not all.
            assert_eq!(degrees, c < 3 * model.skeleton.joints.len() || ch.name == "root.heading_rate", "{}", ch.name);
        }
        for &role in &FLEXION_ROLES {
            let joint = model.roles.get(role).unwrap();
            let c = view.main_channel(role.name()).unwrap();
            assert_eq!(Some(c), model.role_channel(role));
            assert!((3 * joint..3 * joint + 3).contains(&c), "{}", role.name());
            // The main channel is the component whose mean cycle varies most.
            let var = |c: usize| {
                let x = &model.channels[c].mean_cycle;
                let m = x.iter().sum::<f64>() / x.len() as f64;
                x.iter().map(|v| (v - m) * (v - m)).sum::<f64>()
            };
            assert!((3 * joint..3 * joint + 3).all(|o| var(o) <= var(c)), "{}", role.name());
        }
        assert_eq!(view.flexion_roles, ["hip_l", "hip_r", "knee_l", "knee_r"]);
        // The clip's speed: its root's travel over the whole clip, within 2%.
        let walk = synthetic_walk(&WalkOptions::default()).unwrap();
        let ends = [0, walk.frames() - 1].map(|f| crate::mocap::world_positions(&walk, f)[0]);
        let travelled = ((ends[1][0] - ends[0][0]).powi(2) + (ends[1][2] - ends[0][2]).powi(2)).sqrt();
        let speed = travelled / ((walk.frames() - 1) as f64 * walk.frame_time);
        assert!((view.clip_speed / speed - 1.0).abs() < 0.02, "{} against {speed}", view.clip_speed);
        assert_eq!(view.main_channel("no_such_role"), None);
    }

    #[test]
    fn the_views_json_keeps_role_order_and_exact_numbers() {
        let view = ModelView::of(&walk_model());
        let text = view.to_json();
        let json: serde_json::Value = serde_json::from_str(&text).unwrap();
        // serde_json's Value sorts keys: the order is read from the text.
        let at = |role: &str| text.find(&format!("\"{role}\":\"")).unwrap();
        assert!(view.roles.len() > 4);
        assert!(view.roles.windows(2).all(|w| at(&w[0].0) < at(&w[1].0)), "{text}");
        let hip = json["main_channels"]["hip_l"].as_u64().unwrap() as usize;
        assert_eq!(Some(hip), view.main_channel("hip_l"));
        let c = &json["controllers"][0];
        assert_eq!(c["name"], view.controllers[0].name.as_str());
        assert_eq!(c["tonic"][0].as_f64().unwrap().to_bits(), view.controllers[0].tonic[0].to_bits());
        assert_eq!(json["channels"][0]["factor"].as_f64().unwrap().to_bits(), view.channels[0].factor.to_bits());
    }
}
