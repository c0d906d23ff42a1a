//! Transient engine (issue 3): each test runs one shipped validation case
//! (`whirl::validation`, also run by `whirl validate`) and asserts every row;
//! the cases hold the physics, the independent values and the tolerances.
//! Behaviour that is not a numeric comparison is tested here directly.

use crate::common::{assert_case, example};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use whirl::forces::contact::Contact;
use whirl::forces::ForceElement;
use whirl::model::Model;
use whirl::solve::transient::{newmark, NewmarkOptions};
use whirl::solve::transient::{rk4, Rk4Options};
use whirl::solve::transient::{Control, Loads, Probe, RunStatus};

#[test]
fn settles_to_the_unbalance_response() {
    assert_case("settle_to_unbalance_response");
}

#[test]
fn undamped_free_vibration_conserves_energy_over_1000_periods() {
    assert_case("energy_conservation");
}

#[test]
fn convergence_orders_of_all_integrators() {
    assert_case("convergence_orders");
}

#[test]
fn dopri_locates_contact_onset_of_a_jeffcott_rotor_started_at_resonance() {
    assert_case("dopri_contact_onset");
}

#[test]
fn half_sine_impulse_acts_at_the_right_time_direction_and_magnitude() {
    assert_case("half_sine_impulse");
}

#[test]
fn sudden_unbalance_acts_at_its_time_and_scales_the_response() {
    assert_case("sudden_unbalance");
}

#[test]
fn jeffcott_full_annular_rub_matches_closed_form() {
    assert_case("jeffcott_full_rub");
}

#[test]
fn run_up_peak_is_above_the_critical_and_below_the_stationary_peak() {
    assert_case("run_up_peak_shift");
}

fn two_disk() -> whirl::system::System {
    let m = Model::from_file(&example("two_disk_rotor.toml")).unwrap();
    whirl::build_system(&m).unwrap()
}

#[test]
fn rk4_beyond_its_stability_limit_stops_with_a_diagnosis_and_keeps_the_samples() {
    let sys = two_disk();
    let dy = sys.dofs.rotor_dof(0, 10, 0);
    let run = |dt: f64| {
        let opts = Rk4Options::new(dt, 4e-5, 300.0);
        let probes = [Probe::displacement(&sys, dy)];
        rk4(
            &sys,
            &opts,
            &Loads::from_system(&sys),
            &mut [],
            &probes,
            None,
        )
        .unwrap()
    };
    // the Rayleigh β·K damping makes the highest mode decay at ≈ 1.8e8 1/s:
    // the diagnosis predicts RK4's limit 2.785/|λ| ≈ 1.54e-8 s
    let r = run(1.6e-8);
    assert_eq!(r.status, RunStatus::Diverged);
    let d = r.diagnosis.unwrap();
    eprintln!("{d}");
    assert!(
        d.contains("RK4 is stable for dt <") && d.contains("step too large"),
        "{d}"
    );
    assert!(
        r.steps > 0 && r.t.len() == r.steps + 1,
        "samples up to the last good step"
    );
    assert!(r.channels[0].1.iter().all(|x| x.abs() <= 1.0));
    // and the predicted limit is right: 10 % below it the run completes
    let limit: f64 = d
        .split("2.785/|λ| = ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap();
    assert!((1.4e-8..1.6e-8).contains(&limit), "{limit}");
    assert_eq!(run(0.9 * limit).status, RunStatus::Completed);
}

#[test]
fn newton_failure_on_a_too_stiff_contact_is_diagnosed_with_the_critical_step() {
    let sys = two_disk();
    let (dy, dz) = (sys.dofs.rotor_dof(0, 10, 0), sys.dofs.rotor_dof(0, 10, 1));
    // a 1e13 N/m ring, 2 Newton iterations allowed, a coarse step
    let mut el: Vec<Box<dyn ForceElement>> =
        vec![Box::new(Contact::ring("ring", [dy, dz], 1e-5, 1e13))];
    let mut opts = NewmarkOptions::new(1e-3, 0.5, whirl::rpm_to_rad_s(1680.0));
    opts.max_newton = 2;
    let r = newmark(&sys, &opts, &Loads::from_system(&sys), &mut el, &[], None).unwrap();
    assert_eq!(r.status, RunStatus::Diverged);
    let d = r.diagnosis.unwrap();
    eprintln!("{d}");
    assert!(
        d.contains("Newton") && d.contains("`ring`") && d.contains("period/20"),
        "{d}"
    );
}

/// Issue 4: a step whose contacts are all open at the linear prediction
/// (zero force and Jacobians) is converged after that one evaluation. A
/// ring the rotor never reaches must then leave the run exactly as it is
/// without the ring (u = u_L + S·0 every step), at one Newton iteration per
/// step.
#[test]
fn issue4_an_open_contact_leaves_the_linear_run_bit_for_bit() {
    let sys = two_disk();
    let (dy, dz) = (sys.dofs.rotor_dof(0, 10, 0), sys.dofs.rotor_dof(0, 10, 1));
    let loads = Loads::from_system(&sys);
    let probes = [Probe::displacement(&sys, dy), Probe::displacement(&sys, dz)];
    let opts = NewmarkOptions::new(1e-4, 0.2, whirl::rpm_to_rad_s(1680.0));
    let linear = newmark(&sys, &opts, &loads, &mut [], &probes, None).unwrap();
    // clearance 0.1 m: never touched
    let mut ring: Vec<Box<dyn ForceElement>> =
        vec![Box::new(Contact::ring("ring", [dy, dz], 0.1, 8e7))];
    let open = newmark(&sys, &opts, &loads, &mut ring, &probes, None).unwrap();
    assert_eq!(open.status, RunStatus::Completed);
    assert_eq!((open.newton_iterations_max, open.steps), (1, 2000));
    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    for ((_, a), (_, b)) in linear.channels.iter().zip(&open.channels) {
        assert_eq!(bits(a), bits(b));
    }
    let (l, o) = (&linear.final_state, &open.final_state);
    assert_eq!(
        (bits(&l.0), bits(&l.1), bits(&l.2)),
        (bits(&o.0), bits(&o.1), bits(&o.2))
    );
    assert_eq!(open.energy.element_work, 0.0);
}

#[test]
fn a_cancelled_run_stops_as_interrupted() {
    let sys = two_disk();
    let flag = Arc::new(AtomicBool::new(true));
    let mut opts = NewmarkOptions::new(1e-4, 1.0, 300.0);
    opts.run.control = Control {
        cancel: Some(flag),
        progress: None,
    };
    let r = newmark(&sys, &opts, &Loads::from_system(&sys), &mut [], &[], None).unwrap();
    assert_eq!(r.status, RunStatus::Interrupted);
    assert_eq!(r.steps, 0);
}

#[test]
fn steady_start_begins_on_the_unbalance_orbit() {
    // [solver] start = "steady": u(0), v(0) from the linear unbalance
    // response, so a linear run has no start-up transient — the orbit's z
    // amplitude over the first revolution equals the steady amplitude |Q_z|
    // (Newmark's period error at 2100 steps per revolution over one
    // revolution is ~1e-6 of the phase; amplitude is kept exactly)
    let mut model = Model::from_file(&example("rub_forms/condition1.toml")).unwrap();
    let sys = whirl::build_system(&model).unwrap();
    let w = whirl::rpm_to_rad_s(1682.3);
    let z = sys.dofs.rotor_dof(0, 10, 1);
    let amp = whirl::solve::unbalance::UnbalanceSolver::new(&sys)
        .solve(w)
        .unwrap()[z]
        .norm();
    model.solver.as_mut().unwrap().t_end = 60.0 / 1682.3; // one revolution
    let mut peak_from = |start| {
        model.solver.as_mut().unwrap().start = start;
        let mut run = whirl::solve::problem::TransientProblem::from_model(&model, &sys).unwrap();
        let r = run.run(&sys).unwrap();
        let ch = &r
            .channels
            .iter()
            .find(|(p, _)| p.name == "rotor.n10.z")
            .unwrap()
            .1;
        ch.iter().fold(0.0f64, |a, b| a.max(b.abs()))
    };
    let peak = peak_from(whirl::model::StartState::Steady);
    assert!((peak - amp).abs() < 1e-5 * amp, "{peak} vs {amp}");
    // from rest the first revolution is far from it
    let peak = peak_from(whirl::model::StartState::Rest);
    assert!(peak < 0.5 * amp, "from rest: {peak} vs {amp}");
}

/// Issue 22, item 16: a model whose displacements are of order 1 (a
/// nondimensional one) hits the default 1 m displacement limit: the run
/// stops, and the diagnosis says the limit stopped it — naming the limit,
/// its value and the field that raises it — not that it diverged; with the
/// limit raised the same run completes.
#[test]
fn issue22_16_a_stop_by_the_displacement_limit_names_the_limit_and_its_field() {
    let sys = two_disk();
    let dy = sys.dofs.rotor_dof(0, 10, 0);
    let run = |limit: f64| {
        let mut opts = NewmarkOptions::new(1e-4, 2e-3, 0.0);
        opts.run.displacement_limit = limit;
        // released from a 2-unit deflection: a nondimensional model's scale
        let (mut u0, v0) = (vec![0.0; sys.n()], vec![0.0; sys.n()]);
        u0[dy] = 2.0;
        newmark(
            &sys,
            &opts,
            &Loads::default(),
            &mut [],
            &[Probe::displacement(&sys, dy)],
            Some((&u0, &v0)),
        )
        .unwrap()
    };
    let r = run(1.0);
    assert_eq!(r.status, RunStatus::Diverged);
    let d = r.diagnosis.unwrap();
    eprintln!("{d}");
    assert!(
        d.contains(whirl::solve::transient::LIMIT_STOP)
            && d.contains("solver.displacement_limit")
            && d.contains("1.000e0")
            && d.contains("raise solver.displacement_limit"),
        "{d}"
    );
    assert!(whirl::solve::transient::stopped_by_limit(&d));
    assert_eq!(run(1e3).status, RunStatus::Completed);
}

/// Issue 22, item 11: RK4's stability advice must be a step that works.
/// Paper 002's blade rub (examples/rotor_casing_nes/rub.toml) at a blade
/// contact stiffness of 1e12 N/m diverged at 9e-6 s while the diagnosis said
/// "stable for dt < 9.515e-6 s": the estimate put k on the diagonal of each
/// DOF, missing the disc–casing relative mode k(1/m_disc + 1/m_casing), and
/// used RK4's real-axis radius 2.785 where the region is 2.62 at its
/// narrowest. Now the run at 9e-6 s is told its step is too large, and the
/// advised step completes (checked here over 2 s, past the 0.33 s at which
/// 9e-6 s diverges; the whole 12.65 s run completes at the advised step too,
/// `whirl simulate` with the same change).
#[test]
fn issue22_11_rk4_advice_on_a_stiff_blade_rub_is_a_step_that_works() {
    use whirl::model::Method;
    use whirl::solve::problem::TransientProblem;
    let run = |dt: f64| {
        let mut m = Model::from_file(&example("rotor_casing_nes/rub.toml")).unwrap();
        let c = m
            .contacts
            .iter_mut()
            .find(|c| c.name.as_deref() == Some("blades"))
            .unwrap();
        c.stiffness = 1e12;
        let s = m.solver.as_mut().unwrap();
        s.method = Method::Rk4;
        (s.rtol, s.atol) = (None, None);
        s.dt = Some(dt);
        s.t_end = 2.0;
        let sys = whirl::build_system(&m).unwrap();
        TransientProblem::from_model(&m, &sys)
            .unwrap()
            .run(&sys)
            .unwrap()
    };
    let r = run(9e-6);
    assert_eq!(r.status, RunStatus::Diverged);
    let d = r.diagnosis.unwrap();
    eprintln!("{d}");
    assert!(d.contains("step too large"), "{d}");
    let advised: f64 = d
        .split("2.6/|λ| = ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no advice in {d}"));
    assert!(advised < 9e-6, "{advised}");
    let ok = run(advised);
    assert_eq!(ok.status, RunStatus::Completed, "{:?}", ok.diagnosis);
}
