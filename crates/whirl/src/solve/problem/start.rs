//! The start of a run: at rest, the model's `[[initial]]` displacements
//! and velocities, or the linear steady state at the initial speed; and the
//! memory check of the record it will take.

use super::{ball_bearing_elements, dof, err};
use crate::forces::ForceElement;
use crate::model::drive::DriveSpec;
use crate::model::{Direction, Method, Model, StartState};
use crate::system::speed::SpeedProfile;
use crate::system::System;
use crate::{InputError, SolveError};

/// The initial (u, v) of a validated model's run (`None`: at rest,
/// undeformed): `solver.start`, the drive's initial speed on its spin DOF,
/// then the `[[initial]]` sections added.
pub(super) fn model_initial(
    model: &Model,
    sys: &System,
    s: &crate::model::Solver,
    (drive, spin_dof): (Option<&DriveSpec>, Option<usize>),
    speed: &SpeedProfile,
) -> Result<super::Initial, InputError> {
    let mut initial = match s.start {
        StartState::Rest => None,
        StartState::Steady => {
            let balls = ball_bearing_elements(model, sys)?;
            Some(match (drive, spin_dof) {
                // with a drive the spin is a state: the steady state is
                // the one at the drive's initial speed, with the spin
                // DOF held (its angle starts at 0, its speed below)
                (Some(d), Some(spin)) => steady_state(
                    &hold_dof(sys, spin, "solver.start")?,
                    d.initial_speed,
                    &balls,
                )?,
                _ => steady_state(sys, speed.omega(0.0), &balls)?,
            })
        }
    };
    if let (Some(d), Some(spin)) = (drive, spin_dof) {
        let (_, v0) = initial.get_or_insert_with(|| (vec![0.0; sys.n()], vec![0.0; sys.n()]));
        v0[spin] = d.initial_speed;
    }
    if !model.initial.is_empty() {
        let (u0, v0) = initial.get_or_insert_with(|| (vec![0.0; sys.n()], vec![0.0; sys.n()]));
        for x in &model.initial {
            let dir = x.direction.map_or(0, Direction::index);
            let d = dof(model, sys, (&x.dof, &x.rotor), x.node, &x.body, dir);
            u0[d] += x.displacement;
            v0[d] += x.velocity;
        }
    }
    Ok(initial)
}

/// The linear steady state at spin speed `w` (rad/s): u(t) = Re(Q e^{iω_e t})
/// of the unbalance response at t = 0, u = Re Q, v = −ω_e Im Q (ω_e = r·w
/// the unbalances' excitation frequency), plus the static deflection under
/// gravity (with the supports at zero speed).
/// With ball bearings (`balls`, which have no linear part) the linear
/// system is the one linearised about the static equilibrium with them, and
/// the static part is that equilibrium.
fn steady_state(
    sys: &System,
    w: f64,
    balls: &[Box<dyn ForceElement>],
) -> Result<(Vec<f64>, Vec<f64>), InputError> {
    let fail = |e: SolveError| {
        err(
            "solver.start",
            format!("the steady state at the initial speed cannot be computed: {e}"),
        )
    };
    let linear;
    let mut statics = None;
    let sys = if balls.is_empty() {
        sys
    } else {
        let (lin, eq) = crate::solve::statics::linearized(sys, balls).map_err(fail)?;
        linear = lin;
        statics = Some(eq.statics.displacement);
        &linear
    };
    let n = sys.n();
    let (mut u, mut v) = (vec![0.0; n], vec![0.0; n]);
    if !sys.unbalances.is_empty() {
        let we = sys.unbalances[0].speed_ratio * w;
        let mut solver = crate::solve::unbalance::UnbalanceSolver::new(sys);
        let q = solver.solve(w).map_err(fail)?;
        for i in 0..n {
            u[i] = q[i].re;
            v[i] = -we * q[i].im;
        }
    }
    let statics = match statics {
        Some(x) => Some(x),
        None if sys.gravity.iter().any(|&g| g != 0.0) => Some(
            crate::solve::statics::static_deflection(sys)
                .map_err(fail)?
                .displacement,
        ),
        None => None,
    };
    if let Some(x) = statics {
        for (ui, x) in u.iter_mut().zip(&x) {
            *ui += x;
        }
    }
    Ok((u, v))
}

/// Refuse, before it starts, a run whose record would not fit in memory:
/// samples × (channels + time) × 8 bytes against the smaller of
/// [`limits::MAX_RECORD_BYTES`] and the memory available now. The samples
/// are known up front on a grid (`output_dt`, any method) and for the
/// fixed-step methods at their steps (⌈(t_end − record_from)/
/// (dt·record_every)⌉); DOPRI5 recording at its accepted steps is bounded
/// by its step limit and grows as it fills, so it is not estimated here.
pub(super) fn record_budget(s: &crate::model::Solver, channels: usize) -> Result<(), InputError> {
    use crate::model::limits::MAX_RECORD_BYTES;
    let span = s.t_end - s.record_from;
    let (samples, field) = match (s.method, s.dt, s.output_dt) {
        (_, _, Some(h)) => (span / h, "solver.output_dt"),
        (Method::Dopri5, _, None) => return Ok(()),
        (_, Some(dt), None) => (
            span / (dt * s.record_every.unwrap_or(1) as f64),
            "solver.record_every",
        ),
        (_, None, _) => return Ok(()),
    };
    let bytes = (samples.ceil() + 2.0) * (channels + 1) as f64 * 8.0;
    let budget = MAX_RECORD_BYTES.min(crate::solve::modal::partial::available_bytes());
    if bytes > budget {
        let gib = |b: f64| b / (1u64 << 30) as f64;
        return Err(err(
            field,
            format!(
                "the record would take {:.1} GiB ({samples:.3e} samples × {} channels), more than the {:.1} GiB budget: record fewer samples (`record_every` for the fixed-step methods, a coarser `output_dt` for dopri5), a shorter span (`record_from`, `t_end`) or fewer probes",
                gib(bytes),
                channels,
                gib(budget)
            ),
        ));
    }
    Ok(())
}

/// `sys` with DOF `d` held at zero by a unit stiffness on its diagonal, for
/// the linear analyses of a model with a drive, whose spin angle is a free
/// DOF that no linear matrix couples to the others (checked: a coupled DOF
/// cannot be held this way without changing the others' response).
fn hold_dof(sys: &System, d: usize, field: &str) -> Result<System, InputError> {
    let coupled = [&sys.m, &sys.c, &sys.g, &sys.k, &sys.k2].iter().any(|a| {
        a.entries
            .iter()
            .any(|&(i, j, v)| (i == d) != (j == d) && v != 0.0)
    });
    if coupled {
        return Err(err(
            field,
            format!(
                "the steady state needs the drive's spin DOF `{}` uncoupled from the linear structure",
                sys.dofs.label(d)
            ),
        ));
    }
    let mut held = sys.clone();
    let mut t = crate::linalg::Triplets::new(sys.n());
    t.add(d, d, 1.0);
    held.k = crate::linalg::Sparse::combine(1.0, &sys.k, 1.0, &t.build());
    Ok(held)
}
