//! Validation of a parsed [`Model`] (the first problem found, with the dotted path of its field): the order of the checks and the helpers every part uses.

mod ball_bearing;
mod connections;
mod contact;
mod drive;
mod global;
mod lumped;
mod rotor;
mod run;
mod stators;

use super::limits;
use super::{Model, Point};
use crate::InputError;

pub(crate) use connections::end_a;
pub(super) use limits::err;

/// A finite number within the magnitude bound of [`limits::MAX_MAGNITUDE`].
pub(super) fn finite(field: &str, v: f64) -> Result<(), InputError> {
    if v.is_finite() {
        limits::bounded(field, v)
    } else {
        Err(err(field, format!("must be a finite number, got {v}")))
    }
}

pub(super) fn positive(field: &str, v: f64) -> Result<(), InputError> {
    finite(field, v)?;
    if v > 0.0 {
        limits::not_tiny(field, v)
    } else {
        Err(err(field, format!("must be > 0, got {v}")))
    }
}

pub(super) fn non_negative(field: &str, v: f64) -> Result<(), InputError> {
    finite(field, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(err(field, format!("must be ≥ 0, got {v}")))
    }
}

/// Every check, in the order that decides which problem is reported first.
pub(super) fn validate(m: &Model) -> Result<(), InputError> {
    rotor::materials(m)?;
    rotor::rotors(m)?;
    stators::bodies(m)?;
    rotor::disks(m)?;
    for (i, c) in m.bearings.iter().enumerate() {
        connections::connection(m, &format!("bearing[{i}]"), c, (&m.bearings[..i], &[]))?;
    }
    for (i, c) in m.links.iter().enumerate() {
        connections::connection(m, &format!("link[{i}]"), c, (&m.bearings, &m.links[..i]))?;
    }
    rotor::unbalances(m)?;
    lumped::validate(m)?;
    ball_bearing::validate(m)?;
    run::run_sections(m)?;
    drive::drive(m)?;
    global::damping(m)?;
    global::gravity(m)?;
    Ok(())
}

pub(super) fn rotor_node(
    m: &Model,
    f: &str,
    rotor: Option<&str>,
    node: usize,
) -> Result<usize, InputError> {
    let r = match m.rotor_index(rotor) {
        Some(r) => r,
        None => {
            return Err(match rotor {
                Some(n) => err(format!("{f}.rotor"), format!("no rotor named `{n}`")),
                None => err(
                    format!("{f}.rotor"),
                    "the model has several rotors: name one",
                ),
            })
        }
    };
    let n = m.rotor_node_count(r);
    if node == 0 || node > n {
        return Err(err(
            format!("{f}.node"),
            format!(
                "node {node} does not exist: rotor `{}` has nodes 1..={n}",
                m.rotor_name(r)
            ),
        ));
    }
    Ok(r)
}

pub(super) fn point(m: &Model, f: &str, p: &Point) -> Result<(), InputError> {
    if p.y.is_some() || p.z.is_some() {
        if p.node.is_some() || p.body.is_some() || p.rotor.is_some() {
            return Err(err(
                f,
                "give a point either as `node`/`body` or as DOF labels `y`/`z`, not both",
            ));
        }
        for (dir, label) in [("y", &p.y), ("z", &p.z)] {
            if let Some(l) = label {
                lumped::label(m, &format!("{f}.{dir}"), l)?;
            }
        }
        return Ok(());
    }
    match (p.node, &p.body) {
        (Some(_), Some(_)) => Err(err(f, "give either `node` or `body`, not both")),
        (None, None) => Err(err(f, "missing `node` or `body`")),
        (Some(n), None) => rotor_node(m, f, p.rotor.as_deref(), n).map(|_| ()),
        (None, Some(b)) => {
            if p.rotor.is_some() {
                return Err(err(format!("{f}.rotor"), "a body end takes no rotor"));
            }
            if m.bodies.iter().any(|x| &x.name == b) {
                Ok(())
            } else {
                Err(err(format!("{f}.body"), format!("no body named `{b}`")))
            }
        }
    }
}
