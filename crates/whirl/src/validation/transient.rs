//! Transient-engine validation (issue 3): settling to the harmonic
//! unbalance response, energy conservation, convergence orders of every
//! integrator, event location, impulse and sudden unbalance, a closed-form
//! full annular rub, and the run-up shift of the critical-speed peak.

use std::f64::consts::PI;

use super::{body_model, completed, system_from_str, two_disk_rotor, Case, Criterion, Row};
use crate::forces::contact::Contact;
use crate::forces::ForceElement;
use crate::linalg::C64;
use crate::solve::transient::{dopri5, DopriOptions};
use crate::solve::transient::{newmark, NewmarkOptions, Scheme};
use crate::solve::transient::{rk4, Rk4Options};
use crate::solve::transient::{Loads, Probe, TransientResult};
use crate::solve::unbalance::unbalance_response;
use crate::system::excitation::{HalfSine, UnbalanceForce};
use crate::system::speed::SpeedProfile;
use crate::system::System;
use crate::{rad_s_to_rpm, rpm_to_rad_s};

pub(super) fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "settle_to_unbalance_response",
            description: "two-disk rotor at 3000 rpm: Newmark settles to the harmonic unbalance response (issue 3 acceptance)",
            source: "harmonic unbalance response of the foundation (banded complex solve, `whirl unbalance`); DFT over the last 10 revolutions",
            run: settle,
        },
        Case {
            name: "energy_conservation",
            description: "undamped free vibration, 1000 periods of the first mode: average-acceleration Newmark conserves energy",
            source: "exact conservation of ½vᵀMv + ½uᵀKu (no damping, no load)",
            run: energy_conservation,
        },
        Case {
            name: "convergence_orders",
            description: "damped oscillator with a closed form: Newmark/HHT/generalized-α order 2, RK4 order 4, DOPRI5 error within tolerance",
            source: "closed-form free vibration of a damped oscillator x0·e^{−ζωt}(cos ω_d t + ζω/ω_d sin ω_d t)",
            run: convergence_orders,
        },
        Case {
            name: "dopri_contact_onset",
            description: "Jeffcott rotor started at resonance reaches r = c at a closed-form time; DOPRI5 event location",
            source: "closed-form resonant growth y = (eω/2)t sin ωt, z = (e/2) sin ωt − (eω/2)t cos ωt; first t with r = c",
            run: contact_onset,
        },
        Case {
            name: "half_sine_impulse",
            description: "paper 001's pulse (80 N, 250 Hz, 225°) on a free body: momentum = 2Aτ/π along the pulse, position after",
            source: "impulse 2Aτ/π along 225° (paper 001: 80 N, 250 Hz, 45° between −y and −z); x(t) = (I/m)(t − t0 − τ/2)",
            run: impulse,
        },
        Case {
            name: "sudden_unbalance",
            description: "paper 001's unbalance ×1.2 at t0: no effect before, response ×1.2 after",
            source: "paper 001 (unbalance ×1.2); harmonic response × 1.2",
            run: sudden_unbalance,
        },
        Case {
            name: "jeffcott_full_rub",
            description: "synchronous full annular rub in a frictionless elastic ring: closed-form whirl radius",
            source: "closed form R²[(1 − η² + κ(1 − 1/R))² + (2ζη)²] = (εη²)² (synchronous full rub, μ = 0; κ = 5, ε = 1, ζ = 0.05, η = 0.8)",
            run: full_rub,
        },
        Case {
            name: "run_up_peak_shift",
            description: "run-up through the first critical of the two-disk rotor: peak above the stationary critical, below the stationary amplitude, shift vanishing with the acceleration",
            source: "the classical result for passage through a critical speed (F. M. Lewis, Trans. ASME 54, 1932): the peak moves above the stationary critical and drops below the stationary peak, more so at higher acceleration, vanishing as the acceleration goes to 0",
            run: run_up,
        },
    ]
}

/// A Newmark run of `sys` under its own loads, without force elements,
/// that must complete.
fn linear_run(
    sys: &System,
    opts: &NewmarkOptions,
    probes: &[Probe],
    case: &str,
) -> Result<TransientResult, String> {
    let r = newmark(sys, opts, &Loads::from_system(sys), &mut [], probes, None)
        .map_err(|e| e.to_string())?;
    completed(r, case)
}

/// Complex amplitude of the harmonic at w over the last `periods` periods
/// of uniformly sampled data (an integer number of periods: exact DFT projection).
fn harmonic(t: &[f64], x: &[f64], w: f64, samples: usize) -> C64 {
    let start = x.len() - samples;
    let mut c = C64::new(0.0, 0.0);
    for j in start..x.len() {
        c += C64::from_polar(x[j], -w * t[j]);
    }
    c * (2.0 / samples as f64)
}

fn settle() -> Result<Vec<Row>, String> {
    const CASE: &str = "settle_to_unbalance_response";
    let sys = two_disk_rotor()?;
    let rpm = 3000.0;
    let w = rpm_to_rad_s(rpm);
    let dofs: Vec<usize> = [10, 16]
        .iter()
        .flat_map(|&n| [sys.dofs.rotor_dof(0, n, 0), sys.dofs.rotor_dof(0, n, 1)])
        .collect();
    let probes: Vec<Probe> = dofs.iter().map(|&d| Probe::displacement(&sys, d)).collect();
    // 1.6 s: the slowest transient (first mode, ζ = 0.04, ω ≈ 175 rad/s) decays by e^{-11}
    let reference =
        unbalance_response(&sys, &[rpm], &[(0, 10), (0, 16)]).map_err(|e| e.to_string())?;
    let exact: Vec<C64> = reference
        .nodes
        .iter()
        .flat_map(|n| [n.y[0], n.z[0]])
        .collect();
    let mut rows = Vec::new();
    let mut newmark_residual = f64::NAN;
    // the implicit family (the explicit integrators would need dt < 1.5e-8 s
    // on this rotor: its Rayleigh β·K damping makes the top mode decay at
    // 1.8e8 1/s)
    for (name, scheme) in [
        ("Newmark", Scheme::Newmark),
        ("HHT α = −0.05", Scheme::Hht { alpha: -0.05 }),
    ] {
        let mut opts = NewmarkOptions::new(1e-4, 1.6, w);
        opts.run.record_from = 1.4;
        opts.scheme = scheme;
        let r = linear_run(&sys, &opts, &probes, CASE)?;
        if scheme == Scheme::Newmark {
            newmark_residual = r.energy.relative_residual;
        }
        let samples = 10 * (2.0 * PI / w / opts.dt).round() as usize;
        for (k, (p, col)) in r.channels.iter().enumerate() {
            let c = harmonic(&r.t, col, w, samples);
            let e = exact[k];
            // 0.5 %: the bar; the period error at 200 steps per
            // revolution is (ωh)²/12 ≈ 8e-5, far inside it
            rows.push(Row::new(
                CASE,
                format!("{name}: {} amplitude, m", p.name),
                e.norm(),
                c.norm(),
                5e-3,
                Criterion::Relative,
            ));
            rows.push(Row::new(
                CASE,
                format!("{name}: {} phase vs harmonic solution, rad", p.name),
                0.0,
                (c / e).arg(),
                5e-3,
                Criterion::Absolute,
            ));
        }
    }
    rows.push(Row::new(
        CASE,
        "Newmark energy balance residual (exact for Newmark)",
        0.0,
        newmark_residual,
        1e-9,
        Criterion::Absolute,
    ));
    Ok(rows)
}

fn energy_conservation() -> Result<Vec<Row>, String> {
    const CASE: &str = "energy_conservation";
    let src = include_str!("../../../../examples/two_disk_rotor.toml");
    // drop the damping: bearings' c and the Rayleigh table
    let src: String = src
        .lines()
        .filter(|l| {
            !l.starts_with("cyy")
                && !l.starts_with("czz")
                && !l.starts_with("modal")
                && !l.starts_with("[damping]")
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let sys = system_from_str(&src)?;
    let n = sys.n();
    let mut u0 = vec![0.0; n];
    u0[sys.dofs.rotor_dof(0, 10, 0)] = 1e-4;
    u0[sys.dofs.rotor_dof(0, 16, 1)] = -2e-4;
    let v0 = vec![0.0; n];
    // first period ≈ 1/27.9 s; 1000 periods at 40 steps per period
    let t1 = 1.0 / 27.87;
    let mut opts = NewmarkOptions::new(t1 / 40.0, 1000.0 * t1, rpm_to_rad_s(3000.0));
    opts.run.record_every = 1000;
    let r = newmark(
        &sys,
        &opts,
        &Loads::default(),
        &mut [],
        &[],
        Some((&u0, &v0)),
    )
    .map_err(|e| e.to_string())?;
    let r = completed(r, CASE)?;
    let energy = |u: &[f64], v: &[f64]| {
        let mut y = vec![0.0; n];
        sys.k.matvec(u, &mut y);
        let p: f64 = u.iter().zip(&y).map(|(a, b)| a * b).sum();
        sys.m.matvec(v, &mut y);
        let t: f64 = v.iter().zip(&y).map(|(a, b)| a * b).sum();
        0.5 * (p + t)
    };
    let e0 = energy(&u0, &v0);
    let (u, v, _) = &r.final_state;
    Ok(vec![Row::new(
        CASE,
        format!("total energy after {} steps, J", r.steps),
        e0,
        energy(u, v),
        1e-10,
        Criterion::Relative,
    )])
}

/// Damped oscillator (lumped body, x(0) = x0): system, DOF, closed form at t.
fn oscillator() -> Result<(System, usize, impl Fn(f64) -> f64), String> {
    let (m, k, zeta): (f64, f64, f64) = (2.0, 8.0e4, 0.05);
    let c = 2.0 * zeta * (k * m).sqrt();
    let sys = system_from_str(&body_model("b", m, k, c))?;
    let dof = sys.dofs.body_dof(0, 0);
    let wn = (k / m).sqrt();
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let x0 = 1e-3;
    let exact = move |t: f64| {
        x0 * (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin())
    };
    Ok((sys, dof, exact))
}

fn convergence_orders() -> Result<Vec<Row>, String> {
    const CASE: &str = "convergence_orders";
    let (sys, dof, exact) = oscillator()?;
    let t_end = 0.2;
    let x_end = exact(t_end);
    let mut u0 = vec![0.0; sys.n()];
    u0[dof] = exact(0.0);
    let v0 = vec![0.0; sys.n()];
    let init = Some((&u0[..], &v0[..]));
    let probes = [Probe::displacement(&sys, dof)];
    let last = |r: &TransientResult| *r.channels[0].1.last().unwrap_or(&f64::NAN);
    let mut rows = Vec::new();
    // observed order from errors at h, h/2, h/4: log2 of successive ratios;
    // ±0.1 (±0.2 for RK4) covers the pre-asymptotic drift at these steps
    let mut order_rows = |name: &str, errs: &[f64], order: f64, tol: f64| {
        for (i, w) in errs.windows(2).enumerate() {
            rows.push(Row::new(
                CASE,
                format!("{name} observed order, steps ×{}→×{}", 1 << i, 2 << i),
                order,
                (w[0] / w[1]).log2(),
                tol,
                Criterion::Absolute,
            ));
        }
    };
    for (name, scheme) in [
        ("Newmark", Scheme::Newmark),
        ("HHT α = −0.1", Scheme::Hht { alpha: -0.1 }),
        (
            "generalized-α ρ∞ = 0.8",
            Scheme::GeneralizedAlpha { rho_inf: 0.8 },
        ),
    ] {
        let mut errs = Vec::new();
        for steps in [200usize, 400, 800, 1600] {
            let mut opts = NewmarkOptions::new(t_end / steps as f64, t_end, 0.0);
            opts.scheme = scheme;
            let r = newmark(&sys, &opts, &Loads::default(), &mut [], &probes, init)
                .map_err(|e| e.to_string())?;
            errs.push((last(&completed(r, CASE)?) - x_end).abs());
        }
        order_rows(name, &errs, 2.0, 0.1);
    }
    // the rotor's own modes (~10 kHz) bound the explicit step: h·ω_max < 2.8
    let mut errs = Vec::new();
    let mut resid: f64 = 0.0;
    for steps in [2000usize, 4000, 8000] {
        let opts = Rk4Options::new(t_end / steps as f64, t_end, 0.0);
        let r = rk4(&sys, &opts, &Loads::default(), &mut [], &probes, init)
            .map_err(|e| e.to_string())?;
        let r = completed(r, CASE)?;
        resid = resid.max(r.energy.relative_residual);
        errs.push((last(&r) - x_end).abs());
    }
    order_rows("RK4", &errs, 4.0, 0.2);
    rows.push(Row::new(
        CASE,
        "RK4 energy balance residual (integrated with the RK4 weights)",
        0.0,
        resid,
        1e-8,
        Criterion::Absolute,
    ));
    // DOPRI5 with dense output on a 1 ms grid: every sample within 100×rtol
    // of the closed form relative to x0 (the global error of a tolerance-
    // controlled method over ~6 periods is a small multiple of the tolerance)
    let mut opts = DopriOptions::new(t_end, 0.0);
    opts.rtol = 1e-8;
    opts.atol = 1e-14;
    opts.run.output_dt = Some(1e-3);
    let r = dopri5(&sys, &opts, &Loads::default(), &mut [], &probes, init)
        .map_err(|e| e.to_string())?;
    let r = completed(r, CASE)?;
    let max_err =
        r.t.iter()
            .zip(&r.channels[0].1)
            .map(|(t, x)| (x - exact(*t)).abs())
            .fold(0.0, f64::max);
    rows.push(Row::new(
        CASE,
        format!(
            "DOPRI5 dense-output samples ({}), max error / x0",
            r.t.len()
        ),
        0.0,
        max_err / exact(0.0),
        100.0 * opts.rtol,
        Criterion::Absolute,
    ));
    rows.push(Row::new(
        CASE,
        "DOPRI5 dense-output grid: samples on 0, 1 ms, …, 200 ms",
        201.0,
        r.t.len() as f64,
        0.0,
        Criterion::Absolute,
    ));
    rows.push(Row::new(
        CASE,
        "DOPRI5 energy balance residual (5th-order weights)",
        0.0,
        r.energy.relative_residual,
        100.0 * opts.rtol,
        Criterion::Absolute,
    ));
    Ok(rows)
}

fn contact_onset() -> Result<Vec<Row>, String> {
    const CASE: &str = "dopri_contact_onset";
    // undamped lumped Jeffcott rotor (a body on isotropic springs), unbalance
    // m·e driven exactly at ω = √(k/m) from rest. Closed form:
    // y = (eω/2) t sin ωt,  z = (e/2) sin ωt − (eω/2) t cos ωt;
    // contact onset = first t with √(y² + z²) = c (found here by bisection).
    let (m, k, e, c): (f64, f64, f64, f64) = (2.0, 8.0e4, 1e-5, 1e-3);
    let w = (k / m).sqrt();
    let sys = system_from_str(&body_model("jeffcott", m, k, 0.0))?;
    let (dy, dz) = (sys.dofs.body_dof(0, 0), sys.dofs.body_dof(0, 1));
    let r = |t: f64| {
        let y = 0.5 * e * w * t * (w * t).sin();
        let z = 0.5 * e * (w * t).sin() - 0.5 * e * w * t * (w * t).cos();
        (y * y + z * z).sqrt()
    };
    let mut t0 = 0.0;
    let dt = 1e-5;
    while r(t0 + dt) < c {
        t0 += dt;
    }
    let (mut lo, mut hi) = (t0, t0 + dt);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if r(mid) < c {
            lo = mid
        } else {
            hi = mid
        }
    }
    let exact = 0.5 * (lo + hi);
    let loads = Loads {
        unbalances: vec![UnbalanceForce {
            y: dy,
            z: dz,
            me: m * e,
            phase: 0.0,
            speed_ratio: 1.0,
            change: None,
        }],
        ..Default::default()
    };
    let mut el: Vec<Box<dyn ForceElement>> =
        vec![Box::new(Contact::ring("guide", [dy, dz], c, 1e6))];
    let mut opts = DopriOptions::new(exact * 1.02, w);
    opts.rtol = 1e-11;
    opts.atol = 1e-15;
    opts.h0 = 1e-5;
    opts.h_max = 2e-3;
    opts.event_tol = 1e-13;
    let res = dopri5(
        &sys,
        &opts,
        &loads,
        &mut el,
        &[Probe::displacement(&sys, dy)],
        None,
    )
    .map_err(|e| e.to_string())?;
    let res = completed(res, CASE)?;
    let first = res
        .events
        .iter()
        .find(|ev| ev.element == "guide" && ev.direction == 1)
        .ok_or("no contact onset located")?;
    Ok(vec![Row::new(
        CASE,
        "contact onset time, s",
        exact,
        first.t,
        1e-6,
        Criterion::Relative,
    )])
}

fn impulse() -> Result<Vec<Row>, String> {
    const CASE: &str = "half_sine_impulse";
    // a free lumped body (no supports) hit by paper 001's pulse (80 N, 250 Hz
    // half-sine = 2 ms, at 45° between −y and −z): afterwards m·v = impulse
    // 2Aτ/π along the pulse direction, and x(t) = (I/m)(t − t0 − τ/2)
    // (symmetric pulse: its centroid is at mid-duration). The step limit
    // (0.05 s) is 25× the pulse: only the breakpoints keep it from being skipped.
    let m = 0.7;
    let sys = system_from_str(&body_model("free", m, 0.0, 0.0))?;
    let (dy, dz) = (sys.dofs.body_dof(0, 0), sys.dofs.body_dof(0, 1));
    let pulse = HalfSine {
        y: dy,
        z: dz,
        amplitude: 80.0,
        start: 0.1234,
        duration: 1.0 / 500.0,
        angle: 225f64.to_radians(),
    };
    let imp = pulse.impulse();
    let loads = Loads {
        impulses: vec![pulse.clone()],
        ..Default::default()
    };
    let mut opts = DopriOptions::new(0.3, 0.0);
    opts.rtol = 1e-10;
    opts.atol = 1e-14;
    opts.h0 = 1e-3;
    opts.h_max = 0.05;
    let probes = [Probe::displacement(&sys, dy), Probe::displacement(&sys, dz)];
    let res = dopri5(&sys, &opts, &loads, &mut [], &probes, None).map_err(|e| e.to_string())?;
    let res = completed(res, CASE)?;
    let (u, v, _) = &res.final_state;
    let dir = (pulse.angle.cos(), pulse.angle.sin());
    let x = imp / m * (0.3 - pulse.start - 0.5 * pulse.duration);
    let moved_before = res
        .t
        .iter()
        .zip(&res.channels[0].1)
        .filter(|(t, _)| **t <= pulse.start)
        .map(|(_, y)| y.abs())
        .fold(0.0, f64::max);
    Ok(vec![
        Row::new(
            CASE,
            "momentum m·v_y, N·s",
            imp * dir.0,
            m * v[dy],
            1e-6,
            Criterion::Relative,
        ),
        Row::new(
            CASE,
            "momentum m·v_z, N·s",
            imp * dir.1,
            m * v[dz],
            1e-6,
            Criterion::Relative,
        ),
        Row::new(
            CASE,
            "displacement y at 0.3 s, m",
            x * dir.0,
            u[dy],
            1e-6,
            Criterion::Relative,
        ),
        Row::new(
            CASE,
            "displacement z at 0.3 s, m",
            x * dir.1,
            u[dz],
            1e-6,
            Criterion::Relative,
        ),
        Row::new(
            CASE,
            "largest |y| before the pulse, m",
            0.0,
            moved_before,
            0.0,
            Criterion::Absolute,
        ),
    ])
}

fn sudden_unbalance() -> Result<Vec<Row>, String> {
    const CASE: &str = "sudden_unbalance";
    // paper 001: unbalance ×1.2 at a given instant. Two-disk rotor at 3000 rpm,
    // change at t0 = 1.0 s: identical to the unchanged run up to t0, different
    // right after, and settling to 1.2 × the harmonic unbalance response.
    let sys = two_disk_rotor()?;
    let rpm = 3000.0;
    let w = rpm_to_rad_s(rpm);
    let dy = sys.dofs.rotor_dof(0, 10, 0);
    let probes = [Probe::displacement(&sys, dy)];
    let t0 = 1.0;
    let base = Loads::from_system(&sys);
    let mut changed = base.clone();
    for u in changed.unbalances.iter_mut() {
        u.change = Some((t0, 1.2 * u.me, u.phase));
    }
    let opts = NewmarkOptions::new(1e-4, 2.6, w);
    let run = |l: &Loads| {
        newmark(&sys, &opts, l, &mut [], &probes, None)
            .map_err(|e| e.to_string())
            .and_then(|r| completed(r, CASE))
    };
    let (a, b) = (run(&base)?, run(&changed)?);
    let k0 = (t0 / 1e-4).round() as usize;
    let (ya, yb) = (&a.channels[0].1, &b.channels[0].1);
    let before = ya[..k0]
        .iter()
        .zip(&yb[..k0])
        .map(|(p, q)| (p - q).abs())
        .fold(0.0, f64::max);
    let exact = unbalance_response(&sys, &[rpm], &[(0, 10)])
        .map_err(|e| e.to_string())?
        .nodes[0]
        .y[0]
        .norm();
    let samples = 10 * (2.0 * PI / w / 1e-4).round() as usize;
    let after = harmonic(&b.t, yb, w, samples).norm();
    Ok(vec![
        Row::new(
            CASE,
            "largest difference before t0, m",
            0.0,
            before,
            0.0,
            Criterion::Absolute,
        ),
        Row::new(
            CASE,
            "difference one step after t0, m",
            0.0,
            (ya[k0 + 1] - yb[k0 + 1]).abs(),
            0.0,
            Criterion::Above,
        ),
        Row::new(
            CASE,
            "settled 1× amplitude / unchanged harmonic response",
            1.2,
            after / exact,
            5e-3,
            Criterion::Relative,
        ),
    ])
}

fn full_rub() -> Result<Vec<Row>, String> {
    super::contact::frictionless_rub("jeffcott_full_rub")
}

fn run_up() -> Result<Vec<Row>, String> {
    const CASE: &str = "run_up_peak_shift";
    let sys = two_disk_rotor()?;
    let node = 16;
    let (dy, dz) = (
        sys.dofs.rotor_dof(0, node, 0),
        sys.dofs.rotor_dof(0, node, 1),
    );
    // stationary reference: largest orbit radius r_max(Ω) of the harmonic
    // response, r_max² = (|Y|² + |Z|²)/2 + |Y² + Z²|/2, on a 0.25 rpm grid
    let grid: Vec<f64> = (0..=1600).map(|i| 1500.0 + 0.25 * i as f64).collect();
    let resp = unbalance_response(&sys, &grid, &[(0, node)]).map_err(|e| e.to_string())?;
    let (mut s_rpm, mut s_amp) = (0.0, 0.0);
    for (i, &rpm) in grid.iter().enumerate() {
        let (y, z) = (resp.nodes[0].y[i], resp.nodes[0].z[i]);
        let r = (0.5 * (y.norm_sqr() + z.norm_sqr()) + 0.5 * (y * y + z * z).norm()).sqrt();
        if r > s_amp {
            (s_rpm, s_amp) = (rpm, r);
        }
    }
    let mut rows = Vec::new();
    let mut shifts = Vec::new();
    // accelerations (rpm/s) from 1200 to 2400 rpm after 1 s at 1200 rpm
    // (start transient decays by e^{−ζωt} = e^{−5} first)
    for alpha in [2000.0, 1000.0, 500.0] {
        let (w0, w1) = (rpm_to_rad_s(1200.0), rpm_to_rad_s(2400.0));
        let t0 = 1.0;
        let t1 = t0 + 1200.0 / alpha;
        let speed = SpeedProfile::Ramp { t0, t1, w0, w1 };
        let mut opts = NewmarkOptions::new(2e-4, t1, speed.clone());
        opts.run.record_from = t0;
        let probes = [Probe::displacement(&sys, dy), Probe::displacement(&sys, dz)];
        let r = linear_run(&sys, &opts, &probes, CASE)?;
        let (mut t_pk, mut a_pk) = (0.0, 0.0);
        for (i, &t) in r.t.iter().enumerate() {
            let rr = r.channels[0].1[i].hypot(r.channels[1].1[i]);
            if rr > a_pk {
                (t_pk, a_pk) = (t, rr);
            }
        }
        let pk_rpm = rad_s_to_rpm(speed.omega(t_pk));
        shifts.push(pk_rpm - s_rpm);
        rows.push(Row::new(
            CASE,
            format!("{alpha} rpm/s: peak speed, rpm (stationary peak {s_rpm:.2})"),
            s_rpm,
            pk_rpm,
            0.0,
            Criterion::Above,
        ));
        rows.push(Row::new(
            CASE,
            format!("{alpha} rpm/s: peak radius / stationary peak radius"),
            1.0,
            a_pk / s_amp,
            0.0,
            Criterion::Below,
        ));
        rows.push(Row::new(
            CASE,
            format!("{alpha} rpm/s: energy balance residual (gyroscopic work at varying Ω)"),
            0.0,
            r.energy.relative_residual,
            1e-9,
            Criterion::Absolute,
        ));
    }
    for i in 1..shifts.len() {
        rows.push(Row::new(
            CASE,
            format!("shift at half the acceleration < shift before (step {i}), rpm"),
            shifts[i - 1],
            shifts[i],
            0.0,
            Criterion::Below,
        ));
    }
    Ok(rows)
}
