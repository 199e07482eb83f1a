//! JS numbers given as indices, counts and seeds: checked to be whole and in range,
//! since wasm-bindgen would otherwise wrap or truncate them silently (-1 as 4294967295).

use crate::{Failure, Fallible};

/// Largest whole number a JS number holds exactly, 2^53.
const MAX_EXACT: f64 = 9_007_199_254_740_992.0;

/// `value` as an index below `len` of `what` (`character`, `frame`) in `owner`'s
/// (`player`, `clip`): `character 3 out of range (the player has 1)`.
pub fn index(value: f64, what: &str, len: usize, owner: &str) -> Fallible<usize> {
    if value.fract() != 0.0 || !value.is_finite() {
        return Err(Failure::invalid(format!("invalid {what}: {value} (must be a whole number)")));
    }
    if value < 0.0 || value >= len as f64 {
        return Err(Failure::invalid(format!("{what} {value} out of range (the {owner} has {len})")));
    }
    Ok(value as usize)
}

/// `value` as a whole number of at most 2^53, or `None`.
pub fn whole(value: f64) -> Option<u64> {
    (value.fract() == 0.0 && (0.0..=MAX_EXACT).contains(&value)).then_some(value as u64)
}

/// A seed: a whole number from 0 to 2^53 (all a JS number holds exactly).
pub fn seed(value: f64) -> Fallible<u64> {
    whole(value)
        .ok_or_else(|| Failure::invalid(format!("invalid seed: {value} (must be a whole number from 0 to 2^53)")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_must_be_whole_and_in_range() {
        assert_eq!(index(2.0, "character", 3, "player"), Ok(2));
        assert_eq!(
            index(3.0, "character", 1, "player").unwrap_err().message,
            "character 3 out of range (the player has 1)"
        );
        assert_eq!(index(-1.0, "frame", 5, "clip").unwrap_err().message, "frame -1 out of range (the clip has 5)");
        assert_eq!(index(0.5, "frame", 5, "clip").unwrap_err().message, "invalid frame: 0.5 (must be a whole number)");
        assert_eq!(
            index(f64::NAN, "frame", 5, "clip").unwrap_err().message,
            "invalid frame: NaN (must be a whole number)"
        );
        assert!(index(f64::INFINITY, "frame", 5, "clip").is_err());
    }

    #[test]
    fn seeds_are_whole_numbers_up_to_2_to_the_53() {
        assert_eq!(seed(0.0), Ok(0));
        assert_eq!(seed(MAX_EXACT), Ok(1 << 53));
        for bad in [-1.0, 1.5, f64::NAN, 2.0 * MAX_EXACT] {
            let err = seed(bad).unwrap_err().message;
            assert!(err.starts_with("invalid seed: ") && err.ends_with("(must be a whole number from 0 to 2^53)"));
        }
    }
}
