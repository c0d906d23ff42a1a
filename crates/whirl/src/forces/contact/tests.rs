//! Tests of the contact element.
//!
//! Jacobians against finite differences, the blade geometry, friction
//! directions, impact latching, paper 004's law, the augmented Lagrangian.

use super::*;
use crate::forces::{ElementOutput, ElementState, ForceElement};

/// Central differences of every Jacobian entry. With a spin DOF (the
/// last local one, [`Contact::on_spin`]) the state's φ, Ω are that
/// DOF's value and rate, as the integrators pass them, so its column is
/// checked too; otherwise φ = 0 and Ω = `omega`.
pub(super) fn fd_check(c: &Contact, q: &[f64], v: &[f64], omega: f64) {
    fd_check_steps(c, q, v, omega, (1e-9, 1e-6));
}

/// [`fd_check`] with the difference steps (displacement m, velocity
/// m/s or rad/s) given.
fn fd_check_steps(c: &Contact, q: &[f64], v: &[f64], omega: f64, (h, hv): (f64, f64)) {
    let m = q.len();
    let eval = |q: &[f64], v: &[f64]| {
        let (mut f, mut jq, mut jv) = (vec![0.0; m], vec![0.0; m * m], vec![0.0; m * m]);
        let (phi, omega) = if c.spin {
            (q[m - 1], v[m - 1])
        } else {
            (0.0, omega)
        };
        c.eval(
            &ElementState {
                t: 0.0,
                phi,
                omega,
                q,
                v,
            },
            &mut ElementOutput {
                f: &mut f,
                dfdq: &mut jq,
                dfdv: &mut jv,
            },
        );
        (f, jq, jv)
    };
    let (f0, jq, jv) = eval(q, v);
    assert!(f0.iter().any(|x| *x != 0.0), "must be in contact");
    let jq_max = jq.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let jv_max = jv.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    for k in 0..m {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[k] += h;
        qm[k] -= h;
        let (fp, fm) = (eval(&qp, v).0, eval(&qm, v).0);
        let (mut vp, mut vm) = (v.to_vec(), v.to_vec());
        vp[k] += hv;
        vm[k] -= hv;
        let (gp, gm) = (eval(q, &vp).0, eval(q, &vm).0);
        for i in 0..m {
            let nq = (fp[i] - fm[i]) / (2.0 * h);
            let nv = (gp[i] - gm[i]) / (2.0 * hv);
            // central differences: truncation ~ (h/δ)² ≈ 1e-8 and
            // round-off ε|f|/h ≈ 2e-4 N/m, far below 1e-6 of the largest entry
            assert!(
                (jq[i * m + k] - nq).abs() <= 1e-6 * jq_max,
                "{:?} ∂f{i}/∂q{k}: {} vs {nq}",
                c.geometry,
                jq[i * m + k]
            );
            assert!(
                (jv[i * m + k] - nv).abs() <= 1e-6 * jv_max.max(1e-3),
                "{:?} ∂f{i}/∂v{k}: {} vs {nv}",
                c.geometry,
                jv[i * m + k]
            );
        }
    }
}

#[test]
fn jacobians_match_finite_differences() {
    let laws = [
        NormalLaw::Penalty {
            k: 8e7,
            c: 200.0,
            mode: DampingMode::Floor,
        },
        NormalLaw::Hertz { k: 5e9, n: 1.5 },
    ];
    let geoms = [
        Geometry::Annular { clearance: 1e-4 },
        Geometry::Stops {
            stops: vec![(0.3, 1e-4), (2.0, 1.2e-4)],
        },
        Geometry::Pins {
            pins: vec![(0.5, 1e-4)],
            radius: 0.02,
        },
        // blade 0 at angle 0 (φ = 0) in the taper of a reduced-gap zone
        // (|0 − 15°| between γ/2 and γ): the gap's slope and the
        // turning part of the penetration rate enter the Jacobians
        Geometry::blades(
            3,
            1e-4,
            vec![crate::model::GapZone {
                location_deg: 15.0,
                range_deg: 20.0,
                depth: 2e-5,
            }],
        ),
    ];
    for law in laws {
        for geom in geoms.clone() {
            for stator in [None, Some([2, 3]), Some([2, usize::MAX])] {
                for fr in [
                    Friction::Tanh {
                        mu: 0.3,
                        velocity: 0.05,
                    },
                    Friction::Linear {
                        mu: 0.2,
                        velocity: 10.0,
                    },
                    // k_t |z| ≈ 1e5 × 1e-4 ≪ μN = 240 N (penalty): sticking
                    Friction::StickSlip {
                        mu: 0.3,
                        stiffness: 1e5,
                    },
                    // k_t |z| ≈ 1e9 × 1e-4 ≫ μN: slipping
                    Friction::StickSlip {
                        mu: 0.3,
                        stiffness: 1e9,
                    },
                    // paper 004's law: T(N) only (the spin is imposed here)
                    Friction::SpinCoulomb { mu: 0.4 },
                    Friction::SpinTanh {
                        mu: 0.25,
                        velocity: 0.2,
                    },
                ] {
                    // Some([2, MAX]): a pin stator (one axial DOF along 0.8, 0.6)
                    let pin = stator.is_some_and(|s| s[1] == usize::MAX);
                    let mut c = Contact::new(
                        "c",
                        [0, 1],
                        stator.filter(|_| !pin),
                        geom.clone(),
                        law,
                        fr,
                        0.02,
                    );
                    if pin {
                        c = c.on_pin(2, [0.8, 0.6]);
                    }
                    c.speed_ratio = 1.0;
                    c.impact = vec![0.2; c.geometry.points()];
                    // stick–slip: a step since the last commit, a stick
                    // spring already deflected
                    c.d_commit = [0.9e-4, 0.4e-4];
                    c.phi_commit = -0.003;
                    c.stick = vec![1e-7; c.geometry.points()];
                    // rotor pushed into the first point's direction
                    let th: f64 = match &geom {
                        Geometry::Annular { .. } => 0.7,
                        Geometry::Stops { stops } => stops[0].0,
                        Geometry::Pins { pins, .. } => pins[0].0,
                        Geometry::Blades { .. } => 0.0,
                    };
                    let r = 1.1e-4;
                    let mut q = vec![r * th.cos(), r * th.sin()];
                    let mut v = vec![0.03, -0.02];
                    if pin {
                        q.push(-1.5e-6);
                        v.push(0.007);
                    } else if stator.is_some() {
                        q.extend([1e-6, -2e-6]);
                        v.extend([0.01, 0.004]);
                    }
                    fd_check(&c, &q, &v, 3.0);
                    // on a drive's spin DOF (φ = 1e-3 rad since the
                    // commit at −3e-3: rRΔφ = 8e-5 m in the stick
                    // deflection; φ̇ = 3 rad/s in v_rel): its row and column
                    let mut c = c.clone();
                    c = c.on_spin(9);
                    q.push(1e-3);
                    v.push(3.0);
                    fd_check(&c, &q, &v, 3.0);
                }
            }
        }
    }
}

/// Issue 22, item 13: the tanh laws' Jacobians where Newton failed —
/// paper 004's dry guide (Lankarani–Nikravesh K = 3.457e11 N/m^1.5,
/// e = 0.85, μ = 0.56, R = 0.05 m, v_s = 1 mm/s) on a drive's spin, the
/// sliding speed at and around its zero crossing (v_rel = 0, ±v_s/2,
/// ±2v_s). Central differences with steps of 1e-4 v_s (velocity) and
/// 1e-10 m: truncation (h/v_s)²/3 ≈ 3e-9 of the tanh slope, round-off
/// ε|f|/h ≈ 1e-5 N/(m/s) against entries of ~1e6: both far below the
/// check's 1e-6 of the largest entry.
#[test]
fn tanh_jacobians_match_finite_differences_at_the_zero_crossing() {
    let (c, r_disc, vs) = (0.5e-3, 0.05, 1e-3);
    let law = NormalLaw::LankaraniNikravesh {
        k: 3.4572623e11,
        n: 1.5,
        e: 0.85,
    };
    let th: f64 = 2.2;
    let (n, t) = ([th.cos(), th.sin()], [-th.sin(), th.cos()]);
    let r = c + 6e-6; // the rub's ~6 µm penetration
    for fr in [
        Friction::Tanh {
            mu: 0.56,
            velocity: vs,
        },
        Friction::SpinTanh {
            mu: 0.56,
            velocity: vs,
        },
    ] {
        for off in [0.0, 0.5 * vs, -0.5 * vs, 2.0 * vs, -2.0 * vs] {
            let mut el = Contact::new(
                "guide",
                [0, 1],
                None,
                Geometry::Annular { clearance: c },
                law,
                fr,
                r_disc,
            )
            .on_spin(2);
            el.speed_ratio = 1.0;
            el.impact = vec![0.05];
            // rolling backward whirl: the rim's R·Ω against the orbit's
            // tangential speed; a small normal rate too
            let (omega, vt, vn) = match fr {
                // v_rel = RΩ + tᵀḋ = off
                Friction::Tanh { .. } => (20.0, -20.0 * r_disc + off, 1e-4),
                // v_rel = RΩ = off (the spin itself at zero)
                _ => (off / r_disc, -0.3, 1e-4),
            };
            let q = [r * n[0], r * n[1], 0.7];
            let v = [vt * t[0] + vn * n[0], vt * t[1] + vn * n[1], omega];
            fd_check_steps(&el, &q, &v, omega, (1e-10, 1e-4 * vs));
        }
    }
}

#[test]
fn blade_gap_follows_paper_002_eq_2_and_the_blades_turn_with_the_rotor() {
    use crate::model::GapZone;
    let z = GapZone {
        location_deg: 45.0,
        range_deg: 20.0,
        depth: 3e-3,
    };
    let d = |deg: f64| z.reduction(deg.to_radians()).0;
    // segment 1: the full depth within ±γ/2 (also across the 2π wrap)
    assert_eq!(d(45.0), 3e-3);
    assert_eq!(d(54.9), 3e-3);
    assert_eq!(d(45.0 + 360.0), 3e-3);
    // segment 2: δ_max (0.5 − 0.5 cos(2π(θ − φ)/γ)); at |θ − φ| = 3γ/4 the
    // cosine of 3π/2 vanishes: half the depth
    assert!((d(60.0) - 1.5e-3).abs() < 1e-15);
    assert!((d(30.0) - 1.5e-3).abs() < 1e-15);
    // segment 3: none beyond γ
    assert_eq!(d(65.1), 0.0);
    assert_eq!(d(-135.0), 0.0);
    // continuous at γ/2 and γ
    assert!((d(55.0 + 1e-9) - 3e-3).abs() < 1e-12);
    assert!(d(65.0 - 1e-9).abs() < 1e-12);
    // blade i of N at φ + 2π i/N: with the disc displaced by r along
    // 90°, the blade pointing at 90° penetrates r − δ0, the others less
    let g = Geometry::blades(4, 1e-3, vec![]);
    let rot = [0.0, 1.0]; // φ = π/2
    let (delta, n, _, _) = g.point(0, [0.0, 1.2e-3], rot);
    assert!((delta - 0.2e-3).abs() < 1e-15 && (n[1] - 1.0).abs() < 1e-15);
    let (delta2, _, _, _) = g.point(2, [0.0, 1.2e-3], rot);
    assert!((delta2 + 2.2e-3).abs() < 1e-15);
}

#[test]
fn friction_opposes_the_surface_velocity_in_all_quadrants_and_both_spins() {
    // a rotor held in contact at angle θ, not moving laterally, spinning
    // at ±Ω: friction tangent to the stator, opposite to the surface
    // velocity Ω R t, of magnitude μN (tanh saturated)
    let (mu, k, c) = (0.3, 1e7, 1e-4);
    let frictions = [
        Friction::Tanh { mu, velocity: 1e-6 },
        Friction::StickSlip { mu, stiffness: k },
        Friction::SpinCoulomb { mu },
        Friction::SpinTanh { mu, velocity: 1e-6 },
    ];
    for (th_deg, w, fr) in [20.0f64, 110.0, 200.0, 290.0]
        .into_iter()
        .flat_map(|a| [100.0, -100.0].map(|w| (a, w)))
        .flat_map(|(a, w)| frictions.map(|f| (a, w, f)))
    {
        let th = th_deg.to_radians();
        let mut el = Contact::new(
            "c",
            [0, 1],
            None,
            Geometry::Annular { clearance: c },
            NormalLaw::Penalty {
                k,
                c: 0.0,
                mode: DampingMode::Floor,
            },
            fr,
            0.05,
        );
        let r = c + 1e-5;
        let q = [r * th.cos(), r * th.sin()];
        // stick–slip: committed one 1e-5 s step earlier at the same
        // place; the surface slid Ω R 1e-5 s since
        el.d_commit = q;
        el.phi_commit = -w * 1e-5;
        let (mut f, mut jq, mut jv) = ([0.0; 2], [0.0; 4], [0.0; 4]);
        el.eval(
            &ElementState {
                t: 0.0,
                phi: 0.0,
                omega: w,
                q: &q,
                v: &[0.0, 0.0],
            },
            &mut ElementOutput {
                f: &mut f,
                dfdq: &mut jq,
                dfdv: &mut jv,
            },
        );
        let n = [th.cos(), th.sin()];
        let t = [-n[1], n[0]];
        let normal = k * 1e-5;
        let fn_ = f[0] * n[0] + f[1] * n[1];
        let ft = f[0] * t[0] + f[1] * t[1];
        assert!((fn_ + normal).abs() < 1e-9 * normal, "normal {fn_}");
        // surface velocity w R t: friction along −sign(w) t, |μN|
        assert!(
            (ft + w.signum() * mu * normal).abs() < 1e-9 * normal,
            "θ {th_deg} Ω {w} {fr:?}: {ft}"
        );
    }
}

mod impact_latch_tests {
    use super::*;

    #[test]
    fn every_impact_latches_its_own_approach_velocity() {
        // a Lankarani–Nikravesh ring: close at 0.2 m/s, open, close at
        // 0.05 m/s — the second impact's damping must use 0.05 m/s
        let mut c = Contact::new(
            "c",
            [0, 1],
            None,
            Geometry::Annular { clearance: 1e-4 },
            NormalLaw::LankaraniNikravesh {
                k: 1e10,
                n: 1.5,
                e: 0.8,
            },
            Friction::None,
            0.05,
        );
        let mut commit = |y: f64, vy: f64| {
            c.commit(&ElementState {
                t: 0.0,
                phi: 0.0,
                omega: 0.0,
                q: &[y, 0.0],
                v: &[vy, 0.0],
            });
            c.impact[0]
        };
        assert_eq!(commit(1.01e-4, 0.2), 0.2);
        assert_eq!(commit(1.02e-4, 0.1), 0.2, "held while closed");
        assert_eq!(commit(0.9e-4, -0.1), 0.0, "forgotten when open");
        assert_eq!(commit(1.01e-4, 0.05), 0.05, "the second impact's own");
    }
}

mod spin_law_tests {
    use super::*;

    /// Friction force along t on a rotor held in contact at 30° with lateral
    /// velocity `vt` along t, spinning at Ω = 100 rad/s (R = 0.05 m).
    fn tangential(fr: Friction, vt: f64) -> f64 {
        let (k, c) = (1e7, 1e-4);
        let el = Contact::new(
            "c",
            [0, 1],
            None,
            Geometry::Annular { clearance: c },
            NormalLaw::Penalty {
                k,
                c: 0.0,
                mode: DampingMode::Floor,
            },
            fr,
            0.05,
        );
        let th = 30f64.to_radians();
        let (n, t) = ([th.cos(), th.sin()], [-th.sin(), th.cos()]);
        let q = [(c + 1e-5) * n[0], (c + 1e-5) * n[1]];
        let mut f = [0.0; 2];
        el.eval(
            &ElementState {
                t: 0.0,
                phi: 0.0,
                omega: 100.0,
                q: &q,
                v: &[vt * t[0], vt * t[1]],
            },
            &mut ElementOutput {
                f: &mut f,
                dfdq: &mut [],
                dfdv: &mut [],
            },
        );
        f[0] * t[0] + f[1] * t[1]
    }

    #[test]
    fn paper004_law_ignores_the_lateral_sliding_of_the_contact_point() {
        // the contact point slides at ΩR + v_t = 5 − 10 = −5 m/s: the
        // sliding-velocity law reverses its friction, eqs. 17–18 keep the
        // spin's direction (μN = 0.3 × 100 N)
        let mu = 0.3;
        let sliding = tangential(Friction::Tanh { mu, velocity: 1e-6 }, -10.0);
        let paper = tangential(Friction::SpinCoulomb { mu }, -10.0);
        let regularised = tangential(Friction::SpinTanh { mu, velocity: 1e-6 }, -10.0);
        assert!((sliding - 30.0).abs() < 1e-9, "{sliding}");
        assert!((paper + 30.0).abs() < 1e-9, "{paper}");
        assert!((regularised + 30.0).abs() < 1e-9, "{regularised}");
    }
}

mod augmented_tests {
    use super::*;

    fn ring(tol: f64) -> Contact {
        Contact::new(
            "al",
            [0, 1],
            Some([2, 3]),
            Geometry::Annular { clearance: 1e-3 },
            NormalLaw::AugmentedLagrangian {
                k: 1e7,
                tol,
                e: 0.0,
            },
            Friction::Tanh {
                mu: 0.2,
                velocity: 1e-3,
            },
            0.05,
        )
    }

    fn state<'a>(q: &'a [f64], v: &'a [f64]) -> ElementState<'a> {
        ElementState {
            t: 0.0,
            phi: 0.0,
            omega: 100.0,
            q,
            v,
        }
    }

    fn normal(c: &Contact, q: &[f64], v: &[f64]) -> f64 {
        let mut out = vec![0.0; c.output_names().len()];
        c.outputs(&state(q, v), &mut out);
        out[0]
    }

    #[test]
    fn uzawa_then_secant_reach_the_tolerance_on_a_linear_spring() {
        // the rotor node held by a linear spring k_s against a rigid ring
        // (stator fixed at 0): pushed by P, the penetration at multiplier λ is
        // δ(λ) = (P − k_s c − λ)/(k_s + ε) — linear, so after one Uzawa
        // round the secant root is exact
        let (ks, p, eps, c) = (4e7, 5e4, 1e7, 1e-3);
        let mut el = ring(1e-12);
        let delta = |lam: f64| (p - ks * c - lam) / (ks + eps);
        let v = [0.0; 4];
        let mut lam = 0.0;
        for round in 0..3 {
            let d = delta(lam);
            let q = [c + d, 0.0, 0.0, 0.0];
            let changed = el.augment(&state(&q, &v), round);
            let new = el.multiplier[0];
            match round {
                // Uzawa: λ + εδ
                0 => assert!((new - (lam + eps * d)).abs() <= 1e-9 * new),
                // the exact root λ* = P − k_s c: δ(λ*) = 0
                1 => assert!((new - (p - ks * c)).abs() <= 1e-9 * new, "{new}"),
                // within tolerance: nothing changes
                _ => assert_eq!(changed, 0),
            }
            lam = new;
        }
        // the force at the converged state is λ* (δ = 0): all of P − k_s c
        let q = [c + delta(lam), 0.0, 0.0, 0.0];
        let f = normal(&el, &q, &v);
        assert!((f - (p - ks * c)).abs() <= 1e-6 * f, "{f}");
    }

    #[test]
    fn an_opened_point_forgets_its_multiplier_and_jacobians_hold_with_one() {
        let mut el = ring(1e-9);
        let v = [0.01, -0.02, 0.003, 0.0];
        let q = [1.002e-3, 2e-5, 1e-6, -2e-6];
        el.augment(&state(&q, &v), 0);
        assert!(el.multiplier[0] > 0.0);
        // with λ > 0 the force is ⟨λ + εδ⟩: still closed slightly inside
        // the clearance, and its Jacobians match finite differences there
        let lam = el.multiplier[0];
        let inside = [1e-3 - 0.5 * lam / 1e7, 0.0, 0.0, 0.0];
        assert!(normal(&el, &inside, &v) > 0.0);
        super::fd_check(&el, &[1.0015e-3, 1e-5, 1e-6, -2e-6], &v, 100.0);
        // pulled away beyond λ/ε: open, and the update resets λ
        let away = [1e-3 - 2.0 * lam / 1e7, 0.0, 0.0, 0.0];
        assert_eq!(normal(&el, &away, &v), 0.0);
        el.augment(&state(&away, &v), 1);
        assert_eq!(el.multiplier[0], 0.0);
    }

    #[test]
    fn active_rows_are_the_penetration_gradient() {
        let el = ring(1e-9);
        let (v, q) = ([0.0; 4], [1.0e-3, 0.9e-3, 0.1e-3, 0.1e-3]);
        let mut rows = [0.0; 4];
        assert_eq!(el.active_rows(&state(&q, &v), &mut rows), 1);
        // δ = |d| − c, d = rotor − stator: ∂δ/∂q = (n, −n)
        let d = [0.9e-3, 0.8e-3];
        let r = f64::hypot(d[0], d[1]);
        let n = [d[0] / r, d[1] / r];
        for (a, b) in rows.iter().zip([n[0], n[1], -n[0], -n[1]]) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}
