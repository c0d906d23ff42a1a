//! The external loads of a run (unbalance, impulses, harmonic and constant
//! forces, gravity) and their construction from a model's
//! `[[unbalance]]` changes and `[[excitation]]` sections.

use super::{dof, err};
use crate::model::{ExcitationKind, Model};
use crate::system::excitation::{HalfSine, Harmonic, UnbalanceForce};
use crate::system::speed::SpeedProfile;
use crate::system::System;
use crate::{InputError, SolveError};

/// External loads of a run.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Loads {
    /// Unbalances (rotating, with optional sudden change).
    pub unbalances: Vec<UnbalanceForce>,
    /// Half-sine impulses.
    pub impulses: Vec<HalfSine>,
    /// Harmonic forces.
    pub harmonics: Vec<Harmonic>,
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
            harmonics: Vec::new(),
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
            .chain(self.harmonics.iter().map(|h| h.start))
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
        // unbalances at the same angle (in-phase disks), the elements that
        // turn with the rotor and repeated stage times share one sin_cos
        for u in &self.unbalances {
            let (me, ang) = u.magnitude_angle(t, phi);
            let sc = crate::forces::spin::sin_cos(ang);
            let (fy, fz) = u.force_at(me, sc, w, wdot);
            f[u.y] += fy;
            f[u.z] += fz;
        }
        for p in &self.impulses {
            let (fy, fz) = p.force(t);
            f[p.y] += fy;
            f[p.z] += fz;
        }
        for h in &self.harmonics {
            f[h.dof] += h.force(t);
        }
    }

    /// Check that every load acts on a DOF of an n-DOF system.
    pub fn check(&self, n: usize) -> Result<(), SolveError> {
        let dofs = self
            .unbalances
            .iter()
            .flat_map(|u| [u.y, u.z])
            .chain(self.impulses.iter().flat_map(|p| [p.y, p.z]))
            .chain(self.harmonics.iter().map(|h| h.dof));
        let bad_len = !self.constant.is_empty() && self.constant.len() != n;
        match dofs.into_iter().find(|&d| d >= n) {
            Some(d) => Err(SolveError::Argument {
                name: "loads".into(),
                reason: format!("a load acts on DOF {d}, the system has {n}"),
            }),
            None if bad_len => Err(SolveError::Argument {
                name: "loads".into(),
                reason: format!(
                    "constant load has {} entries, the system has {n}",
                    self.constant.len()
                ),
            }),
            None => Ok(()),
        }
    }
}

/// The loads of a validated model: the system's unbalances (with their
/// sudden changes) and gravity, and the `[[excitation]]` sections, with
/// times given in revolutions turned into seconds under `speed`.
pub(super) fn model_loads(
    model: &Model,
    sys: &System,
    speed: &SpeedProfile,
    t_end: f64,
) -> Result<Loads, InputError> {
    let speed = speed.clone();
    let mut loads = Loads::from_system(sys);
    for (i, (u, lu)) in model
        .unbalances
        .iter()
        .zip(loads.unbalances.iter_mut())
        .enumerate()
    {
        let t = match (u.change_time, u.change_rev) {
            (Some(t), _) => Some(t),
            (None, Some(r)) => Some(time_of_rev(
                &speed,
                r,
                t_end,
                &format!("unbalance[{i}].change_rev"),
            )?),
            _ => None,
        };
        if let Some(t) = t {
            lu.change = Some((
                t,
                u.magnitude * u.change_factor.unwrap_or(1.0),
                u.change_phase_deg.unwrap_or(u.phase_deg).to_radians(),
            ));
        }
    }
    for (i, x) in model.excitations.iter().enumerate() {
        let f = format!("excitation[{i}]");
        let (y, z) = (
            dof(model, sys, (&None, &x.rotor), x.node, &x.body, 0),
            dof(model, sys, (&None, &x.rotor), x.node, &x.body, 1),
        );
        let start = match (x.start, x.start_rev) {
            (_, Some(r)) => time_of_rev(&speed, r, t_end, &format!("{f}.start_rev"))?,
            (Some(t), None) => t,
            (None, None) => 0.0,
        };
        let ang = x.angle_deg.to_radians();
        match x.kind {
            ExcitationKind::Impulse => loads.impulses.push(HalfSine {
                y,
                z,
                amplitude: x.amplitude,
                start,
                duration: x
                    .duration
                    .unwrap_or_else(|| 0.5 / x.frequency_hz.unwrap_or(f64::NAN)),
                angle: ang,
            }),
            ExcitationKind::Harmonic => {
                for (d, c) in [(y, ang.cos()), (z, ang.sin())] {
                    if c != 0.0 {
                        loads.harmonics.push(Harmonic {
                            dof: d,
                            amplitude: x.amplitude * c,
                            frequency: x.frequency_hz.unwrap_or(0.0),
                            phase: x.phase_deg.to_radians(),
                            start,
                        });
                    }
                }
            }
            ExcitationKind::Constant => {
                if loads.constant.is_empty() {
                    loads.constant = vec![0.0; sys.n()];
                }
                loads.constant[y] += x.amplitude * ang.cos();
                loads.constant[z] += x.amplitude * ang.sin();
            }
        }
    }
    Ok(loads)
}

/// Time at which the reference rotor has turned `rev` revolutions, or an
/// error naming `field` when it does not within t_end.
fn time_of_rev(sp: &SpeedProfile, rev: f64, t_end: f64, field: &str) -> Result<f64, InputError> {
    let target = std::f64::consts::TAU * rev;
    if target == 0.0 {
        return Ok(0.0);
    }
    if sp.angle(t_end).abs() < target {
        return Err(err(
            field,
            format!(
                "{rev} revolutions are not reached by t_end = {t_end} s ({:.3} turned)",
                sp.angle(t_end).abs() / std::f64::consts::TAU
            ),
        ));
    }
    // φ is non-decreasing for non-negative speeds: bisection
    let (mut lo, mut hi) = (0.0, t_end);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if sp.angle(mid).abs() < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(hi)
}
