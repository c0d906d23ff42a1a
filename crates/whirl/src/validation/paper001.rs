//! Paper 001 (Zhang et al., rubbing forms of a two-disk rotor) from the
//! shipped model files in `examples/rub_forms/`: the figures the paper
//! reports that a calibrated geometry can be held to.

use super::{Case, Criterion, Row};
use crate::model::Model;
use crate::signal::{amplitude_spectrum, Window};
use crate::solve::transient::setup::TransientRun;
use crate::solve::transient::TransientResult;

pub(super) fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "paper001_case3_full_rub",
            description: "paper 001 case 3 (annular stator, sudden unbalance ×1.2, condition 1): full annular rub with a nearly constant normal force",
            source: "paper 001, Fig. 12 and §4.1.2: the normal force keeps stable at 3.8 N with a ripple of about 0.5 N (the band is the tolerance: whirl's geometry is calibrated to the paper's critical speeds, not the paper's own)",
            run: case3,
        },
        Case {
            name: "paper001_case7_odd_harmonics",
            description: "paper 001 case 7 (four pins, sudden unbalance ×1.2, condition 1): the rub excites odd multiples 3×, 5×, 7× of the running speed, the even ones stay small",
            source: "paper 001, Fig. 16 and §4.2: frequency feature shows odd multiple frequencies, such as 3×, 5× and 7×",
            run: case7,
        },
    ]
}

fn run_example(name: &str) -> Result<(crate::system::System, TransientResult), String> {
    let path = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/rub_forms"
    ))
    .join(name);
    let model = Model::from_file(&path).map_err(|e| e.to_string())?;
    let sys = crate::build_system(&model).map_err(|e| e.to_string())?;
    let mut run = TransientRun::from_model(&model, &sys).map_err(|e| e.to_string())?;
    let r = run.run(&sys).map_err(|e| e.to_string())?;
    let r = super::transient::completed(r, name)?;
    Ok((sys, r))
}

fn channel<'a>(r: &'a TransientResult, name: &str) -> Result<&'a [f64], String> {
    r.channels
        .iter()
        .find(|(p, _)| p.name == name)
        .map(|(_, c)| c.as_slice())
        .ok_or_else(|| format!("no channel `{name}`"))
}

/// Samples of the last `revs` revolutions at `rpm`.
fn last_revs(r: &TransientResult, revs: f64, rpm: f64) -> usize {
    let t_end = r.t.last().copied().unwrap_or(0.0);
    let t0 = t_end - revs * 60.0 / rpm;
    r.t.iter().position(|&t| t >= t0).unwrap_or(0)
}

fn case3() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper001_case3_full_rub";
    let (_, r) = run_example("case3.toml")?;
    let n = channel(&r, "rub.normal_force")?;
    let start = last_revs(&r, 30.0, 1682.3);
    let tail = &n[start..];
    let touching = tail.iter().filter(|x| **x > 0.0).count() as f64 / tail.len() as f64;
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    let (lo, hi) = tail
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        });
    Ok(vec![
        Row::new(CASE, "contact fraction over the last 30 revolutions", 1.0, touching, 0.0, Criterion::Absolute),
        Row::new(CASE, "mean normal force over the last 30 revolutions, N", 3.8, mean, 0.5, Criterion::Absolute),
        Row::new(CASE, "normal-force ripple (max − min)/2 over the last 30 revolutions, N (reported; paper ≈ 0.5)", 0.5, 0.5 * (hi - lo), 0.0, Criterion::Report),
    ])
}

fn case7() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper001_case7_odd_harmonics";
    let rpm = 1682.3;
    let (_, r) = run_example("case7.toml")?;
    let z = channel(&r, "rotor.n10.z")?;
    // the last 30 revolutions: bins at multiples of f1/30, so every
    // harmonic of the running speed sits (nearly) on a bin
    let start = last_revs(&r, 30.0, rpm);
    let dt = r.t[1] - r.t[0];
    let s = amplitude_spectrum(&z[start..], dt, Window::Hann);
    let f1 = rpm / 60.0;
    let h = |m: f64| s.amplitude_near(m * f1, 0.5 * f1 / 30.0 + 1e-9);
    let mut rows = Vec::new();
    for (odd, even) in [(3.0, 2.0), (3.0, 4.0), (5.0, 4.0), (5.0, 6.0), (7.0, 6.0)] {
        rows.push(Row::new(
            CASE,
            format!("{odd}× amplitude, m (above the {even}× amplitude)"),
            h(even),
            h(odd),
            0.0,
            Criterion::Above,
        ));
    }
    Ok(rows)
}
