//! Validation cases shipped with whirl: each compares a computed quantity
//! with an independent value (closed form, a paper's number, a second
//! method) under a stated tolerance. `whirl validate` runs them and prints
//! the table; the integration tests assert that every row passes;
//! `docs/validation.md` lists them with their sources.

mod absorber;
pub mod contact;
mod drive;
mod hb;
pub mod paper000;
mod paper001;
mod paper002;
mod paper003;
mod paper004;
mod transient;

use crate::solve::transient::{RunStatus, TransientResult};
use serde::Serialize;

/// How a row's computed value is judged against the expected one.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// |computed − expected| ≤ tolerance·|expected|.
    Relative,
    /// |computed − expected| ≤ tolerance.
    Absolute,
    /// computed > expected (tolerance unused).
    Above,
    /// computed < expected (tolerance unused).
    Below,
    /// A reported value without a pass criterion (always passes; the
    /// expected column holds the nominal value it is compared with in prose).
    Report,
}

/// One line of the validation table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Case name.
    pub case: String,
    /// What is compared.
    pub quantity: String,
    /// Independent value.
    pub expected: f64,
    /// whirl's value.
    pub computed: f64,
    /// Tolerance (meaning set by the criterion).
    pub tolerance: f64,
    /// Criterion.
    pub criterion: Criterion,
    /// Whether the row passes.
    pub pass: bool,
}

impl Row {
    /// A row judged by `criterion` (a NaN never passes).
    pub fn new(
        case: &str,
        quantity: impl Into<String>,
        expected: f64,
        computed: f64,
        tolerance: f64,
        criterion: Criterion,
    ) -> Row {
        let pass = match criterion {
            Criterion::Relative => (computed - expected).abs() <= tolerance * expected.abs(),
            Criterion::Absolute => (computed - expected).abs() <= tolerance,
            Criterion::Above => computed > expected,
            Criterion::Below => computed < expected,
            Criterion::Report => computed.is_finite(),
        };
        Row {
            case: case.into(),
            quantity: quantity.into(),
            expected,
            computed,
            tolerance,
            criterion,
            pass,
        }
    }

    /// The criterion as text, e.g. `rel ≤ 5e-3`, `> expected`.
    pub fn criterion_text(&self) -> String {
        match self.criterion {
            // `{:e}`: the shortest exact form (0.15 is 1.5e-1, not 1e-1)
            Criterion::Relative => format!("rel ≤ {:e}", self.tolerance),
            Criterion::Absolute => format!("abs ≤ {:e}", self.tolerance),
            Criterion::Above => "> expected".into(),
            Criterion::Below => "< expected".into(),
            Criterion::Report => "reported".into(),
        }
    }
}

impl std::fmt::Display for Row {
    /// One table line: case, quantity, expected, computed, criterion, pass.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:<30} {:<72} {:>14.7e} {:>14.7e} {:>12} {}",
            self.case,
            self.quantity,
            self.expected,
            self.computed,
            self.criterion_text(),
            if self.pass { "pass" } else { "FAIL" }
        )
    }
}

/// A validation case.
#[derive(Debug, Clone, Copy)]
pub struct Case {
    /// Unique name.
    pub name: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// Where the independent values come from.
    pub source: &'static str,
    /// Runs the case; an error means it could not be computed (a failure).
    pub run: fn() -> Result<Vec<Row>, String>,
}

/// All shipped cases, in table order.
pub fn cases() -> Vec<Case> {
    let mut c = transient::cases();
    c.extend(contact::cases());
    c.extend(paper001::cases());
    c.extend(paper002::cases());
    c.extend(paper000::cases());
    c.extend(paper003::cases());
    c.extend(paper004::cases());
    c.extend(drive::cases());
    c.extend(absorber::cases());
    c.extend(hb::cases());
    c
}

/// Run one case by name: its rows, or an error when it is unknown or failed
/// to compute.
pub fn run_case(name: &str) -> Result<Vec<Row>, String> {
    let case = cases()
        .into_iter()
        .find(|c| c.name == name)
        .ok_or_else(|| format!("no validation case `{name}`"))?;
    (case.run)()
}

/// The two-disk rotor of paper 001 shipped in `examples/`.
pub(crate) fn two_disk_rotor() -> Result<crate::system::System, String> {
    let src = include_str!("../../../../examples/two_disk_rotor.toml");
    let m = crate::model::Model::from_toml_str(src, "examples/two_disk_rotor.toml")
        .map_err(|e| e.to_string())?;
    crate::build_system(&m).map_err(|e| e.to_string())
}

/// A model file of the repository's `examples/FOLDER/` (with its includes).
pub(crate) fn example_model(folder: &str, name: &str) -> Result<crate::model::Model, String> {
    let path = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples"))
        .join(folder)
        .join(name);
    crate::model::Model::from_file(&path).map_err(|e| e.to_string())
}

/// Run `sw` over `model` and return per case the first parameter's value
/// and the result columns `cols`; a case that did not complete is an
/// error naming `what`, the parameter value and the status.
pub(crate) fn sweep_columns(
    model: &crate::model::Model,
    sw: &crate::sweep::Sweep,
    cols: &[&str],
    what: &str,
) -> Result<Vec<(f64, Vec<f64>)>, String> {
    let schema = crate::sweep::schema(model).map_err(|e| e.to_string())?;
    let idx = cols
        .iter()
        .map(|c| {
            schema
                .numbers
                .iter()
                .position(|x| x == c)
                .ok_or(format!("{what}: no {c} column"))
        })
        .collect::<Result<Vec<usize>, String>>()?;
    let results = crate::sweep::run(sw, model, &schema, &sw.cases(), &|_| {}, None);
    results
        .iter()
        .map(|r| {
            if r.status != "completed" {
                return Err(format!(
                    "{what} at {} = {}: {} {}",
                    sw.params[0].path, r.case.values[0], r.status, r.error
                ));
            }
            Ok((
                r.case.values[0],
                idx.iter().map(|&k| r.values.numbers[k]).collect(),
            ))
        })
        .collect()
}

/// Build a system from model text.
pub(crate) fn system_from_str(src: &str) -> Result<crate::system::System, String> {
    let m = crate::model::Model::from_toml_str(src, "<validation>").map_err(|e| e.to_string())?;
    crate::build_system(&m).map_err(|e| e.to_string())
}

/// A lumped body (mass m, springs k and dampers c to ground in y and z)
/// beside an uncoupled short rotor (a model needs one): exactly a damped
/// oscillator per direction.
pub(crate) fn body_model(name: &str, m: f64, k: f64, c: f64) -> String {
    format!(
        "[[material]]\nname='s'\ndensity=7800.0\nyoungs_modulus=2e11\npoisson_ratio=0.3\n[[rotor]]\nmaterial='s'\n[[rotor.section]]\nlength=0.2\nouter_diameter=0.02\n[[bearing]]\nnode=1\nkyy=1e7\nkzz=1e7\n[[bearing]]\nnode=2\nkyy=1e7\nkzz=1e7\n[[body]]\nname='{name}'\nmass={m}\nky={k}\nkz={k}\ncy={c}\ncz={c}\n"
    )
}

/// `r` if the run completed, else an error naming `what`, the status and
/// the diagnosis.
pub(crate) fn completed(r: TransientResult, what: &str) -> Result<TransientResult, String> {
    match r.status {
        RunStatus::Completed => Ok(r),
        s => Err(format!(
            "{what}: run {}: {}",
            s.as_str(),
            r.diagnosis.unwrap_or_default()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn criterion_text_shows_the_tolerance_exactly() {
        let text = |tol, c| Row::new("c", "q", 1.0, 1.0, tol, c).criterion_text();
        // a two-digit tolerance used to print rounded to one digit (0.15 as 1e-1)
        assert_eq!(text(0.15, Criterion::Relative), "rel ≤ 1.5e-1");
        assert_eq!(text(1e-6, Criterion::Relative), "rel ≤ 1e-6");
        assert_eq!(text(5e-3, Criterion::Absolute), "abs ≤ 5e-3");
    }
}
