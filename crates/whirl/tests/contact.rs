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
