//! External excitations as functions of time and spin state: unbalance
//! (including a sudden change of magnitude/phase), half-sine impulse,
//! harmonic and constant forces. Gravity is a constant load vector held by
//! the [`System`](super::System).
//!
//! Unbalance: a mass with m·e at angle φ(t) + β on the rotor has position
//! e(cos(φ+β), sin(φ+β)) relative to the shaft centre; its inertial reaction
//! on the shaft is −m·(acceleration) =
//! m·e·(Ω² cos(φ+β) + Ω̇ sin(φ+β), Ω² sin(φ+β) − Ω̇ cos(φ+β)),
//! which stays right when Ω varies (run-up, drive with spin as a state).

/// An unbalance whose magnitude and phase may change at one instant
/// (paper 001: ×1.2 at 60 revolutions).
#[derive(Debug, Clone, PartialEq)]
pub struct UnbalanceForce {
    /// y DOF it acts on.
    pub y: usize,
    /// z DOF.
    pub z: usize,
    /// m·e before `change_time`, kg·m.
    pub me: f64,
    /// Phase before `change_time`, rad.
    pub phase: f64,
    /// Spin ratio of the rotor carrying it.
    pub speed_ratio: f64,
    /// Optional sudden change: (time s, new m·e, new phase rad).
    pub change: Option<(f64, f64, f64)>,
}

impl UnbalanceForce {
    /// Force (f_y, f_z) at time `t` for reference spin angle `phi`, speed
    /// `w`, acceleration `wdot`.
    pub fn force(&self, t: f64, phi: f64, w: f64, wdot: f64) -> (f64, f64) {
        let (me, ang) = self.magnitude_angle(t, phi);
        self.force_at(me, ang.sin_cos(), w, wdot)
    }

    /// (m·e, angle φ_r + β) at time `t` for reference spin angle `phi`.
    pub fn magnitude_angle(&self, t: f64, phi: f64) -> (f64, f64) {
        let (me, beta) = match self.change {
            Some((t0, me1, b1)) if t >= t0 => (me1, b1),
            _ => (self.me, self.phase),
        };
        (me, self.speed_ratio * phi + beta)
    }

    /// [`force`](Self::force) from [`magnitude_angle`](Self::magnitude_angle)
    /// and the angle's (sin, cos), so that unbalances at the same angle
    /// share one evaluation.
    pub fn force_at(&self, me: f64, (s, c): (f64, f64), w: f64, wdot: f64) -> (f64, f64) {
        let r = self.speed_ratio;
        let (om, omd) = (r * w, r * wdot);
        (me * (om * om * c + omd * s), me * (om * om * s - omd * c))
    }
}

/// A half-sine force pulse F(t) = A sin(π(t − t0)/τ) on t0 ≤ t ≤ t0 + τ in
/// the lateral direction at angle `angle` from +y towards +z. Its impulse is
/// 2Aτ/π.
#[derive(Debug, Clone, PartialEq)]
pub struct HalfSine {
    /// y DOF.
    pub y: usize,
    /// z DOF.
    pub z: usize,
    /// Peak force A, N.
    pub amplitude: f64,
    /// Start time t0, s.
    pub start: f64,
    /// Duration τ, s (half the period of the sine: τ = 1/(2f)).
    pub duration: f64,
    /// Direction angle from +y towards +z, rad.
    pub angle: f64,
}

impl HalfSine {
    /// Force (f_y, f_z) at time t.
    pub fn force(&self, t: f64) -> (f64, f64) {
        let s = t - self.start;
        if s < 0.0 || s > self.duration {
            return (0.0, 0.0);
        }
        let f = self.amplitude * (std::f64::consts::PI * s / self.duration).sin();
        (f * self.angle.cos(), f * self.angle.sin())
    }

    /// Exact impulse ∫F dt = 2Aτ/π, N·s.
    pub fn impulse(&self) -> f64 {
        2.0 * self.amplitude * self.duration / std::f64::consts::PI
    }
}

/// A harmonic force F(t) = A cos(2π f t + ψ) on one DOF, starting at t0
/// (zero before).
#[derive(Debug, Clone, PartialEq)]
pub struct Harmonic {
    /// DOF it acts on.
    pub dof: usize,
    /// Amplitude A, N (or N·m on a rotation).
    pub amplitude: f64,
    /// Frequency f, Hz.
    pub frequency: f64,
    /// Phase ψ, rad.
    pub phase: f64,
    /// Start time t0, s.
    pub start: f64,
}

impl Harmonic {
    /// Force at time t.
    pub fn force(&self, t: f64) -> f64 {
        if t < self.start {
            return 0.0;
        }
        self.amplitude * (std::f64::consts::TAU * self.frequency * t + self.phase).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unbalance_force_is_minus_mass_times_acceleration() {
        let u = UnbalanceForce {
            y: 0,
            z: 1,
            me: 2e-4,
            phase: 0.3,
            speed_ratio: 1.0,
            change: None,
        };
        // position of the unbalance mass per unit m: e(cos, sin)(φ(t) + β),
        // φ(t) = w0 t + a t²/2; force = −m·d²/dt² (finite differences)
        let (w0, a, t) = (100.0, 40.0, 0.37);
        let phi = |t: f64| w0 * t + 0.5 * a * t * t;
        let pos = |t: f64| {
            let g = phi(t) + 0.3;
            (2e-4 * g.cos(), 2e-4 * g.sin())
        };
        // central second difference: truncation (ωh)²/12 ≈ 1e-7 relative at
        // h = 1e-5, round-off ≈ e·ε/h² ≈ 2e-10 N; tolerance 1e-5 relative
        let h = 1e-5;
        let (p0, pp, pm) = (pos(t), pos(t + h), pos(t - h));
        let acc = (
            (pp.0 - 2.0 * p0.0 + pm.0) / (h * h),
            (pp.1 - 2.0 * p0.1 + pm.1) / (h * h),
        );
        let (fy, fz) = u.force(t, phi(t), w0 + a * t, a);
        assert!(
            (fy + acc.0).abs() < 1e-5 * fy.abs().max(1e-3),
            "{fy} vs {}",
            -acc.0
        );
        assert!(
            (fz + acc.1).abs() < 1e-5 * fz.abs().max(1e-3),
            "{fz} vs {}",
            -acc.1
        );
    }

    #[test]
    fn sudden_unbalance_switches_at_its_time() {
        let u = UnbalanceForce {
            y: 0,
            z: 1,
            me: 1e-4,
            phase: 0.0,
            speed_ratio: 1.0,
            change: Some((1.0, 1.2e-4, 0.0)),
        };
        let before = u.force(0.999, 0.0, 100.0, 0.0).0;
        let after = u.force(1.0, 0.0, 100.0, 0.0).0;
        assert!((after / before - 1.2).abs() < 1e-12);
    }

    #[test]
    fn half_sine_impulse_and_direction() {
        // paper 001: 80 N, 250 Hz (τ = 2 ms), 45° between −y and −z
        let p = HalfSine {
            y: 0,
            z: 1,
            amplitude: 80.0,
            start: 0.1,
            duration: 1.0 / 500.0,
            angle: 225f64.to_radians(),
        };
        // composite Simpson over the pulse, 2000 intervals
        let n = 2000;
        let h = p.duration / n as f64;
        let mut sy = 0.0;
        let mut sz = 0.0;
        for k in 0..=n {
            let w = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let (fy, fz) = p.force(p.start + k as f64 * h);
            sy += w * fy;
            sz += w * fz;
        }
        let (iy, iz) = (sy * h / 3.0, sz * h / 3.0);
        let imp = (iy * iy + iz * iz).sqrt();
        assert!((imp - p.impulse()).abs() < 1e-6 * p.impulse());
        assert!(iy < 0.0 && iz < 0.0 && (iy - iz).abs() < 1e-12);
        assert_eq!(p.force(0.05), (0.0, 0.0));
        assert_eq!(p.force(0.2), (0.0, 0.0));
    }
}
