//! Event location: the force elements' switching functions at a state,
//! the Illinois method on a bracket of a sign change, and the location of
//! events on the dense output of a method that does not cut its steps at
//! them (the fixed-step methods, with `locate_events`).

use super::Event;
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

/// Events located on a fixed-step method's dense output: the switching
/// functions at the ends of each step, and on a sign change the crossing
/// by Illinois on the interpolated state (the step is not cut: the method
/// steps on; the event and the contact statistics get the located time).
pub(crate) struct Locator {
    g0: Vec<f64>,
    g1: Vec<f64>,
    gs: Vec<f64>,
    qb: Vec<f64>,
    qvb: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    names: Vec<(String, usize)>,
    switch_element: Vec<usize>,
    drive: (SpeedProfile, Option<usize>),
    tol: f64,
}

impl Locator {
    /// A locator for `elements` on an n-DOF system from the state (t, u, v),
    /// with the event time tolerance `tol` relative to the step.
    pub(crate) fn new(
        elements: &[Box<dyn ForceElement>],
        (t, u, v): (f64, &[f64], &[f64]),
        drive: (SpeedProfile, Option<usize>),
        tol: f64,
    ) -> Locator {
        let n = u.len();
        let mut loc = Locator {
            g0: Vec::new(),
            g1: Vec::new(),
            gs: Vec::new(),
            qb: Vec::new(),
            qvb: Vec::new(),
            u: vec![0.0; n],
            v: vec![0.0; n],
            names: elements
                .iter()
                .flat_map(|e| (0..e.n_switches()).map(move |k| (e.name().to_string(), k)))
                .collect(),
            switch_element: elements
                .iter()
                .enumerate()
                .flat_map(|(i, e)| std::iter::repeat_n(i, e.n_switches()))
                .collect(),
            drive,
            tol,
        };
        let (drive, g0) = ((&loc.drive.0, loc.drive.1), &mut loc.g0);
        switch_values(elements, u, v, t, drive, g0, &mut loc.qb, &mut loc.qvb);
        loc
    }

    /// The first switch that changed sign over the pending step (t, h),
    /// located on `dense` (θ ↦ the interpolated (u, v) at t + θh): the
    /// event and its element. The step's end becomes the next start.
    pub(crate) fn locate(
        &mut self,
        elements: &[Box<dyn ForceElement>],
        (t, h): (f64, f64),
        mut dense: impl FnMut(f64, &mut [f64], &mut [f64]),
    ) -> Option<(Event, usize)> {
        let drive = (&self.drive.0, self.drive.1);
        dense(1.0, &mut self.u, &mut self.v);
        let (g1, qb, qvb) = (&mut self.g1, &mut self.qb, &mut self.qvb);
        switch_values(elements, &self.u, &self.v, t + h, drive, g1, qb, qvb);
        let crossing = self
            .g0
            .iter()
            .zip(&self.g1)
            .position(|(a, b)| (*a <= 0.0) != (*b <= 0.0));
        let found = crossing.map(|k| {
            let mut il = Illinois::new((0.0, self.g0[k]), (h, self.g1[k]), self.tol * h);
            for _ in 0..100 {
                if il.done() {
                    break;
                }
                let tau = il.next();
                dense(tau / h, &mut self.u, &mut self.v);
                let (gs, qb, qvb) = (&mut self.gs, &mut self.qb, &mut self.qvb);
                switch_values(elements, &self.u, &self.v, t + tau, drive, gs, qb, qvb);
                il.update(tau, self.gs[k]);
            }
            let event = Event {
                t: t + 0.5 * (il.lo.0 + il.hi.0),
                element: self.names[k].0.clone(),
                index: self.names[k].1,
                direction: if self.g1[k] > 0.0 { 1 } else { -1 },
            };
            (event, self.switch_element[k])
        });
        std::mem::swap(&mut self.g0, &mut self.g1);
        found
    }
}
