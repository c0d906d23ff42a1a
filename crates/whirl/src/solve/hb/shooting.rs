//! Periodic orbits by shooting: the model's own transient integration over
//! one period T, its monodromy matrix by central differences, Newton on
//! φ_T(x) − x = 0 from a harmonic-balance start, and the Floquet
//! multipliers of the orbit found.
//!
//! Shooting linearises the integrated equations, not the truncated
//! balance: it is the check of a harmonic-balance orbit and its stability
//! where the balance is least trusted — an impact orbit whose Hill matrix
//! is too large, or a grazing-rich orbit (paper 002's loose pedestal)
//! whose switching instants the truncated series places slightly off.
//! The integrator is the model's `[solver]` (DOPRI5 locates the elements'
//! switching instants as events), a fixed step set to divide T.

use super::{fourier, model_at, Evaluator, HbProblem};
use crate::linalg::C64;
use crate::solve::problem::TransientProblem;
use crate::system::System;
use crate::SolveError;

/// The most DOFs [`super::model_branch`] computes an orbit's multipliers
/// for by shooting (4n transient runs of one period and a dense 2n × 2n
/// eigenproblem: paper 001's 102 DOFs take ~2 s an orbit).
pub const SHOOT_MAX: usize = 400;

/// One period of the model at one λ: what [`Shooter::flow`] integrates.
pub struct Shooter {
    model: crate::model::Model,
    sys: System,
    period: f64,
    omega: f64,
}

/// An orbit [`Shooter::correct`] found.
#[derive(Debug, Clone)]
pub struct Shot {
    /// The state (u, v) at t = 0 of the periodic orbit, global DOF order.
    pub state: Vec<f64>,
    /// The Floquet multipliers, the largest modulus first.
    pub multipliers: Vec<C64>,
    /// Newton iterations (each 4n + 1 runs of one period).
    pub iterations: usize,
    /// The last ‖φ_T(x) − x‖, each component divided by its DOF's
    /// amplitude (its perturbation scale over 10⁻⁶).
    pub residual: f64,
}

impl Shooter {
    /// The model at `lambda` of `problem`'s parameter `path`, integrated
    /// from t = 0 to one base period T = 2π/ω.
    pub fn new(
        model: &crate::model::Model,
        problem: &HbProblem<'_>,
        path: &str,
        lambda: f64,
    ) -> Result<Shooter, SolveError> {
        let mut m = model_at(model, problem, path, lambda)?;
        let (_, omega) = problem.frequencies(lambda);
        let period = std::f64::consts::TAU / omega;
        if crate::model::path::get_number(&m, "solver.record_from").is_some() {
            m = crate::model::path::set_number(&m, "solver.record_from", 0.0)?;
        }
        m = crate::model::path::set_number(&m, "solver.t_end", period)?;
        // a fixed step divides the period (a fixed-step run ends on a whole
        // step: a period's remainder would shift the end state by up to h/2)
        if let Some(dt) = crate::model::path::get_number(&m, "solver.dt") {
            m = crate::model::path::set_number(&m, "solver.dt", period / (period / dt).ceil())?;
        }
        let sys = crate::build_system(&m)?;
        Ok(Shooter {
            model: m,
            sys,
            period,
            omega,
        })
    }

    /// [`Shooter::new`] at `lambda` with the HB orbit `z`'s state at t = 0
    /// and its perturbation scales ([`Shooter::hb_state`]).
    pub fn at_orbit(
        model: &crate::model::Model,
        problem: &HbProblem<'_>,
        path: &str,
        z: &[f64],
        lambda: f64,
    ) -> Result<(Shooter, Vec<f64>, Vec<f64>), SolveError> {
        let shooter = Shooter::new(model, problem, path, lambda)?;
        let (x, eps) = shooter.hb_state(problem, z, lambda)?;
        Ok((shooter, x, eps))
    }

    /// The DOFs n (the state has 2n components).
    pub fn n(&self) -> usize {
        self.sys.n()
    }

    /// The state (u, v) at t = 0 of the HB orbit `z` at `lambda`, and each
    /// component's perturbation scale: 10⁻⁶ of its DOF's amplitude (at
    /// least 10⁻³ of the largest), velocities ω times it.
    pub fn hb_state(
        &self,
        problem: &HbProblem<'_>,
        z: &[f64],
        lambda: f64,
    ) -> Result<(Vec<f64>, Vec<f64>), SolveError> {
        let n = self.n();
        let h = problem.settings.harmonics;
        let mut full = vec![0.0; n * (2 * h + 1)];
        Evaluator::new(problem).recover(z, lambda, &mut full)?;
        let (mut x, mut amp) = (vec![0.0; 2 * n], vec![0.0; n]);
        for d in 0..n {
            x[d] = full[d];
            amp[d] = full[d].abs();
            for k in 1..=h {
                let (a, b) = (
                    full[fourier::cos_index(k) * n + d],
                    full[(fourier::cos_index(k) + 1) * n + d],
                );
                x[d] += a;
                x[n + d] += k as f64 * self.omega * b;
                amp[d] += a.hypot(b);
            }
        }
        let top = amp.iter().fold(0.0f64, |a, x| a.max(*x));
        if !(top > 0.0 && top.is_finite()) {
            return Err(SolveError::Argument {
                name: "z".into(),
                reason: "the orbit has no motion to scale the perturbations by".into(),
            });
        }
        let eps = (0..2 * n)
            .map(|j| {
                let e = 1e-6 * amp[j % n].max(1e-3 * top);
                if j < n {
                    e
                } else {
                    self.omega * e
                }
            })
            .collect();
        Ok((x, eps))
    }

    /// A problem to run [`Shooter::flow`] with (one per worker, reused: a
    /// run starts afresh from its initial state).
    pub fn problem(&self) -> Result<TransientProblem, SolveError> {
        let mut tp = TransientProblem::from_model(&self.model, &self.sys)?;
        tp.probes.clear();
        Ok(tp)
    }

    /// The state φ_T(x) one period after x = (u, v) at t = 0.
    pub fn flow(&self, tp: &mut TransientProblem, x: &[f64]) -> Result<Vec<f64>, SolveError> {
        let n = self.n();
        tp.initial = Some((x[..n].to_vec(), x[n..].to_vec()));
        let mut sim = crate::solve::transient::Simulation::start_at(&self.sys, tp, 0.0)?;
        let status = sim.advance_to(self.period)?;
        if status != crate::solve::transient::RunStatus::Completed {
            return Err(SolveError::NoConvergence {
                what: "a shooting run over one period".into(),
                detail: format!("{status:?}"),
            });
        }
        let (_, u, v, _) = sim.state();
        Ok(u.into_iter().chain(v).collect())
    }

    /// The monodromy matrix ∂φ_T/∂x at `x` by central differences, column
    /// j perturbed by ±`eps[j]` (4n runs, in parallel).
    pub fn monodromy(&self, x: &[f64], eps: &[f64]) -> Result<faer::Mat<f64>, SolveError> {
        use rayon::prelude::*;
        let m = x.len();
        let cols: Vec<Vec<f64>> = (0..m)
            .into_par_iter()
            .map_init(
                || self.problem(),
                |tp, j| {
                    let tp = tp.as_mut().map_err(|e| e.clone())?;
                    let mut y = x.to_vec();
                    y[j] = x[j] + eps[j];
                    let p = self.flow(tp, &y)?;
                    y[j] = x[j] - eps[j];
                    let q = self.flow(tp, &y)?;
                    Ok(p.iter()
                        .zip(&q)
                        .map(|(a, b)| (a - b) / (2.0 * eps[j]))
                        .collect())
                },
            )
            .collect::<Result<_, SolveError>>()?;
        Ok(faer::Mat::<f64>::from_fn(m, m, |i, j| cols[j][i]))
    }

    /// Newton on φ_T(x) − x = 0 from `x`, the Jacobian the monodromy
    /// matrix less the identity, until the scaled residual is below `tol`
    /// (a fraction of each DOF's amplitude, [`Shot::residual`]) or `max_iterations` have been
    /// spent; the multipliers are those of the last monodromy matrix.
    pub fn correct(
        &self,
        mut x: Vec<f64>,
        eps: &[f64],
        tol: f64,
        max_iterations: usize,
    ) -> Result<Shot, SolveError> {
        let m = x.len();
        let mut tp = self.problem()?;
        let scaled = |r: &[f64]| {
            r.iter()
                .zip(eps)
                .map(|(r, e)| (r / e * 1e-6).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let residual_at = |tp: &mut TransientProblem, x: &[f64]| -> Result<_, SolveError> {
            let r: Vec<f64> = self
                .flow(tp, x)?
                .iter()
                .zip(x)
                .map(|(p, x)| p - x)
                .collect();
            let norm = scaled(&r);
            Ok((r, norm))
        };
        let (mut r, mut residual) = residual_at(&mut tp, &x)?;
        let mut iterations = 0;
        loop {
            let phi = self.monodromy(&x, eps)?;
            if residual <= tol || iterations == max_iterations {
                let mu = multipliers_of(&phi)?;
                if residual > tol {
                    return Err(SolveError::NoConvergence {
                        what: "the shooting Newton iteration".into(),
                        detail: format!(
                            "residual {residual:.3e} (scaled) after {iterations} iterations"
                        ),
                    });
                }
                return Ok(Shot {
                    state: x,
                    multipliers: mu,
                    iterations,
                    residual,
                });
            }
            // (Φ − I) dx = −r, row-major for the dense solve
            let mut a: Vec<f64> = (0..m * m)
                .map(|k| {
                    let (i, j) = (k / m, k % m);
                    phi[(i, j)] - if i == j { 1.0 } else { 0.0 }
                })
                .collect();
            let mut dx: Vec<f64> = r.iter().map(|r| -r).collect();
            if !crate::linalg::dense::dense_solve(&mut a, &mut dx, m) {
                return Err(SolveError::NoConvergence {
                    what: "the shooting Newton iteration".into(),
                    detail: "Φ − I is singular (a multiplier at 1)".into(),
                });
            }
            x.iter_mut().zip(&dx).for_each(|(x, d)| *x += d);
            (r, residual) = residual_at(&mut tp, &x)?;
            iterations += 1;
        }
    }
}

/// The Floquet multipliers (largest modulus first) of the HB orbit `z` at
/// `lambda` by shooting: the monodromy matrix of the model's own transient
/// integration over one period from the orbit's state at t = 0, by central
/// differences ([`Shooter::monodromy`]), without correcting the orbit.
pub fn shooting_multipliers(
    model: &crate::model::Model,
    problem: &HbProblem<'_>,
    path: &str,
    z: &[f64],
    lambda: f64,
) -> Result<Vec<C64>, SolveError> {
    let (shooter, x, eps) = Shooter::at_orbit(model, problem, path, z, lambda)?;
    multipliers_of(&shooter.monodromy(&x, &eps)?)
}

/// The Floquet multipliers of the flow's periodic orbit next to the HB
/// orbit `z` at `lambda`: shooting's Newton ([`Shooter::correct`]) from the
/// orbit's state at t = 0 to [`CORRECT_TOL`] of each DOF's amplitude (at most
/// [`CORRECT_ITERATIONS`]), the multipliers of its monodromy matrix there.
/// What a near-grazing orbit needs: the balance's truncation error there
/// (a shallow crossing placed off) changes the monodromy matrix at the
/// balance's state by O(1).
pub fn corrected_multipliers(
    model: &crate::model::Model,
    problem: &HbProblem<'_>,
    path: &str,
    z: &[f64],
    lambda: f64,
) -> Result<Vec<C64>, SolveError> {
    let (shooter, x, eps) = Shooter::at_orbit(model, problem, path, z, lambda)?;
    let shot = shooter.correct(x.clone(), &eps, CORRECT_TOL, CORRECT_ITERATIONS)?;
    // the flow's orbit found must be the balance's, not another one
    // nearby: every component within CORRECT_REACH of its DOF's amplitude
    let moved = shot
        .state
        .iter()
        .zip(&x)
        .zip(&eps)
        .map(|((s, x), e)| ((s - x) / e * 1e-6).abs())
        .fold(0.0f64, f64::max);
    if moved > CORRECT_REACH {
        return Err(SolveError::NoConvergence {
            what: "the shooting Newton iteration".into(),
            detail: format!(
                "it reached an orbit {moved:.2} of a DOF's amplitude away from the balance's: another orbit"
            ),
        });
    }
    Ok(shot.multipliers)
}

/// How far (a fraction of each DOF's amplitude) the flow's orbit
/// [`corrected_multipliers`] finds may lie from the balance's: on paper
/// 002's loose pedestal at H = 30 the two differ by up to 4.3 % (the
/// pedestal's velocity); a Newton that wanders off near grazing (14
/// iterations at 139.77 rad/s with the CLI's steps) lands 56 % away, on
/// another orbit (|μ| 2.56 against its neighbours' 0.945). Halving the
/// steps until the residual falls keeps that one but stalls at others:
/// the differences straddle crossings there.
pub const CORRECT_REACH: f64 = 0.2;

/// The residual [`corrected_multipliers`] corrects to, a fraction of each
/// DOF's amplitude: well below the perturbations of the differences
/// (10⁻⁶), above the integrator's round-off.
pub const CORRECT_TOL: f64 = 1e-9;

/// Newton iterations [`corrected_multipliers`] spends at the most.
pub const CORRECT_ITERATIONS: usize = 20;

/// The eigenvalues of a monodromy matrix, the largest modulus first.
fn multipliers_of(phi: &faer::Mat<f64>) -> Result<Vec<C64>, SolveError> {
    let mut mu =
        crate::linalg::dense::real_eigenvalues(phi).map_err(|_| SolveError::NoConvergence {
            what: "the monodromy matrix's eigenvalues".into(),
            detail: "shooting".into(),
        })?;
    mu.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    Ok(mu)
}
