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

/// Solve the p×p system A x = b in place (A row-major, destroyed; b becomes
/// x) by Gaussian elimination with partial pivoting. For the handful of
/// DOFs of a low-rank mass update inside a right-hand-side evaluation: a
/// dense factorization object would allocate on every call. A zero pivot
/// leaves the remaining unknowns at 0 (the caller's system is I + M_l G,
/// regular whenever M + P M_l Pᵀ is).
pub fn solve_small(a: &mut [f64], b: &mut [f64], p: usize) {
    // the common sizes with p a constant (unrolled, no bounds checks: a
    // drive's spin and one unbalance node are p = 3, solved at every stage);
    // the same operations in the same order as the general case
    match p {
        1 => eliminate(a, b, 1),
        2 => eliminate(a, b, 2),
        3 => eliminate(a, b, 3),
        4 => eliminate(a, b, 4),
        _ => eliminate(a, b, p),
    }
}

/// [`solve_small`]'s elimination, inlined into each size's arm.
#[inline(always)]
fn eliminate(a: &mut [f64], b: &mut [f64], p: usize) {
    let (a, b) = (&mut a[..p * p], &mut b[..p]);
    for c in 0..p {
        let piv = (c..p)
            .max_by(|&i, &j| a[i * p + c].abs().total_cmp(&a[j * p + c].abs()))
            .unwrap_or(c);
        if a[piv * p + c] == 0.0 {
            continue;
        }
        if piv != c {
            for k in 0..p {
                a.swap(c * p + k, piv * p + k);
            }
            b.swap(c, piv);
        }
        let d = a[c * p + c];
        for r in c + 1..p {
            let l = a[r * p + c] / d;
            if l != 0.0 {
                for k in c..p {
                    a[r * p + k] -= l * a[c * p + k];
                }
                b[r] -= l * b[c];
            }
        }
    }
    for c in (0..p).rev() {
        let d = a[c * p + c];
        let s: f64 = (c + 1..p).map(|k| a[c * p + k] * b[k]).sum();
        b[c] = if d == 0.0 { 0.0 } else { (b[c] - s) / d };
    }
}

/// Solve the small dense system A x = b in place (Gaussian elimination with
/// partial pivoting; m is a handful of DOFs: the condensed Newton systems of
/// the implicit integrators and the impact solve). Returns false if
/// singular. Row-major `a` (m × m) is overwritten by its factors.
#[inline(always)]
pub fn dense_solve(a: &mut [f64], b: &mut [f64], m: usize) -> bool {
    for c in 0..m {
        let mut p = c;
        for r in c + 1..m {
            if a[r * m + c].abs() > a[p * m + c].abs() {
                p = r;
            }
        }
        if a[p * m + c] == 0.0 || !a[p * m + c].is_finite() {
            return false;
        }
        if p != c {
            for k in 0..m {
                a.swap(c * m + k, p * m + k);
            }
            b.swap(c, p);
        }
        let inv = 1.0 / a[c * m + c];
        // the pivot row and the rows below as separate slices: the update
        // loop without bounds checks or aliasing (vectorised), the same
        // operations in the same order
        let (top, below) = a[..m * m].split_at_mut((c + 1) * m);
        let pivot = &top[c * m + c..];
        let bc = b[c];
        for (row, br) in below.chunks_exact_mut(m).zip(&mut b[c + 1..m]) {
            let l = row[c] * inv;
            if l != 0.0 {
                for (x, &pk) in row[c..].iter_mut().zip(pivot) {
                    *x -= l * pk;
                }
                *br -= l * bc;
            }
        }
    }
    for c in (0..m).rev() {
        let mut s = b[c];
        for (&ack, &bk) in a[c * m + c + 1..(c + 1) * m].iter().zip(&b[c + 1..m]) {
            s -= ack * bk;
        }
        b[c] = s / a[c * m + c];
    }
    true
}

#[cfg(test)]
mod small_tests {
    #[test]
    fn solve_small_matches_a_known_solution_with_pivoting() {
        // x = (1, −2, 3) for a matrix whose first pivot is 0
        let a0 = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 4.0, -1.0, 2.0];
        let x = [1.0, -2.0, 3.0];
        let mut b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| a0[i * 3 + j] * x[j]).sum())
            .collect();
        let mut a = a0.to_vec();
        super::solve_small(&mut a, &mut b, 3);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
    }
}
