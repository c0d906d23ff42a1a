//! The force elements of a model: its contacts, the nonlinear parts of its
//! supports (cubic radial springs, looseness, absorbers, ball bearings) and
//! a non-ideal drive, in the order the integrators and probes index them.

use super::err;
use crate::forces::contact::{Contact, DampingMode, Friction, Geometry, NormalLaw};
use crate::forces::ForceElement;
use crate::model::drive::DriveSpec;
use crate::model::{ContactSpec, FrictionModel, GeometryKind, LawKind, Model};
use crate::system::System;
use crate::InputError;

/// The force elements of a validated model: the contacts (in model order:
/// element i is `[[contact]]` i), then the supports' nonlinear parts
/// ([`support_elements`]), then the drive (with a non-ideal drive on spin
/// DOF `spin_dof`; the loads' unbalances move into it). `implicit`: the
/// run's method is an implicit one, which refuses what its drive path
/// cannot do.
pub(super) fn model_elements(
    model: &Model,
    sys: &System,
    drive: Option<&DriveSpec>,
    spin_dof: Option<usize>,
    implicit: bool,
    loads: &mut super::Loads,
) -> Result<Vec<Box<dyn ForceElement>>, InputError> {
    let mut elements: Vec<Box<dyn ForceElement>> = (0..model.contacts.len())
        .map(|i| {
            let c = contact_element(model, sys, i);
            // a drive's spin feels the friction torque, and paper 004's
            // law holds it at rest against the drive's torque there
            Box::new(match (spin_dof, drive) {
                (Some(k), Some(d)) => c
                    .on_spin(k)
                    .with_spin_stick(d.motor.torque(0.0).0 - d.load_torque),
                _ => c,
            }) as Box<dyn ForceElement>
        })
        .collect();
    if spin_dof.is_some() && implicit {
        // the contacts are the first elements, in model order
        if let Some(i) = elements.iter().position(|e| e.has_multipliers()) {
            return Err(err(
                format!("contact[{i}].law"),
                "a rigid (augmented_lagrangian) contact is not yet supported with a non-ideal drive ([drive]) on the implicit methods: use a penalty or Hertz-type law",
            ));
        }
    }
    if spin_dof.is_some() && implicit && !model.ball_bearings.is_empty() {
        // the ball set turns with the spin: its ∂f/∂φ column is not in
        // the implicit drive path's Newton matrix
        return Err(err(
            "ball_bearing[0]",
            "a ball bearing with a non-ideal drive ([drive]) needs an explicit method (\"dopri5\" or \"rk4\")",
        ));
    }
    elements.extend(support_elements(model, sys)?);
    if let (Some(d), Some(spin)) = (drive, spin_dof) {
        // the unbalances move from the loads into the drive (their φ̈
        // term is a mass coupling once the spin is a state)
        if let Some(i) = model
            .unbalances
            .iter()
            .position(|u| u.change_time.is_some() || u.change_rev.is_some())
        {
            return Err(err(
                format!("unbalance[{i}].change_time"),
                "a sudden unbalance change is not supported with a non-ideal drive ([drive])",
            ));
        }
        let unb: Vec<(f64, f64, f64, usize, usize)> = loads
            .unbalances
            .drain(..)
            .map(|u| (u.me, u.phase, u.speed_ratio, u.y, u.z))
            .collect();
        elements.push(Box::new(crate::forces::drive::DriveElement::new(
            spin,
            d.motor.clone(),
            d.load_torque,
            d.viscous_torque,
            &unb,
        )));
    }
    Ok(elements)
}

/// The nonlinear parts of the supports: the cubic term of every radial
/// spring that has one, every loose support, every absorber, then every
/// ball bearing, in file order.
pub(super) fn support_elements(
    model: &Model,
    sys: &System,
) -> Result<Vec<Box<dyn ForceElement>>, InputError> {
    use crate::forces::absorber::Absorber;
    use crate::forces::looseness::Looseness;
    use crate::forces::radial::RadialCubic;
    let mut out: Vec<Box<dyn ForceElement>> = Vec::new();
    for (i, s) in model.radial_springs.iter().enumerate() {
        let (kl, ka) = crate::system::radial_coefficients(model, s);
        if ka == 0.0 {
            continue;
        }
        let (a, b) = crate::system::radial_ends(model, &sys.dofs, i)?;
        let name = s
            .name
            .clone()
            .unwrap_or_else(|| format!("radial_spring{}", i + 1));
        out.push(Box::new(RadialCubic::new(&name, a, b, kl, ka)));
    }
    for (i, l) in model.looseness.iter().enumerate() {
        let (x, on) = crate::system::looseness_dofs(model, &sys.dofs, i)?;
        let name = l
            .name
            .clone()
            .unwrap_or_else(|| format!("looseness{}", i + 1));
        out.push(Box::new(Looseness::new(
            &name,
            x,
            on,
            l.gap,
            (l.loose_stiffness, l.loose_damping),
            (l.locked_stiffness, l.locked_damping),
        )));
    }
    for (i, a) in model.absorbers.iter().enumerate() {
        let (disc, slide) = crate::system::absorber_dofs(model, &sys.dofs, i)?;
        let name = a
            .name
            .clone()
            .unwrap_or_else(|| format!("absorber{}", i + 1));
        out.push(Box::new(Absorber::new(
            &name,
            disc,
            slide,
            (a.mass, a.stiffness, a.damping),
            a.offset,
            a.angle_deg.to_radians(),
        )));
    }
    out.extend(ball_bearing_elements(model, sys)?);
    Ok(out)
}

/// The model's `[[ball_bearing]]` elements, in file order (also the
/// nonlinear supports the linear analyses linearise about the static
/// equilibrium: `solve::statics::linearized`).
pub fn ball_bearing_elements(
    model: &Model,
    sys: &System,
) -> Result<Vec<Box<dyn ForceElement>>, InputError> {
    use crate::forces::ball_bearing::BallBearing;
    let mut out: Vec<Box<dyn ForceElement>> = Vec::new();
    for (i, b) in model.ball_bearings.iter().enumerate() {
        let f = format!("ball_bearing[{i}]");
        let missing = |end: &str| err(format!("{f}.{end}"), "does not name DOFs of this model");
        let a = crate::system::assemble::point_dofs(model, &sys.dofs, &b.a)
            .ok_or_else(|| missing("a"))?;
        let o = crate::system::assemble::end_b(model, &sys.dofs, b.b.as_ref())
            .ok_or_else(|| missing("b"))?;
        out.push(Box::new(
            BallBearing::new(
                &model.ball_bearing_name(i),
                a,
                o,
                b.balls,
                (b.contact_stiffness, b.exponent, b.clearance),
                model.ball_bearing_raceways(i),
            )
            .with_cage_angle(b.cage_angle_deg.to_radians())
            .with_smoothing(b.smoothing),
        ));
    }
    Ok(out)
}

/// The (y, z) DOFs of `[[ball_bearing]]` number i's inner ring and of its
/// outer ring (None: ground, or a ring without both lateral DOFs).
pub fn ball_bearing_dofs(
    model: &Model,
    sys: &System,
    i: usize,
) -> Option<([usize; 2], Option<[usize; 2]>)> {
    let b = model.ball_bearings.get(i)?;
    let both = |e: crate::system::End| match e {
        [Some(y), Some(z)] => Some([y, z]),
        _ => None,
    };
    let inner = both(crate::system::assemble::point_dofs(model, &sys.dofs, &b.a)?)?;
    let outer = crate::system::assemble::end_b(model, &sys.dofs, b.b.as_ref()).and_then(both);
    Some((inner, outer))
}

/// The (y, z) DOFs of a contact's rotor side: its rotor node or its body
/// (None for a dangling reference; validated models have none).
pub fn contact_rotor_dofs(model: &Model, sys: &System, c: &ContactSpec) -> Option<[usize; 2]> {
    let point = crate::model::Point {
        rotor: c.rotor.clone(),
        node: c.node,
        body: c.body.clone(),
        ..Default::default()
    };
    match crate::system::assemble::point_dofs(model, &sys.dofs, &point)? {
        [Some(y), Some(z)] => Some([y, z]),
        _ => None,
    }
}

/// The contact element of `[[contact]]` number i (validated).
fn contact_element(model: &Model, sys: &System, i: usize) -> Contact {
    let c = &model.contacts[i];
    let rotor = contact_rotor_dofs(model, sys, c).unwrap_or([0, 1]);
    // a body stator moves in (y, z); a pin stator along its axis (tip DOF)
    let slot = c.stator.as_ref().and_then(|b| model.stator_slot(b));
    let stator = slot.map(|(k, _)| [sys.dofs.body_dof(k, 0), sys.dofs.body_dof(k, 1)]);
    let stops: Vec<(f64, f64)> = c
        .stops
        .iter()
        .map(|s| (s.angle_deg.to_radians(), s.clearance))
        .collect();
    let radius = c.radius.unwrap_or(0.0);
    let geometry = match c.geometry {
        GeometryKind::Annular => Geometry::Annular {
            clearance: c.clearance.unwrap_or(0.0),
        },
        GeometryKind::Stops => Geometry::Stops { stops },
        GeometryKind::Pins => Geometry::Pins {
            pins: stops,
            radius,
        },
        GeometryKind::Blades => Geometry::blades(
            c.blades.unwrap_or(1),
            c.clearance.unwrap_or(0.0),
            c.gap_zones.clone(),
        ),
    };
    let (k, n, e) = (
        c.stiffness,
        c.exponent.unwrap_or(1.5),
        c.restitution.unwrap_or(1.0),
    );
    let law = match c.law {
        LawKind::Penalty => NormalLaw::Penalty {
            k,
            c: c.damping.unwrap_or(0.0),
            mode: c.damping_mode.unwrap_or(DampingMode::Floor),
        },
        LawKind::Hertz => NormalLaw::Hertz { k, n },
        LawKind::HuntCrossley => match c.damping_factor {
            Some(alpha) => NormalLaw::HuntCrossleyFactor { k, n, alpha },
            None => NormalLaw::HuntCrossley { k, n, e },
        },
        LawKind::LankaraniNikravesh => NormalLaw::LankaraniNikravesh { k, n, e },
        LawKind::Flores => NormalLaw::Flores { k, n, e },
        LawKind::AugmentedLagrangian => NormalLaw::AugmentedLagrangian {
            k,
            tol: c.penetration_tolerance.unwrap_or(f64::NAN),
            e: c.restitution.unwrap_or(0.0),
        },
    };
    let velocity = c.slip_velocity.unwrap_or(1e-3);
    let friction = match (c.friction > 0.0, c.friction_model) {
        (false, _) => Friction::None,
        (true, FrictionModel::Tanh) => Friction::Tanh {
            mu: c.friction,
            velocity,
        },
        (true, FrictionModel::Linear) => Friction::Linear {
            mu: c.friction,
            velocity,
        },
        (true, FrictionModel::StickSlip) => Friction::StickSlip {
            mu: c.friction,
            // default: the normal stiffness, set once the element exists
            stiffness: c.stick_stiffness.unwrap_or(0.0),
        },
        (true, FrictionModel::SpinCoulomb) => Friction::SpinCoulomb { mu: c.friction },
        (true, FrictionModel::SpinTanh) => Friction::SpinTanh {
            mu: c.friction,
            velocity,
        },
    };
    let mut el = Contact::new(
        &model.contact_name(i),
        rotor,
        stator,
        geometry,
        law,
        friction,
        radius,
    );
    if let (Some([tip, _]), Some((_, Some(axis)))) = (stator, slot) {
        el = el.on_pin(tip, axis);
    }
    // a body rotor (lumped disc) spins with the reference speed
    el.speed_ratio = match (&c.body, model.rotor_index(c.rotor.as_deref())) {
        (None, Some(r)) => model.rotors[r].speed_ratio,
        _ => 1.0,
    };
    el.offset = c.offset;
    let normal = el.normal_stiffness();
    if let (Friction::StickSlip { stiffness, .. }, None) = (&mut el.friction, c.stick_stiffness) {
        *stiffness = normal;
    }
    el
}
