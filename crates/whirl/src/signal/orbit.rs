//! Orbit metrics of a lateral pair (y, z): largest radius, the ellipse of
//! one harmonic (e.g. 1×) with its whirl direction, and the mean angular
//! momentum (signed: positive for forward whirl, +y towards +z).

use super::line_phasor;
use num_complex::Complex64;
use serde::Serialize;

/// Orbit ellipse of a harmonic lateral motion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ellipse {
    /// Semi-major axis, m.
    pub major: f64,
    /// Semi-minor axis, m.
    pub minor: f64,
    /// Forward (true) or backward whirl.
    pub forward: bool,
}

/// Orbit ellipse of (y, z) = Re((Y, Z) e^{iΩt}): a_f = |Y + iZ|/2,
/// a_b = |Y − iZ|/2, major = a_f + a_b, minor = |a_f − a_b|.
pub fn ellipse(y: Complex64, z: Complex64) -> Ellipse {
    let i = Complex64::new(0.0, 1.0);
    let af = (y + i * z).norm() / 2.0;
    let ab = (y - i * z).norm() / 2.0;
    Ellipse {
        major: af + ab,
        minor: (af - ab).abs(),
        forward: af >= ab,
    }
}

/// Ellipse of the harmonic at `f` (Hz) of uniformly sampled y, z (spacing
/// dt): the phasors of [`line_phasor`] (exact over whole periods of f and of
/// the other components). None for mismatched lengths or < 2 samples.
pub fn orbit_ellipse(y: &[f64], z: &[f64], dt: f64, f: f64) -> Option<Ellipse> {
    if y.len() != z.len() || y.len() < 2 {
        return None;
    }
    Some(ellipse(line_phasor(y, dt, f), line_phasor(z, dt, f)))
}

/// Largest radius √(y² + z²) of the samples (0 for none).
pub fn max_radius(y: &[f64], z: &[f64]) -> f64 {
    y.iter()
        .zip(z)
        .map(|(a, b)| a.hypot(*b))
        .fold(0.0, f64::max)
}

/// Mean specific angular momentum ⟨y ż − z ẏ⟩ (m²/s) over the samples, the
/// rates by central differences (one-sided at the ends): positive for
/// forward whirl, negative for backward. For a circle of radius r at ω it
/// is ±ωr² (to O((ω dt)²)). NaN for mismatched lengths or < 3 samples.
pub fn angular_momentum(y: &[f64], z: &[f64], dt: f64) -> f64 {
    let n = y.len();
    if n < 3 || z.len() != n {
        return f64::NAN;
    }
    let rate = |x: &[f64], k: usize| match k {
        0 => (x[1] - x[0]) / dt,
        k if k == n - 1 => (x[k] - x[k - 1]) / dt,
        k => (x[k + 1] - x[k - 1]) / (2.0 * dt),
    };
    (0..n)
        .map(|k| y[k] * rate(z, k) - z[k] * rate(y, k))
        .sum::<f64>()
        / n as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn ellipse_radius_and_angular_momentum_of_closed_forms() {
        // y = 3 cos ωt, z = ±1 sin ωt over 10 whole periods, 2000 steps per period
        let (f, dt) = (5.0, 1e-4);
        let n = 20_000;
        let w = TAU * f;
        for sign in [1.0, -1.0] {
            let y: Vec<f64> = (0..n).map(|k| 3.0 * (w * k as f64 * dt).cos()).collect();
            let z: Vec<f64> = (0..n).map(|k| sign * (w * k as f64 * dt).sin()).collect();
            let e = orbit_ellipse(&y, &z, dt, f).unwrap();
            assert!(
                (e.major - 3.0).abs() < 1e-9 && (e.minor - 1.0).abs() < 1e-9,
                "{e:?}"
            );
            assert_eq!(e.forward, sign > 0.0);
            assert!((max_radius(&y, &z) - 3.0).abs() < 1e-12);
            // y ż − z ẏ = ±3ω (cos² + sin²) = ±3ω; central differences
            // under-estimate by sin(ωdt)/(ωdt) − 1 ≈ −(ωdt)²/6 = −1.6e-7
            let h = angular_momentum(&y, &z, dt);
            assert!((h - sign * 3.0 * w).abs() < 1e-5 * 3.0 * w, "{h}");
        }
    }
}
