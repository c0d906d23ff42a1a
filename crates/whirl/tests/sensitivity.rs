//! Sensitivities of natural frequencies to model fields
//! (`whirl::solve::sensitivity`).

use super::common;
use whirl::model::Model;
use whirl::solve::sensitivity::{frequency_sensitivities, frequency_sensitivities_fd};

/// A body of mass m on springs k: f = √(k/m)/2π, so (∂f/∂k)·k/f = ½ and
/// (∂f/∂m)·m/f = −½ exactly, for both of its modes (y and z); a damper
/// c moves the undamped-equivalent |λ| = √(k/m) not at all. The closed
/// form to 1e-9 (the matrices' differences are exact for k and m, which
/// enter linearly; what is left is the eigen-solver's round-off).
#[test]
fn a_mass_on_springs_has_the_closed_form_sensitivities() {
    let model = Model::from_toml_str(
        r#"
[[body]]
name = "disc"
mass = 2.0
ky = 8.0e4
kz = 3.0e4
cy = 40.0
cz = 40.0

[speed]
rad_s = 0.0
"#,
        "body.toml",
    )
    .unwrap();
    let params: Vec<String> = ["body[0].ky", "body[0].kz", "body[0].mass", "body[0].cy"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let s = frequency_sensitivities(&model, &params, 0.0, 2).unwrap();
    let n = s.normalised();
    eprintln!("{:?} Hz: {n:?}", s.frequencies_hz);
    // mode 1 is z (3e4), mode 2 is y (8e4)
    let expect = [[0.0, 0.5, -0.5, 0.0], [0.5, 0.0, -0.5, 0.0]];
    for (row, e) in n.iter().zip(&expect) {
        for (a, b) in row.iter().zip(e) {
            assert!((a - b).abs() <= 1e-9, "{row:?} vs {e:?}");
        }
    }
}

/// The closed-form eigenvalue derivatives against central differences of
/// the frequencies themselves (each mode followed by its shape) on paper
/// 001's two-disk FE rotor (`examples/two_disk_rotor.toml`), at rest and
/// at 3000 rpm (gyroscopic splitting, so the left and right eigenvectors
/// differ): bearing stiffnesses and damping, a shaft section's diameter
/// (which enters the element matrices nonlinearly), a disk's mass and
/// polar inertia, the lowest 6 modes. Normalised sensitivities agree to
/// 1e-6 of the mode's largest one, the issue's bound: the differences of
/// the frequencies err by ~(10⁻⁴)² in truncation and ~10⁻¹³/10⁻⁴ in
/// round-off, the matrices' differences by far less.
#[test]
fn analytic_frequency_sensitivities_match_central_differences() {
    let model = Model::from_file(&common::example("two_disk_rotor.toml")).unwrap();
    let params: Vec<String> = [
        "bearing[0].kyy",
        "bearing[1].kzz",
        "bearing[0].cyy",
        "rotor[0].section[1].outer_diameter",
        "disk[0].mass",
        "disk[1].polar_inertia",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for speed in [0.0, whirl::rpm_to_rad_s(3000.0)] {
        let a = frequency_sensitivities(&model, &params, speed, 6).unwrap();
        let b = frequency_sensitivities_fd(&model, &params, speed, 6).unwrap();
        assert_eq!(a.frequencies_hz, b.frequencies_hz);
        for (i, (ra, rb)) in a.normalised().iter().zip(b.normalised()).enumerate() {
            let top = ra.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let worst = ra
                .iter()
                .zip(&rb)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
                / top;
            eprintln!(
                "{speed:.1} rad/s, mode {i} ({:.3} Hz): {ra:.6?}, off by {worst:.1e}",
                a.frequencies_hz[i]
            );
            assert!(worst <= 1e-6, "mode {i}: {ra:?} vs {rb:?}");
        }
    }
}

/// The critical speeds' sensitivities in closed form
/// (dΩ_c/dp = Im ∂λ/∂p / (1 − Im ∂λ/∂Ω)) against central differences of
/// the critical speeds themselves (a Campbell diagram at p ± h, each
/// critical speed refined to 1e-10 of its speed) on the two-disk rotor's
/// forward and backward criticals below 8000 rpm (paper 001's 1680 and
/// 6450 rpm among them), the same fields as above.
#[test]
fn critical_speed_sensitivities_match_central_differences() {
    use whirl::solve::sensitivity::{
        critical_speed_sensitivities, critical_speed_sensitivities_fd,
    };
    let model = Model::from_file(&common::example("two_disk_rotor.toml")).unwrap();
    let params: Vec<String> = [
        "bearing[0].kyy",
        "bearing[1].kzz",
        "rotor[0].section[1].outer_diameter",
        "disk[0].mass",
        "disk[1].polar_inertia",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let grid: Vec<f64> = (0..=80).map(|i| 100.0 * i as f64).collect();
    let a = critical_speed_sensitivities(&model, &params, &grid, 6, 1.0).unwrap();
    let b = critical_speed_sensitivities_fd(&model, &params, &grid, 6, 1.0).unwrap();
    assert!(a.critical.len() >= 4, "{:?}", a.critical);
    for (i, (ra, rb)) in a.normalised().iter().zip(b.normalised()).enumerate() {
        let top = ra.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = ra
            .iter()
            .zip(&rb)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / top;
        eprintln!(
            "critical {i} ({:.2} rpm, {:?}): {ra:.6?}, off by {worst:.1e}",
            a.critical[i].speed_rpm, a.critical[i].whirl
        );
        assert!(worst <= 1e-6, "critical {i}: {ra:?} vs {rb:?}");
    }
}
