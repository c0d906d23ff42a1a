//! Validation of the lumped and assumed-mode parts (`[[dof]]`, `[[matrix]]`, `[[radial_spring]]`, `[[looseness]]`, `[[absorber]]`) and of DOF labels.

use super::super::{Direction, Method, Model};
use super::{err, finite, non_negative, point, positive};
use crate::InputError;

impl Model {
    /// Whether `label` names a DOF of this model: a `[[dof]]` name,
    /// `body.y` / `body.z`, `pin.tip` / `pin.root`, or `rotor.nK.y` (`z`,
    /// `ty`, `tz`) with K a node of the rotor — the labels of
    /// `system::DofMap::label`.
    pub fn has_dof_label(&self, label: &str) -> bool {
        if self.scalar_dofs.iter().any(|d| d.name == label) {
            return true;
        }
        let Some((owner, dir)) = label.rsplit_once('.') else {
            return false;
        };
        if self.bodies.iter().any(|b| b.name == owner) {
            return dir == "y" || dir == "z";
        }
        if self.pins.iter().any(|p| p.name == owner) {
            return dir == "tip" || dir == "root";
        }
        let Some((rotor, node)) = owner.rsplit_once(".n") else {
            return false;
        };
        let Some(r) = (0..self.rotors.len()).find(|&i| self.rotor_name(i) == rotor) else {
            return false;
        };
        let ok_node = node
            .parse::<usize>()
            .is_ok_and(|k| k >= 1 && k <= self.rotor_node_count(r));
        ok_node && ["y", "z", "ty", "tz"].contains(&dir)
    }
}

/// A DOF label that must exist.
pub(super) fn label(m: &Model, f: &str, l: &str) -> Result<(), InputError> {
    if m.has_dof_label(l) {
        Ok(())
    } else {
        Err(err(
            f,
            format!(
                "no DOF labelled `{l}` (a [[dof]] name, `body.y`/`body.z`, or `rotor.nK.y`/`z`/`ty`/`tz`)"
            ),
        ))
    }
}

/// A square matrix of side n (or empty = zero).
fn square(f: &str, a: &[Vec<f64>], n: usize) -> Result<(), InputError> {
    if a.is_empty() {
        return Ok(());
    }
    if a.len() != n || a.iter().any(|row| row.len() != n) {
        return Err(err(
            f,
            format!("must be {n} × {n} (one row and one column per DOF in `dofs`)"),
        ));
    }
    for (i, row) in a.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            finite(&format!("{f}[{i}][{j}]"), *v)?;
        }
    }
    Ok(())
}

fn symmetric(f: &str, a: &[Vec<f64>], sign: f64, what: &str) -> Result<(), InputError> {
    for (i, row) in a.iter().enumerate() {
        for (j, &x) in row.iter().enumerate().take(i) {
            let y = sign * a[j][i];
            if (x - y).abs() > 1e-12 * (x.abs() + y.abs()).max(f64::MIN_POSITIVE) {
                return Err(err(
                    format!("{f}[{i}][{j}]"),
                    format!(
                        "must be {what}: [{i}][{j}] = {x} but [{j}][{i}] = {}",
                        a[j][i]
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The lumped parts, in order.
pub(super) fn validate(m: &Model) -> Result<(), InputError> {
    scalar_dofs(m)?;
    matrices(m)?;
    radial_springs(m)?;
    looseness(m)?;
    absorbers(m)
}

/// `[[dof]]`: unique undotted names, admissible numbers, a lateral direction.
fn scalar_dofs(m: &Model) -> Result<(), InputError> {
    for (i, d) in m.scalar_dofs.iter().enumerate() {
        let f = format!("dof[{i}]");
        if d.name.trim().is_empty() {
            return Err(err(format!("{f}.name"), "must not be empty"));
        }
        if d.name.contains('.') {
            return Err(err(
                format!("{f}.name"),
                format!(
                    "`{}`: a [[dof]] name has no `.` (dotted labels belong to bodies and rotor nodes)",
                    d.name
                ),
            ));
        }
        if m.scalar_dofs[..i].iter().any(|o| o.name == d.name) {
            return Err(err(
                format!("{f}.name"),
                format!("duplicate DOF name `{}`", d.name),
            ));
        }
        non_negative(&format!("{f}.mass"), d.mass)?;
        non_negative(&format!("{f}.stiffness"), d.stiffness)?;
        non_negative(&format!("{f}.damping"), d.damping)?;
        if matches!(d.direction, Some(Direction::Ty | Direction::Tz)) {
            return Err(err(
                format!("{f}.direction"),
                "the direction of a scalar DOF is a lateral translation, y or z",
            ));
        }
    }
    Ok(())
}

/// `[[matrix]]`: existing distinct DOFs, square and (skew-)symmetric blocks.
fn matrices(m: &Model) -> Result<(), InputError> {
    for (i, b) in m.matrices.iter().enumerate() {
        let f = format!("matrix[{i}]");
        if b.dofs.is_empty() {
            return Err(err(format!("{f}.dofs"), "needs at least one DOF label"));
        }
        for (k, l) in b.dofs.iter().enumerate() {
            label(m, &format!("{f}.dofs[{k}]"), l)?;
            if b.dofs[..k].contains(l) {
                return Err(err(
                    format!("{f}.dofs[{k}]"),
                    format!("DOF `{l}` is listed twice"),
                ));
            }
        }
        let n = b.dofs.len();
        for (name, a) in [
            ("mass", &b.mass),
            ("damping", &b.damping),
            ("stiffness", &b.stiffness),
            ("gyroscopic", &b.gyroscopic),
            ("spin_softening", &b.spin_softening),
        ] {
            square(&format!("{f}.{name}"), a, n)?;
        }
        symmetric(&format!("{f}.mass"), &b.mass, 1.0, "symmetric")?;
        symmetric(
            &format!("{f}.gyroscopic"),
            &b.gyroscopic,
            -1.0,
            "skew-symmetric",
        )?;
        symmetric(
            &format!("{f}.spin_softening"),
            &b.spin_softening,
            1.0,
            "symmetric",
        )?;
        for (k, row) in b.mass.iter().enumerate() {
            if row[k] < 0.0 {
                return Err(err(
                    format!("{f}.mass[{k}][{k}]"),
                    format!("a mass on the diagonal must be ≥ 0, got {}", row[k]),
                ));
            }
        }
        if [
            &b.mass,
            &b.damping,
            &b.stiffness,
            &b.gyroscopic,
            &b.spin_softening,
        ]
        .iter()
        .all(|a| a.is_empty())
        {
            return Err(err(
                &f,
                "gives no matrix (mass, damping, stiffness, gyroscopic or spin_softening)",
            ));
        }
    }
    Ok(())
}

/// `[[radial_spring]]`: its points and its stiffness or shaft.
fn radial_springs(m: &Model) -> Result<(), InputError> {
    for (i, s) in m.radial_springs.iter().enumerate() {
        let f = format!("radial_spring[{i}]");
        point(m, &format!("{f}.a"), &s.a)?;
        if let Some(b) = &s.b {
            point(m, &format!("{f}.b"), b)?;
        }
        match (&s.shaft, s.stiffness, s.cubic_stiffness) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
                return Err(err(
                    format!("{f}.shaft"),
                    "give either `shaft` or `stiffness`/`cubic_stiffness`, not both",
                ))
            }
            (Some(sh), None, None) => {
                let g = format!("{f}.shaft");
                if m.material(&sh.material).is_none() {
                    return Err(err(
                        format!("{g}.material"),
                        format!("no material named `{}`", sh.material),
                    ));
                }
                positive(&format!("{g}.length"), sh.length)?;
                positive(&format!("{g}.diameter"), sh.diameter)?;
            }
            (None, None, _) => {
                return Err(err(
                    format!("{f}.stiffness"),
                    "needs the linear stiffness `stiffness` (N/m) or the `shaft` it comes from",
                ))
            }
            (None, Some(k), c) => {
                non_negative(&format!("{f}.stiffness"), k)?;
                if let Some(c) = c {
                    finite(&format!("{f}.cubic_stiffness"), c)?;
                }
            }
        }
        non_negative(&format!("{f}.damping"), s.damping)?;
    }
    Ok(())
}

/// `[[looseness]]`.
fn looseness(m: &Model) -> Result<(), InputError> {
    for (i, l) in m.looseness.iter().enumerate() {
        let f = format!("looseness[{i}]");
        label(m, &format!("{f}.dof"), &l.dof)?;
        if let Some(r) = &l.relative_to {
            label(m, &format!("{f}.relative_to"), r)?;
            if r == &l.dof {
                return Err(err(format!("{f}.relative_to"), "is the loose DOF itself"));
            }
        }
        non_negative(&format!("{f}.gap"), l.gap)?;
        non_negative(&format!("{f}.loose_stiffness"), l.loose_stiffness)?;
        non_negative(&format!("{f}.loose_damping"), l.loose_damping)?;
        non_negative(&format!("{f}.locked_stiffness"), l.locked_stiffness)?;
        non_negative(&format!("{f}.locked_damping"), l.locked_damping)?;
    }
    Ok(())
}

/// `[[absorber]]`: its disc and slide, and the run it needs.
fn absorbers(m: &Model) -> Result<(), InputError> {
    for (i, a) in m.absorbers.iter().enumerate() {
        let f = format!("absorber[{i}]");
        if !m.bodies.iter().any(|b| b.name == a.body) {
            return Err(err(
                format!("{f}.body"),
                format!("no body named `{}` (the absorber's disc)", a.body),
            ));
        }
        if !m.scalar_dofs.iter().any(|d| d.name == a.dof) {
            return Err(err(
                format!("{f}.dof"),
                format!("no [[dof]] named `{}` (the absorber's slide δ)", a.dof),
            ));
        }
        if m.absorbers[..i].iter().any(|o| o.dof == a.dof) {
            return Err(err(
                format!("{f}.dof"),
                format!("the slide `{}` belongs to an earlier absorber", a.dof),
            ));
        }
        positive(&format!("{f}.mass"), a.mass)?;
        non_negative(&format!("{f}.stiffness"), a.stiffness)?;
        non_negative(&format!("{f}.damping"), a.damping)?;
        non_negative(&format!("{f}.offset"), a.offset)?;
        finite(&format!("{f}.angle_deg"), a.angle_deg)?;
        if let Some(s) = &m.solver {
            if s.method != Method::Rk4 && s.method != Method::Dopri5 {
                return Err(err(
                    "solver.method",
                    "the absorber's mass turns with the disc (a time-varying mass matrix): it needs an explicit method, \"dopri5\" or \"rk4\" (paper 002 integrates with Runge–Kutta)",
                ));
            }
        }
        if let Some(sp) = &m.speed {
            if sp.constant_rpm().is_none() {
                return Err(err(
                    "speed",
                    "an absorber model runs at constant speed (`rpm` or `rad_s`): its equations here leave out the run-up term m·ρ·Ω̇",
                ));
            }
        }
    }
    Ok(())
}
