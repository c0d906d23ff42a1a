//! Element-matrix properties (issue 2 acceptance): M and K symmetric positive
//! (semi)definite, G skew-symmetric, rigid-body motions produce no elastic
//! force, exact total mass, and monotone convergence under mesh refinement.

use crate::common::{rel, system_from_str};
use faer::Mat;
use std::f64::consts::PI;
use whirl::elements::disk::DiskInertia;
use whirl::elements::shaft::ShaftElement;

fn elements() -> Vec<ShaftElement> {
    let mut v = Vec::new();
    for (od, id) in [(0.05, 0.0), (0.08, 0.05), (0.01, 0.0)] {
        for shear in [true, false] {
            for l in [0.01, 0.1, 0.5] {
                v.push(ShaftElement {
                    length: l,
                    outer_diameter: od,
                    inner_diameter: id,
                    youngs_modulus: 2.1e11,
                    shear_modulus: 8.1e10,
                    density: 7800.0,
                    shear,
                });
            }
        }
    }
    v
}

fn eigvals_sym(a: &[[f64; 8]; 8]) -> Vec<f64> {
    let m = Mat::<f64>::from_fn(8, 8, |i, j| a[i][j]);
    m.self_adjoint_eigenvalues(faer::Side::Lower).unwrap()
}

fn matvec(a: &[[f64; 8]; 8], x: &[f64; 8]) -> [f64; 8] {
    let mut y = [0.0; 8];
    for i in 0..8 {
        for j in 0..8 {
            y[i] += a[i][j] * x[j];
        }
    }
    y
}

#[test]
fn symmetry_definiteness_skewness() {
    for e in elements() {
        let m = e.matrices();
        let scale_m = m.mass.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
        let scale_k = m
            .stiffness
            .iter()
            .flatten()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        let scale_g = m
            .gyroscopic
            .iter()
            .flatten()
            .fold(0.0f64, |a, v| a.max(v.abs()));
        for i in 0..8 {
            for j in 0..8 {
                assert!((m.mass[i][j] - m.mass[j][i]).abs() <= 1e-14 * scale_m);
                assert!((m.stiffness[i][j] - m.stiffness[j][i]).abs() <= 1e-14 * scale_k);
                assert!((m.gyroscopic[i][j] + m.gyroscopic[j][i]).abs() <= 1e-14 * scale_g);
            }
        }
        // M positive definite, K positive semi-definite with exactly 4 rigid-body modes
        let em = eigvals_sym(&m.mass);
        assert!(em.iter().all(|&v| v > 0.0), "{em:?}");
        let ek = eigvals_sym(&m.stiffness);
        let zero = ek.iter().filter(|&&v| v.abs() <= 1e-9 * scale_k).count();
        assert_eq!(zero, 4, "{ek:?}");
        assert!(ek.iter().all(|&v| v >= -1e-9 * scale_k));
    }
}

#[test]
fn rigid_body_motions_give_no_elastic_force() {
    for e in elements() {
        let k = e.matrices().stiffness;
        let l = e.length;
        // DOFs (y1, z1, θy1, θz1, y2, z2, θy2, θz2); dy/dx = θz, dz/dx = −θy
        let cases: [[f64; 8]; 4] = [
            [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0, l, 0.0, 0.0, 1.0],
            [0.0, 0.0, 1.0, 0.0, 0.0, -l, 1.0, 0.0],
        ];
        let scale = k.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
        for q in cases {
            let f = matvec(&k, &q);
            assert!(
                f.iter().all(|v| v.abs() <= 1e-12 * scale * l.max(1.0)),
                "{f:?}"
            );
        }
        // a rotation with the wrong sign convention must strain the element
        let wrong = [0.0, 0.0, 1.0, 0.0, 0.0, l, 1.0, 0.0];
        assert!(matvec(&k, &wrong).iter().any(|v| v.abs() > 1e-3 * scale));
    }
}

#[test]
fn consistent_mass_carries_the_exact_translational_mass() {
    for e in elements() {
        let m = e.matrices().mass;
        let u = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        let mu = matvec(&m, &u);
        let total: f64 = (0..8).map(|i| u[i] * mu[i]).sum();
        assert!(rel(total, e.mass()) < 1e-12, "{total} vs {}", e.mass());
    }
    let d = DiskInertia::from_geometry(0.02, 0.2, 0.04, 7800.0);
    let m = 7800.0 * PI * (0.2f64.powi(2) - 0.04f64.powi(2)) * 0.02 / 4.0;
    assert!(rel(d.mass, m) < 1e-14);
    assert!(rel(d.polar, m * (0.04 + 0.0016) / 8.0) < 1e-14);
    let g = d.gyroscopic_matrix();
    assert_eq!(g[2][3], d.polar);
    assert_eq!(g[3][2], -d.polar);
}

#[test]
fn mesh_refinement_converges_monotonically_from_above() {
    // consistent-mass Ritz discretisation: each refinement lowers the first
    // pinned–pinned frequency towards the closed form (101.75 Hz, issue 2)
    let mut last = f64::INFINITY;
    let mut errs = Vec::new();
    for n in [2, 4, 8, 16, 32] {
        let src = format!(
            "[[material]]\nname='s'\ndensity=7810.0\nyoungs_modulus=211e9\nshear_modulus=81.2e9\n[[rotor]]\nmaterial='s'\n[[rotor.section]]\nlength=1.0\nouter_diameter=0.05\nn_elements={n}\n[[bearing]]\nnode=1\nkyy=1e13\nkzz=1e13\n[[bearing]]\nnode={}\nkyy=1e13\nkzz=1e13\n",
            n + 1
        );
        let sys = system_from_str(&src);
        let f = whirl::solve::modal::modes(&sys, 0.0, 2).unwrap().modes[0].natural_frequency_hz;
        assert!(f < last, "n={n}: {f} not below {last}");
        errs.push(f - 101.75);
        last = f;
    }
    assert!(errs.iter().all(|&e| e > -0.01), "{errs:?}");
    assert!(errs[4] < 2e-3 * 101.75);
}

#[test]
fn pin_stator_modes_are_the_two_node_bar_on_its_support() {
    // paper 001 appendix A.2: a pin is an axial bar (consistent mass
    // ρAl[1/3 1/6; 1/6 1/3], stiffness EA/l[1 −1; −1 1]) with its root on a
    // support spring k_s; with u = (tip, root) det(K − λM) = 0 reads
    // (m²/12)λ² − m(EA/l + k_s/3)λ + (EA/l)k_s = 0. The pin is not
    // connected to the rotor, so its two modes are the system's.
    let (rho, e, a, l, ks): (f64, f64, f64, f64, f64) = (8800.0, 90e9, 7.854e-5, 0.03, 6e6);
    let src = format!(
        "[[material]]\nname='s'\ndensity=7800.0\nyoungs_modulus=2e11\npoisson_ratio=0.3\n[[material]]\nname='bronze'\ndensity={rho}\nyoungs_modulus={e}\npoisson_ratio=0.3\n[[rotor]]\nmaterial='s'\n[[rotor.section]]\nlength=0.2\nouter_diameter=0.02\n[[bearing]]\nnode=1\nkyy=1e7\nkzz=1e7\n[[bearing]]\nnode=2\nkyy=1e7\nkzz=1e7\n[[pin]]\nname='pin'\nangle_deg=270.0\nmaterial='bronze'\nlength={l}\narea={a}\nsupport_stiffness={ks}\n"
    );
    let sys = system_from_str(&src);
    let m = rho * a * l;
    let ka = e * a / l;
    let (qa, qb, qc) = (m * m / 12.0, -m * (ka + ks / 3.0), ka * ks);
    let disc = (qb * qb - 4.0 * qa * qc).sqrt();
    let closed: Vec<f64> = [(-qb - disc) / (2.0 * qa), (-qb + disc) / (2.0 * qa)]
        .iter()
        .map(|l: &f64| l.sqrt() / std::f64::consts::TAU)
        .collect();
    let modes = whirl::solve::modal::modes_dense(&sys, 0.0, sys.n()).unwrap();
    for f in closed {
        // the dense eigensolver is backward stable: ~1e-12 relative here
        let best = modes
            .modes
            .iter()
            .map(|md| (md.natural_frequency_hz - f).abs() / f)
            .fold(f64::INFINITY, f64::min);
        assert!(best < 1e-9, "pin mode {f} Hz: nearest at relative {best}");
    }
    assert!((sys.total_mass - (7800.0 * 0.2 * std::f64::consts::PI * 1e-4 + m)).abs() < 1e-12);
    assert_eq!(sys.dofs.label(sys.n() - 2), "pin.tip");
}
