//! Validation of the stators: lumped `[[body]]` and `[[pin]]` stators (one namespace).

use super::super::Model;
use super::{err, finite, non_negative, positive};
use crate::InputError;

pub(super) fn bodies(m: &Model) -> Result<(), InputError> {
    for (i, b) in m.bodies.iter().enumerate() {
        let f = format!("body[{i}]");
        if b.name.trim().is_empty() {
            return Err(err(format!("{f}.name"), "must not be empty"));
        }
        if m.bodies[..i].iter().any(|o| o.name == b.name) {
            return Err(err(
                format!("{f}.name"),
                format!("duplicate body name `{}`", b.name),
            ));
        }
        positive(&format!("{f}.mass"), b.mass)?;
        non_negative(&format!("{f}.ky"), b.ky)?;
        non_negative(&format!("{f}.kz"), b.kz)?;
        non_negative(&format!("{f}.cy"), b.cy)?;
        non_negative(&format!("{f}.cz"), b.cz)?;
    }
    for (i, p) in m.pins.iter().enumerate() {
        let f = format!("pin[{i}]");
        if p.name.trim().is_empty() {
            return Err(err(format!("{f}.name"), "must not be empty"));
        }
        if m.bodies.iter().any(|o| o.name == p.name) || m.pins[..i].iter().any(|o| o.name == p.name)
        {
            return Err(err(
                format!("{f}.name"),
                format!(
                    "duplicate stator name `{}` (bodies and pins share one namespace)",
                    p.name
                ),
            ));
        }
        finite(&format!("{f}.angle_deg"), p.angle_deg)?;
        if !m.materials.iter().any(|x| x.name == p.material) {
            return Err(err(
                format!("{f}.material"),
                format!("no material named `{}`", p.material),
            ));
        }
        positive(&format!("{f}.length"), p.length)?;
        positive(&format!("{f}.area"), p.area)?;
        positive(&format!("{f}.support_stiffness"), p.support_stiffness)?;
        non_negative(&format!("{f}.support_damping"), p.support_damping)?;
    }
    Ok(())
}
