//! Imposed spin-speed profiles Ω(t) and their exactly integrated spin angle
//! φ(t) = ∫Ω dt: constant speed, linear ramp (run-up / run-down) between two
//! speeds, and a tabulated Ω(t) (piecewise linear, so φ is piecewise
//! quadratic and integrated in closed form, not by quadrature).
//!
//! A drive whose speed is a state (non-ideal motor) is not a profile; it
//! will be a force element acting on the spin DOF.

/// An imposed speed profile. Speeds in rad/s, times in s.
#[derive(Debug, Clone, PartialEq)]
pub enum SpeedProfile {
    /// Ω(t) = w.
    Constant(f64),
    /// Ω = w0 for t ≤ t0, linear to w1 at t1, then w1.
    Ramp {
        /// Start of the ramp, s.
        t0: f64,
        /// End of the ramp, s.
        t1: f64,
        /// Speed before the ramp, rad/s.
        w0: f64,
        /// Speed after the ramp, rad/s.
        w1: f64,
    },
    /// Piecewise-linear Ω(t) through (t_k, w_k), held constant outside.
    Table {
        /// Times, s, strictly increasing.
        t: Vec<f64>,
        /// Speeds, rad/s.
        w: Vec<f64>,
    },
}

impl SpeedProfile {
    /// Ω(t), rad/s.
    pub fn omega(&self, time: f64) -> f64 {
        match self {
            SpeedProfile::Constant(w) => *w,
            SpeedProfile::Ramp { t0, t1, w0, w1 } => {
                if time <= *t0 {
                    *w0
                } else if time >= *t1 {
                    *w1
                } else {
                    w0 + (w1 - w0) * (time - t0) / (t1 - t0)
                }
            }
            SpeedProfile::Table { t, w } => {
                let n = t.len();
                if time <= t[0] {
                    return w[0];
                }
                if time >= t[n - 1] {
                    return w[n - 1];
                }
                let k = t.partition_point(|&x| x <= time) - 1;
                w[k] + (w[k + 1] - w[k]) * (time - t[k]) / (t[k + 1] - t[k])
            }
        }
    }

    /// dΩ/dt, rad/s² (right derivative at the kinks).
    pub fn omega_dot(&self, time: f64) -> f64 {
        match self {
            SpeedProfile::Constant(_) => 0.0,
            SpeedProfile::Ramp { t0, t1, w0, w1 } => {
                if time >= *t0 && time < *t1 {
                    (w1 - w0) / (t1 - t0)
                } else {
                    0.0
                }
            }
            SpeedProfile::Table { t, w } => {
                let n = t.len();
                if time < t[0] || time >= t[n - 1] {
                    return 0.0;
                }
                let k = t.partition_point(|&x| x <= time) - 1;
                (w[k + 1] - w[k]) / (t[k + 1] - t[k])
            }
        }
    }

    /// Spin angle φ(t) = ∫₀ᵗ Ω dτ, rad (φ(0) = 0), exact for every profile.
    /// Allocation-free (it is called inside time-step loops).
    pub fn angle(&self, time: f64) -> f64 {
        match self {
            SpeedProfile::Constant(w) => w * time,
            SpeedProfile::Ramp { t0, t1, w0, w1 } => {
                if t1 <= t0 {
                    // a jump at t0
                    let f = |x: f64| {
                        if x <= *t0 {
                            x * w0
                        } else {
                            t0 * w0 + (x - t0) * w1
                        }
                    };
                    f(time) - f(0.0)
                } else {
                    let (ts, ws) = ([*t0, *t1], [*w0, *w1]);
                    piecewise_integral(&ts, &ws, time) - piecewise_integral(&ts, &ws, 0.0)
                }
            }
            SpeedProfile::Table { t, w } => {
                piecewise_integral(t, w, time) - piecewise_integral(t, w, 0.0)
            }
        }
    }

    /// Speeds the profile holds constant over an interval, for integrators
    /// that factor once per speed: true when Ω is the same at both times and
    /// constant in between.
    pub fn is_constant_between(&self, a: f64, b: f64) -> bool {
        match self {
            SpeedProfile::Constant(_) => true,
            SpeedProfile::Ramp { t0, t1, .. } => b <= *t0 || a >= *t1,
            SpeedProfile::Table { t, w } => {
                let n = t.len();
                if b <= t[0] || a >= t[n - 1] {
                    return true;
                }
                let lo = t.partition_point(|&x| x <= a).saturating_sub(1);
                let hi = t.partition_point(|&x| x < b).min(n - 1);
                w[lo..=hi].iter().all(|&x| x == w[lo])
            }
        }
    }
}

impl From<f64> for SpeedProfile {
    fn from(w: f64) -> Self {
        SpeedProfile::Constant(w)
    }
}

/// F(x) = ∫ from t[0] to x of the function that is w[0] before t[0], linear
/// between knots and w[last] after the last knot (x may be below t[0]).
fn piecewise_integral(t: &[f64], w: &[f64], x: f64) -> f64 {
    if x <= t[0] {
        return (x - t[0]) * w[0];
    }
    let mut acc = 0.0;
    for k in 0..t.len() - 1 {
        let (a, b, wa, wb) = (t[k], t[k + 1], w[k], w[k + 1]);
        let s = (wb - wa) / (b - a);
        let xe = x.min(b);
        acc += (xe - a) * wa + 0.5 * s * (xe - a) * (xe - a);
        if x <= b {
            return acc;
        }
    }
    let n = t.len() - 1;
    acc + (x - t[n]) * w[n]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_angle_is_exact_and_consistent() {
        let p = SpeedProfile::Ramp {
            t0: 0.5,
            t1: 2.5,
            w0: 10.0,
            w1: 110.0,
        };
        // closed form: 10·t for t ≤ 0.5; then + 10(t−0.5) + 25(t−0.5)²; then + 110(t−2.5)
        let exact = |t: f64| -> f64 {
            if t <= 0.5 {
                10.0 * t
            } else if t <= 2.5 {
                5.0 + 10.0 * (t - 0.5) + 25.0 * (t - 0.5).powi(2)
            } else {
                5.0 + 20.0 + 100.0 + 110.0 * (t - 2.5)
            }
        };
        for &t in &[0.0, 0.3, 0.5, 1.0, 2.0, 2.5, 3.7] {
            assert!(
                (p.angle(t) - exact(t)).abs() < 1e-12,
                "t={t}: {} vs {}",
                p.angle(t),
                exact(t)
            );
        }
        assert_eq!(p.omega(1.5), 60.0);
        assert_eq!(p.omega_dot(1.5), 50.0);
        assert_eq!(p.omega_dot(3.0), 0.0);
        // a table through the same knots gives the same angle
        let tab = SpeedProfile::Table {
            t: vec![0.5, 2.5],
            w: vec![10.0, 110.0],
        };
        for &t in &[0.0, 0.3, 1.0, 2.0, 3.7] {
            assert!((tab.angle(t) - p.angle(t)).abs() < 1e-12);
        }
        // dφ/dt = Ω by central differences
        for &t in &[0.7, 1.3, 2.2, 3.0] {
            let h = 1e-6;
            let d = (p.angle(t + h) - p.angle(t - h)) / (2.0 * h);
            assert!((d - p.omega(t)).abs() < 1e-6);
        }
        assert_eq!(SpeedProfile::Constant(3.0).angle(2.0), 6.0);
    }
}
