//! Normal contact laws: the compressive normal force F(δ, δ̇) ≥ 0 for a
//! penetration δ > 0 and penetration rate δ̇ (positive while approaching),
//! with ∂F/∂δ and ∂F/∂δ̇. Laws with restitution use the impact velocity
//! δ̇⁻ latched at contact onset (by the contact element's `commit`);
//! Hunt and Crossley's own form with a damping factor does not.
//!
//! References: Hunt & Crossley, J. Appl. Mech. 42 (1975); Lankarani &
//! Nikravesh, J. Mech. Des. 112 (1990) (paper 004 eqs. 10–15); Flores et
//! al., Nonlinear Dyn. 65 (2011).

pub use crate::model::DampingMode;

/// A normal law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NormalLaw {
    /// Linear penalty k (N/m) with damping c (N·s/m).
    Penalty {
        /// Stiffness, N/m.
        k: f64,
        /// Damping, N·s/m.
        c: f64,
        /// When the damping acts.
        mode: DampingMode,
    },
    /// Hertz K·δⁿ (n = 3/2 for point contact).
    Hertz {
        /// K, N/mⁿ.
        k: f64,
        /// Exponent n.
        n: f64,
    },
    /// Hunt–Crossley K·δⁿ(1 + 3(1−e)/2 · δ̇/δ̇⁻).
    HuntCrossley {
        /// K, N/mⁿ.
        k: f64,
        /// Exponent.
        n: f64,
        /// Coefficient of restitution.
        e: f64,
    },
    /// Hunt and Crossley's own form K·δⁿ(1 + α δ̇) (their eq. for the
    /// force λδⁿδ̇ + Kδⁿ, α = λ/K), floored at 0: the damping factor α is
    /// a constant, so the law is a function of (δ, δ̇) alone.
    HuntCrossleyFactor {
        /// K, N/mⁿ.
        k: f64,
        /// Exponent.
        n: f64,
        /// Damping factor α, s/m.
        alpha: f64,
    },
    /// Lankarani–Nikravesh K·δⁿ(1 + 3(1−e²)/4 · δ̇/δ̇⁻).
    LankaraniNikravesh {
        /// K, N/mⁿ.
        k: f64,
        /// Exponent.
        n: f64,
        /// Coefficient of restitution.
        e: f64,
    },
    /// Flores K·δⁿ(1 + 8(1−e)/(5e) · δ̇/δ̇⁻).
    Flores {
        /// K, N/mⁿ.
        k: f64,
        /// Exponent.
        n: f64,
        /// Coefficient of restitution.
        e: f64,
    },
    /// Augmented Lagrangian (paper 001 eqs. 7–8): F = ⟨λ + ε δ⟩ with the
    /// penalty ε and a multiplier λ per contact point that the implicit
    /// integrator updates (Uzawa, λ ← ⟨λ + ε δ⟩) after each Newton
    /// convergence until every penetration is within `tol`. The law itself
    /// is the penalty part; the contact element adds λ (as a shift λ/ε of
    /// the penetration) and holds it from step to step while the point
    /// stays closed.
    AugmentedLagrangian {
        /// Penalty ε, N/m.
        k: f64,
        /// Penetration tolerance, m.
        tol: f64,
        /// Restitution of the rigid impacts (velocity-level law of the
        /// implicit integrators; 0: perfectly plastic).
        e: f64,
    },
}

/// Force and derivatives (F, ∂F/∂δ, ∂F/∂δ̇).
pub type LawValue = (f64, f64, f64);

/// δⁿ, with Hertz's n = 3/2 as δ√δ (a third of powf's cost, within an ulp
/// of it; the contact law is most of a contact-dominated explicit run).
#[inline]
fn power(delta: f64, n: f64) -> f64 {
    if n == 1.5 {
        delta * delta.sqrt()
    } else {
        delta.powf(n)
    }
}

impl NormalLaw {
    /// F(δ, δ̇) for δ > 0 (the caller handles δ ≤ 0 as no contact);
    /// `impact` is the latched impact velocity δ̇⁻ (> 0), used by the
    /// restitution laws (if it is not positive they act as pure Hertz).
    pub fn force(&self, delta: f64, rate: f64, impact: f64) -> LawValue {
        // K δⁿ (1 + a δ̇)
        let damped = |k: f64, n: f64, a: f64| -> LawValue {
            let dn = power(delta, n);
            let br = 1.0 + a * rate;
            let f = k * dn * br;
            if f <= 0.0 {
                return (0.0, 0.0, 0.0);
            }
            // δ^(n−1) = δⁿ/δ (δ > 0): one powf per evaluation, not two
            (f, k * n * (dn / delta) * br, k * dn * a)
        };
        // K δⁿ (1 + χ δ̇/δ̇⁻)
        let hysteresis = |k: f64, n: f64, chi: f64| -> LawValue {
            damped(k, n, if impact > 0.0 { chi / impact } else { 0.0 })
        };
        match *self {
            NormalLaw::Penalty { k, c, mode } => match mode {
                DampingMode::Floor => {
                    let f = k * delta + c * rate;
                    if f <= 0.0 {
                        (0.0, 0.0, 0.0)
                    } else {
                        (f, k, c)
                    }
                }
                DampingMode::Approach => {
                    if rate > 0.0 {
                        (k * delta + c * rate, k, c)
                    } else {
                        (k * delta, k, 0.0)
                    }
                }
                DampingMode::Linear => (k * delta + c * rate, k, c),
            },
            NormalLaw::AugmentedLagrangian { k, .. } => (k * delta, k, 0.0),
            NormalLaw::Hertz { k, n } => {
                let dn = power(delta, n);
                (k * dn, k * n * (dn / delta), 0.0)
            }
            NormalLaw::HuntCrossley { k, n, e } => hysteresis(k, n, 1.5 * (1.0 - e)),
            NormalLaw::HuntCrossleyFactor { k, n, alpha } => damped(k, n, alpha),
            NormalLaw::LankaraniNikravesh { k, n, e } => hysteresis(k, n, 0.75 * (1.0 - e * e)),
            NormalLaw::Flores { k, n, e } => hysteresis(k, n, 1.6 * (1.0 - e) / e),
        }
    }

    /// Whether the law needs the impact velocity latched at onset.
    pub fn uses_impact_velocity(&self) -> bool {
        matches!(
            self,
            NormalLaw::HuntCrossley { .. }
                | NormalLaw::LankaraniNikravesh { .. }
                | NormalLaw::Flores { .. }
        )
    }

    /// The penalty ε and penetration tolerance of the augmented Lagrangian.
    pub fn augmented(&self) -> Option<(f64, f64)> {
        match *self {
            NormalLaw::AugmentedLagrangian { k, tol, .. } => Some((k, tol)),
            _ => None,
        }
    }

    /// Contact stiffness ∂F/∂δ at penetration δ (for step-size advice).
    pub fn stiffness(&self, delta: f64) -> f64 {
        self.force(delta.max(1e-12), 0.0, 0.0).1
    }

    /// Check the parameters; the reason when they are not admissible.
    pub fn check(&self) -> Result<(), String> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{name} must be > 0, got {v}"))
            }
        };
        match *self {
            NormalLaw::Penalty { k, c, .. } => {
                pos("stiffness", k)?;
                if !(c.is_finite() && c >= 0.0) {
                    return Err(format!("damping must be ≥ 0, got {c}"));
                }
                Ok(())
            }
            NormalLaw::AugmentedLagrangian { k, tol, e } => {
                pos("stiffness", k)?;
                pos("penetration_tolerance", tol)?;
                if !(0.0..=1.0).contains(&e) {
                    return Err(format!("restitution must lie in [0, 1], got {e}"));
                }
                Ok(())
            }
            NormalLaw::Hertz { k, n } => {
                pos("stiffness", k)?;
                pos("exponent", n)
            }
            NormalLaw::HuntCrossleyFactor { k, n, alpha } => {
                pos("stiffness", k)?;
                pos("exponent", n)?;
                if !(alpha.is_finite() && alpha >= 0.0) {
                    return Err(format!("damping_factor must be ≥ 0, got {alpha}"));
                }
                Ok(())
            }
            NormalLaw::HuntCrossley { k, n, e }
            | NormalLaw::LankaraniNikravesh { k, n, e }
            | NormalLaw::Flores { k, n, e } => {
                pos("stiffness", k)?;
                pos("exponent", n)?;
                if !(e > 0.0 && e <= 1.0) {
                    return Err(format!("restitution must lie in (0, 1], got {e}"));
                }
                Ok(())
            }
        }
    }
}

/// Hertz constant of two elastic bodies with radii r1, r2 (negative for a
/// concave surface, e.g. the inside of a guide ring) and moduli/Poisson
/// ratios: K = (4/3) E* √R*, 1/R* = 1/r1 + 1/r2, 1/E* = (1−ν1²)/E1 + (1−ν2²)/E2
/// (paper 004 eq. 11). Cylinders in line contact are not covered.
pub fn hertz_constant(r1: f64, r2: f64, e1: f64, nu1: f64, e2: f64, nu2: f64) -> f64 {
    let r_eff = 1.0 / (1.0 / r1 + 1.0 / r2);
    let e_eff = 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
    4.0 / 3.0 * e_eff * r_eff.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        let laws = [
            NormalLaw::Penalty {
                k: 8e7,
                c: 300.0,
                mode: DampingMode::Floor,
            },
            NormalLaw::Penalty {
                k: 8e7,
                c: 300.0,
                mode: DampingMode::Approach,
            },
            NormalLaw::Hertz { k: 1e10, n: 1.5 },
            NormalLaw::HuntCrossleyFactor {
                k: 1e10,
                n: 1.5,
                alpha: 0.8,
            },
            NormalLaw::HuntCrossley {
                k: 1e10,
                n: 1.5,
                e: 0.7,
            },
            NormalLaw::LankaraniNikravesh {
                k: 1e10,
                n: 1.5,
                e: 0.5,
            },
            NormalLaw::Flores {
                k: 1e10,
                n: 1.5,
                e: 0.5,
            },
        ];
        for law in laws {
            for (d, r) in [(2e-6, 0.3), (5e-5, -0.1)] {
                let (_, fd, fr) = law.force(d, r, 0.4);
                let h = 1e-7 * d;
                let num_d = (law.force(d + h, r, 0.4).0 - law.force(d - h, r, 0.4).0) / (2.0 * h);
                let hr = 1e-7;
                let num_r =
                    (law.force(d, r + hr, 0.4).0 - law.force(d, r - hr, 0.4).0) / (2.0 * hr);
                // central differences: relative truncation ~ (h/d)² = 1e-14
                assert!(
                    (fd - num_d).abs() <= 1e-6 * fd.abs().max(1.0),
                    "{law:?}: {fd} vs {num_d}"
                );
                assert!(
                    (fr - num_r).abs() <= 1e-6 * fr.abs().max(1.0),
                    "{law:?}: {fr} vs {num_r}"
                );
            }
        }
    }

    #[test]
    fn hertz_constant_of_a_ball_on_a_flat() {
        // a steel ball (R = 5 mm) on a steel flat: K = (4/3) E/(2(1−ν²)) √R
        let (e, nu, r): (f64, f64, f64) = (2.1e11, 0.3, 5e-3);
        let k = hertz_constant(r, f64::INFINITY, e, nu, e, nu);
        let exact = 4.0 / 3.0 * e / (2.0 * (1.0 - nu * nu)) * r.sqrt();
        assert!((k - exact).abs() < 1e-12 * exact);
    }
}
