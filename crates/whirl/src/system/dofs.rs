//! DOF numbering: rotor nodes (y, z, θy, θz) rotor after rotor, then bodies
//! (y, z), then pin stators (tip, root: axial displacements along the pin),
//! then the named scalar DOFs of `[[dof]]`.

use crate::elements::{NODE_DOFS, Y, Z};
use crate::model::{Model, Point};

/// What a DOF belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DofOwner {
    /// Rotor `rotor` (index), node `node` (1-based), local direction 0..4 (y, z, θy, θz).
    RotorNode {
        /// Rotor index.
        rotor: usize,
        /// 1-based node.
        node: usize,
        /// 0 = y, 1 = z, 2 = θy, 3 = θz.
        dir: usize,
    },
    /// Body slot (bodies, then pins), direction 0 = y, 1 = z (pins: 0 =
    /// tip, 1 = root, axial).
    Body {
        /// Body slot index.
        body: usize,
        /// 0 = y (pin: tip), 1 = z (pin: root).
        dir: usize,
    },
    /// A named scalar DOF (`[[dof]]`).
    Scalar {
        /// Index among the scalar DOFs.
        index: usize,
    },
}

/// Global DOF numbering.
#[derive(Debug, Clone, PartialEq)]
pub struct DofMap {
    /// Total DOFs.
    pub n: usize,
    /// First DOF of each rotor.
    pub rotor_offset: Vec<usize>,
    /// Node count of each rotor.
    pub rotor_nodes: Vec<usize>,
    /// Rotor names.
    pub rotor_names: Vec<String>,
    /// First DOF of the bodies.
    pub body_offset: usize,
    /// Body-slot names (bodies, then pins).
    pub body_names: Vec<String>,
    /// Per body slot: a pin (axial tip/root DOFs) rather than a body (y, z).
    pub axial: Vec<bool>,
    /// First DOF of the named scalar DOFs (= n when there are none).
    pub scalar_offset: usize,
    /// Names (labels) of the scalar DOFs.
    pub scalar_names: Vec<String>,
    /// Lateral direction of each scalar DOF (0 = y, 1 = z), when it has one.
    pub scalar_dirs: Vec<Option<usize>>,
}

const DIR: [&str; 4] = ["y", "z", "ty", "tz"];

impl DofMap {
    /// Numbering for rotors with the given node counts and `n_bodies` bodies.
    pub fn new(rotor_names: Vec<String>, rotor_nodes: Vec<usize>, body_names: Vec<String>) -> Self {
        let mut off = Vec::with_capacity(rotor_nodes.len());
        let mut n = 0;
        for &k in &rotor_nodes {
            off.push(n);
            n += NODE_DOFS * k;
        }
        let body_offset = n;
        n += 2 * body_names.len();
        DofMap {
            n,
            rotor_offset: off,
            rotor_nodes,
            rotor_names,
            body_offset,
            axial: vec![false; body_names.len()],
            body_names,
            scalar_offset: n,
            scalar_names: Vec::new(),
            scalar_dirs: Vec::new(),
        }
    }

    /// Append pin stators (two axial DOFs each) after the bodies (before
    /// any scalar DOFs).
    pub fn add_pins(&mut self, names: Vec<String>) {
        debug_assert!(self.scalar_names.is_empty(), "pins come before scalar DOFs");
        self.n += 2 * names.len();
        self.scalar_offset = self.n;
        self.axial.extend(names.iter().map(|_| true));
        self.body_names.extend(names);
    }

    /// Append named scalar DOFs (name, lateral direction if any) at the end.
    pub fn add_scalars(&mut self, dofs: Vec<(String, Option<usize>)>) {
        self.n += dofs.len();
        for (name, dir) in dofs {
            self.scalar_names.push(name);
            self.scalar_dirs.push(dir);
        }
    }

    /// Global DOF of scalar DOF `index`.
    pub fn scalar_dof(&self, index: usize) -> usize {
        self.scalar_offset + index
    }

    /// The global DOF whose [`label`](Self::label) is `label`.
    pub fn find(&self, label: &str) -> Option<usize> {
        if let Some(k) = self.scalar_names.iter().position(|s| s == label) {
            return Some(self.scalar_dof(k));
        }
        (0..self.scalar_offset).find(|&d| self.label(d) == label)
    }

    /// Global DOF of rotor `rotor`, node `node` (1-based), direction `dir`.
    pub fn rotor_dof(&self, rotor: usize, node: usize, dir: usize) -> usize {
        self.rotor_offset[rotor] + NODE_DOFS * (node - 1) + dir
    }

    /// Global DOF of body `body`, direction 0 (y) or 1 (z).
    pub fn body_dof(&self, body: usize, dir: usize) -> usize {
        self.body_offset + 2 * body + dir
    }

    /// Owner of a global DOF.
    pub fn owner(&self, dof: usize) -> DofOwner {
        if dof >= self.scalar_offset {
            return DofOwner::Scalar {
                index: dof - self.scalar_offset,
            };
        }
        if dof >= self.body_offset {
            let k = dof - self.body_offset;
            return DofOwner::Body {
                body: k / 2,
                dir: k % 2,
            };
        }
        let rotor = self
            .rotor_offset
            .iter()
            .rposition(|&o| o <= dof)
            .unwrap_or(0);
        let k = dof - self.rotor_offset[rotor];
        DofOwner::RotorNode {
            rotor,
            node: k / NODE_DOFS + 1,
            dir: k % NODE_DOFS,
        }
    }

    /// Human-readable label, e.g. `rotor.n10.y` or `stator.z`.
    pub fn label(&self, dof: usize) -> String {
        match self.owner(dof) {
            DofOwner::RotorNode { rotor, node, dir } => {
                format!("{}.n{}.{}", self.rotor_names[rotor], node, DIR[dir])
            }
            DofOwner::Body { body, dir } if self.axial[body] => {
                format!("{}.{}", self.body_names[body], ["tip", "root"][dir])
            }
            DofOwner::Body { body, dir } => format!("{}.{}", self.body_names[body], DIR[dir]),
            DofOwner::Scalar { index } => self.scalar_names[index].clone(),
        }
    }

    /// Lateral direction (0 = y, 1 = z) of a translational DOF: rotor node
    /// y/z, body y/z, a `[[dof]]` declared with a `direction`; `None` for
    /// rotations, pin (axial) DOFs and undirected scalar DOFs.
    pub fn direction(&self, dof: usize) -> Option<usize> {
        match self.owner(dof) {
            DofOwner::RotorNode { dir, .. } => (dir < 2).then_some(dir),
            DofOwner::Body { body, dir } => (!self.axial[body]).then_some(dir),
            DofOwner::Scalar { index } => self.scalar_dirs[index],
        }
    }

    /// Whether a DOF is a lateral translation (y or z).
    pub fn is_translation(&self, dof: usize) -> bool {
        match self.owner(dof) {
            DofOwner::RotorNode { dir, .. } => dir < 2,
            DofOwner::Body { .. } => true,
            DofOwner::Scalar { index } => self.scalar_dirs[index].is_some(),
        }
    }
}

/// The (y, z) DOFs of a point (validated; None for a dangling reference).
pub(crate) fn point_dofs(model: &Model, dofs: &DofMap, p: &Point) -> Option<super::End> {
    if p.y.is_some() || p.z.is_some() {
        let find = |l: &Option<String>| match l {
            Some(l) => dofs.find(l).map(Some),
            None => Some(None),
        };
        return Some([find(&p.y)?, find(&p.z)?]);
    }
    match (&p.body, p.node) {
        (Some(b), _) => {
            let bi = model.bodies.iter().position(|x| &x.name == b)?;
            Some([Some(dofs.body_dof(bi, 0)), Some(dofs.body_dof(bi, 1))])
        }
        (None, Some(node)) => {
            let ri = model.rotor_index(p.rotor.as_deref())?;
            Some([
                Some(dofs.rotor_dof(ri, node, Y)),
                Some(dofs.rotor_dof(ri, node, Z)),
            ])
        }
        _ => None,
    }
}

/// The second end of a connection: a point, or ground when absent.
pub(crate) fn end_b(model: &Model, dofs: &DofMap, p: Option<&Point>) -> Option<super::End> {
    match p {
        Some(p) => point_dofs(model, dofs, p),
        None => Some([None, None]),
    }
}
