//! Event location: the force elements' switching functions at a state,
//! the Illinois method on a bracket of a sign change, and the location of
//! events on the dense output of a method that does not cut its steps at
//! them (the fixed-step methods, with `locate_events`).

use super::Elements;
use super::Event;
use crate::forces::ElementState;
use crate::solve::transient::spin;
use crate::system::speed::SpeedProfile;

/// Which values of [`Switches`] an evaluation fills.
#[derive(Clone, Copy)]
pub(crate) enum Slot {
    /// At the step's start, `g0`.
    Start,
    /// At its end, `g1`.
    End,
    /// At a trial point inside it, `gs`.
    Trial,
}

/// The force elements' switching functions at a step's start, its end and
/// a trial point, their gather buffers, and each function's name, index
/// and element.
pub(crate) struct Switches {
    pub(crate) g0: Vec<f64>,
    pub(crate) g1: Vec<f64>,
    pub(crate) gs: Vec<f64>,
    q: Vec<f64>,
    qv: Vec<f64>,
    names: Vec<(String, usize)>,
    element: Vec<usize>,
}

impl Switches {
    /// The switching functions of `elements` (none evaluated yet).
    pub(crate) fn new(elements: &Elements) -> Switches {
        Switches {
            g0: Vec::new(),
            g1: Vec::new(),
            gs: Vec::new(),
            q: Vec::new(),
            qv: Vec::new(),
            names: elements
                .iter()
                .flat_map(|e| (0..e.n_switches()).map(move |k| (e.name().to_string(), k)))
                .collect(),
            element: elements
                .iter()
                .enumerate()
                .flat_map(|(i, e)| std::iter::repeat_n(i, e.n_switches()))
                .collect(),
        }
    }

    /// The switching functions at (t, u, v) into `slot`, the spin from
    /// the drive's DOF or else the speed profile.
    pub(crate) fn eval(
        &mut self,
        slot: Slot,
        el: &Elements,
        (t, u, v): (f64, &[f64], &[f64]),
        (speed, spin_dof): (&SpeedProfile, Option<usize>),
    ) {
        let (buf, q, qv) = (
            match slot {
                Slot::Start => &mut self.g0,
                Slot::End => &mut self.g1,
                Slot::Trial => &mut self.gs,
            },
            &mut self.q,
            &mut self.qv,
        );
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

    /// The first function whose sign differs between the start and the end.
    pub(crate) fn crossing(&self) -> Option<usize> {
        (self.g0.iter().zip(&self.g1)).position(|(a, b)| (*a <= 0.0) != (*b <= 0.0))
    }

    /// The event of function k's crossing at time t, in the direction of
    /// its sign at the end, and its element.
    pub(crate) fn event(&self, k: usize, t: f64) -> (Event, usize) {
        let event = Event {
            t,
            element: self.names[k].0.clone(),
            index: self.names[k].1,
            direction: if self.g1[k] > 0.0 { 1 } else { -1 },
        };
        (event, self.element[k])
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

/// Events located on a fixed-step method's dense output: the switching
/// functions at the ends of each step, and on a sign change the crossing
/// by Illinois on the interpolated state (the step is not cut: the method
/// steps on; the event and the contact statistics get the located time).
pub(crate) struct Locator {
    sw: Switches,
    u: Vec<f64>,
    v: Vec<f64>,
    drive: (SpeedProfile, Option<usize>),
    tol: f64,
}

impl Locator {
    /// A locator for `elements` on an n-DOF system from the state (t, u, v),
    /// with the event time tolerance `tol` relative to the step.
    pub(crate) fn new(
        elements: &Elements,
        (t, u, v): (f64, &[f64], &[f64]),
        drive: (SpeedProfile, Option<usize>),
        tol: f64,
    ) -> Locator {
        let n = u.len();
        let mut sw = Switches::new(elements);
        sw.eval(Slot::Start, elements, (t, u, v), (&drive.0, drive.1));
        let (u, v) = (vec![0.0; n], vec![0.0; n]);
        Locator {
            sw,
            u,
            v,
            drive,
            tol,
        }
    }

    /// The first switch that changed sign over the pending step (t, h),
    /// located on `dense` (θ ↦ the interpolated (u, v) at t + θh): the
    /// event and its element. The step's end becomes the next start.
    pub(crate) fn locate(
        &mut self,
        elements: &Elements,
        (t, h): (f64, f64),
        mut dense: impl FnMut(f64, &mut [f64], &mut [f64]),
    ) -> Option<(Event, usize)> {
        let (drive, sw) = ((&self.drive.0, self.drive.1), &mut self.sw);
        dense(1.0, &mut self.u, &mut self.v);
        sw.eval(Slot::End, elements, (t + h, &self.u, &self.v), drive);
        let found = sw.crossing().map(|k| {
            let mut il = Illinois::new((0.0, sw.g0[k]), (h, sw.g1[k]), self.tol * h);
            for _ in 0..100 {
                if il.done() {
                    break;
                }
                let tau = il.next();
                dense(tau / h, &mut self.u, &mut self.v);
                sw.eval(Slot::Trial, elements, (t + tau, &self.u, &self.v), drive);
                il.update(tau, sw.gs[k]);
            }
            sw.event(k, t + 0.5 * (il.lo.0 + il.hi.0))
        });
        std::mem::swap(&mut sw.g0, &mut sw.g1);
        found
    }
}
