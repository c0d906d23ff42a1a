//! Finite but absurd numbers and unbounded counts (issue 22, items 1, 2
//! and 4): each is refused at validation with the field named, where it
//! used to pass and then abort ("capacity overflow", a 16 TB allocation),
//! hang, or fail later with "singular matrix in mass matrix" naming no
//! field. The limits are `whirl::model::limits` (docs/model-file.md,
//! "Limits").

use crate::common::example;
use whirl::model::Model;
use whirl::solve::problem::TransientProblem;

/// The shipped example `name` with the first line starting with `key =`
/// replaced by `key = value`.
fn mutated(name: &str, key: &str, value: &str) -> String {
    let src = std::fs::read_to_string(example(name)).unwrap();
    let mut done = false;
    let out: Vec<String> = src
        .lines()
        .map(|l| {
            let t = l.trim_start();
            if !done && t.starts_with(key) && t[key.len()..].trim_start().starts_with('=') {
                done = true;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "{name} has no `{key} =` line");
    out.join("\n")
}

fn refused(name: &str, key: &str, value: &str, field: &str, reason: &str) {
    let src = mutated(name, key, value);
    // next to the example, for its includes (unique per call: tests run in
    // parallel)
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let path =
        example(name).with_file_name(format!(".input_errors_{}_{k}.toml", std::process::id()));
    std::fs::write(&path, src).unwrap();
    let got = Model::from_file(&path);
    std::fs::remove_file(&path).unwrap();
    let e = match got {
        Err(e) => e,
        Ok(m) => panic!(
            "{name} with {key} = {value} was accepted: {:?}",
            m.meta.name
        ),
    };
    assert_eq!(e.field, field, "{name}, {key} = {value}: {e}");
    assert!(e.reason.contains(reason), "{name}, {key} = {value}: {e}");
}

#[test]
fn unbounded_counts_are_refused() {
    // was: capacity overflow (exit 101) / 1.6 GB abort in simulate
    for v in ["9223372036854775807", "100000000"] {
        refused(
            "rotor_casing_nes/rub.toml",
            "blades",
            v,
            "contact[0].blades",
            "1000 blades",
        );
    }
    // was: `check` hung for more than 30 s
    refused(
        "aero_engine/clearance_0.toml",
        "balls",
        "9223372036854775807",
        "ball_bearing[0].balls",
        "1000 balls",
    );
    refused(
        "two_disk_rotor.toml",
        "n_elements",
        "5001",
        "rotor[0].section[0].n_elements",
        "≤ 5000",
    );
}

#[test]
fn absurd_magnitudes_name_their_field() {
    let beyond = "beyond the largest magnitude";
    refused(
        "two_disk_rotor.toml",
        "youngs_modulus",
        "1e308",
        "material[0].youngs_modulus",
        beyond,
    );
    refused(
        "two_disk_rotor.toml",
        "length",
        "1e308",
        "rotor[0].section[0].length",
        beyond,
    );
    refused(
        "two_disk_rotor.toml",
        "kyy",
        "1e308",
        "bearing[0].kyy",
        beyond,
    );
    refused(
        "two_disk_rotor.toml",
        "outer_diameter",
        "1e-308",
        "rotor[0].section[0].outer_diameter",
        "below the smallest positive magnitude",
    );
    refused(
        "two_disk_rotor.toml",
        "magnitude",
        "1e308",
        "unbalance[0].magnitude",
        beyond,
    );
}

/// m·e ≤ 10·M·r: 1 kg·m on paper 001's 1.47 kg rotor of 4 cm radius would
/// put its centre of mass 0.68 m off the axis. The shipped 1e-5 kg·m and
/// a hundred times it are accepted.
#[test]
fn an_unbalance_beyond_the_rotor_is_refused() {
    refused(
        "two_disk_rotor.toml",
        "magnitude",
        "1.0",
        "unbalance[0].magnitude",
        "centre of mass",
    );
    for ok in ["1e-5", "1e-3"] {
        let src = mutated("two_disk_rotor.toml", "magnitude", ok);
        Model::from_toml_str(&src, "two_disk_rotor.toml").unwrap();
    }
}

/// A fixed-step run of more than 1e10 steps is refused (dt = 1e-15 s on a
/// 2 s run: 2e15 steps); one whose record would exceed the memory budget
/// is refused before it starts with the estimate (dt = 1e-9 s: 2e9 samples
/// × 6 columns × 8 B = 89 GiB), naming `record_every`; recording every
/// 1000th step of the same run fits.
#[test]
fn runs_too_long_or_records_too_large_are_refused_before_they_start() {
    refused("two_disk_rotor.toml", "dt", "1e-15", "solver.dt", "steps");
    refused("two_disk_rotor.toml", "t_end", "1e12", "solver.dt", "steps");
    let src = mutated("two_disk_rotor.toml", "dt", "1e-9");
    let m = Model::from_toml_str(&src, "two_disk_rotor.toml").unwrap();
    let sys = whirl::build_system(&m).unwrap();
    let e = TransientProblem::from_model(&m, &sys).unwrap_err();
    assert_eq!(e.field, "solver.record_every", "{e}");
    assert!(e.reason.contains("GiB"), "{e}");
    let mut m = m;
    m.solver.as_mut().unwrap().record_every = Some(100_000);
    TransientProblem::from_model(&m, &sys).unwrap();
}
