//! A clip's length unit, guessed from its legs: foot metrics and anything measured in
//! metres need it, and files do not say it.
//!
//! A standing adult's thigh and shin together are 0.6 to 1.05 m long (hip height 0.8 to
//! 1.0 m, less the ankle's height). The common units of motion-capture files are at
//! least 2.2 times apart (metre, foot, CMU's 0.056444 m, inch, centimetre, millimetre),
//! while that range spans 1.75: at most one unit puts a skeleton's legs in it.

use super::roles::{Role, RoleMap};
use super::Skeleton;
use crate::error::{Error, Result};
use crate::math;

/// The usual length of an adult's thigh and shin together, m: the unit whose legs come
/// closest to it wins where (unlike in the range above) several could.
pub const TYPICAL_LEG: f64 = 0.82;
/// Shortest and longest thigh and shin together that are taken for an adult's, m.
pub const LEG_RANGE: (f64, f64) = (0.6, 1.05);

/// The units files are written in: (name, metres per unit).
pub const KNOWN_UNITS: [(&str, f64); 6] = [
    ("m", 1.0),
    ("ft", 0.3048),
    // (1 / 0.45) inch: the CMU database's skeletons.
    ("cmu", 0.056444),
    ("in", 0.0254),
    ("cm", 0.01),
    ("mm", 0.001),
];

/// A skeleton's length unit.
#[derive(Debug, Clone, PartialEq)]
pub struct LengthUnit {
    /// Name from [`KNOWN_UNITS`].
    pub name: &'static str,
    /// Metres per file unit.
    pub metres: f64,
    /// Thigh and shin together, file units (the mean of both legs).
    pub leg: f64,
}

/// Thigh and shin together, file units: the mean over the legs the roles found of the
/// knee's and the ankle's offsets. None without a whole leg.
pub fn leg_length(skeleton: &Skeleton, roles: &RoleMap) -> Option<f64> {
    let length = |j: usize| {
        let o = skeleton.joints[j].offset;
        (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]).sqrt()
    };
    let legs: Vec<f64> = [(Role::KneeL, Role::AnkleL), (Role::KneeR, Role::AnkleR)]
        .iter()
        .filter_map(|&(knee, ankle)| Some(length(roles.get(knee)?) + length(roles.get(ankle)?)))
        .collect();
    (!legs.is_empty()).then(|| legs.iter().sum::<f64>() / legs.len() as f64)
}

/// The known unit that makes the legs an adult's, or None (no legs found, or legs that
/// no known unit makes an adult's: a child, a creature, an unusual unit).
pub fn guess_length_unit(skeleton: &Skeleton, roles: &RoleMap) -> Option<LengthUnit> {
    let leg = leg_length(skeleton, roles)?;
    let off = |metres: f64| math::ln(leg * metres / TYPICAL_LEG).abs();
    KNOWN_UNITS
        .iter()
        .filter(|&&(_, metres)| (LEG_RANGE.0..=LEG_RANGE.1).contains(&(leg * metres)))
        .min_by(|a, b| off(a.1).total_cmp(&off(b.1)))
        .map(|&(name, metres)| LengthUnit { name, metres, leg })
}

/// Metres per file unit from a user's `text`: a name of [`KNOWN_UNITS`] or a number of
/// metres (finite, > 0).
pub fn parse_length_unit(text: &str) -> Result<f64> {
    let text = text.trim();
    if let Some(&(_, metres)) = KNOWN_UNITS.iter().find(|(name, _)| name.eq_ignore_ascii_case(text)) {
        return Ok(metres);
    }
    match text.parse::<f64>() {
        Ok(metres) if metres.is_finite() && metres > 0.0 => Ok(metres),
        _ => Err(Error::Invalid(format!(
            "invalid length unit `{}`: expected {} or the metres per file unit (a number > 0)",
            text.escape_debug(),
            KNOWN_UNITS.map(|(name, _)| name).join(", ")
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mocap::roles::assign_roles;
    use crate::mocap::synthetic_walk::{synthetic_walk, WalkOptions};

    #[test]
    fn a_skeleton_scaled_into_each_unit_is_found_in_it() {
        let walk = synthetic_walk(&WalkOptions::default()).unwrap();
        let roles = assign_roles(&walk);
        let metres = guess_length_unit(&walk.skeleton, &roles).unwrap();
        let leg_m = metres.leg * metres.metres;
        for (name, unit) in KNOWN_UNITS {
            let mut skeleton = walk.skeleton.clone();
            for j in &mut skeleton.joints {
                j.offset = j.offset.map(|v| v * metres.metres / unit);
            }
            let found = guess_length_unit(&skeleton, &roles).unwrap();
            assert_eq!((found.name, found.metres), (name, unit), "legs of {leg_m} m written in {name}");
            assert!((found.leg * unit - leg_m).abs() < 1e-9);
        }
    }

    #[test]
    fn a_unit_is_a_known_name_or_metres() {
        assert_eq!(parse_length_unit("CMU").unwrap(), 0.056444);
        assert_eq!(parse_length_unit(" cm ").unwrap(), 0.01);
        assert_eq!(parse_length_unit("0.0254").unwrap(), 0.0254);
        for bad in ["0", "-1", "nan", "inf", "furlong", ""] {
            let e = parse_length_unit(bad).unwrap_err().to_string();
            assert!(
                e.starts_with("invalid length unit") && e.contains("m, ft, cmu, in, cm, mm") && !e.contains('\n'),
                "{e}"
            );
        }
    }

    #[test]
    fn legs_no_unit_makes_an_adults_have_no_guess() {
        let walk = synthetic_walk(&WalkOptions::default()).unwrap();
        let roles = assign_roles(&walk);
        let unit = guess_length_unit(&walk.skeleton, &roles).unwrap();
        let mut child = walk.skeleton.clone();
        // Legs 0.45 units long: 0.45 m if metres, shorter in every other unit.
        for j in &mut child.joints {
            j.offset = j.offset.map(|v| v * unit.metres * 0.45 / (unit.leg * unit.metres));
        }
        assert_eq!(guess_length_unit(&child, &roles), None);
        assert_eq!(guess_length_unit(&walk.skeleton, &RoleMap::default()), None);
    }
}
