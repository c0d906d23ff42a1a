//! Time integration of the assembled system with nonlinear force elements.
//!
//! The methods — the implicit generalized-α family ([`newmark`]: average
//! acceleration Newmark, HHT-α, Chung–Hulbert generalized-α) with Newton on
//! the condensed nonlinear DOFs, its variant with a non-ideal drive
//! ([`newmark_drive`]), and one explicit engine ([`explicit`]) with the
//! classic RK4 and the adaptive Dormand–Prince 5(4) tableaux — implement
//! [`Stepper`]; one driver loop ([`driver`]) records, locates events,
//! diagnoses and interrupts for all of them. A problem comes from
//! [`crate::solve::problem`]; [`Simulation`] steps it, [`TransientProblem::run`]
//! runs it to the end. A run that diverges or is interrupted returns what
//! it computed so far with a [`RunStatus`] and a diagnosis instead of an
//! error.
//!
//! ```
//! use whirl::solve::problem::TransientProblem;
//! use whirl::solve::transient::Simulation;
//! // a 1-DOF oscillator at 1 Hz, released from 1 mm
//! let src = r#"
//! [[body]]
//! name = "m"
//! mass = 1.0
//! ky = 39.47841760435743
//! kz = 39.47841760435743
//! [solver]
//! method = "newmark"
//! dt = 1e-3
//! t_end = 2.0
//! [[initial]]
//! body = "m"
//! direction = "y"
//! displacement = 1e-3
//! "#;
//! let model = whirl::model::Model::from_toml_str(src, "osc.toml").unwrap();
//! let sys = whirl::build_system(&model).unwrap();
//! let mut problem = TransientProblem::from_model(&model, &sys).unwrap();
//! let mut sim = Simulation::new(&sys, &mut problem).unwrap();
//! sim.advance_to(1.0).unwrap(); // one period
//! let (t, u, _, _) = sim.state();
//! assert!((t - 1.0).abs() < 1e-12);
//! // after one period the mass is back near its start (Newmark's period
//! // error at 1000 steps a period is (πh/T)²/12 ≈ 8e-7 of a cycle)
//! assert!((u[0] - 1e-3).abs() < 1e-8);
//! let saved = sim.save();
//! sim.advance_to(2.0).unwrap();
//! let end = sim.state().1;
//! sim.restore(&saved).unwrap();
//! sim.advance_to(2.0).unwrap();
//! assert_eq!(sim.state().1, end); // the same state, bit for bit
//! ```

mod diagnose;
pub mod driver;
mod events;
pub mod explicit;
mod impact;
pub mod newmark;
mod newmark_drive;
mod record;
pub mod stepper;
pub mod warnings;

pub use crate::solve::problem::{
    contact_rotor_dofs, Control, DopriOptions, Loads, NewmarkOptions, Probe, ProbeKind, Rk4Options,
    RunSettings, Scheme, TransientProblem,
};
pub(crate) use diagnose::{bad_dof, bad_dof_spin, diagnose, displacement_stop, Method};
pub use diagnose::{stopped_by_limit, LIMIT_STOP};
pub use driver::Simulation;
pub use stepper::{Snapshot, StateView, StepOutcome, Stepper};

use crate::forces::ForceElement;
use crate::linalg::Sparse;
use crate::solve::problem::Integrator;
use crate::system::speed::SpeedProfile;
use crate::system::System;
use crate::SolveError;

/// Cubic Hermite interpolation at θ ∈ [0, 1] of a step of length h between
/// (y₀, ẏ₀) and (y₁, ẏ₁): the fixed-step methods' dense output.
#[inline]
pub(crate) fn hermite(theta: f64, h: f64, (y0, d0): (f64, f64), (y1, d1): (f64, f64)) -> f64 {
    let (t2, t3) = (theta * theta, theta * theta * theta);
    (2.0 * t3 - 3.0 * t2 + 1.0) * y0
        + (t3 - 2.0 * t2 + theta) * h * d0
        + (-2.0 * t3 + 3.0 * t2) * y1
        + (t3 - t2) * h * d1
}

/// The sorted set of the elements' DOFs and `extra`, and the positions in
/// it of each element's local DOFs.
pub(crate) fn dof_set(elements: &Elements, extra: Option<usize>) -> (Vec<usize>, Vec<Vec<usize>>) {
    let all = elements.iter().flat_map(|e| e.dofs().iter().copied());
    let mut set: Vec<usize> = all.chain(extra).collect();
    set.sort_unstable();
    set.dedup();
    let position = |d| set.binary_search(d).expect("collected above");
    let map = elements
        .iter()
        .map(|e| e.dofs().iter().map(position).collect())
        .collect();
    (set, map)
}

/// A sparse matrix as a dense row-major n×n one.
pub(crate) fn dense_of(a: &Sparse, n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n * n];
    for &(i, j, v) in &a.entries {
        out[i * n + j] += v;
    }
    out
}

/// The fixed-step methods' check: no speed-tabulated connections.
fn check_run(sys: &System) -> Result<(), SolveError> {
    if sys.has_speed_dependence() {
        return Err(SolveError::Argument {
            name: "bearing table".into(),
            reason: "speed-tabulated connections are not yet supported in transient runs".into(),
        });
    }
    Ok(())
}

/// A run's force elements, in the order the model lists them.
pub(crate) type Elements = [Box<dyn ForceElement>];

/// What a run's elements, probes and settings are handed on as.
pub(crate) type Parts<'a> = (&'a mut Elements, &'a [Probe], &'a RunSettings);

/// What is done with the stepper of a problem's method, given as its
/// concrete type: the driver loop then compiles per method and its calls
/// into the stepper inline (through a `dyn Stepper` the glue cost the
/// small explicit models ~8 % of their time, issue 23's A/B).
pub(crate) trait WithStepper<'a> {
    /// What it gives.
    type Output;
    /// Use `stepper`, built on the elements in `parts`.
    fn with<S: Stepper + 'a>(
        self,
        stepper: S,
        parts: Parts<'a>,
    ) -> Result<Self::Output, SolveError>;
}

/// The stepper of an implicit run (the drive's path with a spin DOF).
fn implicit_stepper<'a, W: WithStepper<'a>>(
    sys: &'a System,
    (o, loads): (&'a NewmarkOptions, &'a Loads),
    parts: Parts<'a>,
    (t0, initial): stepper::Start<'_>,
    w: W,
) -> Result<W::Output, SolveError> {
    let elements = &mut *parts.0;
    let n = sys.n();
    let (h, t_end) = (o.dt, o.run.t_end);
    if !(h > 0.0 && h.is_finite() && t_end > 0.0 && t_end.is_finite()) {
        return Err(SolveError::Argument {
            name: "dt/t_end".into(),
            reason: "must be positive and finite".into(),
        });
    }
    if o.run.record_every == 0 {
        return Err(SolveError::Argument {
            name: "record_every".into(),
            reason: "must be ≥ 1".into(),
        });
    }
    newmark::parameters(o)?;
    check_run(sys)?;
    newmark::check_elements(elements, n)?;
    loads.check(n)?;
    if let Some(spin) = o.run.spin_dof {
        // the spin is a state: its own path (φ̇ enters the effective
        // matrix, which is then refactorised per Newton iteration); models
        // without a drive keep the factor-once path
        let drive = (spin, newmark_drive::DENSE_MAX);
        let stepper =
            newmark_drive::NewmarkDrive::new(sys, o, loads, elements, (t0, initial), drive)?;
        return w.with(stepper, parts);
    }
    if let Some(e) = elements.iter().find(|e| e.has_mass()) {
        return Err(SolveError::Argument {
            name: e.name().into(),
            reason: "an element with a time-varying mass (the absorber) needs an explicit method, dopri5 or rk4".into(),
        });
    }
    let stepper = newmark::Newmark::new(sys, o, loads, elements, (t0, initial))?;
    w.with(stepper, parts)
}

/// Hand the stepper of a problem's integrator, started at (t0, u0, v0), to `w`.
pub(crate) fn build_stepper<'a, W: WithStepper<'a>>(
    sys: &'a System,
    (integrator, loads): (&'a Integrator, &'a Loads),
    parts: Parts<'a>,
    (t0, initial): stepper::Start<'_>,
    w: W,
) -> Result<W::Output, SolveError> {
    use explicit::tableau::{Dopri5, Rk4};
    use explicit::{Control, Explicit};
    let elements = &mut *parts.0;
    match integrator {
        Integrator::Implicit(o) => implicit_stepper(sys, (o, loads), parts, (t0, initial), w),
        Integrator::Rk4(o) => {
            let (h, t_end) = (o.dt, o.run.t_end);
            if !(h > 0.0 && h.is_finite() && t_end > 0.0 && t_end.is_finite())
                || o.run.record_every == 0
            {
                return Err(SolveError::Argument {
                    name: "dt/t_end/record_every".into(),
                    reason: "must be positive".into(),
                });
            }
            check_run(sys)?;
            let method = (Control::Fixed(h), &o.run);
            let stepper = Explicit::<Rk4>::new(sys, method, loads, elements, (t0, initial))?;
            w.with(stepper, parts)
        }
        Integrator::Dopri(o) => {
            if !(o.rtol > 0.0 && o.atol > 0.0 && o.run.t_end > 0.0 && o.h0 > 0.0 && o.h_max > 0.0)
                || o.run.output_dt.is_some_and(|d| !(d > 0.0 && d.is_finite()))
            {
                return Err(SolveError::Argument {
                    name: "dopri options".into(),
                    reason: "tolerances, t_end, h0, h_max and output_dt must be > 0".into(),
                });
            }
            let method = (Control::Adaptive(o), &o.run);
            let stepper = Explicit::<Dopri5>::new(sys, method, loads, elements, (t0, initial))?;
            w.with(stepper, parts)
        }
    }
}

/// Run a method given by its options on (sys, loads, elements, probes) from
/// (u0, v0) (zeros when `None`).
fn run_parts(
    sys: &System,
    integrator: &Integrator,
    loads: &Loads,
    elements: &mut Elements,
    probes: &[Probe],
    initial: Option<(&[f64], &[f64])>,
) -> Result<TransientResult, SolveError> {
    let run = driver::RunToEnd(driver::Build::new(sys));
    let parts = (elements, probes, integrator.run());
    build_stepper(sys, (integrator, loads), parts, (0.0, initial), run)
}

/// Integrate with the implicit generalized-α family from (u0, v0) (zeros
/// when `None`) with the nonlinear `elements` (may be empty). Setup
/// problems are errors; a run that diverges or is interrupted returns its
/// partial result with [`TransientResult::status`] set and a diagnosis.
pub fn newmark(
    sys: &System,
    opts: &NewmarkOptions,
    loads: &Loads,
    elements: &mut Elements,
    probes: &[Probe],
    initial: Option<(&[f64], &[f64])>,
) -> Result<TransientResult, SolveError> {
    let integrator = Integrator::Implicit(opts.clone());
    run_parts(sys, &integrator, loads, elements, probes, initial)
}

/// Integrate with classic RK4 from (u0, v0) (zeros when `None`).
pub fn rk4(
    sys: &System,
    opts: &Rk4Options,
    loads: &Loads,
    elements: &mut Elements,
    probes: &[Probe],
    initial: Option<(&[f64], &[f64])>,
) -> Result<TransientResult, SolveError> {
    let integrator = Integrator::Rk4(opts.clone());
    run_parts(sys, &integrator, loads, elements, probes, initial)
}

/// Integrate adaptively with DOPRI5 from (u0, v0) (zeros when `None`),
/// locating events.
pub fn dopri5(
    sys: &System,
    opts: &DopriOptions,
    loads: &Loads,
    elements: &mut Elements,
    probes: &[Probe],
    initial: Option<(&[f64], &[f64])>,
) -> Result<TransientResult, SolveError> {
    let integrator = Integrator::Dopri(opts.clone());
    run_parts(sys, &integrator, loads, elements, probes, initial)
}

/// Contact statistics of one element with a `normal_force` output,
/// accumulated at every accepted step from `record_from` on (whatever is
/// recorded): a step counts as in contact when the contact is closed at its
/// end (exact for the fixed-step methods' grid). The adaptive method ends a
/// step just past a located onset or separation; such a step counts from
/// the located event time (issue 22, item 8): an onset's step adds only its
/// part after the event, a separation's step its part before, so contact
/// durations are the located events' differences.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ContactStats {
    /// Element name.
    pub name: String,
    /// Observed time, s.
    pub observed: f64,
    /// Time in contact, s.
    pub in_contact: f64,
    /// Contact onsets (a contact closed at the first observation counts).
    pub impacts: usize,
    /// Longest uninterrupted contact, s.
    pub longest: f64,
    /// Largest normal force, N.
    pub max_normal: f64,
    /// ∫N dt over the contact time, N·s.
    pub impulse: f64,
    current: f64,
    touching: bool,
    started: bool,
}

impl ContactStats {
    /// Share of the observed time in contact.
    pub fn fraction(&self) -> f64 {
        if self.observed > 0.0 {
            self.in_contact / self.observed
        } else {
            0.0
        }
    }

    /// Mean normal force while in contact, N.
    pub fn mean_normal(&self) -> f64 {
        if self.in_contact > 0.0 {
            self.impulse / self.in_contact
        } else {
            0.0
        }
    }

    /// One accepted step of length h ending with normal force `normal`;
    /// `after`: with the step ended at a located event of this element, the
    /// time from the event to the step's end.
    fn step(&mut self, h: f64, normal: f64, after: Option<f64>) {
        let touching = normal > 0.0;
        // the time of this step in contact: the whole step when closed at
        // its end, except across a located onset (from the event on) or
        // separation (up to the event)
        let share = match after {
            Some(a) if self.started && touching != self.touching => {
                if touching {
                    a.clamp(0.0, h)
                } else {
                    (h - a).clamp(0.0, h)
                }
            }
            _ if touching => h,
            _ => 0.0,
        };
        if touching && (!self.touching || !self.started) {
            self.impacts += 1;
            self.current = 0.0;
        }
        if touching {
            self.max_normal = self.max_normal.max(normal);
        }
        if self.started {
            self.observed += h;
            if share > 0.0 {
                self.in_contact += share;
                self.current += share;
                self.longest = self.longest.max(self.current);
                self.impulse += share * normal;
            }
        }
        self.touching = touching;
        self.started = true;
    }
}

/// Outcome of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RunStatus {
    /// Reached t_end.
    #[default]
    Completed,
    /// Stopped early: non-finite state, a response beyond the displacement
    /// limit, Newton not converging, or step-size underflow. The result
    /// holds everything up to the last good step; see the diagnosis.
    Diverged,
    /// Stopped by the caller (Ctrl-C) through [`Control::cancel`].
    Interrupted,
}

impl RunStatus {
    /// `completed`, `diverged` or `interrupted` (the summary.json spelling).
    pub fn as_str(self) -> &'static str {
        match self {
            RunStatus::Completed => "completed",
            RunStatus::Diverged => "diverged",
            RunStatus::Interrupted => "interrupted",
        }
    }
}

/// Kinetic and potential energy ½vᵀMv, ½uᵀK_s u (K_s the symmetric part
/// of K), J; `tmp` is scratch of length n.
pub(crate) fn energies(
    m: &Sparse,
    k_sym: &Sparse,
    u: &[f64],
    v: &[f64],
    tmp: &mut [f64],
) -> (f64, f64) {
    m.matvec(v, tmp);
    let t: f64 = v.iter().zip(tmp.iter()).map(|(a, b)| a * b).sum();
    k_sym.matvec(u, tmp);
    let p: f64 = u.iter().zip(tmp.iter()).map(|(a, b)| a * b).sum();
    (0.5 * t, 0.5 * p)
}

/// The initial displacement and velocity vectors (zeros when `None`).
pub(crate) fn initial_state(
    n: usize,
    initial: Option<(&[f64], &[f64])>,
) -> Result<(Vec<f64>, Vec<f64>), SolveError> {
    match initial {
        Some((u0, v0)) if u0.len() != n || v0.len() != n => Err(SolveError::Argument {
            name: "initial state".into(),
            reason: format!(
                "needs {n} displacements and velocities, got {} and {}",
                u0.len(),
                v0.len()
            ),
        }),
        Some((u0, v0)) => Ok((u0.to_vec(), v0.to_vec())),
        None => Ok((vec![0.0; n], vec![0.0; n])),
    }
}

/// Energy balance of a run, J: input work = Δ(kinetic + potential) +
/// dissipated + circulatory work (+ element work on the input side), and
/// the relative residual.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EnergyBalance {
    /// Work of the external loads.
    pub input_work: f64,
    /// Work of the force elements on the structure (negative: energy taken,
    /// e.g. stored in or dissipated by contacts).
    pub element_work: f64,
    /// Kinetic energy change.
    pub delta_kinetic: f64,
    /// Potential energy change (symmetric part of K).
    pub delta_potential: f64,
    /// Energy dissipated by the symmetric damping.
    pub dissipated: f64,
    /// Work absorbed by the skew (circulatory) part of K, e.g. cross-coupled bearings.
    pub circulatory: f64,
    /// |input + element − (ΔT + ΔV + dissipated + circulatory)| / max(|terms|).
    pub relative_residual: f64,
}

impl EnergyBalance {
    /// Close the balance from the integrated works ([load, elements,
    /// dissipation, circulatory], J) and the (kinetic, potential) energies
    /// at the start and the end.
    pub fn close(work: [f64; 4], start: (f64, f64), end: (f64, f64)) -> EnergyBalance {
        let [w_in, w_el, w_diss, w_circ] = work;
        let (dk, dp) = (end.0 - start.0, end.1 - start.1);
        let scale = [
            w_in,
            w_el,
            dk,
            dp,
            w_diss,
            w_circ,
            start.0 + start.1,
            end.0 + end.1,
        ]
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()));
        let resid = (w_in + w_el - (dk + dp + w_diss + w_circ)).abs();
        EnergyBalance {
            input_work: w_in,
            element_work: w_el,
            delta_kinetic: dk,
            delta_potential: dp,
            dissipated: w_diss,
            circulatory: w_circ,
            relative_residual: if scale > 0.0 { resid / scale } else { 0.0 },
        }
    }
}

/// Recorded time series and run statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct TransientResult {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// One column per probe.
    pub channels: Vec<(Probe, Vec<f64>)>,
    /// Per-step statistics of every contact element (from `record_from` on).
    pub contact_stats: Vec<ContactStats>,
    /// How the run ended.
    pub status: RunStatus,
    /// For a run that did not complete: when, where and why, with advice.
    pub diagnosis: Option<String>,
    /// Steps taken (accepted).
    pub steps: usize,
    /// Rejected steps (adaptive integrator).
    pub rejected_steps: usize,
    /// Located events (adaptive integrator), in time order.
    pub events: Vec<Event>,
    /// Wall-clock time of the integration, s.
    pub wall_time: f64,
    /// Banded factorisations done.
    pub factorizations: usize,
    /// Largest Newton iteration count of a step (0 without force elements).
    pub newton_iterations_max: usize,
    /// Steps (implicit methods) whose plain Newton iteration failed and
    /// that were solved again with the line search (`crate::solve::newton`).
    pub newton_globalised_steps: usize,
    /// Line-search backtracking steps over the run: trial points of those
    /// solves rejected because the correction did not lower the residual
    /// (0 for the explicit methods).
    pub newton_backtracks: usize,
    /// Mean Newton iterations per step.
    pub newton_iterations_mean: f64,
    /// Augmented-Lagrangian multiplier-update rounds over the run (each a
    /// resumed Newton solve; 0 without such contacts).
    pub multiplier_updates: usize,
    /// Steps that ended at `max_augmentations` with a penetration still
    /// above the tolerance.
    pub augmentation_limit_steps: usize,
    /// Steps at which the velocity-level impact law of rigid (augmented)
    /// contacts applied an impulse.
    pub impulses: usize,
    /// Energy balance over the whole run.
    pub energy: EnergyBalance,
    /// The element work of [`EnergyBalance::element_work`] by element
    /// (name, J; e.g. a drive's motor work and a contact's friction and
    /// impact losses, negative); empty where the integrator does not split
    /// it (the implicit methods).
    pub element_works: Vec<(String, f64)>,
    /// Final displacement, velocity, acceleration (all DOFs).
    pub final_state: (Vec<f64>, Vec<f64>, Vec<f64>),
}

/// Per-element works by element name (the names of one element's work
/// are unique: elements are named per model).
pub(crate) fn named_works(elements: &Elements, works: &[f64]) -> Vec<(String, f64)> {
    elements
        .iter()
        .zip(works)
        .map(|(e, &w)| (e.name().to_string(), w))
        .collect()
}

/// A located event.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Time, s.
    pub t: f64,
    /// Element name.
    pub element: String,
    /// Switch index within the element.
    pub index: usize,
    /// +1 when the switching function became positive (e.g. contact closes), −1 otherwise.
    pub direction: i8,
}

/// Spin state at time t: (φ, Ω, Ω̇).
#[inline]
pub(crate) fn spin(speed: &SpeedProfile, t: f64) -> (f64, f64, f64) {
    (speed.angle(t), speed.omega(t), speed.omega_dot(t))
}
