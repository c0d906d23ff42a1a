//! What a stopped run says: the bad DOF, the step the stiffness calls for,
//! and the displacement limit's wording.

use super::stepper::StepOutcome;
use super::Elements;
use crate::linalg::banded::Pencil;
use crate::linalg::{BandedLu, Sparse};
use crate::system::System;

/// Index of the first DOF whose displacement is non-finite or beyond
/// `limit` in magnitude, if any.
#[inline]
pub(crate) fn bad_dof(u: &[f64], limit: f64) -> Option<usize> {
    // one pass; NaN fails the comparison
    u.iter().position(|x| x.is_nan() || x.abs() > limit)
}

/// [`bad_dof`] except that a drive's spin angle (the last DOF, unbounded)
/// only has to be finite.
pub(crate) fn bad_dof_spin(u: &[f64], limit: f64, spin_dof: Option<usize>) -> Option<usize> {
    match spin_dof {
        Some(k) => bad_dof(&u[..k], limit)
            .or_else(|| u[k..].iter().position(|x| !x.is_finite()).map(|p| p + k)),
        None => bad_dof(u, limit),
    }
}

/// Which integrator a diagnosis is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Method {
    Implicit,
    /// An implicit method whose Newton iteration failed (not its step).
    Newton,
    Rk4,
    Dopri,
}

/// A diagnosis for a run that failed at time t: what happened, where, the
/// highest natural frequency with the force elements' stiffness added
/// (power iteration on M⁻¹K; with a two-body element's 2k bound it is an
/// upper bound of it), and the step that frequency calls for — for RK4 a
/// bound valid at any damping ratio (issue 22, item 11).
pub(crate) fn diagnose(
    sys: &System,
    elements: &Elements,
    method: Method,
    h: f64,
    t: f64,
    what: &str,
) -> String {
    let n = sys.n();
    let mut out = format!("t = {t:.6e} s: {what}");
    // stiffness with the elements' largest stiffness on their translation
    // DOFs, as an upper bound of the element's stiffness matrix: k on each
    // of a one-body element's (y, z); 2k on each when it couples two bodies
    // (a rotor and a moving stator, more than two translation DOFs), since
    // k(x₁ − x₂)² ≤ 2k(x₁² + x₂²) — the diagonal k alone missed the relative
    // mode k(1/m₁ + 1/m₂) (issue 22, item 11: the blade rub at 1e12 N/m
    // between the disc and a 11.7 kg casing)
    let mut kdiag = vec![0.0; n];
    let mut stiff: Option<(&str, f64)> = None;
    for e in elements {
        let k = e.max_stiffness();
        if k > 0.0 {
            let translations = e
                .dofs()
                .iter()
                .filter(|&&d| sys.dofs.is_translation(d))
                .count();
            let bound = if translations > 2 { 2.0 * k } else { k };
            for &d in e.dofs() {
                if sys.dofs.is_translation(d) {
                    kdiag[d] += bound;
                }
            }
            if stiff.is_none_or(|(_, ks)| k > ks) {
                stiff = Some((e.name(), k));
            }
        }
    }
    // largest eigenvalue of M⁻¹A by power iteration (A symmetric positive
    // semi-definite, so M⁻¹A has real non-negative eigenvalues)
    let pencil = Pencil::new(&[&sys.m], &[]);
    let mut mlu = BandedLu::<f64>::new(&pencil.layout);
    pencil.fill(&mut mlu, &[1.0]);
    let m_ok = mlu.factor().is_ok();
    let lam = |a: &Sparse, extra: &[f64]| -> Option<f64> {
        if !m_ok {
            return None;
        }
        let mut x: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * (i % 7) as f64).collect();
        let (mut y, mut s) = (vec![0.0; n], vec![0.0; n]);
        let mut lam = 0.0;
        for _ in 0..200 {
            a.matvec(&x, &mut y);
            for i in 0..n {
                y[i] += extra[i] * x[i];
            }
            pencil.layout.to_solver(&y, &mut s);
            mlu.solve_in_place(&mut s);
            pencil.layout.from_solver(&s, &mut y);
            let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
            if !norm.is_finite() {
                return None;
            }
            if norm == 0.0 {
                return Some(0.0);
            }
            lam = norm / x.iter().map(|v| v * v).sum::<f64>().sqrt();
            for i in 0..n {
                x[i] = y[i] / norm;
            }
        }
        Some(lam)
    };
    let (k_sym, _) = sys.k.sym_skew();
    let (c_sym, _) = sys.c.sym_skew();
    let w_max = lam(&k_sym, &kdiag).map(f64::sqrt);
    let c_max = lam(&c_sym, &vec![0.0; n]).unwrap_or(0.0);
    // the fastest eigenvalue of the first-order system, |λ| for a mode with
    // ω² and damping rate c: ω when c ≤ 2ω, c/2 + √(c²/4 − ω²) ≈ c when
    // overdamped (stiffness-proportional damping makes high modes so)
    let lam_fast = w_max.map(|w| {
        if c_max > 2.0 * w {
            0.5 * c_max + (0.25 * c_max * c_max - w * w).sqrt()
        } else {
            w
        }
    });
    if let Some((name, k)) = stiff {
        out += &format!("; stiffest element `{name}` ({k:.3e} N/m)");
    }
    if let Some(w) = w_max.filter(|w| *w > 0.0) {
        let period = std::f64::consts::TAU / w;
        out += &format!(
            "; highest natural frequency {:.4e} Hz (period {period:.3e} s)",
            w / std::f64::consts::TAU
        );
        let lf = lam_fast.unwrap_or(w);
        if lf > 1.5 * w {
            out += &format!(
                "; damping makes the fastest mode decay at {lf:.3e} 1/s (stiffness-proportional damping β·K?)"
            );
        }
        out += &step_advice(method, h, (w, lf, c_max));
    }
    out
}

/// The words a diagnosis starts its reason with when the run was stopped
/// by the displacement limit (a finite displacement beyond
/// `solver.displacement_limit`), not by a non-finite state: the CLI says
/// "stopped at the displacement limit" instead of "diverged" for them.
pub const LIMIT_STOP: &str = "stopped by the displacement limit";

/// RK4's verdict in a diagnosis when the step is beyond its stability bound.
const UNSTABLE_STEP: &str = "step too large, reduce dt or use the implicit integrator";

/// Whether a stopped run's diagnosis says the displacement limit stopped
/// a finite state (and no explicit step beyond its stability bound explains
/// the growth): the limit, not a divergence, ended the run.
pub fn stopped_by_limit(diagnosis: &str) -> bool {
    diagnosis.contains(LIMIT_STOP) && !diagnosis.contains(UNSTABLE_STEP)
}

/// What is wrong with DOF `dof`'s displacement `x` (non-finite, or beyond
/// `limit`), for a stopped run's diagnosis. A finite displacement names
/// the limit and the model-file field that raises it (issue 22, item 16): a
/// nondimensional model's unit displacements are not a divergence.
fn displacement_problem(sys: &System, dof: usize, x: f64, limit: f64) -> String {
    if x.is_finite() {
        format!(
            "{LIMIT_STOP} ({limit:.3e} m or rad, solver.displacement_limit): displacement {x:.3e} \
             at {} is beyond it, the state is finite — if displacements of this size are expected \
             (a nondimensional model, a large orbit), raise solver.displacement_limit; \
             otherwise the response is growing without bound",
            sys.dofs.label(dof)
        )
    } else {
        format!("non-finite displacement at {}", sys.dofs.label(dof))
    }
}

/// The outcome of a step that left DOF `dof` at displacement `x`, beyond
/// `limit` or not finite, at time t (step h): the diagnosis as a stop at
/// the limit or, for a non-finite state, a divergence.
pub(crate) fn displacement_stop(
    sys: &System,
    elements: &Elements,
    method: Method,
    (h, t): (f64, f64),
    (dof, x, limit): (usize, f64, f64),
) -> StepOutcome {
    let d = diagnose(
        sys,
        elements,
        method,
        h,
        t,
        &displacement_problem(sys, dof, x, limit),
    );
    if x.is_finite() {
        StepOutcome::Limit(d)
    } else {
        StepOutcome::Diverged(d)
    }
}

/// The advice of a diagnosis on the step h of `method`, given the highest
/// natural frequency w (rad/s), the fastest eigenvalue |λ| = lf (1/s) and
/// the largest damping rate c_max.
fn step_advice(method: Method, h: f64, (w, lf, c_max): (f64, f64, f64)) -> String {
    let period = std::f64::consts::TAU / w;
    match method {
        Method::Rk4 => {
            // RK4's stability region reaches 2.785 along the negative
            // real axis (an overdamped mode, λ real) but only 2.6198 at
            // its narrowest, 120–125° from the positive real axis (a
            // mode of damping ratio ≈ 0.5; 2.828 on the imaginary axis):
            // an oscillatory mode (|λ| = ω whatever its damping) gets
            // the bound valid at any damping ratio below 1; an
            // overdamped fastest mode (real λ) gets the real-axis one,
            // unless an oscillatory mode at ω_max sets a smaller step
            let (crit, rs) = if c_max > 2.0 * w && 2.785 / lf < 2.6 / w {
                (2.785 / lf, "2.785")
            } else {
                (2.6 / w, "2.6")
            };
            format!(
                "; RK4 is stable for dt < {rs}/|λ| = {crit:.3e} s (dt = {h:.3e} s){}",
                if h > crit {
                    format!(": {UNSTABLE_STEP}")
                } else {
                    String::new()
                }
            )
        }
        Method::Newton => {
            format!(
                "; the implicit rule is stable at any step (dt = {h:.3e} s; resolving that \
                 frequency takes dt ≤ period/20 = {:.3e} s): Newton's iteration failed, not the \
                 step — raise solver.max_newton, or shorten dt to start Newton closer to the solution",
                period / 20.0
            )
        }
        Method::Implicit => {
            format!(
                "; to resolve it use dt ≤ period/20 = {:.3e} s (dt = {h:.3e} s){}",
                period / 20.0,
                if h > period / 20.0 {
                    ": step too large for the stiffness"
                } else {
                    ""
                }
            )
        }
        Method::Dopri => {
            let crit = 3.3 / lf;
            format!(
                "; an explicit method needs steps below ≈ 3.3/|λ| = {crit:.3e} s (last step {h:.3e} s){}",
                if h < crit * 1e-3 {
                    ": the step collapsed far below it — a discontinuous force or an unbounded response"
                } else {
                    "; a stiff model is better run with the implicit integrator"
                }
            )
        }
    }
}
