//! Validation of the rotors: `[[material]]`, `[[rotor]]` and their sections, `[[disk]]` and `[[unbalance]]`.

use super::super::limits::{self, MAX_ELEMENTS};
use super::super::Model;
use super::{err, finite, non_negative, positive, rotor_node};
use crate::InputError;

pub(super) fn materials(m: &Model) -> Result<(), InputError> {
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

pub(super) fn rotors(m: &Model) -> Result<(), InputError> {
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

pub(super) fn disks(m: &Model) -> Result<(), InputError> {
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

/// `[[unbalance]]`: on a rotor node or a body, with an optional sudden change.
pub(super) fn unbalances(m: &Model) -> Result<(), InputError> {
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
    Ok(())
}
