//! Criterion benchmark of paper 004's contact-dominated cases (issue 8's
//! bar: each 10 s case within 1 s of wall time on one core): the backup
//! bearing rig (`examples/backup_bearing/`) on its non-ideal drive in the
//! annular guide, dry and greased, and inside the four pins, over the first
//! 1 s of the shipped 10 s run (the same solver settings), by
//!
//! - `whirl_dopri`: whirl's general path, the shipped DOPRI5 with event
//!   location and the 1e-4 s output grid;
//! - `hand_dopri` (the annular cases): a minimal DOPRI5 written directly for
//!   the same five equations (y, z, θy, θz and the spin φ; the drive's
//!   varying unbalance mass by a 3×3 Schur complement; the Lankarani–
//!   Nikravesh contact with the elastic stick–slip friction and its commit
//!   after each accepted step) with whirl's error norm, step controller and
//!   FSAL, but no event location and no output — the bound on the cost per
//!   step.
//!
//! Each prints its steps and final spin speed, so that the per-step costs
//! can be compared. The kernel does not cut steps at the contact events and
//! takes somewhat fewer steps than whirl (at 3b9350b: dry 139,757 against
//! 154,194 with 25 events; greased 254,266 against 284,459 with 45 events).
//! The spin speed at 1 s is not settled in the tolerance (at 3b9350b, dry:
//! whirl 13.287 rad/s, the kernel 13.472; greased: 21.657 and 22.075), so
//! it tells the runs apart only to a few per cent. Compare ratios measured
//! in the same session: the machines are shared.
//!
//! The kernel copies whirl's contact as it is: the impact velocity δ̇⁻ is
//! latched at the first committed state in contact and forgotten at the
//! first one out of it.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;
use whirl::model::Model;
use whirl::solve::problem::TransientProblem;

/// Simulated time per benchmark iteration, s.
const T_END: f64 = 1.0;

fn model(file: &str) -> Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/backup_bearing")
        .join(file);
    let mut m = Model::from_file(&path).expect("example parses");
    m.solver.as_mut().expect("solver").t_end = T_END;
    m
}

/// Whirl's run: (accepted steps, events, final spin speed).
fn whirl_run(m: &Model) -> (usize, usize, f64) {
    let sys = whirl::build_system(m).expect("builds");
    let mut run = TransientProblem::from_model(m, &sys).expect("runs");
    let r = run.run(&sys).expect("completes");
    let w = r
        .channels
        .iter()
        .find(|(p, _)| p.name == "speed")
        .and_then(|(_, c)| c.last().copied())
        .expect("speed channel");
    (r.steps, r.events.len(), w)
}

/// The rig and the guide of `dry.toml` / `greased.toml` (rig.toml, SI).
struct Rig {
    m: f64,
    id: f64,
    j: f64,
    me: f64,
    c: f64,
    k: [[f64; 4]; 4],
    ip: f64,
    /// Motor: T = unit·C·P(Ω/C), P by its coefficients (constant first).
    poly: [f64; 4],
    scale: f64,
    /// Contact: K_h, exponent, χ = 3(1 − e²)/4, clearance, rim radius, μ, k_t.
    kh: f64,
    exp: f64,
    chi: f64,
    gap: f64,
    radius: f64,
    mu: f64,
    kt: f64,
    /// Initial lateral velocities and spin speed.
    v0: [f64; 2],
    w0: f64,
    /// Tolerances (the model file's).
    rtol: f64,
    atol: f64,
}

fn rig(mu: f64, v0: [f64; 2]) -> Rig {
    let (a, b, c) = (2125.9611257215347, 659.0479489736757, 272.406485575786);
    let e: f64 = 0.85;
    Rig {
        m: 2.46,
        id: 1.87e-3,
        j: 3.08e-3,
        me: 2.46e-5,
        c: 3.905161264378954,
        k: [
            [a, 0.0, 0.0, -b],
            [0.0, a, b, 0.0],
            [0.0, b, c, 0.0],
            [-b, 0.0, 0.0, c],
        ],
        ip: 3.08e-3,
        poly: [290.65, -5.608, 0.177, -0.002441],
        scale: 0.9519977738150889,
        kh: 3.4572623e11,
        exp: 1.5,
        chi: 0.75 * (1.0 - e * e),
        gap: 0.5e-3,
        radius: 0.05,
        mu,
        kt: 1e6,
        v0,
        w0: 62.131,
        rtol: 0.0,
        atol: 0.0,
    }
}

/// The contact's history: stick deflection z, latched impact velocity, and
/// the committed (y, z, φ).
#[derive(Clone, Copy)]
struct Hist {
    stick: f64,
    impact: f64,
    d: [f64; 2],
    phi: f64,
}

type S = [f64; 5];

/// Contact force (f_y, f_z, torque on φ) and the stick deflection at the
/// state, or None when open.
#[inline(always)]
fn contact(p: &Rig, h: &Hist, q: &S, v: &S) -> Option<([f64; 3], f64)> {
    let (d, dd) = ([q[0], q[1]], [v[0], v[1]]);
    let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
    let delta = r - p.gap;
    if delta <= 0.0 {
        return None;
    }
    let n = [d[0] / r, d[1] / r];
    let rate = n[0] * dd[0] + n[1] * dd[1];
    let imp = if h.impact > 0.0 {
        h.impact
    } else if rate > 0.0 {
        rate
    } else {
        f64::MIN_POSITIVE
    };
    // δ^1.5 as whirl's law takes it
    let dn = if p.exp == 1.5 {
        delta * delta.sqrt()
    } else {
        delta.powf(p.exp)
    };
    let nf = (p.kh * dn * (1.0 + p.chi / imp * rate)).max(0.0);
    let t = [-n[1], n[0]];
    let z = h.stick + t[0] * (d[0] - h.d[0]) + t[1] * (d[1] - h.d[1]) + p.radius * (q[4] - h.phi);
    let limit = p.mu * nf;
    let (tf, z) = if p.kt * z.abs() <= limit {
        (p.kt * z, z)
    } else {
        (limit * z.signum(), z.signum() * limit / p.kt)
    };
    Some((
        [
            -(nf * n[0] + tf * t[0]),
            -(nf * n[1] + tf * t[1]),
            -p.radius * tf,
        ],
        z,
    ))
}

/// Accelerations at (q, v): M(φ) a = f, M = diag(m, m, I_d, I_d, J) with
/// the unbalance coupling M[φ][y] = −me sin φ, M[φ][z] = me cos φ.
#[inline(always)]
fn accel(p: &Rig, h: &Hist, q: &S, v: &S) -> S {
    let (s, c) = q[4].sin_cos();
    let w = v[4];
    let mut f = [0.0; 5];
    for (i, fi) in f.iter_mut().enumerate().take(4) {
        *fi = -(p.k[i][0] * q[0] + p.k[i][1] * q[1] + p.k[i][2] * q[2] + p.k[i][3] * q[3]);
    }
    f[0] -= p.c * v[0];
    f[1] -= p.c * v[1];
    // −Ω G v with G[θy][θz] = I_p = −G[θz][θy]
    f[2] -= w * p.ip * v[3];
    f[3] += w * p.ip * v[2];
    f[0] += p.me * w * w * c;
    f[1] += p.me * w * w * s;
    let x = w / p.scale;
    let poly = ((p.poly[3] * x + p.poly[2]) * x + p.poly[1]) * x + p.poly[0];
    f[4] += 1e-3 * p.scale * poly;
    if let Some((fc, _)) = contact(p, h, q, v) {
        f[0] += fc[0];
        f[1] += fc[1];
        f[4] += fc[2];
    }
    let (b0, b1) = (-p.me * s, p.me * c);
    let aphi = (f[4] - (b0 * f[0] + b1 * f[1]) / p.m) / (p.j - (b0 * b0 + b1 * b1) / p.m);
    [
        (f[0] - b0 * aphi) / p.m,
        (f[1] - b1 * aphi) / p.m,
        f[2] / p.id,
        f[3] / p.id,
        aphi,
    ]
}

fn commit(p: &Rig, h: &mut Hist, q: &S, v: &S) {
    let c = contact(p, h, q, v);
    h.stick = c.map_or(0.0, |(_, z)| z);
    let r = (q[0] * q[0] + q[1] * q[1]).sqrt();
    if r - p.gap <= 0.0 {
        h.impact = 0.0;
    } else if h.impact == 0.0 {
        let rate = (q[0] * v[0] + q[1] * v[1]) / r;
        h.impact = if rate > 0.0 { rate } else { f64::MIN_POSITIVE };
    }
    h.d = [q[0], q[1]];
    h.phi = q[4];
}

const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// DOPRI5 over [0, T_END] with whirl's controller: (accepted steps, final
/// spin speed).
#[allow(clippy::needless_range_loop)] // tableau index form
fn hand_dopri(p: &Rig) -> (usize, f64) {
    let mut q: S = [0.0; 5];
    let mut v: S = [0.0, 0.0, 0.0, 0.0, p.w0];
    v[0] = p.v0[0];
    v[1] = p.v0[1];
    let mut hist = Hist {
        stick: 0.0,
        impact: 0.0,
        d: [0.0; 2],
        phi: 0.0,
    };
    commit(p, &mut hist, &q, &v);
    let mut a = accel(p, &hist, &q, &v);
    let (mut t, mut h) = (0.0f64, 1e-6f64);
    let (mut err_prev, mut rejected_last, mut steps) = (1e-4f64, false, 0usize);
    let (mut ku, mut kv) = ([[0.0; 5]; 7], [[0.0; 5]; 7]);
    while t < T_END * (1.0 - 1e-15) {
        let hh = h.min(T_END - t);
        ku[0] = v;
        kv[0] = a;
        let (mut us, mut vs) = (q, v);
        for s in 1..7 {
            for i in 0..5 {
                let (mut du, mut dv) = (0.0, 0.0);
                for l in 0..s {
                    du += A[s][l] * ku[l][i];
                    dv += A[s][l] * kv[l][i];
                }
                us[i] = q[i] + hh * du;
                vs[i] = v[i] + hh * dv;
            }
            ku[s] = vs;
            kv[s] = accel(p, &hist, &us, &vs);
        }
        let mut acc = 0.0f64;
        for i in 0..5 {
            let (mut eu, mut ev) = (0.0, 0.0);
            for l in 0..7 {
                eu += E[l] * ku[l][i];
                ev += E[l] * kv[l][i];
            }
            let su = p.atol + p.rtol * q[i].abs().max(us[i].abs());
            let sv = p.atol + p.rtol * v[i].abs().max(vs[i].abs());
            acc += (hh * eu / su).powi(2) + (hh * ev / sv).powi(2);
        }
        let err = (acc / 10.0).sqrt();
        if !err.is_finite() || err > 1.0 {
            h = hh * (0.9 * err.powf(-0.17)).clamp(0.2, 1.0);
            rejected_last = true;
            continue;
        }
        t += hh;
        (q, v, a) = (us, vs, kv[6]);
        commit(p, &mut hist, &q, &v);
        steps += 1;
        let e = err.max(1e-10);
        let grow = (0.9 * e.powf(-0.17) * err_prev.powf(0.04)).clamp(0.2, 10.0);
        h = hh * if rejected_last { grow.min(1.0) } else { grow };
        err_prev = e.max(1e-4);
        rejected_last = false;
    }
    (steps, v[4])
}

fn benches(c: &mut Criterion) {
    for (file, hand) in [
        ("dry.toml", Some(rig(0.56, [0.09, 0.08]))),
        ("greased.toml", Some(rig(0.08, [0.064, 0.0]))),
        ("pins.toml", None),
    ] {
        let m = model(file);
        let hand = hand.map(|p| {
            // the shipped tolerances
            let s = m.solver.as_ref().expect("solver");
            Rig {
                rtol: s.rtol.expect("rtol"),
                atol: s.atol.expect("atol"),
                ..p
            }
        });
        let (steps, events, w) = whirl_run(&m);
        eprint!("{file}, {T_END} s: whirl {steps} steps, {events} events, final spin {w:.6} rad/s");
        if let Some(p) = &hand {
            let (hs, hw) = hand_dopri(p);
            eprint!("; hand kernel {hs} steps, final spin {hw:.6} rad/s");
        }
        eprintln!();
        let mut g = c.benchmark_group(format!("paper004_{}", file.trim_end_matches(".toml")));
        g.sample_size(10)
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(5));
        g.bench_function("whirl_dopri", |b| b.iter(|| whirl_run(black_box(&m))));
        if let Some(p) = &hand {
            g.bench_function("hand_dopri", |b| b.iter(|| hand_dopri(black_box(p))));
        }
        g.finish();
    }
}

criterion_group!(paper004, benches);
criterion_main!(paper004);
