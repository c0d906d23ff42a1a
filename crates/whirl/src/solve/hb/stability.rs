//! Floquet multipliers of a harmonic-balance orbit by Hill's method.
//!
//! A perturbation x = e^{λt} p(t), p periodic, of the linearised motion
//! M ẍ + D ẋ + K x = J_q(t) x + J_v(t) ẋ has, in the coefficients of p
//! (the balance's own harmonics), the quadratic eigenproblem
//! (λ² Δ₂ + λ Δ₁ + Δ₀) p = 0 with Δ₂ = M̃, Δ₁ = 2M̃∇ + D̃ − J̃_v and Δ₀ the
//! balance's Jacobian Z̃ − J̃_q − J̃_v∇ (tildes: the block matrices over the
//! harmonics, ∇ the derivative of the coefficients). Of its 2n(2H + 1)
//! exponents, the 2n with the smallest |Im λ| are the physical ones (the
//! others repeat them shifted by multiples of iω, truncated: the standard
//! sorting of Lazarus & Thomas 2010); the multipliers are μ = e^{λT},
//! T = 2π/ω. The matrices are the full system's: Hill's method on the
//! condensed balance would need the condensed stiffness at the complex
//! frequencies kω − iλ.

use super::continuation::BifurcationKind;
use super::fourier::cos_index;
use super::{Evaluator, HbProblem};
use crate::linalg::C64;
use faer::Mat;

/// |μ| within this of 1 counts as on the unit circle.
pub const UNIT_TOL: f64 = 1e-6;

/// The largest Hill matrix n(2H + 1) computed per point (its companion
/// eigenproblem is (2·this)² in size).
pub const HILL_MAX: usize = 600;

/// The full system's dense matrices at a spin, for Hill's matrix.
pub struct Floquet {
    n: usize,
    h: usize,
    nl: Vec<usize>,
    m: Mat<f64>,
    minv: Mat<f64>,
    c: Mat<f64>,
    g: Mat<f64>,
    k: Mat<f64>,
    k2: Mat<f64>,
}

impl Floquet {
    /// For `problem`; an error (the reason) when its Hill matrix is above
    /// [`HILL_MAX`] or the mass matrix is singular.
    pub fn new(problem: &HbProblem<'_>) -> Result<Floquet, String> {
        let sys = problem.sys;
        let (n, h) = (sys.n(), problem.settings.harmonics);
        if n * (2 * h + 1) > HILL_MAX {
            return Err(format!(
                "Hill's matrix of {n} DOFs × {} coefficients exceeds {HILL_MAX}: stability not computed",
                2 * h + 1
            ));
        }
        let m = sys.m.to_dense();
        let mut minv = Mat::<f64>::identity(n, n);
        let mut a: Vec<f64> = (0..n * n).map(|i| m[(i / n, i % n)]).collect();
        for j in 0..n {
            let mut col: Vec<f64> = (0..n).map(|i| if i == j { 1.0 } else { 0.0 }).collect();
            let mut aa = a.clone();
            if !crate::linalg::dense::dense_solve(&mut aa, &mut col, n) {
                return Err("the mass matrix is singular: Hill's method needs M⁻¹".into());
            }
            for i in 0..n {
                minv[(i, j)] = col[i];
            }
        }
        a.clear();
        Ok(Floquet {
            n,
            h,
            nl: problem.nl.clone(),
            m,
            minv,
            c: sys.c.to_dense(),
            g: sys.g.to_dense(),
            k: sys.k.to_dense(),
            k2: sys.k2.to_dense(),
        })
    }

    /// The multipliers of the orbit the evaluator last evaluated with its
    /// Jacobian, at λ (2n of them, by |μ| descending).
    pub fn multipliers(
        &mut self,
        ev: &Evaluator<'_, '_>,
        lambda: f64,
    ) -> Result<Vec<C64>, crate::SolveError> {
        let (n, h) = (self.n, self.h);
        let (spin, omega) = ev.problem.frequencies(lambda);
        let nc = 2 * h + 1;
        let nh = n * nc;
        // D and K at the spin (speed-dependent connections added)
        let mut d = Mat::<f64>::zeros(n, n);
        let mut k = Mat::<f64>::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                d[(i, j)] = self.c[(i, j)] + spin * self.g[(i, j)];
                k[(i, j)] = self.k[(i, j)] - spin * spin * self.k2[(i, j)];
            }
        }
        for con in ev
            .problem
            .sys
            .connections
            .iter()
            .filter(|c| c.coefficients.is_speed_dependent())
        {
            con.for_each_entry(spin, |i, j, kv, cv| {
                k[(i, j)] += kv;
                d[(i, j)] += cv;
            });
        }
        let mut d0 = Mat::<f64>::zeros(nh, nh);
        let mut d1 = Mat::<f64>::zeros(nh, nh);
        // the linear blocks per harmonic
        for i in 0..n {
            for j in 0..n {
                d0[(i, j)] = k[(i, j)];
                d1[(i, j)] = d[(i, j)];
            }
        }
        for kk in 1..=h {
            let kw = kk as f64 * omega;
            let (a, b) = (cos_index(kk) * n, (cos_index(kk) + 1) * n);
            for i in 0..n {
                for j in 0..n {
                    let stiff = k[(i, j)] - kw * kw * self.m[(i, j)];
                    d0[(a + i, a + j)] = stiff;
                    d0[(b + i, b + j)] = stiff;
                    d0[(a + i, b + j)] = kw * d[(i, j)];
                    d0[(b + i, a + j)] = -kw * d[(i, j)];
                    d1[(a + i, a + j)] = d[(i, j)];
                    d1[(b + i, b + j)] = d[(i, j)];
                    // 2 M̃∇: ∇ takes b_k to a_k (×kω) and a_k to b_k (×−kω)
                    d1[(a + i, b + j)] = 2.0 * kw * self.m[(i, j)];
                    d1[(b + i, a + j)] = -2.0 * kw * self.m[(i, j)];
                }
            }
        }
        // the elements' J_q, J_v at the nonlinear DOFs
        let m = self.nl.len();
        let nz = m * nc;
        let mut jt = vec![0.0; nz * nz];
        super::aft::total_jacobian(&ev.jq, &ev.jv, (m, h), omega, &mut jt);
        let full = |c: usize, i: usize| c * n + self.nl[i];
        for rc in 0..nc {
            for ri in 0..m {
                let row = rc * m + ri;
                for cc in 0..nc {
                    for ci in 0..m {
                        let col = cc * m + ci;
                        d0[(full(rc, ri), full(cc, ci))] -= jt[row * nz + col];
                        d1[(full(rc, ri), full(cc, ci))] -= ev.jv[row * nz + col];
                    }
                }
            }
        }
        // companion [0 I; −M̃⁻¹Δ₀ −M̃⁻¹Δ₁]
        let mut a = Mat::<f64>::zeros(2 * nh, 2 * nh);
        for i in 0..nh {
            a[(i, nh + i)] = 1.0;
        }
        for c in 0..nc {
            for i in 0..n {
                let r = c * n + i;
                for col in 0..nh {
                    let (mut s0, mut s1) = (0.0, 0.0);
                    for l in 0..n {
                        let w = self.minv[(i, l)];
                        if w != 0.0 {
                            s0 += w * d0[(c * n + l, col)];
                            s1 += w * d1[(c * n + l, col)];
                        }
                    }
                    a[(nh + r, col)] = -s0;
                    a[(nh + r, nh + col)] = -s1;
                }
            }
        }
        let ev_ = crate::linalg::dense::real_eigenvalues(&a).map_err(|_| {
            crate::SolveError::NoConvergence {
                what: "Hill's eigenproblem".into(),
                detail: "the orbit's linearisation".into(),
            }
        })?;
        Ok(select(ev_, n, omega))
    }
}

/// The 2n exponents of smallest |Im λ| as multipliers e^{λT}, T = 2π/ω, by
/// |μ| descending.
pub fn select(mut exps: Vec<C64>, n: usize, omega: f64) -> Vec<C64> {
    exps.sort_by(|a, b| a.im.abs().total_cmp(&b.im.abs()));
    exps.truncate(2 * n);
    let t = std::f64::consts::TAU / omega;
    let mut mu: Vec<C64> = exps.into_iter().map(|l| (l * t).exp()).collect();
    mu.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    mu
}

/// Which kind of multiplier left or entered the unit circle from `a` to `b`
/// (None: the count outside did not change). A real one through +1 is
/// reported as a branch point (the caller tells a fold by dλ/ds).
pub fn crossing(a: &[C64], b: &[C64]) -> Option<BifurcationKind> {
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let outside = |m: &[C64], f: &dyn Fn(&C64) -> bool| {
        m.iter()
            .filter(|x| x.norm() > 1.0 + UNIT_TOL && f(x))
            .count()
    };
    let real_pos = |x: &C64| is_real(x) && x.re > 0.0;
    let real_neg = |x: &C64| is_real(x) && x.re < 0.0;
    let complex = |x: &C64| !is_real(x);
    if outside(a, &real_neg) != outside(b, &real_neg) {
        Some(BifurcationKind::PeriodDoubling)
    } else if outside(a, &complex) != outside(b, &complex) {
        Some(BifurcationKind::NeimarkSacker)
    } else if outside(a, &real_pos) != outside(b, &real_pos) {
        Some(BifurcationKind::BranchPoint)
    } else {
        None
    }
}

fn is_real(x: &C64) -> bool {
    x.im.abs() <= 1e-7 * x.norm().max(1e-300)
}

/// The multiplier of the family `kind` nearest the unit circle (a fold's
/// and a branch point's: real positive; period doubling: real negative;
/// Neimark–Sacker: complex).
pub fn critical(mults: &[C64], kind: BifurcationKind) -> C64 {
    let fam = |x: &C64| match kind {
        BifurcationKind::Fold | BifurcationKind::BranchPoint => is_real(x) && x.re > 0.0,
        BifurcationKind::PeriodDoubling => is_real(x) && x.re < 0.0,
        BifurcationKind::NeimarkSacker => !is_real(x),
    };
    mults
        .iter()
        .filter(|x| fam(x))
        .min_by(|a, b| (a.norm() - 1.0).abs().total_cmp(&(b.norm() - 1.0).abs()))
        .copied()
        .unwrap_or(C64::new(f64::NAN, f64::NAN))
}
