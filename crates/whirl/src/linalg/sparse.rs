//! Sparse matrices for assembly: triplets summed into a sorted coordinate list.
//!
//! The global matrices of a rotor model have a few entries per row; they are
//! assembled once and then either copied into banded storage (solvers) or
//! expanded to dense (reference eigen-solutions, tests).

use faer::Mat;

/// Unsorted (row, col, value) entries; duplicates are summed on [`Triplets::build`].
#[derive(Debug, Clone, Default)]
pub struct Triplets {
    n: usize,
    entries: Vec<(usize, usize, f64)>,
}

impl Triplets {
    /// Empty n×n.
    pub fn new(n: usize) -> Self {
        Triplets {
            n,
            entries: Vec::new(),
        }
    }
    /// Add `v` at (i, j).
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(i < self.n && j < self.n);
        if v != 0.0 {
            self.entries.push((i, j, v));
        }
    }
    /// Sum duplicates and sort row-major.
    pub fn build(mut self) -> Sparse {
        self.entries.sort_by_key(|&(i, j, _)| (i, j));
        let mut out: Vec<(usize, usize, f64)> = Vec::with_capacity(self.entries.len());
        for (i, j, v) in self.entries {
            match out.last_mut() {
                Some(last) if last.0 == i && last.1 == j => last.2 += v,
                _ => out.push((i, j, v)),
            }
        }
        out.retain(|e| e.2 != 0.0);
        Sparse::from_sorted(self.n, out)
    }
}

/// A square sparse matrix as a sorted (row-major) coordinate list, with a
/// compressed-row copy (row pointers, columns, values) for fast products.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sparse {
    /// Dimension.
    pub n: usize,
    /// (row, col, value), sorted, unique.
    pub entries: Vec<(usize, usize, f64)>,
    row_ptr: Vec<usize>,
    cols: Vec<u32>,
    vals: Vec<f64>,
}

impl Sparse {
    /// Zero n×n.
    pub fn zeros(n: usize) -> Self {
        Sparse::from_sorted(n, Vec::new())
    }

    /// From sorted, unique (row, col, value) entries.
    fn from_sorted(n: usize, entries: Vec<(usize, usize, f64)>) -> Self {
        let mut row_ptr = vec![0usize; n + 1];
        for &(i, _, _) in &entries {
            row_ptr[i + 1] += 1;
        }
        for i in 0..n {
            row_ptr[i + 1] += row_ptr[i];
        }
        let cols = entries.iter().map(|e| e.1 as u32).collect();
        let vals = entries.iter().map(|e| e.2).collect();
        Sparse {
            n,
            entries,
            row_ptr,
            cols,
            vals,
        }
    }

    /// y = A x.
    pub fn matvec<T: super::Scalar>(&self, x: &[T], y: &mut [T]) {
        for (i, yi) in y.iter_mut().enumerate().take(self.n) {
            *yi = self.row_dot(i, x);
        }
    }

    /// y += a·A x.
    pub fn matvec_add<T: super::Scalar>(&self, a: T, x: &[T], y: &mut [T]) {
        for (i, yi) in y.iter_mut().enumerate().take(self.n) {
            let s = self.row_dot(i, x);
            if s != T::zero() {
                *yi += a * s;
            }
        }
    }

    #[allow(clippy::needless_range_loop)] // explicit lanes of the partial sums
    /// Dot product of row i with x, with four partial sums: rows hold ~15
    /// entries, and a single running sum is a chain of dependent additions
    /// that costs 3–4× more than the arithmetic.
    #[inline(always)]
    fn row_dot<T: super::Scalar>(&self, i: usize, x: &[T]) -> T {
        let (a, b) = (self.row_ptr[i], self.row_ptr[i + 1]);
        let cols = &self.cols[a..b];
        let vals = &self.vals[a..b];
        let mut acc = [T::zero(); 4];
        let chunks = cols.len() / 4;
        for c in 0..chunks {
            for k in 0..4 {
                let j = 4 * c + k;
                acc[k] += x[cols[j] as usize].mul_real(vals[j]);
            }
        }
        for j in 4 * chunks..cols.len() {
            acc[0] += x[cols[j] as usize].mul_real(vals[j]);
        }
        (acc[0] + acc[1]) + (acc[2] + acc[3])
    }
    /// Value at (i, j) (binary search; for tests and small lookups).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.entries
            .binary_search_by_key(&(i, j), |&(a, b, _)| (a, b))
            .map(|k| self.entries[k].2)
            .unwrap_or(0.0)
    }
    /// Dense copy.
    pub fn to_dense(&self) -> Mat<f64> {
        let mut m = Mat::<f64>::zeros(self.n, self.n);
        for &(i, j, v) in &self.entries {
            m[(i, j)] += v;
        }
        m
    }
    /// a·A + b·B.
    pub fn combine(a: f64, am: &Sparse, b: f64, bm: &Sparse) -> Sparse {
        let mut t = Triplets::new(am.n);
        for &(i, j, v) in &am.entries {
            t.add(i, j, a * v);
        }
        for &(i, j, v) in &bm.entries {
            t.add(i, j, b * v);
        }
        t.build()
    }
    /// Transpose.
    pub fn transpose(&self) -> Sparse {
        let mut t = Triplets::new(self.n);
        for &(i, j, v) in &self.entries {
            t.add(j, i, v);
        }
        t.build()
    }
    /// Symmetric and skew-symmetric parts (A + Aᵀ)/2, (A − Aᵀ)/2.
    pub fn sym_skew(&self) -> (Sparse, Sparse) {
        let t = self.transpose();
        (
            Sparse::combine(0.5, self, 0.5, &t),
            Sparse::combine(0.5, self, -0.5, &t),
        )
    }
    /// P A Pᵀ for `iperm[old] = new`: the matrix in the new numbering.
    pub fn permuted(&self, iperm: &[usize]) -> Sparse {
        let mut t = Triplets::new(self.n);
        for &(i, j, v) in &self.entries {
            t.add(iperm[i], iperm[j], v);
        }
        t.build()
    }
    /// Largest |value|.
    pub fn max_abs(&self) -> f64 {
        self.entries.iter().fold(0.0, |m, e| m.max(e.2.abs()))
    }
}

/// Two sparse matrices on their union pattern (compressed rows), for the
/// fused product y += A·x₁ + B·x₂ in one pass — the effective load of an
/// implicit step needs M·(…) + D·(…) every step.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SparsePair {
    row_ptr: Vec<usize>,
    cols: Vec<u32>,
    va: Vec<f64>,
    vb: Vec<f64>,
}

impl SparsePair {
    /// Merge `a` and `b` (same dimension).
    pub fn new(a: &Sparse, b: &Sparse) -> Self {
        let n = a.n;
        let mut keys: Vec<(usize, usize)> = a
            .entries
            .iter()
            .chain(b.entries.iter())
            .map(|e| (e.0, e.1))
            .collect();
        keys.sort_unstable();
        keys.dedup();
        let mut row_ptr = vec![0usize; n + 1];
        for &(i, _) in &keys {
            row_ptr[i + 1] += 1;
        }
        for i in 0..n {
            row_ptr[i + 1] += row_ptr[i];
        }
        let cols = keys.iter().map(|k| k.1 as u32).collect();
        let va = keys.iter().map(|&(i, j)| a.get(i, j)).collect();
        let vb = keys.iter().map(|&(i, j)| b.get(i, j)).collect();
        SparsePair {
            row_ptr,
            cols,
            va,
            vb,
        }
    }

    /// y += A·x1 + B·x2.
    pub fn apply_add(&self, x1: &[f64], x2: &[f64], y: &mut [f64]) {
        for (i, yi) in y.iter_mut().enumerate().take(self.row_ptr.len() - 1) {
            let (a, b) = (self.row_ptr[i], self.row_ptr[i + 1]);
            let (mut s1, mut s2) = (0.0, 0.0);
            for k in a..b {
                let c = self.cols[k] as usize;
                s1 += self.va[k] * x1[c];
                s2 += self.vb[k] * x2[c];
            }
            *yi += s1 + s2;
        }
    }
}
