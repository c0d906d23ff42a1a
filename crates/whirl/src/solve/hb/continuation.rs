//! Pseudo-arclength continuation of the balance R(z, λ) = 0: tangent
//! predictor, corrector on the bordered system with the arclength
//! condition, step control by the corrector's iterations, through turning
//! points, from the start of a λ range to its end (either direction).
//!
//! Each corrector iterate is evaluated once — the residual, its Jacobian
//! and ∂R/∂λ — the line search's trial being the next iteration's
//! linearisation. (Tried on the ring's 200-point branch and not kept: a
//! chord corrector on the last point's bordered matrix, ~5 iterations a
//! point at the 1e-10 tolerance and Newton's for a quarter of the points,
//! 9 % fewer instructions than Newton; Newton with ∂R/∂λ frozen from the
//! last point or from the predictor, 3.1 iterations a point against 2.4,
//! no gain.)
//!
//! The unknowns are scaled, ẑ = z/z_s and λ̂ = λ/λ_s (z_s the largest
//! coefficient of the start, λ_s the range's length), so that a step of
//! arclength s moves the point by about s of the range. ∂R/∂λ is a central
//! difference (λ enters the linear part, the loads and the elements'
//! spin). All buffers are allocated before the first point: no allocation
//! inside the corrector's Newton loop.

use super::bifurcation as bif;
pub use super::bifurcation::{Bifurcation, BifurcationKind};
use super::stability::{self, Floquet};
use super::{Evaluator, HbProblem};
use crate::linalg::dense::dense_solve;
use crate::linalg::C64;
use crate::SolveError;
use serde::Serialize;

/// Settings of a continuation.
#[derive(Debug, Clone, PartialEq)]
pub struct ContinuationSettings {
    /// λ at the start and the end of the range, rad/s.
    pub range: (f64, f64),
    /// At most this many points.
    pub max_points: usize,
    /// First, smallest and largest step, in scaled arclength (1 ≈ the range).
    pub step: (f64, f64, f64),
    /// Residual tolerance relative to the balance's scale.
    pub tol: f64,
    /// Newton iterations per point at the most.
    pub max_iter: usize,
    /// Floquet multipliers of every point.
    pub stability: bool,
    /// How they are computed (the monodromy matrix where it is the
    /// cheaper, Hill's method otherwise; [`stability::Method`]).
    pub stability_method: stability::Method,
    /// The coefficients at the nonlinear DOFs the first point's Newton
    /// starts from (None: the linear response); e.g. a transient run's last
    /// period ([`super::transient_start`]), to start on another of
    /// coexisting orbits or on a period-ν one.
    pub start: Option<Vec<f64>>,
    /// λ values where each passage of the branch is also solved exactly
    /// (from the coefficients interpolated between the two points around
    /// it): the orbits asked for at chosen parameter values.
    pub at: Vec<f64>,
}

impl ContinuationSettings {
    /// Defaults over `range` (rad/s): 2000 points at the most, steps
    /// 0.01 (1e-7 … 0.2), tolerance 1e-10, 25 iterations, stability on.
    pub fn new(range: (f64, f64)) -> Self {
        ContinuationSettings {
            range,
            max_points: 2000,
            step: (0.01, 1e-7, 0.2),
            tol: 1e-10,
            max_iter: 25,
            stability: true,
            stability_method: stability::Method::Auto,
            start: None,
            at: Vec::new(),
        }
    }
}

/// One converged point of a branch.
#[derive(Debug, Clone, Serialize)]
pub struct BranchPoint {
    /// λ, rad/s.
    pub lambda: f64,
    /// Coefficients at the nonlinear DOFs (coefficient-major).
    pub z: Vec<f64>,
    /// Arclength from the start (scaled).
    pub arclength: f64,
    /// Newton iterations of the corrector.
    pub iterations: usize,
    /// The converged residual relative to the balance's scale.
    pub residual: f64,
    /// dλ/ds of the unit tangent (scaled): its sign changes at a fold.
    pub tangent_lambda: f64,
    /// Floquet multipliers (empty when not computed).
    #[serde(skip)]
    pub multipliers: Vec<C64>,
    /// Whether every multiplier is inside the unit circle (None: not computed).
    pub stable: Option<bool>,
}

impl BranchPoint {
    /// The largest |multiplier| (NaN when not computed).
    pub fn max_multiplier(&self) -> f64 {
        self.multipliers
            .iter()
            .map(|m| m.norm())
            .fold(f64::NAN, f64::max)
    }
}

/// Why a branch ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// It reached the end of the range (or left it at the start).
    RangeEnd,
    /// The step fell below the smallest: a point did not converge.
    StepFloor,
    /// The point budget was used.
    PointBudget,
    /// An evaluation failed past the first point (a singular dynamic
    /// stiffness, a field value the model refuses): the diagnosis says
    /// which; the points before it are kept.
    Failed,
}

impl Stop {
    /// The name used in outputs: range_end, step_floor, point_budget,
    /// failed.
    pub fn as_str(self) -> &'static str {
        match self {
            Stop::RangeEnd => "range_end",
            Stop::StepFloor => "step_floor",
            Stop::PointBudget => "point_budget",
            Stop::Failed => "failed",
        }
    }

    /// Whether the branch stopped before its range's end for want of a
    /// converged point (step floor or a failed evaluation).
    pub fn is_failure(self) -> bool {
        matches!(self, Stop::StepFloor | Stop::Failed)
    }
}

/// A computed branch.
#[derive(Debug, Clone, Serialize)]
pub struct Branch {
    /// Converged points in arclength order.
    pub points: Vec<BranchPoint>,
    /// Located bifurcations.
    pub bifurcations: Vec<Bifurcation>,
    /// Why it ended.
    pub stop: Stop,
    /// What failed, when it ended at the step floor.
    pub diagnosis: Option<String>,
    /// Newton iterations of all corrections.
    pub newton_iterations: usize,
    /// Scales (z_s, λ_s).
    pub scales: (f64, f64),
    /// What was not computed and why (stability of a large model).
    pub notes: Vec<String>,
    /// Multiplier computations (the points', and those locating the
    /// bifurcations) by each method.
    pub stability_by: StabilityBy,
    /// The points solved at [`ContinuationSettings::at`], per requested
    /// value in order, then along the branch.
    pub at: Vec<AtPoint>,
}

/// How many multiplier computations each method made.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct StabilityBy {
    /// The monodromy matrix of the balance's linearisation.
    pub monodromy: usize,
    /// Hill's method.
    pub hill: usize,
    /// Shooting with the model's own integrator ([`Continuer::with_shooting`]).
    pub shooting: usize,
}

/// Multipliers from outside the balance: (z, λ) → the Floquet multipliers
/// of the orbit, e.g. by shooting ([`super::shooting`]).
pub type MultiplierSource<'p> = Box<dyn FnMut(&[f64], f64) -> Result<Vec<C64>, SolveError> + 'p>;

/// A point solved exactly at a requested λ where the branch passes it.
#[derive(Debug, Clone, Serialize)]
pub struct AtPoint {
    /// The requested λ.
    pub requested: f64,
    /// The branch point nearest to it on this passage.
    pub near: usize,
    /// The converged point (its tangent's dλ/ds the nearest point's).
    pub point: BranchPoint,
}

/// The corrector's work buffers (allocated once).
struct Work {
    nz: usize,
    r: Vec<f64>,
    rp: Vec<f64>,
    rl: Vec<f64>,
    jac: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    y: Vec<f64>,
    pred: Vec<f64>,
    /// e_λ, the arclength row of a fixed-λ solve.
    e: Vec<f64>,
}

/// The continuation's state: the evaluator, the scales and buffers.
pub struct Continuer<'p, 'a> {
    /// The residual's evaluator.
    pub ev: Evaluator<'p, 'a>,
    set: ContinuationSettings,
    zs: f64,
    ls: f64,
    w: Work,
    iterations: usize,
    floquet: Option<Floquet>,
    /// Multipliers by another method, used before the Floquet ones.
    shoot: Option<MultiplierSource<'p>>,
    /// Shooting computations done and failed.
    shot: (usize, usize),
    notes: Vec<String>,
    last_residual: f64,
}

/// The residual (relative to the balance's scale) a point whose Newton
/// update has reached round-off is accepted at (see `correct`).
pub const STALL_TOL: f64 = 1e-6;

impl<'p, 'a> Continuer<'p, 'a> {
    /// Ready to continue `problem` with `set`.
    pub fn new(problem: &'p HbProblem<'a>, set: ContinuationSettings) -> Result<Self, SolveError> {
        let (l0, l1) = set.range;
        if !(l0.is_finite() && l1.is_finite()) || l0 == l1 {
            return Err(SolveError::Argument {
                name: "range".into(),
                reason: format!("needs two different finite ends, got {l0}…{l1}"),
            });
        }
        if l0.min(l1) <= 0.0 && !matches!(problem.parameter, super::Parameter::Field { .. }) {
            return Err(SolveError::Argument {
                name: "range".into(),
                reason: "the base frequency must stay above zero: a periodic orbit needs a period"
                    .into(),
            });
        }
        let nz = problem.unknowns();
        let (floquet, notes) = match set.stability.then(|| Floquet::new(problem)) {
            Some(Ok(mut f)) => {
                f.method = set.stability_method;
                (Some(f), Vec::new())
            }
            Some(Err(why)) => (None, vec![why]),
            None => (None, Vec::new()),
        };
        let v = |k: usize| vec![0.0; k];
        Ok(Continuer {
            ev: Evaluator::new(problem),
            zs: 1.0,
            ls: (l1 - l0).abs(),
            w: Work {
                nz,
                r: v(nz),
                rp: v(nz),
                rl: v(nz),
                jac: v(nz * nz),
                a: v((nz + 1) * (nz + 1)),
                b: v(nz + 1),
                y: v(nz + 1),
                pred: v(nz + 1),
                e: v(nz + 1),
            },
            set,
            iterations: 0,
            floquet,
            shoot: None,
            shot: (0, 0),
            notes,
            last_residual: 0.0,
        })
    }

    /// R, ∂R/∂z and ∂R/∂λ at (z, λ) = w.y (unscaled) into w.r, w.jac,
    /// w.rl; returns ‖R‖∞ relative to the balance's scale (∞ when not
    /// finite). The evaluation at λ comes last: the evaluator's state (the
    /// structure, the elements' Jacobian harmonics) is the point's, for its
    /// multipliers.
    fn linearise(&mut self) -> Result<f64, SolveError> {
        let analytic = self.ev.closed_form_lambda();
        if !analytic {
            self.lambda_column()?;
        }
        let w = &mut self.w;
        let nz = w.nz;
        self.ev
            .residual(&w.y[..nz], w.y[nz], &mut w.r, Some(&mut w.jac))?;
        if analytic {
            self.ev
                .lambda_column(&w.y[..nz], w.y[nz], 1e-6 * self.ls, &mut w.rl);
        }
        let scale = self.ev.scale().max(f64::MIN_POSITIVE);
        let rn = w.r.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        Ok(if rn.is_finite() {
            rn / scale
        } else {
            f64::INFINITY
        })
    }

    /// ∂R/∂λ at w.y into w.rl for a model field (the speed and a
    /// frequency have it in closed form, [`Evaluator::lambda_column`]), by
    /// central differences: a forward
    /// difference (one condensation less) broke the corrector at a fold of
    /// the ring's clearance branch, where the bordered matrix is regular
    /// only through this column (tests/cli/branch.rs
    /// field_branch_in_the_clearance).
    fn lambda_column(&mut self) -> Result<(), SolveError> {
        let w = &mut self.w;
        let nz = w.nz;
        let (z, lambda) = (&w.y[..nz], w.y[nz]);
        let d = 1e-6 * self.ls;
        self.ev.residual(z, lambda + d, &mut w.rp, None)?;
        self.ev.residual(z, lambda - d, &mut w.rl, None)?;
        for (p, m) in w.rl.iter_mut().zip(&w.rp) {
            *p = (m - *p) / (2.0 * d);
        }
        Ok(())
    }

    /// The bordered matrix [J z_s, R_λ λ_s; rowᵀ] into w.a.
    fn bordered(&mut self, row: &[f64]) {
        let w = &mut self.w;
        let nz = w.nz;
        let k = nz + 1;
        for i in 0..nz {
            for j in 0..nz {
                w.a[i * k + j] = w.jac[i * nz + j] * self.zs;
            }
            w.a[i * k + nz] = w.rl[i] * self.ls;
        }
        w.a[nz * k..nz * k + k].copy_from_slice(row);
    }

    /// Newton from w.y on R = 0 and t̂ᵀ(ŷ − ŷ_pred) = 0 (`t` scaled; with
    /// t = e_λ the λ of the predictor is kept). Each iterate is evaluated
    /// once, with its Jacobian and ∂R/∂λ: the line search's trial is the
    /// next iteration's linearisation. Returns the iterations, or None
    /// when it does not converge.
    fn correct(&mut self, t: &[f64]) -> Result<Option<usize>, SolveError> {
        let nz = self.w.nz;
        let mut step = f64::INFINITY;
        // a singular linear part at a trial λ: no point here
        macro_rules! eval {
            () => {
                match self.linearise() {
                    Ok(r) => r,
                    Err(SolveError::Singular { .. }) => f64::INFINITY,
                    Err(e) => return Err(e),
                }
            };
        }
        let mut rel = eval!();
        for it in 0..=self.set.max_iter {
            if !rel.is_finite() {
                return Ok(None);
            }
            // converged: the residual at the tolerance, or — a force with a
            // jump (a damping that switches with the side of a gap), whose
            // Jacobian misses the jump's contribution and whose Newton then
            // stalls above it — the update at round-off of the scaled
            // unknowns with the residual at STALL_TOL
            if rel <= self.set.tol || (step <= 1e-12 && rel <= STALL_TOL) {
                self.iterations += it;
                self.last_residual = rel;
                return Ok(Some(it));
            }
            if it == self.set.max_iter {
                break;
            }
            self.bordered(t);
            let w = &mut self.w;
            let mut arc = 0.0;
            for (i, ((ti, y), p)) in t.iter().zip(&w.y).zip(&w.pred).enumerate() {
                let s = if i < nz { self.zs } else { self.ls };
                arc += ti * (y - p) / s;
            }
            for i in 0..nz {
                w.b[i] = -w.r[i];
            }
            w.b[nz] = -arc;
            if !dense_solve(&mut w.a, &mut w.b, nz + 1) {
                return Ok(None);
            }
            // the update, halved while the residual grows (a force with a
            // jump: a sample switching sides of a gap between iterations
            // makes the full Newton step cycle)
            let mut alpha = 1.0;
            loop {
                let w = &mut self.w;
                for i in 0..=nz {
                    let s = if i < nz { self.zs } else { self.ls };
                    w.y[i] += alpha * w.b[i] * s;
                }
                let trial = eval!();
                if it == 0 || trial < rel {
                    rel = trial;
                    break;
                }
                let w = &mut self.w;
                for i in 0..=nz {
                    let s = if i < nz { self.zs } else { self.ls };
                    w.y[i] -= alpha * w.b[i] * s;
                }
                alpha *= 0.5;
                if alpha < 1.0 / 256.0 {
                    // no descent along the update: stalled where the
                    // sampled force jumps; accepted at STALL_TOL, with
                    // the linearisation at this (unchanged) point
                    if rel <= STALL_TOL {
                        self.iterations += it;
                        self.last_residual = rel;
                        self.linearise()?;
                        return Ok(Some(it));
                    }
                    return Ok(None);
                }
            }
            step = alpha * self.w.b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        }
        Ok(None)
    }

    /// The unit tangent (scaled) at the converged w.y, oriented along
    /// `prev` (the previous tangent), into `t`.
    fn tangent(&mut self, prev: &[f64], t: &mut [f64]) -> bool {
        let nz = self.w.nz;
        self.bordered(prev);
        let w = &mut self.w;
        w.b.fill(0.0);
        w.b[nz] = 1.0;
        if !dense_solve(&mut w.a, &mut w.b, nz + 1) {
            return false;
        }
        let norm = w.b.iter().map(|x| x * x).sum::<f64>().sqrt();
        let dot: f64 = w.b.iter().zip(prev).map(|(a, b)| a * b).sum();
        let s = if dot < 0.0 { -1.0 } else { 1.0 } / norm;
        for (o, b) in t.iter_mut().zip(&w.b) {
            *o = s * b;
        }
        norm.is_finite()
    }

    /// The point at w.y with its tangent and (when asked) multipliers.
    fn point(
        &mut self,
        arclength: f64,
        iterations: usize,
        t: &[f64],
    ) -> Result<BranchPoint, SolveError> {
        let nz = self.w.nz;
        let (z, lambda) = (self.w.y[..nz].to_vec(), self.w.y[nz]);
        let multipliers = self.multipliers(&z, lambda)?;
        let computed = !multipliers.is_empty();
        let stable = computed.then(|| {
            multipliers
                .iter()
                .all(|m| m.norm() <= 1.0 + stability::UNIT_TOL)
        });
        Ok(BranchPoint {
            lambda,
            z,
            arclength,
            iterations,
            residual: self.last_residual,
            tangent_lambda: t[nz],
            multipliers,
            stable,
        })
    }

    /// The Floquet multipliers of the point (z, λ) just corrected: from
    /// [`with_shooting`](Self::with_shooting)'s source where set (none
    /// where it fails: it is set where the balance's are not trusted), else
    /// by the balance's linearisation (the evaluator's last, the point's);
    /// none when stability is off.
    fn multipliers(&mut self, z: &[f64], lambda: f64) -> Result<Vec<C64>, SolveError> {
        if let Some(shoot) = self.shoot.as_mut() {
            return Ok(match shoot(z, lambda) {
                Ok(mu) => {
                    self.shot.0 += 1;
                    mu
                }
                Err(e) => {
                    if self.shot.1 == 0 {
                        self.notes.push(format!(
                            "shooting failed at λ = {lambda:.6e} ({e}): no multipliers there"
                        ));
                    }
                    self.shot.1 += 1;
                    Vec::new()
                }
            });
        }
        match self.floquet.as_mut() {
            Some(f) => f.multipliers(&self.ev, lambda),
            None => Ok(Vec::new()),
        }
    }

    /// Take every point's multipliers from `source` (e.g. shooting with
    /// the model's own integrator, [`super::shooting`]) rather than the
    /// balance's linearisation; where it fails, none.
    pub fn with_shooting(mut self, source: MultiplierSource<'p>) -> Self {
        self.shoot = Some(source);
        self
    }

    /// The periodic solution at a fixed λ (rad/s) by Newton from the
    /// linear response there: the iterations, or None when it does not
    /// converge. The coefficients are then [`state`](Self::state). No
    /// allocation (the buffers are the continuation's).
    pub fn solve_at(&mut self, lambda: f64) -> Result<Option<usize>, SolveError> {
        let nz = self.w.nz;
        let Work { y, pred, e, .. } = &mut self.w;
        self.ev.linear_start(lambda, &mut y[..nz])?;
        y[nz] = lambda;
        pred.copy_from_slice(y);
        e.fill(0.0);
        e[nz] = 1.0;
        let t = std::mem::take(&mut self.w.e);
        let r = self.correct(&t);
        self.w.e = t;
        r
    }

    /// The current unknowns (z, λ) of the corrector.
    pub fn state(&self) -> &[f64] {
        &self.w.y
    }

    /// Continue from the linear response at the range's start.
    pub fn run(mut self) -> Result<Branch, SolveError> {
        let nz = self.w.nz;
        let (l0, l1) = self.set.range;
        let dir = (l1 - l0).signum();
        let mut z0 = vec![0.0; nz];
        let from = match self.set.start.as_ref() {
            Some(given) if given.len() == nz => {
                z0.copy_from_slice(given);
                "from the given start"
            }
            Some(given) => {
                return Err(SolveError::Argument {
                    name: "start".into(),
                    reason: format!(
                        "{} coefficients given, the balance has {nz} unknowns",
                        given.len()
                    ),
                })
            }
            None => {
                self.ev.linear_start(l0, &mut z0)?;
                "from the linear response"
            }
        };
        self.zs = z0.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-12);
        self.w.y[..nz].copy_from_slice(&z0);
        self.w.y[nz] = l0;
        self.w.pred.copy_from_slice(&self.w.y);
        // the first point at λ₀ (the arclength row is e_λ)
        let mut t = vec![0.0; nz + 1];
        t[nz] = dir;
        let first = self.correct(&t)?.ok_or_else(|| SolveError::NoConvergence {
            what: format!(
                "harmonic balance at the start λ = {l0:.6e} {}",
                self.ev.problem.unit()
            ),
            detail: format!("{from}; try more harmonics or a start away from a resonance"),
        })?;
        let mut tn = vec![0.0; nz + 1];
        let e = t.clone();
        if !self.tangent(&e, &mut tn) {
            return Err(SolveError::Singular {
                what: "the continuation's bordered Jacobian at the start".into(),
                hint: "a bifurcation at the start point".into(),
            });
        }
        t.copy_from_slice(&tn);
        let mut points = vec![self.point(0.0, first, &t)?];
        let mut bifurcations = Vec::new();
        let (mut s, s_min, s_max) = self.set.step;
        let mut stop = Stop::PointBudget;
        let mut diagnosis = None;
        let mut y_prev = self.w.y.clone();
        while points.len() < self.set.max_points {
            // predictor
            for i in 0..=nz {
                let sc = if i < nz { self.zs } else { self.ls };
                self.w.pred[i] = y_prev[i] + s * t[i] * sc;
            }
            let beyond = (self.w.pred[nz] - l1) * dir > 0.0;
            let before = (self.w.pred[nz] - l0) * dir < 0.0;
            self.w.y.copy_from_slice(&self.w.pred);
            let mut fixed = vec![0.0; 0];
            let row: &[f64] = if beyond || before {
                // land on the range's end
                self.w.pred[nz] = if beyond { l1 } else { l0 };
                self.w.y[nz] = self.w.pred[nz];
                fixed.resize(nz + 1, 0.0);
                fixed[nz] = 1.0;
                &fixed
            } else {
                &t
            };
            let row = row.to_vec();
            let mut landed = beyond || before;
            // an evaluation that fails past the first point stops the
            // branch there, keeping what converged
            macro_rules! or_stop {
                ($e:expr) => {
                    match $e {
                        Ok(v) => v,
                        Err(e) => {
                            diagnosis = Some(format!(
                                "beyond λ = {:.6e} {}: {e}",
                                y_prev[nz],
                                self.ev.problem.unit()
                            ));
                            stop = Stop::Failed;
                            break;
                        }
                    }
                };
            }
            let mut result = or_stop!(self.correct(&row));
            if let (Some(_), false) = (result, landed) {
                // a corrected point past an end of the range: land on it
                let lam = self.w.y[nz];
                let past = (lam - l1) * dir > 0.0;
                if past || (lam - l0) * dir < 0.0 {
                    let bound = if past { l1 } else { l0 };
                    self.w.pred.copy_from_slice(&self.w.y);
                    (self.w.pred[nz], self.w.y[nz]) = (bound, bound);
                    let mut e = vec![0.0; nz + 1];
                    e[nz] = 1.0;
                    result = or_stop!(self.correct(&e));
                    landed = true;
                }
            }
            match result {
                Some(it) => {
                    if !self.tangent(&t, &mut tn) {
                        diagnosis = Some(format!(
                            "singular bordered Jacobian at λ = {:.6e} {}",
                            self.w.y[nz],
                            self.ev.problem.unit()
                        ));
                        stop = Stop::StepFloor;
                        break;
                    }
                    // a tangent turned by more than ~45°: the step jumped
                    // (across a fold onto the branch behind, or to another
                    // one); again with half the step, unless at a kink (a
                    // contact closing) that no step resolves
                    let cos: f64 = tn.iter().zip(&t).map(|(a, b)| a * b).sum();
                    // ... or the corrector went further than the step from
                    // the predictor (onto another part of the branch)
                    let moved = (0..=nz)
                        .map(|i| {
                            let sc = if i < nz { self.zs } else { self.ls };
                            ((self.w.y[i] - self.w.pred[i]) / sc).powi(2)
                        })
                        .sum::<f64>()
                        .sqrt();
                    if (cos < 0.7 || moved > s) && !landed && s > 64.0 * s_min {
                        s *= 0.5;
                        continue;
                    }
                    let arc = points.last().map_or(0.0, |p| p.arclength) + s;
                    let p = or_stop!(self.point(arc, it, &tn));
                    let i = points.len() - 1;
                    let prev_t = t.clone();
                    t.copy_from_slice(&tn);
                    let yp = std::mem::replace(&mut y_prev, self.w.y.clone());
                    let located = self.detect(&points[i], &p, (&yp, &prev_t), s, i);
                    if let Some(b) = or_stop!(located) {
                        bifurcations.push(b);
                    }
                    // restore the state at the new point after the location
                    self.w.y.copy_from_slice(&y_prev);
                    points.push(p);
                    self.rescale(&mut t);
                    if landed {
                        stop = Stop::RangeEnd;
                        break;
                    }
                    s = if it <= 3 {
                        (1.5 * s).min(s_max)
                    } else if it >= 8 {
                        0.6 * s
                    } else {
                        s
                    };
                }
                None => {
                    s *= 0.5;
                    if s < s_min {
                        stop = Stop::StepFloor;
                        diagnosis = Some(format!(
                            "no convergence of the corrector beyond λ = {:.6e} {} with the step at its floor {s_min:e}",
                            y_prev[nz],
                            self.ev.problem.unit()
                        ));
                        break;
                    }
                }
            }
        }
        let at = self.passages(&points)?;
        Ok(Branch {
            at,
            points,
            bifurcations,
            stop,
            diagnosis,
            newton_iterations: self.iterations,
            scales: (self.zs, self.ls),
            stability_by: StabilityBy {
                monodromy: self.floquet.as_ref().map_or(0, |f| f.by.0),
                hill: self.floquet.as_ref().map_or(0, |f| f.by.1),
                shooting: self.shot.0,
            },
            notes: {
                let mut notes = self.notes;
                if self.shot.1 > 0 {
                    notes.push(format!(
                        "shooting failed at {} point(s), which have no multipliers",
                        self.shot.1
                    ));
                }
                if let Some(f) = self.floquet.as_ref().filter(|f| f.too_large > 0) {
                    notes.push(format!(
                        "Hill's matrix of {} unknowns (after the reduction onto the nonlinear DOFs and the modes in the band) exceeds {}: those points have no stability",
                        f.too_large,
                        stability::HILL_MAX
                    ));
                }
                if let Some(f) = self.floquet.as_ref().filter(|f| f.above_band > 0) {
                    notes.push(format!(
                        "{} Floquet exponent(s) per point too large to resolve (|λ|·T > 1e4: stiff or quasi-static modes of the nonlinear DOFs) are left out of the stability (the structure is linear there)",
                        f.above_band
                    ));
                }
                notes
            },
        })
    }

    /// Every passage of the branch through each of the requested λ
    /// ([`ContinuationSettings::at`]) solved there at fixed λ from the
    /// coefficients interpolated between the points on either side; a
    /// passage whose Newton does not converge gets a note instead.
    fn passages(&mut self, points: &[BranchPoint]) -> Result<Vec<AtPoint>, SolveError> {
        let nz = self.w.nz;
        let mut out = Vec::new();
        let mut t = vec![0.0; nz + 1];
        for l in std::mem::take(&mut self.set.at) {
            for i in 0..points.len().saturating_sub(1) {
                let (a, b) = (&points[i], &points[i + 1]);
                let (da, db) = (a.lambda - l, b.lambda - l);
                // each crossing once: (a, b] or a point exactly on it at the start
                if !(da * db < 0.0 || db == 0.0 || (i == 0 && da == 0.0)) {
                    continue;
                }
                let f = if a.lambda == b.lambda {
                    0.0
                } else {
                    (l - a.lambda) / (b.lambda - a.lambda)
                };
                let near = if f <= 0.5 { i } else { i + 1 };
                for (y, (za, zb)) in self.w.y.iter_mut().zip(a.z.iter().zip(&b.z)) {
                    *y = za + f * (zb - za);
                }
                self.w.y[nz] = l;
                self.w.pred.copy_from_slice(&self.w.y);
                t.fill(0.0);
                t[nz] = 1.0;
                match self.correct(&t)? {
                    Some(it) => {
                        t[nz] = points[near].tangent_lambda;
                        let arc = a.arclength + f * (b.arclength - a.arclength);
                        let point = self.point(arc, it, &t)?;
                        out.push(AtPoint {
                            requested: l,
                            near,
                            point,
                        });
                    }
                    None => self.notes.push(format!(
                        "no convergence at the requested λ = {l:.6e} {} between points {i} and {}",
                        self.ev.problem.unit(),
                        i + 1
                    )),
                }
            }
        }
        Ok(out)
    }

    /// The displacement scale follows the branch: when the coefficients
    /// outgrow it twice over, it is their largest, and the tangent is
    /// expressed in the new scale (a resonance peak tens of times the
    /// start's would otherwise take tens of times the points).
    fn rescale(&mut self, t: &mut [f64]) {
        let nz = self.w.nz;
        let top = self.w.y[..nz].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if top <= 2.0 * self.zs {
            return;
        }
        let r = self.zs / top;
        self.zs = top;
        for x in &mut t[..nz] {
            *x *= r;
        }
        let norm = t.iter().map(|x| x * x).sum::<f64>().sqrt();
        t.iter_mut().for_each(|x| *x /= norm);
    }

    /// A bifurcation between points a and b (a at y_a with tangent t_a,
    /// the step s between them), located by regula falsi on the arclength.
    fn detect(
        &mut self,
        a: &BranchPoint,
        b: &BranchPoint,
        (y_a, t_a): (&[f64], &[f64]),
        s: f64,
        after: usize,
    ) -> Result<Option<Bifurcation>, SolveError> {
        let fold = a.tangent_lambda * b.tangent_lambda < 0.0;
        let crossing = bif::crossing(&a.multipliers, &b.multipliers);
        let kind = match (fold, crossing) {
            (true, _) => BifurcationKind::Fold,
            (false, Some(k)) => k,
            (false, None) => return Ok(None),
        };
        let nz = self.w.nz;
        // the test function along the arclength σ from a
        let test =
            |me: &mut Self, sigma: f64| -> Result<Option<(f64, C64, Vec<f64>)>, SolveError> {
                for i in 0..=nz {
                    let sc = if i < nz { me.zs } else { me.ls };
                    me.w.pred[i] = y_a[i] + sigma * t_a[i] * sc;
                }
                me.w.y.copy_from_slice(&me.w.pred);
                if me.correct(t_a)?.is_none() {
                    return Ok(None);
                }
                let mut tn = vec![0.0; nz + 1];
                if !me.tangent(t_a, &mut tn) {
                    return Ok(None);
                }
                let lambda = me.w.y[nz];
                // a fold's test is the tangent: its multipliers are wanted
                // only at the located point (below)
                let z = me.w.y[..nz].to_vec();
                let mults = match kind {
                    BifurcationKind::Fold => Vec::new(),
                    _ => me.multipliers(&z, lambda)?,
                };
                let (g, mu) = match kind {
                    BifurcationKind::Fold => (tn[nz], C64::new(f64::NAN, 0.0)),
                    _ => {
                        let mu = bif::critical(&mults, kind);
                        (mu.norm() - 1.0, mu)
                    }
                };
                Ok(Some((g, mu, me.w.y[..nz].to_vec())))
            };
        let ga = match kind {
            BifurcationKind::Fold => a.tangent_lambda,
            _ => bif::critical(&a.multipliers, kind).norm() - 1.0,
        };
        let gb = match kind {
            BifurcationKind::Fold => b.tangent_lambda,
            _ => bif::critical(&b.multipliers, kind).norm() - 1.0,
        };
        let (mut lo, mut hi, mut flo, mut fhi) = (0.0, s, ga, gb);
        let mut best = (b.lambda, bif::critical(&b.multipliers, kind), b.z.clone());
        let mut tested = false;
        for _ in 0..12 {
            if flo * fhi >= 0.0 || !(flo * fhi).is_finite() {
                break;
            }
            let sigma = (lo * fhi - hi * flo) / (fhi - flo);
            let Some((g, mu, z)) = test(self, sigma)? else {
                break;
            };
            best = (self.w.y[nz], mu, z);
            tested = true;
            if g.abs() < 1e-10 || (hi - lo) < 1e-12 {
                break;
            }
            if g * flo < 0.0 {
                (hi, fhi) = (sigma, g);
                flo *= 0.5;
            } else {
                (lo, flo) = (sigma, g);
                fhi *= 0.5;
            }
        }
        if kind == BifurcationKind::Fold && tested {
            // the evaluator's last linearisation is the located point's
            if self.floquet.is_some() || self.shoot.is_some() {
                let z = best.2.clone();
                best.1 = bif::critical(&self.multipliers(&z, best.0)?, kind);
            }
        }
        // a multiplier-defined change whose critical multiplier never
        // reached its crossing: it jumped across (grazing)
        let kind = if kind != BifurcationKind::Fold && bif::miss(best.1, kind) > bif::SMOOTH_TOL {
            BifurcationKind::NonSmooth
        } else {
            kind
        };
        Ok(Some(Bifurcation {
            kind,
            lambda: best.0,
            after,
            multiplier: (best.1.re, best.1.im),
            z: best.2,
        }))
    }
}
