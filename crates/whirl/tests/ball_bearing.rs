//! Ball bearings with radial clearance (issue 9, paper 003).

use crate::common::{self, assert_case};

/// Paper 003 eq. 3: a balanced rigid rotor on one bearing under a
/// constant load vibrates at N_b r/(R + r) × the shaft speed (5.504× for
/// S1/S2, 4.857× for S3/S4) and its harmonics.
#[test]
fn balanced_rotor_vibrates_at_the_varying_compliance_frequency() {
    assert_case("varying_compliance");
}

/// A 10 kg body hanging in a bearing with clearance (S1's geometry, r₀ =
/// 10 µm, so K alone is singular: the body floats until it touches the
/// balls): the static equilibrium found by the pseudo-transient Newton
/// iteration is the root of W = Σ C_b (y cos θ_j − r₀)^{3/2} H(·) (−cos θ_j)
/// (y < 0: the balls below carry the weight) found by bisection, and the
/// tangent it returns is that sum's slope.
#[test]
fn static_equilibrium_on_a_ball_bearing_with_clearance_is_the_hertz_sums_root() {
    let src = r#"
[[body]]
name = "rotor"
mass = 10.0

[[ball_bearing]]
name = "S1"
a = { body = "rotor" }
balls = 13
outer_race_radius = 0.0395
inner_race_radius = 0.029
contact_stiffness = 12.4e9
clearance = 10e-6

[gravity]
y = -9.81
"#;
    let m = whirl::model::Model::from_toml_str(src, "test.toml").unwrap();
    let sys = whirl::build_system(&m).unwrap();
    let balls = whirl::solve::problem::ball_bearing_elements(&m, &sys).unwrap();
    let eq = whirl::solve::statics::static_equilibrium(&sys, &balls).unwrap();
    let (cb, r0, w) = (12.4e9, 10e-6, 10.0 * 9.81);
    // ball j at 2π j/13 from +y (cage angle 0 at rest)
    let sum = |y: f64, slope: bool| -> f64 {
        (0..13)
            .map(|j| {
                let c = (std::f64::consts::TAU * j as f64 / 13.0).cos();
                let d = y * c - r0;
                if d <= 0.0 {
                    0.0
                } else if slope {
                    1.5 * cb * d.sqrt() * c * c
                } else {
                    -cb * d.powf(1.5) * c
                }
            })
            .sum()
    };
    // the upward force of the balls rises as y falls below −r₀
    let (mut lo, mut hi) = (-1e-3, -r0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if sum(mid, false) > w {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let y = 0.5 * (lo + hi);
    let x = &eq.statics.displacement;
    // Newton converges to round-off; the bisection to 2⁻²⁰⁰: 1e-9 relative
    assert!(common::rel(x[0], y) < 1e-9, "{} vs {y}", x[0]);
    assert!(
        x[1].abs() < 1e-9 * y.abs(),
        "symmetric set: no z drift, {}",
        x[1]
    );
    let k = sum(y, true);
    assert!(
        common::rel(eq.tangent.get(0, 0), k) < 1e-9,
        "{} vs {k}",
        eq.tangent.get(0, 0)
    );
    assert!(eq.iterations > 1);
}

/// Paper 003's aero-engine trends on the reconstructed engine (three
/// 71-speed sweeps): balls loaded at a time fall with the clearance, the
/// casing acceleration jumps at 50 µm, periodic motion goes with a
/// continuously loaded outer ring.
#[test]
fn engine_sweeps_show_paper003s_clearance_trends() {
    assert_case("paper003_engine");
}

/// The engine (three rotors, a casing, eight ring and housing bodies,
/// couplings, mounts, four ball bearings: 256 DOFs) keeps a narrow band:
/// the banded layout of M + K with the ball bearings' DOF blocks (what the
/// Newmark factor stores) has a half-bandwidth of a few dozen, not n.
#[test]
fn engine_assembly_keeps_a_narrow_band() {
    let m =
        whirl::model::Model::from_file(&common::example("aero_engine/clearance_30.toml")).unwrap();
    let sys = whirl::build_system(&m).unwrap();
    let balls = whirl::solve::problem::ball_bearing_elements(&m, &sys).unwrap();
    let n = sys.n();
    let mut pattern: Vec<(usize, usize)> = sys
        .m
        .entries
        .iter()
        .chain(&sys.k.entries)
        .map(|e| (e.0, e.1))
        .collect();
    for b in &balls {
        for &i in b.dofs() {
            for &j in b.dofs() {
                pattern.push((i, j));
            }
        }
    }
    pattern.extend((0..n).map(|i| (i, i)));
    let layout = whirl::linalg::BandedLayout::for_pattern(n, &pattern);
    eprintln!("engine: n = {n}, kl = {}, ku = {}", layout.kl, layout.ku);
    assert_eq!(n, 256);
    // dense storage would be n = 256 wide; the reordered band stays under
    // a fifth of it (it is what keeps a Newmark step at ~18 µs)
    assert!(
        layout.kl.max(layout.ku) < n / 5,
        "kl {} ku {}",
        layout.kl,
        layout.ku
    );
}

/// In the whole engine (zero clearance), the static equilibrium gives each
/// ball set its share of the weight, and the set's vertical tangent is the
/// closed form of the Hertz sum for that load: x = (W/(C_b S))^{2/3},
/// k = (3/2) W/x, S = Σ_{cos ψ_j > 0} cos^{5/2} ψ_j with ψ_j the balls'
/// angles from the load's direction (examples/aero_engine/hertz_tangent.py
/// computes the same for docs/aero_engine.md §4).
#[test]
fn engine_ball_sets_take_the_hertz_tangent_of_their_static_load() {
    let m =
        whirl::model::Model::from_file(&common::example("aero_engine/clearance_0.toml")).unwrap();
    let sys = whirl::build_system(&m).unwrap();
    let balls = whirl::solve::problem::ball_bearing_elements(&m, &sys).unwrap();
    let eq = whirl::solve::statics::static_equilibrium(&sys, &balls).unwrap();
    let x = &eq.statics.displacement;
    for (i, b) in balls.iter().enumerate() {
        let spec = &m.ball_bearings[i];
        let q: Vec<f64> = b.dofs().iter().map(|&d| x[d]).collect();
        let mut out = vec![0.0; b.output_names().len()];
        b.outputs(
            &whirl::forces::ElementState {
                t: 0.0,
                phi: 0.0,
                omega: 0.0,
                q: &q,
                v: &vec![0.0; q.len()],
            },
            &mut out,
        );
        // the force on the inner ring: vertical (the engine is symmetric in z)
        let w = out[0];
        assert!(out[1].abs() < 1e-9 * w.abs(), "{}: {out:?}", b.name());
        // the load pushes the ring along −sign(w)·y onto the balls there
        let load_dir = if w > 0.0 { std::f64::consts::PI } else { 0.0 };
        let s: f64 = (0..spec.balls)
            .map(|j| (std::f64::consts::TAU * j as f64 / spec.balls as f64 - load_dir).cos())
            .filter(|c| *c > 0.0)
            .map(|c| c.powf(2.5))
            .sum();
        let defl = (w.abs() / (spec.contact_stiffness * s)).powf(2.0 / 3.0);
        let k = 1.5 * w.abs() / defl;
        let (dy, _) = (b.dofs()[0], b.dofs()[1]);
        let kyy = eq.tangent.get(dy, dy);
        // the equilibrium is converged to 1e-9 of the weight: 1e-6 is loose
        assert!(
            common::rel(kyy, k) < 1e-6,
            "{}: {kyy} vs {k} (W = {w})",
            b.name()
        );
    }
}
