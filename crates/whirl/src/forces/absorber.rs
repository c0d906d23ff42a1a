//! The nonlinear vibration absorber of paper 002 §2.3: a mass m sliding on
//! a rod fixed in the disc, held by a cubic spring k δ³ and a damper c,
//! its centre at ρ = r0 + δ from the disc centre along the rod.
//!
//! Derivation (Lagrange, from the paper's energies eqs. 15, 19, 24; its
//! extracted matrices eqs. 28–31 are garbled). The rod turns with the disc:
//! θ = φ + α (φ the spin angle, α the rod's angle at φ = 0), e = (cos θ,
//! sin θ), t = (−sin θ, cos θ), ω = φ̇. With u the disc centre, the absorber
//! is at p = u + ρe, so ṗ = u̇ + δ̇e + ρωt and
//! p̈ = ü + δ̈e + (2δ̇ω + ρω̇)t − ρω²e. With T = ½m|ṗ|², V = ¼kδ⁴,
//! D = ½cδ̇² and generalized coordinates (u_y, u_z, δ), ∂p/∂u = I and
//! ∂p/∂δ = e, Lagrange's equations give the absorber's share
//!
//! - disc:  m(ü + δ̈e) = m ρω² e − m(2δ̇ω + ρω̇) t            (+ the disc's own terms)
//! - slide: m(eᵀü + δ̈) = m ρω² − kδ³ − cδ̇
//!
//! i.e. the mass matrix m[[1, 0, e_y], [0, 1, e_z], [e_y, e_z, 1]] — the
//! diagonal m (constant) is assembled into M with the disc and the slide
//! DOF, the coupling m·e (turning with the disc) is this element's varying
//! mass — and the forces on the right. At constant ω the slide equation
//! holds the centrifugal stiffness −mω² and the forcing m r0 ω² of the
//! paper's eqs. 29 and 31; the disc equation holds the Coriolis term
//! 2mωδ̇ t and the absorber's centrifugal pull m ρ ω² e. The paper's
//! installation angle β is the unbalance's angle relative to the rod: here
//! the unbalance's `phase_deg` minus the absorber's `angle_deg`.
//!
//! The element state carries no ω̇, so the tangential term mρω̇ is left
//! out: absorber models run at constant speed (checked at set-up), as all
//! of paper 002's runs do.
//!
//! The rotation is imposed: the drive does the work that the element books
//! (with the inertia −M_e q̈ of the coupling), so the energy balance closes.

use super::{ElementOutput, ElementState, ForceElement};

/// The absorber on disc DOFs (y, z) and slide DOF δ.
#[derive(Debug, Clone, PartialEq)]
pub struct Absorber {
    name: String,
    dofs: Vec<usize>,
    /// Mass m, kg.
    pub mass: f64,
    /// Cubic stiffness k, N/m³.
    pub stiffness: f64,
    /// Damping c, N·s/m.
    pub damping: f64,
    /// Initial offset r0, m.
    pub offset: f64,
    /// Rod angle α at spin angle 0, rad (from +y towards +z).
    pub angle: f64,
    /// Spin of the disc relative to the reference speed.
    pub speed_ratio: f64,
}

impl Absorber {
    /// An absorber on disc DOFs `disc` = (y, z) with slide DOF `slide`.
    pub fn new(
        name: &str,
        disc: [usize; 2],
        slide: usize,
        (mass, stiffness, damping): (f64, f64, f64),
        offset: f64,
        angle: f64,
    ) -> Absorber {
        Absorber {
            name: name.into(),
            dofs: vec![disc[0], disc[1], slide],
            mass,
            stiffness,
            damping,
            offset,
            angle,
            speed_ratio: 1.0,
        }
    }

    fn frame(&self, phi: f64) -> ([f64; 2], [f64; 2]) {
        let (s, c) = super::spin::sin_cos(self.speed_ratio * phi + self.angle);
        ([c, s], [-s, c])
    }
}

impl ForceElement for Absorber {
    fn name(&self) -> &str {
        &self.name
    }
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }
    fn needs_commit(&self) -> bool {
        false
    }
    fn eval(&self, s: &ElementState<'_>, out: &mut ElementOutput<'_>) {
        let (e, t) = self.frame(s.phi);
        let w = self.speed_ratio * s.omega;
        // ω̇ of the reference speed is not in the element state: the
        // tangential term ρω̇ needs it; a constant-speed run (paper 002) has
        // none, and run-ups of absorber models are flagged at set-up
        let (m, delta, rate) = (self.mass, s.q[2], s.v[2]);
        let rho = self.offset + delta;
        let cen = m * rho * w * w;
        let cor = 2.0 * m * rate * w;
        out.f[0] = cen * e[0] - cor * t[0];
        out.f[1] = cen * e[1] - cor * t[1];
        out.f[2] = cen - self.stiffness * delta.powi(3) - self.damping * rate;
        if !out.jacobians() {
            return;
        }
        // Jacobians (row-major 3×3): only the slide DOF's column
        let k_cen = m * w * w;
        out.dfdq[2] = k_cen * e[0];
        out.dfdq[5] = k_cen * e[1];
        out.dfdq[8] = k_cen - 3.0 * self.stiffness * delta * delta;
        out.dfdv[2] = -2.0 * m * w * t[0];
        out.dfdv[5] = -2.0 * m * w * t[1];
        out.dfdv[8] = -self.damping;
    }
    fn has_mass(&self) -> bool {
        true
    }
    fn periodic_limit(&self, _turns: f64) -> Option<String> {
        Some("its mass matrix varies with its slide's state (a state-dependent inertia harmonic balance's force sampling does not carry)".into())
    }
    /// The coupling m·e between the disc and the slide.
    fn mass(&self, s: &ElementState<'_>, out: &mut [f64]) {
        let (e, _) = self.frame(s.phi);
        out[2] = self.mass * e[0];
        out[5] = self.mass * e[1];
        out[6] = self.mass * e[0];
        out[7] = self.mass * e[1];
    }
    fn output_names(&self) -> Vec<String> {
        vec![
            format!("{}.slide", self.name),
            format!("{}.spring_force", self.name),
        ]
    }
    /// Slide δ (m) and the spring force k δ³ (N).
    fn outputs(&self, s: &ElementState<'_>, out: &mut [f64]) {
        out[0] = s.q[2];
        out[1] = self.stiffness * s.q[2].powi(3);
    }
}
