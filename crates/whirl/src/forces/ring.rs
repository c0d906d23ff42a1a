//! Annular contact between a rotor node and a circular stator (rigid, fixed
//! to ground, or the two DOFs of a moving stator body) with radial clearance
//! c and a linear penalty law: with the relative displacement
//! d = u_rotor − u_stator − offset, r = |d| and penetration δ = r − c,
//! f_rotor = −k δ d/r for δ > 0 (no tensile force), f_stator = −f_rotor.
//! ∂f_rotor/∂d = −k[(1 − c/r) I + (c/r) n nᵀ], n = d/r.
//!
//! Frictionless here; friction, damping and the other normal laws join in
//! the contact issue.

use super::{ElementOutput, ElementState, ForceElement};

/// Penalty ring contact.
#[derive(Debug, Clone, PartialEq)]
pub struct PenaltyRing {
    name: String,
    dofs: Vec<usize>,
    /// Radial clearance, m.
    pub clearance: f64,
    /// Contact stiffness, N/m.
    pub stiffness: f64,
    /// Offset of the stator centre from the bearing axis (y, z), m.
    pub offset: [f64; 2],
}

impl PenaltyRing {
    /// Ring fixed to ground around rotor DOFs (y, z).
    pub fn fixed(name: &str, rotor: [usize; 2], clearance: f64, stiffness: f64) -> Self {
        PenaltyRing {
            name: name.into(),
            dofs: rotor.to_vec(),
            clearance,
            stiffness,
            offset: [0.0; 2],
        }
    }

    /// Ring on a moving stator body with DOFs (y, z).
    pub fn on_body(
        name: &str,
        rotor: [usize; 2],
        stator: [usize; 2],
        clearance: f64,
        stiffness: f64,
    ) -> Self {
        PenaltyRing {
            name: name.into(),
            dofs: vec![rotor[0], rotor[1], stator[0], stator[1]],
            clearance,
            stiffness,
            offset: [0.0; 2],
        }
    }

    fn relative(&self, q: &[f64]) -> [f64; 2] {
        let mut d = [q[0] - self.offset[0], q[1] - self.offset[1]];
        if q.len() == 4 {
            d[0] -= q[2];
            d[1] -= q[3];
        }
        d
    }
}

impl ForceElement for PenaltyRing {
    fn name(&self) -> &str {
        &self.name
    }
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }
    #[allow(clippy::needless_range_loop)] // index form mirrors the block Jacobian
    fn eval(&self, s: &ElementState<'_>, out: &mut ElementOutput<'_>) {
        let d = self.relative(s.q);
        let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let delta = r - self.clearance;
        if delta <= 0.0 || r == 0.0 {
            return;
        }
        let k = self.stiffness;
        let n = [d[0] / r, d[1] / r];
        let f = [-k * delta * n[0], -k * delta * n[1]];
        let a = 1.0 - self.clearance / r;
        let b = self.clearance / r;
        let j = [
            [-k * (a + b * n[0] * n[0]), -k * b * n[0] * n[1]],
            [-k * b * n[1] * n[0], -k * (a + b * n[1] * n[1])],
        ];
        let m = self.dofs.len();
        out.f[0] = f[0];
        out.f[1] = f[1];
        for i in 0..2 {
            for l in 0..2 {
                out.dfdq[i * m + l] = j[i][l];
            }
        }
        if m == 4 {
            out.f[2] = -f[0];
            out.f[3] = -f[1];
            for i in 0..2 {
                for l in 0..2 {
                    out.dfdq[i * m + 2 + l] = -j[i][l];
                    out.dfdq[(2 + i) * m + l] = -j[i][l];
                    out.dfdq[(2 + i) * m + 2 + l] = j[i][l];
                }
            }
        }
    }
    fn output_names(&self) -> Vec<String> {
        vec![
            format!("{}.normal_force", self.name),
            format!("{}.penetration", self.name),
        ]
    }
    fn outputs(&self, s: &ElementState<'_>, out: &mut [f64]) {
        let d = self.relative(s.q);
        let delta = (d[0] * d[0] + d[1] * d[1]).sqrt() - self.clearance;
        out[0] = if delta > 0.0 {
            self.stiffness * delta
        } else {
            0.0
        };
        out[1] = delta.max(0.0);
    }
    fn max_stiffness(&self) -> f64 {
        self.stiffness
    }
    fn n_switches(&self) -> usize {
        1
    }
    /// g = |d| − c: positive in contact.
    fn switches(&self, s: &ElementState<'_>, out: &mut [f64]) {
        let d = self.relative(s.q);
        out[0] = (d[0] * d[0] + d[1] * d[1]).sqrt() - self.clearance;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_matches_finite_differences() {
        for ring in [
            PenaltyRing::fixed("r", [0, 1], 1e-3, 1e7),
            PenaltyRing::on_body("r", [0, 1], [2, 3], 1e-3, 1e7),
        ] {
            let m = ring.dofs().len();
            let q: Vec<f64> = [1.3e-3, -0.4e-3, 0.1e-3, 0.05e-3][..m].to_vec();
            let v = vec![0.0; m];
            let eval = |q: &[f64]| {
                let (mut f, mut j, mut jv) = (vec![0.0; m], vec![0.0; m * m], vec![0.0; m * m]);
                ring.eval(
                    &ElementState {
                        t: 0.0,
                        phi: 0.0,
                        omega: 0.0,
                        q,
                        v: &v,
                    },
                    &mut ElementOutput {
                        f: &mut f,
                        dfdq: &mut j,
                        dfdv: &mut jv,
                    },
                );
                (f, j)
            };
            let (f0, j0) = eval(&q);
            assert!(f0[0] < 0.0, "pushes the rotor back: {f0:?}");
            for c in 0..m {
                let h = 1e-9;
                let mut qp = q.clone();
                qp[c] += h;
                let mut qm = q.clone();
                qm[c] -= h;
                let (fp, _) = eval(&qp);
                let (fm, _) = eval(&qm);
                for r in 0..m {
                    let fd = (fp[r] - fm[r]) / (2.0 * h);
                    assert!(
                        (fd - j0[r * m + c]).abs() <= 1e-6 * 1e7,
                        "({r},{c}): {fd} vs {}",
                        j0[r * m + c]
                    );
                }
            }
        }
    }
}
