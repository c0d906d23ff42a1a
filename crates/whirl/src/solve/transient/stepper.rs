//! The interface every integration method implements, so that one driver
//! loop ([`super::driver`]) records, locates events, diagnoses and
//! interrupts for all of them, and a caller can step, save and restore.
//!
//! A step is taken in two stages: [`Stepper::step`] computes the step
//! from the current state (the state at its start is still there, so
//! [`Stepper::dense`] can interpolate inside it), then [`Stepper::accept`]
//! moves to its end and commits the force elements' history. The driver
//! records the grid points inside a step between the two, while the
//! elements still hold the regime the step was computed in.

use std::any::Any;

use super::{EnergyBalance, Event};
use crate::forces::ForceElement;

/// Where a stepper starts: the time (s) and the initial (u, v) in global
/// DOF order (zeros when `None`).
pub type Start<'s> = (f64, Option<(&'s [f64], &'s [f64])>);

/// The clock of a fixed-step method: step k ends at t0 + k·h (a product,
/// not a running sum of h's, which would drift by round-off). The step
/// count to a stop time is remembered: the driver asks at every step.
#[derive(Debug, Clone)]
pub(crate) struct Clock {
    /// Step, s.
    pub h: f64,
    /// Start time, s.
    pub t0: f64,
    /// Steps taken since t0.
    pub k: usize,
    /// The last stop time asked for and the step count it ends at.
    stop: (f64, usize),
}

impl Clock {
    /// No step taken yet from t0, step h.
    pub fn new(h: f64, t0: f64) -> Self {
        Clock {
            h,
            t0,
            k: 0,
            stop: (f64::NAN, 0),
        }
    }

    /// Time at the end of step k, s.
    pub fn at(&self, k: usize) -> f64 {
        self.t0 + k as f64 * self.h
    }

    /// Time of the current state, s.
    pub fn t(&self) -> f64 {
        self.at(self.k)
    }

    /// The step count from t0 that ends at `t_stop` (s), rounded.
    pub fn steps_to(&self, t_stop: f64) -> usize {
        ((t_stop - self.t0) / self.h).round() as usize
    }

    /// Whether the state is at `t_stop` (its step count remembered).
    pub fn finished(&mut self, t_stop: f64) -> bool {
        if self.stop.0 != t_stop {
            self.stop = (t_stop, self.steps_to(t_stop));
        }
        self.k >= self.stop.1
    }

    /// The recorder's tolerance on the grid times, s.
    pub fn slack(&self) -> f64 {
        1e-12 * self.h
    }
}

/// Why a step ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StepOutcome {
    /// One step was taken.
    Step,
    /// The step ended just past a located event: a switching function of
    /// force element `element` (index in the run's element list) changed
    /// sign within it (a contact closed or opened).
    Event {
        /// The event, with its located time.
        event: Event,
        /// Index of the element whose switch changed.
        element: usize,
    },
    /// The run cannot go on — a non-finite state, Newton not converging,
    /// the step size collapsing — with a diagnosis. The state stays at the
    /// last good step.
    Diverged(String),
    /// A limit stopped the run — the displacement limit or the step limit —
    /// with a diagnosis. The state stays at the last good step.
    Limit(String),
}

/// The element-local view of an accepted state, for the contact statistics.
#[derive(Debug)]
pub enum Observed<'s> {
    /// Displacements and velocities in global DOF order, and the spin (φ, Ω).
    Global(&'s [f64], &'s [f64], (f64, f64)),
    /// Each element's local (q, q̇) as the method keeps them, and the spin.
    Local(&'s [Vec<f64>], &'s [Vec<f64>], (f64, f64)),
}

/// An accepted state in global DOF order: time (s), displacements (m,
/// rad), velocities, accelerations and the spin (φ rad, Ω rad/s).
#[derive(Debug)]
pub struct StateView<'s> {
    /// Time, s.
    pub t: f64,
    /// Displacements.
    pub u: &'s [f64],
    /// Velocities.
    pub v: &'s [f64],
    /// Accelerations (only when asked for; otherwise whatever the method holds).
    pub a: &'s [f64],
    /// Spin angle and speed.
    pub spin: (f64, f64),
}

/// Counters and balances of a finished run, filled by the method.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Totals {
    /// Rejected steps (adaptive methods).
    pub rejected_steps: usize,
    /// Banded factorisations done.
    pub factorizations: usize,
    /// Largest and total Newton iteration count of the steps.
    pub newton_iterations_max: usize,
    /// Total Newton iterations (the mean is this over the steps).
    pub newton_iterations_total: usize,
    /// Steps solved again with the line search.
    pub newton_globalised_steps: usize,
    /// Line-search backtracking steps.
    pub newton_backtracks: usize,
    /// Augmented-Lagrangian multiplier-update rounds.
    pub multiplier_updates: usize,
    /// Steps that ended at `max_augmentations`.
    pub augmentation_limit_steps: usize,
    /// Impulses of the velocity-level impact law.
    pub impulses: usize,
    /// Energy balance of the run.
    pub energy: EnergyBalance,
    /// Element works by element name (empty where not split).
    pub element_works: Vec<(String, f64)>,
    /// Final displacement, velocity, acceleration (global order).
    pub final_state: (Vec<f64>, Vec<f64>, Vec<f64>),
}

/// A saved state of a run: everything the method needs to continue from
/// it exactly as the uninterrupted run does — the state vectors, the
/// method's own memory (its step size and error history, the previous
/// step's loads and element forces, the energy sums…) and the force
/// elements' history (contact regimes, stick anchors, multipliers) as
/// copies of the elements. Restore it into a stepper of the same method
/// and problem ([`Stepper::restore`]).
pub struct Snapshot {
    /// Time, s.
    pub t: f64,
    /// Displacements, global DOF order.
    pub u: Vec<f64>,
    /// Velocities.
    pub v: Vec<f64>,
    /// Accelerations.
    pub a: Vec<f64>,
    pub(crate) elements: Vec<Box<dyn ForceElement>>,
    pub(crate) memory: Box<dyn Any + Send + Sync>,
}

impl std::fmt::Debug for Snapshot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Snapshot")
            .field("t", &self.t)
            .field("dofs", &self.u.len())
            .field("elements", &self.elements.len())
            .finish()
    }
}

impl Snapshot {
    /// The state (t, u, v, a), copies of the elements and the method's memory.
    pub(crate) fn new<T: Any + Send + Sync>(
        t: f64,
        (u, v, a): (Vec<f64>, Vec<f64>, Vec<f64>),
        elements: &[Box<dyn ForceElement>],
        memory: T,
    ) -> Snapshot {
        let elements = elements.iter().map(|e| e.clone_element()).collect();
        let memory = Box::new(memory);
        Snapshot {
            t,
            u,
            v,
            a,
            elements,
            memory,
        }
    }

    /// The elements' history as saved (copies of the elements).
    pub fn elements(&self) -> &[Box<dyn ForceElement>] {
        &self.elements
    }

    /// The method's memory when it is a `T` that `fits` the run, with the
    /// elements' history restored into `elements`; otherwise an error that
    /// the snapshot is not of a `what` run of this size.
    pub(crate) fn restore_into<T: Clone + 'static>(
        &self,
        elements: &mut [Box<dyn ForceElement>],
        what: &str,
        fits: impl FnOnce(&T) -> bool,
    ) -> Result<T, crate::SolveError> {
        let memory = self
            .memory
            .downcast_ref::<T>()
            .filter(|m| fits(m))
            .ok_or_else(|| crate::SolveError::Argument {
                name: "snapshot".into(),
                reason: format!("was not saved by a {what} run of this size"),
            })?
            .clone();
        if self.elements.len() != elements.len() {
            return Err(crate::SolveError::Argument {
                name: "snapshot".into(),
                reason: format!(
                    "holds {} force elements, the run has {}",
                    self.elements.len(),
                    elements.len()
                ),
            });
        }
        for (e, s) in elements.iter_mut().zip(&self.elements) {
            *e = s.clone_element();
        }
        Ok(memory)
    }
}

/// An integration method that can be stepped.
pub trait Stepper {
    /// Time of the current (accepted) state, s.
    fn time(&self) -> f64;

    /// Whether the current state is at `t_stop` (s): a fixed-step method
    /// has taken round((t_stop − t₀)/h) steps, an adaptive one is within
    /// round-off of it.
    fn finished(&mut self, t_stop: f64) -> bool;

    /// Compute the next step from the current state, ending at `t_stop`
    /// at the latest (an adaptive method lands on it). Returns why it
    /// ended; after [`StepOutcome::Step`] or [`StepOutcome::Event`] the
    /// step waits for [`Stepper::accept`].
    /// A singular matrix met on the way (a run-up through a speed where the
    /// effective matrix is singular) is an error.
    fn step(
        &mut self,
        elements: &mut [Box<dyn ForceElement>],
        t_stop: f64,
    ) -> Result<StepOutcome, crate::SolveError>;

    /// Whether the method locates the force elements' events itself (and
    /// ends its steps at them); otherwise the driver can locate them on the
    /// dense output (`RunSettings::locate_events`).
    fn locates_events(&self) -> bool {
        false
    }

    /// An event located on the step that then stopped the run (it still
    /// belongs to the run's events).
    fn stop_event(&mut self) -> Option<Event> {
        None
    }

    /// (start time, length) of the step computed and not yet accepted, s.
    fn pending(&self) -> (f64, f64);

    /// Dense output inside the pending step at time `t` = start + θ·h:
    /// (u, v) into `u`, `v` and, when given, the acceleration into `a`;
    /// returns the spin (φ, Ω) there.
    fn dense(
        &mut self,
        elements: &[Box<dyn ForceElement>],
        at: (f64, f64),
        u: &mut [f64],
        v: &mut [f64],
        a: Option<&mut [f64]>,
    ) -> (f64, f64);

    /// Move to the end of the pending step and commit the elements' history.
    fn accept(&mut self, elements: &mut [Box<dyn ForceElement>]);

    /// Length of the last accepted step, s.
    fn last_step(&self) -> f64;

    /// Round-off slack of this method's sample times (the recorder keeps a
    /// sample at t when t + slack ≥ `record_from`).
    fn record_slack(&self) -> f64;

    /// Steps to `t_stop` when the method knows them (fixed step).
    fn planned_steps(&self, t_stop: f64) -> Option<usize>;

    /// The current state for the contact statistics.
    fn observed(&mut self) -> Observed<'_>;

    /// The current state in global order; with `acceleration`, the
    /// accelerations are up to date (an explicit method evaluates them).
    fn state(&mut self, elements: &[Box<dyn ForceElement>], acceleration: bool) -> StateView<'_>;

    /// Save the current state (see [`Snapshot`]).
    fn save(&mut self, elements: &[Box<dyn ForceElement>]) -> Snapshot;

    /// Continue from a saved state of the same method and problem; the
    /// elements take the saved history. Errors when the snapshot is of
    /// another method or size.
    fn restore(
        &mut self,
        snapshot: &Snapshot,
        elements: &mut [Box<dyn ForceElement>],
    ) -> Result<(), crate::SolveError>;

    /// The counters, the energy balance and the final state of the run.
    fn finish(&mut self, elements: &mut [Box<dyn ForceElement>]) -> Totals;
}

/// The [`Stepper`] methods of a fixed-step method that only read its
/// [`Clock`] (the field path given: `clock_methods!(clock)` for
/// `self.clock`).
macro_rules! clock_methods {
    ($($c:ident).+) => {
        fn time(&self) -> f64 {
            self.$($c).+.t()
        }

        fn finished(&mut self, t_stop: f64) -> bool {
            self.$($c).+.finished(t_stop)
        }

        fn pending(&self) -> (f64, f64) {
            (self.$($c).+.t(), self.$($c).+.h)
        }

        fn last_step(&self) -> f64 {
            self.$($c).+.h
        }

        fn record_slack(&self) -> f64 {
            self.$($c).+.slack()
        }

        fn planned_steps(&self, t_stop: f64) -> Option<usize> {
            Some(self.$($c).+.steps_to(t_stop))
        }
    };
}
pub(crate) use clock_methods;
