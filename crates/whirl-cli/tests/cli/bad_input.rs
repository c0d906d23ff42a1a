//! Bad model files: every fixture in `tests/bad_input/` is a small complete
//! model (derived from `tests/good_input/small_rotor.toml`, or a small lumped
//! model for the `[[dof]]`-based tables) with exactly one defect, run against
//! the commands its table entry names — by default `check`, `modal`,
//! `campbell` and `simulate`, each of which must exit 2 with one line
//! `error: FILE[:LINE:COL]: field `PATH`: reason` and write nothing.
//!
//! The line of the defect is marked in the fixture with a `# <- defect`
//! comment; when a marker is present the message must carry `FILE:LINE:`.
//! Fixtures without a marker (empty file, no rotor) have no line to point to
//! and must use the `FILE: field …` form. With `at = "include/x.toml"` the
//! message must point into that file (an included one) and its marker.
//!
//! `runs = [Check 0, Simulate 2]` states the commands and their exit codes
//! (a file that is valid for the linear analyses and refused by `simulate`).
//! Exit 2 checks the message; any other code checks the code and that
//! nothing panicked. Every run has a time limit ([`LIMIT`]).
//!
//! KNOWN FAILURES (today's behaviour is wrong: a panic, a hang, a wrong or
//! field-less message) are `#[ignore]`d with the reason; run them with
//! `cargo test -p whirl-cli --test cli bad_input -- --ignored`.

use crate::common::{fixture, whirl, Run, TempDir};
use std::collections::BTreeSet;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Longest a command may take on a fixture before it counts as hung.
const LIMIT: Duration = Duration::from_secs(30);

/// A command a fixture is run against, with its arguments.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Cmd {
    /// `whirl check FILE`.
    Check,
    /// `whirl modal FILE --json`.
    Modal,
    /// `whirl campbell FILE --speeds-rpm 0:1000:3 --out DIR`.
    Campbell,
    /// `whirl simulate FILE --out DIR --quiet`.
    Simulate,
    /// `whirl sweep FILE --set unbalance[0].magnitude=1e-5,2e-5 --out DIR`
    /// (the fixture needs an `[[unbalance]]`).
    Sweep,
}

use Cmd::{Campbell, Check, Modal, Simulate, Sweep};

/// The default: every analysis command refuses the file.
const EVERY: &[(Cmd, i32)] = &[(Check, 2), (Modal, 2), (Campbell, 2), (Simulate, 2)];

/// One fixture and what its error must say.
struct Case {
    /// File name under `tests/bad_input/`.
    fixture: &'static str,
    /// The exact dotted field path the message must name (`""`: none).
    field: &'static str,
    /// A substring of the reason (`""`: any).
    reason: &'static str,
    /// Commands and their expected exit codes.
    runs: &'static [(Cmd, i32)],
    /// The file (relative to `tests/bad_input/`) the message points at, if
    /// not the fixture.
    at: Option<&'static str>,
}

macro_rules! runs {
    () => {
        EVERY
    };
    ([$($cmd:ident $code:literal),*]) => {
        &[$(($cmd, $code)),*]
    };
}

macro_rules! at {
    () => {
        None
    };
    ($at:literal) => {
        Some($at)
    };
}

/// Declares the fixture table [`CASES`] and one `#[test]` per fixture
/// (running its commands), so that each fixture passes or fails on its own.
macro_rules! bad_input_cases {
    ($($(#[$attr:meta])* $name:ident => ($field:expr, $reason:expr $(, runs = [$($cmd:ident $code:literal),* $(,)?])? $(, at = $at:literal)?),)*) => {
        /// Fixture → expected field path, reason substring, commands.
        const CASES: &[Case] = &[$(Case {
            fixture: concat!(stringify!($name), ".toml"),
            field: $field,
            reason: $reason,
            runs: runs!($([$($cmd $code),*])?),
            at: at!($($at)?),
        },)*];

        mod fixture {
            //! One test per bad-input fixture.
            $(
                $(#[$attr])*
                #[test]
                fn $name() {
                    super::assert_case(concat!(stringify!($name), ".toml"));
                }
            )*
        }
    };
}

bad_input_cases! {
    // TOML syntax errors.
    syntax_error => ("rotor[0].section[0]", "unclosed array table"),
    // `length =` with nothing after it (the toml crate's own message,
    // "string values must be quoted", misled: whirl says what is missing).
    syntax_missing_value => ("rotor[0].section[0].length", "missing value"),
    // Unknown fields are rejected, at the top level and in a nested table.
    unknown_field_top => ("solver_kind", "unknown field `solver_kind`"),
    unknown_field_section => ("rotor[0].section[1].diameter", "unknown field `diameter`"),
    // A required field is missing.
    missing_field => ("rotor[0].section[1]", "missing field `outer_diameter`"),
    // String where a number is expected.
    wrong_type => ("rotor[0].section[0].outer_diameter", "invalid type"),
    // References.
    missing_material => ("rotor[0].section[0].material", "missing material"),
    unknown_material => ("rotor[0].section[1].material", "no material named `titanium`"),
    duplicate_material => ("material[1].name", "duplicate material name `steel`"),
    disk_node_missing => ("disk[0].node", "node 12 does not exist"),
    unbalance_node_zero => ("unbalance[0].node", "node 0 does not exist"),
    unknown_body => ("bearing[1].b.body", "no body named `housing`"),
    link_same_node => ("link[0].b", "same point"),
    no_rotor => ("rotor", "no [[rotor]]"),
    empty_file => ("rotor", "no [[rotor]]"),
    // Numbers.
    negative_length => ("rotor[0].section[1].length", "must be > 0"),
    negative_mass => ("disk[0].mass", "must be > 0"),
    negative_kyy => ("bearing[1].kyy", "must be ≥ 0"),
    nan_value => ("material[0].density", "finite"),
    inf_value => ("bearing[0].kzz", "finite"),
    bore_too_large => ("rotor[0].section[0].inner_diameter", "smaller than outer_diameter"),
    zero_elements => ("rotor[0].section[1].n_elements", "must be ≥ 1"),
    // Was, before the issue-22 fixes: "field `rotor`: the model has 5005 shaft elements" —
    // the count is the clamped sum (2⁶³−1 shown as 5001), and neither the
    // section nor its line is named. Wanted: the section's own bound.
    n_elements_unbounded => ("rotor[0].section[1].n_elements", "≤ 5000"),
    // Material elastic constants: exactly one of ν and G.
    poisson_and_shear => ("material[0]", "not both"),
    no_poisson_or_shear => ("material[0]", "missing `poisson_ratio`"),
    // Speed-dependent bearing tables.
    table_speeds_not_increasing => ("bearing[1].table.speed_rpm", "strictly increasing"),
    table_length_mismatch => ("bearing[1].table.kzz", "has 2 values but speed_rpm has 3"),
    // Damping.
    damping_both => ("damping", "not both"),
    zeta_ge_1 => ("damping.modal.zeta[1]", "must be < 1"),
    // Transient-run sections.
    solver_missing_dt => ("solver.dt", "needs a time step"),
    solver_rtol_for_newmark => ("solver.rtol", "only used by `dopri5`"),
    hht_alpha_out_of_range => ("solver.alpha", "[−1/3, 0]"),
    solver_unknown_method => ("solver.method", "unknown variant `euler`"),
    record_from_after_end => ("solver.record_from", "must be before t_end"),
    speed_two_kinds => ("speed", "exactly one of"),
    ramp_end_before_start => ("speed.ramp.end", "must be after `start`"),
    impulse_without_duration => ("excitation[0].duration", "exactly one of `duration` or `frequency_hz`"),
    probe_without_direction => ("probe[0].direction", "missing `direction`"),
    probe_node_missing => ("probe[0].node", "node 12 does not exist"),
    initial_not_finite => ("initial[0].velocity", "finite"),
    // Contacts and includes.
    contact_negative_clearance => ("contact[0].clearance", "must be ≥ 0"),
    contact_friction_without_radius => ("contact[0].radius", "friction needs the rotor radius"),
    contact_stick_stiffness_without_stick_slip => ("contact[0].stick_stiffness", "only friction_model = \"stick_slip\""),
    contact_slip_velocity_with_stick_slip => ("contact[0].slip_velocity", "has no regularisation velocity"),
    contact_slip_velocity_with_spin_coulomb => ("contact[0].slip_velocity", "\"spin_coulomb\" has no regularisation velocity"),
    ball_bearing_impossible_clearance => ("ball_bearing[0].clearance", "a clearance of 0.02 m is impossible"),
    ball_bearing_too_few_balls => ("ball_bearing[0].balls", "at least 3 balls"),
    pin_negative_length => ("pin[0].length", "must be > 0, got -0.03"),
    pin_unknown_material => ("pin[0].material", "no material named `bronze`"),
    pin_duplicate_name => ("pin[0].name", "duplicate stator name `stator`"),
    contact_unknown_stator => ("contact[0].stator", "no body or pin named `ring`"),
    contact_restitution_for_penalty => ("contact[0].restitution", "only the hunt_crossley"),
    contact_damping_factor_for_penalty => ("contact[0].damping_factor", "only the hunt_crossley law takes `damping_factor`"),
    contact_hunt_crossley_restitution_and_factor => ("contact[0].damping_factor", "not both"),
    contact_hunt_crossley_negative_factor => ("contact[0].damping_factor", "must be ≥ 0, got -1"),
    contact_augmented_without_tolerance => ("contact[0].penetration_tolerance", "needs `penetration_tolerance`"),
    contact_augmented_under_newmark => ("contact[0].law", "needs solver.method = \"generalized_alpha\""),
    include_missing_file => ("include[0]", "no such file"),
    // ---- Stators: bodies, pins, casing beams (a second, non-rotating rotor).
    body_negative_mass => ("body[0].mass", "must be > 0, got -0.7"),
    body_duplicate_name => ("body[1].name", "duplicate body name `stator`"),
    body_negative_support_damping => ("body[0].cz", "must be ≥ 0, got -5"),
    pin_zero_area => ("pin[0].area", "must be > 0, got 0"),
    pin_negative_support_damping => ("pin[0].support_damping", "must be ≥ 0"),
    pin_in_a_link => ("link[0].b.body", "no body named `pin1`"),
    casing_duplicate_rotor_name => ("rotor[1].name", "duplicate rotor name `shaft`"),
    casing_speed_ratio_nan => ("rotor[1].speed_ratio", "finite"),
    disk_rotor_ambiguous => ("disk[0].rotor", "several rotors: name one"),
    // ---- Blade tips.
    blades_zero => ("contact[0].blades", "≥ 1"),
    blades_missing_count => ("contact[0].blades", "needs the number of blades"),
    blades_gap_zone_too_deep => ("contact[0].gap_zones[0].depth", "closes the gap"),
    blades_gap_zone_negative_range => ("contact[0].gap_zones[0].range_deg", "must be > 0"),
    // Was, before the issue-22 fixes: 2⁶³−1 blades pass check/modal/campbell (exit 0) and
    // `simulate` panics (exit 101, capacity overflow). Wanted: a documented
    // upper bound.
    blades_unbounded => ("contact[0].blades", "more than the 1000 blades"),
    // ---- Contacts and each normal law.
    contact_unknown_law => ("contact[0].law", "unknown variant `kelvin_voigt`"),
    contact_zero_stiffness => ("contact[0].stiffness", "must be > 0, got 0"),
    contact_exponent_negative => ("contact[0].exponent", "must be > 0"),
    contact_hunt_crossley_without_restitution => ("contact[0].restitution", "needs the coefficient of restitution"),
    contact_lankarani_restitution_above_one => ("contact[0].restitution", "(0, 1], got 1.5"),
    contact_flores_restitution_zero => ("contact[0].restitution", "(0, 1], got 0"),
    contact_unknown_damping_mode => ("contact[0].damping_mode", "unknown variant `always`"),
    contact_negative_damping => ("contact[0].damping", "must be ≥ 0"),
    contact_unknown_geometry => ("contact[0].geometry", "unknown variant `square`"),
    contact_stops_without_stops => ("contact[0].stops", "needs at least one"),
    contact_pins_without_radius => ("contact[0].radius", "pins need the rotor radius"),
    contact_stop_negative_clearance => ("contact[0].stops[0].clearance", "must be ≥ 0"),
    contact_node_missing => ("contact[0].node", "node 10 does not exist"),
    contact_offset_not_finite => ("contact[0].offset[1]", "finite"),
    probe_unknown_contact => ("probe[0].contact", "no contact named `rubb`"),
    probe_unknown_output => ("probe[0].output", "unknown contact output `temperature`"),
    // ---- Friction.
    friction_negative => ("contact[0].friction", "must be ≥ 0"),
    friction_unknown_model => ("contact[0].friction_model", "unknown variant `viscous`"),
    friction_zero_slip_velocity => ("contact[0].slip_velocity", "must be > 0"),
    // ---- Ball bearings.
    ball_bearing_exponent_above_three => ("ball_bearing[0].exponent", "between 1 and 3"),
    ball_bearing_inner_race_not_inside => ("ball_bearing[0].inner_race_radius", "inside the outer one"),
    ball_bearing_negative_smoothing => ("ball_bearing[0].smoothing", "must be ≥ 0"),
    ball_bearing_unknown_outer_body => ("ball_bearing[0].b.body", "no body named `housing`"),
    ball_bearing_duplicate_name => ("ball_bearing[1].name", "`S1` names an earlier ball bearing"),
    // Was, before the issue-22 fixes: 2⁶³−1 balls: check, modal and campbell hang (the
    // static equilibrium sums over every ball). Wanted: a documented bound.
    balls_unbounded => ("ball_bearing[0].balls", "more than the 1000 balls"),
    // ---- Looseness.
    looseness_negative_gap => ("looseness[0].gap", "must be ≥ 0"),
    looseness_unknown_dof => ("looseness[0].dof", "no DOF labelled `pedestl`"),
    looseness_missing_locked_stiffness => ("looseness[0]", "missing field `locked_stiffness`"),
    // ---- Cubic stiffness ([[radial_spring]]).
    radial_spring_shaft_and_stiffness => ("radial_spring[0].shaft", "not both"),
    radial_spring_shaft_unknown_material => ("radial_spring[0].shaft.material", "no material named `titanium`"),
    radial_spring_negative_damping => ("radial_spring[0].damping", "must be ≥ 0"),
    radial_spring_cubic_not_finite => ("radial_spring[0].cubic_stiffness", "finite"),
    // ---- Drives. The method-dependent refusals are `simulate`'s: the file
    // is valid for the linear analyses.
    drive_and_speed => ("drive", "not both"),
    drive_zero_inertia => ("drive.inertia", "must be > 0, got 0"),
    drive_motor_foreign_field => ("drive.motor.coefficients", "is not used by a `linear` motor"),
    drive_negative_viscous_torque => ("drive.viscous_torque", "must be ≥ 0"),
    drive_motor_table_not_increasing => ("drive.motor.speed_rad_s[2]", "strictly increasing"),
    drive_unknown_motor_type => ("drive.motor.type", "unknown motor `stepper`"),
    drive_ball_bearing_implicit => ("ball_bearing[0]", "needs an explicit method", runs = [Check 0, Modal 0, Campbell 0, Simulate 2]),
    drive_augmented_implicit => ("contact[0].law", "not yet supported with a non-ideal drive", runs = [Check 0, Modal 0, Campbell 0, Simulate 2]),
    drive_spin_coulomb_implicit => ("contact[0].friction_model", "needs an explicit method", runs = [Check 0, Modal 0, Campbell 0, Simulate 2]),
    excitation_start_rev_with_drive => ("excitation[0].start_rev", "are not reached", runs = [Check 0, Modal 0, Campbell 0, Simulate 2]),
    sudden_unbalance_with_drive => ("unbalance[0].change_time", "not supported with a non-ideal drive", runs = [Check 0, Modal 0, Campbell 0, Simulate 2]),
    // ---- Run-up profiles ([speed]).
    speed_table_time_not_increasing => ("speed.table.time[2]", "strictly increasing"),
    speed_table_length_mismatch => ("speed.table.rpm", "one speed per time"),
    speed_ramp_not_finite => ("speed.ramp.to_rpm", "finite"),
    speed_rpm_and_rad_s => ("speed.rad_s", "not both"),
    // ---- Absorbers.
    absorber_unknown_body => ("absorber[0].body", "no body named `disk`"),
    absorber_negative_mass => ("absorber[0].mass", "must be > 0"),
    absorber_unknown_dof => ("absorber[0].dof", "no [[dof]] named `slide`"),
    absorber_under_newmark => ("solver.method", "needs an explicit method"),
    absorber_run_up => ("speed", "runs at constant speed"),
    // ---- Lumped models: [[dof]], [[matrix]].
    dof_name_with_dot => ("dof[1].name", "has no `.`"),
    dof_duplicate_name => ("dof[1].name", "duplicate DOF name `pedestal`"),
    dof_unknown_direction => ("dof[1].direction", "unknown variant `x`"),
    dof_negative_mass => ("dof[0].mass", "must be ≥ 0"),
    matrix_wrong_size => ("matrix[0].stiffness", "must be 2 × 2"),
    matrix_mass_not_symmetric => ("matrix[0].mass[1][0]", "must be symmetric"),
    matrix_unknown_label => ("matrix[0].dofs[1]", "no DOF labelled `disk.z`"),
    matrix_gyroscopic_not_skew => ("matrix[0].gyroscopic[1][0]", "skew-symmetric"),
    initial_unknown_dof => ("initial[0].dof", "no DOF labelled `shaft.n12.y`"),
    // ---- Links and supports.
    link_unknown_node_rotor => ("link[0].a.rotor", "no rotor named `casing`"),
    link_without_ends => ("link[0].node", "missing `node`"),
    link_no_coefficients => ("link[0]", "no stiffness or damping given"),
    link_node_and_body => ("link[0].a", "not both"),
    bearing_node_and_a => ("bearing[1]", "not both"),
    bearing_constant_and_table => ("bearing[1].kyy", "not both"),
    bearing_cross_term_nan => ("bearing[1].kyz", "finite"),
    // Was, before the issue-22 fixes: the error names the first bearing (`bearing[0].name`,
    // its line), not the duplicate.
    bearing_duplicate_name => ("bearing[1].name", "duplicate connection name `left`"),
    // ---- Includes (helper files in tests/bad_input/include/).
    include_not_an_array => ("include", "expected a sequence"),
    include_after_table => ("meta.include", "unknown field `include`"),
    include_error_in_included_file => ("disk[0].mass", "must be > 0, got -0.5", at = "include/negative_mass.toml"),
    // Was, before the issue-22 fixes: "include/../include_cycle.toml: field `include`:
    // includes itself" — no line, no cycle path. Wanted: the line of the
    // include that closes the cycle and the path a → b → a.
    include_cycle => ("include[0]", "include cycle: include_cycle.toml → cycle_b.toml → include_cycle.toml", at = "include/cycle_b.toml"),
    // Was, before the issue-22 fixes: "include/deep_9.toml: includes nested deeper than 8" —
    // no field, no line. Wanted: the include line of deep_8.toml.
    include_too_deep => ("include[0]", "deeper than 8", at = "include/deep_8.toml"),
    // Was, before the issue-22 fixes: "cannot read file: stream did not contain valid UTF-8"
    // without a position. Wanted: the line (and column) of the bad byte; the
    // message names no field (`""`).
    non_utf8 => ("", "UTF-8"),
    // ---- The [solver] section.
    solver_negative_dt => ("solver.dt", "must be > 0"),
    solver_zero_t_end => ("solver.t_end", "must be > 0, got 0"),
    solver_rho_inf_above_one => ("solver.rho_inf", "[0, 1], got 1.5"),
    solver_record_every_zero => ("solver.record_every", "must be ≥ 1"),
    solver_dt_for_dopri5 => ("solver.dt", "only used by the fixed-step methods"),
    solver_unknown_start => ("solver.start", "unknown variant `moving`"),
    solver_max_newton_zero => ("solver.max_newton", "must be ≥ 1"),
    solver_negative_displacement_limit => ("solver.displacement_limit", "must be > 0"),
    // Was, before the issue-22 fixes: 1e13 steps (dt = 1e-15 s) and 1e8 steps (t_end =
    // 1e12 s): `simulate` starts the run and does not end (killed). Wanted:
    // refused up front with a step-count/memory estimate naming the field
    // (if `check` refuses them too, add `Check 2`).
    solver_dt_tiny => ("solver.dt", "steps is more than the 1e10"),
    // (the step count names `dt`: which of dt and t_end is wrong only the
    // user knows; the message names both)
    solver_t_end_huge => ("solver.dt", "shorten `t_end`"),
    // t_end/dt beyond usize: the recorder's reservation overflowed (a
    // panic in test builds, fixed); the run then does not end (killed).
    solver_t_end_absurd => ("solver.t_end", "largest magnitude"),
    // ---- Valid for the linear analyses, refused by `simulate` (and by
    // `sweep`, which used to print the error without the file name).
    simulate_without_solver => ("solver", "needs a [solver] section", runs = [Check 0, Modal 0, Campbell 0, Simulate 2, Sweep 2]),
    simulate_change_rev_not_reached => ("unbalance[0].change_rev", "20 revolutions are not reached", runs = [Check 0, Modal 0, Campbell 0, Simulate 2]),
    // ---- Finite but absurd magnitudes. before the issue-22 fixes all accepted by
    // `check`; the structural ones make modal/campbell fail with exit 1
    // "singular matrix in mass matrix" (no field); the damping one makes
    // the modal-damping set-up take seconds (two_disk_rotor.toml with the
    // same cyy: over 60 s). Wanted: a range error naming the field.
    youngs_modulus_huge => ("material[0].youngs_modulus", ""),
    length_huge => ("rotor[0].section[1].length", ""),
    kyy_huge => ("bearing[1].kyy", ""),
    outer_diameter_tiny => ("rotor[0].section[0].outer_diameter", ""),
    unbalance_magnitude_huge => ("unbalance[0].magnitude", ""),
    cyy_huge => ("bearing[1].cyy", ""),
}

/// 1-based line of the `# <- defect` marker, if any.
fn defect_line(src: &str) -> Option<usize> {
    let lines: Vec<usize> = src
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains("# <- defect"))
        .map(|(i, _)| i + 1)
        .collect();
    assert!(lines.len() <= 1, "more than one defect marker");
    lines.first().copied()
}

/// Run `whirl ARGS…` like [`whirl`], killing it after `limit` (then `code`
/// is `None` and stderr ends with a note).
fn whirl_limited(args: &[String], limit: Duration) -> Run {
    let cmdline = format!("whirl {}", args.join(" "));
    let mut child = Command::new(env!("CARGO_BIN_EXE_whirl"))
        .args(args)
        .current_dir(crate::common::workspace_root())
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run `{cmdline}`: {e}"));
    let drain = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            let _ = r.read_to_end(&mut v);
            String::from_utf8_lossy(&v).into_owned()
        })
    };
    let out = drain(Box::new(child.stdout.take().expect("stdout")));
    let err = drain(Box::new(child.stderr.take().expect("stderr")));
    let started = Instant::now();
    let (code, killed) = loop {
        if let Some(s) = child.try_wait().expect("wait for whirl") {
            break (s.code(), false);
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            break (None, true);
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let mut stderr = err.join().unwrap_or_default();
    if killed {
        stderr.push_str(&format!("\n(killed: still running after {limit:?})"));
    }
    Run {
        code,
        stdout: out.join().unwrap_or_default(),
        stderr,
        cmdline,
    }
}

/// The arguments of `cmd` on `path`, writing into `out` where it writes.
fn arguments(cmd: Cmd, path: &Path, out: &Path) -> Vec<String> {
    let (p, o) = (path.display().to_string(), out.display().to_string());
    let v: Vec<&str> = match cmd {
        Check => vec!["check", &p],
        Modal => vec!["modal", &p, "--json"],
        Campbell => vec!["campbell", &p, "--speeds-rpm", "0:1000:3", "--out", &o],
        Simulate => vec!["simulate", &p, "--out", &o, "--quiet"],
        Sweep => vec![
            "sweep",
            &p,
            "--set",
            "unbalance[0].magnitude=1e-5,2e-5",
            "--out",
            &o,
        ],
    };
    v.into_iter().map(String::from).collect()
}

/// What is wrong with the one error line `line` for case `c`.
fn message_problems(c: &Case, line: &str) -> Vec<String> {
    let dir = fixture("bad_input");
    let at: PathBuf = dir.join(c.at.unwrap_or(c.fixture));
    let src = String::from_utf8_lossy(
        &std::fs::read(&at).unwrap_or_else(|e| panic!("{}: cannot read: {e}", at.display())),
    )
    .into_owned();
    let shown = at.display().to_string();
    let mut problems = Vec::new();
    let prefix = match defect_line(&src) {
        Some(n) => format!("error: {shown}:{n}:"),
        None => format!("error: {shown}: "),
    };
    if !line.starts_with(&prefix) {
        problems.push(format!("expected prefix `{prefix}`"));
    }
    if !c.field.is_empty() {
        let field = format!("field `{}`: ", c.field);
        if !line.contains(&field) {
            problems.push(format!("expected {field}"));
        }
    }
    if !line.contains(c.reason) {
        problems.push(format!("expected a reason containing `{}`", c.reason));
    }
    problems
}

/// Run every command of `fixture`'s case and panic with every deviation
/// from its expected exit code and message.
fn assert_case(fixture: &str) {
    let c = CASES
        .iter()
        .find(|c| c.fixture == fixture)
        .unwrap_or_else(|| panic!("{fixture} not in CASES"));
    let path = crate::common::fixture(&format!("bad_input/{}", c.fixture));
    let mut problems = Vec::new();
    for &(cmd, code) in c.runs {
        let out = TempDir::new("bad-input");
        let run = whirl_limited(&arguments(cmd, &path, out.path()), LIMIT);
        if run.code != Some(code) {
            problems.push(format!(
                "`{}`: expected exit {code}, got {:?}\n      stderr: {}",
                run.cmdline,
                run.code,
                run.stderr.trim().replace('\n', "\n              ")
            ));
            continue;
        }
        if code == 2 && !run.stdout.trim().is_empty() {
            problems.push(format!(
                "`{}`: stdout not empty on bad input:\n{}",
                run.cmdline, run.stdout
            ));
            continue;
        }
        if run.stderr.contains("panicked") {
            problems.push(format!("`{}` panicked: {}", run.cmdline, run.stderr));
            continue;
        }
        if code != 2 {
            continue;
        }
        let body = run.stderr.strip_suffix('\n').unwrap_or(&run.stderr);
        let mut p = if body.contains('\n') || !body.starts_with("error: ") {
            vec!["expected one line `error: …`".to_string()]
        } else {
            message_problems(c, body)
        };
        if matches!(cmd, Campbell | Simulate | Sweep) && out.path().exists() {
            p.push(format!("created {} for a bad model", out.path().display()));
        }
        if !p.is_empty() {
            problems.push(format!(
                "`{}`:\n      got:  {}\n      {}",
                run.cmdline,
                body,
                p.join("\n      ")
            ));
        }
    }
    assert!(
        problems.is_empty(),
        "{}:\n  {}",
        c.fixture,
        problems.join("\n  ")
    );
}

#[test]
fn the_base_model_of_the_fixtures_is_valid() {
    let p = fixture("good_input/small_rotor.toml");
    let out = whirl([std::ffi::OsStr::new("check"), p.as_os_str()])
        .expect_ok()
        .to_string();
    assert!(out.contains(": ok"), "{out}");
}

#[test]
fn every_fixture_is_in_the_table_and_vice_versa() {
    let dir = fixture("bad_input");
    let on_disk: BTreeSet<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    let in_table: BTreeSet<String> = CASES.iter().map(|c| c.fixture.to_string()).collect();
    assert_eq!(in_table.len(), CASES.len(), "duplicate fixture in CASES");
    assert_eq!(on_disk, in_table, "tests/bad_input/*.toml and CASES differ");
    assert!(
        CASES.len() >= 80,
        "issue 22: at least 80 bad-input fixtures"
    );
    for c in CASES {
        assert!(!c.runs.is_empty(), "{}: no command", c.fixture);
        if let Some(at) = c.at {
            assert!(
                dir.join(at).is_file(),
                "{}: `at` {at} is missing",
                c.fixture
            );
        }
    }
}

#[test]
fn unbalance_rejects_bad_input_before_writing_anything() {
    for c in ["zeta_ge_1.toml", "nan_value.toml", "syntax_error.toml"] {
        let out = TempDir::new("bad-input");
        let o = out.path().display().to_string();
        let path = fixture(&format!("bad_input/{c}"));
        let args = [
            "unbalance",
            &path.display().to_string(),
            "--speeds-rpm",
            "0:1000:3",
            "--out",
            &o,
        ]
        .map(String::from);
        let run = whirl_limited(&args, LIMIT);
        let line = run.expect_bad_input();
        let case = CASES.iter().find(|x| x.fixture == c).expect("in CASES");
        let p = message_problems(case, line);
        assert!(p.is_empty(), "{}: {line}\n{}", run.cmdline, p.join("\n"));
        assert!(
            !out.path().exists(),
            "`whirl unbalance` created {o} for a bad model"
        );
    }
}

#[test]
fn crlf_line_endings_keep_line_numbers() {
    let src = std::fs::read_to_string(fixture("bad_input/negative_length.toml")).expect("fixture");
    let line = defect_line(&src).expect("marker");
    let dir = TempDir::new("crlf");
    std::fs::create_dir_all(dir.path()).expect("temp dir");
    let path = dir.join("negative_length_crlf.toml");
    std::fs::write(&path, src.replace('\n', "\r\n")).expect("write CRLF copy");
    let shown = path.display().to_string();
    let run = whirl(["check", &shown]);
    let msg = run.expect_bad_input();
    assert!(msg.starts_with(&format!("error: {shown}:{line}:")), "{msg}");
    assert!(
        msg.contains("field `rotor[0].section[1].length`: "),
        "{msg}"
    );
}
