//! Dense eigen-solvers through faer: the symmetric-definite generalised
//! problem K φ = ω² M φ (modal basis) and the general real eigenproblem
//! (first-order form of the gyroscopic/damped system, reference solutions).

use super::C64;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Mat, Par, Side};

/// Error of a dense decomposition.
#[derive(Debug, Clone, PartialEq)]
pub enum DenseError {
    /// M is not symmetric positive definite.
    NotPositiveDefinite,
    /// The eigen-solver did not converge.
    NoConvergence,
}

/// Eigenvalues (ascending) and M-orthonormal eigenvectors (columns) of
/// K φ = λ M φ with K symmetric and M symmetric positive definite.
pub fn sym_generalized_eigen(
    k: &Mat<f64>,
    m: &Mat<f64>,
) -> Result<(Vec<f64>, Mat<f64>), DenseError> {
    let n = k.nrows();
    let llt = m
        .llt(Side::Lower)
        .map_err(|_| DenseError::NotPositiveDefinite)?;
    let l = llt.L();
    // A = L⁻¹ K L⁻ᵀ
    let mut x = k.clone();
    solve_lower_triangular_in_place(l, x.as_mut(), Par::Seq);
    let mut a = x.transpose().to_owned();
    solve_lower_triangular_in_place(l, a.as_mut(), Par::Seq);
    // symmetrise against round-off
    for i in 0..n {
        for j in 0..i {
            let s = 0.5 * (a[(i, j)] + a[(j, i)]);
            a[(i, j)] = s;
            a[(j, i)] = s;
        }
    }
    let evd = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| DenseError::NoConvergence)?;
    let vals: Vec<f64> = (0..n).map(|i| evd.S()[i]).collect();
    let mut phi = evd.U().to_owned();
    // φ = L⁻ᵀ v
    solve_upper_triangular_in_place(l.transpose(), phi.as_mut(), Par::Seq);
    Ok((vals, phi))
}

/// Eigenvalues and right eigenvectors of a general real matrix.
pub fn real_eigen(a: &Mat<f64>) -> Result<(Vec<C64>, Mat<C64>), DenseError> {
    let evd = a.eigen().map_err(|_| DenseError::NoConvergence)?;
    let n = a.nrows();
    let vals = (0..n).map(|i| evd.S()[i]).collect();
    Ok((vals, evd.U().to_owned()))
}

/// Eigenvalues only of a general real matrix.
pub fn real_eigenvalues(a: &Mat<f64>) -> Result<Vec<C64>, DenseError> {
    a.eigenvalues().map_err(|_| DenseError::NoConvergence)
}
