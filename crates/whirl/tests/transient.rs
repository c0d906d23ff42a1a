//! Linear Newmark (issue 3, first part): settles to the harmonic unbalance
//! response, conserves energy exactly when undamped, closes the energy
//! balance when damped and forced, and converges at second order on a
//! damped oscillator with a closed-form solution.

use crate::common::{example, system_from_str};
use std::f64::consts::PI;
use whirl::linalg::C64;
use whirl::model::Model;
use whirl::solve::transient::newmark::{newmark, NewmarkOptions};
use whirl::solve::transient::{Loads, Probe};
use whirl::solve::unbalance::unbalance_response;

/// A lumped body (mass m, springs k and dampers c to ground in y and z)
/// beside an uncoupled short rotor (a model needs one): exactly a damped
/// oscillator per direction.
fn body_model(name: &str, m: f64, k: f64, c: f64) -> String {
    format!(
        "[[material]]\nname='s'\ndensity=7800.0\nyoungs_modulus=2e11\npoisson_ratio=0.3\n[[rotor]]\nmaterial='s'\n[[rotor.section]]\nlength=0.2\nouter_diameter=0.02\n[[bearing]]\nnode=1\nkyy=1e7\nkzz=1e7\n[[bearing]]\nnode=2\nkyy=1e7\nkzz=1e7\n[[body]]\nname='{name}'\nmass={m}\nky={k}\nkz={k}\ncy={c}\ncz={c}\n"
    )
}

#[test]
fn settles_to_the_unbalance_response() {
    let m = Model::from_file(&example("two_disk_rotor.toml")).unwrap();
    let sys = whirl::build_system(&m).unwrap();
    let rpm = 3000.0;
    let w = whirl::rpm_to_rad_s(rpm);
    let dofs: Vec<usize> = [10, 16]
        .iter()
        .flat_map(|&n| [sys.dofs.rotor_dof(0, n, 0), sys.dofs.rotor_dof(0, n, 1)])
        .collect();
    let probes: Vec<Probe> = dofs.iter().map(|&d| Probe::displacement(&sys, d)).collect();
    // 1.6 s: the slowest transient (first mode, ζ = 0.04, ω ≈ 175 rad/s) decays by e^{-11}
    let opts = NewmarkOptions {
        dt: 1e-4,
        t_end: 1.6,
        speed: w,
        record_every: 1,
        record_from: 1.4,
        newton_tol: 1e-10,
        max_newton: 30,
    };
    let r = newmark(
        &sys,
        &opts,
        &Loads::from_system(&sys),
        &mut [],
        &probes,
        None,
    )
    .unwrap();
    let reference = unbalance_response(&sys, &[rpm], &[(0, 10), (0, 16)]).unwrap();
    let exact: Vec<C64> = reference
        .nodes
        .iter()
        .flat_map(|n| [n.y[0], n.z[0]])
        .collect();
    // harmonic content over the last 10 revolutions (an integer number of
    // periods of uniformly spaced samples: the DFT projection is exact)
    let period_samples = (2.0 * PI / w / opts.dt).round() as usize;
    for (k, (_, col)) in r.channels.iter().enumerate() {
        let n = 10 * period_samples;
        let start = col.len() - n;
        let mut c = C64::new(0.0, 0.0);
        for j in 0..n {
            let t = r.t[start + j];
            c += C64::from_polar(col[start + j], -w * t);
        }
        c *= 2.0 / n as f64;
        let e = exact[k];
        let amp_err = (c.norm() - e.norm()).abs() / e.norm();
        let ph_err = (c / e).arg().abs();
        eprintln!(
            "{}: amplitude error {amp_err:.2e}, phase error {ph_err:.2e} rad",
            probes[k].name
        );
        assert!(
            amp_err < 5e-3,
            "{}: amplitude {} vs {} ({amp_err:.2e})",
            probes[k].name,
            c.norm(),
            e.norm()
        );
        assert!(
            ph_err < 5e-3,
            "{}: phase error {ph_err:.2e} rad",
            probes[k].name
        );
    }
    assert!(r.energy.relative_residual < 1e-9, "{:?}", r.energy);
}

#[test]
fn undamped_free_vibration_conserves_energy_over_1000_periods() {
    let src = std::fs::read_to_string(example("two_disk_rotor.toml")).unwrap();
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
    let sys = system_from_str(&src);
    let n = sys.n();
    let mut u0 = vec![0.0; n];
    u0[sys.dofs.rotor_dof(0, 10, 0)] = 1e-4;
    u0[sys.dofs.rotor_dof(0, 16, 1)] = -2e-4;
    let v0 = vec![0.0; n];
    // first period ≈ 1/27.9 s; 1000 periods at 40 steps per period
    let t1 = 1.0 / 27.87;
    let opts = NewmarkOptions {
        dt: t1 / 40.0,
        t_end: 1000.0 * t1,
        speed: whirl::rpm_to_rad_s(3000.0),
        record_every: 1000,
        record_from: 0.0,
        newton_tol: 1e-10,
        max_newton: 30,
    };
    let r = newmark(
        &sys,
        &opts,
        &Loads::default(),
        &mut [],
        &[],
        Some((&u0, &v0)),
    )
    .unwrap();
    let e0 = 0.5 * dot(&u0, &sym_k(&sys, &u0));
    let (u, v, _) = &r.final_state;
    let mut mv = vec![0.0; n];
    sys.m.matvec(v, &mut mv);
    let e1 = 0.5 * dot(v, &mv) + 0.5 * dot(u, &sym_k(&sys, u));
    let rel = (e1 - e0).abs() / e0;
    eprintln!("energy drift over 1000 periods: {rel:.2e}");
    assert!(rel < 1e-10, "energy drift {rel:.2e} over {} steps", r.steps);
}

fn sym_k(sys: &whirl::system::System, u: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; u.len()];
    sys.k.matvec(u, &mut y);
    y
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[test]
fn second_order_convergence_on_a_damped_oscillator() {
    // a lumped body on a spring and damper to ground is exactly a damped
    // oscillator; the rotor is present (a model needs one) but uncoupled
    let (m, k, zeta): (f64, f64, f64) = (2.0, 8.0e4, 0.05);
    let c = 2.0 * zeta * (k * m).sqrt();
    let src = body_model("b", m, k, c);
    let sys = system_from_str(&src);
    let dof = sys.dofs.body_dof(0, 0);
    let wn = (k / m).sqrt();
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let x0 = 1e-3;
    let t_end = 0.2;
    let exact = x0
        * (-zeta * wn * t_end).exp()
        * ((wd * t_end).cos() + zeta * wn / wd * (wd * t_end).sin());
    let mut errs = Vec::new();
    for steps in [200usize, 400, 800, 1600] {
        let mut u0 = vec![0.0; sys.n()];
        u0[dof] = x0;
        let v0 = vec![0.0; sys.n()];
        let opts = NewmarkOptions {
            dt: t_end / steps as f64,
            t_end,
            speed: 0.0,
            record_every: 1,
            record_from: 0.0,
            newton_tol: 1e-10,
            max_newton: 30,
        };
        let r = newmark(
            &sys,
            &opts,
            &Loads::default(),
            &mut [],
            &[Probe::displacement(&sys, dof)],
            Some((&u0, &v0)),
        )
        .unwrap();
        let last = *r.channels[0].1.last().unwrap();
        errs.push((last - exact).abs());
    }
    eprintln!("Newmark errors at 200/400/800/1600 steps: {errs:?}");
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (order - 2.0).abs() < 0.1,
            "observed order {order:.3} from errors {errs:?}"
        );
    }
}

/// Closed-form synchronous full annular rub of a Jeffcott rotor in a
/// frictionless elastic ring (issue 4's formula with μ = 0):
/// R²[(1 − η² + κ(1 − 1/R))² + (2ζη)²] = (εη²)², κ = k_s/k, ε = e/c, R = r/c.
fn full_rub_radius(eta: f64, zeta: f64, kappa: f64, eps: f64) -> f64 {
    let f = |r: f64| {
        r * r * ((1.0 - eta * eta + kappa * (1.0 - 1.0 / r)).powi(2) + (2.0 * zeta * eta).powi(2))
            - (eps * eta * eta).powi(2)
    };
    let (mut lo, mut hi) = (1.0, 10.0);
    assert!(f(lo) < 0.0 && f(hi) > 0.0);
    for _ in 0..200 {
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
fn jeffcott_full_annular_rub_matches_closed_form() {
    use whirl::forces::ring::PenaltyRing;
    use whirl::forces::ForceElement;
    // disk 5 kg at mid-span of a light EB shaft, k = 48EI/L³; viscous damper ζ
    let (l, d, e_mod, m): (f64, f64, f64, f64) = (0.6, 0.012, 2.1e11, 5.0);
    let k = 48.0 * e_mod * (PI * d.powi(4) / 64.0) / l.powi(3);
    let wn = (k / m).sqrt();
    let (zeta, eta, kappa, eps) = (0.05, 0.8, 5.0, 1.0);
    let c = 2.0 * zeta * (k * m).sqrt();
    let clearance = 1e-4;
    let me = eps * clearance * m;
    let src = format!(
        "[[material]]\nname='light'\ndensity=1.0\nyoungs_modulus={e_mod}\npoisson_ratio=0.3\n[[rotor]]\nmaterial='light'\nshear_deformation=false\n[[rotor.section]]\nlength={l}\nouter_diameter={d}\nn_elements=8\n[[disk]]\nnode=5\nmass={m}\ndiametral_inertia=0.02\npolar_inertia=0.04\n[[bearing]]\nnode=1\nkyy=1e13\nkzz=1e13\n[[bearing]]\nnode=9\nkyy=1e13\nkzz=1e13\n[[link]]\nnode=5\ncyy={c}\nczz={c}\n[[unbalance]]\nnode=5\nmagnitude={me}\n"
    );
    let sys = system_from_str(&src);
    let (dy, dz) = (sys.dofs.rotor_dof(0, 5, 0), sys.dofs.rotor_dof(0, 5, 1));
    let mut elements: Vec<Box<dyn ForceElement>> = vec![Box::new(PenaltyRing::fixed(
        "ring",
        [dy, dz],
        clearance,
        kappa * k,
    ))];
    let w = eta * wn;
    // transients decay like e^{−ζ ω t}; 40/(ζ ωn) s leaves < 1e-8 of them
    let t_end = 40.0 / (zeta * wn);
    let period = 2.0 * PI / w;
    let mut opts = NewmarkOptions::new(period / 400.0, t_end, w);
    opts.record_from = t_end - 5.0 * period;
    let probes = [Probe::displacement(&sys, dy), Probe::displacement(&sys, dz)];
    let r = newmark(
        &sys,
        &opts,
        &Loads::from_system(&sys),
        &mut elements,
        &probes,
        None,
    )
    .unwrap();
    let radii: Vec<f64> = r.channels[0]
        .1
        .iter()
        .zip(&r.channels[1].1)
        .map(|(y, z)| (y * y + z * z).sqrt() / clearance)
        .collect();
    let rmin = radii.iter().cloned().fold(f64::INFINITY, f64::min);
    let rmax = radii.iter().cloned().fold(0.0, f64::max);
    let exact = full_rub_radius(eta, zeta, kappa, eps);
    eprintln!(
        "full rub: R = {rmin:.7}..{rmax:.7}, closed form {exact:.7}; Newton max {} mean {:.2}; energy residual {:.1e}",
        r.newton_iterations_max, r.newton_iterations_mean, r.energy.relative_residual
    );
    assert!(rmin > 1.0, "must be in continuous contact");
    assert!((rmax - exact).abs() / exact < 1e-4 && (rmin - exact).abs() / exact < 1e-4);
    assert!(r.energy.relative_residual < 1e-8);
}

#[test]
fn rk4_fourth_order_convergence_and_energy_balance() {
    use whirl::solve::transient::rk4::{rk4, Rk4Options};
    // the same damped oscillator (lumped body) as the Newmark order test
    let (m, k, zeta): (f64, f64, f64) = (2.0, 8.0e4, 0.05);
    let c = 2.0 * zeta * (k * m).sqrt();
    let src = body_model("b", m, k, c);
    let sys = system_from_str(&src);
    let dof = sys.dofs.body_dof(0, 0);
    let wn = (k / m).sqrt();
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let x0 = 1e-3;
    let t_end = 0.2;
    let exact = x0
        * (-zeta * wn * t_end).exp()
        * ((wd * t_end).cos() + zeta * wn / wd * (wd * t_end).sin());
    // the rotor's own modes (~10 kHz) bound the explicit step: h·ω_max < 2.8
    let mut errs = Vec::new();
    for steps in [2000usize, 4000, 8000] {
        let mut u0 = vec![0.0; sys.n()];
        u0[dof] = x0;
        let v0 = vec![0.0; sys.n()];
        let opts = Rk4Options {
            dt: t_end / steps as f64,
            t_end,
            speed: 0.0,
            record_every: 1,
            record_from: 0.0,
        };
        let r = rk4(
            &sys,
            &opts,
            &Loads::default(),
            &mut [],
            &[Probe::displacement(&sys, dof)],
            Some((&u0, &v0)),
        )
        .unwrap();
        errs.push((*r.channels[0].1.last().unwrap() - exact).abs());
        assert!(r.energy.relative_residual < 1e-8, "{:?}", r.energy);
    }
    eprintln!("RK4 errors at 2000/4000/8000 steps: {errs:?}");
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (order - 4.0).abs() < 0.2,
            "observed order {order:.3} from {errs:?}"
        );
    }
}

#[test]
fn dopri_locates_contact_onset_of_a_jeffcott_rotor_started_at_resonance() {
    use whirl::forces::ring::PenaltyRing;
    use whirl::forces::ForceElement;
    use whirl::solve::transient::dopri::{dopri5, DopriOptions};
    use whirl::system::excitation::UnbalanceForce;
    // undamped lumped Jeffcott rotor (a body on isotropic springs), unbalance
    // m·e driven exactly at ω = √(k/m) from rest. Closed form:
    // y = (eω/2) t sin ωt,  z = (e/2) sin ωt − (eω/2) t cos ωt;
    // contact onset = first t with √(y² + z²) = c (found here by bisection).
    let (m, k, e, c): (f64, f64, f64, f64) = (2.0, 8.0e4, 1e-5, 1e-3);
    let w = (k / m).sqrt();
    let src = body_model("jeffcott", m, k, 0.0);
    let sys = system_from_str(&src);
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
        vec![Box::new(PenaltyRing::fixed("guide", [dy, dz], c, 1e6))];
    let opts = DopriOptions {
        rtol: 1e-11,
        atol: 1e-15,
        t_end: exact * 1.02,
        speed: w,
        h0: 1e-5,
        h_max: 2e-3,
        max_steps: 1_000_000,
        event_tol: 1e-13,
    };
    let res = dopri5(
        &sys,
        &opts,
        &loads,
        &mut el,
        &[Probe::displacement(&sys, dy)],
        None,
    )
    .unwrap();
    let first = res.events.first().expect("contact onset located");
    let rel = (first.t - exact).abs() / exact;
    eprintln!(
        "contact onset: located {:.12} s, closed form {exact:.12} s ({rel:.1e}); {} steps, {} rejected, {} events",
        first.t,
        res.run.steps,
        res.rejected,
        res.events.len()
    );
    assert_eq!(first.direction, 1);
    assert_eq!(first.element, "guide");
    assert!(rel < 1e-6, "event time {} vs {exact}", first.t);
}

#[test]
fn half_sine_impulse_acts_at_the_right_time_direction_and_magnitude() {
    use whirl::solve::transient::dopri::{dopri5, DopriOptions};
    use whirl::system::excitation::HalfSine;
    // a free lumped body (no supports) hit by paper 001's pulse (80 N, 250 Hz
    // half-sine = 2 ms, at 45° between −y and −z): afterwards m·v = impulse
    // 2Aτ/π along the pulse direction, and x(t) = (I/m)(t − t0 − τ/2)
    // (symmetric pulse: its centroid is at mid-duration). The step limit
    // (0.05 s) is 25× the pulse: only the breakpoints keep it from being skipped.
    let m = 0.7;
    let src = body_model("free", m, 0.0, 0.0);
    let sys = system_from_str(&src);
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
    let opts = DopriOptions {
        rtol: 1e-10,
        atol: 1e-14,
        t_end: 0.3,
        speed: 0.0,
        h0: 1e-3,
        h_max: 0.05,
        max_steps: 100_000,
        event_tol: 1e-12,
    };
    let res = dopri5(
        &sys,
        &opts,
        &loads,
        &mut [],
        &[Probe::displacement(&sys, dy), Probe::displacement(&sys, dz)],
        None,
    )
    .unwrap();
    let (u, v, _) = &res.run.final_state;
    let dir = (225f64.to_radians().cos(), 225f64.to_radians().sin());
    let vmag = imp / m;
    assert!(
        (v[dy] - vmag * dir.0).abs() <= 1e-6 * vmag && (v[dz] - vmag * dir.1).abs() <= 1e-6 * vmag,
        "v = ({}, {}), expected {vmag} along 225°",
        v[dy],
        v[dz]
    );
    let x = vmag * (0.3 - pulse.start - 0.5 * pulse.duration);
    assert!(
        (u[dy] - x * dir.0).abs() <= 1e-6 * x.abs() && (u[dz] - x * dir.1).abs() <= 1e-6 * x.abs(),
        "x = ({}, {}), expected {x}",
        u[dy],
        u[dz]
    );
    // nothing moves before the pulse
    let before = res
        .run
        .t
        .iter()
        .zip(&res.run.channels[0].1)
        .filter(|(t, _)| **t <= pulse.start)
        .all(|(_, y)| *y == 0.0);
    assert!(before);
    eprintln!(
        "impulse: {} steps; momentum error {:.1e}",
        res.run.steps,
        ((v[dy].hypot(v[dz]) * m) - imp).abs() / imp
    );
}

#[test]
fn sudden_unbalance_acts_at_its_time_and_scales_the_response() {
    // paper 001: unbalance ×1.2 at a given instant. Two-disk rotor at 3000 rpm,
    // change at t0 = 1.0 s: identical to the unchanged run up to t0, different
    // right after, and settling to 1.2 × the harmonic unbalance response.
    let m = Model::from_file(&example("two_disk_rotor.toml")).unwrap();
    let sys = whirl::build_system(&m).unwrap();
    let rpm = 3000.0;
    let w = whirl::rpm_to_rad_s(rpm);
    let dy = sys.dofs.rotor_dof(0, 10, 0);
    let probes = [Probe::displacement(&sys, dy)];
    let t0 = 1.0;
    let base = Loads::from_system(&sys);
    let mut changed = base.clone();
    for u in changed.unbalances.iter_mut() {
        u.change = Some((t0, 1.2 * u.me, u.phase));
    }
    let opts = NewmarkOptions::new(1e-4, 2.6, w);
    let a = newmark(&sys, &opts, &base, &mut [], &probes, None).unwrap();
    let b = newmark(&sys, &opts, &changed, &mut [], &probes, None).unwrap();
    let k0 = (t0 / 1e-4).round() as usize;
    assert_eq!(
        &a.channels[0].1[..k0],
        &b.channels[0].1[..k0],
        "must not act before t0"
    );
    assert!(
        a.channels[0].1[k0 + 1] != b.channels[0].1[k0 + 1],
        "must act right after t0"
    );
    let exact = unbalance_response(&sys, &[rpm], &[(0, 10)]).unwrap().nodes[0].y[0].norm();
    let period = (2.0 * PI / w / 1e-4).round() as usize;
    let amp = |col: &[f64], t: &[f64], end: usize| {
        let n = 10 * period;
        let mut c = C64::new(0.0, 0.0);
        for j in end - n..end {
            c += C64::from_polar(col[j], -w * t[j]);
        }
        (c * (2.0 / n as f64)).norm()
    };
    let last = b.t.len();
    let after = amp(&b.channels[0].1, &b.t, last);
    assert!(
        (after / exact - 1.2).abs() < 5e-3 * 1.2,
        "after: {after} vs 1.2 × {exact}"
    );
}
