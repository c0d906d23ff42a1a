//! Assembly of a validated [`Model`] into a [`System`]: shaft elements, disks,
//! bodies, connections, element damping and global Rayleigh damping given as
//! coefficients (modal-ratio Rayleigh is resolved later by the solver layer,
//! because it needs the system's own critical speeds).

use super::{Coefficients, DiskInfo, DofMap, LinearConnection, System, UnbalanceLoad, SPIN_LABEL};
use crate::elements::disk::DiskInertia;
use crate::elements::shaft::ShaftElement;
use crate::elements::{NODE_DOFS, Y, Z};
use crate::linalg::Triplets;
use crate::model::{Connection, Model};
use crate::InputError;

// the point → DOF lookups live in `dofs` (below `assemble` and `lumped`,
// which both use them); re-exported for `crate::system::assemble::…` callers
pub(crate) use super::dofs::{end_b, point_dofs};

fn assembly_error(field: String, reason: String) -> InputError {
    InputError {
        file: String::new(),
        field,
        position: None,
        reason,
    }
}

impl System {
    /// Assemble M, C, G, K and loads. The model must have been validated
    /// (parsing does this); unresolved references are still reported, not panicked on.
    pub fn assemble(model: &Model) -> Result<System, InputError> {
        model.validate()?;
        let nr = model.rotors.len();
        let names: Vec<String> = (0..nr).map(|i| model.rotor_name(i)).collect();
        let nodes: Vec<usize> = (0..nr).map(|i| model.rotor_node_count(i)).collect();
        let bodies: Vec<String> = model.bodies.iter().map(|b| b.name.clone()).collect();
        let mut dofs = DofMap::new(names, nodes, bodies);
        dofs.add_pins(model.pins.iter().map(|p| p.name.clone()).collect());
        let mut scalars: Vec<(String, Option<usize>)> = model
            .scalar_dofs
            .iter()
            .map(|d| (d.name.clone(), d.direction.map(|x| x.index())))
            .collect();
        // a non-ideal drive: the spin angle φ is the last DOF, label `spin`
        if model.drive.is_some() {
            scalars.push((SPIN_LABEL.into(), None));
        }
        dofs.add_scalars(scalars);
        let n = dofs.n;
        let mut m = Triplets::new(n);
        let mut c = Triplets::new(n);
        let mut g = Triplets::new(n);
        let mut k = Triplets::new(n);
        let mut k2 = Triplets::new(n);
        let mut total_mass = 0.0;
        let mut node_x = Vec::with_capacity(nr);
        let mut elements_per_rotor = Vec::with_capacity(nr);

        for (ri, rotor) in model.rotors.iter().enumerate() {
            let mut x = rotor.start;
            let mut xs = vec![x];
            let mut node = 1;
            for sec in &rotor.sections {
                let mat_name = sec
                    .material
                    .as_ref()
                    .or(rotor.material.as_ref())
                    .cloned()
                    .unwrap_or_default();
                let mat = model.material(&mat_name).ok_or_else(|| {
                    assembly_error(
                        format!("rotor[{ri}].material"),
                        format!("no material named `{mat_name}`"),
                    )
                })?;
                let le = sec.length / sec.n_elements as f64;
                let el = ShaftElement {
                    length: le,
                    outer_diameter: sec.outer_diameter,
                    inner_diameter: sec.inner_diameter,
                    youngs_modulus: mat.youngs_modulus,
                    shear_modulus: mat.shear_modulus(),
                    density: mat.density,
                    shear: rotor.shear_deformation,
                };
                let mut mats = el.matrices();
                if sec.axial_force != 0.0 {
                    let kg = el.geometric_stiffness(sec.axial_force);
                    for (row, add) in mats.stiffness.iter_mut().zip(kg) {
                        for (x, a) in row.iter_mut().zip(add) {
                            *x += a;
                        }
                    }
                }
                for _ in 0..sec.n_elements {
                    let base = dofs.rotor_dof(ri, node, 0);
                    for i in 0..2 * NODE_DOFS {
                        for j in 0..2 * NODE_DOFS {
                            m.add(base + i, base + j, mats.mass[i][j]);
                            k.add(base + i, base + j, mats.stiffness[i][j]);
                            g.add(
                                base + i,
                                base + j,
                                rotor.speed_ratio * mats.gyroscopic[i][j],
                            );
                            if let Some(r) = &sec.rayleigh {
                                c.add(
                                    base + i,
                                    base + j,
                                    r.alpha * mats.mass[i][j] + r.beta * mats.stiffness[i][j],
                                );
                            }
                        }
                    }
                    total_mass += el.mass();
                    x += le;
                    xs.push(x);
                    node += 1;
                }
            }
            elements_per_rotor.push(node - 1);
            node_x.push(xs);
        }

        let mut disks = Vec::new();
        for (i, d) in model.disks.iter().enumerate() {
            let ri = model.rotor_index(d.rotor.as_deref()).ok_or_else(|| {
                assembly_error(format!("disk[{i}].rotor"), "rotor not found".into())
            })?;
            let inertia = match d.mass {
                Some(mass) => DiskInertia {
                    mass,
                    diametral: d.diametral_inertia.unwrap_or(0.0),
                    polar: d.polar_inertia.unwrap_or(0.0),
                },
                None => {
                    let mat = d
                        .material
                        .as_deref()
                        .and_then(|n| model.material(n))
                        .ok_or_else(|| {
                            assembly_error(
                                format!("disk[{i}].material"),
                                "material not found".into(),
                            )
                        })?;
                    DiskInertia::from_geometry(
                        d.width.unwrap_or(0.0),
                        d.outer_diameter.unwrap_or(0.0),
                        d.bore_diameter.unwrap_or(0.0),
                        mat.density,
                    )
                }
            };
            let base = dofs.rotor_dof(ri, d.node, 0);
            let (dm, dg) = (inertia.mass_matrix(), inertia.gyroscopic_matrix());
            for a in 0..NODE_DOFS {
                for b in 0..NODE_DOFS {
                    m.add(base + a, base + b, dm[a][b]);
                    g.add(base + a, base + b, model.rotors[ri].speed_ratio * dg[a][b]);
                }
            }
            total_mass += inertia.mass;
            disks.push(DiskInfo {
                name: d.name.clone().unwrap_or_else(|| format!("disk{}", i + 1)),
                rotor: ri,
                node: d.node,
                mass: inertia.mass,
                diametral_inertia: inertia.diametral,
                polar_inertia: inertia.polar,
            });
        }

        for (bi, b) in model.bodies.iter().enumerate() {
            let (dy, dz) = (dofs.body_dof(bi, 0), dofs.body_dof(bi, 1));
            m.add(dy, dy, b.mass);
            m.add(dz, dz, b.mass);
            k.add(dy, dy, b.ky);
            k.add(dz, dz, b.kz);
            c.add(dy, dy, b.cy);
            c.add(dz, dz, b.cz);
            total_mass += b.mass;
        }
        // pin stators: a two-node axial bar (consistent mass, EA/l), root on
        // its support (paper 001 eqs. A.5–A.8)
        for (pi, p) in model.pins.iter().enumerate() {
            let slot = model.bodies.len() + pi;
            let (tip, root) = (dofs.body_dof(slot, 0), dofs.body_dof(slot, 1));
            let mat = model
                .materials
                .iter()
                .find(|x| x.name == p.material)
                .ok_or_else(|| assembly_error(format!("pin[{pi}].material"), "unknown".into()))?;
            let mass = mat.density * p.area * p.length;
            let ka = mat.youngs_modulus * p.area / p.length;
            for (a, b, mv, kv) in [
                (tip, tip, mass / 3.0, ka),
                (root, root, mass / 3.0, ka),
                (tip, root, mass / 6.0, -ka),
                (root, tip, mass / 6.0, -ka),
            ] {
                m.add(a, b, mv);
                k.add(a, b, kv);
            }
            k.add(root, root, p.support_stiffness);
            c.add(root, root, p.support_damping);
            total_mass += mass;
        }

        let mut connections = Vec::new();
        let groups: [(&str, &Vec<Connection>, bool); 2] = [
            ("bearing", &model.bearings, true),
            ("link", &model.links, false),
        ];
        for (kind, list, is_bearing) in groups {
            for (i, con) in list.iter().enumerate() {
                let field = format!("{kind}[{i}]");
                let a = crate::model::validate_end_a(con)
                    .ok_or_else(|| assembly_error(field.clone(), "missing first end".into()))?;
                let a = point_dofs(model, &dofs, &a)
                    .ok_or_else(|| assembly_error(field.clone(), "bad end".into()))?;
                let b = end_b(model, &dofs, con.b.as_ref())
                    .ok_or_else(|| assembly_error(field.clone(), "bad end b".into()))?;
                let coefficients = match &con.table {
                    None => Coefficients::Constant(
                        [
                            con.kyy, con.kyz, con.kzy, con.kzz, con.cyy, con.cyz, con.czy, con.czz,
                        ]
                        .map(|v| v.unwrap_or(0.0)),
                    ),
                    Some(t) => {
                        let cols = [
                            &t.kyy, &t.kyz, &t.kzy, &t.kzz, &t.cyy, &t.cyz, &t.czy, &t.czz,
                        ];
                        let values = (0..t.speed_rpm.len())
                            .map(|s| cols.map(|col| col.get(s).copied().unwrap_or(0.0)))
                            .collect();
                        let speeds = t
                            .speed_rpm
                            .iter()
                            .map(|&r| crate::rpm_to_rad_s(r))
                            .collect();
                        Coefficients::Table { speeds, values }
                    }
                };
                let lc = LinearConnection {
                    name: con
                        .name
                        .clone()
                        .unwrap_or_else(|| format!("{kind}{}", i + 1)),
                    is_bearing,
                    a,
                    b,
                    coefficients,
                };
                if !lc.coefficients.is_speed_dependent() {
                    lc.for_each_entry(0.0, |i, j, kv, cv| {
                        k.add(i, j, kv);
                        c.add(i, j, cv);
                    });
                }
                connections.push(lc);
            }
        }

        total_mass +=
            super::lumped::assemble(model, &dofs, [&mut m, &mut c, &mut g, &mut k, &mut k2])?;
        if let Some(d) = &model.drive {
            // the spin's inertia J (validated > 0)
            if let Some(spin) = dofs.find(SPIN_LABEL) {
                m.add(spin, spin, d.inertia.unwrap_or(0.0));
            }
        }

        let mut gravity = vec![0.0; n];
        let m_sparse = m.build();
        if let Some(gr) = &model.gravity {
            // f = M·a_g for a uniform lateral acceleration field: apply M to the
            // rigid translation field (1 on every y DOF times g_y, …).
            let mut field = vec![0.0; n];
            for (dof, fv) in field.iter_mut().enumerate() {
                match dofs.owner(dof) {
                    super::DofOwner::RotorNode { dir, .. } | super::DofOwner::Body { dir, .. }
                        if dir == Y =>
                    {
                        *fv = gr.y
                    }
                    super::DofOwner::RotorNode { dir, .. } | super::DofOwner::Body { dir, .. }
                        if dir == Z =>
                    {
                        *fv = gr.z
                    }
                    super::DofOwner::Scalar { index } => {
                        *fv = match dofs.scalar_dirs[index] {
                            Some(Y) => gr.y,
                            Some(Z) => gr.z,
                            _ => 0.0,
                        }
                    }
                    _ => {}
                }
            }
            m_sparse.matvec(&field, &mut gravity);
        }

        let unbalances = model
            .unbalances
            .iter()
            .map(|u| {
                let (y, z, speed_ratio) = match (&u.body, u.node) {
                    (Some(b), _) => {
                        let bi = model.bodies.iter().position(|x| &x.name == b).unwrap_or(0);
                        (dofs.body_dof(bi, Y), dofs.body_dof(bi, Z), 1.0)
                    }
                    (None, node) => {
                        let ri = model.rotor_index(u.rotor.as_deref()).unwrap_or(0);
                        let node = node.unwrap_or(1);
                        (
                            dofs.rotor_dof(ri, node, Y),
                            dofs.rotor_dof(ri, node, Z),
                            model.rotors[ri].speed_ratio,
                        )
                    }
                };
                UnbalanceLoad {
                    y,
                    z,
                    me: u.magnitude,
                    phase: u.phase_deg.to_radians(),
                    speed_ratio,
                }
            })
            .collect();

        let mut sys = System {
            name: model.meta.name.clone(),
            dofs,
            m: m_sparse,
            c: c.build(),
            g: g.build(),
            k: k.build(),
            k2: k2.build(),
            connections,
            gravity,
            unbalances,
            disks,
            elements_per_rotor,
            node_x,
            total_mass,
            rayleigh: None,
            pending_modal_damping: None,
        };
        damping_in_range(model, &sys)?;
        if let Some(d) = &model.damping {
            if let Some(r) = d.rayleigh {
                sys.apply_rayleigh(r.alpha, r.beta);
            }
            sys.pending_modal_damping = d.modal.clone();
        }
        Ok(sys)
    }
}

/// Largest damping ratio c/(2√(k·m)) a linear connection may have against
/// the model's scales (k: the largest stiffness on the diagonal of K, m: the
/// total mass). Far beyond critical damping a connection acts as a rigid
/// one; beyond this the pencil's time scales (m/c and c/k) differ by more
/// than double precision can hold, and the eigen-analyses behind modal
/// damping and Campbell diagrams fail slowly instead of answering (issue
/// 22: `czz = 1e18` on paper 001's rotor took 26 s to fail).
pub const MAX_CONNECTION_DAMPING_RATIO: f64 = 1e6;

/// Every damping coefficient of a bearing or link within
/// [`MAX_CONNECTION_DAMPING_RATIO`] of the model's critical damping scale.
fn damping_in_range(model: &Model, sys: &System) -> Result<(), InputError> {
    let k_max = sys
        .k
        .entries
        .iter()
        .filter(|&&(i, j, _)| i == j)
        .fold(0.0f64, |a, &(_, _, v)| a.max(v.abs()));
    let m = sys.total_mass;
    if !(k_max > 0.0 && m > 0.0) {
        return Ok(());
    }
    let c_max = MAX_CONNECTION_DAMPING_RATIO * 2.0 * (k_max * m).sqrt();
    let groups: [(&str, &Vec<Connection>); 2] =
        [("bearing", &model.bearings), ("link", &model.links)];
    for (kind, list) in groups {
        for (i, con) in list.iter().enumerate() {
            let mut values: Vec<(&str, f64)> = [
                ("cyy", con.cyy),
                ("cyz", con.cyz),
                ("czy", con.czy),
                ("czz", con.czz),
            ]
            .into_iter()
            .filter_map(|(n, v)| Some((n, v?)))
            .collect();
            if let Some(t) = &con.table {
                for (n, col) in [
                    ("table.cyy", &t.cyy),
                    ("table.cyz", &t.cyz),
                    ("table.czy", &t.czy),
                    ("table.czz", &t.czz),
                ] {
                    values.extend(col.iter().map(|&v| (n, v)));
                }
            }
            if let Some((n, v)) = values.into_iter().find(|(_, v)| v.abs() > c_max) {
                return Err(assembly_error(
                    format!("{kind}[{i}].{n}"),
                    format!(
                        "{v:e} N·s/m is a damping ratio of {:.1e} against the model's critical damping scale 2√(k·m) = {:.3e} N·s/m (k = {k_max:.3e} N/m, the stiffest DOF; m = {m:.4e} kg): at most {MAX_CONNECTION_DAMPING_RATIO:e} (such a connection is rigid; model it as a stiff spring)",
                        v.abs() / (2.0 * (k_max * m).sqrt()),
                        2.0 * (k_max * m).sqrt()
                    ),
                ));
            }
        }
    }
    Ok(())
}
