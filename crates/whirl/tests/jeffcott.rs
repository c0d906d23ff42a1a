//! Jeffcott limit of the FE unbalance response (issue 2 acceptance): a disk at
//! mid-span of a light Euler–Bernoulli shaft on very stiff bearings, damped by
//! a viscous damper at the disk, against the closed form
//! |r|/e = η²/√((1−η²)² + (2ζη)²), phase lag atan2(2ζη, 1−η²),
//! with k = 48EI/L³, ω_n = √(k/m), ζ = c/(2√(km)), e = (m e)/m.
//! Model error sources and their size: shaft mass (density 1 kg/m³: 1e-5 of
//! the disk), bearing flexibility (1e13 N/m vs k ≈ 1e4: 1e-9), gyroscopics
//! (zero slope at mid-span in the symmetric mode). Tolerance 0.5 % as the issue asks.

use crate::common::system_from_str;
use std::f64::consts::PI;
use whirl::solve::unbalance::unbalance_response;

#[test]
fn unbalance_response_matches_jeffcott_closed_form() {
    let (l, d, e_mod, m, me): (f64, f64, f64, f64, f64) = (0.6, 0.012, 2.1e11, 5.0, 5.0e-5);
    let i = PI * d.powi(4) / 64.0;
    let k = 48.0 * e_mod * i / l.powi(3);
    let wn = (k / m).sqrt();
    for zeta in [0.02, 0.1, 0.3] {
        let c = 2.0 * zeta * (k * m).sqrt();
        let src = format!(
            r#"
[[material]]
name = "light"
density = 1.0
youngs_modulus = {e_mod}
poisson_ratio = 0.3
[[rotor]]
material = "light"
shear_deformation = false
[[rotor.section]]
length = {l}
outer_diameter = {d}
n_elements = 8
[[disk]]
node = 5
mass = {m}
diametral_inertia = 0.02
polar_inertia = 0.04
[[bearing]]
node = 1
kyy = 1e13
kzz = 1e13
[[bearing]]
node = 9
kyy = 1e13
kzz = 1e13
[[link]]
node = 5
cyy = {c}
czz = {c}
[[unbalance]]
node = 5
magnitude = {me}
"#
        );
        let sys = system_from_str(&src);
        let etas: Vec<f64> = (0..=56).map(|j| 0.2 + 0.05 * j as f64).collect();
        let rpm: Vec<f64> = etas.iter().map(|eta| eta * wn * 30.0 / PI).collect();
        let r = unbalance_response(&sys, &rpm, &[(0, 5)]).unwrap();
        let ecc = me / m;
        for (k_, &eta) in etas.iter().enumerate() {
            let exact = eta * eta / ((1.0 - eta * eta).powi(2) + (2.0 * zeta * eta).powi(2)).sqrt();
            let lag = (2.0 * zeta * eta).atan2(1.0 - eta * eta);
            let (y, z) = (r.nodes[0].y[k_], r.nodes[0].z[k_]);
            for amp in [y.norm(), z.norm()] {
                let got = amp / ecc;
                assert!(
                    (got - exact).abs() <= 5e-3 * exact,
                    "ζ={zeta} η={eta}: {got} vs {exact}"
                );
            }
            // y(t) = |Y| cos(Ωt + arg Y) lags the unbalance (at angle Ωt) by `lag`;
            // z lags it by the same angle from sin(Ωt): arg Z = −lag − π/2.
            let dy = (y.arg() + lag + PI).rem_euclid(2.0 * PI) - PI;
            let dz = (z.arg() + lag + PI / 2.0 + PI).rem_euclid(2.0 * PI) - PI;
            assert!(
                dy.abs() <= 5e-3 * lag.max(0.05),
                "ζ={zeta} η={eta}: phase {} vs {}",
                -y.arg(),
                lag
            );
            assert!(
                dz.abs() <= 5e-3 * lag.max(0.05),
                "ζ={zeta} η={eta}: z phase"
            );
        }
    }
}
