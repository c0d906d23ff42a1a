//! Adaptive Dormand–Prince 5(4) with event location on the force elements'
//! switching functions (contact opening/closing), so steps never jump over
//! a contact: when a switching function changes sign within an accepted
//! step, the event time is found by the Illinois method on *re-integrated*
//! trial steps from the step start (not on an interpolant), the step is cut
//! there, the event recorded, and integration continues in the new regime.
//!
//! Load discontinuities (impulse start/end, sudden unbalance) are
//! breakpoints: a step ends on each, so a short pulse is never stepped over.
//!
//! Written here because the integrator must call the force elements and
//! their switching functions on the structural first-order form and report
//! the events; error control is the standard mixed absolute/relative RMS
//! norm with the usual step-size controller (factor 0.9·err^(−1/5), limited
//! to [0.2, 5]).

use super::rk4::Rhs;
use super::{EnergyBalance, Loads, Probe, TransientResult};
use crate::forces::{ElementState, ForceElement};
use crate::system::System;
use crate::SolveError;

/// Options of an adaptive run.
#[derive(Debug, Clone, PartialEq)]
pub struct DopriOptions {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance (displacements and velocities).
    pub atol: f64,
    /// End time, s.
    pub t_end: f64,
    /// Constant spin speed, rad/s.
    pub speed: f64,
    /// Initial step, s.
    pub h0: f64,
    /// Largest step, s.
    pub h_max: f64,
    /// Step limit.
    pub max_steps: usize,
    /// Event time tolerance (relative to the step), e.g. 1e-12.
    pub event_tol: f64,
}

/// A located event.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Time, s.
    pub t: f64,
    /// Element name.
    pub element: String,
    /// Switch index within the element.
    pub index: usize,
    /// +1 when the switching function became positive (e.g. contact closes), −1 otherwise.
    pub direction: i8,
}

/// Result of an adaptive run.
#[derive(Debug, Clone, PartialEq)]
pub struct DopriResult {
    /// Time series (one sample per accepted step) and statistics.
    pub run: TransientResult,
    /// Located events in time order.
    pub events: Vec<Event>,
    /// Rejected steps.
    pub rejected: usize,
}

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

struct Stages {
    ku: Vec<Vec<f64>>,
    kv: Vec<Vec<f64>>,
    us: Vec<f64>,
    vs: Vec<f64>,
    u1: Vec<f64>,
    v1: Vec<f64>,
}

/// One DOPRI step of size h from (t, u, v) with k1 = (v, a0); writes the
/// 5th-order solution to st.u1/st.v1 and returns the error norm.
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)] // Butcher-tableau index form
fn step(
    rhs: &mut Rhs<'_>,
    el: &[Box<dyn ForceElement>],
    st: &mut Stages,
    t: f64,
    h: f64,
    u: &[f64],
    v: &[f64],
    a0: &[f64],
    o: &DopriOptions,
) -> f64 {
    let n = u.len();
    st.ku[0].copy_from_slice(v);
    st.kv[0].copy_from_slice(a0);
    for s in 1..7 {
        for i in 0..n {
            let (mut du, mut dv) = (0.0, 0.0);
            for l in 0..s {
                du += A[s][l] * st.ku[l][i];
                dv += A[s][l] * st.kv[l][i];
            }
            st.us[i] = u[i] + h * du;
            st.vs[i] = v[i] + h * dv;
        }
        st.ku[s].copy_from_slice(&st.vs);
        let (us, vs) = (std::mem::take(&mut st.us), std::mem::take(&mut st.vs));
        rhs.eval(el, t + C[s] * h, &us, &vs, &mut st.kv[s]);
        st.us = us;
        st.vs = vs;
    }
    // stage 7 is the 5th-order solution (FSAL)
    st.u1.copy_from_slice(&st.us);
    st.v1.copy_from_slice(&st.vs);
    let mut acc = 0.0;
    for i in 0..n {
        let (mut eu, mut ev) = (0.0, 0.0);
        for l in 0..7 {
            eu += E[l] * st.ku[l][i];
            ev += E[l] * st.kv[l][i];
        }
        let su = o.atol + o.rtol * u[i].abs().max(st.u1[i].abs());
        let sv = o.atol + o.rtol * v[i].abs().max(st.v1[i].abs());
        acc += (h * eu / su).powi(2) + (h * ev / sv).powi(2);
    }
    (acc / (2 * n) as f64).sqrt()
}

#[allow(clippy::too_many_arguments)]
fn switch_values(
    el: &[Box<dyn ForceElement>],
    u: &[f64],
    v: &[f64],
    t: f64,
    w: f64,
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
        e.switches(
            &ElementState {
                t,
                phi: w * t,
                omega: w,
                q,
                v: qv,
            },
            &mut buf[start..],
        );
    }
}

/// Integrate adaptively from (u0, v0) (zeros when `None`), locating events.
pub fn dopri5(
    sys: &System,
    o: &DopriOptions,
    loads: &Loads,
    elements: &mut [Box<dyn ForceElement>],
    probes: &[Probe],
    initial: Option<(&[f64], &[f64])>,
) -> Result<DopriResult, SolveError> {
    let n = sys.n();
    if !(o.rtol > 0.0 && o.atol > 0.0 && o.t_end > 0.0 && o.h0 > 0.0 && o.h_max > 0.0) {
        return Err(SolveError::Argument {
            name: "dopri options".into(),
            reason: "tolerances, t_end, h0, h_max must be > 0".into(),
        });
    }
    let w = o.speed;
    let (mut rhs, _k_sym) = Rhs::new(sys, loads, elements, w)?;
    let (mut u, mut v) = super::initial_state(n, initial)?;
    let mut st = Stages {
        ku: vec![vec![0.0; n]; 7],
        kv: vec![vec![0.0; n]; 7],
        us: vec![0.0; n],
        vs: vec![0.0; n],
        u1: vec![0.0; n],
        v1: vec![0.0; n],
    };
    let mut a = vec![0.0; n];
    rhs.eval(elements, 0.0, &u, &v, &mut a);
    let (mut g0, mut g1) = (Vec::new(), Vec::new());
    let (mut qb, mut qvb) = (Vec::new(), Vec::new());
    switch_values(elements, &u, &v, 0.0, w, &mut g0, &mut qb, &mut qvb);
    let names: Vec<(String, usize)> = elements
        .iter()
        .flat_map(|e| (0..e.n_switches()).map(move |k| (e.name().to_string(), k)))
        .collect();
    let breaks = loads.breakpoints();
    let mut next_break = 0usize;
    let mut t = 0.0;
    let mut h = o.h0.min(o.h_max);
    let (mut steps, mut rejected) = (0usize, 0usize);
    let mut events = Vec::new();
    let mut rec = super::Recorder::new(probes, 0.0, 1024);
    rec.push(0.0, 0.0, &u, &v, &a);
    while t < o.t_end * (1.0 - 1e-15) {
        if steps + rejected >= o.max_steps {
            return Err(SolveError::NoConvergence {
                what: "Dormand–Prince".into(),
                detail: format!("step limit {} reached at t = {t:.6e} s", o.max_steps),
            });
        }
        while next_break < breaks.len() && breaks[next_break] <= t * (1.0 + 1e-15) {
            next_break += 1;
        }
        let mut hh = h.min(o.t_end - t);
        if let Some(&b) = breaks.get(next_break) {
            // land exactly on the next load discontinuity
            if b - t < hh {
                hh = b - t;
            }
        }
        let err = step(&mut rhs, elements, &mut st, t, hh, &u, &v, &a, o);
        if !err.is_finite() || err > 1.0 {
            rejected += 1;
            h = hh * (0.9 * err.powf(-0.2)).clamp(0.2, 1.0);
            if h.is_nan() || h <= 1e-14 * t.max(1e-9) {
                return Err(SolveError::NoConvergence {
                    what: "Dormand–Prince".into(),
                    detail: format!("step size underflow at t = {t:.6e} s"),
                });
            }
            continue;
        }
        // event check on the accepted step
        switch_values(
            elements,
            &st.u1,
            &st.v1,
            t + hh,
            w,
            &mut g1,
            &mut qb,
            &mut qvb,
        );
        let crossing = g0
            .iter()
            .zip(&g1)
            .position(|(a, b)| (*a <= 0.0) != (*b <= 0.0));
        let mut taken = hh;
        if let Some(k) = crossing {
            // Illinois on τ ∈ (0, hh] with re-integrated trial steps
            let (mut lo, mut hi) = ((0.0, g0[k]), (hh, g1[k]));
            let mut side = 0i8;
            for _ in 0..100 {
                let tau = if hi.1 != lo.1 {
                    lo.0 - lo.1 * (hi.0 - lo.0) / (hi.1 - lo.1)
                } else {
                    0.5 * (lo.0 + hi.0)
                };
                let tau = tau.clamp(lo.0 + 1e-3 * (hi.0 - lo.0), hi.0 - 1e-3 * (hi.0 - lo.0));
                step(&mut rhs, elements, &mut st, t, tau, &u, &v, &a, o);
                switch_values(
                    elements,
                    &st.u1,
                    &st.v1,
                    t + tau,
                    w,
                    &mut g1,
                    &mut qb,
                    &mut qvb,
                );
                let gk = g1[k];
                if (gk <= 0.0) == (lo.1 <= 0.0) {
                    lo = (tau, gk);
                    if side == -1 {
                        hi.1 *= 0.5;
                    }
                    side = -1;
                } else {
                    hi = (tau, gk);
                    if side == 1 {
                        lo.1 *= 0.5;
                    }
                    side = 1;
                }
                if hi.0 - lo.0 <= o.event_tol * hh {
                    break;
                }
            }
            // end the step just past the crossing, in the new regime
            taken = hi.0;
            step(&mut rhs, elements, &mut st, t, taken, &u, &v, &a, o);
            switch_values(
                elements,
                &st.u1,
                &st.v1,
                t + taken,
                w,
                &mut g1,
                &mut qb,
                &mut qvb,
            );
            events.push(Event {
                t: t + 0.5 * (lo.0 + hi.0),
                element: names[k].0.clone(),
                index: names[k].1,
                direction: if g1[k] > 0.0 { 1 } else { -1 },
            });
        }
        t += taken;
        u.copy_from_slice(&st.u1);
        v.copy_from_slice(&st.v1);
        rhs.eval(elements, t, &u, &v, &mut a);
        std::mem::swap(&mut g0, &mut g1);
        for el in elements.iter_mut() {
            qb.clear();
            qvb.clear();
            qb.extend(el.dofs().iter().map(|&d| u[d]));
            qvb.extend(el.dofs().iter().map(|&d| v[d]));
            el.commit(&ElementState {
                t,
                phi: w * t,
                omega: w,
                q: &qb,
                v: &qvb,
            });
        }
        steps += 1;
        rec.push(t, 0.0, &u, &v, &a);
        if crossing.is_none() {
            h = (hh * (0.9 * err.max(1e-10).powf(-0.2)).clamp(0.2, 5.0)).min(o.h_max);
        }
    }
    let (times, channels) = rec.finish();
    Ok(DopriResult {
        run: TransientResult {
            t: times,
            channels,
            steps,
            factorizations: 1,
            newton_iterations_max: 0,
            newton_iterations_mean: 0.0,
            energy: EnergyBalance {
                relative_residual: f64::NAN,
                ..Default::default()
            },
            final_state: (u, v, a),
        },
        events,
        rejected,
    })
}
