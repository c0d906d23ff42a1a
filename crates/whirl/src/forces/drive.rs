//! The non-ideal drive (`[drive]`, issue 8): the spin angle φ of the
//! reference rotor is a DOF (label `spin`, inertia J in the system's M),
//! driven by the motor torque T(φ̇) against a constant load torque T_L and a
//! viscous drive-line torque c_φ φ̇, and coupled to the lateral motion by
//! the unbalances.
//!
//! An unbalance m·e at angle rφ + β (r the speed ratio of its rotor) on the
//! point (y, z) adds to the kinetic energy
//! T_u = m e r φ̇ (−sin(rφ + β) ẏ + cos(rφ + β) ż) (+ ½ m e² r² φ̇², part of J),
//! so Lagrange's equations give
//! - a mass coupling between φ and (y, z): M_e[φ][y] = −m e r sin(rφ + β),
//!   M_e[φ][z] = m e r cos(rφ + β) (symmetric; it varies with φ, so the
//!   element declares [`ForceElement::has_mass`]),
//! - the centrifugal force m e r² φ̇² (cos(rφ + β), sin(rφ + β)) on (y, z),
//! - and no velocity term in the φ equation (the ones from d/dt ∂T/∂φ̇ and
//!   ∂T/∂φ cancel).
//!
//! With the imposed-speed unbalance force m e (rΩ)²(cos, sin) + m e rΩ̇(−sin, cos)
//! the mass coupling is what the Ω̇ term becomes when φ̈ is unknown; and the
//! φ equation gets the reaction torque m e r (−sin ÿ + cos z̈), which the
//! lateral motion exerts on the spin. The gyroscopic forces −φ̇G q̇ and the
//! contacts' friction torques on φ are applied by the integrators and the
//! contact elements (they read the spin from the state).

use super::{ElementOutput, ElementState, ForceElement};
use crate::model::drive::Motor;

/// One unbalance on the drive's spin: m·e, phase β, speed ratio r and the
/// local positions of its y and z DOFs.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveUnbalance {
    /// m·e, kg·m.
    pub me: f64,
    /// Phase β, rad.
    pub phase: f64,
    /// Speed ratio r of its rotor.
    pub ratio: f64,
    /// Local index of the y DOF in the element's DOF list.
    pub y: usize,
    /// Local index of the z DOF.
    pub z: usize,
}

/// The drive as a force element on [spin, unbalance DOFs…].
#[derive(Debug, Clone)]
pub struct DriveElement {
    name: String,
    dofs: Vec<usize>,
    motor: Motor,
    load_torque: f64,
    viscous: f64,
    unbalances: Vec<DriveUnbalance>,
}

impl DriveElement {
    /// A drive on global DOF `spin`; `unbalances` as (m·e, phase, ratio,
    /// global y, global z).
    pub fn new(
        spin: usize,
        motor: Motor,
        load_torque: f64,
        viscous: f64,
        unbalances: &[(f64, f64, f64, usize, usize)],
    ) -> Self {
        let mut dofs = vec![spin];
        let local = |d: usize, dofs: &mut Vec<usize>| match dofs.iter().position(|&x| x == d) {
            Some(k) => k,
            None => {
                dofs.push(d);
                dofs.len() - 1
            }
        };
        let unbalances = unbalances
            .iter()
            .map(|&(me, phase, ratio, y, z)| DriveUnbalance {
                me,
                phase,
                ratio,
                y: local(y, &mut dofs),
                z: local(z, &mut dofs),
            })
            .collect();
        DriveElement {
            name: "drive".into(),
            dofs,
            motor,
            load_torque,
            viscous,
            unbalances,
        }
    }

    /// Motor torque at spin speed `w`, N·m.
    pub fn motor_torque(&self, w: f64) -> f64 {
        self.motor.torque(w).0
    }
}

impl ForceElement for DriveElement {
    fn name(&self) -> &str {
        &self.name
    }

    fn dofs(&self) -> &[usize] {
        &self.dofs
    }
    fn needs_commit(&self) -> bool {
        false
    }

    fn eval(&self, s: &ElementState<'_>, out: &mut ElementOutput<'_>) {
        let k = self.dofs.len();
        let (phi, w) = (s.q[0], s.v[0]);
        let (t, dt) = self.motor.torque(w);
        let jac = out.jacobians();
        out.f[0] += t - self.load_torque - self.viscous * w;
        if jac {
            out.dfdv[0] += dt - self.viscous;
        }
        for u in &self.unbalances {
            // memoised: the explicit right-hand side asks for the force and
            // then the mass at the same state, which share one sin_cos
            let (sn, cs) = super::spin::sin_cos(u.ratio * phi + u.phase);
            let a = u.me * u.ratio * u.ratio;
            // centrifugal m e r² φ̇² (cos, sin) and its Jacobians
            out.f[u.y] += a * w * w * cs;
            out.f[u.z] += a * w * w * sn;
            if !jac {
                continue;
            }
            out.dfdq[u.y * k] += -a * w * w * sn * u.ratio;
            out.dfdq[u.z * k] += a * w * w * cs * u.ratio;
            out.dfdv[u.y * k] += 2.0 * a * w * cs;
            out.dfdv[u.z * k] += 2.0 * a * w * sn;
        }
    }

    fn has_mass(&self) -> bool {
        !self.unbalances.is_empty()
    }

    fn periodic_limit(&self, _turns: f64) -> Option<String> {
        Some("a non-ideal drive's spin is a state, not a given speed".into())
    }

    fn mass(&self, s: &ElementState<'_>, out: &mut [f64]) {
        let k = self.dofs.len();
        let phi = s.q[0];
        for u in &self.unbalances {
            let (sn, cs) = super::spin::sin_cos(u.ratio * phi + u.phase);
            let a = u.me * u.ratio;
            out[u.y] += -a * sn;
            out[u.y * k] += -a * sn;
            out[u.z] += a * cs;
            out[u.z * k] += a * cs;
        }
    }

    /// ∂(M_e a)/∂φ, the only non-zero column (M_e turns with φ):
    /// rows y, z: −m e r² (cos, sin)(rφ + β) a_φ; row φ:
    /// −m e r² (cos a_y + sin a_z).
    fn mass_jacobian(&self, s: &ElementState<'_>, acc: &[f64], out: &mut [f64]) {
        let k = self.dofs.len();
        let phi = s.q[0];
        for u in &self.unbalances {
            let (sn, cs) = (u.ratio * phi + u.phase).sin_cos();
            let a = u.me * u.ratio * u.ratio;
            out[0] -= a * (cs * acc[u.y] + sn * acc[u.z]);
            out[u.y * k] -= a * cs * acc[0];
            out[u.z * k] -= a * sn * acc[0];
        }
    }

    fn output_names(&self) -> Vec<String> {
        vec![
            format!("{}.spin_speed", self.name),
            format!("{}.motor_torque", self.name),
        ]
    }

    fn outputs(&self, s: &ElementState<'_>, out: &mut [f64]) {
        out[0] = s.v[0];
        out[1] = self.motor_torque(s.v[0]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn element() -> DriveElement {
        with_motor(Motor::Linear {
            stall_torque: 0.5,
            no_load_speed: 100.0,
        })
    }

    fn with_motor(motor: Motor) -> DriveElement {
        DriveElement::new(
            0,
            motor,
            0.02,
            1e-3,
            &[(2e-4, 0.3, 1.0, 1, 2), (1e-4, -1.0, 2.0, 3, 4)],
        )
    }

    fn eval(e: &DriveElement, q: &[f64], v: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let k = e.dofs().len();
        let (mut f, mut jq, mut jv) = (vec![0.0; k], vec![0.0; k * k], vec![0.0; k * k]);
        let s = ElementState {
            t: 0.0,
            phi: 0.0,
            omega: 0.0,
            q,
            v,
        };
        e.eval(
            &s,
            &mut ElementOutput {
                f: &mut f,
                dfdq: &mut jq,
                dfdv: &mut jv,
            },
        );
        (f, jq, jv)
    }

    /// Every motor curve (dT/dφ̇), the viscous torque and the unbalances'
    /// centrifugal force (∂/∂φ, ∂/∂φ̇) against central differences (steps
    /// 1e-7 rad, 1e-6 rad/s: truncation ~h²|f'''| and round-off ε|f|/h are
    /// both below 1e-9 of these entries, the tolerance 1e-6 relative).
    #[test]
    fn jacobians_match_finite_differences() {
        for motor in [
            Motor::Linear {
                stall_torque: 0.5,
                no_load_speed: 100.0,
            },
            Motor::Polynomial {
                coefficients: vec![290.65, -5.608, 0.177, -0.002441],
                scale: 0.952,
                unit: 1e-3,
            },
            Motor::Table {
                speed: vec![0.0, 30.0, 60.0],
                torque: vec![1.0, 0.8, 0.1],
            },
            Motor::Constant { torque: 0.3 },
        ] {
            jacobians_match_for(&with_motor(motor));
        }
    }

    /// ∂(M_e(q) a)/∂q against central differences of M_e(q) a (step 1e-6
    /// rad; M_e is a sine of φ, so truncation is ~1e-12 relative).
    #[test]
    fn mass_jacobian_matches_finite_differences() {
        let e = element();
        let k = e.dofs().len();
        let q = [0.7, 1e-4, -2e-4, 3e-5, 1e-5];
        let v = [42.0, 1e-2, 3e-3, -1e-2, 2e-3];
        let acc = [3.0, -20.0, 5.0, 12.0, -7.0];
        let prod = |q: &[f64]| {
            let mut m = vec![0.0; k * k];
            let s = ElementState {
                t: 0.0,
                phi: 0.0,
                omega: 0.0,
                q,
                v: &v,
            };
            e.mass(&s, &mut m);
            (0..k)
                .map(|i| (0..k).map(|j| m[i * k + j] * acc[j]).sum::<f64>())
                .collect::<Vec<_>>()
        };
        let mut jac = vec![0.0; k * k];
        e.mass_jacobian(
            &ElementState {
                t: 0.0,
                phi: 0.0,
                omega: 0.0,
                q: &q,
                v: &v,
            },
            &acc,
            &mut jac,
        );
        let big = jac.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(big > 0.0);
        for j in 0..k {
            let h = 1e-6;
            let (mut a, mut b) = (q.to_vec(), q.to_vec());
            a[j] += h;
            b[j] -= h;
            let (fa, fb) = (prod(&a), prod(&b));
            for i in 0..k {
                let fd = (fa[i] - fb[i]) / (2.0 * h);
                assert!(
                    (fd - jac[i * k + j]).abs() <= 1e-9 * big,
                    "d(M_e a){i}/d q{j}: {} vs {fd}",
                    jac[i * k + j]
                );
            }
        }
    }

    fn jacobians_match_for(e: &DriveElement) {
        let e = e.clone();
        let q = [0.7, 1e-4, -2e-4, 3e-5, 1e-5];
        let v = [42.0, 1e-2, 3e-3, -1e-2, 2e-3];
        let k = q.len();
        let (_, jq, jv) = eval(&e, &q, &v);
        for j in 0..k {
            for (x, jac, h) in [(&q, &jq, 1e-7), (&v, &jv, 1e-6)] {
                let (mut a, mut b) = (x.to_vec(), x.to_vec());
                a[j] += h;
                b[j] -= h;
                let (fa, fb) = if std::ptr::eq(x, &q) {
                    (eval(&e, &a, &v).0, eval(&e, &b, &v).0)
                } else {
                    (eval(&e, &q, &a).0, eval(&e, &q, &b).0)
                };
                for i in 0..k {
                    let fd = (fa[i] - fb[i]) / (2.0 * h);
                    let an = jac[i * k + j];
                    assert!(
                        (fd - an).abs() <= 1e-6 * (1.0 + an.abs()),
                        "d f{i}/d x{j}: {an} vs {fd}"
                    );
                }
            }
        }
    }

    /// The mass coupling is the Lagrangian's: with M_e and the centrifugal
    /// force, m e r (−sin, cos) φ̈ + m e r² φ̇² (cos, sin) is the second
    /// derivative of the unbalance position e(cos, sin)(rφ + β) times m.
    #[test]
    fn mass_coupling_and_forces_are_the_unbalance_acceleration() {
        let e = element();
        let k = e.dofs().len();
        let (phi, w, wd) = (0.4, 30.0, 7.0);
        let q = [phi, 0.0, 0.0, 0.0, 0.0];
        let v = [w, 0.0, 0.0, 0.0, 0.0];
        let mut m = vec![0.0; k * k];
        let s = ElementState {
            t: 0.0,
            phi: 0.0,
            omega: 0.0,
            q: &q,
            v: &v,
        };
        e.mass(&s, &mut m);
        let (f, _, _) = eval(&e, &q, &v);
        for (u, (me, beta, r)) in e
            .unbalances
            .iter()
            .zip([(2e-4, 0.3, 1.0), (1e-4, -1.0, 2.0)])
        {
            // force on the structure = −(m_u × acceleration of the unbalance
            // relative to the point): m e d²/dt²(cos θ, sin θ), θ = rφ + β
            let th = r * phi + beta;
            let (thd, thdd) = (r * w, r * wd);
            let acc = [
                -thdd * th.sin() - thd * thd * th.cos(),
                thdd * th.cos() - thd * thd * th.sin(),
            ];
            for (dir, idx) in [(0, u.y), (1, u.z)] {
                // −M_e[idx][φ] φ̈ + f[idx] = −m e acc
                let lhs = -m[idx * k] * wd + f[idx];
                assert!(
                    (lhs + me * acc[dir]).abs() < 1e-15,
                    "{lhs} vs {}",
                    -me * acc[dir]
                );
            }
        }
        // symmetric
        for i in 0..k {
            for j in 0..k {
                assert_eq!(m[i * k + j], m[j * k + i]);
            }
        }
    }
}
