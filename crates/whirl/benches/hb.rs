//! Criterion benchmarks of the harmonic balance (issue 24):
//!
//! - `jeffcott_ring_branch`: the Jeffcott rotor (2 DOFs) in a friction ring
//!   (κ = 5, μ = 0.1, ζ = 0.1, ε = 0.5) from η = 0.3 to 3 through both
//!   turning points, H = 7, Floquet multipliers of every point and the
//!   bifurcations located (the branch of `tests/hb.rs`, ~110 points);
//!   divide by the point count printed once for the cost per point;
//! - `fe_ring_branch`: the same physics on the FE model
//!   `examples/sweeps/jeffcott_ring.toml` (12 DOFs condensed onto 2),
//!   465–2800 rpm;
//! - `two_disk_newton_h10`: one fixed-speed solve of paper 001's two-disk
//!   rotor with its stator ring (`examples/rub_forms/annular_c1.toml`, 102
//!   DOFs, 4 nonlinear DOFs, 84 unknowns) at H = 10 from the linear response
//!   at 1682.3 rpm: the condensation, the AFT and the Newton iterations.
//!
//! Compare with the same-run `whirl sweep` of the models
//! (`bench/hb_vs_sweep.py`) rather than with absolute times.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;
use whirl::forces::contact::{Contact, DampingMode, Friction, Geometry, NormalLaw};
use whirl::forces::ForceElement;
use whirl::model::Model;
use whirl::solve::hb::continuation::{ContinuationSettings, Continuer};
use whirl::solve::hb::{HbProblem, HbSettings, Parameter};
use whirl::solve::problem::{Loads, SteadyParts};

fn example(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("hb");
    g.sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));

    // the lumped Jeffcott rotor in the ring
    let (m, k, zeta, kappa, eps, mu, clr) = (2.0f64, 8e4f64, 0.1, 5.0, 0.5, 0.1, 1e-4);
    let wn = (k / m).sqrt();
    let src = format!(
        "[meta]\nname = \"ring\"\n[[body]]\nname = \"disc\"\nmass = {m}\nky = {k}\nkz = {k}\ncy = {c}\ncz = {c}\n[[unbalance]]\nbody = \"disc\"\nmagnitude = {me}\n",
        c = 2.0 * zeta * (k * m).sqrt(),
        me = eps * clr * m
    );
    let model = Model::from_toml_str(&src, "ring.toml").unwrap();
    let sys = whirl::build_system(&model).unwrap();
    let (y, z) = (
        sys.dofs.find("disc.y").unwrap(),
        sys.dofs.find("disc.z").unwrap(),
    );
    let ring = || -> Vec<Box<dyn ForceElement>> {
        vec![Box::new(Contact::new(
            "ring",
            [y, z],
            None,
            Geometry::Annular { clearance: clr },
            NormalLaw::Penalty {
                k: kappa * k,
                c: 0.0,
                mode: DampingMode::Floor,
            },
            Friction::Tanh { mu, velocity: 1e-3 },
            0.05,
        ))]
    };
    let p = HbProblem::new(
        &sys,
        ring(),
        Loads::from_system(&sys),
        HbSettings::default(),
        Parameter::Speed,
    )
    .unwrap();
    let set = ContinuationSettings::new((0.3 * wn, 3.0 * wn));
    let b = Continuer::new(&p, set.clone()).unwrap().run().unwrap();
    eprintln!(
        "jeffcott_ring_branch: {} points, {} bifurcations, {} Newton iterations",
        b.points.len(),
        b.bifurcations.len(),
        b.newton_iterations
    );
    g.bench_function("jeffcott_ring_branch", |bch| {
        bch.iter(|| {
            Continuer::new(black_box(&p), set.clone())
                .unwrap()
                .run()
                .unwrap()
        })
    });

    // the same branch without the multipliers (the split of the cost)
    let mut bare = set.clone();
    bare.stability = false;
    g.bench_function("jeffcott_ring_branch_no_stability", |bch| {
        bch.iter(|| {
            Continuer::new(black_box(&p), bare.clone())
                .unwrap()
                .run()
                .unwrap()
        })
    });

    // the FE model of the same rotor
    let fe = Model::from_file(&example("sweeps/jeffcott_ring.toml")).unwrap();
    let fsys = whirl::build_system(&fe).unwrap();
    let parts = SteadyParts::from_model(&fe, &fsys).unwrap();
    let fp = HbProblem::new(
        &fsys,
        parts.elements,
        parts.loads,
        HbSettings::default(),
        Parameter::Speed,
    )
    .unwrap();
    let rpm = whirl::rpm_to_rad_s;
    let fset = ContinuationSettings::new((rpm(465.0), rpm(2800.0)));
    let fb = Continuer::new(&fp, fset.clone()).unwrap().run().unwrap();
    eprintln!("fe_ring_branch: {} points", fb.points.len());
    g.bench_function("fe_ring_branch", |bch| {
        bch.iter(|| {
            Continuer::new(black_box(&fp), fset.clone())
                .unwrap()
                .run()
                .unwrap()
        })
    });

    // one solve of the two-disk rotor with its stator at H = 10
    let td = Model::from_file(&example("rub_forms/annular_c1.toml")).unwrap();
    let tsys = whirl::build_system(&td).unwrap();
    let tparts = SteadyParts::from_model(&td, &tsys).unwrap();
    let settings = HbSettings {
        harmonics: 10,
        ..HbSettings::default()
    };
    let tp = HbProblem::new(
        &tsys,
        tparts.elements,
        tparts.loads,
        settings,
        Parameter::Speed,
    )
    .unwrap();
    let mut tset = ContinuationSettings::new((rpm(1000.0), rpm(2000.0)));
    tset.stability = false;
    let mut tc = Continuer::new(&tp, tset).unwrap();
    let it = tc.solve_at(rpm(1682.3)).unwrap();
    eprintln!(
        "two_disk_newton_h10: {} DOFs, {} unknowns, {:?} Newton iterations",
        tsys.n(),
        tp.unknowns(),
        it
    );
    g.bench_function("two_disk_solve_h10", |bch| {
        bch.iter(|| tc.solve_at(black_box(rpm(1682.3))).unwrap())
    });
    g.finish();
}

criterion_group!(hb, benches);
criterion_main!(hb);
