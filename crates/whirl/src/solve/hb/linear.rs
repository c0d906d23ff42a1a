//! The linear part of the harmonic balance, harmonic by harmonic through
//! the banded dynamic stiffness Z_k = Z(Ω, kω), condensed onto the
//! nonlinear DOFs: with the receptance H_k = (Z_k⁻¹)_nl,nl and the linear
//! response x_k = (Z_k⁻¹ F_k)_nl, the condensed dynamic stiffness is
//! S_k = H_k⁻¹ and the balance at the nonlinear DOFs reads
//! S_k Q_k − S_k x_k − F_nl,k = 0. The Newton system is then m(2H + 1) in
//! size whatever the model's; the full response is recovered from
//! Z_k Q_k = F_k + P F_nl,k after convergence.

use super::fourier::cos_index;
use crate::linalg::C64;
use crate::solve::unbalance::DynamicStiffness;
use crate::system::System;
use crate::SolveError;

/// One external load harmonic: complex amplitude (x = Re X e^{ikωt}) on a DOF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadHarmonic {
    /// Harmonic k of the base frequency.
    pub k: usize,
    /// Global DOF.
    pub dof: usize,
    /// Complex amplitude, N.
    pub amplitude: C64,
}

/// The condensed linear part at one (Ω, ω), and its work buffers.
pub struct Linear {
    z: DynamicStiffness,
    n: usize,
    h: usize,
    nl: Vec<usize>,
    col: Vec<C64>,
    work: Vec<C64>,
    /// H_k then S_k per harmonic (m × m, row-major), x_k per harmonic.
    hk: Vec<C64>,
    inv: Vec<C64>,
    xk: Vec<C64>,
    /// The real residual's linear part: S (block diagonal, nz × nz) and G.
    pub s: Vec<f64>,
    /// The condensed load G (nz).
    pub g: Vec<f64>,
}

impl Linear {
    /// Buffers for `sys` with nonlinear DOFs `nl`, H harmonics.
    pub fn new(sys: &System, nl: &[usize], h: usize) -> Self {
        let (n, m) = (sys.n(), nl.len());
        let nz = m * (2 * h + 1);
        let zero = C64::new(0.0, 0.0);
        Linear {
            z: DynamicStiffness::new(sys),
            n,
            h,
            nl: nl.to_vec(),
            col: vec![zero; n],
            work: vec![zero; n],
            hk: vec![zero; m * m],
            inv: vec![zero; m * m],
            xk: vec![zero; m],
            s: vec![0.0; nz * nz],
            g: vec![0.0; nz],
        }
    }

    fn factor(&mut self, spin: f64, freq: f64, k: usize) -> Result<(), SolveError> {
        if self.z.factor(spin, freq) {
            return Ok(());
        }
        Err(SolveError::Singular {
            what: format!(
                "dynamic stiffness of harmonic {k} ({freq:.6e} rad/s) at spin {:.3} rpm",
                crate::rad_s_to_rpm(spin)
            ),
            hint: if k == 0 {
                "the static stiffness is singular: a DOF without support (a free rigid-body motion) has no steady state".into()
            } else {
                "an undamped resonance at this harmonic".into()
            },
        })
    }

    /// Condense at spin Ω and base frequency ω with the load harmonics
    /// `loads`: fills [`s`](Self::s) and [`g`](Self::g).
    pub fn condense(
        &mut self,
        spin: f64,
        omega: f64,
        loads: &[LoadHarmonic],
    ) -> Result<(), SolveError> {
        let (m, h) = (self.nl.len(), self.h);
        let nz = m * (2 * h + 1);
        self.s.fill(0.0);
        self.g.fill(0.0);
        if m == 0 {
            return Ok(());
        }
        let zero = C64::new(0.0, 0.0);
        for k in 0..=h {
            self.factor(spin, k as f64 * omega, k)?;
            for i in 0..m {
                self.col.fill(zero);
                self.col[self.nl[i]] = C64::new(1.0, 0.0);
                self.z.solve(&mut self.col, &mut self.work);
                for (r, &d) in self.nl.iter().enumerate() {
                    self.hk[r * m + i] = self.col[d];
                }
            }
            self.col.fill(zero);
            for l in loads.iter().filter(|l| l.k == k) {
                self.col[l.dof] += l.amplitude;
            }
            self.z.solve(&mut self.col, &mut self.work);
            for (r, &d) in self.nl.iter().enumerate() {
                self.xk[r] = self.col[d];
            }
            if !invert(&mut self.hk, &mut self.inv, m) {
                return Err(SolveError::Singular {
                    what: format!("receptance at the nonlinear DOFs, harmonic {k}"),
                    hint: "a nonlinear DOF the linear structure does not move".into(),
                });
            }
            let s = &self.inv;
            let mut gk = [zero; 1];
            for r in 0..m {
                gk[0] = (0..m).map(|c| s[r * m + c] * self.xk[c]).sum();
                if k == 0 {
                    self.g[r] = gk[0].re;
                    for c in 0..m {
                        self.s[r * nz + c] = s[r * m + c].re;
                    }
                    continue;
                }
                let (a, b) = (cos_index(k) * m, (cos_index(k) + 1) * m);
                // R_a = S_r a + S_i b − Re G, R_b = −S_i a + S_r b + Im G
                self.g[a + r] = gk[0].re;
                self.g[b + r] = -gk[0].im;
                for c in 0..m {
                    let v = s[r * m + c];
                    self.s[(a + r) * nz + a + c] = v.re;
                    self.s[(a + r) * nz + b + c] = v.im;
                    self.s[(b + r) * nz + a + c] = -v.im;
                    self.s[(b + r) * nz + b + c] = v.re;
                }
            }
        }
        Ok(())
    }

    /// The full response's coefficients (n(2H + 1), coefficient-major: c·n
    /// + DOF) from the converged element force coefficients `fz` (m(2H + 1)).
    pub fn recover(
        &mut self,
        spin: f64,
        omega: f64,
        loads: &[LoadHarmonic],
        fz: &[f64],
        out: &mut [f64],
    ) -> Result<(), SolveError> {
        let (m, n) = (self.nl.len(), self.n);
        let zero = C64::new(0.0, 0.0);
        for k in 0..=self.h {
            self.factor(spin, k as f64 * omega, k)?;
            self.col.fill(zero);
            for l in loads.iter().filter(|l| l.k == k) {
                self.col[l.dof] += l.amplitude;
            }
            let (a, b) = if k == 0 {
                (0, 0)
            } else {
                (cos_index(k), cos_index(k) + 1)
            };
            for (i, &d) in self.nl.iter().enumerate() {
                let f = if k == 0 {
                    C64::new(fz[i], 0.0)
                } else {
                    C64::new(fz[a * m + i], -fz[b * m + i])
                };
                self.col[d] += f;
            }
            self.z.solve(&mut self.col, &mut self.work);
            for d in 0..n {
                if k == 0 {
                    out[d] = self.col[d].re;
                } else {
                    out[a * n + d] = self.col[d].re;
                    out[b * n + d] = -self.col[d].im;
                }
            }
        }
        Ok(())
    }
}

/// The inverse of the m × m complex `a` (destroyed) into `inv` by
/// Gauss–Jordan with partial pivoting (m is the handful of nonlinear DOFs;
/// no allocation). False when singular.
fn invert(a: &mut [C64], inv: &mut [C64], m: usize) -> bool {
    inv.fill(C64::new(0.0, 0.0));
    for i in 0..m {
        inv[i * m + i] = C64::new(1.0, 0.0);
    }
    for c in 0..m {
        let p = (c..m)
            .max_by(|&i, &j| a[i * m + c].norm().total_cmp(&a[j * m + c].norm()))
            .unwrap_or(c);
        let piv = a[p * m + c];
        if piv.norm() == 0.0 || !piv.norm().is_finite() {
            return false;
        }
        if p != c {
            for k in 0..m {
                a.swap(c * m + k, p * m + k);
                inv.swap(c * m + k, p * m + k);
            }
        }
        let d = C64::new(1.0, 0.0) / a[c * m + c];
        for k in 0..m {
            a[c * m + k] *= d;
            inv[c * m + k] *= d;
        }
        for r in 0..m {
            if r != c {
                let l = a[r * m + c];
                if l != C64::new(0.0, 0.0) {
                    for k in 0..m {
                        let (ack, ick) = (a[c * m + k], inv[c * m + k]);
                        a[r * m + k] -= l * ack;
                        inv[r * m + k] -= l * ick;
                    }
                }
            }
        }
    }
    true
}
