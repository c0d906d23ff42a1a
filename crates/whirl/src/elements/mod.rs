//! Element matrices in local coordinates: Timoshenko shaft element, rigid disk.
//!
//! DOFs per rotor node, in this order: lateral displacements y, z and
//! rotations θy, θz about the y and z axes (right-handed, spin about +x).
//! For bending in the x–y plane the slope is dy/dx = θz; in the x–z plane it
//! is dz/dx = −θy. See `docs/conventions.md`.

pub mod disk;
pub mod shaft;

/// Local DOF offsets within a rotor node.
pub const Y: usize = 0;
/// z displacement.
pub const Z: usize = 1;
/// Rotation about y.
pub const TY: usize = 2;
/// Rotation about z.
pub const TZ: usize = 3;
/// DOFs per rotor node.
pub const NODE_DOFS: usize = 4;
