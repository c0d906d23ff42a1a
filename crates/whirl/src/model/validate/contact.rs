//! Validation of the `[[contact]]` rubs and impacts: placement, geometry, force law and friction.

use super::super::limits;
use super::super::{ContactSpec, FrictionModel, GeometryKind, LawKind, Method, Model};
use super::{err, finite, non_negative, positive, rotor_node};
use crate::InputError;

/// `[[contact]]`.
pub(super) fn contacts(m: &Model) -> Result<(), InputError> {
    for (i, c) in m.contacts.iter().enumerate() {
        let f = format!("contact[{i}]");
        unique_name(m, i, &f)?;
        sides(m, &f, c)?;
        geometry(&f, c)?;
        law(m, &f, c)?;
        friction(&f, c)?;
    }
    Ok(())
}

/// A non-empty name no earlier contact has.
fn unique_name(m: &Model, i: usize, f: &str) -> Result<(), InputError> {
    let name = m.contact_name(i);
    if name.trim().is_empty() {
        return Err(err(format!("{f}.name"), "must not be empty"));
    }
    if (0..i).any(|j| m.contact_name(j) == name) {
        return Err(err(
            format!("{f}.name"),
            format!("duplicate contact name `{name}`"),
        ));
    }
    Ok(())
}

/// The rotor side (a node or a body), the stator side and the offset.
fn sides(m: &Model, f: &str, c: &ContactSpec) -> Result<(), InputError> {
    match (c.node, &c.body) {
        (Some(_), Some(_)) => {
            return Err(err(
                f,
                "give the rotor side either as `node` or as `body`, not both",
            ))
        }
        (None, None) => {
            return Err(err(
                format!("{f}.node"),
                "missing `node` (the rotor node of the contact) or `body` (a lumped disc)",
            ))
        }
        (Some(n), None) => {
            rotor_node(m, f, c.rotor.as_deref(), n)?;
        }
        (None, Some(b)) => {
            if c.rotor.is_some() {
                return Err(err(format!("{f}.rotor"), "a body contact takes no rotor"));
            }
            if !m.bodies.iter().any(|x| &x.name == b) {
                return Err(err(format!("{f}.body"), format!("no body named `{b}`")));
            }
            if c.stator.as_deref() == Some(b.as_str()) {
                return Err(err(
                    format!("{f}.stator"),
                    "the stator is the rotor body itself",
                ));
            }
        }
    }
    if c.geometry != GeometryKind::Blades && (c.blades.is_some() || !c.gap_zones.is_empty()) {
        return Err(err(
            format!("{f}.blades"),
            "`blades` and `gap_zones` belong to geometry = \"blades\"",
        ));
    }
    if let Some(b) = &c.stator {
        if m.stator_slot(b).is_none() {
            return Err(err(
                format!("{f}.stator"),
                format!("no body or pin named `{b}`"),
            ));
        }
    }
    finite(&format!("{f}.offset[0]"), c.offset[0])?;
    finite(&format!("{f}.offset[1]"), c.offset[1])?;
    Ok(())
}

/// The clearances, blades or stops of the geometry, and the rotor radius.
fn geometry(f: &str, c: &ContactSpec) -> Result<(), InputError> {
    match c.geometry {
        GeometryKind::Annular => {
            match c.clearance {
                Some(x) => non_negative(&format!("{f}.clearance"), x)?,
                None => {
                    return Err(err(
                        format!("{f}.clearance"),
                        "an annular contact needs `clearance`",
                    ))
                }
            }
            if !c.stops.is_empty() {
                return Err(err(format!("{f}.stops"), "an annular contact has no stops"));
            }
        }
        GeometryKind::Blades => {
            match c.clearance {
                Some(x) => positive(&format!("{f}.clearance"), x)?,
                None => {
                    return Err(err(
                        format!("{f}.clearance"),
                        "a blade contact needs `clearance` (the nominal blade–casing gap δ0)",
                    ))
                }
            }
            match c.blades {
                Some(n) => limits::count(&format!("{f}.blades"), n, limits::MAX_BLADES, "blades")?,
                None => {
                    return Err(err(
                        format!("{f}.blades"),
                        "a blade contact needs the number of blades `blades` ≥ 1",
                    ))
                }
            }
            if !c.stops.is_empty() {
                return Err(err(format!("{f}.stops"), "a blade contact has no stops"));
            }
            for (k, z) in c.gap_zones.iter().enumerate() {
                let g = format!("{f}.gap_zones[{k}]");
                finite(&format!("{g}.location_deg"), z.location_deg)?;
                positive(&format!("{g}.range_deg"), z.range_deg)?;
                if z.range_deg > 180.0 {
                    return Err(err(
                        format!("{g}.range_deg"),
                        format!(
                            "must be ≤ 180 (the taper spans ±range), got {}",
                            z.range_deg
                        ),
                    ));
                }
                non_negative(&format!("{g}.depth"), z.depth)?;
                if z.depth >= c.clearance.unwrap_or(0.0) {
                    return Err(err(
                        format!("{g}.depth"),
                        format!(
                            "a reduction of {} m closes the gap of {} m entirely",
                            z.depth,
                            c.clearance.unwrap_or(0.0)
                        ),
                    ));
                }
            }
        }
        GeometryKind::Stops | GeometryKind::Pins => {
            if c.clearance.is_some() {
                return Err(err(
                    format!("{f}.clearance"),
                    "stops and pins give a clearance each, in `stops`",
                ));
            }
            if c.stops.is_empty() {
                return Err(err(
                    format!("{f}.stops"),
                    "needs at least one `{ angle_deg, clearance }`",
                ));
            }
            for (k, s) in c.stops.iter().enumerate() {
                finite(&format!("{f}.stops[{k}].angle_deg"), s.angle_deg)?;
                non_negative(&format!("{f}.stops[{k}].clearance"), s.clearance)?;
            }
        }
    }
    if let Some(r) = c.radius {
        non_negative(&format!("{f}.radius"), r)?;
    }
    if c.geometry == GeometryKind::Pins {
        match c.radius {
            Some(r) if r > 0.0 => {}
            _ => {
                return Err(err(
                    format!("{f}.radius"),
                    "pins need the rotor radius `radius` > 0",
                ))
            }
        }
    }
    Ok(())
}

/// The force law: stiffness, penetration tolerance, exponent, damping, restitution.
fn law(m: &Model, f: &str, c: &ContactSpec) -> Result<(), InputError> {
    positive(&format!("{f}.stiffness"), c.stiffness)?;
    let augmented = c.law == LawKind::AugmentedLagrangian;
    match (augmented, c.penetration_tolerance) {
        (true, Some(tol)) => positive(&format!("{f}.penetration_tolerance"), tol)?,
        (true, None) => {
            return Err(err(
                format!("{f}.penetration_tolerance"),
                "the augmented_lagrangian law needs `penetration_tolerance` (m): the penetration its multiplier updates reduce every closed point to",
            ))
        }
        (false, Some(_)) => {
            return Err(err(
                format!("{f}.penetration_tolerance"),
                "only the augmented_lagrangian law takes `penetration_tolerance`",
            ))
        }
        (false, None) => {}
    }
    if augmented {
        if let Some(s) = &m.solver {
            if s.method != Method::GeneralizedAlpha {
                return Err(err(
                    format!("{f}.law"),
                    "the augmented_lagrangian law makes the contact rigid: it needs solver.method = \"generalized_alpha\" (rho_inf = 0 recommended); under newmark a rigid contact chatters and the explicit methods cannot update its multipliers (docs/validation.md)",
                ));
            }
        }
    }
    let hertzian = !matches!(c.law, LawKind::Penalty | LawKind::AugmentedLagrangian);
    let hysteresis = matches!(
        c.law,
        LawKind::HuntCrossley | LawKind::LankaraniNikravesh | LawKind::Flores
    );
    if let Some(n) = c.exponent {
        if !hertzian {
            return Err(err(
                format!("{f}.exponent"),
                "the penalty and augmented_lagrangian laws are linear: no exponent",
            ));
        }
        positive(&format!("{f}.exponent"), n)?;
    }
    if (hertzian || augmented) && (c.damping.is_some() || c.damping_mode.is_some()) {
        return Err(err(
            format!("{f}.damping"),
            "`damping` and `damping_mode` belong to the penalty law; the Hertz-type laws dissipate through `restitution`, the augmented Lagrangian has none",
        ));
    }
    if let Some(x) = c.damping {
        non_negative(&format!("{f}.damping"), x)?;
    }
    // Hunt–Crossley's own form: a damping factor instead of restitution
    let hunt = c.law == LawKind::HuntCrossley;
    if let Some(a) = c.damping_factor {
        if !hunt {
            return Err(err(
                format!("{f}.damping_factor"),
                "only the hunt_crossley law takes `damping_factor` (its own form Kδⁿ(1 + αδ̇))",
            ));
        }
        if c.restitution.is_some() {
            return Err(err(
                format!("{f}.damping_factor"),
                "give either `restitution` (δ̇⁻ latched at each impact) or `damping_factor` (a constant α), not both",
            ));
        }
        non_negative(&format!("{f}.damping_factor"), a)?;
        return Ok(());
    }
    match (hysteresis, c.restitution) {
        (false, Some(e)) if augmented => {
            finite(&format!("{f}.restitution"), e)?;
            if !(0.0..=1.0).contains(&e) {
                return Err(err(
                    format!("{f}.restitution"),
                    format!("the restitution of the rigid impacts must lie in [0, 1], got {e}"),
                ));
            }
        }
        (true, Some(e)) => {
            finite(&format!("{f}.restitution"), e)?;
            if !(e > 0.0 && e <= 1.0) {
                return Err(err(
                    format!("{f}.restitution"),
                    format!("must lie in (0, 1], got {e}"),
                ));
            }
        }
        (true, None) => {
            return Err(err(
                format!("{f}.restitution"),
                if hunt {
                    "this law needs the coefficient of restitution `restitution` (or, for Hunt–Crossley's own memoryless form, the damping factor `damping_factor`, s/m)"
                } else {
                    "this law needs the coefficient of restitution `restitution`"
                },
            ))
        }
        (false, Some(_)) => return Err(err(
            format!("{f}.restitution"),
            "only the hunt_crossley, lankarani_nikravesh, flores and augmented_lagrangian laws take `restitution`",
        )),
        (false, None) => {}
    }
    Ok(())
}

/// Friction: the coefficient, the radius it needs and the friction model's options.
fn friction(f: &str, c: &ContactSpec) -> Result<(), InputError> {
    non_negative(&format!("{f}.friction"), c.friction)?;
    if c.friction > 0.0 && c.radius.is_none() {
        return Err(err(
            format!("{f}.radius"),
            "friction needs the rotor radius at the contact `radius` (the arm of the sliding velocity Ω·R)",
        ));
    }
    let stick = c.friction_model == FrictionModel::StickSlip;
    if let Some(v) = c.slip_velocity {
        if stick {
            return Err(err(
                format!("{f}.slip_velocity"),
                "friction_model = \"stick_slip\" has no regularisation velocity (it sticks through `stick_stiffness`)",
            ));
        }
        if c.friction_model == FrictionModel::SpinCoulomb {
            return Err(err(
                format!("{f}.slip_velocity"),
                "friction_model = \"spin_coulomb\" has no regularisation velocity (its stick rule is exact; \"spin_tanh\" is the regularised variant)",
            ));
        }
        positive(&format!("{f}.slip_velocity"), v)?;
    }
    if let Some(k) = c.stick_stiffness {
        if !stick {
            return Err(err(
                format!("{f}.stick_stiffness"),
                "only friction_model = \"stick_slip\" takes `stick_stiffness`",
            ));
        }
        positive(&format!("{f}.stick_stiffness"), k)?;
    }
    Ok(())
}
