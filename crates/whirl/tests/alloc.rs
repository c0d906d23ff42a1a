//! Zero heap allocations per time step (issue 3): a counting global
//! allocator (active only on the thread that asks, so parallel tests do not
//! interfere) shows that runs of 1000 and 3000 steps allocate exactly the
//! same number of times — with and without a nonlinear force element.

use crate::common::example;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use whirl::forces::contact::Contact;
use whirl::forces::ForceElement;
use whirl::model::Model;
use whirl::solve::transient::{newmark, NewmarkOptions, Scheme};
use whirl::solve::transient::{Loads, Probe};
use whirl::system::speed::SpeedProfile;

struct Counting;

thread_local! {
    static ON: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        if ON.with(|o| o.get()) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        if ON.with(|o| o.get()) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count<F: FnOnce()>(f: F) -> usize {
    COUNT.with(|c| c.set(0));
    ON.with(|o| o.set(true));
    f();
    ON.with(|o| o.set(false));
    COUNT.with(|c| c.get())
}

#[test]
fn newmark_steps_do_not_allocate() {
    let m = Model::from_file(&example("two_disk_rotor.toml")).unwrap();
    let sys = whirl::build_system(&m).unwrap();
    let (dy, dz) = (sys.dofs.rotor_dof(0, 10, 0), sys.dofs.rotor_dof(0, 10, 1));
    let loads = Loads::from_system(&sys);
    let probes = [Probe::displacement(&sys, dy)];
    // linear and with a ring; constant speed, and a run-up (refactorisation
    // and influence-matrix update every step) with HHT-α
    let ramp = SpeedProfile::Ramp {
        t0: 0.0,
        t1: 1.0,
        w0: 100.0,
        w1: 300.0,
    };
    for (with_ring, run_up) in [(false, false), (true, false), (false, true), (true, true)] {
        let run = |steps: usize| {
            let mut el: Vec<Box<dyn ForceElement>> = if with_ring {
                vec![Box::new(Contact::ring("ring", [dy, dz], 2e-4, 8e7))]
            } else {
                vec![]
            };
            let mut opts =
                NewmarkOptions::new(1e-4, steps as f64 * 1e-4, whirl::rpm_to_rad_s(1680.0));
            if run_up {
                opts.run.speed = ramp.clone();
                opts.scheme = Scheme::Hht { alpha: -0.1 };
            }
            count(|| {
                let r = newmark(&sys, &opts, &loads, &mut el, &probes, None).unwrap();
                assert_eq!(r.steps, steps);
            })
        };
        let (a, b) = (run(1000), run(3000));
        // the counter works: setting up a run does allocate
        assert!(a > 0);
        assert_eq!(
            a, b,
            "allocations depend on the step count (ring: {with_ring}, run-up: {run_up}): {a} vs {b}"
        );
    }
}

/// The implicit path with a non-ideal drive (spin a Newton unknown, the
/// pencil refactorised per iteration) allocates nothing per step either:
/// examples/backup_bearing/greased.toml (drive, contact with stick–slip
/// friction on the spin) over 1000 and 3000 steps of Newmark.
#[test]
fn newmark_steps_with_a_drive_do_not_allocate() {
    let mut m = Model::from_file(&example("backup_bearing/greased.toml")).unwrap();
    let sys = whirl::build_system(&m).unwrap();
    let mut counts = [0usize; 2];
    for (c, steps) in counts.iter_mut().zip([1000.0, 3000.0]) {
        let s = m.solver.as_mut().unwrap();
        s.method = whirl::model::Method::Newmark;
        (s.rtol, s.atol, s.output_dt) = (None, None, None);
        s.dt = Some(1e-5);
        s.t_end = steps * 1e-5;
        let mut run = whirl::solve::problem::TransientProblem::from_model(&m, &sys).unwrap();
        *c = count(|| {
            let r = run.run(&sys).unwrap();
            assert_eq!(r.status, whirl::solve::transient::RunStatus::Completed);
        });
    }
    assert_eq!(counts[0], counts[1], "{counts:?}");
}

/// The harmonic balance's Newton loop does not allocate: a full solve of
/// the Jeffcott rotor's full annular rub at one speed (condensation, AFT,
/// Jacobians, bordered solves) from the linear response, after one warm-up
/// solve, counts zero allocations.
#[test]
fn harmonic_balance_newton_does_not_allocate() {
    use whirl::forces::contact::{DampingMode, Friction, Geometry, NormalLaw};
    use whirl::solve::hb::{HbProblem, HbSettings, Parameter};
    let src = "[meta]\nname = \"ring\"\n[[body]]\nname = \"disc\"\nmass = 2.0\nky = 8e4\nkz = 8e4\ncy = 80.0\ncz = 80.0\n[[unbalance]]\nbody = \"disc\"\nmagnitude = 1e-4\n";
    let sys = crate::common::system_from_str(src);
    let (y, z) = (
        sys.dofs.find("disc.y").unwrap(),
        sys.dofs.find("disc.z").unwrap(),
    );
    let ring: Box<dyn ForceElement> = Box::new(Contact::new(
        "ring",
        [y, z],
        None,
        Geometry::Annular { clearance: 1e-4 },
        NormalLaw::Penalty {
            k: 4e5,
            c: 0.0,
            mode: DampingMode::Floor,
        },
        Friction::Tanh {
            mu: 0.1,
            velocity: 1e-3,
        },
        0.05,
    ));
    let p = HbProblem::new(
        &sys,
        vec![ring],
        Loads::from_system(&sys),
        HbSettings::default(),
        Parameter::Speed,
    )
    .unwrap();
    // η = 0.85: the linear orbit (R = 1.11) penetrates the ring; the full
    // rub is reached from it in several iterations
    newton_does_not_allocate(&p, (100.0, 400.0), 170.0, 3);
}

/// A solve at `w` from the linear response after a warm-up one counts no
/// allocation, in at least `min_iterations` Newton iterations.
fn newton_does_not_allocate(
    p: &whirl::solve::hb::HbProblem<'_>,
    range: (f64, f64),
    w: f64,
    min_iterations: usize,
) {
    use whirl::solve::hb::continuation::{ContinuationSettings, Continuer};
    let mut c = Continuer::new(p, ContinuationSettings::new(range)).unwrap();
    assert!(c.solve_at(w).unwrap().is_some());
    let mut iterations = None;
    let n = count(|| iterations = c.solve_at(w).unwrap());
    let it = iterations.expect("converged");
    assert!(
        it >= min_iterations,
        "{it} iterations: the test must exercise the loop"
    );
    assert_eq!(n, 0, "{n} allocations in {it} Newton iterations");
}

/// The same with switching instants corrected in the AFT
/// (`hb::crossing`): paper 002's loose pedestal at 100 rad/s, whose
/// pedestal crosses its stop several times a revolution — the crossings
/// located, their corrections, impulses and ∂R/∂λ share — counts zero
/// allocations after a warm-up solve.
#[test]
fn harmonic_balance_newton_across_switching_instants_does_not_allocate() {
    let model = Model::from_file(&example("rotor_casing_nes/looseness.toml")).unwrap();
    let sys = whirl::build_system(&model).unwrap();
    let p = crate::common::speed_problem(&model, &sys);
    newton_does_not_allocate(&p, (100.0, 120.0), 100.0, 2);
}
