//! Once-per-revolution (stroboscopic) Poincaré sections of a uniformly
//! sampled signal at constant speed, and detection of the period of the
//! section: a period-n motion (Pn) repeats every n revolutions, so its
//! section takes n distinct values that repeat.

/// How a uniformly sampled signal is read between its samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Straight line between the two neighbouring samples: error at most
    /// h²·max|x''|/8 (h the sample spacing).
    Linear,
    /// Cubic Lagrange polynomial through the four nearest samples (two on
    /// each side; shifted inwards at the ends of the record): error at most
    /// (9/16)·h⁴·max|x''''|/24 between the two middle samples, h⁴·max|x''''|/24
    /// on the first and last segment of the record.
    #[default]
    Cubic,
}

/// `x` (samples at t0 + k·dt) read at time `t` by `interp`. `t` outside the
/// record is clamped to its ends; an empty record gives NaN.
pub fn interpolate(x: &[f64], t0: f64, dt: f64, t: f64, interp: Interpolation) -> f64 {
    let n = x.len();
    match n {
        0 => return f64::NAN,
        1 => return x[0],
        _ => {}
    }
    let s = ((t - t0) / dt).clamp(0.0, (n - 1) as f64);
    // segment [i, i + 1] holding s (the last sample belongs to the last segment)
    let i = (s.floor() as usize).min(n - 2);
    if interp == Interpolation::Linear || n < 4 {
        let f = s - i as f64;
        return x[i] + f * (x[i + 1] - x[i]);
    }
    // stencil base..base+3, position f measured from node base + 1
    let base = i.saturating_sub(1).min(n - 4);
    let f = s - (base + 1) as f64;
    let l_m1 = -f * (f - 1.0) * (f - 2.0) / 6.0;
    let l_0 = (f + 1.0) * (f - 1.0) * (f - 2.0) / 2.0;
    let l_1 = -(f + 1.0) * f * (f - 2.0) / 2.0;
    let l_2 = (f + 1.0) * f * (f - 1.0) / 6.0;
    l_m1 * x[base] + l_0 * x[base + 1] + l_1 * x[base + 2] + l_2 * x[base + 3]
}

/// Poincaré (once-per-revolution) samples of `x`, sampled uniformly at
/// t0 + k·dt (s): `x` interpolated by `interp` at every revolution time
/// t_j = `start` + j·`period` (j any integer, s) inside the record
/// [t0, t0 + (len − 1)·dt], in time order. At constant speed Ω the period is
/// 2π/Ω and `start` fixes the phase of the section (e.g. a time where the
/// spin angle is a multiple of 2π). Empty when the record is empty or the
/// period is not positive.
pub fn poincare_samples(
    x: &[f64],
    t0: f64,
    dt: f64,
    period: f64,
    start: f64,
    interp: Interpolation,
) -> Vec<f64> {
    if x.is_empty() || period.is_nan() || period <= 0.0 || dt.is_nan() || dt <= 0.0 {
        return Vec::new();
    }
    let t_last = t0 + (x.len() - 1) as f64 * dt;
    // admit revolution times within round-off of the record's ends
    let slack = 1e-9 * dt;
    let j0 = ((t0 - slack - start) / period).ceil() as i64;
    let mut out = Vec::new();
    let mut j = j0;
    loop {
        let t = start + j as f64 * period;
        if t > t_last + slack {
            break;
        }
        out.push(interpolate(x, t0, dt, t, interp));
        j += 1;
    }
    out
}

/// Poincaré samples of `x` at varying speed: the times where the spin angle
/// `phi` (sampled with `x` at t0 + k·dt, non-decreasing) passes
/// `phase` + 2πj, each located by inverse interpolation of `phi` between its
/// two neighbouring samples (exact at constant speed; O(Ω̇·dt²) in angle
/// during a run-up), then `x` read there by `interp`. Returns (times,
/// values) in time order; empty for mismatched lengths or < 2 samples.
pub fn poincare_by_angle(
    x: &[f64],
    phi: &[f64],
    t0: f64,
    dt: f64,
    phase: f64,
    interp: Interpolation,
) -> (Vec<f64>, Vec<f64>) {
    let (mut ts, mut xs) = (Vec::new(), Vec::new());
    if x.len() != phi.len() || x.len() < 2 || dt.is_nan() || dt <= 0.0 {
        return (ts, xs);
    }
    let tau = std::f64::consts::TAU;
    // next crossing index j: the smallest with phase + 2πj ≥ φ(0)
    let mut j = ((phi[0] - phase) / tau).ceil();
    for k in 0..phi.len() - 1 {
        loop {
            let target = phase + j * tau;
            if target > phi[k + 1] {
                break;
            }
            let span = phi[k + 1] - phi[k];
            let f = if span > 0.0 {
                ((target - phi[k]) / span).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t = t0 + (k as f64 + f) * dt;
            ts.push(t);
            xs.push(interpolate(x, t0, dt, t, interp));
            j += 1.0;
        }
    }
    (ts, xs)
}

/// Outcome of [`detect_period`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Periodicity {
    /// The samples repeat every n samples (n revolutions for a Poincaré
    /// section: period-n motion), n the smallest such.
    Period(usize),
    /// No period up to the limit within the tolerance: quasi-periodic or
    /// chaotic motion, a longer period, a transient that has not settled, or
    /// too few samples to tell. These are not distinguished here.
    Unresolved,
}

impl Periodicity {
    /// The period n, if any.
    pub fn period(self) -> Option<usize> {
        match self {
            Periodicity::Period(n) => Some(n),
            Periodicity::Unresolved => None,
        }
    }
}

/// max − min of `x` (0 for an empty slice).
pub fn spread(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    hi - lo
}

/// Largest |x_{k+n} − x_k| over the slice (NaN when it has n samples or
/// fewer, so that no pair exists).
pub fn period_mismatch(x: &[f64], n: usize) -> f64 {
    if n == 0 || x.len() <= n {
        return f64::NAN;
    }
    x.iter()
        .zip(&x[n..])
        .map(|(a, b)| (b - a).abs())
        .fold(0.0, f64::max)
}

/// Period of a sequence (typically Poincaré samples): the smallest n in
/// 1..=`n_max` such that |x_{k+n} − x_k| ≤ `tol`·max(spread, `scale`) for
/// every pair in the slice, spread = max − min of the samples.
///
/// `tol` is relative (e.g. 1e-2: the samples repeat to 1 % of their spread).
/// `scale` (units of x, ≥ 0) is a floor under the spread: a period-1 motion
/// has a spread of round-off only, and comparing its differences with that
/// spread would reject it; pass a measure of the signal's own size (e.g. the
/// peak-to-peak of the sampled signal) or 0 for a purely relative test. A
/// period n is tested only when there are at least 2n samples (every one of
/// the n phases is compared at least once); otherwise it counts as not found.
/// A non-finite sample makes the result [`Periodicity::Unresolved`].
pub fn detect_period(x: &[f64], n_max: usize, tol: f64, scale: f64) -> Periodicity {
    if x.iter().any(|v| !v.is_finite()) {
        return Periodicity::Unresolved;
    }
    let bound = tol * spread(x).max(scale);
    (1..=n_max)
        .filter(|&n| x.len() >= 2 * n)
        .find(|&n| period_mismatch(x, n) <= bound)
        .map_or(Periodicity::Unresolved, Periodicity::Period)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// Uniform samples of g on [0, t_end] at spacing dt.
    fn sample(g: impl Fn(f64) -> f64, dt: f64, t_end: f64) -> Vec<f64> {
        let n = (t_end / dt).round() as usize + 1;
        (0..n).map(|k| g(k as f64 * dt)).collect()
    }

    #[test]
    fn interpolation_errors_within_their_closed_form_bounds() {
        // x = A sin(ωt + ψ): max|x''| = Aω², max|x''''| = Aω⁴
        let (a, w, psi, dt) = (1.3, TAU * 7.0, 0.4, 1e-3);
        let x = sample(|t| a * (w * t + psi).sin(), dt, 1.0);
        let lin_bound = dt * dt * a * w * w / 8.0;
        let cub_bound = 9.0 / 16.0 * dt.powi(4) * a * w.powi(4) / 24.0;
        let cub_end_bound = dt.powi(4) * a * w.powi(4) / 24.0;
        let (mut lin_err, mut cub_err) = (0.0f64, 0.0f64);
        // off-grid times, including the first and last segments (0.9995 s)
        for j in 0..=1000 {
            let t = 0.9995e-3 * j as f64 + 3.7e-4;
            let exact = a * (w * t + psi).sin();
            let lin = (interpolate(&x, 0.0, dt, t, Interpolation::Linear) - exact).abs();
            let cub = (interpolate(&x, 0.0, dt, t, Interpolation::Cubic) - exact).abs();
            assert!(lin <= lin_bound, "t = {t}: {lin} > {lin_bound}");
            let end = t < dt || t > 1.0 - dt;
            let bound = if end { cub_end_bound } else { cub_bound };
            assert!(cub <= bound, "t = {t}: {cub} > {bound}");
            lin_err = lin_err.max(lin);
            cub_err = cub_err.max(cub);
        }
        // and the bounds are not vacuous: cubic is far better than linear here
        assert!(cub_err < 1e-3 * lin_err, "{cub_err} vs {lin_err}");
        // on a sample, both return it
        assert_eq!(interpolate(&x, 0.0, dt, 0.25, Interpolation::Cubic), x[250]);
        assert_eq!(
            interpolate(&x, 0.0, dt, 0.25, Interpolation::Linear),
            x[250]
        );
    }

    #[test]
    fn poincare_of_a_synchronous_sinusoid_is_its_phase() {
        // x = cos(2πf t + ψ) sampled at once per period T = 1/f from `start`:
        // every sample equals cos(2πf·start + ψ); the period is not a multiple of dt
        let (f, psi, dt) = (28.04, 0.7, 2e-5);
        let x = sample(|t| (TAU * f * t + psi).cos(), dt, 0.5);
        let start = 0.0123;
        let p = poincare_samples(&x, 0.0, dt, 1.0 / f, start, Interpolation::Cubic);
        let exact = (TAU * f * start + psi).cos();
        // revolution times from 0.0123 − T (negative: outside) … up to 0.5 s
        assert_eq!(p.len(), ((0.5 - start) * f).floor() as usize + 1);
        let bound = 9.0 / 16.0 * dt.powi(4) * (TAU * f).powi(4) / 24.0;
        for v in &p {
            assert!((v - exact).abs() <= bound, "{v} vs {exact}");
        }
        assert_eq!(detect_period(&p, 8, 1e-6, 1.0), Periodicity::Period(1));
    }

    #[test]
    fn subharmonic_at_a_third_gives_period_3() {
        // sinusoids at f/3 and f, sampled once per 1/f: three distinct values
        // (1/f = 181.8 samples: the section interpolates)
        let (f, dt) = (50.0, 1.1e-4);
        let x = sample(
            |t| 0.8 * (TAU * f / 3.0 * t + 0.3).cos() + 1.0 * (TAU * f * t).sin(),
            dt,
            2.0,
        );
        let p = poincare_samples(&x, 0.0, dt, 1.0 / f, 0.0, Interpolation::Cubic);
        assert_eq!(p.len(), 101);
        // the three phases of the f/3 component: 0.8 cos(0.3 + 2πj/3), j = 0, 1, 2
        for (j, v) in p.iter().enumerate() {
            // cubic interpolation error bound (9/16)h⁴ Σ A_i ω_i⁴ / 24 < 4e-8
            let exact = 0.8 * (0.3 + TAU * (j % 3) as f64 / 3.0).cos();
            assert!((v - exact).abs() < 4e-8, "{j}: {v} vs {exact}");
        }
        assert_eq!(detect_period(&p, 8, 1e-6, 0.0), Periodicity::Period(3));
        assert!(period_mismatch(&p, 1) > 1.0);
        assert!(period_mismatch(&p, 3) < 1e-7);
    }

    #[test]
    fn incommensurate_pair_has_no_period_up_to_8() {
        // f and f/√5 (irrational ratio): the section fills an interval
        let (f, dt) = (50.0, 1e-4);
        let x = sample(
            |t| (TAU * f * t).cos() + 0.5 * (TAU * f / 5f64.sqrt() * t).cos(),
            dt,
            4.0,
        );
        let p = poincare_samples(&x, 0.0, dt, 1.0 / f, 0.0, Interpolation::Cubic);
        assert_eq!(detect_period(&p, 8, 1e-2, 0.0), Periodicity::Unresolved);
        // …even with a generous tolerance of 10 % of the spread
        assert_eq!(detect_period(&p, 8, 1e-1, 0.0), Periodicity::Unresolved);
    }

    #[test]
    fn too_few_samples_and_bad_input() {
        // [a, b, a]: period 2 needs 4 samples
        assert_eq!(
            detect_period(&[1.0, 2.0, 1.0], 8, 1e-9, 0.0),
            Periodicity::Unresolved
        );
        assert_eq!(
            detect_period(&[1.0, 2.0, 1.0, 2.0], 8, 1e-9, 0.0),
            Periodicity::Period(2)
        );
        assert_eq!(
            detect_period(&[1.0, f64::NAN, 1.0, 2.0], 8, 1e-9, 0.0),
            Periodicity::Unresolved
        );
        // a constant sequence is period 1 even with a zero scale
        assert_eq!(
            detect_period(&[0.5; 6], 8, 0.0, 0.0),
            Periodicity::Period(1)
        );
        assert!(poincare_samples(&[], 0.0, 1e-3, 0.1, 0.0, Interpolation::Cubic).is_empty());
        assert!(
            poincare_samples(&[1.0, 2.0], 0.0, 1e-3, 0.0, 0.0, Interpolation::Cubic).is_empty()
        );
        assert!(interpolate(&[], 0.0, 1.0, 0.0, Interpolation::Linear).is_nan());
        // period 1 with round-off scatter: rejected relative to its own spread, accepted with a scale
        let p = [1.0, 1.0 + 1e-13, 1.0 - 1e-13, 1.0];
        assert_eq!(detect_period(&p, 1, 1e-2, 0.0), Periodicity::Unresolved);
        assert_eq!(detect_period(&p, 1, 1e-2, 1.0), Periodicity::Period(1));
    }

    #[test]
    fn sections_by_spin_angle_during_a_run_up() {
        // φ = ω0 t + ½αt², x = cos φ + 0.3 (a synchronous unit component on
        // an offset): at every φ = 2πj the section reads 1.3 whatever the
        // speed; the section times satisfy φ(t_j) = 2πj
        let (w0, alpha, dt) = (50.0, 400.0, 1e-4);
        let n = 20_000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let phi: Vec<f64> = t.iter().map(|t| w0 * t + 0.5 * alpha * t * t).collect();
        let x: Vec<f64> = phi.iter().map(|p| p.cos() + 0.3).collect();
        let (ts, xs) = poincare_by_angle(&x, &phi, 0.0, dt, 0.0, Interpolation::Cubic);
        let revs = (phi[n - 1] / std::f64::consts::TAU).floor() as usize + 1;
        assert_eq!(xs.len(), revs);
        for (j, (t, v)) in ts.iter().zip(&xs).enumerate() {
            let exact =
                (-w0 + (w0 * w0 + 2.0 * alpha * std::f64::consts::TAU * j as f64).sqrt()) / alpha;
            // linear inverse of a quadratic φ: |Δt| ≤ α dt²/(8 Ω) ≈ 1e-8 s
            assert!((t - exact).abs() < 2e-8, "rev {j}: {t} vs {exact}");
            // x at a slightly wrong time: |Δx| ≤ Ω |Δt| + cubic error ≈ 1e-6
            assert!((v - 1.3).abs() < 5e-6, "rev {j}: {v}");
        }
    }
}
