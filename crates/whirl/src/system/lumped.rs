//! Assembly of the lumped parts of a model: `[[dof]]` masses and ground
//! springs, `[[matrix]]` blocks, and the linear references of the nonlinear
//! supports — a radial spring's k_L and c (its cubic term is a force
//! element), a loose support's locked state k₂, c₂ (the force element adds
//! the loose state's difference). Linear analyses (modal, Campbell,
//! unbalance response) therefore see the shaft's linear stiffness and the
//! pedestal locked.

use super::dofs::{end_b, point_dofs};
use super::{for_each_pair, DofMap};
use crate::linalg::Triplets;
use crate::model::Model;
use crate::InputError;

fn missing(field: String) -> InputError {
    InputError::field(field, "refers to a DOF that does not exist")
}

/// Add the lumped parts to [M, C, G, K, K_Ω²]; returns the mass they add along
/// lateral directions (for the total mass).
pub(super) fn assemble(
    model: &Model,
    dofs: &DofMap,
    [m, c, g, k, k2]: [&mut Triplets; 5],
) -> Result<f64, InputError> {
    let mut mass = 0.0;
    for (i, d) in model.scalar_dofs.iter().enumerate() {
        let x = dofs.scalar_dof(i);
        m.add(x, x, d.mass);
        k.add(x, x, d.stiffness);
        c.add(x, x, d.damping);
        if d.direction.is_some() {
            mass += d.mass;
        }
    }
    for (bi, b) in model.matrices.iter().enumerate() {
        let idx = b
            .dofs
            .iter()
            .enumerate()
            .map(|(l, label)| {
                dofs.find(label)
                    .ok_or_else(|| missing(format!("matrix[{bi}].dofs[{l}]")))
            })
            .collect::<Result<Vec<usize>, _>>()?;
        for (target, a) in [
            (&mut *m, &b.mass),
            (&mut *c, &b.damping),
            (&mut *g, &b.gyroscopic),
            (&mut *k, &b.stiffness),
            (&mut *k2, &b.spin_softening),
        ] {
            for (p, row) in a.iter().enumerate() {
                for (q, v) in row.iter().enumerate() {
                    target.add(idx[p], idx[q], *v);
                }
            }
        }
    }
    for (i, s) in model.radial_springs.iter().enumerate() {
        let (a, b) = radial_ends(model, dofs, i)?;
        let (kl, _) = radial_coefficients(model, s);
        let kk = [[kl, 0.0], [0.0, kl]];
        let cc = [[s.damping, 0.0], [0.0, s.damping]];
        for_each_pair(&a, &b, kk, cc, |r, col, kv, cv| {
            k.add(r, col, kv);
            c.add(r, col, cv);
        });
    }
    for (i, l) in model.looseness.iter().enumerate() {
        let (x, r) = looseness_dofs(model, dofs, i)?;
        let mut put = |p: usize, q: usize, sign: f64| {
            k.add(p, q, sign * l.locked_stiffness);
            c.add(p, q, sign * l.locked_damping);
        };
        put(x, x, 1.0);
        if let Some(r) = r {
            put(r, r, 1.0);
            put(x, r, -1.0);
            put(r, x, -1.0);
        }
    }
    for (i, a) in model.absorbers.iter().enumerate() {
        let ([y, z], slide) = absorber_dofs(model, dofs, i)?;
        // the constant diagonal of the absorber's mass (the coupling turns
        // with the disc: forces::absorber)
        for d in [y, z, slide] {
            m.add(d, d, a.mass);
        }
        mass += a.mass;
    }
    Ok(mass)
}

/// The two ends of `[[radial_spring]]` number i (b: ground when absent).
pub(crate) fn radial_ends(
    model: &Model,
    dofs: &DofMap,
    i: usize,
) -> Result<(super::End, super::End), InputError> {
    let s = &model.radial_springs[i];
    let f = format!("radial_spring[{i}]");
    let a = point_dofs(model, dofs, &s.a).ok_or_else(|| missing(format!("{f}.a")))?;
    let b = end_b(model, dofs, s.b.as_ref()).ok_or_else(|| missing(format!("{f}.b")))?;
    Ok((a, b))
}

/// The loose DOF of `[[looseness]]` number i and the DOF it hangs on (None: ground).
pub(crate) fn looseness_dofs(
    model: &Model,
    dofs: &DofMap,
    i: usize,
) -> Result<(usize, Option<usize>), InputError> {
    let l = &model.looseness[i];
    let f = format!("looseness[{i}]");
    let x = dofs
        .find(&l.dof)
        .ok_or_else(|| missing(format!("{f}.dof")))?;
    let on = match &l.relative_to {
        Some(r) => Some(
            dofs.find(r)
                .ok_or_else(|| missing(format!("{f}.relative_to")))?,
        ),
        None => None,
    };
    Ok((x, on))
}

/// The disc's (y, z) DOFs and the slide DOF of `[[absorber]]` number i.
pub(crate) fn absorber_dofs(
    model: &Model,
    dofs: &DofMap,
    i: usize,
) -> Result<([usize; 2], usize), InputError> {
    let a = &model.absorbers[i];
    let f = format!("absorber[{i}]");
    let bi = model
        .bodies
        .iter()
        .position(|b| b.name == a.body)
        .ok_or_else(|| missing(format!("{f}.body")))?;
    let slide = dofs
        .find(&a.dof)
        .ok_or_else(|| missing(format!("{f}.dof")))?;
    Ok(([dofs.body_dof(bi, 0), dofs.body_dof(bi, 1)], slide))
}

/// (k_L, k_α) of a radial spring: given, or from its shaft (eq. 22); k_α = 0
/// when the geometric nonlinearity is switched off.
pub fn radial_coefficients(model: &Model, s: &crate::model::RadialSpring) -> (f64, f64) {
    let (kl, ka) = match &s.shaft {
        Some(sh) => {
            let e = model
                .material(&sh.material)
                .map_or(f64::NAN, |m| m.youngs_modulus);
            sh.coefficients(e)
        }
        None => (s.stiffness.unwrap_or(0.0), s.cubic_stiffness.unwrap_or(0.0)),
    };
    (kl, if s.geometric_nonlinearity { ka } else { 0.0 })
}
