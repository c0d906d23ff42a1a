//! The model → problem step: from a validated model and its assembled
//! system to the [`TransientProblem`] a transient run integrates — the
//! integrator and its settings, the loads, the force elements, the probes
//! and the initial state — with the documented defaults. Errors name the
//! field. The linear analyses take what they need from here
//! ([`ball_bearing_elements`] for the static equilibrium, [`speed_profile`]),
//! and the integrators in `solve::transient` take the problem.

mod elements;
mod loads;
mod options;
mod probes;
mod start;

pub use elements::{ball_bearing_dofs, ball_bearing_elements, contact_rotor_dofs};
pub use loads::Loads;
pub(crate) use options::coefficients;
pub use options::{
    Control, DopriOptions, Integrator, NewmarkOptions, Rk4Options, RunSettings, Scheme,
};
pub use probes::{Probe, ProbeKind};

use crate::forces::ForceElement;
use crate::model::{FrictionModel, Method, Model};
use crate::system::speed::SpeedProfile;
use crate::system::System;
use crate::InputError;

/// An initial state: displacements and velocities of every DOF (`None`:
/// at rest, undeformed).
pub type Initial = Option<(Vec<f64>, Vec<f64>)>;

/// Everything a transient run of a model needs, built once from the model
/// ([`TransientProblem::from_model`]) or by hand.
#[derive(Debug)]
pub struct TransientProblem {
    /// Integrator and its options (with the settings every run shares,
    /// [`Integrator::run`]).
    pub integrator: Integrator,
    /// External loads.
    pub loads: Loads,
    /// Recorded channels.
    pub probes: Vec<Probe>,
    /// Initial displacement and velocity, m and m/s (rad, rad/s) for every
    /// DOF (`None`: at rest, undeformed).
    pub initial: Initial,
    /// Nonlinear force elements: the model's contacts in file order, then
    /// the supports' nonlinear parts, then a drive.
    pub elements: Vec<Box<dyn ForceElement>>,
}

/// The integrator of `[solver]` with its options and defaults.
fn model_integrator(s: &crate::model::Solver, speed: &SpeedProfile) -> Integrator {
    let t_end = s.t_end;
    let limit = s.displacement_limit.unwrap_or(1.0);
    match s.method {
        Method::Newmark | Method::Hht | Method::GeneralizedAlpha => {
            let mut o = NewmarkOptions::new(s.dt.unwrap_or(f64::NAN), t_end, speed.clone());
            o.scheme = match s.method {
                Method::Hht => Scheme::Hht {
                    alpha: s.alpha.unwrap_or(-0.05),
                },
                Method::GeneralizedAlpha => Scheme::GeneralizedAlpha {
                    rho_inf: s.rho_inf.unwrap_or(0.9),
                },
                _ => Scheme::Newmark,
            };
            o.run.record_every = s.record_every.unwrap_or(1);
            o.run.output_dt = s.output_dt;
            o.run.record_from = s.record_from;
            o.newton_tol = s.newton_tol.unwrap_or(o.newton_tol);
            o.max_newton = s.max_newton.unwrap_or(o.max_newton);
            o.max_augmentations = s.max_augmentations.unwrap_or(o.max_augmentations);
            o.run.displacement_limit = limit;
            Integrator::Implicit(o)
        }
        Method::Rk4 => {
            let mut o = Rk4Options::new(s.dt.unwrap_or(f64::NAN), t_end, speed.clone());
            o.run.record_every = s.record_every.unwrap_or(1);
            o.run.output_dt = s.output_dt;
            o.run.record_from = s.record_from;
            o.run.displacement_limit = limit;
            Integrator::Rk4(o)
        }
        Method::Dopri5 => {
            let mut o = DopriOptions::new(t_end, speed.clone());
            o.rtol = s.rtol.unwrap_or(o.rtol);
            o.atol = s.atol.unwrap_or(o.atol);
            o.h0 = s.h0.unwrap_or(o.h0);
            o.h_max = s.h_max.unwrap_or(o.h_max);
            o.max_steps = s.max_steps.unwrap_or(o.max_steps);
            o.event_tol = s.event_tol.unwrap_or(o.event_tol);
            o.run.record_every = s.record_every.unwrap_or(1);
            o.run.output_dt = s.output_dt;
            o.run.record_from = s.record_from;
            o.run.displacement_limit = limit;
            Integrator::Dopri(o)
        }
    }
}

/// The rules of a non-ideal drive's spin friction, and the implicit
/// methods' step, checked before anything is built.
fn check_run_rules(
    model: &Model,
    s: &crate::model::Solver,
    integrator: &Integrator,
    has_drive: bool,
) -> Result<(), InputError> {
    let t_end = s.t_end;
    let spin_coulomb = model
        .contacts
        .iter()
        .enumerate()
        .filter(|(_, c)| c.friction > 0.0 && c.friction_model == FrictionModel::SpinCoulomb)
        .map(|(i, _)| i)
        .collect::<Vec<_>>();
    if has_drive && spin_coulomb.len() > 1 {
        return Err(err(
            format!("contact[{}].friction_model", spin_coulomb[1]),
            "with a non-ideal drive at most one contact may use \"spin_coulomb\" (eq. 20's stick holds the spin against one contact's friction); use \"spin_tanh\" for the others",
        ));
    }
    if has_drive && !spin_coulomb.is_empty() && matches!(integrator, Integrator::Implicit(_)) {
        return Err(err(
            format!("contact[{}].friction_model", spin_coulomb[0]),
            "\"spin_coulomb\" on a non-ideal drive needs an explicit method, \"dopri5\" or \"rk4\" (the stick rule of paper 004 eq. 20 is a constraint of their acceleration solve); use \"spin_tanh\" with an implicit method",
        ));
    }
    if let Integrator::Implicit(o) = &integrator {
        if o.dt > t_end {
            return Err(err(
                "solver.dt",
                format!("is longer than t_end = {t_end} s"),
            ));
        }
    }
    Ok(())
}

impl TransientProblem {
    /// Build the run of a validated model on its assembled system. Errors
    /// name the field (the caller adds file and position).
    pub fn from_model(model: &Model, sys: &System) -> Result<TransientProblem, InputError> {
        let s = model.solver.as_ref().ok_or_else(|| {
            err(
                "solver",
                "a transient run needs a [solver] section (at least `t_end`, and `dt` for the fixed-step methods)",
            )
        })?;
        let speed = speed_profile(model);
        let mut integrator = model_integrator(s, &speed);
        integrator.run_mut().locate_events = s.locate_events.unwrap_or(false);
        let drive = model.drive.as_ref().map(|d| d.build()).transpose()?;
        let spin_dof = drive
            .as_ref()
            .and_then(|_| sys.dofs.find(crate::system::SPIN_LABEL));
        integrator.run_mut().spin_dof = spin_dof;
        check_run_rules(model, s, &integrator, drive.is_some())?;
        let mut loads = loads::model_loads(model, sys, &speed, s.t_end)?;
        let implicit = matches!(integrator, Integrator::Implicit(_));
        let elements =
            elements::model_elements(model, sys, drive.as_ref(), spin_dof, implicit, &mut loads)?;
        let probes = probes::model_probes(model, sys, &elements, spin_dof)?;
        let initial = start::model_initial(model, sys, s, (drive.as_ref(), spin_dof), &speed)?;
        start::record_budget(s, probes.len())?;
        Ok(TransientProblem {
            integrator,
            loads,
            probes,
            initial,
            elements,
        })
    }

    /// The options' control (progress, cancellation).
    pub fn set_control(&mut self, c: Control) {
        self.integrator.run_mut().control = c;
    }

    /// Requested end time, s.
    pub fn t_end(&self) -> f64 {
        self.integrator.run().t_end
    }

    /// Solver settings as (key, value) text pairs, for file metadata and summaries.
    pub fn settings(&self) -> Vec<(String, String)> {
        let mut v = Vec::new();
        let mut put = |k: &str, x: String| v.push((k.to_string(), x));
        match &self.integrator {
            Integrator::Implicit(o) => {
                put(
                    "method",
                    match o.scheme {
                        Scheme::Newmark => "newmark".into(),
                        Scheme::Hht { alpha } => format!("hht(alpha={alpha})"),
                        Scheme::GeneralizedAlpha { rho_inf } => {
                            format!("generalized_alpha(rho_inf={rho_inf})")
                        }
                    },
                );
                put("dt", format!("{:e}", o.dt));
                put("t_end", format!("{}", o.run.t_end));
                put("newton_tol", format!("{:e}", o.newton_tol));
                put("max_newton", format!("{}", o.max_newton));
                put("record_every", format!("{}", o.run.record_every));
                put("record_from", format!("{}", o.run.record_from));
            }
            Integrator::Rk4(o) => {
                put("method", "rk4".into());
                put("dt", format!("{:e}", o.dt));
                put("t_end", format!("{}", o.run.t_end));
                put("record_every", format!("{}", o.run.record_every));
                put("record_from", format!("{}", o.run.record_from));
            }
            Integrator::Dopri(o) => {
                put("method", "dopri5".into());
                put("rtol", format!("{:e}", o.rtol));
                put("atol", format!("{:e}", o.atol));
                put("t_end", format!("{}", o.run.t_end));
                put("h0", format!("{:e}", o.h0));
                put("h_max", format!("{:e}", o.h_max));
                put("event_tol", format!("{:e}", o.event_tol));
                put(
                    "output_dt",
                    o.run
                        .output_dt
                        .map_or("every step".into(), |d| format!("{d:e}")),
                );
                put("record_from", format!("{}", o.run.record_from));
            }
        }
        // the grid of a fixed-step run and the stride of a dopri5 run, when
        // given (listed only then: the summaries of runs without them are
        // as they always were)
        let run = self.integrator.run();
        match (&self.integrator, run.output_dt) {
            (Integrator::Dopri(_), _) if run.record_every != 1 => {
                v.push(("record_every".into(), format!("{}", run.record_every)));
            }
            (Integrator::Implicit(_) | Integrator::Rk4(_), Some(d)) => {
                v.push(("output_dt".into(), format!("{d:e}")));
            }
            _ => {}
        }
        if run.locate_events && !matches!(self.integrator, Integrator::Dopri(_)) {
            v.push(("locate_events".into(), "true".into()));
        }
        v
    }
}

/// What a periodic steady-state analysis (harmonic balance) takes from a
/// model: the loads, the force elements (as the implicit methods build
/// them) and the probes. No `[solver]` section is needed.
#[derive(Debug)]
pub struct SteadyParts {
    /// External loads: the unbalances, gravity and `[[excitation]]`.
    pub loads: Loads,
    /// Nonlinear force elements, in the transient run's order.
    pub elements: Vec<Box<dyn ForceElement>>,
    /// Recorded channels.
    pub probes: Vec<Probe>,
}

impl SteadyParts {
    /// The parts of a validated model on its assembled system. Errors name
    /// the field.
    pub fn from_model(model: &Model, sys: &System) -> Result<SteadyParts, InputError> {
        let speed = speed_profile(model);
        // times given in revolutions need an end; the steady state has
        // none (the balance refuses the sudden changes they time)
        let t_end = model.solver.as_ref().map_or(1e9, |s| s.t_end);
        let mut loads = loads::model_loads(model, sys, &speed, t_end)?;
        let drive = model.drive.as_ref().map(|d| d.build()).transpose()?;
        let spin_dof = drive
            .as_ref()
            .and_then(|_| sys.dofs.find(crate::system::SPIN_LABEL));
        let elements =
            elements::model_elements(model, sys, drive.as_ref(), spin_dof, true, &mut loads)?;
        let probes = probes::model_probes(model, sys, &elements, spin_dof)?;
        Ok(SteadyParts {
            loads,
            elements,
            probes,
        })
    }
}

fn err(field: impl Into<String>, reason: impl Into<String>) -> InputError {
    InputError::field(field, reason)
}

/// The global DOF of a validated point + direction.
fn dof(
    model: &Model,
    sys: &System,
    (label, rotor): (&Option<String>, &Option<String>),
    node: Option<usize>,
    body: &Option<String>,
    dir: usize,
) -> usize {
    if let Some(l) = label {
        // validated: the label exists
        return sys.dofs.find(l).unwrap_or(0);
    }
    match (node, body) {
        (Some(n), _) => {
            let r = model.rotor_index(rotor.as_deref()).unwrap_or(0);
            sys.dofs.rotor_dof(r, n, dir)
        }
        (None, Some(b)) => {
            let k = model.bodies.iter().position(|x| &x.name == b).unwrap_or(0);
            sys.dofs.body_dof(k, dir)
        }
        (None, None) => unreachable!("validated: a point has a node or a body"),
    }
}

/// The speed profile of `[speed]` (0 rpm when absent), rad/s.
pub fn speed_profile(model: &Model) -> SpeedProfile {
    let rad = crate::rpm_to_rad_s;
    match &model.speed {
        None => SpeedProfile::Constant(0.0),
        Some(s) => match (s.rad_s, s.rpm, &s.ramp, &s.table) {
            (Some(w), _, _, _) => SpeedProfile::Constant(w),
            (_, Some(r), _, _) => SpeedProfile::Constant(rad(r)),
            (_, _, Some(r), _) => SpeedProfile::Ramp {
                t0: r.start,
                t1: r.end,
                w0: rad(r.from_rpm),
                w1: rad(r.to_rpm),
            },
            (_, _, _, Some(t)) => SpeedProfile::Table {
                t: t.time.clone(),
                w: t.rpm.iter().map(|&x| rad(x)).collect(),
            },
            _ => SpeedProfile::Constant(0.0),
        },
    }
}
