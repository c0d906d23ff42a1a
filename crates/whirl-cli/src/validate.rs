//! `whirl validate`: run the shipped validation cases and print the table.

use crate::Failure;
use serde_json::json;
use std::path::Path;
use std::time::Instant;
use whirl::validation::{cases, Row};
use whirl_io::json_number;

/// `whirl validate [--case NAME]… [--json FILE]`.
pub fn validate(only: &[String], json_out: Option<&Path>) -> Result<(), Failure> {
    let all = cases();
    if let Some(bad) = only
        .iter()
        .find(|n| !all.iter().any(|c| c.name == n.as_str()))
    {
        let names: Vec<&str> = all.iter().map(|c| c.name).collect();
        return Err(Failure::Input(format!(
            "no validation case `{bad}`; the cases are: {}",
            names.join(", ")
        )));
    }
    let selected: Vec<_> = all
        .into_iter()
        .filter(|c| only.is_empty() || only.iter().any(|n| n == c.name))
        .collect();
    let mut rows: Vec<Row> = Vec::new();
    let mut errors: Vec<(String, String)> = Vec::new();
    let mut timing = Vec::new();
    say!(
        "{:<30} {:<72} {:>14} {:>14} {:>12} {}",
        "case",
        "quantity",
        "expected",
        "computed",
        "tolerance",
        "pass"
    );
    for c in &selected {
        let start = Instant::now();
        match (c.run)() {
            Ok(rs) => {
                for r in &rs {
                    say!("{r}");
                }
                rows.extend(rs);
            }
            Err(e) => {
                say!("{:<30} could not be computed: {e}", c.name);
                errors.push((c.name.to_string(), e));
            }
        }
        timing.push((c.name, start.elapsed().as_secs_f64()));
    }
    let failed = rows.iter().filter(|r| !r.pass).count() + errors.len();
    say!(
        "{} rows, {} passed, {} failed ({} cases)",
        rows.len() + errors.len(),
        rows.len() + errors.len() - failed,
        failed,
        selected.len()
    );
    if let Some(p) = json_out {
        let doc = json!({
            "whirl_version": env!("CARGO_PKG_VERSION"),
            "cases": selected.iter().zip(&timing).map(|(c, (_, secs))| json!({
                "name": c.name,
                "description": c.description,
                "source": c.source,
                "wall_time_s": secs,
                "error": errors.iter().find(|(n, _)| n == c.name).map(|(_, e)| e),
            })).collect::<Vec<_>>(),
            "rows": rows.iter().map(|r| json!({
                "case": r.case,
                "quantity": r.quantity,
                "expected": json_number(r.expected),
                "computed": json_number(r.computed),
                "tolerance": r.tolerance,
                "criterion": r.criterion,
                "criterion_text": r.criterion_text(),
                "pass": r.pass,
            })).collect::<Vec<_>>(),
            "passed": failed == 0,
        });
        if let Some(parent) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            whirl_io::ensure_dir(parent)?;
        }
        whirl_io::write_json(p, &doc)?;
    }
    if failed > 0 {
        return Err(Failure::Failed(format!("{failed} validation rows failed")));
    }
    Ok(())
}
