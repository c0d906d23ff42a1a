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

/// An isotropic body (ky = kz) has one repeated frequency: raising ky
/// splits it, the y mode rising with (∂f/∂ky)·ky/f = ½, the z mode not at
/// all — the derivatives for an increase, the lower frequency the lower
/// one ([0, ½]) — while the mass moves both by −½. The reduced problem
/// gives them to 1e-9 (closed form), the one-sided differences
/// (Richardson-extrapolated) to 1e-6.
#[test]
fn a_repeated_frequency_splits_as_the_closed_form_says() {
    let model = Model::from_toml_str(
        "[[body]]\nname = \"disc\"\nmass = 2.0\nky = 8.0e4\nkz = 8.0e4\n\n[speed]\nrad_s = 0.0\n",
        "iso.toml",
    )
    .unwrap();
    let params = vec!["body[0].ky".to_string(), "body[0].mass".to_string()];
    let a = frequency_sensitivities(&model, &params, 0.0, 2).unwrap();
    let b = frequency_sensitivities_fd(&model, &params, 0.0, 2).unwrap();
    assert_eq!(a.repeated, vec![true, true]);
    let expect = [[0.0, -0.5], [0.5, -0.5]];
    for ((ra, rb), e) in a.normalised().iter().zip(b.normalised()).zip(expect) {
        eprintln!("{ra:?} {rb:?}");
        for ((x, y), z) in ra.iter().zip(&rb).zip(e) {
            assert!((x - z).abs() <= 1e-9, "{ra:?}");
            assert!((y - z).abs() <= 1e-6, "{rb:?}");
        }
    }
}

/// Every shipped example: the closed form against the differences (1e-6
/// of each mode's largest normalised sensitivity, that largest taken as at
/// least 1e-3: the differences' own floor is the eigenvalues' round-off,
/// ~10⁻¹³ of a frequency, over their step 10⁻⁴, 10⁻⁹ in normalised units,
/// so a mode the fields barely move — 4e-5 for a bearing of the engine's
/// casing — cannot be checked to 1e-6 of itself) at rest, for the lowest
/// 4 modes and up to four of the fields it has among a bearing's
/// stiffnesses, a disk's or a body's mass, a body's stiffness, a shaft
/// section's diameter, a DOF's stiffness and a link's stiffness. Not a
/// bearing of 1e11 N/m or more: such a bearing pins the shaft (the
/// Jeffcott ring's 1e13 N/m), its true sensitivity ~k_shaft/k_bearing is
/// below the eigenvalues' round-off on a system that stiff (~1e-16 ×
/// 1e8), and the differences return that round-off over their step
/// (6.8e-6 of the ring's largest, the closed form 1e-27).
#[test]
fn analytic_sensitivities_match_differences_on_every_example() {
    const PINNED: f64 = 1e11;
    let candidates = [
        "bearing[0].kyy",
        "bearing[0].kzz",
        "disk[0].mass",
        "body[0].mass",
        "body[0].ky",
        "rotor[0].section[0].outer_diameter",
        "dof[0].stiffness",
        "link[0].kyy",
    ];
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut files = Vec::new();
    let mut stack = vec![root];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "toml") {
                files.push(p);
            }
        }
    }
    files.sort();
    let (mut checked, mut skipped) = (0, Vec::new());
    for f in &files {
        // a fragment others include (an excitation alone) is not a model
        let model = match Model::from_file(f) {
            Ok(m) => m,
            Err(e) => {
                assert!(
                    e.to_string().contains("has no [[rotor]]"),
                    "{}: {e}",
                    f.display()
                );
                skipped.push(format!("{}: a fragment", f.display()));
                continue;
            }
        };
        let params: Vec<String> = candidates
            .iter()
            .filter(|c| {
                whirl::model::path::get_number(&model, c)
                    .is_some_and(|v| v != 0.0 && !(c.starts_with("bearing") && v >= PINNED))
            })
            .take(4)
            .map(|c| c.to_string())
            .collect();
        assert!(!params.is_empty(), "{}: no candidate field", f.display());
        let a = frequency_sensitivities(&model, &params, 0.0, 4)
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let b = frequency_sensitivities_fd(&model, &params, 0.0, 4)
            .unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        // a body held only by a nonlinear ball bearing has no linear mode
        if a.frequencies_hz.is_empty() {
            assert!(!model.ball_bearings.is_empty(), "{}: no modes", f.display());
            skipped.push(format!(
                "{}: no linear mode (a ball bearing holds it)",
                f.display()
            ));
            continue;
        }
        let mut worst = 0.0f64;
        for (ra, rb) in a.normalised().iter().zip(b.normalised()) {
            let top = ra.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let off = ra
                .iter()
                .zip(&rb)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
                / top.max(1e-3);
            assert!(off <= 1e-6, "{}: {ra:?} vs {rb:?}", f.display());
            worst = worst.max(off);
        }
        eprintln!(
            "{}: {params:?}, {} modes ({} repeated), worst {worst:.1e}",
            f.display(),
            a.frequencies_hz.len(),
            a.repeated.iter().filter(|r| **r).count()
        );
        checked += 1;
    }
    eprintln!("skipped: {skipped:#?}");
    assert_eq!(checked + skipped.len(), files.len());
    assert!(checked >= 50, "{checked} of {} checked", files.len());
}

/// A lumped isotropic Jeffcott rotor (no gyroscopic splitting) has its
/// forward and backward critical speeds at one speed, of one repeated
/// frequency: not differentiable, so NaN and flagged, by both methods.
#[test]
fn a_repeated_critical_speed_is_flagged_not_differentiated() {
    use whirl::solve::sensitivity::{
        critical_speed_sensitivities, critical_speed_sensitivities_fd,
    };
    let model = Model::from_file(&common::example("hb/jeffcott_ring_lumped.toml")).unwrap();
    let params = vec!["body[0].ky".to_string()];
    let grid: Vec<f64> = (0..=50).map(|i| 100.0 * i as f64).collect();
    for s in [
        critical_speed_sensitivities(&model, &params, &grid, 2, 1.0).unwrap(),
        critical_speed_sensitivities_fd(&model, &params, &grid, 2, 1.0).unwrap(),
    ] {
        assert_eq!(s.critical.len(), 2, "{:?}", s.critical);
        assert_eq!(s.repeated, vec![true, true]);
        assert!(s.d.iter().flatten().all(|v| v.is_nan()), "{:?}", s.d);
        // where the damped frequency ω_n√(1 − ζ²) meets the spin:
        // ω_n = √(8e4/2) = 200 rad/s, ζ = 80/(2√(8e4·2)) = 0.1 (1e-9: the
        // crossing is refined to 1e-10)
        let wd = whirl::rad_s_to_rpm(200.0 * (1.0f64 - 0.01).sqrt());
        assert!((s.critical[0].speed_rpm - wd).abs() <= 1e-9 * wd);
    }
}
