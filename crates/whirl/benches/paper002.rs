//! Criterion benchmark of one paper-002 speed point (issue 7's performance
//! bar): the rotor–casing–pedestal system with the loose pedestal and the
//! eight-blade rub (`examples/rotor_casing_nes/looseness_rub.toml`) at
//! 152 rad/s for 300 revolutions, by
//!
//! - `hand_rk4_1000`: a plain fixed-step RK4 written directly for this
//!   system (the same physics, no framework: the bound of issue 7), at the
//!   paper's step 2π/(1000ω);
//! - `whirl_rk4_1000`: whirl's general path, RK4 at the same step;
//! - `whirl_dopri`: whirl's general path with the shipped DOPRI5 (rtol 1e-7).
//!
//! and the same three without the rub (`looseness.toml`). The kernel's
//! largest steady disc displacement is printed next to whirl's so that the
//! comparison is at equal accuracy (they agree to 1e-6 on the same branch;
//! RK4 at 1000 steps/rev and DOPRI5 reach the same steady state here).
//! Compare ratios measured in the same session: the machines are shared.

use criterion::{criterion_group, criterion_main, Criterion};
use std::f64::consts::TAU;
use std::hint::black_box;
use std::time::Duration;
use whirl::model::{Method, Model};
use whirl::solve::problem::TransientProblem;

const W: f64 = 152.0;
const REVS: f64 = 300.0;

/// Paper 002 Table 1 in whirl's axes (y horizontal, z vertical).
struct P {
    md: f64,
    mc: f64,
    mp: f64,
    me: f64,
    kl: f64,
    ka: f64,
    c: f64,
    kc: f64,
    cc: f64,
    gap_l: f64,
    loose: (f64, f64),
    locked: (f64, f64),
    rub: bool,
}

fn params(rub: bool) -> P {
    let (e, r, l): (f64, f64, f64) = (2.1e11, 0.0122, 0.4488);
    let (i, a) = (
        std::f64::consts::PI * r.powi(4) / 4.0,
        std::f64::consts::PI * r * r,
    );
    let pi = std::f64::consts::PI;
    P {
        md: 87.542,
        mc: 11.6723,
        mp: 58.3613,
        me: 0.01459035,
        kl: e * i * pi.powi(4) / (2.0 * l.powi(3)),
        ka: 3.0 * e * a * pi.powi(4) / (16.0 * l.powi(3)) - e * i * pi.powi(6) / (2.0 * l.powi(5)),
        c: 261.8,
        kc: 2e7,
        cc: 2100.0,
        gap_l: 3e-3,
        loose: (1e7, 350.0),
        locked: (2.2e8, 500.0),
        rub,
    }
}

/// Accelerations of x = [yd, zd, yc, zc, zp] at time t.
fn accel(p: &P, blades: &[[f64; 2]; 8], t: f64, x: &[f64; 5], v: &[f64; 5]) -> [f64; 5] {
    let (s, c) = (W * t).sin_cos();
    let mut f = [0.0; 5];
    // unbalance
    f[0] += p.me * W * W * c;
    f[1] += p.me * W * W * s;
    // shaft: disc to (ground, pedestal), (k_L + k_α r²) d + c ḋ
    let d = [x[0], x[1] - x[4]];
    let dd = [v[0], v[1] - v[4]];
    let k = p.kl + p.ka * (d[0] * d[0] + d[1] * d[1]);
    let fs = [k * d[0] + p.c * dd[0], k * d[1] + p.c * dd[1]];
    f[0] -= fs[0];
    f[1] -= fs[1];
    f[4] += fs[1];
    // loose pedestal
    let (y, vy) = (x[4], v[4]);
    let ((k1, c1), (k2, c2)) = (p.loose, p.locked);
    f[4] -= if y < 0.0 {
        k2 * y + c2 * vy
    } else if y <= p.gap_l {
        k1 * y + c1 * vy
    } else {
        k1 * p.gap_l + k2 * (y - p.gap_l) + c2 * vy
    };
    // casing supports
    for j in 2..4 {
        f[j] -= p.kc * x[j] + p.cc * v[j];
    }
    // blades against the casing, gap 5 mm reduced by 3 mm at 45° ± 10° (taper to ±20°)
    if p.rub {
        let r = [x[0] - x[2], x[1] - x[3]];
        let rv = [v[0] - v[2], v[1] - v[3]];
        for o in blades {
            let e = [c * o[0] - s * o[1], s * o[0] + c * o[1]];
            let th = e[1].atan2(e[0]);
            let mut dx = (th - std::f64::consts::FRAC_PI_4).rem_euclid(TAU);
            if dx > std::f64::consts::PI {
                dx -= TAU;
            }
            let (half, full) = (10f64.to_radians(), 20f64.to_radians());
            let red = if dx.abs() <= half {
                3e-3
            } else if dx.abs() < full {
                3e-3 * (0.5 - 0.5 * (TAU * dx / full).cos())
            } else {
                0.0
            };
            let delta = r[0] * e[0] + r[1] * e[1] - (5e-3 - red);
            if delta > 0.0 {
                let n = 1e6 * delta;
                let tv = [-e[1], e[0]];
                let vrel = W * 0.2432 + tv[0] * rv[0] + tv[1] * rv[1];
                let tf = 0.1 * n * (vrel / 1e-3).tanh();
                for a in 0..2 {
                    let fa = -n * e[a] - tf * tv[a];
                    f[a] += fa;
                    f[2 + a] -= fa;
                }
            }
        }
    }
    let m = [p.md, p.md, p.mc, p.mc, p.mp];
    std::array::from_fn(|j| f[j] / m[j])
}

/// Plain RK4 at 2π/(1000ω) for 300 revolutions from rest; the largest |z|
/// of the disc over the last 50.
fn hand_rk4(p: &P) -> f64 {
    let blades: [[f64; 2]; 8] = std::array::from_fn(|i| {
        let (s, c) = (TAU * i as f64 / 8.0).sin_cos();
        [c, s]
    });
    let h = TAU / W / 1000.0;
    let steps = (REVS * 1000.0) as usize;
    let (mut x, mut v) = ([0.0; 5], [0.0; 5]);
    let mut peak: f64 = 0.0;
    let add = |a: &[f64; 5], b: &[f64; 5], s: f64| -> [f64; 5] {
        std::array::from_fn(|j| a[j] + s * b[j])
    };
    for k in 0..steps {
        let t = k as f64 * h;
        let a1 = accel(p, &blades, t, &x, &v);
        let (x2, v2) = (add(&x, &v, 0.5 * h), add(&v, &a1, 0.5 * h));
        let a2 = accel(p, &blades, t + 0.5 * h, &x2, &v2);
        let (x3, v3) = (add(&x, &v2, 0.5 * h), add(&v, &a2, 0.5 * h));
        let a3 = accel(p, &blades, t + 0.5 * h, &x3, &v3);
        let (x4, v4) = (add(&x, &v3, h), add(&v, &a3, h));
        let a4 = accel(p, &blades, t + h, &x4, &v4);
        for j in 0..5 {
            x[j] += h / 6.0 * (v[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j]);
            v[j] += h / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]);
        }
        if k as f64 >= (REVS - 50.0) * 1000.0 {
            peak = peak.max(x[1].abs());
        }
    }
    peak
}

fn model(file: &str, rk4: bool) -> Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/rotor_casing_nes")
        .join(file);
    let mut m = Model::from_file(&path).expect("example parses");
    let rev = TAU / W;
    m.speed.as_mut().expect("speed").rad_s = Some(W);
    let s = m.solver.as_mut().expect("solver");
    s.t_end = REVS * rev;
    s.record_from = (REVS - 50.0) * rev;
    if rk4 {
        s.method = Method::Rk4;
        s.dt = Some(rev / 1000.0);
        s.record_every = Some(1);
        (s.rtol, s.atol) = (None, None);
    } else {
        s.output_dt = Some(rev / 1000.0);
    }
    m
}

fn whirl_peak(m: &Model) -> f64 {
    let sys = whirl::build_system(m).expect("builds");
    let mut run = TransientProblem::from_model(m, &sys).expect("runs");
    let r = run.run(&sys).expect("completes");
    let z = r
        .channels
        .iter()
        .find(|(p, _)| p.name == "disc.z")
        .expect("disc.z");
    z.1.iter().fold(0.0f64, |a, b| a.max(b.abs()))
}

fn benches(c: &mut Criterion) {
    for (file, rub) in [("looseness_rub.toml", true), ("looseness.toml", false)] {
        let p = params(rub);
        let (mr, md) = (model(file, true), model(file, false));
        eprintln!(
            "{file} at {W} rad/s, largest steady |disc z|: hand RK4 {:.6e} m, whirl RK4 {:.6e} m, whirl DOPRI5 {:.6e} m",
            hand_rk4(&p),
            whirl_peak(&mr),
            whirl_peak(&md)
        );
        let mut g = c.benchmark_group(format!("paper002_{}", file.trim_end_matches(".toml")));
        g.sample_size(10)
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(6));
        g.bench_function("hand_rk4_1000", |b| b.iter(|| hand_rk4(black_box(&p))));
        g.bench_function("whirl_rk4_1000", |b| b.iter(|| whirl_peak(black_box(&mr))));
        g.bench_function("whirl_dopri", |b| b.iter(|| whirl_peak(black_box(&md))));
        g.finish();
    }
}

criterion_group!(paper002, benches);
criterion_main!(paper002);
