//! The stepping API (issue 23): a run advanced to a time, saved, and
//! continued from the snapshot in a fresh simulation reproduces the
//! uninterrupted run bit for bit — for every method, on models whose force
//! elements carry history (a rubbing ring; a drive whose spin is a state).

use whirl::model::Model;
use whirl::solve::problem::TransientProblem;
use whirl::solve::transient::{RunStatus, Simulation};

/// A lumped Jeffcott rotor (m = 2 kg, k = 8e4 N/m, ζ = 0.1) in an elastic
/// ring (κ = 5) with friction, at 160 rad/s with an unbalance of one
/// clearance: it rubs within the first revolutions.
const RING: &str = r#"
[[body]]
name = "disc"
mass = 2.0
ky = 8e4
kz = 8e4
cy = 80.0
cz = 80.0
[[unbalance]]
body = "disc"
magnitude = 2e-4
[[contact]]
name = "ring"
body = "disc"
geometry = "annular"
clearance = 1e-4
stiffness = 4e5
friction = 0.1
radius = 0.05
[speed]
rad_s = 160.0
"#;
const DRIVE: &str = include_str!("../../../examples/drive/sommerfeld.toml");

/// The ring model with `[solver]`.
fn ring(solver: &str) -> Model {
    Model::from_toml_str(&format!("{RING}[solver]\n{solver}\n"), "ring.toml")
        .unwrap_or_else(|e| panic!("{e}"))
}

/// (u, v, a) at t2 of a run that goes to t1 and on to t2 without a stop,
/// and of one saved at t1 and continued from the snapshot in a fresh
/// simulation of the same problem.
fn both(model: &Model, t1: f64, t2: f64) -> [(Vec<f64>, Vec<f64>, Vec<f64>); 2] {
    let sys = whirl::build_system(model).unwrap();
    let mut pa = TransientProblem::from_model(model, &sys).unwrap();
    let mut a = Simulation::new(&sys, &mut pa).unwrap();
    let st = a.advance_to(t1).unwrap();
    assert_eq!(st, RunStatus::Completed, "{:?}", a.finish().diagnosis);
    assert_eq!(a.advance_to(t2).unwrap(), RunStatus::Completed);
    let (ta, ua, va, aa) = a.state();
    let mut pb = TransientProblem::from_model(model, &sys).unwrap();
    let mut b = Simulation::new(&sys, &mut pb).unwrap();
    b.advance_to(t1).unwrap();
    let saved = b.save();
    assert!(
        (saved.t - t1).abs() <= 1e-9 * t1,
        "saved at {} for {t1}",
        saved.t
    );
    let mut pc = TransientProblem::from_model(model, &sys).unwrap();
    let mut c = Simulation::new(&sys, &mut pc).unwrap();
    c.restore(&saved).unwrap();
    assert_eq!(c.advance_to(t2).unwrap(), RunStatus::Completed);
    let (tc, uc, vc, ac) = c.state();
    assert_eq!(ta.to_bits(), tc.to_bits());
    [(ua, va, aa), (uc, vc, ac)]
}

/// Bit-for-bit equality of two states, naming the first difference.
fn same(what: &str, [a, b]: [(Vec<f64>, Vec<f64>, Vec<f64>); 2]) {
    for (name, x, y) in [("u", &a.0, &b.0), ("v", &a.1, &b.1), ("a", &a.2, &b.2)] {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(x), bits(y), "{what}: {name} differs after the restore");
    }
}

#[test]
fn every_method_continues_a_saved_state_bit_for_bit() {
    // one revolution at 160 rad/s, the ring in contact by then
    let period = std::f64::consts::TAU / 160.0;
    let dt = period / 400.0;
    let (t1, t2) = (20.0 * period, 21.0 * period);
    for solver in [
        format!("method = \"newmark\"\ndt = {dt:e}\nt_end = {t2:e}"),
        format!("method = \"hht\"\nalpha = -0.1\ndt = {dt:e}\nt_end = {t2:e}"),
        format!("method = \"generalized_alpha\"\nrho_inf = 0.8\ndt = {dt:e}\nt_end = {t2:e}"),
        format!("method = \"rk4\"\ndt = {:e}\nt_end = {t2:e}", dt / 8.0),
        format!("method = \"dopri5\"\nrtol = 1e-8\nt_end = {t2:e}"),
    ] {
        let model = ring(&solver);
        same(&solver, both(&model, t1, t2));
    }
}

#[test]
fn the_drive_path_continues_a_saved_state_bit_for_bit() {
    // Sommerfeld's motor on the implicit method: the spin and the
    // predictor's previous acceleration are state; and on DOPRI5
    let base = DRIVE.split("[solver]").next().unwrap();
    for solver in [
        "method = \"newmark\"\ndt = 1e-3\nt_end = 2.0",
        "method = \"dopri5\"\nrtol = 1e-8\nt_end = 2.0",
    ] {
        let src = format!("{base}[solver]\n{solver}\n");
        let model = Model::from_toml_str(&src, "drive.toml").unwrap_or_else(|e| panic!("{e}"));
        same(solver, both(&model, 1.0, 2.0));
    }
}

#[test]
fn a_stepped_run_is_the_uninterrupted_run() {
    // the fixed-step methods land on t1 = 20 periods by themselves: the run
    // saved and continued there ends where TransientProblem::run ends
    let period = std::f64::consts::TAU / 160.0;
    let dt = period / 400.0;
    let t2 = 21.0 * period;
    for method in ["newmark", "rk4"] {
        let model = ring(&format!(
            "method = \"{method}\"\ndt = {dt:e}\nt_end = {t2:e}"
        ));
        let sys = whirl::build_system(&model).unwrap();
        let mut p = TransientProblem::from_model(&model, &sys).unwrap();
        let full = p.run(&sys).unwrap();
        let [_, restored] = both(&model, 20.0 * period, t2);
        same(method, [full.final_state, restored]);
    }
}

#[test]
fn every_method_records_on_a_grid() {
    // the ring's rotor without the ring: a linear unbalance response from
    // rest; 400 steps a revolution for the fixed-step methods, a grid of 50
    // points a revolution over the fifth revolution
    let linear = RING.split("[[contact]]").next().unwrap().to_string()
        + RING.split("radius = 0.05").nth(1).unwrap();
    let period = std::f64::consts::TAU / 160.0;
    let (dt, out) = (period / 400.0, period / 50.0);
    let t_end = 5.0 * period;
    let run = |solver: String| {
        let src = format!(
            "{linear}[solver]\n{solver}\nt_end = {t_end:e}\nrecord_from = {:e}\n",
            4.0 * period
        );
        let model = Model::from_toml_str(&src, "linear.toml").unwrap_or_else(|e| panic!("{e}"));
        let sys = whirl::build_system(&model).unwrap();
        let mut p = TransientProblem::from_model(&model, &sys).unwrap();
        let r = p.run(&sys).unwrap();
        assert_eq!(r.status, RunStatus::Completed);
        r
    };
    let reference = run(format!(
        "method = \"dopri5\"\nrtol = 1e-11\natol = 1e-16\noutput_dt = {out:e}"
    ));
    let y = |r: &whirl::solve::transient::TransientResult| r.channels[0].1.clone();
    let amplitude = y(&reference).iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(amplitude > 1e-6, "the rotor moves: {amplitude:e} m");
    for (method, tol) in [
        // the methods' own error at 400 steps a revolution: the trapezoidal
        // rule's relative period error (ωh)²/12 = 2.1e-5 sets the forced
        // response's error (measured 5.1e-5 of the amplitude, the decaying
        // start-up transient adding its phase error ≤ 2π·5·2.1e-5 = 6.5e-4);
        // for RK4 the global error ~(ωh)⁴ = 6e-8 of a cycle and the Hermite
        // interpolant's h⁴ω⁴/384 = 2e-10 (measured 2.9e-9). Bounds ≈ 4× the
        // measured value, below those estimates.
        ("newmark", 2e-4),
        ("rk4", 1e-8),
    ] {
        let r = run(format!(
            "method = \"{method}\"\ndt = {dt:e}\noutput_dt = {out:e}"
        ));
        assert_eq!(
            r.t.len(),
            reference.t.len(),
            "{method}: one sample a grid point"
        );
        for (a, b) in r.t.iter().zip(&reference.t) {
            assert!(
                (a - b).abs() <= 1e-12 * t_end,
                "{method}: grid time {a} vs {b}"
            );
        }
        let err = y(&r)
            .iter()
            .zip(&y(&reference))
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        eprintln!(
            "{method}: grid error {:.3e} of the amplitude",
            err / amplitude
        );
        assert!(
            err <= tol * amplitude,
            "{method}: grid error {err:e} of {amplitude:e}"
        );
        // a grid point on a step is the step's own state (θ = 1 of the
        // Hermite interpolant): the run recorded at every 8th step agrees
        let steps = run(format!(
            "method = \"{method}\"\ndt = {dt:e}\nrecord_every = 8"
        ));
        for (k, t) in r.t.iter().enumerate() {
            if let Some(j) = steps.t.iter().position(|s| (s - t).abs() < 1e-9 * dt) {
                let (a, b) = (y(&r)[k], y(&steps)[j]);
                assert!(
                    (a - b).abs() <= 1e-12 * amplitude,
                    "{method} at {t}: {a:e} vs {b:e}"
                );
            }
        }
    }
}

#[test]
fn fixed_step_methods_locate_events_on_their_dense_output() {
    // the ring's first contact onset from rest, by DOPRI5 (which cuts its
    // steps at events) and by Newmark and RK4 at 400 steps a revolution
    // locating on their cubic Hermite output
    let period = std::f64::consts::TAU / 160.0;
    let dt = period / 400.0;
    let t_end = 3.0 * period;
    let events = |solver: String| {
        let model = ring(&format!("{solver}\nt_end = {t_end:e}"));
        let sys = whirl::build_system(&model).unwrap();
        let mut p = TransientProblem::from_model(&model, &sys).unwrap();
        let r = p.run(&sys).unwrap();
        assert_eq!(r.status, RunStatus::Completed);
        r.events
    };
    let reference = events("method = \"dopri5\"\nrtol = 1e-10\natol = 1e-15".into());
    assert!(reference.len() >= 2, "the ring closes: {reference:?}");
    for method in ["newmark", "rk4"] {
        let off = events(format!("method = \"{method}\"\ndt = {dt:e}"));
        assert!(off.is_empty(), "{method}: no events unless asked");
        let found = events(format!(
            "method = \"{method}\"\ndt = {dt:e}\nlocate_events = true"
        ));
        let (a, b) = (&found[0], &reference[0]);
        assert_eq!(
            (a.element.as_str(), a.direction),
            (b.element.as_str(), b.direction)
        );
        // the first onset within a tenth of a step of the reference: the
        // interpolant's error at 400 steps a revolution (and, for Newmark,
        // its phase error after the first revolution) is far below that
        assert!(
            (a.t - b.t).abs() < 0.1 * dt,
            "{method}: onset {} vs {}",
            a.t,
            b.t
        );
        // onsets and separations alternate
        for w in found.windows(2) {
            if w[0].element == w[1].element && w[0].index == w[1].index {
                assert_ne!(w[0].direction, w[1].direction, "{method}: {w:?}");
            }
        }
    }
}

#[test]
fn a_run_started_afresh_at_a_state_follows_the_run_through_it() {
    // shooting's building block: start at t₀ = 20 revolutions from the
    // (u, v) the run had there, integrate one revolution, compare with the
    // run. The state (u, v) determines the motion, so a fresh start differs
    // from the run by round-off only for the one-step methods (Newmark: its
    // start acceleration solves the same balance the step enforced; RK4
    // carries no memory) — 1e-9 of the orbit is far above that round-off
    // and far below any method error; DOPRI5 restarts its step-size control,
    // so it agrees to its tolerance (rtol 1e-10 → 1e-6 of the orbit).
    let period = std::f64::consts::TAU / 160.0;
    let dt = period / 400.0;
    let (t1, t2) = (20.0 * period, 21.0 * period);
    for (solver, tol) in [
        (format!("method = \"newmark\"\ndt = {dt:e}"), 1e-9),
        (format!("method = \"rk4\"\ndt = {dt:e}"), 1e-9),
        (
            "method = \"dopri5\"\nrtol = 1e-10\natol = 1e-15".to_string(),
            1e-6,
        ),
    ] {
        let model = ring(&format!("{solver}\nt_end = {t2:e}"));
        let sys = whirl::build_system(&model).unwrap();
        let mut pa = TransientProblem::from_model(&model, &sys).unwrap();
        let mut a = Simulation::new(&sys, &mut pa).unwrap();
        a.advance_to(t1).unwrap();
        let (_, u1, v1, _) = a.state();
        a.advance_to(t2).unwrap();
        let (_, ua, _, _) = a.state();
        let mut pb = TransientProblem::from_model(&model, &sys).unwrap();
        pb.initial = Some((u1, v1));
        let mut b = Simulation::start_at(&sys, &mut pb, t1).unwrap();
        assert_eq!(b.advance_to(t2).unwrap(), RunStatus::Completed);
        let (tb, ub, _, _) = b.state();
        assert!((tb - t2).abs() <= 1e-9 * t2, "{solver}: ends at {tb}");
        let orbit = ua.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let err = ua
            .iter()
            .zip(&ub)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        assert!(err <= tol * orbit, "{solver}: {err:e} of {orbit:e}");
    }
}
