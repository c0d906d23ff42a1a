//! Paper 004 (rotor–stator contact with a non-ideal drive): the test rig's
//! lateral system, `examples/backup_bearing/rig.toml` — a rigid disc on a
//! massless clamped–free shaft (Table 1) — against the closed-form
//! cantilever-tip model, at rest and at the inverter's 10 Hz.

use super::{Case, Criterion, Row};
use crate::solve::modal::Whirl;
use std::f64::consts::{PI, TAU};

/// Table 1 of paper 004 (SI units).
struct Rig {
    e: f64,
    d: f64,
    l: f64,
    m: f64,
    i_d: f64,
    i_p: f64,
}

const RIG: Rig = Rig {
    e: 2.1e11,
    d: 0.008,
    l: 0.62,
    m: 2.46,
    i_d: 1.87e-3,
    i_p: 3.08e-3,
};

impl Rig {
    /// Tip stiffness (k_yy, k_yΓ, k_ΓΓ) of the clamped–free massless shaft.
    fn tip(&self) -> (f64, f64, f64) {
        let a = self.e * PI * self.d.powi(4) / 64.0 / self.l.powi(3);
        (12.0 * a, -6.0 * a * self.l, 4.0 * a * self.l * self.l)
    }

    /// Undamped whirl frequencies (rad/s) at spin `w`: the positive roots of
    /// (k₁₁ − mω²)(k₂₂ − I_dω² + s·I_pΩω) − k₁₂² = 0, s = +1 forward
    /// (e^{iωt} in y + iz), −1 backward; by sign changes on a fine grid and
    /// bisection.
    fn whirl_frequencies(&self, w: f64, s: f64) -> Vec<f64> {
        let (k11, k12, k22) = self.tip();
        let f = |x: f64| {
            (k11 - self.m * x * x) * (k22 - self.i_d * x * x + s * self.i_p * w * x) - k12 * k12
        };
        let mut roots = Vec::new();
        let (mut x0, step) = (1e-3, 1e-2);
        while x0 < 2000.0 {
            let x1 = x0 + step;
            if f(x0).signum() != f(x1).signum() {
                let (mut lo, mut hi) = (x0, x1);
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    if f(lo).signum() == f(mid).signum() {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                roots.push(0.5 * (lo + hi));
            }
            x0 = x1;
        }
        roots
    }
}

pub(super) fn cases() -> Vec<Case> {
    vec![Case {
        name: "paper004_rig_modes",
        description: "paper 004 rig (examples/backup_bearing/rig.toml, damping off): lateral natural frequencies at rest and the forward/backward whirl frequencies at 10 Hz from whirl's modal analysis; the same rotor as a whirl FE model (Euler–Bernoulli elements of negligible mass, clamped by stiff springs)",
        source: "closed-form cantilever-tip model (Table 1; k_yy = 12EI/L³, k_yΓ = −6EI/L², k_ΓΓ = 4EI/L, disc m_d, I_d, I_p): det = 0 of the 2×2 per whirl direction (issue 8: agree to 0.1 %)",
        run: rig_modes,
    }, Case {
        name: "paper004_backup",
        description: "paper 004's three backup-bearing cases (examples/backup_bearing/: dry and greased annular guide, four pins; non-ideal AC motor of eq. 21, Lankarani–Nikravesh contact, 10 s, DOPRI5) with the published friction law (eqs. 17–20, *_paper_law.toml) and with friction at the contact point's sliding velocity (dry/greased/pins.toml): spin history, whirl direction over the last second, contact fraction and impacts, largest penetration, energy balance split into motor and contact work, steps and events",
        source: "paper 004 §4 (Figs. 13–19) and issue 8: dry — spin near zero within seconds, backward whirl/whip; pins — inside the square, intermittent contact, spin within a few percent; greased — the paper reports forward full annular whirl with the spin slightly reduced (reported, not required: docs/validation.md explains why the published model does not give it)",
        run: backup,
    }]
}

/// What a paper-004 run shows.
struct BackupRun {
    file: &'static str,
    /// Spin speed at the start, its minimum, at the end (rad/s), and when
    /// it first fell below 1 Hz (None: never) or else reached its minimum.
    spin: (f64, f64, f64, Result<f64, f64>),
    /// Mean spin over the last second (rad/s) and the collapse: the centre
    /// of the first 10 ms window whose mean spin is below half the initial
    /// spin (None: never). The raw spin rings at the stuck contact's
    /// ~180 Hz, so its first dip below 1 Hz moves by a ring period with
    /// the ring's phase; the window mean compares two integrators.
    spin_mean: (f64, Option<f64>),
    /// Mean whirl speed over the last second (rad/s, + forward) and the
    /// mean orbital angular momentum per mass (y ż − z ẏ, m²/s).
    whirl: (f64, f64),
    /// Contact fraction, impacts, largest normal force (N), largest
    /// penetration (m).
    contact: (f64, usize, f64, f64),
    /// Largest |y|, |z| of the orbit, m.
    extent: f64,
    /// Motor (drive element) and contact work, J; relative residual.
    energy: (f64, f64, f64),
    steps: usize,
    events: usize,
}

fn backup_run(file: &'static str) -> Result<BackupRun, String> {
    let m = super::example_model("backup_bearing", file)?;
    let sys = crate::build_system(&m).map_err(|e| e.to_string())?;
    let mut run =
        crate::solve::problem::TransientProblem::from_model(&m, &sys).map_err(|e| e.to_string())?;
    let r = super::completed(run.run(&sys).map_err(|e| e.to_string())?, file)?;
    let channel = |suffix: &str| -> Result<&Vec<f64>, String> {
        r.channels
            .iter()
            .find(|(p, _)| p.name.ends_with(suffix))
            .map(|c| &c.1)
            .ok_or_else(|| format!("{file}: no channel *{suffix}"))
    };
    let (y, z, w) = (channel("disc.y")?, channel("disc.z")?, channel("speed")?);
    let (pen, t) = (channel("penetration")?, &r.t);
    let n = t.len();
    let (imin, wmin) =
        w.iter().copied().enumerate().fold(
            (0, f64::INFINITY),
            |a, (i, x)| if x < a.1 { (i, x) } else { a },
        );
    let below = t
        .iter()
        .zip(w)
        .find(|(_, &s)| s < TAU)
        .map(|(&t, _)| t)
        .ok_or(t[imin]);
    // last second: the swept area rate and the unwrapped whirl angle
    let from = t.partition_point(|&x| x < t[n - 1] - 1.0);
    let (mut area, mut turn) = (0.0, 0.0);
    for i in from..n - 1 {
        area += y[i] * z[i + 1] - z[i] * y[i + 1];
        let (a0, a1) = (z[i].atan2(y[i]), z[i + 1].atan2(y[i + 1]));
        turn += (a1 - a0 + PI).rem_euclid(TAU) - PI;
    }
    let span = t[n - 1] - t[from];
    let last_mean = w[from..].iter().sum::<f64>() / (n - from) as f64;
    let (mut acc, mut lo) = (0.0, 0usize);
    let mut collapse = None;
    for i in 0..n {
        acc += w[i];
        while t[lo] <= t[i] - 0.01 {
            acc -= w[lo];
            lo += 1;
        }
        if t[i] >= 0.01 && acc / (i + 1 - lo) as f64 <= 0.5 * w[0] {
            collapse = Some(t[i] - 0.005);
            break;
        }
    }
    let stats = r.contact_stats.first().ok_or("no contact statistics")?;
    let work = |name: &str| {
        r.element_works
            .iter()
            .find(|(k, _)| k == name)
            .map_or(f64::NAN, |w| w.1)
    };
    Ok(BackupRun {
        file,
        spin: (w[0], wmin, w[n - 1], below),
        spin_mean: (last_mean, collapse),
        whirl: (turn / span, area / span),
        contact: (
            stats.in_contact / stats.observed,
            stats.impacts,
            stats.max_normal,
            pen.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ),
        extent: y.iter().chain(z).fold(0.0f64, |a, &b| a.max(b.abs())),
        energy: (work("drive"), work(&stats.name), r.energy.relative_residual),
        steps: r.steps,
        events: r.events.len(),
    })
}

fn backup() -> Result<Vec<Row>, String> {
    use rayon::prelude::*;
    const CASE: &str = "paper004_backup";
    let files = [
        "dry_paper_law.toml",
        "greased_paper_law.toml",
        "pins_paper_law.toml",
        "dry.toml",
        "greased.toml",
        "pins.toml",
        "dry_newmark.toml",
        "greased_newmark.toml",
    ];
    let runs: Vec<BackupRun> = files
        .par_iter()
        .map(|f| backup_run(f))
        .collect::<Result<_, _>>()?;
    let mut rows = Vec::new();
    let mut row = |q: String, e: f64, c: f64, tol: f64, cr: Criterion| {
        rows.push(Row::new(CASE, q, e, c, tol, cr));
    };
    for r in &runs {
        let f = r.file;
        let (w0, wmin, wend, below) = r.spin;
        let kind = f.split(['_', '.']).next().unwrap_or(f);
        match kind {
            "dry" => {
                // "within seconds of the impact"
                row(
                    format!("{f}: spin first below 1 Hz at t, s"),
                    2.0,
                    below.unwrap_or(f64::NAN),
                    0.0,
                    Criterion::Below,
                );
                row(
                    format!("{f}: whirl over the last second, rad/s (backward: < 0)"),
                    0.0,
                    r.whirl.0,
                    0.0,
                    Criterion::Below,
                );
                row(
                    format!("{f}: orbital angular momentum y ż − z ẏ, last second, m²/s (< 0)"),
                    0.0,
                    r.whirl.1,
                    0.0,
                    Criterion::Below,
                );
            }
            "greased" => {
                match below {
                    Ok(t) => row(
                        format!(
                            "{f}: spin first below 1 Hz at t, s (paper: only slightly reduced)"
                        ),
                        0.0,
                        t,
                        0.0,
                        Criterion::Report,
                    ),
                    Err(t) => row(
                        format!("{f}: spin never below 1 Hz; its minimum at t, s"),
                        0.0,
                        t,
                        0.0,
                        Criterion::Report,
                    ),
                }
                row(
                    format!("{f}: whirl over the last second, rad/s (paper: forward, i.e. > 0)"),
                    0.0,
                    r.whirl.0,
                    0.0,
                    Criterion::Report,
                );
            }
            _ => {
                row(
                    format!("{f}: lowest spin / initial spin (within a few percent)"),
                    0.95,
                    wmin / w0,
                    0.0,
                    Criterion::Above,
                );
                row(
                    format!("{f}: contact fraction (intermittent: < 0.5)"),
                    0.5,
                    r.contact.0,
                    0.0,
                    Criterion::Below,
                );
                row(
                    format!("{f}: impacts (intermittent: more than one)"),
                    1.0,
                    r.contact.1 as f64,
                    0.0,
                    Criterion::Above,
                );
                // the square of half-width c, entered by the penetration at most
                // ≤ 0 up to round-off: the orbit's extreme is a deepest impact
                row(format!("{f}: largest |y|, |z| − (clearance + largest penetration), m (inside the square: ≤ 0)"), 1e-15, r.extent - (0.5e-3 + r.contact.3), 0.0, Criterion::Below);
                row(
                    format!("{f}: whirl over the last second, rad/s (reported)"),
                    0.0,
                    r.whirl.0,
                    0.0,
                    Criterion::Report,
                );
            }
        }
        row(
            format!("{f}: lowest spin speed, rad/s (start {w0:.3})"),
            0.0,
            wmin,
            0.0,
            Criterion::Report,
        );
        row(
            format!("{f}: spin speed at 10 s, rad/s"),
            0.0,
            wend,
            0.0,
            Criterion::Report,
        );
        if kind != "pins" {
            row(
                format!("{f}: contact fraction"),
                0.0,
                r.contact.0,
                0.0,
                Criterion::Report,
            );
            row(
                format!("{f}: impacts"),
                0.0,
                r.contact.1 as f64,
                0.0,
                Criterion::Report,
            );
        }
        row(
            format!("{f}: largest penetration, m"),
            0.0,
            r.contact.3,
            0.0,
            Criterion::Report,
        );
        row(
            format!("{f}: largest normal force, N"),
            0.0,
            r.contact.2,
            0.0,
            Criterion::Report,
        );
        // (an implicit run without a drive books the element work in total only)
        if r.energy.0.is_finite() {
            row(
                format!("{f}: motor work, J"),
                0.0,
                r.energy.0,
                0.0,
                Criterion::Report,
            );
            row(
                format!("{f}: contact (friction and impact) work, J"),
                0.0,
                r.energy.1,
                0.0,
                Criterion::Report,
            );
        }
        row(
            format!("{f}: relative energy residual (issue 8: < 1e-4)"),
            0.0,
            r.energy.2,
            1e-4,
            Criterion::Absolute,
        );
        row(
            format!("{f}: steps"),
            0.0,
            r.steps as f64,
            0.0,
            Criterion::Report,
        );
        row(
            format!("{f}: events"),
            0.0,
            r.events as f64,
            0.0,
            Criterion::Report,
        );
    }
    // the Newmark runs (fixed 50 µs) against DOPRI5's on the same case
    for r in runs.iter().filter(|r| r.file.ends_with("_newmark.toml")) {
        let g = r.file.replace("_newmark", "");
        let d = runs
            .iter()
            .find(|d| d.file == g)
            .ok_or_else(|| format!("no DOPRI5 run of {g}"))?;
        let f = format!("{} vs {g}", r.file);
        // the backward whip's rolling sets the last second's spin and
        // whirl; the fixed step's phase error there is (ωh)²/12 ≈ 1e-3
        // at the ~2000 rad/s whirl
        row(
            format!("{f}: mean spin over the last second, rad/s (0.5 %)"),
            d.spin_mean.0,
            r.spin_mean.0,
            5e-3,
            Criterion::Relative,
        );
        row(
            format!("{f}: whirl over the last second, rad/s (1 %)"),
            d.whirl.0,
            r.whirl.0,
            1e-2,
            Criterion::Relative,
        );
        row(
            format!("{f}: contact fraction (±0.01)"),
            d.contact.0,
            r.contact.0,
            1e-2,
            Criterion::Absolute,
        );
        // a peak sampled on the fixed step (the rub's penetration rings
        // at the ~180 Hz of the stuck contact)
        row(
            format!("{f}: largest penetration, m (2 %)"),
            d.contact.3,
            r.contact.3,
            2e-2,
            Criterion::Relative,
        );
        // the motor's work is set by the whip's spin over the 10 s (as the
        // mean spin above); the contact's is reported: most of it is
        // dissipated in the first impacts, which the fixed step
        // under-resolves (docs/validation.md)
        row(
            format!("{f}: motor work, J (1 %)"),
            d.energy.0,
            r.energy.0,
            1e-2,
            Criterion::Relative,
        );
        row(
            format!("{f}: contact work, J"),
            d.energy.1,
            r.energy.1,
            0.0,
            Criterion::Report,
        );
        // reported: the collapse of the first impacts converges only to
        // first order in the step (docs/validation.md)
        row(
            format!("{f}: spin collapse (10 ms mean below half the initial spin) at t, s"),
            d.spin_mean.1.unwrap_or(f64::NAN),
            r.spin_mean.1.unwrap_or(f64::NAN),
            0.0,
            Criterion::Report,
        );
    }
    Ok(rows)
}

/// (frequency rad/s, whirl) of the model's modes at `rpm`, damping removed.
fn modes(m: &crate::model::Model, rpm: f64) -> Result<Vec<(f64, Whirl)>, String> {
    let sys = crate::build_system(m).map_err(|e| e.to_string())?;
    let r =
        crate::solve::modal::modes(&sys, crate::rpm_to_rad_s(rpm), 8).map_err(|e| e.to_string())?;
    let mut v: Vec<(f64, Whirl)> = r
        .modes
        .iter()
        .map(|m| (m.natural_frequency_hz * TAU, m.whirl))
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(v)
}

fn rig_modes() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper004_rig_modes";
    let mut m = super::example_model("backup_bearing", "rig.toml")?;
    for b in &mut m.bodies {
        b.cy = 0.0;
        b.cz = 0.0;
    }
    let mut rows = Vec::new();
    // at rest: each root twice (y and z planes)
    let rest = RIG.whirl_frequencies(0.0, 1.0);
    let at_rest = modes(&m, 0.0)?;
    let fe = modes_fe(0.0)?;
    for (i, &cf) in rest.iter().enumerate() {
        for (what, list, tol) in [("rig.toml", &at_rest, 1e-9), ("FE model", &fe, 1e-6)] {
            let got: Vec<f64> = list
                .iter()
                .map(|x| x.0)
                .filter(|&x| (x / cf - 1.0).abs() < 0.05)
                .collect();
            // the nearest two (one per plane)
            for (p, g) in got.iter().take(2).enumerate() {
                rows.push(Row::new(
                    CASE,
                    format!("{what} at rest: mode {} ({}), rad/s", i + 1, ["y", "z"][p]),
                    cf,
                    *g,
                    tol,
                    Criterion::Relative,
                ));
            }
            if got.len() < 2 {
                return Err(format!("{what}: mode near {cf} rad/s missing: {list:?}"));
            }
        }
    }
    // at 10 Hz: forward and backward roots, matched with whirl's classification
    let w = TAU * 10.0;
    // (the FE model checks the tilt-coupling signs of both planes: with one
    // of them flipped the gyroscopic coupling would split the wrong way)
    let spun = modes(&m, 600.0)?;
    let spun_fe = modes_fe(600.0)?;
    for (s, dir, name) in [
        (1.0, Whirl::Forward, "forward"),
        (-1.0, Whirl::Backward, "backward"),
    ] {
        for (i, cf) in RIG.whirl_frequencies(w, s).iter().enumerate() {
            for (what, list, tol) in [("rig.toml", &spun, 1e-9), ("FE model", &spun_fe, 1e-6)] {
                let got = list
                    .iter()
                    .filter(|x| x.1 == dir)
                    .map(|x| x.0)
                    .min_by(|a, b| (a - cf).abs().total_cmp(&(b - cf).abs()))
                    .unwrap_or(f64::NAN);
                rows.push(Row::new(
                    CASE,
                    format!(
                        "{what} at 10 Hz: {name} whirl {} (classified {name}), rad/s",
                        i + 1
                    ),
                    *cf,
                    got,
                    tol,
                    Criterion::Relative,
                ));
            }
        }
    }
    Ok(rows)
}

/// The rig as a whirl FE rotor: 8 Euler–Bernoulli elements of density
/// 1e-6 of steel's (shaft mass 2.4e-7 of the disc's), clamped at node 1 by
/// 1e12 N/m and N·m/rad springs, the disc at the tip.
fn modes_fe(rpm: f64) -> Result<Vec<(f64, Whirl)>, String> {
    let src = format!(
        r#"
[meta]
name = "paper004_fe"
[[material]]
name = "light steel"
density = 7.85e-3
youngs_modulus = {e}
poisson_ratio = 0.3
[[rotor]]
material = "light steel"
shear_deformation = false
[[rotor.section]]
length = {l}
outer_diameter = {d}
n_elements = 8
[[disk]]
node = 9
mass = {m}
diametral_inertia = {id}
polar_inertia = {ip}
[[bearing]]
name = "clamp"
node = 1
kyy = 1e12
kzz = 1e12
[[link]]
name = "clamp_tilt"
a = {{ y = "rotor.n1.ty", z = "rotor.n1.tz" }}
kyy = 1e12
kzz = 1e12
"#,
        e = RIG.e,
        l = RIG.l,
        d = RIG.d,
        m = RIG.m,
        id = RIG.i_d,
        ip = RIG.i_p
    );
    let m = crate::model::Model::from_toml_str(&src, "<paper004 FE>").map_err(|e| e.to_string())?;
    modes(&m, rpm)
}
