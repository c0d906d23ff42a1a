//! `whirl branch`: periodic steady states over a parameter range by
//! harmonic balance and continuation, with their stability and
//! bifurcations (library: `whirl::solve::hb`).

use crate::outdir::{self, Files};
use crate::Failure;
use serde_json::json;
use std::path::Path;
use whirl::solve::hb::continuation::{Branch, ContinuationSettings};
use whirl::solve::hb::response::PointResponse;
use whirl::solve::hb::HbSettings;
use whirl_io::{json_number, num, write_json, ColumnRef, Csv};

/// Options of `whirl branch`.
#[derive(clap::Args, Debug)]
pub struct Options {
    /// The parameter and its range, PATH=A:B: speed.rpm, speed.rad_s,
    /// speed.hz (the spin speed), or excitation.frequency_hz (every
    /// harmonic excitation's frequency, at the model's constant speed).
    #[arg(long, value_name = "PATH=A:B")]
    pub param: String,
    /// Harmonics H of the base frequency.
    #[arg(long, default_value_t = 7)]
    pub harmonics: usize,
    /// Period of the orbit in forcing periods ν (1: synchronous; 2, 3…:
    /// period-ν subharmonic orbits).
    #[arg(long, default_value_t = 1)]
    pub subharmonic: usize,
    /// Samples per period of the alternating frequency–time evaluation
    /// [default: the power of two ≥ 4(2H + 1); for ν = 3, 5… the smallest ν·2^k ≥ it].
    #[arg(long)]
    pub samples: Option<usize>,
    /// At most this many points.
    #[arg(long, default_value_t = 2000)]
    pub max_points: usize,
    /// Start from the steady state a transient run of the model (its
    /// `[solver]`) reaches at the range's start after this many
    /// revolutions, rather than from the linear response: to follow another
    /// of coexisting orbits, or a period-ν one.
    #[arg(long, value_name = "REVOLUTIONS")]
    pub start_transient: Option<f64>,
    /// The largest continuation step, in scaled arclength (1 ≈ the
    /// range's length): smaller draws the branch with more points.
    #[arg(long, default_value_t = 0.2)]
    pub max_step: f64,
    /// Skip the Floquet multipliers (stability) and the bifurcations they
    /// reveal.
    #[arg(long)]
    pub no_stability: bool,
    /// Also write branch.csv.
    #[arg(long)]
    pub csv: bool,
    /// Also draw amplitude against the parameter (stable solid, unstable
    /// dashed, bifurcations marked) as PNG and SVG.
    #[arg(long)]
    pub plots: bool,
    /// Draw over the --plots figure the amplitudes a `whirl sweep` store
    /// DIR of the same parameter computed (each probe's `PROBE.peak`, the
    /// largest |x| of the recorded window, as points): the transient
    /// sweep's stable states on the branch.
    #[arg(long, value_name = "DIR")]
    pub overlay: Option<std::path::PathBuf>,
    /// The periodic orbits where the branch passes these parameter values
    /// (comma-separated, in the parameter's unit): at each passage its
    /// nearest point's orbit over one period, as time series
    /// (orbits.parquet; with --csv orbits.csv; with --plots the orbits
    /// figure). Coexisting orbits at one value are all written.
    #[arg(
        long,
        value_name = "V1,V2,…",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub orbits: Vec<f64>,
    /// Also write DIR/report.html (implies --plots): the branch, its
    /// bifurcations and orbits, and the figures on one page.
    #[arg(long)]
    pub report: bool,
}

/// The parameter of the command line: what λ is and its unit.
struct Param {
    path: String,
    unit: &'static str,
    /// λ (rad/s) per unit.
    scale: f64,
    range: (f64, f64),
}

impl Param {
    /// A model field (not the speed or the excitation frequency).
    fn is_field(&self) -> bool {
        self.unit == whirl::solve::hb::FIELD_UNIT
    }
}

/// Six significant digits, in exponent form away from 1e-3…1e6.
fn sig6(v: f64) -> String {
    if v == 0.0 || (1e-3..1e6).contains(&v.abs()) {
        format!("{v:.6}")
    } else {
        format!("{v:.6e}")
    }
}

fn parse_param(arg: &str) -> Result<Param, Failure> {
    let bad = |r: String| Failure::Input(format!("--param {arg}: {r}"));
    let (path, range) = arg
        .split_once('=')
        .ok_or_else(|| bad("expected PATH=A:B".into()))?;
    let (a, b) = range
        .split_once(':')
        .ok_or_else(|| bad("expected a range A:B".into()))?;
    let num = |s: &str| -> Result<f64, Failure> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| bad(format!("{s:?} is not a finite number")))
    };
    let (a, b) = (num(a)?, num(b)?);
    // a model field (checked against the model when it is loaded) is in
    // the file's unit
    let special = whirl::solve::hb::parameter_path(path);
    let (unit, scale, _) = special.unwrap_or((whirl::solve::hb::FIELD_UNIT, 1.0, false));
    if a == b {
        return Err(bad("the range has zero length".into()));
    }
    if special.is_some() && a.min(b) <= 0.0 {
        return Err(bad(
            "the range must stay above zero (a periodic orbit needs a period)".into(),
        ));
    }
    Ok(Param {
        path: path.trim().to_string(),
        unit,
        scale,
        range: (a, b),
    })
}

/// Run `whirl branch`.
pub fn branch(path: &Path, out: &Path, o: &Options) -> Result<(), Failure> {
    let started = std::time::Instant::now();
    let param = parse_param(&o.param)?;
    if o.harmonics < 1 {
        return Err(Failure::Input("--harmonics: must be ≥ 1".into()));
    }
    if o.subharmonic < 1 {
        return Err(Failure::Input(
            "--subharmonic: must be ≥ 1 (1: synchronous)".into(),
        ));
    }
    let model = whirl::model::Model::from_file(path)?;
    let overlay = o
        .overlay
        .as_deref()
        .map(|dir| read_overlay(dir, &param))
        .transpose()?;
    if o.orbits.iter().any(|v| !v.is_finite()) {
        return Err(Failure::Input(
            "--orbits: every value must be a finite number".into(),
        ));
    }
    let plots = o.plots || o.report;
    let settings = HbSettings {
        harmonics: o.harmonics,
        subharmonic: o.subharmonic,
        samples: o.samples,
    };
    let mut set = ContinuationSettings::new((0.0, 0.0));
    set.max_points = o.max_points.max(2);
    if !(o.max_step.is_finite() && o.max_step > set.step.1) {
        return Err(Failure::Input(format!(
            "--max-step {}: must be a number above the smallest step {:e}",
            o.max_step, set.step.1
        )));
    }
    set.step = (set.step.0.min(o.max_step), set.step.1, o.max_step);
    set.stability = !o.no_stability;
    set.at = o.orbits.iter().map(|v| v * param.scale).collect();
    let mb = whirl::solve::hb::model_branch(
        &model,
        &param.path,
        param.range,
        settings,
        set,
        o.start_transient,
    )
    .map_err(|e| match e {
        whirl::SolveError::Input(i) => {
            Failure::Input(whirl::model::Model::place_error(path, i).to_string())
        }
        whirl::SolveError::Argument { .. } => Failure::Input(format!("{}: {e}", path.display())),
        e => Failure::Failed(format!("{}: {e}", path.display())),
    })?;
    let (b, responses) = (&mb.branch, &mb.responses);
    let (samples, unknowns, dofs) = mb.sizes;
    let wall = started.elapsed().as_secs_f64();

    outdir::prepare(out)?;
    let mut files = Files::new();
    files.add("branch.parquet").add("summary.json");
    let table = table(b, responses, &param, o.harmonics);
    let meta = [
        ("whirl_version", env!("CARGO_PKG_VERSION").to_string()),
        ("model_sha256", crate::commands::model_hash(path)),
        ("parameter", param.path.clone()),
        (&*format!("units.{}", param.path), param.unit.to_string()),
        ("harmonics", o.harmonics.to_string()),
        ("subharmonic", o.subharmonic.to_string()),
    ];
    let cols: Vec<(&str, ColumnRef<'_>)> = table
        .iter()
        .map(|(n, c)| {
            (
                n.as_str(),
                match c {
                    Col::F(v) => ColumnRef::F64(v),
                    Col::S(v) => ColumnRef::Str(v),
                },
            )
        })
        .collect();
    let meta_ref: Vec<(&str, &str)> = meta.iter().map(|(k, v)| (*k, v.as_str())).collect();
    whirl_io::write_parquet(&out.join("branch.parquet"), &cols, &meta_ref)?;
    if o.csv {
        files.add("branch.csv");
        let header: Vec<&str> = table.iter().map(|(n, _)| n.as_str()).collect();
        let mut csv = Csv::new(&header);
        for r in 0..b.points.len() {
            csv.row(
                table
                    .iter()
                    .map(|(_, c)| match c {
                        Col::F(v) => num(v[r]),
                        Col::S(v) => v[r].clone(),
                    })
                    .collect(),
            );
        }
        csv.write(&out.join("branch.csv"))?;
    }
    // the user's value of each orbit (λ = value × scale exactly)
    let value_of = |l: f64| {
        o.orbits
            .iter()
            .copied()
            .find(|v| v * param.scale == l)
            .unwrap_or(l / param.scale)
    };
    let mut figures = Vec::new();
    if !b.at.is_empty() {
        files.add("orbits.parquet");
        let (pair, circles) = orbit_figure_context(&model);
        let series: Vec<_> = (0..b.at.len())
            .map(|k| mb.orbit_at(k, &pair, ORBIT_SAMPLES))
            .collect();
        let values: Vec<f64> = b.at.iter().map(|a| value_of(a.requested)).collect();
        write_orbits(out, b, (&series, &values), &param, &meta_ref, o.csv)?;
        if o.csv {
            files.add("orbits.csv");
        }
        if plots && pair.len() == 2 {
            files.add("orbits.png").add("orbits.svg");
            let fig = crate::figures::hb_orbits(
                &b.at
                    .iter()
                    .zip(&series)
                    .map(|(a, s)| {
                        (
                            format!("{} {}", short(value_of(a.requested)), param.unit),
                            a.point.stable,
                            s,
                        )
                    })
                    .collect::<Vec<_>>(),
                (&pair[0].name, &pair[1].name),
                &circles,
                &crate::figures::model_name(&model, path),
            );
            let svg = whirl_plot::write_figure(&fig, out, "orbits")?;
            figures.push(whirl_plot::ReportFigure::new(
                "orbits",
                whirl_plot::caption_of(&fig),
                svg,
            ));
        }
    }
    let missed: Vec<f64> = o
        .orbits
        .iter()
        .copied()
        .filter(|v| !b.at.iter().any(|a| a.requested == v * param.scale))
        .collect();
    for v in &missed {
        crate::say!(
            "warning: --orbits {v} {}: the branch does not pass it (or Newton did not converge there: see the notes)",
            param.unit
        );
    }
    if plots {
        files.add("branch.png").add("branch.svg");
        let fig = crate::figures::branch(
            b,
            responses,
            &mb.bifurcation_responses,
            (param.scale, &param.path, param.unit),
            overlay.as_deref().unwrap_or(&[]),
            &crate::figures::model_name(&model, path),
        );
        let svg = whirl_plot::write_figure(&fig, out, "branch")?;
        figures.insert(
            0,
            whirl_plot::ReportFigure::new("branch", whirl_plot::caption_of(&fig), svg),
        );
    }
    if o.report {
        files.add("report.html");
    }
    let top = responses
        .iter()
        .map(|r| r.top_harmonic_share)
        .fold(0.0f64, f64::max);
    let summary = json!({
        "model": path.display().to_string(),
        "name": model.meta.name,
        "model_sha256": crate::commands::model_hash(path),
        "whirl_version": env!("CARGO_PKG_VERSION"),
        "parameter": {"path": param.path, "unit": param.unit, "from": param.range.0, "to": param.range.1},
        "harmonics": o.harmonics,
        "subharmonic": o.subharmonic,
        "samples": samples,
        "unknowns": unknowns,
        "dofs": dofs,
        "points": b.points.len(),
        "stop": b.stop,
        "diagnosis": b.diagnosis,
        "stability": !o.no_stability && b.points.iter().all(|p| p.stable.is_some()),
        "stability_by": b.stability_by,
        "notes": b.notes,
        "bifurcations": b.bifurcations.iter().map(|f| json!({
            "kind": f.kind,
            "parameter": json_number(f.lambda / param.scale),
            "lambda_rad_s": if param.is_field() { serde_json::Value::Null } else { json_number(f.lambda) },
            "after_point": f.after,
            "multiplier": [json_number(f.multiplier.0), json_number(f.multiplier.1)],
            "multiplier_abs": json_number(f.multiplier.0.hypot(f.multiplier.1)),
        })).collect::<Vec<_>>(),
        "newton_iterations": {"total": b.newton_iterations,
            "mean_per_point": b.newton_iterations as f64 / b.points.len().max(1) as f64},
        "truncation": {"max_top_harmonic_share": json_number(top), "warning": top > TRUNCATION_WARN},
        "orbits": b.at.iter().enumerate().map(|(k, a)| json!({
            "orbit": k,
            "parameter": json_number(value_of(a.requested)),
            "near_point": a.near,
            "stability": stability_name(a.point.stable),
            "max_multiplier_abs": json_number(a.point.max_multiplier()),
            "newton_iterations": a.point.iterations,
        })).collect::<Vec<_>>(),
        "orbits_not_on_branch": missed,
        "overlay": o.overlay.as_ref().map(|d| d.display().to_string()),
        "wall_time_s": wall,
        "files": files.json(),
    });
    write_json(&out.join("summary.json"), &summary)?;
    if o.report {
        crate::report::write(&crate::report::branch(&summary, figures), out)?;
    }
    crate::say!(
        "{} points from {} to {} {} ({:?}); {} bifurcation(s){}",
        b.points.len(),
        sig6(
            b.points
                .first()
                .map_or(f64::NAN, |p| p.lambda / param.scale)
        ),
        sig6(b.points.last().map_or(f64::NAN, |p| p.lambda / param.scale)),
        param.unit,
        b.stop,
        b.bifurcations.len(),
        if top > TRUNCATION_WARN {
            format!(
                "; warning: the top harmonic holds {:.2e} of the response (raise --harmonics)",
                top
            )
        } else {
            String::new()
        }
    );
    for f in &b.bifurcations {
        crate::say!(
            "  {:?} at {} {} (|μ| = {:.6})",
            f.kind,
            sig6(f.lambda / param.scale),
            param.unit,
            f.multiplier.0.hypot(f.multiplier.1)
        );
    }
    if b.stop.is_failure() {
        return Err(Failure::Failed(format!(
            "{}: the branch stopped: {} (the converged part is written)",
            path.display(),
            b.diagnosis.clone().unwrap_or_default()
        )));
    }
    Ok(())
}

/// The top harmonic's share of the response above which a truncation
/// warning is given.
pub const TRUNCATION_WARN: f64 = 1e-4;

enum Col {
    F(Vec<f64>),
    S(Vec<String>),
}

/// One row per point: the parameter, the arclength, stability, per probe
/// and per contact the period's figures.
fn table(b: &Branch, r: &[PointResponse], p: &Param, h: usize) -> Vec<(String, Col)> {
    let mut t: Vec<(String, Col)> = vec![(
        p.path.clone(),
        Col::F(b.points.iter().map(|x| x.lambda / p.scale).collect()),
    )];
    if !p.is_field() {
        t.push((
            "lambda_rad_s".into(),
            Col::F(b.points.iter().map(|x| x.lambda).collect()),
        ));
    }
    t.extend([
        (
            "arclength".into(),
            Col::F(b.points.iter().map(|x| x.arclength).collect()),
        ),
        (
            "stability".into(),
            Col::S(
                b.points
                    .iter()
                    .map(|x| stability_name(x.stable).into())
                    .collect(),
            ),
        ),
        (
            "max_multiplier_abs".into(),
            Col::F(b.points.iter().map(|x| x.max_multiplier()).collect()),
        ),
        (
            "newton_iterations".into(),
            Col::F(b.points.iter().map(|x| x.iterations as f64).collect()),
        ),
        (
            "residual".into(),
            Col::F(b.points.iter().map(|x| x.residual).collect()),
        ),
        (
            "top_harmonic_share".into(),
            Col::F(r.iter().map(|x| x.top_harmonic_share).collect()),
        ),
    ]);
    if let Some(first) = r.first() {
        for (i, pr) in first.probes.iter().enumerate() {
            t.push((
                format!("{}.max_abs", pr.name),
                Col::F(r.iter().map(|x| x.probes[i].max_abs).collect()),
            ));
            t.push((
                format!("{}.rms", pr.name),
                Col::F(r.iter().map(|x| x.probes[i].rms).collect()),
            ));
            for k in 0..=h {
                t.push((
                    format!("{}.h{k}", pr.name),
                    Col::F(r.iter().map(|x| x.probes[i].harmonics[k]).collect()),
                ));
            }
        }
        for (i, c) in first.contacts.iter().enumerate() {
            t.push((
                format!("{}.contact_fraction", c.name),
                Col::F(r.iter().map(|x| x.contacts[i].fraction).collect()),
            ));
            t.push((
                format!("{}.max_normal_force", c.name),
                Col::F(r.iter().map(|x| x.contacts[i].max_normal_force).collect()),
            ));
        }
    }
    t
}

/// A point's stability as a word.
fn stability_name(stable: Option<bool>) -> &'static str {
    match stable {
        Some(true) => "stable",
        Some(false) => "unstable",
        None => "unknown",
    }
}

/// Up to six significant digits, trailing zeros dropped (legends).
fn short(v: f64) -> String {
    let s = sig6(v);
    if s.contains('e') || !s.contains('.') {
        return s;
    }
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Samples of a period in the orbit time series.
const ORBIT_SAMPLES: usize = 512;

/// The orbit figure's DOF pair (displacement probes of the first contact's
/// rotor point, else of the first lateral pair the model has) and the
/// stator's clearance circles.
fn orbit_figure_context(
    model: &whirl::model::Model,
) -> (Vec<whirl::solve::problem::Probe>, Vec<f64>) {
    use whirl::model::GeometryKind;
    use whirl::solve::problem::Probe;
    let Ok(sys) = whirl::build_system(model) else {
        return (Vec::new(), Vec::new());
    };
    let pair = model
        .contacts
        .first()
        .and_then(|c| whirl::solve::problem::contact_rotor_dofs(model, &sys, c))
        .or_else(|| {
            // the first DOF labelled …y with a …z beside it
            (0..sys.n()).find_map(|d| {
                let l = sys.dofs.label(d);
                let stem = l.strip_suffix(".y")?;
                Some([d, sys.dofs.find(&format!("{stem}.z"))?])
            })
        });
    let circles = model
        .contacts
        .iter()
        .filter(|c| matches!(c.geometry, GeometryKind::Annular | GeometryKind::Blades))
        .flat_map(|c| c.clearance)
        .collect();
    let probes = pair
        .map(|[y, z]| vec![Probe::displacement(&sys, y), Probe::displacement(&sys, z)])
        .unwrap_or_default();
    (probes, circles)
}

/// orbits.parquet (and with `csv` orbits.csv), long format: one row per
/// orbit and sample — orbit, the parameter, stability, t, then each
/// channel.
fn write_orbits(
    out: &Path,
    b: &Branch,
    (series, values): (&[whirl::solve::hb::response::Orbit], &[f64]),
    p: &Param,
    meta: &[(&str, &str)],
    csv: bool,
) -> Result<(), Failure> {
    let (mut orbit, mut value, mut stab, mut t) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let names: Vec<String> = series[0].channels.iter().map(|(n, _)| n.clone()).collect();
    let mut chans: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (k, (a, s)) in b.at.iter().zip(series).enumerate() {
        for (j, &tj) in s.t.iter().enumerate() {
            orbit.push(k as i64);
            value.push(values[k]);
            stab.push(stability_name(a.point.stable).to_string());
            t.push(tj);
            for (c, (_, x)) in chans.iter_mut().zip(&s.channels) {
                c.push(x[j]);
            }
        }
    }
    let mut cols: Vec<(&str, ColumnRef<'_>)> = vec![
        ("orbit", ColumnRef::I64(&orbit)),
        (&p.path, ColumnRef::F64(&value)),
        ("stability", ColumnRef::Str(&stab)),
        ("t", ColumnRef::F64(&t)),
    ];
    for (n, c) in names.iter().zip(&chans) {
        cols.push((n, ColumnRef::F64(c)));
    }
    whirl_io::write_parquet(&out.join("orbits.parquet"), &cols, meta)?;
    if csv {
        let header: Vec<&str> = cols.iter().map(|(n, _)| *n).collect();
        let mut table = Csv::new(&header);
        for r in 0..t.len() {
            let mut row = vec![
                orbit[r].to_string(),
                num(value[r]),
                stab[r].clone(),
                num(t[r]),
            ];
            row.extend(chans.iter().map(|c| num(c[r])));
            table.row(row);
        }
        table.write(&out.join("orbits.csv"))?;
    }
    Ok(())
}

/// A `whirl sweep` store's amplitudes for the overlay: per probe with a
/// `PROBE.peak` column, (probe, parameter values in the branch's unit,
/// peaks) of its completed cases.
fn read_overlay(dir: &Path, p: &Param) -> Result<Vec<crate::figures::Overlay>, Failure> {
    let bad = |r: String| Failure::Input(format!("--overlay {}: {r}", dir.display()));
    if !dir.join("sweep.json").is_file() {
        return Err(bad(
            "not a whirl sweep store (no sweep.json; the DIR of `whirl sweep --out DIR`)".into(),
        ));
    }
    let table = whirl_io::sweep::read_table(&[dir.to_path_buf()], "results")
        .map_err(|e| bad(format!("not a readable whirl sweep store ({e})")))?;
    // the branch's parameter, or (for a speed) the same speed in another unit
    let candidates: Vec<(String, f64)> = match whirl::solve::hb::parameter_path(&p.path) {
        Some((_, _, false)) => ["speed.rpm", "speed.rad_s", "speed.hz"]
            .iter()
            .filter_map(|c| {
                let (_, scale, _) = whirl::solve::hb::parameter_path(c)?;
                Some((c.to_string(), scale / p.scale))
            })
            .collect(),
        _ => vec![(p.path.clone(), 1.0)],
    };
    let (x, factor) = candidates
        .iter()
        .find_map(|(c, f)| Some((table.column(c)?.as_f64()?.to_vec(), *f)))
        .ok_or_else(|| {
            bad(format!(
                "its cases do not vary {} (the branch's parameter)",
                p.path
            ))
        })?;
    if x.is_empty() {
        return Err(bad("the store has no finished cases yet".into()));
    }
    let done: Vec<bool> = table
        .column("status")
        .and_then(|c| c.as_str())
        .map(|s| s.iter().map(|v| v == "completed").collect())
        .unwrap_or_else(|| vec![true; x.len()]);
    let mut out = Vec::new();
    for (name, col) in &table.columns {
        let Some(probe) = name.strip_suffix(".peak") else {
            continue;
        };
        let Some(y) = col.as_f64() else {
            continue;
        };
        let (xs, ys): (Vec<f64>, Vec<f64>) = x
            .iter()
            .zip(y)
            .zip(&done)
            .filter(|((a, b), d)| **d && a.is_finite() && b.is_finite())
            .map(|((a, b), _)| (a * factor, *b))
            .unzip();
        out.push((probe.to_string(), xs, ys));
    }
    if out.is_empty() {
        return Err(bad("its results have no PROBE.peak column".into()));
    }
    Ok(out)
}
