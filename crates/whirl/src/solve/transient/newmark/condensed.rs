//! The condensed Newton iteration of the implicit methods: the nonlinear
//! DOF set N, the influence matrix S = (1−αf)·K_eff⁻¹E_N, Newton (with the
//! line search and the multiplier updates) on the m-dimensional equation
//! g(x) = x − u_L,N − S_NN f_N(x, v(x)) = 0, and the elements' commits.

use super::super::Elements;
use crate::forces::{ElementOutput, ElementScratch, ElementState};
use crate::linalg::{BandedLayout, BandedLu};
use crate::solve::newton::{LineSearch, Trial, SEARCH_ITERATIONS};
use crate::solve::problem::NewmarkOptions;
use crate::system::System;

/// The nonlinear DOF set and per-element work buffers, built before the loop.
pub(super) struct Condensed {
    /// Global DOFs of N.
    pub(super) dofs: Vec<usize>,
    /// Their positions in solver order.
    pub(super) pos: Vec<usize>,
    /// For each element, the positions of its local DOFs in N.
    pub(super) map: Vec<Vec<usize>>,
    /// A single element whose local DOFs are N in order (one contact): it
    /// is evaluated on the condensed vectors directly.
    pub(super) direct: bool,
    /// S_NN (m×m, row-major) and S (n×m, column-major by N index, solver
    /// order).
    pub(super) s_nn: Vec<f64>,
    pub(super) s_full: Vec<f64>,
    // work
    pub(super) x: Vec<f64>,
    pub(super) vx: Vec<f64>,
    pub(super) fx: Vec<f64>,
    pub(super) jq: Vec<f64>,
    pub(super) g: Vec<f64>,
    pub(super) jac: Vec<f64>,
    pub(super) dx: Vec<f64>,
    /// The line search's last accepted iterate, and its backtracking steps
    /// over the run.
    pub(super) x_acc: Vec<f64>,
    pub(super) backtracks: usize,
    /// The start of the step's solve (restored for the line-search
    /// attempt), and the solves that needed it over the run.
    pub(super) x_start: Vec<f64>,
    pub(super) globalised: usize,
    pub(super) el: ElementScratch,
}

/// Build the nonlinear DOF set, the element maps and the influence matrix
/// S = scale·K_eff⁻¹ E_N.
pub(super) fn condense(
    sys: &System,
    elements: &Elements,
    layout: &BandedLayout,
    keff: &BandedLu<f64>,
    scale: f64,
) -> Condensed {
    let n = sys.n();
    let (dofs, map) = super::super::dof_set(elements, None);
    let m = dofs.len();
    let pos = dofs.iter().map(|&d| layout.iperm[d]).collect();
    let direct = map.len() == 1 && map[0].iter().copied().eq(0..m);
    let mut cond = Condensed {
        dofs,
        pos,
        map,
        direct,
        s_nn: vec![0.0; m * m],
        s_full: vec![0.0; n * m],
        x: vec![0.0; m],
        vx: vec![0.0; m],
        fx: vec![0.0; m],
        jq: vec![0.0; m * m],
        g: vec![0.0; m],
        jac: vec![0.0; m * m],
        dx: vec![0.0; m],
        x_acc: vec![0.0; m],
        backtracks: 0,
        x_start: vec![0.0; m],
        globalised: 0,
        el: ElementScratch::new(elements),
    };
    update_influence(&mut cond, keff, scale);
    cond
}

/// Recompute S = scale·K_eff⁻¹ E_N and S_NN after a factorisation, in
/// place.
pub(super) fn update_influence(cond: &mut Condensed, keff: &BandedLu<f64>, scale: f64) {
    let solve = &mut |x: &mut [f64]| keff.solve_in_place(x);
    let (full, nn) = (&mut cond.s_full, &mut cond.s_nn);
    super::super::impact::influence(&cond.pos, scale, solve, full, nn);
}

/// Evaluate all elements at (cond.x, cond.vx): total force in cond.fx,
/// ∂f/∂q in cond.jq and ∂f/∂q̇ accumulated into cond.jac (both m×m, m the
/// number of nonlinear DOFs).
#[inline(always)]
pub(super) fn eval_elements(
    elements: &Elements,
    cond: &mut Condensed,
    t: f64,
    phi: f64,
    w: f64,
    m: usize,
) {
    cond.fx[..m].iter_mut().for_each(|x| *x = 0.0);
    cond.jq[..m * m].iter_mut().for_each(|x| *x = 0.0);
    cond.jac[..m * m].iter_mut().for_each(|x| *x = 0.0);
    if cond.direct {
        // no gather and scatter: the element's force and Jacobians are the
        // totals (the sums below add them to zeros)
        elements[0].eval(
            &ElementState {
                t,
                phi,
                omega: w,
                q: &cond.x[..m],
                v: &cond.vx[..m],
            },
            &mut ElementOutput {
                f: &mut cond.fx[..m],
                dfdq: &mut cond.jq[..m * m],
                dfdv: &mut cond.jac[..m * m],
            },
        );
        return;
    }
    for (e, el) in elements.iter().enumerate() {
        let map = &cond.map[e];
        for ((q, v), &j) in cond.el.q[e]
            .iter_mut()
            .zip(cond.el.v[e].iter_mut())
            .zip(map)
        {
            *q = cond.x[j];
            *v = cond.vx[j];
        }
        cond.el.eval(e, el.as_ref(), t, phi, w);
        let k = map.len();
        let rows = cond.el.dfdq[e]
            .chunks_exact(k)
            .zip(cond.el.dfdv[e].chunks_exact(k));
        for ((&j, &f), (dq, dv)) in map.iter().zip(&cond.el.f[e]).zip(rows) {
            cond.fx[j] += f;
            let jq = &mut cond.jq[j * m..(j + 1) * m];
            let jv = &mut cond.jac[j * m..(j + 1) * m];
            for ((&j2, &a), &b) in map.iter().zip(dq).zip(dv) {
                jq[j2] += a;
                jv[j2] += b;
            }
        }
    }
}

/// Newton on the condensed equation; on return cond.fx holds f_N at the
/// converged state. With augmented-Lagrangian contacts, each convergence is
/// followed by a multiplier update and Newton resumes from the converged
/// state, until no multiplier changes or `max_augmentations` rounds were
/// done (the penetration is then left above the tolerance, counted in
/// `augmentation_limit_steps`). Returns the Newton iteration count over
/// all rounds and the number of rounds that changed a multiplier.
#[allow(clippy::too_many_arguments)]
pub(super) fn newton(
    elements: &mut Elements,
    cond: &mut Condensed,
    u_lin: &[f64],
    u: &[f64],
    v: &[f64],
    acc: &[f64],
    coeffs: (f64, f64, f64),
    spin: (f64, f64, f64),
    opts: &NewmarkOptions,
    augmented: bool,
) -> Result<(usize, usize), String> {
    let mut iters = 0;
    let mut rounds = 0;
    loop {
        // the common sizes (one contact on a rigid or a moving stator) get
        // their own copy with m known, so the m×m loops unroll
        let warm = rounds > 0;
        let m = cond.dofs.len();
        // plain Newton first (every run that converged before the line
        // search existed is unchanged to the bit); when it fails, the solve
        // restarts from the same start with the line search
        cond.x_start[..m].copy_from_slice(&cond.x[..m]);
        let vecs = (u_lin, u, v, acc);
        let attempt = |search: bool, cond: &mut Condensed| match m {
            2 => newton_m(elements, cond, vecs, coeffs, spin, opts, 2, (warm, search)),
            4 => newton_m(elements, cond, vecs, coeffs, spin, opts, 4, (warm, search)),
            m => newton_m(elements, cond, vecs, coeffs, spin, opts, m, (warm, search)),
        };
        iters += match attempt(false, cond) {
            Ok(k) => k,
            Err(_) => {
                iters += opts.max_newton;
                cond.globalised += 1;
                cond.x[..m].copy_from_slice(&cond.x_start[..m]);
                attempt(true, cond)?
            }
        };
        if !augmented || rounds == opts.max_augmentations {
            return Ok((iters, rounds));
        }
        if augment(elements, cond, spin, rounds) == 0 {
            return Ok((iters, rounds));
        }
        rounds += 1;
    }
}

/// Multiplier updates of every element at the converged state in cond.x,
/// cond.vx (`round` counts this step's updates from 0); the number of
/// points changed.
fn augment(
    elements: &mut Elements,
    cond: &mut Condensed,
    (t, phi, w): (f64, f64, f64),
    round: usize,
) -> usize {
    let mut changed = 0;
    for (e, el) in elements.iter_mut().enumerate() {
        if !el.has_multipliers() {
            continue;
        }
        for (l, &j) in cond.map[e].iter().enumerate() {
            cond.el.q[e][l] = cond.x[j];
            cond.el.v[e][l] = cond.vx[j];
        }
        changed += el.augment(&cond.el.state(e, t, phi, w), round);
    }
    changed
}

/// [`newton`] for m nonlinear DOFs.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn newton_m(
    elements: &Elements,
    cond: &mut Condensed,
    (u_lin, u, v, acc): (&[f64], &[f64], &[f64], &[f64]),
    (a1, a4, a5): (f64, f64, f64),
    (t, phi, w): (f64, f64, f64),
    opts: &NewmarkOptions,
    m: usize,
    (warm, search): (bool, bool),
) -> Result<usize, String> {
    // start from the linear prediction (all vectors in solver order), or
    // from the previous convergence after a multiplier update
    if !warm {
        for (j, &p) in cond.pos[..m].iter().enumerate() {
            cond.x[j] = u_lin[p];
        }
    }
    let scale = cond.pos[..m]
        .iter()
        .map(|&p| u[p].abs())
        .fold(0.0f64, f64::max);
    let mut ls = LineSearch::new();
    let limit = if search {
        SEARCH_ITERATIONS * opts.max_newton
    } else {
        opts.max_newton
    };
    for it in 1..=limit {
        for (j, &p) in cond.pos[..m].iter().enumerate() {
            cond.vx[j] = a1 * (cond.x[j] - u[p]) - a4 * v[p] - a5 * acc[p];
        }
        eval_elements(elements, cond, t, phi, w, m);
        if it == 1
            && !warm
            && cond.fx[..m]
                .iter()
                .chain(&cond.jq[..m * m])
                .chain(&cond.jac[..m * m])
                .all(|&x| x == 0.0)
        {
            // every element is open at the linear prediction (force and
            // Jacobians exactly zero): g = 0 and J = I, so the Newton step
            // is exactly zero and x = u_L is the converged state, with
            // cond.fx (zero) already its force — what the general path
            // below would return after a second, identical evaluation
            return Ok(1);
        }
        // g = x − u_L − S f ;  J = I − S (J_q + a1 J_v)
        condensed_residual(cond, u_lin, m);
        // globalisation (crate::solve::newton): the full correction when
        // it lowers ‖g‖ (m, rad: g is a displacement), else backtrack along
        // it from the last accepted iterate
        if search {
            loop {
                let norm = cond.g[..m].iter().map(|g| g * g).sum::<f64>().sqrt();
                match ls.check(norm) {
                    Trial::Accept => break,
                    Trial::Retry(lambda) => {
                        for (j, &p) in cond.pos[..m].iter().enumerate() {
                            cond.x[j] = cond.x_acc[j] + lambda * cond.dx[j];
                            cond.vx[j] = a1 * (cond.x[j] - u[p]) - a4 * v[p] - a5 * acc[p];
                        }
                        eval_elements(elements, cond, t, phi, w, m);
                        condensed_residual(cond, u_lin, m);
                    }
                    Trial::Exhausted => {
                        cond.backtracks += ls.backtracks;
                        return Err(format!(
                        "stalled at iteration {it}: no step along the Newton correction lowers \
                         the residual {:.3e} m (a singular or inexact Jacobian)",
                        ls.accepted_norm()
                    ));
                    }
                }
            }
        }
        for (q, &d) in cond.jq[..m * m].iter_mut().zip(&cond.jac[..m * m]) {
            *q += a1 * d;
        }
        // row r of S·J_q accumulated over l in order, as the sum
        // Σ_l S[r][l] J_q[l][c] of each entry
        for (r, (jrow, srow)) in cond.jac[..m * m]
            .chunks_exact_mut(m)
            .zip(cond.s_nn[..m * m].chunks_exact(m))
            .enumerate()
        {
            jrow.iter_mut().for_each(|x| *x = 0.0);
            for (&s, qrow) in srow.iter().zip(cond.jq[..m * m].chunks_exact(m)) {
                for (x, &q) in jrow.iter_mut().zip(qrow) {
                    *x += s * q;
                }
            }
            for (c, x) in jrow.iter_mut().enumerate() {
                *x = if r == c { 1.0 } else { 0.0 } - *x;
            }
        }
        for (d, &g) in cond.dx[..m].iter_mut().zip(&cond.g[..m]) {
            *d = -g;
        }
        if !crate::linalg::dense::dense_solve(&mut cond.jac[..m * m], &mut cond.dx[..m], m) {
            return Err("singular condensed Jacobian".into());
        }
        let xmax = cond.x[..m].iter().fold(scale, |a, b| a.max(b.abs()));
        let step = cond.dx[..m].iter().fold(0.0f64, |a, b| a.max(b.abs()));
        cond.x_acc[..m].copy_from_slice(&cond.x[..m]);
        for (x, &d) in cond.x[..m].iter_mut().zip(&cond.dx[..m]) {
            *x += d;
        }
        if step <= opts.newton_tol * xmax.max(1e-12) {
            cond.backtracks += ls.backtracks;
            // the force at the converged x = x_k + Δx to first order,
            // f + (J_q + a1 J_v)Δx (cond.jq holds that total derivative at
            // x_k): the remainder is O(|f''|·|Δx|²) with |Δx| ≤ newton_tol·|x|,
            // far below round-off of the step — and it saves an element
            // evaluation per step
            for (j, &p) in cond.pos[..m].iter().enumerate() {
                cond.vx[j] = a1 * (cond.x[j] - u[p]) - a4 * v[p] - a5 * acc[p];
                let row = &cond.jq[j * m..(j + 1) * m];
                cond.fx[j] += row
                    .iter()
                    .zip(&cond.dx[..m])
                    .map(|(a, b)| a * b)
                    .sum::<f64>();
            }
            return Ok(it);
        }
    }
    cond.backtracks += ls.backtracks;
    Err(format!(
        "no convergence in {limit} iterations ({} line-search backtracks, residual {:.3e} m)",
        ls.backtracks,
        ls.accepted_norm()
    ))
}

/// g = x − u_L,N − S_NN f_N of the condensed Newton iteration into `cond.g`.
#[inline(always)]
fn condensed_residual(cond: &mut Condensed, u_lin: &[f64], m: usize) {
    for ((g, srow), (&x, &p)) in cond.g[..m]
        .iter_mut()
        .zip(cond.s_nn[..m * m].chunks_exact(m))
        .zip(cond.x[..m].iter().zip(&cond.pos[..m]))
    {
        let sf = srow
            .iter()
            .zip(&cond.fx[..m])
            .fold(0.0, |s, (a, f)| s + a * f);
        *g = x - u_lin[p] - sf;
    }
}

pub(super) fn commit(
    elements: &mut Elements,
    cond: &mut Condensed,
    u: &[f64],
    v: &[f64],
    t: f64,
    phi: f64,
    w: f64,
) {
    // reuse the per-element buffers: no allocation inside the step loop;
    // u, v in solver order
    for (e, el) in elements.iter_mut().enumerate() {
        for (l, &j) in cond.map[e].iter().enumerate() {
            let p = cond.pos[j];
            cond.el.q[e][l] = u[p];
            cond.el.v[e][l] = v[p];
        }
        el.commit(&cond.el.state(e, t, phi, w));
    }
}
