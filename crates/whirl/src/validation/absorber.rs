//! The nonlinear vibration absorber (paper 002 §2.3) and the explicit
//! integrators' time-varying mass, against two independent values:
//!
//! - on a disc held fixed, the slide settles where the spring balances the
//!   centrifugal pull, k δ³ = m ω² (r0 + δ) (closed form, root of a cubic);
//! - on a free disc (no supports, no unbalance) the lateral momentum of disc
//!   and absorber, (m_d + m)u̇ + m(δ̇ e + ρ ω t), is conserved: the rod's
//!   reaction is internal (the drive's torque has no net force). This
//!   checks the turning mass coupling m·e and the Coriolis and centrifugal
//!   terms together, to the integration tolerance.

use super::{Case, Criterion, Row};
use crate::model::Model;
use crate::solve::problem::TransientProblem;

pub(super) fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "absorber_steady_slide",
            description: "nonlinear vibration absorber on a disc held fixed, 150 rad/s: steady slide δ from rest (dopri5)",
            source: "closed form: the positive root of k δ³ − m ω² δ − m ω² r0 = 0 (slide equation of paper 002 §2.3 at rest on the rod)",
            run: steady_slide,
        },
        Case {
            name: "absorber_momentum",
            description: "nonlinear vibration absorber on a free disc, 150 rad/s, 2 s: largest drift of the lateral momentum of disc + absorber",
            source: "conservation of linear momentum (the rod's reaction is internal), relative to m·r0·ω",
            run: momentum,
        },
    ]
}

const M: f64 = 0.0875;
const K: f64 = 1.9686e5;
const R0: f64 = 0.0122;
const W: f64 = 150.0;

fn model(disc_stiffness: f64, t_end: f64) -> Result<Model, String> {
    let src = format!(
        r#"
[[body]]
name = "disc"
mass = 87.5
ky = {disc_stiffness}
kz = {disc_stiffness}

[[dof]]
name = "nes"

[[absorber]]
name = "nes"
body = "disc"
dof = "nes"
mass = {M}
stiffness = {K}
damping = 26.18
offset = {R0}
angle_deg = 30.0

[speed]
rad_s = {W}

[solver]
method = "dopri5"
t_end = {t_end}
rtol = 1e-10
atol = 1e-13
output_dt = 1e-3

[[probe]]
dof = "nes"

[[probe]]
dof = "nes"
quantity = "velocity"

[[probe]]
body = "disc"
direction = "y"
quantity = "velocity"

[[probe]]
body = "disc"
direction = "z"
quantity = "velocity"

[[probe]]
quantity = "angle"
"#
    );
    Model::from_toml_str(&src, "<absorber validation>").map_err(|e| e.to_string())
}

fn run(m: &Model) -> Result<crate::solve::transient::TransientResult, String> {
    let sys = crate::build_system(m).map_err(|e| e.to_string())?;
    let mut run = TransientProblem::from_model(m, &sys).map_err(|e| e.to_string())?;
    let r = run.run(&sys).map_err(|e| e.to_string())?;
    super::completed(r, "absorber")
}

fn steady_slide() -> Result<Vec<Row>, String> {
    let r = run(&model(1e12, 3.0)?)?;
    let delta = *r.channels[0].1.last().ok_or("no samples")?;
    // Newton on k δ³ − mω²δ − mω²r0 from the large root's side
    let mw2 = M * W * W;
    let mut x = 1.0;
    for _ in 0..100 {
        x -= (K * x * x * x - mw2 * x - mw2 * R0) / (3.0 * K * x * x - mw2);
    }
    Ok(vec![Row::new(
        "absorber_steady_slide",
        "steady slide δ, m",
        x,
        delta,
        1e-6,
        Criterion::Relative,
    )])
}

fn momentum() -> Result<Vec<Row>, String> {
    let r = run(&model(0.0, 2.0)?)?;
    let ch = |k: usize| &r.channels[k].1;
    let (d, dv, vy, vz, phi) = (ch(0), ch(1), ch(2), ch(3), ch(4));
    let md = 87.5 + M; // the disc's DOFs carry the absorber's mass too
    let p = |i: usize| {
        let th = phi[i] + 30f64.to_radians();
        let (s, c) = th.sin_cos();
        let rho = R0 + d[i];
        [
            md * vy[i] + M * (dv[i] * c - rho * W * s),
            md * vz[i] + M * (dv[i] * s + rho * W * c),
        ]
    };
    let p0 = p(0);
    let drift = (0..r.t.len())
        .map(|i| {
            let pi = p(i);
            (pi[0] - p0[0]).hypot(pi[1] - p0[1])
        })
        .fold(0.0, f64::max);
    Ok(vec![Row::new(
        "absorber_momentum",
        "largest |P(t) − P(0)| / (m r0 ω)",
        0.0,
        drift / (M * R0 * W),
        1e-6,
        Criterion::Absolute,
    )])
}
