//! Criterion benchmarks of the sensitivities (issue 25's bar: the closed
//! form ≥ 5× faster than central differences of the same matrix, measured
//! in the same run) on paper 001's two-disk rotor (100 DOFs): 6 fields,
//! the lowest 6 modes at 3000 rpm, and its 4 critical speeds below 8000
//! rpm on an 81-speed Campbell grid. Twice: as shipped, its damping modal
//! (`[damping] modal`, α and β resolved from the first two forward
//! critical speeds in every assembly — a Campbell search, 25 ms of the 26
//! ms a build takes), and with those α, β written out
//! (`[damping] rayleigh`, the same matrices; a build is then ~0.1 ms).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use whirl::model::Model;
use whirl::solve::sensitivity::{
    critical_speed_sensitivities, critical_speed_sensitivities_fd, frequency_sensitivities,
    frequency_sensitivities_fd,
};

fn benches(c: &mut Criterion) {
    faer::set_global_parallelism(faer::Par::Seq);
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/two_disk_rotor.toml");
    let shipped = Model::from_file(&path).expect("example parses");
    let src = std::fs::read_to_string(&path)
        .expect("example reads")
        .replace(
            "modal = { zeta = [0.04, 0.04] }",
            "rayleigh = { alpha = 1.116621e1, beta = 9.396280e-5 }",
        );
    let explicit = Model::from_toml_str(&src, "two_disk_rayleigh.toml").expect("parses");
    let params: Vec<String> = [
        "bearing[0].kyy",
        "bearing[1].kzz",
        "bearing[0].cyy",
        "rotor[0].section[1].outer_diameter",
        "disk[0].mass",
        "disk[1].polar_inertia",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let w = whirl::rpm_to_rad_s(3000.0);
    let grid: Vec<f64> = (0..=80).map(|i| 100.0 * i as f64).collect();
    for (name, model) in [("modal_damping", &shipped), ("rayleigh_damping", &explicit)] {
        let mut g = c.benchmark_group(format!("sensitivity_two_disk_{name}"));
        g.sample_size(10);
        g.bench_function("frequencies_closed_form", |b| {
            b.iter(|| frequency_sensitivities(black_box(model), &params, w, 6).unwrap())
        });
        g.bench_function("frequencies_differences", |b| {
            b.iter(|| frequency_sensitivities_fd(black_box(model), &params, w, 6).unwrap())
        });
        g.bench_function("criticals_closed_form", |b| {
            b.iter(|| {
                critical_speed_sensitivities(black_box(model), &params, &grid, 6, 1.0).unwrap()
            })
        });
        g.bench_function("criticals_differences", |b| {
            b.iter(|| {
                critical_speed_sensitivities_fd(black_box(model), &params, &grid, 6, 1.0).unwrap()
            })
        });
        g.finish();
    }
}

criterion_group!(group, benches);
criterion_main!(group);
