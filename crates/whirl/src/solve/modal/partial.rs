//! Partial eigensolutions for large models, in O(n·bandwidth²) time and
//! O(n·modes) memory, through the banded factorisation:
//!
//! * [`undamped_modes`] — the lowest undamped modes of the symmetric pencil
//!   (K_sym(0), M) by shift-invert Lanczos, S = (K_sym − σM)⁻¹M, self-adjoint
//!   in the M inner product; one real banded LU.
//! * [`ModalSolver::solve_arnoldi`] — the damped gyroscopic modes nearest a
//!   shift σ by shift-invert Arnoldi on the first-order form
//!   A z = λ B z, z = (x, λx), A = [0 I; −K −D], B = [I 0; 0 M]:
//!   (A − σB)⁻¹B (w₁, w₂) = (x, w₁ + σx) with
//!   x = −T(σ)⁻¹ (M w₂ + (D + σM) w₁), T(σ) = K + σD + σ²M, so one banded
//!   complex LU of the n×n quadratic pencil applies it; no 2n×2n matrix is
//!   formed. The eigenvalues are the pencil's own (λ = σ + 1/θ, residual
//!   ≤ 1e-12·|θ|), not a projection's.
//!
//! Below [`DENSE_MAX_DOFS`] the dense decompositions stay in use (they are
//! the reference and cost milliseconds there); above it no n×n dense matrix
//! is formed by the linear analyses.

use super::{is_oscillatory, make_mode, ModalResult, ModalSolver};
use crate::linalg::banded::Pencil;
use crate::linalg::krylov::{largest_eigenpairs, KrylovError, KrylovOptions};
use crate::linalg::{BandedLu, Sparse, C64};
use crate::system::System;
use crate::SolveError;
use faer::Mat;

/// Largest DOF count for which the modal analyses use dense n×n (and
/// 2n×2n) eigen-decompositions: 300 DOFs is a 75-node rotor, where the dense
/// basis takes ~30 ms and 4 MB (every shipped example, the largest being
/// the 256-DOF aero engine, stays on it). Above it every analysis uses the
/// partial solutions of this module.
pub const DENSE_MAX_DOFS: usize = 300;

/// Bytes the dense reference path ([`super::modes_dense`]) needs for `n`
/// DOFs: the n×n basis and projections (≈ 5 n² doubles) and the 2n×2n real
/// matrix with its complex eigenvectors (≈ 12·(2n)² doubles in faer's
/// workspace and output).
pub fn dense_bytes(n: usize) -> f64 {
    let n = n as f64;
    8.0 * (5.0 * n * n + 12.0 * 4.0 * n * n)
}

fn krylov_error(what: &str, e: KrylovError, n: usize) -> SolveError {
    SolveError::NoConvergence {
        what: what.into(),
        detail: match e {
            KrylovError::NoConvergence { converged } => {
                format!("{n} DOFs: not converged after the restart budget ({converged} pairs)")
            }
            KrylovError::BadNorm => format!(
                "{n} DOFs: a Krylov vector has zero or non-finite norm (every DOF needs mass or inertia)"
            ),
            KrylovError::Ritz => format!("{n} DOFs: the projected eigenproblem failed"),
        },
    }
}

/// The lowest `nb` undamped modes of (K_sym(0), M): eigenvalues ω²
/// ascending and M-orthonormal shapes (columns of an n×nb matrix).
///
/// The shift is σ = 0 (so the modes found first are the lowest); when
/// K_sym(0) is singular (rigid-body modes) a first pass at a negative shift
/// finds the lowest flexible ω², and the final pass uses σ = −ω²_f/100,
/// close enough to zero that the lowest modes stay well separated.
pub fn undamped_modes(sys: &System, nb: usize) -> Result<(Vec<f64>, Mat<f64>), SolveError> {
    let n = sys.n();
    let (ks, _) = sys.k_at(0.0).sym_skew();
    let pencil = Pencil::new(&[&sys.m, &ks], &[]);
    let mut lu = BandedLu::<f64>::new(&pencil.layout);
    pencil.fill(&mut lu, &[0.0, 1.0]);
    let (sigma, singular) = if lu.factor().is_ok() {
        (0.0, false)
    } else {
        // rigid-body modes: any negative shift makes K − σM definite; take
        // one of the size of the stiffest DOF's ω² so it factors, find the
        // flexible modes, then shift close to zero
        let rho = (0..n)
            .map(|i| ks.get(i, i) / sys.m.get(i, i).max(f64::MIN_POSITIVE))
            .filter(|r| r.is_finite() && *r > 0.0)
            .fold(0.0, f64::max)
            .max(1.0);
        (-1e-6 * rho, true)
    };
    let (mut lam, mut phi) = lanczos(sys, &pencil, &mut lu, sigma, nb)?;
    // rigid-body modes (ω² ≈ 0, whether K factored or not): their θ = 1/ω²
    // would dwarf the flexible modes' and leave those at the round-off of
    // the operator; redo close to, but below, zero
    if singular || super::rigid_body_floor(&lam) > 0.0 {
        let wf = super::first_flexible(&lam).unwrap_or(-sigma);
        let s2 = -0.01 * wf;
        (lam, phi) = lanczos(sys, &pencil, &mut lu, s2, nb)?;
        // ω² = σ + 1/θ cancels for the rigid-body modes: what is left of
        // them is round-off of σ; make them the exact zeros they are
        for l in lam.iter_mut() {
            if l.abs() <= 1e-10 * s2.abs() {
                *l = 0.0;
            }
        }
    }
    Ok((lam, phi))
}

/// One shift-invert Lanczos pass at σ: factor K_sym − σM, return ω².
fn lanczos(
    sys: &System,
    pencil: &Pencil,
    lu: &mut BandedLu<f64>,
    sigma: f64,
    nb: usize,
) -> Result<(Vec<f64>, Mat<f64>), SolveError> {
    let n = sys.n();
    pencil.fill(lu, &[-sigma, 1.0]);
    lu.factor().map_err(|_| SolveError::Singular {
        what: "stiffness matrix K − σM".into(),
        hint: "the undamped modes could not be computed: check supports and masses".into(),
    })?;
    let layout = &pencil.layout;
    let mut tmp = vec![0.0; n];
    let mut op = |x: &[f64], y: &mut [f64]| {
        sys.m.matvec(x, y);
        layout.to_solver(y, &mut tmp);
        lu.solve_in_place(&mut tmp);
        layout.from_solver(&tmp, y);
    };
    let mut bmul = |x: &[f64], y: &mut [f64]| sys.m.matvec(x, y);
    let opts = KrylovOptions::new(nb);
    let pairs = largest_eigenpairs::<f64>(n, &opts, &mut op, Some(&mut bmul))
        .map_err(|e| krylov_error("shift-invert Lanczos (undamped modes)", e, n))?;
    let mut idx: Vec<(f64, usize)> = pairs
        .values
        .iter()
        .enumerate()
        .map(|(i, t)| (sigma + 1.0 / t.re, i))
        .collect();
    idx.sort_by(|a, b| a.0.total_cmp(&b.0));
    let lam = idx.iter().map(|p| p.0).collect();
    let phi = Mat::<f64>::from_fn(n, idx.len(), |i, c| pairs.vectors[idx[c].1][i]);
    Ok((lam, phi))
}

impl ModalSolver<'_> {
    /// Modes at `speed` (rad/s) by shift-invert Arnoldi on the first-order
    /// form (module docs): the `n_modes` lowest oscillatory modes, sorted by
    /// |λ|. The shift is 0 (the modes nearest it are the lowest), or, when
    /// the model has rigid-body modes, a tenth of the lowest flexible
    /// undamped frequency below 0. Rigid-body eigenvalues (below
    /// [`super::rigid_body_floor`]) are not reported.
    pub fn solve_arnoldi(&mut self, speed: f64) -> Result<ModalResult, SolveError> {
        let sys = self.sys;
        let n = sys.n();
        // the basis gives the rigid-body floor and, for a singular T(0), the shift
        self.ensure_basis()?;
        let floor = self.rigid_floor;
        // σ = 0 unless there are rigid-body modes (T(0) singular, or nearly:
        // their θ = 1/λ would then dwarf every other and bury the flexible
        // modes in the round-off of the operator), in which case a tenth of
        // the lowest flexible frequency below 0
        let mut sigma = 0.0;
        if floor > 0.0 || self.fill(C64::new(0.0, 0.0), speed).is_err() {
            let wf = super::first_flexible(&self.basis_lambda)
                .unwrap_or(1.0)
                .sqrt();
            sigma = -0.1 * wf;
            self.fill(C64::new(sigma, 0.0), speed)
                .map_err(|_| SolveError::Singular {
                    what: format!("dynamic stiffness T(σ) at {speed} rad/s"),
                    hint: "check supports and masses".into(),
                })?;
        }
        let cs = if sys.has_speed_dependence() {
            sys.speed_dependent(speed).1
        } else {
            Sparse::zeros(n)
        };
        let s = C64::new(sigma, 0.0);
        let one = C64::new(1.0, 0.0);
        let mut nev = 2 * (self.n_modes + 2) + 4;
        loop {
            let layout = &self.pencil.layout;
            let lu = &self.lu;
            let (mut r, mut t) = (vec![C64::new(0.0, 0.0); n], vec![C64::new(0.0, 0.0); n]);
            let mut op = |z: &[C64], y: &mut [C64]| {
                let (w1, w2) = z.split_at(n);
                // r = M w₂ + (D + σM) w₁, D = C + C_s + ΩG
                sys.m.matvec(w2, &mut r);
                sys.c.matvec_add(one, w1, &mut r);
                cs.matvec_add(one, w1, &mut r);
                sys.g.matvec_add(C64::new(speed, 0.0), w1, &mut r);
                if sigma != 0.0 {
                    sys.m.matvec_add(s, w1, &mut r);
                }
                layout.to_solver(&r, &mut t);
                lu.solve_in_place(&mut t);
                let (yx, yv) = y.split_at_mut(n);
                layout.from_solver(&t, yx);
                for i in 0..n {
                    yx[i] = -yx[i];
                    yv[i] = w1[i] + s * yx[i];
                }
            };
            let opts = KrylovOptions::new(nev.min(2 * n));
            let pairs = largest_eigenpairs::<C64>(2 * n, &opts, &mut op, None)
                .map_err(|e| krylov_error("shift-invert Arnoldi (damped modes)", e, n))?;
            let mut cand: Vec<(C64, Vec<C64>, bool)> = pairs
                .values
                .iter()
                .zip(&pairs.vectors)
                .zip(&pairs.residuals)
                .map(|((th, z), r)| (s + one / th, z, *r > 1e-12 * th.norm()))
                .filter(|(l, _, _)| is_oscillatory(*l) && l.norm() > floor)
                .map(|(l, z, polish)| {
                    // the displacement part: v/λ carries the full relative
                    // accuracy (|v| = |λ||x| dominates the residual norm)
                    let x: Vec<C64> = if l.norm() >= 1.0 {
                        z[n..].iter().map(|v| v / l).collect()
                    } else {
                        z[..n].to_vec()
                    };
                    (l, x, polish)
                })
                .collect();
            if cand.len() > self.n_modes || nev >= 2 * n {
                cand.sort_by(|a, b| a.0.norm().total_cmp(&b.0.norm()));
                cand.truncate(self.n_modes);
                // each eigenvalue is polished by Newton on the full system
                // (quadratic from the Ritz value: one or two banded
                // factorisations); the Ritz vector is kept — within a cluster
                // of (near-)repeated eigenvalues Newton's vectors may
                // coincide, the Ritz vectors span the cluster
                let cand: Vec<(C64, Vec<C64>)> = cand
                    .into_iter()
                    .map(|(l, x, floor_limited)| match self.refine(speed, l, &x) {
                        // a Ritz pair that only met the residual floor has a
                        // shape no better than its value: take Newton's
                        Some((lr, xr)) if floor_limited && (lr - l).norm() <= 1e-3 * l.norm() => {
                            (lr, xr)
                        }
                        Some((lr, _)) if (lr - l).norm() <= 1e-3 * l.norm() => (lr, x),
                        _ => (l, x),
                    })
                    .collect();
                return Ok(ModalResult {
                    speed,
                    modes: cand
                        .into_iter()
                        .map(|(l, x)| make_mode(sys, l, x))
                        .collect(),
                    used_dense_fallback: false,
                });
            }
            nev *= 2;
        }
    }
}

/// Memory the available-memory check assumes when the OS does not say
/// (8 GiB).
const DEFAULT_BUDGET: f64 = 8.0 * 1024.0 * 1024.0 * 1024.0;

/// Bytes of memory this machine can give now: `MemAvailable` of
/// /proc/meminfo, or 8 GiB where that cannot be read.
pub fn available_bytes() -> f64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(DEFAULT_BUDGET, |kb| kb * 1024.0)
}

/// Bytes the partial path needs for `n_modes` modes of `sys`: the real
/// and complex banded LUs (n × (2kl + ku + 1) each, from the banded layout
/// of the assembled pattern), the undamped basis and the Krylov bases of
/// Lanczos (n, with B·V) and Arnoldi (2n, complex).
pub fn partial_bytes(sys: &System, n_modes: usize) -> f64 {
    let n = sys.n();
    let layout =
        crate::linalg::BandedLayout::for_matrices(n, &[&sys.m, &sys.c, &sys.g, &sys.k, &sys.k2]);
    let width = (2 * layout.kl + layout.ku + 1) as f64;
    let nb = super::basis_size(n_modes, n) as f64;
    let nev = (2 * (n_modes + 2) + 4) as f64;
    let ncv = (2.0 * nev + 10.0).max(30.0);
    let nf = n as f64;
    nf * width * (16.0 + 8.0)
        + nf * nb * 8.0
        + (ncv + 1.0) * nf * 16.0
        + (ncv + 1.0) * 2.0 * nf * 16.0
}

/// Check a modal request before any large allocation: at least one mode,
/// no more than the model has DOFs, and an estimated memory within what
/// the machine has (the dense path's n² above [`DENSE_MAX_DOFS`] when
/// `dense` is asked for, the partial path's otherwise). The errors name the
/// argument or field and give the estimate.
pub fn check_request(sys: &System, n_modes: usize, dense: bool) -> Result<(), SolveError> {
    let n = sys.n();
    if n_modes == 0 {
        return Err(SolveError::Argument {
            name: "modes".into(),
            reason: "must be ≥ 1".into(),
        });
    }
    if n_modes > n {
        return Err(SolveError::Argument {
            name: "modes".into(),
            reason: format!(
                "{n_modes} modes asked for, but the model has {n} DOFs (at most {n} modes)"
            ),
        });
    }
    let gib = |b: f64| b / (1024.0 * 1024.0 * 1024.0);
    let avail = available_bytes();
    let (need, field) = if dense {
        (dense_bytes(n), "dense")
    } else {
        (partial_bytes(sys, n_modes), "rotor.section.n_elements")
    };
    if need > avail {
        let reason = format!(
            "{n} DOFs need an estimated {:.1} GiB for the {} eigen-solution, more than the {:.1} GiB available{}",
            gib(need),
            if dense { "dense" } else { "banded" },
            gib(avail),
            if dense { "; leave out --dense (the partial path needs far less)" } else { "; use fewer elements or supports that keep the band narrow" }
        );
        return Err(if dense {
            SolveError::Argument {
                name: field.into(),
                reason,
            }
        } else {
            SolveError::Input(crate::InputError::field(field, reason))
        });
    }
    Ok(())
}
