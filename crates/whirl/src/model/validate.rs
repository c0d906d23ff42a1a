//! Validation of a parsed [`Model`]: references resolve, numbers are finite
//! and physically admissible. The first problem found is returned with the
//! dotted path of its field.

use super::contact::FrictionModel;
use super::limits::{self, MAX_ELEMENTS};
use super::{CoefficientTable, Connection, Model, Point};
use crate::InputError;

pub(super) fn err(field: impl Into<String>, reason: impl Into<String>) -> InputError {
    InputError::field(field, reason)
}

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

pub(super) fn validate(m: &Model) -> Result<(), InputError> {
    materials(m)?;
    rotors(m)?;
    bodies(m)?;
    disks(m)?;
    for (i, c) in m.bearings.iter().enumerate() {
        connection(m, &format!("bearing[{i}]"), c, (&m.bearings[..i], &[]))?;
    }
    for (i, c) in m.links.iter().enumerate() {
        connection(m, &format!("link[{i}]"), c, (&m.bearings, &m.links[..i]))?;
    }
    for (i, u) in m.unbalances.iter().enumerate() {
        let f = format!("unbalance[{i}]");
        match (u.node, &u.body) {
            (Some(_), Some(_)) => return Err(err(&f, "give either `node` or `body`, not both")),
            (None, None) => return Err(err(format!("{f}.node"), "missing `node` (or `body`)")),
            (Some(n), None) => {
                let r = rotor_node(m, &f, u.rotor.as_deref(), n)?;
                non_negative(&format!("{f}.magnitude"), u.magnitude)?;
                limits::unbalance_eccentricity(m, &f, r, u.magnitude)?;
            }
            (None, Some(b)) => {
                if u.rotor.is_some() {
                    return Err(err(format!("{f}.rotor"), "a body unbalance takes no rotor"));
                }
                if !m.bodies.iter().any(|x| &x.name == b) {
                    return Err(err(format!("{f}.body"), format!("no body named `{b}`")));
                }
            }
        }
        non_negative(&format!("{f}.magnitude"), u.magnitude)?;
        finite(&format!("{f}.phase_deg"), u.phase_deg)?;
        match (u.change_time, u.change_rev) {
            (Some(_), Some(_)) => {
                return Err(err(
                    format!("{f}.change_rev"),
                    "give either `change_time` or `change_rev`, not both",
                ))
            }
            (Some(t), None) => non_negative(&format!("{f}.change_time"), t)?,
            (None, Some(r)) => non_negative(&format!("{f}.change_rev"), r)?,
            (None, None) => {
                if u.change_factor.is_some() || u.change_phase_deg.is_some() {
                    return Err(err(
                        format!("{f}.change_factor"),
                        "a sudden change needs `change_time` or `change_rev`",
                    ));
                }
            }
        }
        if let Some(x) = u.change_factor {
            non_negative(&format!("{f}.change_factor"), x)?;
        }
        if let Some(x) = u.change_phase_deg {
            finite(&format!("{f}.change_phase_deg"), x)?;
        }
    }
    super::validate_lumped::validate(m)?;
    super::ball_bearing::validate(m)?;
    run_sections(m)?;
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
    if let Some(g) = &m.gravity {
        finite("gravity.y", g.y)?;
        finite("gravity.z", g.z)?;
    }
    Ok(())
}

fn materials(m: &Model) -> Result<(), InputError> {
    for (i, mat) in m.materials.iter().enumerate() {
        let f = format!("material[{i}]");
        if mat.name.trim().is_empty() {
            return Err(err(format!("{f}.name"), "must not be empty"));
        }
        if m.materials[..i].iter().any(|o| o.name == mat.name) {
            return Err(err(
                format!("{f}.name"),
                format!("duplicate material name `{}`", mat.name),
            ));
        }
        positive(&format!("{f}.density"), mat.density)?;
        positive(&format!("{f}.youngs_modulus"), mat.youngs_modulus)?;
        match (mat.poisson_ratio, mat.shear_modulus) {
            (Some(_), Some(_)) => {
                return Err(err(
                    f,
                    "give either `poisson_ratio` or `shear_modulus`, not both",
                ));
            }
            (None, None) => {
                return Err(err(f, "missing `poisson_ratio` (or `shear_modulus`)"));
            }
            (Some(nu), None) => {
                finite(&format!("{f}.poisson_ratio"), nu)?;
                if !(nu > -1.0 && nu < 0.5) {
                    return Err(err(
                        format!("{f}.poisson_ratio"),
                        format!("must lie in (-1, 0.5), got {nu}"),
                    ));
                }
            }
            (None, Some(g)) => {
                positive(&format!("{f}.shear_modulus"), g)?;
                let nu = mat.youngs_modulus / (2.0 * g) - 1.0;
                if !(nu > -1.0 && nu < 0.5) {
                    return Err(err(
                        format!("{f}.shear_modulus"),
                        format!("implies a Poisson ratio E/(2G) − 1 = {nu:.4} outside (-1, 0.5): need E/3 < G"),
                    ));
                }
            }
        }
    }
    Ok(())
}

fn rotors(m: &Model) -> Result<(), InputError> {
    // a lumped model has no FE rotor: its rotor is a [[body]] (a lumped
    // disc) or [[dof]]/[[matrix]] coordinates
    let lumped = !m.scalar_dofs.is_empty() || !m.matrices.is_empty() || !m.bodies.is_empty();
    if m.rotors.is_empty() && !lumped {
        return Err(err(
            "rotor",
            "the model has no [[rotor]] (nor lumped [[body]], [[dof]] or [[matrix]] parts)",
        ));
    }
    // a section's own bound first, so that the message names it
    for (i, r) in m.rotors.iter().enumerate() {
        for (k, s) in r.sections.iter().enumerate() {
            if s.n_elements > MAX_ELEMENTS {
                return Err(err(
                    format!("rotor[{i}].section[{k}].n_elements"),
                    format!("{} is more than the {MAX_ELEMENTS} elements whirl supports (must be ≤ {MAX_ELEMENTS})", s.n_elements),
                ));
            }
        }
    }
    let total: usize = m
        .rotors
        .iter()
        .flat_map(|r| r.sections.iter())
        .map(|s| s.n_elements.min(MAX_ELEMENTS + 1))
        .sum();
    if total > MAX_ELEMENTS {
        return Err(err(
            "rotor",
            format!("the model has {total} shaft elements; at most {MAX_ELEMENTS} are supported"),
        ));
    }
    for (i, r) in m.rotors.iter().enumerate() {
        let f = format!("rotor[{i}]");
        let name = m.rotor_name(i);
        if name.trim().is_empty() {
            return Err(err(format!("{f}.name"), "must not be empty"));
        }
        if (0..i).any(|j| m.rotor_name(j) == name) {
            return Err(err(
                format!("{f}.name"),
                format!("duplicate rotor name `{name}`"),
            ));
        }
        finite(&format!("{f}.speed_ratio"), r.speed_ratio)?;
        finite(&format!("{f}.start"), r.start)?;
        if let Some(mat) = &r.material {
            if m.material(mat).is_none() {
                return Err(err(
                    format!("{f}.material"),
                    format!("no material named `{mat}`"),
                ));
            }
        }
        if r.sections.is_empty() {
            return Err(err(
                format!("{f}.section"),
                "a rotor needs at least one [[rotor.section]]",
            ));
        }
        for (k, s) in r.sections.iter().enumerate() {
            let fs = format!("{f}.section[{k}]");
            positive(&format!("{fs}.length"), s.length)?;
            positive(&format!("{fs}.outer_diameter"), s.outer_diameter)?;
            finite(&format!("{fs}.axial_force"), s.axial_force)?;
            non_negative(&format!("{fs}.inner_diameter"), s.inner_diameter)?;
            if s.inner_diameter >= s.outer_diameter {
                return Err(err(
                    format!("{fs}.inner_diameter"),
                    format!(
                        "must be smaller than outer_diameter ({} ≥ {})",
                        s.inner_diameter, s.outer_diameter
                    ),
                ));
            }
            if s.n_elements == 0 {
                return Err(err(format!("{fs}.n_elements"), "must be ≥ 1"));
            }
            if s.n_elements > MAX_ELEMENTS {
                return Err(err(
                    format!("{fs}.n_elements"),
                    format!("must be ≤ {MAX_ELEMENTS}"),
                ));
            }
            match s.material.as_ref().or(r.material.as_ref()) {
                None => {
                    return Err(err(
                        format!("{fs}.material"),
                        "missing material: give `material` on the section or on its rotor",
                    ))
                }
                Some(mat) => match m.material(mat) {
                    None => {
                        return Err(err(
                            format!("{fs}.material"),
                            format!("no material named `{mat}`"),
                        ))
                    }
                    Some(x) => {
                        let g = x.shear_modulus();
                        limits::section_derived(&fs, s, x.density, x.youngs_modulus, g)?;
                    }
                },
            }
            if let Some(ray) = &s.rayleigh {
                non_negative(&format!("{fs}.rayleigh.alpha"), ray.alpha)?;
                non_negative(&format!("{fs}.rayleigh.beta"), ray.beta)?;
            }
        }
    }
    Ok(())
}

fn bodies(m: &Model) -> Result<(), InputError> {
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

fn disks(m: &Model) -> Result<(), InputError> {
    for (i, d) in m.disks.iter().enumerate() {
        let f = format!("disk[{i}]");
        if let Some(n) = &d.name {
            if m.disks[..i].iter().any(|o| o.name.as_ref() == Some(n)) {
                return Err(err(
                    format!("{f}.name"),
                    format!("duplicate disk name `{n}`"),
                ));
            }
        }
        rotor_node(m, &f, d.rotor.as_deref(), d.node)?;
        let inertia_form =
            d.mass.is_some() || d.diametral_inertia.is_some() || d.polar_inertia.is_some();
        let geometry_form = d.width.is_some()
            || d.outer_diameter.is_some()
            || d.bore_diameter.is_some()
            || d.material.is_some();
        match (inertia_form, geometry_form) {
            (true, true) => {
                return Err(err(
                    f,
                    "give either mass/diametral_inertia/polar_inertia or width/outer_diameter/bore_diameter/material, not both",
                ))
            }
            (false, false) => return Err(err(f, "missing `mass` (or the disk geometry)")),
            (true, false) => {
                let need = |name: &str, v: Option<f64>| -> Result<f64, InputError> {
                    v.ok_or_else(|| err(format!("{f}.{name}"), "missing: the inertia form needs mass, diametral_inertia and polar_inertia"))
                };
                positive(&format!("{f}.mass"), need("mass", d.mass)?)?;
                non_negative(&format!("{f}.diametral_inertia"), need("diametral_inertia", d.diametral_inertia)?)?;
                non_negative(&format!("{f}.polar_inertia"), need("polar_inertia", d.polar_inertia)?)?;
                limits::disk_gyration(m, &f, d)?;
            }
            (false, true) => {
                let w = d.width.ok_or_else(|| err(format!("{f}.width"), "missing (needed with the disk geometry)"))?;
                let od = d
                    .outer_diameter
                    .ok_or_else(|| err(format!("{f}.outer_diameter"), "missing (needed with the disk geometry)"))?;
                positive(&format!("{f}.width"), w)?;
                positive(&format!("{f}.outer_diameter"), od)?;
                let bore = d.bore_diameter.unwrap_or(0.0);
                non_negative(&format!("{f}.bore_diameter"), bore)?;
                if bore >= od {
                    return Err(err(format!("{f}.bore_diameter"), "must be smaller than outer_diameter"));
                }
                match &d.material {
                    None => return Err(err(format!("{f}.material"), "missing (needed with the disk geometry)")),
                    Some(mat) if m.material(mat).is_none() => {
                        return Err(err(format!("{f}.material"), format!("no material named `{mat}`")))
                    }
                    _ => {}
                }
            }
        }
    }
    Ok(())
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
                super::validate_lumped::label(m, &format!("{f}.{dir}"), l)?;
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
fn connection(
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

/// `[speed]`, `[solver]`, `[[excitation]]`, `[[probe]]`, `[[initial]]`.
fn run_sections(m: &Model) -> Result<(), InputError> {
    use super::{ExcitationKind, Method, Quantity};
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
            ("output_dt", s.output_dt),
        ] {
            only(field, v.is_some(), dopri, "`dopri5`")?;
            if let Some(v) = v {
                positive(&format!("solver.{field}"), v)?;
            }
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
        only(
            "record_every",
            s.record_every.is_some(),
            fixed,
            "the fixed-step methods",
        )?;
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
            const OUTPUTS: &[&str] = super::CONTACT_OUTPUTS;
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
            ball_bearing_probe(m, &f, p)?;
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
    contacts(m)?;
    for (i, x) in m.initial.iter().enumerate() {
        let f = format!("initial[{i}]");
        if let Some(l) = &x.dof {
            if x.node.is_some() || x.body.is_some() || x.rotor.is_some() || x.direction.is_some() {
                return Err(err(
                    &f,
                    "give the DOF either as `dof` or as `node`/`body` with `direction`, not both",
                ));
            }
            super::validate_lumped::label(m, &format!("{f}.dof"), l)?;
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
fn labelled(m: &Model, f: &str, l: &str, p: &super::ProbeSpec) -> Result<(), InputError> {
    if p.node.is_some() || p.body.is_some() || p.rotor.is_some() || p.direction.is_some() {
        return Err(err(
            f,
            "give the DOF either as `dof` or as `node`/`body` with `direction`, not both",
        ));
    }
    super::validate_lumped::label(m, &format!("{f}.dof"), l)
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

fn direction(f: &str, on_body: bool, d: Option<super::Direction>) -> Result<(), InputError> {
    match d {
        None => Err(err(
            format!("{f}.direction"),
            "missing `direction` (y, z, ty or tz)",
        )),
        Some(super::Direction::Ty | super::Direction::Tz) if on_body => Err(err(
            format!("{f}.direction"),
            "a body has only y and z translations",
        )),
        Some(_) => Ok(()),
    }
}

/// `[[contact]]`.
fn contacts(m: &Model) -> Result<(), InputError> {
    use super::{GeometryKind, LawKind};
    for (i, c) in m.contacts.iter().enumerate() {
        let f = format!("contact[{i}]");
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
        match (c.node, &c.body) {
            (Some(_), Some(_)) => {
                return Err(err(
                    &f,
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
                rotor_node(m, &f, c.rotor.as_deref(), n)?;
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
                    Some(n) => {
                        limits::count(&format!("{f}.blades"), n, limits::MAX_BLADES, "blades")?
                    }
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
                if s.method != super::Method::GeneralizedAlpha {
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
                    "this law needs the coefficient of restitution `restitution`",
                ))
            }
            (false, Some(_)) => return Err(err(
                format!("{f}.restitution"),
                "only the hunt_crossley, lankarani_nikravesh, flores and augmented_lagrangian laws take `restitution`",
            )),
            (false, None) => {}
        }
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
    }
    Ok(())
}

/// A `quantity = "ball_bearing"` probe: `bearing` names a `[[ball_bearing]]`
/// and `output` one of its outputs (`forces::ball_bearing`).
fn ball_bearing_probe(m: &Model, f: &str, p: &super::ProbeSpec) -> Result<(), InputError> {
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
    let outputs = super::BALL_BEARING_OUTPUTS;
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
