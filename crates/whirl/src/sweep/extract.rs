//! Steady-state extraction of one sweep case: the numbers a sweep keeps per
//! case from its recorded window (the run records only after the discarded
//! revolutions).
//!
//! Per recorded channel (not the speed and angle channels): `NAME.amplitude`
//! (half the peak-to-peak), `NAME.peak` (the largest |value|: paper 002's
//! "amplitude" of an orbit offset by a loose pedestal), `NAME.mean`,
//! `NAME.rms`. The orbit pair (the y,
//! z displacement channels at the first contact's node, else the first two
//! displacement channels): `orbit.max_radius`, `orbit.period` (the period of
//! the once-per-revolution samples of y, 0 when none up to 8 is found within
//! 1 % of the orbit's size: quasi-periodic, chaotic or not settled),
//! `orbit.whirl` (`forward`/`backward` from the angular momentum). The three
//! strongest spectral lines of the orbit's y channel (Hann window):
//! `peakK.frequency_hz`, `peakK.amplitude`, `peakK.order` (label in orders of
//! the running speed, empty when none). Per contact, over the window:
//! `C.contact_fraction`, `C.impacts`, `C.longest_contact_s`,
//! `C.max_normal_force_n`, `C.mean_normal_force_n`, `C.rub` (`none`,
//! `partial`, `full`) and `C.impacts_per_rev`. Poincaré samples of every
//! displacement channel, once per revolution from the spin angle (cubic
//! interpolation), and the orbit y channel's spectrum go to separate long
//! tables.

use crate::model::Model;
use crate::signal::{
    amplitude_spectrum, angular_momentum, classify_rub, detect_period, find_peaks, label_peaks,
    max_radius, poincare_by_angle, Interpolation, Periodicity, RubForm, Window,
};
use crate::solve::problem::speed_profile;
use crate::solve::problem::{Probe, ProbeKind};
use crate::solve::transient::TransientResult;
use crate::system::System;

/// Spectral lines kept per case.
const PEAKS: usize = 3;
/// Contact fraction from which a window is continuous (full) rub.
const FULL: f64 = 0.99;

/// The columns of a sweep's result table (besides case, parameters, status
/// and error), fixed by the model's structure: every case of the sweep has
/// them, a failed case with NaN and empty strings.
#[derive(Debug, Clone, PartialEq)]
pub struct Schema {
    /// Numeric columns.
    pub numbers: Vec<String>,
    /// Text columns.
    pub texts: Vec<String>,
    /// Channels whose Poincaré samples are kept.
    pub poincare: Vec<String>,
    /// Orbit pair (channel indices into the run's probes).
    orbit: Option<(usize, usize)>,
    contacts: Vec<String>,
    /// The channel whose spectrum (waterfall rows, `peakK.*` lines) is
    /// kept: the orbit's y channel unless chosen
    /// ([`with_spectrum_channel`](Self::with_spectrum_channel)).
    spectrum_channel: Option<usize>,
    /// Channel names, in probe order.
    channels: Vec<String>,
}

/// What one case produced, aligned with its [`Schema`].
#[derive(Debug, Clone, PartialEq)]
pub struct Extracted {
    /// One per `Schema::numbers`.
    pub numbers: Vec<f64>,
    /// One per `Schema::texts`.
    pub texts: Vec<String>,
    /// One sample list per `Schema::poincare`.
    pub poincare: Vec<Vec<f64>>,
    /// Amplitude spectrum of the orbit's y channel (or the schema's chosen
    /// channel; Hz, channel units) up
    /// to 10× the running speed, at most [`SPECTRUM_BINS`] bins (each the
    /// largest of its group of FFT bins): the rows of a sweep's waterfall.
    pub spectrum: (Vec<f64>, Vec<f64>),
}

/// Bins kept of each case's spectrum.
pub const SPECTRUM_BINS: usize = 400;

fn measured(p: &Probe) -> bool {
    !matches!(p.kind, ProbeKind::Speed | ProbeKind::Angle)
}

impl Schema {
    /// The schema of runs of `model` recording `probes` (the run's own,
    /// from `TransientProblem::from_model`).
    pub fn new(model: &Model, sys: &System, probes: &[Probe]) -> Schema {
        let mut numbers = Vec::new();
        for p in probes.iter().filter(|p| measured(p)) {
            for q in ["amplitude", "peak", "mean", "rms"] {
                numbers.push(format!("{}.{q}", p.name));
            }
        }
        let disp: Vec<usize> = (0..probes.len())
            .filter(|&i| probes[i].kind == ProbeKind::Displacement)
            .collect();
        // the contact node's pair, else the first two displacement channels
        let at_contact = model.contacts.first().and_then(|c| {
            let [dy, dz] = crate::solve::problem::contact_rotor_dofs(model, sys, c)?;
            let y = disp.iter().copied().find(|&i| probes[i].dof == dy)?;
            let z = disp.iter().copied().find(|&i| probes[i].dof == dz)?;
            Some((y, z))
        });
        let orbit = at_contact.or(match disp.as_slice() {
            [a, b, ..] => Some((*a, *b)),
            _ => None,
        });
        let mut texts = Vec::new();
        if orbit.is_some() {
            numbers.push("orbit.max_radius".into());
            numbers.push("orbit.period".into());
            texts.push("orbit.whirl".into());
        }
        if orbit.is_some() || !disp.is_empty() {
            for k in 1..=PEAKS {
                numbers.push(format!("peak{k}.frequency_hz"));
                numbers.push(format!("peak{k}.amplitude"));
                texts.push(format!("peak{k}.order"));
            }
        }
        let contacts: Vec<String> = (0..model.contacts.len())
            .map(|i| model.contact_name(i))
            .collect();
        for c in &contacts {
            for q in [
                "contact_fraction",
                "impacts",
                "longest_contact_s",
                "max_normal_force_n",
                "mean_normal_force_n",
                "impacts_per_rev",
            ] {
                numbers.push(format!("{c}.{q}"));
            }
            texts.push(format!("{c}.rub"));
        }
        Schema {
            numbers,
            texts,
            poincare: disp.iter().map(|&i| probes[i].name.clone()).collect(),
            orbit,
            contacts,
            spectrum_channel: None,
            channels: probes.iter().map(|p| p.name.clone()).collect(),
        }
    }

    /// Keep the spectrum of the recorded channel `name` (e.g. a casing
    /// acceleration, paper 003's cascade) instead of the orbit's y; an
    /// error names the channels when there is none of that name.
    pub fn with_spectrum_channel(mut self, name: &str) -> Result<Schema, String> {
        match self.channels.iter().position(|c| c == name) {
            Some(i) => {
                self.spectrum_channel = Some(i);
                Ok(self)
            }
            None => Err(format!(
                "no recorded channel `{name}`; the model records {}",
                self.channels.join(", ")
            )),
        }
    }

    /// The channel chosen by [`with_spectrum_channel`](Self::with_spectrum_channel), if any.
    pub fn chosen_channel(&self) -> Option<&str> {
        self.spectrum_channel.map(|i| self.channels[i].as_str())
    }

    /// Name of the channel whose spectrum is kept (None: no spectrum).
    pub fn spectrum_channel_name(&self) -> Option<&str> {
        self.spectrum_index().map(|i| self.channels[i].as_str())
    }

    /// Index of the channel whose spectrum is kept: the chosen one, else the
    /// orbit's y, else the first displacement channel.
    fn spectrum_index(&self) -> Option<usize> {
        let first_disp = self
            .poincare
            .first()
            .and_then(|n| self.channels.iter().position(|c| c == n));
        self.spectrum_channel
            .or(self.orbit.map(|o| o.0))
            .or(first_disp)
    }

    /// Empty values: what a failed case records.
    pub fn empty(&self) -> Extracted {
        Extracted {
            numbers: vec![f64::NAN; self.numbers.len()],
            texts: vec![String::new(); self.texts.len()],
            poincare: vec![Vec::new(); self.poincare.len()],
            spectrum: (Vec::new(), Vec::new()),
        }
    }

    /// Extract a completed run of `model` (its recorded window).
    pub fn extract(&self, model: &Model, r: &TransientResult) -> Extracted {
        let mut numbers = Vec::with_capacity(self.numbers.len());
        let mut texts = Vec::with_capacity(self.texts.len());
        let n = r.t.len();
        let dt = if n > 1 {
            (r.t[n - 1] - r.t[0]) / (n - 1) as f64
        } else {
            f64::NAN
        };
        let t0 = r.t.first().copied().unwrap_or(0.0);
        for (_, x) in r.channels.iter().filter(|(p, _)| measured(p)) {
            let (lo, hi) = x
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(*v), b.max(*v))
                });
            let m = x.len().max(1) as f64;
            numbers.push(0.5 * (hi - lo));
            numbers.push(hi.abs().max(lo.abs()));
            numbers.push(x.iter().sum::<f64>() / m);
            numbers.push((x.iter().map(|v| v * v).sum::<f64>() / m).sqrt());
        }
        let speed = speed_profile(model);
        let phi: Vec<f64> = r.t.iter().map(|&t| speed.angle(t)).collect();
        let revs = if n > 1 {
            (phi[n - 1] - phi[0]).abs() / std::f64::consts::TAU
        } else {
            0.0
        };
        let section = |x: &[f64]| poincare_by_angle(x, &phi, t0, dt, 0.0, Interpolation::Cubic).1;
        if let Some((iy, iz)) = self.orbit {
            let (y, z) = (&r.channels[iy].1, &r.channels[iz].1);
            let reach = max_radius(y, z);
            numbers.push(reach);
            let ps = section(y);
            numbers.push(match detect_period(&ps, 8, 0.01, reach) {
                Periodicity::Period(k) => k as f64,
                Periodicity::Unresolved => 0.0,
            });
            let h = angular_momentum(y, z, dt);
            texts.push(
                if h > 0.0 {
                    "forward"
                } else if h < 0.0 {
                    "backward"
                } else {
                    ""
                }
                .into(),
            );
        }
        let mut spectrum = (Vec::new(), Vec::new());
        if let Some(ic) = self.spectrum_index() {
            let s = amplitude_spectrum(&r.channels[ic].1, dt, Window::Hann);
            let mut peaks = find_peaks(&s, 1e-4, PEAKS);
            let mut fmax = f64::INFINITY;
            if let crate::system::speed::SpeedProfile::Constant(w) = speed {
                let df = s.freq.get(1).copied().unwrap_or(0.0);
                let f_rot = w.abs() / std::f64::consts::TAU;
                // orders down to 1/8 (paper 001's cascade reaches 1/6)
                label_peaks(&mut peaks, f_rot, 8, 1.5 * df, None);
                if f_rot > 0.0 {
                    fmax = 10.0 * f_rot;
                }
            }
            let keep = s.freq.iter().take_while(|&&f| f <= fmax).count();
            let group = keep.div_ceil(SPECTRUM_BINS).max(1);
            for g in (0..keep).step_by(group) {
                let e = (g + group).min(keep);
                let k = (g..e).fold(g, |a, j| if s.amp[j] > s.amp[a] { j } else { a });
                spectrum.0.push(s.freq[k]);
                spectrum.1.push(s.amp[k]);
            }
            for k in 0..PEAKS {
                match peaks.get(k) {
                    Some(p) => {
                        numbers.push(p.freq);
                        numbers.push(p.amp);
                        texts.push(p.label.clone());
                    }
                    None => {
                        numbers.push(f64::NAN);
                        numbers.push(f64::NAN);
                        texts.push(String::new());
                    }
                }
            }
        }
        for c in &self.contacts {
            let stats = r.contact_stats.iter().find(|s| &s.name == c);
            let normal = r
                .channels
                .iter()
                .find(|(p, _)| p.name == format!("{c}.normal_force"))
                .map(|(_, x)| x.as_slice());
            match stats {
                Some(s) => {
                    numbers.push(s.fraction());
                    numbers.push(s.impacts as f64);
                    numbers.push(s.longest);
                    numbers.push(s.max_normal);
                    numbers.push(s.mean_normal());
                }
                None => numbers.extend([f64::NAN; 5]),
            }
            let class = normal.map(|f| classify_rub(f, revs, FULL));
            numbers.push(class.map_or(f64::NAN, |k| k.impacts_per_rev));
            texts.push(
                match class.map(|k| k.form) {
                    Some(RubForm::None) => "none",
                    Some(RubForm::Partial) => "partial",
                    Some(RubForm::Full) => "full",
                    None => "",
                }
                .into(),
            );
        }
        let poincare = r
            .channels
            .iter()
            .filter(|(p, _)| p.kind == ProbeKind::Displacement)
            .map(|(_, x)| section(x))
            .collect();
        Extracted {
            numbers,
            texts,
            poincare,
            spectrum,
        }
    }
}
