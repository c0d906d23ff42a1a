//! Pinned–pinned uniform Timoshenko shaft against the closed-form frequency
//! equation (issue 2 acceptance):
//! ρ²AI ω⁴ − ω²[ρA(EIk² + κGA) + ρIκGAk²] + κGA·EI k⁴ = 0, k = nπ/L,
//! and, spinning at Ω, the same equation with the rotary-inertia terms ρIω²
//! replaced by ρIω(ω ∓ 2Ω) (forward −, backward +). The closed-form roots are
//! computed here by bisection, independently of the FE code.

use crate::common::{rel, system_from_str};
use std::f64::consts::PI;
use whirl::solve::modal::Whirl;

const L: f64 = 1.0;
const D: f64 = 0.05;
const E: f64 = 211e9;
const G: f64 = 81.2e9;
const RHO: f64 = 7810.0;

fn shaft(n_el: usize, shear: bool, g: f64) -> String {
    shaft_d(n_el, shear, g, D)
}

fn shaft_d(n_el: usize, shear: bool, g: f64, d: f64) -> String {
    format!(
        r#"
[[material]]
name = "s"
density = {RHO}
youngs_modulus = {E}
shear_modulus = {g}
[[rotor]]
material = "s"
shear_deformation = {shear}
[[rotor.section]]
length = {L}
outer_diameter = {d}
n_elements = {n_el}
[[bearing]]
node = 1
kyy = 1e13
kzz = 1e13
[[bearing]]
node = {last}
kyy = 1e13
kzz = 1e13
"#,
        last = n_el + 1
    )
}

/// Closed-form root (Hz) for mode n; `s` = +1 forward, −1 backward, 0 at rest.
fn closed_form(n: usize, omega: f64, s: f64, kgas: f64) -> f64 {
    let a = PI * D * D / 4.0;
    let i = PI * D.powi(4) / 64.0;
    let k = n as f64 * PI / L;
    let f = |w: f64| {
        let rw = w * (w - s * 2.0 * omega);
        RHO * a * w * w * RHO * i * rw
            - (RHO * a * (E * i * k * k + kgas) * w * w + RHO * i * kgas * k * k * rw)
            + kgas * E * i * k.powi(4)
    };
    // bracket the lowest root above 1 rad/s by scanning
    let hi = k * k * (E * i / (RHO * a)).sqrt() * 1.5;
    let steps = 200_000;
    let mut x0 = 1.0;
    let mut f0 = f(x0);
    for j in 1..=steps {
        let x1 = 1.0 + (hi - 1.0) * j as f64 / steps as f64;
        let f1 = f(x1);
        if f0 * f1 <= 0.0 {
            let (mut lo, mut up) = (x0, x1);
            for _ in 0..200 {
                let mid = 0.5 * (lo + up);
                if f(lo) * f(mid) <= 0.0 {
                    up = mid
                } else {
                    lo = mid
                }
            }
            return 0.5 * (lo + up) / (2.0 * PI);
        }
        x0 = x1;
        f0 = f1;
    }
    panic!("no root")
}

fn kappa_ga() -> f64 {
    let nu = E / (2.0 * G) - 1.0;
    let kappa = 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu); // Cowper, solid section
    kappa * G * PI * D * D / 4.0
}

#[test]
fn closed_form_reproduces_issue_numbers() {
    // the issue quotes 101.75, 403.39, 894.67 Hz and 102.52 / 100.99 Hz at 30 000 rpm
    let k = kappa_ga();
    assert!(rel(closed_form(1, 0.0, 0.0, k), 101.75) < 1e-4);
    assert!(rel(closed_form(2, 0.0, 0.0, k), 403.39) < 1e-4);
    assert!(rel(closed_form(3, 0.0, 0.0, k), 894.67) < 1e-4);
    let w = 30000.0 * PI / 30.0;
    assert!(rel(closed_form(1, w, 1.0, k), 102.52) < 1e-4);
    assert!(rel(closed_form(1, w, -1.0, k), 100.99) < 1e-4);
}

#[test]
fn pinned_pinned_timoshenko_frequencies_within_0p1_percent() {
    let sys = system_from_str(&shaft(40, true, G));
    let res = whirl::solve::modal::modes(&sys, 0.0, 6).unwrap();
    let k = kappa_ga();
    for n in 1..=3 {
        let exact = closed_form(n, 0.0, 0.0, k);
        // two degenerate modes (y and z planes) per n
        for m in &res.modes[2 * (n - 1)..2 * n] {
            let e = rel(m.natural_frequency_hz, exact);
            assert!(
                e < 1e-3,
                "mode {n}: {} Hz vs {exact} Hz ({e:.2e})",
                m.natural_frequency_hz
            );
        }
    }
}

#[test]
fn pinned_pinned_gyroscopic_split_at_30000_rpm() {
    let sys = system_from_str(&shaft(40, true, G));
    let w = whirl::rpm_to_rad_s(30000.0);
    let res = whirl::solve::modal::modes(&sys, w, 2).unwrap();
    let k = kappa_ga();
    let fwd = res
        .modes
        .iter()
        .find(|m| m.whirl == Whirl::Forward)
        .expect("forward mode");
    let bwd = res
        .modes
        .iter()
        .find(|m| m.whirl == Whirl::Backward)
        .expect("backward mode");
    let (ef, eb) = (closed_form(1, w, 1.0, k), closed_form(1, w, -1.0, k));
    assert!(
        rel(fwd.natural_frequency_hz, ef) < 1e-3,
        "forward {} vs {ef}",
        fwd.natural_frequency_hz
    );
    assert!(
        rel(bwd.natural_frequency_hz, eb) < 1e-3,
        "backward {} vs {eb}",
        bwd.natural_frequency_hz
    );
    assert!(fwd.natural_frequency_hz > bwd.natural_frequency_hz);
}

#[test]
fn euler_bernoulli_limit() {
    // Φ = 0 (shear deformation off: the κGA → ∞ limit of the same element).
    // With rotary inertia kept, the closed form's κGA → ∞ limit is the
    // Rayleigh beam ω² = EIk⁴/(ρA + ρIk²); for a slender shaft (d = 5 mm,
    // ρIk²/ρA < 1.4e-4 for n ≤ 3) it is (nπ/L)²√(EI/ρA) within 0.1 %.
    // (A huge G with shear on is not this limit: Cowper's κ depends on
    // ν = E/2G − 1, which tends to −1 and drives κ → 0.)
    for d in [D, 0.005] {
        let sys = system_from_str(&shaft_d(40, false, G, d));
        let res = whirl::solve::modal::modes(&sys, 0.0, 6).unwrap();
        let a = PI * d * d / 4.0;
        let i = PI * d.powi(4) / 64.0;
        for n in 1..=3 {
            let k = n as f64 * PI / L;
            let rayleigh_beam =
                (E * i * k.powi(4) / (RHO * a + RHO * i * k * k)).sqrt() / (2.0 * PI);
            let bernoulli = k * k * (E * i / (RHO * a)).sqrt() / (2.0 * PI);
            for m in &res.modes[2 * (n - 1)..2 * n] {
                let f = m.natural_frequency_hz;
                assert!(
                    rel(f, rayleigh_beam) < 1e-4,
                    "d={d} n={n}: {f} vs {rayleigh_beam}"
                );
                if d < 0.01 {
                    assert!(rel(f, bernoulli) < 1e-3, "d={d} n={n}: {f} vs {bernoulli}");
                }
            }
        }
    }
}

/// Pinned–pinned Rayleigh beam (Euler–Bernoulli with rotary inertia) under
/// an axial force P (issue 7, axial preload): the sine modes stay exact and
/// ω² = k²(EIk² + P)/(ρA + ρIk²), k = nπ/L; tension raises the frequency,
/// compression lowers it, to zero at the Euler load P_cr = EIπ²/L².
#[test]
fn axial_preload_matches_the_pinned_pinned_closed_form() {
    let a = PI * D * D / 4.0;
    let i = PI * D.powi(4) / 64.0;
    let p_cr = E * i * PI * PI / (L * L);
    for (factor, n_el) in [(0.5, 20), (-0.5, 20), (-0.9, 24), (2.0, 20)] {
        let p = factor * p_cr;
        let src = shaft_d(n_el, false, G, D).replace(
            &format!("n_elements = {n_el}"),
            &format!("n_elements = {n_el}\naxial_force = {p}"),
        );
        let sys = system_from_str(&src);
        let modes = whirl::solve::modal::modes(&sys, 0.0, 4).unwrap();
        for n in 1..=2 {
            let k = n as f64 * PI / L;
            let w = (k * k * (E * i * k * k + p) / (RHO * a + RHO * i * k * k)).sqrt();
            let f_exact = w / (2.0 * PI);
            // modes come in pairs (y and z planes)
            let f = modes.modes[2 * (n - 1)].natural_frequency_hz;
            // 20 cubic elements: discretization error ~1e-7 for these modes;
            // 1e-5 leaves room for the modal solver's own tolerance
            assert!(
                rel(f, f_exact) < 1e-5,
                "P = {factor} P_cr, mode {n}: {f} vs {f_exact}"
            );
        }
    }
}
