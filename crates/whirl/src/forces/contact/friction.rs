//! Friction at a contact point: regularised Coulomb, stick–slip, paper 004's spin law.

use super::Contact;

/// (T, z, ∂T/∂N, ∂T/∂v_rel, ∂T/∂d) of a point: the friction force, the
/// stick deflection and the friction's slopes.
pub(super) type FrictionValue = (f64, f64, f64, f64, [f64; 2]);

/// Coulomb friction: regularised, or stick–slip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Friction {
    /// No friction.
    None,
    /// μ tanh(v/v_s).
    Tanh {
        /// Friction coefficient μ.
        mu: f64,
        /// Regularisation velocity v_s, m/s.
        velocity: f64,
    },
    /// μ clamp(v/v_s, −1, 1).
    Linear {
        /// Friction coefficient μ.
        mu: f64,
        /// Half-width of the linear band, m/s.
        velocity: f64,
    },
    /// Stick–slip: an elastic stick constraint (stiffness k_t, N/m) up to
    /// μN, Coulomb slip beyond (see the module docs).
    StickSlip {
        /// Friction coefficient μ.
        mu: f64,
        /// Tangential stick stiffness k_t, N/m.
        stiffness: f64,
    },
    /// Paper 004 eqs. 17–20 as published: Coulomb friction whose direction
    /// is the spin's alone, T = μN sign(rφ̇) (the lateral sliding tᵀḋ of
    /// the contact point does not enter), and eq. 20's stick rule on the
    /// spin of a non-ideal drive (see the module docs).
    SpinCoulomb {
        /// Friction coefficient μ.
        mu: f64,
    },
    /// The regularised variant of [`Friction::SpinCoulomb`]:
    /// T = μN tanh(rRφ̇/v_s), no stick state.
    SpinTanh {
        /// Friction coefficient μ.
        mu: f64,
        /// Regularisation velocity v_s, m/s.
        velocity: f64,
    },
}

impl Friction {
    /// (μ s(v), μ s'(v)) of the regularised laws (zero for stick–slip,
    /// which [`Contact`] evaluates from its stick state).
    pub(super) fn coefficient(&self, v: f64) -> (f64, f64) {
        match *self {
            Friction::None | Friction::StickSlip { .. } | Friction::SpinCoulomb { .. } => {
                (0.0, 0.0)
            }
            Friction::Tanh { mu, velocity } | Friction::SpinTanh { mu, velocity } => {
                let th = (v / velocity).tanh();
                (mu * th, mu * (1.0 - th * th) / velocity)
            }
            Friction::Linear { mu, velocity } => {
                let x = v / velocity;
                if x.abs() < 1.0 {
                    (mu * x, mu / velocity)
                } else {
                    (mu * x.signum(), 0.0)
                }
            }
        }
    }

    /// Whether the sliding velocity is the spin's surface speed rRφ̇ alone
    /// (paper 004's law), not the contact point's rRφ̇ + tᵀḋ.
    pub fn spin_only(&self) -> bool {
        matches!(
            self,
            Friction::SpinCoulomb { .. } | Friction::SpinTanh { .. }
        )
    }
}

impl Contact {
    /// The friction of point i, of normal force `nf` and sliding velocity
    /// `v_rel` (the rest of its kinematic state as in
    /// [`point_force_at`](Self::point_force_at)): (T, z, ∂T/∂N, ∂T/∂v_rel,
    /// ∂T/∂d), z the stick deflection (0 but for stick–slip).
    #[allow(clippy::too_many_arguments)] // the point's whole kinematic state
    pub(super) fn friction_at(
        &self,
        i: usize,
        phi: f64,
        d: [f64; 2],
        (n, t, kappa): ([f64; 2], [f64; 2], f64),
        nf: f64,
        v_rel: f64,
        lock: f64,
    ) -> FrictionValue {
        match self.friction {
            Friction::StickSlip { mu, stiffness } => {
                self.stick_slip_at(i, phi, d, (n, t, kappa), nf, (mu, stiffness))
            }
            Friction::SpinCoulomb { mu } => self.spin_coulomb_at(mu, nf, v_rel, lock),
            _ => {
                let (mu_s, mu_ds) = self.friction.coefficient(v_rel);
                (mu_s * nf, 0.0, mu_s, nf * mu_ds, [0.0; 2])
            }
        }
    }

    /// Stick–slip at point i: the stick spring's deflection z from the slip
    /// since the last commit; T = k_t z while k_t |z| ≤ μN, else μN sign(z).
    fn stick_slip_at(
        &self,
        i: usize,
        phi: f64,
        d: [f64; 2],
        (n, t, kappa): ([f64; 2], [f64; 2], f64),
        nf: f64,
        (mu, stiffness): (f64, f64),
    ) -> FrictionValue {
        // slip increment since the last commit (none before it)
        let (step, grad) = if self.phi_commit.is_nan() {
            (0.0, [0.0; 2])
        } else {
            let du = [d[0] - self.d_commit[0], d[1] - self.d_commit[1]];
            // ∂(tᵀΔd)/∂d = t + (∂t/∂d)ᵀΔd, ∂t/∂d = R90 κ(I − n nᵀ)
            let w = [du[1] * kappa, -du[0] * kappa]; // κ R90ᵀΔd
            let wn = w[0] * n[0] + w[1] * n[1];
            (
                t[0] * du[0]
                    + t[1] * du[1]
                    + self.speed_ratio * self.radius * (phi - self.phi_commit),
                [t[0] + w[0] - wn * n[0], t[1] + w[1] - wn * n[1]],
            )
        };
        let z = self.stick[i] + step;
        let limit = mu * nf;
        if stiffness * z.abs() <= limit {
            let g = [stiffness * grad[0], stiffness * grad[1]];
            (stiffness * z, z, 0.0, 0.0, g)
        } else {
            let sg = z.signum();
            (limit * sg, sg * limit / stiffness, mu * sg, 0.0, [0.0; 2])
        }
    }

    /// Paper 004's Coulomb friction on the spin: T = μN sign(rφ̇), held in
    /// its committed direction under the stick rule; `lock` while stuck.
    fn spin_coulomb_at(&self, mu: f64, nf: f64, v_rel: f64, lock: f64) -> FrictionValue {
        // with the stick rule the slip keeps its committed direction
        // through a step (smooth for the error control); the switch
        // rφ̇·dir locates where it reaches zero
        let c = if self.locked {
            lock
        } else if self.hold.is_some() && self.slip_dir != 0.0 {
            mu * self.slip_dir
        } else if v_rel != 0.0 {
            mu * v_rel.signum()
        } else {
            // eq. 20 at φ̇ = 0: friction opposes the drive torque
            mu * self.hold.map_or(0.0, f64::signum)
        };
        (c * nf, 0.0, c, 0.0, [0.0; 2])
    }

    /// ∂T/∂φ of a point through the stick deflection z ∋ rR(φ − φ_commit):
    /// k_t rR while it sticks (the stick branch of `point_force_at` is the
    /// one with ∂T/∂N = 0), 0 when it slips, before the first commit, and
    /// for the regularised laws (they depend on φ̇ only, through v_rel).
    pub(super) fn stick_spin_slope(&self, t_n: f64) -> f64 {
        match self.friction {
            Friction::StickSlip { stiffness, .. } if t_n == 0.0 && !self.phi_commit.is_nan() => {
                stiffness * self.speed_ratio * self.radius
            }
            _ => 0.0,
        }
    }
}
