//! Sensitivities of the natural frequencies to numeric model fields (by
//! their dotted paths, as in `whirl sweep`): ∂f_i/∂p_j, and normalised
//! (∂f_i/∂p_j)·p_j/f_i.
//!
//! Analytic in the eigenproblem: for a mode λ, x of the quadratic problem
//! Q(λ)x = (λ²M + λD + K)x = 0 (D = C + ΩG and K with its speed terms at
//! the spin Ω) with its left eigenvector y (yᵀQ(λ) = 0),
//!
//!   ∂λ/∂p = −yᵀ(λ²∂M + λ∂D + ∂K)x / yᵀ(2λM + D)x,
//!
//! and f = |λ|/2π gives ∂f/∂p = Re(λ̄ ∂λ/∂p)/(2π|λ|). The matrices'
//! derivatives ∂M, ∂D, ∂K are central differences of the assembled system
//! in the field (the model set at p ± h and assembled again — the element
//! matrices' derivatives without writing each element's by hand; exact
//! for a field the matrices are linear in, like a bearing stiffness, and
//! O(h²) otherwise): two assemblies a parameter against the two
//! eigenproblems a parameter of differencing the frequencies themselves
//! ([`frequency_sensitivities_fd`], the cross-check).
//!
//! The left eigenvector comes from two steps of inverse iteration on
//! Q(σ)ᵀ at σ = λ(1 + 10⁻¹⁰), a banded complex LU; the matrices and
//! their derivatives stay sparse (the bilinear forms cost their nonzeros),
//! so the cost is the modal solution's plus O(n b²) a mode.

use crate::linalg::banded::{BandedLu, Pencil};
use crate::linalg::sparse::Sparse;
use crate::linalg::C64;
use crate::model::Model;
use crate::solve::{campbell, modal};
use crate::SolveError;
use faer::linalg::solvers::Solve;
use faer::Mat;

/// Sensitivities of the lowest modes' natural frequencies at one speed.
#[derive(Debug, Clone)]
pub struct FrequencySensitivity {
    /// Spin speed, rad/s.
    pub speed: f64,
    /// The fields' dotted paths.
    pub params: Vec<String>,
    /// The fields' values in the model (their model-file units).
    pub values: Vec<f64>,
    /// The modes' natural frequencies |λ|/2π, Hz.
    pub frequencies_hz: Vec<f64>,
    /// ∂f_i/∂p_j, Hz per field unit: one row per mode.
    pub d: Vec<Vec<f64>>,
    /// Whether mode i is one of a repeated eigenvalue ([`REPEATED_TOL`]):
    /// then its row holds the derivatives for an increase of each field
    /// (the repeated frequencies split, so a decrease gives them in the
    /// other order), the lower frequency the lower derivative.
    pub repeated: Vec<bool>,
}

impl FrequencySensitivity {
    /// (∂f_i/∂p_j)·p_j/f_i: the relative change of frequency i per
    /// relative change of field j.
    pub fn normalised(&self) -> Vec<Vec<f64>> {
        normalise(&self.d, &self.values, self.frequencies_hz.iter().copied())
    }
}

/// Rows d_i scaled to (d_ij·p_j/q_i).
fn normalise(d: &[Vec<f64>], p: &[f64], q: impl Iterator<Item = f64>) -> Vec<Vec<f64>> {
    d.iter()
        .zip(q)
        .map(|(row, q)| row.iter().zip(p).map(|(d, p)| d * p / q).collect())
        .collect()
}

/// The relative step of the matrices' central differences in a field
/// (its value times this, or this when the value is 0): round-off in the
/// entries ~10⁻¹⁶/10⁻⁶, truncation ~10⁻¹².
pub const FIELD_STEP: f64 = 1e-6;

/// The relative step of [`frequency_sensitivities_fd`]: the eigenvalues'
/// own error (~10⁻¹³) over it stays at 10⁻⁹, the truncation at ~10⁻⁸.
pub const FD_STEP: f64 = 1e-4;

/// The relative step of the one-sided differences of a repeated
/// eigenvalue's members in [`frequency_sensitivities_fd`]: extrapolated
/// to O(h³), truncation ~10⁻⁹, round-off ~10 × 10⁻¹³/10⁻³ = 10⁻⁹.
pub const REPEATED_STEP: f64 = 1e-3;

/// The model with field `path` at `v`, assembled.
fn system_at(model: &Model, path: &str, v: f64) -> Result<crate::system::System, SolveError> {
    let m = crate::model::path::set_number(model, path, v)?;
    crate::build_system(&m)
}

/// Each field's value and its difference step h (`step` relative).
fn fields(model: &Model, params: &[String], step: f64) -> Result<Vec<(f64, f64)>, SolveError> {
    params
        .iter()
        .map(|p| {
            let v = crate::model::path::get_number(model, p).ok_or_else(|| SolveError::Argument {
                name: p.clone(),
                reason: "not a numeric field of the model (a dotted path as in whirl sweep, e.g. bearing[0].kyy)".into(),
            })?;
            let h = if v == 0.0 { step } else { step * v.abs() };
            Ok((v, h))
        })
        .collect()
}

/// Qᵀ(s) = s²Mᵀ + sDᵀ + Kᵀ at one spin as a banded pencil: what the left
/// vectors solve with.
struct Transposed {
    pencil: Pencil,
    lu: BandedLu<C64>,
    work: Vec<C64>,
}

impl Transposed {
    fn new([m, d, k]: &[Sparse; 3]) -> Transposed {
        let pencil = Pencil::new(&[&m.transpose(), &d.transpose(), &k.transpose()], &[]);
        let lu = BandedLu::new(&pencil.layout);
        Transposed {
            pencil,
            lu,
            work: vec![C64::new(0.0, 0.0); m.n],
        }
    }

    /// The left eigenvector y of λ (yᵀQ(λ) = 0): two steps of inverse
    /// iteration on Q(σ)ᵀ, σ = λ(1 + 10⁻¹⁰), from the conjugate right
    /// vector (exact for symmetric M, D, K). Banded: O(n b²).
    fn left_vector(&mut self, lambda: C64, x: &[C64]) -> Result<Vec<C64>, SolveError> {
        let sigma = lambda * (1.0 + 1e-10);
        let one = C64::new(1.0, 0.0);
        self.pencil.fill(&mut self.lu, &[sigma * sigma, sigma, one]);
        self.lu.factor().map_err(|_| SolveError::Singular {
            what: "the quadratic pencil next to an eigenvalue".into(),
            hint: "a mode's left vector could not be found".into(),
        })?;
        let mut y: Vec<C64> = x.iter().map(|v| v.conj()).collect();
        let lay = &self.pencil.layout;
        for _ in 0..2 {
            lay.to_solver(&y, &mut self.work);
            self.lu.solve_in_place(&mut self.work);
            lay.from_solver(&self.work, &mut y);
            let norm = y.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
            y.iter_mut().for_each(|v| *v /= norm);
        }
        Ok(y)
    }
}

/// yᵀ A x for a sparse real A: O(nonzeros).
fn bilinear(y: &[C64], a: &Sparse, x: &[C64]) -> C64 {
    a.entries
        .iter()
        .fold(C64::new(0.0, 0.0), |s, &(i, j, v)| s + y[i] * x[j] * v)
}

/// The model assembled at p ± h of each field (the matrices'
/// derivatives at any speed come from these pairs).
struct Perturbed {
    pairs: Vec<(crate::system::System, crate::system::System, f64)>,
}

impl Perturbed {
    fn new(
        model: &Model,
        sys: &crate::system::System,
        params: &[String],
        values: &[(f64, f64)],
    ) -> Result<Perturbed, SolveError> {
        let pairs = params
            .iter()
            .zip(values)
            .map(|(p, &(v, h))| {
                let (a, b) = (system_at(model, p, v + h)?, system_at(model, p, v - h)?);
                if a.n() != sys.n() || b.n() != sys.n() {
                    return Err(SolveError::Argument {
                        name: p.clone(),
                        reason: "changing it changes the model's DOFs: no derivative".into(),
                    });
                }
                Ok((a, b, h))
            })
            .collect::<Result<_, SolveError>>()?;
        Ok(Perturbed { pairs })
    }

    /// (∂M, ∂D, ∂K) of each field at the spin `speed`, sparse.
    fn at(&self, speed: f64) -> Vec<[Sparse; 3]> {
        self.pairs
            .iter()
            .map(|(a, b, h)| difference(&matrices(a, speed), &matrices(b, speed), *h))
            .collect()
    }
}

/// One eigenpair of Q(λ) = λ²M + λD + K with its left vector, ready to
/// give ∂λ for any (∂M, ∂D, ∂K).
struct Eigenpair<'a> {
    lambda: C64,
    x: &'a [C64],
    y: Vec<C64>,
    /// yᵀ(2λM + D)x.
    denom: C64,
}

impl<'a> Eigenpair<'a> {
    fn new(
        mdk: &[Sparse; 3],
        qt: &mut Transposed,
        lambda: C64,
        x: &'a [C64],
    ) -> Result<Eigenpair<'a>, SolveError> {
        let [m, d, _] = mdk;
        let y = qt.left_vector(lambda, x)?;
        let denom = bilinear(&y, m, x) * (2.0 * lambda) + bilinear(&y, d, x);
        Ok(Eigenpair {
            lambda,
            x,
            y,
            denom,
        })
    }

    /// ∂λ = −yᵀ(λ²∂M + λ∂D + ∂K)x / yᵀ(2λM + D)x.
    fn derivative(&self, [dm, dd, dk]: &[Sparse; 3]) -> C64 {
        let (l, y, x) = (self.lambda, &self.y, self.x);
        let num = bilinear(y, dm, x) * (l * l) + bilinear(y, dd, x) * l + bilinear(y, dk, x);
        -num / self.denom
    }
}

/// M, D(Ω), K(Ω).
fn matrices(sys: &crate::system::System, speed: f64) -> [Sparse; 3] {
    [sys.m.clone(), sys.d_at(speed), sys.k_at(speed)]
}

/// (a − b)/(2h), matrix by matrix.
fn difference(a: &[Sparse; 3], b: &[Sparse; 3], h: f64) -> [Sparse; 3] {
    let s = 1.0 / (2.0 * h);
    [0, 1, 2].map(|i| Sparse::combine(s, &a[i], -s, &b[i]))
}

/// The natural frequencies of the lowest `n_modes` modes of `model` at
/// `speed` (rad/s) and their sensitivities to the fields `params`, with
/// the eigenvalue derivatives in closed form (module docs).
pub fn frequency_sensitivities(
    model: &Model,
    params: &[String],
    speed: f64,
    n_modes: usize,
) -> Result<FrequencySensitivity, SolveError> {
    let sys = crate::build_system(model)?;
    let res = modal::modes(&sys, speed, n_modes)?;
    let values = fields(model, params, FIELD_STEP)?;
    let derivs = Perturbed::new(model, &sys, params, &values)?.at(speed);
    let mdk = matrices(&sys, speed);
    let mut qt = Transposed::new(&mdk);
    let nm = res.modes.len();
    let pairs: Vec<Eigenpair> = res
        .modes
        .iter()
        .map(|m| Eigenpair::new(&mdk, &mut qt, m.eigenvalue, &m.shape))
        .collect::<Result<_, _>>()?;
    let df = |l: C64, dl: C64| (l.conj() * dl).re / (std::f64::consts::TAU * l.norm());
    let mut rows = vec![vec![0.0; params.len()]; nm];
    let mut repeated = vec![false; nm];
    for c in clusters(&res.modes) {
        if let [i] = c[..] {
            for (j, dq) in derivs.iter().enumerate() {
                rows[i][j] = df(pairs[i].lambda, pairs[i].derivative(dq));
            }
            continue;
        }
        // a repeated eigenvalue: its derivatives are the eigenvalues of
        // the reduced problem −(YᵀBX)⁻¹(Yᵀ∂Q X), the directional ones for
        // an increase of the field (the pair splits: not differentiable)
        for (j, dq) in derivs.iter().enumerate() {
            let mut d = cluster_derivatives(&pairs, &c, &mdk, dq)
                .into_iter()
                .map(|dl| df(pairs[c[0]].lambda, dl))
                .collect::<Vec<f64>>();
            d.sort_by(f64::total_cmp);
            for (&i, v) in c.iter().zip(d) {
                rows[i][j] = v;
            }
        }
        for &i in &c {
            repeated[i] = true;
        }
    }
    Ok(FrequencySensitivity {
        speed,
        params: params.to_vec(),
        values: values.iter().map(|v| v.0).collect(),
        frequencies_hz: res.modes.iter().map(|m| m.natural_frequency_hz).collect(),
        d: rows,
        repeated,
    })
}

/// Modes whose eigenvalues agree to this relative distance count as one
/// repeated eigenvalue (an isotropic rotor at rest: each bending pair).
pub const REPEATED_TOL: f64 = 1e-8;

/// The modes grouped into repeated eigenvalues (single ones alone), in
/// order.
fn clusters(modes: &[modal::Mode]) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = Vec::new();
    for (i, m) in modes.iter().enumerate() {
        match out.last_mut() {
            Some(c)
                if (modes[c[0]].eigenvalue - m.eigenvalue).norm()
                    <= REPEATED_TOL * m.eigenvalue.norm() =>
            {
                c.push(i)
            }
            _ => out.push(vec![i]),
        }
    }
    out
}

/// The derivatives of a repeated eigenvalue (modes `c`, right vectors X,
/// left Y): the eigenvalues of −(Yᵀ(2λM + D)X)⁻¹ Yᵀ(λ²∂M + λ∂D + ∂K)X.
fn cluster_derivatives(
    pairs: &[Eigenpair],
    c: &[usize],
    [m, d, _]: &[Sparse; 3],
    [dm, dd, dk]: &[Sparse; 3],
) -> Vec<C64> {
    let r = c.len();
    let l = pairs[c[0]].lambda;
    let a = Mat::<C64>::from_fn(r, r, |i, j| {
        let (y, x) = (&pairs[c[i]].y, pairs[c[j]].x);
        bilinear(y, dm, x) * (l * l) + bilinear(y, dd, x) * l + bilinear(y, dk, x)
    });
    let b = Mat::<C64>::from_fn(r, r, |i, j| {
        let (y, x) = (&pairs[c[i]].y, pairs[c[j]].x);
        bilinear(y, m, x) * (2.0 * l) + bilinear(y, d, x)
    });
    let reduced = b.partial_piv_lu().solve(&a) * faer::Scale(C64::new(-1.0, 0.0));
    reduced
        .eigenvalues()
        .unwrap_or_else(|_| vec![C64::new(f64::NAN, f64::NAN); r])
}

/// Sensitivities of the critical speeds (where a mode's damped frequency
/// Im λ/2π meets `order` × the spin) found on a Campbell grid.
#[derive(Debug, Clone)]
pub struct CriticalSensitivity {
    /// The fields' dotted paths.
    pub params: Vec<String>,
    /// The fields' values.
    pub values: Vec<f64>,
    /// The critical speeds ([`campbell::Campbell::critical_speeds`]).
    pub critical: Vec<campbell::CriticalSpeed>,
    /// ∂Ω_c/∂p_j, rpm per field unit: one row per critical speed (NaN for
    /// a repeated one).
    pub d: Vec<Vec<f64>>,
    /// Whether the mode at the critical speed is one of a repeated
    /// frequency there (a rotor without gyroscopic splitting: forward and
    /// backward coincide): a field that breaks the symmetry splits the
    /// critical speed, which is then not differentiable, and its row is
    /// NaN.
    pub repeated: Vec<bool>,
}

impl CriticalSensitivity {
    /// (∂Ω_c/∂p_j)·p_j/Ω_c.
    pub fn normalised(&self) -> Vec<Vec<f64>> {
        normalise(
            &self.d,
            &self.values,
            self.critical.iter().map(|c| c.speed_rpm),
        )
    }
}

/// The mode at critical speed `c` (the damped frequency the Campbell
/// diagram found) and whether it is one of a repeated frequency there.
fn critical_mode(
    sys: &crate::system::System,
    c: &campbell::CriticalSpeed,
    n_modes: usize,
) -> Result<(modal::Mode, bool), SolveError> {
    let res = modal::modes(sys, crate::rpm_to_rad_s(c.speed_rpm), n_modes + 2)?;
    let mode = res
        .modes
        .iter()
        .min_by(|a, b| {
            (a.damped_frequency_hz - c.frequency_hz)
                .abs()
                .total_cmp(&(b.damped_frequency_hz - c.frequency_hz).abs())
        })
        .ok_or_else(|| SolveError::NoConvergence {
            what: "the mode at a critical speed".into(),
            detail: format!("{:.3} rpm", c.speed_rpm),
        })?;
    let twins = res
        .modes
        .iter()
        .filter(|m| {
            (m.eigenvalue - mode.eigenvalue).norm() <= REPEATED_TOL * mode.eigenvalue.norm()
        })
        .count();
    Ok((mode.clone(), twins > 1))
}

/// The critical speeds of `order` on the Campbell grid `speeds_rpm`
/// (`n_modes` tracked) and their sensitivities to the fields: at a
/// critical speed Ω_c, Im λ(Ω_c, p) = order·Ω_c, so
/// dΩ_c/dp = Im ∂λ/∂p / (order − Im ∂λ/∂Ω), both derivatives in closed
/// form (∂D/∂Ω and ∂K/∂Ω by central differences of D(Ω) and K(Ω), exact:
/// they are polynomials of degree ≤ 2 in Ω).
pub fn critical_speed_sensitivities(
    model: &Model,
    params: &[String],
    speeds_rpm: &[f64],
    n_modes: usize,
    order: f64,
) -> Result<CriticalSensitivity, SolveError> {
    let sys = crate::build_system(model)?;
    let cb = campbell::campbell(&sys, speeds_rpm, n_modes, order)?;
    let values = fields(model, params, FIELD_STEP)?;
    let perturbed = Perturbed::new(model, &sys, params, &values)?;
    let mut rows = Vec::with_capacity(cb.critical_speeds.len());
    let mut repeated = Vec::with_capacity(cb.critical_speeds.len());
    for c in &cb.critical_speeds {
        let w = crate::rpm_to_rad_s(c.speed_rpm);
        let (mode, twin) = critical_mode(&sys, c, n_modes)?;
        if twin {
            repeated.push(true);
            rows.push(vec![f64::NAN; params.len()]);
            continue;
        }
        repeated.push(false);
        let mdk = matrices(&sys, w);
        let e = Eigenpair::new(
            &mdk,
            &mut Transposed::new(&mdk),
            mode.eigenvalue,
            &mode.shape,
        )?;
        // ∂/∂Ω of (M, D, K): D linear, K quadratic in Ω
        let hw = 1e-3 * w.abs().max(1.0);
        let dq_dw = difference(&matrices(&sys, w + hw), &matrices(&sys, w - hw), hw);
        let slope = order - e.derivative(&dq_dw).im;
        rows.push(
            perturbed
                .at(w)
                .iter()
                .map(|dq| e.derivative(dq).im / slope * 60.0 / std::f64::consts::TAU)
                .collect(),
        );
    }
    Ok(CriticalSensitivity {
        params: params.to_vec(),
        values: values.iter().map(|v| v.0).collect(),
        critical: cb.critical_speeds,
        d: rows,
        repeated,
    })
}

/// [`critical_speed_sensitivities`] by central differences of the
/// critical speeds themselves (a Campbell diagram at p ± h of each field;
/// each critical speed matched by its branch and whirl).
pub fn critical_speed_sensitivities_fd(
    model: &Model,
    params: &[String],
    speeds_rpm: &[f64],
    n_modes: usize,
    order: f64,
) -> Result<CriticalSensitivity, SolveError> {
    let sys = crate::build_system(model)?;
    let cb = campbell::campbell(&sys, speeds_rpm, n_modes, order)?;
    let values = fields(model, params, FD_STEP)?;
    let repeated = cb
        .critical_speeds
        .iter()
        .map(|c| critical_mode(&sys, c, n_modes).map(|m| m.1))
        .collect::<Result<Vec<bool>, SolveError>>()?;
    let mut cols = Vec::with_capacity(params.len());
    for (p, &(v, h)) in params.iter().zip(&values) {
        let at = |x: f64| campbell::campbell(&system_at(model, p, x)?, speeds_rpm, n_modes, order);
        let (up, down) = (at(v + h)?, at(v - h)?);
        let find = |other: &campbell::Campbell, c: &campbell::CriticalSpeed| {
            other
                .critical_speeds
                .iter()
                .filter(|o| o.branch == c.branch && o.whirl == c.whirl)
                .min_by(|a, b| {
                    (a.speed_rpm - c.speed_rpm)
                        .abs()
                        .total_cmp(&(b.speed_rpm - c.speed_rpm).abs())
                })
                .map_or(f64::NAN, |o| o.speed_rpm)
        };
        cols.push(
            cb.critical_speeds
                .iter()
                .zip(&repeated)
                .map(|(c, r)| {
                    if *r {
                        f64::NAN
                    } else {
                        (find(&up, c) - find(&down, c)) / (2.0 * h)
                    }
                })
                .collect::<Vec<f64>>(),
        );
    }
    Ok(CriticalSensitivity {
        params: params.to_vec(),
        values: values.iter().map(|v| v.0).collect(),
        d: (0..cb.critical_speeds.len())
            .map(|i| cols.iter().map(|c| c[i]).collect())
            .collect(),
        repeated,
        critical: cb.critical_speeds,
    })
}

/// [`frequency_sensitivities`] by central differences of the frequencies
/// themselves (two modal solutions a field; each mode followed by its
/// shape, the largest MAC with the nominal one): the cross-check, and the
/// method for quantities with no closed form.
pub fn frequency_sensitivities_fd(
    model: &Model,
    params: &[String],
    speed: f64,
    n_modes: usize,
) -> Result<FrequencySensitivity, SolveError> {
    let sys = crate::build_system(model)?;
    let res = modal::modes(&sys, speed, n_modes)?;
    let values = fields(model, params, FD_STEP)?;
    let follow = |other: &modal::ModalResult, shape: &[C64]| -> f64 {
        other
            .modes
            .iter()
            .max_by(|a, b| modal::mac(&a.shape, shape).total_cmp(&modal::mac(&b.shape, shape)))
            .map_or(f64::NAN, |m| m.natural_frequency_hz)
    };
    let groups = clusters(&res.modes);
    // a repeated eigenvalue's members after an increase h: the perturbed
    // modes nearest its frequency, in order (a MAC cannot tell them apart)
    let split = |other: &modal::ModalResult, c: &[usize]| -> Vec<f64> {
        let f0 = res.modes[c[0]].natural_frequency_hz;
        let mut near: Vec<f64> = other.modes.iter().map(|m| m.natural_frequency_hz).collect();
        near.sort_by(|a, b| (a - f0).abs().total_cmp(&(b - f0).abs()));
        near.truncate(c.len());
        near.sort_by(f64::total_cmp);
        near
    };
    let mut cols = Vec::with_capacity(params.len());
    for (p, &(v, h)) in params.iter().zip(&values) {
        // a mode or two more on each side, for the ones that move past
        // the nominal count
        let at = |x: f64| modal::modes(&system_at(model, p, x)?, speed, n_modes + 2);
        let (up, down) = (at(v + h)?, at(v - h)?);
        let mut col: Vec<f64> = res
            .modes
            .iter()
            .map(|mo| (follow(&up, &mo.shape) - follow(&down, &mo.shape)) / (2.0 * h))
            .collect();
        // repeated: one-sided (the split is not differentiable), forward
        // differences D(g) at g = H/4, H/2, H (H = REPEATED_STEP of the
        // value) extrapolated twice (Richardson: (8D(H/4) − 6D(H/2) +
        // D(H))/3, error O(H³))
        if groups.iter().any(|c| c.len() > 1) {
            let hr = if v == 0.0 {
                REPEATED_STEP
            } else {
                REPEATED_STEP * v.abs()
            };
            let fwd = [at(v + 0.25 * hr)?, at(v + 0.5 * hr)?, at(v + hr)?];
            for c in groups.iter().filter(|c| c.len() > 1) {
                let f: Vec<Vec<f64>> = fwd.iter().map(|r| split(r, c)).collect();
                for (k, &i) in c.iter().enumerate() {
                    let f0 = res.modes[i].natural_frequency_hz;
                    let d = |j: usize, g: f64| (f[j][k] - f0) / g;
                    col[i] = (8.0 * d(0, 0.25 * hr) - 6.0 * d(1, 0.5 * hr) + d(2, hr)) / 3.0;
                }
            }
        }
        cols.push(col);
    }
    let mut repeated = vec![false; res.modes.len()];
    for c in groups.iter().filter(|c| c.len() > 1) {
        for &i in c {
            repeated[i] = true;
        }
    }
    Ok(FrequencySensitivity {
        speed,
        params: params.to_vec(),
        values: values.iter().map(|v| v.0).collect(),
        frequencies_hz: res.modes.iter().map(|m| m.natural_frequency_hz).collect(),
        d: (0..res.modes.len())
            .map(|i| cols.iter().map(|c| c[i]).collect())
            .collect(),
        repeated,
    })
}
