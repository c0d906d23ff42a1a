//! Helpers shared by the integration tests.

use std::path::PathBuf;
use whirl::model::Model;
use whirl::system::System;

/// Path of a file under the repository's `examples/`.
pub fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// Parse + build, panicking with the error text (tests only).
pub fn system_from_str(src: &str) -> System {
    let m = Model::from_toml_str(src, "test.toml").unwrap_or_else(|e| panic!("{e}"));
    whirl::build_system(&m).unwrap_or_else(|e| panic!("{e}"))
}

/// Relative difference.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Run a shipped validation case and assert that every row passes,
/// printing the table (visible with `--nocapture`).
pub fn assert_case(name: &str) {
    let rows = whirl::validation::run_case(name).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(!rows.is_empty(), "{name}: no rows");
    for r in &rows {
        eprintln!("{r}");
    }
    let failed: Vec<_> = rows.iter().filter(|r| !r.pass).collect();
    assert!(failed.is_empty(), "{name}: failing rows {failed:#?}");
}

/// The speed branch's harmonic-balance problem of a model's structure and
/// elements, at the default settings.
pub fn speed_problem<'a>(
    model: &whirl::model::Model,
    sys: &'a System,
) -> whirl::solve::hb::HbProblem<'a> {
    let parts = whirl::solve::problem::SteadyParts::from_model(model, sys).unwrap();
    whirl::solve::hb::HbProblem::new(
        sys,
        parts.elements,
        parts.loads,
        whirl::solve::hb::HbSettings::default(),
        whirl::solve::hb::Parameter::Speed,
    )
    .unwrap()
}
