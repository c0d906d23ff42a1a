//! whirl — simulation of rotating machinery whose rotor rubs or impacts its stator.
//!
//! The library follows one data flow (see `DESIGN.md` of the project):
//! a TOML model file is parsed and validated into plain data ([`model::Model`]),
//! assembled into a [`system::System`] (sparse M, C, G, K plus speed-dependent
//! supports and excitations), and analysed by the functions in [`solve`]
//! (static deflection, modal analysis, Campbell diagram, critical speeds,
//! unbalance response). Units are SI throughout; speeds in the public API are
//! rad/s unless a name ends in `_rpm` or `_hz`.
//!
//! ```
//! let src = r#"
//! [[material]]
//! name = "steel"
//! density = 7850.0
//! youngs_modulus = 2.07e11
//! poisson_ratio = 0.3
//!
//! [[rotor]]
//! material = "steel"
//! [[rotor.section]]
//! length = 0.5
//! outer_diameter = 0.02
//! n_elements = 10
//!
//! [[bearing]]
//! node = 1
//! kyy = 1e7
//! kzz = 1e7
//! [[bearing]]
//! node = 11
//! kyy = 1e7
//! kzz = 1e7
//! "#;
//! let model = whirl::model::Model::from_toml_str(src, "inline.toml").unwrap();
//! let system = whirl::build_system(&model).unwrap();
//! let modes = whirl::solve::modal::modes(&system, 0.0, 4).unwrap();
//! assert!(modes.modes[0].natural_frequency_hz > 10.0);
//! ```
#![warn(missing_docs)]

pub mod elements;
pub mod error;
pub mod forces;
pub mod linalg;
pub mod model;
pub mod signal;
pub mod solve;
pub mod sweep;
pub mod system;
pub mod validation;

pub use error::{InputError, SolveError};

/// Assemble a validated model into the [`system::System`] the solvers use,
/// resolving damping that depends on the system's own modes (Rayleigh damping
/// from two modal damping ratios at the first two critical speeds).
pub fn build_system(model: &model::Model) -> Result<system::System, SolveError> {
    let mut sys = system::System::assemble(model)?;
    solve::damping::resolve_modal_rayleigh(&mut sys)?;
    Ok(sys)
}

/// The system the linear analyses (modal, Campbell, unbalance response)
/// use: [`build_system`], with the model's ball bearings — which have no
/// linear part — linearised about the static equilibrium under gravity
/// ([`solve::statics::linearized`]); the equilibrium comes with it (None
/// without ball bearings, the system then being `build_system`'s).
pub fn build_linear_system(
    model: &model::Model,
) -> Result<(system::System, Option<solve::statics::Equilibrium>), SolveError> {
    let sys = build_system(model)?;
    if model.ball_bearings.is_empty() {
        return Ok((sys, None));
    }
    let balls = solve::problem::ball_bearing_elements(model, &sys)?;
    let (lin, eq) = solve::statics::linearized(&sys, &balls)?;
    Ok((lin, Some(eq)))
}

/// Revolutions per minute to rad/s.
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * std::f64::consts::PI / 30.0
}

/// rad/s to revolutions per minute.
pub fn rad_s_to_rpm(w: f64) -> f64 {
    w * 30.0 / std::f64::consts::PI
}
