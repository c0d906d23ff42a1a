//! The one driver loop over [`Stepper::step`]: recording (at every k-th
//! step or on a uniform grid through the method's dense output), located
//! events, divergence and limits, interruption and progress, and the
//! result — the same for every method. [`Simulation`] is the stepping
//! API over it; [`TransientProblem::run`] runs a problem to its end
//! (example: the module documentation of [`super`]).

use super::events::Locator;
use super::record::{Recorder, Ticker};
use super::stepper::{Observed, Snapshot, StepOutcome, Stepper};
use super::Elements;
use super::{Event, RunStatus, TransientResult};
use crate::solve::problem::{Probe, ProbeKind, RunSettings, TransientProblem};
use crate::system::System;
use crate::SolveError;

/// A transient run that can be stepped: built from a problem, advanced
/// one step or to a time, its state read, saved and restored, and finished
/// into the [`TransientResult`] an uninterrupted run gives. The stepper is
/// a `dyn Stepper` unless named: [`TransientProblem::run`] drives the
/// concrete one, so that the loop compiles per method and its calls into
/// the stepper inline.
pub struct Simulation<'a, S: Stepper + ?Sized + 'a = dyn Stepper + 'a> {
    stepper: Box<S>,
    elements: &'a mut Elements,
    run: &'a RunSettings,
    rec: Recorder<'a>,
    ticker: Ticker<'a>,
    want_acc: bool,
    events: Vec<Event>,
    status: RunStatus,
    diagnosis: Option<String>,
    steps: usize,
    next_out: usize,
    clock: std::time::Instant,
    /// Scratch of the grid output (u, v, a).
    grid: (Vec<f64>, Vec<f64>, Vec<f64>),
    /// Events located on the dense output of a method that does not
    /// locate them itself (`RunSettings::locate_events`).
    locator: Option<Locator>,
}

impl<'a> Simulation<'a> {
    /// The run of `problem` on its system, at its initial state (t = 0).
    pub fn new(sys: &'a System, problem: &'a mut TransientProblem) -> Result<Self, SolveError> {
        Simulation::start_at(sys, problem, 0.0)
    }

    /// The run of `problem` started afresh at time `t0` (s) from the
    /// problem's initial state (`problem.initial`, in global DOF order): the
    /// acceleration from the equations of motion there, the elements'
    /// history committed there — what a shooting method or a monodromy
    /// matrix starts each trial period from. (A [`Snapshot`] continues a
    /// run exactly instead.)
    pub fn start_at(
        sys: &'a System,
        problem: &'a mut TransientProblem,
        t0: f64,
    ) -> Result<Self, SolveError> {
        if !t0.is_finite() || t0 < 0.0 {
            return Err(SolveError::Argument {
                name: "t0".into(),
                reason: format!("must be finite and ≥ 0, got {t0}"),
            });
        }
        problem.with_stepper(sys, t0, Build::new(sys))
    }
}

impl TransientProblem {
    /// Integrate the problem on its system from its initial state to
    /// `t_end`. Setup problems are errors; a run that diverges or is
    /// interrupted returns what it computed with its status and a diagnosis.
    pub fn run(&mut self, sys: &System) -> Result<TransientResult, SolveError> {
        self.with_stepper(sys, 0.0, RunToEnd(Build::new(sys)))
    }

    /// Hand the stepper of the problem's method, started at `t0`, to `w`.
    fn with_stepper<'a, W: super::WithStepper<'a>>(
        &'a mut self,
        sys: &'a System,
        t0: f64,
        w: W,
    ) -> Result<W::Output, SolveError> {
        let TransientProblem {
            integrator,
            loads,
            probes,
            initial,
            elements,
        } = self;
        let init = initial.as_ref().map(|(u, v)| (u.as_slice(), v.as_slice()));
        let parts = (&mut elements[..], &probes[..], integrator.run());
        super::build_stepper(sys, (integrator, loads), parts, (t0, init), w)
    }
}

/// A [`Simulation`] of the stepper given (boxed as `dyn Stepper`).
pub(crate) struct Build<'a> {
    sys: &'a System,
    clock: std::time::Instant,
}

impl<'a> Build<'a> {
    pub(crate) fn new(sys: &'a System) -> Self {
        let clock = std::time::Instant::now();
        Build { sys, clock }
    }
}

impl<'a> super::WithStepper<'a> for Build<'a> {
    type Output = Simulation<'a>;
    fn with<S: Stepper + 'a>(
        self,
        stepper: S,
        (elements, probes, run): super::Parts<'a>,
    ) -> Result<Simulation<'a>, SolveError> {
        let stepper: Box<dyn Stepper + 'a> = Box::new(stepper);
        Simulation::with_stepper(self.sys, stepper, run, elements, probes, self.clock)
    }
}

/// The run to its end of the stepper given (the concrete type).
pub(crate) struct RunToEnd<'a>(pub(crate) Build<'a>);

impl<'a> super::WithStepper<'a> for RunToEnd<'a> {
    type Output = TransientResult;
    fn with<S: Stepper + 'a>(
        self,
        stepper: S,
        (elements, probes, run): super::Parts<'a>,
    ) -> Result<TransientResult, SolveError> {
        let Build { sys, clock } = self.0;
        let sim = Simulation::with_stepper(sys, Box::new(stepper), run, elements, probes, clock)?;
        run_to_end(sim)
    }
}

impl<'a, S: Stepper + ?Sized + 'a> Simulation<'a, S> {
    /// The run of a given stepper (built on these `elements`), recording `probes`.
    fn with_stepper(
        sys: &System,
        mut stepper: Box<S>,
        run: &'a RunSettings,
        elements: &'a mut Elements,
        probes: &'a [Probe],
        clock: std::time::Instant,
    ) -> Result<Self, SolveError> {
        let n = sys.n();
        if run.record_every == 0 {
            return Err(SolveError::Argument {
                name: "record_every".into(),
                reason: "must be ≥ 1".into(),
            });
        }
        if run.output_dt.is_some_and(|d| !(d > 0.0 && d.is_finite())) {
            return Err(SolveError::Argument {
                name: "output_dt".into(),
                reason: "must be > 0 and finite".into(),
            });
        }
        let capacity = match (run.output_dt, stepper.planned_steps(run.t_end)) {
            (Some(d), _) => {
                (((run.t_end - run.record_from).max(0.0) / d) as usize).saturating_add(2)
            }
            // t_end/dt may saturate
            (None, Some(steps)) => (steps / run.record_every).saturating_add(2),
            (None, None) => 1024,
        };
        let mut rec = Recorder::new(probes, run.record_from, capacity, n, elements)?;
        let want_acc = probes.iter().any(|p| p.kind == ProbeKind::Acceleration);
        let t0 = stepper.time();
        let slack = stepper.record_slack();
        observe(&mut rec, stepper.as_mut(), elements, 0.0);
        let locate = run.locate_events && !stepper.locates_events();
        let s = stepper.state(elements, want_acc);
        rec.push(t0, slack, s.u, s.v, s.a, s.spin, elements);
        let locator = locate.then(|| {
            let drive = (run.speed.clone(), run.spin_dof);
            Locator::new(elements, (t0, s.u, s.v), drive, 1e-12)
        });
        Ok(Simulation {
            stepper,
            elements,
            run,
            rec,
            ticker: Ticker::new(&run.control, run.t_end),
            want_acc,
            events: Vec::new(),
            status: RunStatus::Completed,
            diagnosis: None,
            steps: 0,
            // the first grid point after the start
            next_out: run.output_dt.map_or(1, |d| (t0 / d).floor() as usize + 1),
            clock,
            grid: (vec![0.0; n], vec![0.0; n], vec![0.0; n]),
            locator,
        })
    }

    /// Time of the current state, s.
    pub fn time(&self) -> f64 {
        self.stepper.time()
    }

    /// How the run stands: completed (so far), diverged or interrupted.
    pub fn status(&self) -> RunStatus {
        self.status
    }

    /// Take one step towards `t_stop` (s), recording it. Returns why it
    /// ended, or `None` when the run is already at `t_stop` or stopped. A
    /// singular matrix met on the way is an error.
    pub fn step(&mut self, t_stop: f64) -> Result<Option<StepOutcome>, SolveError> {
        if self.status != RunStatus::Completed || self.stepper.finished(t_stop) {
            return Ok(None);
        }
        let t = self.stepper.time();
        if self.ticker.tick(t) {
            self.status = RunStatus::Interrupted;
            self.diagnosis = Some(format!("interrupted at t = {t:.6e} s"));
            return Ok(None);
        }
        let mut outcome = self.stepper.step(self.elements, t_stop)?;
        if let (Some(loc), StepOutcome::Step) = (self.locator.as_mut(), &outcome) {
            let (t, h) = self.stepper.pending();
            let (stepper, elements) = (&mut self.stepper, &*self.elements);
            let dense = |theta: f64, u: &mut [f64], v: &mut [f64]| {
                stepper.dense(elements, (t + theta * h, theta), u, v, None);
            };
            if let Some((event, element)) = loc.locate(elements, (t, h), dense) {
                outcome = StepOutcome::Event { event, element };
            }
        }
        match &outcome {
            StepOutcome::Diverged(d) | StepOutcome::Limit(d) => {
                self.status = RunStatus::Diverged;
                self.diagnosis = Some(d.clone());
                self.events.extend(self.stepper.stop_event());
                return Ok(Some(outcome));
            }
            StepOutcome::Event { event, element } => {
                self.rec.located(*element, event.t);
                self.events.push(event.clone());
            }
            StepOutcome::Step => {}
        }
        if let Some(dt_out) = self.run.output_dt {
            self.grid_output(dt_out, t_stop);
        }
        self.stepper.accept(self.elements);
        self.steps += 1;
        let (t, h) = (self.stepper.time(), self.stepper.last_step());
        observe(&mut self.rec, self.stepper.as_mut(), self.elements, h);
        if self.run.output_dt.is_none() && self.steps.is_multiple_of(self.run.record_every) {
            let slack = self.stepper.record_slack();
            let s = self.stepper.state(self.elements, self.want_acc);
            self.rec
                .push(t, slack, s.u, s.v, s.a, s.spin, self.elements);
        }
        Ok(Some(outcome))
    }

    /// Step until the state is at `t_stop` (s) or the run stops; returns
    /// the run's status. A fixed-step method takes round((t_stop − t₀)/h)
    /// steps from its start; an adaptive one lands on `t_stop`.
    pub fn advance_to(&mut self, t_stop: f64) -> Result<RunStatus, SolveError> {
        while self.step(t_stop)?.is_some() {}
        Ok(self.status)
    }

    /// The current state: (t, u, v, a) in global DOF order.
    pub fn state(&mut self) -> (f64, Vec<f64>, Vec<f64>, Vec<f64>) {
        let s = self.stepper.state(self.elements, true);
        (s.t, s.u.to_vec(), s.v.to_vec(), s.a.to_vec())
    }

    /// Save the current state, the method's memory and the elements'
    /// history (see [`Snapshot`]).
    pub fn save(&mut self) -> Snapshot {
        self.stepper.save(self.elements)
    }

    /// Continue from a snapshot saved by a run of the same method and
    /// problem (the record goes on from the current one).
    pub fn restore(&mut self, snapshot: &Snapshot) -> Result<(), SolveError> {
        self.stepper.restore(snapshot, self.elements)?;
        self.status = RunStatus::Completed;
        self.diagnosis = None;
        if let Some(d) = self.run.output_dt {
            // the next grid point after the restored time
            self.next_out = (snapshot.t / d).floor() as usize + 1;
        }
        Ok(())
    }

    /// Dense output on the grid points inside the pending step.
    fn grid_output(&mut self, dt_out: f64, t_stop: f64) {
        let (t, taken) = self.stepper.pending();
        let (ui, vi, ai) = &mut self.grid;
        loop {
            let t_out = self.next_out as f64 * dt_out;
            if t_out > t + taken * (1.0 + 1e-12) || t_out > t_stop * (1.0 + 1e-12) {
                break;
            }
            if t_out + 1e-12 * dt_out < self.run.record_from {
                // before record_from the recorder drops the point
                // (Recorder::push's test): no interpolation for it
                self.next_out += 1;
                continue;
            }
            let theta = ((t_out - t) / taken).clamp(0.0, 1.0);
            let acc = self.want_acc.then_some(ai.as_mut_slice());
            let so = self
                .stepper
                .dense(self.elements, (t_out, theta), ui, vi, acc);
            self.rec
                .push(t_out, 1e-12 * dt_out, ui, vi, ai, so, self.elements);
            self.next_out += 1;
        }
    }

    /// The result of the run so far (what an uninterrupted run to the same
    /// time gives).
    pub fn finish(mut self) -> TransientResult {
        let totals = self.stepper.finish(self.elements);
        let (times, channels, contact_stats) = self.rec.finish();
        let steps = self.steps;
        TransientResult {
            t: times,
            channels,
            contact_stats,
            status: self.status,
            diagnosis: self.diagnosis,
            steps,
            rejected_steps: totals.rejected_steps,
            events: self.events,
            wall_time: self.clock.elapsed().as_secs_f64(),
            factorizations: totals.factorizations,
            newton_iterations_max: totals.newton_iterations_max,
            newton_backtracks: totals.newton_backtracks,
            newton_globalised_steps: totals.newton_globalised_steps,
            newton_iterations_mean: if steps > 0 {
                totals.newton_iterations_total as f64 / steps as f64
            } else {
                0.0
            },
            multiplier_updates: totals.multiplier_updates,
            augmentation_limit_steps: totals.augmentation_limit_steps,
            impulses: totals.impulses,
            energy: totals.energy,
            element_works: totals.element_works,
            final_state: totals.final_state,
        }
    }
}

/// Contact statistics of the accepted state (step length h).
fn observe<S: Stepper + ?Sized>(
    rec: &mut Recorder<'_>,
    stepper: &mut S,
    elements: &Elements,
    h: f64,
) {
    let t = stepper.time();
    match stepper.observed() {
        Observed::Global(u, v, spin) => rec.observe(t, h, u, v, spin, elements),
        Observed::Local(q, v, spin) => rec.observe_local(t, h, q, v, spin, elements),
    }
}

/// Run a simulation to the end of its settings and return the result.
pub(crate) fn run_to_end<S: Stepper + ?Sized>(
    mut sim: Simulation<'_, S>,
) -> Result<TransientResult, SolveError> {
    let t_end = sim.run.t_end;
    sim.advance_to(t_end)?;
    Ok(sim.finish())
}
