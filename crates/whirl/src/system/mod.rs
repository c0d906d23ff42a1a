//! The assembled system the solvers see: sparse M, C, G, K (assembled once),
//! linear connections whose coefficients may depend on speed, the DOF map,
//! and the load data (gravity, unbalances).
//!
//! Equations of motion at reference spin speed Ω:
//! M q̈ + (C + C_s(Ω) + Ω G) q̇ + (K + K_s(Ω)) q = f(t),
//! where C_s, K_s come from speed-tabulated connections and G already holds
//! each rotor's `speed_ratio`.

pub(crate) mod assemble;
mod dofs;
pub mod excitation;
mod lumped;
pub mod speed;

pub use dofs::{DofMap, DofOwner};
pub use lumped::radial_coefficients;
pub(crate) use lumped::{absorber_dofs, looseness_dofs, radial_ends};

use crate::linalg::Sparse;

/// Label of the spin-angle DOF of a non-ideal drive (`[drive]`).
pub const SPIN_LABEL: &str = "spin";

/// Where a connection sits: the (y, z) DOFs of each end, `None` where that
/// end is held by ground in that direction.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearConnection {
    /// Name for outputs (`bearing1`, or the user's name).
    pub name: String,
    /// True for `[[bearing]]`, false for `[[link]]`.
    pub is_bearing: bool,
    /// (y, z) DOFs of end a.
    pub a: End,
    /// (y, z) DOFs of end b (`[None, None]`: ground).
    pub b: End,
    /// Coefficients.
    pub coefficients: Coefficients,
}

/// The (y, z) DOFs of a point; `None` in a direction held by ground.
pub type End = [Option<usize>; 2];

/// Relative displacement (y, z) of end a to end b in `x` (ground = 0).
pub fn relative(a: &End, b: &End, x: &[f64]) -> [f64; 2] {
    let at = |e: &End, i: usize| e[i].map_or(0.0, |d| x[d]);
    [at(a, 0) - at(b, 0), at(a, 1) - at(b, 1)]
}

/// Visit the entries of a 2×2 stiffness k and damping c acting on the
/// relative displacement of `a` to `b`: `f(row, col, k, c)`.
pub fn for_each_pair(
    a: &End,
    b: &End,
    k: [[f64; 2]; 2],
    c: [[f64; 2]; 2],
    mut f: impl FnMut(usize, usize, f64, f64),
) {
    for i in 0..2 {
        for j in 0..2 {
            for (ri, si) in [(a[i], 1.0), (b[i], -1.0)] {
                for (cj, sj) in [(a[j], 1.0), (b[j], -1.0)] {
                    if let (Some(r), Some(col)) = (ri, cj) {
                        f(r, col, si * sj * k[i][j], si * sj * c[i][j]);
                    }
                }
            }
        }
    }
}

/// Stiffness/damping of a connection, ordered kyy, kyz, kzy, kzz, cyy, cyz, czy, czz.
#[derive(Debug, Clone, PartialEq)]
pub enum Coefficients {
    /// Constant.
    Constant([f64; 8]),
    /// Tabulated over speed (rad/s), linearly interpolated, clamped at the ends.
    Table {
        /// Speeds, rad/s, increasing.
        speeds: Vec<f64>,
        /// One row of 8 coefficients per speed.
        values: Vec<[f64; 8]>,
    },
}

impl Coefficients {
    /// Coefficients at spin speed `w` (rad/s).
    pub fn at(&self, w: f64) -> [f64; 8] {
        match self {
            Coefficients::Constant(c) => *c,
            Coefficients::Table { speeds, values } => {
                let w = w.abs();
                if w <= speeds[0] {
                    return values[0];
                }
                let last = speeds.len() - 1;
                if w >= speeds[last] {
                    return values[last];
                }
                let k = speeds.partition_point(|&s| s <= w) - 1;
                let t = (w - speeds[k]) / (speeds[k + 1] - speeds[k]);
                let mut out = [0.0; 8];
                for (i, o) in out.iter_mut().enumerate() {
                    *o = values[k][i] + t * (values[k + 1][i] - values[k][i]);
                }
                out
            }
        }
    }

    /// Whether the coefficients vary with speed.
    pub fn is_speed_dependent(&self) -> bool {
        matches!(self, Coefficients::Table { .. })
    }
}

impl LinearConnection {
    /// Visit the global stiffness and damping entries of this connection at
    /// speed `w`: `f(row, col, k, c)`.
    pub fn for_each_entry(&self, w: f64, f: impl FnMut(usize, usize, f64, f64)) {
        let v = self.coefficients.at(w);
        let k = [[v[0], v[1]], [v[2], v[3]]];
        let c = [[v[4], v[5]], [v[6], v[7]]];
        for_each_pair(&self.a, &self.b, k, c, f);
    }
}

/// An unbalance load on a rotor node or a spinning body.
#[derive(Debug, Clone, PartialEq)]
pub struct UnbalanceLoad {
    /// y DOF.
    pub y: usize,
    /// z DOF.
    pub z: usize,
    /// m·e, kg·m.
    pub me: f64,
    /// Angle at spin angle 0, rad, from +y towards +z.
    pub phase: f64,
    /// Spin of this rotor relative to the reference speed.
    pub speed_ratio: f64,
}

/// A rigid disk as placed in the system.
#[derive(Debug, Clone, PartialEq)]
pub struct DiskInfo {
    /// Name (given or `disk1`, …).
    pub name: String,
    /// Rotor index.
    pub rotor: usize,
    /// Node (1-based).
    pub node: usize,
    /// Mass, kg.
    pub mass: f64,
    /// Diametral inertia, kg·m².
    pub diametral_inertia: f64,
    /// Polar inertia, kg·m².
    pub polar_inertia: f64,
}

/// The assembled linear structure and loads.
#[derive(Debug, Clone)]
pub struct System {
    /// Model name.
    pub name: String,
    /// DOF numbering.
    pub dofs: DofMap,
    /// Mass matrix.
    pub m: Sparse,
    /// Constant damping (elements, constant connections, Rayleigh).
    pub c: Sparse,
    /// Gyroscopic matrix per unit reference speed (skew; includes speed ratios).
    pub g: Sparse,
    /// Constant stiffness (shaft elements, constant connections, body supports).
    pub k: Sparse,
    /// Spin softening K_Ω² per (rad/s)² of the reference speed: the
    /// stiffness at speed Ω is K − Ω²·K_Ω² (lumped `[[matrix]]` blocks only;
    /// empty for FE models, whose inertial-frame elements have none).
    pub k2: Sparse,
    /// All bearings and links (constant ones are also already in `k`, `c`).
    pub connections: Vec<LinearConnection>,
    /// Gravity load vector, N.
    pub gravity: Vec<f64>,
    /// Unbalances.
    pub unbalances: Vec<UnbalanceLoad>,
    /// Disks.
    pub disks: Vec<DiskInfo>,
    /// Number of shaft elements per rotor.
    pub elements_per_rotor: Vec<usize>,
    /// Axial coordinates of the nodes of each rotor, m.
    pub node_x: Vec<Vec<f64>>,
    /// Total mass (shafts + disks + bodies), kg.
    pub total_mass: f64,
    /// Rayleigh coefficients applied globally, when any.
    pub rayleigh: Option<(f64, f64)>,
    /// Modal damping still to be resolved into Rayleigh coefficients.
    pub pending_modal_damping: Option<crate::model::ModalDamping>,
}

impl System {
    /// Number of DOFs.
    pub fn n(&self) -> usize {
        self.dofs.n
    }

    /// Stiffness of the speed-dependent connections only, at speed `w`.
    pub fn speed_dependent(&self, w: f64) -> (Sparse, Sparse) {
        let mut k = crate::linalg::Triplets::new(self.n());
        let mut c = crate::linalg::Triplets::new(self.n());
        for con in self
            .connections
            .iter()
            .filter(|c| c.coefficients.is_speed_dependent())
        {
            con.for_each_entry(w, |i, j, kv, cv| {
                k.add(i, j, kv);
                c.add(i, j, cv);
            });
        }
        (k.build(), c.build())
    }

    /// Total stiffness K + K_s(w) − w²K_Ω².
    pub fn k_at(&self, w: f64) -> Sparse {
        let (ks, _) = self.speed_dependent(w);
        let k = Sparse::combine(1.0, &self.k, 1.0, &ks);
        if self.has_spin_softening() {
            Sparse::combine(1.0, &k, -w * w, &self.k2)
        } else {
            k
        }
    }

    /// The mass a rigid translation along y and along z moves, kg:
    /// r_dᵀ M r_d with r_d = 1 on the DOFs translating along d
    /// ([`DofMap::direction`]). Exact for consistent shaft mass matrices,
    /// and it counts a lumped body declared as a y and a z `[[dof]]` once
    /// per direction (issue 22: `total_mass` adds both).
    pub fn mass_along(&self) -> [f64; 2] {
        let mut out = [0.0; 2];
        for &(i, j, v) in &self.m.entries {
            match (self.dofs.direction(i), self.dofs.direction(j)) {
                (Some(a), Some(b)) if a == b => out[a] += v,
                _ => {}
            }
        }
        out
    }

    /// Whether the model has a spin-softening matrix K_Ω².
    pub fn has_spin_softening(&self) -> bool {
        self.k2.entries.iter().any(|&(_, _, v)| v != 0.0)
    }

    /// Total damping matrix including gyroscopics, C + C_s(w) + w G.
    pub fn d_at(&self, w: f64) -> Sparse {
        let (_, cs) = self.speed_dependent(w);
        let c = Sparse::combine(1.0, &self.c, 1.0, &cs);
        Sparse::combine(1.0, &c, w, &self.g)
    }

    /// The connections whose coefficients change with the spin (refilled
    /// per speed by the dynamic stiffness and the harmonic balance).
    pub fn speed_dependent_connections(&self) -> impl Iterator<Item = &LinearConnection> {
        self.connections
            .iter()
            .filter(|c| c.coefficients.is_speed_dependent())
    }

    /// Pattern entries touched by speed-dependent connections.
    pub fn speed_dependent_pattern(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        for con in self
            .connections
            .iter()
            .filter(|c| c.coefficients.is_speed_dependent())
        {
            con.for_each_entry(0.0, |i, j, _, _| p.push((i, j)));
        }
        p
    }

    /// Whether any connection is speed dependent.
    pub fn has_speed_dependence(&self) -> bool {
        self.connections
            .iter()
            .any(|c| c.coefficients.is_speed_dependent())
    }

    /// Add Rayleigh damping α M + β (K + K_s(0)) to `c` (K_Ω² vanishes at rest).
    pub fn apply_rayleigh(&mut self, alpha: f64, beta: f64) {
        let k0 = self.k_at(0.0);
        let r = Sparse::combine(alpha, &self.m, beta, &k0);
        self.c = Sparse::combine(1.0, &self.c, 1.0, &r);
        self.rayleigh = Some((alpha, beta));
    }
}
