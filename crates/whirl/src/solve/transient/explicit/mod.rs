//! One explicit Runge–Kutta engine for the first-order form u̇ = v,
//! M v̇ = f(t) + f_nl(u, v, t) − (C + Ω(t)G) v − K u, driven by a tableau
//! ([`tableau`]) and a step control: classic fixed-step RK4 (paper 002
//! integrates its models this way with step 2π/(1000 ω)), or adaptive
//! Dormand–Prince 5(4) with event location and dense output.
//!
//! Both share the right-hand side ([`rhs::Rhs`]: M factored once, each
//! stage two sparse products, one banded solve and one evaluation of the
//! force elements) and integrate the energy terms (load work, element work,
//! dissipation, circulatory work) with the method's own weights, so the
//! balance closes to the method's order.
//!
//! Adaptive control: when a switching function of a force element changes
//! sign within an accepted step, the event time is found by the Illinois
//! method on *re-integrated* trial steps from the step start (the
//! continuous extension only seeds the bracket), the step is cut there, the
//! event recorded, and integration continues in the new regime. Elements
//! hold their regime between commits while this integrator runs
//! ([`ForceElement::hold_regime`]), so a step's stages never straddle a
//! switch's kink or jump. Load discontinuities (impulse start/end, sudden
//! unbalance) are breakpoints: a step ends on each. Error control is the
//! standard mixed absolute/relative RMS norm with the PI step-size
//! controller of Hairer's DOPRI5 code (factor 0.9·err^(−0.17)·err_prev^(0.04),
//! limited to [0.2, 10], no growth right after a rejection): on oscillating
//! rotor responses it rejects far fewer steps than the plain err^(−1/5)
//! rule. Dense output is the method's 4th-order continuous extension
//! (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.6).
//!
//! Written here because the integrator must call the force elements and
//! their switching functions on the structural first-order form and report
//! the events.

pub(crate) mod rhs;
pub(crate) mod tableau;

use super::events::{Illinois, Slot, Switches};
use super::Elements;
use rhs::{Powers, Rhs};
use tableau::{Butcher, Solution, Tableau};

use super::stepper::{Clock, Observed, Snapshot, StateView, StepOutcome, Stepper, Totals};
use super::{bad_dof_spin, diagnose, displacement_stop, EnergyBalance, Event, Method};
use crate::linalg::Sparse;
use crate::solve::problem::{DopriOptions, Loads, RunSettings};
use crate::system::speed::SpeedProfile;
use crate::system::System;
use crate::SolveError;

/// How the step size is chosen.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Control<'a> {
    /// A fixed step h, s.
    Fixed(f64),
    /// Error control, event location and breakpoints.
    Adaptive(&'a DopriOptions),
}

/// The most stages a tableau may have (DOPRI5's seven).
const MAX_STAGES: usize = 7;

/// The stages of one step and their work buffers.
struct Stages {
    /// Stage powers (load, elements, dissipation, circulatory).
    p: [Powers; MAX_STAGES],
    /// Stage powers of each element, stage s at [s·ne, (s + 1)·ne).
    ep: Vec<f64>,
    /// Stage slopes: k_u (the stage velocity) and k_v (the stage acceleration).
    ku: Vec<Vec<f64>>,
    kv: Vec<Vec<f64>>,
    us: Vec<f64>,
    /// Work: the stage sums Σ_l a_sl k_l (and the error's Σ_l e_l k_l).
    du: Vec<f64>,
    dv: Vec<f64>,
    /// The step's solution.
    u1: Vec<f64>,
    v1: Vec<f64>,
    /// The dense output's coefficients of the step just taken, and
    /// whether they (or, without a continuous extension, the end's
    /// acceleration `a1`) are computed for the pending step.
    cont: Vec<[f64; 5]>,
    cont_ready: bool,
    a1: Vec<f64>,
}

/// The adaptive control's state.
#[derive(Debug, Clone)]
struct Adaptive {
    /// Proposed next step, s.
    h: f64,
    err_prev: f64,
    rejected_last: bool,
    steps: usize,
    rejected: usize,
    next_break: usize,
    /// The pending step's size before any event cut, its error, and
    /// whether a switch crossed in it.
    hh: f64,
    err: f64,
    crossed: bool,
}

/// An explicit Runge–Kutta method as a [`Stepper`].
pub(crate) struct Explicit<'a, M: Butcher> {
    method: std::marker::PhantomData<M>,
    sys: &'a System,
    control: Control<'a>,
    run: &'a RunSettings,
    rhs: Rhs<'a>,
    k_sym: Sparse,
    st: Stages,
    /// Current state and its acceleration (valid when `m.acc_ok`).
    u: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    /// What a snapshot saves besides u, v, a (and the switching functions
    /// at the start and the held spin).
    m: Memory,
    /// The pending step: start and length.
    pending: (f64, f64),
    etmp: Vec<f64>,
    /// Switching functions at the step start and end, and the state of
    /// a trial point.
    sw: Switches,
    ui: Vec<f64>,
    vi: Vec<f64>,
    breaks: Vec<f64>,
    holds: bool,
    /// An event located on a step that then stopped the run.
    stop_event: Option<Event>,
}

/// The explicit method's evolving state besides u, v, a.
#[derive(Clone)]
struct Memory {
    /// The method and the size (what a snapshot must match).
    name: &'static str,
    n: usize,
    /// The fixed step's clock (the start time t0 for both controls); the
    /// time of the current state.
    clock: Clock,
    t: f64,
    /// Whether the acceleration is up to date, the spin recorded with the
    /// state, and the first stage's powers (FSAL).
    acc_ok: bool,
    spin: (f64, f64),
    p0: Powers,
    ep0: Vec<f64>,
    last_h: f64,
    e0: (f64, f64),
    work: Powers,
    el_work: Vec<f64>,
    ad: Adaptive,
}

impl<'a, M: Butcher> Explicit<'a, M> {
    const TAB: &'static Tableau = M::TAB;

    /// Set up the run from (u0, v0) at time `t0` (zeros when `None`):
    /// the right-hand side, the first stage, and the elements' history
    /// committed at the start.
    pub(crate) fn new(
        sys: &'a System,
        (control, run): (Control<'a>, &'a RunSettings),
        loads: &'a Loads,
        elements: &mut Elements,
        (t0, initial): super::stepper::Start<'_>,
    ) -> Result<Self, SolveError> {
        let n = sys.n();
        let (rhs, k_sym) = Rhs::new(sys, loads, elements, &run.speed, run.spin_dof)?;
        let (u, v) = super::initial_state(n, initial)?;
        const { assert!(M::TAB.stages() <= MAX_STAGES, "at most 7 stages") };
        let tab = Self::TAB;
        let ns = tab.stages();
        let ne = elements.len();
        let st = Stages {
            p: [[0.0; 4]; MAX_STAGES],
            ep: vec![0.0; ns * ne],
            ku: vec![vec![0.0; n]; ns],
            kv: vec![vec![0.0; n]; ns],
            us: vec![0.0; n],
            du: vec![0.0; n],
            dv: vec![0.0; n],
            u1: vec![0.0; n],
            v1: vec![0.0; n],
            cont: vec![[0.0; 5]; if tab.dense.is_some() { 2 * n } else { 0 }],
            cont_ready: false,
            a1: vec![0.0; n],
        };
        let h0 = match control {
            Control::Fixed(h) => h,
            Control::Adaptive(o) => o.h0.min(o.h_max),
        };
        let mut ex = Explicit {
            method: std::marker::PhantomData,
            sys,
            control,
            run,
            rhs,
            k_sym,
            st,
            a: vec![0.0; n],
            m: Memory {
                name: tab.name,
                n,
                clock: Clock::new(h0, t0),
                t: t0,
                acc_ok: false,
                spin: (0.0, 0.0),
                p0: [0.0; 4],
                ep0: vec![0.0; ne],
                last_h: h0,
                e0: (0.0, 0.0),
                work: [0.0; 4],
                el_work: vec![0.0; ne],
                ad: Adaptive {
                    h: h0,
                    // PI control (Hairer, Nørsett & Wanner, §IV.2; DOPRI5's β = 0.04)
                    err_prev: 1e-4,
                    rejected_last: false,
                    steps: 0,
                    rejected: 0,
                    next_break: 0,
                    hh: h0,
                    err: 0.0,
                    crossed: false,
                },
            },
            pending: (t0, h0),
            etmp: vec![0.0; n],
            sw: Switches::new(elements),
            ui: vec![0.0; n],
            vi: vec![0.0; n],
            breaks: loads.breakpoints(),
            holds: false,
            stop_event: None,
            u,
            v,
        };
        match control {
            Control::Fixed(_) => ex.start_fixed(elements),
            Control::Adaptive(_) => ex.start_adaptive(elements),
        }
        Ok(ex)
    }

    /// RK4's start: the acceleration, the commits, the held spin.
    fn start_fixed(&mut self, elements: &mut Elements) {
        let t0 = self.m.clock.t0;
        self.m.e0 = super::energies(&self.sys.m, &self.k_sym, &self.u, &self.v, &mut self.etmp);
        self.rhs.eval(elements, t0, &self.u, &self.v, &mut self.a);
        self.m.acc_ok = true;
        self.m.spin = self.rhs.spin_pair(t0, &self.u, &self.v);
        self.rhs
            .commit_all(elements, &self.u, &self.v, t0, self.m.spin);
        self.rhs.update_hold(elements, &mut self.v);
    }

    /// DOPRI5's start: the first stage, the switching functions, the
    /// regime held from the first commit, the held spin.
    fn start_adaptive(&mut self, elements: &mut Elements) {
        let t0 = self.m.clock.t0;
        let drive = self.drive();
        self.m.p0 = self.rhs.eval(elements, t0, &self.u, &self.v, &mut self.a);
        self.m.acc_ok = true;
        self.m.ep0.copy_from_slice(&self.rhs.el_power);
        self.m.e0 = super::energies(&self.sys.m, &self.k_sym, &self.u, &self.v, &mut self.etmp);
        self.sw
            .eval(Slot::Start, elements, (t0, &self.u, &self.v), drive);
        // elements hold their regime between commits (see
        // ForceElement::hold_regime): the first commit fixes it, and the first
        // stage is evaluated again in it
        self.holds = elements
            .iter_mut()
            .fold(false, |any, e| e.hold_regime(true) | any);
        self.m.spin = self.rhs.spin_pair(t0, &self.u, &self.v);
        self.rhs
            .commit_all(elements, &self.u, &self.v, t0, self.m.spin);
        if self.holds {
            self.first_stage(elements, t0);
        }
        if self.rhs.update_hold(elements, &mut self.v) {
            self.first_stage(elements, t0);
            self.sw
                .eval(Slot::Start, elements, (t0, &self.u, &self.v), drive);
        }
    }

    /// The first stage (acceleration and powers) at the current state.
    fn first_stage(&mut self, elements: &Elements, t: f64) {
        self.m.p0 = self.rhs.eval(elements, t, &self.u, &self.v, &mut self.a);
        self.m.ep0.copy_from_slice(&self.rhs.el_power);
    }

    /// The stages of a step of size h from (t, u, v) and its solution into
    /// (st.u1, st.v1); returns the error norm for an embedded pair (0
    /// otherwise). The first stage is (v, a) with powers p0 for a FSAL
    /// method, evaluated here otherwise.
    fn stages(&mut self, elements: &Elements, t: f64, h: f64) -> f64 {
        let tab = Self::TAB;
        let st = &mut self.st;
        let ne = elements.len();
        st.ku[0].copy_from_slice(&self.v);
        if matches!(tab.solution, Solution::Fsal) {
            st.kv[0].copy_from_slice(&self.a);
            st.p[0] = self.m.p0;
            st.ep[..ne].copy_from_slice(&self.m.ep0);
        } else {
            let powers = (&mut st.p[0], &mut st.ep[..ne]);
            self.rhs
                .eval_into(elements, t, &self.u, &self.v, &mut st.kv[0], powers);
        }
        if tab.stages() == 4 {
            // a four-stage tableau (RK4) stage by stage, each compiled with its
            // row as constants: a loop over s kept them data, ~140
            // instructions a stage on a 5-DOF model (callgrind)
            self.stage(elements, (t, h), 1);
            self.stage(elements, (t, h), 2);
            self.stage(elements, (t, h), 3);
        } else {
            // a long one (DOPRI5) as a loop: unrolled, its six stages' code
            // overflowed the instruction cache (3× the I1 misses, +5 % time
            // at 0.5 % fewer instructions)
            for s in 1..tab.stages() {
                self.stage(elements, (t, h), s);
            }
        }
        let st = &mut self.st;
        solution(tab, st, h, (&self.u, &self.v));
        match tab.error {
            Some(e) => error_norm(e, st, h, (&self.u, &self.v), self.control),
            None => 0.0,
        }
    }

    /// Stage s ≥ 1 of a step of size h from (t, u, v).
    #[inline(always)]
    fn stage(&mut self, elements: &Elements, (t, h): (f64, f64), s: usize) {
        let tab = Self::TAB;
        let st = &mut self.st;
        stage_state(tab, st, s, h, (&self.u, &self.v));
        let (ku, kv) = (&st.ku[s], &mut st.kv[s]);
        // the powers straight into their slots (a returned array came back
        // through a temporary whose wide reload stalled; a copy of the
        // element powers was a memcpy call a stage)
        let ne = self.m.ep0.len();
        let powers = (&mut st.p[s], &mut st.ep[s * ne..(s + 1) * ne]);
        self.rhs
            .eval_into(elements, t + tab.c[s] * h, &st.us, ku, kv, powers);
    }

    /// Energy increments of the step just taken, in total and by element,
    /// with the method's weights: (h/divisor)·Σ w_l p_l, or h·Σ b_l p_l
    /// over the stages before the last for a FSAL method.
    fn step_work(&mut self, h: f64) {
        let tab = Self::TAB;
        let (c, wt): (f64, &[f64]) = match &tab.solution {
            Solution::Weighted { divisor, weights } => (h / divisor, weights),
            Solution::Fsal => (h, tab.a[tab.stages() - 1]),
        };
        let (st, ne) = (&self.st, self.m.el_work.len());
        // indexed over the weights (a constant count): the loops unroll
        #[allow(clippy::needless_range_loop)]
        for (q, w) in self.m.work.iter_mut().enumerate() {
            let mut s = wt[0] * st.p[0][q];
            for l in 1..wt.len() {
                s += wt[l] * st.p[l][q];
            }
            *w += c * s;
        }
        #[allow(clippy::needless_range_loop)]
        for (e, w) in self.m.el_work.iter_mut().enumerate() {
            let mut s = wt[0] * st.ep[e];
            for l in 1..wt.len() {
                s += wt[l] * st.ep[l * ne + e];
            }
            *w += c * s;
        }
    }

    /// Switching functions at the end of a trial step of size `tau` from the
    /// current state, into g1.
    fn trial(&mut self, elements: &Elements, tau: f64) {
        let t = self.m.t;
        self.stages(elements, t, tau);
        self.sw.eval(
            Slot::End,
            elements,
            (t + tau, &self.st.u1, &self.st.v1),
            self.drive(),
        );
    }

    /// The crossing of switching function k inside the step (t, t + h] on the
    /// step's continuous extension: Illinois on g_k(interpolated state) from
    /// the bracket to `tol`; returns its end on hi's side. Evaluates
    /// switching functions only.
    fn interpolant_root(
        &mut self,
        elements: &Elements,
        (h, k): (f64, usize),
        mut il: Illinois,
    ) -> f64 {
        let t = self.m.t;
        for _ in 0..100 {
            if il.done() {
                break;
            }
            let tau = il.next();
            interpolate(&self.st, h, tau / h, &mut self.ui, &mut self.vi);
            self.sw.eval(
                Slot::Trial,
                elements,
                (t + tau, &self.ui, &self.vi),
                self.drive(),
            );
            il.update(tau, self.sw.gs[k]);
        }
        il.hi.0
    }

    /// Locate the crossing of switch k in the accepted step of size hh and
    /// cut the step just past it (the stages end there); returns the step
    /// taken and the event with its element.
    fn locate(&mut self, elements: &Elements, hh: f64, k: usize) -> (f64, (Event, usize)) {
        let event_tol = match self.control {
            Control::Adaptive(o) => o.event_tol,
            Control::Fixed(_) => 1e-12,
        };
        // Illinois on τ ∈ (0, hh] with re-integrated trial steps, seeded by
        // the crossing on the step's continuous extension (switching
        // functions only, no right-hand sides): a bracket of ±4e-6·hh around
        // it (on paper 002's looseness the extension's crossing is within
        // 6e-7·hh of the re-integrated one), each side confirmed on a
        // re-integrated step, leaves Illinois a nearly linear g_k to close to
        // event_tol. Where the extension is off by more, the bracket keeps
        // what the trials confirmed and Illinois goes on as without the seed.
        let mut il = Illinois::new((0.0, self.sw.g0[k]), (hh, self.sw.g1[k]), event_tol * hh);
        dense_coefficients(Self::TAB, &mut self.st, hh, (&self.u, &self.v));
        let seed = self.interpolant_root(elements, (hh, k), il);
        let mut last = hh; // where the stages in `st` end
        for probe in [seed - 4e-6 * hh, seed + 4e-6 * hh] {
            if probe <= il.lo.0 || probe >= il.hi.0 {
                continue;
            }
            self.trial(elements, probe);
            last = probe;
            il.place(probe, self.sw.g1[k]);
        }
        for _ in 0..100 {
            if il.done() {
                break;
            }
            let tau = il.next();
            self.trial(elements, tau);
            last = tau;
            il.update(tau, self.sw.g1[k]);
        }
        // end the step just past the crossing, in the new regime (the
        // stages already are there when the last trial was that side)
        let (lo, hi) = (il.lo, il.hi);
        let taken = hi.0;
        if last != taken {
            self.trial(elements, taken);
        }
        (taken, self.sw.event(k, self.m.t + 0.5 * (lo.0 + hi.0)))
    }

    /// The speed profile and the drive's spin DOF.
    fn drive(&self) -> (&'a SpeedProfile, Option<usize>) {
        (&self.run.speed, self.run.spin_dof)
    }

    /// One fixed step.
    fn step_fixed(&mut self, elements: &Elements, h: f64) -> StepOutcome {
        // t + h, not (k + 1)·h: the latter moves RK4 results by round-off,
        // which flips paper002_rk4_crosscheck's sensitive absorber case
        let t = self.m.clock.t();
        let t1 = t + h;
        self.stages(elements, t, h);
        let limit = self.run.displacement_limit;
        if let Some(dof) = bad_dof_spin(&self.st.u1, limit, self.run.spin_dof) {
            return self.stop(elements, Method::Rk4, (h, t1), dof);
        }
        self.step_work(h);
        self.pending = (t, h);
        self.m.ad.hh = h;
        StepOutcome::Step
    }

    /// A displacement beyond the limit (or not finite) at the end of a step
    /// (h, t): the diagnosis.
    fn stop(
        &self,
        elements: &Elements,
        method: Method,
        (h, t): (f64, f64),
        dof: usize,
    ) -> StepOutcome {
        let at = (dof, self.st.u1[dof], self.run.displacement_limit);
        displacement_stop(self.sys, elements, method, (h, t), at)
    }

    /// One adaptive step ending at `t_stop` at the latest: rejected trials,
    /// then the event check on the accepted one.
    fn step_adaptive(&mut self, elements: &Elements, o: &DopriOptions, t_stop: f64) -> StepOutcome {
        let t = self.m.t;
        loop {
            if self.m.ad.steps + self.m.ad.rejected >= o.max_steps {
                return StepOutcome::Limit(diagnose(
                    self.sys,
                    elements,
                    Method::Dopri,
                    self.m.last_h,
                    t,
                    &format!("step limit {} reached", o.max_steps),
                ));
            }
            let breaks = &self.breaks;
            let mut nb = self.m.ad.next_break;
            while nb < breaks.len() && breaks[nb] <= t * (1.0 + 1e-15) {
                nb += 1;
            }
            self.m.ad.next_break = nb;
            let mut hh = self.m.ad.h.min(t_stop - t);
            if let Some(&b) = breaks.get(nb) {
                // land exactly on the next load discontinuity
                if b - t < hh {
                    hh = b - t;
                }
            }
            let err = self.stages(elements, t, hh);
            if !err.is_finite() || err > 1.0 {
                self.m.ad.rejected += 1;
                let h = hh * (0.9 * err.powf(-0.17)).clamp(0.2, 1.0);
                self.m.ad.h = h;
                self.m.ad.rejected_last = true;
                if h.is_nan() || h <= 1e-14 * t.max(1e-9) {
                    return StepOutcome::Diverged(diagnose(
                        self.sys,
                        elements,
                        Method::Dopri,
                        hh,
                        t,
                        "step size underflow",
                    ));
                }
                continue;
            }
            self.m.ad.hh = hh;
            self.m.ad.err = err;
            return self.accept_trial(elements, hh);
        }
    }

    /// The event check on an accepted trial step of size hh.
    fn accept_trial(&mut self, elements: &Elements, hh: f64) -> StepOutcome {
        let t = self.m.t;
        self.sw.eval(
            Slot::End,
            elements,
            (t + hh, &self.st.u1, &self.st.v1),
            self.drive(),
        );
        let crossing = self.sw.crossing();
        self.m.ad.crossed = crossing.is_some();
        let (taken, event) = match crossing {
            Some(k) => {
                let (taken, event) = self.locate(elements, hh, k);
                (taken, Some(event))
            }
            None => (hh, None),
        };
        if let Some(dof) = bad_dof_spin(&self.st.u1, self.run.displacement_limit, self.run.spin_dof)
        {
            self.stop_event = event.map(|(e, _)| e);
            return self.stop(elements, Method::Dopri, (taken, t + taken), dof);
        }
        self.step_work(taken);
        self.pending = (t, taken);
        match event {
            Some((event, element)) => StepOutcome::Event { event, element },
            None => StepOutcome::Step,
        }
    }

    /// Move a fixed step's state to its end.
    fn accept_fixed(&mut self, elements: &mut Elements) {
        let (t, h) = self.pending;
        let t1 = t + h;
        std::mem::swap(&mut self.u, &mut self.st.u1);
        std::mem::swap(&mut self.v, &mut self.st.v1);
        self.m.clock.k += 1;
        self.m.t = t1;
        self.m.last_h = h;
        self.m.acc_ok = false;
        self.m.spin = self.rhs.spin_pair(t1, &self.u, &self.v);
        self.rhs
            .commit_all(elements, &self.u, &self.v, t1, self.m.spin);
        // a spin that stuck at this step end (paper 004 eq. 20) stops here
        self.rhs.update_hold(elements, &mut self.v);
    }

    /// Move an adaptive step's state to its end (FSAL), commit, and choose
    /// the next step.
    fn accept_adaptive(&mut self, elements: &mut Elements, o: &DopriOptions) {
        let (_, taken) = self.pending;
        self.m.t += taken;
        self.m.last_h = taken;
        let t = self.m.t;
        self.u.copy_from_slice(&self.st.u1);
        self.v.copy_from_slice(&self.st.v1);
        // FSAL: the last stage was evaluated at this very (t, u, v) and
        // before the commit, as a fresh evaluation here would be (the
        // same numbers bit for bit, one evaluation per step fewer)
        let last = Self::TAB.stages() - 1;
        let ne = self.m.ep0.len();
        self.a.copy_from_slice(&self.st.kv[last]);
        self.m.p0 = self.st.p[last];
        self.m
            .ep0
            .copy_from_slice(&self.st.ep[last * ne..(last + 1) * ne]);
        // ... unless a switch crossed: the commit then moves a held regime
        // to its new side, whose law the last stage (the old side's) did
        // not see
        let switched = self.holds && self.sw.crossing().is_some();
        std::mem::swap(&mut self.sw.g0, &mut self.sw.g1);
        self.m.spin = self.rhs.spin_pair(t, &self.u, &self.v);
        self.rhs
            .commit_all(elements, &self.u, &self.v, t, self.m.spin);
        // the spin stuck or slips again (paper 004 eq. 20): the state,
        // the accelerations and the switching functions of the new regime
        if self.rhs.update_hold(elements, &mut self.v) {
            self.first_stage(elements, t);
            self.sw
                .eval(Slot::Start, elements, (t, &self.u, &self.v), self.drive());
        } else if switched {
            self.first_stage(elements, t);
        }
        self.m.ad.steps += 1;
        let ad = &mut self.m.ad;
        if !ad.crossed {
            let e = ad.err.max(1e-10);
            let grow = (0.9 * e.powf(-0.17) * ad.err_prev.powf(0.04)).clamp(0.2, 10.0);
            ad.h = (ad.hh
                * if ad.rejected_last {
                    grow.min(1.0)
                } else {
                    grow
                })
            .min(o.h_max);
            ad.err_prev = e.max(1e-4);
        }
        ad.rejected_last = false;
    }
}

/// Stage s's state into (st.us, st.ku[s]): u + h Σ_l a_sl k_u,l and
/// v + h Σ_l a_sl k_v,l (the stage velocity is the next displacement slope:
/// written there directly).
#[inline(always)]
fn stage_state(tab: &Tableau, st: &mut Stages, s: usize, h: f64, (u, v): (&[f64], &[f64])) {
    // the row's nonzero couplings (l, a_sl), in order
    let mut terms = tab.a[s].iter().enumerate().filter(|(_, &c)| c != 0.0);
    let Some((l0, &c0)) = terms.next() else {
        // no coupling: the stage is at the step's start
        st.us.copy_from_slice(u);
        st.ku[s].copy_from_slice(v);
        return;
    };
    if !tab.sum_from_zero && terms.clone().next().is_none() {
        // the classic formula u + (a h) k in one pass (a h k rounds the same
        // as h (a k): a is a power of two or one in RK4's rows)
        let (prev, next) = st.ku.split_at_mut(s);
        let (kul, kvl) = (&prev[l0], &st.kv[l0]);
        for ((((us, vs), u), v), (du, dv)) in st
            .us
            .iter_mut()
            .zip(next[0].iter_mut())
            .zip(u)
            .zip(v)
            .zip(kul.iter().zip(kvl))
        {
            *us = u + h * (c0 * du);
            *vs = v + h * (c0 * dv);
        }
        return;
    }
    // Σ_l a_sl k_l accumulated stage by stage in (du, dv): per entry the
    // same sums in the same order as a loop over l inside i, but whole
    // slices at a time (the first term as 0 + c x: the sums of a zeroed
    // buffer, without the memset whose wide stores the next loads waited for)
    let zero = if tab.sum_from_zero { 0.0 } else { -0.0 };
    first(&mut st.du, zero, c0, &st.ku[l0]);
    first(&mut st.dv, zero, c0, &st.kv[l0]);
    for (l, &c) in terms {
        axpy(&mut st.du, c, &st.ku[l]);
        axpy(&mut st.dv, c, &st.kv[l]);
    }
    for ((us, u), du) in st.us.iter_mut().zip(u).zip(&st.du) {
        *us = u + h * du;
    }
    for ((vs, v), dv) in st.ku[s].iter_mut().zip(v).zip(&st.dv) {
        *vs = v + h * dv;
    }
}

/// The step's solution into (st.u1, st.v1).
#[inline(always)]
fn solution(tab: &Tableau, st: &mut Stages, h: f64, (u, v): (&[f64], &[f64])) {
    match tab.solution {
        Solution::Fsal => {
            // the last stage is the solution
            let last = tab.stages() - 1;
            st.u1.copy_from_slice(&st.us);
            st.v1.copy_from_slice(&st.ku[last]);
        }
        Solution::Weighted { divisor, weights } => {
            combine(&mut st.u1, u, &st.ku, weights, h / divisor);
            combine(&mut st.v1, v, &st.kv, weights, h / divisor);
        }
    }
}

/// y + c Σ_l w_l k_l into `out` (the sum from its first term, in stage order).
#[inline(always)]
fn combine(out: &mut [f64], y: &[f64], k: &[Vec<f64>], w: &[f64], c: f64) {
    if let [k1, k2, k3, k4] = k {
        // four stages (RK4): one pass
        let [w1, w2, w3, w4] = [w[0], w[1], w[2], w[3]];
        let iter = out
            .iter_mut()
            .zip(y)
            .zip(k1.iter().zip(k2))
            .zip(k3.iter().zip(k4));
        for (((o, y), (k1, k2)), (k3, k4)) in iter {
            *o = y + c * (w1 * k1 + w2 * k2 + w3 * k3 + w4 * k4);
        }
        return;
    }
    for (i, (o, y)) in out.iter_mut().zip(y).enumerate() {
        let mut s = w[0] * k[0][i];
        for (wl, kl) in w.iter().zip(k).skip(1) {
            s += wl * kl[i];
        }
        *o = y + c * s;
    }
}

/// The mixed absolute/relative RMS norm of the embedded error estimate.
#[inline(always)]
fn error_norm(
    e: &[f64],
    st: &mut Stages,
    h: f64,
    (u, v): (&[f64], &[f64]),
    control: Control<'_>,
) -> f64 {
    let Control::Adaptive(o) = control else {
        return 0.0;
    };
    let n = u.len();
    first(&mut st.du, 0.0, e[0], &st.ku[0]);
    first(&mut st.dv, 0.0, e[0], &st.kv[0]);
    // over the (constant) weights, zero ones skipped: the loop unrolls
    for (l, &c) in e.iter().enumerate().skip(1) {
        if c != 0.0 {
            axpy(&mut st.du, c, &st.ku[l]);
            axpy(&mut st.dv, c, &st.kv[l]);
        }
    }
    let mut acc = 0.0;
    for i in 0..n {
        let (eu, ev) = (st.du[i], st.dv[i]);
        let su = o.atol + o.rtol * u[i].abs().max(st.u1[i].abs());
        let sv = o.atol + o.rtol * v[i].abs().max(st.v1[i].abs());
        acc += (h * eu / su).powi(2) + (h * ev / sv).powi(2);
    }
    (acc / (2 * n) as f64).sqrt()
}

/// y = z + c x (z = 0: bit for bit a zeroed y after [`axpy`]; z = −0: the
/// first term itself).
#[inline(always)]
fn first(y: &mut [f64], z: f64, c: f64, x: &[f64]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y = z + c * x;
    }
}

/// y += c x.
#[inline(always)]
fn axpy(y: &mut [f64], c: f64, x: &[f64]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y += c * x;
    }
}

/// The dense output's coefficients (y₀, r₂, r₃, r₄, r₅) of each component
/// of the step of size h from (u, v) to (st.u1, st.v1), u's then v's, into
/// `st.cont`: computed once per step however many output points it holds.
#[inline(always)]
fn dense_coefficients(tab: &Tableau, st: &mut Stages, h: f64, (u, v): (&[f64], &[f64])) {
    let Some(d) = tab.dense else {
        return;
    };
    let n = u.len();
    for i in 0..n {
        st.cont[i] = dense_component(d, h, (u[i], st.u1[i]), &st.ku, i);
        st.cont[n + i] = dense_component(d, h, (v[i], st.v1[i]), &st.kv, i);
    }
}

/// One component's (y₀, r₂, r₃, r₄, r₅) from its ends and stage slopes k
/// (inlined where the coefficients d are constants: the sum unrolls).
#[inline(always)]
fn dense_component(d: &[f64], h: f64, (y0, y1): (f64, f64), k: &[Vec<f64>], i: usize) -> [f64; 5] {
    let last = d.len() - 1;
    let r2 = y1 - y0;
    let r3 = h * k[0][i] - r2;
    let r4 = r2 - h * k[last][i] - r3;
    let mut r5 = 0.0;
    #[allow(clippy::needless_range_loop)]
    for l in 0..d.len() {
        r5 += d[l] * k[l][i];
    }
    [y0, r2, r3, r4, r5]
}

/// Dense output at θ ∈ [0, 1] of the step of size h whose coefficients
/// [`dense_coefficients`] wrote: (u(t + θh), v(t + θh)).
fn interpolate(st: &Stages, h: f64, theta: f64, ui: &mut [f64], vi: &mut [f64]) {
    let t1 = 1.0 - theta;
    let at = |&[y0, r2, r3, r4, r5]: &[f64; 5]| -> f64 {
        y0 + theta * (r2 + t1 * (r3 + theta * (r4 + t1 * h * r5)))
    };
    let n = ui.len();
    for (y, c) in ui.iter_mut().zip(&st.cont[..n]) {
        *y = at(c);
    }
    for (y, c) in vi.iter_mut().zip(&st.cont[n..]) {
        *y = at(c);
    }
}

impl<M: Butcher> Stepper for Explicit<'_, M> {
    fn time(&self) -> f64 {
        self.m.t
    }

    fn finished(&mut self, t_stop: f64) -> bool {
        match self.control {
            Control::Fixed(_) => self.m.clock.finished(t_stop),
            Control::Adaptive(_) => self.m.t >= t_stop * (1.0 - 1e-15),
        }
    }

    fn step(&mut self, elements: &mut Elements, t_stop: f64) -> Result<StepOutcome, SolveError> {
        self.st.cont_ready = false;
        Ok(match self.control {
            Control::Fixed(h) => self.step_fixed(elements, h),
            Control::Adaptive(o) => self.step_adaptive(elements, o, t_stop),
        })
    }

    fn locates_events(&self) -> bool {
        matches!(self.control, Control::Adaptive(_))
    }

    fn stop_event(&mut self) -> Option<Event> {
        self.stop_event.take()
    }

    fn pending(&self) -> (f64, f64) {
        self.pending
    }

    fn dense(
        &mut self,
        elements: &Elements,
        (t, theta): (f64, f64),
        u: &mut [f64],
        v: &mut [f64],
        a: Option<&mut [f64]>,
    ) -> (f64, f64) {
        let (_, h) = self.pending;
        let st = &mut self.st;
        if Self::TAB.dense.is_some() {
            if !st.cont_ready {
                dense_coefficients(Self::TAB, st, h, (&self.u, &self.v));
                st.cont_ready = true;
            }
            interpolate(st, h, theta, u, v);
        } else {
            // cubic Hermite on (u, v) and (v, a) of the step's ends; the
            // end's acceleration evaluated once per step (a at the start is
            // the first stage's slope)
            if !st.cont_ready {
                let t1 = self.pending.0 + h;
                self.rhs.eval(elements, t1, &st.u1, &st.v1, &mut st.a1);
                st.cont_ready = true;
            }
            for i in 0..u.len() {
                let (a0, a1) = (st.kv[0][i], st.a1[i]);
                u[i] = super::hermite(theta, h, (self.u[i], self.v[i]), (st.u1[i], st.v1[i]));
                v[i] = super::hermite(theta, h, (self.v[i], a0), (st.v1[i], a1));
            }
        }
        if let Some(a) = a {
            self.rhs.eval(elements, t, u, v, a);
        }
        self.rhs.spin_pair(t, u, v)
    }

    fn accept(&mut self, elements: &mut Elements) {
        match self.control {
            Control::Fixed(_) => self.accept_fixed(elements),
            Control::Adaptive(o) => self.accept_adaptive(elements, o),
        }
    }

    fn last_step(&self) -> f64 {
        self.m.last_h
    }

    fn record_slack(&self) -> f64 {
        match self.control {
            Control::Fixed(h) => 1e-12 * h,
            Control::Adaptive(_) => 0.0,
        }
    }

    fn planned_steps(&self, t_stop: f64) -> Option<usize> {
        match self.control {
            Control::Fixed(_) => Some(self.m.clock.steps_to(t_stop)),
            Control::Adaptive(_) => None,
        }
    }

    fn observed(&mut self) -> Observed<'_> {
        Observed::Global(&self.u, &self.v, self.m.spin)
    }

    fn state(&mut self, elements: &Elements, acceleration: bool) -> StateView<'_> {
        if acceleration && !self.m.acc_ok {
            self.rhs
                .eval(elements, self.m.t, &self.u, &self.v, &mut self.a);
            self.m.acc_ok = true;
        }
        StateView {
            t: self.m.t,
            u: &self.u,
            v: &self.v,
            a: &self.a,
            spin: self.m.spin,
        }
    }

    fn save(&mut self, elements: &Elements) -> Snapshot {
        let uva = (self.u.clone(), self.v.clone(), self.a.clone());
        let memory = (self.m.clone(), self.sw.g0.clone(), self.rhs.held());
        Snapshot::new(self.m.t, uva, elements, memory)
    }

    fn restore(&mut self, snapshot: &Snapshot, elements: &mut Elements) -> Result<(), SolveError> {
        let (name, n) = (Self::TAB.name, self.u.len());
        let fits = |(m, _, _): &(Memory, Vec<f64>, bool)| m.name == name && m.n == n;
        let (m, g0, held) = snapshot.restore_into(elements, name, fits)?;
        self.u.copy_from_slice(&snapshot.u);
        self.v.copy_from_slice(&snapshot.v);
        self.a.copy_from_slice(&snapshot.a);
        (self.m, self.sw.g0) = (m, g0);
        self.rhs.set_held(held);
        Ok(())
    }

    fn finish(&mut self, elements: &mut Elements) -> Totals {
        if self.holds {
            for e in elements.iter_mut() {
                e.hold_regime(false);
            }
        }
        let e1 = super::energies(&self.sys.m, &self.k_sym, &self.u, &self.v, &mut self.etmp);
        if let Control::Fixed(_) = self.control {
            let t = self.m.clock.t();
            self.rhs.eval(elements, t, &self.u, &self.v, &mut self.a);
        }
        Totals {
            rejected_steps: self.m.ad.rejected,
            factorizations: 1,
            energy: EnergyBalance::close(self.m.work, self.m.e0, e1),
            element_works: super::named_works(elements, &self.m.el_work),
            final_state: (self.u.clone(), self.v.clone(), self.a.clone()),
            ..Totals::default()
        }
    }
}
