//! Criterion benchmarks of the linear analyses on paper 001's two-disk rotor
//! (100 DOFs). Issue 2 bars: Campbell over 50 speeds ≤ 15 ms, unbalance
//! response over 1000 speeds ≤ 20 ms. Baselines measured in the same run:
//! the dense reference eigen-solve at one speed (×50 is what a naive
//! Campbell would cost) and one dense complex LU solve per speed.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use whirl::model::Model;
use whirl::solve::campbell::{campbell, linspace};
use whirl::solve::modal::modes_dense;
use whirl::solve::unbalance::unbalance_response;

fn system() -> whirl::system::System {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/two_disk_rotor.toml");
    let m = Model::from_file(&path).expect("example parses");
    whirl::build_system(&m).expect("example builds")
}

fn benches(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let sys = system();
    let grid50 = linspace(0.0, 8000.0, 50);
    let grid1000 = linspace(100.0, 10000.0, 1000);
    let mut g = c.benchmark_group("two_disk_rotor");
    g.sample_size(20);
    // 6 modes is the peer's default (ROSS `run_campbell(frequencies=6)`); 8 for headroom
    g.bench_function("campbell_50_speeds_6_modes", |b| {
        b.iter(|| campbell(black_box(&sys), &grid50, 6, 1.0).unwrap())
    });
    g.bench_function("campbell_50_speeds_8_modes", |b| {
        b.iter(|| campbell(black_box(&sys), &grid50, 8, 1.0).unwrap())
    });
    g.bench_function("dense_modes_1_speed_baseline", |b| {
        b.iter(|| modes_dense(black_box(&sys), 500.0, 8).unwrap())
    });
    g.bench_function("unbalance_1000_speeds", |b| {
        b.iter(|| unbalance_response(black_box(&sys), &grid1000, &[(0, 10), (0, 16)]).unwrap())
    });
    g.bench_function("dense_lu_1_speed_baseline", |b| {
        use faer::linalg::solvers::Solve;
        let n = sys.n();
        let (m, cm, gm, k) = (
            sys.m.to_dense(),
            sys.c.to_dense(),
            sys.g.to_dense(),
            sys.k.to_dense(),
        );
        let w = 700.0;
        b.iter(|| {
            let a = faer::Mat::<faer::c64>::from_fn(n, n, |i, j| {
                faer::c64::new(
                    k[(i, j)] - w * w * m[(i, j)],
                    w * cm[(i, j)] + w * w * gm[(i, j)],
                )
            });
            let rhs = faer::Mat::<faer::c64>::from_fn(n, 1, |i, _| {
                faer::c64::new(if i == 36 { 1.0 } else { 0.0 }, 0.0)
            });
            black_box(a.partial_piv_lu().solve(&rhs))
        })
    });
    // issue 3 bar: linear Newmark, 1 s at dt = 1e-4, ≤ 20 ms
    g.bench_function("newmark_linear_1s_dt_1e-4", |b| {
        use whirl::solve::transient::{newmark, NewmarkOptions};
        use whirl::solve::transient::{Loads, Probe};
        let loads = Loads::from_system(&sys);
        let probes = [Probe::displacement(&sys, sys.dofs.rotor_dof(0, 10, 0))];
        let opts = NewmarkOptions::new(1e-4, 1.0, 314.0);
        b.iter(|| newmark(black_box(&sys), &opts, &loads, &mut [], &probes, None).unwrap())
    });
    // issue 3 bar: the same with one nonlinear element (penalty ring at node 10,
    // 80 MN/m, clearance 0.2 mm, in contact at 1680 rpm), Newton converged to 1e-10
    g.bench_function("newmark_ring_1s_dt_1e-4", |b| {
        use whirl::forces::contact::Contact;
        use whirl::forces::ForceElement;
        use whirl::solve::transient::{newmark, NewmarkOptions};
        use whirl::solve::transient::{Loads, Probe};
        let loads = Loads::from_system(&sys);
        let (dy, dz) = (sys.dofs.rotor_dof(0, 10, 0), sys.dofs.rotor_dof(0, 10, 1));
        let probes = [Probe::displacement(&sys, dy)];
        let opts = NewmarkOptions::new(1e-4, 1.0, whirl::rpm_to_rad_s(1680.0));
        b.iter(|| {
            let mut el: Vec<Box<dyn ForceElement>> =
                vec![Box::new(Contact::ring("ring", [dy, dz], 2e-4, 8e7))];
            newmark(black_box(&sys), &opts, &loads, &mut el, &probes, None).unwrap()
        })
    });
    g.finish();
}

criterion_group!(linear, benches);
criterion_main!(linear);
