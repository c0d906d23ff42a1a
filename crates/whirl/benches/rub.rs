//! Criterion benchmark of a rub transient, the hot loop of issue 4: paper
//! 001 case 3 (`examples/rub_forms/case3.toml`) — the two-disk FE rotor
//! (100 DOFs) with a 0.7 kg stator body, one annular penalty contact
//! (80 MN/m, μ = 0.3), average-acceleration Newmark at dt = 2e-5 s over
//! 3.567 s (178 350 steps, Newton on the 4 contact DOFs), every step
//! recorded with the default probes (including the contact's normal force
//! and penetration). Issue 4 bar: ≤ 0.1 s of wall time per simulated
//! second, i.e. ≤ 0.357 s per iteration. The machines are shared: compare
//! with `two_disk_rotor/newmark_linear_1s_dt_1e-4` (bench `linear`) run in
//! the same session rather than with absolute times.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;
use whirl::model::Model;
use whirl::solve::problem::TransientProblem;

fn benches(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/rub_forms/case3.toml");
    let model = Model::from_file(&path).expect("example parses");
    let sys = whirl::build_system(&model).expect("example builds");
    let mut g = c.benchmark_group("rub");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(8));
    g.bench_function("case3_3.567s_dt_2e-5", |b| {
        b.iter(|| {
            let mut run = TransientProblem::from_model(&model, black_box(&sys)).unwrap();
            run.run(&sys).unwrap()
        })
    });
    g.finish();
}

criterion_group!(rub, benches);
criterion_main!(rub);
