//! Floquet multipliers of a harmonic-balance orbit by Hill's method (or,
//! where that is cheaper, by the monodromy matrix of the same linear
//! periodic system: [`Method`], [`super::monodromy`]).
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

use super::fourier::cos_index;
use super::{Evaluator, HbProblem};
use crate::linalg::C64;
use faer::Mat;

/// |μ| within this of 1 counts as on the unit circle.
pub const UNIT_TOL: f64 = 1e-6;

/// The most DOFs whose dense matrices Hill's method builds (and reduces
/// per point): above it stability is not computed (a note says so) rather
/// than holding five dense n × n matrices of a large model.
pub const DENSE_MAX: usize = 2000;

/// The largest Hill matrix n(2H + 1) computed per point (its companion
/// eigenproblem is (2·this)² in size).
pub const HILL_MAX: usize = 600;

/// The companion dimension 2n(2H + 1) from which the exponents are first
/// sought by restarted Arnoldi ([`partial`]) rather than from the whole
/// spectrum. Measured (`benches/hb.rs`): at 60 both cost ~1 ms (the
/// Arnoldi's small Ritz problems and restarts cost what the (2nh)³ saves);
/// at 120 (the FE ring, 4 reduced DOFs) the Arnoldi often misses a family
/// whose centred member is far from the origin (a stiff mode's family
/// beyond Hω) and the dense fallback after it made the branch 15× slower.
/// Above this the dense decomposition costs ≳ 0.3 s a point and a
/// successful Arnoldi saves it.
pub const KRYLOV_FROM: usize = 400;

/// How the multipliers of a point are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// The monodromy matrix ([`super::monodromy`]) where it converges
    /// for less work than Hill's eigenproblem would take and the mass is
    /// regular; Hill's method otherwise.
    #[default]
    Auto,
    /// Hill's method always.
    Hill,
    /// The monodromy matrix only (no multipliers where it fails).
    Monodromy,
}

/// The full system's dense matrices at a spin, for Hill's matrix.
pub struct Floquet {
    /// The method ([`Method::Auto`] unless set).
    pub method: Method,
    /// Points whose multipliers came from the monodromy matrix and from
    /// Hill's method.
    pub by: (usize, usize),
    /// The most exponents of one point left out as unresolved (see
    /// [`select`]).
    pub above_band: usize,
    /// The largest reduced Hill matrix met above [`HILL_MAX`] (its points
    /// have no multipliers), 0 when none.
    pub too_large: usize,
    n: usize,
    h: usize,
    nl: Vec<usize>,
    m: Mat<f64>,
    c: Mat<f64>,
    g: Mat<f64>,
    k: Mat<f64>,
    k2: Mat<f64>,
    /// The FFT plans of the monodromy's grids (kept from point to point).
    planner: realfft::RealFftPlanner<f64>,
}

impl Floquet {
    /// For `problem`; the reason when it has more than [`DENSE_MAX`] DOFs.
    pub fn new(problem: &HbProblem<'_>) -> Result<Floquet, String> {
        let sys = problem.sys;
        let (n, h) = (sys.n(), problem.settings.harmonics);
        if n > DENSE_MAX {
            return Err(format!(
                "stability not computed: Hill's method reduces the structure from dense matrices, and {n} DOFs exceed {DENSE_MAX}"
            ));
        }
        let m = sys.m.to_dense();
        Ok(Floquet {
            method: Method::Auto,
            by: (0, 0),
            above_band: 0,
            too_large: 0,
            n,
            h,
            nl: problem.nl.clone(),
            m,
            c: sys.c.to_dense(),
            g: sys.g.to_dense(),
            k: sys.k.to_dense(),
            k2: sys.k2.to_dense(),
            planner: realfft::RealFftPlanner::new(),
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
        if ev.rebuilds() {
            // a field's structure: its matrices at this λ
            let sys = ev.sys();
            self.m = sys.m.to_dense();
            self.c = sys.c.to_dense();
            self.g = sys.g.to_dense();
            self.k = sys.k.to_dense();
            self.k2 = sys.k2.to_dense();
        }
        let (spin, omega) = ev.problem.frequencies(lambda);
        // D and K at the spin (speed-dependent connections added)
        let mut d = Mat::<f64>::zeros(n, n);
        let mut k = Mat::<f64>::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                d[(i, j)] = self.c[(i, j)] + spin * self.g[(i, j)];
                k[(i, j)] = self.k[(i, j)] - spin * spin * self.k2[(i, j)];
            }
        }
        for con in ev.sys().speed_dependent_connections() {
            con.for_each_entry(spin, |i, j, kv, cv| {
                k[(i, j)] += kv;
                d[(i, j)] += cv;
            });
        }
        // the structure reduced onto the nonlinear DOFs and its modes in
        // the band (Craig–Bampton): the stiff and quasi-static interior is
        // linear, beyond the band, and only ill-conditions Hill's matrix
        let (mm, d, k, nl) = reduce(&self.m, &d, &k, &self.nl, 4.0 * h as f64 * omega);
        // the part no nonzero of M, D or K joins to a nonlinear DOF moves
        // time-invariantly: its multipliers are e^{λT} of its own state
        // matrix's eigenvalues, the rest goes to Hill or the monodromy
        let Some(((mm, d, k, nl), free)) = split_free((mm, d, k, nl)) else {
            return Ok(Vec::new());
        };
        let mut mu = self.coupled(ev, (&mm, &d, &k, &nl), (h, omega))?;
        if mu.is_empty() || free.is_empty() {
            return Ok(mu);
        }
        let period = std::f64::consts::TAU / omega;
        mu.extend(free.iter().map(|l| (l * period).exp()));
        mu.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        Ok(mu)
    }

    /// [`multipliers`](Self::multipliers) of the (reduced) structure M, D,
    /// K coupled to the nonlinear DOFs `nl`.
    fn coupled(
        &mut self,
        ev: &Evaluator<'_, '_>,
        (mm, d, k, nl): (&Mat<f64>, &Mat<f64>, &Mat<f64>, &[usize]),
        (h, omega): (usize, f64),
    ) -> Result<Vec<C64>, crate::SolveError> {
        let nc = 2 * h + 1;
        let (mm, d, k) = (mm.clone(), d.clone(), k.clone());
        let nl = nl.to_vec();
        let n = mm.nrows();
        let nh = n * nc;
        // the dense Hill decomposition's work, ~25 (2nh)³ (capped at the
        // largest one computed): the monodromy's budget
        let hill = 25.0 * (2.0 * nh.min(HILL_MAX) as f64).powi(3);
        if self.method != Method::Hill {
            let budget = if self.method == Method::Monodromy {
                f64::INFINITY
            } else {
                hill
            };
            let mut along = ev.aft().along(ev.elements());
            let found = super::monodromy::multipliers(
                (&mm, &d, &k),
                &nl,
                ev.aft().jacobian_harmonics(),
                (h, omega),
                budget,
                &mut self.planner,
                along.as_mut(),
            );
            match found {
                Some(mu) => {
                    self.by.0 += 1;
                    return Ok(mu);
                }
                None if self.method == Method::Monodromy => return Ok(Vec::new()),
                None => {}
            }
        }
        if nh > HILL_MAX {
            self.too_large = self.too_large.max(nh);
            return Ok(Vec::new());
        }
        // the elements' J_q, J_v at the nonlinear DOFs
        let m = nl.len();
        let nz = m * nc;
        let mut jt = vec![0.0; nz * nz];
        super::aft::total_jacobian(&ev.jq, &ev.jv, (m, h), omega, &mut jt);
        let x = hill_operator(&mm, &d, &k, (&nl, &jt, &ev.jv), h, omega);
        if !(0..nh).all(|i| (0..2 * nh).all(|j| x[(i, j)].is_finite())) {
            return Err(crate::SolveError::Singular {
                what: "the balance's Jacobian in Hill's method".into(),
                hint: "a point on a fold".into(),
            });
        }
        // an exponent so large that its round-off (~1e-10 |λ| after the
        // reduction) moves |μ| = e^{Re λ T} by more than UNIT_TOL is not
        // resolved: |λ| T > 1e4
        let resolved = 1e4 * omega / std::f64::consts::TAU;
        let krylov = 2 * nh >= KRYLOV_FROM;
        let (mu, above) = match krylov
            .then(|| partial(&x, n, nc, omega, resolved))
            .flatten()
        {
            Some(found) => found,
            None => {
                let mut exps = dense(&x, n, nc)?;
                select(&mut exps, n, omega, resolved)
            }
        };
        self.above_band = self.above_band.max(above);
        self.by.1 += 1;
        Ok(mu)
    }
}

/// X = Δ₀⁻¹[Δ₂ Δ₁] (nh × 2nh, nh = n(2H + 1)) of Hill's quadratic
/// eigenproblem for the (reduced) structure M, D, K and the elements'
/// harmonic blocks at the nonlinear DOFs `nl` (the balance's total
/// J̃_q + J̃_v∇ and J̃_v, each (m(2H + 1))², row-major): the inverted
/// companion of σ = 1/λ is [0 I; −X].
fn hill_operator(
    mm: &Mat<f64>,
    d: &Mat<f64>,
    k: &Mat<f64>,
    (nl, jt, jv): (&[usize], &[f64], &[f64]),
    h: usize,
    omega: f64,
) -> Mat<f64> {
    let (n, nc) = (mm.nrows(), 2 * h + 1);
    let nh = n * nc;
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
                let stiff = k[(i, j)] - kw * kw * mm[(i, j)];
                d0[(a + i, a + j)] = stiff;
                d0[(b + i, b + j)] = stiff;
                d0[(a + i, b + j)] = kw * d[(i, j)];
                d0[(b + i, a + j)] = -kw * d[(i, j)];
                d1[(a + i, a + j)] = d[(i, j)];
                d1[(b + i, b + j)] = d[(i, j)];
                // 2 M̃∇: ∇ takes b_k to a_k (×kω) and a_k to b_k (×−kω)
                d1[(a + i, b + j)] = 2.0 * kw * mm[(i, j)];
                d1[(b + i, a + j)] = -2.0 * kw * mm[(i, j)];
            }
        }
    }
    // the elements' J_q, J_v at the nonlinear DOFs
    let m = nl.len();
    let nz = m * nc;
    let full = |c: usize, i: usize| c * n + nl[i];
    for rc in 0..nc {
        for ri in 0..m {
            let row = rc * m + ri;
            for cc in 0..nc {
                for ci in 0..m {
                    let col = cc * m + ci;
                    d0[(full(rc, ri), full(cc, ci))] -= jt[row * nz + col];
                    d1[(full(rc, ri), full(cc, ci))] -= jv[row * nz + col];
                }
            }
        }
    }
    // the inverted companion [0 I; −Δ₀⁻¹Δ₂ −Δ₀⁻¹Δ₁] of σ = 1/λ: its norm
    // is that of the orbit's slow dynamics, not of the stiffest mode's
    // K/M (a bearing of 1e13 N/m on a light shaft node: 1e17 s⁻², whose
    // round-off in the direct companion swamped exponents of 1e2 s⁻¹)
    let mut rhs = Mat::<f64>::zeros(nh, 2 * nh);
    for c in 0..nc {
        for i in 0..n {
            for j in 0..n {
                rhs[(c * n + i, c * n + j)] = mm[(i, j)];
            }
        }
    }
    for i in 0..nh {
        for j in 0..nh {
            rhs[(i, nh + j)] = d1[(i, j)];
        }
    }
    use faer::linalg::solvers::Solve;
    d0.partial_piv_lu().solve(&rhs)
}

/// Hill's exponents λ = 1/σ from every eigenvalue σ of the inverted
/// companion [0 I; −X] with X = Δ₀⁻¹[Δ₂ Δ₁] (nh × 2nh), by a dense
/// eigen-decomposition.
fn dense(x: &Mat<f64>, n: usize, nc: usize) -> Result<Vec<Candidate>, crate::SolveError> {
    let nh = x.nrows();
    let mut a = Mat::<f64>::zeros(2 * nh, 2 * nh);
    for i in 0..nh {
        a[(i, nh + i)] = 1.0;
        for j in 0..2 * nh {
            a[(nh + i, j)] = -x[(i, j)];
        }
    }
    let (sig, vecs) =
        crate::linalg::dense::real_eigen(&a).map_err(|_| crate::SolveError::NoConvergence {
            what: "Hill's eigenproblem".into(),
            detail: "the orbit's linearisation".into(),
        })?;
    Ok(sig
        .iter()
        .enumerate()
        .filter(|(_, s)| s.norm() > 0.0)
        .map(|(col, s)| candidate(*s, |r| vecs[(r, col)], n, nc))
        .collect())
}

/// The exponents of [`dense`] from only the companion's largest |σ| — the
/// smallest |λ|, where each family's centred member is (its others are it
/// shifted by ikω) — by restarted Arnoldi ([`crate::linalg::krylov`]),
/// more of them until the selection has its 2n or the next exponent is
/// beyond `band` (its family too: counted as unresolved). The cost is a
/// few products with X instead of the (2nh)³ of the whole spectrum. None
/// when the Krylov solver fails or would need most of the spectrum (the
/// dense decomposition is then the cheaper).
fn partial(x: &Mat<f64>, n: usize, nc: usize, omega: f64, band: f64) -> Option<(Vec<C64>, usize)> {
    use crate::linalg::krylov::{largest_eigenpairs, KrylovOptions};
    let nh = x.nrows();
    let dim = 2 * nh;
    // X row-major for the products
    let xr: Vec<f64> = (0..nh)
        .flat_map(|i| (0..dim).map(move |j| (i, j)))
        .map(|(i, j)| x[(i, j)])
        .collect();
    let mut op = |v: &[C64], y: &mut [C64]| {
        y[..nh].copy_from_slice(&v[nh..]);
        for (i, row) in xr.chunks_exact(dim).enumerate() {
            let mut s = C64::new(0.0, 0.0);
            for (a, b) in row.iter().zip(v) {
                s += b * *a;
            }
            y[nh + i] = -s;
        }
    };
    let mut nev = 2 * n + 2;
    while 3 * nev <= dim {
        let opts = KrylovOptions {
            nev,
            ncv: (2 * nev + 6).min(dim),
            tol: 1e-12,
            max_restarts: 60,
        };
        let pairs = largest_eigenpairs::<C64>(dim, &opts, &mut op, None).ok()?;
        let mut exps: Vec<Candidate> = pairs
            .values
            .iter()
            .zip(&pairs.vectors)
            .filter(|(s, _)| s.norm() > 0.0)
            .map(|(s, v)| candidate(*s, |r| v[r], n, nc))
            .collect();
        let farthest = exps.iter().map(|c| c.exponent.norm()).fold(0.0, f64::max);
        let (mu, above) = select(&mut exps, n, omega, band);
        let found = mu.len() + above;
        if found == 2 * n {
            return Some((mu, above));
        }
        if farthest > band {
            return Some((mu, above + 2 * n - found));
        }
        nev *= 2;
    }
    None
}

/// The exponent 1/σ with its eigenvector's harmonic centroid and its
/// complex harmonics (of its top half p, entry r = c·n + i for harmonic
/// slot c and DOF i).
fn candidate(sigma: C64, p: impl Fn(usize) -> C64, n: usize, nc: usize) -> Candidate {
    let h = (nc - 1) / 2;
    let (mut w, mut wk) = (0.0, 0.0);
    // p(t) = a₀ + Σ a_k cos kωt + b_k sin kωt = Σ_j c_j e^{ijωt}:
    // c₀ = a₀, c_{±k} = (a_k ∓ i b_k)/2; entry (j + H)·n + i
    let mut harmonics = vec![C64::new(0.0, 0.0); nc * n];
    let half = C64::new(0.5, 0.0);
    let i_half = C64::new(0.0, 0.5);
    for i in 0..n {
        harmonics[h * n + i] = p(i);
        for k in 1..=h {
            let (a, b) = (p(cos_index(k) * n + i), p((cos_index(k) + 1) * n + i));
            harmonics[(h + k) * n + i] = a * half - b * i_half;
            harmonics[(h - k) * n + i] = a * half + b * i_half;
        }
    }
    for c in 0..nc {
        let k = c.div_ceil(2) as f64;
        for i in 0..n {
            let e = p(c * n + i).norm_sqr();
            w += e;
            wk += k * e;
        }
    }
    Candidate {
        exponent: C64::new(1.0, 0.0) / sigma,
        centroid: if w > 0.0 { wk / w } else { f64::INFINITY },
        harmonics,
    }
}

/// The share of ‖b‖ in the span of the vectors `a` each shifted by its
/// m harmonics (a(t)e^{−imωt}: entry j of the shifted vector is a's entry
/// j + m, n DOFs each): 1 when b is a combination of them — a member of
/// the same Hill families, whose exponents differ by imω. A span, not one
/// vector: a double exponent (an isotropic part's y and z) has a plane of
/// eigenvectors, and the decomposition returns any basis of each shifted
/// copy of it.
fn shifted_share(a: &[(&[C64], i64)], b: &[C64], n: usize) -> f64 {
    let len = b.len();
    let nc = (len / n) as i64;
    let mut basis: Vec<Vec<C64>> = Vec::with_capacity(a.len());
    for &(v, m) in a {
        let mut s = vec![C64::new(0.0, 0.0); len];
        for j in 0..nc {
            let js = j + m;
            if (0..nc).contains(&js) {
                s[j as usize * n..(j as usize + 1) * n]
                    .copy_from_slice(&v[js as usize * n..(js as usize + 1) * n]);
            }
        }
        // Gram–Schmidt twice against the basis so far
        for _ in 0..2 {
            for q in &basis {
                let d: C64 = q.iter().zip(&s).map(|(x, y)| x.conj() * y).sum();
                s.iter_mut().zip(q).for_each(|(y, x)| *y -= d * x);
            }
        }
        let norm = s.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        if norm > 1e-12 {
            s.iter_mut().for_each(|x| *x /= norm);
            basis.push(s);
        }
    }
    let nb = b.iter().map(|x| x.norm_sqr()).sum::<f64>();
    if nb == 0.0 {
        return 0.0;
    }
    let inside: f64 = basis
        .iter()
        .map(|q| {
            q.iter()
                .zip(b)
                .map(|(x, y)| x.conj() * y)
                .sum::<C64>()
                .norm_sqr()
        })
        .sum();
    (inside / nb).sqrt()
}

/// The 2n physical exponents of Hill's 2n(2H + 1) as multipliers e^{λT},
/// T = 2π/ω, by |μ| descending: by the eigenvector criterion of Lazarus &
/// Thomas 2010 (the others are the same exponents shifted by multiples of
/// iω, their eigenvectors shifted by as many harmonics), the most centred
/// on harmonic 0 first, one per family (rather than the smallest |Im λ|,
/// which takes the edge harmonics of slow families for a stiff mode whose
/// family lies wholly beyond Hω).
pub fn select(exps: &mut [Candidate], n: usize, omega: f64, band: f64) -> (Vec<C64>, usize) {
    exps.sort_by(|a, b| {
        a.centroid
            .total_cmp(&b.centroid)
            .then(a.exponent.im.abs().total_cmp(&b.exponent.im.abs()))
    });
    let t = std::f64::consts::TAU / omega;
    // one member per family: a shifted member has the same exponent
    // reduced to |Im| ≤ ω/2 and its eigenvector is the chosen one's shifted
    // by as many harmonics (a real saddle's λ ± iω are both centred,
    // conjugates of one another, and would hide its partner λ′ if the
    // exponent alone decided; two families of one exponent — an isotropic
    // rotor's forward and backward whirl — have different vectors)
    let reduced = |l: C64| {
        let im = l.im - omega * (l.im / omega).round();
        C64::new(l.re, im)
    };
    let mut chosen: Vec<&Candidate> = Vec::with_capacity(2 * n);
    for c in exps.iter() {
        if chosen.len() == 2 * n {
            break;
        }
        let r = reduced(c.exponent);
        let same: Vec<(&[C64], i64)> = chosen
            .iter()
            .filter(|o| (reduced(o.exponent) - r).norm() <= 1e-3 * (omega + r.norm()))
            .map(|o| {
                let m = ((c.exponent.im - o.exponent.im) / omega).round() as i64;
                (&o.harmonics[..], m)
            })
            .collect();
        let duplicate = !same.is_empty() && shifted_share(&same, &c.harmonics, n) > 0.9;
        if !duplicate {
            chosen.push(c);
        }
    }
    // an exponent beyond `band` (|λ| T > 1e4: the mode of a stiff bearing
    // node, or the quasi-static one of a light DOF, kept as a boundary DOF)
    // is not resolved — round-off swamps its |μ| − 1 — and the structure
    // is linear there: left out, and counted
    let above = chosen.iter().filter(|c| c.exponent.norm() > band).count();
    let mut mu: Vec<C64> = chosen
        .iter()
        .filter(|c| c.exponent.norm() <= band)
        .map(|c| (c.exponent * t).exp())
        .collect();
    mu.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    (mu, above)
}

/// A Hill exponent with what tells the physical one among its family: its
/// eigenvector's harmonic centroid and its complex harmonics.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// The exponent λ, 1/s.
    pub exponent: C64,
    /// Σ k e_k / Σ e_k over the eigenvector's harmonic energies e_k.
    pub centroid: f64,
    /// The eigenvector's complex harmonics c_j, j = −H…H (entry
    /// (j + H)·n + i for DOF i): p(t) = Σ_j c_j e^{ijωt}.
    pub harmonics: Vec<C64>,
}

/// The structure split into the part coupled to the nonlinear DOFs `nl`
/// (through the nonzeros of M, D and K) — its matrices and the nonlinear
/// DOFs' places in it — and the exponents λ (2 per DOF, eigenvalues of
/// [0 I; −M⁻¹K −M⁻¹D]) of the rest, whose motion no element touches: a
/// Duffing oscillator's idle second direction, an FE rotor's modes that
/// decouple from the contact's. Everything coupled: the structure as it
/// is, no exponents. None when the free part's M is singular.
#[allow(clippy::type_complexity)]
fn split_free(
    (mm, d, k, nl): (Mat<f64>, Mat<f64>, Mat<f64>, Vec<usize>),
) -> Option<((Mat<f64>, Mat<f64>, Mat<f64>, Vec<usize>), Vec<C64>)> {
    let n = mm.nrows();
    let joined = |i: usize, j: usize| {
        [&mm, &d, &k]
            .iter()
            .any(|a| a[(i, j)] != 0.0 || a[(j, i)] != 0.0)
    };
    let mut coupled = vec![false; n];
    let mut stack = nl.clone();
    for &i in &nl {
        coupled[i] = true;
    }
    while let Some(i) = stack.pop() {
        for (j, c) in coupled.iter_mut().enumerate() {
            if !*c && joined(i, j) {
                *c = true;
                stack.push(j);
            }
        }
    }
    let free: Vec<usize> = (0..n).filter(|&i| !coupled[i]).collect();
    if free.is_empty() {
        return Some(((mm, d, k, nl), Vec::new()));
    }
    let kept: Vec<usize> = (0..n).filter(|&i| coupled[i]).collect();
    let sub =
        |a: &Mat<f64>, r: &[usize]| Mat::<f64>::from_fn(r.len(), r.len(), |i, j| a[(r[i], r[j])]);
    let nf = free.len();
    let (mf, df, kf) = (sub(&mm, &free), sub(&d, &free), sub(&k, &free));
    let lu = mf.partial_piv_lu();
    use faer::linalg::solvers::Solve;
    let (mk, md) = (lu.solve(&kf), lu.solve(&df));
    let a = Mat::<f64>::from_fn(2 * nf, 2 * nf, |i, j| match (i < nf, j < nf) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - nf == i)),
        (false, true) => -mk[(i - nf, j)],
        (false, false) => -md[(i - nf, j - nf)],
    });
    if !(0..2 * nf).all(|i| (0..2 * nf).all(|j| a[(i, j)].is_finite())) {
        return None;
    }
    let lambda = crate::linalg::dense::real_eigenvalues(&a).ok()?;
    let place: Vec<usize> = nl
        .iter()
        .map(|&i| {
            kept.iter()
                .position(|&c| c == i)
                .expect("a nonlinear DOF is coupled")
        })
        .collect();
    Some((
        (sub(&mm, &kept), sub(&d, &kept), sub(&k, &kept), place),
        lambda,
    ))
}

/// Craig–Bampton reduction of (M, D, K) onto the boundary DOFs `nl` and
/// the fixed-interface modes of the interior below `cutoff` (rad/s):
/// x = [I 0; Ψ Φ] (x_B, η) with Ψ = −K_II⁻¹K_IB. Returns the reduced
/// matrices and the boundary's indices in them (the first m). Without an
/// interior, or when its stiffness is singular, the system as it is.
fn reduce(
    m: &Mat<f64>,
    d: &Mat<f64>,
    k: &Mat<f64>,
    nl: &[usize],
    cutoff: f64,
) -> (Mat<f64>, Mat<f64>, Mat<f64>, Vec<usize>) {
    let n = m.nrows();
    let interior: Vec<usize> = (0..n).filter(|i| !nl.contains(i)).collect();
    let same = || (m.clone(), d.clone(), k.clone(), nl.to_vec());
    let (nb, ni) = (nl.len(), interior.len());
    if ni == 0 {
        return same();
    }
    let sub = |a: &Mat<f64>, r: &[usize], c: &[usize]| {
        Mat::<f64>::from_fn(r.len(), c.len(), |i, j| a[(r[i], c[j])])
    };
    let kii = sub(k, &interior, &interior);
    let kib = sub(k, &interior, nl);
    let psi = {
        use faer::linalg::solvers::Solve;
        kii.partial_piv_lu().solve(&kib)
    };
    if !(0..ni).all(|i| (0..nb).all(|j| psi[(i, j)].is_finite())) {
        return same();
    }
    let ksym = Mat::<f64>::from_fn(ni, ni, |i, j| 0.5 * (kii[(i, j)] + kii[(j, i)]));
    let mii = sub(m, &interior, &interior);
    let Ok((w2, phi)) = crate::linalg::dense::sym_generalized_eigen(&ksym, &mii) else {
        return same();
    };
    let keep: Vec<usize> = (0..ni).filter(|&i| w2[i] <= cutoff * cutoff).collect();
    let nr = nb + keep.len();
    // T (n × nr)
    let mut t = Mat::<f64>::zeros(n, nr);
    for (j, &b) in nl.iter().enumerate() {
        t[(b, j)] = 1.0;
        for (i, &r) in interior.iter().enumerate() {
            t[(r, j)] = -psi[(i, j)];
        }
    }
    for (c, &mode) in keep.iter().enumerate() {
        for (i, &r) in interior.iter().enumerate() {
            t[(r, nb + c)] = phi[(i, mode)];
        }
    }
    let project = |a: &Mat<f64>| t.transpose() * a * &t;
    (project(m), project(d), project(k), (0..nb).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A structure whose third DOF no nonzero joins to the nonlinear
    /// first (the second is joined through K): the coupled part is DOFs
    /// 0 and 1 with the nonlinear DOF first, and the free DOF's exponents
    /// are its damped oscillator's closed form −ζω ± iω√(1 − ζ²) (1e-12).
    #[test]
    fn the_part_no_element_touches_is_split_off() {
        let (m2, k2, c2) = (2.0, 800.0, 4.0);
        let mm = Mat::<f64>::from_fn(3, 3, |i, j| if i == j { [1.0, 1.5, m2][i] } else { 0.0 });
        let d = Mat::<f64>::from_fn(3, 3, |i, j| if i == j { [0.1, 0.2, c2][i] } else { 0.0 });
        let k = Mat::<f64>::from_fn(3, 3, |i, j| match (i, j) {
            (0, 0) | (1, 1) => 200.0,
            (0, 1) | (1, 0) => -100.0,
            (2, 2) => k2,
            _ => 0.0,
        });
        let ((mc, _, kc, nl), lam) = split_free((mm, d, k, vec![0])).unwrap();
        assert_eq!((mc.nrows(), nl), (2, vec![0]));
        assert_eq!(kc[(0, 1)], -100.0);
        let w = (k2 / m2).sqrt();
        let zeta = c2 / (2.0 * (k2 * m2).sqrt());
        let want = C64::new(-zeta * w, w * (1.0 - zeta * zeta).sqrt());
        assert_eq!(lam.len(), 2);
        for l in &lam {
            let w2 = if l.im > 0.0 { want } else { want.conj() };
            assert!((l - w2).norm() < 1e-12 * w, "{l} vs {w2}");
        }
    }

    /// A linear, time-invariant 4-DOF chain with gyroscopic coupling: its
    /// Hill matrix is block diagonal (each harmonic block gives the
    /// exponents shifted by ikω exactly), so the selected multipliers are
    /// e^{λT} of the state matrix's eigenvalues λ to round-off (1e-9
    /// relative) — by the Arnoldi path (called directly, companion
    /// dimension 168) and by the dense one alike.
    #[test]
    fn hill_selection_recovers_the_exponents_of_a_linear_system() {
        let n = 4;
        let masses = [1.0, 2.0, 1.5, 1.0];
        let springs = [1e4, 2e4, 1.5e4, 1e4];
        let mut k = Mat::<f64>::zeros(n, n);
        for (i, &s) in springs.iter().enumerate() {
            k[(i, i)] += s;
            if i + 1 < n {
                k[(i, i)] += springs[i + 1];
                k[(i, i + 1)] -= springs[i + 1];
                k[(i + 1, i)] -= springs[i + 1];
            }
        }
        let mm = Mat::<f64>::from_fn(n, n, |i, j| if i == j { masses[i] } else { 0.0 });
        let mut d = Mat::<f64>::from_fn(n, n, |i, j| 1e-4 * k[(i, j)] + 0.5 * mm[(i, j)]);
        for (a, b) in [(0, 1), (2, 3)] {
            d[(a, b)] += 3.0;
            d[(b, a)] -= 3.0;
        }
        let (h, omega) = (10, 60.0);
        let nc = 2 * h + 1;
        let x = hill_operator(&mm, &d, &k, (&[], &[], &[]), h, omega);
        // the state matrix's eigenvalues, the independent value
        let mut a = Mat::<f64>::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
            for j in 0..n {
                a[(n + i, j)] = -k[(i, j)] / masses[i];
                a[(n + i, n + j)] = -d[(i, j)] / masses[i];
            }
        }
        let t = std::f64::consts::TAU / omega;
        let exact: Vec<C64> = crate::linalg::dense::real_eigenvalues(&a)
            .unwrap()
            .into_iter()
            .map(|l| (l * t).exp())
            .collect();
        let band = 1e4 * omega / std::f64::consts::TAU;
        let (arnoldi, above) = partial(&x, n, nc, omega, band).expect("Arnoldi converges");
        assert_eq!(above, 0);
        let mut all = dense(&x, n, nc).unwrap();
        let (full, above) = select(&mut all, n, omega, band);
        assert_eq!(above, 0);
        for (what, mu) in [("Arnoldi", &arnoldi), ("dense", &full)] {
            assert_eq!(mu.len(), 2 * n, "{what}: {mu:?}");
            for e in &exact {
                let best = mu
                    .iter()
                    .map(|m| (m - e).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(best <= 1e-9 * e.norm(), "{what}: {e} missing from {mu:?}");
            }
        }
    }
}
