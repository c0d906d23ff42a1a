//! Real Fourier coefficients of one period and the transforms between them
//! and N time samples (`realfft`), for the harmonic balance.
//!
//! A periodic signal of base frequency ω over τ = ωt ∈ [0, 2π) is held by
//! its 2H + 1 coefficients in the order [a₀, a₁, b₁, …, a_H, b_H]:
//! x(τ) = a₀ + Σ_k a_k cos kτ + b_k sin kτ. Its complex amplitude of
//! harmonic k is X_k = a_k − i b_k (x = Re Σ X_k e^{ikτ}, the unbalance
//! response's convention). Samples are at τ_j = 2πj/N.

use crate::linalg::C64;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::sync::Arc;

/// Index of a_k (k ≥ 1) in the coefficient order; b_k is the next one.
pub fn cos_index(k: usize) -> usize {
    2 * k - 1
}

/// The default sample count for H harmonics of a period-ν orbit: the
/// smallest ν·2^k ≥ 4(2H + 1) (for ν = 1, 2, 4… the power of two ≥
/// 4(2H + 1)). The product of two retained harmonics reaches 2H; a
/// non-smooth force (a contact switching on and off) has a slowly decaying
/// spectrum, and its harmonics above N/2 alias onto the retained ones:
/// N ≥ 4(2H + 1) puts the first alias (N − H) beyond three times the
/// retained band. N a multiple of ν keeps the sampled balance invariant
/// under the shift by one revolution (N/ν samples), as the exact one is:
/// otherwise a sampled contact leaks into the 1/ν harmonics and a
/// spurious period-ν part appears (measured at ν = 3 on paper 001's
/// fixed-point rub, 5.8e-5 m with N = 64, none with N = 96).
pub fn default_samples(h: usize, nu: usize) -> usize {
    let nu = nu.max(1);
    nu * (4 * (2 * h + 1)).div_ceil(nu).next_power_of_two()
}

/// Plans and buffers of the transforms for H harmonics on N samples.
pub struct Fourier {
    h: usize,
    n: usize,
    fwd: Arc<dyn RealToComplex<f64>>,
    inv: Arc<dyn ComplexToReal<f64>>,
    spec: Vec<C64>,
    buf: Vec<f64>,
    scratch: Vec<C64>,
}

impl std::fmt::Debug for Fourier {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Fourier {{ h: {}, n: {} }}", self.h, self.n)
    }
}

impl Fourier {
    /// Transforms for `h` harmonics on `n` samples (n even, n > 4h: the
    /// Jacobian needs the samples' harmonics up to 2H unaliased).
    pub fn new(h: usize, n: usize) -> Fourier {
        Fourier::with_planner(h, n, &mut RealFftPlanner::<f64>::new())
    }

    /// [`new`](Self::new) with the plans from `planner` (which keeps them
    /// for the next transforms of the same length).
    pub fn with_planner(h: usize, n: usize, planner: &mut RealFftPlanner<f64>) -> Fourier {
        assert!(
            n.is_multiple_of(2) && n > 4 * h,
            "N = {n} samples for H = {h}"
        );
        let fwd = planner.plan_fft_forward(n);
        let inv = planner.plan_fft_inverse(n);
        let scratch = vec![C64::new(0.0, 0.0); fwd.get_scratch_len().max(inv.get_scratch_len())];
        Fourier {
            h,
            n,
            fwd,
            inv,
            spec: vec![C64::new(0.0, 0.0); n / 2 + 1],
            buf: vec![0.0; n],
            scratch,
        }
    }

    /// Harmonics H.
    pub fn harmonics(&self) -> usize {
        self.h
    }

    /// Samples N.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// The samples x(τ_j) of the coefficients `c` (2H + 1) into `out` (N).
    pub fn synthesize(&mut self, c: &[f64], out: &mut [f64]) {
        self.spec.fill(C64::new(0.0, 0.0));
        self.spec[0] = C64::new(c[0], 0.0);
        for k in 1..=self.h {
            let i = cos_index(k);
            self.spec[k] = C64::new(0.5 * c[i], -0.5 * c[i + 1]);
        }
        // (n > 4h: the Nyquist bin stays zero, as the inverse requires)
        self.inv
            .process_with_scratch(&mut self.spec, out, &mut self.scratch)
            .expect("a Hermitian spectrum of the planned length");
    }

    /// The coefficients (2H + 1) of the samples `x` (N) into `c`.
    pub fn analyse(&mut self, x: &[f64], c: &mut [f64]) {
        self.forward(x);
        let s = 1.0 / self.n as f64;
        c[0] = self.spec[0].re * s;
        for k in 1..=self.h {
            let i = cos_index(k);
            c[i] = 2.0 * self.spec[k].re * s;
            c[i + 1] = -2.0 * self.spec[k].im * s;
        }
    }

    /// The moments (1/N) Σ_j g_j cos nτ_j and (1/N) Σ_j g_j sin nτ_j for
    /// n = 0 … 2H into `gc`, `gs` (each 2H + 1): what the Jacobian of a
    /// sampled force needs (a product of harmonics k and l holds k ± l).
    pub fn moments(&mut self, g: &[f64], gc: &mut [f64], gs: &mut [f64]) {
        self.forward(g);
        let s = 1.0 / self.n as f64;
        for k in 0..=2 * self.h {
            gc[k] = self.spec[k].re * s;
            gs[k] = -self.spec[k].im * s;
        }
    }

    /// The samples at τ_j + `shift` (N) of the series c₀ + 2 Σ_{k=1}^{K}
    /// (c_k cos kτ + s_k sin kτ) into `out`, from `c` and `s` (each K + 1,
    /// K ≤ 2H: a time-varying Jacobian from its
    /// [`moments`](Self::moments)), `turn` holding e^{ik·shift} for k = 0…K
    /// ([`turns`]: one table for every series on the same shift).
    pub fn series(&mut self, c: &[f64], s: &[f64], turn: &[C64], out: &mut [f64]) {
        assert!(c.len() == s.len() && c.len() <= 2 * self.h + 1 && turn.len() >= c.len());
        self.spec.fill(C64::new(0.0, 0.0));
        self.spec[0] = C64::new(c[0], 0.0);
        for k in 1..c.len() {
            self.spec[k] = C64::new(c[k], -s[k]) * turn[k];
        }
        // (N > 4H: the Nyquist bin stays zero)
        self.inv
            .process_with_scratch(&mut self.spec, out, &mut self.scratch)
            .expect("a Hermitian spectrum of the planned length");
    }

    fn forward(&mut self, x: &[f64]) {
        self.buf.copy_from_slice(x);
        self.fwd
            .process_with_scratch(&mut self.buf, &mut self.spec, &mut self.scratch)
            .expect("buffers of the planned length");
    }
}

/// e^{ik·shift} for k = 0…K into `out` (K + 1 long): the turn of
/// [`Fourier::series`].
pub fn turns(shift: f64, out: &mut [C64]) {
    for (k, t) in out.iter_mut().enumerate() {
        *t = C64::from_polar(1.0, k as f64 * shift);
    }
}

/// The coefficients of the time derivative of `c` (base frequency ω) into
/// `out`: ẋ = Σ kω (b_k cos kτ − a_k sin kτ).
pub fn derivative(c: &[f64], omega: f64, out: &mut [f64]) {
    out[0] = 0.0;
    let h = (c.len() - 1) / 2;
    for k in 1..=h {
        let i = cos_index(k);
        let kw = k as f64 * omega;
        out[i] = kw * c[i + 1];
        out[i + 1] = -kw * c[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Synthesis and analysis are inverse on the retained harmonics, and
    /// agree with the direct sums of the definition (round-off).
    #[test]
    fn transforms_match_the_definition() {
        let (h, n) = (5, default_samples(5, 1));
        assert_eq!(n, 64);
        let mut f = Fourier::new(h, n);
        let c: Vec<f64> = (0..2 * h + 1)
            .map(|i| (i as f64 * 0.37).sin() + 0.1)
            .collect();
        let mut x = vec![0.0; n];
        f.synthesize(&c, &mut x);
        for (j, &xj) in x.iter().enumerate() {
            let tau = std::f64::consts::TAU * j as f64 / n as f64;
            let mut direct = c[0];
            for k in 1..=h {
                let kt = k as f64 * tau;
                direct += c[cos_index(k)] * kt.cos() + c[cos_index(k) + 1] * kt.sin();
            }
            assert!((xj - direct).abs() < 1e-13, "{xj} vs {direct}");
        }
        let mut back = vec![0.0; 2 * h + 1];
        f.analyse(&x, &mut back);
        for (a, b) in c.iter().zip(&back) {
            assert!((a - b).abs() < 1e-14, "{a} vs {b}");
        }
    }

    /// The series' samples by the inverse FFT against the sum evaluated
    /// term by term (the same numbers to round-off).
    #[test]
    fn series_samples_match_the_direct_sum() {
        // degree 2H = 6 on N = 16 > 4H samples
        let (h, n) = (3, 16);
        let mut f = Fourier::new(h, n);
        let c: Vec<f64> = (0..=2 * h).map(|k| 0.3 * k as f64 - 0.5).collect();
        let s: Vec<f64> = (0..=2 * h).map(|k| 1.0 / (1.0 + k as f64)).collect();
        let mut out = vec![0.0; n];
        let shift = 0.37;
        let mut turn = vec![C64::new(0.0, 0.0); c.len()];
        turns(shift, &mut turn);
        f.series(&c, &s, &turn, &mut out);
        for (j, o) in out.iter().enumerate() {
            let tau = std::f64::consts::TAU * j as f64 / n as f64 + shift;
            let want = c[0]
                + 2.0
                    * (1..=2 * h)
                        .map(|k| c[k] * (k as f64 * tau).cos() + s[k] * (k as f64 * tau).sin())
                        .sum::<f64>();
            assert!((o - want).abs() <= 1e-13, "{j}: {o} vs {want}");
        }
    }

    /// The default rule: the smallest ν·2^k at least 4(2H + 1) — for ν = 1
    /// and 2 a power of two, for ν = 3 a multiple of 3.
    #[test]
    fn default_sample_rule() {
        for h in 1..40 {
            let band = 4 * (2 * h + 1);
            for nu in 1..=5 {
                let n = default_samples(h, nu);
                assert!(
                    n.is_multiple_of(nu) && n.is_multiple_of(2) && n >= band,
                    "H {h} ν {nu}: {n}"
                );
                assert!(
                    (n / nu).is_power_of_two() && (n / 2) < band.max(nu),
                    "H {h} ν {nu}: {n}"
                );
            }
            assert!(default_samples(h, 1).is_power_of_two());
            assert_eq!(default_samples(h, 2), default_samples(h, 1));
        }
        assert_eq!(default_samples(7, 3), 96);
    }
}
