//! Paper 001 (Zhang et al., rubbing forms of a two-disk rotor) from the
//! shipped model files in `examples/rub_forms/`: the figures the paper
//! reports that a calibrated geometry can be held to, and its §3 spectrum
//! cascade of fixed-point rubbing reported speed by speed.

use super::{Case, Criterion, Row};
use crate::model::{Direction, Model, ProbeSpec, Quantity, Speed};
use crate::signal::{
    amplitude_spectrum, detect_period, line_amplitude, poincare_samples, spread, Interpolation,
    Periodicity, Window,
};
use crate::solve::problem::TransientProblem;
use crate::solve::transient::TransientResult;
use crate::system::System;

pub(super) fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "paper001_fixed_point_cascade",
            description: "paper 001 §3 fixed-point rubbing (one stop at −z on the stator of Fig. 3(a), δ = 0.95): dominant subsynchronous order and Poincaré period for γ = Ω/ω_n1 = 0.5 … 10",
            source: "paper 001, §3 and Fig. 5(a): 1× only for γ ≤ 2, 1/2 for γ 2.5–4, 1/3 for 4.5–5.5, 1/4 for 6–7.5, 1/5 for 8–9.5, 1/6 at 10 (reported per γ: whirl's rotor is calibrated to the paper's critical speeds, not its geometry)",
            run: fixed_point_cascade,
        },
        Case {
            name: "paper001_case3_full_rub",
            description: "paper 001 case 3 (annular stator, sudden unbalance ×1.2, condition 1): full annular rub with a nearly constant normal force",
            source: "paper 001, Fig. 12 and §4.1.2: the normal force keeps stable at 3.8 N with a ripple of about 0.5 N (the band is the tolerance: whirl's geometry is calibrated to the paper's critical speeds, not the paper's own)",
            run: case3,
        },
        Case {
            name: "paper001_case3_step_convergence",
            description: "paper 001 case 3 at the shipped step (2e-5 s) and at dt/2, dt/4: contact fraction, max and mean normal force converge; the shipped step is within 1 % of dt/4; the augmented-Lagrangian (rigid) contact at dt/2 and dt/4 agrees with the penalty law on contact fraction and mean force",
            source: "second method: the same run at a quarter of the step (Newmark's error is O(dt²), so dt/4 is 16× closer to the limit than dt)",
            run: case3_steps,
        },
        Case {
            name: "paper001_case7_odd_harmonics",
            description: "paper 001 case 7 (four pins, sudden unbalance ×1.2, condition 1): the rub excites odd multiples 3×, 5×, 7× of the running speed, the even ones stay small",
            source: "paper 001, Fig. 16 and §4.2: frequency feature shows odd multiple frequencies, such as 3×, 5× and 7×",
            run: case7,
        },
    ]
}

fn example_model(name: &str) -> Result<Model, String> {
    super::example_model("rub_forms", name)
}

fn run_example(name: &str) -> Result<(crate::system::System, TransientResult), String> {
    let model = example_model(name)?;
    let sys = crate::build_system(&model).map_err(|e| e.to_string())?;
    let mut run = TransientProblem::from_model(&model, &sys).map_err(|e| e.to_string())?;
    let r = run.run(&sys).map_err(|e| e.to_string())?;
    let r = super::completed(r, name)?;
    Ok((sys, r))
}

fn channel<'a>(r: &'a TransientResult, name: &str) -> Result<&'a [f64], String> {
    r.channels
        .iter()
        .find(|(p, _)| p.name == name)
        .map(|(_, c)| c.as_slice())
        .ok_or_else(|| format!("no channel `{name}`"))
}

/// Samples of the last `revs` revolutions at `rpm`.
fn last_revs(r: &TransientResult, revs: f64, rpm: f64) -> usize {
    let t_end = r.t.last().copied().unwrap_or(0.0);
    let t0 = t_end - revs * 60.0 / rpm;
    r.t.iter().position(|&t| t >= t0).unwrap_or(0)
}

fn case3() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper001_case3_full_rub";
    let (_, r) = run_example("case3.toml")?;
    let n = channel(&r, "rub.normal_force")?;
    let start = last_revs(&r, 30.0, 1682.3);
    let tail = &n[start..];
    let touching = tail.iter().filter(|x| **x > 0.0).count() as f64 / tail.len() as f64;
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    let (lo, hi) = tail
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        });
    Ok(vec![
        Row::new(CASE, "contact fraction over the last 30 revolutions", 1.0, touching, 0.0, Criterion::Absolute),
        Row::new(CASE, "mean normal force over the last 30 revolutions, N", 3.8, mean, 0.5, Criterion::Absolute),
        Row::new(CASE, "normal-force ripple (max − min)/2 over the last 30 revolutions, N (reported; paper ≈ 0.5)", 0.5, 0.5 * (hi - lo), 0.0, Criterion::Report),
    ])
}

/// Contact statistics of a run from its normal-force channel (every step
/// recorded): contact fraction, max normal force, mean normal force in contact.
fn contact_stats(r: &TransientResult, name: &str) -> Result<[f64; 3], String> {
    let n = channel(r, name)?;
    let touching: Vec<f64> = n.iter().copied().filter(|x| *x > 0.0).collect();
    let max = touching.iter().fold(0.0f64, |a, b| a.max(*b));
    let mean = touching.iter().sum::<f64>() / touching.len().max(1) as f64;
    Ok([touching.len() as f64 / n.len() as f64, max, mean])
}

fn case3_steps() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper001_case3_step_convergence";
    let base = example_model("case3.toml")?;
    let sys = crate::build_system(&base).map_err(|e| e.to_string())?;
    let dt0 = base
        .solver
        .as_ref()
        .and_then(|s| s.dt)
        .ok_or("case3.toml has no solver.dt")?;
    let at_step = |m: &Model, dt: f64, file: &str| -> Result<[f64; 3], String> {
        let mut m = m.clone();
        if let Some(s) = m.solver.as_mut() {
            s.dt = Some(dt);
            s.record_every = Some(1);
        }
        let mut run = TransientProblem::from_model(&m, &sys).map_err(|e| e.to_string())?;
        let r = run.run(&sys).map_err(|e| e.to_string())?;
        let r = super::completed(r, file)?;
        contact_stats(&r, "rub.normal_force")
    };
    let mut stats = Vec::new();
    for div in [1.0, 2.0, 4.0] {
        stats.push(at_step(&base, dt0 / div, "case3.toml")?);
    }
    let names = [
        "contact fraction",
        "max normal force, N",
        "mean normal force in contact, N",
    ];
    let mut rows = Vec::new();
    for (k, name) in names.iter().enumerate() {
        rows.push(Row::new(
            CASE,
            format!("{name} at dt/2 (reported; dt/4 expected)"),
            stats[2][k],
            stats[1][k],
            0.0,
            Criterion::Report,
        ));
        rows.push(Row::new(
            CASE,
            format!("{name} at the shipped dt = {dt0:e} s (within 1 % of dt/4)"),
            stats[2][k],
            stats[0][k],
            1e-2,
            Criterion::Relative,
        ));
    }
    // the augmented Lagrangian (rigid contact, generalized-α ρ∞ = 0) at
    // dt/2 and dt/4 against the converged penalty run: the contact
    // fraction and the mean force agree; the largest force of a rigid
    // impact is its impulse spread over one step (∝ 1/dt), reported
    let al = example_model("case3_augmented.toml")?;
    for div in [2.0, 4.0] {
        let s = at_step(&al, dt0 / div, "case3_augmented.toml")?;
        for (k, name) in names.iter().enumerate() {
            let (tol, criterion, note) = if k == 1 {
                (
                    0.0,
                    Criterion::Report,
                    "reported: a rigid impact's peak grows as 1/dt",
                )
            } else {
                (
                    1e-2,
                    Criterion::Relative,
                    "within 1 % of the penalty law at dt/4",
                )
            };
            rows.push(Row::new(
                CASE,
                format!(
                    "augmented Lagrangian, dt = {:e} s: {name} ({note})",
                    dt0 / div
                ),
                stats[2][k],
                s[k],
                tol,
                criterion,
            ));
        }
    }
    Ok(rows)
}

fn case7() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper001_case7_odd_harmonics";
    let rpm = 1682.3;
    let (_, r) = run_example("case7.toml")?;
    let z = channel(&r, "rotor.n10.z")?;
    // the last 30 revolutions: bins at multiples of f1/30, so every
    // harmonic of the running speed sits (nearly) on a bin
    let start = last_revs(&r, 30.0, rpm);
    let dt = r.t[1] - r.t[0];
    let s = amplitude_spectrum(&z[start..], dt, Window::Hann);
    let f1 = rpm / 60.0;
    let h = |m: f64| s.amplitude_near(m * f1, 0.5 * f1 / 30.0 + 1e-9);
    let mut rows = Vec::new();
    for (odd, even) in [(3.0, 2.0), (3.0, 4.0), (5.0, 4.0), (5.0, 6.0), (7.0, 6.0)] {
        rows.push(Row::new(
            CASE,
            format!("{odd}× amplitude, m (above the {even}× amplitude)"),
            h(even),
            h(odd),
            0.0,
            Criterion::Above,
        ));
    }
    Ok(rows)
}

// ---- paper 001 §3, Fig. 5(a): fixed-point rubbing cascade -------------
//
// Per γ = Ω/ω_n1 = 0.5, 1.0, …, 10 (ω_n1 = whirl's first forward critical
// speed): the stop clearance is δ = 0.95 × the no-rub z amplitude of node
// 10 at that speed (linear unbalance response of the same system), the run
// starts from rest and lasts 200 revolutions; the first 100 are discarded.
// Over the last 100: (a) the period of the once-per-revolution Poincaré
// samples of z at node 10 and (b) the order n of the largest line f_rot/n,
// n = 2..=8, relative to the 1× line.

/// δ: clearance / no-rub z amplitude of node 10 (paper 001 §3).
const FP_DELTA: f64 = 0.95;
/// Revolutions per speed.
const FP_REVS: f64 = 200.0;
/// Revolutions analysed at the end of each run.
const FP_TAIL: f64 = 100.0;
/// Longest period and highest sub-order looked for.
const FP_N_MAX: usize = 8;
/// Poincaré samples repeat when they agree to 1 % of the peak-to-peak z
/// over the analysed revolutions (here settled periodic motions agree to
/// ≤ 0.5 %; motions still settling after 200 revolutions, which settle by
/// 600, miss by 1.1 % and more).
const FP_PERIOD_TOL: f64 = 1e-2;
/// A subsynchronous line below 1 % of the 1× line counts as absent (here
/// ≤ 1e-4 of 1× for γ ≤ 2, ≥ 0.16 of 1× at every γ above).
const FP_LINE_MIN: f64 = 1e-2;

/// The paper's dominant subsynchronous order at γ (§3, Fig. 5(a); 1 = 1× only).
fn paper_order(gamma: f64) -> usize {
    match gamma {
        g if g <= 2.0 => 1,
        g if g <= 4.0 => 2,
        g if g <= 5.5 => 3,
        g if g <= 7.5 => 4,
        g if g <= 9.5 => 5,
        _ => 6,
    }
}

/// What one speed of the cascade gives.
#[derive(Debug, Clone, Copy)]
struct FixedPoint {
    /// Poincaré period of z at node 10.
    period: Periodicity,
    /// Order n of the largest line f_rot/n, n = 2..=8, or 1 when every such
    /// line is below `FP_LINE_MIN` × the 1× line.
    order: usize,
    /// The largest subsynchronous line / the 1× line.
    line_ratio: f64,
    /// Contact onsets per revolution.
    impacts_per_rev: f64,
    /// Clearance, m.
    clearance: f64,
}

/// One speed `w` (rad/s) of the cascade at step `dt` (s).
fn fixed_point_speed(model: &Model, sys: &System, w: f64, dt: f64) -> Result<FixedPoint, String> {
    let node = model
        .contacts
        .first()
        .ok_or("fixed_point.toml has no [[contact]]")?
        .node
        .ok_or("fixed_point.toml's contact is not at a rotor node")?;
    let z_dof = sys.dofs.rotor_dof(0, node, 1);
    let q = crate::solve::unbalance::UnbalanceSolver::new(sys)
        .solve(w)
        .map_err(|e| e.to_string())?[z_dof];
    let clearance = FP_DELTA * q.norm();
    let period = std::f64::consts::TAU / w;
    let mut m = model.clone();
    m.speed = Some(Speed {
        rpm: Some(crate::rad_s_to_rpm(w)),
        ..Speed::default()
    });
    let stop = m
        .contacts
        .first_mut()
        .and_then(|c| c.stops.first_mut())
        .ok_or("fixed_point.toml has no stop")?;
    stop.clearance = clearance;
    let s = m
        .solver
        .as_mut()
        .ok_or("fixed_point.toml has no [solver]")?;
    s.dt = Some(dt);
    s.t_end = FP_REVS * period;
    s.record_every = Some(1);
    // from two samples before the first analysed revolution
    s.record_from = (FP_REVS - FP_TAIL) * period - 2.0 * dt;
    m.probes = vec![
        ProbeSpec {
            node: Some(node),
            direction: Some(Direction::Z),
            ..ProbeSpec::default()
        },
        ProbeSpec {
            quantity: Quantity::Contact,
            contact: Some(m.contact_name(0)),
            output: Some("in_contact".into()),
            ..ProbeSpec::default()
        },
    ];
    let mut run = TransientProblem::from_model(&m, sys).map_err(|e| e.to_string())?;
    let r = run.run(sys).map_err(|e| e.to_string())?;
    let r = super::completed(r, "fixed_point.toml")?;
    let z = channel(&r, &sys.dofs.label(z_dof))?;
    let touch = channel(&r, &format!("{}.in_contact", m.contact_name(0)))?;

    // (a) Poincaré samples at the revolution times j·T (spin angle 2πj)
    let p = poincare_samples(z, r.t[0], dt, period, 0.0, Interpolation::Cubic);
    let per = detect_period(&p, FP_N_MAX, FP_PERIOD_TOL, spread(z));

    // (b) each line f_rot/n over the last whole multiple of n revolutions
    // (exact for a motion of period n), against the 1× line over the same
    // samples
    let f = 1.0 / period;
    let (mut order, mut line_ratio) = (1, 0.0);
    for n in 2..=FP_N_MAX {
        let revs = (FP_TAIL / n as f64).floor() * n as f64;
        let len = ((revs * period / dt).round() as usize).min(z.len());
        let tail = &z[z.len() - len..];
        let ratio = line_amplitude(tail, dt, f / n as f64) / line_amplitude(tail, dt, f);
        if ratio > line_ratio {
            (order, line_ratio) = (n, ratio);
        }
    }
    if line_ratio < FP_LINE_MIN {
        order = 1;
    }
    let onsets = touch
        .windows(2)
        .filter(|x| x[0] < 0.5 && x[1] >= 0.5)
        .count();
    Ok(FixedPoint {
        period: per,
        order,
        line_ratio,
        impacts_per_rev: onsets as f64 / FP_TAIL,
        clearance,
    })
}

/// Least-squares slope of y over x.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

fn fixed_point_cascade() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper001_fixed_point_cascade";
    let model = example_model("fixed_point.toml")?;
    let sys = crate::build_system(&model).map_err(|e| e.to_string())?;
    // ω_n1: whirl's first forward critical speed (the paper's 1680 rpm)
    let w_n1 = crate::solve::damping::first_two_forward_critical_speeds(&sys)
        .map_err(|e| e.to_string())?[0];
    let dt = model
        .solver
        .as_ref()
        .and_then(|s| s.dt)
        .ok_or("fixed_point.toml has no solver.dt")?;
    let mut rows = vec![Row::new(
        CASE,
        "ω_n1, rpm: whirl's first forward critical speed (γ = Ω/ω_n1; paper: 1680 rpm)",
        1680.0,
        crate::rad_s_to_rpm(w_n1),
        0.0,
        Criterion::Report,
    )];
    let gammas: Vec<f64> = (1..=20).map(|k| 0.5 * k as f64).collect();
    let mut pts = Vec::new();
    for &g in &gammas {
        let fp = fixed_point_speed(&model, &sys, g * w_n1, dt)?;
        let paper = paper_order(g) as f64;
        rows.push(Row::new(
            CASE,
            format!(
                "γ = {g}: dominant subsynchronous order n of f_rot/n, 1 = 1× only (largest line {:.2e} × 1×)",
                fp.line_ratio
            ),
            paper,
            fp.order as f64,
            0.0,
            Criterion::Report,
        ));
        rows.push(Row::new(
            CASE,
            format!(
                "γ = {g}: Poincaré period of z at node 10, 0 = none ≤ 8 ({:.2} contacts per revolution, clearance {:.4e} m)",
                fp.impacts_per_rev, fp.clearance
            ),
            paper,
            fp.period.period().unwrap_or(0) as f64,
            0.0,
            Criterion::Report,
        ));
        pts.push((g, fp));
    }
    // the step check: the two highest speeds again at half the step
    for &g in &gammas[18..] {
        let fp = fixed_point_speed(&model, &sys, g * w_n1, 0.5 * dt)?;
        let at_dt = pts
            .iter()
            .find(|(x, _)| *x == g)
            .map_or(0, |(_, p)| p.order);
        rows.push(Row::new(
            CASE,
            format!(
                "γ = {g} at dt/2 = {:.4e} s: dominant order (expected: the order at dt; largest line {:.2e} × 1×, period {})",
                0.5 * dt,
                fp.line_ratio,
                fp.period.period().unwrap_or(0)
            ),
            at_dt as f64,
            fp.order as f64,
            0.0,
            Criterion::Report,
        ));
    }

    // what is physically robust: no subharmonic up to γ = 2, one at every
    // speed above, an order that grows with γ, and the two readings agreeing
    let low = pts.iter().filter(|(g, _)| *g <= 2.0);
    let high: Vec<&(f64, FixedPoint)> = pts.iter().filter(|(g, _)| *g > 2.0).collect();
    rows.push(Row::new(
        CASE,
        "γ = 0.5 … 2: largest subsynchronous line f_rot/n (n = 2…8) / 1× line (paper: 1× only)",
        FP_LINE_MIN,
        low.map(|(_, p)| p.line_ratio).fold(0.0, f64::max),
        0.0,
        Criterion::Below,
    ));
    rows.push(Row::new(
        CASE,
        "γ = 2.5 … 10: smallest over γ of the largest subsynchronous line / 1× (paper: a subharmonic at every speed)",
        FP_LINE_MIN,
        high.iter().map(|(_, p)| p.line_ratio).fold(f64::INFINITY, f64::min),
        0.0,
        Criterion::Above,
    ));
    let gh: Vec<f64> = high.iter().map(|(g, _)| *g).collect();
    let paper_slope = slope(
        &gh,
        &gh.iter()
            .map(|&g| paper_order(g) as f64)
            .collect::<Vec<_>>(),
    );
    rows.push(Row::new(
        CASE,
        format!("γ = 2.5 … 10: least-squares slope of the dominant order over γ (the order grows with speed; paper's bands: {paper_slope:.3})"),
        0.0,
        slope(&gh, &high.iter().map(|(_, p)| p.order as f64).collect::<Vec<_>>()),
        0.0,
        Criterion::Above,
    ));
    // a period-n motion has lines at multiples of f_rot/n only
    let disagree = pts
        .iter()
        .filter(|(_, p)| p.period.period().is_some_and(|n| n % p.order != 0))
        .count();
    rows.push(Row::new(
        CASE,
        "speeds where a resolved Poincaré period n is not a multiple of the dominant order (two readings of one motion)",
        0.0,
        disagree as f64,
        0.0,
        Criterion::Absolute,
    ));
    Ok(rows)
}
