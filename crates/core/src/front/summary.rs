//! The clip summary of `cpgmotion inspect`: the inspection of its cycles with the joint
//! names and the roles found, and its JSON (the keys and order `--json` prints).

use crate::mocap::roles::{side_conflicts, RoleMap};
use crate::mocap::units::{guess_length_unit, LengthUnit};
use crate::mocap::Motion;
use crate::signals::inspect::{inspect, Inspection};
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

/// What `cpgmotion inspect` reports about a clip.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Joint names, in file order.
    pub joints: Vec<String>,
    /// (role name, joint name) for every role found, in role order.
    pub roles: Vec<(String, String)>,
    /// Size, steady segment, period, cycles and verdict.
    pub inspection: Inspection,
    /// The file's length unit guessed from the legs, if one makes them an adult's.
    pub length_unit: Option<LengthUnit>,
    /// (role, joint name) of every role whose joint's name says the other side: the
    /// motion put it there (see [`side_conflicts`]).
    pub side_conflicts: Vec<(String, String)>,
}

impl Summary {
    /// The summary of `motion` with its roles `roles` (found, overrides applied); fails
    /// on a clip too short to analyse.
    pub fn of(motion: &Motion, roles: &RoleMap) -> crate::Result<Summary> {
        Ok(Summary {
            joints: motion.skeleton.joints.iter().map(|j| j.name.clone()).collect(),
            roles: roles
                .named(&motion.skeleton)
                .into_iter()
                .map(|(r, j)| (r.name().to_string(), j.to_string()))
                .collect(),
            inspection: inspect(motion)?,
            length_unit: guess_length_unit(&motion.skeleton, roles),
            side_conflicts: side_conflicts(&motion.skeleton, roles)
                .into_iter()
                .map(|(r, j)| (r.name().to_string(), j))
                .collect(),
        })
    }

    /// One JSON object: fps, frames, duration, joints, roles (role -> joint), t_pose,
    /// segment [start, end] s, period s, cycles, periodicity, cyclic, reason,
    /// travel_joint (name), in_place, length_unit ({name, metres per unit, leg: thigh and
    /// shin in file units} or null), side_conflicts (role -> joint, for joints whose
    /// names say the other side from the one the motion puts them on).
    pub fn to_json(&self) -> String {
        let i = &self.inspection;
        let view = View {
            fps: i.fps,
            frames: i.frames,
            duration: i.duration,
            joints: &self.joints,
            roles: Roles(&self.roles),
            t_pose: i.dropped_t_pose,
            segment: i.segment,
            period: i.period,
            cycles: i.cycles,
            periodicity: i.periodicity,
            cyclic: i.cyclic,
            reason: &i.reason,
            travel_joint: &i.travel_joint,
            in_place: i.in_place,
            length_unit: self.length_unit.as_ref().map(|u| Unit { name: u.name, metres: u.metres, leg: u.leg }),
            side_conflicts: Roles(&self.side_conflicts),
        };
        serde_json::to_string(&view).expect("a summary always serialises")
    }
}

/// The JSON's fields, in the order the CLI prints them.
#[derive(Serialize)]
struct View<'a> {
    fps: f64,
    frames: usize,
    duration: f64,
    joints: &'a [String],
    roles: Roles<'a>,
    t_pose: bool,
    segment: (f64, f64),
    period: f64,
    cycles: usize,
    periodicity: f64,
    cyclic: bool,
    reason: &'a str,
    travel_joint: &'a str,
    in_place: bool,
    length_unit: Option<Unit>,
    side_conflicts: Roles<'a>,
}

#[derive(Serialize)]
struct Unit {
    name: &'static str,
    metres: f64,
    leg: f64,
}

/// (role, joint) pairs as a JSON object keeping role order.
struct Roles<'a>(&'a [(String, String)]);

impl Serialize for Roles<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (role, joint) in self.0 {
            map.serialize_entry(role, joint)?;
        }
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mocap::roles::assign_roles;
    use crate::mocap::synthetic_walk::{synthetic_walk, WalkOptions};

    #[test]
    fn the_synthetic_walk_summarises_as_cyclic_json_in_the_clis_key_order() {
        let walk = synthetic_walk(&WalkOptions::default()).unwrap();
        let s = Summary::of(&walk, &assign_roles(&walk)).unwrap();
        assert!(s.inspection.cyclic);
        assert!(s.roles.iter().any(|(r, _)| r == "knee_l"));
        let json = s.to_json();
        let keys = [
            "fps",
            "frames",
            "duration",
            "joints",
            "roles",
            "t_pose",
            "segment",
            "period",
            "cycles",
            "periodicity",
            "cyclic",
            "reason",
            "travel_joint",
            "in_place",
            "length_unit",
            "side_conflicts",
        ];
        let at: Vec<usize> = keys.iter().map(|k| json.find(&format!("\"{k}\":")).unwrap()).collect();
        assert!(at.windows(2).all(|w| w[0] < w[1]), "{json}");
        let value: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert_eq!(value["period"].as_f64().unwrap(), s.inspection.period);
        assert_eq!(value["roles"]["knee_l"].as_str().unwrap(), s.roles.iter().find(|r| r.0 == "knee_l").unwrap().1);
        assert_eq!(value["segment"][1].as_f64().unwrap(), s.inspection.segment.1);
        let unit = s.length_unit.as_ref().unwrap();
        assert_eq!(value["length_unit"]["metres"].as_f64().unwrap(), unit.metres);
        assert_eq!(value["length_unit"]["name"].as_str().unwrap(), unit.name);
        assert_eq!(value["side_conflicts"], serde_json::json!({}), "the walk's names agree with its motion");
    }
}
