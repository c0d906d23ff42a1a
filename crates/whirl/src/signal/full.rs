//! Full spectrum of a lateral pair: the FFT of the complex signal y + i·z
//! separates forward whirl (positive frequencies, the direction +y → +z)
//! from backward whirl (negative frequencies). An orbit
//! (y, z) = Re((Y, Z) e^{iωt}) is a_f e^{iωt} + a_b e^{−iωt} with
//! a_f = (Y + iZ)/2 and a_b = conj(Y − iZ)/2, so a forward circle shows all
//! its radius at +f, a backward one at −f, and an ellipse splits into
//! (major + minor)/2 in its own whirl direction and (major − minor)/2 in
//! the other.

use super::Window;
use num_complex::Complex64;
use rustfft::FftPlanner;

/// Full spectrum: per frequency f ≥ 0 the forward and backward whirl
/// amplitudes (radii of the circular components at +f and −f).
#[derive(Debug, Clone, PartialEq)]
pub struct FullSpectrum {
    /// Bin frequencies, Hz (0, 1/T, …, below the Nyquist frequency).
    pub freq: Vec<f64>,
    /// Forward whirl amplitude at +f (the mean offset |ȳ + i z̄| at f = 0), m.
    pub forward: Vec<f64>,
    /// Backward whirl amplitude at −f (0 at f = 0), m.
    pub backward: Vec<f64>,
}

impl FullSpectrum {
    /// Dominant direction over all f > 0 by the energy Σa²: +1 forward,
    /// −1 backward, 0 for an empty or motionless record.
    pub fn dominant_direction(&self) -> i32 {
        let e = |a: &[f64]| a.iter().skip(1).map(|x| x * x).sum::<f64>();
        let (f, b) = (e(&self.forward), e(&self.backward));
        if f > b {
            1
        } else if b > f {
            -1
        } else {
            0
        }
    }
}

/// Full spectrum of uniformly sampled y, z (same length, spacing dt). Window
/// amplitudes are corrected by the coherent gain, as in
/// [`super::amplitude_spectrum`]: a circular component on a bin shows its
/// radius exactly. Mismatched lengths or fewer than 2 samples give an empty
/// spectrum.
pub fn full_spectrum(y: &[f64], z: &[f64], dt: f64, window: Window) -> FullSpectrum {
    let n = y.len();
    let empty = FullSpectrum {
        freq: Vec::new(),
        forward: Vec::new(),
        backward: Vec::new(),
    };
    if n < 2 || z.len() != n || dt.is_nan() || dt <= 0.0 {
        return empty;
    }
    let (w, gain) = window.weights(n);
    let mut buf: Vec<Complex64> = (0..n)
        .map(|k| Complex64::new(y[k] * w[k], z[k] * w[k]))
        .collect();
    FftPlanner::<f64>::new()
        .plan_fft_forward(n)
        .process(&mut buf);
    let scale = 1.0 / (n as f64 * gain);
    // bins 0 … ⌈n/2⌉ − 1 forward, n − k backward (the Nyquist bin of an
    // even n is neither and is left out)
    let half = n.div_ceil(2);
    let freq = (0..half).map(|k| k as f64 / (n as f64 * dt)).collect();
    let forward = (0..half).map(|k| buf[k].norm() * scale).collect();
    let backward = (0..half)
        .map(|k| {
            if k == 0 {
                0.0
            } else {
                buf[n - k].norm() * scale
            }
        })
        .collect();
    FullSpectrum {
        freq,
        forward,
        backward,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn orbit(a_y: f64, a_z: f64, psi: f64, f: f64, n: usize, dt: f64) -> (Vec<f64>, Vec<f64>) {
        // y = a_y cos ωt, z = a_z sin(ωt + ψ)
        let y = (0..n)
            .map(|k| a_y * (TAU * f * k as f64 * dt).cos())
            .collect();
        let z = (0..n)
            .map(|k| a_z * (TAU * f * k as f64 * dt + psi).sin())
            .collect();
        (y, z)
    }

    #[test]
    fn circles_and_ellipses_split_by_direction() {
        // 1 s at 1 kHz: bins every 1 Hz; 25 Hz on a bin
        let (n, dt, f) = (1000, 1e-3, 25.0);
        let k = 25;
        for window in [Window::Rectangular, Window::Hann] {
            // forward circle: all at +f
            let (y, z) = orbit(2.0, 2.0, 0.0, f, n, dt);
            let s = full_spectrum(&y, &z, dt, window);
            assert!((s.forward[k] - 2.0).abs() < 1e-12, "{}", s.forward[k]);
            assert!(s.backward[k] < 1e-12);
            assert_eq!(s.dominant_direction(), 1);
            // backward circle (z = −2 sin ωt): all at −f
            let (y, z) = orbit(2.0, -2.0, 0.0, f, n, dt);
            let s = full_spectrum(&y, &z, dt, window);
            assert!((s.backward[k] - 2.0).abs() < 1e-12 && s.forward[k] < 1e-12);
            assert_eq!(s.dominant_direction(), -1);
            // forward ellipse with axes 3 (y) and 1 (z): (3+1)/2 forward,
            // (3−1)/2 backward
            let (y, z) = orbit(3.0, 1.0, 0.0, f, n, dt);
            let s = full_spectrum(&y, &z, dt, window);
            assert!((s.forward[k] - 2.0).abs() < 1e-12, "{}", s.forward[k]);
            assert!((s.backward[k] - 1.0).abs() < 1e-12, "{}", s.backward[k]);
            // a tilted ellipse: the split is by its major/minor axes, from
            // the closed-form ellipse of the same phasors
            let (y, z) = orbit(1.5, 0.7, 0.9, f, n, dt);
            let s = full_spectrum(&y, &z, dt, window);
            let e = super::super::ellipse(
                Complex64::new(1.5, 0.0),
                Complex64::from_polar(0.7, 0.9 - TAU / 4.0),
            );
            let (own, other) = (0.5 * (e.major + e.minor), 0.5 * (e.major - e.minor));
            let (fw, bw) = if e.forward {
                (own, other)
            } else {
                (other, own)
            };
            assert!((s.forward[k] - fw).abs() < 1e-12, "{} {fw}", s.forward[k]);
            assert!((s.backward[k] - bw).abs() < 1e-12, "{} {bw}", s.backward[k]);
        }
    }
}
