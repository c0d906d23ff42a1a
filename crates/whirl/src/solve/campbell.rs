//! Campbell diagram with mode tracking, and critical speeds where a branch
//! crosses an excitation order (1× by default).
//!
//! Tracking: modes at consecutive speeds are paired by the modal assurance
//! criterion (MAC) of their complex shapes, greedily from the best pair down.
//! Critical speed: a root of g(Ω) = f_d(Ω) − order·Ω/2π on a branch,
//! bracketed on the grid and converged by the Illinois (modified regula
//! falsi) method, re-solving the modes at each trial speed and following the
//! branch by MAC. The damped natural frequency f_d = Im λ/2π is used.

use super::modal::{mac, BasisMethod, ModalResult, ModalSolver, Mode, Whirl};
use crate::system::System;
use crate::SolveError;
use serde::Serialize;
use std::f64::consts::PI;

/// One tracked mode over the speed grid.
#[derive(Debug, Clone, Serialize)]
pub struct Branch {
    /// Damped frequency at each speed, Hz.
    pub frequency_hz: Vec<f64>,
    /// Damping ratio at each speed.
    pub damping_ratio: Vec<f64>,
    /// Whirl at each speed.
    pub whirl: Vec<Whirl>,
}

/// A critical speed.
#[derive(Debug, Clone, Serialize)]
pub struct CriticalSpeed {
    /// Speed, rpm.
    pub speed_rpm: f64,
    /// Frequency of the mode there, Hz.
    pub frequency_hz: f64,
    /// Whirl of the mode there.
    pub whirl: Whirl,
    /// Damping ratio of the mode there.
    pub damping_ratio: f64,
    /// Index of the branch.
    pub branch: usize,
    /// Excitation order.
    pub order: f64,
}

/// Campbell diagram.
#[derive(Debug, Clone, Serialize)]
pub struct Campbell {
    /// Speeds, rpm.
    pub speeds_rpm: Vec<f64>,
    /// Tracked branches.
    pub branches: Vec<Branch>,
    /// Critical speeds for `order`, sorted by speed.
    pub critical_speeds: Vec<CriticalSpeed>,
    /// Excitation order used for the critical speeds.
    pub order: f64,
    /// Banded LU factorisations used (cost diagnostics).
    pub factorizations: usize,
    /// Speeds at which the fast path fell back to the dense solver.
    pub dense_fallbacks: usize,
}

/// Compute a Campbell diagram over `speeds_rpm` (increasing) with the
/// `n_modes` lowest modes, and the critical speeds for excitation `order`.
pub fn campbell(
    sys: &System,
    speeds_rpm: &[f64],
    n_modes: usize,
    order: f64,
) -> Result<Campbell, SolveError> {
    campbell_with(sys, speeds_rpm, n_modes, order, BasisMethod::Auto)
}

/// [`campbell`] with the undamped basis computed by `basis` (dense or
/// Lanczos; [`BasisMethod::Auto`] picks by model size).
pub fn campbell_with(
    sys: &System,
    speeds_rpm: &[f64],
    n_modes: usize,
    order: f64,
    basis: BasisMethod,
) -> Result<Campbell, SolveError> {
    if speeds_rpm.is_empty() {
        return Err(SolveError::Argument {
            name: "speeds".into(),
            reason: "no speeds given".into(),
        });
    }
    if speeds_rpm.windows(2).any(|w| w[1] <= w[0]) || speeds_rpm.iter().any(|s| !s.is_finite()) {
        return Err(SolveError::Argument {
            name: "speeds".into(),
            reason: "speeds must be finite and increasing".into(),
        });
    }
    let mut solver = ModalSolver::with_basis(sys, n_modes + 1, basis)?;
    let first = solver.solve(crate::rpm_to_rad_s(speeds_rpm[0]))?;
    let nb = n_modes.min(first.modes.len());
    let mut tracked: Vec<Vec<Mode>> = first
        .modes
        .iter()
        .take(nb)
        .map(|m| vec![m.clone()])
        .collect();
    for k in 1..speeds_rpm.len() {
        let w = crate::rpm_to_rad_s(speeds_rpm[k]);
        let next = match continue_branches(&mut solver, &tracked, speeds_rpm, k) {
            Some(modes) => modes,
            None => {
                // continuation failed (or two branches met): full solve and MAC pairing
                let res = solver.solve(w)?;
                let prev: Vec<&Mode> = tracked
                    .iter()
                    .map(|t| t.last().expect("non-empty"))
                    .collect();
                let assign = assign_by_mac(&prev, &res.modes);
                assign.iter().map(|&c| res.modes[c].clone()).collect()
            }
        };
        for (t, m) in tracked.iter_mut().zip(next) {
            t.push(m);
        }
    }
    let mut critical = Vec::new();
    for (b, t) in tracked.iter().enumerate() {
        for k in 0..t.len().saturating_sub(1) {
            let w0 = crate::rpm_to_rad_s(speeds_rpm[k]);
            let w1 = crate::rpm_to_rad_s(speeds_rpm[k + 1]);
            let g0 = t[k].eigenvalue.im - order * w0;
            let g1 = t[k + 1].eigenvalue.im - order * w1;
            if g0 == 0.0 || g0.signum() != g1.signum() {
                let (w, mode) = refine_crossing(&mut solver, order, (w0, g0), (w1, g1), &t[k])?;
                critical.push(CriticalSpeed {
                    speed_rpm: crate::rad_s_to_rpm(w),
                    frequency_hz: mode.damped_frequency_hz,
                    whirl: mode.whirl,
                    damping_ratio: mode.damping_ratio,
                    branch: b,
                    order,
                });
            }
        }
    }
    critical.sort_by(|a, b| a.speed_rpm.total_cmp(&b.speed_rpm));
    let branches = tracked
        .iter()
        .map(|t| Branch {
            frequency_hz: t.iter().map(|m| m.damped_frequency_hz).collect(),
            damping_ratio: t.iter().map(|m| m.damping_ratio).collect(),
            whirl: t.iter().map(|m| m.whirl).collect(),
        })
        .collect();
    Ok(Campbell {
        speeds_rpm: speeds_rpm.to_vec(),
        branches,
        critical_speeds: critical,
        order,
        factorizations: solver.factorizations,
        dense_fallbacks: solver.dense_fallbacks,
    })
}

/// Follow every branch from speed k−1 to speed k: linear predictor of the
/// eigenvalue from the two previous speeds, the previous shape as start,
/// Newton on the full system. `None` if any branch fails or two branches
/// converge to one mode.
fn continue_branches(
    solver: &mut ModalSolver<'_>,
    tracked: &[Vec<Mode>],
    speeds_rpm: &[f64],
    k: usize,
) -> Option<Vec<Mode>> {
    let w = crate::rpm_to_rad_s(speeds_rpm[k]);
    let mut out: Vec<Mode> = Vec::with_capacity(tracked.len());
    for t in tracked {
        let last = &t[k - 1];
        // polynomial predictor of the eigenvalue through the last (up to)
        // three points of the branch (Lagrange form)
        let sp = |j: usize| speeds_rpm[j];
        let lp = |j: usize| t[j].eigenvalue;
        let x = sp(k);
        let pred = match k {
            1 => lp(0),
            2 => lp(1) + (lp(1) - lp(0)) * ((x - sp(1)) / (sp(1) - sp(0))),
            _ => {
                let (a, b, c) = (k - 3, k - 2, k - 1);
                let wa = (x - sp(b)) * (x - sp(c)) / ((sp(a) - sp(b)) * (sp(a) - sp(c)));
                let wb = (x - sp(a)) * (x - sp(c)) / ((sp(b) - sp(a)) * (sp(b) - sp(c)));
                let wc = (x - sp(a)) * (x - sp(b)) / ((sp(c) - sp(a)) * (sp(c) - sp(b)));
                lp(a) * wa + lp(b) * wb + lp(c) * wc
            }
        };
        let m = solver.refine_mode(w, pred, &last.shape)?;
        // the converged mode must still be this branch
        if mac(&m.shape, &last.shape) < 0.5 {
            return None;
        }
        if out.iter().any(|o| {
            (o.eigenvalue - m.eigenvalue).norm() <= 1e-7 * m.eigenvalue.norm()
                && mac(&o.shape, &m.shape) > 0.99
        }) {
            return None;
        }
        out.push(m);
    }
    Some(out)
}

/// Greedy MAC assignment of `prev` branches to `cur` modes.
fn assign_by_mac(prev: &[&Mode], cur: &[Mode]) -> Vec<usize> {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (b, p) in prev.iter().enumerate() {
        for (c, m) in cur.iter().enumerate() {
            // MAC first; a small frequency-proximity term breaks ties between
            // degenerate pairs (isotropic rotors at rest)
            let df = (p.damped_frequency_hz - m.damped_frequency_hz).abs()
                / p.damped_frequency_hz.abs().max(1e-9);
            pairs.push((mac(&p.shape, &m.shape) - 0.05 * df.min(1.0), b, c));
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut out = vec![usize::MAX; prev.len()];
    let mut used = vec![false; cur.len()];
    for (_, b, c) in pairs {
        if out[b] == usize::MAX && !used[c] {
            out[b] = c;
            used[c] = true;
        }
    }
    // more branches than modes cannot happen (solver returns ≥ branches), but stay total
    for (b, o) in out.iter_mut().enumerate() {
        if *o == usize::MAX {
            *o = b.min(cur.len() - 1);
        }
    }
    out
}

fn refine_crossing(
    solver: &mut ModalSolver<'_>,
    order: f64,
    mut lo: (f64, f64),
    mut hi: (f64, f64),
    reference: &Mode,
) -> Result<(f64, Mode), SolveError> {
    let mut best: Option<(f64, Mode)> = None;
    let mut side = 0i8;
    for _ in 0..40 {
        let w = if hi.1 == lo.1 {
            0.5 * (lo.0 + hi.0)
        } else {
            lo.0 - lo.1 * (hi.0 - lo.0) / (hi.1 - lo.1)
        };
        let start = best.as_ref().map(|b| &b.1).unwrap_or(reference);
        let mode = match solver.refine_mode(w, start.eigenvalue, &start.shape) {
            Some(m) if mac(&m.shape, &start.shape) >= 0.5 => m,
            _ => {
                let res = solver.solve(w)?;
                match res.modes.iter().max_by(|a, b| {
                    mac(&start.shape, &a.shape).total_cmp(&mac(&start.shape, &b.shape))
                }) {
                    Some(m) => m.clone(),
                    None => break,
                }
            }
        };
        let g = mode.eigenvalue.im - order * w;
        let done = g.abs() <= 1e-10 * mode.eigenvalue.im.abs().max(1.0)
            || (hi.0 - lo.0).abs() <= 1e-10 * w.abs();
        best = Some((w, mode));
        if done {
            break;
        }
        if g.signum() == lo.1.signum() {
            lo = (w, g);
            if side == -1 {
                hi.1 *= 0.5;
            }
            side = -1;
        } else {
            hi = (w, g);
            if side == 1 {
                lo.1 *= 0.5;
            }
            side = 1;
        }
    }
    best.ok_or_else(|| SolveError::NoConvergence {
        what: "critical speed".into(),
        detail: "no mode found".into(),
    })
}

/// Forward whirl critical speeds (rpm) of a Campbell result.
pub fn forward_critical_speeds_rpm(c: &Campbell) -> Vec<f64> {
    c.critical_speeds
        .iter()
        .filter(|s| s.whirl == Whirl::Forward)
        .map(|s| s.speed_rpm)
        .collect()
}

/// A speed grid from `a` to `b` rpm with `n` points.
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    match n {
        0 => vec![],
        1 => vec![a],
        _ => (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect(),
    }
}

/// Rough upper speed bound (rad/s) to search for the first `k` critical
/// speeds: 1.5 × the k-th undamped frequency at rest, scaled by the order.
pub fn search_limit(modes_at_rest: &ModalResult, k: usize, order: f64) -> f64 {
    let f = modes_at_rest
        .modes
        .get(k.saturating_sub(1) * 2 + 1)
        .or(modes_at_rest.modes.last())
        .map(|m| m.natural_frequency_hz)
        .unwrap_or(1.0);
    1.6 * 2.0 * PI * f / order.abs().max(1e-9)
}
