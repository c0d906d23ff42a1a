//! Model-file sections of a transient run: `[speed]`, `[solver]`,
//! `[[excitation]]`, `[[probe]]`, `[[initial]]` (and the sudden-change
//! fields of `[[unbalance]]`). Plain data; validated in `validate/`,
//! turned into solver inputs by `solve::problem`.

use serde::{Deserialize, Serialize};

/// Imposed spin speed of the reference rotor (speed ratio 1). Give exactly
/// one of `rpm`, `ramp`, `table`.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Speed {
    /// Constant speed, rpm.
    #[serde(default)]
    pub rpm: Option<f64>,
    /// Constant speed, rad/s (instead of `rpm`).
    #[serde(default)]
    pub rad_s: Option<f64>,
    /// Linear run-up or run-down.
    #[serde(default)]
    pub ramp: Option<Ramp>,
    /// Tabulated speed over time, piecewise linear, held outside.
    #[serde(default)]
    pub table: Option<SpeedTable>,
}

impl Speed {
    /// The constant speed in rpm, from `rpm` or `rad_s` (None for a ramp or table).
    pub fn constant_rpm(&self) -> Option<f64> {
        self.rpm.or(self.rad_s.map(crate::rad_s_to_rpm))
    }
}

/// Speed `from_rpm` until `start`, linear to `to_rpm` at `end`, then held.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Ramp {
    /// Speed before the ramp, rpm.
    pub from_rpm: f64,
    /// Speed after the ramp, rpm.
    pub to_rpm: f64,
    /// Ramp start, s (default 0).
    #[serde(default)]
    pub start: f64,
    /// Ramp end, s.
    pub end: f64,
}

/// Speed table.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpeedTable {
    /// Times, s, strictly increasing.
    pub time: Vec<f64>,
    /// Speeds, rpm, one per time.
    pub rpm: Vec<f64>,
}

/// Initial state of a transient run.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum StartState {
    /// At rest, undeformed (plus `[[initial]]`).
    #[default]
    Rest,
    /// On the linear steady state at the initial speed: the unbalance
    /// response plus the static deflection under gravity (plus `[[initial]]`).
    Steady,
}

/// Integrator of a transient run.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Average-acceleration Newmark with Newton on the nonlinear DOFs (default).
    #[default]
    Newmark,
    /// HHT-α (numerical damping of high modes).
    Hht,
    /// Chung–Hulbert generalized-α.
    GeneralizedAlpha,
    /// Fixed-step classic Runge–Kutta.
    Rk4,
    /// Adaptive Dormand–Prince 5(4) with event location.
    Dopri5,
}

/// `[solver]`: integrator and its settings. Fields a method does not use
/// are errors (so a typo never silently does nothing).
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Solver {
    /// Integrator (default `newmark`).
    #[serde(default)]
    pub method: Method,
    /// End time, s.
    pub t_end: f64,
    /// Initial state (default rest).
    #[serde(default)]
    pub start: StartState,
    /// Time step, s (fixed-step methods; required for them).
    #[serde(default)]
    pub dt: Option<f64>,
    /// HHT α in [−1/3, 0] (default −0.05).
    #[serde(default)]
    pub alpha: Option<f64>,
    /// Generalized-α spectral radius ρ∞ in [0, 1] (default 0.9).
    #[serde(default)]
    pub rho_inf: Option<f64>,
    /// DOPRI relative tolerance (default 1e-6).
    #[serde(default)]
    pub rtol: Option<f64>,
    /// DOPRI absolute tolerance (default 1e-10).
    #[serde(default)]
    pub atol: Option<f64>,
    /// DOPRI initial step, s (default 1e-6).
    #[serde(default)]
    pub h0: Option<f64>,
    /// DOPRI largest step, s (default t_end/10).
    #[serde(default)]
    pub h_max: Option<f64>,
    /// DOPRI step limit (default 1e7).
    #[serde(default)]
    pub max_steps: Option<usize>,
    /// DOPRI event time tolerance relative to the step (default 1e-12).
    #[serde(default)]
    pub event_tol: Option<f64>,
    /// Record on a uniform grid of this spacing through the method's dense
    /// output, s (any method; not with `record_every`); default: at the steps.
    #[serde(default)]
    pub output_dt: Option<f64>,
    /// Fixed-step methods: locate contact events on the dense output
    /// (default false; dopri5 always locates them).
    #[serde(default)]
    pub locate_events: Option<bool>,
    /// Implicit methods: Newton tolerance (default 1e-10).
    #[serde(default)]
    pub newton_tol: Option<f64>,
    /// Implicit methods: Newton iteration limit (default 30).
    #[serde(default)]
    pub max_newton: Option<usize>,
    /// Implicit methods: augmented-Lagrangian multiplier-update rounds per
    /// step at most (default 20).
    #[serde(default)]
    pub max_augmentations: Option<usize>,
    /// Fixed-step methods: record every k-th step (default 1).
    #[serde(default)]
    pub record_every: Option<usize>,
    /// Record only from this time on (discard the start-up transient), s.
    #[serde(default)]
    pub record_from: f64,
    /// A displacement (m) or rotation (rad) beyond this is divergence (default 1).
    #[serde(default)]
    pub displacement_limit: Option<f64>,
}

/// Kind of an `[[excitation]]`.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ExcitationKind {
    /// Half-sine pulse A·sin(π(t − t0)/τ) for t0 ≤ t ≤ t0 + τ.
    Impulse,
    /// A·cos(2πf(t − t0) + ψ) from t0 on.
    Harmonic,
    /// Constant force A from t = 0.
    Constant,
}

/// `[[excitation]]`: a lateral force at a rotor node or a body, in the
/// direction `angle_deg` from +y towards +z.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Excitation {
    /// Kind.
    pub kind: ExcitationKind,
    /// Rotor name (optional when the model has one rotor).
    #[serde(default)]
    pub rotor: Option<String>,
    /// Rotor node (1-based), or…
    #[serde(default)]
    pub node: Option<usize>,
    /// …a body.
    #[serde(default)]
    pub body: Option<String>,
    /// Amplitude A, N.
    pub amplitude: f64,
    /// Direction in the y–z plane from +y towards +z, degrees (default 0).
    #[serde(default)]
    pub angle_deg: f64,
    /// Start time t0, s (or `start_rev`; default 0).
    #[serde(default)]
    pub start: Option<f64>,
    /// Start after this many revolutions of the reference rotor.
    #[serde(default)]
    pub start_rev: Option<f64>,
    /// Impulse duration τ, s (or `frequency_hz`, τ = 1/(2f)).
    #[serde(default)]
    pub duration: Option<f64>,
    /// Impulse: frequency of the half sine (τ = 1/(2f)); harmonic: its frequency, Hz.
    #[serde(default)]
    pub frequency_hz: Option<f64>,
    /// Harmonic phase ψ, degrees.
    #[serde(default)]
    pub phase_deg: f64,
}

/// What a probe records.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Displacement, m (rotation, rad).
    #[default]
    Displacement,
    /// Velocity.
    Velocity,
    /// Acceleration.
    Acceleration,
    /// Spin speed of the reference rotor, rad/s (no point).
    Speed,
    /// Spin angle of the reference rotor, rad (no point).
    Angle,
    /// An output of a `[[contact]]` (`contact` and `output` name it).
    Contact,
    /// An output of a `[[ball_bearing]]` (`bearing` and `output` name it).
    BallBearing,
}

/// Lateral direction of a DOF.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// y translation.
    Y,
    /// z translation.
    Z,
    /// Rotation about y.
    Ty,
    /// Rotation about z.
    Tz,
}

impl Direction {
    /// Index within a node's DOFs (y, z, θy, θz).
    pub fn index(self) -> usize {
        match self {
            Direction::Y => 0,
            Direction::Z => 1,
            Direction::Ty => 2,
            Direction::Tz => 3,
        }
    }
    /// Spelling in files and channel names.
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Y => "y",
            Direction::Z => "z",
            Direction::Ty => "ty",
            Direction::Tz => "tz",
        }
    }
}

/// `[[probe]]`: a recorded channel.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Channel name (default e.g. `rotor.n10.y`, `speed`).
    #[serde(default)]
    pub name: Option<String>,
    /// Quantity (default displacement).
    #[serde(default)]
    pub quantity: Quantity,
    /// Rotor name (optional when the model has one rotor).
    #[serde(default)]
    pub rotor: Option<String>,
    /// Rotor node (1-based), or…
    #[serde(default)]
    pub node: Option<usize>,
    /// …a body, or…
    #[serde(default)]
    pub body: Option<String>,
    /// …a DOF by its label (`[[dof]]` name, `body.z`, `rotor.n3.y`; no
    /// `direction` then).
    #[serde(default)]
    pub dof: Option<String>,
    /// Direction (required for point quantities at a node or body).
    #[serde(default)]
    pub direction: Option<Direction>,
    /// Contact name (quantity `contact`).
    #[serde(default)]
    pub contact: Option<String>,
    /// Contact output, one of [`CONTACT_OUTPUTS`](super::CONTACT_OUTPUTS)
    /// (quantity `contact`); ball-bearing output, one of
    /// [`BALL_BEARING_OUTPUTS`](super::BALL_BEARING_OUTPUTS) or `ball1`,
    /// `ball2`, … (quantity `ball_bearing`).
    #[serde(default)]
    pub output: Option<String>,
    /// Ball-bearing name (quantity `ball_bearing`).
    #[serde(default)]
    pub bearing: Option<String>,
}

/// `[[initial]]`: initial displacement and velocity of one DOF (others 0).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// Rotor name (optional when the model has one rotor).
    #[serde(default)]
    pub rotor: Option<String>,
    /// Rotor node (1-based), or…
    #[serde(default)]
    pub node: Option<usize>,
    /// …a body, or…
    #[serde(default)]
    pub body: Option<String>,
    /// …a DOF by its label (no `direction` then).
    #[serde(default)]
    pub dof: Option<String>,
    /// Direction (at a node or body).
    #[serde(default)]
    pub direction: Option<Direction>,
    /// Displacement, m (rad).
    #[serde(default)]
    pub displacement: f64,
    /// Velocity, m/s (rad/s).
    #[serde(default)]
    pub velocity: f64,
}
