//! Harmonic balance, continuation and Floquet stability (issue 24) on the
//! shipped models: the Jeffcott rotor in its friction ring against the
//! full rub's closed form, a Neimark–Sacker point against the linearised
//! full rub's, and paper 002's cubic rotor against the transient sweep's
//! steady states.

use super::{Case, Criterion, Row};
use crate::solve::hb::continuation::{BifurcationKind, ContinuationSettings};
use crate::solve::hb::{model_branch, HbSettings, ModelBranch};

pub(super) fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "hb_jeffcott_ring",
            description: "HB branch (H = 7) of the lumped Jeffcott rotor in a friction ring (examples/hb/jeffcott_ring_lumped.toml: κ = 5, μ = 0.1, ζ = 0.1, ε = 0.5, ω_n = 200 rad/s) over 60–600 rad/s: every orbit on its closed form, the jump-down fold and the touch where the unstable full rub meets the ring, the unstable part",
            source: "closed form of the circular orbit: R = εη²/√((1 − η²)² + (2ζη)²) off the ring, R²[(1 − η² + κ(1 − 1/R))² + (2ζη + μκ(1 − 1/R))²] = (εη²)² on it; the fold where its roots R > 1 vanish (bisection), the touch where the free orbit's R = 1 (a quadratic in η²)",
            run: ring,
        },
        Case {
            name: "hb_neimark_sacker",
            description: "HB branch of the Jeffcott ring with ζ = 0.08, ε = 0.75 (examples/hb/ns_jeffcott_ring.toml) over 60–400 rad/s: the Neimark–Sacker point where the full rub's backward whirl loses stability, and its multiplier's angle",
            source: "the full rub linearised in the frame turning with the spin (a quartic; the Hurwitz determinant's root), tests/hb_ns.rs: Ω = 291.44064 rad/s, θ/2π = 0.471803",
            run: neimark_sacker,
        },
        Case {
            name: "hb_paper002_cubic",
            description: "HB branch of paper 002's rotor with the cubic shaft (examples/rotor_casing_nes/base.toml) over 100–300 rad/s against the shipped sweep's transient steady states from rest (DOPRI5, 250 + 50 revolutions) at every 1 rad/s: each is one of the branch's stable orbits",
            source: "second method: the transient runs of `whirl sweep` (paper002_geometric_nonlinearity's sweep)",
            run: paper002_cubic,
        },
        Case {
            name: "hb_paper002_looseness",
            description: "HB branch (H = 30) of paper 002's rotor with the loose pedestal (examples/rotor_casing_nes/looseness.toml), from a transient start at 145 rad/s both ways (120–156 rad/s), the switching instants of the looseness corrected (hb::crossing), the multipliers the flow's by shooting (hb::shooting): the sweep's states from rest on its stable orbits (136–152 rad/s), the sweep's peak on it, and the period doubling where the sweep continued down stops being periodic; from a transient start at 158 rad/s the branch beyond the resonance, its states from rest and its fold where the sweep from rest drops; reported: the branch's fold near 153 rad/s, which the sweep continued up passes on a coexisting orbit",
            source: "second method: the transient runs of `whirl sweep` from rest (and, reported, continued down)",
            run: paper002_looseness,
        },
        Case {
            name: "hb_paper002_rub",
            description: "HB branch of paper 002's rotor with the blade–casing rub (examples/rotor_casing_nes/rub.toml) over 100–300 rad/s against the transient states of `whirl sweep` (DOPRI5, 250 + 50 revolutions, 1 rad/s): from rest (145–185 rad/s) and continued down from 175 rad/s, each on one of the branch's stable orbits; the sweep down's jump up at the branch's fold; the sweep up's loss of periodicity beside the first Neimark–Sacker point",
            source: "second method: the transient runs of `whirl sweep`, from rest and continued (`--continue down`, `up`)",
            run: paper002_rub,
        },
    ]
}

fn branch(
    folder: &str,
    file: &str,
    range: (f64, f64),
    max_step: f64,
) -> Result<ModelBranch, String> {
    let model = super::example_model(folder, file)?;
    let mut set = ContinuationSettings::new((0.0, 0.0));
    set.step = (set.step.0.min(max_step), set.step.1, max_step);
    model_branch(
        &model,
        "speed.rad_s",
        range,
        HbSettings::default(),
        set,
        None,
    )
    .map_err(|e| format!("{file}: {e}"))
}

fn folds(b: &ModelBranch, kind: BifurcationKind) -> Vec<f64> {
    b.branch
        .bifurcations
        .iter()
        .filter(|f| f.kind == kind)
        .map(|f| f.lambda)
        .collect()
}

fn ring() -> Result<Vec<Row>, String> {
    const CASE: &str = "hb_jeffcott_ring";
    let (wn, zeta, kappa, mu, eps, clr) = (200.0f64, 0.1f64, 5.0f64, 0.1f64, 0.5f64, 1e-4f64);
    let b = branch("hb", "jeffcott_ring_lumped.toml", (60.0, 600.0), 0.2)?;
    let eps_on = |r: f64, eta: f64| {
        let s = kappa * (1.0 - 1.0 / r);
        r * ((1.0 - eta * eta + s).powi(2) + (2.0 * zeta * eta + mu * s).powi(2)).sqrt()
            / (eta * eta)
    };
    let eps_free = |r: f64, eta: f64| {
        r * ((1.0 - eta * eta).powi(2) + (2.0 * zeta * eta).powi(2)).sqrt() / (eta * eta)
    };
    // every point: the ε its radius needs at its speed
    let (mut worst, mut unstable_rub) = (0.0f64, 0);
    for (p, r) in b.branch.points.iter().zip(&b.responses) {
        let eta = p.lambda / wn;
        let radius = r.probes[0].harmonics[1] / clr;
        let need = if radius < 1.0 {
            eps_free(radius, eta)
        } else {
            if p.stable == Some(false) {
                unstable_rub += 1;
            }
            eps_on(radius, eta)
        };
        worst = worst.max((need - eps).abs() / eps);
    }
    // the closed form's fold: the largest η with a root R > 1
    // min over R > 1 of ε(R, η): the best of a grid fine near the ring,
    // refined by golden section between its two neighbours
    let min_eps = |eta: f64| {
        let n = 2000;
        let r_at = |i: usize| 1.0 + 1e-12 + 49.0 * (i as f64 / n as f64).powi(2);
        let best = (0..=n)
            .min_by(|&a, &c| eps_on(r_at(a), eta).total_cmp(&eps_on(r_at(c), eta)))
            .unwrap_or(0);
        let (mut lo, mut hi) = (r_at(best.saturating_sub(1)), r_at((best + 1).min(n)));
        for _ in 0..200 {
            let (a, c) = (lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo));
            if eps_on(a, eta) < eps_on(c, eta) {
                hi = c;
            } else {
                lo = a;
            }
        }
        eps_on(0.5 * (lo + hi), eta)
    };
    let (mut lo, mut hi) = (1.6, 3.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if min_eps(mid) < eps {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let fold = 0.5 * (lo + hi) * wn;
    // the touch: ε²η⁴ = (1 − η²)² + (2ζη)², u = η², the root above 1
    let (qa, qb) = (1.0 - eps * eps, 4.0 * zeta * zeta - 2.0);
    let u = (-qb + (qb * qb - 4.0 * qa).sqrt()) / (2.0 * qa);
    let touch = u.sqrt() * wn;
    let found = folds(&b, BifurcationKind::Fold);
    let near = |x: f64| {
        found
            .iter()
            .copied()
            .min_by(|a, c| (a - x).abs().total_cmp(&(c - x).abs()))
            .unwrap_or(f64::NAN)
    };
    Ok(vec![
        Row::new(
            CASE,
            "largest relative misfit of a point's ε to the closed form",
            1e-6,
            worst,
            0.0,
            Criterion::Below,
        ),
        Row::new(
            CASE,
            "jump-down fold (full rub's roots vanish), rad/s",
            fold,
            near(fold),
            1e-6,
            Criterion::Relative,
        ),
        Row::new(
            CASE,
            "touch of the unstable full rub with the ring (fold), rad/s",
            touch,
            near(touch),
            1e-6,
            Criterion::Relative,
        ),
        Row::new(
            CASE,
            "unstable full-rub points (more than none)",
            0.0,
            unstable_rub as f64,
            0.0,
            Criterion::Above,
        ),
    ])
}

fn neimark_sacker() -> Result<Vec<Row>, String> {
    const CASE: &str = "hb_neimark_sacker";
    let b = branch("hb", "ns_jeffcott_ring.toml", (60.0, 400.0), 0.2)?;
    let ns: Vec<_> = b
        .branch
        .bifurcations
        .iter()
        .filter(|f| f.kind == BifurcationKind::NeimarkSacker)
        .collect();
    let first = ns
        .iter()
        .min_by(|a, c| a.lambda.total_cmp(&c.lambda))
        .ok_or("no Neimark–Sacker point located")?;
    let mu = crate::linalg::C64::new(first.multiplier.0, first.multiplier.1);
    Ok(vec![
        Row::new(
            CASE,
            "Neimark–Sacker speed, rad/s",
            291.44064,
            first.lambda,
            1e-5,
            Criterion::Relative,
        ),
        Row::new(
            CASE,
            "its multiplier's angle θ/2π",
            0.471803,
            mu.arg().abs() / std::f64::consts::TAU,
            1e-5,
            Criterion::Relative,
        ),
        Row::new(
            CASE,
            "its multiplier's modulus",
            1.0,
            mu.norm(),
            1e-6,
            Criterion::Relative,
        ),
    ])
}

/// (speed, largest |disc z|, stable) at every point of a paper 002 branch.
fn disc_points(b: &ModelBranch) -> Result<Vec<(f64, f64, bool)>, String> {
    let probe = b
        .responses
        .first()
        .and_then(|r| r.probes.iter().position(|p| p.name == "disc.z"))
        .ok_or("no disc.z probe")?;
    Ok(b.branch
        .points
        .iter()
        .zip(&b.responses)
        .map(|(p, r)| (p.lambda, r.probes[probe].max_abs, p.stable == Some(true)))
        .collect())
}

/// The amplitudes of the branch's stable orbits at speed w: one per
/// stretch between two stable points that spans w (linear in between).
fn stable_at(pts: &[(f64, f64, bool)], w: f64) -> Vec<f64> {
    pts.windows(2)
        .filter(|p| p[0].2 && p[1].2)
        .filter_map(|p| {
            let (lo, hi) = (p[0].0.min(p[1].0), p[0].0.max(p[1].0));
            (lo <= w && w <= hi && hi > lo)
                .then(|| p[0].1 + (w - p[0].0) / (p[1].0 - p[0].0) * (p[1].1 - p[0].1))
        })
        .collect()
}

/// The largest relative miss of the transient states `sweep` (speed,
/// amplitude) to the nearest stable orbit of the branch at their speed,
/// and where.
fn worst_miss(pts: &[(f64, f64, bool)], sweep: &[(f64, f64)]) -> (f64, f64) {
    let (mut worst, mut at) = (0.0f64, f64::NAN);
    for &(w, z) in sweep {
        let miss = stable_at(pts, w)
            .into_iter()
            .map(|c| (c - z).abs() / z)
            .fold(f64::INFINITY, f64::min);
        if miss > worst || !miss.is_finite() {
            (worst, at) = (miss, w);
        }
    }
    (worst, at)
}

/// The rows every paper 002 branch has: the worst miss of the sweep's
/// states from rest to the branch's stable orbits, and the sweep's peak
/// on the branch.
fn sweep_rows(
    case: &str,
    pts: &[(f64, f64, bool)],
    sweep: &[(f64, f64)],
) -> Result<Vec<Row>, String> {
    let (worst, at) = worst_miss(pts, sweep);
    let &(wp, zp) = sweep
        .iter()
        .max_by(|a, c| a.1.total_cmp(&c.1))
        .ok_or("empty sweep")?;
    let on_branch = stable_at(pts, wp)
        .into_iter()
        .min_by(|a, c| (a - zp).abs().total_cmp(&(c - zp).abs()))
        .unwrap_or(f64::NAN);
    Ok(vec![
        Row::new(
            case,
            format!(
                "worst miss of a sweep state to the nearest stable HB orbit (at {at:.0} rad/s)"
            ),
            1e-2,
            worst,
            0.0,
            Criterion::Below,
        ),
        Row::new(
            case,
            format!("the sweep's peak disc amplitude ({wp:.0} rad/s) on the branch, mm"),
            zp * 1e3,
            on_branch * 1e3,
            1e-2,
            Criterion::Relative,
        ),
    ])
}

fn paper002_cubic() -> Result<Vec<Row>, String> {
    const CASE: &str = "hb_paper002_cubic";
    // the whole branch: up the hardened resonance to its fold at 276 rad/s,
    // back (unstable) to the fold at 159 rad/s, and on along the lower one
    let b = branch("rotor_casing_nes", "base.toml", (100.0, 300.0), 0.02)?;
    let pts = disc_points(&b)?;
    let sweep = super::paper002::response("base.toml", 140.0, 180.0)?;
    let mut rows = sweep_rows(CASE, &pts, &sweep)?;
    rows.push(Row::new(
        CASE,
        "folds located in 100–300 rad/s (reported)",
        0.0,
        folds(&b, BifurcationKind::Fold).len() as f64,
        0.0,
        Criterion::Report,
    ));
    Ok(rows)
}

fn paper002_looseness() -> Result<Vec<Row>, String> {
    const CASE: &str = "hb_paper002_looseness";
    // the pedestal rests on its stop (x = 0) and rings at its bilinear
    // frequency, ~683 rad/s: its transient dips into the locked side 11
    // times a revolution at 145 rad/s, 16–17 times at 100 rad/s. At
    // H = 15 the start from the transient does not converge at 145 rad/s,
    // from H = 25 it does; H = 30 here. From 145 rad/s both ways: down
    // to where the branch loses stability near 135.7 rad/s, up the
    // resonance to its turn near 153 rad/s
    let model = super::example_model("rotor_casing_nes", "looseness.toml")?;
    let settings = HbSettings {
        harmonics: 30,
        ..HbSettings::default()
    };
    let run = |range: (f64, f64)| {
        let mut set = ContinuationSettings::new((0.0, 0.0));
        set.step = (set.step.0.min(0.02), set.step.1, 0.02);
        model_branch(&model, "speed.rad_s", range, settings, set, Some(300.0))
            .map_err(|e| format!("looseness.toml: {e}"))
    };
    let (down, up) = (run((145.0, 120.0))?, run((145.0, 156.0))?);
    // and from a transient start at 158 rad/s, on the branch beyond the
    // resonance: down to its fold, where the sweep from rest jumps, and
    // back up the unstable middle branch
    let low = run((158.0, 140.0))?;
    let mut pts = disc_points(&down)?;
    pts.reverse();
    pts.extend(disc_points(&up)?);
    // the steady states: the runs whose recorded window is periodic (a
    // run from rest still beating slowly at 0.2 Hz after 250 revolutions,
    // as at 137, 138 and 140 rad/s, has not settled)
    let periodic = |c: Vec<(f64, Vec<f64>)>| -> Vec<(f64, f64)> {
        c.into_iter()
            .filter(|(_, v)| v[1] == 1.0)
            .map(|(w, v)| (w, v[0]))
            .collect()
    };
    let cols = ["disc.z.peak", "orbit.period"];
    let sweep = periodic(super::paper002::columns(
        "looseness.toml",
        "136:152:17",
        &cols,
    )?);
    let mut rows = sweep_rows(CASE, &pts, &sweep)?;
    rows[0].quantity += &format!(", {} periodic runs from rest", sweep.len());
    let cont = super::paper002::continued("looseness.toml", 145.0, 125.0, &cols)?;
    let steady = periodic(cont.clone());
    let (worst, at) = worst_miss(
        &pts,
        &steady
            .iter()
            .copied()
            .filter(|s| s.0 >= 136.0)
            .collect::<Vec<_>>(),
    );
    rows.push(Row::new(
        CASE,
        format!("worst miss of a state of the sweep down (136–145 rad/s) to the nearest stable HB orbit (at {at:.0} rad/s)"),
        1e-2,
        worst,
        0.0,
        Criterion::Below,
    ));
    // the branch loses stability (a multiplier through −1) where the
    // sweep continued down stops being periodic: the multipliers of a
    // switching orbit are the flow's, by shooting (the balance's put the
    // loss at 135.66 rad/s: a near-grazing crossing placed off)
    let lost = cont
        .windows(2)
        .find(|p| p[0].1[1] == 1.0 && p[1].1[1] != 1.0)
        .map(|p| (p[1].0, p[0].0))
        .ok_or("the sweep continued down stays periodic")?;
    let pd = folds(&down, BifurcationKind::PeriodDoubling)
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
    rows.push(Row::new(
        CASE,
        format!(
            "period doubling (the sweep continued down is periodic at {:.0}, not at {:.0} rad/s), rad/s",
            lost.1, lost.0
        ),
        0.5 * (lost.0 + lost.1),
        pd,
        0.5 * (lost.1 - lost.0).abs(),
        Criterion::Absolute,
    ));
    // beyond the resonance: the states from rest on the lower branch
    // (after 1000 revolutions: at 250 the run at 157 rad/s has not
    // settled, 1.901 mm against 1.8755 after 1000 and 2500 alike), and
    // its fold where the sweep from rest jumps between 153 and 154 rad/s
    let beyond = periodic(super::paper002::settled_columns(
        "looseness.toml",
        "154:158:5",
        &cols,
        1000.0,
    )?);
    let (worst, at) = worst_miss(&disc_points(&low)?, &beyond);
    rows.push(Row::new(
        CASE,
        format!("worst miss of a state from rest after 1000 revolutions (154–158 rad/s) to the nearest stable orbit of the branch from 158 rad/s (at {at:.0} rad/s), {} periodic runs", beyond.len()),
        1e-2,
        worst,
        0.0,
        Criterion::Below,
    ));
    let from_rest = super::paper002::columns("looseness.toml", "150:158:9", &["disc.z.peak"])?;
    let drop = from_rest
        .windows(2)
        .find(|p| p[1].1[0] < 0.6 * p[0].1[0])
        .map(|p| (p[0].0, p[1].0))
        .ok_or("the sweep from rest does not drop past the resonance")?;
    let fold = folds(&low, BifurcationKind::Fold)
        .into_iter()
        .fold(f64::INFINITY, f64::min);
    rows.push(Row::new(
        CASE,
        format!(
            "the lower branch's fold (the sweep from rest drops between {:.0} and {:.0} rad/s), rad/s",
            drop.0, drop.1
        ),
        0.5 * (drop.0 + drop.1),
        fold,
        0.5 * (drop.1 - drop.0),
        Criterion::Absolute,
    ));
    // reported, not passed: near 153 rad/s the branch turns (a fold onto
    // a saddle branch, which shooting confirms: the flow's orbit next to
    // the returning branch has a real multiplier above 1), while the sweep
    // up, continued, goes on to 160 rad/s on a coexisting stable orbit
    // (shooting follows it from 153 to 156 rad/s) that this branch, started
    // at 145 rad/s, does not reach (docs/harmonic-balance.md)
    let turn = up
        .branch
        .bifurcations
        .iter()
        .filter(|f| f.kind == BifurcationKind::Fold)
        .min_by(|a, b| a.lambda.total_cmp(&b.lambda));
    rows.push(Row::new(
        CASE,
        "the branch's fold near the resonance, rad/s (reported: the sweep continued up passes it on a coexisting orbit)",
        153.0,
        turn.map_or(f64::NAN, |f| f.lambda),
        0.0,
        Criterion::Report,
    ));
    rows.push(Row::new(
        CASE,
        "the real multiplier of the flow's orbit next to that fold, by shooting (reported: +1 at the flow's own fold)",
        1.0,
        turn.map_or(f64::NAN, |f| f.multiplier.0),
        0.0,
        Criterion::Report,
    ));
    Ok(rows)
}

fn paper002_rub() -> Result<Vec<Row>, String> {
    const CASE: &str = "hb_paper002_rub";
    // up the resonance (stable to a Neimark–Sacker point near 173 rad/s,
    // where the full-period orbit gives way to a quasi-periodic rub), on
    // (unstable) to the fold near 190 rad/s, back to the fold near
    // 159 rad/s, and along the lower branch
    let b = branch("rotor_casing_nes", "rub.toml", (100.0, 300.0), 0.02)?;
    let pts = disc_points(&b)?;
    let sweep = super::paper002::response("rub.toml", 145.0, 185.0)?;
    let mut rows = sweep_rows(CASE, &pts, &sweep)?;
    // the sweep down from 175 rad/s, each speed from the last one's end
    // state: on the lower branch until its fold, where it jumps up
    // (and the sweep up, below; the two run side by side)
    let (down, up) = rayon::join(
        || super::paper002::continued("rub.toml", 175.0, 150.0, &["disc.z.peak"]),
        || super::paper002::continued("rub.toml", 150.0, 180.0, &["orbit.period"]),
    );
    let (down, up) = (down?, up?);
    let down: Vec<(f64, f64)> = down.into_iter().map(|(w, v)| (w, v[0])).collect();
    let jump = down
        .windows(2)
        .find(|p| p[1].1 > 1.5 * p[0].1)
        .map(|p| (p[1].0, p[0].0))
        .ok_or("the sweep down does not jump up")?;
    let fold = folds(&b, BifurcationKind::Fold)
        .into_iter()
        .filter(|&f| (150.0..=200.0).contains(&f))
        .fold(f64::INFINITY, f64::min);
    rows.push(Row::new(
        CASE,
        format!(
            "jump-up fold (the sweep down jumps between {:.0} and {:.0} rad/s), rad/s",
            jump.0, jump.1
        ),
        0.5 * (jump.0 + jump.1),
        fold,
        0.5 * (jump.1 - jump.0),
        Criterion::Absolute,
    ));
    let (worst, at) = worst_miss(&pts, &down);
    rows.push(Row::new(
        CASE,
        format!("worst miss of a state of the sweep down to the nearest stable HB orbit (at {at:.0} rad/s)"),
        1e-2,
        worst,
        0.0,
        Criterion::Below,
    ));
    // the sweep up, continued: periodic until the Neimark–Sacker point,
    // then quasi-periodic (an incommensurate line); reported, as the
    // transient's 300 revolutions cannot grow the new line from a
    // multiplier of 1.0001
    let first = up
        .iter()
        .find(|(_, v)| v[0] != 1.0)
        .map_or(f64::NAN, |(w, _)| *w);
    let ns = b
        .branch
        .bifurcations
        .iter()
        .filter(|f| f.kind == BifurcationKind::NeimarkSacker)
        .map(|f| f.lambda)
        .fold(f64::INFINITY, f64::min);
    rows.push(Row::new(
        CASE,
        format!("first Neimark–Sacker point, rad/s (reported; the sweep up is first not periodic at {first:.0} rad/s)"),
        first,
        ns,
        0.0,
        Criterion::Report,
    ));
    Ok(rows)
}
