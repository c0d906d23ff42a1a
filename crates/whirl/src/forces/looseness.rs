//! A loose support (paper 002 eqs. 9–10): with x the support's displacement
//! (relative to the DOF it hangs on, if any), it is loose for 0 ≤ x ≤ δ_L
//! (stiffness k₁, damping c₁) and locked outside (k₂, c₂). The restoring
//! force is continuous and piecewise linear,
//!
//! F(x) = k₂x (x < 0), k₁x (0 ≤ x ≤ δ_L), k₁δ_L + k₂(x − δ_L) (x > δ_L),
//!
//! and the damping force c(x)·ẋ switches with the state. (Eq. 9 read
//! literally, F = k_p(x)·x, jumps by (k₂ − k₁)δ_L at x = δ_L; a spring that
//! locks after a free play pushes continuously, and in paper 002's runs the
//! pedestal stays below δ_L where the two readings coincide.)
//!
//! The locked state k₂, c₂ is assembled into K and C (so linear analyses
//! see the locked support); this element adds the difference,
//! f = −(F(x) − k₂x) − (c(x) − c₂)ẋ. The state boundaries x = 0 and
//! x = δ_L are switching functions: the adaptive integrator steps onto them.

use super::{ElementOutput, ElementState, ForceElement};

/// The loose part of a support.
#[derive(Debug, Clone, PartialEq)]
pub struct Looseness {
    name: String,
    dofs: Vec<usize>,
    /// Loose gap δ_L, m.
    pub gap: f64,
    /// Loose state (k₁ N/m, c₁ N·s/m).
    pub loose: (f64, f64),
    /// Locked state (k₂ N/m, c₂ N·s/m).
    pub locked: (f64, f64),
    /// Whether the regime is held between commits
    /// ([`ForceElement::hold_regime`]), and the one held (none before the
    /// first commit).
    hold: bool,
    regime: Option<Side>,
}

/// The state of a loose support.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Side {
    /// Locked below, x < 0.
    Below,
    /// Loose, 0 ≤ x ≤ δ_L.
    Loose,
    /// Locked beyond the free play, x > δ_L.
    Above,
}

impl Looseness {
    /// Support of DOF `dof`, relative to DOF `on` (ground when None).
    pub fn new(
        name: &str,
        dof: usize,
        on: Option<usize>,
        gap: f64,
        loose: (f64, f64),
        locked: (f64, f64),
    ) -> Looseness {
        let mut dofs = vec![dof];
        dofs.extend(on);
        Looseness {
            name: name.into(),
            dofs,
            gap,
            loose,
            locked,
            hold: false,
            regime: None,
        }
    }

    fn relative(&self, q: &[f64]) -> f64 {
        q[0] - q.get(1).copied().unwrap_or(0.0)
    }

    fn is_loose(&self, x: f64) -> bool {
        (0.0..=self.gap).contains(&x)
    }

    /// The side of x: the held one, else x's own (loose on 0 ≤ x ≤ δ_L).
    fn side(&self, x: f64) -> Side {
        match self.regime {
            Some(side) => side,
            None if x < 0.0 => Side::Below,
            None if x <= self.gap => Side::Loose,
            None => Side::Above,
        }
    }

    /// Total support force F(x) + c(x)·ẋ (N), positive when it pushes
    /// the DOF towards negative x.
    pub fn support_force(&self, x: f64, v: f64) -> f64 {
        let ((k1, c1), (k2, c2)) = (self.loose, self.locked);
        if x < 0.0 {
            k2 * x + c2 * v
        } else if x <= self.gap {
            k1 * x + c1 * v
        } else {
            k1 * self.gap + k2 * (x - self.gap) + c2 * v
        }
    }
}

impl ForceElement for Looseness {
    fn name(&self) -> &str {
        &self.name
    }
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }
    fn explicit_dependence(&self) -> super::Explicit {
        super::Explicit::StateOnly
    }
    fn eval(&self, s: &ElementState<'_>, out: &mut ElementOutput<'_>) {
        let x = self.relative(s.q);
        let v = self.relative(s.v);
        let ((k1, c1), (k2, c2)) = (self.loose, self.locked);
        // f on the DOF, and its slopes in x and ẋ
        let (f, kx, cx) = match self.side(x) {
            Side::Below => (0.0, 0.0, 0.0),
            Side::Loose => (-(k1 - k2) * x - (c1 - c2) * v, -(k1 - k2), -(c1 - c2)),
            Side::Above => (-(k1 - k2) * self.gap, 0.0, 0.0),
        };
        let m = self.dofs.len();
        let sign = [1.0, -1.0];
        if !out.jacobians() {
            for (fp, sp) in out.f.iter_mut().zip(sign) {
                *fp = sp * f;
            }
            return;
        }
        for p in 0..m {
            out.f[p] = sign[p] * f;
            for q in 0..m {
                out.dfdq[p * m + q] = sign[p] * sign[q] * kx;
                out.dfdv[p * m + q] = sign[p] * sign[q] * cx;
            }
        }
    }
    fn output_names(&self) -> Vec<String> {
        vec![
            format!("{}.displacement", self.name),
            format!("{}.support_force", self.name),
            format!("{}.loose", self.name),
        ]
    }
    /// Displacement x (m), total support force F(x) + c(x)ẋ (N), state
    /// (1 loose, 0 locked).
    fn outputs(&self, s: &ElementState<'_>, out: &mut [f64]) {
        let x = self.relative(s.q);
        let v = self.relative(s.v);
        out[0] = x;
        out[1] = self.support_force(x, v);
        out[2] = if self.is_loose(x) { 1.0 } else { 0.0 };
    }
    fn n_switches(&self) -> usize {
        2
    }
    /// x and δ_L − x: both positive in the loose state.
    fn switches(&self, s: &ElementState<'_>, out: &mut [f64]) {
        let x = self.relative(s.q);
        out[0] = x;
        out[1] = self.gap - x;
    }
    /// Only a held regime is recorded at commits.
    fn needs_commit(&self) -> bool {
        self.hold
    }
    fn hold_regime(&mut self, on: bool) -> bool {
        self.hold = on;
        self.regime = None;
        true
    }
    /// The held side from the committed state, by the switching functions'
    /// sign test (x ≤ 0 below, δ_L − x ≤ 0 beyond, loose otherwise).
    fn commit(&mut self, s: &ElementState<'_>) {
        if self.hold {
            let x = self.relative(s.q);
            self.regime = Some(if x <= 0.0 {
                Side::Below
            } else if self.gap - x <= 0.0 {
                Side::Above
            } else {
                Side::Loose
            });
        }
    }
    fn max_stiffness(&self) -> f64 {
        self.loose.0.max(self.locked.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn force(e: &Looseness, x: f64, v: f64) -> (f64, f64, f64) {
        let (mut f, mut jq, mut jv) = ([0.0], [0.0], [0.0]);
        e.eval(
            &ElementState {
                t: 0.0,
                phi: 0.0,
                omega: 0.0,
                q: &[x],
                v: &[v],
            },
            &mut ElementOutput {
                f: &mut f,
                dfdq: &mut jq,
                dfdv: &mut jv,
            },
        );
        (f[0], jq[0], jv[0])
    }

    #[test]
    fn locked_part_plus_element_is_the_piecewise_law_of_paper_002_eqs_9_10() {
        // paper 002 Table 1: δ_L = 3 mm, loose 10 MN/m, 350 N·s/m; locked 220 MN/m, 500 N·s/m
        let e = Looseness::new("p", 0, None, 3e-3, (1e7, 350.0), (2.2e8, 500.0));
        let total = |x: f64, v: f64| {
            let (f, _, _) = force(&e, x, v);
            2.2e8 * x + 500.0 * v - f // assembled locked part minus the element's force
        };
        for (x, v, expect) in [
            (-1e-3, 0.1, -2.2e5 + 50.0),      // locked below 0
            (1e-3, 0.1, 1e4 + 35.0),          // loose inside the gap
            (4e-3, -0.1, 3e4 + 2.2e5 - 50.0), // locked again beyond δ_L
        ] {
            assert!((total(x, v) - expect).abs() < 1e-6, "x = {x}");
            assert!((e.support_force(x, v) - expect).abs() < 1e-6);
        }
        // continuous at both boundaries
        for x0 in [0.0, 3e-3] {
            assert!((total(x0 - 1e-12, 0.0) - total(x0 + 1e-12, 0.0)).abs() < 1e-3);
        }
        // slopes: k₁ − k₂ and c₁ − c₂ inside (on the element), none outside
        let (_, k, c) = force(&e, 1e-3, 0.0);
        assert_eq!((k, c), (-(1e7 - 2.2e8), -(350.0 - 500.0)));
        assert_eq!(force(&e, 5e-3, 0.0).1, 0.0);
    }

    #[test]
    fn a_held_regime_continues_its_law_past_the_switch_until_the_next_commit() {
        let mut e = Looseness::new("p", 0, None, 3e-3, (1e7, 350.0), (2.2e8, 500.0));
        let free = Looseness::new("p", 0, None, 3e-3, (1e7, 350.0), (2.2e8, 500.0));
        let commit = |e: &mut Looseness, x: f64| {
            e.commit(&ElementState {
                t: 0.0,
                phi: 0.0,
                omega: 0.0,
                q: &[x],
                v: &[0.0],
            })
        };
        assert!(e.hold_regime(true));
        // before the first commit: the state's own side
        assert_eq!(force(&e, -1e-3, 0.1), force(&free, -1e-3, 0.1));
        // committed loose at 1 mm: the loose law (k₁ − k₂)x, (c₁ − c₂)ẋ
        // continued below 0 and beyond δ_L, where the free element locks
        commit(&mut e, 1e-3);
        for x in [-1e-3, 1e-3, 4e-3] {
            let (f, k, c) = force(&e, x, 0.1);
            assert_eq!((k, c), (-(1e7 - 2.2e8), -(350.0 - 500.0)));
            assert!((f - (-(1e7 - 2.2e8) * x - (350.0 - 500.0) * 0.1)).abs() < 1e-9);
        }
        assert_ne!(force(&e, -1e-3, 0.1), force(&free, -1e-3, 0.1));
        // the commit takes the new side by the switching functions' test
        // (x ≤ 0 locked below, δ_L − x ≤ 0 locked beyond)
        commit(&mut e, -1e-9);
        assert_eq!(force(&e, 1e-3, 0.1), (0.0, 0.0, 0.0));
        commit(&mut e, 0.0);
        assert_eq!(force(&e, 1e-3, 0.1), (0.0, 0.0, 0.0));
        commit(&mut e, 3e-3);
        assert_eq!(force(&e, 1e-3, 0.1), (-(1e7 - 2.2e8) * 3e-3, 0.0, 0.0));
        // released: the state's side again, and commits no longer hold one
        e.hold_regime(false);
        commit(&mut e, 1e-3);
        for x in [-1e-3, 1e-3, 4e-3] {
            assert_eq!(force(&e, x, 0.1), force(&free, x, 0.1));
        }
    }
}
