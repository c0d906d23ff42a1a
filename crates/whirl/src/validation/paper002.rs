//! Paper 002 (Yang et al., rotor–casing system with an imbalance–looseness–
//! rub coupled fault) from the shipped model files in
//! `examples/rotor_casing_nes/`: the amplitude–speed curves of its Fig. 6,
//! as the paper computes them — every speed from rest, the steady-state
//! vertical (z) displacement of the disc after the transient — through the
//! same sweep path as `whirl sweep` (discard 250 revolutions, record 50).
//!
//! The paper sweeps 100–300 rad/s in 1 rad/s steps; the cases here sweep
//! 140–175 rad/s, which holds the one resonance of every variant (the full
//! sweep is `examples/rotor_casing_nes/README.md`'s command, and its peaks
//! are the same speeds and amplitudes: docs/validation.md). The paper's
//! "amplitude" is the largest displacement (`disc.z.peak`): with the loose
//! pedestal the orbit is offset and its half peak-to-peak is 5.60 mm where
//! the largest excursion is the paper's 5.87 mm.

use super::{Case, Criterion, Row};
use crate::model::Model;
use crate::sweep::{self, Param, Revolutions, Sweep};

pub(super) fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "paper002_linear_resonance",
            description: "paper 002 rotor–casing–pedestal, linear shaft, pedestal locked, no rub: speed of the largest steady-state disc amplitude (from rest at each speed, 1 rad/s steps)",
            source: "paper 002, §3 and Fig. 6(a): resonance at 149 rad/s (tolerance ±1 rad/s: the sweep step)",
            run: linear,
        },
        Case {
            name: "paper002_geometric_nonlinearity",
            description: "paper 002 with the cubic shaft stiffness k_α (eq. 22): the hardening shaft moves the resonance up and caps the peak",
            source: "paper 002, §3 and Fig. 6(a): resonance 160 rad/s (±2), peak 4.53 mm (±5 %)",
            run: cubic,
        },
        Case {
            name: "paper002_pedestal_looseness",
            description: "paper 002 with the cubic shaft and the loose pedestal (eqs. 9–10, δ_L = 3 mm): resonance down, peak up",
            source: "paper 002, §3 and Fig. 6(b): resonance 152 rad/s (±2), peak 5.87 mm (±5 %)",
            run: loose,
        },
    ]
}

fn example_model(name: &str) -> Result<Model, String> {
    let path = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/rotor_casing_nes"
    ))
    .join(name);
    Model::from_file(&path).map_err(|e| e.to_string())
}

/// (speed rad/s, largest |disc z| m) at every speed of `from..=to` (1 rad/s),
/// each from rest, after 250 revolutions, over the next 50.
pub(crate) fn response(file: &str, from: f64, to: f64) -> Result<Vec<(f64, f64)>, String> {
    let model = example_model(file)?;
    let n = (to - from).round() as usize + 1;
    let sw = Sweep {
        params: vec![Param::parse(&format!("speed.rad_s={from}:{to}:{n}"))?],
        mode: sweep::Mode::Independent,
        revolutions: Some(Revolutions {
            discard: 250.0,
            record: 50.0,
            steps_per_rev: None,
        }),
        listed: false,
        keep_series: false,
    };
    let schema = sweep::schema(&model).map_err(|e| e.to_string())?;
    let col = schema
        .numbers
        .iter()
        .position(|c| c == "disc.z.peak")
        .ok_or("no disc.z.peak column")?;
    let results = sweep::run(&sw, &model, &schema, &sw.cases(), &|_| {}, None);
    results
        .iter()
        .map(|r| {
            if r.status != "completed" {
                return Err(format!(
                    "{file} at {} rad/s: {} {}",
                    r.case.values[0], r.status, r.error
                ));
            }
            Ok((r.case.values[0], r.values.numbers[col]))
        })
        .collect()
}

/// The speed and value of the largest response.
fn peak(curve: &[(f64, f64)]) -> (f64, f64) {
    curve.iter().copied().fold(
        (f64::NAN, f64::NEG_INFINITY),
        |a, b| if b.1 > a.1 { b } else { a },
    )
}

fn linear() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper002_linear_resonance";
    let (w, _) = peak(&response("linear.toml", 140.0, 160.0)?);
    Ok(vec![Row::new(
        CASE,
        "resonance speed, rad/s",
        149.0,
        w,
        1.0,
        Criterion::Absolute,
    )])
}

fn cubic() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper002_geometric_nonlinearity";
    let (w, a) = peak(&response("base.toml", 145.0, 175.0)?);
    Ok(vec![
        Row::new(
            CASE,
            "resonance speed, rad/s",
            160.0,
            w,
            2.0,
            Criterion::Absolute,
        ),
        Row::new(
            CASE,
            "peak disc amplitude, mm",
            4.53,
            a * 1e3,
            0.05,
            Criterion::Relative,
        ),
    ])
}

fn loose() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper002_pedestal_looseness";
    let (w, a) = peak(&response("looseness.toml", 140.0, 170.0)?);
    Ok(vec![
        Row::new(
            CASE,
            "resonance speed, rad/s",
            152.0,
            w,
            2.0,
            Criterion::Absolute,
        ),
        Row::new(
            CASE,
            "peak disc amplitude, mm",
            5.87,
            a * 1e3,
            0.05,
            Criterion::Relative,
        ),
    ])
}
