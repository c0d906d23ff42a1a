//! The linear part of the harmonic balance, harmonic by harmonic through
//! the banded dynamic stiffness Z_k = Z(Ω, kω), condensed onto the
//! nonlinear DOFs: with the receptance H_k = (Z_k⁻¹)_nl,nl and the linear
//! response x_k = (Z_k⁻¹ F_k)_nl, the condensed dynamic stiffness is
//! S_k = H_k⁻¹ and the balance at the nonlinear DOFs reads
//! S_k Q_k − S_k x_k − F_nl,k = 0. The Newton system is then m(2H + 1) in
//! size whatever the model's; the full response is recovered from
//! Z_k Q_k = F_k + P F_nl,k after convergence. When every DOF is
//! nonlinear (a lumped model: the Jeffcott rotor in its ring, a Duffing
//! oscillator) S_k = Z_k and S_k x_k = F_k: the dynamic stiffness is
//! assembled directly, without factorising and inverting it.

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
    /// Its derivative in the continuation parameter λ, N per λ-unit (the
    /// unbalance's m e (rΩ)² grows with the speed; zero when unknown).
    pub rate: C64,
}

/// The condensed linear part at one (Ω, ω), and its work buffers.
pub struct Linear {
    /// Per harmonic k, Z_k factorised at the last condensation (one, for
    /// the static check, on the direct path).
    z: Vec<DynamicStiffness>,
    /// (Ω, ω) the factorisations hold.
    held: Option<(f64, f64)>,
    /// The structure's M, C, G, K_Ω² and its speed-dependent connections,
    /// for ∂Z/∂λ.
    dz: [crate::linalg::sparse::Sparse; 4],
    connections: Vec<crate::system::LinearConnection>,
    n: usize,
    h: usize,
    nl: Vec<usize>,
    col: Vec<C64>,
    work: Vec<C64>,
    /// H_k then S_k per harmonic (m × m, row-major), x_k per harmonic.
    hk: Vec<C64>,
    inv: Vec<C64>,
    xk: Vec<C64>,
    /// S_k and x_k of every harmonic (banded path), for ∂R/∂λ.
    sk: Vec<C64>,
    xks: Vec<C64>,
    /// A second global vector for ∂R/∂λ.
    col2: Vec<C64>,
    /// The real residual's linear part: S (block diagonal, nz × nz) and G.
    pub s: Vec<f64>,
    /// The condensed load G (nz).
    pub g: Vec<f64>,
    /// When every DOF is nonlinear: M, C, G, K, K₂ dense (n × n,
    /// row-major, in the nonlinear DOFs' order) and the speed-dependent
    /// connections, to assemble S_k = Z_k directly.
    direct: Option<Direct>,
}

/// See [`Linear::direct`](Linear).
struct Direct {
    mats: [Vec<f64>; 5],
    /// Global DOF → position among the nonlinear DOFs.
    pos: Vec<usize>,
    speed_dependent: Vec<crate::system::LinearConnection>,
    /// The inverse of Z₀ for the regularity check (m × m).
    check: Vec<C64>,
}

/// Every DOF nonlinear and at most this many: S_k assembled directly.
const DIRECT_MAX: usize = 64;

/// The most bytes the H + 1 factorisations kept for ∂R/∂λ may hold;
/// beyond it one is kept, refactored per harmonic, and ∂R/∂λ is left to
/// the caller's differences ([`Linear::keeps_factorisations`]).
const KEEP_MAX_BYTES: usize = 1 << 30;

impl Linear {
    /// Buffers for `sys` with nonlinear DOFs `nl`, H harmonics; with
    /// `lambda`, every harmonic's factorisation is kept for
    /// [`lambda_derivative`](Self::lambda_derivative) (within
    /// [`KEEP_MAX_BYTES`]).
    pub fn new(sys: &System, nl: &[usize], h: usize, lambda: bool) -> Self {
        let (n, m) = (sys.n(), nl.len());
        let nz = m * (2 * h + 1);
        let zero = C64::new(0.0, 0.0);
        let direct = m == n && n <= DIRECT_MAX;
        let first = DynamicStiffness::new(sys);
        let keep = lambda && !direct && (h + 1).saturating_mul(first.bytes()) <= KEEP_MAX_BYTES;
        let z = std::iter::once(first)
            .chain((0..if keep { h } else { 0 }).map(|_| DynamicStiffness::new(sys)))
            .collect();
        Linear {
            z,
            held: None,
            dz: [sys.m.clone(), sys.c.clone(), sys.g.clone(), sys.k2.clone()],
            connections: sys.speed_dependent_connections().cloned().collect(),
            n,
            h,
            nl: nl.to_vec(),
            col: vec![zero; n],
            work: vec![zero; n],
            hk: vec![zero; m * m],
            inv: vec![zero; m * m],
            xk: vec![zero; m],
            sk: vec![zero; if keep { (h + 1) * m * m } else { 0 }],
            xks: vec![zero; if keep { (h + 1) * m } else { 0 }],
            col2: vec![zero; n],
            s: vec![0.0; nz * nz],
            g: vec![0.0; nz],
            direct: direct.then(|| {
                let mut pos = vec![0; n];
                for (r, &d) in nl.iter().enumerate() {
                    pos[d] = r;
                }
                let dense = |a: &crate::linalg::sparse::Sparse| {
                    let full = a.to_dense();
                    let mut out = vec![0.0; n * n];
                    for (r, &i) in nl.iter().enumerate() {
                        for (c, &j) in nl.iter().enumerate() {
                            out[r * n + c] = full[(i, j)];
                        }
                    }
                    out
                };
                Direct {
                    mats: [
                        dense(&sys.m),
                        dense(&sys.c),
                        dense(&sys.g),
                        dense(&sys.k),
                        dense(&sys.k2),
                    ],
                    pos,
                    check: vec![zero; n * n],
                    speed_dependent: sys.speed_dependent_connections().cloned().collect(),
                }
            }),
        }
    }

    /// S_k = Z(Ω, kω) at the nonlinear DOFs into `inv` and the load
    /// harmonic there into `xk` (S_k x_k is then F_k: `xk` holds F_k),
    /// for [`Direct`]; Err when Z₀ is singular, as the factorisation's.
    fn assemble_direct(
        &mut self,
        spin: f64,
        we: f64,
        k: usize,
        loads: &[LoadHarmonic],
    ) -> Result<(), SolveError> {
        let m = self.nl.len();
        let d = self.direct.as_ref().expect("the direct path");
        let [mm, cc, gg, kk, k2] = &d.mats;
        for i in 0..m * m {
            self.inv[i] = C64::new(
                kk[i] - spin * spin * k2[i] - we * we * mm[i],
                we * (cc[i] + spin * gg[i]),
            );
        }
        for con in &d.speed_dependent {
            con.for_each_entry(spin, |i, j, kv, cv| {
                self.inv[d.pos[i] * m + d.pos[j]] += C64::new(kv, we * cv);
            });
        }
        self.xk.fill(C64::new(0.0, 0.0));
        for l in loads.iter().filter(|l| l.k == k) {
            self.xk[d.pos[l.dof]] += l.amplitude;
        }
        if k == 0 {
            // the factorisation's check, and its error: a DOF without
            // support
            self.hk.copy_from_slice(&self.inv);
            let d = self.direct.as_mut().expect("the direct path");
            if !invert(&mut self.hk, &mut d.check, m) {
                return self.factor(spin, 0.0, 0);
            }
        }
        Ok(())
    }

    /// Whether ∂(S z − G)/∂λ is available ([`lambda_derivative`]): on the
    /// direct path, or with every harmonic's factorisation kept.
    ///
    /// [`lambda_derivative`]: Self::lambda_derivative
    pub fn keeps_factorisations(&self) -> bool {
        self.direct.is_some() || self.z.len() == self.h + 1
    }

    /// The slot of Z_k's factorisation (the one slot when they are not kept).
    fn slot(&self, k: usize) -> usize {
        k.min(self.z.len() - 1)
    }

    /// Factor Z_k into its slot.
    fn factor(&mut self, spin: f64, freq: f64, k: usize) -> Result<(), SolveError> {
        let slot = self.slot(k);
        if self.z[slot].factor(spin, freq) {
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
        // (every harmonic's block of S and G is written whole below, the
        // rest of S stays zero: no zeroing)
        if m == 0 {
            return Ok(());
        }
        self.held = None;
        let zero = C64::new(0.0, 0.0);
        for k in 0..=h {
            if self.direct.is_some() {
                self.assemble_direct(spin, k as f64 * omega, k, loads)?;
                for r in 0..m {
                    fill(
                        (&mut self.s, &mut self.g),
                        (k, m),
                        r,
                        self.xk[r],
                        &self.inv[r * m..(r + 1) * m],
                    );
                }
                continue;
            }
            self.factor(spin, k as f64 * omega, k)?;
            let slot = self.slot(k);
            for i in 0..m {
                self.col.fill(zero);
                self.col[self.nl[i]] = C64::new(1.0, 0.0);
                self.z[slot].solve(&mut self.col, &mut self.work);
                for (r, &d) in self.nl.iter().enumerate() {
                    self.hk[r * m + i] = self.col[d];
                }
            }
            self.col.fill(zero);
            for l in loads.iter().filter(|l| l.k == k) {
                self.col[l.dof] += l.amplitude;
            }
            self.z[slot].solve(&mut self.col, &mut self.work);
            for (r, &d) in self.nl.iter().enumerate() {
                self.xk[r] = self.col[d];
            }
            if let Some(x) = self.xks.get_mut(k * m..(k + 1) * m) {
                x.copy_from_slice(&self.xk);
            }
            if !invert(&mut self.hk, &mut self.inv, m) {
                return Err(SolveError::Singular {
                    what: format!("receptance at the nonlinear DOFs, harmonic {k}"),
                    hint: "a nonlinear DOF the linear structure does not move".into(),
                });
            }
            if let Some(x) = self.sk.get_mut(k * m * m..(k + 1) * m * m) {
                x.copy_from_slice(&self.inv);
            }
            for r in 0..m {
                let gk = (0..m).map(|c| self.inv[r * m + c] * self.xk[c]).sum();
                fill(
                    (&mut self.s, &mut self.g),
                    (k, m),
                    r,
                    gk,
                    &self.inv[r * m..(r + 1) * m],
                );
            }
        }
        if self.direct.is_none() && self.keeps_factorisations() {
            self.held = Some((spin, omega));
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
        let held = self.held == Some((spin, omega));
        for k in 0..=self.h {
            if !held {
                self.factor(spin, k as f64 * omega, k)?;
            }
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
            let slot = self.slot(k);
            self.z[slot].solve(&mut self.col, &mut self.work);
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

impl Linear {
    /// ∂(S z − G)/∂λ into `out` (nz, the residual's layout) at the last
    /// condensation, at spin Ω and base frequency ω, for a parameter λ that
    /// moves them at rates (Ω′, ω′), with the loads' amplitudes moving at
    /// their [`LoadHarmonic::rate`]s. Per harmonic, with ρ_k = S_k(Q_k −
    /// x_k) the balance's linear part and X_k = Z_k⁻¹(F_k + Pᵀρ_k) the
    /// full response it implies (P X_k = Q_k):
    /// ∂ρ_k/∂λ = S_k P Z_k⁻¹ (∂Z_k/∂λ X_k − ∂F_k/∂λ) — two solves with the
    /// factorisation held instead of two condensations; on the direct path
    /// (S_k = Z_k) it is ∂Z_k/∂λ Q_k − ∂F_k/∂λ itself. ∂Z_k/∂λ from
    /// Z = K + K_s(Ω) − Ω²K_Ω² − ν²M + iν(C + C_s(Ω) + ΩG), ν = kω, with
    /// the speed-dependent connections' K_s′, C_s′ by central differences
    /// of their (piecewise linear) tables. Only when
    /// [`keeps_factorisations`](Self::keeps_factorisations).
    pub fn lambda_derivative(
        &mut self,
        (spin, omega): (f64, f64),
        (dspin, domega): (f64, f64),
        loads: &[LoadHarmonic],
        z: &[f64],
        out: &mut [f64],
    ) {
        let (m, h) = (self.nl.len(), self.h);
        debug_assert!(self.keeps_factorisations());
        if m == 0 {
            return;
        }
        let zero = C64::new(0.0, 0.0);
        let direct = self.direct.is_some();
        for k in 0..=h {
            let ab = (k > 0).then(|| (cos_index(k) * m, (cos_index(k) + 1) * m));
            let q = |r: usize| match ab {
                None => C64::new(z[r], 0.0),
                Some((a, b)) => C64::new(z[a + r], -z[b + r]),
            };
            // X_k, the full response, into col
            self.col.fill(zero);
            if direct {
                for (r, &d) in self.nl.iter().enumerate() {
                    self.col[d] = q(r);
                }
            } else {
                let (sk, xk) = (
                    &self.sk[k * m * m..(k + 1) * m * m],
                    &self.xks[k * m..(k + 1) * m],
                );
                for l in loads.iter().filter(|l| l.k == k) {
                    self.col[l.dof] += l.amplitude;
                }
                for (r, &d) in self.nl.iter().enumerate() {
                    let rho: C64 = (0..m).map(|c| sk[r * m + c] * (q(c) - xk[c])).sum();
                    self.col[d] += rho;
                }
                self.z[k].solve(&mut self.col, &mut self.work);
            }
            // ∂Z_k/∂λ X_k − ∂F_k/∂λ into col2
            let (nu, dnu) = (k as f64 * omega, k as f64 * domega);
            let i = C64::new(0.0, 1.0);
            self.col2.fill(zero);
            let [mm, cc, gg, k2] = &self.dz;
            let (x, w) = (&self.col, &mut self.col2);
            mm.matvec_add(C64::new(-2.0 * nu * dnu, 0.0), x, w);
            cc.matvec_add(i * dnu, x, w);
            gg.matvec_add(i * (dnu * spin + nu * dspin), x, w);
            k2.matvec_add(C64::new(-2.0 * spin * dspin, 0.0), x, w);
            let dw = 1e-6 * spin.abs().max(1.0);
            for con in &self.connections {
                con.for_each_entry(spin, |a, b, _, cv| w[a] += i * dnu * cv * x[b]);
                if dspin != 0.0 {
                    let s = dspin / (2.0 * dw);
                    con.for_each_entry(spin + dw, |a, b, kv, cv| {
                        w[a] += C64::new(kv, nu * cv) * s * x[b]
                    });
                    con.for_each_entry(spin - dw, |a, b, kv, cv| {
                        w[a] -= C64::new(kv, nu * cv) * s * x[b]
                    });
                }
            }
            for l in loads.iter().filter(|l| l.k == k) {
                w[l.dof] -= l.rate;
            }
            // ∂ρ_k/∂λ into xk
            if direct {
                for (r, &d) in self.nl.iter().enumerate() {
                    self.xk[r] = self.col2[d];
                }
            } else {
                self.z[k].solve(&mut self.col2, &mut self.work);
                let sk = &self.sk[k * m * m..(k + 1) * m * m];
                for r in 0..m {
                    self.xk[r] = (0..m).map(|c| sk[r * m + c] * self.col2[self.nl[c]]).sum();
                }
            }
            for r in 0..m {
                match ab {
                    None => out[r] = self.xk[r].re,
                    Some((a, b)) => {
                        out[a + r] = self.xk[r].re;
                        out[b + r] = -self.xk[r].im;
                    }
                }
            }
        }
    }
}

/// Row r of harmonic k's block of the real residual's S (nz × nz) and G
/// from the complex S_k row `srow` and G_k = (S_k x_k)_r:
/// R_a = S_r a + S_i b − Re G, R_b = −S_i a + S_r b + Im G (k = 0: the
/// real parts).
fn fill(
    (sm, g): (&mut [f64], &mut [f64]),
    (k, m): (usize, usize),
    r: usize,
    gk: C64,
    srow: &[C64],
) {
    let nz = g.len();
    if k == 0 {
        g[r] = gk.re;
        for (c, v) in srow.iter().enumerate() {
            sm[r * nz + c] = v.re;
        }
        return;
    }
    let (a, b) = (cos_index(k) * m, (cos_index(k) + 1) * m);
    g[a + r] = gk.re;
    g[b + r] = -gk.im;
    for (c, v) in srow.iter().enumerate() {
        sm[(a + r) * nz + a + c] = v.re;
        sm[(a + r) * nz + b + c] = v.im;
        sm[(b + r) * nz + a + c] = -v.im;
        sm[(b + r) * nz + b + c] = v.re;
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
