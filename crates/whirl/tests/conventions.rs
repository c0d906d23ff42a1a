//! Sign convention (docs/conventions.md): a mode classified `forward` whirls
//! in the sense of the spin — its orbit has positive angular momentum
//! m(y ż − z ẏ) about +x — and its frequency rises with speed on a rotor
//! with a disk (gyroscopic stiffening); `backward` is the opposite. The
//! angular momentum is computed here by sampling the orbit
//! y(t) = Re(Y e^{iωt}), z(t) = Re(Z e^{iωt}) over one period, independently
//! of the classifier's |Y ± iZ| formula.

use crate::common::system_from_str;
use std::f64::consts::PI;
use whirl::solve::modal::{modes, Whirl};

const OVERHUNG: &str = r#"
[[material]]
name = "steel"
density = 7850.0
youngs_modulus = 2.1e11
poisson_ratio = 0.3
[[rotor]]
material = "steel"
[[rotor.section]]
length = 0.4
outer_diameter = 0.02
n_elements = 8
[[disk]]
node = 9
mass = 3.0
diametral_inertia = 0.01
polar_inertia = 0.02
[[bearing]]
node = 1
kyy = 1e8
kzz = 1e8
[[bearing]]
node = 3
kyy = 1e8
kzz = 1e8
"#;

fn angular_momentum(y: whirl::linalg::C64, z: whirl::linalg::C64, w: f64) -> f64 {
    let n = 720;
    let mut h = 0.0;
    for k in 0..n {
        let t = 2.0 * PI * k as f64 / (n as f64 * w);
        let e = whirl::linalg::C64::from_polar(1.0, w * t);
        let de = whirl::linalg::C64::new(0.0, w) * e;
        let (yy, zz) = ((y * e).re, (z * e).re);
        let (yd, zd) = ((y * de).re, (z * de).re);
        h += yy * zd - zz * yd;
    }
    h / n as f64
}

#[test]
fn forward_whirl_has_positive_angular_momentum_and_stiffens() {
    let sys = system_from_str(OVERHUNG);
    let dy = sys.dofs.rotor_dof(0, 9, 0);
    let dz = sys.dofs.rotor_dof(0, 9, 1);
    let rest = modes(&sys, 0.0, 2).unwrap();
    let spin = modes(&sys, whirl::rpm_to_rad_s(6000.0), 2).unwrap();
    let f0 = rest.modes[0].natural_frequency_hz;
    let mut seen = (false, false);
    for m in &spin.modes {
        let w = m.eigenvalue.im;
        let h = angular_momentum(m.shape[dy], m.shape[dz], w);
        match m.whirl {
            Whirl::Forward => {
                assert!(h > 0.0, "forward mode with h = {h}");
                assert!(
                    m.natural_frequency_hz > f0,
                    "forward should stiffen: {} vs {f0}",
                    m.natural_frequency_hz
                );
                seen.0 = true;
            }
            Whirl::Backward => {
                assert!(h < 0.0, "backward mode with h = {h}");
                assert!(m.natural_frequency_hz < f0, "backward should soften");
                seen.1 = true;
            }
            other => panic!("unexpected whirl {other:?} for an isotropic spinning rotor"),
        }
    }
    assert_eq!(seen, (true, true));
}
