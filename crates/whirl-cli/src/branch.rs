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
    if o.plots {
        files.add("branch.png").add("branch.svg");
        let fig = crate::figures::branch(
            b,
            responses,
            &mb.bifurcation_responses,
            (param.scale, &param.path, param.unit),
            &crate::figures::model_name(&model, path),
        );
        whirl_plot::write_figure(&fig, out, "branch")?;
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
        "wall_time_s": wall,
        "files": files.json(),
    });
    write_json(&out.join("summary.json"), &summary)?;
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
                    .map(|x| match x.stable {
                        Some(true) => "stable".into(),
                        Some(false) => "unstable".into(),
                        None => "unknown".into(),
                    })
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
