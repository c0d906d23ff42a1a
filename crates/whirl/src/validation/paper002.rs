//! Paper 002 (Yang et al., rotor–casing system with an imbalance–looseness–
//! rub coupled fault) from the shipped model files in
//! `examples/rotor_casing_nes/`: the amplitude–speed curves of its Fig. 6,
//! as the paper computes them — every speed from rest, the steady-state
//! vertical (z) displacement of the disc after the transient — through the
//! same sweep path as `whirl sweep` (discard 250 revolutions, record 50).
//!
//! With the nonlinear vibration absorber (§4.2) the same sweeps compare the
//! resonant peaks with and without it, and single runs at 152 and 143 rad/s
//! check where the eight blades touch the casing (§3, Figs. 8–9).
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
use crate::solve::problem::TransientProblem;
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
            name: "paper002_absorber",
            description: "paper 002 §4.2 with the nonlinear vibration absorber (η_m = 3, η_k = 2, β = π), loose pedestal, no rub: resonant disc and pedestal peaks (130–170 rad/s) and the disc amplitude at 250 rad/s, with and without the absorber",
            source: "paper 002, §4.2, Figs. 11 and 13: the resonant peak reduced by 49 % (±5 points), the pedestal's peak at most 45 % of the no-absorber value (±5 points), at 250 rad/s the disc amplitude 0.28 → 0.03 mm (±15 %)",
            run: absorber,
        },
        Case {
            name: "paper002_rub",
            description: "paper 002 §3 blade–casing rub (8 blades, gap 5 mm reduced by 3 mm around 45° ± 10°, tapering to ±20°), steady state (revolutions 250–300): where and how hard the blades touch, without and with the loose pedestal, at 152 and 143 rad/s",
            source: "paper 002, §3, Figs. 8–9: at 152 rad/s partial rub only at the non-uniform gap; with looseness contact in more zones and a larger impact force; at 143 rad/s no rub without looseness, slight rub in the non-uniform gap with it",
            run: rub,
        },
        Case {
            name: "paper002_rk4_crosscheck",
            description: "paper 002 without rub: the steady disc peaks (tested) and pedestal peaks (reported) from the shipped adaptive DOPRI5 (rtol 1e-7) against RK4 at the paper's step 2π/(1000ω), at the resonances and at 250 rad/s",
            source: "second method: fixed-step RK4 at 1000 steps per revolution, paper 002's own integrator (issue 7: agree to 0.5 %)",
            run: rk4_crosscheck,
        },
        Case {
            name: "paper002_rub_branches",
            description: "paper 002 rub with the loose pedestal at 152 rad/s: DOPRI5 (rtol 1e-7) and RK4 at the paper's step 2π/(1000ω) land on the same steady state; RK4 at half that step lands on a coexisting one (reported)",
            source: "second method: RK4 at paper 002's step; issue 7 asks to compare coexisting rub solutions at the paper's step and report when a finer step moves to another branch",
            run: rub_branches,
        },
        Case {
            name: "paper002_energy",
            description: "paper 002's shipped runs over 300 revolutions (loose pedestal with rub at 152 rad/s, with the absorber at 145 rad/s, both at 152 rad/s): the energy balance input + element work = ΔT + ΔV + dissipated closes",
            source: "energy conservation; the residual is DOPRI5's integration error of the work integrals (5th-order weights, rtol 1e-7): 1e-5 of the largest term",
            run: energy,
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
    super::example_model("rotor_casing_nes", name)
}

/// (speed rad/s, largest |disc z| m) at every speed of `from..=to` (1 rad/s),
/// each from rest, after 250 revolutions, over the next 50.
pub(crate) fn response(file: &str, from: f64, to: f64) -> Result<Vec<(f64, f64)>, String> {
    let n = (to - from).round() as usize + 1;
    let curve = columns(file, &format!("{from}:{to}:{n}"), &["disc.z.peak"])?;
    Ok(curve.into_iter().map(|(w, v)| (w, v[0])).collect())
}

/// (speed rad/s, the `cols` values) at every speed from `from` to `to`
/// (1 rad/s; up or down), each from the last one's end state (the first
/// from rest), 250 + 50 revolutions: `whirl sweep --continue up|down`.
pub(crate) fn continued(
    file: &str,
    from: f64,
    to: f64,
    cols: &[&str],
) -> Result<Vec<(f64, Vec<f64>)>, String> {
    let model = example_model(file)?;
    let n = (to - from).abs().round() as usize + 1;
    let up = to > from;
    let sw = Sweep {
        params: vec![Param::parse(&format!(
            "speed.rad_s={}:{}:{n}",
            from.min(to),
            from.max(to)
        ))?],
        mode: sweep::Mode::Continued { up, down: !up },
        revolutions: Some(Revolutions {
            discard: 250.0,
            record: 50.0,
            steps_per_rev: Some(400.0),
        }),
        listed: false,
        keep_series: false,
    };
    super::sweep_columns(&model, &sw, cols, file)
}

/// (speed rad/s, the `cols` values) of a sweep of `speed.rad_s` over `speeds`
/// (the CLI's `--set` syntax), each from rest, 250 + 50 revolutions.
pub(crate) fn columns(
    file: &str,
    speeds: &str,
    cols: &[&str],
) -> Result<Vec<(f64, Vec<f64>)>, String> {
    columns_by(file, speeds, cols, None, 250.0)
}

/// [`columns`] with `discard` revolutions before the 50 recorded, for a
/// run that settles slowly.
pub(crate) fn settled_columns(
    file: &str,
    speeds: &str,
    cols: &[&str],
    discard: f64,
) -> Result<Vec<(f64, Vec<f64>)>, String> {
    columns_by(file, speeds, cols, None, discard)
}

/// [`columns`] with the shipped method (`rk4 = None`, sampled 400 times
/// a revolution) or RK4 at
/// `rk4 = Some(n)` steps per revolution (paper 002's own integration),
/// `discard` revolutions before the 50 recorded.
fn columns_by(
    file: &str,
    speeds: &str,
    cols: &[&str],
    rk4: Option<f64>,
    discard: f64,
) -> Result<Vec<(f64, Vec<f64>)>, String> {
    let mut model = example_model(file)?;
    if rk4.is_some() {
        let s = model.solver.as_mut().ok_or("no [solver]")?;
        s.method = crate::model::Method::Rk4;
        s.dt = Some(1e-5); // replaced by revolution / n per case
        (s.rtol, s.atol) = (None, None);
    }
    let sw = Sweep {
        params: vec![Param::parse(&format!("speed.rad_s={speeds}"))?],
        mode: sweep::Mode::Independent,
        revolutions: Some(Revolutions {
            discard,
            record: 50.0,
            // the adaptive runs record 400 samples per revolution: the
            // largest sample is then within 3e-5 of a harmonic's peak
            steps_per_rev: rk4.or(Some(400.0)),
        }),
        listed: false,
        keep_series: false,
    };
    super::sweep_columns(&model, &sw, cols, file)
}

fn absorber() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper002_absorber";
    let cols = ["disc.z.peak", "pedestal.peak"];
    // the resonance region (the absorber moves it from 152 to 145 rad/s) and 250 rad/s
    let speeds = "130:170:41";
    let without = columns("looseness.toml", speeds, &cols)?;
    let with = columns("absorber.toml", speeds, &cols)?;
    let top = |c: &[(f64, Vec<f64>)], k: usize| c.iter().map(|(_, v)| v[k]).fold(0.0, f64::max);
    let far0 = columns("looseness.toml", "250", &cols)?[0].1[0];
    let far1 = columns("absorber.toml", "250", &cols)?[0].1[0];
    Ok(vec![
        Row::new(
            CASE,
            "reduction of the resonant disc peak, % (loose pedestal, no rub)",
            49.0,
            100.0 * (1.0 - top(&with, 0) / top(&without, 0)),
            5.0,
            Criterion::Absolute,
        ),
        Row::new(
            CASE,
            "pedestal peak with / without the absorber, %",
            45.0,
            100.0 * top(&with, 1) / top(&without, 1),
            5.0,
            Criterion::Absolute,
        ),
        Row::new(
            CASE,
            "disc amplitude at 250 rad/s without the absorber, mm",
            0.28,
            far0 * 1e3,
            0.15,
            Criterion::Relative,
        ),
        Row::new(
            CASE,
            "disc amplitude at 250 rad/s with the absorber, mm",
            0.03,
            far1 * 1e3,
            0.15,
            Criterion::Relative,
        ),
    ])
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

/// Steady-state blade contact of `file` at `w` rad/s: (contact fraction,
/// largest normal force N, fraction of the in-contact samples whose
/// contact angle is outside the reduced-gap zone's ±range, 25°–65°).
fn blade_contact(file: &str, w: f64) -> Result<Contact, String> {
    blade_contact_by(file, w, None)
}

/// [`blade_contact`] with the shipped DOPRI5 (`rk4 = None`) or RK4 at
/// `rk4 = Some(n)` steps per revolution.
fn blade_contact_by(file: &str, w: f64, rk4: Option<usize>) -> Result<Contact, String> {
    use crate::model::{ProbeSpec, Quantity};
    let mut m = example_model(file)?;
    let rev = std::f64::consts::TAU / w;
    m.speed = Some(crate::model::Speed {
        rad_s: Some(w),
        ..Default::default()
    });
    let s = m.solver.as_mut().ok_or("no [solver]")?;
    s.t_end = 300.0 * rev;
    s.record_from = 250.0 * rev;
    match rk4 {
        None => s.output_dt = Some(rev / 400.0),
        Some(n) => {
            s.method = crate::model::Method::Rk4;
            s.dt = Some(rev / n as f64);
            s.record_every = Some((n / 400).max(1));
            (s.rtol, s.atol) = (None, None);
        }
    }
    m.probes = ["normal_force", "contact_angle"]
        .iter()
        .map(|o| ProbeSpec {
            quantity: Quantity::Contact,
            contact: Some("blades".into()),
            output: Some((*o).into()),
            ..ProbeSpec::default()
        })
        .collect();
    let sys = crate::build_system(&m).map_err(|e| e.to_string())?;
    let mut run = TransientProblem::from_model(&m, &sys).map_err(|e| e.to_string())?;
    let r = super::completed(run.run(&sys).map_err(|e| e.to_string())?, file)?;
    let stats = r.contact_stats.first().ok_or("no contact statistics")?;
    let (force, angle) = (&r.channels[0].1, &r.channels[1].1);
    let touching: Vec<f64> = force
        .iter()
        .zip(angle)
        .filter(|(f, _)| **f > 0.0)
        .map(|(_, a)| *a)
        .collect();
    let outside = touching
        .iter()
        .filter(|a| !(25.0..=65.0).contains(*a))
        .count();
    let share = |k: usize| {
        if touching.is_empty() {
            0.0
        } else {
            k as f64 / touching.len() as f64
        }
    };
    // segment 2 of eq. 2: the taper, γ/2 < |θ − φ| < γ
    let taper = touching
        .iter()
        .filter(|a| (10.0..20.0).contains(&(*a - 45.0).abs()))
        .count();
    Ok(Contact {
        fraction: stats.fraction(),
        max_normal: stats.max_normal,
        outside: share(outside),
        taper: share(taper),
    })
}

/// Steady-state blade contact: contact fraction, largest normal force (N),
/// shares of the in-contact samples outside the reduced-gap zone and in its
/// taper (segment 2 of eq. 2).
struct Contact {
    fraction: f64,
    max_normal: f64,
    outside: f64,
    taper: f64,
}

fn rub() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper002_rub";
    let lock = blade_contact("rub.toml", 152.0)?;
    let loose = blade_contact("looseness_rub.toml", 152.0)?;
    let lock143 = blade_contact("rub.toml", 143.0)?;
    let loose143 = blade_contact("looseness_rub.toml", 143.0)?;
    let row = |q: &str, expected: f64, computed: f64, c: Criterion| {
        Row::new(CASE, q, expected, computed, 0.0, c)
    };
    use Criterion::{Above, Absolute, Report};
    Ok(vec![
        row(
            "152 rad/s, locked: contact fraction (rub)",
            0.0,
            lock.fraction,
            Above,
        ),
        row(
            "152 rad/s, locked: share of contact outside the reduced-gap zone",
            0.0,
            lock.outside,
            Absolute,
        ),
        row(
            "152 rad/s, loose: share of contact outside the reduced-gap zone",
            0.0,
            loose.outside,
            Absolute,
        ),
        row(
            "152 rad/s, locked: share of contact in the zone's taper (segment 2)",
            0.0,
            lock.taper,
            Report,
        ),
        row(
            "152 rad/s, loose: share of contact in the taper (segment 2), above locked",
            lock.taper,
            loose.taper,
            Above,
        ),
        row(
            "152 rad/s: largest impact force, loose (N) above locked",
            lock.max_normal,
            loose.max_normal,
            Above,
        ),
        row(
            "152 rad/s: contact fraction, loose above locked",
            lock.fraction,
            loose.fraction,
            Above,
        ),
        row(
            "143 rad/s, locked: contact fraction (no rub)",
            0.0,
            lock143.fraction,
            Absolute,
        ),
        row(
            "143 rad/s, loose: contact fraction (slight rub)",
            0.0,
            loose143.fraction,
            Above,
        ),
        row(
            "143 rad/s, loose: share of contact outside the reduced-gap zone",
            0.0,
            loose143.outside,
            Absolute,
        ),
        row(
            "143 rad/s, loose: largest impact force, N",
            0.0,
            loose143.max_normal,
            Report,
        ),
    ])
}

fn rk4_crosscheck() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper002_rk4_crosscheck";
    let cols = ["disc.z.peak", "pedestal.peak"];
    let mut rows = Vec::new();
    for (file, speeds) in [
        ("base.toml", "160,250"),
        ("looseness.toml", "152,250"),
        ("absorber.toml", "145,250"),
    ] {
        let a = columns_by(file, speeds, &cols, None, 250.0)?;
        let b = columns_by(file, speeds, &cols, Some(1000.0), 250.0)?;
        for ((w, x), (_, y)) in a.iter().zip(&b) {
            for (k, c) in cols.iter().enumerate() {
                // the disc amplitudes are the 0.5 % comparison; the
                // pedestal's are reported: at 250 rad/s with the absorber its
                // 5.8 µm peak over revolutions 250–300 moves by 4 % (5.73–
                // 5.98 µm) with the tolerance and round-off-level changes of
                // the integrator (docs/validation.md)
                let criterion = if k == 0 {
                    Criterion::Relative
                } else {
                    Criterion::Report
                };
                rows.push(Row::new(
                    CASE,
                    format!("{file} at {w} rad/s: {c}, mm (RK4 value expected)"),
                    y[k] * 1e3,
                    x[k] * 1e3,
                    5e-3,
                    criterion,
                ));
            }
        }
    }
    Ok(rows)
}

fn rub_branches() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper002_rub_branches";
    let a = blade_contact_by("looseness_rub.toml", 152.0, None)?;
    let b = blade_contact_by("looseness_rub.toml", 152.0, Some(1000))?;
    let c = blade_contact_by("looseness_rub.toml", 152.0, Some(2000))?;
    Ok(vec![
        Row::new(CASE, "largest impact force, N: DOPRI5 (RK4 1000/rev expected)", b.max_normal, a.max_normal, 1e-2, Criterion::Relative),
        Row::new(CASE, "contact fraction: DOPRI5 (RK4 1000/rev expected)", b.fraction, a.fraction, 1e-2, Criterion::Relative),
        Row::new(CASE, "largest impact force, N: RK4 2000/rev (another branch; RK4 1000/rev in the expected column)", b.max_normal, c.max_normal, 0.0, Criterion::Report),
        Row::new(CASE, "contact fraction: RK4 2000/rev (another branch)", b.fraction, c.fraction, 0.0, Criterion::Report),
    ])
}

fn energy() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper002_energy";
    let mut rows = Vec::new();
    for (file, w) in [
        ("looseness_rub.toml", 152.0),
        ("absorber.toml", 145.0),
        ("absorber_rub.toml", 152.0),
    ] {
        let mut m = example_model(file)?;
        m.speed = Some(crate::model::Speed {
            rad_s: Some(w),
            ..Default::default()
        });
        let s = m.solver.as_mut().ok_or("no [solver]")?;
        s.t_end = 300.0 * std::f64::consts::TAU / w;
        let sys = crate::build_system(&m).map_err(|e| e.to_string())?;
        let mut run = TransientProblem::from_model(&m, &sys).map_err(|e| e.to_string())?;
        let r = super::completed(run.run(&sys).map_err(|e| e.to_string())?, file)?;
        rows.push(Row::new(
            CASE,
            format!("{file} at {w} rad/s: relative energy residual"),
            0.0,
            r.energy.relative_residual,
            1e-5,
            Criterion::Absolute,
        ));
    }
    Ok(rows)
}
