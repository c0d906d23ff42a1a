//! Validation of the run sections: `[speed]`, `[solver]`, `[[excitation]]`, `[[probe]]` and `[[initial]]`.

use super::super::limits;
use super::super::{Direction, ExcitationKind, Method, Model, Point, ProbeSpec, Quantity};
use super::{ball_bearing, contact, err, finite, lumped, non_negative, point, positive};
use crate::InputError;

/// `[speed]`, `[solver]`, `[[excitation]]`, `[[probe]]`, `[[initial]]`.
pub(super) fn run_sections(m: &Model) -> Result<(), InputError> {
    speed(m)?;
    solver(m)?;
    excitations(m)?;
    probes(m)?;
    contact::contacts(m)?;
    initial(m)
}

/// `[speed]`: a constant speed, a ramp or a table.
fn speed(m: &Model) -> Result<(), InputError> {
    if let Some(sp) = &m.speed {
        if sp.rpm.is_some() && sp.rad_s.is_some() {
            return Err(err(
                "speed.rad_s",
                "give the speed either in `rpm` or in `rad_s`, not both",
            ));
        }
        let (constant, field) = match sp.rad_s {
            Some(w) => (Some(w), "speed.rad_s"),
            None => (sp.rpm, "speed.rpm"),
        };
        match (constant, &sp.ramp, &sp.table) {
            (Some(r), None, None) => finite(field, r)?,
            (None, Some(r), None) => {
                finite("speed.ramp.from_rpm", r.from_rpm)?;
                finite("speed.ramp.to_rpm", r.to_rpm)?;
                non_negative("speed.ramp.start", r.start)?;
                finite("speed.ramp.end", r.end)?;
                if r.end <= r.start {
                    return Err(err(
                        "speed.ramp.end",
                        format!("must be after `start` ({}), got {}", r.start, r.end),
                    ));
                }
            }
            (None, None, Some(t)) => {
                if t.time.is_empty() || t.time.len() != t.rpm.len() {
                    return Err(err(
                        "speed.table.rpm",
                        format!(
                            "needs one speed per time ({} times, {} speeds), at least one",
                            t.time.len(),
                            t.rpm.len()
                        ),
                    ));
                }
                for (k, (&a, &w)) in t.time.iter().zip(&t.rpm).enumerate() {
                    finite(&format!("speed.table.time[{k}]"), a)?;
                    finite(&format!("speed.table.rpm[{k}]"), w)?;
                    if k > 0 && a <= t.time[k - 1] {
                        return Err(err(
                            format!("speed.table.time[{k}]"),
                            "times must be strictly increasing",
                        ));
                    }
                }
            }
            _ => {
                return Err(err(
                    "speed",
                    "give exactly one of `rpm`, `ramp = { .. }`, `table = { .. }`",
                ))
            }
        }
    }
    Ok(())
}

/// `[solver]`: the method and the options it uses.
fn solver(m: &Model) -> Result<(), InputError> {
    if let Some(s) = &m.solver {
        positive("solver.t_end", s.t_end)?;
        let implicit = matches!(
            s.method,
            Method::Newmark | Method::Hht | Method::GeneralizedAlpha
        );
        let fixed = implicit || s.method == Method::Rk4;
        let name = format!("{:?}", s.method).to_lowercase();
        let only = |field: &str, given: bool, ok: bool, for_what: &str| {
            if given && !ok {
                Err(err(
                    format!("solver.{field}"),
                    format!("is only used by {for_what}, not by method `{name}`"),
                ))
            } else {
                Ok(())
            }
        };
        match s.dt {
            Some(dt) => positive("solver.dt", dt)?,
            None if fixed => {
                return Err(err(
                    "solver.dt",
                    format!("method `{name}` needs a time step `dt`"),
                ))
            }
            None => {}
        }
        only("dt", s.dt.is_some(), fixed, "the fixed-step methods")?;
        if let (Some(dt), true) = (s.dt, fixed) {
            let steps = (s.t_end / dt).ceil();
            if steps > limits::MAX_STEPS {
                return Err(err(
                    "solver.dt",
                    format!(
                        "t_end/dt = {steps:.3e} steps is more than the {:.0e} a fixed-step run may take: raise `dt` or shorten `t_end`",
                        limits::MAX_STEPS
                    ),
                ));
            }
        }
        only("alpha", s.alpha.is_some(), s.method == Method::Hht, "`hht`")?;
        if let Some(a) = s.alpha {
            finite("solver.alpha", a)?;
            if !(-1.0 / 3.0..=0.0).contains(&a) {
                return Err(err(
                    "solver.alpha",
                    format!("must lie in [−1/3, 0], got {a}"),
                ));
            }
        }
        only(
            "rho_inf",
            s.rho_inf.is_some(),
            s.method == Method::GeneralizedAlpha,
            "`generalized_alpha`",
        )?;
        if let Some(r) = s.rho_inf {
            finite("solver.rho_inf", r)?;
            if !(0.0..=1.0).contains(&r) {
                return Err(err(
                    "solver.rho_inf",
                    format!("must lie in [0, 1], got {r}"),
                ));
            }
        }
        let dopri = s.method == Method::Dopri5;
        for (field, v) in [
            ("rtol", s.rtol),
            ("atol", s.atol),
            ("h0", s.h0),
            ("h_max", s.h_max),
            ("event_tol", s.event_tol),
        ] {
            only(field, v.is_some(), dopri, "`dopri5`")?;
            if let Some(v) = v {
                positive(&format!("solver.{field}"), v)?;
            }
        }
        if s.locate_events == Some(false) && dopri {
            return Err(err(
                "solver.locate_events",
                "dopri5 always locates events (it ends its steps at them)",
            ));
        }
        // every method records on a grid through its dense output
        if let Some(v) = s.output_dt {
            positive("solver.output_dt", v)?;
        }
        only("max_steps", s.max_steps.is_some(), dopri, "`dopri5`")?;
        if s.max_steps == Some(0) {
            return Err(err("solver.max_steps", "must be ≥ 1"));
        }
        only(
            "newton_tol",
            s.newton_tol.is_some(),
            implicit,
            "the implicit methods",
        )?;
        if let Some(v) = s.newton_tol {
            positive("solver.newton_tol", v)?;
        }
        only(
            "max_newton",
            s.max_newton.is_some(),
            implicit,
            "the implicit methods",
        )?;
        if let Some(n) = s.max_newton {
            limits::count("solver.max_newton", n, limits::MAX_ITERATIONS, "iterations")?;
        }
        only(
            "max_augmentations",
            s.max_augmentations.is_some(),
            implicit,
            "the implicit methods",
        )?;
        if let Some(n) = s.max_augmentations.filter(|&n| n > 0) {
            limits::count(
                "solver.max_augmentations",
                n,
                limits::MAX_ITERATIONS,
                "rounds",
            )?;
        }
        if s.record_every.is_some() && s.output_dt.is_some() {
            return Err(err(
                "solver.record_every",
                "records every k-th step, `output_dt` on a uniform grid: give one of them",
            ));
        }
        if s.record_every == Some(0) {
            return Err(err("solver.record_every", "must be ≥ 1"));
        }
        non_negative("solver.record_from", s.record_from)?;
        if s.record_from >= s.t_end {
            return Err(err(
                "solver.record_from",
                format!("must be before t_end = {}, got {}", s.t_end, s.record_from),
            ));
        }
        if let Some(v) = s.displacement_limit {
            positive("solver.displacement_limit", v)?;
        }
    }
    Ok(())
}

/// `[[excitation]]`.
fn excitations(m: &Model) -> Result<(), InputError> {
    for (i, x) in m.excitations.iter().enumerate() {
        let f = format!("excitation[{i}]");
        located(m, &f, &x.rotor, x.node, &x.body)?;
        finite(&format!("{f}.amplitude"), x.amplitude)?;
        finite(&format!("{f}.angle_deg"), x.angle_deg)?;
        finite(&format!("{f}.phase_deg"), x.phase_deg)?;
        match (x.start, x.start_rev) {
            (Some(_), Some(_)) => {
                return Err(err(
                    format!("{f}.start_rev"),
                    "give either `start` or `start_rev`, not both",
                ))
            }
            (Some(t), None) => non_negative(&format!("{f}.start"), t)?,
            (None, Some(r)) => non_negative(&format!("{f}.start_rev"), r)?,
            (None, None) => {}
        }
        let timing = x.start.is_some() || x.start_rev.is_some();
        match x.kind {
            ExcitationKind::Impulse => {
                match (x.duration, x.frequency_hz) {
                    (Some(d), None) => positive(&format!("{f}.duration"), d)?,
                    (None, Some(fr)) => positive(&format!("{f}.frequency_hz"), fr)?,
                    _ => return Err(err(
                        format!("{f}.duration"),
                        "an impulse needs exactly one of `duration` or `frequency_hz` (τ = 1/(2f))",
                    )),
                }
            }
            ExcitationKind::Harmonic => {
                if x.duration.is_some() {
                    return Err(err(
                        format!("{f}.duration"),
                        "a harmonic force has no duration",
                    ));
                }
                match x.frequency_hz {
                    Some(fr) => non_negative(&format!("{f}.frequency_hz"), fr)?,
                    None => {
                        return Err(err(
                            format!("{f}.frequency_hz"),
                            "a harmonic force needs `frequency_hz`",
                        ))
                    }
                }
            }
            ExcitationKind::Constant => {
                if x.duration.is_some() || x.frequency_hz.is_some() || timing {
                    return Err(err(
                        format!("{f}.kind"),
                        "a constant force takes only a point, `amplitude` and `angle_deg`",
                    ));
                }
            }
        }
    }
    Ok(())
}

/// `[[probe]]`: what each probe records, where, and unique names.
fn probes(m: &Model) -> Result<(), InputError> {
    let mut names: Vec<String> = Vec::new();
    for (i, p) in m.probes.iter().enumerate() {
        let f = format!("probe[{i}]");
        let pointless = matches!(
            p.quantity,
            Quantity::Speed | Quantity::Angle | Quantity::Contact | Quantity::BallBearing
        );
        if p.quantity == Quantity::Contact {
            let Some(c) = &p.contact else {
                return Err(err(
                    format!("{f}.contact"),
                    "a contact probe needs `contact` (a [[contact]] name)",
                ));
            };
            if !(0..m.contacts.len()).any(|i| &m.contact_name(i) == c) {
                return Err(err(
                    format!("{f}.contact"),
                    format!("no contact named `{c}`"),
                ));
            }
            const OUTPUTS: &[&str] = crate::model::CONTACT_OUTPUTS;
            match &p.output {
                Some(o) if OUTPUTS.contains(&o.as_str()) => {}
                Some(o) => {
                    return Err(err(
                        format!("{f}.output"),
                        format!(
                            "unknown contact output `{o}`; one of {}",
                            OUTPUTS.join(", ")
                        ),
                    ))
                }
                None => {
                    return Err(err(
                        format!("{f}.output"),
                        format!(
                            "a contact probe needs `output`: one of {}",
                            OUTPUTS.join(", ")
                        ),
                    ))
                }
            }
        } else if p.quantity == Quantity::BallBearing {
            ball_bearing::ball_bearing_probe(m, &f, p)?;
        } else if p.contact.is_some() || p.output.is_some() || p.bearing.is_some() {
            return Err(err(
                format!("{f}.contact"),
                "`contact`, `bearing` and `output` belong to probes with quantity = \"contact\" or \"ball_bearing\"",
            ));
        }
        if pointless {
            if p.node.is_some()
                || p.body.is_some()
                || p.rotor.is_some()
                || p.direction.is_some()
                || p.dof.is_some()
            {
                return Err(err(
                    format!("{f}.quantity"),
                    "speed, angle, contact and ball_bearing probes take no rotor, node, body, dof or direction",
                ));
            }
        } else if let Some(l) = &p.dof {
            labelled(m, &f, l, p)?;
        } else {
            located(m, &f, &p.rotor, p.node, &p.body)?;
            direction(&f, p.body.is_some(), p.direction)?;
        }
        if let Some(n) = &p.name {
            if n.trim().is_empty() {
                return Err(err(format!("{f}.name"), "must not be empty"));
            }
            if names.contains(n) {
                return Err(err(
                    format!("{f}.name"),
                    format!("duplicate probe name `{n}`"),
                ));
            }
            names.push(n.clone());
        }
    }
    Ok(())
}

/// `[[initial]]`.
fn initial(m: &Model) -> Result<(), InputError> {
    for (i, x) in m.initial.iter().enumerate() {
        let f = format!("initial[{i}]");
        if let Some(l) = &x.dof {
            if x.node.is_some() || x.body.is_some() || x.rotor.is_some() || x.direction.is_some() {
                return Err(err(
                    &f,
                    "give the DOF either as `dof` or as `node`/`body` with `direction`, not both",
                ));
            }
            lumped::label(m, &format!("{f}.dof"), l)?;
        } else {
            located(m, &f, &x.rotor, x.node, &x.body)?;
            direction(&f, x.body.is_some(), x.direction)?;
        }
        finite(&format!("{f}.displacement"), x.displacement)?;
        finite(&format!("{f}.velocity"), x.velocity)?;
    }
    Ok(())
}

/// A probe at a DOF label: no other location fields.
fn labelled(m: &Model, f: &str, l: &str, p: &ProbeSpec) -> Result<(), InputError> {
    if p.node.is_some() || p.body.is_some() || p.rotor.is_some() || p.direction.is_some() {
        return Err(err(
            f,
            "give the DOF either as `dof` or as `node`/`body` with `direction`, not both",
        ));
    }
    lumped::label(m, &format!("{f}.dof"), l)
}

/// A rotor node or a body given by separate fields.
fn located(
    m: &Model,
    f: &str,
    rotor: &Option<String>,
    node: Option<usize>,
    body: &Option<String>,
) -> Result<(), InputError> {
    point(
        m,
        f,
        &Point {
            rotor: rotor.clone(),
            node,
            body: body.clone(),
            ..Point::default()
        },
    )
}

fn direction(f: &str, on_body: bool, d: Option<Direction>) -> Result<(), InputError> {
    match d {
        None => Err(err(
            format!("{f}.direction"),
            "missing `direction` (y, z, ty or tz)",
        )),
        Some(Direction::Ty | Direction::Tz) if on_body => Err(err(
            format!("{f}.direction"),
            "a body has only y and z translations",
        )),
        Some(_) => Ok(()),
    }
}
