//! The signal conversion (paper section 3.2; docs/fitting.md): how a controller's angle
//! and velocity become one output channel of the skeleton.
//!
//! For modes h = 1..N_h, with Omega the controller's angular frequency and s its
//! amplitude when the model was fitted (a fixed normalisation, so the coefficients stay
//! of the channel's size whatever N_h):
//!
//! ```text
//! m_h = theta cos(phi_h) + (dtheta / Omega) sin(phi_h)
//! q   = a_0 + sum_h a_h T_h(m_h / s)
//! ```
//!
//! where T_h is the Chebyshev polynomial of degree h (T_1(z) = z, T_2(z) = 2z^2 - 1,
//! T_3(z) = 4z^3 - 3z, ...). The paper raises the mode to the power h instead. For
//! N_h <= 2 (the paper's choice) the two are the same model: `a_2 T_2(z)` is
//! `2 a_2 z^2` with `-a_2` moved into a_0. Above, the power is ill-conditioned: cos^h
//! carries the lower harmonics with weights up to 2^(h-1) times its top one, so a fit
//! needs large cancelling coefficients that magnify the controller's own small
//! harmonics (1 to 2% at 3x the stride frequency) into errors of degrees. T_h(cos x) is
//! exactly cos(h x): each mode carries one harmonic of a sinusoidal drive, and the fit
//! stays as good as the best Fourier series of as many harmonics (docs/fitting.md).
//!
//! The output is still a polynomial in the live state, so a tonic change that scales
//! theta reshapes q (the paper's figure 5) instead of merely scaling it.

/// Most modes a conversion may have: the fit's search, the model file and the player's
/// fixed-size conversion lanes all stop here.
pub const MAX_HARMONICS: usize = 8;

/// One output channel's conversion.
#[derive(Debug, Clone, PartialEq)]
pub struct Conversion {
    /// Index of the driving controller in the network.
    pub controller: usize,
    /// Angular frequency Omega used to normalise dtheta, rad/s.
    pub omega: f64,
    /// Amplitude s that normalises the modes (the controller's when fitted).
    pub scale: f64,
    /// Phases phi_1..phi_N, rad, shape (N_h,).
    pub phases: Vec<f64>,
    /// Coefficients a_0..a_N in the channel's units, shape (N_h + 1,).
    pub coefficients: Vec<f64>,
}

/// The mode value `(theta cos phi + v sin phi)`, with `v = dtheta / Omega`, given
/// `(cos phi, sin phi)`.
#[inline]
pub fn mode(theta: f64, v: f64, cos_sin: (f64, f64)) -> f64 {
    theta * cos_sin.0 + v * cos_sin.1
}

impl Conversion {
    /// Number of modes N_h.
    pub fn harmonics(&self) -> usize {
        self.phases.len()
    }

    /// The output for controller state (theta, dtheta) at angular frequency `omega`
    /// (the fitted one, or the player's when it changes speed).
    pub fn apply_at(&self, theta: f64, dtheta: f64, omega: f64) -> f64 {
        let (u, v) = (theta / self.scale, dtheta / (omega * self.scale));
        let mut q = self.coefficients[0];
        for (h, (&phase, &a)) in self.phases.iter().zip(&self.coefficients[1..]).enumerate() {
            let m = mode(u, v, (crate::math::cos(phase), crate::math::sin(phase)));
            q += a * chebyshev(m, h + 1);
        }
        q
    }

    /// The output for controller state (theta, dtheta) at the fitted frequency.
    pub fn apply(&self, theta: f64, dtheta: f64) -> f64 {
        self.apply_at(theta, dtheta, self.omega)
    }
}

/// The Chebyshev polynomial T_n(z), by its three-term recurrence (the same rounding on
/// every platform).
#[inline]
pub fn chebyshev(z: f64, n: usize) -> f64 {
    let (mut previous, mut current) = (1.0, z);
    if n == 0 {
        return previous;
    }
    for _ in 1..n {
        (previous, current) = (current, 2.0 * z * current - previous);
    }
    current
}

/// The derivative T_n'(z) = n U_{n-1}(z), with U the Chebyshev polynomials of the second
/// kind.
#[inline]
pub fn chebyshev_derivative(z: f64, n: usize) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let (mut previous, mut current) = (1.0, 2.0 * z);
    if n == 1 {
        return 1.0;
    }
    for _ in 2..n {
        (previous, current) = (current, 2.0 * z * current - previous);
    }
    n as f64 * current
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math;

    #[test]
    fn chebyshev_polynomials_turn_a_cosine_into_its_harmonic() {
        for n in 0..=8 {
            for i in 0..50 {
                let x = i as f64 * 0.13;
                assert!((chebyshev(math::cos(x), n) - math::cos(n as f64 * x)).abs() < 1e-12, "T_{n}");
                // d/dx T_n(cos x) = -n sin(n x) = T_n'(cos x) (-sin x)
                if math::sin(x).abs() > 1e-3 {
                    let want = n as f64 * math::sin(n as f64 * x) / math::sin(x);
                    assert!((chebyshev_derivative(math::cos(x), n) - want).abs() < 1e-9, "T_{n}'");
                }
            }
        }
    }
}
