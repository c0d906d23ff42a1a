//! Validation of the model-wide sections `[damping]` and `[gravity]`.

use super::super::Model;
use super::{err, finite, non_negative, positive};
use crate::InputError;

/// `[damping]`: Rayleigh or modal, not both.
pub(super) fn damping(m: &Model) -> Result<(), InputError> {
    if let Some(d) = &m.damping {
        match (&d.rayleigh, &d.modal) {
            (Some(_), Some(_)) => {
                return Err(err(
                    "damping",
                    "give either `rayleigh` or `modal`, not both",
                ))
            }
            (None, None) => {
                return Err(err(
                    "damping",
                    "give `rayleigh = { alpha, beta }` or `modal = { zeta = [..] }`",
                ))
            }
            (Some(r), None) => {
                non_negative("damping.rayleigh.alpha", r.alpha)?;
                non_negative("damping.rayleigh.beta", r.beta)?;
            }
            (None, Some(md)) => {
                for (k, z) in md.zeta.iter().enumerate() {
                    non_negative(&format!("damping.modal.zeta[{k}]"), *z)?;
                    if *z >= 1.0 {
                        return Err(err(
                            format!("damping.modal.zeta[{k}]"),
                            format!("damping ratio must be < 1, got {z}"),
                        ));
                    }
                }
                if let Some(f) = md.frequencies_hz {
                    positive("damping.modal.frequencies_hz[0]", f[0])?;
                    positive("damping.modal.frequencies_hz[1]", f[1])?;
                    if f[0] == f[1] {
                        return Err(err(
                            "damping.modal.frequencies_hz",
                            "the two frequencies must differ",
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// `[gravity]`.
pub(super) fn gravity(m: &Model) -> Result<(), InputError> {
    if let Some(g) = &m.gravity {
        finite("gravity.y", g.y)?;
        finite("gravity.z", g.z)?;
    }
    Ok(())
}
