//! The implicit generalized-α family for
//! M a + (C + Ω(t)G) v + K u = f(t) + f_nl(u, v, t), f_nl from
//! [`ForceElement`]s: average-acceleration Newmark (β = 1/4, γ = 1/2), HHT-α
//! (Hilber–Hughes–Taylor 1977) and generalized-α (Chung & Hulbert 1993).
//!
//! In the Chung–Hulbert form the balance is enforced at
//! M a_{n+1−αm} + D v_{n+1−αf} + K u_{n+1−αf} = f_{n+1−αf} + f_nl,{n+1−αf},
//! x_{n+1−α} = (1−α)x_{n+1} + αx_n, with the Newmark updates in β, γ.
//! Newmark: αm = αf = 0. HHT with α ∈ [−1/3, 0]: αm = 0, αf = −α,
//! γ = ½ − α, β = ¼(1 − α)². Generalized-α with spectral radius ρ∞ ∈ [0, 1]:
//! αm = (2ρ∞ − 1)/(ρ∞ + 1), αf = ρ∞/(ρ∞ + 1), γ = ½ − αm + αf,
//! β = ¼(1 − αm + αf)². All are second-order accurate and unconditionally
//! stable for linear problems; HHT and generalized-α damp the highest
//! frequencies (ρ∞ < 1), which Newmark does not.
//!
//! The effective matrix K_eff = (1−αm)/(βh²)·M + (1−αf)γ/(βh)·D + (1−αf)·K
//! is factored once (banded LU) — again only when Ω changes (run-up), since
//! D = C + ΩG. Nonlinear elements touch a small DOF set N (m DOFs); the
//! influence matrix S = (1−αf)·K_eff⁻¹ E_N (m banded solves per
//! factorisation) condenses each step to: one banded solve for the linear
//! part u_L, then Newton on the m-dimensional equation
//! g(x) = x − u_L,N − S_NN f_N(x, v(x)) = 0 with the elements' exact
//! Jacobians (J = I − S_NN(∂f/∂q + γ/(βh)·∂f/∂q̇)), then u = u_L + S f_N.
//! So a step costs one banded solve plus a tiny dense Newton and converges
//! to the stated tolerance (not a lagged force). All work vectors are
//! allocated before the step loop. [`Newmark`] is the method as a
//! [`Stepper`]: one step per call, the driver loop records.
//!
//! Newton is globalised (issue 22, item 13): a step runs plain Newton
//! first, and when that does not converge within `max_newton` iterations
//! (or meets a singular matrix) it is solved again from the same start, for
//! up to 3 × `max_newton` iterations, with a backtracking line search on
//! ‖g‖ (`crate::solve::newton`: the full correction when it lowers ‖g‖ by
//! the Armijo condition, else a shorter step along it). Steep regularised friction (tanh at v_s = 1 mm/s, where
//! the sliding speed crosses zero) needs it: undamped, the corrections jump
//! across the tanh band and cycle. Runs whose plain Newton converges take
//! no line-search step, so their results are unchanged to the bit.
//!
//! Energy: for Newmark (αm = αf = 0), Δu = h·v̄ and M ā = f̄ − (Dv)‾ − K ū
//! hold exactly (bars: averages of steps n and n+1), so per step
//! ΔT + ΔV = h v̄ᵀ(f̄ + f̄_nl) − h v̄ᵀ C v̄ − h v̄ᵀ K_a ū − h v̄ᵀ(ΩGv)‾ exactly
//! (K_a skew part of K; the gyroscopic term vanishes at constant Ω). The
//! reported residual is then round-off plus the Newton tolerance — a strong
//! check of the implementation. For HHT/generalized-α the same sums are
//! reported and the residual is the algorithmic dissipation of the method.
//!
//! With a non-ideal drive ([`RunSettings::spin_dof`](crate::solve::problem::RunSettings::spin_dof)) the spin is an
//! unknown and φ̇ enters K_eff, so such runs take their own path,
//! [`super::newmark_drive`] (full Newton with the exact Jacobian, K_eff
//! refactorised per iteration); everything here is the path without one.

mod condensed;
mod update;

use super::Elements;
use condensed::{commit, condense, eval_elements, newton, update_influence, Condensed};
use update::StepCoeffs;

use super::stepper::{Clock, Observed, Snapshot, StateView, StepOutcome, Stepper, Totals};
use super::{bad_dof, diagnose, displacement_stop, spin, EnergyBalance, Method};
use crate::linalg::banded::Pencil;
use crate::linalg::{BandMatrix, BandedLu, Sparse};
use crate::solve::problem::{coefficients, Loads, NewmarkOptions};
use crate::system::System;
use crate::SolveError;

/// A zero pivot of the band's factorisation of `what`, named by its DOF.
pub(super) fn singular(
    what: &str,
    sys: &System,
    layout: &crate::linalg::BandedLayout,
    row: usize,
) -> SolveError {
    SolveError::Singular {
        what: what.into(),
        hint: format!("zero pivot near DOF {}", sys.dofs.label(layout.perm[row])),
    }
}

/// The scheme's (αm, αf, β, γ); an invalid scheme is an argument error.
pub(super) fn parameters(opts: &NewmarkOptions) -> Result<(f64, f64, f64, f64), SolveError> {
    (opts.scheme.parameters()).map_err(|reason| SolveError::Argument {
        name: "scheme".into(),
        reason,
    })
}

/// The implicit generalized-α family without a drive, as a [`Stepper`]:
/// the factorisations, the condensed Newton's buffers and the state in the
/// band's (solver) order.
pub(crate) struct Newmark<'a> {
    sys: &'a System,
    opts: &'a NewmarkOptions,
    loads: &'a Loads,
    sc: StepCoeffs,
    w_ref: f64,
    soft: bool,
    k_sym: Sparse,
    skew_free: bool,
    pencil: Pencil,
    keff: BandedLu<f64>,
    mlu: BandedLu<f64>,
    factorizations: usize,
    w_fact: f64,
    /// The band's matrices and the rarely needed products.
    b: Bands,
    cond: Condensed,
    m: usize,
    fg: Vec<f64>,
    fnl: Vec<f64>,
    fnl_new: Vec<f64>,
    /// Spin (φ, Ω) of the current state and of the pending step's end.
    spin: (f64, f64),
    spin_new: (f64, f64),
    tmp: Vec<f64>,
    /// (kinetic, potential) energy at the start.
    e0: (f64, f64),
    /// Works: load, elements, dissipated, circulatory.
    works: [f64; 4],
    totals: Totals,
    augmented: bool,
    impact: Option<super::impact::Impact>,
    dvp: Vec<f64>,
    zp: Vec<f64>,
    vn: Vec<f64>,
    /// State in solver order (length np, tails zero): u, v, a, the load,
    /// and the pending step's u (`sol`), v, a, load.
    u: Vec<f64>,
    v: Vec<f64>,
    acc: Vec<f64>,
    f: Vec<f64>,
    sol: Vec<f64>,
    v_new: Vec<f64>,
    a_new: Vec<f64>,
    f_new: Vec<f64>,
    work: Vec<f64>,
    /// Padded: effective-load inputs x, y, and v̄, ū.
    xp: Vec<f64>,
    yp: Vec<f64>,
    vbp: Vec<f64>,
    ubp: Vec<f64>,
    /// Global-order copies when the band is permuted.
    ug: Vec<f64>,
    vg: Vec<f64>,
    ag: Vec<f64>,
    /// Steps taken, the start time and the step.
    clock: Clock,
}

/// What a saved Newmark state holds besides u, v, a.
#[derive(Clone)]
struct Memory {
    clock: Clock,
    n: usize,
    state: [Vec<f64>; 7],
    fnl: Vec<f64>,
    spin: (f64, f64),
    w_fact: f64,
    e0: (f64, f64),
    works: [f64; 4],
    totals: Totals,
}

impl<'a> Newmark<'a> {
    /// Set up the run from (u0, v0) at time `t0` (zeros when `None`):
    /// factorisations, the condensed set, the initial acceleration, and the
    /// elements' history committed at the start.
    pub(crate) fn new(
        sys: &'a System,
        opts: &'a NewmarkOptions,
        loads: &'a Loads,
        elements: &mut Elements,
        (t0, initial): super::stepper::Start<'_>,
    ) -> Result<Self, SolveError> {
        let n = sys.n();
        let h = opts.dt;
        let (am, af, beta, gamma) = parameters(opts)?;
        let speed = &opts.run.speed;
        let [a0, a1, a2, a3, a4, a5] = coefficients(beta, gamma, h);
        // D at the reference speed (for the initial acceleration and the HHT
        // terms, which add (Ω − Ω_ref)·G at other speeds)
        let w_ref = speed.omega(0.0);
        let d = Sparse::combine(1.0, &sys.c, w_ref, &sys.g);
        // K at the reference speed, K − Ω_ref²K_Ω² (spin softening; other speeds
        // add (Ω_ref² − Ω²)K_Ω² like the gyroscopic (Ω − Ω_ref)·G)
        let soft = sys.has_spin_softening();
        let k_ref = sys.k_at(w_ref);
        let (k_sym, k_skew) = k_ref.sym_skew();
        let skew_free = k_skew.entries.is_empty();
        let pencil = Pencil::new(&[&sys.m, &sys.c, &sys.g, &sys.k, &sys.k2], &[]);
        let lay = &pencil.layout;
        let (keff, mlu) = factors(sys, &pencil, &keff_coefficients((am, af, a0, a1), w_ref))?;

        let bands = Bands::new(sys, lay, w_ref, (&d, &k_ref, &k_skew), (af, soft));
        let (np, plen, ident) = (bands.np, bands.mb.padded_len(), bands.ident);
        let mut sol = vec![0.0; np];
        let mut cond = condense(sys, elements, lay, &keff, 1.0 - af);
        let m = cond.dofs.len();

        // initial acceleration, in global order: M a = f + f_nl − D v − K u
        let (u0, v0) = super::initial_state(n, initial)?;
        let (phi, w, wd0) = spin(speed, t0);
        let (fg, fnl, acc0, mut tmp) = initial_acceleration(
            elements,
            &mut cond,
            loads,
            (&d, &k_ref),
            (lay, &mlu, &mut sol[..n]),
            (t0, phi, w, wd0),
            (&u0, &v0),
        );
        let e0 = super::energies(&sys.m, &k_sym, &u0, &v0, &mut tmp);
        let augmented = elements.iter().any(|e| e.has_multipliers());
        // rigid contacts: velocity-level impact law with M⁻¹ on N
        let impact = (augmented && m > 0).then(|| {
            let rows = elements.iter().map(|e| e.max_rows()).sum();
            super::impact::Impact::new(n, &cond.pos, rows, |x| mlu.solve_in_place(x))
        });
        let padded = if impact.is_some() { plen } else { 0 };

        // solver-order state and work vectors (length np, or padded)
        let to_solver = |x: &[f64]| {
            let mut y = vec![0.0; np];
            lay.to_solver(x, &mut y[..n]);
            y
        };
        let (u, v, acc, f) = (
            to_solver(&u0),
            to_solver(&v0),
            to_solver(&acc0),
            to_solver(&fg),
        );
        let limit = opts.run.displacement_limit;
        let sc = StepCoeffs::new([a0, a1, a2, a3, a4, a5], (h, gamma), (am, af), limit);
        let global = |len: usize| if ident { Vec::new() } else { vec![0.0; len] };
        let mut nm = Newmark {
            sys,
            opts,
            loads,
            sc,
            w_ref,
            soft,
            k_sym,
            skew_free,
            keff,
            mlu,
            factorizations: 2,
            w_fact: w_ref,
            b: bands,
            cond,
            m,
            fg,
            fnl_new: vec![0.0; m],
            fnl,
            spin: (phi, w),
            spin_new: (phi, w),
            tmp,
            e0,
            works: [0.0; 4],
            totals: Totals::default(),
            augmented,
            impact,
            dvp: vec![0.0; padded],
            zp: vec![0.0; padded],
            vn: vec![0.0; m],
            u,
            v,
            acc,
            f,
            sol,
            v_new: vec![0.0; np],
            a_new: vec![0.0; np],
            f_new: vec![0.0; np],
            work: vec![0.0; np],
            xp: vec![0.0; plen],
            yp: vec![0.0; plen],
            vbp: vec![0.0; plen],
            ubp: vec![0.0; plen],
            ug: global(n),
            vg: global(n),
            ag: global(n),
            pencil,
            clock: Clock::new(h, t0),
        };
        nm.start(elements);
        Ok(nm)
    }

    /// The first step's effective-load inputs, and the elements' history
    /// committed at the start (a contact already closed, a stick anchor).
    fn start(&mut self, elements: &mut Elements) {
        let (pad, np) = (self.b.pad, self.b.np);
        self.sc.effective_inputs(
            &self.u,
            &self.v,
            &self.acc,
            &mut self.xp[pad..pad + np],
            &mut self.yp[pad..pad + np],
        );
        if self.m > 0 {
            let (t0, (phi, w)) = (self.clock.t0, self.spin);
            commit(elements, &mut self.cond, &self.u, &self.v, t0, phi, w);
        }
    }

    /// Run-up: D = C + ΩG changed, so K_eff and S change.
    fn refactor(&mut self, w1: f64) -> Result<(), SolveError> {
        let (am, af, a0, a1) = (self.sc.am, self.sc.af, self.sc.a0, self.sc.a1);
        self.pencil
            .fill(&mut self.keff, &keff_coefficients((am, af, a0, a1), w1));
        if let Err(p) = self.keff.factor() {
            return Err(singular(
                "Newmark effective matrix",
                self.sys,
                &self.pencil.layout,
                p.row,
            ));
        }
        self.factorizations += 1;
        self.w_fact = w1;
        self.b.db.assign_sum(1.0, &self.b.cb, w1, &self.b.gb);
        update_influence(&mut self.cond, &self.keff, 1.0 - af);
        Ok(())
    }

    /// The effective load at t_{n+1} into `sol`: rhs = f_α + αf f_nl,n +
    /// M x + D_{n+1} y − αf(D_n v + K u), with x, y formed by the previous
    /// step's update pass.
    #[allow(clippy::needless_range_loop)] // the formula's index form
    fn effective_load(&mut self, t: f64, (phi1, w1, wd1): (f64, f64, f64)) {
        let (n, np, af) = (self.sys.n(), self.b.np, self.sc.af);
        let (w, w_ref) = (self.spin.1, self.w_ref);
        let lay = &self.pencil.layout;
        if self.b.ident {
            self.loads.eval(t, phi1, w1, wd1, &mut self.f_new[..n]);
        } else {
            self.loads.eval(t, phi1, w1, wd1, &mut self.fg);
            lay.to_solver(&self.fg, &mut self.f_new[..n]);
        }
        let sol = &mut self.sol;
        if af == 0.0 {
            sol.copy_from_slice(&self.f_new);
        } else {
            for i in 0..np {
                sol[i] = (1.0 - af) * self.f_new[i] + af * self.f[i];
            }
            for (j, &p) in self.cond.pos.iter().enumerate() {
                sol[p] += af * self.fnl[j];
            }
            self.b.d_p.matvec_add(-af, &self.v, sol);
            if w != w_ref {
                self.b.g_p.matvec_add(-af * (w - w_ref), &self.v, sol);
            }
            self.b.k_p.matvec_add(-af, &self.u, sol);
            if self.soft && w != w_ref {
                self.b
                    .k2_p
                    .matvec_add(af * (w * w - w_ref * w_ref), &self.u, sol);
            }
        }
        BandMatrix::apply2_add(&self.b.mb, &self.xp, &self.b.db, &self.yp, sol);
    }

    /// Newton on the nonlinear DOFs from the linear part u_L in `sol`;
    /// then u = u_L + S f_N. Err: the diagnosis.
    fn solve_nonlinear(
        &mut self,
        elements: &mut Elements,
        (t, phi1, w1): (f64, f64, f64),
    ) -> Result<(), String> {
        let n = self.sys.n();
        let sc = self.sc;
        match newton(
            elements,
            &mut self.cond,
            &self.sol,
            &self.u,
            &self.v,
            &self.acc,
            (sc.a1, sc.a4, sc.a5),
            (t, phi1, w1),
            self.opts,
            self.augmented,
        ) {
            Ok((iters, rounds)) => {
                self.totals.newton_iterations_total += iters;
                self.totals.newton_iterations_max = self.totals.newton_iterations_max.max(iters);
                self.totals.multiplier_updates += rounds;
                if rounds == self.opts.max_augmentations {
                    self.totals.augmentation_limit_steps += 1;
                }
            }
            Err(detail) => {
                return Err(diagnose(
                    self.sys,
                    elements,
                    Method::Newton,
                    self.clock.h,
                    t,
                    &format!("Newton on the nonlinear DOFs failed: {detail}"),
                ));
            }
        }
        self.fnl_new.copy_from_slice(&self.cond.fx);
        // u = u_L + S f_N
        for (j, &fj) in self.fnl_new.iter().enumerate() {
            if fj != 0.0 {
                let col = &self.cond.s_full[j * n..(j + 1) * n];
                for (ui, si) in self.sol.iter_mut().zip(col) {
                    *ui += si * fj;
                }
            }
        }
        Ok(())
    }

    /// Closed rigid points that still approach: impulse at t_{n+1}; the
    /// acceleration follows the velocity, M Δa = −D Δv, so the step's
    /// balance and its energy identity still hold.
    #[allow(clippy::needless_range_loop)] // the formula's index form
    fn impacts(&mut self, elements: &Elements, spin1: (f64, f64, f64)) {
        let Some(imp) = self.impact.as_mut() else {
            return;
        };
        let (n, pad) = (self.sys.n(), self.b.pad);
        let cond = &mut self.cond;
        for (e, map) in cond.map.iter().enumerate() {
            for (l, &j) in map.iter().enumerate() {
                cond.el.q[e][l] = self.sol[cond.pos[j]];
                cond.el.v[e][l] = self.v_new[cond.pos[j]];
            }
        }
        for (x, &p) in self.vn.iter_mut().zip(&cond.pos) {
            *x = self.v_new[p];
        }
        let loss = imp.project(
            elements,
            &cond.map,
            &cond.el.q,
            &cond.el.v,
            &self.vn,
            spin1,
            &mut self.v_new[..n],
            &mut self.dvp[pad..pad + n],
        );
        if loss > 0.0 {
            self.works[2] += loss;
            self.totals.impulses += 1;
            let work = &mut self.work;
            work.iter_mut().for_each(|x| *x = 0.0);
            BandMatrix::apply2_add(&self.b.db, &self.dvp, &self.b.db, &self.zp, work);
            for x in work[..n].iter_mut() {
                *x = -*x;
            }
            self.mlu.solve_in_place(&mut work[..n]);
            // the next step's inputs x, y carry v and a
            let sc = self.sc;
            let (am, af) = (sc.am, sc.af);
            for i in 0..n {
                let (da, dvi) = (work[i], self.dvp[pad + i]);
                self.a_new[i] += da;
                self.xp[pad + i] += (1.0 - am) * (sc.a2 * dvi + sc.a3 * da) - am * da;
                self.yp[pad + i] += (1.0 - af) * (sc.a4 * dvi + sc.a5 * da);
            }
        }
    }

    /// Discrete energy increments of the pending step (exact for Newmark,
    /// see the module docs); `fw` the load work v̄ᵀf̄ of the update pass.
    #[allow(clippy::needless_range_loop)] // the formula's index form
    fn energy_increments(&mut self, fw: f64, w1: f64) {
        let (n, pad, h) = (self.sys.n(), self.b.pad, self.clock.h);
        let (w, w_ref) = (self.spin.1, self.w_ref);
        self.works[0] += h * fw;
        for (j, &p) in self.cond.pos.iter().enumerate() {
            self.works[1] += h * self.vbp[pad + p] * 0.5 * (self.fnl[j] + self.fnl_new[j]);
        }
        self.works[2] += h * self.b.c_quad.quad_form(&self.vbp);
        let soft_varies = self.soft && (w != w_ref || w1 != w_ref);
        if !self.skew_free || w1 != w || soft_varies {
            // circulatory work: skew stiffness, the gyroscopic term when
            // Ω varies ((ΩGv)‾ ≠ Ω̄Gv̄), and spin softening off the
            // reference speed (its force (Ω² − Ω_ref²)K_Ω²u is not in the
            // potential ½uᵀK(Ω_ref)u)
            let work = &mut self.work;
            work.iter_mut().for_each(|x| *x = 0.0);
            if !self.skew_free {
                for i in 0..n {
                    self.ubp[pad + i] = 0.5 * (self.u[i] + self.sol[i]);
                }
                self.b
                    .k_skew_p
                    .matvec_add(1.0, &self.ubp[pad..pad + n], work);
            }
            if w1 != w {
                self.b.g_p.matvec_add(0.5 * w, &self.v, work);
                self.b.g_p.matvec_add(0.5 * w1, &self.v_new, work);
            }
            if soft_varies {
                let r2 = w_ref * w_ref;
                self.b.k2_p.matvec_add(-0.5 * (w * w - r2), &self.u, work);
                self.b
                    .k2_p
                    .matvec_add(-0.5 * (w1 * w1 - r2), &self.sol, work);
            }
            self.works[3] += h * self.vbp[pad..pad + n]
                .iter()
                .zip(work.iter())
                .map(|(a, b)| a * b)
                .sum::<f64>();
        }
    }

    /// A solver-order vector in global order.
    fn global(&self, x: &[f64]) -> Vec<f64> {
        let n = self.sys.n();
        let mut y = vec![0.0; n];
        self.pencil.layout.from_solver(&x[..n], &mut y);
        y
    }
}

/// The band's (solver-order) matrices of the step loop and the rarely
/// needed products.
struct Bands {
    mb: BandMatrix,
    cb: BandMatrix,
    gb: BandMatrix,
    db: BandMatrix,
    c_quad: BandMatrix,
    np: usize,
    pad: usize,
    ident: bool,
    /// Rarely needed products in solver order (HHT/generalized-α terms,
    /// circulatory work).
    d_p: Sparse,
    k_p: Sparse,
    g_p: Sparse,
    k2_p: Sparse,
    k_skew_p: Sparse,
}

impl Bands {
    /// M, C, G, D(Ω_ref) and vᵀCv in diagonal storage, and the products
    /// D, K, G, K_Ω², K_skew permuted where the scheme (αf ≠ 0), spin
    /// softening or a skew K needs them.
    fn new(
        sys: &System,
        lay: &crate::linalg::BandedLayout,
        w_ref: f64,
        (d, k_ref, k_skew): (&Sparse, &Sparse, &Sparse),
        (af, soft): (f64, bool),
    ) -> Bands {
        let n = sys.n();
        let skew_free = k_skew.entries.is_empty();
        // The step loop works in the band's (solver) order on vectors of np ≥ n
        // entries whose tails stay zero, with M, D and C in diagonal storage
        // (`BandMatrix`): no permutation and no indexed access per step.
        let mb = BandMatrix::from_sparse(&sys.m, lay);
        let cb = BandMatrix::from_sparse(&sys.c, lay);
        let gb = BandMatrix::from_sparse(&sys.g, lay);
        let mut db = cb.clone();
        db.assign_sum(1.0, &cb, w_ref, &gb);
        let c_quad = BandMatrix::sym_upper(&sys.c, lay);
        let (np, pad) = (mb.rows(), mb.pad());
        let ident = lay.perm.iter().enumerate().all(|(i, &p)| i == p);
        let permuted = |a: &Sparse, needed: bool| match needed {
            true => a.permuted(&lay.iperm),
            false => Sparse::zeros(n),
        };
        let [d_p, k_p, g_p, k2_p, k_skew_p] = [
            (d, af != 0.0),
            (k_ref, af != 0.0),
            (&sys.g, true),
            (&sys.k2, soft),
            (k_skew, !skew_free),
        ]
        .map(|(a, needed)| permuted(a, needed));

        Bands {
            mb,
            cb,
            gb,
            db,
            c_quad,
            np,
            pad,
            ident,
            d_p,
            k_p,
            g_p,
            k2_p,
            k_skew_p,
        }
    }
}

/// K_eff factored at the pencil's coefficients `c`, and M factored.
fn factors(
    sys: &System,
    pencil: &Pencil,
    c: &[f64; 5],
) -> Result<(BandedLu<f64>, BandedLu<f64>), SolveError> {
    let lay = &pencil.layout;
    let mut keff = BandedLu::<f64>::new(lay);
    pencil.fill(&mut keff, c);
    keff.factor()
        .map_err(|p| singular("Newmark effective matrix", sys, lay, p.row))?;
    let mut mlu = BandedLu::<f64>::new(lay);
    pencil.fill(&mut mlu, &[1.0, 0.0, 0.0, 0.0, 0.0]);
    mlu.factor()
        .map_err(|p| singular("mass matrix", sys, lay, p.row))?;
    Ok((keff, mlu))
}

/// The start's loads f, element forces f_N, acceleration (global order)
/// from M a = f + f_nl − D v − K u at (t0, u0, v0), and a scratch vector
/// of length n (`sol`: solver-order scratch).
#[allow(clippy::type_complexity)]
fn initial_acceleration(
    elements: &Elements,
    cond: &mut Condensed,
    loads: &Loads,
    (d, k_ref): (&Sparse, &Sparse),
    (lay, mlu, sol): (&crate::linalg::BandedLayout, &BandedLu<f64>, &mut [f64]),
    (t0, phi, w, wd0): (f64, f64, f64, f64),
    (u0, v0): (&[f64], &[f64]),
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = u0.len();
    let m = cond.dofs.len();
    let mut fg = vec![0.0; n];
    let mut fnl = vec![0.0; m];
    loads.eval(t0, phi, w, wd0, &mut fg);
    if m > 0 {
        for (j, &dof) in cond.dofs.iter().enumerate() {
            cond.x[j] = u0[dof];
            cond.vx[j] = v0[dof];
        }
        eval_elements(elements, cond, t0, phi, w, m);
        fnl.copy_from_slice(&cond.fx);
    }
    let mut tmp = fg.clone();
    for (j, &dof) in cond.dofs.iter().enumerate() {
        tmp[dof] += fnl[j];
    }
    d.matvec_add(-1.0, v0, &mut tmp);
    k_ref.matvec_add(-1.0, u0, &mut tmp);
    lay.to_solver(&tmp, sol);
    mlu.solve_in_place(sol);
    let mut acc0 = vec![0.0; n];
    lay.from_solver(sol, &mut acc0);

    (fg, fnl, acc0, tmp)
}

/// Coefficients of [M, C, G, K, K_Ω²] in K_eff at speed w.
pub(super) fn keff_coefficients((am, af, a0, a1): (f64, f64, f64, f64), w: f64) -> [f64; 5] {
    [
        (1.0 - am) * a0,
        (1.0 - af) * a1,
        (1.0 - af) * a1 * w,
        1.0 - af,
        -(1.0 - af) * w * w,
    ]
}

impl Stepper for Newmark<'_> {
    super::stepper::clock_methods!(clock);

    fn step(&mut self, elements: &mut Elements, _t_stop: f64) -> Result<StepOutcome, SolveError> {
        let n = self.sys.n();
        let (np, pad, h) = (self.b.np, self.b.pad, self.clock.h);
        let t = self.clock.at(self.clock.k + 1);
        let (phi1, w1, wd1) = spin(&self.opts.run.speed, t);
        if w1 != self.w_fact {
            self.refactor(w1)?;
        }
        self.effective_load(t, (phi1, w1, wd1));
        self.keff.solve_in_place(&mut self.sol[..n]); // linear part u_L
        if self.m > 0 {
            if let Err(d) = self.solve_nonlinear(elements, (t, phi1, w1)) {
                return Ok(StepOutcome::Diverged(d));
            }
        }
        // sol = u_{n+1}: one pass for the updates, v̄, the load work, the
        // displacement check and the next step's x, y
        let (fw, bad) = self.sc.update(
            &self.sol,
            &self.u,
            &self.v,
            &self.acc,
            &self.f,
            &self.f_new,
            &mut self.v_new,
            &mut self.a_new,
            &mut self.vbp[pad..pad + np],
            &mut self.xp[pad..pad + np],
            &mut self.yp[pad..pad + np],
        );
        // (the pass only flags; locate the DOF in global order, as the
        // diagnosis names it)
        let limit = self.opts.run.displacement_limit;
        let bad_at = if bad {
            self.pencil.layout.from_solver(&self.sol[..n], &mut self.fg);
            bad_dof(&self.fg, limit)
        } else {
            None
        };
        if let Some(dof) = bad_at {
            let at = (dof, self.fg[dof], limit);
            return Ok(displacement_stop(
                self.sys,
                elements,
                Method::Implicit,
                (h, t),
                at,
            ));
        }
        self.impacts(elements, (t, phi1, w1));
        self.energy_increments(fw, w1);
        self.spin_new = (phi1, w1);
        Ok(StepOutcome::Step)
    }

    fn dense(
        &mut self,
        _elements: &Elements,
        (t, theta): (f64, f64),
        u: &mut [f64],
        v: &mut [f64],
        a: Option<&mut [f64]>,
    ) -> (f64, f64) {
        let n = self.sys.n();
        let lay = &self.pencil.layout;
        let h = self.clock.h;
        // cubic Hermite on (u, v) and on (v, a) of the step's ends, in
        // solver order, then to global order
        let (u0, v0, a0) = (&self.u, &self.v, &self.acc);
        let (u1, v1, a1) = (&self.sol, &self.v_new, &self.a_new);
        for i in 0..n {
            self.work[i] = super::hermite(theta, h, (u0[i], v0[i]), (u1[i], v1[i]));
        }
        lay.from_solver(&self.work[..n], u);
        for i in 0..n {
            self.work[i] = super::hermite(theta, h, (v0[i], a0[i]), (v1[i], a1[i]));
        }
        lay.from_solver(&self.work[..n], v);
        if let Some(a) = a {
            for i in 0..n {
                self.work[i] = (1.0 - theta) * a0[i] + theta * a1[i];
            }
            lay.from_solver(&self.work[..n], a);
        }
        let (phi, w, _) = spin(&self.opts.run.speed, t);
        (phi, w)
    }

    fn accept(&mut self, elements: &mut Elements) {
        std::mem::swap(&mut self.u, &mut self.sol);
        std::mem::swap(&mut self.v, &mut self.v_new);
        std::mem::swap(&mut self.acc, &mut self.a_new);
        std::mem::swap(&mut self.f, &mut self.f_new);
        std::mem::swap(&mut self.fnl, &mut self.fnl_new);
        self.spin = self.spin_new;
        self.clock.k += 1;
        if self.m > 0 {
            let t = self.clock.t();
            let (phi, w) = self.spin;
            commit(elements, &mut self.cond, &self.u, &self.v, t, phi, w);
        }
    }

    fn observed(&mut self) -> Observed<'_> {
        Observed::Local(&self.cond.el.q, &self.cond.el.v, self.spin)
    }

    fn state(&mut self, _elements: &Elements, _acc: bool) -> StateView<'_> {
        let n = self.sys.n();
        let t = self.time();
        if self.b.ident {
            return StateView {
                t,
                u: &self.u[..n],
                v: &self.v[..n],
                a: &self.acc[..n],
                spin: self.spin,
            };
        }
        let lay = &self.pencil.layout;
        lay.from_solver(&self.u[..n], &mut self.ug);
        lay.from_solver(&self.v[..n], &mut self.vg);
        lay.from_solver(&self.acc[..n], &mut self.ag);
        StateView {
            t,
            u: &self.ug,
            v: &self.vg,
            a: &self.ag,
            spin: self.spin,
        }
    }

    fn save(&mut self, elements: &Elements) -> Snapshot {
        let memory = Memory {
            clock: self.clock.clone(),
            n: self.sys.n(),
            state: [
                self.u.clone(),
                self.v.clone(),
                self.acc.clone(),
                self.f.clone(),
                self.xp.clone(),
                self.yp.clone(),
                self.cond.x.clone(),
            ],
            fnl: self.fnl.clone(),
            spin: self.spin,
            w_fact: self.w_fact,
            e0: self.e0,
            works: self.works,
            totals: self.totals.clone(),
        };
        let uva = (
            self.global(&self.u),
            self.global(&self.v),
            self.global(&self.acc),
        );
        Snapshot::new(self.clock.t(), uva, elements, memory)
    }

    fn restore(&mut self, snapshot: &Snapshot, elements: &mut Elements) -> Result<(), SolveError> {
        let (n, m) = (self.sys.n(), self.m);
        let fits = |mem: &Memory| mem.n == n && mem.fnl.len() == m;
        let mem = snapshot.restore_into(elements, "Newmark", fits)?;
        let [u, v, acc, f, xp, yp, x] = mem.state;
        (self.u, self.v, self.acc, self.f, self.xp, self.yp) = (u, v, acc, f, xp, yp);
        self.cond.x = x;
        self.fnl = mem.fnl;
        (self.clock, self.spin) = (mem.clock, mem.spin);
        (self.e0, self.works) = (mem.e0, mem.works);
        let factorizations = mem.totals.factorizations;
        self.totals = mem.totals;
        if mem.w_fact != self.w_fact {
            // the factor the saved run held (a deterministic refactorisation
            // of the same matrix: the same factor to the bit)
            self.refactor(mem.w_fact)?;
        }
        self.factorizations = factorizations.max(self.factorizations);
        Ok(())
    }

    fn finish(&mut self, _elements: &mut Elements) -> Totals {
        let (u, v, acc) = (
            self.global(&self.u),
            self.global(&self.v),
            self.global(&self.acc),
        );
        let e1 = super::energies(&self.sys.m, &self.k_sym, &u, &v, &mut self.tmp);
        let mut totals = std::mem::take(&mut self.totals);
        totals.factorizations = self.factorizations;
        totals.newton_backtracks = self.cond.backtracks;
        totals.newton_globalised_steps = self.cond.globalised;
        totals.energy = EnergyBalance::close(self.works, self.e0, e1);
        totals.final_state = (u, v, acc);
        totals
    }
}

/// Every element's DOFs exist.
pub(crate) fn check_elements(elements: &Elements, n: usize) -> Result<(), SolveError> {
    for e in elements.iter() {
        if let Some(&d) = e.dofs().iter().find(|&&d| d >= n) {
            return Err(SolveError::Argument {
                name: e.name().into(),
                reason: format!("DOF {d} out of range ({n} DOFs)"),
            });
        }
    }
    Ok(())
}
