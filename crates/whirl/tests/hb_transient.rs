//! Harmonic balance against a second method: long transient runs (DOPRI5
//! at tight tolerances) of the same systems — the Duffing oscillator at
//! strong nonlinearity settles on the H = 15 orbit, and next to each of the
//! Jeffcott ring's three coexisting orbits a run returns to it or leaves it
//! as Hill's multipliers say.

use super::common;
use whirl::forces::radial::RadialCubic;
use whirl::forces::ForceElement;
use whirl::solve::hb::continuation::{BranchPoint, ContinuationSettings, Continuer, Stop};
use whirl::solve::hb::fourier::cos_index;
use whirl::solve::hb::{Evaluator, HbProblem, HbSettings, Parameter};
use whirl::solve::problem::{DopriOptions, Integrator, Loads, TransientProblem};
use whirl::solve::transient::{RunStatus, Simulation};
use whirl::system::System;

/// Displacement and velocity of every DOF at τ = ωt from the full
/// response's coefficients `full` (n(2H + 1), coefficient-major).
fn orbit_state(full: &[f64], n: usize, h: usize, omega: f64, tau: f64) -> (Vec<f64>, Vec<f64>) {
    let mut u = full[..n].to_vec();
    let mut v = vec![0.0; n];
    for k in 1..=h {
        let (sn, cs) = (k as f64 * tau).sin_cos();
        let a = cos_index(k) * n;
        for d in 0..n {
            let (ak, bk) = (full[a + d], full[a + n + d]);
            u[d] += ak * cs + bk * sn;
            v[d] += k as f64 * omega * (bk * cs - ak * sn);
        }
    }
    (u, v)
}

/// Numbers in exponent notation, for the log.
fn sci(x: &[f64]) -> String {
    let s: Vec<String> = x.iter().map(|v| format!("{v:.2e}")).collect();
    format!("[{}]", s.join(", "))
}

/// The full response (every DOF) of the point `pt` of `p`.
fn full_response(p: &HbProblem<'_>, pt: &BranchPoint) -> Vec<f64> {
    let mut ev = Evaluator::new(p);
    let mut full = vec![0.0; p.sys.n() * (2 * p.settings.harmonics + 1)];
    ev.recover(&pt.z, pt.lambda, &mut full).unwrap();
    full
}

/// The last point of a continuation over `range`: the orbit at its end λ
/// on the part of the branch the continuation reaches first.
fn branch_end(p: &HbProblem<'_>, range: (f64, f64)) -> BranchPoint {
    let b = Continuer::new(p, ContinuationSettings::new(range))
        .unwrap()
        .run()
        .unwrap();
    assert_eq!(b.stop, Stop::RangeEnd, "{:?}", b.diagnosis);
    let last = b.points.last().unwrap().clone();
    assert_eq!(last.lambda, range.1);
    last
}

/// A DOPRI5 run of `sys` with `elements` and `loads` at the constant spin
/// `spin` from (u0, v0), stopped at each of `times` (increasing): the
/// (t, u, v) there.
fn dopri_at(
    sys: &System,
    (elements, loads): (Vec<Box<dyn ForceElement>>, Loads),
    spin: f64,
    (u0, v0): (Vec<f64>, Vec<f64>),
    (rtol, atol): (f64, f64),
    times: &[f64],
) -> Vec<(f64, Vec<f64>, Vec<f64>)> {
    let t_end = *times.last().unwrap();
    let mut o = DopriOptions::new(t_end, spin);
    o.rtol = rtol;
    o.atol = atol;
    o.h_max = 1e-3;
    o.max_steps = 100_000_000;
    // no recording: the states are read at the stops
    o.run.record_from = t_end;
    let mut problem = TransientProblem {
        integrator: Integrator::Dopri(o),
        loads,
        probes: Vec::new(),
        initial: Some((u0, v0)),
        elements,
    };
    let mut sim = Simulation::new(sys, &mut problem).unwrap();
    let mut out = Vec::with_capacity(times.len());
    for &t in times {
        let st = sim.advance_to(t).unwrap();
        assert_eq!(st, RunStatus::Completed, "stopped before t = {t}");
        let (ts, u, v, _) = sim.state();
        assert!((ts - t).abs() <= 1e-12 * t.max(1.0), "at {ts} for {t}");
        out.push((ts, u, v));
    }
    out
}

/// The Duffing oscillator m ÿ + c ẏ + k y + k₃ y³ = F cos ωt (m = 1 kg,
/// k = 1e4 N/m, c = 4 N·s/m: ζ = 0.02, ω_n = 100 rad/s; k₃ = 1e7 N/m³,
/// F = 30 N) at strong nonlinearity — on the upper branch ¾k₃A²/k ≈ 1.0
/// at ω = 140 rad/s and 1.4 at 155 rad/s, the resonance peak's ≈ 1.6 — by
/// harmonic balance at H = 15, against a long DOPRI5 run (rtol 1e-11, atol
/// 1e-14) of the same oscillator, the independent value: on the upper
/// branch at ω = 140 and 155 rad/s and on the lower one at 140 rad/s (where
/// the stable upper and lower orbits coexist with the unstable middle one;
/// the run starts at the HB orbit's state at t = 0 with the displacement
/// moved by 1 % of the amplitude, so that it shows the orbit attracts), and at
/// ω = 100 (below the folds) and 200 rad/s (beyond them, one orbit each;
/// the runs start at rest). Each run goes on for 30 s, 60 damping time
/// constants 1/(ζω_n) = 0.5 s (and ≥ 15 of the slowest Floquet decay
/// time, checked), and its last period, sampled at the HB's N = 128
/// sample times, is compared with the HB orbit: the waveform and max|y|
/// relative to max|y|, harmonics 1…5 relative to |Y₁|, all to 1e-6 — the
/// issue's acceptance figure for H = 15 against a long transient. It is
/// the right one: the truncation error of H = 15 is of the order of the 17th
/// harmonic (the odd harmonics fall off by ~0.03 each here: ≪ 1e-12), the
/// Newton residual is 1e-10 of the balance, DOPRI5's global error at rtol
/// 1e-11 on a contracting orbit is ~1e-9 and what is left of the start
/// after the run is below e^{-15}·1e-2; 1e-6 is far above all of them and
/// far below any modelling difference (a dropped harmonic, a wrong phase
/// or frequency convention, a missed sign in the cubic force would each
/// show at 1e-3 or more).
#[test]
fn duffing_h15_orbit_matches_a_long_transient() {
    use whirl::system::excitation::Harmonic;
    let (m, k, c, k3, f) = (1.0f64, 1e4f64, 4.0f64, 1e7f64, 30.0f64);
    let src = format!(
        "[meta]\nname = \"duffing\"\n[[body]]\nname = \"mass\"\nmass = {m}\nky = {k}\nkz = {k}\ncy = {c}\ncz = {c}\n"
    );
    let sys = common::system_from_str(&src);
    let n = sys.n();
    let y = sys.dofs.find("mass.y").unwrap();
    let spring = || -> Vec<Box<dyn ForceElement>> {
        vec![Box::new(RadialCubic::new(
            "cubic",
            [Some(y), None],
            [None, None],
            k,
            k3,
        ))]
    };
    let loads_at = |w: f64| Loads {
        harmonics: vec![Harmonic {
            dof: y,
            amplitude: f,
            frequency: w / std::f64::consts::TAU,
            phase: 0.0,
            start: 0.0,
        }],
        ..Loads::default()
    };
    let h = 15;
    let settings = HbSettings {
        harmonics: h,
        ..HbSettings::default()
    };
    let p = HbProblem::new(
        &sys,
        spring(),
        loads_at(100.0),
        settings,
        Parameter::Frequency { spin: 0.0 },
    )
    .unwrap();
    let samples = whirl::solve::hb::fourier::default_samples(h, 1);
    // 60 damping time constants 1/(ζω_n) = 2m/c
    let t_run = 60.0 * 2.0 * m / c;
    // (what, ω, the continuation reaching it, perturbed start or at rest)
    let cases = [
        ("below the folds", 100.0, (50.0, 100.0), false),
        ("upper branch", 140.0, (50.0, 140.0), true),
        ("upper branch near the peak", 155.0, (50.0, 155.0), true),
        ("lower branch", 140.0, (250.0, 140.0), true),
        ("beyond the folds", 200.0, (50.0, 200.0), false),
    ];
    let mut worst = 0.0f64;
    for (what, w, range, perturbed) in cases {
        let t0 = std::time::Instant::now();
        let pt = branch_end(&p, range);
        let hb_time = t0.elapsed().as_secs_f64();
        assert_eq!(pt.stable, Some(true), "{what}: {:?}", pt.multipliers);
        let full = full_response(&p, &pt);
        let period = std::f64::consts::TAU / w;
        // the slowest Floquet decay: 15 of its time constants in the run
        let mu = pt.max_multiplier();
        let slowest = -period / mu.ln();
        assert!(
            t_run >= 15.0 * slowest,
            "{what}: |μ| = {mu}, τ = {slowest} s"
        );
        let (mut u0, v0) = if perturbed {
            orbit_state(&full, n, h, w, 0.0)
        } else {
            (vec![0.0; n], vec![0.0; n])
        };
        let amp =
            (full[cos_index(1) * n + y].powi(2) + full[(cos_index(1) + 1) * n + y].powi(2)).sqrt();
        if perturbed {
            u0[y] += 0.01 * amp;
        }
        let periods = (t_run / period).ceil() as usize;
        let t_last = periods as f64 * period;
        // the period ten periods before the last one's start, and the last
        // period at the HB's sample times
        let mut times = vec![(periods - 11) as f64 * period];
        times.extend((0..=samples).map(|j| t_last - period + j as f64 * period / samples as f64));
        let t1 = std::time::Instant::now();
        let run = dopri_at(
            &sys,
            (spring(), loads_at(w)),
            0.0,
            (u0, v0),
            (1e-11, 1e-14),
            &times,
        );
        let tr_time = t1.elapsed().as_secs_f64();
        // the transient's own settling: the state ten periods apart
        let drift = (run[0].1[y] - run[1].1[y]).abs() / amp;
        let wave: Vec<f64> = run[1..=samples].iter().map(|(_, u, _)| u[y]).collect();
        let hb: Vec<f64> = run[1..=samples]
            .iter()
            .map(|(t, _, _)| orbit_state(&full, n, h, w, w * t).0[y])
            .collect();
        let top_hb = hb.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let top_tr = wave.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let wave_err = wave
            .iter()
            .zip(&hb)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f64, f64::max)
            / top_hb;
        let peak_err = (top_tr - top_hb).abs() / top_hb;
        // harmonics 1…5 of the transient's last period by a DFT over it
        let mut harm_err = 0.0f64;
        let mut harm = Vec::new();
        for kk in 1..=5usize {
            let (mut a, mut b) = (0.0, 0.0);
            for ((t, _, _), yj) in run[1..=samples].iter().zip(&wave) {
                let (s, co) = (kk as f64 * w * t).sin_cos();
                a += 2.0 / samples as f64 * yj * co;
                b += 2.0 / samples as f64 * yj * s;
            }
            let ia = cos_index(kk) * n + y;
            let (ah, bh) = (full[ia], full[ia + n]);
            harm_err = harm_err.max(((a - ah).powi(2) + (b - bh).powi(2)).sqrt() / amp);
            harm.push((ah * ah + bh * bh).sqrt() / amp);
        }
        eprintln!(
            "Duffing {what}, ω = {w}: A₁ = {amp:.6e} m (¾k₃A₁²/k = {:.3}), |Y_k|/|Y₁| k = 1…5 {}, |μ|max {mu:.4} (decay time {slowest:.3} s); misfits: waveform {wave_err:.2e}, max|y| {peak_err:.2e}, harmonics {harm_err:.2e}; transient drift over its last 10 periods {drift:.2e}; HB {hb_time:.3} s, transient {tr_time:.2} s",
            0.75 * k3 * amp * amp / k,
            sci(&harm)
        );
        for (name, e) in [
            ("waveform", wave_err),
            ("max|y|", peak_err),
            ("harmonics", harm_err),
        ] {
            assert!(e < 1e-6, "{what} at ω = {w}: {name} misfit {e:e}");
        }
        worst = worst.max(wave_err).max(peak_err).max(harm_err);
    }
    eprintln!("Duffing H = 15 against the transients: worst misfit {worst:.2e}");
}

/// The Jeffcott rotor in the friction ring of
/// `hb::jeffcott_ring_branch_carries_both_full_rub_orbits` (m = 2 kg,
/// k = 8e4 N/m, ζ = 0.1, clearance 0.1 mm, ε = 0.5, κ = 5, μ = 0.1) at a
/// speed inside the fold region, where the no-contact orbit, the stable
/// and the unstable full rub coexist (the speed of the unstable branch
/// point nearest η = 1.5; the other two orbits solved at that speed). The
/// independent value is what a DOPRI5 run (rtol 1e-10, atol 1e-15) does
/// when started at an orbit's state at t = 0 moved radially by ±1 % of the
/// clearance: the state distance to each orbit at whole periods (the
/// displacement in clearances and the velocity in Ω·clearances) after 400
/// periods. An orbit the run returns to — its distance below 1e-2 of the
/// start's 1e-2 — is stable; one it leaves — its distance above 10 times
/// the start's, and the run within 1e-4 of one of the other two orbits —
/// is unstable; HB's `stable` flag must agree for every orbit and both
/// signs. The thresholds: 400 periods are ≥ 30 decay times of the slowest
/// stable multiplier (checked), so a stable orbit is approached to far
/// below 1e-4 (the HB orbits are exact circles here: their own error is the
/// Newton residual, 1e-10), while an orbit with |μ| > 1 is left for good
/// after ~ln(100)/ln|μ| periods; neither verdict is near its threshold.
#[test]
fn ring_stability_matches_transient_runs_next_to_each_orbit() {
    use whirl::forces::contact::{Contact, DampingMode, Friction, Geometry, NormalLaw};
    let (m, k, zeta, kappa, eps, mu, clr): (f64, f64, f64, f64, f64, f64, f64) =
        (2.0, 8e4, 0.1, 5.0, 0.5, 0.1, 1e-4);
    let wn = (k / m).sqrt();
    let c = 2.0 * zeta * (k * m).sqrt();
    let src = format!(
        "[meta]\nname = \"ring\"\n[[body]]\nname = \"disc\"\nmass = {m}\nky = {k}\nkz = {k}\ncy = {c}\ncz = {c}\n[[unbalance]]\nbody = \"disc\"\nmagnitude = {}\n",
        eps * clr * m
    );
    let sys = common::system_from_str(&src);
    let n = sys.n();
    let (y, z) = (
        sys.dofs.find("disc.y").unwrap(),
        sys.dofs.find("disc.z").unwrap(),
    );
    let ring = || -> Vec<Box<dyn ForceElement>> {
        vec![Box::new(Contact::new(
            "ring",
            [y, z],
            None,
            Geometry::Annular { clearance: clr },
            NormalLaw::Penalty {
                k: kappa * k,
                c: 0.0,
                mode: DampingMode::Floor,
            },
            Friction::Tanh { mu, velocity: 1e-3 },
            0.05,
        ))]
    };
    let p = HbProblem::new(
        &sys,
        ring(),
        Loads::from_system(&sys),
        HbSettings::default(),
        Parameter::Speed,
    )
    .unwrap();
    let h = p.settings.harmonics;
    let t0 = std::time::Instant::now();
    let b = Continuer::new(&p, ContinuationSettings::new((0.3 * wn, 3.0 * wn)))
        .unwrap()
        .run()
        .unwrap();
    assert_eq!(b.stop, Stop::RangeEnd, "{:?}", b.diagnosis);
    let unstable = b
        .points
        .iter()
        .filter(|pt| pt.stable == Some(false))
        .min_by(|a, b| {
            (a.lambda / wn - 1.5)
                .abs()
                .total_cmp(&(b.lambda / wn - 1.5).abs())
        })
        .expect("an unstable full rub")
        .clone();
    let w = unstable.lambda;
    let rubbing = branch_end(&p, (0.3 * wn, w));
    let free = branch_end(&p, (3.0 * wn, w));
    let hb_time = t0.elapsed().as_secs_f64();
    let radius = |pt: &BranchPoint| {
        let a = cos_index(1) * 2;
        (pt.z[a].powi(2) + pt.z[a + 2].powi(2)).sqrt() / clr
    };
    let orbits = [
        ("no-contact", free),
        ("stable full rub", rubbing),
        ("unstable full rub", unstable),
    ];
    let states: Vec<(Vec<f64>, Vec<f64>)> = orbits
        .iter()
        .map(|(_, pt)| orbit_state(&full_response(&p, pt), n, h, w, 0.0))
        .collect();
    eprintln!(
        "ring at η = {:.6}: {}; HB {hb_time:.3} s",
        w / wn,
        orbits
            .iter()
            .map(|(name, pt)| format!(
                "{name} R = {:.6}, stable {:?}, |μ|max {:.4}",
                radius(pt),
                pt.stable,
                pt.max_multiplier()
            ))
            .collect::<Vec<_>>()
            .join("; ")
    );
    assert!(radius(&orbits[0].1) < 0.98, "no-contact orbit touches");
    assert!(radius(&orbits[1].1) > radius(&orbits[2].1) && radius(&orbits[2].1) > 1.0);
    let period = std::f64::consts::TAU / w;
    let periods = 400usize;
    for (_, pt) in &orbits {
        if pt.stable == Some(true) {
            let mu = pt.max_multiplier();
            assert!(
                periods as f64 * -mu.ln() >= 30.0,
                "|μ| = {mu}: 400 periods are too few"
            );
        }
    }
    // the state distance, displacement in clearances, velocity in Ω·clearances
    let dist = |(u, v): (&[f64], &[f64]), (uo, vo): &(Vec<f64>, Vec<f64>)| {
        [y, z]
            .iter()
            .map(|&d| ((u[d] - uo[d]) / clr).powi(2) + ((v[d] - vo[d]) / (w * clr)).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let times: Vec<f64> = (1..=periods).map(|j| j as f64 * period).collect();
    for (i, (name, pt)) in orbits.iter().enumerate() {
        for sign in [1.0, -1.0] {
            let (mut u0, v0) = states[i].clone();
            let r = (u0[y].powi(2) + u0[z].powi(2)).sqrt();
            let (ey, ez) = (u0[y] / r, u0[z] / r);
            u0[y] += sign * 0.01 * clr * ey;
            u0[z] += sign * 0.01 * clr * ez;
            let d0 = dist((&u0, &v0), &states[i]);
            let t1 = std::time::Instant::now();
            let run = dopri_at(
                &sys,
                (ring(), Loads::from_system(&sys)),
                w,
                (u0, v0),
                (1e-10, 1e-15),
                &times,
            );
            let tr_time = t1.elapsed().as_secs_f64();
            let own: Vec<f64> = run
                .iter()
                .map(|(_, u, v)| dist((u, v), &states[i]))
                .collect();
            let (_, ue, ve) = run.last().unwrap();
            let end: Vec<f64> = states.iter().map(|s| dist((ue, ve), s)).collect();
            let returned = own[periods - 1] < 1e-2 * d0;
            let left = own[periods - 1] > 10.0 * d0;
            let other = (0..3)
                .filter(|&j| j != i)
                .min_by(|&a, &b| end[a].total_cmp(&end[b]))
                .unwrap();
            eprintln!(
                "  {name}, {sign:+} 1 %: distance {d0:.2e} → after 10/50/400 periods {:.2e}/{:.2e}/{:.2e}; at the end to the orbits {}; transient {tr_time:.2} s",
                own[9],
                own[49],
                own[periods - 1],
                sci(&end)
            );
            assert!(
                returned || left,
                "{name} {sign:+}: neither returned nor left: {own:?}"
            );
            if left {
                assert!(
                    end[other] < 1e-4,
                    "{name} {sign:+}: left, but not onto another orbit: {end:?}"
                );
            }
            assert_eq!(
                pt.stable,
                Some(returned),
                "{name} {sign:+}: HB says stable {:?} (|μ| {:?}), the transient {}",
                pt.stable,
                pt.multipliers,
                if returned { "returned" } else { "left" }
            );
        }
    }
}
