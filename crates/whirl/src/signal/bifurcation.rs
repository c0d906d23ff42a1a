//! Points of bifurcation diagrams: the Poincaré samples of one coordinate
//! plotted against a parameter. A period-n motion shows as n points above
//! its parameter value, a quasi-periodic or chaotic one as a vertical band.
//!
//! Two sources: a sweep of steady runs (one parameter value per run, its
//! section given by [`super::poincare_samples`] or
//! [`super::poincare_by_angle`]), and a single run whose speed varies (a
//! slow run-up), where every once-per-revolution sample is paired with the
//! instantaneous speed at its own time ([`run_up_points`]).

use super::poincare::{interpolate, poincare_by_angle, Interpolation};

/// A bifurcation diagram's point cloud: `param[i]` against `value[i]`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BifurcationPoints {
    /// Parameter of each point (units of the swept parameter; rad/s for a
    /// run-up).
    pub param: Vec<f64>,
    /// Poincaré sample of the coordinate (its units).
    pub value: Vec<f64>,
}

impl BifurcationPoints {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.param.len()
    }

    /// True when there are no points.
    pub fn is_empty(&self) -> bool {
        self.param.is_empty()
    }
}

/// Point cloud of a sweep: for case i, its parameter `params[i]` paired
/// with each of its Poincaré samples `samples[i]`. `last` keeps only the
/// last that many samples of each case (the settled part; `None` keeps
/// all). Non-finite parameters or samples are left out; cases beyond the
/// shorter of the two slices are ignored.
pub fn sweep_points<S: AsRef<[f64]>>(
    params: &[f64],
    samples: &[S],
    last: Option<usize>,
) -> BifurcationPoints {
    let mut out = BifurcationPoints::default();
    for (&p, s) in params.iter().zip(samples) {
        if !p.is_finite() {
            continue;
        }
        let s = s.as_ref();
        let from = last.map_or(0, |n| s.len().saturating_sub(n));
        for &v in s[from..].iter().filter(|v| v.is_finite()) {
            out.param.push(p);
            out.value.push(v);
        }
    }
    out
}

/// Once-per-revolution samples of a run at varying speed, each paired with
/// the speed at its own time: the revolution times t_j where the spin angle
/// `phi` (rad, non-decreasing) passes `phase` + 2πj are located by
/// [`poincare_by_angle`], `x` is read there by `interp`, and `speed`
/// (rad/s; any parameter recorded with `x`) is read at the same t_j by the
/// same interpolation. All three are sampled at t0 + k·`dt` (s). Returns
/// the revolution times (s) and the points (param = speed). Mismatched
/// lengths or fewer than 2 samples give empty results.
pub fn run_up_points(
    x: &[f64],
    phi: &[f64],
    speed: &[f64],
    t0: f64,
    dt: f64,
    phase: f64,
    interp: Interpolation,
) -> (Vec<f64>, BifurcationPoints) {
    if speed.len() != x.len() {
        return (Vec::new(), BifurcationPoints::default());
    }
    let (ts, value) = poincare_by_angle(x, phi, t0, dt, phase, interp);
    let param = ts
        .iter()
        .map(|&t| interpolate(speed, t0, dt, t, interp))
        .collect();
    (ts, BifurcationPoints { param, value })
}

/// The spin angle (rad) from a uniformly sampled speed record (rad/s,
/// spacing `dt`, s) by the trapezoidal rule from `phi0` at the first
/// sample: exact when the speed is piecewise linear between samples (a
/// constant speed or a linear ramp), O(dt²·Ω̈) otherwise.
pub fn angle_from_speed(speed: &[f64], dt: f64, phi0: f64) -> Vec<f64> {
    let mut phi = Vec::with_capacity(speed.len());
    let mut acc = phi0;
    for (k, &w) in speed.iter().enumerate() {
        if k > 0 {
            acc += 0.5 * dt * (speed[k - 1] + w);
        }
        phi.push(acc);
    }
    phi
}

#[cfg(test)]
mod tests {
    use super::super::poincare_samples;
    use super::*;
    use std::f64::consts::TAU;

    /// Distinct values of a slice, merging values within `tol` of each other.
    fn distinct(values: &[f64], tol: f64) -> Vec<f64> {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        v.dedup_by(|a, b| (*a - *b).abs() <= tol);
        v
    }

    #[test]
    fn a_period_2_sweep_gives_two_values_per_parameter() {
        // case p: x = a(p)·cos(πf t + 0.4) + 0.5·sin(2πf t), a(p) = p: at the
        // revolution times t_j = j/f the synchronous term vanishes and the
        // half-order one reads ±p·cos(0.4) alternately; p = 0 is period 1
        // (a single value, 0)
        let (f, dt) = (40.0, 1.3e-4);
        let params = [0.0, 0.5, 1.0, 2.0];
        let samples: Vec<Vec<f64>> = params
            .iter()
            .map(|&a| {
                let x: Vec<f64> = (0..8000)
                    .map(|k| {
                        let t = k as f64 * dt;
                        a * (TAU * f / 2.0 * t + 0.4).cos() + 0.5 * (TAU * f * t).sin()
                    })
                    .collect();
                poincare_samples(&x, 0.0, dt, 1.0 / f, 0.0, Interpolation::Cubic)
            })
            .collect();
        let pts = sweep_points(&params, &samples, Some(20));
        assert_eq!(pts.len(), 4 * 20);
        for &p in &params {
            let vals: Vec<f64> = pts
                .param
                .iter()
                .zip(&pts.value)
                .filter(|(q, _)| **q == p)
                .map(|(_, v)| *v)
                .collect();
            assert_eq!(vals.len(), 20);
            let d = distinct(&vals, 1e-6);
            // cubic interpolation error (9/16)h⁴ Σ A ω⁴ / 24 < 1e-7 here
            if p == 0.0 {
                assert_eq!(d.len(), 1, "{d:?}");
                assert!(d[0].abs() < 1e-7, "{d:?}");
            } else {
                assert_eq!(d.len(), 2, "p = {p}: {d:?}");
                let e = p * 0.4f64.cos();
                assert!((d[0] + e).abs() < 1e-7 && (d[1] - e).abs() < 1e-7, "{d:?}");
            }
        }
        // every sample without `last`; non-finite entries dropped
        let all = sweep_points(&params, &samples, None);
        assert_eq!(all.len(), samples.iter().map(Vec::len).sum::<usize>());
        let odd = sweep_points(
            &[1.0, f64::NAN, 2.0],
            &[vec![1.0, f64::NAN], vec![3.0], vec![]],
            None,
        );
        assert_eq!(odd.param, vec![1.0]);
        assert_eq!(odd.value, vec![1.0]);
        assert!(sweep_points::<Vec<f64>>(&[1.0], &[], None).is_empty());
    }

    #[test]
    fn run_up_samples_carry_the_speed_at_their_own_angle() {
        // Ω = ω0 + αt, φ = ω0 t + ½αt² (from the speed by the trapezoid
        // rule: exact for a linear ramp); x = cos(φ/2) + 0.2 is a
        // half-order (period-2) component: at φ = 2πj it reads
        // 0.2 + (−1)^j, and the speed there is √(ω0² + 4παj)
        let (w0, alpha, dt) = (60.0, 300.0, 1e-4);
        let n = 20_000;
        let speed: Vec<f64> = (0..n).map(|k| w0 + alpha * k as f64 * dt).collect();
        let phi = angle_from_speed(&speed, dt, 0.0);
        let t_end = (n - 1) as f64 * dt;
        let exact_phi_end = w0 * t_end + 0.5 * alpha * t_end * t_end;
        assert!((phi[n - 1] - exact_phi_end).abs() < 1e-9 * exact_phi_end);
        let x: Vec<f64> = phi.iter().map(|p| (0.5 * p).cos() + 0.2).collect();
        let (ts, pts) = run_up_points(&x, &phi, &speed, 0.0, dt, 0.0, Interpolation::Cubic);
        let revs = (exact_phi_end / TAU).floor() as usize + 1;
        assert_eq!(pts.len(), revs);
        assert_eq!(ts.len(), revs);
        for j in 0..revs {
            let w = (w0 * w0 + 2.0 * alpha * TAU * j as f64).sqrt();
            // the revolution time is off by ≤ α dt²/(8Ω) ≈ 6e-9 s: the speed
            // by α·that, x by ½Ω·that
            assert!(
                (pts.param[j] - w).abs() < 1e-5,
                "rev {j}: {} vs {w}",
                pts.param[j]
            );
            let v = 0.2 + if j % 2 == 0 { 1.0 } else { -1.0 };
            assert!((pts.value[j] - v).abs() < 1e-6, "rev {j}: {}", pts.value[j]);
        }
        // two distinct values, as in a period-2 branch
        assert_eq!(distinct(&pts.value, 1e-5).len(), 2);
        // mismatched lengths: nothing
        let (t, p) = run_up_points(&x, &phi, &speed[1..], 0.0, dt, 0.0, Interpolation::Cubic);
        assert!(t.is_empty() && p.is_empty());
    }

    #[test]
    fn angle_from_a_constant_speed_is_linear() {
        let phi = angle_from_speed(&[2.0; 5], 0.5, 1.0);
        assert_eq!(phi, vec![1.0, 2.0, 3.0, 4.0, 5.0]);
        assert!(angle_from_speed(&[], 0.5, 0.0).is_empty());
    }
}
