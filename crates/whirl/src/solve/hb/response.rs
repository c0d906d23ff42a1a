//! What a converged orbit means at the probes and contacts: the full
//! response recovered from the condensed one, each probe's largest |x|,
//! RMS and harmonic magnitudes over the period, each contact's share of
//! the period in contact and its largest normal force, and how much of the
//! response the top harmonic holds (the truncation check).

use super::fourier::{cos_index, derivative, Fourier};
use super::Evaluator;
use crate::forces::ElementState;
use crate::solve::problem::{Probe, ProbeKind};
use crate::SolveError;
use serde::Serialize;

/// One probe over the period.
#[derive(Debug, Clone, Serialize)]
pub struct ProbeResponse {
    /// Channel name.
    pub name: String,
    /// Largest |x(t)| over the period (m, m/s, m/s²; rad for rotations).
    pub max_abs: f64,
    /// RMS over the period.
    pub rms: f64,
    /// Magnitude of harmonics 0 … H (|a₀|, then √(a_k² + b_k²)).
    pub harmonics: Vec<f64>,
}

/// One contact over the period.
#[derive(Debug, Clone, Serialize)]
pub struct ContactResponse {
    /// Element name.
    pub name: String,
    /// Share of the samples in contact, 0 … 1.
    pub fraction: f64,
    /// Largest normal force, N.
    pub max_normal_force: f64,
}

/// A point's response.
#[derive(Debug, Clone, Serialize)]
pub struct PointResponse {
    /// Probes (displacement, velocity, acceleration ones).
    pub probes: Vec<ProbeResponse>,
    /// Contacts (elements with `normal_force` and `in_contact` outputs).
    pub contacts: Vec<ContactResponse>,
    /// Share of the response's dynamic energy (Σ over DOFs of the
    /// harmonics' squared magnitudes) in the top harmonic H.
    pub top_harmonic_share: f64,
    /// The full response's coefficients, n(2H + 1), coefficient-major.
    #[serde(skip)]
    pub coefficients: Vec<f64>,
}

/// The coefficients (2H + 1) of what `probe` records, from the full
/// response's coefficients (n DOFs, coefficient-major) at base frequency
/// ω; None for a probe that is not a displacement, velocity or
/// acceleration.
fn probe_coefficients(full: &[f64], n: usize, probe: &Probe, omega: f64) -> Option<Vec<f64>> {
    let nc = full.len() / n;
    let mut c: Vec<f64> = (0..nc).map(|k| full[k * n + probe.dof]).collect();
    let mut dc = vec![0.0; nc];
    match probe.kind {
        ProbeKind::Displacement => {}
        ProbeKind::Velocity => {
            derivative(&c, omega, &mut dc);
            c = dc;
        }
        ProbeKind::Acceleration => {
            derivative(&c, omega, &mut dc);
            derivative(&dc, omega, &mut c);
        }
        _ => return None,
    }
    Some(c)
}

/// A periodic orbit as time series: one period of the base frequency.
#[derive(Debug, Clone)]
pub struct Orbit {
    /// Time from the period's start, s (`samples` points, the period's end
    /// left out).
    pub t: Vec<f64>,
    /// Each probe's channel (name, samples), in the probes' order.
    pub channels: Vec<(String, Vec<f64>)>,
}

/// The orbit of a point as time series at `probes` over one period
/// T = 2π/ω of the base frequency ω, `samples` points (rounded up to an
/// even count above 4H, which the transform needs), from the full
/// response's coefficients ([`PointResponse::coefficients`], n DOFs,
/// coefficient-major). The samples are the Fourier series itself, so
/// exact for the computed harmonics at any count.
pub fn orbit(
    coefficients: &[f64],
    n: usize,
    omega: f64,
    probes: &[Probe],
    samples: usize,
) -> Orbit {
    let h = (coefficients.len() / n - 1) / 2;
    let ns = samples.max(4 * h + 2).next_multiple_of(2);
    let mut fourier = Fourier::new(h, ns);
    let period = std::f64::consts::TAU / omega;
    let t = (0..ns).map(|j| period * j as f64 / ns as f64).collect();
    let channels = probes
        .iter()
        .filter_map(|pr| {
            let c = probe_coefficients(coefficients, n, pr, omega)?;
            let mut x = vec![0.0; ns];
            fourier.synthesize(&c, &mut x);
            Some((pr.name.clone(), x))
        })
        .collect();
    Orbit { t, channels }
}

/// The transform [`respond`] takes for the points of `ev`'s problem.
pub fn transform(ev: &Evaluator<'_, '_>) -> Fourier {
    let s = &ev.problem.settings;
    Fourier::new(s.harmonics, s.sample_count())
}

/// The response at the converged (z, λ); `fourier` is the problem's
/// transform (H harmonics on its N samples: [`transform`], made once for
/// all the points of a branch).
pub fn respond(
    ev: &mut Evaluator<'_, '_>,
    fourier: &mut Fourier,
    z: &[f64],
    lambda: f64,
    probes: &[Probe],
) -> Result<PointResponse, SolveError> {
    let p = ev.problem;
    let (n, h) = (ev.sys().n(), p.settings.harmonics);
    let nc = 2 * h + 1;
    let mut full = vec![0.0; n * nc];
    ev.recover(z, lambda, &mut full)?;
    let (spin, omega) = p.frequencies(lambda);
    let ns = fourier.samples();
    let coef = |d: usize| -> Vec<f64> { (0..nc).map(|c| full[c * n + d]).collect() };
    let mut x = vec![0.0; ns];
    let mut out = Vec::new();
    for pr in probes {
        let Some(c) = probe_coefficients(&full, n, pr, omega) else {
            continue;
        };
        fourier.synthesize(&c, &mut x);
        let max_abs = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / ns as f64).sqrt();
        let mut harmonics = vec![c[0].abs()];
        harmonics.extend((1..=h).map(|k| c[cos_index(k)].hypot(c[cos_index(k) + 1])));
        out.push(ProbeResponse {
            name: pr.name.clone(),
            max_abs,
            rms,
            harmonics,
        });
    }
    // the top harmonic's share of the dynamic part
    let (mut top, mut all) = (0.0, 0.0);
    for d in 0..n {
        for k in 1..=h {
            let e = full[cos_index(k) * n + d].powi(2) + full[(cos_index(k) + 1) * n + d].powi(2);
            all += e;
            if k == h {
                top += e;
            }
        }
    }
    // contacts: their outputs at the samples of their DOFs' motion
    let mut contacts = Vec::new();
    let period = std::f64::consts::TAU / omega;
    for el in ev.elements() {
        let names = el.output_names();
        let find = |s: &str| names.iter().position(|x| x.ends_with(&format!(".{s}")));
        let (Some(fi), Some(ci)) = (find("normal_force"), find("in_contact")) else {
            continue;
        };
        let dofs = el.dofs();
        let samples: Vec<(Vec<f64>, Vec<f64>)> = dofs
            .iter()
            .map(|&d| {
                let c = coef(d);
                let mut dc = vec![0.0; nc];
                derivative(&c, omega, &mut dc);
                let (mut q, mut v) = (vec![0.0; ns], vec![0.0; ns]);
                fourier.synthesize(&c, &mut q);
                fourier.synthesize(&dc, &mut v);
                (q, v)
            })
            .collect();
        let mut o = vec![0.0; names.len()];
        let (mut inside, mut fmax) = (0usize, 0.0f64);
        let (mut q, mut v) = (vec![0.0; dofs.len()], vec![0.0; dofs.len()]);
        for j in 0..ns {
            for (l, (qs, vs)) in samples.iter().enumerate() {
                q[l] = qs[j];
                v[l] = vs[j];
            }
            let t = period * j as f64 / ns as f64;
            el.outputs(
                &ElementState {
                    t,
                    phi: spin * t,
                    omega: spin,
                    q: &q,
                    v: &v,
                },
                &mut o,
            );
            if o[ci] > 0.5 {
                inside += 1;
            }
            fmax = fmax.max(o[fi]);
        }
        contacts.push(ContactResponse {
            name: el.name().to_string(),
            fraction: inside as f64 / ns as f64,
            max_normal_force: fmax,
        });
    }
    Ok(PointResponse {
        probes: out,
        contacts,
        top_harmonic_share: if all > 0.0 { top / all } else { 0.0 },
        coefficients: full,
    })
}
