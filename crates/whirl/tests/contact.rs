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
fn paper001_case3_full_annular_rub() {
    assert_case("paper001_case3_full_rub");
}

#[test]
fn paper001_case3_shipped_step_within_1_percent_of_a_quarter_step() {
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
    use whirl::solve::transient::setup::TransientRun;
    let mut model = Model::from_file(&crate::common::example("rub_forms/case1.toml")).unwrap();
    let sys = whirl::build_system(&model).unwrap();
    let stats = |m: &Model| {
        let mut run = TransientRun::from_model(m, &sys).unwrap();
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
