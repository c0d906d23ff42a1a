//! The non-ideal drive (issue 8) on the implicit integrators: the spin is
//! an unknown of Newmark's Newton iteration. Checked against the closed-form
//! stationary speeds of the Sommerfeld rotor (the criterion of the explicit
//! validation case `sommerfeld_capture`), against DOPRI5 on a rub with
//! friction torque on the spin, and by the energy balance, which the
//! average-acceleration rule closes exactly (to round-off and the Newton
//! tolerance) when every Jacobian term and every work term is right.

use crate::common::example;
use whirl::model::{Method, Model};
use whirl::solve::problem::TransientProblem;
use whirl::solve::transient::{RunStatus, TransientResult};

/// (M, k, c, m e, T₀) of examples/drive/sommerfeld.toml.
const P: (f64, f64, f64, f64, f64) = (10.0, 1e5, 20.0, 0.01, 8.0);

/// L(Ω) − T₀(1 − Ω/Ω₀): the unbalance's load torque (the damping's power
/// per rad/s of the synchronous circular whirl) minus the motor's.
fn balance(w: f64, w0: f64) -> f64 {
    let (m, k, c, me, t0) = P;
    me * me * c * w.powi(5) / ((k - m * w * w).powi(2) + (c * w).powi(2)) - t0 * (1.0 - w / w0)
}

/// Stable stationary speeds below Ω₀ (L − H rising through the root), by
/// a grid scan and bisection.
fn stable_roots(w0: f64) -> Vec<f64> {
    let n = 200_000;
    let mut out = Vec::new();
    for i in 0..n {
        let (a, b) = (w0 * i as f64 / n as f64, w0 * (i + 1) as f64 / n as f64);
        let (fa, fb) = (balance(a, w0), balance(b, w0));
        if fa.signum() != fb.signum() && fb > fa {
            let (mut lo, mut hi) = (a, b);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if balance(mid, w0).signum() == fa.signum() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            out.push(0.5 * (lo + hi));
        }
    }
    out
}

fn run(m: &Model) -> TransientResult {
    let sys = whirl::build_system(m).unwrap();
    let mut run = TransientProblem::from_model(m, &sys).unwrap();
    let r = run.run(&sys).unwrap();
    assert_eq!(r.status, RunStatus::Completed, "{:?}", r.diagnosis);
    r
}

fn channel<'a>(r: &'a TransientResult, name: &str) -> &'a [f64] {
    &r.channels
        .iter()
        .find(|(p, _)| p.name == name)
        .unwrap_or_else(|| panic!("no channel {name}"))
        .1
}

/// The Sommerfeld rotor on Newmark with Ω₀ = `w0`, step `dt`, `t_end`.
fn sommerfeld_newmark(w0: f64, dt: f64, t_end: f64) -> TransientResult {
    let mut m = Model::from_file(&example("drive/sommerfeld.toml")).unwrap();
    if let Some(motor) = m.drive.as_mut().and_then(|d| d.motor.as_mut()) {
        motor.no_load_speed_rad_s = Some(w0);
    }
    let s = m.solver.as_mut().unwrap();
    s.method = Method::Newmark;
    (s.rtol, s.atol, s.output_dt) = (None, None, None);
    s.dt = Some(dt);
    s.t_end = t_end;
    s.record_every = Some((0.01 / dt).round() as usize);
    run(&m)
}

/// Mean of the last `k` samples.
fn tail_mean(x: &[f64], k: usize) -> f64 {
    let t = &x[x.len() - k..];
    t.iter().sum::<f64>() / k as f64
}

/// Ω₀ = 200 rad/s: captured below resonance at the lower stable root;
/// Ω₀ = 400 rad/s: past the fold to the upper root. Tolerance 0.1 % of the
/// closed-form root, as the explicit case. Newmark's frequency error
/// (ωh)²/12 = 2.1e-4 at ω ≈ 99.5 rad/s, h = 5e-4 s shifts the resonance
/// and the captured root with it (measured: 2.0e-4 below the root, where
/// DOPRI5 is within 2e-7); past the fold the speed is still creeping up
/// after 400 s (explicit case: 3e-4 short). Both well inside 1e-3.
#[test]
fn newmark_sommerfeld_capture_and_passage_at_the_closed_form_roots() {
    for (w0, t_end, pick_upper) in [(200.0, 60.0, false), (400.0, 400.0, true)] {
        let r = sommerfeld_newmark(w0, 5e-4, t_end);
        let roots = stable_roots(w0);
        let expected = if pick_upper {
            *roots.last().unwrap()
        } else {
            roots[0]
        };
        let got = tail_mean(channel(&r, "speed"), 100);
        let rel = (got - expected).abs() / expected;
        eprintln!(
            "Ω₀ = {w0}: settled {got:.6} rad/s, root {expected:.6} rad/s, rel {rel:.2e}; energy residual {:.2e}; Newton mean {:.2} max {}; wall {:.2} s",
            r.energy.relative_residual, r.newton_iterations_mean, r.newton_iterations_max, r.wall_time
        );
        assert!(rel < 1e-3, "Ω₀ = {w0}: {got} vs {expected}");
        // average-acceleration Newmark closes the balance to round-off and
        // the Newton tolerance (see the module docs of newmark_drive)
        assert!(r.energy.relative_residual < 1e-4, "{:?}", r.energy);
    }
}

/// The same run on Newmark and DOPRI5 (rtol 1e-8) agree on the captured
/// speed to 0.1 % after 60 s — the two integrators see the same model.
#[test]
fn newmark_and_dopri5_capture_the_same_root() {
    let r = sommerfeld_newmark(200.0, 5e-4, 60.0);
    let mut m = Model::from_file(&example("drive/sommerfeld.toml")).unwrap();
    m.solver.as_mut().unwrap().output_dt = Some(1e-2);
    let d = run(&m);
    let (a, b) = (
        tail_mean(channel(&r, "speed"), 100),
        tail_mean(channel(&d, "speed"), 100),
    );
    eprintln!(
        "captured speed: newmark {a:.6}, dopri5 {b:.6} rad/s, rel {:.2e}",
        (a - b).abs() / b
    );
    assert!((a - b).abs() < 1e-3 * b);
}

/// A rotor with a drive rubbing an annular stator with Coulomb friction:
/// the friction torque acts on the spin (the contact's spin row and column
/// in the Newton Jacobian).
const RUB: &str = r#"
[[body]]
name = "rotor"
mass = 10.0
ky = 1e5
kz = 1e5
cy = 20.0
cz = 20.0

[[unbalance]]
body = "rotor"
magnitude = 0.01

[drive]
inertia = 0.05
initial_speed_rad_s = 95.0
viscous_torque = 1e-3
motor = { type = "linear", torque = 8.0, no_load_speed_rad_s = 200.0 }

[[contact]]
name = "ring"
body = "rotor"
geometry = "annular"
clearance = 2e-3
law = "penalty"
stiffness = 2e7
damping = 200.0
friction = 0.1
friction_model = "tanh"
slip_velocity = 0.05
radius = 0.05

[solver]
method = "newmark"
t_end = 0.3
dt = 1e-4

[[probe]]
body = "rotor"
direction = "y"

[[probe]]
quantity = "speed"

[[probe]]
quantity = "contact"
contact = "ring"
output = "normal_force"
"#;

fn rub(method: Method, dt: f64) -> TransientResult {
    let mut m = Model::from_toml_str(RUB, "rub.toml").unwrap_or_else(|e| panic!("{e}"));
    let s = m.solver.as_mut().unwrap();
    s.method = method;
    if method == Method::Dopri5 {
        s.dt = None;
        s.rtol = Some(1e-10);
        s.atol = Some(1e-13);
        s.output_dt = Some(1e-3);
    } else {
        s.dt = Some(dt);
        s.record_every = Some((1e-3 / dt).round() as usize);
    }
    run(&m)
}

/// Largest difference of two channels sampled at the same times.
fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// Newmark at h (`n1`) and h/2 (`n2`) against a reference (`d`) on the
/// channels `names`: |x_h − x_ref| within 2 e(h), e(h) ≈ 4/3·|x_h − x_{h/2}|
/// the Richardson estimate of Newmark's own O(h²) error (the factor 2 for
/// the estimate's inexactness), and the error falling by ≥ `order` on
/// halving h. Then both Newmark runs close their energy balance (< 1e-4).
fn second_order_against(
    (n1, n2, d): (&TransientResult, &TransientResult, &TransientResult),
    names: &[&str],
    order: f64,
) {
    for &name in names {
        let (a, b, c) = (channel(n1, name), channel(n2, name), channel(d, name));
        let (e1, e2, rich) = (max_diff(a, c), max_diff(b, c), 4.0 / 3.0 * max_diff(a, b));
        let big = c.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        eprintln!(
            "{name}: |newmark(h) − reference| = {e1:.3e} ({:.2e} of max), |newmark(h/2) − reference| = {e2:.3e}, Richardson e(h) = {rich:.3e}, ratio {:.2}",
            e1 / big,
            e1 / e2
        );
        assert!(e1 <= 2.0 * rich, "{name}: {e1} vs estimate {rich}");
        assert!(e1 / e2 >= order, "{name}: not second order: {e1} / {e2}");
    }
    for r in [n1, n2] {
        eprintln!(
            "energy: residual {:.2e} (element work {:.4e} J, ΔT {:.4e} J); Newton mean {:.2} max {}",
            r.energy.relative_residual,
            r.energy.element_work,
            r.energy.delta_kinetic,
            r.newton_iterations_mean,
            r.newton_iterations_max
        );
        assert!(r.energy.relative_residual < 1e-4, "{:?}", r.energy);
    }
}

/// Newmark (h = 1e-4 s and 5e-5 s) against DOPRI5 (rtol 1e-10, its error
/// negligible here) on 0.3 s of rub with friction torque on the spin, by
/// [`second_order_against`] (error ≥ 3× smaller at h/2); the rotor must rub
/// (more than 10 samples in contact).
#[test]
fn newmark_and_dopri5_agree_on_a_rub_with_friction_torque_on_the_spin() {
    let d = rub(Method::Dopri5, 0.0);
    let n1 = rub(Method::Newmark, 1e-4);
    let n2 = rub(Method::Newmark, 5e-5);
    let contact = channel(&d, "ring.normal_force");
    assert!(
        contact.iter().filter(|&&x| x > 0.0).count() > 10,
        "the rotor must rub"
    );
    second_order_against((&n1, &n2, &d), &["rotor.y", "speed"], 3.0);
}

/// Newmark's split of the element work by element (the motor's, the
/// ring's friction and normal work) against DOPRI5's on the same rub: the
/// split converges at second order like the states (error ≥ 3× smaller at
/// h/2, or already at DOPRI5's rtol-1e-10 level) and is within 1 % at h/2.
#[test]
fn newmark_splits_the_element_work_as_dopri5_does() {
    let d = rub(Method::Dopri5, 0.0);
    let n1 = rub(Method::Newmark, 1e-4);
    let n2 = rub(Method::Newmark, 5e-5);
    let work = |r: &TransientResult, name: &str| {
        r.element_works
            .iter()
            .find(|(k, _)| k == name)
            .unwrap_or_else(|| panic!("no work of {name}"))
            .1
    };
    for name in ["drive", "ring"] {
        let w = work(&d, name);
        let (e1, e2) = ((work(&n1, name) - w).abs(), (work(&n2, name) - w).abs());
        eprintln!("{name}: dopri5 {w:.6e} J, newmark errors {e1:.3e} (h), {e2:.3e} (h/2)");
        assert!(w.abs() > 1e-3, "{name} does work: {w}");
        assert!(
            e2 * 3.0 <= e1 || e2 <= 1e-9 * w.abs(),
            "{name}: {e1} → {e2}"
        );
        assert!(e2 <= 1e-2 * w.abs(), "{name}: {e2} of {w}");
    }
}

/// HHT-α with the drive runs and dissipates (its balance residual is the
/// algorithmic damping, reported, small at α = −0.05 and this step).
#[test]
fn hht_with_a_drive_runs_the_rub() {
    let r = rub(Method::Hht, 1e-4);
    let n = rub(Method::Newmark, 1e-4);
    let (a, b) = (channel(&r, "speed"), channel(&n, "speed"));
    let e = max_diff(a, b);
    eprintln!(
        "hht vs newmark speed: {e:.3e} rad/s; hht energy residual {:.2e}",
        r.energy.relative_residual
    );
    assert!(e < 1e-2 * b[0].abs(), "{e}");
}

/// examples/backup_bearing/greased.toml (paper 004: disc on the non-ideal
/// AC motor knocked into the guide, Lankarani–Nikravesh contact with
/// stick–slip friction on the lateral motion and the spin; the rig's
/// gyroscopic matrix makes the φ̇Gq̇ spin column matter) shortened to
/// 0.2 s, on Newmark at two steps and DOPRI5. Tolerances as for the rub
/// above: within 2× the Richardson estimate of Newmark's own error.
fn greased(method: Method, dt: f64) -> TransientResult {
    let mut m = Model::from_file(&example("backup_bearing/greased.toml")).unwrap();
    let s = m.solver.as_mut().unwrap();
    s.method = method;
    s.t_end = 0.2;
    if method == Method::Dopri5 {
        s.rtol = Some(1e-10);
        s.atol = Some(1e-14);
        s.output_dt = Some(1e-4);
    } else {
        (s.rtol, s.atol, s.output_dt) = (None, None, None);
        s.dt = Some(dt);
        s.record_every = Some((1e-4 / dt).round() as usize);
    }
    run(&m)
}

#[test]
fn newmark_and_dopri5_agree_on_the_greased_guide_impact() {
    let d = greased(Method::Dopri5, 0.0);
    let n1 = greased(Method::Newmark, 2e-6);
    let n2 = greased(Method::Newmark, 1e-6);
    let contact = channel(&d, "guide.normal_force");
    eprintln!(
        "greased: {} of {} samples in contact; dopri5 steps {} wall {:.2} s; newmark steps {} wall {:.2} s",
        contact.iter().filter(|&&x| x > 0.0).count(),
        contact.len(),
        d.steps,
        d.wall_time,
        n2.steps,
        n2.wall_time
    );
    // second order (4 asymptotically; measured 3.3): clearly above the 2
    // of a first-order error, e.g. a lagged spin term
    second_order_against((&n1, &n2, &d), &["disc.y", "disc.z", "speed"], 2.5);
}

/// A rigid (augmented-Lagrangian) contact with a drive on an implicit
/// method is refused at set-up, naming the contact's law (the velocity-level
/// impact law is not formulated with the spin as an unknown yet).
#[test]
fn a_rigid_contact_with_a_drive_on_an_implicit_method_is_an_input_error() {
    let src = RUB
        .replace(
            "law = \"penalty\"",
            "law = \"augmented_lagrangian\"\npenetration_tolerance = 1e-6",
        )
        .replace("damping = 200.0\n", "")
        .replace(
            "method = \"newmark\"",
            "method = \"generalized_alpha\"\nrho_inf = 0.0",
        );
    let m = Model::from_toml_str(&src, "rigid.toml").unwrap_or_else(|e| panic!("{e}"));
    let sys = whirl::build_system(&m).unwrap();
    let e = TransientProblem::from_model(&m, &sys).unwrap_err();
    assert_eq!(e.field, "contact[0].law", "{e}");
}

/// A ball bearing with a drive on an implicit method is refused at set-up,
/// naming the bearing (its cage turns with the spin state, and the implicit
/// drive path's Newton matrix has no ∂f/∂φ column for it); the explicit
/// methods (here RK4) take it.
#[test]
fn a_ball_bearing_with_a_drive_on_an_implicit_method_is_an_input_error() {
    let bearing = r#"
[[ball_bearing]]
name = "S1"
a = { body = "rotor" }
balls = 13
outer_race_radius = 0.0395
inner_race_radius = 0.029
contact_stiffness = 12.4e9
clearance = 3e-3
"#;
    let src = format!("{RUB}{bearing}");
    let m = Model::from_toml_str(&src, "balls.toml").unwrap_or_else(|e| panic!("{e}"));
    let sys = whirl::build_system(&m).unwrap();
    let e = TransientProblem::from_model(&m, &sys).unwrap_err();
    assert_eq!(e.field, "ball_bearing[0]", "{e}");
    let explicit = src.replace("method = \"newmark\"", "method = \"rk4\"");
    let m = Model::from_toml_str(&explicit, "balls.toml").unwrap_or_else(|e| panic!("{e}"));
    assert!(TransientProblem::from_model(&m, &sys).is_ok());
}

/// `start = "steady"` with a `[drive]` (issue 22, item 7): the run starts
/// from the linear steady state at the drive's initial speed Ω₀, i.e. the
/// Jeffcott body's unbalance response y(0) = Re Q, ż(0) = Ω₀·Re Q with
/// Q = m e Ω₀² / (k − MΩ₀² + i c Ω₀) (closed form; the spin DOF is held at
/// angle 0 for the linear solve and set spinning at Ω₀). It used to fail
/// with "singular matrix in dynamic stiffness at 0.000 rpm". Tolerance
/// 1e-12 relative: the banded solve of a 2×2 system is exact to round-off.
#[test]
fn steady_start_with_a_drive_is_the_unbalance_response_at_the_initial_speed() {
    let mut m = Model::from_file(&example("drive/sommerfeld.toml")).unwrap();
    let w0 = 150.0;
    m.drive.as_mut().unwrap().initial_speed_rad_s = w0;
    let s = m.solver.as_mut().unwrap();
    s.start = whirl::model::StartState::Steady;
    s.t_end = 1e-3;
    let sys = whirl::build_system(&m).unwrap();
    let run = TransientProblem::from_model(&m, &sys).unwrap();
    let (u0, v0) = run
        .initial
        .as_ref()
        .expect("a steady start sets the initial state");
    let (mass, k, c, me, _) = P;
    let den = num_complex::Complex64::new(k - mass * w0 * w0, c * w0);
    let q = me * w0 * w0 / den;
    let y = sys.dofs.find("rotor.y").unwrap();
    let z = sys.dofs.find("rotor.z").unwrap();
    let spin = sys.dofs.find("spin").unwrap();
    assert!(
        (u0[y] - q.re).abs() <= 1e-12 * q.norm(),
        "{} vs {}",
        u0[y],
        q.re
    );
    // forward whirl z(t) = Im(Q e^{iΩ₀t}): z(0) = Im Q, ż(0) = Ω₀ Re Q
    assert!(
        (u0[z] - q.im).abs() <= 1e-12 * q.norm(),
        "{} vs {}",
        u0[z],
        q.im
    );
    assert!((v0[y] - (-w0 * q.im)).abs() <= 1e-12 * w0 * q.norm());
    assert!(
        (v0[z] - w0 * q.re).abs() <= 1e-12 * w0 * q.norm(),
        "{} vs {}",
        v0[z],
        w0 * q.re
    );
    assert_eq!(u0[spin], 0.0);
    assert_eq!(v0[spin], w0);
    let mut run = run;
    let r = run.run(&sys).unwrap();
    assert_eq!(r.status, RunStatus::Completed, "{:?}", r.diagnosis);
}
