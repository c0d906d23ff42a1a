//! Average-acceleration Newmark (β = 1/4, γ = 1/2) for the linear system
//! M a + (C + ΩG) v + K u = f(t) at constant spin speed Ω.
//!
//! The effective matrix K + γ/(βh)·D + 1/(βh²)·M is factored once (banded
//! LU); each step is two sparse matrix–vector products and one banded solve,
//! with all work vectors allocated before the loop.
//!
//! Energy: with β = 1/4, γ = 1/2, Δu = h·v̄ and M ā = f̄ − D v̄ − K ū hold
//! exactly (bars: averages of steps n and n+1), so per step
//! ΔT + ΔV = h v̄ᵀ f̄ − h v̄ᵀ C_s v̄ − h v̄ᵀ K_a ū exactly (C_s symmetric part
//! of C, K_a skew part of K; ΩG does no work). The reported residual is
//! therefore round-off only — a strong check of the implementation.

use super::{EnergyBalance, Loads, Probe, ProbeKind, TransientResult};
use crate::linalg::banded::Pencil;
use crate::linalg::{BandedLu, Sparse};
use crate::system::System;
use crate::SolveError;

/// Options of a Newmark run.
#[derive(Debug, Clone, PartialEq)]
pub struct NewmarkOptions {
    /// Time step, s.
    pub dt: f64,
    /// End time, s.
    pub t_end: f64,
    /// Constant spin speed, rad/s.
    pub speed: f64,
    /// Record every k-th step.
    pub record_every: usize,
    /// Record only from this time on, s.
    pub record_from: f64,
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

/// Integrate from the initial state (u0, v0) (zeros when `None`).
pub fn newmark(
    sys: &System,
    opts: &NewmarkOptions,
    loads: &Loads,
    probes: &[Probe],
    initial: Option<(&[f64], &[f64])>,
) -> Result<TransientResult, SolveError> {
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
    if sys.has_speed_dependence() {
        return Err(SolveError::Argument {
            name: "bearing table".into(),
            reason: "speed-tabulated connections are not yet supported in transient runs".into(),
        });
    }
    let w = opts.speed;
    let (beta, gamma) = (0.25, 0.5);
    let a0 = 1.0 / (beta * h * h);
    let a1 = gamma / (beta * h);
    let a2 = 1.0 / (beta * h);
    let a3 = 1.0 / (2.0 * beta) - 1.0;
    let a4 = gamma / beta - 1.0;
    let a5 = h * (gamma / (2.0 * beta) - 1.0);
    let d = Sparse::combine(1.0, &sys.c, w, &sys.g);
    // symmetric damping and skew stiffness for the energy balance
    let c_sym = Sparse::combine(0.5, &sys.c, 0.5, &transpose(&sys.c));
    let k_skew = Sparse::combine(0.5, &sys.k, -0.5, &transpose(&sys.k));
    let k_sym = Sparse::combine(0.5, &sys.k, 0.5, &transpose(&sys.k));

    let pencil = Pencil::new(&[&sys.m, &d, &sys.k], &[]);
    let mut keff = BandedLu::<f64>::new(&pencil.layout);
    pencil.fill(&mut keff, &[a0, a1, 1.0]);
    keff.factor()
        .map_err(|p| singular("Newmark effective matrix", sys, &pencil.layout, p.row))?;
    let mut mlu = BandedLu::<f64>::new(&pencil.layout);
    pencil.fill(&mut mlu, &[1.0, 0.0, 0.0]);
    mlu.factor()
        .map_err(|p| singular("mass matrix", sys, &pencil.layout, p.row))?;

    let (mut u, mut v) = match initial {
        Some((u0, v0)) => (u0.to_vec(), v0.to_vec()),
        None => (vec![0.0; n], vec![0.0; n]),
    };
    let mut f = vec![0.0; n];
    let mut f_new = vec![0.0; n];
    let mut acc = vec![0.0; n];
    let mut tmp = vec![0.0; n];
    let mut tmp2 = vec![0.0; n];
    let mut rhs = vec![0.0; n];
    let mut sol = vec![0.0; n];
    let mut u_new = vec![0.0; n];
    let mut v_new = vec![0.0; n];
    let mut a_new = vec![0.0; n];

    // initial acceleration: M a = f − D v − K u
    loads.eval(0.0, 0.0, w, 0.0, &mut f);
    tmp.copy_from_slice(&f);
    d.matvec_add(-1.0, &v, &mut tmp);
    sys.k.matvec_add(-1.0, &u, &mut tmp);
    pencil.layout.to_solver(&tmp, &mut sol);
    mlu.solve_in_place(&mut sol);
    pencil.layout.from_solver(&sol, &mut acc);

    let energy = |u: &[f64], v: &[f64], tmp: &mut [f64]| -> (f64, f64) {
        sys.m.matvec(v, tmp);
        let t: f64 = 0.5 * v.iter().zip(tmp.iter()).map(|(a, b)| a * b).sum::<f64>();
        k_sym.matvec(u, tmp);
        let p: f64 = 0.5 * u.iter().zip(tmp.iter()).map(|(a, b)| a * b).sum::<f64>();
        (t, p)
    };
    let (t0_kin, t0_pot) = energy(&u, &v, &mut tmp);
    let (mut w_in, mut w_diss, mut w_circ) = (0.0, 0.0, 0.0);

    let steps = (opts.t_end / h).round() as usize;
    let mut times = Vec::with_capacity(steps / opts.record_every + 2);
    let mut cols: Vec<Vec<f64>> = probes
        .iter()
        .map(|_| Vec::with_capacity(steps / opts.record_every + 2))
        .collect();
    let record = |t: f64,
                  u: &[f64],
                  v: &[f64],
                  a: &[f64],
                  times: &mut Vec<f64>,
                  cols: &mut Vec<Vec<f64>>| {
        if t + 1e-12 * h < opts.record_from {
            return;
        }
        times.push(t);
        for (p, c) in probes.iter().zip(cols.iter_mut()) {
            c.push(match p.kind {
                ProbeKind::Displacement => u[p.dof],
                ProbeKind::Velocity => v[p.dof],
                ProbeKind::Acceleration => a[p.dof],
            });
        }
    };
    record(0.0, &u, &v, &acc, &mut times, &mut cols);

    for k in 1..=steps {
        let t = k as f64 * h;
        loads.eval(t, w * t, w, 0.0, &mut f_new);
        // rhs = f + M(a0 u + a2 v + a3 a) + D(a1 u + a4 v + a5 a)
        for i in 0..n {
            tmp[i] = a0 * u[i] + a2 * v[i] + a3 * acc[i];
            tmp2[i] = a1 * u[i] + a4 * v[i] + a5 * acc[i];
        }
        rhs.copy_from_slice(&f_new);
        sys.m.matvec_add(1.0, &tmp, &mut rhs);
        d.matvec_add(1.0, &tmp2, &mut rhs);
        pencil.layout.to_solver(&rhs, &mut sol);
        keff.solve_in_place(&mut sol);
        pencil.layout.from_solver(&sol, &mut u_new);
        for i in 0..n {
            a_new[i] = a0 * (u_new[i] - u[i]) - a2 * v[i] - a3 * acc[i];
            v_new[i] = v[i] + h * ((1.0 - gamma) * acc[i] + gamma * a_new[i]);
        }
        if !u_new.iter().all(|x| x.is_finite()) {
            return Err(SolveError::NoConvergence {
                what: "Newmark".into(),
                detail: format!("non-finite displacement at t = {t:.6e} s"),
            });
        }
        // exact discrete energy increments (see module docs)
        for i in 0..n {
            tmp[i] = 0.5 * (v[i] + v_new[i]);
            tmp2[i] = 0.5 * (u[i] + u_new[i]);
        }
        let mut fw = 0.0;
        for i in 0..n {
            fw += tmp[i] * 0.5 * (f[i] + f_new[i]);
        }
        w_in += h * fw;
        rhs.iter_mut().for_each(|x| *x = 0.0);
        c_sym.matvec_add(1.0, &tmp, &mut rhs);
        w_diss += h * tmp.iter().zip(rhs.iter()).map(|(a, b)| a * b).sum::<f64>();
        rhs.iter_mut().for_each(|x| *x = 0.0);
        k_skew.matvec_add(1.0, &tmp2, &mut rhs);
        w_circ += h * tmp.iter().zip(rhs.iter()).map(|(a, b)| a * b).sum::<f64>();

        std::mem::swap(&mut u, &mut u_new);
        std::mem::swap(&mut v, &mut v_new);
        std::mem::swap(&mut acc, &mut a_new);
        std::mem::swap(&mut f, &mut f_new);
        if k % opts.record_every == 0 {
            record(t, &u, &v, &acc, &mut times, &mut cols);
        }
    }
    let (t1_kin, t1_pot) = energy(&u, &v, &mut tmp);
    let (dk, dp) = (t1_kin - t0_kin, t1_pot - t0_pot);
    let scale = [
        w_in,
        dk,
        dp,
        w_diss,
        w_circ,
        t1_kin + t1_pot,
        t0_kin + t0_pot,
    ]
    .iter()
    .fold(0.0f64, |m, x| m.max(x.abs()));
    let resid = (w_in - (dk + dp + w_diss + w_circ)).abs();
    Ok(TransientResult {
        t: times,
        channels: probes.iter().cloned().zip(cols).collect(),
        steps,
        factorizations: 2,
        energy: EnergyBalance {
            input_work: w_in,
            delta_kinetic: dk,
            delta_potential: dp,
            dissipated: w_diss,
            circulatory: w_circ,
            relative_residual: if scale > 0.0 { resid / scale } else { 0.0 },
        },
        final_state: (u, v, acc),
    })
}

fn transpose(a: &Sparse) -> Sparse {
    let mut t = crate::linalg::Triplets::new(a.n);
    for &(i, j, v) in &a.entries {
        t.add(j, i, v);
    }
    t.build()
}
