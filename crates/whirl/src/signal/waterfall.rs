//! Waterfall (cascade) of a run-up or coast-down: amplitude spectra of
//! sliding windows of one record. Each slice is tagged with the time of its
//! window's centre, at which the caller reads the speed (or any other
//! parameter). For a sweep of steady runs the slices are simply the
//! spectra of the individual runs; [`super::amplitude_spectrum`] gives them.

use super::{amplitude_spectrum, Spectrum, Window};

/// One slice: the time of its window's centre (s) and its spectrum.
#[derive(Debug, Clone, PartialEq)]
pub struct Slice {
    /// Window centre, s from the first sample.
    pub t: f64,
    /// Spectrum of the window.
    pub spectrum: Spectrum,
}

/// Spectra of windows of `len` samples every `hop` samples over `x`
/// (spacing dt). Empty when the record is shorter than one window or a
/// length is zero.
pub fn waterfall(x: &[f64], dt: f64, len: usize, hop: usize, window: Window) -> Vec<Slice> {
    if len < 2 || hop == 0 || x.len() < len {
        return Vec::new();
    }
    (0..=(x.len() - len) / hop)
        .map(|i| {
            let a = i * hop;
            Slice {
                t: (a as f64 + 0.5 * (len - 1) as f64) * dt,
                spectrum: amplitude_spectrum(&x[a..a + len], dt, window),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn a_run_up_line_tracks_the_speed() {
        // x = cos φ with φ = 2π(f0 t + ½ r t²): the 1× line at f0 + r·t
        let (f0, r, dt) = (20.0, 10.0, 1e-3);
        let n = 10_000; // 10 s: 20 → 120 Hz
        let x: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                (TAU * (f0 * t + 0.5 * r * t * t)).cos()
            })
            .collect();
        let slices = waterfall(&x, dt, 1000, 500, Window::Hann);
        assert_eq!(slices.len(), 19);
        for s in &slices {
            let (k, _) = s
                .spectrum
                .amp
                .iter()
                .enumerate()
                .fold((0, 0.0), |b, (k, a)| if *a > b.1 { (k, *a) } else { b });
            // 1 s windows: bins of 1 Hz; the mean frequency over the window
            // is f0 + r·t_centre (the sweep spans 10 Hz, the peak sits at
            // its middle within a bin)
            let f = f0 + r * s.t;
            assert!(
                (s.spectrum.freq[k] - f).abs() <= 1.0,
                "t {}: {} vs {f}",
                s.t,
                s.spectrum.freq[k]
            );
        }
    }
}
