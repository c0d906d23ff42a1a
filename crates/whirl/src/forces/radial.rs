//! The cubic part of an isotropic radial spring (paper 002 eqs. 20–23):
//! with d = u_a − u_b (lateral, ground = 0 in a direction an end does not
//! move) and r = |d|, the shaft's restoring force on end a is
//! −(k_L + k_α r²)·d. The linear k_L·d (and the damping) is assembled into
//! K (and C) once; this element adds −k_α r² d, with Jacobian
//! ∂f_a/∂d = −k_α (r² I + 2 d dᵀ). Its potential is k_α r⁴/4, so the energy
//! balance books it as element work.

use super::{ElementOutput, ElementState, ForceElement, LateralEnds};

/// The cubic term of a radial spring between two points.
#[derive(Debug, Clone, PartialEq)]
pub struct RadialCubic {
    name: String,
    /// Ends a and b.
    ends: LateralEnds,
    /// Linear stiffness k_L, N/m (for the force output only).
    pub linear: f64,
    /// Cubic stiffness k_α, N/m³.
    pub cubic: f64,
}

impl RadialCubic {
    /// Element between ends a and b given as (y, z) DOFs, `None` where the
    /// end is held by ground.
    pub fn new(
        name: &str,
        a: [Option<usize>; 2],
        b: [Option<usize>; 2],
        linear: f64,
        cubic: f64,
    ) -> RadialCubic {
        RadialCubic {
            name: name.into(),
            ends: LateralEnds::new(a, b),
            linear,
            cubic,
        }
    }
}

impl ForceElement for RadialCubic {
    fn name(&self) -> &str {
        &self.name
    }
    fn dofs(&self) -> &[usize] {
        &self.ends.dofs
    }
    fn needs_commit(&self) -> bool {
        false
    }
    fn explicit_dependence(&self) -> super::Explicit {
        super::Explicit::StateOnly
    }
    fn eval(&self, s: &ElementState<'_>, out: &mut ElementOutput<'_>) {
        let d = self.ends.relative(s.q);
        let r2 = d[0] * d[0] + d[1] * d[1];
        let k = self.cubic;
        let fa = [-k * r2 * d[0], -k * r2 * d[1]];
        if !out.jacobians() {
            self.ends.scatter_force(fa, out);
            return;
        }
        let ja = [
            -k * (r2 + 2.0 * d[0] * d[0]),
            -k * 2.0 * d[0] * d[1],
            -k * 2.0 * d[1] * d[0],
            -k * (r2 + 2.0 * d[1] * d[1]),
        ];
        self.ends.scatter(fa, ja, out);
    }
    fn output_names(&self) -> Vec<String> {
        vec![
            format!("{}.deflection", self.name),
            format!("{}.radial_force", self.name),
        ]
    }
    /// Deflection r = |d| (m) and the radial restoring force (k_L + k_α r²)·r (N).
    fn outputs(&self, s: &ElementState<'_>, out: &mut [f64]) {
        let d = self.ends.relative(s.q);
        let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
        out[0] = r;
        out[1] = (self.linear + self.cubic * r * r) * r;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(e: &dyn ForceElement, q: &[f64], v: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let m = q.len();
        let (mut f, mut jq, mut jv) = (vec![0.0; m], vec![0.0; m * m], vec![0.0; m * m]);
        e.eval(
            &ElementState {
                t: 0.0,
                phi: 0.0,
                omega: 0.0,
                q,
                v,
            },
            &mut ElementOutput {
                f: &mut f,
                dfdq: &mut jq,
                dfdv: &mut jv,
            },
        );
        (f, jq, jv)
    }

    /// Central differences of the force against the Jacobian: truncation
    /// O(h²) of a cubic is (h/|d|)² ≈ 1e-8 relative, far below 1e-6.
    pub(crate) fn fd_check(e: &dyn ForceElement, q: &[f64], v: &[f64]) {
        let m = q.len();
        let (_, jq, jv) = eval(e, q, v);
        let scale = jq.iter().chain(&jv).fold(0.0f64, |a, b| a.max(b.abs()));
        assert!(scale > 0.0);
        for k in 0..m {
            let h = 1e-7;
            let (mut qp, mut qm, mut vp, mut vm) = (q.to_vec(), q.to_vec(), v.to_vec(), v.to_vec());
            qp[k] += h;
            qm[k] -= h;
            vp[k] += h;
            vm[k] -= h;
            let (fp, fm) = (eval(e, &qp, v).0, eval(e, &qm, v).0);
            let (gp, gm) = (eval(e, q, &vp).0, eval(e, q, &vm).0);
            for i in 0..m {
                let nq = (fp[i] - fm[i]) / (2.0 * h);
                let nv = (gp[i] - gm[i]) / (2.0 * h);
                assert!((jq[i * m + k] - nq).abs() <= 1e-6 * scale, "∂f{i}/∂q{k}");
                assert!((jv[i * m + k] - nv).abs() <= 1e-6 * scale, "∂f{i}/∂v{k}");
            }
        }
    }

    #[test]
    fn cubic_force_is_radial_with_magnitude_k_alpha_r_cubed_and_exact_jacobian() {
        // disc (0, 1) against a point that moves in z only (DOF 2): the
        // paper-002 shaft between the disc and the pedestal
        let e = RadialCubic::new("s", [Some(0), Some(1)], [None, Some(2)], 2e6, 2e10);
        let q = [3e-3, 4e-3, 1e-3]; // d = (3, 3) mm
        let (f, _, _) = eval(&e, &q, &[0.0; 3]);
        let r: f64 = (18e-6f64).sqrt();
        let mag = 2e10 * r * r * r;
        assert!((f[0].hypot(f[1]) - mag).abs() < 1e-9 * mag);
        assert!((f[0] + mag / 2f64.sqrt()).abs() < 1e-9 * mag);
        // the pedestal gets the opposite z force
        assert!((f[2] + f[1]).abs() < 1e-12 * mag);
        fd_check(&e, &q, &[0.0; 3]);
    }
}
