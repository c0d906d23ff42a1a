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
