//! Paper 003 (issue 9): ball bearings with radial clearance. The
//! varying-compliance vibration of a rigid balanced rotor on one bearing
//! (`examples/ball_bearing/varying_compliance_s{1,3}.toml`) against
//! paper 003 eq. 3's frequency B_N·f_shaft, B_N = N_b r/(R + r); and the
//! reconstructed aero-engine (`examples/aero_engine/`) swept over
//! 5000–40000 rpm at three clearances against the paper's trends.

use super::{Case, Criterion, Row};
use crate::solve::problem::TransientProblem;
use crate::sweep::{Mode, Param, Sweep};

pub(super) fn cases() -> Vec<Case> {
    vec![Case {
        name: "varying_compliance",
        description: "rigid balanced rotor (10 kg) on one ball bearing under its weight at 6000 rpm (examples/ball_bearing/varying_compliance_s1.toml and _s3.toml, DOPRI5, 0.6 s; spectrum of y over the last 0.5 s, Hann): the vibration's lines sit at the VC frequency N_b r/(R + r) f_shaft and its harmonics, with no 1× line",
        source: "paper 003 eq. 3 and Table 9: B_N = 13·29/68.5 = 5.504 for S1/S2 (R = 39.5 mm, r = 29 mm), 14·17/49 = 4.857 for S3/S4 (R = 32 mm, r = 17 mm); one FFT bin = 1/(0.5 s) = 2 Hz",
        run: varying_compliance,
    }, Case {
        name: "paper003_engine",
        description: "the reconstructed aero-engine of paper 003 (examples/aero_engine/, docs/aero_engine.md: FE fan, compressor, turbine and casing, four Hertzian ball sets S1–S4 on outer rings, housings and supports) swept over 5000–40000 rpm (71 speeds, Newmark h = 1e-5 s, 0.5 s from the linearised steady state, the last 0.2 s kept) with clearances 0, 30 and 50 µm: critical speeds, balls loaded at a time in S2, jumps of the casing acceleration, periodicity against the outer ring's loading",
        source: "paper 003 §3.3 (critical speeds 16100, 20600, 33800 rpm from the casing acceleration at casing node 9; amplitude jumps at large clearance, Figs. 6–7), §3.8 and Fig. 24 (S2 squeezes 5, 3, 2 balls at 0, 30, 50 µm), §3.5–3.7 and the conclusion (outer ring loaded periodically: periodic motion; loaded now and then: quasi-periodic/chaotic). The geometry is a documented reconstruction: the critical speeds are reported, not judged",
        run: engine,
    }]
}

fn varying_compliance() -> Result<Vec<Row>, String> {
    const CASE: &str = "varying_compliance";
    let mut rows = Vec::new();
    for (file, label) in [
        ("varying_compliance_s1.toml", "S1/S2"),
        ("varying_compliance_s3.toml", "S3/S4"),
    ] {
        let m = super::example_model("ball_bearing", file)?;
        let sys = crate::build_system(&m).map_err(|e| e.to_string())?;
        let mut run = TransientProblem::from_model(&m, &sys).map_err(|e| e.to_string())?;
        let r = super::completed(run.run(&sys).map_err(|e| e.to_string())?, file)?;
        let f_shaft = m
            .speed
            .as_ref()
            .and_then(|s| s.constant_rpm())
            .ok_or("the example runs at a constant speed")?
            / 60.0;
        let order = m
            .ball_bearing_raceways(0)
            .varying_compliance_order(m.ball_bearings[0].balls);
        let f_vc = order * f_shaft;
        let y = &r
            .channels
            .iter()
            .find(|(p, _)| p.name == "rotor.y")
            .ok_or("no rotor.y channel")?
            .1;
        // drop the first 0.1 s (the drop onto the balls, decayed by
        // e^{−ζωt} ≈ e^{−10})
        let start = r.t.iter().position(|&t| t >= 0.1 - 1e-12).unwrap_or(0);
        let tail = &y[start..];
        let dt = r.t[1] - r.t[0];
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        let x: Vec<f64> = tail.iter().map(|v| v - mean).collect();
        let s = crate::signal::amplitude_spectrum(&x, dt, crate::signal::Window::Hann);
        let bin = s.freq[1];
        let peaks = crate::signal::find_peaks(&s, 5e-3, 12);
        let top = peaks.first().ok_or("no spectral peak")?;
        rows.push(Row::new(
            CASE,
            format!(
                "{label}: B_N = N_b r/(R + r) (paper 003 eq. 3; issue 9 quotes {})",
                if label == "S1/S2" { "5.504" } else { "4.857" }
            ),
            if label == "S1/S2" { 5.504 } else { 4.857 },
            order,
            // the figures are rounded to 4 digits
            1e-4,
            Criterion::Relative,
        ));
        rows.push(Row::new(
            CASE,
            format!("{label}: strongest line of y, Hz (VC frequency {order:.4} × {f_shaft} Hz)"),
            f_vc,
            top.freq,
            bin,
            Criterion::Absolute,
        ));
        // every line above 0.5 % of the strongest is a harmonic k·f_vc
        let worst = peaks
            .iter()
            .map(|p| (p.freq - (p.freq / f_vc).round().max(1.0) * f_vc).abs())
            .fold(0.0, f64::max);
        rows.push(Row::new(
            CASE,
            format!(
                "{label}: largest distance of the {} lines ≥ 0.5 % from a harmonic k·f_vc, Hz",
                peaks.len()
            ),
            0.0,
            worst,
            bin,
            Criterion::Absolute,
        ));
        // the second harmonic: a line (a local maximum within a bin of
        // 2 f_vc) standing far above the spectrum's floor (its median)
        let mut sorted = s.amp.clone();
        sorted.sort_by(f64::total_cmp);
        let floor = sorted[sorted.len() / 2];
        let k2 = (2.0 * f_vc / bin).round() as usize;
        let a2 = s.amplitude_near(2.0 * f_vc, bin);
        let is_line = (k2.saturating_sub(1)..=k2 + 1).any(|k| {
            k > 0 && k + 1 < s.amp.len() && s.amp[k] >= s.amp[k - 1] && s.amp[k] >= s.amp[k + 1]
        });
        rows.push(Row::new(
            CASE,
            format!("{label}: amplitude of the 2 f_vc line over the VC line's (reported)"),
            0.0,
            a2 / top.amp,
            0.0,
            Criterion::Report,
        ));
        rows.push(Row::new(
            CASE,
            format!("{label}: 2 f_vc line over the spectrum's median floor (a local maximum: {is_line})"),
            100.0,
            if is_line { a2 / floor } else { 0.0 },
            0.0,
            Criterion::Above,
        ));
        // balanced: no synchronous line
        let one_x = s.amplitude_near(f_shaft, bin) / top.amp;
        rows.push(Row::new(
            CASE,
            format!("{label}: amplitude at 1× over the VC line's (balanced rotor)"),
            1e-3,
            one_x,
            0.0,
            Criterion::Below,
        ));
        rows.push(Row::new(
            CASE,
            format!("{label}: relative energy residual of the run"),
            0.0,
            r.energy.relative_residual,
            1e-6,
            Criterion::Absolute,
        ));
    }
    Ok(rows)
}

/// The paper's first three critical speeds, rpm (§3.3).
const PAPER_CRITICAL_RPM: [f64; 3] = [16100.0, 20600.0, 33800.0];

/// Columns of one sweep case of the engine.
struct EngineCase {
    rpm: f64,
    casing_acc: f64,
    balls_mean: f64,
    balls_max: f64,
    balls_min: f64,
    period: f64,
}

/// The engine at one clearance file swept over 5000–40000 rpm (71
/// speeds), each case the model's own run (0.5 s, the last 0.2 s kept).
fn engine_sweep(file: &str) -> Result<Vec<EngineCase>, String> {
    let model = super::example_model("aero_engine", file)?;
    let sw = Sweep {
        params: vec![Param::parse("speed.rpm=5000:40000:71")?],
        mode: Mode::Independent,
        revolutions: None,
        listed: false,
        keep_series: false,
    };
    let cols = [
        "casing.n9.y.acc.amplitude",
        "S2.loaded_balls.mean",
        "S2.loaded_balls.peak",
        "S2.loaded_balls.amplitude",
        "orbit.period",
    ];
    Ok(super::sweep_columns(&model, &sw, &cols, file)?
        .into_iter()
        .map(|(rpm, v)| EngineCase {
            rpm,
            casing_acc: v[0],
            balls_mean: v[1],
            balls_max: v[2],
            // the count is ≥ 0: max − 2·(half the peak-to-peak)
            balls_min: v[2] - 2.0 * v[3],
            period: v[4],
        })
        .collect())
}

/// Total variation of a curve over twice its range: 1 for a curve that
/// rises to one peak and falls, about the number of up-and-down swings
/// otherwise — jumps raise it.
fn swings(a: &[f64]) -> f64 {
    let tv: f64 = a.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
    let (lo, hi) = a
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(*v), h.max(*v))
        });
    tv / (2.0 * (hi - lo))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn engine() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper003_engine";
    let mut rows = Vec::new();
    // linear critical speeds: the ball sets as linear springs with the
    // Hertz tangent under their gravity load (linear.toml), forward whirl
    let lin = super::example_model("aero_engine", "linear.toml")?;
    let sys = crate::build_system(&lin).map_err(|e| e.to_string())?;
    let grid: Vec<f64> = (0..=160).map(|k| 250.0 * k as f64).collect();
    let cb = crate::solve::campbell::campbell(&sys, &grid, 30, 1.0).map_err(|e| e.to_string())?;
    let forward: Vec<f64> = cb
        .critical_speeds
        .iter()
        .filter(|c| c.whirl == crate::solve::modal::Whirl::Forward && c.speed_rpm >= 5000.0)
        .map(|c| c.speed_rpm)
        .collect();
    for (k, paper) in PAPER_CRITICAL_RPM.iter().enumerate() {
        rows.push(Row::new(
            CASE,
            format!(
                "linear.toml: forward critical speed {} in 5000–40000 rpm, rpm (paper's, reported)",
                k + 1
            ),
            *paper,
            forward.get(k).copied().unwrap_or(f64::NAN),
            0.0,
            Criterion::Report,
        ));
    }
    let mut sweeps = Vec::new();
    for (file, um) in [
        ("clearance_0.toml", 0.0),
        ("clearance_30.toml", 30.0),
        ("clearance_50.toml", 50.0),
    ] {
        sweeps.push((um, engine_sweep(file)?));
    }
    // the paper's critical speeds are the peaks of the casing acceleration
    // (Fig. 6); the three largest local maxima of the 0 µm curve, in speed order
    let c0 = &sweeps[0].1;
    let mut peaks: Vec<(f64, f64)> = (1..c0.len() - 1)
        .filter(|&i| {
            c0[i].casing_acc > c0[i - 1].casing_acc && c0[i].casing_acc > c0[i + 1].casing_acc
        })
        .map(|i| (c0[i].rpm, c0[i].casing_acc))
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1));
    peaks.truncate(3);
    peaks.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (k, paper) in PAPER_CRITICAL_RPM.iter().enumerate() {
        rows.push(Row::new(
            CASE,
            format!("0 µm: casing-acceleration peak {} (of the 3 largest), rpm (paper's critical speed, reported)", k + 1),
            *paper,
            peaks.get(k).map_or(f64::NAN, |p| p.0),
            0.0,
            Criterion::Report,
        ));
    }
    // balls loaded at a time in S2 (paper: 5, 3, 2), median over the speeds
    // of each window's mean; it must fall as the clearance grows
    let mut previous = None;
    for ((um, cases), paper) in sweeps.iter().zip([5.0, 3.0, 2.0]) {
        let mean = median(cases.iter().map(|c| c.balls_mean).collect());
        let most = cases.iter().map(|c| c.balls_max).fold(0.0, f64::max);
        rows.push(Row::new(
            CASE,
            format!(
                "{um} µm: S2 balls loaded at a time, most over the sweep (paper's count, reported)"
            ),
            paper,
            most,
            0.0,
            Criterion::Report,
        ));
        rows.push(match previous {
            None => Row::new(
                CASE,
                format!("{um} µm: S2 balls loaded at a time, median over speeds of the mean (reported)"),
                0.0,
                mean,
                0.0,
                Criterion::Report,
            ),
            Some(p) => Row::new(
                CASE,
                format!("{um} µm: S2 balls loaded at a time, median over speeds of the mean (< the smaller clearance's)"),
                p,
                mean,
                0.0,
                Criterion::Below,
            ),
        });
        previous = Some(mean);
    }
    // jumps: the swings of the casing-acceleration curve, at 50 µm more
    // than 1.5× those at 0 µm (a curve of resonance peaks only has ~1 per peak)
    let sw: Vec<f64> = sweeps
        .iter()
        .map(|(_, c)| swings(&c.iter().map(|x| x.casing_acc).collect::<Vec<_>>()))
        .collect();
    rows.push(Row::new(
        CASE,
        "0 µm: swings of the casing acceleration against speed (total variation / 2·range; reported)",
        0.0,
        sw[0],
        0.0,
        Criterion::Report,
    ));
    rows.push(Row::new(
        CASE,
        "30 µm: swings of the casing acceleration against speed (reported)",
        0.0,
        sw[1],
        0.0,
        Criterion::Report,
    ));
    rows.push(Row::new(
        CASE,
        "50 µm: swings of the casing acceleration (> 1.5× the 0 µm curve's: amplitude jumps)",
        1.5 * sw[0],
        sw[2],
        0.0,
        Criterion::Above,
    ));
    // 30 µm: periodic motion (orbit of S2's journal, once-per-revolution
    // samples repeating within 1 %) where S2's outer ring is loaded at all
    // times, quasi-periodic/chaotic where it is loaded now and then
    let c30 = &sweeps[1].1;
    let share = |loaded: bool| {
        let set: Vec<&EngineCase> = c30
            .iter()
            .filter(|c| (c.balls_min >= 1.0) == loaded)
            .collect();
        let periodic = set.iter().filter(|c| c.period >= 1.0).count();
        (periodic as f64 / set.len().max(1) as f64, set.len())
    };
    let (p_cont, n_cont) = share(true);
    let (p_int, n_int) = share(false);
    rows.push(Row::new(
        CASE,
        format!("30 µm: share of periodic responses where S2's ring is loaded now and then ({n_int} speeds; reported)"),
        0.0,
        p_int,
        0.0,
        Criterion::Report,
    ));
    rows.push(Row::new(
        CASE,
        format!("30 µm: share of periodic responses where S2's ring is always loaded ({n_cont} speeds; > the intermittent share)"),
        p_int,
        p_cont,
        0.0,
        Criterion::Above,
    ));
    Ok(rows)
}
