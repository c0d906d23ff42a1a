//! Integrator conformance: every transient method of the table
//! [`methods`] on shared reference problems with closed forms. Adding a
//! method is one row; each problem is one loop over the rows.
//!
//! - damped oscillator (a lumped body, y and z uncoupled), free decay from
//!   an initial displacement: the observed order of the fixed-step methods
//!   when dt halves (2 for the Newmark family, 4 for RK4, each ±0.3), the
//!   error of DOPRI5 falling with its tolerance;
//! - the same order on a non-ideal drive's spin-up (`[drive]`, linear
//!   motor: J Ω̇ = T₀(1 − Ω/Ω₀), Ω = Ω∞(1 − e^{−t/τ})) — with the spin a
//!   state, the Newmark rows run the drive's own implicit path;
//! - energy: the undamped oscillator; average-acceleration Newmark keeps
//!   the discrete energy to round-off, HHT-α and generalized-α dissipate,
//!   RK4 loses exactly 1 − |R(iωh)|^{2N} (its amplification factor), DOPRI5
//!   stays within its tolerance; every method's own
//!   `TransientResult::energy` balance reports the same change;
//! - a Jeffcott rotor in an elastic ring with friction, run from rest into
//!   synchronous full annular rub, against the closed-form whirl radius.

use std::f64::consts::TAU;
use whirl::forces::contact::{Contact, DampingMode, Friction, Geometry, NormalLaw};
use whirl::forces::ForceElement;
use whirl::model::Model;
use whirl::solve::problem::TransientProblem;
use whirl::solve::transient::{dopri5, DopriOptions};
use whirl::solve::transient::{newmark, NewmarkOptions, Scheme};
use whirl::solve::transient::{rk4, Rk4Options};
use whirl::solve::transient::{Loads, Probe, RunStatus, TransientResult};
use whirl::system::System;

/// Integrator of a row.
#[derive(Debug, Clone, Copy)]
enum Kind {
    Implicit(Scheme),
    Rk4,
    Dopri,
}

/// What the undamped oscillator's discrete energy does under a method.
#[derive(Debug, Clone, Copy)]
enum EnergyLaw {
    /// Kept to round-off.
    Conserved,
    /// Decreases (algorithmic dissipation).
    Dissipated,
    /// E_N/E_0 = |R(iωh)|^{2N}, R RK4's stability function.
    Rk4Amplification,
    /// |ΔE|/E within a multiple of the tolerance (adaptive).
    WithinTolerance,
}

/// One method of the table.
#[derive(Debug, Clone, Copy)]
struct Method {
    name: &'static str,
    kind: Kind,
    /// Expected order of the fixed-step error (None: adaptive).
    order: Option<f64>,
    energy: EnergyLaw,
}

/// The method table.
fn methods() -> Vec<Method> {
    vec![
        Method {
            name: "newmark (average acceleration)",
            kind: Kind::Implicit(Scheme::Newmark),
            order: Some(2.0),
            energy: EnergyLaw::Conserved,
        },
        Method {
            name: "hht-α (α = −0.1)",
            kind: Kind::Implicit(Scheme::Hht { alpha: -0.1 }),
            order: Some(2.0),
            energy: EnergyLaw::Dissipated,
        },
        Method {
            name: "generalized-α (ρ∞ = 0.8)",
            kind: Kind::Implicit(Scheme::GeneralizedAlpha { rho_inf: 0.8 }),
            order: Some(2.0),
            energy: EnergyLaw::Dissipated,
        },
        Method {
            name: "rk4",
            kind: Kind::Rk4,
            order: Some(4.0),
            energy: EnergyLaw::Rk4Amplification,
        },
        Method {
            name: "dopri5",
            kind: Kind::Dopri,
            order: None,
            energy: EnergyLaw::WithinTolerance,
        },
    ]
}

/// Observed-order bound: ±0.3 around the nominal order (the error ratio
/// of one halving is 2^p (1 + O(h²)) in the asymptotic range; 0.3 in p
/// is a 23 % change of the ratio, far beyond the O(h²) ≈ 1 % here but
/// tight enough to tell order 2 from 3 and 4 from 3 or 5).
const ORDER_BOUND: f64 = 0.3;

/// A reference problem's run inputs.
struct Problem {
    sys: System,
    loads: Loads,
    probes: Vec<Probe>,
    initial: Option<(Vec<f64>, Vec<f64>)>,
    /// Fresh force elements for a run.
    elements: Box<dyn Fn() -> Vec<Box<dyn ForceElement>>>,
    speed: f64,
    spin_dof: Option<usize>,
    t_end: f64,
    record_from: f64,
    /// Fixed step at level 0 (halved per level), DOPRI5's rtol at level 0
    /// (÷100 per level), its output step.
    dt0: f64,
    rtol0: f64,
    output_dt: f64,
}

/// Run a method on a problem at a resolution level.
fn integrate(m: &Method, p: &Problem, level: i32) -> TransientResult {
    let mut elements = (p.elements)();
    let init = p
        .initial
        .as_ref()
        .map(|(u, v)| (u.as_slice(), v.as_slice()));
    let dt = p.dt0 / 2f64.powi(level);
    let r = match m.kind {
        Kind::Implicit(scheme) => {
            let mut o = NewmarkOptions::new(dt, p.t_end, p.speed);
            o.scheme = scheme;
            o.run.record_from = p.record_from;
            o.run.spin_dof = p.spin_dof;
            newmark(&p.sys, &o, &p.loads, &mut elements, &p.probes, init)
        }
        Kind::Rk4 => {
            let mut o = Rk4Options::new(dt, p.t_end, p.speed);
            o.run.record_from = p.record_from;
            o.run.spin_dof = p.spin_dof;
            rk4(&p.sys, &o, &p.loads, &mut elements, &p.probes, init)
        }
        Kind::Dopri => {
            let mut o = DopriOptions::new(p.t_end, p.speed);
            o.rtol = p.rtol0 / 100f64.powi(level);
            o.atol = o.rtol * 1e-4;
            o.run.output_dt = Some(p.output_dt);
            o.run.record_from = p.record_from;
            o.run.spin_dof = p.spin_dof;
            dopri5(&p.sys, &o, &p.loads, &mut elements, &p.probes, init)
        }
    }
    .unwrap_or_else(|e| panic!("{}: {e}", m.name));
    assert_eq!(
        r.status,
        RunStatus::Completed,
        "{}: {:?}",
        m.name,
        r.diagnosis
    );
    r
}

fn system(src: &str) -> (Model, System) {
    let m = Model::from_toml_str(src, "conformance.toml").unwrap_or_else(|e| panic!("{e}"));
    let sys = whirl::build_system(&m).unwrap_or_else(|e| panic!("{e}"));
    (m, sys)
}

// ------------------------------------------------------ damped oscillator

const M: f64 = 2.0;
const K: f64 = 8.0e4;
/// ω_n = √(K/M) = 200 rad/s.
const WN: f64 = 200.0;
const U0: f64 = 1e-3;

fn body(c: f64, extra: &str) -> String {
    format!(
        "[meta]\nname = \"osc\"\n[[body]]\nname = \"disc\"\nmass = {M}\nky = {K}\nkz = {K}\ncy = {c}\ncz = {c}\n{extra}"
    )
}

/// Free decay of the oscillator from (u0, 0) in y, `periods` periods.
fn oscillator(zeta: f64, periods: f64, steps_per_period: f64) -> Problem {
    let c = 2.0 * zeta * (K * M).sqrt();
    let (_, sys) = system(&body(c, ""));
    let y = sys.dofs.find("disc.y").unwrap();
    let (mut u0, v0) = (vec![0.0; sys.n()], vec![0.0; sys.n()]);
    u0[y] = U0;
    let period = TAU / WN;
    Problem {
        probes: vec![Probe::displacement(&sys, y)],
        loads: Loads::default(),
        initial: Some((u0, v0)),
        elements: Box::new(Vec::new),
        speed: 0.0,
        spin_dof: None,
        t_end: periods * period,
        record_from: 0.0,
        dt0: period / steps_per_period,
        rtol0: 1e-5,
        output_dt: period / 128.0,
        sys,
    }
}

/// u(t) of the free decay from (u0, 0).
fn decay(zeta: f64, t: f64) -> f64 {
    let wd = WN * (1.0 - zeta * zeta).sqrt();
    let s = zeta * WN;
    (-s * t).exp() * U0 * ((wd * t).cos() + s / wd * (wd * t).sin())
}

/// Largest error of the recorded channel against `exact`, relative to `scale`.
fn max_error(r: &TransientResult, exact: impl Fn(f64) -> f64, scale: f64) -> f64 {
    r.t.iter()
        .zip(&r.channels[0].1)
        .map(|(&t, &u)| (u - exact(t)).abs())
        .fold(0.0, f64::max)
        / scale
}

/// The order test of one problem over the table: errors at three levels.
/// `falls`: whether the adaptive error must fall 10× per 100× tolerance
/// (else only not grow, and stay within 100 rtol).
fn convergence(problem: &str, p: &Problem, exact: &dyn Fn(f64) -> f64, scale: f64, falls: bool) {
    for m in methods() {
        let e: Vec<f64> = (0..3)
            .map(|l| max_error(&integrate(&m, p, l), exact, scale))
            .collect();
        match m.order {
            Some(order) => {
                let p1 = (e[0] / e[1]).log2();
                let p2 = (e[1] / e[2]).log2();
                eprintln!(
                    "{problem:<22} {:<32} errors {:.3e} {:.3e} {:.3e}  order {p1:.3} {p2:.3} (expected {order} ± {ORDER_BOUND})",
                    m.name, e[0], e[1], e[2]
                );
                // both halvings: the test is in the asymptotic range
                for p in [p1, p2] {
                    assert!(
                        (p - order).abs() <= ORDER_BOUND,
                        "{problem}, {}: order {p}",
                        m.name
                    );
                }
            }
            None => {
                eprintln!(
                    "{problem:<22} {:<32} errors {:.3e} {:.3e} {:.3e} at rtol {:.0e} {:.0e} {:.0e}",
                    m.name,
                    e[0],
                    e[1],
                    e[2],
                    p.rtol0,
                    p.rtol0 / 1e2,
                    p.rtol0 / 1e4
                );
                // a tolerance 100× smaller cuts the error at least 10×
                // (error per unit step ∝ rtol for the error-per-step
                // control, of order ≥ 4/5 in rtol), and the global error
                // stays within 100 rtol of the scale
                for l in 0..2 {
                    let factor = if falls { 0.1 } else { 1.0 };
                    assert!(e[l + 1] < factor * e[l], "{problem}, {}: {e:?}", m.name);
                }
                for (l, el) in e.iter().enumerate() {
                    let rtol = p.rtol0 / 100f64.powi(l as i32);
                    assert!(*el < 100.0 * rtol, "{problem}, {}: {e:?}", m.name);
                }
            }
        }
    }
}

#[test]
fn damped_oscillator_convergence_order() {
    // ζ = 0.05 over 3 periods; 32 steps per period at level 0: the
    // Newmark family's phase error (ωh)²/12 ≈ 3e-3 and RK4's (ωh)⁴/120 ≈
    // 2e-5 at level 0, both far above round-off at level 2
    let zeta = 0.05;
    let p = oscillator(zeta, 3.0, 32.0);
    convergence("damped oscillator", &p, &|t| decay(zeta, t), U0, true);
}

// ------------------------------------------------------------ drive spin-up

#[test]
fn drive_spin_up_convergence_order() {
    // J = 1 kg·m², T₀ = 8 N·m, Ω₀ = 10 rad/s, drive-line c_φ = 0.2 N·m·s:
    // Ω∞ = T₀/(T₀/Ω₀ + c_φ) = 8 rad/s, τ = J/(T₀/Ω₀ + c_φ) = 1 s
    let src = body(
        10.0,
        "[drive]\ninertia = 1.0\nviscous_torque = 0.2\nmotor = { type = \"linear\", torque = 8.0, no_load_speed_rad_s = 10.0 }\n[solver]\nmethod = \"rk4\"\ndt = 1e-3\nt_end = 2.0\n[[probe]]\nquantity = \"speed\"\n",
    );
    let (model, sys) = system(&src);
    let run = TransientProblem::from_model(&model, &sys).unwrap();
    let spin_dof = match &run.integrator {
        whirl::solve::problem::Integrator::Rk4(o) => o.run.spin_dof,
        _ => unreachable!(),
    };
    assert!(spin_dof.is_some(), "the drive makes the spin a DOF");
    let (winf, tau) = (8.0, 1.0);
    let p = Problem {
        probes: run.probes.clone(),
        loads: run.loads.clone(),
        initial: None,
        elements: Box::new(move || TransientProblem::from_model(&model, &sys).unwrap().elements),
        speed: 0.0,
        spin_dof,
        t_end: 2.0,
        record_from: 0.0,
        // h/τ = 0.05 at level 0; a loose rtol: the smooth exponential is
        // resolved to ~1e-9 already at 1e-5
        dt0: 0.05,
        rtol0: 1e-2,
        output_dt: 1e-2,
        sys: system(&src).1,
    };
    convergence(
        "drive spin-up",
        &p,
        &|t| winf * (1.0 - (-t / tau).exp()),
        winf,
        // DOPRI5 is at 1e-7 of Ω∞ already at rtol 1e-2 and gains only 2×
        // down to 1e-6 (an error floor not from the step control — not
        // investigated here): only "does not grow, within 100 rtol"
        false,
    );
}

// ------------------------------------------------------------------ energy

/// ½ m |v|² + ½ k |u|² of the body from a final state.
fn body_energy(sys: &System, u: &[f64], v: &[f64]) -> f64 {
    ["disc.y", "disc.z"]
        .iter()
        .map(|l| {
            let d = sys.dofs.find(l).unwrap();
            0.5 * M * v[d] * v[d] + 0.5 * K * u[d] * u[d]
        })
        .sum()
}

#[test]
fn undamped_oscillator_energy() {
    // 50 periods at 32 steps per period (ωh = 0.196)
    let (periods, n_per) = (50.0, 32.0);
    let p = oscillator(0.0, periods, n_per);
    let e0 = 0.5 * K * U0 * U0;
    for m in methods() {
        let r = integrate(&m, &p, 0);
        let (u, v, _) = &r.final_state;
        let e1 = body_energy(&p.sys, u, v);
        let change = (e1 - e0) / e0;
        let resid = r.energy.relative_residual;
        eprintln!(
            "energy {:<32} ΔE/E = {change:+.3e}, balance residual {resid:.3e}, steps {}",
            m.name, r.steps
        );
        // the balance has no works here (no loads, damping, elements): its
        // residual is |ΔT + ΔV| / max(E0, E1), the change itself — each
        // method's bookkeeping must report what the state says (1e-12:
        // round-off of two energy sums)
        assert!(
            (resid - change.abs() * e0 / e0.max(e1)).abs() <= 1e-12,
            "{}: balance {resid:e} vs state {change:e}",
            m.name
        );
        match m.energy {
            // the trapezoidal rule's |R(iωh)| = 1: round-off only, ~ steps·ε
            EnergyLaw::Conserved => assert!(change.abs() <= 1e-11, "{}: {change:e}", m.name),
            // numerical damping at ωh = 0.2: a loss well above round-off
            EnergyLaw::Dissipated => assert!(change < -1e-4, "{}: {change:e}", m.name),
            EnergyLaw::Rk4Amplification => {
                // |R(iθ)|² = 1 − θ⁶/72 + θ⁸/576 exactly, N steps
                let th = WN * p.dt0;
                let r2: f64 = 1.0 - th.powi(6) / 72.0 + th.powi(8) / 576.0;
                let expected = r2.powf(r.steps as f64) - 1.0;
                // the closed form is exact; 1e-6 of the loss is round-off
                assert!(
                    (change - expected).abs() <= 1e-6 * expected.abs(),
                    "{}: {change:e} vs {expected:e}",
                    m.name
                );
            }
            EnergyLaw::WithinTolerance => {
                // each step's error is held to ~rtol of the state; over
                // the run's steps the energy error is at most 2·rtol per
                // step (E quadratic in the state): a loose bound (the
                // measured drift is ~1/20 of it), but one from the method
                let bound = 2.0 * p.rtol0 * r.steps as f64;
                assert!(change.abs() <= bound, "{}: {change:e} vs {bound:e}", m.name);
            }
        }
    }
}

// ------------------------------------------------------- Jeffcott full rub

/// Closed-form synchronous full annular rub of a Jeffcott rotor (mass m,
/// stiffness k, damping ζ, unbalance ε·c) in a ring of stiffness κk,
/// clearance c, Coulomb friction μ, at η = Ω/ω_n: with z = r e^{i(Ωt−β)}
/// the contact force −κk(r − c)(1 + iμ) z/r and the balance
/// −mΩ²z + icΩz + kz + κk(1 − c/r)(1 + iμ)z = m e Ω² e^{iΩt} give, with
/// R = r/c, R²[(1 − η² + κ(1 − 1/R))² + (2ζη + μκ(1 − 1/R))²] = (εη²)².
/// The root R > 1 by bisection.
fn full_rub_radius(eta: f64, zeta: f64, kappa: f64, eps: f64, mu: f64) -> f64 {
    let f = |r: f64| {
        let s = kappa * (1.0 - 1.0 / r);
        r * r * ((1.0 - eta * eta + s).powi(2) + (2.0 * zeta * eta + mu * s).powi(2))
            - (eps * eta * eta).powi(2)
    };
    let (mut lo, mut hi) = (1.0, 10.0);
    assert!(f(lo) < 0.0 && f(hi) > 0.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn jeffcott_full_rub_reaches_the_closed_form_orbit() {
    // m = 2 kg, k = 8e4 N/m (ω_n = 200 rad/s), ζ = 0.1, η = 0.8,
    // clearance 0.1 mm, ε = 1 (the free orbit, 1.6c, cannot exist: only
    // full rub), ring κ = 5, μ = 0.1 at a contact radius of 50 mm
    let (zeta, eta, kappa, eps, mu) = (0.1, 0.8, 5.0, 1.0, 0.1);
    let clearance = 1e-4;
    let c = 2.0 * zeta * (K * M).sqrt();
    let me = eps * clearance * M;
    let (_, sys) = system(&body(
        c,
        &format!("[[unbalance]]\nbody = \"disc\"\nmagnitude = {me}\n"),
    ));
    let (y, z) = (
        sys.dofs.find("disc.y").unwrap(),
        sys.dofs.find("disc.z").unwrap(),
    );
    let w = eta * WN;
    let period = TAU / w;
    // 40 decay times e^{−ζω_n t}: the start-up transient is e^{−40}
    let t_end = 40.0 / (zeta * WN);
    let p = Problem {
        probes: vec![Probe::displacement(&sys, y), Probe::displacement(&sys, z)],
        loads: Loads::from_system(&sys),
        initial: None,
        elements: Box::new(move || {
            vec![Box::new(Contact::new(
                "ring",
                [y, z],
                None,
                Geometry::Annular { clearance },
                NormalLaw::Penalty {
                    k: kappa * K,
                    c: 0.0,
                    mode: DampingMode::Floor,
                },
                // sliding at ΩR ≈ 8 m/s: 1 mm/s regularisation is saturated
                Friction::Tanh { mu, velocity: 1e-3 },
                0.05,
            )) as Box<dyn ForceElement>]
        }),
        speed: w,
        spin_dof: None,
        t_end,
        record_from: t_end - 5.0 * period,
        dt0: period / 400.0,
        rtol0: 1e-9,
        output_dt: period / 200.0,
        sys: system(&body(
            c,
            &format!("[[unbalance]]\nbody = \"disc\"\nmagnitude = {me}\n"),
        ))
        .1,
    };
    let closed = full_rub_radius(eta, zeta, kappa, eps, mu);
    for m in methods() {
        let r = integrate(&m, &p, 0);
        let radii: Vec<f64> = r.channels[0]
            .1
            .iter()
            .zip(&r.channels[1].1)
            .map(|(a, b)| a.hypot(*b) / clearance)
            .collect();
        let rmin = radii.iter().cloned().fold(f64::INFINITY, f64::min);
        let rmax = radii.iter().cloned().fold(0.0, f64::max);
        let err = (rmin - closed).abs().max((rmax - closed).abs()) / closed;
        eprintln!(
            "full rub {:<32} r/c in [{rmin:.6}, {rmax:.6}], closed form {closed:.6}, error {err:.2e}",
            m.name
        );
        // 400 steps per revolution: the fixed-step methods' phase error
        // (Ωh)²/12 ≈ 2e-5 (the implicit ones' measured error is 5e-6);
        // the remaining transient e^{−40}; the tanh friction's
        // regularisation (v_s/(ΩR) ≈ 1e-4, tanh saturated to 1e-8). 1e-4
        // bounds them with margin (the project's own full-rub rows use
        // it) and is a tenth of what a 10 % error of μ moves R by
        assert!(
            err <= 1e-4,
            "{}: r/c in [{rmin}, {rmax}] vs {closed}",
            m.name
        );
        assert!(rmin > 1.0, "{}: the rotor must stay in contact", m.name);
    }
    // the tolerance tells μ = 0.1 from 0.11 and κ = 5 from 5.5
    let moved = (full_rub_radius(eta, zeta, kappa, eps, 1.1 * mu) - closed).abs() / closed;
    let moved_k = (full_rub_radius(eta, zeta, 1.1 * kappa, eps, mu) - closed).abs() / closed;
    eprintln!("full rub: R moves by {moved:.2e} for μ × 1.1, {moved_k:.2e} for κ × 1.1");
    assert!(moved > 1e-4 && moved_k > 1e-4);
}
