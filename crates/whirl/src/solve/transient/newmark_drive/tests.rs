//! The Newton matrix of the drive path against finite differences of its
//! residual.

use super::*;
use crate::solve::problem::{Integrator, TransientProblem};
use crate::solve::transient::RunStatus;

/// paper 004's rig (disc with gyroscopics), a large unbalance on the
/// drive (polynomial motor) and a penalty contact with stick–slip
/// friction on the spin; `KT` is the stick stiffness.
const MODEL: &str = r#"
[[body]]
name = "disc"
mass = 2.46
cy = 3.9
cz = 3.9

[[dof]]
name = "disc_ty"
mass = 1.87e-3

[[dof]]
name = "disc_tz"
mass = 1.87e-3

[[matrix]]
name = "shaft"
dofs = ["disc.y", "disc.z", "disc_ty", "disc_tz"]
stiffness = [
  [2125.96, 0.0, 0.0, -659.05],
  [0.0, 2125.96, 659.05, 0.0],
  [0.0, 659.05, 272.41, 0.0],
  [-659.05, 0.0, 0.0, 272.41],
]
gyroscopic = [
  [0.0, 0.0, 0.0, 0.0],
  [0.0, 0.0, 0.0, 0.0],
  [0.0, 0.0, 0.0, 3.08e-3],
  [0.0, 0.0, -3.08e-3, 0.0],
]

[[unbalance]]
body = "disc"
magnitude = 1e-2
phase_deg = 30.0

[drive]
inertia = 3.08e-3
viscous_torque = 1e-4
motor = { type = "polynomial", coefficients = [290.65, -5.608, 0.177, -0.002441], torque_unit = "N·mm", scale = 0.952 }

[[contact]]
name = "guide"
body = "disc"
geometry = "annular"
clearance = 0.5e-3
radius = 0.05
law = "penalty"
stiffness = 1e7
damping = 50.0
friction = 0.3
friction_model = "stick_slip"
stick_stiffness = KT

[solver]
method = "METHOD"
t_end = 1e-3
dt = 1e-4
"#;

/// The Newton matrix A(φ̇) + W E_Nᵀ of a step against central
/// differences of the residual R(u1), entry by entry: the pencil at the
/// iterate's φ̇, the gyroscopic spin column G v, the mass coupling
/// M_e/(βh²) and ∂(M_e a)/∂φ, the motor's and the unbalances'
/// derivatives and the contact's spin row and column, with the contact
/// sticking (k_t = 1e5: k_t z ≈ 30 N < μN ≈ 90 N) and slipping
/// (k_t = 1e7), on Newmark and HHT (α = −0.1). The iterate is the
/// predictor plus 1e-6 m / 1e-4 rad, so the accelerations are ~400 m/s²
/// and ~4e4 rad/s² and every term is ≥ 0.1 in its entry. Tolerance
/// 1e-6·|J_ij| + 1e-2: the residual is ~1e3, its round-off over the
/// difference step (1e-9) is ~1e-4, and the truncation of these smooth
/// terms is far smaller.
#[test]
fn newton_matrix_is_the_residuals_jacobian() {
    for (kt, method) in [
        ("1e5", "newmark"),
        ("1e7", "newmark"),
        ("1e5", "hht\nalpha = -0.1"),
    ] {
        let src = MODEL
            .replace("KT", kt)
            .replace("\"METHOD\"", &format!("\"{method}"));
        let src = src.replace("\"hht\nalpha = -0.1", "\"hht\"\nalpha = -0.1");
        let src = src.replace("\"newmark\n", "\"newmark\"\n");
        let m =
            crate::model::Model::from_toml_str(&src, "t.toml").unwrap_or_else(|e| panic!("{e}"));
        let sys = crate::build_system(&m).unwrap();
        let mut run = TransientProblem::from_model(&m, &sys).unwrap();
        let Integrator::Implicit(opts) = &run.integrator else {
            panic!("implicit")
        };
        let (am, af, beta, gamma) = opts.scheme.parameters().unwrap();
        let h = opts.dt;
        let spin = opts.run.spin_dof.unwrap();
        let sc = Scheme {
            am,
            af,
            a: crate::solve::problem::coefficients(beta, gamma, h),
        };
        let n = sys.n();
        let elements = &mut run.elements;
        let (dy, dz) = (elements[0].dofs()[0], elements[0].dofs()[1]);
        // previous state: disc 3e-5 m into the guide along y, spinning
        let mut u = vec![0.0; n];
        let mut v = vec![0.0; n];
        let mut acc = vec![0.0; n];
        (u[dy], u[dz], u[spin]) = (0.5e-3 + 3e-5, 2e-6, 0.7);
        (v[dy], v[dz], v[spin]) = (0.01, -0.02, 60.0);
        for (i, x) in acc.iter_mut().enumerate() {
            *x = 3.0 * (i as f64 + 1.0);
        }
        for e in elements.iter_mut() {
            let q: Vec<f64> = e.dofs().iter().map(|&d| u[d]).collect();
            let qv: Vec<f64> = e.dofs().iter().map(|&d| v[d]).collect();
            e.commit(&crate::forces::ElementState {
                t: 0.0,
                phi: u[spin],
                omega: v[spin],
                q: &q,
                v: &qv,
            });
        }
        let mut u1: Vec<f64> = (0..n)
            .map(|i| u[i] + h * v[i] + 0.5 * h * h * acc[i] + 1e-6 * (1.0 + 0.3 * i as f64))
            .collect();
        u1[spin] += 1e-4;
        let f1 = vec![0.0; n];
        let hist: Vec<f64> = (0..n).map(|i| 0.1 * i as f64).collect();
        let mut dr = Drive::new(elements, n, spin);
        let (mut v1, mut a1, mut hv, mut r) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut res = |dr: &mut Drive, x: &[f64], jac: bool, out: &mut [f64]| {
            residual(
                &sys,
                &sc,
                dr,
                elements,
                (h, spin),
                x,
                (&u, &v, &acc),
                (&f1, &hist),
                jac,
                (&mut v1, &mut a1, &mut hv, out),
            );
            v1[spin]
        };
        let w1 = res(&mut dr, &u1, true, &mut r);
        let wcols = dr.w.clone();
        let c = sc.pencil(w1);
        for j in 0..n {
            // analytic column j: A e_j + W E_Nᵀ e_j
            let mut col = vec![0.0; n];
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            for (mat, k) in [&sys.m, &sys.c, &sys.g, &sys.k, &sys.k2].iter().zip(c) {
                mat.matvec_add(k, &e, &mut col);
            }
            if let Ok(p) = dr.set.binary_search(&j) {
                for (x, w) in col.iter_mut().zip(&wcols[p * n..(p + 1) * n]) {
                    *x += w;
                }
            }
            let step = 1e-9;
            let (mut up, mut um) = (u1.clone(), u1.clone());
            up[j] += step;
            um[j] -= step;
            let (mut rp, mut rm) = (vec![0.0; n], vec![0.0; n]);
            res(&mut dr, &up, false, &mut rp);
            res(&mut dr, &um, false, &mut rm);
            for i in 0..n {
                let fd = (rp[i] - rm[i]) / (2.0 * step);
                assert!(
                    (fd - col[i]).abs() <= 1e-6 * col[i].abs() + 1e-2,
                    "k_t = {kt}, {method}: ∂R{i}/∂u{j} = {} vs {fd} ({})",
                    col[i],
                    sys.dofs.label(i)
                );
            }
        }
    }
}

/// The small-model path (dense Newton matrix, one elimination) against
/// the band + Woodbury path on the same model: 0.03 s of the rub (300
/// steps, the disc knocked into the guide at 0.2 m/s, spinning at 60 rad/s),
/// sticking and slipping, on Newmark and HHT. Both solve the same matrix,
/// so each Newton correction agrees to round-off and each step converges to
/// the same state within the Newton tolerance (1e-10 of the displacements):
/// the final states must agree to 1e-8 of their size, and the Newton
/// iteration counts exactly. The rub must be reached (time in contact > 0),
/// so that the contact's columns of the matrix are exercised.
#[test]
fn dense_newton_path_agrees_with_the_banded_one() {
    for (kt, method) in [
        ("1e5", "newmark\""),
        ("1e7", "newmark\""),
        ("1e5", "hht\"\nalpha = -0.1"),
    ] {
        let src = MODEL
            .replace("KT", kt)
            .replace("METHOD\"", method)
            .replace("t_end = 1e-3", "t_end = 0.03")
            .replace(
                "inertia = 3.08e-3",
                "inertia = 3.08e-3\ninitial_speed_rad_s = 60.0",
            )
            + "\n[[initial]]\nbody = \"disc\"\ndirection = \"y\"\nvelocity = 0.2\n";
        let m =
            crate::model::Model::from_toml_str(&src, "t.toml").unwrap_or_else(|e| panic!("{e}"));
        let sys = crate::build_system(&m).unwrap();
        let run = |dense_max: usize| {
            let mut run = TransientProblem::from_model(&m, &sys).unwrap();
            let Integrator::Implicit(opts) = &run.integrator else {
                panic!("implicit")
            };
            let spin = opts.run.spin_dof.unwrap();
            let initial = run.initial.as_ref().map(|(u, v)| (&u[..], &v[..]));
            newmark_drive(
                &sys,
                opts,
                &run.loads,
                &mut run.elements,
                &run.probes,
                initial,
                spin,
                dense_max,
            )
            .unwrap()
        };
        let (banded, dense) = (run(0), run(usize::MAX));
        assert_eq!(banded.status, RunStatus::Completed);
        assert_eq!(dense.status, RunStatus::Completed);
        let touched = banded.contact_stats.iter().any(|c| c.in_contact > 0.0);
        assert!(
            touched,
            "k_t = {kt}, {method}: the disc never reached the guide"
        );
        assert_eq!(banded.newton_iterations_max, dense.newton_iterations_max);
        assert_eq!(banded.newton_iterations_mean, dense.newton_iterations_mean);
        for (x, y) in [
            (&banded.final_state.0, &dense.final_state.0),
            (&banded.final_state.1, &dense.final_state.1),
        ] {
            let size = x.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            for (a, b) in x.iter().zip(y.iter()) {
                assert!(
                    (a - b).abs() <= 1e-8 * size,
                    "k_t = {kt}, {method}: {a} vs {b} (size {size})"
                );
            }
        }
    }
}
