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
//! Q(σ)ᵀ at σ = λ(1 + 10⁻¹⁰): a dense complex LU, so this is for models of
//! up to a few thousand DOFs.

use crate::linalg::C64;
use crate::model::Model;
use crate::solve::modal;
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
}

impl FrequencySensitivity {
    /// (∂f_i/∂p_j)·p_j/f_i: the relative change of frequency i per
    /// relative change of field j.
    pub fn normalised(&self) -> Vec<Vec<f64>> {
        self.d
            .iter()
            .zip(&self.frequencies_hz)
            .map(|(row, f)| {
                row.iter()
                    .zip(&self.values)
                    .map(|(d, p)| d * p / f)
                    .collect()
            })
            .collect()
    }
}

/// The relative step of the matrices' central differences in a field
/// (its value times this, or this when the value is 0): round-off in the
/// entries ~10⁻¹⁶/10⁻⁶, truncation ~10⁻¹².
pub const FIELD_STEP: f64 = 1e-6;

/// The relative step of [`frequency_sensitivities_fd`]: the eigenvalues'
/// own error (~10⁻¹³) over it stays at 10⁻⁹, the truncation at ~10⁻⁸.
pub const FD_STEP: f64 = 1e-4;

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

/// Q(s) = s²M + sD + K at the spin `speed`, dense complex.
fn quadratic(m: &Mat<f64>, d: &Mat<f64>, k: &Mat<f64>, s: C64) -> Mat<C64> {
    let n = m.nrows();
    Mat::<C64>::from_fn(n, n, |i, j| s * s * m[(i, j)] + s * d[(i, j)] + k[(i, j)])
}

/// The left eigenvector y of λ (yᵀQ(λ) = 0): inverse iteration on Q(σ)ᵀ.
fn left_vector(m: &Mat<f64>, d: &Mat<f64>, k: &Mat<f64>, lambda: C64, x: &[C64]) -> Vec<C64> {
    let sigma = lambda * (1.0 + 1e-10);
    let q = quadratic(m, d, k, sigma);
    let lu = q.transpose().to_owned().partial_piv_lu();
    // start from the conjugate right vector (exact for symmetric M, D, K)
    let mut y = Mat::<C64>::from_fn(x.len(), 1, |i, _| x[i].conj());
    for _ in 0..2 {
        y = lu.solve(&y);
        let norm = (0..y.nrows())
            .map(|i| y[(i, 0)].norm_sqr())
            .sum::<f64>()
            .sqrt();
        for i in 0..y.nrows() {
            y[(i, 0)] /= norm;
        }
    }
    (0..y.nrows()).map(|i| y[(i, 0)]).collect()
}

/// yᵀ A x for a real A.
fn bilinear(y: &[C64], a: &Mat<f64>, x: &[C64]) -> C64 {
    let mut s = C64::new(0.0, 0.0);
    for i in 0..y.len() {
        let mut r = C64::new(0.0, 0.0);
        for j in 0..x.len() {
            r += x[j] * a[(i, j)];
        }
        s += y[i] * r;
    }
    s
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
    let (m, d, k) = (
        sys.m.to_dense(),
        sys.d_at(speed).to_dense(),
        sys.k_at(speed).to_dense(),
    );
    // the matrices' derivatives, one field at a time
    let derivs = params
        .iter()
        .zip(&values)
        .map(|(p, &(v, h))| {
            let (a, b) = (system_at(model, p, v + h)?, system_at(model, p, v - h)?);
            if a.n() != sys.n() || b.n() != sys.n() {
                return Err(SolveError::Argument {
                    name: p.clone(),
                    reason: "changing it changes the model's DOFs: no derivative".into(),
                });
            }
            let diff = |x: Mat<f64>, y: Mat<f64>| (x - y) * faer::Scale(1.0 / (2.0 * h));
            Ok((
                diff(a.m.to_dense(), b.m.to_dense()),
                diff(a.d_at(speed).to_dense(), b.d_at(speed).to_dense()),
                diff(a.k_at(speed).to_dense(), b.k_at(speed).to_dense()),
            ))
        })
        .collect::<Result<Vec<_>, SolveError>>()?;
    let mut rows = Vec::with_capacity(res.modes.len());
    for mode in &res.modes {
        let (l, x) = (mode.eigenvalue, &mode.shape);
        let y = left_vector(&m, &d, &k, l, x);
        // yᵀ ∂Q/∂λ x = yᵀ(2λM + D)x
        let denom = bilinear(&y, &m, x) * (2.0 * l) + bilinear(&y, &d, x);
        rows.push(
            derivs
                .iter()
                .map(|(dm, dd, dk)| {
                    let num = bilinear(&y, dm, x) * (l * l)
                        + bilinear(&y, dd, x) * l
                        + bilinear(&y, dk, x);
                    let dl = -num / denom;
                    (l.conj() * dl).re / (std::f64::consts::TAU * l.norm())
                })
                .collect(),
        );
    }
    Ok(FrequencySensitivity {
        speed,
        params: params.to_vec(),
        values: values.iter().map(|v| v.0).collect(),
        frequencies_hz: res.modes.iter().map(|m| m.natural_frequency_hz).collect(),
        d: rows,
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
    let mut cols = Vec::with_capacity(params.len());
    for (p, &(v, h)) in params.iter().zip(&values) {
        // a mode or two more on each side, for the ones that move past
        // the nominal count
        let up = modal::modes(&system_at(model, p, v + h)?, speed, n_modes + 2)?;
        let down = modal::modes(&system_at(model, p, v - h)?, speed, n_modes + 2)?;
        cols.push(
            res.modes
                .iter()
                .map(|mo| (follow(&up, &mo.shape) - follow(&down, &mo.shape)) / (2.0 * h))
                .collect::<Vec<f64>>(),
        );
    }
    Ok(FrequencySensitivity {
        speed,
        params: params.to_vec(),
        values: values.iter().map(|v| v.0).collect(),
        frequencies_hz: res.modes.iter().map(|m| m.natural_frequency_hz).collect(),
        d: (0..res.modes.len())
            .map(|i| cols.iter().map(|c| c[i]).collect())
            .collect(),
    })
}
