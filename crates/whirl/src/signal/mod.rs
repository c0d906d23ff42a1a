//! Signal analysis on plain slices (no knowledge of models or solvers): the
//! one-sided amplitude spectrum with window choice, the amplitude and phasor
//! of one spectral line, the full spectrum of a lateral pair ([`full`]),
//! orbit metrics ([`orbit`]), once-per-revolution Poincaré sections with
//! period detection ([`poincare`]), bifurcation-diagram points of a sweep
//! or a run-up ([`bifurcation`]), peaks labelled in orders and
//! combination lines ([`peaks`]), waterfalls of sliding windows
//! ([`waterfall`]) and rub classification ([`rub`]).

pub mod bifurcation;
pub mod full;
pub mod orbit;
pub mod peaks;
pub mod poincare;
pub mod rub;
pub mod waterfall;

pub use bifurcation::{angle_from_speed, run_up_points, sweep_points, BifurcationPoints};
pub use full::{full_spectrum, FullSpectrum};
pub use orbit::{angular_momentum, ellipse, max_radius, orbit_ellipse, Ellipse};
pub use peaks::{find_peaks, label_peaks, order_of, Peak};
pub use rub::{classify_rub, RubClass, RubForm};
pub use waterfall::{waterfall, Slice};

pub use poincare::{
    detect_period, interpolate, period_mismatch, poincare_by_angle, poincare_samples, spread,
    Interpolation, Periodicity,
};

use num_complex::Complex64;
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

impl Window {
    /// The n weights and their coherent gain (mean).
    pub(crate) fn weights(self, n: usize) -> (Vec<f64>, f64) {
        let w: Vec<f64> = match self {
            Window::Rectangular => vec![1.0; n],
            // periodic Hann: w_k = ½(1 − cos(2πk/n)), coherent gain exactly ½
            Window::Hann => (0..n)
                .map(|k| 0.5 * (1.0 - (std::f64::consts::TAU * k as f64 / n as f64).cos()))
                .collect(),
        };
        let gain = w.iter().sum::<f64>() / n.max(1) as f64;
        (w, gain)
    }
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
    let (w, gain) = window.weights(n);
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

/// Amplitude of the spectral line at frequency `f` (Hz) of uniformly sampled
/// `x` (spacing `dt`, s): the rectangular-window DFT at that one frequency,
/// A = (2/N)|Σ x_k e^{−2πi f k dt}| (for f = 0: the mean). It is exact — a
/// sinusoid A·cos(2πft + ψ) gives A — when the record spans a whole number
/// of periods of f and of every other component of x (e.g. a period-n motion
/// over a multiple of n revolutions and f any multiple of f_rot/n); otherwise
/// the other components leak into it by about their amplitude over the
/// number of periods. NaN for fewer than 2 samples.
pub fn line_amplitude(x: &[f64], dt: f64, f: f64) -> f64 {
    if f == 0.0 {
        return line_phasor(x, dt, f).re;
    }
    line_phasor(x, dt, f).norm()
}

/// Complex amplitude A of the line at `f` (Hz), x ≈ Re(A e^{2πi f t}) with
/// t = k·dt from the first sample — the single-bin DFT behind
/// [`line_amplitude`], with its phase (for f = 0: the mean, real). NaN for
/// fewer than 2 samples.
pub fn line_phasor(x: &[f64], dt: f64, f: f64) -> Complex64 {
    let n = x.len();
    if n < 2 {
        return Complex64::new(f64::NAN, f64::NAN);
    }
    if f == 0.0 {
        return Complex64::new(x.iter().sum::<f64>() / n as f64, 0.0);
    }
    // e^{−2πi f k dt} by recurrence, re-anchored every 1024 samples so that
    // round-off does not accumulate
    let step = Complex64::from_polar(1.0, -std::f64::consts::TAU * f * dt);
    let mut ph = Complex64::new(1.0, 0.0);
    let mut acc = Complex64::new(0.0, 0.0);
    for (k, &v) in x.iter().enumerate() {
        acc += v * ph;
        ph *= step;
        if k % 1024 == 1023 {
            ph = Complex64::from_polar(1.0, -std::f64::consts::TAU * f * dt * (k + 1) as f64);
        }
    }
    2.0 * acc / n as f64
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

    #[test]
    fn off_bin_sinusoids_stay_within_the_scalloping_bound() {
        // 1 s at 1 kHz (1 Hz bins), A = 2 at 30 + δ Hz: the largest bin is
        // within one bin of the line and its amplitude lies between A times
        // the window's worst-case scalloping factor (half a bin off:
        // rectangular 2/π = 0.6366, Hann 1/(π·0.5·(1 − 0.25)) = 0.8488) and A
        let dt = 1e-3;
        for (w, worst) in [
            (Window::Rectangular, 2.0 / std::f64::consts::PI),
            (Window::Hann, 1.0 / (std::f64::consts::PI * 0.5 * 0.75)),
        ] {
            for delta in [0.1, 0.25, 0.5] {
                let f = 30.0 + delta;
                let x: Vec<f64> = (0..1000)
                    .map(|k| 2.0 * (TAU * f * k as f64 * dt + 0.7).cos())
                    .collect();
                let s = amplitude_spectrum(&x, dt, w);
                let k = (1..s.amp.len()).fold(1, |a, j| if s.amp[j] > s.amp[a] { j } else { a });
                assert!(
                    (s.freq[k] - f).abs() <= 1.0,
                    "{w:?} δ = {delta}: peak at {}",
                    s.freq[k]
                );
                let a = s.amp[k];
                // 6e-3: the line's own negative-frequency image, 60 bins
                // away, leaks up to A/(π·60) = 5.3e-3·A into the bin
                // (rectangular window; Hann's sidelobes far less)
                assert!(a <= 2.0 * (1.0 + 6e-3), "{w:?} δ = {delta}: {a}");
                assert!(
                    a >= 2.0 * worst * (1.0 - 6e-3),
                    "{w:?} δ = {delta}: {a} < {}",
                    2.0 * worst
                );
            }
        }
    }

    #[test]
    fn line_amplitude_over_whole_periods_is_exact() {
        // f/3 (A = 0.8) and f (A = 1.0) over 12 periods of f/3 (36 of f): the
        // lines f/2, f/4, f/6 also fit whole periods and are empty
        let (f, dt): (f64, f64) = (50.0, 1e-4);
        let n = (36.0 / f / dt).round() as usize;
        let x: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                0.2 + 0.8 * (TAU * f / 3.0 * t + 0.3).cos() + (TAU * f * t).sin()
            })
            .collect();
        assert!((line_amplitude(&x, dt, f / 3.0) - 0.8).abs() < 1e-12);
        assert!((line_amplitude(&x, dt, f) - 1.0).abs() < 1e-12);
        assert!((line_amplitude(&x, dt, 0.0) - 0.2).abs() < 1e-12);
        for m in [2.0, 4.0, 6.0] {
            assert!(line_amplitude(&x, dt, f / m) < 1e-12, "f/{m}");
        }
        assert!(line_amplitude(&x[..1], dt, f).is_nan());
    }
}
