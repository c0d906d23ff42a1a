//! Linear algebra used by the solvers: sparse assembly storage, banded LU
//! (real and complex) with a bandwidth-reducing ordering, and the dense
//! eigen-solvers (through faer, kept behind this module because faer's API
//! changes between minor versions).

pub mod banded;
pub mod dense;
pub mod krylov;
pub mod ordering;
pub mod scalar;
pub mod sparse;

pub use banded::{BandMatrix, BandedLayout, BandedLu};
pub use scalar::Scalar;
pub use sparse::{Sparse, SparsePair, Triplets};

/// Complex double.
pub type C64 = num_complex::Complex64;
