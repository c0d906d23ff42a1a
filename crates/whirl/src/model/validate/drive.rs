//! Validation of the non-ideal `[drive]` (its motor curve, and its exclusions).

use super::super::Model;
use super::err;
use crate::InputError;

/// `[drive]`: a buildable drive, not with `[speed]`, no `[[dof]]` named `spin`.
pub(super) fn drive(m: &Model) -> Result<(), InputError> {
    if let Some(d) = &m.drive {
        d.build()?;
        if m.speed.is_some() {
            return Err(err(
                "drive",
                "a non-ideal drive makes the spin a state: give [speed] (imposed) or [drive], not both",
            ));
        }
        if let Some(i) = m.scalar_dofs.iter().position(|d| d.name == "spin") {
            return Err(err(
                format!("dof[{i}].name"),
                "`spin` is the drive's spin angle: choose another name",
            ));
        }
    }
    Ok(())
}
