//! Banded LU with partial pivoting (the LAPACK `gbtrf`/`gbtrs` scheme), real
//! or complex, and the layout that maps global DOFs into band storage.
//!
//! faer has dense and general sparse LU but no banded solver; for rotor
//! matrices (half-bandwidth ~7 for 4 DOF/node) a band factorisation costs
//! n·kl·(kl+ku) operations — tens of microseconds for 100 DOFs — which is what
//! makes per-speed solves (unbalance response, eigenvector refinement) and
//! per-step solves (Newmark) cheap. Hence this small hand-written kernel.
//!
//! Storage is row-major: row i holds columns i−kl ..= i+kl+ku (the extra kl
//! super-diagonals receive fill-in from row interchanges).

use super::ordering::{bandwidth, reverse_cuthill_mckee};
use super::{Scalar, Sparse};

/// The SIMD level of this CPU, detected once: `pulp::Arch::new()` runs
/// CPUID, which traps to the hypervisor on virtual machines (~µs), far too
/// slow to repeat per solve.
fn arch() -> pulp::Arch {
    static ARCH: std::sync::OnceLock<pulp::Arch> = std::sync::OnceLock::new();
    *ARCH.get_or_init(pulp::Arch::new)
}

/// DOF permutation and bandwidths of a sparsity pattern.
#[derive(Debug, Clone, PartialEq)]
pub struct BandedLayout {
    /// Dimension.
    pub n: usize,
    /// Lower bandwidth.
    pub kl: usize,
    /// Upper bandwidth (of the matrix, before pivoting fill).
    pub ku: usize,
    /// perm[new] = old.
    pub perm: Vec<usize>,
    /// iperm[old] = new.
    pub iperm: Vec<usize>,
}

impl BandedLayout {
    /// Layout for the union pattern of `mats`; uses RCM when it narrows the
    /// band compared with the natural order.
    pub fn for_matrices(n: usize, mats: &[&Sparse]) -> Self {
        let mut pattern: Vec<(usize, usize)> = mats
            .iter()
            .flat_map(|m| m.entries.iter().map(|e| (e.0, e.1)))
            .collect();
        pattern.extend((0..n).map(|i| (i, i)));
        pattern.sort_unstable();
        pattern.dedup();
        Self::for_pattern(n, &pattern)
    }

    /// Layout for an explicit pattern (symmetrised internally).
    pub fn for_pattern(n: usize, pattern: &[(usize, usize)]) -> Self {
        let natural: Vec<usize> = (0..n).collect();
        let (kl0, ku0) = bandwidth(pattern, &natural);
        let mut adj = vec![Vec::new(); n];
        for &(i, j) in pattern {
            if i != j {
                adj[i].push(j);
                adj[j].push(i);
            }
        }
        let perm = reverse_cuthill_mckee(&adj);
        let mut iperm = vec![0; n];
        for (new, &old) in perm.iter().enumerate() {
            iperm[old] = new;
        }
        let (kl1, ku1) = bandwidth(pattern, &iperm);
        if kl1.max(ku1) < kl0.max(ku0) {
            BandedLayout {
                n,
                kl: kl1,
                ku: ku1,
                perm,
                iperm,
            }
        } else {
            BandedLayout {
                n,
                kl: kl0,
                ku: ku0,
                perm: natural.clone(),
                iperm: natural,
            }
        }
    }

    /// Row width of the band storage.
    pub fn width(&self) -> usize {
        2 * self.kl + self.ku + 1
    }

    /// Storage index of global (old-numbered) entry (i, j).
    #[inline]
    pub fn index(&self, i: usize, j: usize) -> usize {
        let (a, b) = (self.iperm[i], self.iperm[j]);
        a * self.width() + (b + self.kl - a)
    }

    /// Permute a global vector into solver order.
    pub fn to_solver<T: Scalar>(&self, x: &[T], out: &mut [T]) {
        for (new, &old) in self.perm.iter().enumerate() {
            out[new] = x[old];
        }
    }

    /// Permute a solver-order vector back to global order.
    pub fn from_solver<T: Scalar>(&self, x: &[T], out: &mut [T]) {
        for (new, &old) in self.perm.iter().enumerate() {
            out[old] = x[new];
        }
    }
}

/// Error of a banded factorisation: exactly zero (or non-finite) pivot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingularPivot {
    /// Solver-order row of the failing pivot.
    pub row: usize,
}

/// A banded matrix being assembled, factored in place, then used for solves.
#[derive(Debug, Clone)]
pub struct BandedLu<T: Scalar> {
    n: usize,
    kl: usize,
    ku2: usize,
    width: usize,
    a: Vec<T>,
    piv: Vec<usize>,
    /// Rightmost column that may be non-zero in each row (grows with fill-in).
    ext: Vec<usize>,
    ku: usize,
    /// 1 / (largest |entry| of each row), for scaled pivoting.
    row_scale: Vec<f64>,
    /// L multipliers stored by column (kl per row) and reciprocal pivots,
    /// copied after factorisation so that solves run on contiguous slices.
    lcol: Vec<T>,
    inv_diag: Vec<T>,
}

/// Threshold of the partial pivoting: the diagonal is kept when its
/// row-scaled magnitude is at least this fraction of the column's largest
/// row-scaled entry (scaled threshold partial pivoting, as in sparse direct
/// solvers). Row scaling matters for rotor matrices, whose translation and
/// rotation rows differ by EI/L² in size. Rows are swapped only when needed,
/// so rotor matrices factor without fill-in at the cost of the plain band,
/// and the growth factor stays bounded.
const PIVOT_THRESHOLD: f64 = 0.1;

impl<T: Scalar> BandedLu<T> {
    /// Zero matrix with the layout's dimensions.
    pub fn new(layout: &BandedLayout) -> Self {
        let width = layout.width();
        BandedLu {
            n: layout.n,
            kl: layout.kl,
            ku2: layout.kl + layout.ku,
            width,
            a: vec![T::zero(); layout.n * width],
            piv: vec![0; layout.n],
            ext: vec![0; layout.n],
            ku: layout.ku,
            row_scale: vec![1.0; layout.n],
            lcol: vec![T::zero(); layout.n * layout.kl.max(1)],
            inv_diag: vec![T::zero(); layout.n],
        }
    }

    /// Set all entries to zero (keeps the allocation).
    pub fn clear(&mut self) {
        self.a.iter_mut().for_each(|v| *v = T::zero());
    }

    /// Add `v` at storage index `idx` (from [`BandedLayout::index`]).
    #[inline]
    pub fn add_at(&mut self, idx: usize, v: T) {
        self.a[idx] += v;
    }

    /// Factor in place: P A = L U with (threshold) partial pivoting within the band.
    ///
    /// The kernel is compiled for the best SIMD level of the running CPU
    /// (AVX2+FMA where available) through `pulp`'s runtime dispatch, the
    /// mechanism faer itself uses.
    pub fn factor(&mut self) -> Result<(), SingularPivot> {
        struct Op<'a, T: Scalar>(&'a mut BandedLu<T>);
        impl<T: Scalar> pulp::WithSimd for Op<'_, T> {
            type Output = Result<(), SingularPivot>;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
                self.0.factor_impl()
            }
        }
        arch().dispatch(Op(self))
    }

    #[inline(always)]
    fn factor_impl(&mut self) -> Result<(), SingularPivot> {
        let (n, kl, ku2, w) = (self.n, self.kl, self.ku2, self.width);
        for (i, e) in self.ext.iter_mut().enumerate() {
            *e = (i + self.ku).min(n - 1);
        }
        // row scales over the original band (columns i−kl ..= i+ku); fill
        // columns are still zero here
        let band = kl + self.ku + 1;
        for (i, rs) in self.row_scale.iter_mut().enumerate() {
            let row = &self.a[i * w..i * w + band];
            let mut m = 0.0f64;
            for v in row {
                let a = v.abs1();
                if a > m {
                    m = a;
                }
            }
            *rs = if m > 0.0 && m.is_finite() {
                1.0 / m
            } else {
                1.0
            };
        }
        for i in 0..n {
            let last_row = (i + kl).min(n - 1);
            // pivot search in column i, rows i..=last_row, on row-scaled magnitudes
            let diag_raw = self.a[i * w + kl].abs1();
            let diag = diag_raw * self.row_scale[i];
            let mut p = i;
            let mut best = diag;
            let mut best_raw = diag_raw;
            for r in i + 1..=last_row {
                let raw = self.a[r * w + (i + kl - r)].abs1();
                let v = raw * self.row_scale[r];
                if v > best {
                    best = v;
                    best_raw = raw;
                    p = r;
                }
            }
            if best_raw == 0.0 || !best_raw.is_finite() {
                return Err(SingularPivot { row: i });
            }
            if diag >= PIVOT_THRESHOLD * best {
                p = i;
            }
            self.piv[i] = p;
            if p != i {
                let last = self.ext[i].max(self.ext[p]).min((i + ku2).min(n - 1));
                for c in i..=last {
                    self.a.swap(i * w + (c + kl - i), p * w + (c + kl - p));
                }
                self.ext.swap(i, p);
                self.row_scale.swap(i, p);
                self.ext[i] = last.max(self.ext[i]);
            }
            let last_col = self.ext[i];
            let inv_pivot = T::from_real(1.0) / self.a[i * w + kl];
            let len = last_col - i;
            for r in i + 1..=last_row {
                let lr = r * w + (i + kl - r);
                let l = self.a[lr] * inv_pivot;
                self.a[lr] = l;
                if l == T::zero() {
                    continue;
                }
                // row r -= l · row i over columns i+1..=last_col
                let (head, tail) = self.a.split_at_mut(r * w);
                let src = &head[i * w + kl + 1..i * w + kl + 1 + len];
                let d0 = kl + i + 1 - r;
                let dst = &mut tail[d0..d0 + len];
                for (d, s) in dst.iter_mut().zip(src) {
                    *d -= l * *s;
                }
                if last_col > self.ext[r] {
                    self.ext[r] = last_col;
                }
            }
        }
        // contiguous copies for the solves
        for i in 0..n {
            self.inv_diag[i] = T::from_real(1.0) / self.a[i * w + kl];
            for k in 0..kl {
                let r = i + 1 + k;
                self.lcol[i * kl + k] = if r < n {
                    self.a[r * w + (i + kl - r)]
                } else {
                    T::zero()
                };
            }
        }
        Ok(())
    }

    /// Solve A x = b in place (b in solver order) after [`factor`](Self::factor).
    pub fn solve_in_place(&self, b: &mut [T]) {
        struct Op<'a, 'b, T: Scalar>(&'a BandedLu<T>, &'b mut [T]);
        impl<T: Scalar> pulp::WithSimd for Op<'_, '_, T> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) {
                self.0.solve_impl(self.1)
            }
        }
        arch().dispatch(Op(self, b))
    }

    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn solve_impl(&self, b: &mut [T]) {
        let (n, kl, w) = (self.n, self.kl, self.width);
        for i in 0..n {
            let p = self.piv[i];
            if p != i {
                b.swap(i, p);
            }
            let bi = b[i];
            if bi == T::zero() {
                continue;
            }
            let len = kl.min(n - 1 - i);
            let lc = &self.lcol[i * kl..i * kl + len];
            for (br, l) in b[i + 1..i + 1 + len].iter_mut().zip(lc) {
                *br -= *l * bi;
            }
        }
        for i in (0..n).rev() {
            let ri = i * w + kl - i;
            let e = self.ext[i];
            let row = &self.a[ri + i + 1..ri + e + 1];
            let xs = &b[i + 1..e + 1];
            // four partial sums break the dependency chain of the dot product
            let mut acc = [T::zero(); 4];
            let chunks = row.len() / 4;
            for c in 0..chunks {
                for k in 0..4 {
                    acc[k] += row[4 * c + k] * xs[4 * c + k];
                }
            }
            for k in 4 * chunks..row.len() {
                acc[0] += row[k] * xs[k];
            }
            let s = b[i] - ((acc[0] + acc[1]) + (acc[2] + acc[3]));
            b[i] = s * self.inv_diag[i];
        }
    }
}

/// Several sparse matrices on one union pattern, with their band-storage
/// positions precomputed, so that any linear combination Σ cₖ Aₖ is written
/// into a [`BandedLu`] in one pass without searching.
#[derive(Debug, Clone)]
pub struct Pencil {
    /// The banded layout.
    pub layout: BandedLayout,
    pos: Vec<usize>,
    vals: Vec<f64>,
    nmat: usize,
}

impl Pencil {
    /// Build from matrices of equal dimension; `extra` adds pattern entries
    /// that will be filled separately (e.g. speed-dependent supports).
    pub fn new(mats: &[&Sparse], extra: &[(usize, usize)]) -> Self {
        let n = mats.first().map(|m| m.n).unwrap_or(0);
        let nmat = mats.len();
        let mut keys: Vec<(usize, usize)> = mats
            .iter()
            .flat_map(|m| m.entries.iter().map(|e| (e.0, e.1)))
            .collect();
        keys.extend_from_slice(extra);
        keys.extend((0..n).map(|i| (i, i)));
        keys.sort_unstable();
        keys.dedup();
        let layout = BandedLayout::for_pattern(n, &keys);
        let mut vals = vec![0.0; keys.len() * nmat];
        for (m, mat) in mats.iter().enumerate() {
            for &(i, j, v) in &mat.entries {
                let k = keys
                    .binary_search(&(i, j))
                    .expect("pattern contains every entry");
                vals[k * nmat + m] = v;
            }
        }
        let pos = keys.iter().map(|&(i, j)| layout.index(i, j)).collect();
        Pencil {
            layout,
            pos,
            vals,
            nmat,
        }
    }

    /// Overwrite `lu` with Σ coeffs[k]·A_k.
    pub fn fill<T: Scalar>(&self, lu: &mut BandedLu<T>, coeffs: &[T]) {
        struct Op<'a, T: Scalar>(&'a Pencil, &'a mut BandedLu<T>, &'a [T]);
        impl<T: Scalar> pulp::WithSimd for Op<'_, T> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) {
                self.0.fill_impl(self.1, self.2)
            }
        }
        arch().dispatch(Op(self, lu, coeffs))
    }

    #[inline(always)]
    fn fill_impl<T: Scalar>(&self, lu: &mut BandedLu<T>, coeffs: &[T]) {
        debug_assert_eq!(coeffs.len(), self.nmat);
        lu.clear();
        for (k, &p) in self.pos.iter().enumerate() {
            let row = &self.vals[k * self.nmat..(k + 1) * self.nmat];
            let mut s = T::zero();
            for (c, &v) in coeffs.iter().zip(row) {
                s += c.mul_real(v);
            }
            lu.add_at(p, s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::{Triplets, C64};

    fn random_band(n: usize, seed: u64) -> Sparse {
        let mut s = seed;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) as f64 / (1u64 << 31) as f64) - 0.5
        };
        let mut t = Triplets::new(n);
        for i in 0..n {
            for j in i.saturating_sub(3)..(i + 3).min(n) {
                t.add(i, j, rnd());
            }
            // a far coupling to exercise the ordering
            if i + 10 < n && i % 7 == 0 {
                t.add(i, i + 10, rnd());
                t.add(i + 10, i, rnd());
            }
        }
        t.build()
    }

    #[test]
    fn banded_lu_matches_matvec_real_and_complex() {
        let n = 40;
        let a = random_band(n, 1);
        let b = random_band(n, 2);
        let pencil = Pencil::new(&[&a, &b], &[]);
        let coeffs = [C64::new(1.0, 0.3), C64::new(-0.7, 2.0)];
        let mut lu = BandedLu::<C64>::new(&pencil.layout);
        pencil.fill(&mut lu, &coeffs);
        lu.factor().unwrap();
        let x: Vec<C64> = (0..n)
            .map(|i| C64::new(i as f64, 1.0 - i as f64 * 0.1))
            .collect();
        let mut y = vec![C64::new(0.0, 0.0); n];
        a.matvec_add(coeffs[0], &x, &mut y);
        b.matvec_add(coeffs[1], &x, &mut y);
        let mut ys = y.clone();
        pencil.layout.to_solver(&y, &mut ys);
        lu.solve_in_place(&mut ys);
        let mut xs = ys.clone();
        pencil.layout.from_solver(&ys, &mut xs);
        for i in 0..n {
            assert!(
                (xs[i] - x[i]).norm() < 1e-9 * (1.0 + x[i].norm()),
                "{i}: {} vs {}",
                xs[i],
                x[i]
            );
        }
        let mut lr = BandedLu::<f64>::new(&pencil.layout);
        pencil.fill(&mut lr, &[1.0, 0.5]);
        lr.factor().unwrap();
        let xr: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let mut yr = vec![0.0; n];
        a.matvec_add(1.0, &xr, &mut yr);
        b.matvec_add(0.5, &xr, &mut yr);
        let mut ysr = yr.clone();
        pencil.layout.to_solver(&yr, &mut ysr);
        lr.solve_in_place(&mut ysr);
        let mut back = ysr.clone();
        pencil.layout.from_solver(&ysr, &mut back);
        for i in 0..n {
            assert!((back[i] - xr[i]).abs() < 1e-9);
        }
    }

    #[test]
    fn singular_is_reported() {
        let mut t = Triplets::new(3);
        t.add(0, 0, 1.0);
        t.add(2, 2, 1.0);
        let a = t.build();
        let p = Pencil::new(&[&a], &[]);
        let mut lu = BandedLu::<f64>::new(&p.layout);
        p.fill(&mut lu, &[1.0]);
        assert!(lu.factor().is_err());
    }
}
