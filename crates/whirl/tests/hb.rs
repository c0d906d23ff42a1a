//! Harmonic balance, continuation and Floquet stability against closed
//! forms and a second method (the unbalance response; the monodromy
//! matrix of the variational equations).

use super::common;
use whirl::forces::radial::RadialCubic;
use whirl::forces::{ElementScratch, ForceElement};
use whirl::linalg::C64;
use whirl::solve::hb::continuation::{BifurcationKind, ContinuationSettings, Continuer};
use whirl::solve::hb::fourier::cos_index;
use whirl::solve::hb::stability::Method;
use whirl::solve::hb::{HbProblem, HbSettings, Parameter};
use whirl::solve::problem::Loads;
use whirl::solve::unbalance::UnbalanceSolver;

/// A Jeffcott disc, m = 10 kg, k = 1e5 N/m, c = 100 N·s/m (ζ = 0.05),
/// unbalance m·e = 1e-3 kg·m.
const JEFFCOTT: &str = r#"
[meta]
name = "jeffcott"
[[body]]
name = "disc"
mass = 10.0
ky = 1e5
kz = 1e5
cy = 100.0
cz = 100.0
[[unbalance]]
body = "disc"
magnitude = 1e-3
"#;

const M: f64 = 10.0;
const K: f64 = 1e5;
const C: f64 = 100.0;
const ME: f64 = 1e-3;
/// The cubic radial stiffness, N/m³: k_α r² = 0.3 k at r = 1 mm, enough
/// hardening for two folds at ζ = 0.05.
const KA: f64 = 3e10;

/// The closed form of the circular synchronous orbit of radius r = √ρ of
/// the Jeffcott rotor with the radial cubic spring (exact: on a circle
/// the cubic force is a linear one of stiffness k_α r²):
/// ((k − mΩ² + k_α ρ)² + (cΩ)²) ρ − (m e Ω²)², divided by (m e Ω²)².
fn circle_residual(rho: f64, w: f64) -> f64 {
    let d = K - M * w * w + KA * rho;
    ((d * d + (C * w).powi(2)) * rho - (ME * w * w).powi(2)) / (ME * w * w).powi(2)
}

/// The number of positive roots ρ of the closed form at Ω (1 or 3).
fn circle_roots(w: f64) -> usize {
    // ρ ↦ residual is a cubic with a positive leading coefficient, negative
    // at 0: its sign changes over ρ ≤ (10 mm)²
    root_count(|rho| circle_residual(rho, w), 0.0, 1e-4, 40000)
}

fn jeffcott_cubic() -> (whirl::system::System, Vec<Box<dyn ForceElement>>) {
    let sys = common::system_from_str(JEFFCOTT);
    let (y, z) = (
        sys.dofs.find("disc.y").unwrap(),
        sys.dofs.find("disc.z").unwrap(),
    );
    let e: Box<dyn ForceElement> = Box::new(RadialCubic::new(
        "cubic",
        [Some(y), Some(z)],
        [None, None],
        K,
        KA,
    ));
    (sys, vec![e])
}

/// The orbit radius of the first harmonic of DOF i (of m) in coefficients z.
fn radius(z: &[f64], m: usize, i: usize) -> f64 {
    let a = cos_index(1) * m;
    (z[a + i].powi(2) + z[a + m + i].powi(2)).sqrt()
}

/// How many roots x ↦ f(x) has on x = x₀ + span·(i/n)², i = 0 … n (sign
/// changes on a grid fine near x₀): the branches a closed form has.
fn root_count(f: impl Fn(f64) -> f64, x0: f64, span: f64, n: usize) -> usize {
    let mut prev = f(x0);
    let mut count = 0;
    for i in 1..=n {
        let v = f(x0 + span * (i as f64 / n as f64).powi(2));
        if v * prev < 0.0 {
            count += 1;
        }
        prev = v;
    }
    count
}

/// Where `count` changes between `lo` and `hi` (which must differ in it),
/// bisected to `tol`: a closed form's turning point.
fn bisect_count(count: impl Fn(f64) -> usize, mut lo: f64, mut hi: f64, tol: f64) -> f64 {
    let n_lo = count(lo);
    assert_ne!(n_lo, count(hi), "no turning point between {lo} and {hi}");
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        if count(mid) == n_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The hardening Jeffcott's branch through both folds: every point on the
/// closed-form circle (1e-9: the residual of the closed form relative to
/// its forcing term, round-off of a converged Newton at 1e-10), both
/// folds where the closed form's root count changes (bisected to 1e-6
/// rad/s; the tolerance 1e-4 relative the issue sets), the middle branch
/// unstable and the outer ones stable.
#[test]
fn jeffcott_cubic_branch_matches_the_closed_form_circle() {
    let (sys, elements) = jeffcott_cubic();
    let p = HbProblem::new(
        &sys,
        elements,
        Loads::from_system(&sys),
        HbSettings::default(),
        Parameter::Speed,
    )
    .unwrap();
    let set = ContinuationSettings::new((60.0, 200.0));
    let b = Continuer::new(&p, set).unwrap().run().unwrap();
    assert_eq!(
        b.stop,
        whirl::solve::hb::continuation::Stop::RangeEnd,
        "{:?}",
        b.diagnosis
    );
    let m = p.nl.len();
    for pt in &b.points {
        let r = radius(&pt.z, m, 0);
        let rz = radius(&pt.z, m, 1);
        assert!(
            (r - rz).abs() <= 1e-9 * r,
            "not circular at {}: {r} vs {rz}",
            pt.lambda
        );
        let res = circle_residual(r * r, pt.lambda);
        assert!(
            res.abs() < 1e-9,
            "closed form residual {res:e} at Ω = {}",
            pt.lambda
        );
    }
    // the folds of the closed form: where the root count changes
    let bisect = |lo: f64, hi: f64| bisect_count(circle_roots, lo, hi, 1e-6);
    let folds: Vec<f64> = b
        .bifurcations
        .iter()
        .filter(|f| f.kind == BifurcationKind::Fold)
        .map(|f| f.lambda)
        .collect();
    assert_eq!(folds.len(), 2, "{:?}", b.bifurcations);
    let (lo, hi) = (folds[0].min(folds[1]), folds[0].max(folds[1]));
    let exact_lo = bisect(lo - 2.0, lo + 2.0);
    let exact_hi = bisect(hi - 2.0, hi + 2.0);
    eprintln!(
        "{} points, {} Newton iterations; folds {lo:.6} (closed form {exact_lo:.6}), {hi:.6} ({exact_hi:.6}) rad/s",
        b.points.len(),
        b.newton_iterations
    );
    assert!(common::rel(lo, exact_lo) < 1e-4, "{lo} vs {exact_lo}");
    assert!(common::rel(hi, exact_hi) < 1e-4, "{hi} vs {exact_hi}");
    // stability: unstable exactly between the folds along the arclength
    let first = b
        .points
        .iter()
        .position(|p| p.tangent_lambda < 0.0)
        .unwrap();
    let last = b
        .points
        .iter()
        .rposition(|p| p.tangent_lambda < 0.0)
        .unwrap();
    for (i, pt) in b.points.iter().enumerate() {
        let middle = i >= first && i <= last;
        assert_eq!(
            pt.stable,
            Some(!middle),
            "point {i} at {} (|μ| {})",
            pt.lambda,
            pt.max_multiplier()
        );
    }
}

/// Without force elements the branch is the unbalance response: every
/// DOF's first harmonic equals `whirl unbalance`'s on the two-disk rotor
/// (1e-9 relative to the largest amplitude: the same banded solve).
#[test]
fn linear_branch_equals_the_unbalance_response() {
    let model = whirl::model::Model::from_file(&common::example("two_disk_rotor.toml")).unwrap();
    let sys = whirl::build_system(&model).unwrap();
    let loads = Loads::from_system(&sys);
    let p = HbProblem::new(
        &sys,
        Vec::new(),
        loads,
        HbSettings::default(),
        Parameter::Speed,
    )
    .unwrap();
    let (w0, w1) = (whirl::rpm_to_rad_s(300.0), whirl::rpm_to_rad_s(3000.0));
    let mut set = ContinuationSettings::new((w0, w1));
    set.stability = false;
    let c = Continuer::new(&p, set).unwrap();
    let mut ev = whirl::solve::hb::Evaluator::new(&p);
    let b = c.run().unwrap();
    assert!(b.points.len() > 10);
    let n = sys.n();
    let h = p.settings.harmonics;
    let mut full = vec![0.0; n * (2 * h + 1)];
    let mut us = UnbalanceSolver::new(&sys);
    for pt in &b.points {
        ev.recover(&pt.z, pt.lambda, &mut full).unwrap();
        let q = us.solve(pt.lambda).unwrap();
        let top = q.iter().fold(0.0f64, |m, x| m.max(x.norm()));
        let a = cos_index(1) * n;
        for d in 0..n {
            let hb = C64::new(full[a + d], -full[a + n + d]);
            assert!(
                (hb - q[d]).norm() <= 1e-9 * top,
                "DOF {d} at {}: {hb} vs {}",
                pt.lambda,
                q[d]
            );
        }
    }
}

/// The monodromy matrix of the variational equations along the HB orbit
/// (RK4, 4000 steps a period on the first-order form) has the
/// multipliers Hill's method gives, on a stable and an unstable point of
/// the hardening Jeffcott (1e-6: Hill at H = 7 on a circular orbit, whose
/// Jacobian holds harmonics 0 and 2 only; RK4's error ~1e-12).
#[test]
fn hill_multipliers_match_the_monodromy_matrix() {
    let (sys, elements) = jeffcott_cubic();
    let p = HbProblem::new(
        &sys,
        elements,
        Loads::from_system(&sys),
        HbSettings::default(),
        Parameter::Speed,
    )
    .unwrap();
    let mut set = ContinuationSettings::new((60.0, 200.0));
    set.stability_method = Method::Hill;
    let b = Continuer::new(&p, set.clone()).unwrap().run().unwrap();
    // the production path, the monodromy of the same linearisation by the
    // Magnus integrator: the same multipliers at every point
    set.stability_method = Method::Monodromy;
    let bm = Continuer::new(&p, set).unwrap().run().unwrap();
    assert_same_multipliers(&b, &bm);
    let stable = b
        .points
        .iter()
        .find(|p| p.stable == Some(true) && p.lambda > 110.0)
        .unwrap();
    let unstable = b.points.iter().find(|p| p.stable == Some(false)).unwrap();
    for pt in [stable, unstable] {
        let mono = monodromy(&p, &pt.z, pt.lambda);
        eprintln!(
            "Ω = {:.4}: Hill {:?}, monodromy {:?}",
            pt.lambda, pt.multipliers, mono
        );
        for mu in &pt.multipliers {
            let d = mono
                .iter()
                .map(|x| (x - mu).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d < 1e-6 * mu.norm().max(1.0),
                "Hill μ {mu} not among {mono:?} at {}",
                pt.lambda
            );
        }
    }
}

/// Every point of `hill` (Hill's multipliers) has its multipliers in
/// `mono` (the same branch, by the Magnus-integrated monodromy matrix) to
/// 1e-6 relative to max(1, |μ|) — the issue's bound between the methods;
/// both compute the multipliers of one linear periodic system (Hill's
/// truncated at H, the integration converged to 1e-8), so the difference
/// left is Hill's truncation — and the same stability.
fn assert_same_multipliers(
    hill: &whirl::solve::hb::continuation::Branch,
    mono: &whirl::solve::hb::continuation::Branch,
) {
    assert_eq!(hill.points.len(), mono.points.len());
    let mut worst: f64 = 0.0;
    for (a, b) in hill.points.iter().zip(&mono.points) {
        assert_eq!(a.lambda, b.lambda);
        assert_eq!(a.multipliers.len(), b.multipliers.len(), "at {}", a.lambda);
        for mu in &a.multipliers {
            let d = b
                .multipliers
                .iter()
                .map(|x| (x - mu).norm())
                .fold(f64::INFINITY, f64::min)
                / mu.norm().max(1.0);
            worst = worst.max(d);
            assert!(
                d < 1e-6,
                "Hill μ {mu} not among {:?} at {}",
                b.multipliers,
                a.lambda
            );
        }
        assert_eq!(a.stable, b.stable, "at {}", a.lambda);
    }
    eprintln!(
        "{} points: Hill and monodromy multipliers within {worst:.2e}",
        hill.points.len()
    );
}

/// Eigenvalues of the monodromy matrix of M ẍ + D ẋ + K x = J_q x + J_v ẋ
/// along the orbit z (all DOFs nonlinear), by RK4.
fn monodromy(p: &HbProblem<'_>, z: &[f64], w: f64) -> Vec<C64> {
    let n = p.sys.n();
    let h = p.settings.harmonics;
    let (spin, omega) = p.frequencies(w);
    let t_end = std::f64::consts::TAU / omega;
    let (mm, cc, kk) = (p.sys.m.to_dense(), p.sys.c.to_dense(), p.sys.k.to_dense());
    let mut scratch = ElementScratch::new(&p.elements);
    // A(t) of the first-order form
    let mut a_of = |t: f64| -> Vec<f64> {
        let mut jq = vec![0.0; n * n];
        let mut jv = vec![0.0; n * n];
        for (e, el) in p.elements.iter().enumerate() {
            for (l, &d) in el.dofs().iter().enumerate() {
                let i = p.nl.iter().position(|x| *x == d).unwrap();
                let m = p.nl.len();
                let (mut q, mut v) = (z[i], 0.0);
                for k in 1..=h {
                    let (ca, cb) = (z[cos_index(k) * m + i], z[(cos_index(k) + 1) * m + i]);
                    let kt = k as f64 * omega * t;
                    q += ca * kt.cos() + cb * kt.sin();
                    v += k as f64 * omega * (cb * kt.cos() - ca * kt.sin());
                }
                scratch.q[e][l] = q;
                scratch.v[e][l] = v;
            }
            scratch.eval(e, el.as_ref(), t, spin * t, spin);
            let me = el.dofs().len();
            for (l, &r) in el.dofs().iter().enumerate() {
                for (l2, &d) in el.dofs().iter().enumerate() {
                    jq[r * n + d] += scratch.dfdq[e][l * me + l2];
                    jv[r * n + d] += scratch.dfdv[e][l * me + l2];
                }
            }
        }
        // diagonal M (lumped bodies): M⁻¹ row by row
        let mut a = vec![0.0; 4 * n * n];
        for i in 0..n {
            a[i * 2 * n + n + i] = 1.0;
            let mi = mm[(i, i)];
            for j in 0..n {
                a[(n + i) * 2 * n + j] = (-kk[(i, j)] + jq[i * n + j]) / mi;
                a[(n + i) * 2 * n + n + j] = (-cc[(i, j)] + jv[i * n + j]) / mi;
            }
        }
        a
    };
    let s = 2 * n;
    let steps = 4000;
    let dt = t_end / steps as f64;
    let mut phi = vec![0.0; s * s];
    for i in 0..s {
        phi[i * s + i] = 1.0;
    }
    let mul = |a: &[f64], x: &[f64]| -> Vec<f64> {
        let mut y = vec![0.0; s * s];
        for i in 0..s {
            for k in 0..s {
                let aik = a[i * s + k];
                for j in 0..s {
                    y[i * s + j] += aik * x[k * s + j];
                }
            }
        }
        y
    };
    for st in 0..steps {
        let t = st as f64 * dt;
        let (a0, ah, a1) = (a_of(t), a_of(t + 0.5 * dt), a_of(t + dt));
        let k1 = mul(&a0, &phi);
        let x2: Vec<f64> = phi.iter().zip(&k1).map(|(p, k)| p + 0.5 * dt * k).collect();
        let k2 = mul(&ah, &x2);
        let x3: Vec<f64> = phi.iter().zip(&k2).map(|(p, k)| p + 0.5 * dt * k).collect();
        let k3 = mul(&ah, &x3);
        let x4: Vec<f64> = phi.iter().zip(&k3).map(|(p, k)| p + dt * k).collect();
        let k4 = mul(&a1, &x4);
        for i in 0..s * s {
            phi[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    let mat = faer::Mat::<f64>::from_fn(s, s, |i, j| phi[i * s + j]);
    whirl::linalg::dense::real_eigenvalues(&mat).unwrap()
}

/// The Jeffcott rotor in an elastic ring with friction (m = 2 kg,
/// k = 8e4 N/m, ζ = 0.1, clearance c = 0.1 mm, unbalance ε = e/c = 0.5,
/// ring κ = 5, μ = 0.1 saturated): from η = Ω/ω_n = 0.3 to 3 the branch
/// carries the no-contact orbit, the stable full rub, the fold, the
/// unstable full rub back to the ring, and the no-contact orbit again.
/// Every point is on its closed form — the linear orbit
/// R = εη²/√((1 − η²)² + (2ζη)²) below the ring, and
/// R²[(1 − η² + κ(1 − 1/R))² + (2ζη + μκ(1 − 1/R))²] = (εη²)² on it
/// (1e-6 relative, the issue's bound: both are exact for a circular orbit
/// of the penalty ring with saturated friction) — and the fold is where
/// the full rub's closed form loses its roots (1e-4).
#[test]
fn jeffcott_ring_branch_carries_both_full_rub_orbits() {
    use whirl::forces::contact::{Contact, DampingMode, Friction, Geometry, NormalLaw};
    let (m, k, zeta, kappa, eps, mu, clr): (f64, f64, f64, f64, f64, f64, f64) =
        (2.0, 8e4, 0.1, 5.0, 0.5, 0.1, 1e-4);
    let wn = (k / m).sqrt();
    let c = 2.0 * zeta * (k * m).sqrt();
    let src = format!(
        "[meta]\nname = \"ring\"\n[[body]]\nname = \"disc\"\nmass = {m}\nky = {k}\nkz = {k}\ncy = {c}\ncz = {c}\n[[unbalance]]\nbody = \"disc\"\nmagnitude = {}\n",
        eps * clr * m
    );
    let sys = common::system_from_str(&src);
    let (y, z) = (
        sys.dofs.find("disc.y").unwrap(),
        sys.dofs.find("disc.z").unwrap(),
    );
    let ring: Box<dyn ForceElement> = Box::new(Contact::new(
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
    ));
    let p = HbProblem::new(
        &sys,
        vec![ring],
        Loads::from_system(&sys),
        HbSettings::default(),
        Parameter::Speed,
    )
    .unwrap();
    let set = ContinuationSettings::new((0.3 * wn, 3.0 * wn));
    let b = Continuer::new(&p, set.clone()).unwrap().run().unwrap();
    assert_eq!(
        b.stop,
        whirl::solve::hb::continuation::Stop::RangeEnd,
        "{:?}",
        b.diagnosis
    );
    // the default multipliers (the monodromy matrix here: 2 DOFs) against
    // Hill's method on every point
    let mut hill = set;
    hill.stability_method = Method::Hill;
    let bh = Continuer::new(&p, hill).unwrap().run().unwrap();
    assert_same_multipliers(&bh, &b);
    let rub = |r: f64, eta: f64| {
        let s = kappa * (1.0 - 1.0 / r);
        (r * r * ((1.0 - eta * eta + s).powi(2) + (2.0 * zeta * eta + mu * s).powi(2))).sqrt()
            / (eps * eta * eta)
            - 1.0
    };
    let (mut free, mut rubbing, mut unstable_rub) = (0, 0, 0);
    for pt in &b.points {
        let eta = pt.lambda / wn;
        let r = radius(&pt.z, 2, 0) / clr;
        if r < 1.0 {
            let exact =
                eps * eta * eta / ((1.0 - eta * eta).powi(2) + (2.0 * zeta * eta).powi(2)).sqrt();
            assert!(
                common::rel(r, exact) < 1e-6,
                "free orbit at η = {eta}: {r} vs {exact}"
            );
            free += 1;
        } else {
            assert!(
                rub(r, eta).abs() < 1e-6,
                "full rub at η = {eta}: R = {r}, residual {:e}",
                rub(r, eta)
            );
            rubbing += 1;
            if pt.stable == Some(false) {
                unstable_rub += 1;
            }
        }
    }
    // the fold: the largest η with a full-rub root R > 1
    let roots = |eta: f64| root_count(|r| rub(r, eta), 1.0 + 1e-12, 200.0, 20000);
    let folds: Vec<f64> = b
        .bifurcations
        .iter()
        .filter(|f| f.kind == BifurcationKind::Fold)
        .map(|f| f.lambda / wn)
        .collect();
    assert!(!folds.is_empty(), "{:?}", b.bifurcations);
    let f = folds.iter().cloned().fold(0.0, f64::max);
    let lo = bisect_count(roots, f - 0.05, f + 0.05, 1e-8);
    eprintln!(
        "{} points ({free} free, {rubbing} rubbing of which {unstable_rub} unstable); folds at η = {folds:?}, closed form {lo:.8}",
        b.points.len()
    );
    assert!(common::rel(f, lo) < 1e-4, "fold at η = {f} vs {lo}");
    assert!(free > 0 && rubbing > 0 && unstable_rub > 0);
    // the unstable points are exactly those between the fold and the
    // branch's return to the ring (where dλ/ds < 0)
    for pt in &b.points {
        assert_eq!(
            pt.stable,
            Some(pt.tangent_lambda > 0.0),
            "at η = {}",
            pt.lambda / wn
        );
    }
}

/// The Duffing oscillator m ÿ + c ẏ + k y + k₃ y³ = F cos ωt from the radial
/// cubic spring on one direction (end b and the z side held: d = (y, 0)),
/// continued in the excitation frequency. With H = 1 the balance is the
/// classical first-harmonic relation A²[(k − mω² + ¾k₃A²)² + (cω)²] = F²
/// exactly (y³'s first harmonic is ¾A² y's; its third harmonic aliases to
/// N − 3, outside the retained one): every point on it to 1e-9, both turning
/// points where its root count changes (1e-6). At H = 7 with the same
/// forcing the middle branch (dλ/ds < 0) is unstable and the rest stable
/// (H = 1's Hill matrix is too coarse for the saddle). With H = 7 the curve differs from the first-harmonic one by
/// the third harmonic's feedback: at weak nonlinearity (¾k₃A²/k ≤ 0.03)
/// by less than 1e-3 relative in amplitude (the correction is of the
/// order of that ratio squared).
#[test]
fn duffing_branch_matches_the_first_harmonic_relation() {
    use whirl::system::excitation::Harmonic;
    let (m, k, c, k3, f) = (1.0f64, 1e4f64, 4.0f64, 1e7f64, 10.0f64);
    let src = format!(
        "[meta]\nname = \"duffing\"\n[[body]]\nname = \"mass\"\nmass = {m}\nky = {k}\nkz = {k}\ncy = {c}\ncz = {c}\n"
    );
    let sys = common::system_from_str(&src);
    let y = sys.dofs.find("mass.y").unwrap();
    let spring = || -> Vec<Box<dyn ForceElement>> {
        vec![Box::new(RadialCubic::new(
            "cubic",
            [Some(y), None],
            [None, None],
            k,
            k3,
        ))]
    };
    let loads = Loads {
        harmonics: vec![Harmonic {
            dof: y,
            amplitude: f,
            frequency: 10.0,
            phase: 0.0,
            start: 0.0,
        }],
        ..Loads::default()
    };
    let relation = |a: f64, w: f64| {
        (a * a * ((k - m * w * w + 0.75 * k3 * a * a).powi(2) + (c * w).powi(2))).sqrt() / f - 1.0
    };
    let settings = HbSettings {
        harmonics: 1,
        ..HbSettings::default()
    };
    let p = HbProblem::new(
        &sys,
        spring(),
        loads.clone(),
        settings,
        Parameter::Frequency { spin: 0.0 },
    )
    .unwrap();
    let b = Continuer::new(&p, ContinuationSettings::new((50.0, 250.0)))
        .unwrap()
        .run()
        .unwrap();
    assert_eq!(
        b.stop,
        whirl::solve::hb::continuation::Stop::RangeEnd,
        "{:?}",
        b.diagnosis
    );
    let m_nl = p.nl.len();
    let iy = p.nl.iter().position(|&d| d == y).unwrap();
    for pt in &b.points {
        let a = radius(&pt.z, m_nl, iy);
        assert!(
            relation(a, pt.lambda).abs() < 1e-9,
            "ω = {}: A = {a}, {:e}",
            pt.lambda,
            relation(a, pt.lambda)
        );
    }
    let roots = |w: f64| root_count(|a| relation(a, w), 1e-9, 0.1, 40000);
    let folds: Vec<f64> = b
        .bifurcations
        .iter()
        .filter(|f| f.kind == BifurcationKind::Fold)
        .map(|f| f.lambda)
        .collect();
    assert_eq!(folds.len(), 2, "{:?}", b.bifurcations);
    for &fw in &folds {
        let lo = bisect_count(roots, fw - 1.0, fw + 1.0, 1e-7 * fw);
        assert!(common::rel(fw, lo) < 1e-6, "fold at {fw} vs {lo}");
    }
    // the stability at H = 7 (H = 1's Hill matrix is too coarse to show
    // the middle branch's saddle; the folds move with the third harmonic)
    let p7s = HbProblem::new(
        &sys,
        spring(),
        loads.clone(),
        HbSettings::default(),
        Parameter::Frequency { spin: 0.0 },
    )
    .unwrap();
    let b7s = Continuer::new(&p7s, ContinuationSettings::new((50.0, 250.0)))
        .unwrap()
        .run()
        .unwrap();
    for pt in &b7s.points {
        assert_eq!(
            pt.stable,
            Some(pt.tangent_lambda > 0.0),
            "H = 7, ω = {}",
            pt.lambda
        );
    }
    // H = 7 at weak nonlinearity: a smaller force, ¾k₃A²/k ≤ 0.03
    let weak = Loads {
        harmonics: vec![Harmonic {
            amplitude: 1.0,
            ..loads.harmonics[0].clone()
        }],
        ..Loads::default()
    };
    let p7 = HbProblem::new(
        &sys,
        spring(),
        weak,
        HbSettings::default(),
        Parameter::Frequency { spin: 0.0 },
    )
    .unwrap();
    let b7 = Continuer::new(&p7, ContinuationSettings::new((50.0, 250.0)))
        .unwrap()
        .run()
        .unwrap();
    let mut worst = 0.0f64;
    for pt in &b7.points {
        let a = radius(&pt.z, m_nl, iy);
        assert!(
            0.75 * k3 * a * a / k <= 0.03,
            "not weak at ω = {}: A = {a}",
            pt.lambda
        );
        let r1 = (a
            * a
            * ((k - m * pt.lambda.powi(2) + 0.75 * k3 * a * a).powi(2) + (c * pt.lambda).powi(2)))
        .sqrt();
        worst = worst.max((r1 - 1.0).abs());
    }
    eprintln!("Duffing: H = 1 folds at {folds:?}; H = 7 weak forcing: worst first-harmonic relation misfit {worst:.2e}");
    assert!(worst < 1e-3, "{worst}");
}

/// Continuation in a model field by its dotted path (`whirl sweep`'s):
/// the Jeffcott ring of `examples/hb/jeffcott_ring_lumped.toml` at
/// η = Ω/ω_n = 1.5 continued in the unbalance `unbalance[0].magnitude`
/// (m e, kg m) from ε = e/c = 0.1 to 1, the model set, validated and
/// assembled again at every value. At a fixed η the closed forms of the
/// ring test give ε explicitly: R(1 − η²)… = εη² below the ring and
/// ε(R) = R√((1 − η² + κ(1 − 1/R))² + (2ζη + μκ(1 − 1/R))²)/η² on it —
/// every point on them to 1e-6 (the issue's bound; exact for the
/// circular orbit), and the branch's folds in ε where ε(R) turns — inside
/// the ring, and at the touch R = 1 where the free orbit's rising ε meets
/// the rub's falling one — (1e-4, as the speed branch's fold).
#[test]
fn field_branch_in_the_unbalance_matches_the_closed_form() {
    let model =
        whirl::model::Model::from_file(&common::example("hb/jeffcott_ring_lumped.toml")).unwrap();
    let (m, clr, zeta, kappa, mu, eta) = (2.0f64, 1e-4f64, 0.1f64, 5.0f64, 0.1f64, 1.5f64);
    let mut set = ContinuationSettings::new((0.0, 0.0));
    set.max_points = 400;
    let mb = whirl::solve::hb::model_branch(
        &model,
        "unbalance[0].magnitude",
        (0.1 * m * clr, 1.0 * m * clr),
        HbSettings::default(),
        set,
        None,
    )
    .unwrap();
    let b = &mb.branch;
    assert_eq!(
        b.stop,
        whirl::solve::hb::continuation::Stop::RangeEnd,
        "{:?}",
        b.diagnosis
    );
    assert_eq!(mb.unit.0, whirl::solve::hb::FIELD_UNIT);
    let on_ring = |r: f64| {
        let s = kappa * (1.0 - 1.0 / r);
        r * ((1.0 - eta * eta + s).powi(2) + (2.0 * zeta * eta + mu * s).powi(2)).sqrt()
            / (eta * eta)
    };
    let free =
        |r: f64| r * ((1.0 - eta * eta).powi(2) + (2.0 * zeta * eta).powi(2)).sqrt() / (eta * eta);
    let (mut n_free, mut n_rub) = (0, 0);
    for pt in &b.points {
        let eps = pt.lambda / (m * clr);
        let r = radius(&pt.z, 2, 0) / clr;
        let exact = if r < 1.0 { free(r) } else { on_ring(r) };
        assert!(
            common::rel(eps, exact) < 1e-6,
            "ε = {eps}: R = {r} needs ε = {exact}"
        );
        if r < 1.0 {
            n_free += 1;
        } else {
            n_rub += 1;
        }
    }
    // the closed form's turning points: where ε(R) has a local extremum,
    // and the touch R = 1 when ε falls as the ring is entered (the free
    // orbit's ε rises with R: a turning point at the kink)
    let mut turns = Vec::new();
    if on_ring(1.0 + 1e-6) < on_ring(1.0) {
        turns.push(free(1.0));
    }
    let grid: Vec<f64> = (0..=40000)
        .map(|i| 1.0 + 1e-9 + 3.0 * i as f64 / 40000.0)
        .collect();
    for w in grid.windows(3) {
        let (a, b2, c) = (on_ring(w[0]), on_ring(w[1]), on_ring(w[2]));
        if (b2 - a) * (c - b2) < 0.0 {
            // refine by golden-section on the extremum
            let (mut lo, mut hi) = (w[0], w[2]);
            let sign = if b2 > a { -1.0 } else { 1.0 };
            for _ in 0..200 {
                let (x1, x2) = (lo + 0.382 * (hi - lo), lo + 0.618 * (hi - lo));
                if sign * on_ring(x1) < sign * on_ring(x2) {
                    hi = x2;
                } else {
                    lo = x1;
                }
            }
            let eps = on_ring(0.5 * (lo + hi));
            if (0.1..=1.0).contains(&eps) {
                turns.push(eps);
            }
        }
    }
    let folds: Vec<f64> = b
        .bifurcations
        .iter()
        .filter(|f| f.kind == BifurcationKind::Fold)
        .map(|f| f.lambda / (m * clr))
        .collect();
    eprintln!(
        "{} points ({n_free} free, {n_rub} rubbing); folds at ε = {folds:?}, closed form {turns:?}",
        b.points.len()
    );
    assert!(
        !turns.is_empty(),
        "the closed form has no turning point in the range"
    );
    assert_eq!(folds.len(), turns.len(), "{folds:?} vs {turns:?}");
    for t in &turns {
        let near = folds
            .iter()
            .map(|f| common::rel(*f, *t))
            .fold(f64::INFINITY, f64::min);
        assert!(near < 1e-4, "closed-form fold at ε = {t}, branch {folds:?}");
    }
}

/// The shipped `whirl validate` cases of the harmonic balance, row by row
/// (their independent values and tolerances are in validation/hb.rs).
#[test]
fn validate_hb_jeffcott_ring() {
    common::assert_case("hb_jeffcott_ring");
}

/// See [`validate_hb_jeffcott_ring`].
#[test]
fn validate_hb_neimark_sacker() {
    common::assert_case("hb_neimark_sacker");
}

/// See [`validate_hb_jeffcott_ring`].
#[test]
fn validate_hb_paper002_cubic() {
    common::assert_case("hb_paper002_cubic");
}

/// A branch started from a transient run's steady state
/// (`hb::transient_start`, `whirl branch --start-transient`): the Jeffcott
/// ring of `examples/hb/ns_jeffcott_ring.toml` at 280 rad/s is deep in
/// full rub (R ≈ 1.56 clearances), where Newton from the linear response
/// (the free orbit, 1.4 clearances into the ring) does not converge; from
/// the run's last period it does, and the first point is the run's orbit:
/// the coefficients within 1e-6 of the run's (2000 revolutions, DOPRI5 rtol
/// 1e-9: the slowest multiplier, ~0.985 so near the Neimark–Sacker point,
/// leaves ~1e-13 of the start after them; the record's grid is aligned with
/// the period, so the trapezoid rule adds nothing; measured 1.2e-8), the
/// first harmonic's radius within 1e-6.
#[test]
fn branch_starts_from_a_transient_steady_state() {
    use whirl::solve::hb::continuation::Stop;
    let model =
        whirl::model::Model::from_file(&common::example("hb/ns_jeffcott_ring.toml")).unwrap();
    let mut set = ContinuationSettings::new((0.0, 0.0));
    set.max_points = 5;
    let linear = whirl::solve::hb::model_branch(
        &model,
        "speed.rad_s",
        (280.0, 300.0),
        HbSettings::default(),
        set.clone(),
        None,
    );
    assert!(linear.is_err(), "the linear start converged: {linear:?}");
    let mb = whirl::solve::hb::model_branch(
        &model,
        "speed.rad_s",
        (280.0, 300.0),
        HbSettings::default(),
        set,
        Some(2000.0),
    )
    .unwrap();
    assert!(matches!(mb.branch.stop, Stop::PointBudget | Stop::RangeEnd));
    // the start itself, from the same run
    let sys = whirl::build_system(&model).unwrap();
    let p = common::speed_problem(&model, &sys);
    let z0 = whirl::solve::hb::transient_start(&model, &p, "speed.rad_s", 280.0, 2000.0).unwrap();
    let first = &mb.branch.points[0];
    assert_eq!(first.lambda, 280.0);
    let norm = first.z.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let diff = first
        .z
        .iter()
        .zip(&z0)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let (r_hb, r_tr) = (radius(&first.z, 2, 0), radius(&z0, 2, 0));
    eprintln!(
        "transient start: coefficients within {:.2e}, radius {r_hb:.6e} vs {r_tr:.6e}, {} Newton iterations",
        diff / norm,
        first.iterations
    );
    assert!(diff <= 1e-6 * norm, "{:.2e}", diff / norm);
    assert!(common::rel(r_hb, r_tr) < 1e-6);
    assert!(r_hb > 1.5e-4, "not the full rub: R = {r_hb}");
}

/// The lumped ring with an RK4 `[solver]` (1 µs) and its branch with the
/// three coexisting orbits at Ω = 300 rad/s solved exactly (`at`).
fn ring_orbits_at_300() -> (whirl::model::Model, whirl::solve::hb::ModelBranch) {
    let src = std::fs::read_to_string(common::example("hb/jeffcott_ring_lumped.toml")).unwrap();
    let model = whirl::model::Model::from_toml_str(
        &format!("{src}\n[solver]\nmethod = \"rk4\"\ndt = 1.0e-6\nt_end = 1.0\n"),
        "ring.toml",
    )
    .unwrap();
    let mut set = ContinuationSettings::new((0.0, 0.0));
    set.at = vec![300.0];
    let mb = whirl::solve::hb::model_branch(
        &model,
        "speed.rad_s",
        (60.0, 600.0),
        HbSettings::default(),
        set,
        None,
    )
    .unwrap();
    assert_eq!(mb.branch.at.len(), 3);
    (model, mb)
}

/// Shooting — the model's own transient integration over one period from
/// the HB orbit's state, the monodromy matrix by central differences
/// (`hb::shooting_multipliers`) — gives the multipliers Hill's method gives
/// on the lumped ring's three coexisting orbits at Ω = 300 rad/s (the
/// stable free orbit, the unstable and the stable full rub; 1e-6 of
/// max(1, |μ|), the bound of the Hill–monodromy test above: RK4 at 1 µs
/// errs by ~(ωh)⁴ ≈ 1e-13 over a period, the differences by ~ε² = 1e-12,
/// the orbit itself — solved to a residual of 1e-10 of the balance's
/// scale — by ~1e-9, which is the agreement measured, 5e-9).
#[test]
fn shooting_multipliers_match_hill_on_the_ring() {
    let (model, mb) = ring_orbits_at_300();
    let sys = whirl::build_system(&model).unwrap();
    let p = common::speed_problem(&model, &sys);
    for a in &mb.branch.at {
        let hill = &a.point.multipliers;
        let shot = whirl::solve::hb::shooting_multipliers(
            &model,
            &p,
            "speed.rad_s",
            &a.point.z,
            a.point.lambda,
        )
        .unwrap();
        eprintln!(
            "stable {:?}: Hill {hill:?}, shooting {shot:?}",
            a.point.stable
        );
        assert_eq!(hill.len(), 4);
        assert_eq!(shot.len(), 4);
        for mu in hill {
            let d = shot
                .iter()
                .map(|s| (s - mu).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= 1e-6 * mu.norm().max(1.0),
                "Hill μ {mu} not among the shooting {shot:?}"
            );
        }
    }
}

/// Shooting's Newton (`hb::shooting::Shooter::correct`, the Jacobian the
/// monodromy matrix less the identity) on the lumped ring's three orbits
/// at Ω = 300 rad/s, started 1e-3 of the amplitude off the HB orbit: it
/// comes back to the HB orbit (circular, so the balance is exact but for
/// its 1e-10 residual and RK4's (ωh)⁴ ≈ 1e-13: 1e-7 of the amplitude is
/// ample) within 4 iterations (Newton's quadratic convergence from 1e-3:
/// 1e-6, 1e-12), and the corrected orbit's multipliers are Hill's (1e-6
/// of max(1, |μ|), as above).
#[test]
fn shooting_newton_returns_to_the_rings_orbits() {
    use whirl::solve::hb::shooting::Shooter;
    let (model, mb) = ring_orbits_at_300();
    let sys = whirl::build_system(&model).unwrap();
    let p = common::speed_problem(&model, &sys);
    for a in &mb.branch.at {
        let (z, lambda) = (&a.point.z, a.point.lambda);
        let shooter = Shooter::new(&model, &p, "speed.rad_s", lambda).unwrap();
        let (x, eps) = shooter.hb_state(&p, z, lambda).unwrap();
        // off by 1e-3 of each component's scale (eps is 1e-6 of it)
        let start: Vec<f64> = x
            .iter()
            .zip(&eps)
            .enumerate()
            .map(|(i, (x, e))| x + if i % 2 == 0 { 1e3 } else { -1e3 } * e)
            .collect();
        let shot = shooter.correct(start, &eps, 1e-12, 6).unwrap();
        let off = shot
            .state
            .iter()
            .zip(&x)
            .zip(&eps)
            .map(|((s, x), e)| ((s - x) / e * 1e-6).abs())
            .fold(0.0f64, f64::max);
        eprintln!(
            "λ {lambda}: {} iterations, residual {:.2e}, off the HB orbit by {off:.2e} of the amplitude",
            shot.iterations, shot.residual
        );
        assert!(shot.iterations <= 4, "{} iterations", shot.iterations);
        assert!(off <= 1e-7, "{off:.2e}");
        for mu in &a.point.multipliers {
            let d = shot
                .multipliers
                .iter()
                .map(|s| (s - mu).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= 1e-6 * mu.norm().max(1.0),
                "Hill μ {mu} not among the corrected orbit's {:?}",
                shot.multipliers
            );
        }
    }
}

/// ∂R/∂λ in closed form (the linear part through the held factorisations,
/// J_v D z, the elements' ∂f/∂Ω) against differences of R in λ, on the
/// direct path (the lumped ring), the banded path with a stator (paper
/// 001's case 3, an FE rotor), blades with a non-uniform gap (paper 002's
/// rub), friction short of saturation with a damped penalty law (the
/// explicit ∂f/∂Ω terms: left out, the soft ring misses by 3e-2), a
/// speed-dependent bearing table, a subharmonic order, the frequency
/// parameter with and without a contact (whose time and angle then move
/// with λ), and an element that does not declare its explicit dependence
/// (both differenced element by element). The difference is Richardson's (4 D(d) − D(2d))/3 of central
/// differences at d = 3e-4 λ, O(d⁴) ≈ 1e-14 relative: a plain central
/// difference left 2e-7 on the FE models at any d (truncation at large d,
/// the condensation's round-off at small d), the extrapolated one agrees to
/// ≤ 2.2e-9 on every case, hence the bar 1e-7 of ‖∂R/∂λ‖.
#[test]
fn lambda_column_matches_central_differences() {
    use whirl::solve::hb::Evaluator;
    let table_bearing = read("two_disk_rotor.toml")
        .replacen(
            "name = \"left\"\nnode = 1\nkyy = 2.0e7               # vertical, N/m\nkzz = 1.0e7               # horizontal, N/m\ncyy = 2.0e3               # N·s/m\nczz = 2.0e3\n",
            "name = \"left\"\nnode = 1\n[bearing.table]\nspeed_rpm = [0.0, 3000.0, 6000.0]\nkyy = [1.0e7, 1.4e7, 1.8e7]\nkyz = [0.0, 2.0e6, 4.0e6]\nkzy = [0.0, -2.0e6, -4.0e6]\nkzz = [1.0e7, 1.4e7, 1.8e7]\ncyy = [2.0e3, 1.8e3, 1.6e3]\nczz = [2.0e3, 1.8e3, 1.6e3]\n",
            1,
        )
        + "\n[[contact]]\nname = \"rub\"\nnode = 10\ngeometry = \"annular\"\nclearance = 1.0e-5\nstiffness = 1.0e7\nfriction = 0.2\nfriction_model = \"tanh\"\nslip_velocity = 1.0e-3\nradius = 0.04\n";
    assert!(table_bearing.contains("[bearing.table]"));
    let file = |f: &str| whirl::model::Model::from_file(&common::example(f)).unwrap();
    let table = whirl::model::Model::from_toml_str(&table_bearing, "table.toml").unwrap();
    // friction short of saturation (v_s of the sliding speed's order) and
    // a damped penalty law: the terms T_v rR and N_r ∂δ̇/∂Ω of ∂f/∂Ω
    let set = |m: whirl::model::Model, fields: &[(&str, f64)]| {
        fields.iter().fold(m, |m, &(path, v)| {
            whirl::model::path::set_number(&m, path, v).unwrap()
        })
    };
    let soft = [
        ("contact[0].slip_velocity", 20.0),
        ("contact[0].damping", 300.0),
    ];
    // a contact under the frequency parameter: its (t, φ) move with λ,
    // ∂R/∂λ's explicit part by the elements' differences
    let duffing_ring = whirl::model::Model::from_toml_str(
        &(read("hb/duffing.toml")
            + "\n[[contact]]\nname = \"ring\"\nbody = \"mass\"\ngeometry = \"annular\"\nclearance = 5.0e-4\nstiffness = 1.0e5\nfriction = 0.2\nslip_velocity = 1.0\nradius = 0.05\ndamping = 20.0\n"),
        "duffing_ring.toml",
    )
    .unwrap();
    let cases = vec![
        (
            "ring",
            file("hb/jeffcott_ring_lumped.toml"),
            330.0,
            1,
            false,
        ),
        (
            "ring, soft friction",
            set(file("hb/jeffcott_ring_lumped.toml"), &soft),
            330.0,
            1,
            false,
        ),
        (
            "paper002 rub, soft friction",
            set(file("rotor_casing_nes/rub.toml"), &soft),
            120.0,
            1,
            false,
        ),
        (
            "paper001 case 3",
            file("hb/paper001_case3_steady.toml"),
            600.0,
            1,
            false,
        ),
        (
            "paper002 rub",
            file("rotor_casing_nes/rub.toml"),
            120.0,
            1,
            false,
        ),
        ("table bearing", table, 380.0, 1, false),
        // the loose pedestal's switching instants (the crossing
        // corrections' share, by their difference in ω)
        (
            "paper002 loose pedestal",
            file("rotor_casing_nes/looseness.toml"),
            140.0,
            1,
            false,
        ),
        (
            "ring, nu = 2",
            file("hb/jeffcott_ring_lumped.toml"),
            620.0,
            2,
            false,
        ),
        ("duffing, frequency", file("hb/duffing.toml"), 1.2, 1, true),
        ("duffing in a ring, frequency", duffing_ring, 1.2, 1, true),
        (
            "ring, undeclared element",
            set(file("hb/jeffcott_ring_lumped.toml"), &soft),
            330.0,
            1,
            false,
        ),
    ];
    for (name, model, lambda, nu, frequency) in cases {
        let sys = whirl::build_system(&model).unwrap();
        let mut parts = whirl::solve::problem::SteadyParts::from_model(&model, &sys).unwrap();
        // the two-disk file's hammer blow is no periodic load
        parts.loads.impulses.clear();
        if name.contains("undeclared") {
            // an element that does not declare its explicit dependence:
            // differenced in λ
            parts.elements = parts
                .elements
                .into_iter()
                .map(|e| Box::new(Undeclared(e)) as Box<dyn ForceElement>)
                .collect();
        }
        let settings = HbSettings {
            subharmonic: nu,
            ..HbSettings::default()
        };
        let (parameter, lambda) = if frequency {
            let wn = (sys.k.get(0, 0) / sys.m.get(0, 0)).sqrt();
            (Parameter::Frequency { spin: wn }, lambda * wn)
        } else {
            (Parameter::Speed, lambda)
        };
        let p = HbProblem::new(&sys, parts.elements, parts.loads, settings, parameter).unwrap();
        let nz = p.unknowns();
        let mut ev = Evaluator::new(&p);
        let mut z0 = vec![0.0; nz];
        ev.linear_start(lambda, &mut z0).unwrap();
        let mut engaged = false;
        for scale in [0.3, 1.0, 3.0, 10.0, 30.0, 100.0] {
            let z: Vec<f64> = z0.iter().map(|x| x * scale).collect();
            let (mut r, mut jac, mut rl) = (vec![0.0; nz], vec![0.0; nz * nz], vec![0.0; nz]);
            ev.residual(&z, lambda, &mut r, Some(&mut jac)).unwrap();
            engaged |= ev.f.iter().any(|f| *f != 0.0);
            let d = 3e-4 * lambda;
            assert!(ev.lambda_column(&z, lambda, d, &mut rl), "{name}");
            let (mut rp, mut rm) = (vec![0.0; nz], vec![0.0; nz]);
            ev.residual(&z, lambda + d, &mut rp, None).unwrap();
            ev.residual(&z, lambda - d, &mut rm, None).unwrap();
            let (mut rp2, mut rm2) = (vec![0.0; nz], vec![0.0; nz]);
            ev.residual(&z, lambda + 2.0 * d, &mut rp2, None).unwrap();
            ev.residual(&z, lambda - 2.0 * d, &mut rm2, None).unwrap();
            // Richardson: (4 D(d) − D(2d))/3, the d² term cancelled
            let fd: Vec<f64> = (0..nz)
                .map(|i| {
                    let (d1, d2) = ((rp[i] - rm[i]) / (2.0 * d), (rp2[i] - rm2[i]) / (4.0 * d));
                    (4.0 * d1 - d2) / 3.0
                })
                .collect();
            let norm = fd.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let err = rl
                .iter()
                .zip(&fd)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(norm > 0.0, "{name}: no λ-dependence");
            assert!(
                err <= 1e-7 * norm,
                "{name} at scale {scale}: ‖∂R/∂λ − central difference‖ = {err:.3e}, ‖∂R/∂λ‖ = {norm:.3e}"
            );
        }
        assert!(engaged, "{name}: the elements never engaged");
    }
}

/// An element that forwards its force and leaves
/// [`ForceElement::explicit_dependence`] at its default (`Unknown`).
#[derive(Debug)]
struct Undeclared(Box<dyn ForceElement>);

impl Clone for Undeclared {
    fn clone(&self) -> Self {
        Undeclared(self.0.clone_element())
    }
}

impl ForceElement for Undeclared {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn dofs(&self) -> &[usize] {
        self.0.dofs()
    }
    fn eval(
        &self,
        s: &whirl::forces::ElementState<'_>,
        out: &mut whirl::forces::ElementOutput<'_>,
    ) {
        self.0.eval(s, out)
    }
}

fn read(example: &str) -> String {
    std::fs::read_to_string(common::example(example)).unwrap()
}

/// The linear part with one factorisation refactored per harmonic (what a
/// structure too large to keep H + 1 of them gets, ∂R/∂λ then by
/// differences) condenses and recovers bit for bit as with every
/// harmonic's kept: the same factorisations, in another slot. On paper
/// 001's case 3 rotor (102 DOFs, 4 nonlinear) at H = 7.
#[test]
fn linear_part_is_the_same_with_one_factorisation_or_all() {
    use whirl::solve::hb::linear::{Linear, LoadHarmonic};
    let model =
        whirl::model::Model::from_file(&common::example("hb/paper001_case3_steady.toml")).unwrap();
    let sys = whirl::build_system(&model).unwrap();
    let p = common::speed_problem(&model, &sys);
    let lambda = 176.0;
    let mut loads: Vec<LoadHarmonic> = Vec::new();
    p.load_harmonics(&p.loads, lambda, &mut loads).unwrap();
    let (spin, omega) = p.frequencies(lambda);
    let h = p.settings.harmonics;
    let (mut all, mut one) = (
        Linear::new(&sys, &p.nl, h, true),
        Linear::new(&sys, &p.nl, h, false),
    );
    assert!(all.keeps_factorisations() && !one.keeps_factorisations());
    all.condense(spin, omega, &loads).unwrap();
    one.condense(spin, omega, &loads).unwrap();
    assert_eq!(all.s, one.s);
    assert_eq!(all.g, one.g);
    let fz: Vec<f64> = (0..p.unknowns()).map(|i| (i as f64 * 0.37).sin()).collect();
    let n = sys.n() * (2 * h + 1);
    let (mut xa, mut xo) = (vec![0.0; n], vec![0.0; n]);
    all.recover(spin, omega, &loads, &fz, &mut xa).unwrap();
    one.recover(spin, omega, &loads, &fz, &mut xo).unwrap();
    assert_eq!(xa, xo);
    assert!(xa.iter().any(|x| *x != 0.0));
}

/// Hunt and Crossley's own law Kδⁿ(1 + αδ̇) (`damping_factor`, no impact
/// velocity latched) is balanced like any memoryless law: a Jeffcott rotor
/// with unequal support stiffnesses in the ring touches it twice a
/// revolution at 155 rad/s (37.5 % of the period in contact, δ̇ ≠ 0 there,
/// so the damping works; the transient's spectrum has only harmonics of
/// the spin: a period-1 orbit). The HB orbit at
/// H = 25 against the last period of a long transient run (second method;
/// `hb::transient_start`, 3000 revolutions, DOPRI5 rtol 1e-10): both the
/// flow's period-1 orbit, they differ by the balance's truncation, which
/// the H = 25 → 40 change measures; the bound is ten times that. And α
/// matters: the orbit with α = 0 (Hertz) is farther from it than that
/// bound by orders of magnitude.
#[test]
fn hunt_crossley_with_a_damping_factor_is_balanced() {
    let model = |alpha: f64| {
        whirl::model::Model::from_toml_str(
            &format!(
                r#"
[[body]]
name = "disc"
mass = 2.0
ky = 8.0e4
kz = 3.0e4
cy = 120.0
cz = 120.0

[[unbalance]]
body = "disc"
magnitude = 1.5e-4

[[contact]]
name = "ring"
body = "disc"
geometry = "annular"
clearance = 1.0e-4
law = "hunt_crossley"
stiffness = 2.0e8
damping_factor = {alpha}

[speed]
rad_s = 155.0

[solver]
method = "dopri5"
t_end = 1.0
rtol = 1e-10
atol = 1e-14
"#
            ),
            "hunt.toml",
        )
        .unwrap()
    };
    let at = |alpha: f64, h: usize| {
        let m = model(alpha);
        let sys = whirl::build_system(&m).unwrap();
        let settings = HbSettings {
            harmonics: h,
            ..HbSettings::default()
        };
        let mut set = ContinuationSettings::new((0.0, 0.0));
        (set.max_points, set.stability) = (1, false);
        let mb = whirl::solve::hb::model_branch(
            &m,
            "speed.rad_s",
            (155.0, 156.0),
            settings,
            set,
            Some(3000.0),
        )
        .unwrap();
        let first = &mb.branch.points[0];
        let parts = whirl::solve::problem::SteadyParts::from_model(&m, &sys).unwrap();
        let p = HbProblem::new(
            &sys,
            parts.elements,
            parts.loads,
            settings,
            Parameter::Speed,
        )
        .unwrap();
        let z0 = whirl::solve::hb::transient_start(&m, &p, "speed.rad_s", 155.0, 3000.0).unwrap();
        (first.z.clone(), z0, first.iterations)
    };
    let (z25, tr25, it) = at(20.0, 25);
    let (z40, _, _) = at(20.0, 40);
    let (z0a, _, _) = at(0.0, 25);
    let norm = z25.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let dist = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / norm
    };
    let truncation = dist(&z25, &z40[..z25.len()]);
    let to_run = dist(&z25, &tr25);
    let alpha_effect = dist(&z25, &z0a);
    eprintln!("Newton {it}; H 25 vs 40: {truncation:.2e}; HB vs run: {to_run:.2e}; α = 20 vs 0: {alpha_effect:.2e}");
    assert!(to_run <= 10.0 * truncation.max(1e-9), "{to_run:.2e}");
    assert!(alpha_effect > 100.0 * to_run, "{alpha_effect:.2e}");
}
