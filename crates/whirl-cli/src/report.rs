//! `--report`: the HTML run report (`DIR/report.html`), filled from the
//! command's `summary.json` document — the same values, read back from the
//! JSON rather than recomputed — and the figures the command wrote.
//!
//! The page itself (layout, escaping, inline SVG) is `whirl_plot::report`;
//! this module only chooses the sections and tables of each command.

use crate::Failure;
use serde_json::Value;
use std::path::Path;
use whirl_plot::{Block, Level, Report, ReportFigure, Section, Table};

/// A number for a table: integers as such, otherwise four significant
/// digits (scientific outside 1e-3 ≤ |x| < 1e5), with `unit` after a space;
/// `—` for a missing value (JSON null, e.g. a non-finite number).
pub fn number(v: &Value, unit: &str) -> String {
    let text = match v {
        Value::Number(n) if n.is_u64() || n.is_i64() => n.to_string(),
        Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            let a = x.abs();
            if x == 0.0 {
                "0".into()
            } else if (1e-3..1e5).contains(&a) {
                let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
                format!("{x:.decimals$}")
            } else {
                format!("{x:.3e}")
            }
        }
        Value::String(s) => s.clone(),
        Value::Bool(b) => b.to_string(),
        _ => return "—".into(),
    };
    if unit.is_empty() {
        text
    } else {
        format!("{text} {unit}")
    }
}

/// A text field (`—` when absent or null).
fn text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Null => "—".into(),
        other => number(other, ""),
    }
}

/// The header facts common to every command.
fn facts(summary: &Value, command: &str) -> Vec<(String, String)> {
    let mut f = vec![("model file".to_string(), text(&summary["model"]))];
    if let Some(d) = summary["description"].as_str().filter(|d| !d.is_empty()) {
        f.push(("description".into(), d.into()));
    }
    f.push(("command".into(), command.into()));
    f.push((
        "whirl version".into(),
        summary["whirl_version"]
            .as_str()
            .unwrap_or(env!("CARGO_PKG_VERSION"))
            .into(),
    ));
    if let Some(h) = summary["model_sha256"].as_str() {
        f.push(("model SHA-256".into(), h.into()));
    }
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    f.push(("generated".into(), whirl_plot::utc_timestamp(now)));
    f
}

fn title(summary: &Value, what: &str) -> String {
    let name = summary["name"]
        .as_str()
        .filter(|n| !n.is_empty())
        .map(str::to_string)
        .unwrap_or_else(|| {
            Path::new(summary["model"].as_str().unwrap_or("model"))
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default()
        });
    format!("{what}: {name}")
}

fn figures_section(figures: Vec<ReportFigure>) -> Option<Section> {
    (!figures.is_empty()).then(|| Section {
        heading: "Figures".into(),
        blocks: figures.into_iter().map(Block::Figure).collect(),
    })
}

/// The report of `whirl simulate` from its summary and figures.
pub fn simulate(summary: &Value, figures: Vec<ReportFigure>) -> Report {
    let s = summary;
    let mut sections = Vec::new();

    // run summary
    let status = s["status"].as_str().unwrap_or("unknown");
    let t_end = number(&s["t_end"], "s");
    let t_req = number(&s["t_end_requested"], "s");
    let warnings: Vec<&str> = s["warnings"]
        .as_array()
        .into_iter()
        .flatten()
        .filter_map(|w| w["message"].as_str())
        .collect();
    let notice = match status {
        "completed" if warnings.is_empty() => Block::Notice {
            level: Level::Ok,
            text: format!("Completed: simulated {t_end} of {t_req}."),
        },
        "completed" => Block::Notice {
            level: Level::Warning,
            text: format!(
                "Completed: simulated {t_end} of {t_req}, with {} warning{} below.",
                warnings.len(),
                if warnings.len() == 1 { "" } else { "s" }
            ),
        },
        "diverged" => Block::Notice {
            level: Level::Error,
            text: format!(
                "Diverged at t = {t_end} of {t_req}: {}. The results below are up to the last good step.",
                text(&s["diagnosis"])
            ),
        },
        other => Block::Notice {
            level: Level::Warning,
            text: format!(
                "{other} at t = {t_end} of {t_req}{}.",
                s["diagnosis"]
                    .as_str()
                    .map(|d| format!(": {d}"))
                    .unwrap_or_default()
            ),
        },
    };
    let mut run = Table::key_value("Solver and statistics")
        .with_pair("status", status)
        .with_pair("simulated time", format!("{t_end} of {t_req}"))
        .with_pair("steps", number(&s["steps"], ""))
        .with_pair("rejected steps", number(&s["rejected_steps"], ""))
        .with_pair("events", number(&s["events"], ""))
        .with_pair(
            "Newton iterations per step",
            format!(
                "max {}, mean {}",
                number(&s["newton_iterations_max"], ""),
                number(&s["newton_iterations_mean"], "")
            ),
        )
        .with_pair("factorizations", number(&s["factorizations"], ""))
        .with_pair("recorded samples", number(&s["samples"], ""))
        .with_pair(
            "energy balance residual",
            number(&s["energy_residual"], "(relative)"),
        )
        .with_pair("wall time (integration)", number(&s["wall_time_s"], "s"));
    if s["multiplier_updates"].as_u64().unwrap_or(0) > 0 || s["impulses"].as_u64().unwrap_or(0) > 0
    {
        // augmented-Lagrangian contacts
        run = run
            .with_pair(
                "multiplier-update rounds",
                format!(
                    "{} ({} steps at the limit)",
                    number(&s["multiplier_updates"], ""),
                    number(&s["augmentation_limit_steps"], "")
                ),
            )
            .with_pair("rigid-contact impulses", number(&s["impulses"], "steps"));
    }
    if !s["plots_seconds"].is_null() {
        run = run.with_pair("wall time (figures)", number(&s["plots_seconds"], "s"));
    }
    let mut solver = Table::key_value("Solver settings");
    if let Some(m) = s["solver"].as_object() {
        for (k, v) in m {
            solver = solver.with_pair(k.replace('_', " "), text(v));
        }
    }
    let e = &s["energy"];
    let energy =
        Table::key_value("Energy balance (input work = Δ kinetic + Δ potential + dissipated)")
            .with_pair("input work", number(&e["input_work_j"], "J"))
            .with_pair(
                "work of the force elements",
                number(&e["element_work_j"], "J"),
            )
            .with_pair("Δ kinetic energy", number(&e["delta_kinetic_j"], "J"))
            .with_pair("Δ potential energy", number(&e["delta_potential_j"], "J"))
            .with_pair("dissipated", number(&e["dissipated_j"], "J"))
            .with_pair("circulatory work", number(&e["circulatory_j"], "J"))
            .with_pair("relative residual", number(&s["energy_residual"], ""));
    sections.push(Section {
        heading: "Run summary".into(),
        blocks: [notice]
            .into_iter()
            .chain(warnings.iter().map(|w| Block::Notice {
                level: Level::Warning,
                text: format!("Warning: {w}"),
            }))
            .chain([
                Block::Table(run),
                Block::Table(solver),
                Block::Table(energy),
            ])
            .collect(),
    });

    // contacts and rub classification
    if let Some(contacts) = s["contacts"].as_object().filter(|c| !c.is_empty()) {
        let mut t = Table::new(
            "Contact statistics (whole observed run, every step)",
            &[
                "contact",
                "contact fraction",
                "impacts",
                "longest contact",
                "max normal force",
                "mean normal force in contact",
            ],
        );
        for (name, c) in contacts {
            t = t.with_row([
                name.clone(),
                number(&c["contact_fraction"], ""),
                number(&c["impacts"], ""),
                number(&c["longest_contact_s"], "s"),
                number(&c["max_normal_force_n"], "N"),
                number(&c["mean_normal_force_in_contact_n"], "N"),
            ]);
        }
        let mut blocks = vec![Block::Table(t)];
        let k = &s["classification"];
        if k.is_object() {
            let w = &k["window"];
            blocks.push(Block::Table(
                Table::key_value("Rub classification (steady window: last fifth of the record)")
                    .with_pair("rub", text(&k["rub"]).replace('_', " "))
                    .with_pair("whirl direction", text(&k["whirl"]))
                    .with_pair(
                        "whirl from",
                        k["whirl_channels"]
                            .as_array()
                            .map(|c| c.iter().map(text).collect::<Vec<_>>().join(", "))
                            .unwrap_or_else(|| "—".into()),
                    )
                    .with_pair(
                        "angular momentum ⟨y ż − z ẏ⟩",
                        number(&k["angular_momentum_m2_s"], "m²/s"),
                    )
                    .with_pair(
                        "window",
                        format!(
                            "{} to {} ({} revolutions)",
                            number(&w["from_s"], "s"),
                            number(&w["to_s"], "s"),
                            number(&w["revolutions"], "")
                        ),
                    ),
            ));
            if let Some(per) = k["contacts"].as_object().filter(|c| !c.is_empty()) {
                let mut t = Table::new(
                    "Rub classification per contact (steady window)",
                    &[
                        "contact",
                        "rub",
                        "contact fraction",
                        "impacts per revolution",
                    ],
                );
                for (name, c) in per {
                    t = t.with_row([
                        name.clone(),
                        text(&c["rub"]).replace('_', " "),
                        number(&c["contact_fraction"], ""),
                        number(&c["impacts_per_rev"], ""),
                    ]);
                }
                blocks.push(Block::Table(t));
            }
        }
        sections.push(Section {
            heading: "Contact and rub".into(),
            blocks,
        });
    }

    // spectral lines
    if let Some(peaks) = s["spectrum_peaks"].as_array().filter(|p| !p.is_empty()) {
        let channel = peaks[0]["channel"].as_str().unwrap_or("");
        let unit = s["probes"][channel]["unit"].as_str().unwrap_or("");
        let mut t = Table::new(
            format!("Dominant spectral lines of {channel} (Hann window, second half of the record), strongest first"),
            &["frequency", "order", "amplitude"],
        );
        for p in peaks {
            t = t.with_row([
                number(&p["frequency_hz"], "Hz"),
                text(&p["order"]),
                number(&p["amplitude"], unit),
            ]);
        }
        sections.push(Section {
            heading: "Spectrum".into(),
            blocks: vec![Block::Table(t)],
        });
    }

    // probes
    if let Some(probes) = s["probes"].as_object().filter(|p| !p.is_empty()) {
        let mut t = Table::new("Recorded channels", &["channel", "min", "max", "RMS"]);
        for (name, p) in probes {
            let u = p["unit"].as_str().unwrap_or("");
            t = t.with_row([
                name.clone(),
                number(&p["min"], u),
                number(&p["max"], u),
                number(&p["rms"], u),
            ]);
        }
        sections.push(Section {
            heading: "Channels".into(),
            blocks: vec![Block::Table(t)],
        });
    }
    sections.extend(figures_section(figures));
    Report {
        title: title(s, "Run report"),
        facts: facts(s, "whirl simulate"),
        sections,
    }
}

/// The report of `whirl unbalance`: response peaks and the figure.
pub fn unbalance(summary: &Value, figures: Vec<ReportFigure>) -> Report {
    let s = summary;
    let g = &s["speeds_rpm"];
    let mut t = Table::new(
        "Response peaks",
        &["node", "direction", "speed", "frequency", "amplitude"],
    );
    for p in s["peaks"].as_array().into_iter().flatten() {
        t = t.with_row([
            text(&p["label"]),
            text(&p["direction"]),
            number(&p["speed_rpm"], "rpm"),
            number(&p["frequency_hz"], "Hz"),
            number(&p["amplitude_m"], "m"),
        ]);
    }
    let mut sections = vec![Section {
        heading: "Unbalance response".into(),
        blocks: vec![
            Block::Text(format!(
                "Steady unbalance response at {} speeds from {} to {}.",
                number(&g["count"], ""),
                number(&g["from"], "rpm"),
                number(&g["to"], "rpm")
            )),
            Block::Table(t),
        ],
    }];
    sections.extend(figures_section(figures));
    Report {
        title: title(s, "Unbalance response"),
        facts: facts(s, "whirl unbalance"),
        sections,
    }
}

/// The report of `whirl campbell`: critical speeds and the diagram.
pub fn campbell(summary: &Value, figures: Vec<ReportFigure>) -> Report {
    let s = summary;
    let g = &s["speeds_rpm"];
    let mut t = Table::new("Critical speeds", &["speed", "frequency", "whirl"]);
    for c in s["critical_speeds"].as_array().into_iter().flatten() {
        t = t.with_row([
            number(&c["speed_rpm"], "rpm"),
            number(&c["frequency_hz"], "Hz"),
            text(&c["whirl"]),
        ]);
    }
    let mut sections = vec![Section {
        heading: "Campbell diagram".into(),
        blocks: vec![
            Block::Text(format!(
                "Damped natural frequencies at {} speeds from {} to {}; critical speeds of the {}× excitation.",
                number(&g["count"], ""),
                number(&g["from"], "rpm"),
                number(&g["to"], "rpm"),
                s["order"].as_f64().map_or("—".into(), |o| o.to_string())
            )),
            Block::Table(t),
        ],
    }];
    sections.extend(figures_section(figures));
    Report {
        title: title(s, "Campbell diagram"),
        facts: facts(s, "whirl campbell"),
        sections,
    }
}

/// The report of `whirl branch`: the branch, its bifurcations and orbits,
/// and the figures.
pub fn branch(summary: &Value, figures: Vec<ReportFigure>) -> Report {
    let s = summary;
    let par = &s["parameter"];
    let unit = par["unit"].as_str().unwrap_or("");
    let mut t = Table::new(
        "Bifurcations",
        &["kind", "parameter", "after point", "|multiplier|"],
    );
    for f in s["bifurcations"].as_array().into_iter().flatten() {
        t = t.with_row([
            text(&f["kind"]),
            number(&f["parameter"], unit),
            number(&f["after_point"], ""),
            number(&f["multiplier_abs"], ""),
        ]);
    }
    let mut blocks = vec![
        Block::Text(format!(
            "Periodic steady states by harmonic balance ({} harmonics, period of {} forcing period(s), {} samples, {} unknowns after condensation of {} DOFs) continued in {} from {} to {}: {} points, stopped: {}{}.",
            number(&s["harmonics"], ""),
            number(&s["subharmonic"], ""),
            number(&s["samples"], ""),
            number(&s["unknowns"], ""),
            number(&s["dofs"], ""),
            text(&par["path"]),
            number(&par["from"], unit),
            number(&par["to"], unit),
            number(&s["points"], ""),
            text(&s["stop"]),
            s["diagnosis"]
                .as_str()
                .map_or(String::new(), |d| format!(" ({d})")),
        )),
        Block::Table(t),
    ];
    if let Some(orbits) = s["orbits"].as_array().filter(|o| !o.is_empty()) {
        let mut o = Table::new(
            "Orbits written",
            &[
                "orbit",
                "parameter",
                "near point",
                "stability",
                "|multiplier|",
            ],
        );
        for r in orbits {
            o = o.with_row([
                number(&r["orbit"], ""),
                number(&r["parameter"], unit),
                number(&r["near_point"], ""),
                text(&r["stability"]),
                number(&r["max_multiplier_abs"], ""),
            ]);
        }
        blocks.push(Block::Table(o));
    }
    for n in s["notes"].as_array().into_iter().flatten() {
        blocks.push(Block::Text(text(n)));
    }
    let mut sections = vec![Section {
        heading: "Branch".into(),
        blocks,
    }];
    sections.extend(figures_section(figures));
    Report {
        title: title(s, "Periodic steady states"),
        facts: facts(s, "whirl branch"),
        sections,
    }
}

/// Writes `report` to `DIR/report.html`; returns the path written.
pub fn write(report: &Report, dir: &Path) -> Result<std::path::PathBuf, Failure> {
    let path = dir.join("report.html");
    whirl_plot::write_report(report, &path)
        .map_err(|e| Failure::Failed(format!("cannot write the report: {e}")))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::number;
    use serde_json::json;

    #[test]
    fn numbers_read_well() {
        assert_eq!(number(&json!(20000), ""), "20000");
        assert_eq!(number(&json!(3.8123456), "N"), "3.812 N");
        assert_eq!(number(&json!(0.0123456), ""), "0.01235");
        assert_eq!(number(&json!(1234.5678), "rpm"), "1235 rpm");
        assert_eq!(number(&json!(2.68989e-3), "m"), "0.002690 m");
        assert_eq!(number(&json!(1.5e-9), ""), "1.500e-9");
        assert_eq!(number(&json!(-2.5e7), "J"), "-2.500e7 J");
        assert_eq!(number(&json!(0.0), "s"), "0 s");
        assert_eq!(number(&json!(null), "s"), "—");
    }
}
