//! `whirl simulate`: a transient run of a model file, written as
//! `timeseries.parquet` (+ optional CSV), `events.csv` and `summary.json`,
//! with `--plots` the figures (PNG + SVG) and with `--report` the HTML run
//! report `report.html` (timed: `report_seconds` in `summary.json`).

use crate::outdir::{self, Files};
use crate::Failure;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;
use sha2::{Digest, Sha256};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;
use whirl::model::Model;
use whirl::solve::problem::TransientProblem;
use whirl::solve::transient::{Control, ProbeKind, RunStatus, TransientResult};
use whirl_io::{json_number, num, write_json, Csv};
use whirl_io::{write_parquet, ColumnRef};

/// Unit of a channel.
fn unit(sys: &whirl::system::System, p: &whirl::solve::transient::Probe) -> &'static str {
    let rot = !sys.dofs.is_translation(p.dof);
    match (p.kind, rot) {
        (ProbeKind::Displacement, false) => "m",
        (ProbeKind::Displacement, true) => "rad",
        (ProbeKind::Velocity, false) => "m/s",
        (ProbeKind::Velocity, true) => "rad/s",
        (ProbeKind::Acceleration, false) => "m/s^2",
        (ProbeKind::Acceleration, true) => "rad/s^2",
        (ProbeKind::Speed, _) => "rad/s",
        (ProbeKind::Angle, _) => "rad",
        (ProbeKind::Element { .. }, _) => "",
    }
}

/// The progress bar: hidden until the run has taken a second, and only on
/// a terminal.
fn progress(t_end: f64) -> (ProgressBar, Arc<dyn Fn(f64) + Send + Sync>) {
    let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::hidden());
    if let Ok(style) = ProgressStyle::with_template(
        "{bar:40} {percent:>3}%  t = {msg} s  elapsed {elapsed}  ETA {eta}",
    ) {
        bar.set_style(style);
    }
    let shown = AtomicBool::new(false);
    let start = Instant::now();
    let b = bar.clone();
    let cb = Arc::new(move |t: f64| {
        if !shown.load(Ordering::Relaxed) && start.elapsed().as_secs_f64() > 1.0 {
            shown.store(true, Ordering::Relaxed);
            b.set_draw_target(ProgressDrawTarget::stderr());
        }
        b.set_position((1000.0 * t / t_end).clamp(0.0, 1000.0) as u64);
        b.set_message(format!("{t:.4}"));
    });
    (bar, cb)
}

/// What `whirl simulate` writes besides the time series.
#[derive(Clone, Copy, Debug, Default)]
pub struct Outputs {
    /// `timeseries.csv`.
    pub csv: bool,
    /// The figures (PNG + SVG).
    pub plots: bool,
    /// `report.html` (implies `plots`).
    pub report: bool,
}

/// `whirl simulate`.
pub fn simulate(path: &Path, out: &Path, outputs: Outputs, quiet: bool) -> Result<(), Failure> {
    let Outputs { csv, report, .. } = outputs;
    let plots = outputs.plots || report;
    let model = Model::from_file(path)?;
    let sys = whirl::build_system(&model).map_err(crate::commands::placed(path))?;
    let mut run =
        TransientProblem::from_model(&model, &sys).map_err(|e| Model::place_error(path, e))?;
    // Ctrl-C, SIGTERM and SIGHUP stop the run at its next step
    let cancel = crate::interrupt::flag();
    let (bar, cb) = progress(run.t_end());
    run.set_control(Control {
        cancel: Some(cancel),
        progress: if quiet { None } else { Some(cb) },
    });
    let r = run.run(&sys)?;
    bar.finish_and_clear();
    outdir::prepare(out)?;
    let src = std::fs::read(path).unwrap_or_default();
    let hash = format!("{:x}", Sha256::digest(&src));
    let ctx = figure_context(&model, &sys, path);
    // the figures are built first, so that summary.json lists every file
    // the run writes before the first figure is
    let started = Instant::now();
    let figs = if plots {
        crate::figures::transient(&r, &ctx)
    } else {
        Vec::new()
    };
    let built = started.elapsed();
    let mut files = Files::new();
    files.add("timeseries.parquet");
    if csv {
        files.add("timeseries.csv");
    }
    if !r.events.is_empty() {
        files.add("events.csv");
    }
    files.add("summary.json");
    for (name, _) in &figs {
        files.add(format!("{name}.png")).add(format!("{name}.svg"));
    }
    if report {
        files.add("report.html");
    }
    let mut summary = write_outputs(path, out, &model, &sys, &run, &r, &ctx, &hash, csv, &files)?;
    let started = Instant::now();
    let drawn = if plots { draw(&figs, out)? } else { Vec::new() };
    let mut written: Vec<String> = drawn
        .iter()
        .map(|f| format!(", {}.png/.svg", f.name))
        .collect();
    if plots {
        summary["plots_seconds"] = json!((built + started.elapsed()).as_secs_f64());
    }
    if report {
        // the report step: page from the summary and the SVG already drawn,
        // written to DIR/report.html; its time goes into summary.json
        let started = Instant::now();
        let page = crate::report::simulate(&summary, drawn);
        crate::report::write(&page, out)?;
        let secs = started.elapsed().as_secs_f64();
        summary["report_seconds"] = json!(secs);
        written.push(format!(", report.html ({:.1} ms)", 1e3 * secs));
    }
    if plots || report {
        write_json(&out.join("summary.json"), &summary)?;
    }
    say!(
        "{}: {} at t = {:.6} s of {} s; {} steps{}, Newton max {}, energy residual {:.2e}, {:.3} s",
        path.display(),
        r.status.as_str(),
        r.t.last().copied().unwrap_or(0.0),
        run.t_end(),
        r.steps,
        if r.rejected_steps > 0 || !r.events.is_empty() {
            format!(
                " ({} rejected, {} events)",
                r.rejected_steps,
                r.events.len()
            )
        } else {
            String::new()
        },
        r.newton_iterations_max,
        r.energy.relative_residual,
        r.wall_time
    );
    // on stderr for a run that says "completed" (a stopped run's one line
    // already says it is not to be trusted whole; summary.json lists them
    // either way)
    if r.status == RunStatus::Completed {
        for w in summary["warnings"].as_array().into_iter().flatten() {
            eprintln!("warning: {}", w["message"].as_str().unwrap_or_default());
        }
    }
    say!(
        "wrote {}/timeseries.parquet{}, summary.json{}",
        out.display(),
        if csv { ", timeseries.csv" } else { "" },
        written.concat()
    );
    match r.status {
        RunStatus::Completed => Ok(()),
        RunStatus::Diverged => {
            let d = r.diagnosis.unwrap_or_default();
            Err(Failure::Failed(format!(
                "run {}: {d}; the results up to the last good step are in {} (status \"diverged\")",
                if whirl::solve::transient::stopped_by_limit(&d) {
                    "stopped at the displacement limit"
                } else {
                    "diverged"
                },
                out.display()
            )))
        }
        RunStatus::Interrupted => Err(Failure::Interrupted(format!(
            "{}; the results so far are in {} (status \"interrupted\")",
            r.diagnosis.unwrap_or_default(),
            out.display()
        ))),
    }
}

/// What the figures (and the classification) need from the model: the
/// constant running speed, the orbit pair at the first contact, the stator
/// boundary.
fn figure_context(
    model: &Model,
    sys: &whirl::system::System,
    path: &Path,
) -> crate::figures::TransientContext {
    use whirl::model::GeometryKind;
    let rpm = model.speed.as_ref().and_then(|s| {
        (s.ramp.is_none() && s.table.is_none())
            .then_some(s.constant_rpm())
            .flatten()
    });
    let mut orbit = model.contacts.first().and_then(|c| {
        let [y, z] = whirl::solve::transient::contact_rotor_dofs(model, sys, c)?;
        Some((y, z))
    });
    // no contact: the inner ring of the ball bearing whose ball loads are
    // recorded (else the first), with its outer ring
    let mut ring = None;
    if orbit.is_none() {
        let recorded = model.probes.iter().find_map(|p| {
            let b = p.bearing.as_ref()?;
            p.output.as_ref()?.strip_prefix("ball")?;
            (0..model.ball_bearings.len()).find(|&i| &model.ball_bearing_name(i) == b)
        });
        if let Some((inner, outer)) =
            whirl::solve::problem::ball_bearing_dofs(model, sys, recorded.unwrap_or(0))
        {
            orbit = Some((inner[0], inner[1]));
            ring = outer.map(|o| (o[0], o[1]));
        }
    }
    let bearings = (0..model.ball_bearings.len())
        .map(|i| {
            (
                model.ball_bearing_name(i),
                model.ball_bearing_raceways(i).cage_ratio(),
            )
        })
        .collect();
    let mut ctx = crate::figures::TransientContext {
        rpm,
        orbit,
        ring,
        bearings,
        circles: Vec::new(),
        stops: Vec::new(),
        model: crate::figures::model_name(model, path),
    };
    for c in &model.contacts {
        match c.geometry {
            // blades: the nominal casing gap (the reduced zones are not drawn)
            GeometryKind::Annular | GeometryKind::Blades => ctx.circles.extend(c.clearance),
            GeometryKind::Stops | GeometryKind::Pins => ctx.stops.extend(
                c.stops
                    .iter()
                    .map(|s| (s.angle_deg.to_radians(), s.clearance)),
            ),
        }
    }
    ctx
}

/// The `--plots` figures (what `figures::transient` built) into `out` as
/// PNG and SVG; returns each with its SVG text and caption (for the
/// report, without drawing twice).
fn draw(
    figs: &[(&'static str, whirl_plot::Figure)],
    out: &Path,
) -> Result<Vec<whirl_plot::ReportFigure>, Failure> {
    // each figure rendered (PNG, SVG) and written on its own thread: the
    // figures are independent, and the report step must stay well under
    // 0.3 s on a 2-core machine
    let rendered: Vec<Result<whirl_plot::ReportFigure, Failure>> = std::thread::scope(|scope| {
        let handles: Vec<_> = figs
            .iter()
            .map(|(name, fig)| {
                scope.spawn(move || -> Result<whirl_plot::ReportFigure, Failure> {
                    // PNG rasterised from the SVG text; both written
                    // atomically (temporary file, then rename)
                    let svg = whirl_plot::write_figure(fig, out, name)?;
                    Ok(whirl_plot::ReportFigure::new(
                        name.to_string(),
                        whirl_plot::caption_of(fig),
                        svg,
                    ))
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(Failure::Failed("a figure's renderer panicked".into())))
            })
            .collect()
    });
    let drawn = rendered.into_iter().collect::<Result<Vec<_>, _>>()?;
    Ok(drawn)
}

/// Writes the time series (and with `csv` its CSV copy), events and
/// `summary.json` (with `files`, every file the run writes); returns the
/// summary document (the report is built from it).
#[allow(clippy::too_many_arguments)]
fn write_outputs(
    path: &Path,
    out: &Path,
    model: &Model,
    sys: &whirl::system::System,
    run: &TransientProblem,
    r: &TransientResult,
    ctx: &crate::figures::TransientContext,
    hash: &str,
    csv: bool,
    files: &Files,
) -> Result<serde_json::Value, Failure> {
    let settings = run.settings();
    let units: serde_json::Map<String, serde_json::Value> = r
        .channels
        .iter()
        .map(|(p, _)| (p.name.clone(), json!(unit(sys, p))))
        .chain(std::iter::once(("t".to_string(), json!("s"))))
        .collect();
    let mut meta: Vec<(String, String)> = vec![
        ("whirl_version".into(), env!("CARGO_PKG_VERSION").into()),
        ("model".into(), path.display().to_string()),
        ("model_sha256".into(), hash.into()),
        ("status".into(), r.status.as_str().into()),
        (
            "units".into(),
            serde_json::Value::Object(units.clone()).to_string(),
        ),
    ];
    meta.extend(
        settings
            .iter()
            .map(|(k, v)| (format!("solver.{k}"), v.clone())),
    );
    let meta_ref: Vec<(&str, &str)> = meta.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
    let mut cols: Vec<(&str, ColumnRef<'_>)> = vec![("t", ColumnRef::F64(&r.t))];
    for (p, c) in &r.channels {
        cols.push((p.name.as_str(), ColumnRef::F64(c)));
    }
    write_parquet(&out.join("timeseries.parquet"), &cols, &meta_ref)?;
    if csv {
        let mut header = vec!["t".to_string()];
        header.extend(r.channels.iter().map(|(p, _)| p.name.clone()));
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        let mut table = Csv::new(&h);
        for (i, t) in r.t.iter().enumerate() {
            let mut row = vec![num(*t)];
            row.extend(r.channels.iter().map(|(_, c)| num(c[i])));
            table.row(row);
        }
        table.write(&out.join("timeseries.csv"))?;
    }
    if !r.events.is_empty() {
        let mut table = Csv::new(&["t", "element", "switch", "direction"]);
        for e in &r.events {
            table.row(vec![
                num(e.t),
                e.element.clone(),
                e.index.to_string(),
                e.direction.to_string(),
            ]);
        }
        table.write(&out.join("events.csv"))?;
    }
    let orbit = crate::figures::TransientContext::channels_of(r, ctx.orbit);
    let probes: serde_json::Map<String, serde_json::Value> = r
        .channels
        .iter()
        .map(|(p, c)| {
            let (mut lo, mut hi, mut sq) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
            for &x in c {
                lo = lo.min(x);
                hi = hi.max(x);
                sq += x * x;
            }
            let rms = if c.is_empty() { f64::NAN } else { (sq / c.len() as f64).sqrt() };
            (
                p.name.clone(),
                json!({"max": json_number(hi), "min": json_number(lo), "rms": json_number(rms), "unit": unit(sys, p)}),
            )
        })
        .collect();
    let contacts = contact_statistics(r);
    let peaks = crate::analysis::spectrum_peaks(r, orbit.as_ref(), ctx.rpm);
    let e = &r.energy;
    let summary = json!({
        "model": path.display().to_string(),
        "name": model.meta.name,
        "description": model.meta.description,
        "model_sha256": hash,
        "whirl_version": env!("CARGO_PKG_VERSION"),
        "status": r.status.as_str(),
        "diagnosis": r.diagnosis,
        "t_end": r.t.last().copied().unwrap_or(0.0),
        "t_end_requested": run.t_end(),
        "steps": r.steps,
        "rejected_steps": r.rejected_steps,
        "events": r.events.len(),
        "newton_iterations_max": r.newton_iterations_max,
        "newton_iterations_mean": r.newton_iterations_mean,
        "newton_globalised_steps": r.newton_globalised_steps,
        "newton_backtracks": r.newton_backtracks,
        "multiplier_updates": r.multiplier_updates,
        "augmentation_limit_steps": r.augmentation_limit_steps,
        "impulses": r.impulses,
        "factorizations": r.factorizations,
        "wall_time_s": r.wall_time,
        "energy_residual": json_number(e.relative_residual),
        "energy": {
            "input_work_j": e.input_work,
            "element_work_j": e.element_work,
            "delta_kinetic_j": e.delta_kinetic,
            "delta_potential_j": e.delta_potential,
            "dissipated_j": e.dissipated,
            "circulatory_j": e.circulatory,
            "element_work_by_element_j": r
                .element_works
                .iter()
                .map(|(k, w)| (k.clone(), json_number(*w)))
                .collect::<serde_json::Map<_, _>>(),
        },
        "samples": r.t.len(),
        "solver": settings
            .iter()
            .map(|(k, v)| (k.clone(), json!(v)))
            .collect::<serde_json::Map<_, _>>(),
        "probes": probes,
        "contacts": contacts,
        "classification": crate::analysis::classification(model, r, orbit.as_ref(), ctx.rpm),
        "spectrum_peaks": peaks,
        "warnings": whirl::solve::transient::warnings::run_warnings(model, r)
            .iter()
            .map(|w| json!({"code": w.code, "message": w.message}))
            .chain(crate::analysis::spectrum_warnings(r, &peaks, ctx.rpm))
            .collect::<Vec<_>>(),
        "files": files.json(),
    });
    write_json(&out.join("summary.json"), &summary)?;
    Ok(summary)
}

/// Per contact: contact fraction (of the observed time, from
/// `record_from` on), impacts (contact onsets), longest contact, max and mean
/// normal force while in contact — accumulated by the integrator at every
/// step, whatever is recorded.
fn contact_statistics(r: &TransientResult) -> serde_json::Map<String, serde_json::Value> {
    let mut out = serde_json::Map::new();
    for c in &r.contact_stats {
        out.insert(
            c.name.clone(),
            json!({
                "contact_fraction": c.fraction(),
                "impacts": c.impacts,
                "longest_contact_s": c.longest,
                "max_normal_force_n": c.max_normal,
                "mean_normal_force_in_contact_n": c.mean_normal(),
            }),
        );
    }
    out
}
