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
//! allocated before the step loop.
//!
//! Energy: for Newmark (αm = αf = 0), Δu = h·v̄ and M ā = f̄ − (Dv)‾ − K ū
//! hold exactly (bars: averages of steps n and n+1), so per step
//! ΔT + ΔV = h v̄ᵀ(f̄ + f̄_nl) − h v̄ᵀ C v̄ − h v̄ᵀ K_a ū − h v̄ᵀ(ΩGv)‾ exactly
//! (K_a skew part of K; the gyroscopic term vanishes at constant Ω). The
//! reported residual is then round-off plus the Newton tolerance — a strong
//! check of the implementation. For HHT/generalized-α the same sums are
//! reported and the residual is the algorithmic dissipation of the method.

use super::{
    bad_dof, diagnose, spin, Control, EnergyBalance, Loads, Method, Probe, RunStatus, Ticker,
    TransientResult,
};
use crate::forces::{ElementOutput, ElementState, ForceElement};
use crate::linalg::banded::Pencil;
use crate::linalg::{BandedLu, Sparse};
use crate::system::speed::SpeedProfile;
use crate::system::System;
use crate::SolveError;

/// Member of the generalized-α family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scheme {
    /// Average-acceleration Newmark (trapezoidal rule): no numerical damping.
    Newmark,
    /// Hilber–Hughes–Taylor with α ∈ [−1/3, 0] (0 = Newmark).
    Hht {
        /// α, −1/3 ≤ α ≤ 0.
        alpha: f64,
    },
    /// Chung–Hulbert generalized-α with high-frequency spectral radius ρ∞ ∈ [0, 1].
    GeneralizedAlpha {
        /// ρ∞ (1 = no numerical damping).
        rho_inf: f64,
    },
}

impl Scheme {
    /// (αm, αf, β, γ), or why the parameter is out of range.
    pub fn parameters(self) -> Result<(f64, f64, f64, f64), String> {
        match self {
            Scheme::Newmark => Ok((0.0, 0.0, 0.25, 0.5)),
            Scheme::Hht { alpha } if (-1.0 / 3.0..=0.0).contains(&alpha) => {
                Ok((0.0, -alpha, 0.25 * (1.0 - alpha).powi(2), 0.5 - alpha))
            }
            Scheme::Hht { alpha } => Err(format!("HHT α = {alpha} is outside [−1/3, 0]")),
            Scheme::GeneralizedAlpha { rho_inf } if (0.0..=1.0).contains(&rho_inf) => {
                let am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
                let af = rho_inf / (rho_inf + 1.0);
                Ok((am, af, 0.25 * (1.0 - am + af).powi(2), 0.5 - am + af))
            }
            Scheme::GeneralizedAlpha { rho_inf } => {
                Err(format!("generalized-α ρ∞ = {rho_inf} is outside [0, 1]"))
            }
        }
    }
}

/// Options of an implicit run.
#[derive(Debug, Clone, PartialEq)]
pub struct NewmarkOptions {
    /// Time step, s.
    pub dt: f64,
    /// End time, s.
    pub t_end: f64,
    /// Imposed spin speed.
    pub speed: SpeedProfile,
    /// Record every k-th step.
    pub record_every: usize,
    /// Record only from this time on, s.
    pub record_from: f64,
    /// Newton tolerance on the nonlinear DOFs: |Δx| ≤ tol·(max|x| + scale), m.
    pub newton_tol: f64,
    /// Newton iteration limit per step.
    pub max_newton: usize,
    /// Member of the family.
    pub scheme: Scheme,
    /// A displacement beyond this magnitude (m, rad) is divergence.
    pub displacement_limit: f64,
    /// Progress and cancellation.
    pub control: Control,
}

impl NewmarkOptions {
    /// Average-acceleration Newmark with default Newton settings (tolerance
    /// 1e-10, 30 iterations) and a 1 m displacement limit.
    pub fn new(dt: f64, t_end: f64, speed: impl Into<SpeedProfile>) -> Self {
        NewmarkOptions {
            dt,
            t_end,
            speed: speed.into(),
            record_every: 1,
            record_from: 0.0,
            newton_tol: 1e-10,
            max_newton: 30,
            scheme: Scheme::Newmark,
            displacement_limit: 1.0,
            control: Control::default(),
        }
    }
}

/// The nonlinear DOF set and per-element work buffers, built before the loop.
struct Condensed {
    /// Global DOFs of N.
    dofs: Vec<usize>,
    /// For each element, the positions of its local DOFs in N.
    map: Vec<Vec<usize>>,
    /// S_NN (m×m, row-major) and S (n×m, column-major by N index).
    s_nn: Vec<f64>,
    s_full: Vec<f64>,
    // work
    x: Vec<f64>,
    vx: Vec<f64>,
    fx: Vec<f64>,
    jq: Vec<f64>,
    g: Vec<f64>,
    jac: Vec<f64>,
    dx: Vec<f64>,
    eq: Vec<Vec<f64>>,
    ev: Vec<Vec<f64>>,
    ef: Vec<Vec<f64>>,
    ej: Vec<Vec<f64>>,
    ejv: Vec<Vec<f64>>,
}

/// Solve the small dense system A x = b in place (Gaussian elimination with
/// partial pivoting; m is a handful of DOFs). Returns false if singular.
fn dense_solve(a: &mut [f64], b: &mut [f64], m: usize) -> bool {
    for c in 0..m {
        let mut p = c;
        for r in c + 1..m {
            if a[r * m + c].abs() > a[p * m + c].abs() {
                p = r;
            }
        }
        if a[p * m + c] == 0.0 || !a[p * m + c].is_finite() {
            return false;
        }
        if p != c {
            for k in 0..m {
                a.swap(c * m + k, p * m + k);
            }
            b.swap(c, p);
        }
        let inv = 1.0 / a[c * m + c];
        for r in c + 1..m {
            let l = a[r * m + c] * inv;
            if l != 0.0 {
                for k in c..m {
                    a[r * m + k] -= l * a[c * m + k];
                }
                b[r] -= l * b[c];
            }
        }
    }
    for c in (0..m).rev() {
        let mut s = b[c];
        for k in c + 1..m {
            s -= a[c * m + k] * b[k];
        }
        b[c] = s / a[c * m + c];
    }
    true
}

fn singular(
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

/// Integrate from the initial state (u0, v0) (zeros when `None`) with the
/// nonlinear `elements` (may be empty). Setup problems are errors; a run
/// that diverges or is interrupted returns its partial result with
/// [`TransientResult::status`] set and a diagnosis.
pub fn newmark(
    sys: &System,
    opts: &NewmarkOptions,
    loads: &Loads,
    elements: &mut [Box<dyn ForceElement>],
    probes: &[Probe],
    initial: Option<(&[f64], &[f64])>,
) -> Result<TransientResult, SolveError> {
    let clock = std::time::Instant::now();
    let n = sys.n();
    let h = opts.dt;
    if !(h > 0.0 && h.is_finite() && opts.t_end > 0.0 && opts.t_end.is_finite()) {
        return Err(SolveError::Argument {
            name: "dt/t_end".into(),
            reason: "must be positive and finite".into(),
        });
    }
    if opts.record_every == 0 {
        return Err(SolveError::Argument {
            name: "record_every".into(),
            reason: "must be ≥ 1".into(),
        });
    }
    let (am, af, beta, gamma) =
        opts.scheme
            .parameters()
            .map_err(|reason| SolveError::Argument {
                name: "scheme".into(),
                reason,
            })?;
    if sys.has_speed_dependence() {
        return Err(SolveError::Argument {
            name: "bearing table".into(),
            reason: "speed-tabulated connections are not yet supported in transient runs".into(),
        });
    }
    check_elements(elements, n)?;
    loads.check(n)?;
    let speed = &opts.speed;
    let a0 = 1.0 / (beta * h * h);
    let a1 = gamma / (beta * h);
    let a2 = 1.0 / (beta * h);
    let a3 = 1.0 / (2.0 * beta) - 1.0;
    let a4 = gamma / beta - 1.0;
    let a5 = h * (gamma / (2.0 * beta) - 1.0);
    // D at the reference speed; other speeds add (Ω − Ω_ref)·G
    let w_ref = speed.omega(0.0);
    let d = Sparse::combine(1.0, &sys.c, w_ref, &sys.g);
    let (k_sym, k_skew) = sys.k.sym_skew();
    let md = crate::linalg::SparsePair::new(&sys.m, &d);
    let skew_free = k_skew.entries.is_empty();
    let pencil = Pencil::new(&[&sys.m, &sys.c, &sys.g, &sys.k], &[]);
    let coeffs = |w: f64| {
        [
            (1.0 - am) * a0,
            (1.0 - af) * a1,
            (1.0 - af) * a1 * w,
            1.0 - af,
        ]
    };
    let mut keff = BandedLu::<f64>::new(&pencil.layout);
    pencil.fill(&mut keff, &coeffs(w_ref));
    keff.factor()
        .map_err(|p| singular("Newmark effective matrix", sys, &pencil.layout, p.row))?;
    let mut mlu = BandedLu::<f64>::new(&pencil.layout);
    pencil.fill(&mut mlu, &[1.0, 0.0, 0.0, 0.0]);
    mlu.factor()
        .map_err(|p| singular("mass matrix", sys, &pencil.layout, p.row))?;
    let mut factorizations = 2usize;
    let mut w_fact = w_ref;

    let mut sol = vec![0.0; n];
    let mut cond = condense(sys, elements, &pencil, &keff, 1.0 - af, &mut sol);
    let m = cond.dofs.len();

    let (mut u, mut v) = super::initial_state(n, initial)?;
    let mut f = vec![0.0; n];
    let mut f_new = vec![0.0; n];
    let mut fnl = vec![0.0; m];
    let mut fnl_new = vec![0.0; m];
    let mut acc = vec![0.0; n];
    let mut tmp = vec![0.0; n];
    let mut tmp2 = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    let mut u_new = vec![0.0; n];
    let mut v_new = vec![0.0; n];
    let mut a_new = vec![0.0; n];

    // initial acceleration: M a = f + f_nl − D v − K u
    let (mut phi, mut w, wd0) = spin(speed, 0.0);
    loads.eval(0.0, phi, w, wd0, &mut f);
    if m > 0 {
        for (j, &dof) in cond.dofs.iter().enumerate() {
            cond.x[j] = u[dof];
            cond.vx[j] = v[dof];
        }
        eval_elements(elements, &mut cond, 0.0, phi, w);
        fnl.copy_from_slice(&cond.fx);
    }
    tmp.copy_from_slice(&f);
    for (j, &dof) in cond.dofs.iter().enumerate() {
        tmp[dof] += fnl[j];
    }
    d.matvec_add(-1.0, &v, &mut tmp);
    sys.k.matvec_add(-1.0, &u, &mut tmp);
    pencil.layout.to_solver(&tmp, &mut sol);
    mlu.solve_in_place(&mut sol);
    pencil.layout.from_solver(&sol, &mut acc);

    let (t0_kin, t0_pot) = super::energies(&sys.m, &k_sym, &u, &v, &mut tmp);
    let (mut w_in, mut w_diss, mut w_circ, mut w_nl) = (0.0, 0.0, 0.0, 0.0);
    let (mut newton_total, mut newton_max) = (0usize, 0usize);

    let steps = (opts.t_end / h).round() as usize;
    let mut rec = super::Recorder::new(
        probes,
        opts.record_from,
        steps / opts.record_every + 2,
        n,
        elements,
    )?;
    rec.push(0.0, 1e-12 * h, &u, &v, &acc, (phi, w), elements);
    let mut ticker = Ticker::new(&opts.control, opts.t_end);
    let mut status = RunStatus::Completed;
    let mut diagnosis = None;
    let mut done = 0usize;

    for k in 1..=steps {
        let t = k as f64 * h;
        if ticker.tick(t - h) {
            status = RunStatus::Interrupted;
            diagnosis = Some(format!("interrupted at t = {:.6e} s", t - h));
            break;
        }
        let (phi1, w1, wd1) = spin(speed, t);
        if w1 != w_fact {
            // run-up: D = C + ΩG changed, so K_eff and S change
            pencil.fill(&mut keff, &coeffs(w1));
            if let Err(p) = keff.factor() {
                return Err(singular(
                    "Newmark effective matrix",
                    sys,
                    &pencil.layout,
                    p.row,
                ));
            }
            factorizations += 1;
            w_fact = w1;
            update_influence(&mut cond, &pencil, &keff, 1.0 - af, &mut sol, &mut tmp);
        }
        loads.eval(t, phi1, w1, wd1, &mut f_new);
        // rhs = f_α + αf f_nl,n + M[(1−αm)(a0 u + a2 v + a3 a) − αm a]
        //       + D_{n+1}(1−αf)(a1 u + a4 v + a5 a) − αf(D_n v + K u)
        for i in 0..n {
            tmp[i] = (1.0 - am) * (a0 * u[i] + a2 * v[i] + a3 * acc[i]) - am * acc[i];
            tmp2[i] = (1.0 - af) * (a1 * u[i] + a4 * v[i] + a5 * acc[i]);
        }
        if af == 0.0 {
            rhs.copy_from_slice(&f_new);
        } else {
            for i in 0..n {
                rhs[i] = (1.0 - af) * f_new[i] + af * f[i];
            }
            for (j, &dof) in cond.dofs.iter().enumerate() {
                rhs[dof] += af * fnl[j];
            }
            d.matvec_add(-af, &v, &mut rhs);
            if w != w_ref {
                sys.g.matvec_add(-af * (w - w_ref), &v, &mut rhs);
            }
            sys.k.matvec_add(-af, &u, &mut rhs);
        }
        md.apply_add(&tmp, &tmp2, &mut rhs);
        if w1 != w_ref {
            sys.g.matvec_add(w1 - w_ref, &tmp2, &mut rhs);
        }
        pencil.layout.to_solver(&rhs, &mut sol);
        keff.solve_in_place(&mut sol);
        pencil.layout.from_solver(&sol, &mut u_new); // linear part u_L
        if m > 0 {
            match newton(
                elements,
                &mut cond,
                &u_new,
                &u,
                &v,
                &acc,
                (a1, a4, a5),
                (t, phi1, w1),
                opts,
            ) {
                Ok(iters) => {
                    newton_total += iters;
                    newton_max = newton_max.max(iters);
                }
                Err(detail) => {
                    status = RunStatus::Diverged;
                    diagnosis = Some(diagnose(
                        sys,
                        elements,
                        Method::Implicit,
                        h,
                        t,
                        &format!("Newton on the nonlinear DOFs failed: {detail}"),
                    ));
                    break;
                }
            }
            fnl_new.copy_from_slice(&cond.fx);
            // u = u_L + S f_N
            for (j, &fj) in fnl_new.iter().enumerate() {
                if fj != 0.0 {
                    let col = &cond.s_full[j * n..(j + 1) * n];
                    for (ui, si) in u_new.iter_mut().zip(col) {
                        *ui += si * fj;
                    }
                }
            }
        }
        if let Some(dof) = bad_dof(&u_new, opts.displacement_limit) {
            status = RunStatus::Diverged;
            let x = u_new[dof];
            diagnosis = Some(diagnose(
                sys,
                elements,
                Method::Implicit,
                h,
                t,
                &if x.is_finite() {
                    format!(
                        "displacement {x:.3e} at {} beyond the limit {:.3e}",
                        sys.dofs.label(dof),
                        opts.displacement_limit
                    )
                } else {
                    format!("non-finite displacement at {}", sys.dofs.label(dof))
                },
            ));
            break;
        }
        for i in 0..n {
            a_new[i] = a0 * (u_new[i] - u[i]) - a2 * v[i] - a3 * acc[i];
            v_new[i] = v[i] + h * ((1.0 - gamma) * acc[i] + gamma * a_new[i]);
        }
        // discrete energy increments (exact for Newmark, see module docs)
        for i in 0..n {
            tmp[i] = 0.5 * (v[i] + v_new[i]);
            tmp2[i] = 0.5 * (u[i] + u_new[i]);
        }
        let mut fw = 0.0;
        for i in 0..n {
            fw += tmp[i] * 0.5 * (f[i] + f_new[i]);
        }
        w_in += h * fw;
        for (j, &dof) in cond.dofs.iter().enumerate() {
            w_nl += h * tmp[dof] * 0.5 * (fnl[j] + fnl_new[j]);
        }
        rhs.iter_mut().for_each(|x| *x = 0.0);
        sys.c.matvec_add(1.0, &tmp, &mut rhs);
        w_diss += h * tmp.iter().zip(rhs.iter()).map(|(a, b)| a * b).sum::<f64>();
        if !skew_free || w1 != w {
            // circulatory work: skew stiffness, and the gyroscopic term when
            // Ω varies ((ΩGv)‾ ≠ Ω̄Gv̄); `sol` is free scratch here
            sol.iter_mut().for_each(|x| *x = 0.0);
            if !skew_free {
                k_skew.matvec_add(1.0, &tmp2, &mut sol);
            }
            if w1 != w {
                sys.g.matvec_add(0.5 * w, &v, &mut sol);
                sys.g.matvec_add(0.5 * w1, &v_new, &mut sol);
            }
            w_circ += h * tmp.iter().zip(sol.iter()).map(|(a, b)| a * b).sum::<f64>();
        }

        std::mem::swap(&mut u, &mut u_new);
        std::mem::swap(&mut v, &mut v_new);
        std::mem::swap(&mut acc, &mut a_new);
        std::mem::swap(&mut f, &mut f_new);
        std::mem::swap(&mut fnl, &mut fnl_new);
        (phi, w) = (phi1, w1);
        done = k;
        if m > 0 {
            commit(elements, &mut cond, &u, &v, t, phi, w);
        }
        if k % opts.record_every == 0 {
            rec.push(t, 1e-12 * h, &u, &v, &acc, (phi, w), elements);
        }
    }
    let (t1_kin, t1_pot) = super::energies(&sys.m, &k_sym, &u, &v, &mut tmp);
    let (dk, dp) = (t1_kin - t0_kin, t1_pot - t0_pot);
    let scale = [
        w_in,
        w_nl,
        dk,
        dp,
        w_diss,
        w_circ,
        t1_kin + t1_pot,
        t0_kin + t0_pot,
    ]
    .iter()
    .fold(0.0f64, |m, x| m.max(x.abs()));
    let resid = (w_in + w_nl - (dk + dp + w_diss + w_circ)).abs();
    let (times, channels) = rec.finish();
    Ok(TransientResult {
        t: times,
        channels,
        status,
        diagnosis,
        steps: done,
        rejected_steps: 0,
        events: Vec::new(),
        wall_time: clock.elapsed().as_secs_f64(),
        factorizations,
        newton_iterations_max: newton_max,
        newton_iterations_mean: if done > 0 {
            newton_total as f64 / done as f64
        } else {
            0.0
        },
        energy: EnergyBalance {
            input_work: w_in,
            element_work: w_nl,
            delta_kinetic: dk,
            delta_potential: dp,
            dissipated: w_diss,
            circulatory: w_circ,
            relative_residual: if scale > 0.0 { resid / scale } else { 0.0 },
        },
        final_state: (u, v, acc),
    })
}

/// Every element's DOFs exist.
pub(super) fn check_elements(
    elements: &[Box<dyn ForceElement>],
    n: usize,
) -> Result<(), SolveError> {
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

/// Build the nonlinear DOF set, the element maps and the influence matrix
/// S = scale·K_eff⁻¹ E_N.
fn condense(
    sys: &System,
    elements: &[Box<dyn ForceElement>],
    pencil: &Pencil,
    keff: &BandedLu<f64>,
    scale: f64,
    work: &mut [f64],
) -> Condensed {
    let n = sys.n();
    let mut dofs: Vec<usize> = elements
        .iter()
        .flat_map(|e| e.dofs().iter().copied())
        .collect();
    dofs.sort_unstable();
    dofs.dedup();
    let m = dofs.len();
    let map: Vec<Vec<usize>> = elements
        .iter()
        .map(|e| {
            e.dofs()
                .iter()
                .map(|d| dofs.binary_search(d).expect("collected above"))
                .collect()
        })
        .collect();
    let sizes: Vec<usize> = elements.iter().map(|e| e.dofs().len()).collect();
    let mut cond = Condensed {
        dofs,
        map,
        s_nn: vec![0.0; m * m],
        s_full: vec![0.0; n * m],
        x: vec![0.0; m],
        vx: vec![0.0; m],
        fx: vec![0.0; m],
        jq: vec![0.0; m * m],
        g: vec![0.0; m],
        jac: vec![0.0; m * m],
        dx: vec![0.0; m],
        eq: sizes.iter().map(|&k| vec![0.0; k]).collect(),
        ev: sizes.iter().map(|&k| vec![0.0; k]).collect(),
        ef: sizes.iter().map(|&k| vec![0.0; k]).collect(),
        ej: sizes.iter().map(|&k| vec![0.0; k * k]).collect(),
        ejv: sizes.iter().map(|&k| vec![0.0; k * k]).collect(),
    };
    let mut unit = vec![0.0; n];
    update_influence(&mut cond, pencil, keff, scale, work, &mut unit);
    cond
}

/// Recompute S = scale·K_eff⁻¹ E_N and S_NN after a factorisation, in
/// place (`work`, `unit`: scratch of length n).
fn update_influence(
    cond: &mut Condensed,
    pencil: &Pencil,
    keff: &BandedLu<f64>,
    scale: f64,
    work: &mut [f64],
    unit: &mut [f64],
) {
    let n = unit.len();
    let m = cond.dofs.len();
    for (j, &dof) in cond.dofs.iter().enumerate() {
        unit.iter_mut().for_each(|x| *x = 0.0);
        unit[dof] = scale;
        pencil.layout.to_solver(unit, work);
        keff.solve_in_place(work);
        pencil
            .layout
            .from_solver(work, &mut cond.s_full[j * n..(j + 1) * n]);
    }
    for r in 0..m {
        for c in 0..m {
            cond.s_nn[r * m + c] = cond.s_full[c * n + cond.dofs[r]];
        }
    }
}

/// Evaluate all elements at (cond.x, cond.vx): total force in cond.fx,
/// ∂f/∂q in cond.jq and ∂f/∂q̇ accumulated into cond.jac (both m×m).
fn eval_elements(
    elements: &[Box<dyn ForceElement>],
    cond: &mut Condensed,
    t: f64,
    phi: f64,
    w: f64,
) {
    let m = cond.dofs.len();
    cond.fx.iter_mut().for_each(|x| *x = 0.0);
    cond.jq.iter_mut().for_each(|x| *x = 0.0);
    cond.jac.iter_mut().for_each(|x| *x = 0.0);
    for (e, el) in elements.iter().enumerate() {
        let map = &cond.map[e];
        for (l, &j) in map.iter().enumerate() {
            cond.eq[e][l] = cond.x[j];
            cond.ev[e][l] = cond.vx[j];
        }
        cond.ef[e].iter_mut().for_each(|x| *x = 0.0);
        cond.ej[e].iter_mut().for_each(|x| *x = 0.0);
        cond.ejv[e].iter_mut().for_each(|x| *x = 0.0);
        let state = ElementState {
            t,
            phi,
            omega: w,
            q: &cond.eq[e],
            v: &cond.ev[e],
        };
        el.eval(
            &state,
            &mut ElementOutput {
                f: &mut cond.ef[e],
                dfdq: &mut cond.ej[e],
                dfdv: &mut cond.ejv[e],
            },
        );
        let k = map.len();
        for (l, &j) in map.iter().enumerate() {
            cond.fx[j] += cond.ef[e][l];
            for (l2, &j2) in map.iter().enumerate() {
                cond.jq[j * m + j2] += cond.ej[e][l * k + l2];
                cond.jac[j * m + j2] += cond.ejv[e][l * k + l2];
            }
        }
    }
}

/// Newton on the condensed equation; on return cond.fx holds f_N at the
/// converged state. Returns the iteration count.
#[allow(clippy::too_many_arguments)]
fn newton(
    elements: &[Box<dyn ForceElement>],
    cond: &mut Condensed,
    u_lin: &[f64],
    u: &[f64],
    v: &[f64],
    acc: &[f64],
    (a1, a4, a5): (f64, f64, f64),
    (t, phi, w): (f64, f64, f64),
    opts: &NewmarkOptions,
) -> Result<usize, String> {
    let m = cond.dofs.len();
    // start from the linear prediction
    for (j, &dof) in cond.dofs.iter().enumerate() {
        cond.x[j] = u_lin[dof];
    }
    let scale = cond.dofs.iter().map(|&d| u[d].abs()).fold(0.0f64, f64::max);
    for it in 1..=opts.max_newton {
        for (j, &dof) in cond.dofs.iter().enumerate() {
            cond.vx[j] = a1 * (cond.x[j] - u[dof]) - a4 * v[dof] - a5 * acc[dof];
        }
        eval_elements(elements, cond, t, phi, w);
        // g = x − u_L − S f ;  J = I − S (J_q + a1 J_v)
        for r in 0..m {
            let mut sf = 0.0;
            for c in 0..m {
                sf += cond.s_nn[r * m + c] * cond.fx[c];
            }
            cond.g[r] = cond.x[r] - u_lin[cond.dofs[r]] - sf;
        }
        for idx in 0..m * m {
            cond.jq[idx] += a1 * cond.jac[idx];
        }
        for r in 0..m {
            for c in 0..m {
                let mut sj = 0.0;
                for l in 0..m {
                    sj += cond.s_nn[r * m + l] * cond.jq[l * m + c];
                }
                cond.jac[r * m + c] = if r == c { 1.0 } else { 0.0 } - sj;
            }
        }
        for r in 0..m {
            cond.dx[r] = -cond.g[r];
        }
        if !dense_solve(&mut cond.jac, &mut cond.dx, m) {
            return Err("singular condensed Jacobian".into());
        }
        let xmax = cond.x.iter().fold(scale, |a, b| a.max(b.abs()));
        let step = cond.dx.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for r in 0..m {
            cond.x[r] += cond.dx[r];
        }
        if step <= opts.newton_tol * xmax.max(1e-12) {
            // final force at the converged x
            for (j, &dof) in cond.dofs.iter().enumerate() {
                cond.vx[j] = a1 * (cond.x[j] - u[dof]) - a4 * v[dof] - a5 * acc[dof];
            }
            eval_elements(elements, cond, t, phi, w);
            return Ok(it);
        }
    }
    Err(format!(
        "no convergence in {} iterations (step too large for the contact stiffness?)",
        opts.max_newton
    ))
}

fn commit(
    elements: &mut [Box<dyn ForceElement>],
    cond: &mut Condensed,
    u: &[f64],
    v: &[f64],
    t: f64,
    phi: f64,
    w: f64,
) {
    // reuse the per-element buffers: no allocation inside the step loop
    for (e, el) in elements.iter_mut().enumerate() {
        for (l, &d) in el.dofs().iter().enumerate() {
            cond.eq[e][l] = u[d];
            cond.ev[e][l] = v[d];
        }
        el.commit(&ElementState {
            t,
            phi,
            omega: w,
            q: &cond.eq[e],
            v: &cond.ev[e],
        });
    }
}
