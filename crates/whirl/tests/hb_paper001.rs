//! Harmonic balance on paper 001's two-disk rotor with its annular stator
//! (case 3's model: 24 Timoshenko elements, 102 DOFs, the stator a 0.7 kg
//! body) against the transient runs of the same model file.

use super::common;
use whirl::forces::ElementState;
use whirl::model::Model;
use whirl::solve::hb::continuation::{ContinuationSettings, Continuer, Stop};
use whirl::solve::hb::fourier::cos_index;
use whirl::solve::hb::{Evaluator, HbProblem, HbSettings, Parameter};
use whirl::solve::problem::{SteadyParts, TransientProblem};

/// Samples per period at which the HB orbit is synthesised for the
/// comparisons (far more than the transient's ripple needs).
const FINE: usize = 4096;

/// The HB orbit's (mean normal force, max r, mean r) at node 10 over one
/// period, from the full response `full` (n(2H + 1), coefficient-major) at
/// spin `spin` (the period 2π/spin; ν = 1): the displacements and
/// velocities synthesised at FINE samples, the contact's own outputs there.
fn hb_measures(
    p: &HbProblem<'_>,
    full: &[f64],
    spin: f64,
    (y, z): (usize, usize),
) -> (f64, f64, f64) {
    let n = p.sys.n();
    let h = p.settings.harmonics;
    let state = |d: usize, tau: f64| -> (f64, f64) {
        let (mut u, mut v) = (full[d], 0.0);
        for k in 1..=h {
            let (sn, cs) = (k as f64 * tau).sin_cos();
            let (a, b) = (full[cos_index(k) * n + d], full[(cos_index(k) + 1) * n + d]);
            u += a * cs + b * sn;
            v += k as f64 * spin * (b * cs - a * sn);
        }
        (u, v)
    };
    let el = p
        .elements
        .iter()
        .find(|e| e.name() == "rub")
        .expect("the contact");
    let names = el.output_names();
    let fi = names
        .iter()
        .position(|s| s.ends_with(".normal_force"))
        .unwrap();
    let mut o = vec![0.0; names.len()];
    let dofs = el.dofs().to_vec();
    let (mut q, mut v) = (vec![0.0; dofs.len()], vec![0.0; dofs.len()]);
    let (mut fsum, mut rmax, mut rsum) = (0.0, 0.0f64, 0.0);
    let period = std::f64::consts::TAU / spin;
    for j in 0..FINE {
        let tau = std::f64::consts::TAU * j as f64 / FINE as f64;
        for (l, &d) in dofs.iter().enumerate() {
            (q[l], v[l]) = state(d, tau);
        }
        let t = period * j as f64 / FINE as f64;
        el.outputs(
            &ElementState {
                t,
                phi: spin * t,
                omega: spin,
                q: &q,
                v: &v,
            },
            &mut o,
        );
        fsum += o[fi];
        let r = state(y, tau).0.hypot(state(z, tau).0);
        rmax = rmax.max(r);
        rsum += r;
    }
    (fsum / FINE as f64, rmax, rsum / FINE as f64)
}

/// Case 3's model in its steady full annular rub
/// (`examples/hb/paper001_case3_steady.toml`: the unbalance after case 3's
/// ×1.2 change held constant, 1.872e-4 kg·m at both disks; penalty
/// contact ε_N = 80 MN/m, tanh friction μ = 0.3) at 1682.3 rpm, by harmonic
/// balance at H = 7 (continued from the no-rub linear response at 1600
/// rpm; Hill's multipliers say stable) against the independent value: the
/// model file's own transient run (Newmark, dt = 2e-5 s, from rest, 200
/// revolutions), which settles on the synchronous forward full rub (in
/// contact at every step). Compared over its last 50 revolutions: the mean
/// normal force (≈ 3.77 N), and the orbit radius √(y² + z²) of node 10
/// (largest and mean, ≈ 2.6905 mm), each to relative 1e-3, the issue's
/// figure. Why 1e-3 is right: what separates the two is the HB's
/// truncation at H = 7 (the orbit is an ellipse on the anisotropic
/// supports and stator, so the force ripples at 2×, 4×…: the top harmonic's
/// share is checked ≤ 1e-6), Newmark's O(dt²) error (ωdt = 3.5e-3 at 1×:
/// ~1e-6 in amplitude) and what is left of the start after 150
/// revolutions (the largest multiplier |μ| ≈ 0.91 per revolution, checked:
/// ≤ 0.91¹⁵⁰ ≈ 1e-6); all far below 1e-3. A wrong force (friction sign,
/// the contact's arm, the stator's coupling) or a lost harmonic would show
/// at 1e-2 or more in the mean force, which is set by the rub's balance,
/// not by the tiny penetration (F/ε_N ≈ 47 nm).
#[test]
fn paper001_full_rub_matches_the_transient_steady_state() {
    let t_start = std::time::Instant::now();
    let path = common::example("hb/paper001_case3_steady.toml");
    let model = Model::from_file(&path).unwrap();
    let sys = whirl::build_system(&model).unwrap();
    let rpm = 1682.3;
    let spin = whirl::rpm_to_rad_s(rpm);
    let (y, z) = (
        sys.dofs.find("rotor.n10.y").unwrap(),
        sys.dofs.find("rotor.n10.z").unwrap(),
    );

    // harmonic balance: the branch from the no-rub response at 1600 rpm
    let parts = SteadyParts::from_model(&model, &sys).unwrap();
    let h = 7;
    let settings = HbSettings {
        harmonics: h,
        ..HbSettings::default()
    };
    let p = HbProblem::new(
        &sys,
        parts.elements,
        parts.loads,
        settings,
        Parameter::Speed,
    )
    .unwrap();
    let b = Continuer::new(
        &p,
        ContinuationSettings::new((whirl::rpm_to_rad_s(1600.0), spin)),
    )
    .unwrap()
    .run()
    .unwrap();
    assert_eq!(b.stop, Stop::RangeEnd, "{:?}", b.diagnosis);
    let pt = b.points.last().unwrap();
    assert!((pt.lambda - spin).abs() <= 1e-12 * spin);
    assert_eq!(pt.stable, Some(true), "{:?}", pt.multipliers);
    let mu = pt.max_multiplier();
    assert!(mu <= 0.92, "|μ| = {mu}");
    let n = sys.n();
    let mut full = vec![0.0; n * (2 * h + 1)];
    Evaluator::new(&p)
        .recover(&pt.z, pt.lambda, &mut full)
        .unwrap();
    // the top harmonic's share of the dynamic response
    let (mut top, mut all) = (0.0, 0.0);
    for d in 0..n {
        for k in 1..=h {
            let e = full[cos_index(k) * n + d].powi(2) + full[(cos_index(k) + 1) * n + d].powi(2);
            all += e;
            if k == h {
                top += e;
            }
        }
    }
    assert!(top / all <= 1e-6, "top harmonic's share {:.2e}", top / all);
    let (f_hb, rmax_hb, rmean_hb) = hb_measures(&p, &full, spin, (y, z));
    let hb_time = t_start.elapsed().as_secs_f64();

    // the transient of the same file
    let t1 = std::time::Instant::now();
    let r = TransientProblem::from_model(&model, &sys)
        .unwrap()
        .run(&sys)
        .unwrap();
    let tr_time = t1.elapsed().as_secs_f64();
    let col = |name: &str| -> &[f64] {
        &r.channels
            .iter()
            .find(|(pr, _)| pr.name == name)
            .unwrap_or_else(|| panic!("no channel {name}"))
            .1
    };
    let (ty, tz, tf) = (
        col("rotor.n10.y"),
        col("rotor.n10.z"),
        col("rub.normal_force"),
    );
    let period = 60.0 / rpm;
    let t_end = *r.t.last().unwrap();
    let from = t_end - 50.0 * period;
    let sel: Vec<usize> = (0..r.t.len()).filter(|&i| r.t[i] > from).collect();
    assert!(sel.len() > 80_000, "{} samples", sel.len());
    let m = sel.len() as f64;
    assert!(
        sel.iter().all(|&i| tf[i] > 0.0),
        "the transient leaves the stator"
    );
    let f_tr = sel.iter().map(|&i| tf[i]).sum::<f64>() / m;
    let radius = |i: usize| ty[i].hypot(tz[i]);
    let rmax_tr = sel.iter().map(|&i| radius(i)).fold(0.0f64, f64::max);
    let rmean_tr = sel.iter().map(|&i| radius(i)).sum::<f64>() / m;

    let rows = [
        ("mean normal force, N", f_hb, f_tr),
        ("largest radius at node 10, m", rmax_hb, rmax_tr),
        ("mean radius at node 10, m", rmean_hb, rmean_tr),
    ];
    eprintln!(
        "HB H = {h} at {rpm} rpm: {} points, |μ|max = {mu:.4}, top share {:.2e}, {hb_time:.2} s; transient {} steps, {tr_time:.2} s",
        b.points.len(),
        top / all,
        r.steps
    );
    for (what, a, e) in rows {
        eprintln!(
            "{what}: HB {a:.8e}, transient {e:.8e}, rel {:.2e}",
            common::rel(a, e)
        );
    }
    for (what, a, e) in rows {
        assert!(common::rel(a, e) <= 1e-3, "{what}: HB {a}, transient {e}");
    }
}

/// The coefficients [a₀, a₁, b₁, …, a_H, b_H] of x over the samples `sel`
/// of the times `t`, at base frequency ω (rad/s): the sums of the DFT at
/// the exact sample times (a window of whole periods, so the rectangle
/// rule is exact up to the window's misfit with the step, ≲ dt/window).
fn coefficients(t: &[f64], x: &[f64], sel: &[usize], omega: f64, h: usize) -> Vec<f64> {
    let mut c = vec![0.0; 2 * h + 1];
    let w = 1.0 / sel.len() as f64;
    for &j in sel {
        let tau = omega * t[j];
        c[0] += w * x[j];
        for k in 1..=h {
            let (s, cs) = (k as f64 * tau).sin_cos();
            c[cos_index(k)] += 2.0 * w * x[j] * cs;
            c[cos_index(k) + 1] += 2.0 * w * x[j] * s;
        }
    }
    c
}

/// Paper 001 §3's fixed-point rub (one stop at −z on the stator; the
/// validation case `paper001_fixed_point_cascade`) at the two speeds where
/// whirl's transient cascade shows the 1/2 and the 1/3 line
/// (`examples/hb/paper001_fixed_point_g3.toml`, γ = Ω/ω_n1 = 3: P2, one
/// impact per revolution; `paper001_fixed_point_g4p5.toml`, γ = 4.5: P3,
/// two impacts in three revolutions): the period-ν orbit by harmonic
/// balance (ν = 2 at H = 128 on N = 2048 samples, ν = 3 at H = 256 on N =
/// 3072: harmonics up to 64× and 85× the spin, ~17 and ~18 samples in
/// each impact, which lasts 1.7 % of a revolution) against the independent
/// value, the model file's transient from rest (Newmark at dt/2 = 6.25e-6
/// s, 200 revolutions): over its last 96 revolutions the mean, the 1/ν
/// line and the 1× line of z at node 10, each to relative 1e-3.
///
/// The balance starts from the transient's last ν revolutions (their
/// Fourier coefficients at the contact's DOFs), not from the linear
/// response: the period-1 coefficients are an invariant subspace of the
/// balance (checked here: the linear response has no 1/ν part and the
/// residual there has none either — exactly only when N is a multiple of
/// ν: on the default N = 4096 at ν = 3 the sampled contact leaks 2e-5 of
/// the balance's scale into the 1/3 rows), so from the linear response
/// Newton and the continuation stay on the synchronous orbit
/// (`whirl branch --subharmonic 2` at γ = 3: the 1/2 line is exactly 0 at
/// every point). Stability: the reduced Hill matrix of these orbits
/// (11308 and 29754) is far above `HILL_MAX` = 600, so the balance gives no
/// multipliers (printed, not asserted); the orbits' stability is the
/// transient's, which reaches them from rest.
///
/// Why 1e-3: halving the transient's step moves these numbers by ≤ 1.4e-3
/// (Newmark, O(dt²): the run at dt/2 is ≤ 4.5e-4 from the dt → 0 limit by
/// Richardson), the balance at these resolutions is converged to ≤ 2.5e-4
/// (ν = 2: H = 256 on N = 8192 gives the same to 2e-5; ν = 3: H = 256 on
/// N = 4096, 6144, 8192 within 1.7e-4 of it), and the window adds ≲ 1e-5.
/// Measured: ≤ 1.1e-4. Coarser balances miss it: ν = 3 at H = 160…224 on
/// N = 2048 or H = 128 on N = 4096 are 1.2e-3 off, ν = 2 at H = 64 is
/// 2.4e-2 off, and below H ≈ 100 Newton stalls as samples at an impact's
/// edges switch sides. A wrong orbit (the synchronous one, another period)
/// differs at order 1.
#[test]
fn paper001_period_nu_orbit_where_the_transient_shows_it() {
    use whirl::solve::hb::stability::Floquet;
    use whirl::solve::problem::Probe;
    // (model, ν, H, N: a multiple of ν, so the sample grid is invariant
    // under a shift by one revolution)
    for (file, nu, h, samples) in [
        ("hb/paper001_fixed_point_g3.toml", 2usize, 128usize, None),
        ("hb/paper001_fixed_point_g4p5.toml", 3, 256, Some(3072)),
    ] {
        let t_start = std::time::Instant::now();
        let mut model = Model::from_file(&common::example(file)).unwrap();
        let dt = {
            let s = model.solver.as_mut().unwrap();
            let dt = 0.5 * s.dt.unwrap();
            s.dt = Some(dt);
            dt
        };
        let sys = whirl::build_system(&model).unwrap();
        let spin = whirl::rpm_to_rad_s(model.speed.as_ref().unwrap().rpm.unwrap());
        let period = std::f64::consts::TAU / spin;
        let omega = spin / nu as f64;
        let zdof = sys.dofs.find("rotor.n10.z").unwrap();

        let settings = HbSettings {
            harmonics: h,
            subharmonic: nu,
            samples,
        };
        let parts = SteadyParts::from_model(&model, &sys).unwrap();
        let p = HbProblem::new(
            &sys,
            parts.elements,
            parts.loads,
            settings,
            Parameter::Speed,
        )
        .unwrap();
        let (m, nc) = (p.nl.len(), 2 * h + 1);
        let nz = m * nc;
        let zi = p.nl.iter().position(|&d| d == zdof).unwrap();

        // from the linear response the balance cannot leave the period-1
        // orbits: the linear response has only the harmonics kν, and at
        // any such z the residual's other rows vanish (so does every
        // Newton update's part there)
        let mut ev = Evaluator::new(&p);
        let mut z1 = vec![0.0; nz];
        ev.linear_start(spin, &mut z1).unwrap();
        let mut r1 = vec![0.0; nz];
        ev.residual(&z1, spin, &mut r1, None).unwrap();
        let off = |x: &[f64]| -> f64 {
            (1..=h)
                .filter(|k| k % nu != 0)
                .flat_map(|k| (0..2 * m).map(move |j| (2 * k - 1) * m + j))
                .fold(0.0f64, |a, i| a.max(x[i].abs()))
        };
        assert_eq!(
            off(&z1),
            0.0,
            "{file}: the linear response has a 1/{nu} part"
        );
        assert!(
            off(&r1) <= 1e-12 * ev.scale(),
            "{file}: the balance at a period-1 orbit has a 1/{nu} residual {:.2e}",
            off(&r1) / ev.scale()
        );

        // the transient from rest, the contact's DOFs recorded
        let mut tp = TransientProblem::from_model(&model, &sys).unwrap();
        tp.probes = p.nl.iter().map(|&d| Probe::displacement(&sys, d)).collect();
        let r = tp.run(&sys).unwrap();
        let tr_time = t_start.elapsed().as_secs_f64();
        let t_end = *r.t.last().unwrap();
        let window = |revs: usize| -> Vec<usize> {
            let t1 = (t_end / (nu as f64 * period)).floor() * nu as f64 * period;
            let t0 = t1 - revs as f64 * period;
            (0..r.t.len())
                .filter(|&i| r.t[i] >= t0 - 0.5 * dt && r.t[i] < t1 - 0.5 * dt)
                .collect()
        };
        // the seed: the last ν revolutions
        let last = window(nu);
        let mut z = vec![0.0; nz];
        for (i, (_, x)) in r.channels.iter().enumerate() {
            let c = coefficients(&r.t, x, &last, omega, h);
            for (k, v) in c.into_iter().enumerate() {
                z[k * m + i] = v;
            }
        }
        // the reference: the last 96 revolutions
        let tail = window(96);
        let zc = coefficients(&r.t, &r.channels[zi].1, &tail, omega, nu);
        let amp = |c: &[f64], k: usize| c[cos_index(k)].hypot(c[cos_index(k) + 1]);

        // Newton on the balance, the update halved while the residual grows
        let t1 = std::time::Instant::now();
        let (mut res, mut trial) = (vec![0.0; nz], vec![0.0; nz]);
        let mut jac = vec![0.0; nz * nz];
        let norm = |r: &[f64]| r.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let mut rel = f64::INFINITY;
        let mut its = 0;
        for it in 0..20 {
            ev.residual(&z, spin, &mut res, Some(&mut jac)).unwrap();
            rel = norm(&res) / ev.scale();
            its = it;
            if rel <= 1e-10 {
                break;
            }
            let mut d: Vec<f64> = res.iter().map(|x| -x).collect();
            assert!(whirl::linalg::dense::dense_solve(&mut jac, &mut d, nz));
            let mut alpha = 1.0;
            loop {
                let zt: Vec<f64> = z.iter().zip(&d).map(|(z, d)| z + alpha * d).collect();
                ev.residual(&zt, spin, &mut trial, None).unwrap();
                if norm(&trial) / ev.scale() < rel || alpha < 1.0 / 64.0 {
                    z = zt;
                    break;
                }
                alpha *= 0.5;
            }
        }
        let hb_time = t1.elapsed().as_secs_f64();
        assert!(
            rel <= 1e-10,
            "{file}: ν = {nu}, H = {h}: residual {rel:.2e} after {its} iterations"
        );

        // Hill's method on it (the Jacobian of the converged orbit)
        ev.residual(&z, spin, &mut res, Some(&mut jac)).unwrap();
        let mut fl = Floquet::new(&p).unwrap();
        let mu = fl.multipliers(&ev, spin).unwrap();

        let zhb: Vec<f64> = (0..nc).map(|k| z[k * m + zi]).collect();
        let rows = [
            ("mean of z at node 10, m", zhb[0], zc[0]),
            ("1/ν line of z at node 10, m", amp(&zhb, 1), amp(&zc, 1)),
            ("1× line of z at node 10, m", amp(&zhb, nu), amp(&zc, nu)),
        ];
        eprintln!(
            "{file}: ν = {nu}, H = {h}, {nz} unknowns: {its} Newton iterations, residual {rel:.1e}, {hb_time:.2} s; transient {} steps, {tr_time:.2} s; Hill: {} multipliers (reduced Hill matrix {} > {})",
            r.steps,
            mu.len(),
            fl.too_large,
            whirl::solve::hb::stability::HILL_MAX
        );
        for (what, a, e) in rows {
            eprintln!(
                "  {what}: HB {a:.6e}, transient {e:.6e}, rel {:.2e}",
                common::rel(a, e)
            );
        }
        // its stability by shooting (Hill's matrix is too large): the
        // file's own Newmark over ν revolutions from the orbit, 4n runs.
        // The transient settles on the orbit, so it is stable: every
        // |μ| < 1 (the rotor's Rayleigh damping keeps even its stiff modes
        // inside the circle)
        let t2 = std::time::Instant::now();
        let own = Model::from_file(&common::example(file)).unwrap();
        let shot =
            whirl::solve::hb::shooting_multipliers(&own, &p, "speed.rad_s", &z, spin).unwrap();
        eprintln!(
            "  shooting: {} multipliers, largest |μ| {:.6}, {:.1} s",
            shot.len(),
            shot[0].norm(),
            t2.elapsed().as_secs_f64()
        );
        assert_eq!(shot.len(), 2 * sys.n());
        assert!(
            shot[0].norm() < 1.0,
            "{file}: the orbit the transient reaches has |μ| = {}",
            shot[0].norm()
        );
        // a period-ν orbit: its 1/ν line is of the order of the 1× line
        assert!(amp(&zhb, 1) > 0.5 * amp(&zhb, nu), "{file}: no 1/{nu} line");
        for (what, a, e) in rows {
            assert!(
                common::rel(a, e) <= 1e-3,
                "{file}: {what}: HB {a}, transient {e}"
            );
        }
    }
}
