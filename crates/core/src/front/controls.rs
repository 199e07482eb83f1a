//! The noise setting as a front receives it (`off`, `calibrated`, or a relative size).
//! Tonic targets given as text are parsed by [`crate::player::controls::parse_target`]
//! against the model's network; the ranges are checked by the player's rules
//! ([`crate::player::controls`]).

use super::shown;
use crate::error::{Error, Result};
use crate::player::controls::{Noise, MAX_NOISE};

/// What a noise setting may be, for messages.
pub fn noise_expected() -> String {
    format!("must be \"off\", \"calibrated\" or a number from 0 to {MAX_NOISE}")
}

/// A noise setting given as text: `off` or `calibrated`.
pub fn parse_noise(text: &str) -> Result<Noise> {
    match text {
        "off" => Ok(Noise::Off),
        "calibrated" => Ok(Noise::Calibrated),
        other => Err(Error::Invalid(format!("invalid noise `{}` ({})", shown(other), noise_expected()))),
    }
}

/// A noise setting given as a number: 0 is off, anything else a relative size (its range
/// is checked when the player applies it).
pub fn noise_scale(scale: f64) -> Noise {
    if scale == 0.0 {
        Noise::Off
    } else {
        Noise::Scale(scale)
    }
}

/// A noise setting of a type that is neither text nor a number (`kind`, e.g. `a
/// boolean`), refused with the same message every front gives.
pub fn noise_type_error(kind: Option<&str>) -> Error {
    match kind {
        Some(kind) => Error::Invalid(format!("invalid noise: {kind} ({})", noise_expected())),
        None => Error::Invalid(format!("invalid noise ({})", noise_expected())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_off_calibrated_or_a_size() {
        assert_eq!(parse_noise("off").unwrap(), Noise::Off);
        assert_eq!(parse_noise("calibrated").unwrap(), Noise::Calibrated);
        assert_eq!(noise_scale(0.0), Noise::Off);
        assert_eq!(noise_scale(0.3), Noise::Scale(0.3));
        assert_eq!(
            parse_noise("loud").unwrap_err().to_string(),
            "invalid noise `loud` (must be \"off\", \"calibrated\" or a number from 0 to 1)"
        );
        assert_eq!(
            noise_type_error(Some("a boolean")).to_string(),
            "invalid noise: a boolean (must be \"off\", \"calibrated\" or a number from 0 to 1)"
        );
    }
}
