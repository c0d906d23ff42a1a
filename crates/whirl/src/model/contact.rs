//! `[[contact]]`: rotor–stator contact of transient runs (plain data;
//! validated in `validate.rs`, built into a force element by
//! `solve::transient::setup`). Flat fields, so that sweeps can address
//! them as `contact[0].stiffness`.

use serde::{Deserialize, Serialize};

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
    /// Rotor node of the contact (1-based).
    pub node: usize,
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
    pub damping_mode: Option<super::super::forces::contact::DampingMode>,
    /// Augmented Lagrangian: the penetration (m) the multiplier updates
    /// reduce every closed point to.
    #[serde(default)]
    pub penetration_tolerance: Option<f64>,
    /// Coefficient of restitution of the hysteresis laws.
    #[serde(default)]
    pub restitution: Option<f64>,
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
