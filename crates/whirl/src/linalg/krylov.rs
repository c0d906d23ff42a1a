//! Partial eigensolutions by restarted Krylov subspaces: the few eigenpairs
//! of largest magnitude of an operator S given only as y = S x, with S
//! self-adjoint in a B inner product (Lanczos: real symmetric case) or
//! general (Arnoldi: complex case).
//!
//! Used with shift-invert, S = (A − σB)⁻¹B applied through one banded LU, so
//! the eigenvalues of the pencil *nearest the shift* are the largest of S
//! and converge first (Saad, *Numerical Methods for Large Eigenvalue
//! Problems*, 2nd ed., SIAM 2011, §8.1.3; Stewart, "A Krylov–Schur algorithm
//! for large eigenproblems", SIAM J. Matrix Anal. Appl. 23 (2001) 601–614).
//!
//! Written here rather than taken from a crate: no pure-Rust crate offers a
//! restarted Lanczos/Arnoldi on a user-supplied operator with a B inner
//! product (faer has dense eigen-decompositions only; `arpack` binds the C/
//! Fortran library and exposes one eigenpair). The method:
//!
//! * **Krylov decomposition** S V_m = V_m H_m + β v_{m+1} e_mᵀ with a B-
//!   orthonormal basis V and H_m = V_mᴴ B S V_m formed from the Gram–Schmidt
//!   coefficients, so H is whatever the restarts make it (no Hessenberg or
//!   tridiagonal structure is assumed).
//! * **Full re-orthogonalisation**, classical Gram–Schmidt done twice
//!   (CGS2, the "twice is enough" safeguard of Giraud et al., Numer. Math.
//!   101 (2005)), against every basis vector; a breakdown (β ≈ 0: an
//!   invariant subspace) continues from a fresh random vector.
//! * **Thick restart** (Krylov–Schur in its Ritz-vector form): the wanted
//!   Ritz vectors, orthonormalised, span an invariant subspace of H_m, so
//!   V_m Q keeps the decomposition exact with H ← QᴴH_mQ and the coupling
//!   row β e_mᵀQ.
//! * **Missed multiplicities**: a Krylov space from one start vector holds
//!   one vector per multiple eigenvalue (the forward/backward pairs of an
//!   isotropic rotor at rest are exactly double). Once the wanted pairs have
//!   converged they are locked (coupling row set to zero: their residuals are
//!   below the tolerance) and the space is extended from a new random vector
//!   B-orthogonal to them; the answer is accepted only when that extension
//!   finds nothing new among the wanted.
//!
//! A Ritz pair (θ, V y) counts as converged when its residual
//! ‖S x − θ x‖_B = |β|·|y_m| ≤ tol·|θ|. Results are deterministic: the
//! random vectors come from a fixed-seed generator.

use super::{Scalar, C64};
use faer::{Mat, Side};

/// A linear operator y = A x, given as a closure.
pub type LinOp<'a, T> = &'a mut dyn FnMut(&[T], &mut [T]);

/// Scalars the Krylov solver works in: real (symmetric problems, Lanczos)
/// and complex (general problems, Arnoldi).
pub trait KrylovScalar: Scalar {
    /// Complex conjugate.
    fn conj(self) -> Self;
    /// |x|².
    fn norm_sqr(self) -> f64;
    /// As a complex number.
    fn to_c64(self) -> C64;
    /// A pseudo-random value from two uniform numbers in [−1, 1].
    fn random(a: f64, b: f64) -> Self;
    /// Eigenvalues and eigenvectors (columns) of the small projected
    /// matrix: symmetric for real scalars (symmetrised against round-off),
    /// general for complex ones.
    fn ritz(h: &Mat<Self>) -> Option<(Vec<C64>, Mat<Self>)>;
}

impl KrylovScalar for f64 {
    fn conj(self) -> Self {
        self
    }
    fn norm_sqr(self) -> f64 {
        self * self
    }
    fn to_c64(self) -> C64 {
        C64::new(self, 0.0)
    }
    fn random(a: f64, _: f64) -> Self {
        a
    }
    fn ritz(h: &Mat<f64>) -> Option<(Vec<C64>, Mat<f64>)> {
        let k = h.nrows();
        let s = Mat::<f64>::from_fn(k, k, |i, j| 0.5 * (h[(i, j)] + h[(j, i)]));
        let evd = s.self_adjoint_eigen(Side::Lower).ok()?;
        let vals = (0..k).map(|i| C64::new(evd.S()[i], 0.0)).collect();
        Some((vals, evd.U().to_owned()))
    }
}

impl KrylovScalar for C64 {
    fn conj(self) -> Self {
        num_complex::Complex::conj(&self)
    }
    fn norm_sqr(self) -> f64 {
        num_complex::Complex::norm_sqr(&self)
    }
    fn to_c64(self) -> C64 {
        self
    }
    fn random(a: f64, b: f64) -> Self {
        C64::new(a, b)
    }
    fn ritz(h: &Mat<C64>) -> Option<(Vec<C64>, Mat<C64>)> {
        let k = h.nrows();
        let evd = h.eigen().ok()?;
        let vals: Vec<C64> = (0..k).map(|i| evd.S()[i]).collect();
        if vals.iter().any(|v| !Scalar::is_finite(*v)) {
            return None;
        }
        Some((vals, evd.U().to_owned()))
    }
}

/// What to compute.
#[derive(Debug, Clone)]
pub struct KrylovOptions {
    /// Number of wanted eigenpairs (largest |θ|).
    pub nev: usize,
    /// Largest basis size before a restart (clamped to the dimension).
    pub ncv: usize,
    /// Relative residual tolerance ‖S x − θ x‖ ≤ tol·|θ|.
    pub tol: f64,
    /// Restarts allowed before giving up.
    pub max_restarts: usize,
}

impl KrylovOptions {
    /// `nev` wanted pairs with the customary basis size max(2·nev + 10, 30)
    /// and tolerance 1e-12.
    pub fn new(nev: usize) -> Self {
        KrylovOptions {
            nev,
            ncv: (2 * nev + 10).max(30),
            tol: 1e-12,
            max_restarts: 200,
        }
    }
}

/// Converged eigenpairs of S, largest |θ| first.
#[derive(Debug, Clone)]
pub struct KrylovPairs<T> {
    /// Eigenvalues θ of S.
    pub values: Vec<C64>,
    /// Eigenvectors, B-normalised.
    pub vectors: Vec<Vec<T>>,
    /// Residual bounds ‖S x − θ x‖_B.
    pub residuals: Vec<f64>,
    /// Operator applications.
    pub applications: usize,
    /// Restarts taken.
    pub restarts: usize,
}

/// The Krylov solver failed.
#[derive(Debug, Clone, PartialEq)]
pub enum KrylovError {
    /// Not converged within the restart budget.
    NoConvergence {
        /// Pairs converged when it stopped.
        converged: usize,
    },
    /// A vector had zero or non-finite B-norm (B not positive definite, or
    /// the operator returned NaN).
    BadNorm,
    /// The small eigen-decomposition failed.
    Ritz,
}

/// Deterministic xorshift generator for start and restart vectors.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// The basis and its B-images, plus the projected matrix.
struct Basis<'a, T: KrylovScalar> {
    n: usize,
    v: Vec<Vec<T>>,
    /// B v (empty when B = I).
    bv: Vec<Vec<T>>,
    h: Mat<T>,
    bmul: Option<LinOp<'a, T>>,
    rng: Rng,
}

impl<T: KrylovScalar> Basis<'_, T> {
    fn dot(a: &[T], b: &[T]) -> T {
        // Σ conj(a_i) b_i
        let mut s = T::zero();
        for (x, y) in a.iter().zip(b) {
            s += x.conj() * *y;
        }
        s
    }

    /// B-image of column i (the column itself when B = I).
    fn bcol(&self, i: usize) -> &[T] {
        if self.bmul.is_some() {
            &self.bv[i]
        } else {
            &self.v[i]
        }
    }

    /// Orthogonalise w against columns 0..cols (CGS2), returning the
    /// coefficients' sum and the B-norm of what is left (w is B-normalised
    /// in place and written to column `cols` with its B-image).
    fn orthonormalise_into(
        &mut self,
        mut w: Vec<T>,
        cols: usize,
    ) -> Result<(Vec<T>, f64, f64), ()> {
        let mut coef = vec![T::zero(); cols];
        let w0 = self.bnorm(&w);
        // classical Gram–Schmidt, repeated once when the first pass lost
        // more than 1 − 1/√2 of the norm (the DGKS criterion)
        for pass in 0..2 {
            for (i, c) in coef.iter_mut().enumerate() {
                let d = Self::dot(self.bcol(i), &w);
                *c += d;
                for (wk, vk) in w.iter_mut().zip(&self.v[i]) {
                    *wk -= d * *vk;
                }
            }
            if pass == 0 {
                let after = self.bnorm(&w);
                if after > std::f64::consts::FRAC_1_SQRT_2 * w0 {
                    break;
                }
            }
        }
        let mut bw = vec![T::zero(); self.n];
        let beta = match self.bmul.as_mut() {
            Some(b) => {
                b(&w, &mut bw);
                Self::dot(&w, &bw).to_c64().re.max(0.0).sqrt()
            }
            None => w.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt(),
        };
        if !beta.is_finite() || !w0.is_finite() {
            return Err(());
        }
        let inv = if beta > 0.0 { 1.0 / beta } else { 0.0 };
        w.iter_mut().for_each(|x| *x = x.mul_real(inv));
        bw.iter_mut().for_each(|x| *x = x.mul_real(inv));
        self.set_col(cols, w, bw);
        Ok((coef, beta, w0))
    }

    fn bnorm(&mut self, w: &[T]) -> f64 {
        match self.bmul.as_mut() {
            Some(b) => {
                let mut bw = vec![T::zero(); w.len()];
                b(w, &mut bw);
                Self::dot(w, &bw).to_c64().re.max(0.0).sqrt()
            }
            None => w.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt(),
        }
    }

    fn set_col(&mut self, i: usize, w: Vec<T>, bw: Vec<T>) {
        if i < self.v.len() {
            self.v[i] = w;
        } else {
            self.v.push(w);
        }
        if self.bmul.is_some() {
            if i < self.bv.len() {
                self.bv[i] = bw;
            } else {
                self.bv.push(bw);
            }
        }
    }

    /// A random vector B-orthonormal to columns 0..cols, written to column
    /// `cols`. Err when none can be found (the space is exhausted).
    fn random_into(&mut self, cols: usize) -> Result<(), ()> {
        for _ in 0..3 {
            let w: Vec<T> = (0..self.n)
                .map(|_| {
                    let (a, b) = (self.rng.uniform(), self.rng.uniform());
                    T::random(a, b)
                })
                .collect();
            let (_, beta, w0) = self.orthonormalise_into(w, cols)?;
            if beta > 1e-8 * w0 {
                return Ok(());
            }
        }
        Err(())
    }
}

/// Wanted eigenpairs (largest |θ|) of the operator `op` (y = S x), S
/// self-adjoint in the inner product of `bmul` (y = B x, B symmetric
/// positive definite) when given, general otherwise. `n` is the dimension.
pub fn largest_eigenpairs<T: KrylovScalar>(
    n: usize,
    opts: &KrylovOptions,
    op: LinOp<'_, T>,
    bmul: Option<LinOp<'_, T>>,
) -> Result<KrylovPairs<T>, KrylovError> {
    let nev = opts.nev.min(n);
    if nev == 0 {
        return Ok(KrylovPairs {
            values: vec![],
            vectors: vec![],
            residuals: vec![],
            applications: 0,
            restarts: 0,
        });
    }
    let m = opts.ncv.max(nev + 2).min(n);
    let mut b = Basis {
        n,
        v: Vec::with_capacity(m + 1),
        bv: Vec::new(),
        h: Mat::<T>::from_fn(m + 1, m, |_, _| T::zero()),
        bmul,
        rng: Rng(0x9E37_79B9_7F4A_7C15),
    };
    b.random_into(0).map_err(|_| KrylovError::BadNorm)?;
    let mut k = 0usize; // columns carried over
    let mut applications = 0usize;
    let mut locked_values: Option<Vec<C64>> = None;
    let mut verifications = 0usize;
    let mut w = vec![T::zero(); n];
    let mut nconv = 0usize;
    for restart in 0..=opts.max_restarts {
        // extend the decomposition to m columns
        let mut last_beta = T::zero();
        let mut width = m;
        for j in k..m {
            op(&b.v[j], &mut w);
            applications += 1;
            let (coef, beta, w0) = b
                .orthonormalise_into(w.clone(), j + 1)
                .map_err(|_| KrylovError::BadNorm)?;
            for (i, c) in coef.into_iter().enumerate() {
                b.h[(i, j)] = c;
            }
            if beta <= 1e-12 * w0 {
                // invariant subspace: continue from a fresh direction
                b.h[(j + 1, j)] = T::zero();
                last_beta = T::zero();
                if j + 1 >= n || b.random_into(j + 1).is_err() {
                    width = j + 1;
                    break;
                }
            } else {
                b.h[(j + 1, j)] = T::from_real(beta);
                last_beta = T::from_real(beta);
            }
        }
        let hm = Mat::<T>::from_fn(width, width, |i, j| b.h[(i, j)]);
        let (vals, y) = T::ritz(&hm).ok_or(KrylovError::Ritz)?;
        let mut order: Vec<usize> = (0..width).collect();
        order.sort_by(|&a, &c| vals[c].norm().total_cmp(&vals[a].norm()));
        let beta = last_beta.to_c64().norm();
        let resid = |i: usize| beta * y[(width - 1, i)].to_c64().norm();
        let want = nev.min(width);
        // residuals are judged against |θ_i|, but never below 1e-3 of the
        // largest |θ|: the rounding of every operation is relative to ‖S‖ ≈
        // |θ_max|, so a pair 1e8 times smaller than the largest (a near-
        // rigid mode on soft mounts beside stiff ones) stagnates at a
        // relative residual ~1e-8 and could never pass a purely relative test
        let floor = 1e-3 * vals[order[0]].norm();
        let ok = |i: usize| resid(i) <= opts.tol * vals[i].norm().max(floor);
        let converged = order[..want].iter().all(|&i| ok(i));
        if converged || width < m {
            let current: Vec<C64> = order[..want].iter().map(|&i| vals[i]).collect();
            // compared as sets: pairs of equal |θ| (complex conjugates)
            // may come out in either order
            let same = locked_values.as_ref().is_some_and(|prev| {
                prev.len() == current.len()
                    && current.iter().all(|c| {
                        prev.iter()
                            .any(|p| (p - c).norm() <= 1e3 * opts.tol * c.norm().max(floor))
                    })
            });
            if same || width < m || verifications >= 3 || want + 2 > m {
                let vectors = order[..want]
                    .iter()
                    .map(|&i| combine(&b.v, &y, i, width))
                    .collect();
                return Ok(KrylovPairs {
                    values: current,
                    residuals: order[..want].iter().map(|&i| resid(i)).collect(),
                    vectors,
                    applications,
                    restarts: restart,
                });
            }
            // lock the converged pairs and look for a missed copy
            verifications += 1;
            locked_values = Some(current);
            k = want;
            restart_basis(&mut b, &y, &order[..k], width, T::zero());
            if b.random_into(k).is_err() {
                return Err(KrylovError::BadNorm);
            }
            continue;
        }
        // thick restart: keep the wanted plus some converged extra
        nconv = order.iter().take_while(|&&i| ok(i)).count();
        k = (want + nconv.min((m - want) / 2))
            .min(m - 2)
            .max(want.min(m - 2));
        restart_basis(&mut b, &y, &order[..k], width, last_beta);
    }
    Err(KrylovError::NoConvergence { converged: nconv })
}

/// x = Σ_p V[p] y[p, i] for p < width.
fn combine<T: KrylovScalar>(v: &[Vec<T>], y: &Mat<T>, i: usize, width: usize) -> Vec<T> {
    let n = v[0].len();
    let mut x = vec![T::zero(); n];
    for (p, vp) in v.iter().enumerate().take(width) {
        let c = y[(p, i)];
        if c != T::zero() {
            for (xk, vk) in x.iter_mut().zip(vp) {
                *xk += c * *vk;
            }
        }
    }
    x
}

/// Replace the basis by V Q, Q the orthonormalised Ritz coefficient
/// vectors `sel` of the width×width projected matrix, and H by QᴴHQ with
/// the coupling row β e_mᵀQ (β = 0 locks the kept vectors). The old last
/// vector v_{width} becomes column k.
fn restart_basis<T: KrylovScalar>(
    b: &mut Basis<'_, T>,
    y: &Mat<T>,
    sel: &[usize],
    width: usize,
    beta: T,
) {
    let k = sel.len();
    // Q: modified Gram–Schmidt, twice, in coefficient space (standard inner
    // product = the B inner product of the basis)
    let mut q = Mat::<T>::from_fn(width, k, |p, c| y[(p, sel[c])]);
    for c in 0..k {
        for _ in 0..2 {
            for d in 0..c {
                let mut s = T::zero();
                for p in 0..width {
                    s += q[(p, d)].conj() * q[(p, c)];
                }
                for p in 0..width {
                    let v = q[(p, d)];
                    q[(p, c)] -= s * v;
                }
            }
        }
        let nrm = (0..width).map(|p| q[(p, c)].norm_sqr()).sum::<f64>().sqrt();
        let inv = if nrm > 0.0 { 1.0 / nrm } else { 0.0 };
        for p in 0..width {
            q[(p, c)] = q[(p, c)].mul_real(inv);
        }
    }
    // H ← QᴴHQ, coupling row
    let mut hq = Mat::<T>::from_fn(width, k, |_, _| T::zero());
    for c in 0..k {
        for r in 0..width {
            let mut s = T::zero();
            for p in 0..width {
                s += b.h[(r, p)] * q[(p, c)];
            }
            hq[(r, c)] = s;
        }
    }
    let mut hn = Mat::<T>::from_fn(b.h.nrows(), b.h.ncols(), |_, _| T::zero());
    for r in 0..k {
        for c in 0..k {
            let mut s = T::zero();
            for p in 0..width {
                s += q[(p, r)].conj() * hq[(p, c)];
            }
            hn[(r, c)] = s;
        }
    }
    for c in 0..k {
        hn[(k, c)] = beta * q[(width - 1, c)];
    }
    b.h = hn;
    // V ← V Q (and B V), the residual vector moves to column k
    let newv: Vec<Vec<T>> = (0..k).map(|c| combine(&b.v, &q, c, width)).collect();
    let newbv: Vec<Vec<T>> = if b.bmul.is_some() {
        (0..k).map(|c| combine(&b.bv, &q, c, width)).collect()
    } else {
        Vec::new()
    };
    let last = b.v[width].clone();
    let lastb = if b.bmul.is_some() {
        b.bv[width].clone()
    } else {
        Vec::new()
    };
    for (c, x) in newv.into_iter().enumerate() {
        b.v[c] = x;
    }
    for (c, x) in newbv.into_iter().enumerate() {
        b.bv[c] = x;
    }
    b.v[k] = last;
    if b.bmul.is_some() {
        b.bv[k] = lastb;
    }
}
