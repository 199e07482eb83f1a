//! `measurePeriod`: the core's cycle analysis of any sampled signal (e.g. a joint's
//! generated angle, to read the played period off the page).

use crate::{js, numbers, Failure, Fallible};
use cpgmotion_core::{analyse_cycles, CycleOptions};
use wasm_bindgen::prelude::*;

/// Period, s, of `values`, shape (frames * width) frame-major, sampled every
/// `frame_time` s, by the core's cycle analysis over every column (default options:
/// periods from 0.3 to 4 s); NaN if it finds none.
pub fn period_of(values: &[f64], width: f64, frame_time: f64) -> Fallible<f64> {
    let width = match numbers::whole(width) {
        Some(w) if w >= 1 => w as usize,
        _ => return Err(Failure::invalid(format!("invalid width: {width} (must be a whole number >= 1)"))),
    };
    if values.len() % width != 0 {
        return Err(Failure::invalid(format!("{} values do not fill frames of {width} columns", values.len())));
    }
    if !(frame_time.is_finite() && frame_time > 0.0) {
        return Err(Failure::invalid(format!("invalid frame time: {frame_time} (must be finite and > 0)")));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(Failure::invalid(format!("value {i} is not finite")));
    }
    let columns: Vec<usize> = (0..width).collect();
    let cycles = analyse_cycles(values, width, &columns, frame_time, &CycleOptions::default());
    Ok(if cycles.period > 0.0 { cycles.period } else { f64::NAN })
}

/// `measurePeriod(values, width, frameTime)`: see [`period_of`].
#[wasm_bindgen(js_name = measurePeriod)]
pub fn measure_period(
    values: &[f64],
    width: f64,
    #[wasm_bindgen(js_name = frameTime)] frame_time: f64,
) -> Result<f64, JsValue> {
    js(period_of(values, width, frame_time))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sine_of_1_2_s_measures_1_2_s_and_noise_free_flat_signals_none() {
        let dt = 1.0 / 100.0;
        let sine: Vec<f64> = (0..1000)
            .flat_map(|i| {
                let t = i as f64 * dt;
                [(std::f64::consts::TAU * t / 1.2).sin(), (std::f64::consts::TAU * t / 1.2).cos()]
            })
            .collect();
        let period = period_of(&sine, 2.0, dt).unwrap();
        assert!((period - 1.2).abs() < 1.2e-3, "{period}");
        assert!(period_of(&vec![0.0; 500], 1.0, dt).unwrap().is_nan());
    }

    #[test]
    fn bad_signals_are_refused_with_one_line() {
        assert_eq!(period_of(&[0.0; 5], 2.0, 0.1).unwrap_err().message, "5 values do not fill frames of 2 columns");
        assert_eq!(
            period_of(&[0.0; 4], 0.0, 0.1).unwrap_err().message,
            "invalid width: 0 (must be a whole number >= 1)"
        );
        assert_eq!(
            period_of(&[0.0; 4], 1.0, f64::NAN).unwrap_err().message,
            "invalid frame time: NaN (must be finite and > 0)"
        );
        assert_eq!(period_of(&[0.0, f64::NAN], 1.0, 0.1).unwrap_err().message, "value 1 is not finite");
    }
}
