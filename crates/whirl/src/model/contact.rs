//! `[[contact]]`: rotor–stator contact of transient runs (plain data;
//! validated in `validate/`, built into a force element by
//! `solve::problem`). Flat fields, so that sweeps can address
//! them as `contact[0].stiffness`.

use serde::{Deserialize, Serialize};

/// The outputs of a contact element, `<name>.<output>` (the element's
/// recorded channels and the outputs a contact probe may name).
pub const CONTACT_OUTPUTS: &[&str] = &[
    "normal_force",
    "tangential_force",
    "penetration",
    "in_contact",
    "friction_torque",
    "contact_angle",
];

/// When the viscous term of the linear penalty law acts.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum DampingMode {
    /// F = kδ + cδ̇ while δ > 0, floored at zero (no tensile force).
    #[default]
    Floor,
    /// F = kδ + c·max(δ̇, 0): damping only while approaching.
    Approach,
    /// F = kδ + cδ̇ while δ > 0, tensile values allowed: the classical
    /// spring–dashpot with restitution exp(−πζ/√(1−ζ²)).
    Linear,
}

/// Contact geometry kind.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum GeometryKind {
    /// Circular stator, radial clearance.
    #[default]
    Annular,
    /// Flat stops at given angles.
    Stops,
    /// Point pins at given angles touched by a rotor of radius `radius`.
    Pins,
    /// `blades` blade tips on the rotor, equally spaced and turning with it,
    /// against a casing whose gap is `clearance` except in the `gap_zones`
    /// (paper 002 §2.1).
    Blades,
}

/// A zone where a blade–casing gap is reduced (paper 002 eq. 2): by `depth`
/// within ±range/2 of `location_deg`, blending back with a cosine taper to
/// no reduction at ±range.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GapZone {
    /// Centre of the zone φ, degrees from +y towards +z.
    pub location_deg: f64,
    /// Range γ, degrees: full reduction over |θ − φ| < γ/2, none beyond γ.
    pub range_deg: f64,
    /// Largest reduction of the gap δ_max, m.
    pub depth: f64,
}

impl GapZone {
    /// Reduction of the gap at angle θ (rad) and its derivative d/dθ.
    pub fn reduction(&self, theta: f64) -> (f64, f64) {
        use std::f64::consts::{PI, TAU};
        let phi = self.location_deg.to_radians();
        // θ − φ wrapped into (−π, π]
        let mut x = (theta - phi).rem_euclid(TAU);
        if x > PI {
            x -= TAU;
        }
        self.reduction_rel(x)
    }

    /// [`reduction`](Self::reduction) at x = θ − φ already in (−π, π].
    pub fn reduction_rel(&self, x: f64) -> (f64, f64) {
        use std::f64::consts::TAU;
        let gamma = self.range_deg.to_radians();
        let a = x.abs();
        if a <= 0.5 * gamma {
            (self.depth, 0.0)
        } else if a < gamma {
            let arg = TAU * x / gamma;
            (
                self.depth * (0.5 - 0.5 * arg.cos()),
                self.depth * 0.5 * arg.sin() * TAU / gamma,
            )
        } else {
            (0.0, 0.0)
        }
    }
}

/// Normal law kind.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum LawKind {
    /// Linear penalty k·δ (+ damping).
    #[default]
    Penalty,
    /// Hertz K·δⁿ.
    Hertz,
    /// Hunt–Crossley.
    HuntCrossley,
    /// Lankarani–Nikravesh.
    LankaraniNikravesh,
    /// Flores.
    Flores,
    /// Augmented Lagrangian ⟨λ + ε δ⟩ (paper 001 eqs. 7–8; implicit methods only).
    AugmentedLagrangian,
}

/// Friction regularisation.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FrictionModel {
    /// μ tanh(v/v_s).
    #[default]
    Tanh,
    /// μ clamp(v/v_s, −1, 1).
    Linear,
    /// Stick–slip: elastic stick up to μN (stiffness `stick_stiffness`), Coulomb slip beyond.
    StickSlip,
    /// Paper 004 eqs. 17–20 as published: μN sign(φ̇), the direction set by
    /// the spin alone, with eq. 20's stick rule on a non-ideal drive's spin.
    SpinCoulomb,
    /// The regularised variant: μN tanh(R φ̇ / v_s), the spin alone.
    SpinTanh,
}

/// One stop or pin.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Stop {
    /// Direction from the rotor centre, degrees from +y towards +z.
    pub angle_deg: f64,
    /// Clearance, m.
    pub clearance: f64,
}

/// `[[contact]]`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Name for outputs (default `contact`, `contact2`, …).
    #[serde(default)]
    pub name: Option<String>,
    /// Rotor name (optional when the model has one rotor).
    #[serde(default)]
    pub rotor: Option<String>,
    /// Rotor node of the contact (1-based), or…
    #[serde(default)]
    pub node: Option<usize>,
    /// …a body that spins with the reference rotor (a lumped disc).
    #[serde(default)]
    pub body: Option<String>,
    /// Stator body (a `[[body]]`); rigid ground when absent.
    #[serde(default)]
    pub stator: Option<String>,
    /// Geometry (default annular).
    #[serde(default)]
    pub geometry: GeometryKind,
    /// Annular: radial clearance, m.
    #[serde(default)]
    pub clearance: Option<f64>,
    /// Stops/pins.
    #[serde(default)]
    pub stops: Vec<Stop>,
    /// Blades: number of blades N (blade i at spin angle + 2π(i − 1)/N).
    #[serde(default)]
    pub blades: Option<usize>,
    /// Blades: zones of reduced gap.
    #[serde(default)]
    pub gap_zones: Vec<GapZone>,
    /// Stator centre offset from the bearing axis [y, z], m.
    #[serde(default)]
    pub offset: [f64; 2],
    /// Rotor radius at the contact, m (friction arm; required by pins and by friction).
    #[serde(default)]
    pub radius: Option<f64>,
    /// Normal law (default penalty).
    #[serde(default)]
    pub law: LawKind,
    /// Stiffness k (N/m) or K (N/mⁿ).
    pub stiffness: f64,
    /// Hertz-type exponent n (default 1.5).
    #[serde(default)]
    pub exponent: Option<f64>,
    /// Penalty damping, N·s/m (default 0).
    #[serde(default)]
    pub damping: Option<f64>,
    /// Penalty damping mode (default floor).
    #[serde(default)]
    pub damping_mode: Option<DampingMode>,
    /// Augmented Lagrangian: the penetration (m) the multiplier updates
    /// reduce every closed point to.
    #[serde(default)]
    pub penetration_tolerance: Option<f64>,
    /// Coefficient of restitution of the hysteresis laws.
    #[serde(default)]
    pub restitution: Option<f64>,
    /// Hunt–Crossley's damping factor α, s/m, of its own form
    /// Kδⁿ(1 + α δ̇), instead of `restitution` (no impact velocity latched:
    /// memoryless).
    #[serde(default)]
    pub damping_factor: Option<f64>,
    /// Coulomb friction coefficient μ (default 0).
    #[serde(default)]
    pub friction: f64,
    /// Friction regularisation (default tanh).
    #[serde(default)]
    pub friction_model: FrictionModel,
    /// Regularisation velocity, m/s (default 1e-3; tanh and linear only).
    #[serde(default)]
    pub slip_velocity: Option<f64>,
    /// Tangential stick stiffness, N/m (stick_slip only; default: the normal stiffness).
    #[serde(default)]
    pub stick_stiffness: Option<f64>,
}
