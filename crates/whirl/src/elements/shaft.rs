//! Timoshenko shaft element: 2 nodes × (y, z, θy, θz), consistent mass with
//! rotary inertia, stiffness with shear deformation, gyroscopic matrix.
//!
//! Per bending plane the element uses the classical interdependent
//! cubic/quadratic Timoshenko interpolation (Przemieniecki; Friswell et al.,
//! *Dynamics of Rotating Machines*, ch. 5) with Φ = 12EI/(κGAL²), giving the
//! 4×4 plane matrices on (w1, s1, w2, s2), s the cross-section rotation:
//! stiffness K_p, translational mass M_t and rotary mass M_r.
//! The x–y plane has (w, s) = (y, θz); the x–z plane has (w, s) = (z, −θy).
//!
//! Gyroscopics follow from the rotational kinetic energy per unit length
//! −2ρIΩ θ̇z θy (polar inertia 2I): with θz = N_r S_a q and θy = −N_r S_c q,
//! P = −2 S_aᵀ M_r S_c and G = Pᵀ − P (per unit Ω), consistent with the disk.
//!
//! Shear coefficient: Cowper (1966) for a hollow circular section,
//! κ = 6(1+ν)(1+m²)² / [(7+6ν)(1+m²)² + (20+12ν)m²], m = d_i/d_o.

use super::{TY, TZ, Y, Z};
use std::f64::consts::PI;

/// Geometric and material data of one element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShaftElement {
    /// Length, m.
    pub length: f64,
    /// Outer diameter, m.
    pub outer_diameter: f64,
    /// Inner diameter, m.
    pub inner_diameter: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus: f64,
    /// Shear modulus, Pa.
    pub shear_modulus: f64,
    /// Density, kg/m³.
    pub density: f64,
    /// Include shear deformation (false → Euler–Bernoulli, Φ = 0).
    pub shear: bool,
}

/// 4×4 plane matrix on (w1, s1, w2, s2).
pub type Mat4 = [[f64; 4]; 4];

/// 8×8 element matrix on (y1, z1, θy1, θz1, y2, z2, θy2, θz2).
pub type Mat8 = [[f64; 8]; 8];

/// Element matrices.
#[derive(Debug, Clone, Copy)]
pub struct ShaftMatrices {
    /// Mass (translational + rotary), kg / kg·m².
    pub mass: Mat8,
    /// Stiffness, N/m / N·m/rad.
    pub stiffness: Mat8,
    /// Gyroscopic per unit spin speed (skew), kg·m²… (multiply by Ω).
    pub gyroscopic: Mat8,
}

/// Indices of the x–y plane (y, θz) and x–z plane (z, θy) DOFs in the 8×8
/// element, and the sign mapping plane rotation s to θy (s = −θy).
const PLANE_A: [usize; 4] = [Y, TZ, 4 + Y, 4 + TZ];
const PLANE_C: [usize; 4] = [Z, TY, 4 + Z, 4 + TY];
const SIGN_C: [f64; 4] = [1.0, -1.0, 1.0, -1.0];

impl ShaftElement {
    /// Cross-section area, m².
    pub fn area(&self) -> f64 {
        PI * (self.outer_diameter.powi(2) - self.inner_diameter.powi(2)) / 4.0
    }

    /// Second moment of area about a diameter, m⁴.
    pub fn second_moment(&self) -> f64 {
        PI * (self.outer_diameter.powi(4) - self.inner_diameter.powi(4)) / 64.0
    }

    /// Poisson ratio implied by E and G.
    pub fn poisson_ratio(&self) -> f64 {
        self.youngs_modulus / (2.0 * self.shear_modulus) - 1.0
    }

    /// Cowper's shear coefficient for a hollow circular section.
    pub fn shear_coefficient(&self) -> f64 {
        let nu = self.poisson_ratio();
        let m = self.inner_diameter / self.outer_diameter;
        let m2 = m * m;
        let a = (1.0 + m2).powi(2);
        6.0 * (1.0 + nu) * a / ((7.0 + 6.0 * nu) * a + (20.0 + 12.0 * nu) * m2)
    }

    /// Shear parameter Φ = 12EI/(κGAL²) (0 without shear deformation).
    pub fn phi(&self) -> f64 {
        if !self.shear {
            return 0.0;
        }
        12.0 * self.youngs_modulus * self.second_moment()
            / (self.shear_coefficient() * self.shear_modulus * self.area() * self.length.powi(2))
    }

    /// Mass of the element, kg.
    pub fn mass(&self) -> f64 {
        self.density * self.area() * self.length
    }

    /// Plane matrices (K_p, M_t, M_r) on (w1, s1, w2, s2).
    pub fn plane_matrices(&self) -> (Mat4, Mat4, Mat4) {
        let l = self.length;
        let p = self.phi();
        let ei = self.youngs_modulus * self.second_moment();
        let kf = ei / (l.powi(3) * (1.0 + p));
        let k = [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, (4.0 + p) * l * l, -6.0 * l, (2.0 - p) * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, (2.0 - p) * l * l, -6.0 * l, (4.0 + p) * l * l],
        ]
        .map(|r| r.map(|v| v * kf));

        let p2 = p * p;
        let m1 = 13.0 / 35.0 + 7.0 * p / 10.0 + p2 / 3.0;
        let m2 = 11.0 / 210.0 + 11.0 * p / 120.0 + p2 / 24.0;
        let m3 = 9.0 / 70.0 + 3.0 * p / 10.0 + p2 / 6.0;
        let m4 = 13.0 / 420.0 + 3.0 * p / 40.0 + p2 / 24.0;
        let m5 = 1.0 / 105.0 + p / 60.0 + p2 / 120.0;
        let m6 = -(1.0 / 140.0 + p / 60.0 + p2 / 120.0);
        let mtf = self.density * self.area() * l / (1.0 + p).powi(2);
        let mt = [
            [m1, m2 * l, m3, -m4 * l],
            [m2 * l, m5 * l * l, m4 * l, m6 * l * l],
            [m3, m4 * l, m1, -m2 * l],
            [-m4 * l, m6 * l * l, -m2 * l, m5 * l * l],
        ]
        .map(|r| r.map(|v| v * mtf));

        let m7 = 6.0 / 5.0;
        let m8 = 1.0 / 10.0 - p / 2.0;
        let m9 = 2.0 / 15.0 + p / 6.0 + p2 / 3.0;
        let m10 = -1.0 / 30.0 - p / 6.0 + p2 / 6.0;
        let mrf = self.density * self.second_moment() / (l * (1.0 + p).powi(2));
        let mr = [
            [m7, m8 * l, -m7, m8 * l],
            [m8 * l, m9 * l * l, -m8 * l, m10 * l * l],
            [-m7, -m8 * l, m7, -m8 * l],
            [m8 * l, m10 * l * l, -m8 * l, m9 * l * l],
        ]
        .map(|r| r.map(|v| v * mrf));
        (k, mt, mr)
    }

    /// Geometric stiffness of an axial force P (N, tension > 0): the
    /// consistent matrix of the cubic (Euler–Bernoulli) shape functions,
    /// P/(30L)·[[36, 3L, −36, 3L], [3L, 4L², −3L, −L²], [−36, −3L, 36, −3L],
    /// [3L, −L², −3L, 4L²]] per bending plane (Przemieniecki, *Theory of
    /// Matrix Structural Analysis*, §15), from the axial force's work
    /// ½∫P w'² dx; used for Timoshenko elements too, as is usual. Tension
    /// stiffens, compression softens (buckling where K + K_G is singular).
    pub fn geometric_stiffness(&self, axial_force: f64) -> Mat8 {
        let l = self.length;
        let c = axial_force / (30.0 * l);
        let kg: Mat4 = [
            [36.0 * c, 3.0 * l * c, -36.0 * c, 3.0 * l * c],
            [3.0 * l * c, 4.0 * l * l * c, -3.0 * l * c, -l * l * c],
            [-36.0 * c, -3.0 * l * c, 36.0 * c, -3.0 * l * c],
            [3.0 * l * c, -l * l * c, -3.0 * l * c, 4.0 * l * l * c],
        ];
        let mut out = [[0.0; 8]; 8];
        for i in 0..4 {
            for j in 0..4 {
                out[PLANE_A[i]][PLANE_A[j]] += kg[i][j];
                out[PLANE_C[i]][PLANE_C[j]] += SIGN_C[i] * SIGN_C[j] * kg[i][j];
            }
        }
        out
    }

    /// The 8×8 element matrices in node coordinates.
    pub fn matrices(&self) -> ShaftMatrices {
        let (kp, mt, mr) = self.plane_matrices();
        let mut mass = [[0.0; 8]; 8];
        let mut stiffness = [[0.0; 8]; 8];
        let mut p = [[0.0; 8]; 8];
        for i in 0..4 {
            for j in 0..4 {
                let (ai, aj) = (PLANE_A[i], PLANE_A[j]);
                let (ci, cj) = (PLANE_C[i], PLANE_C[j]);
                let s = SIGN_C[i] * SIGN_C[j];
                let mp = mt[i][j] + mr[i][j];
                mass[ai][aj] += mp;
                mass[ci][cj] += s * mp;
                stiffness[ai][aj] += kp[i][j];
                stiffness[ci][cj] += s * kp[i][j];
                p[ai][cj] += -2.0 * mr[i][j] * SIGN_C[j];
            }
        }
        let mut gyroscopic = [[0.0; 8]; 8];
        for i in 0..8 {
            for j in 0..8 {
                gyroscopic[i][j] = p[j][i] - p[i][j];
            }
        }
        ShaftMatrices {
            mass,
            stiffness,
            gyroscopic,
        }
    }
}
