//! Validation of the rolling-element bearings: `[[ball_bearing]]` and the probes of their outputs.

use super::super::limits;
use super::super::{Model, ProbeSpec};
use super::{err, finite, non_negative, point, positive};
use crate::InputError;

/// Check every `[[ball_bearing]]`: points that exist and move in y and z,
/// admissible numbers.
pub(super) fn validate(m: &Model) -> Result<(), InputError> {
    for (i, b) in m.ball_bearings.iter().enumerate() {
        let f = format!("ball_bearing[{i}]");
        point(m, &format!("{f}.a"), &b.a)?;
        if b.a.y.is_some() != b.a.z.is_some() {
            return Err(err(
                format!("{f}.a"),
                "the inner ring needs both lateral DOFs (`y` and `z`)",
            ));
        }
        if let Some(p) = &b.b {
            point(m, &format!("{f}.b"), p)?;
            if p == &b.a {
                return Err(err(format!("{f}.b"), "is the inner ring's point itself"));
            }
        }
        if b.balls < 3 {
            return Err(err(
                format!("{f}.balls"),
                format!(
                    "a bearing needs at least 3 balls to hold a ring in every direction, got {}",
                    b.balls
                ),
            ));
        }
        limits::count(&format!("{f}.balls"), b.balls, limits::MAX_BALLS, "balls")?;
        positive(&format!("{f}.outer_race_radius"), b.outer_race_radius)?;
        positive(&format!("{f}.inner_race_radius"), b.inner_race_radius)?;
        if b.inner_race_radius >= b.outer_race_radius {
            return Err(err(
                format!("{f}.inner_race_radius"),
                format!(
                    "the inner raceway ({} m) must be inside the outer one ({} m)",
                    b.inner_race_radius, b.outer_race_radius
                ),
            ));
        }
        positive(&format!("{f}.contact_stiffness"), b.contact_stiffness)?;
        if !(b.exponent.is_finite() && (1.0..=3.0).contains(&b.exponent)) {
            return Err(err(
                format!("{f}.exponent"),
                format!(
                    "must be between 1 and 3 (3/2 for balls, 10/9 for rollers), got {}",
                    b.exponent
                ),
            ));
        }
        finite(&format!("{f}.clearance"), b.clearance)?;
        let gap = b.outer_race_radius - b.inner_race_radius;
        if b.clearance.abs() >= gap {
            return Err(err(
                format!("{f}.clearance"),
                format!(
                    "a clearance of {} m is impossible: the raceways are {:.4e} m apart (the balls' diameter)",
                    b.clearance, gap
                ),
            ));
        }
        for (name, v) in [
            ("inner_speed_ratio", b.inner_speed_ratio),
            ("outer_speed_ratio", b.outer_speed_ratio),
        ] {
            if let Some(v) = v {
                finite(&format!("{f}.{name}"), v)?;
            }
        }
        finite(&format!("{f}.cage_angle_deg"), b.cage_angle_deg)?;
        non_negative(&format!("{f}.smoothing"), b.smoothing)?;
        if m.ball_bearings[..i]
            .iter()
            .enumerate()
            .any(|(k, _)| m.ball_bearing_name(k) == m.ball_bearing_name(i))
        {
            return Err(err(
                format!("{f}.name"),
                format!("`{}` names an earlier ball bearing", m.ball_bearing_name(i)),
            ));
        }
    }
    Ok(())
}

/// A `quantity = "ball_bearing"` probe: `bearing` names a `[[ball_bearing]]`
/// and `output` one of its outputs (`forces::ball_bearing`).
pub(super) fn ball_bearing_probe(m: &Model, f: &str, p: &ProbeSpec) -> Result<(), InputError> {
    if p.contact.is_some() {
        return Err(err(
            format!("{f}.contact"),
            "a ball_bearing probe names its bearing with `bearing`",
        ));
    }
    let Some(b) = &p.bearing else {
        return Err(err(
            format!("{f}.bearing"),
            "a ball_bearing probe needs `bearing` (a [[ball_bearing]] name)",
        ));
    };
    let Some(i) = (0..m.ball_bearings.len()).find(|&i| &m.ball_bearing_name(i) == b) else {
        return Err(err(
            format!("{f}.bearing"),
            format!("no ball bearing named `{b}`"),
        ));
    };
    let balls = m.ball_bearings[i].balls;
    let outputs = crate::model::BALL_BEARING_OUTPUTS;
    let known = outputs.join(", ") + ", ball1 … ball" + &balls.to_string();
    match p.output.as_deref() {
        Some(o) if outputs.contains(&o) => Ok(()),
        Some(o)
            if o.strip_prefix("ball")
                .and_then(|k| k.parse::<usize>().ok())
                .is_some_and(|k| k >= 1 && k <= balls) =>
        {
            Ok(())
        }
        Some(o) => Err(err(
            format!("{f}.output"),
            format!("unknown ball-bearing output `{o}`; one of {known}"),
        )),
        None => Err(err(
            format!("{f}.output"),
            format!("a ball_bearing probe needs `output`: one of {known}"),
        )),
    }
}
