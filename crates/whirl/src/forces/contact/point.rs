//! The force at one contact point (normal law and friction) and its Jacobians.

use super::Contact;

/// Per-point state of an evaluation: normal n, tangent t, normal force N,
/// friction force T (along −t on the rotor) and the stick deflection z.
pub(super) struct PointForce {
    pub(super) n: [f64; 2],
    pub(super) t: [f64; 2],
    pub(super) normal: f64,
    pub(super) friction: f64,
    pub(super) z: f64,
}

/// Derivatives of a point's forces: ∂N/∂δ, ∂N/∂δ̇, the curvature κ,
/// ∂T/∂N, ∂T/∂v_rel and the direct ∂T/∂d of the stick spring.
pub(super) struct PointSlopes {
    /// ∂δ̇/∂d from the rotor's turning (blades), added to ḋᵀ∂n/∂d.
    pub(super) rate_d: [f64; 2],
    pub(super) n_d: f64,
    pub(super) n_r: f64,
    pub(super) kappa: f64,
    pub(super) t_n: f64,
    pub(super) t_v: f64,
    pub(super) t_d: [f64; 2],
}

/// Sums over the points of one evaluation: the lateral force f on the
/// rotor, ΣT, ∂f/∂d and ∂f/∂ḋ, and for a drive's spin DOF ∂ΣT/∂(d, ḋ)
/// (the torque row), ∂ΣT/∂(φ, φ̇) and ∂f/∂(φ, φ̇) of the lateral force
/// (the spin column), and ∂f/∂Ω at the fixed state.
#[derive(Default)]
pub(super) struct PointSums {
    pub(super) f: [f64; 2],
    pub(super) torque: f64,
    pub(super) jd: [[f64; 2]; 2],
    pub(super) jv: [[f64; 2]; 2],
    pub(super) tq_d: [f64; 2],
    pub(super) tq_v: [f64; 2],
    pub(super) tq_s: [f64; 2],
    pub(super) col: [[f64; 2]; 2],
    /// ∂f/∂Ω of the lateral force at the fixed state (with the Jacobians).
    pub(super) fw: [f64; 2],
}

impl Contact {
    /// Penetration of point i as its normal law sees it: the augmented
    /// Lagrangian's ⟨λ + εδ⟩ = ε⟨δ + λ/ε⟩ is the penalty law on δ shifted by
    /// λ/ε; the other laws take δ itself. The point is closed when > 0.
    pub(super) fn shifted(&self, i: usize, delta: f64) -> f64 {
        match self.law.augmented() {
            Some((eps, _)) => delta + self.multiplier[i] / eps,
            None => delta,
        }
    }

    /// Normal-law impact velocity for point i at rate `rate`.
    pub(super) fn impact_velocity(&self, i: usize, rate: f64) -> f64 {
        if self.impact[i] > 0.0 {
            self.impact[i]
        } else if rate > 0.0 {
            // first step of a contact: δ̇⁻ is this very rate (the bracket
            // 1 + χ δ̇/δ̇⁻ is then 1 + χ, independent of δ̇)
            rate
        } else {
            f64::MIN_POSITIVE
        }
    }

    /// Evaluate point i at spin angle `phi` given the point's geometry
    /// (δ, n, κ, w) = `self.geometry.point(i, d, self.rotation(phi))`;
    /// `lock` is the stuck spin's T/N ([`Self::lock_coefficient`]).
    #[allow(clippy::too_many_arguments)] // the point's whole kinematic state
    pub(super) fn point_force_at(
        &self,
        i: usize,
        phi: f64,
        d: [f64; 2],
        dd: [f64; 2],
        omega: f64,
        (delta, n, kappa, turn): (f64, [f64; 2], f64, f64),
        lock: f64,
    ) -> Option<(PointForce, PointSlopes)> {
        // open points (most blades, most of the time) return first
        let delta = self.shifted(i, delta);
        if delta <= 0.0 {
            return None;
        }
        let (rate, rate_d) = self.rate(dd, omega, n, turn);
        let latched = self.impact[i] > 0.0;
        let imp = self.impact_velocity(i, rate);
        let (nf, n_d, mut n_r) = self.law.force(delta, rate, imp);
        if !latched && self.law.uses_impact_velocity() {
            n_r = 0.0;
        }
        let t = [-n[1], n[0]];
        // paper 004's law slides at the spin's surface speed alone
        let lateral = if self.friction.spin_only() {
            0.0
        } else {
            t[0] * dd[0] + t[1] * dd[1]
        };
        let v_rel = self.speed_ratio * omega * self.radius + lateral;
        let (friction, z, t_n, t_v, t_d) =
            self.friction_at(i, phi, d, (n, t, kappa), nf, v_rel, lock);
        Some((
            PointForce {
                n,
                t,
                normal: nf,
                friction,
                z,
            },
            PointSlopes {
                rate_d,
                n_d,
                n_r,
                kappa,
                t_n,
                t_v,
                t_d,
            },
        ))
    }

    /// Add point `p`'s forces and their Jacobians (slopes `sl`) to `sums`;
    /// `dd` is ḋ and `lat` 0 for paper 004's law (T independent of tᵀḋ),
    /// else 1.
    #[allow(clippy::needless_range_loop)] // 2×2 blocks in index form
    pub(super) fn add_point_jacobians(
        &self,
        sums: &mut PointSums,
        p: &PointForce,
        sl: PointSlopes,
        dd: [f64; 2],
        lat: f64,
    ) {
        let (n, t, nf, tf) = (p.n, p.t, p.normal, p.friction);
        let PointSlopes {
            rate_d,
            n_d,
            n_r,
            kappa,
            t_n,
            t_v,
            t_d,
        } = sl;
        // P = I − n nᵀ; ∂n/∂d = κP, ∂t/∂d = R90 κP (R90 = [[0,−1],[1,0]])
        let pm = [
            [1.0 - n[0] * n[0], -n[0] * n[1]],
            [-n[1] * n[0], 1.0 - n[1] * n[1]],
        ];
        let dn = [
            [kappa * pm[0][0], kappa * pm[0][1]],
            [kappa * pm[1][0], kappa * pm[1][1]],
        ];
        let dt = [[-dn[1][0], -dn[1][1]], [dn[0][0], dn[0][1]]];
        // ∂δ̇/∂d = ḋᵀ ∂n/∂d ; ∂v_rel/∂d = ḋᵀ ∂t/∂d
        let drate = [
            dd[0] * dn[0][0] + dd[1] * dn[1][0] + rate_d[0],
            dd[0] * dn[0][1] + dd[1] * dn[1][1] + rate_d[1],
        ];
        let dvrel = [
            lat * (dd[0] * dt[0][0] + dd[1] * dt[1][0]),
            lat * (dd[0] * dt[0][1] + dd[1] * dt[1][1]),
        ];
        // f = −N n − T t with T = T(N, v_rel):
        // ∂f/∂d = −n ∂Nᵀ − N ∂n − t (T_N ∂N + T_v ∂v_rel)ᵀ − T ∂t
        // ∂f/∂ḋ = −(n + T_N t) N_r nᵀ − T_v t tᵀ
        let dnf = [n_d * n[0] + n_r * drate[0], n_d * n[1] + n_r * drate[1]];
        if self.spin {
            // T(N, v_rel, z): v_rel ∋ rRφ̇, z ∋ rR(φ − φ_commit)
            let (t_phi, t_w) = (
                self.stick_spin_slope(t_n),
                t_v * self.speed_ratio * self.radius,
            );
            for b in 0..2 {
                sums.tq_d[b] += t_n * dnf[b] + t_v * dvrel[b] + t_d[b];
                sums.tq_v[b] += t_n * n_r * n[b] + lat * t_v * t[b];
                sums.col[b][0] -= t[b] * t_phi;
                sums.col[b][1] -= t[b] * t_w;
            }
            sums.tq_s[0] += t_phi;
            sums.tq_s[1] += t_w;
        }
        for a in 0..2 {
            sums.f[a] -= nf * n[a] + tf * t[a];
            for b in 0..2 {
                let dtf = t_n * dnf[b] + t_v * dvrel[b] + t_d[b];
                sums.jd[a][b] -= n[a] * dnf[b] + nf * dn[a][b] + t[a] * dtf + tf * dt[a][b];
                sums.jv[a][b] -= (n[a] + t_n * t[a]) * n_r * n[b] + lat * t_v * t[a] * t[b];
            }
        }
    }
}
