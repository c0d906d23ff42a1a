//! The recorder of a run: probe samples, contact statistics, progress
//! reporting and cancellation.

use super::Elements;
use std::sync::atomic::Ordering;

use super::ContactStats;
use crate::forces::ElementState;
use crate::solve::problem::{Control, Probe, ProbeKind};
use crate::SolveError;

/// Sample times, channels (paired with their probes) and contact statistics.
pub(crate) type Recorded = (Vec<f64>, Vec<(Probe, Vec<f64>)>, Vec<ContactStats>);

/// Samples per channel reserved up front at most (512 KiB a channel). A
/// longer record grows as it fills (amortised doubling): reserving t_end/dt
/// rows per channel at the start made `t_end = 1e12` or `dt = 1e-15` abort
/// on allocation before the first step (issue 21/22), and a large model's
/// memory must not scale with the step count before anything is computed.
pub(crate) const MAX_RESERVED_SAMPLES: usize = 1 << 16;

/// Collects probe samples during a run (capacity reserved up front up to
/// [`MAX_RESERVED_SAMPLES`], and element-output scratch allocated once, so
/// recording does not allocate inside the step loop except when a record
/// longer than that grows).
#[derive(Debug)]
pub(crate) struct Recorder<'a> {
    probes: &'a [Probe],
    from: f64,
    /// Per-step contact statistics: (element, output index of `normal_force`, stats).
    stats: Vec<(usize, usize, ContactStats)>,
    /// Sample times.
    pub times: Vec<f64>,
    /// One column per probe.
    pub cols: Vec<Vec<f64>>,
    eq: Vec<Vec<f64>>,
    ev: Vec<Vec<f64>>,
    eout: Vec<Vec<f64>>,
    /// A located event that ended the step being observed: (element, time).
    located: Option<(usize, f64)>,
}

impl<'a> Recorder<'a> {
    /// Recorder for `probes`, keeping samples at t ≥ `from`, with room for
    /// `capacity` samples. Errors when a probe names a DOF, element or
    /// output that does not exist.
    pub(crate) fn new(
        probes: &'a [Probe],
        from: f64,
        capacity: usize,
        n: usize,
        elements: &Elements,
    ) -> Result<Self, SolveError> {
        for p in probes {
            let bad = match p.kind {
                ProbeKind::Displacement | ProbeKind::Velocity | ProbeKind::Acceleration => {
                    (p.dof >= n).then(|| format!("DOF {} out of range ({n} DOFs)", p.dof))
                }
                ProbeKind::Speed | ProbeKind::Angle => None,
                ProbeKind::Element { element, output } => match elements.get(element) {
                    None => Some(format!("element {element} does not exist")),
                    Some(e) if output >= e.output_names().len() => Some(format!(
                        "element `{}` has {} outputs",
                        e.name(),
                        e.output_names().len()
                    )),
                    _ => None,
                },
            };
            if let Some(reason) = bad {
                return Err(SolveError::Argument {
                    name: format!("probe `{}`", p.name),
                    reason,
                });
            }
        }
        let stats = elements
            .iter()
            .enumerate()
            .filter_map(|(e, el)| {
                let k = el
                    .output_names()
                    .iter()
                    .position(|o| o.ends_with(".normal_force"))?;
                Some((
                    e,
                    k,
                    ContactStats {
                        name: el.name().to_string(),
                        ..ContactStats::default()
                    },
                ))
            })
            .collect();
        let capacity = capacity.min(MAX_RESERVED_SAMPLES);
        Ok(Recorder {
            probes,
            from,
            stats,
            times: Vec::with_capacity(capacity),
            cols: probes
                .iter()
                .map(|_| Vec::with_capacity(capacity))
                .collect(),
            eq: elements.iter().map(|e| vec![0.0; e.dofs().len()]).collect(),
            ev: elements.iter().map(|e| vec![0.0; e.dofs().len()]).collect(),
            eout: elements
                .iter()
                .map(|e| vec![0.0; e.output_names().len()])
                .collect(),
            located: None,
        })
    }

    /// Record the state at time t (`slack` absorbs round-off in t); `spin`
    /// is (φ, Ω).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn push(
        &mut self,
        t: f64,
        slack: f64,
        u: &[f64],
        v: &[f64],
        a: &[f64],
        spin: (f64, f64),
        elements: &Elements,
    ) {
        if t + slack < self.from {
            return;
        }
        self.times.push(t);
        let mut evaluated = 0usize; // bit set of elements evaluated (first 64)
        for (p, c) in self.probes.iter().zip(self.cols.iter_mut()) {
            c.push(match p.kind {
                ProbeKind::Displacement => u[p.dof],
                ProbeKind::Velocity => v[p.dof],
                ProbeKind::Acceleration => a[p.dof],
                ProbeKind::Speed => spin.1,
                ProbeKind::Angle => spin.0,
                ProbeKind::Element { element, output } => {
                    if element >= 64 || evaluated & (1 << element) == 0 {
                        let el = &elements[element];
                        for (l, &d) in el.dofs().iter().enumerate() {
                            self.eq[element][l] = u[d];
                            self.ev[element][l] = v[d];
                        }
                        el.outputs(
                            &ElementState {
                                t,
                                phi: spin.0,
                                omega: spin.1,
                                q: &self.eq[element],
                                v: &self.ev[element],
                            },
                            &mut self.eout[element],
                        );
                        if element < 64 {
                            evaluated |= 1 << element;
                        }
                    }
                    self.eout[element][output]
                }
            });
        }
    }

    /// The step about to be observed ended at a located event of element
    /// `element` at time `t` (the adaptive method's event location): its
    /// contact statistics count from that time.
    pub(crate) fn located(&mut self, element: usize, t: f64) {
        self.located = Some((element, t));
    }

    /// Contact statistics after an accepted step of length h ending at t,
    /// with the state in global order (u, v).
    pub(crate) fn observe(
        &mut self,
        t: f64,
        h: f64,
        u: &[f64],
        v: &[f64],
        spin: (f64, f64),
        elements: &Elements,
    ) {
        for s in 0..self.stats.len() {
            let e = self.stats[s].0;
            for (l, &d) in elements[e].dofs().iter().enumerate() {
                self.eq[e][l] = u[d];
                self.ev[e][l] = v[d];
            }
        }
        self.observe_gathered(t, h, spin, elements);
    }

    /// As [`Recorder::observe`], with each element's local state given
    /// (q[e], v[e]) — the implicit integrator keeps them in its own order.
    pub(crate) fn observe_local(
        &mut self,
        t: f64,
        h: f64,
        q: &[Vec<f64>],
        v: &[Vec<f64>],
        spin: (f64, f64),
        elements: &Elements,
    ) {
        for s in 0..self.stats.len() {
            let e = self.stats[s].0;
            self.eq[e].copy_from_slice(&q[e]);
            self.ev[e].copy_from_slice(&v[e]);
        }
        self.observe_gathered(t, h, spin, elements);
    }

    fn observe_gathered(&mut self, t: f64, h: f64, spin: (f64, f64), elements: &Elements) {
        let located = self.located.take();
        // from record_from on (a step ending within round-off of it starts)
        if t + 1e-12 * h.max(1e-300) < self.from {
            return;
        }
        for (e, k, st) in self.stats.iter_mut() {
            elements[*e].outputs(
                &ElementState {
                    t,
                    phi: spin.0,
                    omega: spin.1,
                    q: &self.eq[*e],
                    v: &self.ev[*e],
                },
                &mut self.eout[*e],
            );
            let after = located.and_then(|(le, te)| (le == *e).then_some(t - te));
            st.step(h, self.eout[*e][*k], after);
        }
    }

    /// The recorded channels, paired with their probes, and the contact statistics.
    pub(crate) fn finish(self) -> Recorded {
        (
            self.times,
            self.probes.iter().cloned().zip(self.cols).collect(),
            self.stats.into_iter().map(|(_, _, s)| s).collect(),
        )
    }
}

/// Per-run helper around [`Control`]: throttled progress, cancellation.
pub(crate) struct Ticker<'a> {
    ctl: &'a Control,
    next: f64,
    every: f64,
}

impl<'a> Ticker<'a> {
    pub(crate) fn new(ctl: &'a Control, t_end: f64) -> Self {
        Ticker {
            ctl,
            next: 0.0,
            every: t_end / 200.0,
        }
    }

    /// Report progress at time t; true when the run must stop.
    #[inline]
    pub(crate) fn tick(&mut self, t: f64) -> bool {
        if t >= self.next {
            self.next = t + self.every;
            if let Some(p) = &self.ctl.progress {
                p(t);
            }
        }
        self.ctl
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }
}
