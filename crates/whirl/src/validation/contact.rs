//! Contact validation (issue 4): impacts against closed forms (Hertz
//! duration, linear spring–dashpot restitution), the effective restitution
//! of the hysteresis laws with an exact energy check, and the synchronous
//! full annular rub of a Jeffcott rotor with friction.

use std::f64::consts::PI;

use super::{body_model, completed, system_from_str, Case, Criterion, Row};
use crate::forces::contact::{Contact, DampingMode, Friction, Geometry, NormalLaw};
use crate::forces::ForceElement;
use crate::solve::transient::{dopri5, DopriOptions};
use crate::solve::transient::{newmark, NewmarkOptions, Scheme};
use crate::solve::transient::{Loads, Probe, ProbeKind, TransientResult};

pub(super) fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "hertz_impact_duration",
            description: "a free mass hitting a rigid stop with a Hertz law K·δ^1.5: contact duration 2.9432·δ_max/v0, δ_max = (5mv0²/(4K))^(2/5)",
            source: "T = 2δ_max/v0 ∫₀¹(1 − x^{5/2})^{−1/2}dx = 2.94324 δ_max/v0 (Beta-function value; Johnson, Contact Mechanics, §11.4)",
            run: hertz_impact,
        },
        Case {
            name: "linear_impact_restitution",
            description: "linear spring–dashpot impact (tensile force allowed): restitution exp(−πζ/√(1−ζ²))",
            source: "closed form e = exp(−πζ/√(1−ζ²)) of the linear spring–dashpot",
            run: linear_impact,
        },
        Case {
            name: "hysteresis_restitution",
            description: "Lankarani–Nikravesh and Flores impacts: effective restitution for e = 0.3…0.9 (reported) and the energy lost = ½mv0²(1 − e_eff²) from the contact's integrated work",
            source: "e_eff reported (Lankarani & Nikravesh 1990; Flores et al. 2011; both known to differ from e at low e); the energy check is exact: the contact's integrated work equals ½m(v0² − v_out²)",
            run: hysteresis,
        },
        Case {
            name: "stick_slip_block",
            description: "a mass pressed on a stop (N = 100 N, μ = 0.3) under a tangential pull F: stick–slip holds it for F < μN (elastic stick, no creep) and slides it at (F − μN)/m for F > μN; the tanh regularisation creeps at v_s·atanh(F/μN)",
            source: "closed forms: stuck mass on the stick spring y = F/k_t(1 − cos ω_t t) (peak 2F/k_t, mean velocity 0); sliding acceleration (F − μN)/m; regularised steady creep m·0 = F − μN tanh(v/v_s)",
            run: stick_slip_block,
        },
        Case {
            name: "jeffcott_rub_rigid_ring_augmented",
            description: "synchronous full annular rub of a Jeffcott rotor in a rigid ring (augmented Lagrangian, μ = 0.1), started at rest: whirl radius = clearance and the closed-form normal force",
            source: "κ → ∞ limit of the elastic-ring closed form: (1 − η² + n)² + (2ζη + μn)² = (εη²)², n = N/(kc), r = c",
            run: rub_rigid_ring,
        },
        Case {
            name: "jeffcott_rub_friction",
            description: "synchronous full annular rub of a Jeffcott rotor in an elastic ring with friction μ = 0.1: closed-form whirl radius; full rub and the no-contact orbit coexist above the critical",
            source: "closed form R²[(1 − η² + κ(1 − 1/R))² + (2ζη + μκ(1 − 1/R))²] = (εη²)²; free amplitude εη²/√((1−η²)² + (2ζη)²)",
            run: rub_with_friction,
        },
    ]
}

/// A free body of mass 1 kg resting on a rigid stop below it (−z) with its
/// weight-like load N in −z (starting at the equilibrium penetration, so N
/// is constant), pulled along +y by F from t = 0; Newmark, dt 1e-5 s.
/// Returns (t, y) samples.
fn block(pull: f64, friction: Friction, t_end: f64) -> Result<(Vec<f64>, Vec<f64>), String> {
    let (m, normal, k) = (1.0, 100.0, 1e8);
    let sys = system_from_str(&body_model("block", m, 0.0, 0.0))?;
    let (dy, dz) = (sys.dofs.body_dof(0, 0), sys.dofs.body_dof(0, 1));
    let mut el: Vec<Box<dyn ForceElement>> = vec![Box::new(Contact::new(
        "floor",
        [dy, dz],
        None,
        Geometry::Stops {
            stops: vec![(-0.5 * PI, 0.0)],
        },
        NormalLaw::Penalty {
            k,
            c: 0.0,
            mode: DampingMode::Floor,
        },
        friction,
        0.0,
    ))];
    let mut loads = Loads {
        constant: vec![0.0; sys.n()],
        ..Default::default()
    };
    loads.constant[dy] = pull;
    loads.constant[dz] = -normal;
    let mut u0 = vec![0.0; sys.n()];
    u0[dz] = -normal / k;
    let v0 = vec![0.0; sys.n()];
    let opts = NewmarkOptions::new(1e-5, t_end, 0.0);
    let r = newmark(
        &sys,
        &opts,
        &loads,
        &mut el,
        &[Probe::displacement(&sys, dy)],
        Some((&u0, &v0)),
    )
    .map_err(|e| e.to_string())?;
    let r = completed(r, "block")?;
    let y = r.channels[0].1.clone();
    Ok((r.t, y))
}

fn stick_slip_block() -> Result<Vec<Row>, String> {
    const CASE: &str = "stick_slip_block";
    let (mu, normal, kt) = (0.3, 100.0, 1e6);
    let stick = Friction::StickSlip { mu, stiffness: kt };
    let mut rows = Vec::new();
    // stuck: F = μN/2 on the stick spring, undamped: y = F/k_t (1 − cos ωt)
    let pull = 0.5 * mu * normal;
    let (t, y) = block(pull, stick, 0.2)?;
    let peak = y.iter().fold(0.0f64, |a, b| a.max(*b));
    // average-acceleration Newmark keeps the amplitude exactly; the peak is
    // sampled within ωdt/2 = 5e-3 rad of the crest: 1 − cos = 1.3e-5
    rows.push(Row::new(
        CASE,
        "stuck (F = μN/2): peak displacement, m (closed form 2F/k_t)",
        2.0 * pull / kt,
        peak,
        1e-4,
        Criterion::Relative,
    ));
    let half = t.len() / 2;
    let drift = (y[y.len() - 1] - y[half]).abs() / (t[t.len() - 1] - t[half]);
    // the elastic oscillation (amplitude F/k_t = 1.5e-5 m over 0.1 s) bounds
    // the apparent mean velocity by 2F/k_t/0.1 s = 3e-4 m/s; creep of the
    // tanh model below is 5.5e-4 m/s and grows without bound
    rows.push(Row::new(
        CASE,
        "stuck: mean sliding velocity over the second half, m/s (≤ 2F/k_t per 0.1 s)",
        2.0 * pull / kt / 0.1,
        drift,
        0.0,
        Criterion::Below,
    ));
    // regularised: steady creep v = v_s atanh(F/μN)
    let vs = 1e-3;
    let (t, y) = block(pull, Friction::Tanh { mu, velocity: vs }, 0.2)?;
    let creep = (y[y.len() - 1] - y[half]) / (t[t.len() - 1] - t[half]);
    rows.push(Row::new(
        CASE,
        "tanh (v_s = 1 mm/s), F = μN/2: creep velocity, m/s (closed form v_s·atanh(F/μN))",
        vs * (pull / (mu * normal)).atanh(),
        creep,
        1e-4,
        Criterion::Relative,
    ));
    // sliding: F = 1.5 μN, acceleration (F − μN)/m from a second difference
    // over 0.05 s windows once sliding (exact for a quadratic)
    let pull = 1.5 * mu * normal;
    let (t, y) = block(pull, stick, 0.2)?;
    let i = |tt: f64| {
        t.iter()
            .position(|&x| x >= tt - 1e-12)
            .unwrap_or(t.len() - 1)
    };
    let (a, b, c) = (i(0.1), i(0.15), i(0.2));
    let dt = t[b] - t[a];
    let acc = (y[c] - 2.0 * y[b] + y[a]) / (dt * dt);
    rows.push(Row::new(
        CASE,
        "sliding (F = 1.5 μN): acceleration, m/s² (closed form (F − μN)/m)",
        pull - mu * normal,
        acc,
        1e-6,
        Criterion::Relative,
    ));
    Ok(rows)
}

/// A free body of mass m moving at v0 (+y) towards a rigid flat stop at
/// gap c under `law`; returns (run, contact onset, contact end).
fn impact(
    m: f64,
    v0: f64,
    law: NormalLaw,
    t_end: f64,
) -> Result<(TransientResult, f64, f64), String> {
    let sys = system_from_str(&body_model("ball", m, 0.0, 0.0))?;
    let (dy, dz) = (sys.dofs.body_dof(0, 0), sys.dofs.body_dof(0, 1));
    let gap = 1e-4;
    let mut el: Vec<Box<dyn ForceElement>> = vec![Box::new(Contact::new(
        "stop",
        [dy, dz],
        None,
        Geometry::Stops {
            stops: vec![(0.0, gap)],
        },
        law,
        Friction::None,
        0.0,
    ))];
    let mut u0 = vec![0.0; sys.n()];
    let mut v0v = vec![0.0; sys.n()];
    u0[dy] = 0.0;
    v0v[dy] = v0;
    let mut o = DopriOptions::new(t_end, 0.0);
    o.rtol = 1e-11;
    o.atol = 1e-16;
    o.h0 = 1e-8;
    o.h_max = t_end / 200.0;
    o.event_tol = 1e-13;
    let r = dopri5(
        &sys,
        &o,
        &Loads::default(),
        &mut el,
        &[Probe::displacement(&sys, dy)],
        Some((&u0, &v0v)),
    )
    .map_err(|e| e.to_string())?;
    let r = completed(r, "impact")?;
    let on = r
        .events
        .iter()
        .find(|e| e.direction == 1)
        .ok_or("no contact onset")?
        .t;
    let off = r
        .events
        .iter()
        .find(|e| e.direction == -1)
        .ok_or("no separation")?
        .t;
    Ok((r, on, off))
}

fn hertz_impact() -> Result<Vec<Row>, String> {
    const CASE: &str = "hertz_impact_duration";
    let (m, v0, k) = (0.5, 0.3, 2e10);
    let (_, on, off) = impact(m, v0, NormalLaw::Hertz { k, n: 1.5 }, 2e-3)?;
    let dmax = (5.0 * m * v0 * v0 / (4.0 * k)).powf(0.4);
    // T = 2 δmax/v0 ∫₀¹ (1 − x^{5/2})^{−1/2} dx = 2 δmax/v0 · (2/5)B(2/5, 1/2)
    //   = 2.94324 δmax/v0 (Γ(2/5) = 2.218160, Γ(1/2) = √π, Γ(9/10) = 1.068629)
    let c = 2.0 * 0.4 * 2.218_159_543_757_688 * PI.sqrt() / 1.068_628_702_119_319_4;
    Ok(vec![Row::new(
        CASE,
        "contact duration, s",
        c * dmax / v0,
        off - on,
        1e-3,
        Criterion::Relative,
    )])
}

fn linear_impact() -> Result<Vec<Row>, String> {
    const CASE: &str = "linear_impact_restitution";
    let (m, v0, k): (f64, f64, f64) = (0.5, 0.3, 1e7);
    let mut rows = Vec::new();
    for zeta in [0.05, 0.2, 0.5] {
        let c = 2.0 * zeta * (k * m).sqrt();
        let law = NormalLaw::Penalty {
            k,
            c,
            mode: DampingMode::Linear,
        };
        let (r, _, _) = impact(m, v0, law, 5e-3)?;
        let dy = r.channels[0].0.dof;
        let v_out = -r.final_state.1[dy];
        let e = (-PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
        rows.push(Row::new(
            CASE,
            format!("ζ = {zeta}: restitution v_out/v0"),
            e,
            v_out / v0,
            1e-3,
            Criterion::Relative,
        ));
    }
    Ok(rows)
}

fn hysteresis() -> Result<Vec<Row>, String> {
    const CASE: &str = "hysteresis_restitution";
    let (m, v0, k) = (0.5, 0.3, 2e10);
    let mut rows = Vec::new();
    for e in [0.3, 0.5, 0.7, 0.9] {
        for (name, law) in [
            (
                "Lankarani–Nikravesh",
                NormalLaw::LankaraniNikravesh { k, n: 1.5, e },
            ),
            ("Flores", NormalLaw::Flores { k, n: 1.5, e }),
        ] {
            let (r, _, _) = impact(m, v0, law, 2e-3)?;
            let dy = r.channels[0].0.dof;
            let v_out = -r.final_state.1[dy];
            let e_eff = v_out / v0;
            rows.push(Row::new(
                CASE,
                format!("{name}, e = {e}: effective restitution (reported)"),
                e,
                e_eff,
                0.0,
                Criterion::Report,
            ));
            let lost = -r.energy.element_work;
            rows.push(Row::new(
                CASE,
                format!("{name}, e = {e}: energy dissipated by the contact / ½mv0²(1 − e_eff²)"),
                1.0,
                lost / (0.5 * m * v0 * v0 * (1.0 - e_eff * e_eff)),
                1e-6,
                Criterion::Relative,
            ));
        }
    }
    Ok(rows)
}

/// Closed-form synchronous full annular rub of a Jeffcott rotor in an
/// elastic ring with friction μ:
/// R²[(1 − η² + κ(1 − 1/R))² + (2ζη + μκ(1 − 1/R))²] = (εη²)²,
/// κ = k_s/k, ε = e/c, R = r/c (the largest root).
pub fn full_rub_radius(eta: f64, zeta: f64, kappa: f64, eps: f64, mu: f64) -> f64 {
    let f = |r: f64| {
        let s = kappa * (1.0 - 1.0 / r);
        r * r * ((1.0 - eta * eta + s).powi(2) + (2.0 * zeta * eta + mu * s).powi(2))
            - (eps * eta * eta).powi(2)
    };
    let (mut lo, mut hi) = (1.0, 10.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

/// How a Jeffcott rub run starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// At rest, undeformed.
    Rest,
    /// On the steady no-contact (linear) unbalance orbit: no transient.
    FreeOrbit,
}

/// Outcome of a Jeffcott rub run: smallest and largest whirl radius / c
/// over the last 5 revolutions, the closed-form full-rub radius, the
/// closed-form free (no-contact) amplitude / c, the energy residual.
#[derive(Debug, Clone, Copy)]
pub struct RubRun {
    /// Smallest r/c.
    pub rmin: f64,
    /// Largest r/c.
    pub rmax: f64,
    /// Closed-form full-rub R.
    pub full_rub: f64,
    /// Closed-form no-contact amplitude / c.
    pub free: f64,
    /// Energy balance residual.
    pub residual: f64,
    /// Smallest and largest normal force / (k c) over the record.
    pub normal_min: f64,
    /// See `normal_min`.
    pub normal_max: f64,

    /// Closed-form full-rub normal force / (k c) of a rigid ring.
    pub normal_closed: f64,
}

/// Closed-form normal force n = N/(kc) of synchronous full rub in a rigid
/// ring (the κ → ∞ limit of [`full_rub_radius`], r = c):
/// (1 − η² + n)² + (2ζη + μn)² = (εη²)², the larger root.
fn rigid_ring_force(eta: f64, zeta: f64, eps: f64, mu: f64) -> f64 {
    let (a, b, e) = (1.0 - eta * eta, 2.0 * zeta * eta, eps * eta * eta);
    let (qa, qb, qc) = (1.0 + mu * mu, 2.0 * (a + mu * b), a * a + b * b - e * e);
    (-qb + (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa)
}

/// The Jeffcott rotor of the rub cases: a 5 kg disk at mid-span of a light
/// Euler–Bernoulli shaft (k = 48EI/L³), a viscous damper ζ at the disk,
/// unbalance ε·c (clearance c = 0.1 mm).
struct JeffcottRig {
    sys: crate::system::System,
    dy: usize,
    dz: usize,
    k: f64,
    wn: f64,
    clearance: f64,
}

impl JeffcottRig {
    fn new(zeta: f64, eps: f64) -> Result<JeffcottRig, String> {
        let (l, d, e_mod, m): (f64, f64, f64, f64) = (0.6, 0.012, 2.1e11, 5.0);
        let k = 48.0 * e_mod * (PI * d.powi(4) / 64.0) / l.powi(3);
        let wn = (k / m).sqrt();
        let c = 2.0 * zeta * (k * m).sqrt();
        let clearance = 1e-4;
        let me = eps * clearance * m;
        let src = format!(
            "[[material]]\nname='light'\ndensity=1.0\nyoungs_modulus={e_mod}\npoisson_ratio=0.3\n[[rotor]]\nmaterial='light'\nshear_deformation=false\n[[rotor.section]]\nlength={l}\nouter_diameter={d}\nn_elements=8\n[[disk]]\nnode=5\nmass={m}\ndiametral_inertia=0.02\npolar_inertia=0.04\n[[bearing]]\nnode=1\nkyy=1e13\nkzz=1e13\n[[bearing]]\nnode=9\nkyy=1e13\nkzz=1e13\n[[link]]\nnode=5\ncyy={c}\nczz={c}\n[[unbalance]]\nnode=5\nmagnitude={me}\n"
        );
        let sys = system_from_str(&src)?;
        let (dy, dz) = (sys.dofs.rotor_dof(0, 5, 0), sys.dofs.rotor_dof(0, 5, 1));
        Ok(JeffcottRig {
            sys,
            dy,
            dz,
            k,
            wn,
            clearance,
        })
    }
}

/// Jeffcott rotor ([`JeffcottRig`]) in a ring of stiffness κk with friction
/// μ, unbalance ε·c, at η = Ω/ω_n; Newmark + condensed Newton, 400 steps
/// per revolution, transients decayed by e^{−40}. κ = ∞: a rigid ring —
/// the augmented Lagrangian (ε = 5k, penetration tolerance 1e-6·c,
/// plastic impacts) under generalized-α (ρ∞ = 0).
pub fn jeffcott_rub(
    zeta: f64,
    eta: f64,
    kappa: f64,
    eps: f64,
    mu: f64,
    start: Start,
) -> Result<RubRun, String> {
    let jr = JeffcottRig::new(zeta, eps)?;
    let (sys, dy, dz, k, wn, clearance) = (&jr.sys, jr.dy, jr.dz, jr.k, jr.wn, jr.clearance);
    let rigid = kappa.is_infinite();
    let friction = if mu > 0.0 {
        // the surface slides at Ω·R ≈ 8 m/s: 1 mm/s regularisation is saturated
        Friction::Tanh { mu, velocity: 1e-3 }
    } else {
        Friction::None
    };
    let mut elements: Vec<Box<dyn ForceElement>> = vec![Box::new(Contact::new(
        "ring",
        [dy, dz],
        None,
        Geometry::Annular { clearance },
        if rigid {
            NormalLaw::AugmentedLagrangian {
                k: 5.0 * k,
                tol: 1e-6 * clearance,
                e: 0.0,
            }
        } else {
            NormalLaw::Penalty {
                k: kappa * k,
                c: 0.0,
                mode: DampingMode::Floor,
            }
        },
        friction,
        0.05,
    ))];
    let w = eta * wn;
    let t_end = 40.0 / (zeta * wn);
    let period = 2.0 * PI / w;
    let mut opts = NewmarkOptions::new(period / 400.0, t_end, w);
    opts.run.record_from = t_end - 5.0 * period;
    if rigid {
        opts.scheme = Scheme::GeneralizedAlpha { rho_inf: 0.0 };
    }
    let probes = [
        Probe::displacement(sys, dy),
        Probe::displacement(sys, dz),
        Probe {
            name: "ring.normal_force".into(),
            dof: 0,
            kind: ProbeKind::Element {
                element: 0,
                output: 0,
            },
        },
    ];
    // free synchronous orbit: amplitude εη²/√((1−η²)² + (2ζη)²)·c, lag φ
    let free = eps * eta * eta / ((1.0 - eta * eta).powi(2) + (2.0 * zeta * eta).powi(2)).sqrt();
    let lag = (2.0 * zeta * eta).atan2(1.0 - eta * eta);
    let init = (start == Start::FreeOrbit).then(|| {
        let (mut u0, mut v0) = (vec![0.0; sys.n()], vec![0.0; sys.n()]);
        let a = free * clearance;
        u0[dy] = a * (-lag).cos();
        u0[dz] = a * (-lag).sin();
        v0[dy] = -w * a * (-lag).sin();
        v0[dz] = w * a * (-lag).cos();
        (u0, v0)
    });
    let init_ref = init.as_ref().map(|(u, v)| (u.as_slice(), v.as_slice()));
    let r = newmark(
        sys,
        &opts,
        &Loads::from_system(sys),
        &mut elements,
        &probes,
        init_ref,
    )
    .map_err(|e| e.to_string())?;
    let r = completed(r, "jeffcott rub")?;
    let radii: Vec<f64> = r.channels[0]
        .1
        .iter()
        .zip(&r.channels[1].1)
        .map(|(y, z)| (y * y + z * z).sqrt() / clearance)
        .collect();
    let normal = &r.channels[2].1;
    let scale = k * clearance;
    Ok(RubRun {
        rmin: radii.iter().cloned().fold(f64::INFINITY, f64::min),
        rmax: radii.iter().cloned().fold(0.0, f64::max),
        full_rub: if rigid {
            1.0
        } else {
            full_rub_radius(eta, zeta, kappa, eps, mu)
        },
        free,
        residual: r.energy.relative_residual,
        normal_min: normal.iter().cloned().fold(f64::INFINITY, f64::min) / scale,
        normal_max: normal.iter().cloned().fold(0.0, f64::max) / scale,

        normal_closed: rigid_ring_force(eta, zeta, eps, mu),
    })
}

/// Rows of a full-rub run: whirl radius (1e-4: Newmark's phase error at
/// 400 steps per revolution is ~2e-5) and the energy residual.
fn rub_rows(case: &str, label: &str, r: &RubRun) -> Vec<Row> {
    vec![
        Row::new(
            case,
            format!("{label}smallest whirl radius / clearance"),
            r.full_rub,
            r.rmin,
            1e-4,
            Criterion::Relative,
        ),
        Row::new(
            case,
            format!("{label}largest whirl radius / clearance"),
            r.full_rub,
            r.rmax,
            1e-4,
            Criterion::Relative,
        ),
        Row::new(
            case,
            format!("{label}energy balance residual with the contact's work"),
            0.0,
            r.residual,
            1e-8,
            Criterion::Absolute,
        ),
    ]
}

/// The frictionless case of the transient engine's validation.
pub(super) fn frictionless_rub(case: &str) -> Result<Vec<Row>, String> {
    let r = jeffcott_rub(0.05, 0.8, 5.0, 1.0, 0.0, Start::Rest)?;
    Ok(rub_rows(case, "", &r))
}

fn rub_with_friction() -> Result<Vec<Row>, String> {
    const CASE: &str = "jeffcott_rub_friction";
    // subcritical, ε = 1: only full rub exists (the free orbit would exceed c)
    let sub = jeffcott_rub(0.1, 0.8, 5.0, 1.0, 0.1, Start::Rest)?;
    let mut rows = rub_rows(CASE, "η = 0.8, ζ = 0.1: ", &sub);
    // supercritical, ε = 0.5: the free orbit (0.875c) and full rub coexist;
    // from rest the start-up transient touches the ring and is captured into
    // full rub, from the free orbit the rotor never touches
    let rub = jeffcott_rub(0.1, 1.5, 5.0, 0.5, 0.1, Start::Rest)?;
    rows.extend(rub_rows(CASE, "η = 1.5, from rest: ", &rub));
    let free = jeffcott_rub(0.1, 1.5, 5.0, 0.5, 0.1, Start::FreeOrbit)?;
    rows.push(Row::new(
        CASE,
        "η = 1.5, from the free orbit: largest radius / clearance (no contact)",
        1.0,
        free.rmax,
        0.0,
        Criterion::Below,
    ));
    rows.push(Row::new(
        CASE,
        "η = 1.5, from the free orbit: radius = free amplitude εη²/√((1−η²)²+(2ζη)²)",
        free.free,
        free.rmax,
        1e-4,
        Criterion::Relative,
    ));
    Ok(rows)
}

fn rub_rigid_ring() -> Result<Vec<Row>, String> {
    const CASE: &str = "jeffcott_rub_rigid_ring_augmented";
    let r = jeffcott_rub(0.1, 0.8, f64::INFINITY, 1.0, 0.1, Start::Rest)?;
    // the radius rows only: generalized-α's algorithmic dissipation is not
    // booked, so its energy balance is no identity
    let mut rows = rub_rows(CASE, "η = 0.8, ζ = 0.1: ", &r);
    rows.truncate(2);
    for (what, v) in [("smallest", r.normal_min), ("largest", r.normal_max)] {
        rows.push(Row::new(
            CASE,
            format!("{what} normal force / (k c) over the last 5 revolutions"),
            r.normal_closed,
            v,
            1e-3,
            Criterion::Relative,
        ));
    }
    Ok(rows)
}
