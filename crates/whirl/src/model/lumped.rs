//! Lumped and assumed-mode parts of a model (plain data; validated in
//! `validate/`, assembled in `system::assemble`, built into force elements
//! by `solve::problem`):
//!
//! - `[[dof]]`: a named scalar DOF (a pedestal's vertical motion, a modal
//!   coordinate) with its own mass and an optional spring/damper to ground;
//! - `[[matrix]]`: M, C, K and G (per rad/s of the reference speed) blocks
//!   added at named DOFs — an assumed-mode model written out by hand;
//! - `[[radial_spring]]`: an isotropic lateral spring between two points with
//!   restoring force (k_L + k_α r²)·r (paper 002 eqs. 21–23), its
//!   coefficients given or computed from a massless shaft's data (eq. 22);
//! - `[[looseness]]`: the piecewise-linear support of a loose pedestal
//!   (paper 002 eqs. 9–10).
//!
//! DOFs are named by their labels: a `[[dof]]`'s name, `body.y` / `body.z`
//! of a `[[body]]`, `rotor.n3.y` (`z`, `ty`, `tz`) of a rotor node — the
//! same labels as the output channels.

use serde::{Deserialize, Serialize};

/// `[[dof]]`: a named scalar degree of freedom.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ScalarDof {
    /// Label of the DOF (unique among all DOF labels).
    pub name: String,
    /// Mass (kg) or inertia (kg·m²) of the DOF; may be 0 when a
    /// `[[matrix]]` block gives its mass.
    #[serde(default)]
    pub mass: f64,
    /// Spring to ground, N/m.
    #[serde(default)]
    pub stiffness: f64,
    /// Damper to ground, N·s/m.
    #[serde(default)]
    pub damping: f64,
    /// Lateral direction the DOF moves along (`y` or `z`), for gravity;
    /// none: gravity does not act on it.
    #[serde(default)]
    pub direction: Option<super::Direction>,
}

/// `[[matrix]]`: matrices added at named DOFs (each n × n for n DOFs; a
/// missing matrix is zero).
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MatrixBlock {
    /// Name for diagnostics.
    #[serde(default)]
    pub name: Option<String>,
    /// DOF labels, in the order of the matrices' rows and columns.
    pub dofs: Vec<String>,
    /// Mass matrix (symmetric, kg).
    #[serde(default)]
    pub mass: Vec<Vec<f64>>,
    /// Damping matrix (N·s/m).
    #[serde(default)]
    pub damping: Vec<Vec<f64>>,
    /// Stiffness matrix (N/m).
    #[serde(default)]
    pub stiffness: Vec<Vec<f64>>,
    /// Gyroscopic matrix per rad/s of the reference speed (skew-symmetric,
    /// N·s²/m): adds Ω·G to the damping.
    #[serde(default)]
    pub gyroscopic: Vec<Vec<f64>>,
    /// Spin softening K_Ω² per (rad/s)² of the reference speed (symmetric,
    /// N·s²/m): the stiffness at speed Ω is K − Ω²·K_Ω².
    #[serde(default)]
    pub spin_softening: Vec<Vec<f64>>,
}

/// A massless uniform shaft whose first simply-supported mode gives a radial
/// spring's coefficients (paper 002 eq. 22):
/// k_L = EIπ⁴/(2l³), k_α = 3EAπ⁴/(16l³) − EIπ⁶/(2l⁵).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ShaftData {
    /// Material (Young's modulus).
    pub material: String,
    /// Length l, m.
    pub length: f64,
    /// Outer diameter, m.
    pub diameter: f64,
}

impl ShaftData {
    /// (k_L N/m, k_α N/m³) for Young's modulus `e`.
    pub fn coefficients(&self, e: f64) -> (f64, f64) {
        use std::f64::consts::PI;
        let r = 0.5 * self.diameter;
        let area = PI * r * r;
        let inertia = PI * r.powi(4) / 4.0;
        let l = self.length;
        let k_lin = e * inertia * PI.powi(4) / (2.0 * l.powi(3));
        let k_cub = 3.0 * e * area * PI.powi(4) / (16.0 * l.powi(3))
            - e * inertia * PI.powi(6) / (2.0 * l.powi(5));
        (k_lin, k_cub)
    }
}

/// `[[radial_spring]]`: an isotropic lateral spring–damper between points a
/// and b (b = ground when absent). With d = u_a − u_b and r = |d| the force
/// on a is −(k_L + k_α r²)·d − c·ḋ (paper 002 eq. 21 in vector form).
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RadialSpring {
    /// Name for outputs.
    #[serde(default)]
    pub name: Option<String>,
    /// First end.
    pub a: super::Point,
    /// Second end; ground when absent.
    #[serde(default)]
    pub b: Option<super::Point>,
    /// Linear stiffness k_L, N/m (or from `shaft`).
    #[serde(default)]
    pub stiffness: Option<f64>,
    /// Cubic (geometric) stiffness k_α, N/m³ (or from `shaft`; 0 = linear).
    #[serde(default)]
    pub cubic_stiffness: Option<f64>,
    /// The shaft that gives k_L and k_α by eq. 22 (instead of the two above).
    #[serde(default)]
    pub shaft: Option<ShaftData>,
    /// Include the cubic term (default true; false keeps only k_L, e.g. to
    /// compare with the linear system).
    #[serde(default = "yes")]
    pub geometric_nonlinearity: bool,
    /// Viscous damping c, N·s/m.
    #[serde(default)]
    pub damping: f64,
}

/// `[[looseness]]`: a support whose stiffness and damping switch between a
/// loose state inside a gap and a locked state outside (paper 002 eqs. 9–10):
/// with x the DOF's displacement (relative to `relative_to` when given),
/// the loose state holds for 0 ≤ x ≤ gap, the locked state for x < 0 and
/// x > gap. The restoring force is continuous and piecewise linear:
/// F = k₂x (x < 0), k₁x (0 ≤ x ≤ gap), k₁·gap + k₂(x − gap) (x > gap);
/// the damping force is c(x)·ẋ with c₁ or c₂ by state.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Looseness {
    /// Name for outputs.
    #[serde(default)]
    pub name: Option<String>,
    /// Label of the loose DOF.
    pub dof: String,
    /// Label of the DOF it is attached to (ground when absent).
    #[serde(default)]
    pub relative_to: Option<String>,
    /// Loose gap δ_L, m.
    pub gap: f64,
    /// Stiffness in the loose state k₁, N/m.
    pub loose_stiffness: f64,
    /// Damping in the loose state c₁, N·s/m.
    #[serde(default)]
    pub loose_damping: f64,
    /// Stiffness in the locked state k₂, N/m.
    pub locked_stiffness: f64,
    /// Damping in the locked state c₂, N·s/m.
    #[serde(default)]
    pub locked_damping: f64,
}

fn yes() -> bool {
    true
}

/// `[[absorber]]`: the nonlinear vibration absorber of paper 002 §2.3 — a
/// mass sliding along a rod fixed in a spinning disc body, on a cubic
/// spring `stiffness`·δ³ and a damper, its centre `offset` (r0) + δ from
/// the disc centre. δ is the `[[dof]]` named by `dof`; the absorber adds
/// its mass to the disc's y, z and to δ, and the time-varying coupling
/// (docs/model-file.md has the derivation).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AbsorberSpec {
    /// Name for outputs.
    #[serde(default)]
    pub name: Option<String>,
    /// The disc: a `[[body]]` spinning at the reference speed.
    pub body: String,
    /// Label of the slide DOF δ (a `[[dof]]`).
    pub dof: String,
    /// Absorber mass m_N, kg.
    pub mass: f64,
    /// Cubic stiffness k_N, N/m³ (force k_N·δ³).
    pub stiffness: f64,
    /// Damping c_N, N·s/m.
    #[serde(default)]
    pub damping: f64,
    /// Initial offset r0 of the absorber centre from the disc centre, m.
    #[serde(default)]
    pub offset: f64,
    /// Direction of the rod at spin angle 0, degrees from +y towards +z.
    #[serde(default)]
    pub angle_deg: f64,
}
