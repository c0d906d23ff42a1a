//! Rigid disk: mass, diametral and polar inertia at a node (paper 001 appendix A).
//!
//! Kinetic energy (small tilts, spin Ω about x):
//! T = ½m(ẏ² + ż²) + ½I_d(θ̇y² + θ̇z²) + ½I_pΩ² − I_pΩ θ̇z θy,
//! whose Lagrange equations give I_d θ̈y + ΩI_p θ̇z = M_y and I_d θ̈z − ΩI_p θ̇y = M_z:
//! the gyroscopic matrix G (per unit Ω) has G[θy,θz] = I_p, G[θz,θy] = −I_p.

use super::{TY, TZ, Y, Z};

/// Inertia of a rigid disk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiskInertia {
    /// Mass, kg.
    pub mass: f64,
    /// Diametral moment of inertia about the centre, kg·m².
    pub diametral: f64,
    /// Polar moment of inertia, kg·m².
    pub polar: f64,
}

impl DiskInertia {
    /// Inertia of a uniform annular disk of axial width `w`, outer diameter
    /// `od`, bore `bore` and density `rho`:
    /// m = ρπ(D² − d²)w/4, I_p = m(D² + d²)/8, I_d = I_p/2 + m w²/12.
    pub fn from_geometry(w: f64, od: f64, bore: f64, rho: f64) -> Self {
        let mass = rho * std::f64::consts::PI * (od * od - bore * bore) * w / 4.0;
        let polar = mass * (od * od + bore * bore) / 8.0;
        let diametral = polar / 2.0 + mass * w * w / 12.0;
        DiskInertia {
            mass,
            diametral,
            polar,
        }
    }

    /// 4×4 mass matrix on (y, z, θy, θz).
    pub fn mass_matrix(&self) -> [[f64; 4]; 4] {
        let mut m = [[0.0; 4]; 4];
        m[Y][Y] = self.mass;
        m[Z][Z] = self.mass;
        m[TY][TY] = self.diametral;
        m[TZ][TZ] = self.diametral;
        m
    }

    /// 4×4 gyroscopic matrix per unit spin speed (skew-symmetric).
    pub fn gyroscopic_matrix(&self) -> [[f64; 4]; 4] {
        let mut g = [[0.0; 4]; 4];
        g[TY][TZ] = self.polar;
        g[TZ][TY] = -self.polar;
        g
    }
}
