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
//!   at 1682.3 rpm: the condensation, the AFT and the Newton iterations
//!   (no contact there: the linear response is the orbit);
//! - `two_disk_newton_iteration_h10` / `…_uncondensed`: one Newton
//!   iteration in paper 001's case 3 steady full rub at H = 10, condensed
//!   (84 unknowns) and on the full system (2142 unknowns, sparse LU): see
//!   [`newton_iteration`].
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

    // the 200-point branch through both folds (the largest step
    // limited to 0.085 of the range: 200 points with the default control)
    let mut s200 = set.clone();
    s200.step.2 = 0.085;
    let b200 = Continuer::new(&p, s200.clone()).unwrap().run().unwrap();
    eprintln!(
        "jeffcott_ring_branch_200: {} points, {} bifurcations ({:?}), {} Newton iterations",
        b200.points.len(),
        b200.bifurcations.len(),
        b200.bifurcations.iter().map(|b| b.kind).collect::<Vec<_>>(),
        b200.newton_iterations
    );
    g.bench_function("jeffcott_ring_branch_200", |bch| {
        bch.iter(|| {
            Continuer::new(black_box(&p), s200.clone())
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

    // the same branch with Hill's method for every point (the default
    // takes the monodromy matrix here: the same-run ratio of the two)
    let mut hill = set.clone();
    hill.stability_method = whirl::solve::hb::stability::Method::Hill;
    g.bench_function("jeffcott_ring_branch_hill", |bch| {
        bch.iter(|| {
            Continuer::new(black_box(&p), hill.clone())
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
    let mut fhill = fset.clone();
    fhill.stability_method = whirl::solve::hb::stability::Method::Hill;
    g.bench_function("fe_ring_branch_hill", |bch| {
        bch.iter(|| {
            Continuer::new(black_box(&fp), fhill.clone())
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

    // one Newton iteration in paper 001's case 3 steady full rub (1682.3
    // rpm, contact all period), condensed against uncondensed
    newton_iteration(&mut g);
    g.finish();
}

/// One Newton iteration at H = 10 on paper 001's two-disk rotor in its
/// steady full annular rub (`examples/hb/paper001_case3_steady.toml`, 102
/// DOFs, 4 nonlinear, 1682.3 rpm, reached by continuation from 1600 rpm):
///
/// - `two_disk_newton_iteration_h10`: what an iteration of the
///   continuation's corrector costs — the condensed residual with its
///   Jacobian at a λ condensed anew, the λ column in closed form, then the
///   bordered (84 + 1) solve;
/// - `two_disk_newton_iteration_h10_uncondensed`: the same Newton step on
///   the full system, n(2H + 1) = 2142 unknowns — the residual with the
///   AFT Jacobian at the nonlinear DOFs, the full harmonic-block Jacobian
///   assembled as a sparse matrix (each harmonic's K − (kω)²M, ±kω(C + ΩG)
///   blocks plus the elements' blocks) and solved by faer's sparse LU
///   (numeric factorisation on a symbolic one computed once, as a Newton
///   loop would): the cost condensation saves.
fn newton_iteration(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    use faer::linalg::solvers::SolveCore;
    use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
    use faer::sparse::{SparseColMat, Triplet};
    let model = Model::from_file(&example("hb/paper001_case3_steady.toml")).unwrap();
    let sys = whirl::build_system(&model).unwrap();
    let parts = SteadyParts::from_model(&model, &sys).unwrap();
    let settings = HbSettings {
        harmonics: 10,
        ..HbSettings::default()
    };
    let p = HbProblem::new(
        &sys,
        parts.elements,
        parts.loads,
        settings,
        Parameter::Speed,
    )
    .unwrap();
    let rpm = whirl::rpm_to_rad_s;
    let mut set = ContinuationSettings::new((rpm(1600.0), rpm(1682.3)));
    set.stability = false;
    let b = Continuer::new(&p, set).unwrap().run().unwrap();
    let last = b.points.last().unwrap();
    let (z, lambda) = (last.z.clone(), last.lambda);
    let nz = z.len();
    let mut ev = whirl::solve::hb::Evaluator::new(&p);
    let (mut r, mut rl) = (vec![0.0; nz], vec![0.0; nz]);
    let mut jac = vec![0.0; nz * nz];
    let (mut a, mut rhs) = (vec![0.0; (nz + 1) * (nz + 1)], vec![0.0; nz + 1]);
    let d = 1e-6 * lambda;
    // as the continuation's corrector: the residual with its Jacobian at
    // a λ the linear part is condensed at anew (two alternating values,
    // as each iterate has its own λ), ∂R/∂λ in closed form there, the
    // bordered solve
    let mut flip = false;
    g.bench_function("two_disk_newton_iteration_h10", |bch| {
        bch.iter(|| {
            flip = !flip;
            let l = if flip { lambda } else { lambda * (1.0 + 1e-12) };
            ev.residual(black_box(&z), l, &mut r, Some(&mut jac))
                .unwrap();
            ev.lambda_column(&z, l, d, &mut rl);
            let k = nz + 1;
            for i in 0..nz {
                a[i * k..i * k + nz].copy_from_slice(&jac[i * nz..(i + 1) * nz]);
                a[i * k + nz] = rl[i];
                rhs[i] = -r[i];
            }
            a[nz * k..].fill(0.0);
            a[nz * k + nz] = 1.0;
            rhs[nz] = 0.0;
            whirl::linalg::dense::dense_solve(&mut a, &mut rhs, k)
        })
    });
    // the uncondensed Jacobian's pattern and values
    let (n, h) = (sys.n(), 10usize);
    let nc = 2 * h + 1;
    let (spin, omega) = p.frequencies(lambda);
    let (mm, cc, gg, kk, k2) = (
        sys.m.to_dense(),
        sys.c.to_dense(),
        sys.g.to_dense(),
        sys.k.to_dense(),
        sys.k2.to_dense(),
    );
    let nl = p.nl.clone();
    let m = nl.len();
    let mut jt = vec![0.0; nz * nz];
    let mut assemble =
        |ev: &whirl::solve::hb::Evaluator<'_, '_>| -> Vec<Triplet<usize, usize, f64>> {
            whirl::solve::hb::aft::total_jacobian(&ev.jq, &ev.jv, (m, h), omega, &mut jt);
            let mut t = Vec::new();
            let cos = whirl::solve::hb::fourier::cos_index;
            for i in 0..n {
                for j in 0..n {
                    let (kij, dij) = (
                        kk[(i, j)] - spin * spin * k2[(i, j)],
                        cc[(i, j)] + spin * gg[(i, j)],
                    );
                    if kij != 0.0 {
                        t.push(Triplet::new(i, j, kij));
                    }
                    for k in 1..=h {
                        let kw = k as f64 * omega;
                        let (ca, cb) = (cos(k) * n, (cos(k) + 1) * n);
                        let stiff = kij - kw * kw * mm[(i, j)];
                        if stiff != 0.0 {
                            t.push(Triplet::new(ca + i, ca + j, stiff));
                            t.push(Triplet::new(cb + i, cb + j, stiff));
                        }
                        if dij != 0.0 {
                            t.push(Triplet::new(ca + i, cb + j, kw * dij));
                            t.push(Triplet::new(cb + i, ca + j, -kw * dij));
                        }
                    }
                }
            }
            for rc in 0..nc {
                for ri in 0..m {
                    for c2 in 0..nc {
                        for ci in 0..m {
                            let v = jt[(rc * m + ri) * nz + c2 * m + ci];
                            if v != 0.0 {
                                t.push(Triplet::new(rc * n + nl[ri], c2 * n + nl[ci], -v));
                            }
                        }
                    }
                }
            }
            t
        };
    ev.residual(&z, lambda, &mut r, Some(&mut jac)).unwrap();
    let dim = n * nc;
    let first =
        SparseColMat::<usize, f64>::try_new_from_triplets(dim, dim, &assemble(&ev)).unwrap();
    let symbolic: SymbolicLu<usize> = SymbolicLu::try_new(first.symbolic()).unwrap();
    let mut x = faer::Mat::<f64>::zeros(dim, 1);
    eprintln!(
        "two_disk_newton_iteration_h10: {nz} condensed unknowns; uncondensed {dim} unknowns, {} nonzeros",
        first.compute_nnz()
    );
    g.bench_function("two_disk_newton_iteration_h10_uncondensed", |bch| {
        bch.iter(|| {
            ev.residual(black_box(&z), lambda, &mut r, Some(&mut jac))
                .unwrap();
            let mat = SparseColMat::<usize, f64>::try_new_from_triplets(dim, dim, &assemble(&ev))
                .unwrap();
            let lu = Lu::try_new_with_symbolic(symbolic.clone(), mat.as_ref()).unwrap();
            x.fill(1.0);
            lu.solve_in_place_with_conj(faer::Conj::No, x.as_mut());
            black_box(x[(0, 0)])
        })
    });
}

criterion_group!(hb, benches);
criterion_main!(hb);
