//! The fast modal path (modal basis + banded Newton refinement) against the
//! dense reference eigen-solution: reported modes agree to 1e-6 relative
//! (issue 2 performance requirement), including a model whose bodies and
//! links need the bandwidth-reducing reordering and a speed-tabulated bearing.

use crate::common::{example, system_from_str};
use whirl::model::Model;
use whirl::solve::modal::{modes_dense, ModalSolver};

fn compare(sys: &whirl::system::System, speeds_rpm: &[f64], n: usize) {
    let mut fast = ModalSolver::new(sys, n).unwrap();
    let mut worst: f64 = 0.0;
    for &s in speeds_rpm {
        let w = whirl::rpm_to_rad_s(s);
        let a = fast.solve(w).unwrap();
        assert!(!a.used_dense_fallback, "fast path fell back at {s} rpm");
        let b = modes_dense(sys, w, n).unwrap();
        assert_eq!(a.modes.len(), b.modes.len());
        for (ma, mb) in a.modes.iter().zip(&b.modes) {
            let d = (ma.eigenvalue - mb.eigenvalue).norm() / mb.eigenvalue.norm();
            assert!(
                d < 1e-6,
                "{s} rpm: {} vs {} ({d:e})",
                ma.eigenvalue,
                mb.eigenvalue
            );
            worst = worst.max(d);
            let df =
                (ma.damped_frequency_hz - mb.damped_frequency_hz).abs() / mb.damped_frequency_hz;
            assert!(df < 1e-6);
            assert_eq!(ma.whirl, mb.whirl, "{s} rpm");
        }
    }
    eprintln!("largest relative eigenvalue difference fast vs dense: {worst:.2e}");
}

#[test]
fn two_disk_rotor_fast_equals_dense() {
    let m = Model::from_file(&example("two_disk_rotor.toml")).unwrap();
    let sys = whirl::build_system(&m).unwrap();
    compare(&sys, &[0.0, 1680.0, 5000.0, 12000.0, 30000.0], 8);
}

#[test]
fn bodies_links_and_speed_tables_fast_equals_dense() {
    let src = r#"
[[material]]
name = "steel"
density = 7850.0
youngs_modulus = 2.1e11
poisson_ratio = 0.3
[[rotor]]
material = "steel"
[[rotor.section]]
length = 0.6
outer_diameter = 0.03
n_elements = 12
[[disk]]
node = 7
width = 0.03
outer_diameter = 0.25
bore_diameter = 0.03
material = "steel"
[[body]]
name = "housing"
mass = 3.0
ky = 5e6
kz = 4e6
cy = 200.0
cz = 200.0
[[bearing]]
node = 1
b = { body = "housing" }
kyy = 2e7
kzz = 2e7
kyz = 1e6
kzy = -1e6
cyy = 500.0
czz = 500.0
[[bearing]]
node = 13
[bearing.table]
speed_rpm = [0.0, 5000.0, 10000.0]
kyy = [1e7, 1.5e7, 2e7]
kzz = [1e7, 1.2e7, 1.4e7]
kyz = [0.0, 2e5, 5e5]
cyy = [300.0, 400.0, 500.0]
czz = [300.0, 400.0, 500.0]
[[link]]
a = { node = 7 }
b = { body = "housing" }
kyy = 1e5
kzz = 1e5
"#;
    let sys = system_from_str(src);
    compare(&sys, &[0.0, 2500.0, 7000.0, 15000.0], 8);
}
