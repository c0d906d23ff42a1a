//! Contact library (issue 4): each test runs one shipped validation case
//! (`whirl validate` runs the same) and asserts all its rows.

use crate::common::assert_case;

#[test]
fn hertz_impact_lasts_2_9432_dmax_over_v0() {
    assert_case("hertz_impact_duration");
}

#[test]
fn linear_spring_dashpot_impact_restitution() {
    assert_case("linear_impact_restitution");
}

#[test]
fn hysteresis_laws_lose_exactly_the_energy_their_restitution_says() {
    assert_case("hysteresis_restitution");
}

#[test]
fn stick_slip_holds_below_mu_n_and_slides_above() {
    assert_case("stick_slip_block");
}

#[test]
fn jeffcott_full_rub_with_friction_and_coexisting_attractors() {
    assert_case("jeffcott_rub_friction");
}

#[test]
fn jeffcott_full_rub_in_a_rigid_ring_with_the_augmented_lagrangian() {
    assert_case("jeffcott_rub_rigid_ring_augmented");
}

#[test]
fn paper001_case3_full_annular_rub() {
    assert_case("paper001_case3_full_rub");
}

#[test]
fn paper001_case3_shipped_step_within_1_percent_of_a_quarter_step_and_augmented_agrees() {
    assert_case("paper001_case3_step_convergence");
}

#[test]
fn paper001_case7_four_point_rub_excites_odd_harmonics() {
    assert_case("paper001_case7_odd_harmonics");
}

#[test]
fn paper001_fixed_point_rub_cascade_subharmonics_grow_with_speed() {
    assert_case("paper001_fixed_point_cascade");
}

#[test]
fn contact_statistics_are_per_step_whatever_is_recorded() {
    // summary.json's contact statistics come from the integrator's accepted
    // steps, not from the recorded samples: recording every 7th step gives
    // identical statistics
    use whirl::model::Model;
    use whirl::solve::problem::TransientProblem;
    let mut model = Model::from_file(&crate::common::example("rub_forms/case1.toml")).unwrap();
    let sys = whirl::build_system(&model).unwrap();
    let stats = |m: &Model| {
        let mut run = TransientProblem::from_model(m, &sys).unwrap();
        run.run(&sys).unwrap().contact_stats
    };
    let every = stats(&model);
    assert_eq!(every.len(), 1);
    assert!(
        every[0].impacts > 0 && every[0].max_normal > 0.0,
        "{every:?}"
    );
    model.solver.as_mut().unwrap().record_every = Some(7);
    assert_eq!(stats(&model), every);
}

#[test]
fn rub_classification_of_paper001_cases() {
    // issue 5: case 3 is full annular rub, case 1 partial (after the
    // impulse at 61.5 revolutions) then none, the four-point case 7 partial
    use whirl::model::Model;
    use whirl::signal::{classify_rub, RubForm};
    use whirl::solve::problem::TransientProblem;
    let rev = 60.0 / 1682.3;
    let run = |name: &str, contact: &str| {
        let model = Model::from_file(&crate::common::example(name)).unwrap();
        let sys = whirl::build_system(&model).unwrap();
        let r = TransientProblem::from_model(&model, &sys)
            .unwrap()
            .run(&sys)
            .unwrap();
        let ch = r
            .channels
            .iter()
            .find(|(p, _)| p.name == format!("{contact}.normal_force"))
            .unwrap()
            .1
            .clone();
        (r.t, ch)
    };
    let window = |t: &[f64], x: &[f64], from_rev: f64, to_rev: f64| {
        let (a, b) = (from_rev * rev, to_rev * rev);
        let s: Vec<f64> = t
            .iter()
            .zip(x)
            .filter(|(t, _)| **t >= a && **t < b)
            .map(|(_, x)| *x)
            .collect();
        classify_rub(&s, to_rev - from_rev, 0.99)
    };
    let (t, n) = run("rub_forms/case3.toml", "rub");
    assert_eq!(window(&t, &n, 90.0, 100.0).form, RubForm::Full);
    let (t, n) = run("rub_forms/case1.toml", "rub");
    assert_eq!(window(&t, &n, 61.0, 66.0).form, RubForm::Partial);
    assert_eq!(window(&t, &n, 90.0, 100.0).form, RubForm::None);
    let (t, n) = run("rub_forms/case7.toml", "pin2");
    assert_eq!(window(&t, &n, 60.0, 100.0).form, RubForm::Partial);
}

/// Honest warnings (issue 22, item 14): over the first second, paper 004's
/// published friction law (`spin_coulomb`) does positive net work on the
/// rotor once the spin sticks — energy a passive contact cannot give — and
/// the run says so (`passive_work`); the regularised law of the shipped
/// `dry.toml` dissipates (negative work) and raises nothing. Over the full
/// 10 s the injected work is +75.7 J (docs/validation.md).
#[test]
fn a_contact_that_injects_energy_is_flagged() {
    use whirl::solve::problem::TransientProblem;
    use whirl::solve::transient::warnings::run_warnings;
    for (file, injects) in [
        ("backup_bearing/dry_paper_law.toml", true),
        ("backup_bearing/dry.toml", false),
    ] {
        let mut m = whirl::model::Model::from_file(&crate::common::example(file)).unwrap();
        m.solver.as_mut().unwrap().t_end = 1.0;
        let sys = whirl::build_system(&m).unwrap();
        let r = TransientProblem::from_model(&m, &sys)
            .unwrap()
            .run(&sys)
            .unwrap();
        let w = r
            .element_works
            .iter()
            .find(|(n, _)| n == "guide")
            .unwrap()
            .1;
        let warnings = run_warnings(&m, &r);
        eprintln!("{file}: guide work {w:+.4e} J, warnings {warnings:?}");
        assert_eq!(w > 0.0, injects, "{file}: guide work {w}");
        assert_eq!(
            warnings.iter().any(|x| x.code == "passive_work"),
            injects,
            "{warnings:?}"
        );
    }
}

/// Issue 22, item 8: on the adaptive method, `longest_contact_s` and the
/// time in contact count from the located events. A ball (0.5 kg, 0.3 m/s)
/// on a Hertz stop (K = 2e10 N/m^1.5; the `hertz_impact_duration` case) makes
/// one impact: the statistics must equal the separation event's time minus
/// the onset's. Before, the step that ends just past the onset counted whole
/// (and the one that ends just past the separation not at all). Tolerance
/// 1e-9 of the duration: the events are located to event_tol = 1e-13 of a
/// step, and the statistics add up a few hundred step lengths in floating
/// point. Both also agree with the closed form 2.9432 δmax/v0 (1e-3, as the
/// validation case).
#[test]
fn issue22_8_longest_contact_counts_from_the_located_events() {
    use whirl::forces::contact::{Contact, Friction, Geometry, NormalLaw};
    use whirl::forces::ForceElement;
    use whirl::solve::transient::{dopri5, DopriOptions};
    use whirl::solve::transient::{Loads, Probe, RunStatus};
    let toml = "[[material]]\nname='s'\ndensity=7800.0\nyoungs_modulus=2e11\npoisson_ratio=0.3\n\
        [[rotor]]\nmaterial='s'\n[[rotor.section]]\nlength=0.2\nouter_diameter=0.02\n\
        [[bearing]]\nnode=1\nkyy=1e7\nkzz=1e7\n[[bearing]]\nnode=2\nkyy=1e7\nkzz=1e7\n\
        [[body]]\nname='ball'\nmass=0.5\n";
    let model = whirl::model::Model::from_toml_str(toml, "ball.toml").unwrap();
    let sys = whirl::build_system(&model).unwrap();
    let (m, v0, k) = (0.5, 0.3, 2e10);
    let (dy, dz) = (sys.dofs.body_dof(0, 0), sys.dofs.body_dof(0, 1));
    let mut el: Vec<Box<dyn ForceElement>> = vec![Box::new(Contact::new(
        "stop",
        [dy, dz],
        None,
        Geometry::Stops {
            stops: vec![(0.0, 1e-4)],
        },
        NormalLaw::Hertz { k, n: 1.5 },
        Friction::None,
        0.0,
    ))];
    let (u0, mut v) = (vec![0.0; sys.n()], vec![0.0; sys.n()]);
    v[dy] = v0;
    let mut o = DopriOptions::new(2e-3, 0.0);
    o.rtol = 1e-11;
    o.atol = 1e-16;
    o.h0 = 1e-8;
    o.h_max = 1e-5;
    o.event_tol = 1e-13;
    let r = dopri5(
        &sys,
        &o,
        &Loads::default(),
        &mut el,
        &[Probe::displacement(&sys, dy)],
        Some((&u0, &v)),
    )
    .unwrap();
    assert_eq!(r.status, RunStatus::Completed);
    let on = r.events.iter().find(|e| e.direction == 1).unwrap().t;
    let off = r.events.iter().find(|e| e.direction == -1).unwrap().t;
    let s = &r.contact_stats[0];
    let dmax = (5.0 * m * v0 * v0 / (4.0 * k)).powf(0.4);
    let closed = 2.943_24 * dmax / v0;
    eprintln!(
        "events: {:.9e} s; longest {:.9e} s, in contact {:.9e} s; closed form {closed:.9e} s; {} steps",
        off - on,
        s.longest,
        s.in_contact,
        r.steps
    );
    assert_eq!(s.impacts, 1);
    for x in [s.longest, s.in_contact] {
        assert!(
            (x - (off - on)).abs() <= 1e-9 * (off - on),
            "{x} vs {}",
            off - on
        );
        assert!((x - closed).abs() <= 1e-3 * closed, "{x} vs {closed}");
    }
}
