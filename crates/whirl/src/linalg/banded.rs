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
pub(crate) fn arch() -> pulp::Arch {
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
    /// Window of the fixed-width solve (4, 8 or 16; 0 = general solve, used
    /// after row interchanges or for wide bands), and its coefficients: per
    /// row i, `lw[i·W + k]` = L(i+1+k, i) and `uw[i·W + k]` =
    /// U(i−1−k, i)/U(i−1−k, i−1−k), zero-padded to W.
    win: usize,
    lw: Vec<T>,
    uw: Vec<T>,
}

/// Window widths of the fixed-width solve kernels.
const WINDOWS: [usize; 4] = [4, 7, 8, 16];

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
            win: 0,
            // room for the widest window a factorisation of this band can
            // need (reach ≤ kl + ku), so that factor() never allocates
            lw: vec![T::zero(); layout.n * window_for(layout.kl + layout.ku)],
            uw: vec![T::zero(); layout.n * window_for(layout.kl + layout.ku)],
        }
    }

    /// The bytes its storage holds.
    pub fn bytes(&self) -> usize {
        let t = std::mem::size_of::<T>();
        (self.a.len() + self.lcol.len() + self.inv_diag.len() + self.lw.len() + self.uw.len()) * t
            + (self.piv.len() + self.ext.len()) * std::mem::size_of::<usize>()
            + self.row_scale.len() * 8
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
        self.win = 0;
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
        self.prepare_window();
        Ok(())
    }

    /// Choose the fixed-width solve and lay out its coefficients: possible
    /// when no rows were interchanged (then the triangular factors are plain
    /// bands) and both fit a window.
    fn prepare_window(&mut self) {
        let (n, kl, w) = (self.n, self.kl, self.width);
        self.win = 0;
        if self.piv.iter().enumerate().any(|(i, &p)| p != i) {
            return;
        }
        let reach = self
            .ext
            .iter()
            .enumerate()
            .map(|(i, &e)| e - i)
            .max()
            .unwrap_or(0)
            .max(kl);
        let win = window_for(reach);
        if win == 0 || n * win > self.lw.len() {
            return;
        }
        self.win = win;
        for i in 0..n {
            for k in 0..win {
                let r = i + 1 + k;
                self.lw[i * win + k] = if k < kl && r < n {
                    self.a[r * w + (i + kl - r)]
                } else {
                    T::zero()
                };
                // U(r, i) for r = i − 1 − k, scaled by 1/U(r, r)
                self.uw[i * win + k] = if i > k && self.ext[i - 1 - k] >= i {
                    let r = i - 1 - k;
                    self.a[r * w + (i + kl - r)] * self.inv_diag[r]
                } else {
                    T::zero()
                };
            }
        }
    }

    /// Solve A x = b in place (b in solver order) after [`factor`](Self::factor).
    pub fn solve_in_place(&self, b: &mut [T]) {
        struct Op<'a, 'b, T: Scalar>(&'a BandedLu<T>, &'b mut [T]);
        impl<T: Scalar> pulp::WithSimd for Op<'_, '_, T> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, _simd: S) {
                // SIMD levels have fused multiply-add; the scalar fallback
                // may not
                if S::IS_SCALAR {
                    self.0.solve_impl::<false>(self.1)
                } else {
                    self.0.solve_impl::<true>(self.1)
                }
            }
        }
        arch().dispatch(Op(self, b))
    }

    #[inline(always)]
    fn solve_impl<const FUSED: bool>(&self, b: &mut [T]) {
        match self.win {
            4 => self.solve_window::<4, FUSED>(b),
            7 => self.solve_window::<7, FUSED>(b),
            8 => self.solve_window::<8, FUSED>(b),
            16 => self.solve_window::<16, FUSED>(b),
            _ => self.solve_general(b),
        }
    }

    /// Forward and back substitution for factors without row interchanges
    /// whose bands fit W: the W pending entries of the right-hand side live
    /// in registers (a sliding window), so each row costs W independent
    /// multiply-subtracts and the dependency chain between rows is a single
    /// one. Back substitution runs by columns on U scaled to unit diagonal.
    #[inline(always)]
    fn solve_window<const W: usize, const FUSED: bool>(&self, b: &mut [T]) {
        let n = self.n;
        let b = &mut b[..n];
        let lw = &self.lw[..n * W];
        let uw = &self.uw[..n * W];
        let inv = &self.inv_diag[..n];
        let mut win = [T::zero(); W];
        for (k, x) in win.iter_mut().enumerate().take(n) {
            *x = b[k];
        }
        for i in 0..n {
            let x = win[0];
            b[i] = x * inv[i];
            let l: &[T; W] = lw[i * W..i * W + W].try_into().unwrap();
            for k in 0..W - 1 {
                win[k] = win[k + 1].mul_sub_from::<FUSED>(l[k], x);
            }
            let next = if i + W < n { b[i + W] } else { T::zero() };
            win[W - 1] = next.mul_sub_from::<FUSED>(l[W - 1], x);
        }
        for (k, x) in win.iter_mut().enumerate() {
            *x = if k < n { b[n - 1 - k] } else { T::zero() };
        }
        for i in (0..n).rev() {
            let x = win[0];
            b[i] = x;
            let u: &[T; W] = uw[i * W..i * W + W].try_into().unwrap();
            for k in 0..W - 1 {
                win[k] = win[k + 1].mul_sub_from::<FUSED>(u[k], x);
            }
            let next = if i >= W { b[i - W] } else { T::zero() };
            win[W - 1] = next.mul_sub_from::<FUSED>(u[W - 1], x);
        }
    }

    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn solve_general(&self, b: &mut [T]) {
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

/// Smallest window of the fixed-width solve that holds `reach` (0: none).
fn window_for(reach: usize) -> usize {
    WINDOWS.iter().copied().find(|&w| w >= reach).unwrap_or(0)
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

/// Rows per block of the diagonal-storage kernels (two 4-lane vectors).
const BLOCK: usize = 8;

/// Rows per register block of [`BandMatrix::apply2_add`] (eight 4-lane
/// vectors: independent sums hide the multiply-add latency).
const RB: usize = 32;

/// A real matrix in diagonal storage, in the solver order of a
/// [`BandedLayout`], for matrix–vector products inside time-step loops:
/// y_i += Σ_d A(i, i+d) x_{i+d} runs over whole diagonals, contiguous and
/// vectorised across rows, with no column indices to chase.
///
/// The vectors it multiplies are *padded*: `xp[pad + j] = x_j` (solver
/// order) for j < n, zero elsewhere, of length [`padded_len`](Self::padded_len);
/// results have [`rows`](Self::rows) ≥ n entries (n rounded up to the block
/// size; the extra rows are zero).
#[derive(Debug, Clone, PartialEq)]
pub struct BandMatrix {
    n: usize,
    np: usize,
    lo: usize,
    hi: usize,
    pad: usize,
    /// diags[d·np + i] = A(i, i + d − lo).
    diags: Vec<f64>,
    /// The diagonals d that hold a non-zero.
    offs: Vec<usize>,
}

impl BandMatrix {
    fn zeros(layout: &BandedLayout, lo: usize, hi: usize) -> Self {
        let n = layout.n;
        let np = n.div_ceil(BLOCK) * BLOCK;
        BandMatrix {
            n,
            np,
            lo,
            hi,
            pad: layout.kl.max(layout.ku),
            diags: vec![0.0; (lo + hi + 1) * np],
            offs: Vec::new(),
        }
    }

    /// Record the non-zero diagonals (after filling).
    fn finish(mut self) -> Self {
        self.update_offsets();
        self
    }

    fn update_offsets(&mut self) {
        let np = self.np;
        self.offs.clear();
        // room for every diagonal: later updates do not allocate
        self.offs.reserve(self.lo + self.hi + 1);
        for d in 0..self.lo + self.hi + 1 {
            if self.diags[d * np..(d + 1) * np].iter().any(|&v| v != 0.0) {
                self.offs.push(d);
            }
        }
    }

    #[inline]
    fn add(&mut self, i: usize, j: usize, v: f64) {
        assert!(
            j + self.lo >= i && j <= i + self.hi,
            "entry ({i}, {j}) outside the band"
        );
        self.diags[(j + self.lo - i) * self.np + i] += v;
    }

    /// `a` (global numbering) in the layout's solver order; its pattern must
    /// lie in the layout's band.
    pub fn from_sparse(a: &Sparse, layout: &BandedLayout) -> Self {
        let mut b = BandMatrix::zeros(layout, layout.kl, layout.ku);
        for &(i, j, v) in &a.entries {
            b.add(layout.iperm[i], layout.iperm[j], v);
        }
        b.finish()
    }

    /// Upper triangle of A + Aᵀ with the diagonal of A (solver order): its
    /// [`quad_form`](Self::quad_form) is xᵀAx at half the cost of a product.
    pub fn sym_upper(a: &Sparse, layout: &BandedLayout) -> Self {
        let mut b = BandMatrix::zeros(layout, 0, layout.kl.max(layout.ku));
        for &(i, j, v) in &a.entries {
            let (p, q) = (layout.iperm[i], layout.iperm[j]);
            b.add(p.min(q), p.max(q), v);
        }
        b.finish()
    }

    /// Rows of a product (n rounded up to the block size).
    pub fn rows(&self) -> usize {
        self.np
    }

    /// Padding before the first entry of a padded vector.
    pub fn pad(&self) -> usize {
        self.pad
    }

    /// Length of a padded vector.
    pub fn padded_len(&self) -> usize {
        self.np + 2 * self.pad
    }

    /// self = a·X + b·Y (all three of the same shape).
    pub fn assign_sum(&mut self, a: f64, x: &BandMatrix, b: f64, y: &BandMatrix) {
        assert!(self.same_shape(x) && self.same_shape(y));
        for ((s, &xv), &yv) in self.diags.iter_mut().zip(&x.diags).zip(&y.diags) {
            *s = a * xv + b * yv;
        }
        self.update_offsets();
    }

    fn same_shape(&self, o: &BandMatrix) -> bool {
        (self.n, self.np, self.lo, self.hi, self.pad) == (o.n, o.np, o.lo, o.hi, o.pad)
    }

    /// y += A·xa + B·xb for two matrices of the same shape (xa, xb padded,
    /// y of length ≥ [`rows`](Self::rows)).
    ///
    /// Rows are taken in register blocks of [`RB`] (the last block may have
    /// [`BLOCK`]): each block's sums stay in SIMD registers while the
    /// diagonals of A, then of B, stream past, so a multiply-add costs two
    /// loads and no store. Per row, the multiply-adds run in the same order
    /// as a diagonal-by-diagonal pass (A's diagonals, then B's).
    pub fn apply2_add(a: &BandMatrix, xa: &[f64], b: &BandMatrix, xb: &[f64], y: &mut [f64]) {
        assert!(a.same_shape(b));
        assert!(xa.len() >= a.padded_len() && xb.len() >= a.padded_len() && y.len() >= a.np);
        struct Op<'a>(
            &'a BandMatrix,
            &'a [f64],
            &'a BandMatrix,
            &'a [f64],
            &'a mut [f64],
        );
        impl pulp::WithSimd for Op<'_> {
            type Output = ();
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, simd: S) {
                let Op(a, xa, b, xb, y) = self;
                let np = a.np;
                let mut i0 = 0;
                while i0 + RB <= np {
                    BandMatrix::apply2_rows::<S, RB>(simd, (a, xa, b, xb), y, i0);
                    i0 += RB;
                }
                while i0 < np {
                    BandMatrix::apply2_rows::<S, BLOCK>(simd, (a, xa, b, xb), y, i0);
                    i0 += BLOCK;
                }
            }
        }
        arch().dispatch(Op(a, xa, b, xb, y))
    }

    /// Rows i0..i0+R of [`apply2_add`](Self::apply2_add), inside its SIMD
    /// dispatch (R = [`RB`] or [`BLOCK`]).
    #[inline(always)]
    fn apply2_rows<S: pulp::Simd, const R: usize>(
        simd: S,
        (a, xa, b, xb): (&BandMatrix, &[f64], &BandMatrix, &[f64]),
        y: &mut [f64],
        i0: usize,
    ) {
        let nv = R / S::F64_LANES;
        let (yv, _) = S::as_mut_simd_f64s(&mut y[i0..i0 + R]);
        let mut acc = [simd.splat_f64s(0.0); RB];
        acc[..nv].copy_from_slice(&yv[..nv]);
        a.acc_rows::<S, R>(simd, xa, i0, &mut acc);
        b.acc_rows::<S, R>(simd, xb, i0, &mut acc);
        yv[..nv].copy_from_slice(&acc[..nv]);
    }

    /// acc (R rows from i0, R / lanes vectors) += Σ_d A_d ∘ x_d over the
    /// non-zero diagonals in order: fused multiply-adds at the SIMD levels
    /// (all have FMA), multiply then add in the scalar fallback.
    #[inline(always)]
    fn acc_rows<S: pulp::Simd, const R: usize>(
        &self,
        simd: S,
        xp: &[f64],
        i0: usize,
        acc: &mut [S::f64s; RB],
    ) {
        let nv = R / S::F64_LANES;
        let (np, off) = (self.np, self.pad - self.lo);
        for &d in &self.offs {
            let (av, _) = S::as_simd_f64s(&self.diags[d * np + i0..d * np + i0 + R]);
            let (xv, _) = S::as_simd_f64s(&xp[off + d + i0..off + d + i0 + R]);
            for v in 0..nv {
                acc[v] = simd.mul_add_e_f64s(av[v], xv[v], acc[v]);
            }
        }
    }

    /// xᵀ A x for a padded x.
    ///
    /// Per block of [`BLOCK`] rows: s = (A x) of the block from the
    /// non-zero diagonals taken two at a time into independent sums
    /// (multiply-adds fused as in [`apply2_add`](Self::apply2_add)), then
    /// q_r += x_r·s_r per row; the BLOCK lanes of q are summed pairwise at
    /// the end. Explicit SIMD vectors: left to itself the compiler
    /// vectorised the scalar form of this across the two sums, with
    /// shuffles.
    pub fn quad_form(&self, xp: &[f64]) -> f64 {
        assert!(xp.len() >= self.padded_len());
        struct Op<'a>(&'a BandMatrix, &'a [f64]);
        impl pulp::WithSimd for Op<'_> {
            type Output = f64;
            #[inline(always)]
            fn with_simd<S: pulp::Simd>(self, simd: S) -> f64 {
                let Op(a, xp) = self;
                let nv = BLOCK / S::F64_LANES;
                let (np, off) = (a.np, a.pad - a.lo);
                let zero = simd.splat_f64s(0.0);
                let mut q = [zero; BLOCK];
                for i0 in (0..np).step_by(BLOCK) {
                    let at = |d: usize| {
                        (
                            S::as_simd_f64s(&a.diags[d * np + i0..d * np + i0 + BLOCK]).0,
                            S::as_simd_f64s(&xp[off + i0 + d..off + i0 + d + BLOCK]).0,
                        )
                    };
                    let (mut s0, mut s1) = ([zero; BLOCK], [zero; BLOCK]);
                    let mut pairs = a.offs.chunks_exact(2);
                    for p in &mut pairs {
                        let ((a0, x0), (a1, x1)) = (at(p[0]), at(p[1]));
                        for v in 0..nv {
                            s0[v] = simd.mul_add_e_f64s(a0[v], x0[v], s0[v]);
                            s1[v] = simd.mul_add_e_f64s(a1[v], x1[v], s1[v]);
                        }
                    }
                    for &d in pairs.remainder() {
                        let (a0, x0) = at(d);
                        for v in 0..nv {
                            s0[v] = simd.mul_add_e_f64s(a0[v], x0[v], s0[v]);
                        }
                    }
                    let (xi, _) = S::as_simd_f64s(&xp[a.pad + i0..a.pad + i0 + BLOCK]);
                    for v in 0..nv {
                        let s = simd.add_f64s(s0[v], s1[v]);
                        q[v] = simd.add_f64s(q[v], simd.mul_f64s(xi[v], s));
                    }
                }
                let mut ql = [0.0f64; BLOCK];
                S::as_mut_simd_f64s(&mut ql).0[..nv].copy_from_slice(&q[..nv]);
                ((ql[0] + ql[4]) + (ql[1] + ql[5])) + ((ql[2] + ql[6]) + (ql[3] + ql[7]))
            }
        }
        arch().dispatch(Op(self, xp))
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
    fn band_matrix_products_match_sparse() {
        let n = 37;
        let (a, b) = (random_band(n, 3), random_band(n, 4));
        let pencil = Pencil::new(&[&a, &b], &[]);
        let lay = &pencil.layout;
        let (ab, bb) = (
            BandMatrix::from_sparse(&a, lay),
            BandMatrix::from_sparse(&b, lay),
        );
        let x: Vec<f64> = (0..n).map(|i| (0.3 * i as f64).cos()).collect();
        let z: Vec<f64> = (0..n).map(|i| (0.7 * i as f64).sin()).collect();
        let pad = |v: &[f64]| {
            let mut p = vec![0.0; ab.padded_len()];
            lay.to_solver(v, &mut p[ab.pad()..ab.pad() + n]);
            p
        };
        let mut y = vec![0.0; ab.rows()];
        BandMatrix::apply2_add(&ab, &pad(&x), &bb, &pad(&z), &mut y);
        let mut want = vec![0.0; n];
        a.matvec_add(1.0, &x, &mut want);
        b.matvec_add(1.0, &z, &mut want);
        let mut got = vec![0.0; n];
        lay.from_solver(&y[..n], &mut got);
        for i in 0..n {
            assert!((got[i] - want[i]).abs() < 1e-12, "{i}");
        }
        assert!(y[n..].iter().all(|&v| v == 0.0));
        let q = BandMatrix::sym_upper(&a, lay).quad_form(&pad(&x));
        let mut ax = vec![0.0; n];
        a.matvec(&x, &mut ax);
        let q_ref: f64 = x.iter().zip(&ax).map(|(p, q)| p * q).sum();
        assert!((q - q_ref).abs() < 1e-12 * (1.0 + q_ref.abs()));
    }

    /// Whether the dispatched kernels fuse multiply-adds (every SIMD level
    /// does; the scalar fallback does not).
    fn fused() -> bool {
        struct Q;
        impl pulp::WithSimd for Q {
            type Output = bool;
            fn with_simd<S: pulp::Simd>(self, _simd: S) -> bool {
                !S::IS_SCALAR
            }
        }
        arch().dispatch(Q)
    }

    #[test]
    fn band_products_keep_the_operation_order_of_the_plain_loops() {
        // the register-blocked kernels must give exactly (bit for bit) what
        // the plain per-row loops over the diagonals give: the time-step
        // loops' results do not depend on the blocking. n = 37: one block of
        // RB rows and a BLOCK tail.
        let madd = |a: f64, x: f64, y: f64| if fused() { a.mul_add(x, y) } else { a * x + y };
        let n = 37;
        let (a, b) = (random_band(n, 5), random_band(n, 6));
        let lay = Pencil::new(&[&a, &b], &[]).layout;
        let (ab, bb) = (
            BandMatrix::from_sparse(&a, &lay),
            BandMatrix::from_sparse(&b, &lay),
        );
        assert!(ab.rows() > RB && ab.rows() % RB != 0);
        let padded = |f: &dyn Fn(usize) -> f64| {
            let mut p = vec![0.0; ab.padded_len()];
            for i in 0..n {
                p[ab.pad() + i] = f(i);
            }
            p
        };
        let (xa, xb) = (
            padded(&|i| (0.37 * i as f64).sin()),
            padded(&|i| 1.0 / (1.0 + i as f64)),
        );
        let y0: Vec<f64> = (0..ab.rows()).map(|i| 0.1 * i as f64).collect();
        let mut y = y0.clone();
        BandMatrix::apply2_add(&ab, &xa, &bb, &xb, &mut y);
        let off = ab.pad - ab.lo;
        for i in 0..ab.rows() {
            let mut r = y0[i];
            for (m, x) in [(&ab, &xa), (&bb, &xb)] {
                for &d in &m.offs {
                    r = madd(m.diags[d * m.np + i], x[off + d + i], r);
                }
            }
            assert_eq!(y[i].to_bits(), r.to_bits(), "row {i}");
        }
        let c = BandMatrix::sym_upper(&a, &lay);
        let off = c.pad - c.lo;
        let mut q = [0.0f64; BLOCK];
        for i0 in (0..c.np).step_by(BLOCK) {
            for (r, q) in q.iter_mut().enumerate() {
                let i = i0 + r;
                let (mut s0, mut s1) = (0.0, 0.0);
                let mut pairs = c.offs.chunks_exact(2);
                for p in &mut pairs {
                    s0 = madd(c.diags[p[0] * c.np + i], xa[off + i + p[0]], s0);
                    s1 = madd(c.diags[p[1] * c.np + i], xa[off + i + p[1]], s1);
                }
                for &d in pairs.remainder() {
                    s0 = madd(c.diags[d * c.np + i], xa[off + i + d], s0);
                }
                *q += xa[c.pad + i] * (s0 + s1);
            }
        }
        let want = ((q[0] + q[4]) + (q[1] + q[5])) + ((q[2] + q[6]) + (q[3] + q[7]));
        assert_eq!(c.quad_form(&xa).to_bits(), want.to_bits());
    }

    #[test]
    fn fixed_width_solves_cover_every_reach() {
        // diagonally dominant band matrices of half-bandwidth 1..=8 (no row
        // interchanges; the window storage is sized for the fill of
        // kl + ku ≤ 16): each gets the narrowest window that holds its
        // reach, and the solve inverts the product
        let n = 40;
        for k in 1..=8usize {
            let mut t = Triplets::new(n);
            for i in 0..n {
                for j in i.saturating_sub(k)..(i + k + 1).min(n) {
                    let v = if i == j {
                        4.0 * k as f64
                    } else {
                        0.3 + 0.1 * ((i * 7 + j * 3) % 5) as f64
                    };
                    t.add(i, j, v);
                }
            }
            let a = t.build();
            let p = Pencil::new(&[&a], &[]);
            let mut lu = BandedLu::<f64>::new(&p.layout);
            p.fill(&mut lu, &[1.0]);
            lu.factor().unwrap();
            assert_eq!(lu.win, window_for(k), "half-bandwidth {k}");
            let x: Vec<f64> = (0..n).map(|i| (0.3 * i as f64).cos()).collect();
            let mut y = vec![0.0; n];
            a.matvec(&x, &mut y);
            let mut ys = vec![0.0; n];
            p.layout.to_solver(&y, &mut ys);
            lu.solve_in_place(&mut ys);
            let mut back = vec![0.0; n];
            p.layout.from_solver(&ys, &mut back);
            for i in 0..n {
                assert!((back[i] - x[i]).abs() < 1e-12, "k {k}, row {i}");
            }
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
