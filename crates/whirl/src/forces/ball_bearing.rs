//! Rolling-element bearing with radial clearance (paper 003 eq. 2, after
//! Harsha and Sinou): N_b balls (or rollers) between an inner ring on a
//! rotor node and an outer ring (a body, another rotor's node, or ground).
//!
//! With d = u_a − u_b the inner ring's lateral displacement relative to the
//! outer ring (y, z), ball j sits at the angle
//!
//! θ_j = κ φ + θ₀ + 2π (j − 1)/N_b,   κ = (s_in r + s_out R)/(R + r),
//!
//! where φ is the reference rotor's spin angle, s_in, s_out the speed
//! ratios of the inner and outer rings (s_out = 0 for a fixed outer race,
//! which gives paper 003's ω_cage = ω r/(R + r)), R the outer and r the
//! inner raceway radius. Its deformation and load are
//!
//! δ_j = d_y cos θ_j + d_z sin θ_j − r₀,   Q_j = C_b δ_j^n H(δ_j),
//!
//! with n = 3/2 for balls and 10/9 for rollers, and the bearing pushes the
//! inner ring back with f_a = −Σ Q_j (cos θ_j, sin θ_j) (the outer ring gets
//! −f_a). Its Jacobian is ∂f_a/∂d = −Σ n C_b δ_j^{n−1} H(δ_j) e_j e_jᵀ.
//! The law is C¹ at δ_j = 0 for n > 1, so the integrators need no event
//! there; an optional smoothing length ε replaces δ_j by
//! δ⁺ = (δ_j + √(δ_j² + ε²))/2 (C^∞, every ball then carries a small load
//! C_b (ε/2)^n at δ_j = 0) for a smoother Newton iteration.
//!
//! The balls pass a fixed direction at the varying-compliance frequency
//! f_vc = N_b |κ − s_out| f_ref (paper 003 eq. 3: B_N = N_b r/(R + r) times
//! the shaft frequency when the outer race is fixed). The force is
//! conservative (potential Σ C_b δ_j^{n+1}/(n + 1) at a frozen cage angle),
//! so the energy balance books it as element work.

use super::{ElementOutput, ElementState, ForceElement, LateralEnds};
pub use crate::model::Raceways;
use crate::model::BALL_BEARING_OUTPUTS;

/// A ball (or roller) bearing with radial clearance between two points.
#[derive(Debug, Clone, PartialEq)]
pub struct BallBearing {
    name: String,
    /// Inner ring a, outer ring b.
    ends: LateralEnds,
    /// Number of rolling elements N_b.
    pub balls: usize,
    /// Contact stiffness C_b, N/m^n.
    pub stiffness: f64,
    /// Load–deflection exponent n (3/2 balls, 10/9 rollers).
    pub exponent: f64,
    /// Radial clearance r₀, m (negative: preload).
    pub clearance: f64,
    /// Cage angle per radian of the reference spin, κ.
    pub cage_ratio: f64,
    /// Cage angle of ball 1 at φ = 0, rad.
    pub cage_angle: f64,
    /// Smoothing length ε of the contact transition, m (0 = the exact law).
    pub smoothing: f64,
}

impl BallBearing {
    /// Bearing between the inner ring a and the outer ring b, each given
    /// as (y, z) DOFs, `None` where the end is held by ground.
    /// `law` = (C_b N/m^n, exponent n, clearance r₀ m).
    pub fn new(
        name: &str,
        a: [Option<usize>; 2],
        b: [Option<usize>; 2],
        balls: usize,
        law: (f64, f64, f64),
        raceways: Raceways,
    ) -> BallBearing {
        BallBearing {
            name: name.into(),
            ends: LateralEnds::new(a, b),
            balls,
            stiffness: law.0,
            exponent: law.1,
            clearance: law.2,
            cage_ratio: raceways.cage_ratio(),
            cage_angle: 0.0,
            smoothing: 0.0,
        }
    }

    /// Start the cage with ball 1 at `angle` (rad) from +y towards +z.
    pub fn with_cage_angle(mut self, angle: f64) -> BallBearing {
        self.cage_angle = angle;
        self
    }

    /// Smooth the contact transition over the length ε (m).
    pub fn with_smoothing(mut self, eps: f64) -> BallBearing {
        self.smoothing = eps;
        self
    }

    /// Angle of ball j (0-based) at the spin angle φ, rad.
    #[inline]
    pub fn ball_angle(&self, j: usize, phi: f64) -> f64 {
        self.cage_ratio * phi
            + self.cage_angle
            + std::f64::consts::TAU * j as f64 / self.balls as f64
    }

    /// Load Q and its slope dQ/dδ of a ball at the deformation δ (m).
    #[inline]
    pub fn ball_law(&self, delta: f64) -> (f64, f64) {
        let (cb, n) = (self.stiffness, self.exponent);
        if self.smoothing > 0.0 {
            let root = (delta * delta + self.smoothing * self.smoothing).sqrt();
            let dp = 0.5 * (delta + root);
            let ddp = 0.5 * (1.0 + delta / root);
            let p = dp.powf(n - 1.0);
            return (cb * p * dp, cb * n * p * ddp);
        }
        if delta <= 0.0 {
            return (0.0, 0.0);
        }
        // n = 3/2 (balls) is the common case: √ instead of powf
        let p = if n == 1.5 {
            delta.sqrt()
        } else {
            delta.powf(n - 1.0)
        };
        (cb * p * delta, cb * n * p)
    }

    /// Loads of the balls (N, one per ball, into `q`) at a relative
    /// displacement d and spin angle φ.
    pub fn ball_loads(&self, d: [f64; 2], phi: f64, q: &mut [f64]) {
        for (j, qj) in q.iter_mut().enumerate().take(self.balls) {
            let (s, c) = self.ball_angle(j, phi).sin_cos();
            *qj = self.ball_law(d[0] * c + d[1] * s - self.clearance).0;
        }
    }

    /// Force on the inner ring and its 2×2 stiffness −∂f/∂d (row-major)
    /// at a relative displacement d and spin angle φ.
    pub fn force(&self, d: [f64; 2], phi: f64) -> ([f64; 2], [f64; 4]) {
        let mut f = [0.0; 2];
        let mut k = [0.0; 4];
        // rotate the first ball's direction by the pitch 2π/N_b each time
        // instead of one sin_cos per ball
        let (mut s, mut c) = (self.cage_ratio * phi + self.cage_angle).sin_cos();
        let (sp, cp) = (std::f64::consts::TAU / self.balls as f64).sin_cos();
        for _ in 0..self.balls {
            let (q, dq) = self.ball_law(d[0] * c + d[1] * s - self.clearance);
            if q != 0.0 || dq != 0.0 {
                f[0] -= q * c;
                f[1] -= q * s;
                k[0] += dq * c * c;
                k[1] += dq * c * s;
                k[3] += dq * s * s;
            }
            (s, c) = (s * cp + c * sp, c * cp - s * sp);
        }
        k[2] = k[1];
        (f, k)
    }
}

impl ForceElement for BallBearing {
    fn name(&self) -> &str {
        &self.name
    }
    fn dofs(&self) -> &[usize] {
        &self.ends.dofs
    }
    fn needs_commit(&self) -> bool {
        false
    }
    fn eval(&self, s: &ElementState<'_>, out: &mut ElementOutput<'_>) {
        let (fa, k) = self.force(self.ends.relative(s.q), s.phi);
        self.ends.scatter(fa, k.map(|x| -x), out);
    }
    fn output_names(&self) -> Vec<String> {
        let mut names: Vec<String> = BALL_BEARING_OUTPUTS
            .iter()
            .map(|o| format!("{}.{o}", self.name))
            .collect();
        names.extend((1..=self.balls).map(|j| format!("{}.ball{j}", self.name)));
        names
    }
    /// Force on the inner ring (y, z; N), number of loaded balls (Q_j > 0;
    /// with smoothing, those with δ_j > 0), ball 1's angle θ₁ wrapped to
    /// [0, 2π) (rad), then the load of each ball Q_j (N).
    fn outputs(&self, s: &ElementState<'_>, out: &mut [f64]) {
        let d = self.ends.relative(s.q);
        let (fa, _) = self.force(d, s.phi);
        out[0] = fa[0];
        out[1] = fa[1];
        self.ball_loads(d, s.phi, &mut out[4..]);
        out[2] = (0..self.balls)
            .filter(|&j| {
                let (sn, c) = self.ball_angle(j, s.phi).sin_cos();
                d[0] * c + d[1] * sn - self.clearance > 0.0
            })
            .count() as f64;
        out[3] = self.ball_angle(0, s.phi).rem_euclid(std::f64::consts::TAU);
    }
    /// Tangent stiffness of the set at a deformation of 10 µm beyond the
    /// clearance on every ball of one half: an estimate for step advice.
    fn periodic_limit(&self, turns: f64) -> Option<String> {
        // the ball set's pattern repeats at the ball-pass angle N_b·r_c·φ
        let pass = self.balls as f64 * self.cage_ratio * turns;
        (!crate::forces::is_whole(pass)).then(|| {
            format!(
                "its balls pass at {:.6} times the spin frequency (the cage ratio times the ball count), not periodic in an orbit of {turns} revolutions",
                self.balls as f64 * self.cage_ratio
            )
        })
    }
    fn max_stiffness(&self) -> f64 {
        let (_, dq) = self.ball_law(1e-5);
        0.5 * self.balls as f64 * dq
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S1: Raceways = Raceways {
        outer_radius: 0.0395,
        inner_radius: 0.029,
        inner_speed_ratio: 1.0,
        outer_speed_ratio: 0.0,
    };

    /// Paper 003 Table 9's S1: 13 balls, C_b = 12.4e9 N/m^1.5, inner ring
    /// on DOFs 0, 1 and the outer ring on 2, 3.
    fn s1(clearance: f64) -> BallBearing {
        BallBearing::new(
            "S1",
            [Some(0), Some(1)],
            [Some(2), Some(3)],
            13,
            (12.4e9, 1.5, clearance),
            S1,
        )
    }

    fn eval(b: &BallBearing, q: &[f64], phi: f64) -> (Vec<f64>, Vec<f64>) {
        let m = b.dofs().len();
        let (mut f, mut jq, mut jv) = (vec![0.0; m], vec![0.0; m * m], vec![0.0; m * m]);
        b.eval(
            &ElementState {
                t: 0.0,
                phi,
                omega: 100.0,
                q,
                v: &vec![0.0; m],
            },
            &mut ElementOutput {
                f: &mut f,
                dfdq: &mut jq,
                dfdv: &mut jv,
            },
        );
        assert!(jv.iter().all(|x| *x == 0.0));
        (f, jq)
    }

    #[test]
    fn cage_speed_and_varying_compliance_order_of_paper_003() {
        // paper 003 eq. 3: B_N = N_b r/(R + r); issue 9 quotes 5.504 and 4.857
        assert!((S1.varying_compliance_order(13) - 13.0 * 29.0 / 68.5).abs() < 1e-12);
        assert!((S1.varying_compliance_order(13) - 5.504).abs() < 5e-4);
        let s3 = Raceways {
            outer_radius: 0.032,
            inner_radius: 0.017,
            ..S1
        };
        assert!((s3.varying_compliance_order(14) - 4.857).abs() < 5e-4);
        // both rings turning at the same speed: the cage turns with them and
        // no ball passes a point of the outer ring
        let locked = Raceways {
            outer_speed_ratio: 1.0,
            ..S1
        };
        assert!((locked.cage_ratio() - 1.0).abs() < 1e-15);
        assert_eq!(locked.varying_compliance_order(13), 0.0);
    }

    #[test]
    fn centred_ring_in_its_clearance_carries_no_load() {
        let b = s1(30e-6);
        for phi in [0.0, 0.3, 2.0] {
            let (f, k) = eval(&b, &[0.0, 0.0, 0.0, 0.0], phi);
            assert!(f.iter().chain(&k).all(|x| *x == 0.0));
            // still free 29 µm off centre in any direction
            let (f, _) = eval(&b, &[29e-6 * 0.6, 29e-6 * 0.8, 0.0, 0.0], phi);
            assert!(f.iter().all(|x| *x == 0.0));
        }
    }

    #[test]
    fn ball_set_symmetric_about_y_gives_no_z_force_for_a_y_displacement() {
        // ball 1 on +y: the set is symmetric about the y axis
        let b = s1(10e-6);
        let (f, _) = eval(&b, &[40e-6, 0.0, 0.0, 0.0], 0.0);
        assert!(f[0] < 0.0, "pushed back along −y");
        assert!(f[1].abs() <= 1e-12 * f[0].abs(), "{f:?}");
        // half a pitch later the set is symmetric about y again
        let half = std::f64::consts::PI / 13.0 / b.cage_ratio;
        let (g, _) = eval(&b, &[40e-6, 0.0, 0.0, 0.0], half);
        assert!(g[1].abs() <= 1e-12 * g[0].abs(), "{g:?}");
        // the outer ring gets the opposite force
        assert_eq!((f[2], f[3]), (-f[0], -f[1]));
        // a quarter-pitch offset is not symmetric: a z force appears
        let (h, _) = eval(&b, &[40e-6, 0.0, 0.0, 0.0], 0.5 * half);
        assert!(h[1].abs() > 1e-6 * h[0].abs());
    }

    #[test]
    fn jacobian_matches_central_differences() {
        // tolerance 1e-6 relative: central differences with a step of
        // 1e-10 m (≤ 3e-4 of any ball's distance from its contact onset; the
        // states keep every ball ≥ 0.3 µm from it) have a truncation error
        // ~ (h/δ)² ≤ 1e-7 and a round-off ~ ε f/h ≈ 1e-11 of the stiffness
        for (b, q, phi) in [
            (s1(10e-6), [35e-6, -12e-6, 2e-6, 1e-6], 0.37),
            (s1(0.0), [8e-6, 5e-6, -1e-6, 0.0], 1.3),
            (s1(-5e-6), [3e-6, -2e-6, 0.0, 1e-6], 2.9), // preloaded
            (
                BallBearing::new(
                    "R",
                    [Some(0), Some(1)],
                    [Some(2), Some(3)],
                    14,
                    (3e9, 10.0 / 9.0, 5e-6),
                    S1,
                ),
                [20e-6, 9e-6, 1e-6, -2e-6],
                0.8,
            ),
            (s1(10e-6).with_smoothing(2e-6), [11e-6, 1e-6, 0.0, 0.0], 0.1),
        ] {
            let (_, jq) = eval(&b, &q, phi);
            // keep the test honest: no ball near its onset
            let d = [q[0] - q[2], q[1] - q[3]];
            for j in 0..b.balls {
                let (s, c) = b.ball_angle(j, phi).sin_cos();
                let delta = d[0] * c + d[1] * s - b.clearance;
                assert!(b.smoothing > 0.0 || delta.abs() > 3e-7, "ball {j}: {delta}");
            }
            let scale = jq.iter().map(|x| x.abs()).fold(0.0, f64::max);
            assert!(scale > 0.0);
            for r in 0..4 {
                let h = 1e-10;
                let (mut qp, mut qm) = (q, q);
                qp[r] += h;
                qm[r] -= h;
                let (fp, _) = eval(&b, &qp, phi);
                let (fm, _) = eval(&b, &qm, phi);
                for p in 0..4 {
                    let fd = (fp[p] - fm[p]) / (2.0 * h);
                    let err = (jq[p * 4 + r] - fd).abs();
                    assert!(
                        err <= 1e-6 * scale,
                        "{} ∂f{p}/∂q{r}: {} vs {fd}",
                        b.name(),
                        jq[p * 4 + r]
                    );
                }
            }
        }
    }

    #[test]
    fn zero_clearance_small_motion_stiffness_is_the_tangent_of_the_summed_hertz_law() {
        // r₀ = 0, static load W along +y on the inner ring: the equilibrium
        // x solves W = Σ C_b (x cos θ_j)^{3/2} H cos θ_j, and the small-motion
        // stiffness is dW/dx of that sum — computed here by bisection on the
        // sum and a central difference of it (a second method), compared with
        // the element's Jacobian at the equilibrium
        let b = BallBearing::new(
            "S",
            [Some(0), Some(1)],
            [None, None],
            13,
            (12.4e9, 1.5, 0.0),
            S1,
        );
        let w = 500.0;
        let sum = |x: f64| -> f64 {
            (0..13)
                .map(|j| {
                    let c = (std::f64::consts::TAU * j as f64 / 13.0).cos();
                    let d = x * c;
                    if d > 0.0 {
                        12.4e9 * d.powf(1.5) * c
                    } else {
                        0.0
                    }
                })
                .sum()
        };
        let (mut lo, mut hi) = (0.0, 1e-3);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if sum(mid) < w {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let x = 0.5 * (lo + hi);
        let h = 1e-4 * x;
        let tangent = (sum(x + h) - sum(x - h)) / (2.0 * h);
        let (f, jq) = eval(&b, &[x, 0.0], 0.0);
        assert!((-f[0] - w).abs() < 1e-9 * w, "equilibrium {f:?}");
        // the tangent's central difference is accurate to ~(h/x)² = 1e-8
        assert!(
            (-jq[0] - tangent).abs() < 1e-7 * tangent,
            "{} vs {tangent}",
            -jq[0]
        );
        // and a closed form: dW/dx = (3/2) W / x for a pure power law set
        assert!((tangent - 1.5 * w / x).abs() < 1e-7 * tangent);
    }

    #[test]
    fn outputs_count_the_loaded_balls_and_sum_to_the_force() {
        let b = s1(10e-6);
        let q = [30e-6, 10e-6, 0.0, 0.0];
        let names = b.output_names();
        assert_eq!(names.len(), 4 + 13);
        assert_eq!(names[4], "S1.ball1");
        let mut out = vec![0.0; names.len()];
        let s = ElementState {
            t: 0.0,
            phi: 0.7,
            omega: 0.0,
            q: &q,
            v: &[0.0; 4],
        };
        b.outputs(&s, &mut out);
        let loaded = out[4..].iter().filter(|x| **x > 0.0).count();
        assert_eq!(out[2], loaded as f64);
        assert!(loaded >= 2);
        // Σ Q_j e_j = −f
        let (mut fy, mut fz) = (0.0, 0.0);
        for j in 0..13 {
            let (sn, c) = b.ball_angle(j, 0.7).sin_cos();
            fy -= out[4 + j] * c;
            fz -= out[4 + j] * sn;
        }
        assert!((fy - out[0]).abs() < 1e-9 * out[0].abs());
        assert!((fz - out[1]).abs() < 1e-9 * out[0].abs());
    }
}
