//! Issue 22, item 13: Newton on steep regularised friction. Paper 004's dry
//! guide (examples/backup_bearing/dry.toml) with `friction_model = "tanh"`
//! or the published law's `spin_tanh` (v_s = 1 mm/s) on Newmark stopped
//! "diverged" at t ≈ 0.012 s at every step from 40 µs to 5 µs: where the
//! contact point's sliding speed reaches zero (the rolling backward whirl;
//! with `spin_tanh`, the spin itself), the undamped Newton iteration jumped
//! across the few-v_s band of tanh by tens of v_s and cycled between its two
//! saturated branches. With the line search (crate::solve::newton, taken
//! when plain Newton fails) both runs complete; checked against DOPRI5 on
//! the same model, whose error at rtol 1e-8 is far below the 1 % asked.
//!
//! The example files run 0.1 s (5000 Newmark steps), well past the
//! zero-slip point at 0.012 s and into the settled backward whip.

use crate::common::example;
use whirl::model::{Method, Model};
use whirl::signal::orbit::angular_momentum;
use whirl::solve::problem::TransientProblem;
use whirl::solve::transient::{RunStatus, TransientResult};

/// The example `file` as it is (Newmark, dt = 20 µs, samples every 1e-4 s)
/// or on DOPRI5 (rtol 1e-8, atol 1e-11, samples on the same 1e-4 s grid).
fn run(file: &str, method: Method) -> TransientResult {
    let mut m = Model::from_file(&example(file)).unwrap();
    let s = m.solver.as_mut().unwrap();
    if method == Method::Dopri5 {
        s.method = method;
        s.dt = None;
        s.record_every = None;
        s.rtol = Some(1e-8);
        s.atol = Some(1e-11);
        s.output_dt = Some(1e-4);
    }
    let sys = whirl::build_system(&m).unwrap();
    let r = TransientProblem::from_model(&m, &sys)
        .unwrap()
        .run(&sys)
        .unwrap();
    assert_eq!(r.status, RunStatus::Completed, "{file}: {:?}", r.diagnosis);
    r
}

fn channel<'a>(r: &'a TransientResult, name: &str) -> &'a [f64] {
    &r.channels
        .iter()
        .find(|(p, _)| p.name == name)
        .unwrap_or_else(|| panic!("no channel {name}"))
        .1
}

/// (mean spin over the last 20 ms, rad/s; mean angular momentum of the
/// orbit over the same window, m²/s; the guide's work, J).
fn outcome(r: &TransientResult) -> (f64, f64, f64) {
    let n = r.t.len();
    let k = n - 200; // 200 samples of 1e-4 s
    let spin = channel(r, "speed")[k..].iter().sum::<f64>() / (n - k) as f64;
    let l = angular_momentum(
        &channel(r, "disc.y")[k..],
        &channel(r, "disc.z")[k..],
        r.t[1] - r.t[0],
    );
    let work = r
        .element_works
        .iter()
        .find(|(name, _)| name == "guide")
        .expect("the guide's work")
        .1;
    (spin, l, work)
}

/// Both runs complete, and agree with DOPRI5 within the issue's 1 %: the
/// settled spin (relative to the initial 62.131 rad/s, as the paper-law
/// spin ends at ~0: a relative error of a zero is meaningless), the whirl
/// direction (sign of the orbit's angular momentum) and the guide's
/// (friction and impact) work. Measured on this build: spin within 0.03 %
/// of the initial spin in both, work within 0.03 % (tanh) and 0.3 %
/// (spin_tanh). The spin during the collapse itself is not compared: a
/// fixed step times it only to first order (examples/backup_bearing/README.md).
#[test]
fn issue22_13_newmark_with_steep_tanh_friction_completes_and_agrees_with_dopri5() {
    for file in [
        "backup_bearing/dry_tanh_newmark.toml",
        "backup_bearing/dry_paper_law_tanh_newmark.toml",
    ] {
        let n = run(file, Method::Newmark);
        let d = run(file, Method::Dopri5);
        assert_eq!(n.t.len(), d.t.len());
        let ((sn, ln, wn), (sd, ld, wd)) = (outcome(&n), outcome(&d));
        let w0 = channel(&d, "speed")[0];
        eprintln!(
            "{file}: spin {sn:.5} vs {sd:.5} rad/s, L {ln:.4e} vs {ld:.4e} m²/s, \
             guide work {wn:.6} vs {wd:.6} J; Newton mean {:.2} max {}, {} steps globalised, \
             {} backtracks",
            n.newton_iterations_mean,
            n.newton_iterations_max,
            n.newton_globalised_steps,
            n.newton_backtracks
        );
        // the line search was needed (the regression) and the run is the
        // same rub as DOPRI5's: backward whirl
        assert!(n.newton_globalised_steps > 0);
        assert!(ld < 0.0 && ln < 0.0, "backward whirl: {ln} vs {ld}");
        assert!((sn - sd).abs() <= 1e-2 * w0, "{file}: spin {sn} vs {sd}");
        assert!(
            (wn - wd).abs() <= 1e-2 * wd.abs(),
            "{file}: work {wn} vs {wd}"
        );
        // the energy identity of the average-acceleration rule still closes
        assert!(n.energy.relative_residual < 1e-8, "{:?}", n.energy);
    }
}

/// The condensed path (no drive): a 1 kg block on a rigid floor under
/// N = 100 N, pulled along the floor by F = μN/2, with tanh friction of
/// v_s = 10 µm/s (the `stick_slip_block` validation case's model with a
/// hundredth of its v_s) on Newmark at 0.1 ms. Newton starts from the
/// linear prediction, which ignores the friction and slides the block by
/// F h²/(4m) per step, 150 times the tanh band's width v_s h/2: plain
/// Newton fails at every step and the line search solves it (12 iterations
/// on average, up to 39 — hence its own limit, 3 × max_newton). The block
/// creeps at the closed form v_s·atanh(F/μN) over the second half (within
/// 1e-6: Newton's tolerance on 2.7e-10 m of creep a step).
#[test]
fn condensed_newton_with_steep_tanh_friction_completes_at_the_closed_form_creep() {
    use std::f64::consts::PI;
    use whirl::forces::contact::{Contact, DampingMode, Friction, Geometry, NormalLaw};
    use whirl::forces::ForceElement;
    use whirl::solve::transient::{newmark, NewmarkOptions};
    use whirl::solve::transient::{Loads, Probe};
    let toml = "[[material]]\nname='s'\ndensity=7800.0\nyoungs_modulus=2e11\npoisson_ratio=0.3\n\
        [[rotor]]\nmaterial='s'\n[[rotor.section]]\nlength=0.2\nouter_diameter=0.02\n\
        [[bearing]]\nnode=1\nkyy=1e7\nkzz=1e7\n[[bearing]]\nnode=2\nkyy=1e7\nkzz=1e7\n\
        [[body]]\nname='block'\nmass=1.0\n";
    let sys = whirl::build_system(&Model::from_toml_str(toml, "block.toml").unwrap()).unwrap();
    let (dy, dz) = (sys.dofs.body_dof(0, 0), sys.dofs.body_dof(0, 1));
    let (mu, normal, k, vs) = (0.3, 100.0, 1e8, 1e-5);
    let pull = 0.5 * mu * normal;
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
        Friction::Tanh { mu, velocity: vs },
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
    let opts = NewmarkOptions::new(1e-4, 0.2, 0.0);
    let r = newmark(
        &sys,
        &opts,
        &loads,
        &mut el,
        &[Probe::displacement(&sys, dy)],
        Some((&u0, &v0)),
    )
    .unwrap();
    assert_eq!(r.status, RunStatus::Completed, "{:?}", r.diagnosis);
    let (t, y) = (&r.t, &r.channels[0].1);
    let half = t.len() / 2;
    let creep = (y[y.len() - 1] - y[half]) / (t[t.len() - 1] - t[half]);
    let exact = vs * 0.5f64.atanh();
    eprintln!(
        "creep {creep:.9e} m/s vs closed form {exact:.9e}; {} steps globalised, {} backtracks, Newton mean {:.2} max {}",
        r.newton_globalised_steps, r.newton_backtracks, r.newton_iterations_mean, r.newton_iterations_max
    );
    assert!(
        r.newton_globalised_steps > 0,
        "plain Newton sufficed: no regression test"
    );
    assert!((creep - exact).abs() <= 1e-6 * exact, "{creep} vs {exact}");
}
