//! Floquet multipliers of a harmonic-balance orbit from its monodromy
//! matrix, integrated over one period.
//!
//! The linearised motion M ẍ + D ẋ + K x = J_q(t) x + J_v(t) ẋ of the
//! structure Hill's method uses (reduced onto the nonlinear DOFs and its
//! modes in the band, [`super::stability`]) is, in the state y = (x, ẋ),
//! ẏ = A(t) y with A = [0 I; M⁻¹(J_q − K) M⁻¹(J_v − D)]. The elements'
//! J(t) is the trigonometric polynomial of its harmonics 0…2H from the
//! balance's AFT — the same time-varying Jacobian Hill's matrix holds in
//! its blocks — so the two methods compute the multipliers of one
//! linear periodic system, Hill's by the truncated Fourier eigenproblem
//! ((2n(2H + 1))³ work), this by the monodromy Φ(T), Φ' = AΦ, Φ(0) = I,
//! of size 2n: for a few nonlinear DOFs orders of magnitude cheaper.
//!
//! Φ(T) is integrated by the fourth-order Magnus method (two Gauss points
//! a step, Ω = h/2 (A₁ + A₂) + √3/12 h² [A₂, A₁], Φ ← e^Ω Φ; Blanes,
//! Casas & Ros 2000): the exponential takes the fast linear structure
//! exactly, so the step follows the variation of J(t), not the stiffest
//! mode. Each Gauss point of the S steps is on one of two uniform grids
//! (shifted by g₁h and g₂h), and J(t) on each is one inverse real FFT of
//! its harmonics turned by the shift (the 4H-term series evaluated at
//! each of the 2S points was two thirds of the integration's time on the
//! ring's branch; Simpson's rule, whose points are one uniform grid,
//! needed 1.5× the steps on paper 002's branch). S is doubled from 16,
//! the results at S, 2S, 4S … combined by Richardson extrapolation (a
//! Romberg table: the method is symmetric, its error a series in h⁴, h⁶,
//! h⁸), until the multipliers of two successive levels agree to
//! [`AGREE`] — or, once the levels converge tenfold or faster each, until
//! the estimated error of the last level (the last gap times its ratio to
//! the one before) is below it. When the integration would cost more than
//! Hill's eigenproblem before agreeing, or M is singular (a massless
//! DOF), there is no result and Hill's method is used.

use super::aft::Along;
use crate::linalg::C64;
use faer::{Mat, Side};
use realfft::RealFftPlanner;

/// The two Gauss–Legendre points of a step, as fractions of it.
const GAUSS: [f64; 2] = [0.5 - 0.288_675_134_594_812_9, 0.5 + 0.288_675_134_594_812_9];

/// Steps over the period of the first integration.
const FIRST_STEPS: usize = 16;

/// The longest first step, in units of 1/ρ (ρ: the estimate of the
/// state matrix's largest |λ|): about two thirds of a period of the
/// fastest motion. Measured: paper 001's FE rotor (its stiff reduced
/// DOFs) with 16 steps a period — hρ in the thousands — gave levels
/// agreeing on multipliers of 1e269. Steps integrated over paper 002's
/// rub branch (138 multiplier computations) from hρ ≤ 1, 2, 4, 8:
/// 104 768, 53 920, 31 952, 49 584; over the FE ring's (102): 25 920,
/// 12 960, 8 576, 8 096.
const RHO_STEP: f64 = 4.0;

/// Richardson extrapolations of the Romberg table (the method is
/// symmetric: its error has the even powers h⁴, h⁶, h⁸ …).
const EXTRAPOLATIONS: usize = 3;

/// The most steps over the period (beyond it: no result).
const MAX_STEPS: usize = 1 << 16;

/// The multipliers of S and 2S steps agree when no multiplier of one is
/// farther than this (relative to max(1, |μ|max)) from one of the other.
pub const AGREE: f64 = 1e-8;

/// The multipliers (2n, by |μ| descending) of the orbit whose elements'
/// Jacobian harmonics are `jh` over the (force row, DOF column) `pairs`
/// of the nonlinear DOFs `nl` (as [`super::aft::Aft::jacobian_harmonics`]
/// gives them), for the structure M, D, K (n × n, the nonlinear DOFs at
/// `nl`), H harmonics of base frequency ω. None when M is not positive
/// definite or the integration has not converged within `budget` flops
/// (Hill's cost: the caller's alternative). The FFT plans of J(t)'s
/// samples come from `planner`.
///
/// With `along` (an orbit on which some element's law switches,
/// [`Along`]), J(t) is the elements' own at the Gauss points, not its
/// series (whose Gibbs ringing at a jump of a stiff law's slope gives
/// negative stiffness, and multipliers of 10–300 on paper 002's loose
/// pedestal where its transient settles), the steps are laid between the
/// switching instants, and each instant's impulse D δ(t − t_s) is the
/// saltation e^B, B = [0 0; M⁻¹P D_q Pᵀ M⁻¹P D_v Pᵀ] — I + B for a switch
/// on the displacement.
pub fn multipliers(
    (mm, d, k): (&Mat<f64>, &Mat<f64>, &Mat<f64>),
    nl: &[usize],
    (pairs, jh): (&[(usize, usize)], &[f64]),
    (h, omega): (usize, f64),
    budget: f64,
    planner: &mut RealFftPlanner<f64>,
    mut along: Option<&mut Along<'_>>,
) -> Option<Vec<C64>> {
    let n = mm.nrows();
    let mut w = Work::new((mm, d, k), nl, (pairs, jh), h, planner)?;
    let period = std::f64::consts::TAU / omega;
    let p = 2 * n;
    // h ρ ≤ RHO_STEP at the start (ρ: an estimate of the state matrix's
    // largest |λ|): the Magnus expansion diverges for steps much longer
    // than the fastest motion's period, and its levels can then agree on
    // nonsense
    let mut steps = FIRST_STEPS
        .max((w.rho * period / RHO_STEP).ceil().min(1e9) as usize)
        .next_power_of_two();
    if 2 * steps > MAX_STEPS || w.flops(steps) + w.flops(2 * steps) > budget {
        return None;
    }
    let mut spent = w.flops(steps);
    // the Romberg table's last row: Φ at S steps and its extrapolations
    let first = steps;
    let mut row = vec![w.integrate((steps, first), period, along.as_deref_mut())];
    let mut best = eigenvalues(&row[0], p)?;
    let mut prev_gap = f64::INFINITY;
    loop {
        if 2 * steps > MAX_STEPS || spent + w.flops(2 * steps) > budget {
            return None;
        }
        steps *= 2;
        spent += w.flops(steps);
        let mut next = vec![w.integrate((steps, first), period, along.as_deref_mut())];
        for (j, prev) in row.iter().enumerate().take(EXTRAPOLATIONS) {
            // the error's next term ∝ h^(4 + 2j): factor 2^(4 + 2j) − 1
            let f = ((1u64 << (4 + 2 * j)) - 1) as f64;
            let x: Vec<f64> = next[j]
                .iter()
                .zip(prev)
                .map(|(a, b)| a + (a - b) / f)
                .collect();
            next.push(x);
        }
        let mu = eigenvalues(next.last().expect("the row has its first entry"), p)?;
        let scale = mu.iter().map(|m| m.norm()).fold(1.0, f64::max);
        let gap = mu
            .iter()
            .map(|a| {
                best.iter()
                    .map(|b| (a - b).norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max);
        // the gap is the previous estimate's error; in the asymptotic
        // regime (the gap shrinking tenfold or more a level) the current
        // one's is about gap²/gap_prev
        let rate = gap / prev_gap;
        let settled = prev_gap.is_finite() && rate <= 0.1;
        if gap <= AGREE * scale || (settled && gap * rate <= AGREE * scale) {
            let mut mu = mu;
            mu.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
            return Some(mu);
        }
        row = next;
        best = mu;
        prev_gap = gap;
    }
}

/// The eigenvalues of the p × p row-major `a`.
fn eigenvalues(a: &[f64], p: usize) -> Option<Vec<C64>> {
    if !a.iter().all(|x| x.is_finite()) {
        return None;
    }
    let m = Mat::<f64>::from_fn(p, p, |i, j| a[i * p + j]);
    crate::linalg::dense::real_eigenvalues(&m).ok()
}

/// The state matrix's parts and the integration's buffers (p = 2n,
/// row-major p × p each), in the scaled state (sx·x, ẋ).
struct Work<'a> {
    planner: &'a mut RealFftPlanner<f64>,
    /// An estimate of the state matrix's largest |λ|, 1/s.
    rho: f64,
    /// The displacement's scale in the state (sx·x, ẋ), 1/s.
    sx: f64,
    n: usize,
    h: usize,
    nl: &'a [usize],
    pairs: &'a [(usize, usize)],
    jh: &'a [f64],
    /// A without the elements: [0 I; −M⁻¹K −M⁻¹D].
    a0: Vec<f64>,
    /// M⁻¹ at the columns of the nonlinear DOFs (n × m, row-major).
    minv_nl: Vec<f64>,
    /// J_q, J_v at the level's Gauss points ([`Work::sample`]).
    grid: Vec<f64>,
    a1: Vec<f64>,
    a2: Vec<f64>,
    om: Vec<f64>,
    e: Vec<f64>,
    phi: Vec<f64>,
    t1: Vec<f64>,
    t2: Vec<f64>,
    t3: Vec<f64>,
    t4: Vec<f64>,
}

impl<'a> Work<'a> {
    fn new(
        (mm, d, k): (&Mat<f64>, &Mat<f64>, &Mat<f64>),
        nl: &'a [usize],
        (pairs, jh): (&'a [(usize, usize)], &'a [f64]),
        h: usize,
        planner: &'a mut RealFftPlanner<f64>,
    ) -> Option<Work<'a>> {
        let n = mm.nrows();
        let p = 2 * n;
        let sym = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (mm[(i, j)] + mm[(j, i)]));
        let llt = sym.llt(Side::Lower).ok()?;
        use faer::linalg::solvers::Solve;
        let mk = llt.solve(k);
        let md = llt.solve(d);
        let mut a0 = vec![0.0; p * p];
        for i in 0..n {
            a0[i * p + n + i] = 1.0;
            for j in 0..n {
                a0[(n + i) * p + j] = -mk[(i, j)];
                a0[(n + i) * p + n + j] = -md[(i, j)];
            }
        }
        let sel = Mat::<f64>::from_fn(n, nl.len(), |i, c| if i == nl[c] { 1.0 } else { 0.0 });
        let mnl = llt.solve(&sel);
        let m = nl.len();
        let minv_nl: Vec<f64> = (0..n)
            .flat_map(|i| (0..m).map(move |c| (i, c)))
            .map(|(i, c)| mnl[(i, c)])
            .collect();
        if !a0.iter().chain(&minv_nl).all(|x| x.is_finite()) {
            return None;
        }
        // ρ ≈ √‖M⁻¹(K − J̄_q)‖∞ + ‖M⁻¹(D − J̄_v)‖∞ with the period's mean
        // J̄ (a stiff contact engaged for part of the period is the
        // levels' to resolve: they do not agree until its steps are short)
        let nc = 2 * h + 1;
        let bound = |c: &[f64], _: &[f64]| c[0].abs();
        let (mut kr, mut dr) = (vec![0.0f64; n], vec![0.0f64; n]);
        for i in 0..n {
            for j in 0..n {
                kr[i] += mk[(i, j)].abs();
                dr[i] += md[(i, j)].abs();
            }
        }
        for (pi, &(r, _)) in pairs.iter().enumerate() {
            let g = &jh[pi * 4 * nc..(pi + 1) * 4 * nc];
            let (bq, bv) = (
                bound(&g[..nc], &g[nc..2 * nc]),
                bound(&g[2 * nc..3 * nc], &g[3 * nc..]),
            );
            for i in 0..n {
                kr[i] += minv_nl[i * m + r].abs() * bq;
                dr[i] += minv_nl[i * m + r].abs() * bv;
            }
        }
        let rho = kr.iter().fold(0.0f64, |a, &b| a.max(b)).sqrt()
            + dr.iter().fold(0.0f64, |a, &b| a.max(b));
        // the state (ρx, ẋ): both halves of one magnitude, so that ‖Ω‖ is
        // ~hρ, not hρ² (fewer squarings in the exponential); a similarity,
        // the multipliers are unchanged
        let sx = if rho.is_finite() && rho > 0.0 {
            rho
        } else {
            1.0
        };
        for i in 0..n {
            a0[i * p + n + i] = sx;
            for j in 0..n {
                a0[(n + i) * p + j] /= sx;
            }
        }
        let z = || vec![0.0; p * p];
        Some(Work {
            planner,
            rho,
            sx,
            n,
            h,
            nl,
            pairs,
            jh,
            a0,
            minv_nl,
            grid: Vec::new(),
            a1: z(),
            a2: z(),
            om: z(),
            e: z(),
            phi: z(),
            t1: z(),
            t2: z(),
            t3: z(),
            t4: z(),
        })
    }

    /// The flops of an integration of `steps` steps (the matrix products
    /// and the exponential's solve, with a few squarings).
    fn flops(&self, steps: usize) -> f64 {
        let p = (2 * self.n) as f64;
        steps as f64 * 24.0 * p * p * p
    }

    /// The elements' J_q, J_v of every pair at the two Gauss points of
    /// each of `steps` steps over the period into `self.grid`, from the
    /// series J(τ) = c₀ + 2 Σ (c_k cos kτ + s_k sin kτ), k ≤ 2H, of each
    /// entry's harmonics: the points (s + g_i)h are two uniform grids
    /// shifted by g_i h, each one inverse FFT of the spectrum turned by
    /// e^{ikωg_i h} — on a grid of `g` points (a multiple of the steps
    /// above 4H) of which every (g/steps)-th is a step's. Per pair:
    /// [J_q at g₁, J_q at g₂, J_v at g₁, J_v at g₂], g each.
    fn sample(&mut self, steps: usize, g: usize) {
        let nc = 2 * self.h + 1;
        let mut fourier = super::fourier::Fourier::with_planner(self.h, g, self.planner);
        self.grid.resize(self.pairs.len() * 4 * g, 0.0);
        let shifts = GAUSS.map(|x| std::f64::consts::TAU * x / steps as f64);
        // the turns e^{ik·shift} of the two grids, for every pair's series
        let mut turn = vec![C64::new(0.0, 0.0); 2 * nc];
        let (t0, t1) = turn.split_at_mut(nc);
        super::fourier::turns(shifts[0], t0);
        super::fourier::turns(shifts[1], t1);
        for pi in 0..self.pairs.len() {
            let jh = &self.jh[pi * 4 * nc..(pi + 1) * 4 * nc];
            let out = &mut self.grid[pi * 4 * g..(pi + 1) * 4 * g];
            for (b, chunk) in out.chunks_mut(g).enumerate() {
                let (c, s) = if b < 2 {
                    (&jh[..nc], &jh[nc..2 * nc])
                } else {
                    (&jh[2 * nc..3 * nc], &jh[3 * nc..])
                };
                let gi = b % 2;
                fourier.series(c, s, &turn[gi * nc..(gi + 1) * nc], chunk);
            }
        }
    }

    /// A at Gauss point `gi` (0, 1) of step `s` into `out` (the grid of `g`
    /// points, `stride` a step).
    #[inline(always)]
    fn state_matrix(&self, (s, gi, stride, g): (usize, usize, usize, usize), out: &mut [f64]) {
        let at = s * stride;
        out.copy_from_slice(&self.a0);
        self.add_elements(
            |pi| {
                let base = pi * 4 * g + gi * g + at;
                (self.grid[base], self.grid[base + 2 * g])
            },
            out,
        );
    }

    /// The elements' part of A, pair `pi`'s (J_q, J_v) from `j`, added to
    /// `out`.
    #[inline(always)]
    fn add_elements(&self, j: impl Fn(usize) -> (f64, f64), out: &mut [f64]) {
        let w = self;
        let (n, p) = (w.n, 2 * w.n);
        let m = w.nl.len();
        for (pi, &(r, dc)) in w.pairs.iter().enumerate() {
            let (jq, jv) = j(pi);
            let jq = jq / w.sx;
            let col = w.nl[dc];
            for i in 0..n {
                let gm = w.minv_nl[i * m + r];
                out[(n + i) * p + col] += gm * jq;
                out[(n + i) * p + n + col] += gm * jv;
            }
        }
    }

    /// Φ(T) by `steps` Magnus steps (row-major p × p); along a switching
    /// orbit ([`multipliers`]) by steps between its switching instants,
    /// as many in each stretch as its share of the period's `first` steps
    /// (at least one), times steps/first.
    fn integrate(
        &mut self,
        (steps, first): (usize, usize),
        period: f64,
        along: Option<&mut Along<'_>>,
    ) -> Vec<f64> {
        if let Some(along) = along {
            return self.integrate_along((steps, first), period, along);
        }
        // the body inlined with p a constant for the few-DOF sizes (the
        // products, the exponential's elimination and the element-wise
        // loops unrolled, without bounds checks)
        macro_rules! fixed {
            ($($n:literal)*) => {
                match 2 * self.n {
                    $($n => self.integrate_p(steps, period, $n),)*
                    p => self.integrate_p(steps, period, p),
                }
            };
        }
        fixed!(2 4 6 8 10 12 14 16)
    }

    #[inline(always)]
    fn integrate_p(&mut self, steps: usize, period: f64, p: usize) -> Vec<f64> {
        let hs = period / steps as f64;
        let cc = 3f64.sqrt() / 12.0 * hs * hs;
        // a grid of the steps, or a finer one the series needs (g > 4H)
        let g = steps.max((4 * self.h + 1).next_power_of_two());
        let stride = g / steps;
        self.sample(steps, g);
        self.phi.fill(0.0);
        for i in 0..p {
            self.phi[i * p + i] = 1.0;
        }
        // the buffers state_matrix fills, out of self while it reads the
        // rest (moved, not reallocated)
        let (mut a1, mut a2) = (std::mem::take(&mut self.a1), std::mem::take(&mut self.a2));
        for s in 0..steps {
            self.state_matrix((s, 0, stride, g), &mut a1);
            self.state_matrix((s, 1, stride, g), &mut a2);
            self.magnus_step((&a1, &a2), (hs, cc), p);
        }
        (self.a1, self.a2) = (a1, a2);
        self.phi.clone()
    }

    /// Φ ← e^Ω Φ with Ω = h/2 (A1 + A2) + √3/12 h² (A2 A1 − A1 A2).
    #[inline(always)]
    fn magnus_step(&mut self, (a1, a2): (&[f64], &[f64]), (hs, cc): (f64, f64), p: usize) {
        matmul(a2, a1, &mut self.t1, p);
        matmul(a1, a2, &mut self.t2, p);
        for i in 0..p * p {
            self.om[i] = 0.5 * hs * (a1[i] + a2[i]) + cc * (self.t1[i] - self.t2[i]);
        }
        self.exp_into_phi(p);
    }

    /// Φ ← e^{om} Φ.
    #[inline(always)]
    fn exp_into_phi(&mut self, p: usize) {
        expm(
            &mut self.om,
            &mut self.e,
            [&mut self.t1, &mut self.t2, &mut self.t3, &mut self.t4],
            p,
        );
        matmul(&self.e, &self.phi, &mut self.t1, p);
        std::mem::swap(&mut self.phi, &mut self.t1);
    }

    /// [`integrate`](Self::integrate) along a switching orbit: from one
    /// switching instant to the next, the saltation at each, J(t) the
    /// elements' own at the Gauss points.
    fn integrate_along(
        &mut self,
        (steps, first): (usize, usize),
        period: f64,
        along: &mut Along<'_>,
    ) -> Vec<f64> {
        use std::f64::consts::TAU;
        let (n, p) = (self.n, 2 * self.n);
        let m = self.nl.len();
        let np = self.pairs.len();
        let impulses = along.impulses().to_vec();
        let mut cuts: Vec<f64> = impulses.iter().map(|i| i.0).collect();
        cuts.dedup_by(|a, b| (*a - *b).abs() <= 1e-13 * TAU);
        self.phi.fill(0.0);
        for i in 0..p {
            self.phi[i * p + i] = 1.0;
        }
        let (mut a1, mut a2) = (std::mem::take(&mut self.a1), std::mem::take(&mut self.a2));
        let mut j = [vec![0.0; np], vec![0.0; np], vec![0.0; np], vec![0.0; np]];
        let mut next = 0;
        for (ci, &c0) in cuts.iter().enumerate() {
            // the saltation of every impulse at this instant
            self.om.fill(0.0);
            while next < impulses.len() && (impulses[next].0 - c0).abs() <= 1e-13 * TAU {
                let (_, pi, dq, dv) = impulses[next];
                let (r, dc) = self.pairs[pi];
                let col = self.nl[dc];
                for i in 0..n {
                    let g = self.minv_nl[i * m + r];
                    self.om[(n + i) * p + col] += g * dq / self.sx;
                    self.om[(n + i) * p + n + col] += g * dv;
                }
                next += 1;
            }
            self.exp_into_phi(p);
            let c1 = cuts.get(ci + 1).copied().unwrap_or(cuts[0] + TAU);
            let k = ((first as f64 * (c1 - c0) / TAU).ceil() as usize).max(1) * (steps / first);
            let ht = (c1 - c0) / k as f64;
            let hs = ht * period / TAU;
            let cc = 3f64.sqrt() / 12.0 * hs * hs;
            for s in 0..k {
                let [jq1, jv1, jq2, jv2] = &mut j;
                along.jacobians(c0 + (s as f64 + GAUSS[0]) * ht, jq1, jv1);
                along.jacobians(c0 + (s as f64 + GAUSS[1]) * ht, jq2, jv2);
                a1.copy_from_slice(&self.a0);
                self.add_elements(|pi| (jq1[pi], jv1[pi]), &mut a1);
                a2.copy_from_slice(&self.a0);
                self.add_elements(|pi| (jq2[pi], jv2[pi]), &mut a2);
                self.magnus_step((&a1, &a2), (hs, cc), p);
            }
        }
        (self.a1, self.a2) = (a1, a2);
        self.phi.clone()
    }
}

/// c = a b (p × p, row-major). The state sizes of a few nonlinear DOFs
/// get a copy with p a constant (unrolled and vectorised: this product is
/// most of the integration's work).
#[inline(always)]
fn matmul(a: &[f64], b: &[f64], c: &mut [f64], p: usize) {
    macro_rules! fixed {
        ($($n:literal)*) => {
            match p {
                $($n => return matmul_fixed::<$n>(a, b, c),)*
                _ => {}
            }
        };
    }
    fixed!(2 4 6 8 10 12 14 16);
    c.fill(0.0);
    for i in 0..p {
        let ci = &mut c[i * p..(i + 1) * p];
        for (kk, &aik) in a[i * p..(i + 1) * p].iter().enumerate() {
            for (cij, bkj) in ci.iter_mut().zip(&b[kk * p..(kk + 1) * p]) {
                *cij += aik * bkj;
            }
        }
    }
}

/// [`matmul`] for p = P.
fn matmul_fixed<const P: usize>(a: &[f64], b: &[f64], c: &mut [f64]) {
    let (a, b, c) = (&a[..P * P], &b[..P * P], &mut c[..P * P]);
    for (ci, ai) in c.chunks_exact_mut(P).zip(a.chunks_exact(P)) {
        let mut row = [0.0f64; P];
        for (&aik, bk) in ai.iter().zip(b.chunks_exact(P)) {
            for (r, &bkj) in row.iter_mut().zip(bk) {
                *r += aik * bkj;
            }
        }
        ci.copy_from_slice(&row);
    }
}

/// e = exp(x) (p × p, row-major; x is scaled in place) by scaling and
/// squaring with the [6/6] Padé approximant at ‖x/2ˢ‖₁ ≤ 1/2 (error below
/// 1e-16 relative there: Higham 2005, table 2.1). Written here because
/// faer has no matrix exponential, and the matrices are a handful of rows:
/// plain loops beat a general library's dispatch.
#[inline(always)]
fn expm(x: &mut [f64], e: &mut [f64], [x2, x4, u, v]: [&mut Vec<f64>; 4], p: usize) {
    let norm = (0..p)
        .map(|j| (0..p).map(|i| x[i * p + j].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let s = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(s);
    x.iter_mut().for_each(|a| *a *= scale);
    // c_j = (12 − j)! 6! / (12! j! (6 − j)!)
    const C: [f64; 7] = [
        1.0,
        0.5,
        5.0 / 44.0,
        1.0 / 66.0,
        1.0 / 792.0,
        1.0 / 15840.0,
        1.0 / 665280.0,
    ];
    matmul(x, x, x2, p);
    matmul(x2, x2, x4, p);
    // u = x (c1 I + c3 x² + c5 x⁴), v = c0 I + c2 x² + c4 x⁴ + c6 x⁶
    for i in 0..p * p {
        e[i] = C[3] * x2[i] + C[5] * x4[i];
    }
    for i in 0..p {
        e[i * p + i] += C[1];
    }
    matmul(x, e, u, p);
    matmul(x2, x4, e, p);
    for i in 0..p * p {
        v[i] = C[2] * x2[i] + C[4] * x4[i] + C[6] * e[i];
    }
    for i in 0..p {
        v[i * p + i] += C[0];
    }
    // (v − u) e = v + u, by elimination with partial pivoting
    for i in 0..p * p {
        let (a, b) = (v[i], u[i]);
        x2[i] = a - b;
        e[i] = a + b;
    }
    solve_many(x2, e, p);
    for _ in 0..s {
        matmul(e, e, x4, p);
        e.copy_from_slice(x4);
    }
}

/// b ← a⁻¹ b (p × p each, row-major; a destroyed) by Gaussian elimination
/// with partial pivoting (the Padé denominator is well conditioned at
/// ‖x‖ ≤ 1/2).
#[inline(always)]
fn solve_many(a: &mut [f64], b: &mut [f64], p: usize) {
    for col in 0..p {
        let piv = (col..p)
            .max_by(|&i, &j| a[i * p + col].abs().total_cmp(&a[j * p + col].abs()))
            .unwrap_or(col);
        if piv != col {
            for j in 0..p {
                a.swap(piv * p + j, col * p + j);
                b.swap(piv * p + j, col * p + j);
            }
        }
        let d = a[col * p + col];
        for i in col + 1..p {
            let f = a[i * p + col] / d;
            if f != 0.0 {
                for j in col..p {
                    a[i * p + j] -= f * a[col * p + j];
                }
                for j in 0..p {
                    b[i * p + j] -= f * b[col * p + j];
                }
            }
        }
    }
    for col in (0..p).rev() {
        let d = a[col * p + col];
        for j in 0..p {
            b[col * p + j] /= d;
        }
        for i in 0..col {
            let f = a[i * p + col];
            if f != 0.0 {
                for j in 0..p {
                    b[i * p + j] -= f * b[col * p + j];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// exp of a rotation generator [0 θ; −θ 0] is the rotation by θ, and
    /// of diag(a, b) is diag(eᵃ, eᵇ) — closed forms, to 1e-14 relative
    /// (round-off of a few squarings).
    #[test]
    fn expm_matches_closed_forms() {
        let mut b = [vec![0.0; 4], vec![0.0; 4], vec![0.0; 4], vec![0.0; 4]];
        let [b0, b1, b2, b3] = &mut b;
        for theta in [0.1, 1.0, 7.5, 40.0] {
            let mut x = vec![0.0, theta, -theta, 0.0];
            let mut e = vec![0.0; 4];
            expm(&mut x, &mut e, [b0, b1, b2, b3], 2);
            let want = [theta.cos(), theta.sin(), -theta.sin(), theta.cos()];
            for (g, w) in e.iter().zip(want) {
                assert!((g - w).abs() <= 1e-14 * (1.0 + theta), "{theta}: {e:?}");
            }
        }
        let mut x = vec![-3.0, 0.0, 0.0, 2.5];
        let mut e = vec![0.0; 4];
        expm(&mut x, &mut e, [b0, b1, b2, b3], 2);
        assert!((e[0] - (-3f64).exp()).abs() <= 1e-14 * (-3f64).exp());
        assert!((e[3] - 2.5f64.exp()).abs() <= 1e-14 * 2.5f64.exp());
        assert!(e[1] == 0.0 && e[2] == 0.0);
    }

    /// A parametrically excited pair (a Mathieu-like stiffness and a
    /// damping, both varying over the period, coupling two DOFs): the
    /// multipliers agree to 1e-8 with those of Φ(T) by classical RK4 at
    /// 20 000 steps (a second method; its error ~(hρ)⁴/120 per step is
    /// below 1e-12 here).
    #[test]
    fn time_varying_jacobian_matches_a_fine_rk4_integration() {
        let n = 2;
        let mm = Mat::<f64>::from_fn(n, n, |i, j| if i == j { 1.0 + i as f64 } else { 0.1 });
        let d = Mat::<f64>::from_fn(n, n, |i, j| if i == j { 0.2 } else { 0.0 });
        let k = Mat::<f64>::from_fn(n, n, |i, j| if i == j { 30.0 } else { -4.0 });
        let h = 3;
        let nc = 2 * h + 1;
        let pairs = [(0, 0), (0, 1), (1, 1)];
        // harmonics c_k, s_k of J_q and J_v for each pair
        let mut jh = vec![0.0; pairs.len() * 4 * nc];
        for (pi, blk) in jh.chunks_mut(4 * nc).enumerate() {
            let f = 1.0 + pi as f64;
            blk[0] = -2.0 * f; // J_q mean
            blk[1] = 3.0 / f; // cos τ
            blk[nc + 2] = -1.5; // sin 2τ
            blk[2 * h] = 0.7; // cos 2Hτ
            blk[2 * nc + 1] = 0.05 * f; // J_v cos τ
            blk[3 * nc + 3] = -0.04; // J_v sin 3τ
        }
        let omega = 4.0;
        let mu = multipliers(
            (&mm, &d, &k),
            &[0, 1],
            (&pairs, &jh),
            (h, omega),
            1e12,
            &mut RealFftPlanner::new(),
            None,
        )
        .unwrap();
        // the reference: ẏ = A(t) y with A built from the series directly
        let series = |cs: &[f64], ss: &[f64], tau: f64| {
            cs[0]
                + 2.0
                    * (1..nc)
                        .map(|q| cs[q] * (q as f64 * tau).cos() + ss[q] * (q as f64 * tau).sin())
                        .sum::<f64>()
        };
        let minv = mm.llt(Side::Lower).unwrap();
        use faer::linalg::solvers::Solve;
        let a_of = |t: f64| -> Mat<f64> {
            let tau = omega * t;
            let (mut kq, mut dv) = (k.clone(), d.clone());
            for (pi, &(r, c)) in pairs.iter().enumerate() {
                let b = &jh[pi * 4 * nc..(pi + 1) * 4 * nc];
                kq[(r, c)] -= series(&b[..nc], &b[nc..2 * nc], tau);
                dv[(r, c)] -= series(&b[2 * nc..3 * nc], &b[3 * nc..], tau);
            }
            let (mk, md) = (minv.solve(&kq), minv.solve(&dv));
            Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
                (true, true) => 0.0,
                (true, false) => f64::from(u8::from(j - n == i)),
                (false, true) => -mk[(i - n, j)],
                (false, false) => -md[(i - n, j - n)],
            })
        };
        let period = std::f64::consts::TAU / omega;
        let steps = 20_000;
        let hs = period / steps as f64;
        let mut phi = Mat::<f64>::identity(2 * n, 2 * n);
        for st in 0..steps {
            let t = st as f64 * hs;
            let k1 = a_of(t) * &phi;
            let k2 = a_of(t + hs / 2.0) * (&phi + &k1 * (hs / 2.0));
            let k3 = a_of(t + hs / 2.0) * (&phi + &k2 * (hs / 2.0));
            let k4 = a_of(t + hs) * (&phi + &k3 * hs);
            phi = &phi + (&k1 + &k2 * 2.0 + &k3 * 2.0 + &k4) * (hs / 6.0);
        }
        let want = crate::linalg::dense::real_eigenvalues(&phi).unwrap();
        let scale = want.iter().map(|x| x.norm()).fold(1.0, f64::max);
        for w in &want {
            let best = mu
                .iter()
                .map(|x| (x - w).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(best <= 1e-8 * scale, "{w} not in {mu:?}");
        }
    }

    /// A time-invariant oscillator (J constant): the monodromy is
    /// e^{A T}, whose eigenvalues are e^{λT} of the state matrix's (the
    /// independent value), to 1e-10.
    #[test]
    fn time_invariant_system_gives_the_exponentials_of_its_eigenvalues() {
        let (m, c, kk, jq) = (2.0, 0.3, 50.0, -10.0);
        let mm = Mat::<f64>::from_fn(1, 1, |_, _| m);
        let d = Mat::<f64>::from_fn(1, 1, |_, _| c);
        let k = Mat::<f64>::from_fn(1, 1, |_, _| kk);
        let h = 3;
        let nc = 2 * h + 1;
        let mut jh = vec![0.0; 4 * nc];
        jh[0] = jq;
        let omega = 3.0;
        let mu = multipliers(
            (&mm, &d, &k),
            &[0],
            (&[(0, 0)], &jh),
            (h, omega),
            1e12,
            &mut RealFftPlanner::new(),
            None,
        )
        .unwrap();
        // λ² m + λ c + (k − jq) = 0
        let disc = C64::new(c * c - 4.0 * m * (kk - jq), 0.0).sqrt();
        let t = std::f64::consts::TAU / omega;
        for l in [(-c + disc) / (2.0 * m), (-c - disc) / (2.0 * m)] {
            let e = (l * t).exp();
            let best = mu
                .iter()
                .map(|x| (x - e).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(best <= 1e-10, "{e} not in {mu:?}");
        }
    }
}
