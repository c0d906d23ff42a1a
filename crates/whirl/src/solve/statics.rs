//! Static deflection under gravity, K(0) x = f_g, and the connection reactions.

use crate::linalg::banded::Pencil;
use crate::linalg::BandedLu;
use crate::system::System;
use crate::SolveError;
use serde::Serialize;

/// Force a connection exerts on its first end (y, z), N.
#[derive(Debug, Clone, Serialize)]
pub struct Reaction {
    /// Connection name.
    pub name: String,
    /// Whether the connection is a bearing.
    pub is_bearing: bool,
    /// y force on end a, N.
    pub force_y: f64,
    /// z force on end a, N.
    pub force_z: f64,
}

/// Static solution.
#[derive(Debug, Clone, Serialize)]
pub struct StaticResult {
    /// Displacements on all DOFs, m / rad.
    pub displacement: Vec<f64>,
    /// Connection reactions.
    pub reactions: Vec<Reaction>,
    /// Largest lateral displacement of a rotor node, m.
    pub max_deflection: f64,
}

/// Solve K(0) x = f_gravity (speed-dependent supports at zero speed).
pub fn static_deflection(sys: &System) -> Result<StaticResult, SolveError> {
    let k0 = sys.k_at(0.0);
    let pencil = Pencil::new(&[&k0], &[]);
    let mut lu = BandedLu::<f64>::new(&pencil.layout);
    pencil.fill(&mut lu, &[1.0]);
    lu.factor().map_err(|p| SolveError::Singular {
        what: "static stiffness".into(),
        hint: format!(
            "the structure is not held against rigid-body motion (check bearings/supports; first zero pivot near DOF {})",
            sys.dofs.label(pencil.layout.perm[p.row])
        ),
    })?;
    let mut b = vec![0.0; sys.n()];
    pencil.layout.to_solver(&sys.gravity, &mut b);
    lu.solve_in_place(&mut b);
    let mut x = vec![0.0; sys.n()];
    pencil.layout.from_solver(&b, &mut x);
    let reactions = sys
        .connections
        .iter()
        .map(|c| {
            let v = c.coefficients.at(0.0);
            let du = crate::system::relative(&c.a, &c.b, &x);
            Reaction {
                name: c.name.clone(),
                is_bearing: c.is_bearing,
                force_y: -(v[0] * du[0] + v[1] * du[1]),
                force_z: -(v[2] * du[0] + v[3] * du[1]),
            }
        })
        .collect();
    let mut max_deflection: f64 = 0.0;
    for r in 0..sys.dofs.rotor_nodes.len() {
        for node in 1..=sys.dofs.rotor_nodes[r] {
            let y = x[sys.dofs.rotor_dof(r, node, 0)];
            let z = x[sys.dofs.rotor_dof(r, node, 1)];
            max_deflection = max_deflection.max(y.hypot(z));
        }
    }
    Ok(StaticResult {
        displacement: x,
        reactions,
        max_deflection,
    })
}
