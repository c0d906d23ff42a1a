//! Lumped and assumed-mode models (issue 7): paper 002's rotor–casing system
//! and the absorber through the shipped validation cases, and what is not a
//! numeric comparison — DOF labels, the linear references of the nonlinear
//! supports, input errors.

use crate::common::{assert_case, example, system_from_str};
use whirl::model::Model;

#[test]
fn paper002_linear_resonance_at_149_rad_s() {
    assert_case("paper002_linear_resonance");
}

#[test]
fn paper002_geometric_nonlinearity_moves_the_resonance_to_160_rad_s() {
    assert_case("paper002_geometric_nonlinearity");
}

#[test]
fn paper002_pedestal_looseness_resonance_152_rad_s_peak_5_87_mm() {
    assert_case("paper002_pedestal_looseness");
}

#[test]
fn paper002_absorber_halves_the_resonant_peak() {
    assert_case("paper002_absorber");
}

#[test]
fn paper002_blades_rub_only_at_the_reduced_gap() {
    assert_case("paper002_rub");
}

#[test]
fn paper002_adaptive_and_rk4_at_the_paper_step_agree() {
    assert_case("paper002_rk4_crosscheck");
}

#[test]
fn paper002_rub_branch_at_the_paper_step_and_a_finer_one() {
    assert_case("paper002_rub_branches");
}

#[test]
fn paper002_energy_balance_closes() {
    assert_case("paper002_energy");
}

#[test]
fn paper000_model_frequencies_and_derivation() {
    assert_case("paper000_model");
}

#[test]
fn paper000_gap_thresholds() {
    assert_case("paper000_thresholds");
}

#[test]
fn paper000_transient_touches_the_casing_with_87_not_80_g_mm() {
    assert_case("paper000_rub");
}

#[test]
fn paper004_rig_lateral_modes_match_the_cantilever_tip_model() {
    assert_case("paper004_rig_modes");
}

#[test]
fn sommerfeld_capture_below_resonance_and_passage() {
    assert_case("sommerfeld_capture");
}

#[test]
fn paper004_backup_bearing_cases_dry_greased_pins() {
    assert_case("paper004_backup");
}

#[test]
fn spin_sticks_and_slips_by_paper004_eq20_at_the_closed_form_times() {
    assert_case("spin_stick");
}

#[test]
fn absorber_slide_and_momentum() {
    assert_case("absorber_steady_slide");
    assert_case("absorber_momentum");
}

#[test]
fn every_dof_label_of_the_system_is_a_label_of_the_model_and_back() {
    let m = Model::from_file(&example("rotor_casing_nes/absorber.toml")).unwrap();
    let sys = whirl::build_system(&m).unwrap();
    for d in 0..sys.n() {
        let l = sys.dofs.label(d);
        assert!(m.has_dof_label(&l), "{l}");
        assert_eq!(sys.dofs.find(&l), Some(d));
    }
    for bad in ["disc.x", "pedestal.z", "rotor.n1.y", "casing", ""] {
        assert!(!m.has_dof_label(bad), "{bad}");
    }
    // an FE model's node labels too
    let fe = Model::from_file(&example("two_disk_rotor.toml")).unwrap();
    let fs = whirl::build_system(&fe).unwrap();
    for d in (0..fs.n()).step_by(7) {
        assert!(fe.has_dof_label(&fs.dofs.label(d)));
        assert_eq!(fs.dofs.find(&fs.dofs.label(d)), Some(d));
    }
}

#[test]
fn the_linear_analyses_see_the_shaft_k_l_and_the_locked_pedestal() {
    // paper 002 without the cubic term: horizontal mode √(k_L/M), vertical
    // with the locked pedestal in series (k_L k_p2/(k_L + k_p2)), both well
    // below the pedestal's own mode; the modal analysis of the lumped model
    let m = Model::from_file(&example("rotor_casing_nes/looseness.toml")).unwrap();
    let sys = whirl::build_system(&m).unwrap();
    let res = whirl::solve::modal::modes(&sys, 0.0, 3).unwrap();
    let kl: f64 = 1_968_608.922_508_851_6;
    let mass: f64 = 87.542;
    let kv = kl * 2.2e8 / (kl + 2.2e8);
    // two lowest: ≈ √(kv/M) (vertical, with the pedestal) and √(kL/M)
    let w: Vec<f64> = res
        .modes
        .iter()
        .take(2)
        .map(|x| std::f64::consts::TAU * x.natural_frequency_hz)
        .collect();
    let exact = [(kv / mass).sqrt(), (kl / mass).sqrt()];
    for (a, b) in w.iter().zip(exact) {
        // the pedestal mass moves slightly with the vertical mode: 0.1 %
        assert!((a - b).abs() < 1e-3 * b, "{w:?} vs {exact:?}");
    }
}

#[test]
fn lumped_input_errors_name_the_field() {
    let base = r#"
[[body]]
name = "disc"
mass = 10.0
[[dof]]
name = "p"
mass = 1.0
"#;
    for (extra, field, reason) in [
        ("[[radial_spring]]\na = { body = \"disc\" }\nb = { z = \"q\" }\nstiffness = 1e6\n", "radial_spring[0].b.z", "no DOF labelled `q`"),
        ("[[radial_spring]]\na = { body = \"disc\" }\n", "radial_spring[0].stiffness", "needs the linear stiffness"),
        ("[[matrix]]\ndofs = [\"p\", \"disc.y\"]\nmass = [[1.0]]\n", "matrix[0].mass", "must be 2 × 2"),
        ("[[matrix]]\ndofs = [\"p\", \"disc.y\"]\ngyroscopic = [[0.0, 1.0], [1.0, 0.0]]\n", "matrix[0].gyroscopic[1][0]", "skew-symmetric"),
        ("[[matrix]]\ndofs = [\"p\", \"disc.y\"]\nspin_softening = [[0.0, 1.0], [0.5, 0.0]]\n", "matrix[0].spin_softening[1][0]", "symmetric"),
        ("[[matrix]]\ndofs = [\"p\", \"disc.y\"]\nspin_softening = [[0.0, 0.0], [0.0, nan]]\n", "matrix[0].spin_softening[1][1]", "finite"),
        ("[[looseness]]\ndof = \"p\"\ngap = -1e-3\nloose_stiffness = 1.0\nlocked_stiffness = 2.0\n", "looseness[0].gap", "≥ 0"),
        ("[[dof]]\nname = \"a.b\"\n", "dof[1].name", "no `.`"),
        ("[[absorber]]\nbody = \"disc\"\ndof = \"p\"\nmass = 0.0\nstiffness = 1.0\n", "absorber[0].mass", "> 0"),
    ] {
        let src = format!("{base}{extra}");
        let e = Model::from_toml_str(&src, "m.toml").unwrap_err();
        assert_eq!(e.field, field, "{extra}: {e}");
        assert!(e.reason.contains(reason), "{extra}: {e}");
    }
    // a lumped model needs no [[rotor]], and builds
    let sys = system_from_str(base);
    assert_eq!(sys.n(), 3);
}

/// A two-DOF isotropic rotor (mass m, support k, c) with a gyroscopic
/// coupling g and spin softening k2 given as `[[matrix]]` blocks, in
/// complex form s = y + iz: m s̈ + (c − igΩ) ṡ + (k − k2Ω²) s = m e Ω² e^{iΩt}.
mod spin_softening {
    use crate::common::system_from_str;
    use num_complex::Complex64 as C;
    use whirl::model::Model;
    use whirl::solve::problem::TransientProblem;

    const M: f64 = 2.0;
    const K: f64 = 8.0e4;
    const C_: f64 = 4.0;
    const G: f64 = 1.5;
    const K2: f64 = 1.2;
    const ME: f64 = 1e-4;

    fn toml(extra: &str) -> String {
        format!(
            r#"
[meta]
name = "spin softening"
[[body]]
name = "disc"
mass = {M}
ky = {K}
kz = {K}
cy = {C_}
cz = {C_}
[[matrix]]
dofs = ["disc.y", "disc.z"]
gyroscopic = [[0.0, {G}], [-{G}, 0.0]]
spin_softening = [[{K2}, 0.0], [0.0, {K2}]]
[[unbalance]]
body = "disc"
magnitude = {ME}
{extra}
"#
        )
    }

    /// Roots λ of m λ² + (c − igΩ) λ + (k − k2Ω²) = 0 and their conjugates
    /// (the real system's eigenvalues), as natural frequencies |λ|/2π, sorted.
    fn closed_form_hz(w: f64) -> Vec<f64> {
        let b = C::new(C_, -G * w);
        let c = C::new(K - K2 * w * w, 0.0);
        let disc = (b * b - 4.0 * M * c).sqrt();
        let mut f: Vec<f64> = [(-b + disc) / (2.0 * M), (-b - disc) / (2.0 * M)]
            .iter()
            .flat_map(|l| [l.norm(), l.norm()])
            .map(|x| x / std::f64::consts::TAU)
            .collect();
        f.sort_by(f64::total_cmp);
        f
    }

    /// Forward synchronous response |s| = m e Ω² / |k − k2Ω² − mΩ² + gΩ² + icΩ|.
    fn closed_form_amplitude(w: f64) -> f64 {
        ME * w * w / C::new(K - K2 * w * w - M * w * w + G * w * w, C_ * w).norm()
    }

    #[test]
    fn modal_frequencies_follow_the_closed_form() {
        let sys = system_from_str(&toml(""));
        for w in [0.0, 80.0, 160.0, 230.0] {
            let r = whirl::solve::modal::modes(&sys, w, 2).unwrap();
            let mut f: Vec<f64> = r.modes.iter().map(|m| m.natural_frequency_hz).collect();
            f.sort_by(f64::total_cmp);
            let cf = closed_form_hz(w);
            // each closed-form root appears once per conjugate pair
            let cf: Vec<f64> = cf.iter().step_by(2).copied().collect();
            assert_eq!(f.len(), cf.len(), "{w} rad/s: {f:?} vs {cf:?}");
            for (a, b) in f.iter().zip(&cf) {
                // eigenvalues of a 4×4 dense pencil: round-off level
                assert!((a - b).abs() <= 1e-9 * b, "{w} rad/s: {a} vs {b}");
            }
            let rd = whirl::solve::modal::modes_dense(&sys, w, 2).unwrap();
            let mut fd: Vec<f64> = rd.modes.iter().map(|m| m.natural_frequency_hz).collect();
            fd.sort_by(f64::total_cmp);
            for (a, b) in fd.iter().zip(&cf) {
                assert!((a - b).abs() <= 1e-9 * b, "dense, {w} rad/s: {a} vs {b}");
            }
        }
    }

    #[test]
    fn unbalance_response_follows_the_closed_form() {
        let sys = system_from_str(&toml(""));
        let y = sys.dofs.find("disc.y").unwrap();
        let mut s = whirl::solve::unbalance::UnbalanceSolver::new(&sys);
        for w in [50.0, 150.0, 190.0, 260.0] {
            let x = s.solve(w).unwrap()[y].norm();
            let cf = closed_form_amplitude(w);
            assert!((x - cf).abs() <= 1e-10 * cf, "{w} rad/s: {x} vs {cf}");
        }
    }

    /// The transient integrators at constant speed settle on the closed-form
    /// amplitude; a run-up closes its energy balance (the softening's work
    /// off the reference speed is booked as circulatory).
    #[test]
    fn transient_runs_see_the_softened_stiffness() {
        let w = 150.0;
        let cf = closed_form_amplitude(w);
        for solver in [
            "method = \"rk4\"\ndt = 2e-4",
            "method = \"dopri5\"\nrtol = 1e-9\natol = 1e-13\noutput_dt = 2e-4",
            "method = \"newmark\"\ndt = 1e-4",
        ] {
            // ζ = c/(2√(km)) = 0.005: 12 s are > 10 decay times of the transient
            let src = toml(&format!(
                "[speed]\nrad_s = {w}\n[solver]\n{solver}\nt_end = 12.0\nrecord_from = 11.0\n[[probe]]\ndof = \"disc.y\"\n[[probe]]\ndof = \"disc.z\"\n"
            ));
            let m = Model::from_toml_str(&src, "t.toml").unwrap();
            let sys = whirl::build_system(&m).unwrap();
            let mut run = TransientProblem::from_model(&m, &sys).unwrap();
            let r = run.run(&sys).unwrap();
            let (y, z) = (&r.channels[0].1, &r.channels[1].1);
            let amp = y
                .iter()
                .zip(z)
                .map(|(a, b)| a.hypot(*b))
                .fold(0.0, f64::max);
            // the transient left is e^{−10}·(its start) ≈ 5e-5 of the
            // amplitude; Newmark's period error at Ωh = 0.015 moves the
            // resonance detuning by ~2e-5: 1e-3 bounds both with margin
            assert!((amp - cf).abs() <= 1e-3 * cf, "{solver}: {amp} vs {cf}");
        }
        for solver in [
            "method = \"dopri5\"\nrtol = 1e-9\natol = 1e-13",
            "method = \"newmark\"\ndt = 1e-4",
            "method = \"rk4\"\ndt = 1e-4",
        ] {
            let src = toml(&format!(
                "[speed]\nramp = {{ from_rpm = 0.0, to_rpm = 2500.0, end = 2.0 }}\n[solver]\n{solver}\nt_end = 2.5\n"
            ));
            let m = Model::from_toml_str(&src, "t.toml").unwrap();
            let sys = whirl::build_system(&m).unwrap();
            let mut run = TransientProblem::from_model(&m, &sys).unwrap();
            let r = run.run(&sys).unwrap();
            let e = r.energy;
            assert!(
                e.circulatory.abs() > 1e-3 * e.input_work.abs(),
                "{solver}: {e:?}"
            );
            assert!(e.relative_residual < 1e-6, "{solver}: {e:?}");
        }
    }
}

/// DOPRI5's dense output is the same whether or not the points before
/// `record_from` are kept: record_from only drops them (the integrator does
/// not even interpolate them), so the window recorded from T is, bit for
/// bit, the tail from T of the run recorded from 0.
#[test]
fn dopri_window_from_record_from_is_the_tail_of_the_full_record() {
    use whirl::solve::problem::TransientProblem;
    let run = |from: f64| {
        let mut m = Model::from_file(&example("rotor_casing_nes/looseness.toml")).unwrap();
        m.speed.as_mut().unwrap().rad_s = Some(152.0);
        let s = m.solver.as_mut().unwrap();
        (s.t_end, s.output_dt, s.record_from) = (0.5, Some(1e-3), from);
        let sys = whirl::build_system(&m).unwrap();
        TransientProblem::from_model(&m, &sys)
            .unwrap()
            .run(&sys)
            .unwrap()
    };
    let (full, window) = (run(0.0), run(0.3));
    let skip = full.t.iter().position(|&t| t >= 0.3 - 1e-12).unwrap();
    assert!(
        skip > 250 && window.t.len() > 150,
        "{skip}, {}",
        window.t.len()
    );
    assert_eq!(window.t, full.t[skip..]);
    for ((p, w), (_, f)) in window.channels.iter().zip(&full.channels) {
        assert_eq!(w[..], f[skip..], "{}", p.name);
    }
    assert_eq!(window.steps, full.steps);
}

/// `System::mass_along` (issue 22, item 15): a 2.46 kg disc declared as a
/// y and a z `[[dof]]` moves 2.46 kg along each direction (`total_mass`
/// adds both: 4.92 kg); an undirected DOF (a rotation) moves none; and on
/// an FE rotor with a disk, the rigid translation's r_dᵀ M r_d equals the
/// closed-form mass ρAL + m_disk (consistent mass matrices reproduce a rigid
/// translation's mass exactly; 1e-12 relative is round-off).
#[test]
fn mass_along_counts_a_lumped_body_once_per_direction() {
    let sys = system_from_str(
        r#"
[[dof]]
name = "disc_y"
mass = 2.46
stiffness = 1e5
direction = "y"
[[dof]]
name = "disc_z"
mass = 2.46
stiffness = 1e5
direction = "z"
[[dof]]
name = "disc_ty"
mass = 1.87e-3
stiffness = 1e3
"#,
    );
    assert!((sys.total_mass - 4.92).abs() < 1e-12, "{}", sys.total_mass);
    let [y, z] = sys.mass_along();
    assert!(
        (y - 2.46).abs() < 1e-12 && (z - 2.46).abs() < 1e-12,
        "{y} {z}"
    );

    let sys = system_from_str(
        r#"
[[material]]
name = "steel"
density = 7800.0
youngs_modulus = 2e11
poisson_ratio = 0.3
[[rotor]]
material = "steel"
[[rotor.section]]
length = 0.5
outer_diameter = 0.02
n_elements = 6
[[disk]]
node = 4
mass = 1.5
diametral_inertia = 1e-3
polar_inertia = 2e-3
[[bearing]]
node = 1
kyy = 1e6
kzz = 1e6
[[bearing]]
node = 7
kyy = 1e6
kzz = 1e6
"#,
    );
    let exact = 7800.0 * std::f64::consts::PI / 4.0 * 0.02 * 0.02 * 0.5 + 1.5;
    for m in sys.mass_along() {
        assert!((m - exact).abs() < 1e-12 * exact, "{m} vs {exact}");
    }
}

/// Whirl direction of a model built only from `[[dof]]`s (issue 22, item
/// 10: every mode was labelled "planar"). Paper 002's vertical rotor at
/// 3000 rpm: its support coordinates `support_y`/`support_z` (declared
/// with a direction) pair into an orbit, and the gyroscopically split pair
/// of the first mode whirls backward (lower) then forward (higher) — the
/// order the gyroscopic coupling gives any isotropic rotor. A model whose
/// DOFs declare no direction has no orbit to judge: `unknown`.
#[test]
fn lumped_dof_models_are_classified_from_their_y_z_pairs() {
    use whirl::solve::modal::{modes, Whirl};
    let m = Model::from_file(&example("vertical_rotor/rotor.toml")).unwrap();
    let sys = whirl::build_system(&m).unwrap();
    let pairs = whirl::solve::modal::lumped_pairs(&sys.dofs);
    let label = |(a, b): (usize, usize)| (sys.dofs.label(a), sys.dofs.label(b));
    assert_eq!(
        pairs.into_iter().map(label).collect::<Vec<_>>(),
        [("support_y".to_string(), "support_z".to_string())]
    );
    let r = modes(&sys, whirl::rpm_to_rad_s(3000.0), 4).unwrap();
    assert_eq!(r.modes[0].whirl, Whirl::Backward, "{:?}", r.modes[0]);
    assert_eq!(r.modes[1].whirl, Whirl::Forward, "{:?}", r.modes[1]);
    assert!(r.modes[0].natural_frequency_hz < r.modes[1].natural_frequency_hz);

    let sys = system_from_str(
        "[[dof]]\nname = \"a\"\nmass = 1.0\nstiffness = 1e4\n[[dof]]\nname = \"b\"\nmass = 2.0\nstiffness = 1e4\n",
    );
    let r = modes(&sys, 0.0, 2).unwrap();
    assert!(
        r.modes.iter().all(|md| md.whirl == Whirl::Unknown),
        "{:?}",
        r.modes
    );
}
