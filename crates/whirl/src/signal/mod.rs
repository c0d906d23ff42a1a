//! Signal analysis on plain slices (no knowledge of models or solvers):
//! so far the one-sided amplitude spectrum with window choice and peak
//! lookup in orders of the running speed. (Issue 5 extends this module:
//! full spectrum, waterfall, orbits, Poincaré sections, rub classification.)

use realfft::RealFftPlanner;

/// Window applied before the FFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Window {
    /// Hann (default): low leakage; amplitudes corrected by the coherent gain.
    #[default]
    Hann,
    /// Rectangular: exact amplitudes for frequencies on a bin.
    Rectangular,
}

/// One-sided amplitude spectrum: frequencies (Hz) and amplitudes (units of
/// the signal) such that a sinusoid A·cos(2πft + ψ) on a bin shows as A.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Bin frequencies, Hz (0, 1/T, 2/T, …).
    pub freq: Vec<f64>,
    /// Amplitudes.
    pub amp: Vec<f64>,
}

/// Amplitude spectrum of uniformly sampled `x` (spacing `dt`, s). The mean is
/// kept (bin 0 shows it). Windowed amplitudes are divided by the window's
/// coherent gain (mean of the window). Empty input gives an empty spectrum.
pub fn amplitude_spectrum(x: &[f64], dt: f64, window: Window) -> Spectrum {
    let n = x.len();
    if n < 2 || dt.is_nan() || dt <= 0.0 {
        return Spectrum {
            freq: Vec::new(),
            amp: Vec::new(),
        };
    }
    let w: Vec<f64> = match window {
        Window::Rectangular => vec![1.0; n],
        // periodic Hann: w_k = ½(1 − cos(2πk/n)), coherent gain exactly ½
        Window::Hann => (0..n)
            .map(|k| 0.5 * (1.0 - (std::f64::consts::TAU * k as f64 / n as f64).cos()))
            .collect(),
    };
    let gain: f64 = w.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<f64> = x.iter().zip(&w).map(|(a, b)| a * b).collect();
    let fft = RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut out = fft.make_output_vec();
    // lengths match by construction: the planner's own buffers
    if fft.process(&mut buf, &mut out).is_err() {
        return Spectrum {
            freq: Vec::new(),
            amp: Vec::new(),
        };
    }
    let scale = 1.0 / (n as f64 * gain);
    let amp: Vec<f64> = out
        .iter()
        .enumerate()
        .map(|(k, c)| {
            // one-sided: double every bin but DC (and Nyquist for even n)
            let one_sided = if k == 0 || (n.is_multiple_of(2) && k == n / 2) {
                1.0
            } else {
                2.0
            };
            one_sided * c.norm() * scale
        })
        .collect();
    let df = 1.0 / (n as f64 * dt);
    Spectrum {
        freq: (0..amp.len()).map(|k| k as f64 * df).collect(),
        amp,
    }
}

impl Spectrum {
    /// Largest amplitude within ±`half_width` Hz of `f` (0 when none).
    pub fn amplitude_near(&self, f: f64, half_width: f64) -> f64 {
        self.freq
            .iter()
            .zip(&self.amp)
            .filter(|(x, _)| (**x - f).abs() <= half_width)
            .map(|(_, a)| *a)
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn sinusoids_on_bins_show_their_amplitudes() {
        // 1 s at 1 kHz: bins every 1 Hz; 30 Hz (A = 2) and 90 Hz (A = 0.5), offset 0.1
        let dt = 1e-3;
        let x: Vec<f64> = (0..1000)
            .map(|k| {
                let t = k as f64 * dt;
                0.1 + 2.0 * (TAU * 30.0 * t + 0.3).cos() + 0.5 * (TAU * 90.0 * t).sin()
            })
            .collect();
        for w in [Window::Rectangular, Window::Hann] {
            let s = amplitude_spectrum(&x, dt, w);
            assert_eq!(s.freq[30], 30.0);
            // exact DFT of an on-bin sinusoid: round-off only (Hann's
            // neighbours carry leakage ½A, the peak itself is exact)
            assert!((s.amp[30] - 2.0).abs() < 1e-12, "{w:?} {}", s.amp[30]);
            assert!((s.amp[90] - 0.5).abs() < 1e-12, "{w:?} {}", s.amp[90]);
            assert!((s.amp[0] - 0.1).abs() < 1e-12, "{w:?} {}", s.amp[0]);
            assert!((s.amplitude_near(30.0, 0.5) - 2.0).abs() < 1e-12);
        }
    }
}
