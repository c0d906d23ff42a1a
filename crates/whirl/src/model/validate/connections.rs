//! Validation of the connections: linear `[[bearing]]` and `[[link]]` springs/dampers, their ends and speed tables.

use super::super::{CoefficientTable, Connection, Model, Point};
use super::{err, finite, non_negative, point};
use crate::InputError;

/// The first end of a connection, from `a` or from the `node`/`rotor` shorthand.
pub(crate) fn end_a(c: &Connection) -> Option<Point> {
    match (&c.a, c.node) {
        (Some(a), None) if c.rotor.is_none() => Some(a.clone()),
        (None, Some(n)) => Some(Point {
            rotor: c.rotor.clone(),
            node: Some(n),
            ..Point::default()
        }),
        _ => None,
    }
}

/// One bearing or link; `earlier` are the bearings and links before it
/// (a duplicate name is reported at the later one, naming the first).
pub(super) fn connection(
    m: &Model,
    f: &str,
    c: &Connection,
    earlier: (&[Connection], &[Connection]),
) -> Result<(), InputError> {
    if let Some(n) = &c.name {
        let first = (earlier.0.iter().position(|o| o.name.as_ref() == Some(n)))
            .map(|k| format!("bearing[{k}]"))
            .or_else(|| {
                (earlier.1.iter().position(|o| o.name.as_ref() == Some(n)))
                    .map(|k| format!("link[{k}]"))
            });
        if let Some(first) = first {
            return Err(err(
                format!("{f}.name"),
                format!(
                    "duplicate connection name `{n}`: {first} has it already (bearing and link names share one namespace)"
                ),
            ));
        }
    }
    if c.a.is_some() && (c.node.is_some() || c.rotor.is_some()) {
        return Err(err(
            f,
            "give the first end either as `node`/`rotor` or as `a = { … }`, not both",
        ));
    }
    let Some(a) = end_a(c) else {
        return Err(err(
            format!("{f}.node"),
            "missing `node` (or `a = { node = … }` / `a = { body = … }`)",
        ));
    };
    let fa = if c.a.is_some() {
        format!("{f}.a")
    } else {
        f.to_string()
    };
    point(m, &fa, &a)?;
    if let Some(b) = &c.b {
        point(m, &format!("{f}.b"), b)?;
        let same_body = a.body.is_some() && a.body == b.body;
        let same_node = a.node.is_some()
            && a.node == b.node
            && m.rotor_index(a.rotor.as_deref()) == m.rotor_index(b.rotor.as_deref());
        if same_body || same_node {
            return Err(err(format!("{f}.b"), "both ends are the same point"));
        }
    }
    let consts = [
        ("kyy", c.kyy, true),
        ("kyz", c.kyz, false),
        ("kzy", c.kzy, false),
        ("kzz", c.kzz, true),
        ("cyy", c.cyy, true),
        ("cyz", c.cyz, false),
        ("czy", c.czy, false),
        ("czz", c.czz, true),
    ];
    if let Some(t) = &c.table {
        if let Some((name, _, _)) = consts.iter().find(|(_, v, _)| v.is_some()) {
            return Err(err(
                format!("{f}.{name}"),
                "give coefficients either as constants or in `table`, not both",
            ));
        }
        table(&format!("{f}.table"), t)?;
    } else {
        if consts.iter().all(|(_, v, _)| v.is_none()) {
            return Err(err(
                f,
                "no stiffness or damping given (kyy, kzz, cyy, czz, … or a table)",
            ));
        }
        for (name, v, direct) in consts {
            if let Some(v) = v {
                let fv = format!("{f}.{name}");
                if direct {
                    non_negative(&fv, v)?;
                } else {
                    finite(&fv, v)?;
                }
            }
        }
    }
    Ok(())
}

fn table(f: &str, t: &CoefficientTable) -> Result<(), InputError> {
    if t.speed_rpm.is_empty() {
        return Err(err(format!("{f}.speed_rpm"), "needs at least one speed"));
    }
    for (i, s) in t.speed_rpm.iter().enumerate() {
        non_negative(&format!("{f}.speed_rpm[{i}]"), *s)?;
        if i > 0 && *s <= t.speed_rpm[i - 1] {
            return Err(err(
                format!("{f}.speed_rpm"),
                "speeds must be strictly increasing",
            ));
        }
    }
    let n = t.speed_rpm.len();
    if [
        &t.kyy, &t.kyz, &t.kzy, &t.kzz, &t.cyy, &t.cyz, &t.czy, &t.czz,
    ]
    .iter()
    .all(|c| c.is_empty())
    {
        return Err(err(f, "no coefficient lists given (kyy, kzz, cyy, …)"));
    }
    let cols: [(&str, &Vec<f64>, bool); 8] = [
        ("kyy", &t.kyy, true),
        ("kyz", &t.kyz, false),
        ("kzy", &t.kzy, false),
        ("kzz", &t.kzz, true),
        ("cyy", &t.cyy, true),
        ("cyz", &t.cyz, false),
        ("czy", &t.czy, false),
        ("czz", &t.czz, true),
    ];
    for (name, col, direct) in cols {
        if col.is_empty() {
            continue;
        }
        if col.len() != n {
            return Err(err(
                format!("{f}.{name}"),
                format!("has {} values but speed_rpm has {n}", col.len()),
            ));
        }
        for (i, v) in col.iter().enumerate() {
            let fv = format!("{f}.{name}[{i}]");
            if direct {
                non_negative(&fv, *v)?;
            } else {
                finite(&fv, *v)?;
            }
        }
    }
    Ok(())
}
