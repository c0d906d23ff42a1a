//! A Neimark–Sacker bifurcation of a rub orbit: located on the harmonic
//! balance branch by Hill's multipliers, checked against the closed form
//! of the full rub's linearisation, and against transient runs either side
//! of it — quasi-periodic past it, periodic before it.

use super::common;
use whirl::forces::contact::{Contact, DampingMode, Friction, Geometry, NormalLaw};
use whirl::forces::ForceElement;
use whirl::linalg::C64;
use whirl::signal::{
    amplitude_spectrum, detect_period, find_peaks, poincare_samples, spread, Interpolation,
    Periodicity, Window,
};
use whirl::solve::hb::continuation::{
    BifurcationKind, BranchPoint, ContinuationSettings, Continuer, Stop,
};
use whirl::solve::hb::fourier::cos_index;
use whirl::solve::hb::{Evaluator, HbProblem, HbSettings, Parameter};
use whirl::solve::problem::{DopriOptions, Loads, Probe};
use whirl::solve::transient::{dopri5, RunStatus};
use whirl::system::System;

use std::f64::consts::TAU;

/// The case: a lumped Jeffcott disc (m = 2 kg, k = 8e4 N/m in y and z,
/// ω_n = 200 rad/s, ζ = 0.08) with unbalance m·e, e = ε·c (ε = 0.75), in an
/// elastic ring of radial clearance c = 0.1 mm, penalty stiffness κk
/// (κ = 5), Coulomb friction μ = 0.1 (tanh, slip speed 1 mm/s), contact
/// radius 0.05 m. `examples/hb/ns_jeffcott_ring.toml` is the same model.
const M: f64 = 2.0;
const K: f64 = 8e4;
const ZETA: f64 = 0.08;
const EPS: f64 = 0.75;
const CLR: f64 = 1e-4;
const KAPPA: f64 = 5.0;
const MU: f64 = 0.1;

fn omega_n() -> f64 {
    (K / M).sqrt()
}

fn model() -> (System, usize, usize) {
    let c = 2.0 * ZETA * (K * M).sqrt();
    let src = format!(
        "[meta]\nname = \"ns_ring\"\n[[body]]\nname = \"disc\"\nmass = {M}\nky = {K}\nkz = {K}\ncy = {c}\ncz = {c}\n[[unbalance]]\nbody = \"disc\"\nmagnitude = {}\n",
        EPS * CLR * M
    );
    let sys = common::system_from_str(&src);
    let (y, z) = (
        sys.dofs.find("disc.y").unwrap(),
        sys.dofs.find("disc.z").unwrap(),
    );
    (sys, y, z)
}

fn ring(y: usize, z: usize) -> Vec<Box<dyn ForceElement>> {
    vec![Box::new(Contact::new(
        "ring",
        [y, z],
        None,
        Geometry::Annular { clearance: CLR },
        NormalLaw::Penalty {
            k: KAPPA * K,
            c: 0.0,
            mode: DampingMode::Floor,
        },
        Friction::Tanh {
            mu: MU,
            velocity: 1e-3,
        },
        0.05,
    ))]
}

/// The radius (in clearances) of the outer synchronous full rub at η = Ω/ω_n:
/// the largest root R > 1 of R²[(1 − η² + κβ)² + (2ζη + μκβ)²] = (εη²)²,
/// β = 1 − 1/R (scanned down from R = 10, bisected to round-off).
fn full_rub_radius(eta: f64) -> f64 {
    let g = |r: f64| {
        let b = 1.0 - 1.0 / r;
        r * r
            * ((1.0 - eta * eta + KAPPA * b).powi(2) + (2.0 * ZETA * eta + MU * KAPPA * b).powi(2))
            - (EPS * eta * eta).powi(2)
    };
    let n = 20000;
    let at = |i: usize| 1.0 + 9.0 * i as f64 / n as f64;
    let i = (0..n)
        .rev()
        .find(|&i| g(at(i)) * g(at(i + 1)) <= 0.0)
        .expect("no full rub");
    let (mut lo, mut hi) = (at(i), at(i + 1));
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if g(lo) * g(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The full rub's linearisation in the frame turning with the spin, where
/// the circular orbit is an equilibrium of an autonomous system (the rotor
/// and the ring are isotropic): with w = y + iz = (R + a + ib)c·e^{iΩt}
/// (a radial, b tangential), the ring force −κk(1 − c/|w|)(1 + iμ)w (the
/// friction saturated: the sliding speed ΩR_c + Ωr ≈ 15 m/s is 1.5e4 slip
/// speeds, so tanh' = 0) linearises to −κk(1 + iμ)(a + iβb), and
/// (a, b) obey a real 2-DOF system whose characteristic polynomial, in
/// units of ω_n, is s⁴ + a₃s³ + a₂s² + a₁s + a₀. Returns the Hurwitz
/// determinant Δ₃ = a₃a₂a₁ − a₁² − a₃²a₀ (a complex pair of roots crosses
/// the imaginary axis where it vanishes, at s = ±iν with ν² = a₁/a₃) and ν
/// (units of ω_n).
fn hurwitz(eta: f64) -> (f64, f64) {
    let b = 1.0 - 1.0 / full_rub_radius(eta);
    let p = 1.0 - eta * eta;
    let (z, k, mu) = (ZETA, KAPPA, MU);
    let a3 = 4.0 * z;
    let a2 = 4.0 * z * z + 2.0 * p + k * (1.0 + b) + 4.0 * eta * eta;
    let a1 = 2.0 * z * (2.0 * p + k * (1.0 + b)) + 2.0 * eta * (4.0 * z * eta + k * mu * (1.0 + b));
    let a0 = (p + k) * (p + k * b) + (2.0 * z * eta + k * mu * b) * (2.0 * z * eta + k * mu);
    (a3 * a2 * a1 - a1 * a1 - a3 * a3 * a0, (a1 / a3).sqrt())
}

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

/// The complex multiplier of largest modulus (the NS pair's member with
/// Im ≥ 0).
fn complex_critical(m: &[C64]) -> C64 {
    m.iter()
        .filter(|x| x.im.abs() > 1e-7 * x.norm())
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .map(|x| C64::new(x.re, x.im.abs()))
        .expect("no complex multiplier")
}

/// What a transient run at constant spin shows.
struct Run {
    f1: f64,
    df: f64,
    /// Spectral peaks (frequency Hz, amplitude m), strongest first.
    peaks: Vec<(f64, f64)>,
    /// Second line: the strongest peak not within 2 bins of a harmonic of f1.
    second: Option<(f64, f64)>,
    /// The second line's amplitude over the record's first and second half.
    halves: (f64, f64),
    /// Once-per-revolution samples of y over the record.
    section: Vec<f64>,
    /// Peak-to-peak of y over the record.
    pp: f64,
    /// y of the HB orbit at the section's phase.
    y_hb: f64,
    /// The HB orbit's complex critical multiplier at the run's speed.
    mu_hb: C64,
    contact_fraction: f64,
    steps: usize,
    seconds: f64,
}

/// DOPRI5 (rtol 1e-9, atol 1e-14) at the constant spin `w` from the HB
/// orbit there (continued from 0.3ω_n), at its state at t = 0 moved
/// radially out by 1 % of the clearance, for `settle` + `record`
/// revolutions; y at 32 samples a revolution over the last `record`.
fn run_past(
    p: &HbProblem<'_>,
    (sys, y, z): (&System, usize, usize),
    w: f64,
    settle: usize,
    record: usize,
) -> Run {
    let n = sys.n();
    let h = p.settings.harmonics;
    let b = Continuer::new(p, ContinuationSettings::new((0.3 * omega_n(), w)))
        .unwrap()
        .run()
        .unwrap();
    assert_eq!(b.stop, Stop::RangeEnd, "{:?}", b.diagnosis);
    let pt: BranchPoint = b.points.last().unwrap().clone();
    assert_eq!(pt.lambda, w);
    let mut full = vec![0.0; n * (2 * h + 1)];
    Evaluator::new(p).recover(&pt.z, w, &mut full).unwrap();
    let (mut u0, v0) = orbit_state(&full, n, h, w, 0.0);
    let y_hb = u0[y];
    let r = (u0[y].powi(2) + u0[z].powi(2)).sqrt();
    let (ey, ez) = (u0[y] / r, u0[z] / r);
    u0[y] += 0.01 * CLR * ey;
    u0[z] += 0.01 * CLR * ez;
    let period = TAU / w;
    let spr = 32usize;
    let dt = period / spr as f64;
    let t_from = settle as f64 * period;
    let mut o = DopriOptions::new((settle + record) as f64 * period, w);
    o.rtol = 1e-9;
    o.atol = 1e-14;
    o.h_max = 1e-3;
    o.max_steps = 100_000_000;
    o.run.output_dt = Some(dt);
    o.run.record_from = t_from - 0.5 * dt;
    let probes = vec![Probe::displacement(sys, y)];
    let mut elements = ring(y, z);
    let t0 = std::time::Instant::now();
    let res = dopri5(
        sys,
        &o,
        &Loads::from_system(sys),
        &mut elements,
        &probes,
        Some((&u0, &v0)),
    )
    .unwrap();
    let seconds = t0.elapsed().as_secs_f64();
    assert_eq!(res.status, RunStatus::Completed, "{:?}", res.diagnosis);
    let ys = &res.channels[0].1;
    let len = record * spr;
    assert!(ys.len() >= len, "{} samples", ys.len());
    let rec = &ys[..len];
    let t_rec = res.t[0];
    assert!(
        (t_rec - t_from).abs() < 1e-6 * dt,
        "record from {t_rec}, not {t_from}"
    );
    let sp = amplitude_spectrum(rec, dt, Window::Hann);
    let df = sp.freq[1];
    let f1 = w / TAU;
    let peaks: Vec<(f64, f64)> = find_peaks(&sp, 1e-4, 12)
        .into_iter()
        .map(|q| (q.freq, q.amp))
        .collect();
    let off_harmonic = |f: f64| (f - (f / f1).round() * f1).abs() > 2.0 * df;
    let second = peaks.iter().copied().find(|&(f, _)| off_harmonic(f));
    let half = |x: &[f64]| {
        let s = amplitude_spectrum(x, dt, Window::Hann);
        second.map_or(0.0, |(f, _)| s.amplitude_near(f, 2.0 * s.freq[1]))
    };
    let halves = (half(&rec[..len / 2]), half(&rec[len / 2..]));
    // the section at the spin angle 0 mod 2π: t = jT, the record's first
    // sample is one
    let section = poincare_samples(rec, 0.0, dt, period, 0.0, Interpolation::Cubic);
    let st = &res.contact_stats[0];
    Run {
        f1,
        df,
        peaks,
        second,
        halves,
        pp: spread(rec),
        section,
        y_hb,
        mu_hb: complex_critical(&pt.multipliers),
        contact_fraction: st.in_contact / st.observed,
        steps: res.steps,
        seconds,
    }
}

/// The acceptance item "a Neimark–Sacker point is located on one rub case
/// and a transient run just past it is quasi-periodic (two incommensurate
/// lines in its spectrum)", on the Jeffcott rotor in the friction ring of
/// [`M`]…[`MU`]. Its synchronous full rub, stable from where the orbit
/// meets the ring, loses stability as the speed rises through a complex
/// pair of multipliers: the rotor's backward whirl on the ring, driven by
/// the friction's cross-coupling (−μ times the normal force's change,
/// tangentially), which the damping holds only up to η ≈ 1.457.
///
/// 1. **Located.** The speed branch over 0.3 … 1.7 ω_n has exactly one
///    NS; at the points either side all four multipliers are inside the
///    circle (before) and exactly the one complex pair outside (after);
///    the located multiplier has ||μ| − 1| < 1e-6 (the regula falsi's own
///    stop: its residual over d|μ|/dλ ≈ 6e-4 per rad/s is < 1e-3 rad/s).
/// 2. **The closed form.** The independent values: the speed where the
///    Hurwitz determinant of the full rub's linearisation in the turning
///    frame vanishes ([`hurwitz`], bisected between the two points), and
///    the angle there, θ = νT (T = 2π/Ω the period: the turning frame's
///    exponent ±iν is the multiplier e^{±iνT}). HB's NS speed must agree
///    to 1e-5 relative and its θ/2π to 1e-5 (measured 1.2e-6 and 1.4e-6:
///    HB's location error of 3.4e-4 rad/s above, and θ/2π moves by
///    −4e-3 per rad/s there; the circular orbit's Jacobian holds
///    harmonics 0 and 2 only, which H = 7 carries exactly; the check is
///    sharp — the ring's tangential stiffness κkβ, β = 1 − c/R, is what
///    makes the crossing: with κk in its place the closed form has none on
///    1 … 1.9 ω_n), and HB's orbit radius at the NS the closed form's to
///    1e-6 (measured at round-off).
/// 3. **Past it (+0.5 % in speed, the unstable side).** DOPRI5 (rtol
///    1e-9, atol 1e-14) from the unstable HB orbit there, moved radially
///    by 1 % of the clearance, grows at ln|μ|/T ≈ 0.043 /s onto the torus,
///    saturated after ≈ 120 s (the NS is supercritical: the second line's
///    amplitude grows like the square root of the offset, 0.27 c at
///    0.5 %, 0.38 c at 1 %; the contact never opens — a full rub whose
///    radius is modulated). 7000 revolutions (150 s, 6.5 growth times) are
///    discarded and 1900 (41 s, bin 0.0245 Hz) recorded at 32 samples a
///    revolution. Settled: the second line's amplitude over the record's
///    two halves agrees to 2 % (measured 0.25 %). The spectrum of y at the
///    disc (Hann) must show the synchronous line as the strongest (within
///    half a bin of f1 = Ω/2π) and a second line f2, off every harmonic of
///    f1 by more than 2 bins, with ≥ 1 % of its amplitude (measured 16 %),
///    that is no rational multiple p/q of f1 with q ≤ 10: |f2 − (p/q)f1| >
///    3 bins for the nearest p of every q (measured 36 bins, at 13/9; the
///    Hann peak's vertex interpolation is good to a tenth of a bin, and a
///    locked torus would sit on p/q within it), and whose
///    once-per-revolution section has no period of ≤ 10 revolutions (to
///    1 % of y's peak-to-peak; the smallest mismatch measured is 3.5 %).
///    The multiplier e^{±iθ} gives the new frequency modulo the base:
///    lines at (n ± θ/2π)·f_NS. The nearest of them to f2 (n = 1, +: the
///    backward whirl on the ring, ≈ 68.2 Hz in the fixed frame) must be
///    within 3 bins (0.073 Hz) of it. The prediction is the linearisation
///    at the NS; the run is 0.5 % past it, where the orbit's own multiplier
///    moves the line by +0.065 Hz and the torus's amplitude shifts it back
///    by −0.11 Hz (both of the order of the offset); the measured misfit
///    is 1.8 bins (0.045 Hz, 7e-4 of f2).
/// 4. **Before it (−0.5 %).** The same run from the stable orbit there
///    settles onto it: its section has period 1, within 1e-3 c of the HB
///    orbit's y at that phase (the start's 1e-2 c decays at ≈ 0.043 /s:
///    to ~1e-5 c after the discarded part; measured 8e-6 c), and no
///    spectral peak of ≥ 1e-3 of the synchronous line lies off the
///    harmonics of f1 (one line family; the second line past the NS is
///    160 times that threshold).
///
/// The whole test takes 6–12 s in the test profile on the shared 2-core
/// machine (the two 190 s runs, 1.7 million DOPRI5 steps each, 2.6–5 s
/// apiece; the HB branches 0.5 s).
#[test]
fn neimark_sacker_is_located_and_the_transient_past_it_is_quasi_periodic() {
    let t_start = std::time::Instant::now();
    let (sys, y, z) = model();
    let wn = omega_n();
    let p = HbProblem::new(
        &sys,
        ring(y, z),
        Loads::from_system(&sys),
        HbSettings::default(),
        Parameter::Speed,
    )
    .unwrap();
    let b = Continuer::new(&p, ContinuationSettings::new((0.3 * wn, 1.7 * wn)))
        .unwrap()
        .run()
        .unwrap();
    assert_eq!(b.stop, Stop::RangeEnd, "{:?}", b.diagnosis);
    let ns: Vec<_> = b
        .bifurcations
        .iter()
        .filter(|f| f.kind == BifurcationKind::NeimarkSacker)
        .collect();
    assert_eq!(ns.len(), 1, "{:?}", b.bifurcations);
    let ns = ns[0];
    let (pa, pb) = (&b.points[ns.after], &b.points[ns.after + 1]);
    let outside = |pt: &BranchPoint| -> Vec<C64> {
        pt.multipliers
            .iter()
            .filter(|m| m.norm() > 1.0 + 1e-6)
            .copied()
            .collect()
    };
    let (out_a, out_b) = (outside(pa), outside(pb));
    let (mu_a, mu_b) = (
        complex_critical(&pa.multipliers),
        complex_critical(&pb.multipliers),
    );
    let mu_ns = C64::new(ns.multiplier.0, ns.multiplier.1.abs());
    let phi_ns = mu_ns.arg() / TAU;
    eprintln!(
        "NS at {:.6} rad/s (η = {:.6}), μ = {:.6} (|μ| − 1 = {:.1e}, θ/2π = {phi_ns:.6}); either side: {:.4} rad/s |μ| {:.6} θ/2π {:.5} ({} outside), {:.4} rad/s |μ| {:.6} θ/2π {:.5} ({} outside)",
        ns.lambda,
        ns.lambda / wn,
        mu_ns,
        mu_ns.norm() - 1.0,
        pa.lambda,
        mu_a.norm(),
        mu_a.arg() / TAU,
        out_a.len(),
        pb.lambda,
        mu_b.norm(),
        mu_b.arg() / TAU,
        out_b.len()
    );
    assert!(pa.multipliers.len() == 4 && pb.multipliers.len() == 4);
    assert!(
        out_a.is_empty() && pa.stable == Some(true),
        "before: {:?}",
        pa.multipliers
    );
    assert_eq!(out_b.len(), 2, "after: {:?}", pb.multipliers);
    assert!(
        out_b.iter().all(|m| m.im.abs() > 1e-3) && (out_b[0] - out_b[1].conj()).norm() < 1e-9,
        "after: not a complex pair outside: {:?}",
        pb.multipliers
    );
    assert!(pb.lambda > pa.lambda, "the unstable side is below the NS");
    assert!((mu_ns.norm() - 1.0).abs() < 1e-6, "|μ| = {}", mu_ns.norm());

    // the closed form of the full rub's linearisation
    let (lo, hi) = (pa.lambda / wn, pb.lambda / wn);
    let (d_lo, d_hi) = (hurwitz(lo).0, hurwitz(hi).0);
    assert!(d_lo > 0.0 && d_hi < 0.0, "Hurwitz Δ₃ {d_lo:e} … {d_hi:e}");
    let (mut l, mut h) = (lo, hi);
    for _ in 0..100 {
        let mid = 0.5 * (l + h);
        if hurwitz(mid).0 > 0.0 {
            l = mid;
        } else {
            h = mid;
        }
    }
    let eta_cf = 0.5 * (l + h);
    let nu = hurwitz(eta_cf).1;
    let phi_cf = (nu / eta_cf).fract();
    let phi_cf = phi_cf.min(1.0 - phi_cf);
    let a1 = cos_index(1) * p.nl.len();
    let r_ns = (ns.z[a1].powi(2) + ns.z[a1 + p.nl.len()].powi(2)).sqrt() / CLR;
    let r_cf = full_rub_radius(ns.lambda / wn);
    eprintln!(
        "closed form: NS at {:.6} rad/s (HB off by {:.1e} relative), ν = {nu:.6} ω_n, θ/2π = {phi_cf:.6} (HB off by {:.1e}); radius {r_cf:.8} c (HB {r_ns:.8})",
        eta_cf * wn,
        common::rel(ns.lambda, eta_cf * wn),
        (phi_ns - phi_cf).abs()
    );
    assert!(common::rel(ns.lambda, eta_cf * wn) < 1e-5);
    assert!((phi_ns - phi_cf).abs() < 1e-5);
    assert!(common::rel(r_ns, r_cf) < 1e-6);
    let hb_time = t_start.elapsed().as_secs_f64();

    // transients either side: 7000 revolutions discarded, 1900 recorded
    let (settle, record) = (7000, 1900);
    let after = run_past(&p, (&sys, y, z), ns.lambda * 1.005, settle, record);
    let before = run_past(&p, (&sys, y, z), ns.lambda * 0.995, settle, record);
    for (what, r) in [
        ("past the NS (+0.5 %)", &after),
        ("before it (−0.5 %)", &before),
    ] {
        eprintln!(
            "{what}: f1 = {:.4} Hz, bin {:.4} Hz, HB orbit |μ| {:.6} θ/2π {:.5}; {} steps, {:.2} s, in contact {:.4} of the time; peaks {}",
            r.f1,
            r.df,
            r.mu_hb.norm(),
            r.mu_hb.arg() / TAU,
            r.steps,
            r.seconds,
            r.contact_fraction,
            r.peaks
                .iter()
                .map(|(f, a)| format!("{f:.4} Hz ({:.5} f1, {:.2e} c)", f / r.f1, a / CLR))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    // past it: two incommensurate lines
    let r = &after;
    assert!(r.mu_hb.norm() > 1.0, "the orbit past the NS is stable");
    let (f_top, a_top) = r.peaks[0];
    assert!(
        (f_top - r.f1).abs() < 0.5 * r.df,
        "strongest line {f_top} Hz"
    );
    let (f2, a2) = r.second.expect("no second line past the NS");
    assert!(
        a2 >= 1e-2 * a_top,
        "second line {f2} Hz at {:.1e} of 1×",
        a2 / a_top
    );
    let settled = (r.halves.1 - r.halves.0).abs() / r.halves.1;
    eprintln!(
        "second line over the record's halves {:.4} c, {:.4} c (change {settled:.1e})",
        r.halves.0 / CLR,
        r.halves.1 / CLR
    );
    assert!(settled < 2e-2, "the torus has not settled: {:?}", r.halves);
    let (mut near_q, mut near) = ((0.0, 0), f64::INFINITY);
    for q in 1..=10u32 {
        let pq = (f2 / r.f1 * q as f64).round() / q as f64;
        let d = (f2 - pq * r.f1).abs();
        if d < near {
            (near_q, near) = ((pq * q as f64, q), d);
        }
    }
    let per = detect_period(&r.section, 10, 1e-2, r.pp);
    let mism = (1..=10)
        .map(|q| whirl::signal::period_mismatch(&r.section, q) / r.pp)
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "second line {f2:.4} Hz = {:.5} f1 ({:.3} of 1×); nearest p/q (q ≤ 10) {}/{} off by {near:.3} Hz = {:.1} bins; section {} revolutions, spread {:.3} c, {per:?}, smallest mismatch over 1…10 revolutions {mism:.2e} of y's peak-to-peak",
        f2 / r.f1,
        a2 / a_top,
        near_q.0,
        near_q.1,
        near / r.df,
        r.section.len(),
        spread(&r.section) / CLR
    );
    assert!(
        near > 3.0 * r.df,
        "{f2} Hz is {}/{} × f1 to {near} Hz",
        near_q.0,
        near_q.1
    );
    assert_eq!(per, Periodicity::Unresolved);
    // the NS multiplier's prediction: (n ± θ/2π)·f_NS
    let f_ns = ns.lambda / TAU;
    let (pred, n_pred, s_pred) = (0..=4)
        .flat_map(|n| [1.0, -1.0].map(|s| ((n as f64 + s * phi_ns) * f_ns, n, s)))
        .filter(|x| x.0 > 0.0)
        .min_by(|a, b| (a.0 - f2).abs().total_cmp(&(b.0 - f2).abs()))
        .unwrap();
    let phi_run = r.mu_hb.arg() / TAU;
    let lin_run = (n_pred as f64 + s_pred * phi_run) * r.f1;
    eprintln!(
        "predicted from the NS multiplier: ({n_pred} {} θ/2π)·f_NS = {pred:.4} Hz, off by {:.4} Hz = {:.2} bins (the linearisation at the run's speed: {lin_run:.4} Hz, off by {:.4} Hz)",
        if s_pred > 0.0 { "+" } else { "−" },
        f2 - pred,
        (f2 - pred).abs() / r.df,
        f2 - lin_run
    );
    assert!((f2 - pred).abs() <= 3.0 * r.df, "f2 {f2} Hz vs {pred} Hz");

    // before it: the periodic orbit, one line family
    let r = &before;
    assert!(r.mu_hb.norm() < 1.0);
    assert!((r.peaks[0].0 - r.f1).abs() < 0.5 * r.df);
    let stray: Vec<_> = r
        .peaks
        .iter()
        .filter(|&&(f, a)| {
            a >= 1e-3 * r.peaks[0].1 && (f - (f / r.f1).round() * r.f1).abs() > 2.0 * r.df
        })
        .collect();
    assert!(
        stray.is_empty(),
        "lines off the harmonics before the NS: {stray:?}"
    );
    let per = detect_period(&r.section, 10, 1e-2, r.pp);
    let dev = r
        .section
        .iter()
        .map(|v| (v - r.y_hb).abs())
        .fold(0.0f64, f64::max)
        / CLR;
    eprintln!(
        "before: section {per:?}, spread {:.2e} c, largest distance to the HB orbit's y {dev:.2e} c",
        spread(&r.section) / CLR
    );
    assert_eq!(per, Periodicity::Period(1));
    assert!(dev < 1e-3, "{dev} clearances from the HB orbit");
    eprintln!(
        "HB {hb_time:.2} s, the whole test {:.1} s",
        t_start.elapsed().as_secs_f64()
    );
}
