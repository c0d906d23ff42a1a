//! Modal analysis at a spin speed: complex eigenvalues of
//! (λ²M + λ(C + C_s(Ω) + ΩG) + K + K_s(Ω)) x = 0, natural and damped
//! frequencies, damping ratios, log decrements, whirl direction, mode shapes.
//!
//! Three paths:
//! * [`modes_dense`] — the reference: dense eigen-decomposition of the 2n×2n
//!   first-order matrix. ~10–20 ms for 100 DOFs; O(n³) time and O(n²)
//!   memory, so refused above [`partial::dense_bytes`]' budget.
//! * [`ModalSolver::solve_arnoldi`] ([`partial`]) — shift-invert Arnoldi on
//!   the first-order form through one banded complex LU of the quadratic
//!   pencil: what [`modes`] uses above [`partial::DENSE_MAX_DOFS`].
//! * [`ModalSolver`] — the fast path used by Campbell diagrams and critical
//!   speeds: a basis of undamped non-rotating modes is computed once (dense
//!   up to [`partial::DENSE_MAX_DOFS`], shift-invert Lanczos above); at each
//!   speed the small projected first-order problem gives starting values,
//!   and each reported mode is then converged on the *full* banded system by
//!   Newton's method for nonlinear eigenproblems (T(λ)u = T'(λ)x,
//!   λ ← λ − 1/(vᴴu)), one banded complex LU per iteration, quadratic
//!   convergence. The result is exact to round-off, not a truncation; if the
//!   iteration fails or two starts converge to one eigenvalue the solver
//!   falls back to the dense path for that speed (to Arnoldi above
//!   [`partial::DENSE_MAX_DOFS`]).
//!
//! ```
//! use std::f64::consts::PI;
//! // a steel shaft on near-rigid supports, i.e. pinned–pinned: its first
//! // bending frequency is f₁ = (π/2L²)√(EI/ρA) = 161.3 Hz
//! let src = r#"
//! [[material]]
//! name = "steel"
//! density = 7850.0
//! youngs_modulus = 2.07e11
//! poisson_ratio = 0.3
//! [[rotor]]
//! material = "steel"
//! shear_deformation = false
//! [[rotor.section]]
//! length = 0.5
//! outer_diameter = 0.02
//! n_elements = 10
//! [[bearing]]
//! node = 1
//! kyy = 1e12
//! kzz = 1e12
//! [[bearing]]
//! node = 11
//! kyy = 1e12
//! kzz = 1e12
//! "#;
//! let model = whirl::model::Model::from_toml_str(src, "beam.toml").unwrap();
//! let system = whirl::build_system(&model).unwrap();
//! let modes = whirl::solve::modal::modes(&system, 0.0, 2).unwrap();
//! let (l, d, e, rho) = (0.5f64, 0.02f64, 2.07e11, 7850.0);
//! let (i, a) = (PI * d.powi(4) / 64.0, PI * d * d / 4.0);
//! let f1 = PI / (2.0 * l * l) * (e * i / (rho * a)).sqrt();
//! let f = modes.modes[0].natural_frequency_hz;
//! // 0.5 %: ten elements (discretisation error ~1e-5), supports 1.6e6
//! // times the shaft's stiffness, and the sections' rotary inertia that
//! // the Euler–Bernoulli value leaves out (≈ (π r_g/L)²/2 ≈ 5e-4 lower)
//! assert!((f - f1).abs() < 5e-3 * f1, "{f} Hz vs {f1} Hz");
//! ```

pub mod partial;

use crate::linalg::banded::Pencil;
use crate::linalg::dense::{real_eigen, sym_generalized_eigen};
use crate::linalg::{BandedLu, Sparse, C64};
use crate::system::System;
use crate::SolveError;
use faer::Mat;
use serde::Serialize;
use std::f64::consts::PI;

/// Direction of a mode's whirl, judged from the orbits of all rotor nodes
/// that move: `forward` (same sense as the spin), `backward`, `mixed` (some
/// nodes each way), `planar` (straight-line orbits, e.g. at rest on
/// anisotropic supports) or `unknown` (a lumped model with no lateral
/// (y, z) pair of coordinates to judge an orbit from).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Whirl {
    /// Forward whirl.
    Forward,
    /// Backward whirl.
    Backward,
    /// Nodes whirl in different directions.
    Mixed,
    /// Straight-line orbits.
    Planar,
    /// No (y, z) pair of coordinates to judge from.
    Unknown,
}

impl Whirl {
    /// Lowercase name.
    pub fn as_str(&self) -> &'static str {
        match self {
            Whirl::Forward => "forward",
            Whirl::Backward => "backward",
            Whirl::Mixed => "mixed",
            Whirl::Planar => "planar",
            Whirl::Unknown => "unknown",
        }
    }
}

/// One mode.
#[derive(Debug, Clone, Serialize)]
pub struct Mode {
    /// Undamped-equivalent natural frequency |λ|/2π, Hz.
    pub natural_frequency_hz: f64,
    /// Damped frequency Im λ/2π, Hz.
    pub damped_frequency_hz: f64,
    /// Damping ratio −Re λ/|λ|.
    pub damping_ratio: f64,
    /// Logarithmic decrement −2π Re λ/Im λ.
    pub log_dec: f64,
    /// Whirl direction.
    pub whirl: Whirl,
    /// Share of forward-whirl amplitude (Σ|a_f|² / Σ(|a_f|² + |a_b|²) over rotor nodes).
    pub forward_fraction: f64,
    /// Eigenvalue (re, im), 1/s.
    #[serde(skip)]
    pub eigenvalue: C64,
    /// Mode shape on all DOFs (largest translation scaled to 1).
    #[serde(skip)]
    pub shape: Vec<C64>,
}

/// Modes at one speed.
#[derive(Debug, Clone, Serialize)]
pub struct ModalResult {
    /// Spin speed, rad/s.
    pub speed: f64,
    /// Modes sorted by natural frequency.
    pub modes: Vec<Mode>,
    /// True when the fast path fell back to the dense solver.
    #[serde(skip)]
    pub used_dense_fallback: bool,
}

/// Damping ratio from which a mode counts as overdamped and is not reported.
pub const OVERDAMPED_ZETA: f64 = 0.999;

/// Whether an eigenvalue is a reported oscillatory mode: Im λ > 0 and
/// damping ratio ζ = −Re λ/|λ| below [`OVERDAMPED_ZETA`]. Overdamped modes
/// give real pairs, which round-off and weak gyroscopic coupling turn into
/// ill-conditioned clusters of nearly real complex pairs (seen at ~1.7 kHz
/// in the two-disk rotor with Rayleigh damping); they carry no whirl
/// frequency and are left out.
pub fn is_oscillatory(l: C64) -> bool {
    let lim = (1.0 - OVERDAMPED_ZETA * OVERDAMPED_ZETA).sqrt();
    l.im > lim * l.norm() && l.im.is_finite()
}

/// Size of the undamped basis behind `n_modes` reported modes (the guard
/// set that keeps the projected starts good for heavily damped modes).
pub fn basis_size(n_modes: usize, n: usize) -> usize {
    (2 * n_modes + 8).min(n)
}

/// ω² (rad²/s²) at or below which an undamped mode is a rigid-body mode:
/// ω ≤ 1e-3 rad/s, a period of 1.7 hours. A physical floor, not a relative
/// one: a cantilever rig's 14.7 rad/s mode sits 1e11 below its stiffest
/// basis mode in ω² and is no rigid-body mode, while round-off leaves true
/// rigid-body modes at ~1e-4 rad/s.
pub const RIGID_BODY_OMEGA2: f64 = 1e-6;

/// Below this |λ| (rad/s) an eigenvalue is a rigid-body mode, not a
/// vibration: 1e-3 of the lowest flexible undamped frequency when the
/// undamped basis `lam` (ω², ascending, the [`basis_size`] lowest) has
/// modes below [`RIGID_BODY_OMEGA2`], else 0. Rigid-body eigenvalues are 0
/// exactly; a decomposition returns them as round-off with arbitrary
/// damping ratios, which no path may report as modes. A basis of
/// rigid-body modes only gives an infinite floor: such a model has no
/// vibration modes.
pub fn rigid_body_floor(lam: &[f64]) -> f64 {
    // A physical floor, not one relative to the basis' spread: the
    // Jeffcott-in-a-ring example's 15.5 Hz modes sit 1e-14 below its
    // contact-stiff modes in ω², the paper 004 rig's 14.7 rad/s mode 1e-11
    // below its stiffest; neither is a rigid-body mode
    if lam.first().is_none_or(|&l| l > RIGID_BODY_OMEGA2) {
        return 0.0;
    }
    first_flexible(lam).map_or(f64::INFINITY, |l| 1e-3 * l.sqrt())
}

/// The lowest ω² of `lam` (ascending) above [`RIGID_BODY_OMEGA2`]: the
/// first flexible mode.
pub(crate) fn first_flexible(lam: &[f64]) -> Option<f64> {
    lam.iter().copied().find(|&l| l > RIGID_BODY_OMEGA2)
}

/// Reference modal analysis: dense first-order eigenproblem. Returns the
/// `n_modes` lowest oscillatory modes (Im λ > 0).
///
/// Dense n×n and 2n×2n matrices, O(n³) time: the library calls this only at
/// or below [`partial::DENSE_MAX_DOFS`] (the fast path's fallback) and as
/// the test reference; `whirl modal --dense` checks its memory first
/// ([`partial::check_request`]).
pub fn modes_dense(sys: &System, speed: f64, n_modes: usize) -> Result<ModalResult, SolveError> {
    let n = sys.n();
    // Work in the coordinates of all n undamped modes of (K_sym(0), M): an
    // exact change of basis (not a truncation) that balances the first-order
    // matrix — with very stiff supports M⁻¹K spans many decades and a direct
    // dense eigen-solve loses the low modes' accuracy.
    let k = sys.k_at(speed).to_dense();
    let d = sys.d_at(speed).to_dense();
    let (lam, phi) = full_modal_basis(sys)?;
    let floor = rigid_body_floor(&lam[..basis_size(n_modes, n)]);
    let kt = phi.transpose() * &k * &phi;
    let dt = phi.transpose() * &d * &phi;
    // State (η, W⁻¹η̇) with W = diag(ω_i): a similarity transform that
    // brings entries from ω² down to ω, so the low eigenvalues keep ~1e-13
    // relative accuracy even next to very stiff supports.
    let wv: Vec<f64> = lam
        .iter()
        .map(|&l| if l > 0.0 { l.sqrt() } else { 1.0 })
        .collect();
    let mut a = Mat::<f64>::zeros(2 * n, 2 * n);
    for i in 0..n {
        a[(i, n + i)] = wv[i];
        for j in 0..n {
            a[(n + i, j)] = -kt[(i, j)] / wv[i];
            a[(n + i, n + j)] = -dt[(i, j)] * wv[j] / wv[i];
        }
    }
    let (vals, vecs) = real_eigen(&a).map_err(|_| SolveError::NoConvergence {
        what: "dense eigen-solver".into(),
        detail: format!("{} DOFs at {speed} rad/s", n),
    })?;
    let mut cand: Vec<(C64, Vec<C64>)> = vals
        .iter()
        .enumerate()
        .filter(|(_, l)| is_oscillatory(**l) && l.norm() > floor)
        .map(|(c, l)| {
            let x = (0..n)
                .map(|i| (0..n).map(|p| vecs[(p, c)] * phi[(i, p)]).sum::<C64>())
                .collect();
            (*l, x)
        })
        .collect();
    cand.sort_by(|a, b| a.0.norm().total_cmp(&b.0.norm()));
    cand.truncate(n_modes);
    Ok(ModalResult {
        speed,
        modes: cand
            .into_iter()
            .map(|(l, x)| make_mode(sys, l, x))
            .collect(),
        used_dense_fallback: false,
    })
}

/// All undamped modes of the symmetric part of K(0) with M, M-orthonormal.
/// Dense (O(n³)): used at or below [`partial::DENSE_MAX_DOFS`] only, and by
/// the reference [`modes_dense`].
fn full_modal_basis(sys: &System) -> Result<(Vec<f64>, Mat<f64>), SolveError> {
    let n = sys.n();
    let k0 = sys.k_at(0.0).to_dense();
    let mut ks = k0.clone();
    for i in 0..n {
        for j in 0..n {
            ks[(i, j)] = 0.5 * (k0[(i, j)] + k0[(j, i)]);
        }
    }
    sym_generalized_eigen(&ks, &sys.m.to_dense()).map_err(|_| SolveError::Singular {
        what: "mass matrix".into(),
        hint: "every DOF needs mass or inertia (check disks/bodies)".into(),
    })
}

/// Modal analysis through the fast path (see module docs): projection on
/// the undamped basis and Newton refinement on the full banded system, with
/// the dense path (shift-invert Arnoldi above [`partial::DENSE_MAX_DOFS`])
/// as the fallback.
pub fn modes(sys: &System, speed: f64, n_modes: usize) -> Result<ModalResult, SolveError> {
    ModalSolver::new(sys, n_modes)?.solve(speed)
}

/// Where the undamped modal basis of a [`ModalSolver`] comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BasisMethod {
    /// Dense up to [`partial::DENSE_MAX_DOFS`], Lanczos above.
    Auto,
    /// All n modes by the dense symmetric eigen-decomposition (O(n³)).
    Dense,
    /// The lowest modes by shift-invert Lanczos ([`partial::undamped_modes`]);
    /// dense when the basis would be the whole space.
    Lanczos,
}

/// Build a [`Mode`] from an eigenpair: normalise and classify.
pub fn make_mode(sys: &System, lambda: C64, mut x: Vec<C64>) -> Mode {
    // scale so the largest translation is 1 + 0i
    let mut best = (0usize, 0.0);
    for (i, v) in x.iter().enumerate() {
        if sys.dofs.is_translation(i) && v.norm() > best.1 {
            best = (i, v.norm());
        }
    }
    if best.1 > 0.0 {
        let s = x[best.0];
        x.iter_mut().for_each(|v| *v /= s);
    }
    let (whirl, forward_fraction) = classify_whirl(sys, &x);
    let wn = lambda.norm();
    Mode {
        natural_frequency_hz: wn / (2.0 * PI),
        damped_frequency_hz: lambda.im / (2.0 * PI),
        damping_ratio: if wn > 0.0 { -lambda.re / wn } else { 0.0 },
        log_dec: if lambda.im != 0.0 {
            -2.0 * PI * lambda.re / lambda.im
        } else {
            f64::INFINITY
        },
        whirl,
        forward_fraction,
        eigenvalue: lambda,
        shape: x,
    }
}

/// Whirl direction of a complex mode shape (λ with Im > 0): at each rotor
/// node y + iz = a_f e^{iωt} + a_b e^{−iωt} with |a_f| = |Y + iZ|/2,
/// |a_b| = |Y − iZ|/2. A lumped model without FE rotors is classified by
/// its `[[body]]` points (y, z) and its `[[dof]]` pairs ([`lumped_pairs`])
/// instead; a model with none of them is `unknown`.
pub fn classify_whirl(sys: &System, x: &[C64]) -> (Whirl, f64) {
    let i = C64::new(0.0, 1.0);
    let d = &sys.dofs;
    let mut points = Vec::new();
    for r in 0..d.rotor_nodes.len() {
        for node in 1..=d.rotor_nodes[r] {
            points.push((d.rotor_dof(r, node, 0), d.rotor_dof(r, node, 1)));
        }
    }
    if points.is_empty() {
        for b in (0..d.body_names.len()).filter(|&b| !d.axial[b]) {
            points.push((d.body_dof(b, 0), d.body_dof(b, 1)));
        }
        points.extend(lumped_pairs(d));
    }
    if points.is_empty() {
        return (Whirl::Unknown, 0.5);
    }
    let per_node: Vec<(f64, f64)> = points
        .iter()
        .map(|&(py, pz)| {
            let (y, z) = (x[py], x[pz]);
            ((y + i * z).norm(), (y - i * z).norm())
        })
        .collect();
    let rmax = per_node.iter().fold(0.0f64, |m, &(f, b)| m.max(f + b));
    let (mut nf, mut nb, mut ef, mut eb) = (0, 0, 0.0, 0.0);
    for &(f, b) in &per_node {
        if f + b <= 1e-3 * rmax {
            continue;
        }
        ef += f * f;
        eb += b * b;
        let s = (f - b) / (f + b);
        if s > 1e-3 {
            nf += 1;
        } else if s < -1e-3 {
            nb += 1;
        }
    }
    let frac = if ef + eb > 0.0 { ef / (ef + eb) } else { 0.5 };
    let w = match (nf > 0, nb > 0) {
        (true, true) => Whirl::Mixed,
        (true, false) => Whirl::Forward,
        (false, true) => Whirl::Backward,
        (false, false) => Whirl::Planar,
    };
    (w, frac)
}

/// The (y, z) pairs of a lumped model's `[[dof]]`s declared with a
/// `direction`: a y DOF pairs with the z DOF of the same name stem (the
/// name without its last character and a `_`/`.`/`-` before it:
/// `support_y` with `support_z`); left-over y and z DOFs pair in
/// declaration order when as many of each remain.
pub fn lumped_pairs(d: &crate::system::DofMap) -> Vec<(usize, usize)> {
    let stem = |k: usize| {
        let n = &d.scalar_names[k];
        let mut c = n.chars();
        c.next_back();
        c.as_str().trim_end_matches(['_', '.', '-']).to_string()
    };
    let of = |dir: usize| -> Vec<usize> {
        (0..d.scalar_names.len())
            .filter(|&k| d.scalar_dirs[k] == Some(dir))
            .collect()
    };
    let (mut ys, mut zs) = (of(0), of(1));
    let mut pairs = Vec::new();
    ys.retain(|&y| match zs.iter().position(|&z| stem(z) == stem(y)) {
        Some(j) => {
            pairs.push((d.scalar_dof(y), d.scalar_dof(zs.remove(j))));
            false
        }
        None => true,
    });
    if ys.len() == zs.len() {
        pairs.extend(
            ys.iter()
                .zip(&zs)
                .map(|(&y, &z)| (d.scalar_dof(y), d.scalar_dof(z))),
        );
    }
    pairs
}

/// Reusable fast modal solver (modal basis + banded Newton refinement).
pub struct ModalSolver<'a> {
    sys: &'a System,
    n_modes: usize,
    phi: Mat<f64>,
    kr: Mat<f64>,
    cr: Mat<f64>,
    gr: Mat<f64>,
    /// Spin softening projected on the basis.
    k2r: Mat<f64>,
    pencil: Pencil,
    lu: BandedLu<C64>,
    sd_pos: Vec<usize>,
    work: Vec<Vec<C64>>,
    /// ω² of the basis modes, ascending.
    basis_lambda: Vec<f64>,
    basis_ready: bool,
    /// [`rigid_body_floor`] of the basis, rad/s.
    rigid_floor: f64,
    /// Whether the basis comes from the Lanczos path.
    pub partial_basis: bool,
    /// Banded LU factorisations done so far (cost diagnostics).
    pub factorizations: usize,
    /// Dense fallbacks taken so far.
    pub dense_fallbacks: usize,
}

impl<'a> ModalSolver<'a> {
    /// Precompute the modal basis (lowest undamped modes of the symmetric
    /// part of K(0) with M) and the banded pencil.
    pub fn new(sys: &'a System, n_modes: usize) -> Result<Self, SolveError> {
        Self::with_basis(sys, n_modes, BasisMethod::Auto)
    }

    /// As [`new`](Self::new), choosing how the basis is computed.
    pub fn with_basis(
        sys: &'a System,
        n_modes: usize,
        method: BasisMethod,
    ) -> Result<Self, SolveError> {
        let n = sys.n();
        if n_modes == 0 {
            return Err(SolveError::Argument {
                name: "n_modes".into(),
                reason: "must be ≥ 1".into(),
            });
        }
        // a basis of the whole space is the dense decomposition's job: the
        // Lanczos pairs far from the shift (θ ≪ θ_max) carry the operator's
        // round-off relative to θ_max, useless when the spread is 1e14 (the
        // Jeffcott-in-a-ring example's contact-stiff modes)
        let partial_fits = basis_size(n_modes, n) < n;
        let lanczos = partial_fits
            && match method {
                BasisMethod::Auto => n > partial::DENSE_MAX_DOFS,
                BasisMethod::Dense => false,
                BasisMethod::Lanczos => true,
            };
        let extra = sys.speed_dependent_pattern();
        let pencil = Pencil::new(&[&sys.m, &sys.c, &sys.g, &sys.k, &sys.k2], &extra);
        let sd_pos = extra
            .iter()
            .map(|&(i, j)| pencil.layout.index(i, j))
            .collect();
        let lu = BandedLu::new(&pencil.layout);
        Ok(ModalSolver {
            sys,
            n_modes,
            phi: Mat::zeros(0, 0),
            kr: Mat::zeros(0, 0),
            cr: Mat::zeros(0, 0),
            gr: Mat::zeros(0, 0),
            k2r: Mat::zeros(0, 0),
            pencil,
            lu,
            sd_pos,
            work: vec![vec![C64::new(0.0, 0.0); n]; 4],
            basis_lambda: Vec::new(),
            basis_ready: false,
            rigid_floor: 0.0,
            partial_basis: lanczos,
            factorizations: 0,
            dense_fallbacks: 0,
        })
    }

    /// Compute the undamped basis and its projections on first use (the
    /// Arnoldi path does not need them).
    fn ensure_basis(&mut self) -> Result<(), SolveError> {
        if self.basis_ready {
            return Ok(());
        }
        let sys = self.sys;
        let n = sys.n();
        let n_modes = self.n_modes;
        let lanczos = self.partial_basis;
        let nb = basis_size(n_modes, n);
        let (basis_lambda, phi) = if lanczos {
            partial::undamped_modes(sys, nb)?
        } else {
            let (lam, all) = full_modal_basis(sys)?;
            (lam[..nb].to_vec(), all.subcols(0, nb).to_owned())
        };
        // φᵀAφ column by column: one sparse product A φ_q (contiguous
        // columns of the column-major basis), then nb dot products
        let project = |a: &Sparse| {
            let mut r = Mat::<f64>::zeros(nb, nb);
            let mut y = vec![0.0; n];
            for q in 0..nb {
                a.matvec(
                    phi.col(q)
                        .try_as_col_major()
                        .expect("owned column")
                        .as_slice(),
                    &mut y,
                );
                for p in 0..nb {
                    let col = phi
                        .col(p)
                        .try_as_col_major()
                        .expect("owned column")
                        .as_slice();
                    r[(p, q)] = col.iter().zip(&y).map(|(a, b)| a * b).sum();
                }
            }
            r
        };
        let kr = project(&sys.k);
        let cr = project(&sys.c);
        let gr = project(&sys.g);
        let k2r = project(&sys.k2);
        // A dense basis leaves rigid-body modes at the round-off of its
        // largest ω² (eps·ω²_max: above the 1e-6 floor for the aero engine's
        // four), so its floor comes from the Lanczos basis, which returns
        // them as exact zeros, whenever that is not the whole space. Without
        // it the engine's Campbell diagram started Newton from λ ≈ 2e-4i
        // rigid-body noise at every speed, fell back to the dense solver
        // each time, and took > 120 s (faer's Schur reordering on its
        // clustered zeros), before this issue as after.
        self.rigid_floor = if lanczos || nb >= n {
            rigid_body_floor(&basis_lambda)
        } else {
            partial::undamped_modes(sys, nb)
                .map(|(l, _)| rigid_body_floor(&l))
                .unwrap_or_else(|_| rigid_body_floor(&basis_lambda))
        };
        self.basis_lambda = basis_lambda;
        self.kr = kr;
        self.cr = cr;
        self.gr = gr;
        self.k2r = k2r;
        self.phi = phi;
        self.basis_ready = true;
        Ok(())
    }

    fn fill(&mut self, lambda: C64, speed: f64) -> Result<(), ()> {
        self.factorizations += 1;
        let one = C64::new(1.0, 0.0);
        self.pencil.fill(
            &mut self.lu,
            &[
                lambda * lambda,
                lambda,
                lambda * speed,
                one,
                C64::new(-speed * speed, 0.0),
            ],
        );
        if self.sys.has_speed_dependence() {
            let mut k = 0;
            let sys = self.sys;
            for con in sys
                .connections
                .iter()
                .filter(|c| c.coefficients.is_speed_dependent())
            {
                con.for_each_entry(speed, |_, _, kv, cv| {
                    self.lu.add_at(self.sd_pos[k], lambda * cv + kv);
                    k += 1;
                });
            }
        }
        self.lu.factor().map_err(|_| ())
    }

    /// Newton iteration for one eigenpair of T(λ) on the full system.
    fn refine(&mut self, speed: f64, mut lambda: C64, x0: &[C64]) -> Option<(C64, Vec<C64>)> {
        let n = self.sys.n();
        // only the damping of speed-tabulated connections enters T'(λ)
        let cs = if self.sys.has_speed_dependence() {
            self.sys.speed_dependent(speed).1
        } else {
            Sparse::zeros(n)
        };
        let v: Vec<C64> = x0.to_vec();
        let vx: C64 = v.iter().zip(x0).map(|(a, b)| a.conj() * b).sum();
        let mut x: Vec<C64> = x0.iter().map(|b| b / vx).collect();
        let mut last = f64::INFINITY;
        for _ in 0..12 {
            if self.fill(lambda, speed).is_err() {
                // λ is an eigenvalue to machine precision
                return Some((lambda, x));
            }
            // y = T'(λ) x = 2λ M x + (C + C_s + Ω G) x
            let [y, ys, _, _] = &mut self.work[..] else {
                unreachable!()
            };
            self.sys.m.matvec(&x, y);
            y.iter_mut().for_each(|e| *e *= 2.0 * lambda);
            self.sys.c.matvec_add(C64::new(1.0, 0.0), &x, y);
            cs.matvec_add(C64::new(1.0, 0.0), &x, y);
            self.sys.g.matvec_add(C64::new(speed, 0.0), &x, y);
            self.pencil.layout.to_solver(y, ys);
            self.lu.solve_in_place(ys);
            self.pencil.layout.from_solver(ys, y);
            let s: C64 = v.iter().zip(y.iter()).map(|(a, b)| a.conj() * b).sum();
            if s.norm() == 0.0 || !s.re.is_finite() || !s.im.is_finite() {
                return None;
            }
            let dl = C64::new(1.0, 0.0) / s;
            lambda -= dl;
            for (xi, yi) in x.iter_mut().zip(y.iter()) {
                *xi = yi / s;
            }
            // quadratic convergence: after a correction of relative size
            // 1e-8 the remaining error is of order 1e-16 / (relative gap to
            // the nearest other eigenvalue); tests check 1e-9 against the
            // dense reference (a 1e-6 stop, used before, left up to 2e-9 on
            // the two-disk rotor at rest). A 1e-10 stop is below what
            // round-off lets some modes of refined rotors reach: Newton then
            // runs out of iterations and the solver falls back (measured:
            // modal at 800 elements 0.44 s → 8 s)
            let rel = dl.norm() / lambda.norm();
            if rel <= 1e-8 {
                return Some((lambda, x));
            }
            // stagnation at round-off: on refined meshes the conditioning of
            // T(λ) (‖K‖/‖M‖ grows like the element length⁻⁴) puts a floor
            // under the attainable correction — measured 2e-8 relative on
            // the first mode of the two-disk rotor at 1600 elements, where
            // Newton then repeats corrections of that size with no progress.
            // A correction that no longer halves, below 1e-6, is that floor.
            if rel <= 1e-6 && rel >= 0.5 * last {
                return Some((lambda, x));
            }
            last = rel;
        }
        None
    }

    /// The rigid-body floor of this solver's basis ([`rigid_body_floor`]),
    /// rad/s: eigenvalues below it are not reported.
    pub fn rigid_body_floor(&mut self) -> Result<f64, SolveError> {
        self.ensure_basis()?;
        Ok(self.rigid_floor)
    }

    /// Converge one mode at `speed` from a starting eigenpair (e.g. the same
    /// branch at a neighbouring speed): Newton on the full banded system.
    /// `None` when the iteration does not converge.
    pub fn refine_mode(&mut self, speed: f64, lambda0: C64, x0: &[C64]) -> Option<Mode> {
        let (l, x) = self.refine(speed, lambda0, x0)?;
        (is_oscillatory(l) && l.norm() > self.rigid_floor).then(|| make_mode(self.sys, l, x))
    }

    /// Modes at spin speed `speed` (rad/s).
    pub fn solve(&mut self, speed: f64) -> Result<ModalResult, SolveError> {
        self.ensure_basis()?;
        let nb = self.phi.ncols();
        let n = self.sys.n();
        let mut kr = self.kr.clone();
        let mut dr = self.cr.clone();
        for p in 0..nb {
            for q in 0..nb {
                dr[(p, q)] += speed * self.gr[(p, q)];
                kr[(p, q)] -= speed * speed * self.k2r[(p, q)];
            }
        }
        if self.sys.has_speed_dependence() {
            let sys = self.sys;
            for con in sys
                .connections
                .iter()
                .filter(|c| c.coefficients.is_speed_dependent())
            {
                con.for_each_entry(speed, |i, j, kv, cv| {
                    for p in 0..nb {
                        for q in 0..nb {
                            let f = self.phi[(i, p)] * self.phi[(j, q)];
                            kr[(p, q)] += f * kv;
                            dr[(p, q)] += f * cv;
                        }
                    }
                });
            }
        }
        let mut a = Mat::<f64>::zeros(2 * nb, 2 * nb);
        for i in 0..nb {
            a[(i, nb + i)] = 1.0;
            for j in 0..nb {
                a[(nb + i, j)] = -kr[(i, j)];
                a[(nb + i, nb + j)] = -dr[(i, j)];
            }
        }
        let Ok((vals, vecs)) = real_eigen(&a) else {
            return self.fallback(speed);
        };
        let mut cand: Vec<(C64, usize)> = vals
            .iter()
            .enumerate()
            .filter(|(_, l)| is_oscillatory(**l) && l.norm() > self.rigid_floor)
            .map(|(c, l)| (*l, c))
            .collect();
        cand.sort_by(|a, b| a.0.norm().total_cmp(&b.0.norm()));
        let want = self.n_modes.min(cand.len());
        let take = (self.n_modes + 2).min(cand.len());
        let mut found: Vec<(C64, Vec<C64>)> = Vec::with_capacity(take);
        for &(l, c) in cand.iter().take(take) {
            let mut x0 = vec![C64::new(0.0, 0.0); n];
            for (i, xi) in x0.iter_mut().enumerate() {
                for p in 0..nb {
                    *xi += vecs[(p, c)] * self.phi[(i, p)];
                }
            }
            match self.refine(speed, l, &x0) {
                Some(r) => found.push(r),
                None => return self.fallback(speed),
            }
        }
        found.sort_by(|a, b| a.0.norm().total_cmp(&b.0.norm()));
        // Two starts converging to one eigenvalue (parallel vectors) mean a
        // mode may have been missed. Among the guard candidates above the
        // reported range that is harmless; inside it, do not guess: use the
        // reference path.
        let mut unique: Vec<(C64, Vec<C64>)> = Vec::with_capacity(found.len());
        let mut dup_at: Option<f64> = None;
        for f in found {
            match unique.last() {
                Some(u) if (u.0 - f.0).norm() <= 1e-7 * u.0.norm() && mac(&u.1, &f.1) > 0.99 => {
                    dup_at.get_or_insert(f.0.norm());
                }
                _ => unique.push(f),
            }
        }
        if unique.len() < want {
            return self.fallback(speed);
        }
        if let Some(d) = dup_at {
            if d <= unique[want - 1].0.norm() * (1.0 + 1e-7) {
                return self.fallback(speed);
            }
        }
        let mut found = unique;
        found.truncate(want);
        Ok(ModalResult {
            speed,
            modes: found
                .into_iter()
                .map(|(l, x)| make_mode(self.sys, l, x))
                .collect(),
            used_dense_fallback: false,
        })
    }

    fn fallback(&mut self, speed: f64) -> Result<ModalResult, SolveError> {
        self.dense_fallbacks += 1;
        let mut r = if self.partial_basis {
            self.solve_arnoldi(speed)?
        } else {
            // the dense path's own rigid-body floor can miss rigid-body
            // modes (see ensure_basis): drop them by this solver's floor
            let mut r = modes_dense(self.sys, speed, self.n_modes + 8)?;
            r.modes.retain(|m| m.eigenvalue.norm() > self.rigid_floor);
            r.modes.truncate(self.n_modes);
            r
        };
        r.used_dense_fallback = true;
        Ok(r)
    }
}

/// Modal assurance criterion |aᴴb|² / (|a|²|b|²) of two complex shapes.
pub fn mac(a: &[C64], b: &[C64]) -> f64 {
    let ab: C64 = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let aa: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let bb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    if aa == 0.0 || bb == 0.0 {
        0.0
    } else {
        ab.norm_sqr() / (aa * bb)
    }
}
