//! What a run records: probes on DOFs, on the spin and on the force
//! elements' outputs, from a model's `[[probe]]` sections or the defaults.

use super::{dof, err};
use crate::forces::ForceElement;
use crate::model::{Direction, Model, Quantity};
use crate::system::System;
use crate::InputError;

/// What a probe records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProbeKind {
    /// Displacement (m or rad).
    Displacement,
    /// Velocity.
    Velocity,
    /// Acceleration.
    Acceleration,
    /// Spin speed Ω of the reference rotor, rad/s (`dof` unused).
    Speed,
    /// Spin angle φ, rad (`dof` unused).
    Angle,
    /// Scalar output `output` of force element `element` (see
    /// [`ForceElement::output_names`]; `dof` unused).
    Element {
        /// Index of the element in the run's element list.
        element: usize,
        /// Index of the output.
        output: usize,
    },
}

/// A recorded channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    /// Channel name, e.g. `rotor.n10.y`.
    pub name: String,
    /// Global DOF.
    pub dof: usize,
    /// Quantity.
    pub kind: ProbeKind,
}

impl Probe {
    /// Displacement probe on a DOF, named by the DOF map.
    pub fn displacement(sys: &System, dof: usize) -> Probe {
        Probe {
            name: sys.dofs.label(dof),
            dof,
            kind: ProbeKind::Displacement,
        }
    }
}

/// The probes of a validated model (`[[probe]]`, or the default channels
/// when it has none) on its force elements `elements` (contacts first, in
/// model order) and its drive's spin DOF `spin_dof`.
pub(super) fn model_probes(
    model: &Model,
    sys: &System,
    elements: &[Box<dyn ForceElement>],
    spin_dof: Option<usize>,
) -> Result<Vec<Probe>, InputError> {
    let element_probe = |e: usize, output: &str| {
        let names = elements[e].output_names();
        let o = names
            .iter()
            .position(|n| n.ends_with(&format!(".{output}")))
            .unwrap_or(0);
        Probe {
            name: names[o].clone(),
            dof: 0,
            kind: ProbeKind::Element {
                element: e,
                output: o,
            },
        }
    };
    let mut probes = Vec::new();
    for p in &model.probes {
        let probe = match p.quantity {
            Quantity::Contact => {
                let name = p.contact.clone().unwrap_or_default();
                let e = (0..model.contacts.len())
                    .position(|i| model.contact_name(i) == name)
                    .unwrap_or(0);
                element_probe(e, p.output.as_deref().unwrap_or("normal_force"))
            }
            Quantity::BallBearing => {
                let name = p.bearing.clone().unwrap_or_default();
                let first = format!("{name}.force_y");
                let e = elements
                    .iter()
                    .position(|e| e.output_names().first() == Some(&first))
                    .unwrap_or(0);
                element_probe(e, p.output.as_deref().unwrap_or("force_y"))
            }
            Quantity::Speed => spin_probe(spin_dof, "speed", true),
            Quantity::Angle => spin_probe(spin_dof, "angle", false),
            q => {
                let d = dof(
                    model,
                    sys,
                    (&p.dof, &p.rotor),
                    p.node,
                    &p.body,
                    p.direction.map_or(0, Direction::index),
                );
                let (kind, suffix) = match q {
                    Quantity::Velocity => (ProbeKind::Velocity, ".vel"),
                    Quantity::Acceleration => (ProbeKind::Acceleration, ".acc"),
                    _ => (ProbeKind::Displacement, ""),
                };
                Probe {
                    name: format!("{}{suffix}", sys.dofs.label(d)),
                    dof: d,
                    kind,
                }
            }
        };
        probes.push(Probe {
            name: p.name.clone().unwrap_or(probe.name.clone()),
            ..probe
        });
    }
    if probes.is_empty() {
        // default: y and z at every disk and unbalance node (or body),
        // the scalar DOFs, and the speed
        let mut dofs: Vec<usize> = sys
            .disks
            .iter()
            .map(|d| sys.dofs.rotor_dof(d.rotor, d.node, 0))
            .chain(sys.unbalances.iter().map(|u| u.y))
            .collect();
        dofs.sort_unstable();
        dofs.dedup();
        for d in dofs {
            probes.push(Probe::displacement(sys, d));
            probes.push(Probe::displacement(sys, d + 1));
        }
        for k in 0..sys.dofs.scalar_names.len() {
            probes.push(Probe::displacement(sys, sys.dofs.scalar_dof(k)));
        }
        if spin_dof.is_none() {
            probes.push(spin_probe(None, "speed", true));
        } else {
            // the spin DOF's angle is already a scalar channel; its speed
            probes.push(spin_probe(spin_dof, "speed", true));
        }
        // contacts: normal force and penetration; a moving stator's acceleration
        for (i, c) in model.contacts.iter().enumerate() {
            probes.push(element_probe(i, "normal_force"));
            probes.push(element_probe(i, "penetration"));
            if let Some((k, _)) = c.stator.as_ref().and_then(|b| model.stator_slot(b)) {
                for dir in 0..2 {
                    let d = sys.dofs.body_dof(k, dir);
                    let name = format!("{}.acc", sys.dofs.label(d));
                    if !probes.iter().any(|p| p.name == name) {
                        probes.push(Probe {
                            name,
                            dof: d,
                            kind: ProbeKind::Acceleration,
                        });
                    }
                }
            }
        }
    }
    for (i, p) in probes.iter().enumerate() {
        if probes[..i].iter().any(|q| q.name == p.name) {
            return Err(err(
                format!("probe[{i}]"),
                format!(
                    "records the same channel `{}` as an earlier probe; give it a `name`",
                    p.name
                ),
            ));
        }
    }
    Ok(probes)
}

/// The spin speed (`speed`) or angle probe. The integrators record it
/// from the spin they integrate with — the imposed profile, or a drive's
/// spin DOF — so it keeps its kind either way (the figures find the spin
/// speed by it; a drive's spin angle is no lateral displacement).
fn spin_probe(spin_dof: Option<usize>, name: &str, speed: bool) -> Probe {
    Probe {
        name: name.into(),
        dof: spin_dof.unwrap_or(0),
        kind: if speed {
            ProbeKind::Speed
        } else {
            ProbeKind::Angle
        },
    }
}
