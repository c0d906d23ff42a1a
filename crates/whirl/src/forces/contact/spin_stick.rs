//! The friction torque on a drive's spin: paper 004 eq. 20's stick rule and the spin DOF's Jacobians.

use super::{Contact, Friction, Geometry};
use crate::forces::{ElementOutput, ElementState, ForceElement};

impl Contact {
    /// ΣN over the points at (d, ḋ), for the stick rule.
    pub(super) fn normal_sum(&self, phi: f64, d: [f64; 2], dd: [f64; 2], omega: f64) -> f64 {
        let rot = self.rotation(phi);
        (0..self.geometry.points())
            .filter_map(|i| {
                let geom = self.geometry.point(i, d, rot);
                self.point_force_at(i, phi, d, dd, omega, geom, 0.0)
                    .map(|(p, _)| p.normal)
            })
            .sum()
    }

    /// The stuck spin's friction coefficient T_i/N_i = held/(rRΣN) at
    /// (d, ḋ) (0 when not stuck): every point carries its share N_i/ΣN of
    /// the held torque.
    pub(super) fn lock_coefficient(&self, phi: f64, d: [f64; 2], dd: [f64; 2], omega: f64) -> f64 {
        match (self.locked, self.hold) {
            (true, Some(held)) => {
                let sum = self.normal_sum(phi, d, dd, omega);
                if sum > 0.0 {
                    held / (self.speed_ratio * self.radius * sum)
                } else {
                    0.0
                }
            }
            _ => 0.0,
        }
    }

    /// Eq. 20's transitions at a committed state: a slipping spin whose
    /// slip rφ̇ reached zero or reversed sticks if the friction available,
    /// μ|r|RΣN, can hold the drive's torque at rest; a stuck spin slips
    /// once it cannot (the integrator then releases φ̇ from zero).
    pub(super) fn commit_spin_stick(&mut self, s: &ElementState<'_>, d: [f64; 2], dd: [f64; 2]) {
        let (Some(held), Friction::SpinCoulomb { mu }) = (self.hold, self.friction) else {
            return;
        };
        let w = self.speed_ratio * s.omega;
        let capacity =
            mu * (self.speed_ratio * self.radius).abs() * self.normal_sum(s.phi, d, dd, s.omega);
        let stopped = w == 0.0 || self.slip_dir * w < 0.0;
        if self.locked {
            if capacity < held.abs() {
                self.locked = false;
                self.slip_dir = if held < 0.0 { -1.0 } else { 1.0 };
            }
        } else if stopped && capacity >= held.abs() {
            self.locked = true;
        } else if w != 0.0 {
            self.slip_dir = w.signum();
        } else {
            self.slip_dir = if held < 0.0 { -1.0 } else { 1.0 };
        }
    }

    /// Switching function of the stick rule: slipping, the spin's slip
    /// rφ̇ along its committed direction (zero exactly only at a release,
    /// taken as the slipping side); stuck, the margin μ|r|RΣN − |held|.
    pub(super) fn stick_switch(&self, s: &ElementState<'_>) -> f64 {
        let (Some(held), Friction::SpinCoulomb { mu }) = (self.hold, self.friction) else {
            return 1.0;
        };
        let w = self.speed_ratio * s.omega;
        if self.locked {
            let d = self.relative(s.q);
            let dd = self.relative_rate(s.v);
            let sum = self.normal_sum(s.phi, d, dd, s.omega);
            mu * (self.speed_ratio * self.radius).abs() * sum - held.abs()
        } else if w == 0.0 {
            f64::MIN_POSITIVE
        } else if self.slip_dir == 0.0 {
            w.abs()
        } else {
            self.slip_dir * w
        }
    }

    /// The spin DOF's row (torque −rRΣT) and column of the Jacobians, from
    /// the sums of [`eval`](ForceElement::eval): ∂ΣT/∂d, ∂ΣT/∂ḋ, ∂ΣT/∂(φ, φ̇)
    /// and the lateral force's ∂f/∂(φ, φ̇). The stator (d = u_r − S q_s)
    /// gets −Sᵀ of the lateral rows and −S of the lateral columns. Blade
    /// tips turn with φ (their penetration and its rate depend on φ and
    /// φ̇ through the geometry): their spin column is a central difference
    /// of the force (the row is exact).
    #[allow(clippy::needless_range_loop)]
    pub(super) fn spin_jacobians(
        &self,
        s: &ElementState<'_>,
        out: &mut ElementOutput<'_>,
        (tq_d, tq_v, tq_s): ([f64; 2], [f64; 2], [f64; 2]),
        col: [[f64; 2]; 2],
    ) {
        let m = self.dofs.len();
        let ms = self.structural();
        let rr = self.speed_ratio * self.radius;
        let sp = m - 1;
        // the torque row over the rotor and stator DOFs
        for b in 0..2 {
            out.dfdq[sp * m + b] = -rr * tq_d[b];
            out.dfdv[sp * m + b] = -rr * tq_v[b];
        }
        for l in 0..ms - 2 {
            let (mut jq, mut jv) = (0.0, 0.0);
            for b in 0..2 {
                jq += tq_d[b] * self.stator_map(b, l);
                jv += tq_v[b] * self.stator_map(b, l);
            }
            out.dfdq[sp * m + 2 + l] = rr * jq;
            out.dfdv[sp * m + 2 + l] = rr * jv;
        }
        // the column: rows 0, 1 lateral, the stator's −Sᵀ, the torque
        let mut cq = [0.0; 8];
        let mut cv = [0.0; 8];
        if matches!(self.geometry, Geometry::Blades { .. }) {
            let force = |phi: f64, omega: f64| {
                let mut f = [0.0; 8];
                self.eval(
                    &ElementState { phi, omega, ..*s },
                    &mut ElementOutput {
                        f: &mut f[..m],
                        dfdq: &mut [],
                        dfdv: &mut [],
                    },
                );
                f
            };
            let (hp, hw) = (1e-7, 1e-6 * s.omega.abs().max(1.0));
            let (fp, fm) = (force(s.phi + hp, s.omega), force(s.phi - hp, s.omega));
            let (gp, gm) = (force(s.phi, s.omega + hw), force(s.phi, s.omega - hw));
            for i in 0..m {
                cq[i] = (fp[i] - fm[i]) / (2.0 * hp);
                cv[i] = (gp[i] - gm[i]) / (2.0 * hw);
            }
        } else {
            for a in 0..2 {
                cq[a] = col[a][0];
                cv[a] = col[a][1];
            }
            for k in 0..ms - 2 {
                for a in 0..2 {
                    cq[2 + k] -= self.stator_map(a, k) * col[a][0];
                    cv[2 + k] -= self.stator_map(a, k) * col[a][1];
                }
            }
            cq[sp] = -rr * tq_s[0];
            cv[sp] = -rr * tq_s[1];
        }
        for i in 0..m {
            out.dfdq[i * m + sp] = cq[i];
            out.dfdv[i * m + sp] = cv[i];
        }
    }
}
