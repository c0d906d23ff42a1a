//! Rotor–stator contact: the `Contact` force element and its parts.
//!
//! By file: `geometry` (the points' penetrations, normals and rates),
//! [`law`] (the normal laws), `friction`, `point` (one point's force and
//! its Jacobians), `spin_stick` (the friction torque on a drive's spin and
//! eq. 20's stick rule), `element` (the `ForceElement` impl).
//!
//! A geometry (annular clearance, point stops, pins
//! touched by a rotor of finite radius) × a normal law ([`law`]) ×
//! Coulomb friction at the contact point, between a rotor node and a
//! stator that is rigid (ground) or a moving body.
//!
//! Kinematics (d = u_rotor − u_stator − offset, ḋ its rate, all lateral
//! (y, z)): each contact point i has a penetration δ_i(d) and a unit
//! normal n_i pointing from the rotor centre towards the stator surface,
//! with ∂δ_i/∂d = n_iᵀ and ∂n_i/∂d = κ_i(I − n_i n_iᵀ):
//!
//! - annular (radial clearance c): δ = |d| − c, n = d/|d|, κ = 1/|d|;
//! - flat stop at angle θ (clearance c): δ = d·e − c, n = e = (cos θ, sin θ), κ = 0;
//! - pin at angle θ touched by a rotor of radius R: pin point P = (R + c)e,
//!   δ = R − |P − d|, n = (P − d)/|P − d|, κ = −1/|P − d|;
//! - blade tips (paper 002 §2.1): N points turning with the rotor at
//!   θ_i = φ_r + 2π(i − 1)/N (φ_r the rotor's spin angle), each a flat stop
//!   facing the casing along e_i = (cos θ_i, sin θ_i) with the casing gap
//!   g(θ_i) = c − Σ reductions of the gap zones (eq. 2): δ_i = d·e_i − g(θ_i)
//!   (eqs. 3 and 5, with d relative to the casing), n = e_i, κ = 0.
//!
//! The penetration rate is δ̇ = nᵀḋ; for blades it also has the part of the
//! turning: δ̇_i = e_iᵀḋ + Ω_r (d·t_i + g_r'(θ_i)), t_i = ∂e_i/∂θ and g_r the
//! gap reduction (a blade sweeping into a reduced-gap zone approaches the
//! casing even when the disc is still). The tangent t = (−n_z, n_y) is the
//! direction of the rotor's surface velocity from its spin (+x, right-hand
//! rule), so the sliding velocity of the rotor surface relative to the
//! stator at the contact point is v_rel = Ω_r R + tᵀḋ (Ω_r the rotor's own
//! spin, R the contact radius). Forces on the rotor: normal −N n, friction
//! −T t; the stator gets the opposite; the friction torque on the rotor's
//! spin is −T R. The friction force T is
//!
//! - regularised Coulomb: T = μ N s(v_rel) with s a smooth sign (tanh(v/v_s)
//!   or a linear band of half-width v_s) — it cannot stick: under a
//!   tangential load below μN the contact creeps at a speed set by v_s;
//! - stick–slip (the rule of paper 004 eq. 20 after Piedbœuf, with the
//!   stick constraint made elastic): a tangential spring k_t anchored where
//!   the contact stuck, z its deflection = the slip since the anchor, from
//!   the displacement increments of the step, z = z_n + tᵀ(d − d_n) +
//!   R(φ_r − φ_r,n) — the integral of v_rel with whatever rule the
//!   integrator uses for the displacements, so a stuck contact is an
//!   undamped spring and a Newmark run keeps its energy). While
//!   k_t |z| ≤ μN the point sticks and T = k_t z — the friction force is
//!   whatever holds the surfaces together, as eq. 20's "F_f = F_applied";
//!   beyond, it slips with T = μN sign(z) and the anchor follows
//!   (z = ±μN/k_t at commit). Stick means zero mean sliding velocity, not
//!   creep; k_t only sets how stiff the stuck contact is (default: the
//!   normal stiffness, so it needs no finer step than the normal contact);
//! - paper 004's law as published (eqs. 17–20, [`Friction::SpinCoulomb`],
//!   and its regularised [`Friction::SpinTanh`]): T = μN sign(rφ̇), the
//!   direction set by the spin alone (v_rel = rRφ̇, no tᵀḋ), and on a
//!   drive's spin eq. 20's stick rule held exactly: a stuck spin is a
//!   constraint φ̇ = 0 of the explicit integrators
//!   ([`ForceElement::holds_spin`](crate::forces::ForceElement::holds_spin)), the friction carries the drive's torque
//!   at rest T_h as T_i = T_h N_i/(rRΣN), and the stick and slip
//!   transitions are switching functions (events).
//!
//! All Jacobians are exact (checked against finite differences in the
//! tests), including, on a drive's spin DOF ([`Contact::on_spin`]), the
//! torque row ∂(−rRΣT)/∂(q, q̇) and the spin column ∂f/∂φ̇ (through v_rel)
//! and ∂f/∂φ (through the stick deflection) — except the spin column of
//! blade tips, whose geometry turns with φ: a central difference there.

mod element;
mod friction;
mod geometry;
pub mod law;
mod point;
mod spin_stick;
#[cfg(test)]
mod tests;

pub use friction::Friction;
pub use geometry::Geometry;
pub use law::{DampingMode, NormalLaw};

/// A contact element between a rotor node and a stator.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    name: String,
    dofs: Vec<usize>,
    /// Geometry.
    pub geometry: Geometry,
    /// Normal law.
    pub law: NormalLaw,
    /// Friction.
    pub friction: Friction,
    /// Contact radius for the sliding velocity and the friction torque, m.
    pub radius: f64,
    /// Spin of the contacting rotor relative to the reference speed.
    pub speed_ratio: f64,
    /// Stator centre offset from the bearing axis (y, z), m.
    pub offset: [f64; 2],
    /// Pin stator: the axis of its single (tip) DOF; unused otherwise.
    axis: [f64; 2],
    /// Per point: latched impact velocity δ̇⁻ (> 0) while in contact, else 0.
    impact: Vec<f64>,
    /// Per point: stick-spring deflection z at the last commit, m (stick–slip).
    stick: Vec<f64>,
    /// Per point: the augmented-Lagrangian multiplier λ, N (0 for the
    /// other laws, and while the point is open).
    multiplier: Vec<f64>,
    /// Per point: (λ, δ) of the previous multiplier update of the step.
    secant: Vec<(f64, f64)>,
    /// Relative displacement d and rotor spin angle at the last commit
    /// (NaN before the first: no stick history yet).
    d_commit: [f64; 2],
    phi_commit: f64,
    /// A non-ideal drive's spin DOF is the last local DOF: the friction
    /// torque acts on it, and its Jacobian row and column are formed (the
    /// integrators pass the spin DOF's value and rate as the state's φ, Ω).
    spin: bool,
    /// Paper 004 eq. 20 on a drive's spin ([`Friction::SpinCoulomb`] only):
    /// the drive torque at rest T_h = T_motor(0) − T_load that a stuck
    /// spin's friction holds (None: no stick rule).
    hold: Option<f64>,
    /// Whether the spin is stuck (eq. 20's φ̇ = 0 branch) since the last commit.
    locked: bool,
    /// Sign of the spin's slip rφ̇ at the last commit (0 before the first).
    slip_dir: f64,
}

impl Contact {
    /// Contact of rotor DOFs (y, z) with a rigid stator (`stator = None`) or
    /// a stator body with DOFs (y, z).
    pub fn new(
        name: &str,
        rotor: [usize; 2],
        stator: Option<[usize; 2]>,
        geometry: Geometry,
        law: NormalLaw,
        friction: Friction,
        radius: f64,
    ) -> Contact {
        let mut dofs = rotor.to_vec();
        if let Some(s) = stator {
            dofs.extend_from_slice(&s);
        }
        let points = geometry.points();
        Contact {
            name: name.into(),
            dofs,
            geometry,
            law,
            friction,
            radius,
            speed_ratio: 1.0,
            offset: [0.0; 2],
            axis: [0.0; 2],
            impact: vec![0.0; points],
            stick: vec![0.0; points],
            multiplier: vec![0.0; points],
            secant: vec![(0.0, f64::NAN); points],
            d_commit: [f64::NAN; 2],
            phi_commit: f64::NAN,
            spin: false,
            hold: None,
            locked: false,
            slip_dir: 0.0,
        }
    }

    /// A frictionless rigid ring with a linear penalty law (no damping):
    /// the simplest rub model.
    pub fn ring(name: &str, rotor: [usize; 2], clearance: f64, stiffness: f64) -> Contact {
        Contact::new(
            name,
            rotor,
            None,
            Geometry::Annular { clearance },
            NormalLaw::Penalty {
                k: stiffness,
                c: 0.0,
                mode: DampingMode::Floor,
            },
            Friction::None,
            0.0,
        )
    }

    /// Contact stiffness of the normal law: k of the linear laws; for the
    /// Hertz-type laws the stiffness at a penetration of 1 % of the largest
    /// clearance (for step advice and the default stick stiffness).
    pub fn normal_stiffness(&self) -> f64 {
        let c = match &self.geometry {
            Geometry::Annular { clearance } => *clearance,
            Geometry::Stops { stops } => stops.iter().map(|s| s.1).fold(0.0, f64::max),
            Geometry::Pins { pins, .. } => pins.iter().map(|s| s.1).fold(0.0, f64::max),
            Geometry::Blades { clearance, .. } => *clearance,
        };
        self.law.stiffness((0.01 * c).max(1e-7))
    }

    /// Make the stator a pin: one axial DOF (its tip) along `axis` (unit
    /// vector, y z), so the stator displacement is u_tip·axis.
    pub fn on_pin(mut self, tip: usize, axis: [f64; 2]) -> Contact {
        self.dofs.truncate(2);
        self.dofs.push(tip);
        self.axis = axis;
        self
    }

    /// Let the friction torque act on a drive's spin DOF `spin` (global),
    /// appended as the last local DOF.
    pub fn on_spin(mut self, spin: usize) -> Contact {
        self.dofs.push(spin);
        self.spin = true;
        self
    }

    /// Paper 004 eq. 20 on the spin (after [`on_spin`](Self::on_spin), with
    /// [`Friction::SpinCoulomb`]; otherwise no effect): when rφ̇ reaches zero
    /// and the available friction torque μ|r|RΣN is at least the drive's
    /// torque at rest `held` = T_motor(0) − T_load, the spin sticks — the
    /// integrator holds φ̇ = 0
    /// ([`ForceElement::holds_spin`](crate::forces::ForceElement::holds_spin))
    /// and the friction torque equals `held` — until μ|r|RΣN falls below |held|,
    /// when it slips again with T = μN sign(held).
    pub fn with_spin_stick(mut self, held: f64) -> Contact {
        if self.spin && matches!(self.friction, Friction::SpinCoulomb { .. }) {
            self.hold = Some(held);
        }
        self
    }
}
