//! Nonlinear force elements: the plug between physics and the solvers.
//!
//! An element declares the global DOFs it touches and, given time, spin
//! state and its local displacements and velocities, returns the force it
//! exerts *on the structure* at those DOFs and the Jacobians ∂f/∂q, ∂f/∂q̇.
//! It never knows which integrator calls it. Elements with history (latched
//! impact velocity, friction stick state, multipliers) update it in
//! [`ForceElement::commit`], called once per accepted step; `eval` must be
//! a pure function of its arguments and the committed state, so that Newton
//! iterations and rejected steps are safe.

pub mod absorber;
pub mod ball_bearing;
pub mod contact;
pub mod drive;
pub mod looseness;
pub mod radial;
pub mod spin;

/// Two lateral ends a, b of an element acting on their relative
/// displacement d = u_a − u_b (y, z; an end held by ground in a direction
/// has no DOF there): the element's DOFs and, per local DOF, the direction
/// (0 = y, 1 = z) and sign (+1 on a, −1 on b).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LateralEnds {
    /// Global DOFs, a's then b's.
    pub dofs: Vec<usize>,
    /// (direction, sign) of each local DOF, the first `dofs.len()` used (a
    /// fixed array: the force elements' hot path reads it at every stage).
    map: [(usize, f64); 4],
}

impl LateralEnds {
    /// From the (y, z) DOFs of each end (`None`: ground).
    pub fn new(a: [Option<usize>; 2], b: [Option<usize>; 2]) -> LateralEnds {
        let mut dofs = Vec::new();
        let mut map = [(0, 0.0); 4];
        for (end, sign) in [(a, 1.0), (b, -1.0)] {
            for (dir, d) in end.iter().enumerate() {
                if let Some(d) = d {
                    map[dofs.len()] = (dir, sign);
                    dofs.push(*d);
                }
            }
        }
        LateralEnds { dofs, map }
    }

    fn map(&self) -> &[(usize, f64)] {
        &self.map[..self.dofs.len()]
    }

    /// d = u_a − u_b from the local displacements.
    #[inline]
    pub fn relative(&self, q: &[f64]) -> [f64; 2] {
        // two scalars, not d[dir] += …: a [f64; 2] written a lane at a time
        // and read as a pair is a store-forwarding stall (a third of the
        // cubic shaft's evaluation before)
        let (mut y, mut z) = (0.0, 0.0);
        for (&(dir, sign), q) in self.map().iter().zip(q) {
            if dir == 0 {
                y += sign * q;
            } else {
                z += sign * q;
            }
        }
        [y, z]
    }

    /// Write the force f_a on end a (−f_a on b) into the element's output.
    #[inline]
    pub fn scatter_force(&self, fa: [f64; 2], out: &mut ElementOutput<'_>) {
        for (&(dp, sp), f) in self.map().iter().zip(out.f.iter_mut()) {
            *f = sp * fa[dp];
        }
    }

    /// Write the force f_a on end a (−f_a on b) and, when asked for, the
    /// Jacobian ∂f_a/∂d (row-major 2×2) into the element's output.
    pub fn scatter(&self, fa: [f64; 2], dfa: [f64; 4], out: &mut ElementOutput<'_>) {
        self.scatter_force(fa, out);
        if out.jacobians() {
            let map = self.map();
            let m = map.len();
            for (p, &(dp, sp)) in map.iter().enumerate() {
                for (r, &(dr, sr)) in map.iter().enumerate() {
                    out.dfdq[p * m + r] = sp * sr * dfa[dp * 2 + dr];
                }
            }
        }
    }
}

/// What an element sees: time, spin, and its local DOF values (in the order
/// of [`ForceElement::dofs`]).
#[derive(Debug, Clone, Copy)]
pub struct ElementState<'a> {
    /// Time, s.
    pub t: f64,
    /// Spin angle of the reference rotor, rad.
    pub phi: f64,
    /// Spin speed, rad/s.
    pub omega: f64,
    /// Local displacements.
    pub q: &'a [f64],
    /// Local velocities.
    pub v: &'a [f64],
}

/// Where an element writes: force on the structure (length m) and the
/// Jacobians ∂f/∂q, ∂f/∂q̇ (row-major m×m). Buffers arrive zeroed.
///
/// The explicit integrators need the force only: they pass empty Jacobian
/// buffers, and an element then skips its Jacobians
/// ([`jacobians`](Self::jacobians) is false). The force must not depend on
/// whether the Jacobians are asked for.
#[derive(Debug)]
pub struct ElementOutput<'a> {
    /// Force on the structure at the element's DOFs.
    pub f: &'a mut [f64],
    /// ∂f/∂q, row-major.
    pub dfdq: &'a mut [f64],
    /// ∂f/∂q̇, row-major.
    pub dfdv: &'a mut [f64],
}

impl ElementOutput<'_> {
    /// Whether the caller asks for the Jacobians (false: `dfdq` and `dfdv`
    /// are empty, write the force only).
    #[inline]
    pub fn jacobians(&self) -> bool {
        !self.dfdq.is_empty()
    }
}

/// A boxed copy of a force element — its parameters and its history (a
/// contact's regime, a stick anchor, multipliers): what a saved transient
/// state keeps of the elements (`solve::transient::Snapshot`). Every
/// `Clone` element has it.
pub trait CloneElement {
    /// A boxed copy of the element.
    fn clone_element(&self) -> Box<dyn ForceElement>;
}

impl<T: ForceElement + Clone + 'static> CloneElement for T {
    fn clone_element(&self) -> Box<dyn ForceElement> {
        Box::new(self.clone())
    }
}

/// A nonlinear force element.
pub trait ForceElement: std::fmt::Debug + Send + Sync + CloneElement {
    /// Name for outputs and diagnostics.
    fn name(&self) -> &str;
    /// Global DOFs the element acts on (its local order).
    fn dofs(&self) -> &[usize];
    /// Force and Jacobians at a state.
    fn eval(&self, s: &ElementState<'_>, out: &mut ElementOutput<'_>);
    /// Update history variables after an accepted step (default: none).
    fn commit(&mut self, _s: &ElementState<'_>) {}
    /// Whether [`commit`](Self::commit) can change anything now; false lets
    /// an integrator skip the call and the state it gathers for it. May
    /// change only with [`hold_regime`](Self::hold_regime). Default: true
    /// (conservative; an element whose commit is the default no-op may say
    /// false).
    fn needs_commit(&self) -> bool {
        true
    }
    /// Update Lagrange multipliers at a Newton-converged state of an
    /// implicit step (augmented Lagrangian; `round` counts the updates of
    /// this step from 0); returns how many changed, so that the integrator
    /// iterates again (default: none).
    fn augment(&mut self, _s: &ElementState<'_>, _round: usize) -> usize {
        0
    }
    /// Rigid (augmented) constraints: the rows ∂δ/∂q (local DOF order) of
    /// the points closed at a state, written one after the other into
    /// `out` (room for `out.len() / dofs().len()` rows); returns how many.
    /// The implicit integrators apply a velocity-level impact law to them
    /// (default: none).
    fn active_rows(&self, _s: &ElementState<'_>, _out: &mut [f64]) -> usize {
        0
    }
    /// Restitution of the velocity-level impact law on
    /// [`active_rows`](Self::active_rows) (default 0).
    fn impact_restitution(&self) -> f64 {
        0.0
    }
    /// Constraint points [`active_rows`](Self::active_rows) may report at most.
    fn max_rows(&self) -> usize {
        0
    }
    /// Whether [`augment`](Self::augment) can change anything: the element
    /// needs an implicit integrator.
    fn has_multipliers(&self) -> bool {
        false
    }
    /// Names of scalar outputs (default: none).
    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// Scalar outputs at a state, one per name.
    fn outputs(&self, _s: &ElementState<'_>, _out: &mut [f64]) {}
    /// Number of switching functions (contact opening/closing…) whose sign
    /// changes are events for adaptive integrators (default: none).
    fn n_switches(&self) -> usize {
        0
    }
    /// Values of the switching functions at a state.
    fn switches(&self, _s: &ElementState<'_>, _out: &mut [f64]) {}
    /// Hold the regime (the side of each switching function) fixed between
    /// commits, `on`, or follow the state again, `!on`; returns whether the
    /// element has regimes to hold (default: none, false). While held, the
    /// force law is the one of the side the last commit found, continued
    /// smoothly past the switch. The adaptive integrator holds them: every
    /// stage of a step that crosses a switch then sees one smooth law (a
    /// kink or jump inside a step made its error estimate reject it over and
    /// over while the steps shrank onto the switch), the crossing is located
    /// on the switching functions, the step cut there, and the commit at
    /// its end takes the new side. The sides are those of the switching
    /// functions' sign test: s ≤ 0 on the one side, s > 0 on the other.
    fn hold_regime(&mut self, _on: bool) -> bool {
        false
    }
    /// Whether the element holds a non-ideal drive's spin at rest (paper
    /// 004 eq. 20's stick, [`contact::Contact::with_spin_stick`]): the
    /// explicit integrators then keep φ̇ = 0 and solve the accelerations
    /// with φ̈ = 0 as a constraint. Changes only at commits. Default: no.
    fn holds_spin(&self) -> bool {
        false
    }
    /// Whether the element adds inertia that varies with time or state, a
    /// local mass matrix M_e(t, q) ([`mass`](Self::mass)): the explicit
    /// integrators then solve (M + P M_e Pᵀ) q̈ = f by a low-rank update of
    /// the constant M's factorization (models without such elements keep
    /// the plain path). Default: none.
    fn has_mass(&self) -> bool {
        false
    }
    /// The varying part of the element's mass matrix at a state (row-major
    /// m×m, symmetric, arrives zeroed); its constant part belongs in the
    /// structure's M. Its inertia force −M_e q̈ is booked as element work.
    fn mass(&self, _s: &ElementState<'_>, _m: &mut [f64]) {}
    /// ∂(M_e(q) a)/∂q at a state for the local accelerations `a`
    /// (row-major m×m, arrives zeroed): the part of the implicit
    /// integrators' Jacobian from a mass that varies with the element's own
    /// DOFs (the drive's unbalance coupling turns with the spin DOF).
    /// Default: none (M_e independent of q).
    fn mass_jacobian(&self, _s: &ElementState<'_>, _a: &[f64], _out: &mut [f64]) {}
    /// Largest stiffness the element can add (N/m), for step-size advice.
    fn max_stiffness(&self) -> f64 {
        0.0
    }
    /// Why harmonic balance cannot treat the element over a period in
    /// which the reference spin turns `turns` revolutions (ν of a period-ν
    /// orbit): a force that depends on history (a latched impact velocity,
    /// a stick anchor, multipliers, a varying mass) or on an angle that is
    /// not periodic in that period. `None` (the default): the force is a
    /// function of (q, q̇), the spin angle and the speed alone, periodic
    /// with the spin.
    fn periodic_limit(&self, _turns: f64) -> Option<String> {
        None
    }
    /// How the force depends on the time, the spin angle and the spin
    /// speed at a fixed state (q, q̇): what harmonic balance needs for the
    /// derivative of its residual in the speed or frequency it is
    /// continued in. Default [`Explicit::Unknown`] (the caller then
    /// differentiates the force numerically).
    fn explicit_dependence(&self) -> Explicit {
        Explicit::Unknown
    }
    /// [`eval`](Self::eval) with the Jacobians, and ∂f/∂Ω at the fixed
    /// state (φ, q, q̇) into `dfdw` (length m, arrives zeroed), for an
    /// element whose [`explicit_dependence`](Self::explicit_dependence) is
    /// [`Explicit::SpinSpeed`]: harmonic balance's derivative in the speed,
    /// from the same pass as the Jacobians. Default: `eval` alone.
    fn eval_spin_speed(
        &self,
        s: &ElementState<'_>,
        out: &mut ElementOutput<'_>,
        _dfdw: &mut [f64],
    ) {
        self.eval(s, out);
    }
}

/// What an element's force depends on besides its state (q, q̇)
/// ([`ForceElement::explicit_dependence`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Explicit {
    /// Nothing: the force is f(q, q̇) alone (no time, angle or speed).
    StateOnly,
    /// The spin angle and speed, f(φ, Ω, q, q̇), not the time otherwise,
    /// with ∂f/∂Ω given by
    /// [`eval_spin_speed`](ForceElement::eval_spin_speed).
    SpinSpeed,
    /// Not declared: anything of (t, φ, Ω).
    Unknown,
}

/// Whether x is an integer to round-off (a frequency ratio that makes a
/// force periodic in a period of whole revolutions).
pub fn is_whole(x: f64) -> bool {
    (x - x.round()).abs() <= 1e-9 * x.abs().max(1.0)
}

/// Local buffers of a list of elements (state in, force and Jacobians out),
/// allocated once before a time-step loop and shared by the integrators.
#[derive(Debug, Default)]
pub struct ElementScratch {
    /// Local displacements per element (filled by the caller).
    pub q: Vec<Vec<f64>>,
    /// Local velocities per element (filled by the caller).
    pub v: Vec<Vec<f64>>,
    /// Force per element after [`ElementScratch::eval`].
    pub f: Vec<Vec<f64>>,
    /// ∂f/∂q per element (row-major).
    pub dfdq: Vec<Vec<f64>>,
    /// ∂f/∂q̇ per element (row-major).
    pub dfdv: Vec<Vec<f64>>,
    /// ∂f/∂Ω per element after [`ElementScratch::eval_spin_speed`].
    pub dfdw: Vec<Vec<f64>>,
}

impl ElementScratch {
    /// Buffers sized for `elements`.
    pub fn new(elements: &[Box<dyn ForceElement>]) -> Self {
        let sizes: Vec<usize> = elements.iter().map(|e| e.dofs().len()).collect();
        let vecs = |k: &dyn Fn(usize) -> usize| sizes.iter().map(|&m| vec![0.0; k(m)]).collect();
        ElementScratch {
            q: vecs(&|m| m),
            v: vecs(&|m| m),
            f: vecs(&|m| m),
            dfdq: vecs(&|m| m * m),
            dfdv: vecs(&|m| m * m),
            dfdw: vecs(&|m| m),
        }
    }

    /// The state of element `e` from its buffers.
    pub fn state(&self, e: usize, t: f64, phi: f64, omega: f64) -> ElementState<'_> {
        ElementState {
            t,
            phi,
            omega,
            q: &self.q[e],
            v: &self.v[e],
        }
    }

    /// Evaluate element `e` at the local state in `q[e]`, `v[e]`: the
    /// outputs are zeroed first, as [`ElementOutput`] promises.
    pub fn eval(&mut self, e: usize, el: &dyn ForceElement, t: f64, phi: f64, omega: f64) {
        self.run(e, el, (t, phi, omega), Want::Jacobians);
    }

    /// As [`eval`](Self::eval), the force only (`f[e]`; the Jacobian
    /// buffers are left as they are): what the explicit integrators need.
    pub fn eval_force(&mut self, e: usize, el: &dyn ForceElement, t: f64, phi: f64, omega: f64) {
        self.run(e, el, (t, phi, omega), Want::Force);
    }

    /// As [`eval`](Self::eval), and ∂f/∂Ω into `dfdw[e]`
    /// ([`ForceElement::eval_spin_speed`]).
    pub fn eval_spin_speed(
        &mut self,
        e: usize,
        el: &dyn ForceElement,
        t: f64,
        phi: f64,
        omega: f64,
    ) {
        self.run(e, el, (t, phi, omega), Want::SpinSpeed);
    }

    /// One evaluation: the force only, with the Jacobians, or with the
    /// Jacobians and ∂f/∂Ω.
    fn run(
        &mut self,
        e: usize,
        el: &dyn ForceElement,
        (t, phi, omega): (f64, f64, f64),
        want: Want,
    ) {
        let ElementScratch {
            q,
            v,
            f,
            dfdq,
            dfdv,
            dfdw,
        } = self;
        f[e].fill(0.0);
        let (jq, jv): (&mut [f64], &mut [f64]) = if want == Want::Force {
            (&mut [], &mut [])
        } else {
            dfdq[e].fill(0.0);
            dfdv[e].fill(0.0);
            (&mut dfdq[e], &mut dfdv[e])
        };
        let s = ElementState {
            t,
            phi,
            omega,
            q: &q[e],
            v: &v[e],
        };
        let mut out = ElementOutput {
            f: &mut f[e],
            dfdq: jq,
            dfdv: jv,
        };
        if want == Want::SpinSpeed {
            dfdw[e].fill(0.0);
            el.eval_spin_speed(&s, &mut out, &mut dfdw[e]);
        } else {
            el.eval(&s, &mut out);
        }
    }
}

/// What [`ElementScratch::run`] evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Want {
    Force,
    Jacobians,
    SpinSpeed,
}

#[cfg(test)]
mod tests {
    use super::contact::{Contact, DampingMode, Friction, Geometry, NormalLaw};
    use super::*;

    /// The explicit integrators' forces-only evaluation (empty Jacobian
    /// buffers) gives bit for bit the force of the full one, for every
    /// element kind, in and out of contact.
    #[test]
    fn force_only_evaluation_gives_the_full_evaluations_force() {
        let zone = crate::model::GapZone {
            location_deg: 15.0,
            range_deg: 20.0,
            depth: 2e-5,
        };
        let law = NormalLaw::Penalty {
            k: 8e7,
            c: 200.0,
            mode: DampingMode::Floor,
        };
        let fr = Friction::Tanh {
            mu: 0.3,
            velocity: 0.05,
        };
        let elements: Vec<Box<dyn ForceElement>> = vec![
            Box::new(Contact::new(
                "blades",
                [0, 1],
                Some([2, 3]),
                Geometry::blades(3, 1e-4, vec![zone]),
                law,
                fr,
                0.02,
            )),
            Box::new(
                Contact::new(
                    "pin",
                    [0, 1],
                    Some([2, 3]),
                    Geometry::Annular { clearance: 1e-4 },
                    law,
                    fr,
                    0.02,
                )
                .on_pin(2, [0.8, 0.6]),
            ),
            Box::new(radial::RadialCubic::new(
                "shaft",
                [Some(0), Some(1)],
                [None, Some(2)],
                2e6,
                2e10,
            )),
            Box::new(ball_bearing::BallBearing::new(
                "ball_bearing",
                [Some(0), Some(1)],
                [Some(2), Some(3)],
                13,
                (12.4e9, 1.5, 1e-6),
                ball_bearing::Raceways {
                    outer_radius: 0.0395,
                    inner_radius: 0.029,
                    inner_speed_ratio: 1.0,
                    outer_speed_ratio: 0.0,
                },
            )),
            Box::new(looseness::Looseness::new(
                "loose",
                0,
                Some(1),
                3e-5,
                (1e7, 350.0),
                (2.2e8, 500.0),
            )),
            Box::new(absorber::Absorber::new(
                "nes",
                [0, 1],
                2,
                (0.5, 1e9, 3.0),
                0.05,
                0.4,
            )),
            // a ring on a stator body whose friction torque acts on a
            // drive's spin DOF (the fifth local DOF)
            Box::new(
                Contact::new(
                    "ring_on_spin",
                    [0, 1],
                    Some([2, 3]),
                    Geometry::Annular { clearance: 1e-4 },
                    law,
                    fr,
                    0.02,
                )
                .on_spin(4),
            ),
            Box::new(drive::DriveElement::new(
                4,
                crate::model::drive::Motor::Linear {
                    stall_torque: 0.5,
                    no_load_speed: 100.0,
                },
                0.01,
                1e-3,
                &[(1e-4, 0.2, 1.0, 0, 1)],
            )),
        ];
        // states in contact (blade 0 and the ring penetrated), in the
        // loose band, and clear of everything
        // (the fifth entry is a spin angle and speed)
        let states: [([f64; 5], [f64; 5], f64); 3] = [
            (
                [1.1e-4, 0.2e-4, 1e-6, -2e-6, 0.3],
                [0.03, -0.02, 0.01, 0.004, 40.0],
                0.0,
            ),
            (
                [1.5e-5, 1e-6, 2e-6, 0.0, 1.0],
                [0.01, 0.2, -0.1, 0.0, 50.0],
                0.3,
            ),
            (
                [1e-6, -1e-6, 0.0, 0.0, 2.0],
                [0.0, 0.0, 0.0, 0.0, 60.0],
                2.0,
            ),
        ];
        for el in &elements {
            let m = el.dofs().len();
            let mut touched = false;
            for (q, v, phi) in &states {
                let s = ElementState {
                    t: 0.1,
                    phi: *phi,
                    omega: 120.0,
                    q: &q[..m],
                    v: &v[..m],
                };
                let (mut f, mut jq, mut jv) = (vec![0.0; m], vec![0.0; m * m], vec![0.0; m * m]);
                el.eval(
                    &s,
                    &mut ElementOutput {
                        f: &mut f,
                        dfdq: &mut jq,
                        dfdv: &mut jv,
                    },
                );
                let mut g = vec![0.0; m];
                el.eval(
                    &s,
                    &mut ElementOutput {
                        f: &mut g,
                        dfdq: &mut [],
                        dfdv: &mut [],
                    },
                );
                let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&f), bits(&g), "{} at {q:?}", el.name());
                touched |= f.iter().any(|x| *x != 0.0);
            }
            // every element exerts a force in at least one state
            assert!(touched, "{}", el.name());
        }
    }
}
