//! Time integration of the assembled system (issue 3, in progress).
//!
//! So far: the linear average-acceleration Newmark integrator at constant
//! speed ([`newmark`]), with unbalance, half-sine and gravity loads, probes,
//! and an exact discrete energy balance. Force elements (contact, bearings,
//! drives), Newton iterations with condensation on the nonlinear DOFs,
//! HHT-α, adaptive Dormand–Prince with events, RK4, speed ramps in the
//! implicit integrator and the `whirl simulate` command follow.

pub mod dopri;
pub mod newmark;
pub mod rk4;

use crate::linalg::Sparse;
use crate::system::excitation::{HalfSine, UnbalanceForce};
use crate::system::System;
use crate::SolveError;

/// What a probe records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProbeKind {
    /// Displacement (m or rad).
    Displacement,
    /// Velocity.
    Velocity,
    /// Acceleration.
    Acceleration,
}

/// A recorded channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Probe {
    /// Channel name, e.g. `rotor.n10.y`.
    pub name: String,
    /// Global DOF.
    pub dof: usize,
    /// Quantity.
    pub kind: ProbeKind,
}

impl Probe {
    /// Displacement probe on a DOF, named by the DOF map.
    pub fn displacement(sys: &System, dof: usize) -> Probe {
        Probe {
            name: sys.dofs.label(dof),
            dof,
            kind: ProbeKind::Displacement,
        }
    }
}

/// External loads of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Loads {
    /// Unbalances (rotating, with optional sudden change).
    pub unbalances: Vec<UnbalanceForce>,
    /// Half-sine impulses.
    pub impulses: Vec<HalfSine>,
    /// Constant load vector (gravity, constant forces), N; empty = none.
    pub constant: Vec<f64>,
}

impl Loads {
    /// The system's own unbalances and gravity.
    pub fn from_system(sys: &System) -> Loads {
        Loads {
            unbalances: sys
                .unbalances
                .iter()
                .map(|u| UnbalanceForce {
                    y: u.y,
                    z: u.z,
                    me: u.me,
                    phase: u.phase,
                    speed_ratio: u.speed_ratio,
                    change: None,
                })
                .collect(),
            impulses: Vec::new(),
            constant: if sys.gravity.iter().any(|&g| g != 0.0) {
                sys.gravity.clone()
            } else {
                Vec::new()
            },
        }
    }

    /// Times where a load is discontinuous or switches on/off (impulse
    /// start and end, sudden unbalance): adaptive integrators end a step on
    /// each, so no short pulse is stepped over. Sorted.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut b: Vec<f64> = self
            .impulses
            .iter()
            .flat_map(|p| [p.start, p.start + p.duration])
            .chain(self.unbalances.iter().filter_map(|u| u.change.map(|c| c.0)))
            .filter(|t| t.is_finite() && *t > 0.0)
            .collect();
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    /// Write the load vector at time t (spin angle phi, speed w, acceleration wdot) into `f`.
    pub fn eval(&self, t: f64, phi: f64, w: f64, wdot: f64, f: &mut [f64]) {
        if self.constant.is_empty() {
            f.iter_mut().for_each(|v| *v = 0.0);
        } else {
            f.copy_from_slice(&self.constant);
        }
        for u in &self.unbalances {
            let (fy, fz) = u.force(t, phi, w, wdot);
            f[u.y] += fy;
            f[u.z] += fz;
        }
        for p in &self.impulses {
            let (fy, fz) = p.force(t);
            f[p.y] += fy;
            f[p.z] += fz;
        }
    }
}

/// Collects probe samples during a run (capacity reserved up front, so
/// recording does not allocate inside the step loop).
#[derive(Debug)]
pub(crate) struct Recorder<'a> {
    probes: &'a [Probe],
    from: f64,
    /// Sample times.
    pub times: Vec<f64>,
    /// One column per probe.
    pub cols: Vec<Vec<f64>>,
}

impl<'a> Recorder<'a> {
    /// Recorder for `probes`, keeping samples at t ≥ `from`, with room for `capacity` samples.
    pub(crate) fn new(probes: &'a [Probe], from: f64, capacity: usize) -> Self {
        Recorder {
            probes,
            from,
            times: Vec::with_capacity(capacity),
            cols: probes
                .iter()
                .map(|_| Vec::with_capacity(capacity))
                .collect(),
        }
    }

    /// Record the state at time t (`slack` absorbs round-off in t).
    pub(crate) fn push(&mut self, t: f64, slack: f64, u: &[f64], v: &[f64], a: &[f64]) {
        if t + slack < self.from {
            return;
        }
        self.times.push(t);
        for (p, c) in self.probes.iter().zip(self.cols.iter_mut()) {
            c.push(match p.kind {
                ProbeKind::Displacement => u[p.dof],
                ProbeKind::Velocity => v[p.dof],
                ProbeKind::Acceleration => a[p.dof],
            });
        }
    }

    /// The recorded channels, paired with their probes.
    pub(crate) fn finish(self) -> (Vec<f64>, Vec<(Probe, Vec<f64>)>) {
        (
            self.times,
            self.probes.iter().cloned().zip(self.cols).collect(),
        )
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

/// Recorded time series and run statistics.
#[derive(Debug, Clone, PartialEq)]
pub struct TransientResult {
    /// Sample times, s.
    pub t: Vec<f64>,
    /// One column per probe.
    pub channels: Vec<(Probe, Vec<f64>)>,
    /// Steps taken.
    pub steps: usize,
    /// Banded factorisations done.
    pub factorizations: usize,
    /// Largest Newton iteration count of a step (0 without force elements).
    pub newton_iterations_max: usize,
    /// Mean Newton iterations per step.
    pub newton_iterations_mean: f64,
    /// Energy balance over the whole run.
    pub energy: EnergyBalance,
    /// Final displacement, velocity, acceleration (all DOFs).
    pub final_state: (Vec<f64>, Vec<f64>, Vec<f64>),
}
