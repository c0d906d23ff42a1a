//! Spectral peaks labelled in orders of the running speed (1×, 1/2×, 3×,
//! 3/2×…) and as combination lines m·1× ± n·f of a second frequency f — by
//! default the strongest line that is not an order (paper 001's f_n1: the
//! rotor–stator system's free vibration excited by the rub).
//!
//! A peak is a local maximum of the amplitude spectrum at least `min_rel`
//! of the largest amplitude above DC; its frequency is refined by the vertex
//! of the parabola through the three bins around it (for a Hann window the
//! error is a small fraction of a bin). A frequency is an order p/q
//! (q ≤ `max_den`) of f_rot when it lies within `tol` Hz of p/q·f_rot —
//! choose `tol` of about one bin (1/T).

use super::Spectrum;

/// A labelled peak.
#[derive(Debug, Clone, PartialEq)]
pub struct Peak {
    /// Refined frequency, Hz.
    pub freq: f64,
    /// Amplitude at the bin of the maximum.
    pub amp: f64,
    /// Label: `1×`, `1/2×`, `3×`, `f`, `1× + f`, `2× − 2f`, … or empty.
    pub label: String,
}

/// Peaks of `s` above `min_rel` × the largest amplitude (DC excluded),
/// strongest first, at most `max_peaks`.
pub fn find_peaks(s: &Spectrum, min_rel: f64, max_peaks: usize) -> Vec<Peak> {
    let a = &s.amp;
    if a.len() < 3 {
        return Vec::new();
    }
    let top = a[1..].iter().cloned().fold(0.0, f64::max);
    let df = s.freq[1] - s.freq[0];
    let mut out: Vec<Peak> = (1..a.len() - 1)
        .filter(|&k| a[k] > a[k - 1] && a[k] >= a[k + 1] && a[k] >= min_rel * top && a[k] > 0.0)
        .map(|k| {
            let (l, c, r) = (a[k - 1], a[k], a[k + 1]);
            let den = l - 2.0 * c + r;
            let shift = if den != 0.0 { 0.5 * (l - r) / den } else { 0.0 };
            Peak {
                freq: s.freq[k] + shift.clamp(-0.5, 0.5) * df,
                amp: c,
                label: String::new(),
            }
        })
        .collect();
    out.sort_by(|p, q| q.amp.total_cmp(&p.amp));
    out.truncate(max_peaks);
    out
}

/// The order p/q (q ≤ max_den, smallest q first) of `f` in units of
/// `f_rot` within `tol` Hz, as (p, q).
pub fn order_of(f: f64, f_rot: f64, max_den: u32, tol: f64) -> Option<(u32, u32)> {
    if f_rot <= 0.0 || f <= 0.0 {
        return None;
    }
    for q in 1..=max_den {
        let p = (f * q as f64 / f_rot).round();
        if p >= 1.0 && (f - p * f_rot / q as f64).abs() <= tol {
            let g = gcd(p as u32, q);
            return Some((p as u32 / g, q / g));
        }
    }
    None
}

fn gcd(a: u32, b: u32) -> u32 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

fn order_label((p, q): (u32, u32)) -> String {
    if q == 1 {
        format!("{p}×")
    } else {
        format!("{p}/{q}×")
    }
}

/// Label `peaks` in place: orders p/q of `f_rot` (q ≤ `max_den`) first; the
/// strongest remaining peak (or `f_other` when given) becomes `f`, and the
/// rest are tried as m·1× ± n·f with |m| ≤ 3, 1 ≤ n ≤ 3. Returns the
/// frequency used as f (None when every peak is an order).
pub fn label_peaks(
    peaks: &mut [Peak],
    f_rot: f64,
    max_den: u32,
    tol: f64,
    f_other: Option<f64>,
) -> Option<f64> {
    for p in peaks.iter_mut() {
        p.label = order_of(p.freq, f_rot, max_den, tol)
            .map(order_label)
            .unwrap_or_default();
    }
    // strongest first (find_peaks order)
    let f = f_other.or_else(|| peaks.iter().find(|p| p.label.is_empty()).map(|p| p.freq))?;
    for p in peaks.iter_mut().filter(|p| p.label.is_empty()) {
        if (p.freq - f).abs() <= tol {
            p.label = "f".into();
            continue;
        }
        'search: for n in 1..=3i32 {
            for m in -3..=3i32 {
                for sign in [1.0, -1.0] {
                    let g = m as f64 * f_rot + sign * n as f64 * f;
                    if g > 0.0 && (p.freq - g).abs() <= tol {
                        let nf = if n == 1 {
                            "f".to_string()
                        } else {
                            format!("{n}f")
                        };
                        p.label = match (m, sign > 0.0) {
                            (0, _) => nf,
                            (m, true) => format!("{m}× + {nf}"),
                            (m, false) => format!("{m}× − {nf}"),
                        };
                        break 'search;
                    }
                }
            }
        }
    }
    Some(f)
}

#[cfg(test)]
mod tests {
    use super::super::{amplitude_spectrum, Window};
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn orders_subharmonics_and_combination_lines() {
        // paper 001 case 2's spectrum in miniature: 1× = 105 Hz, 1/2×, 3×,
        // a free vibration at 59 Hz and the combinations 1× ± 59 Hz
        let (f1, fn1) = (105.0, 59.0);
        let lines = [
            (f1, 1.0),
            (0.5 * f1, 0.3),
            (3.0 * f1, 0.2),
            (fn1, 0.5),
            (f1 + fn1, 0.1),
            (f1 - fn1, 0.08),
        ];
        let dt = 1e-4;
        let n = 40_000; // 4 s: bins of 0.25 Hz
        let x: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                lines
                    .iter()
                    .map(|(f, a)| a * (TAU * f * t + 0.3).cos())
                    .sum()
            })
            .collect();
        let s = amplitude_spectrum(&x, dt, Window::Hann);
        let mut peaks = find_peaks(&s, 0.05, 10);
        assert_eq!(peaks.len(), lines.len(), "{peaks:?}");
        let f = label_peaks(&mut peaks, f1, 8, 0.25, None).unwrap();
        assert!((f - fn1).abs() < 0.05, "f = {f}");
        let want = [
            (f1, "1×"),
            (0.5 * f1, "1/2×"),
            (3.0 * f1, "3×"),
            (fn1, "f"),
            (f1 + fn1, "1× + f"),
            (f1 - fn1, "1× − f"),
        ];
        for (freq, label) in want {
            let p = peaks
                .iter()
                .find(|p| (p.freq - freq).abs() < 0.05)
                .unwrap_or_else(|| panic!("no peak at {freq}: {peaks:?}"));
            assert_eq!(p.label, label, "{freq} Hz");
            // on-bin lines (multiples of 0.25 Hz) keep their amplitude
            let a = lines.iter().find(|l| (l.0 - freq).abs() < 1e-9).unwrap().1;
            assert!((p.amp - a).abs() < 1e-3 * a, "{freq}: {} vs {a}", p.amp);
        }
    }
}
