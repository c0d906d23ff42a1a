//! Event location of the explicit methods: the force elements' switching
//! functions at a state, and the Illinois method on a bracket of a sign
//! change.

use crate::forces::{ElementState, ForceElement};
use crate::solve::transient::spin;
use crate::system::speed::SpeedProfile;

#[allow(clippy::too_many_arguments)]
pub(crate) fn switch_values(
    el: &[Box<dyn ForceElement>],
    u: &[f64],
    v: &[f64],
    t: f64,
    (speed, spin_dof): (&SpeedProfile, Option<usize>),
    buf: &mut Vec<f64>,
    q: &mut Vec<f64>,
    qv: &mut Vec<f64>,
) {
    buf.clear();
    for e in el {
        q.clear();
        qv.clear();
        q.extend(e.dofs().iter().map(|&d| u[d]));
        qv.extend(e.dofs().iter().map(|&d| v[d]));
        let start = buf.len();
        buf.resize(start + e.n_switches(), 0.0);
        let (phi, w, _) = match spin_dof {
            Some(k) => (u[k], v[k], 0.0),
            None => spin(speed, t),
        };
        e.switches(
            &ElementState {
                t,
                phi,
                omega: w,
                q,
                v: qv,
            },
            &mut buf[start..],
        );
    }
}

/// The Illinois method (regula falsi with the stale side's value halved)
/// on a bracket (τ, g) whose sides have g ≤ 0 and g > 0, shared by the
/// event location on re-integrated steps and its seed on the interpolant.
#[derive(Clone, Copy)]
pub(crate) struct Illinois {
    pub(crate) lo: (f64, f64),
    pub(crate) hi: (f64, f64),
    tol: f64,
    side: i8,
}

impl Illinois {
    pub(crate) fn new(lo: (f64, f64), hi: (f64, f64), tol: f64) -> Illinois {
        Illinois {
            lo,
            hi,
            tol,
            side: 0,
        }
    }

    /// Whether the bracket is within the tolerance.
    pub(crate) fn done(&self) -> bool {
        self.hi.0 - self.lo.0 <= self.tol
    }

    /// The next trial: the secant's root, inside the bracket by at most
    /// half the tolerance, so that a secant that lands next to a side still
    /// straddles the crossing.
    pub(crate) fn next(&self) -> f64 {
        let (lo, hi) = (self.lo, self.hi);
        let tau = if hi.1 != lo.1 {
            lo.0 - lo.1 * (hi.0 - lo.0) / (hi.1 - lo.1)
        } else {
            0.5 * (lo.0 + hi.0)
        };
        let m = (1e-3 * (hi.0 - lo.0)).min(0.5 * self.tol);
        tau.clamp(lo.0 + m, hi.0 - m)
    }

    /// g at a trial τ inside the bracket: it replaces the side of its sign.
    pub(crate) fn place(&mut self, tau: f64, g: f64) -> bool {
        let low = (g <= 0.0) == (self.lo.1 <= 0.0);
        if low {
            self.lo = (tau, g);
        } else {
            self.hi = (tau, g);
        }
        low
    }

    /// [`place`](Self::place) for a trial of [`next`](Self::next): the side
    /// kept twice in a row has its value halved (Illinois).
    pub(crate) fn update(&mut self, tau: f64, g: f64) {
        if self.place(tau, g) {
            if self.side == -1 {
                self.hi.1 *= 0.5;
            }
            self.side = -1;
        } else {
            if self.side == 1 {
                self.lo.1 *= 0.5;
            }
            self.side = 1;
        }
    }
}
