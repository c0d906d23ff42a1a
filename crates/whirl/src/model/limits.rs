//! The documented limits of a model (issue 22): upper bounds on every count
//! and on the magnitude of every number, and the checks of the quantities
//! derived from several fields (a shaft element's mass and stiffness, an
//! unbalance's eccentricity), so that a number that is finite but absurd is
//! refused at validation with the field named, instead of overflowing later
//! into a "singular matrix" or a misleading step-size advice.
//!
//! The bounds are generous on purpose: they exclude only values no unit
//! system of a real (or nondimensional) model reaches, and they are listed
//! in docs/model-file.md ("Limits").

use super::{Model, Section};
use crate::InputError;

/// The error of a field: the one constructor every check of the model uses
/// (here, below the checks, so that `validate` and the limits share it).
pub(super) fn err(field: impl Into<String>, reason: impl Into<String>) -> InputError {
    InputError::field(field, reason)
}

/// Largest magnitude of any number in a model file. whirl works in SI
/// units; the stiffest contacts (1e15 N/m) and moduli (1e12 Pa) are far
/// below it, and so are the values of nondimensional models. Beyond it the
/// products the analyses form (E·I/L³, k/m, m·e·Ω²) leave double precision.
pub const MAX_MAGNITUDE: f64 = 1e30;

/// Smallest nonzero magnitude of a number that must be positive (a length,
/// a mass, a stiffness): below it derived quantities (A = πD²/4, I = πD⁴/64)
/// underflow towards zero.
pub const MIN_MAGNITUDE: f64 = 1e-30;

/// Largest number of shaft elements in one model (and per section): 20 000
/// rotor DOFs, where every linear analysis takes seconds and ~300 MB
/// (issue 21's scaling table in docs/validation.md); the analyses are
/// linear in the model size, so this bounds run time, not feasibility.
pub const MAX_ELEMENTS: usize = 5000;

/// Largest number of blades of a blade-tip contact: the contact evaluates
/// every blade at every force evaluation, and real stages have at most a
/// few hundred blades.
pub const MAX_BLADES: usize = 1000;

/// Largest number of rolling elements of a ball bearing (real bearings
/// have at most about a hundred); each is a Hertz contact evaluated at
/// every force evaluation.
pub const MAX_BALLS: usize = 1000;

/// Largest Newton iteration limit per step (`solver.max_newton`) and
/// multiplier-update rounds (`solver.max_augmentations`): a step that has
/// not converged in this many will not.
pub const MAX_ITERATIONS: usize = 1000;

/// Largest number of time steps of a fixed-step run, ⌈t_end/dt⌉: 1e10
/// steps are hours even for the smallest model.
pub const MAX_STEPS: f64 = 1e10;

/// Largest memory the recorded channels of one run may take, bytes
/// (samples × channels × 8), unless the machine has less available; a run
/// that would exceed it is refused before it starts, with the estimate and
/// the field that sets the record's size (`solver.record_every`,
/// `solver.output_dt`).
pub const MAX_RECORD_BYTES: f64 = 8.0 * (1u64 << 30) as f64;

/// A number's magnitude is within [`MAX_MAGNITUDE`].
pub(super) fn bounded(field: &str, v: f64) -> Result<(), InputError> {
    if v.abs() > MAX_MAGNITUDE {
        return Err(err(
            field,
            format!(
                "{v:e} is beyond the largest magnitude whirl accepts ({MAX_MAGNITUDE:e}; model files are in SI units)"
            ),
        ));
    }
    Ok(())
}

/// A positive number is at least [`MIN_MAGNITUDE`].
pub(super) fn not_tiny(field: &str, v: f64) -> Result<(), InputError> {
    if v > 0.0 && v < MIN_MAGNITUDE {
        return Err(err(
            field,
            format!(
                "{v:e} is below the smallest positive magnitude whirl accepts ({MIN_MAGNITUDE:e}; model files are in SI units)"
            ),
        ));
    }
    Ok(())
}

/// A count is within `1..=max`.
pub(super) fn count(field: &str, n: usize, max: usize, what: &str) -> Result<(), InputError> {
    if n == 0 {
        return Err(err(field, format!("must be ≥ 1 ({what})")));
    }
    if n > max {
        return Err(err(
            field,
            format!("{n} is more than the {max} {what} whirl supports"),
        ));
    }
    Ok(())
}

/// The quantities a shaft section's elements are built from — mass per
/// element ρ·A·L_e, bending stiffness E·I, element stiffness 12·E·I/L_e³,
/// shear stiffness κ·G·A and the element's frequency scale k_e/m_e — are
/// finite and nonzero in double precision. Each field is already within the
/// magnitude bounds; their products can still leave the range (a 1e-30 m
/// diameter has I ≈ 5e-122 m⁴). `f` is the section's path; `density`,
/// `modulus` and `shear` are its material's.
pub(super) fn section_derived(
    f: &str,
    s: &Section,
    density: f64,
    modulus: f64,
    shear: f64,
) -> Result<(), InputError> {
    let pi = std::f64::consts::PI;
    let (d, di) = (s.outer_diameter, s.inner_diameter);
    let area = pi / 4.0 * (d * d - di * di);
    let inertia = pi / 64.0 * (d.powi(4) - di.powi(4));
    let le = s.length / s.n_elements as f64;
    let mass = density * area * le;
    let ei = modulus * inertia;
    let ke = 12.0 * ei / le.powi(3);
    let ga = shear * area;
    let ok = |x: f64| x.is_finite() && x.is_normal() && x > 0.0;
    for (what, v) in [
        ("the cross-section area π(D² − d²)/4", area),
        ("the second moment of area π(D⁴ − d⁴)/64", inertia),
        ("the element mass ρ·A·L/n", mass),
        ("the bending stiffness E·I", ei),
        ("the element stiffness 12·E·I/(L/n)³", ke),
        ("the shear stiffness G·A", ga),
        ("the element's k/m", ke / mass),
    ] {
        if !ok(v) {
            return Err(err(
                f,
                format!(
                    "{what} is {v:e}, outside double precision: check the section's length, diameters, n_elements and its material's density and moduli"
                ),
            ));
        }
    }
    Ok(())
}

/// An unbalance at a rotor node cannot put the centre of mass of its rotor
/// farther off the axis than the rotor's outer radius: m·e ≤ M·r. The
/// radius is estimated (sections' and disks' outer radii; for a disk given
/// by its inertias, the radius √(2·I_p/m) of the solid disk with them), so
/// only an eccentricity beyond ten times it is refused: an absurd value is
/// orders of magnitude off, and a plausible one is never refused.
pub(super) fn unbalance_eccentricity(
    m: &Model,
    f: &str,
    rotor: usize,
    magnitude: f64,
) -> Result<(), InputError> {
    let pi = std::f64::consts::PI;
    let r = &m.rotors[rotor];
    let (mut mass, mut radius) = (0.0, 0.0_f64);
    for s in &r.sections {
        let mat = s.material.as_ref().or(r.material.as_ref());
        let Some(mat) = mat.and_then(|n| m.material(n)) else {
            return Ok(());
        };
        let area = pi / 4.0 * (s.outer_diameter.powi(2) - s.inner_diameter.powi(2));
        mass += mat.density * area * s.length;
        radius = radius.max(0.5 * s.outer_diameter);
    }
    for d in &m.disks {
        if m.rotor_index(d.rotor.as_deref()) != Some(rotor) {
            continue;
        }
        let density = d
            .material
            .as_deref()
            .and_then(|n| m.material(n))
            .map(|x| x.density);
        let dm = match (d.mass, density) {
            (Some(x), _) => x,
            (None, Some(rho)) => {
                let (w, od) = (d.width.unwrap_or(0.0), d.outer_diameter.unwrap_or(0.0));
                let bore = d.bore_diameter.unwrap_or(0.0);
                rho * pi / 4.0 * (od * od - bore * bore) * w
            }
            (None, None) => 0.0,
        };
        mass += dm;
        if let Some(od) = d.outer_diameter {
            radius = radius.max(0.5 * od);
        }
        if let (Some(ip), true) = (d.polar_inertia, dm > 0.0) {
            radius = radius.max((2.0 * ip / dm).sqrt());
        }
    }
    let limit = 10.0 * mass * radius;
    if limit.is_finite() && limit > 0.0 && magnitude > limit {
        return Err(err(
            format!("{f}.magnitude"),
            format!(
                "m·e = {magnitude:e} kg·m would put the rotor's centre of mass {:.3e} m off its axis, more than ten times its outer radius {radius:.3e} m (rotor mass {mass:.4e} kg): is the unit kg·m?",
                magnitude / mass
            ),
        ));
    }
    Ok(())
}

/// A disk given by its mass and inertias has radii of gyration √(I/m) of
/// at most ten times the size of its rotor (the larger of the rotor's
/// length and its largest section diameter): a disk of 1 kg with 9e18
/// kg·m² is a unit error, and its gyroscopic coupling leaves the range
/// the eigen-analyses can resolve (issue 22: it made `check` hang).
pub(super) fn disk_gyration(m: &Model, f: &str, d: &super::Disk) -> Result<(), InputError> {
    let (Some(mass), Some(r)) = (d.mass, m.rotor_index(d.rotor.as_deref())) else {
        return Ok(());
    };
    let rotor = &m.rotors[r];
    let size = rotor
        .sections
        .iter()
        .fold(0.0f64, |a, s| a.max(s.outer_diameter))
        .max(rotor.sections.iter().map(|s| s.length).sum::<f64>());
    for (name, v) in [
        ("diametral_inertia", d.diametral_inertia),
        ("polar_inertia", d.polar_inertia),
    ] {
        let Some(v) = v else { continue };
        let k = (v / mass).sqrt();
        if k > 10.0 * size {
            return Err(err(
                format!("{f}.{name}"),
                format!(
                    "{v:e} kg·m² on a {mass} kg disk is a radius of gyration of {k:.3e} m, more than ten times its rotor's size ({size:.3e} m, its length or largest diameter): is the unit kg·m²?"
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section(length: f64, od: f64, id: f64, n: usize) -> Section {
        let src = format!(
            "length = {length:e}\nouter_diameter = {od:e}\ninner_diameter = {id:e}\nn_elements = {n}\n"
        );
        toml::from_str(&src).unwrap()
    }

    /// A steel section passes; products that leave double precision (fields
    /// past the magnitude bounds, which validation refuses first, but also
    /// reachable through combinations) are refused with the section named.
    #[test]
    fn section_products_stay_in_double_precision() {
        let f = "rotor[0].section[0]";
        section_derived(f, &section(0.5, 0.02, 0.0, 10), 7850.0, 2e11, 8e10).unwrap();
        // E·I/L³ overflows: E = 1e300 with L/n = 1e-10
        let e = section_derived(f, &section(1e-9, 0.02, 0.0, 10), 7850.0, 1e300, 8e10).unwrap_err();
        assert_eq!(e.field, f);
        assert!(e.reason.contains("12·E·I"), "{e}");
        // I = πD⁴/64 underflows to 0 at D = 1e-80
        let e = section_derived(f, &section(0.5, 1e-80, 0.0, 10), 7850.0, 2e11, 8e10).unwrap_err();
        assert!(e.reason.contains("second moment"), "{e}");
    }

    #[test]
    fn counts_are_bounded_on_both_sides() {
        assert!(count("x", 0, 10, "blades")
            .unwrap_err()
            .reason
            .contains("≥ 1"));
        assert!(count("x", 11, 10, "blades")
            .unwrap_err()
            .reason
            .contains("10 blades"));
        count("x", 10, 10, "blades").unwrap();
    }
}
