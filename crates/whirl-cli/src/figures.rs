//! Figures of the linear analyses and of transient runs, built from
//! results as plain plot data; the signal-analysis figures (full spectrum,
//! waterfall, Poincaré map, spin speed, bifurcation) are in [`signal`].

pub mod signal;
pub mod sweep;

use whirl::solve::campbell::Campbell;
use whirl::solve::modal::Whirl;
use whirl::solve::unbalance::{Peak, UnbalanceResponse};
use whirl_plot::{Figure, Heatmap, Marker, Panel, Series};

/// The model's name for figure titles: the model file's `[meta] name`, else
/// the file's stem (`examples/two_disk_rotor.toml` → `two_disk_rotor`).
pub fn model_name(model: &whirl::model::Model, path: &std::path::Path) -> String {
    let name = model.meta.name.trim();
    if name.is_empty() {
        stem(path)
    } else {
        name.to_string()
    }
}

/// A model file's stem, for titles when its name is not known.
pub fn stem(path: &std::path::Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// A figure title: `MODEL — WHAT` (just `WHAT` without a model name).
pub fn title(model: &str, what: &str) -> String {
    if model.is_empty() {
        what.to_string()
    } else {
        format!("{model} — {what}")
    }
}

/// `fig` with its title prefixed by the model's name.
pub fn named(mut fig: Figure, model: &str) -> Figure {
    fig.title = title(model, &fig.title);
    fig
}

/// The probe a lateral pair of channels belongs to: their common name
/// before the last `.` (`rotor.n10.y`, `rotor.n10.z` → `rotor.n10`), else
/// both names.
fn probe_of(y: &str, z: &str) -> String {
    match (y.rsplit_once('.'), z.rsplit_once('.')) {
        (Some((a, _)), Some((b, _))) if a == b => a.to_string(),
        _ => format!("{y}, {z}"),
    }
}

/// Palette indices (Okabe–Ito): forward vermillion, backward blue, other black.
fn whirl_color(w: Whirl) -> usize {
    match w {
        Whirl::Forward => 1,
        Whirl::Backward => 0,
        _ => 6,
    }
}

/// Markers whose x values lie within 3 % of each other get one combined
/// label (on the first), so close critical speeds or y/z peaks stay legible.
fn merged_markers(points: Vec<(f64, f64, String)>) -> Vec<Marker> {
    let mut out: Vec<Marker> = Vec::new();
    let mut anchor: Option<(usize, f64)> = None;
    let mut sorted = points;
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (x, y, label) in sorted {
        match anchor {
            Some((i, x0)) if (x - x0).abs() <= 0.03 * x0.abs().max(1e-12) => {
                if !out[i].label.contains(&label) {
                    out[i].label = format!("{} / {label}", out[i].label);
                }
                out.push(Marker::new(x, y, ""));
            }
            _ => {
                anchor = Some((out.len(), x));
                out.push(Marker::new(x, y, label));
            }
        }
    }
    out
}

/// Campbell diagram: branches coloured by whirl (dominant over the range),
/// the excitation line dashed, critical speeds marked.
pub fn campbell(c: &Campbell, model: &str) -> Figure {
    let mut p = Panel::new(
        "Campbell diagram (forward: vermillion, backward: blue)",
        "spin speed [rpm]",
        "damped natural frequency [Hz]",
    );
    for (b, br) in c.branches.iter().enumerate() {
        let nf = br.whirl.iter().filter(|w| **w == Whirl::Forward).count();
        let nb = br.whirl.iter().filter(|w| **w == Whirl::Backward).count();
        let w = if nf > nb {
            Whirl::Forward
        } else if nb > nf {
            Whirl::Backward
        } else {
            Whirl::Mixed
        };
        let tag = match w {
            Whirl::Forward => "F",
            Whirl::Backward => "B",
            _ => "",
        };
        p = p.with_series(
            Series::line(
                format!("mode {} {tag}", b + 1),
                c.speeds_rpm.clone(),
                br.frequency_hz.clone(),
            )
            .with_color(whirl_color(w)),
        );
    }
    let s0 = c.speeds_rpm[0];
    let s1 = *c.speeds_rpm.last().unwrap_or(&s0);
    p = p.with_series(
        Series::dashed(
            format!("{}× excitation", c.order),
            vec![s0, s1],
            vec![c.order * s0 / 60.0, c.order * s1 / 60.0],
        )
        .with_color(6),
    );
    let pts = c
        .critical_speeds
        .iter()
        .map(|cs| {
            let tag = match cs.whirl {
                Whirl::Forward => "F",
                Whirl::Backward => "B",
                _ => "",
            };
            (
                cs.speed_rpm,
                cs.frequency_hz,
                format!("{:.0} rpm {tag}", cs.speed_rpm),
            )
        })
        .collect();
    for m in merged_markers(pts) {
        p = p.with_marker(m);
    }
    let fmax = c
        .branches
        .iter()
        .flat_map(|b| b.frequency_hz.iter())
        .cloned()
        .fold(0.0, f64::max);
    p = p.with_y_range(0.0, fmax * 1.05).with_x_range(s0, s1);
    Figure::new(title(model, "Campbell diagram")).with_panel(p)
}

/// Unbalance response: amplitude (log) and phase vs speed per node/direction.
pub fn unbalance(r: &UnbalanceResponse, peaks: &[Peak], model: &str) -> Figure {
    let mut amp = Panel::new(
        "Unbalance response amplitude",
        "spin speed [rpm]",
        "amplitude [m]",
    )
    .log_y();
    let mut ph = Panel::new(
        "Unbalance response phase",
        "spin speed [rpm]",
        "phase [deg]",
    )
    .with_y_range(-180.0, 180.0);
    for nr in &r.nodes {
        for (dir, s) in [("y", &nr.y), ("z", &nr.z)] {
            let a: Vec<f64> = s.iter().map(|c| c.norm()).collect();
            let p: Vec<f64> = s.iter().map(|c| c.arg().to_degrees()).collect();
            amp = amp.with_series(Series::line(
                format!("{} {dir}", nr.label),
                r.speeds_rpm.clone(),
                a,
            ));
            ph = ph.with_series(Series::line(
                format!("{} {dir}", nr.label),
                r.speeds_rpm.clone(),
                p,
            ));
        }
    }
    // an unbounded peak has no amplitude to mark
    let pts = peaks
        .iter()
        .filter_map(|pk| Some((pk, pk.amplitude_m?)))
        .map(|(pk, a)| (pk.speed_rpm, a, format!("{:.0} rpm", pk.speed_rpm)))
        .collect();
    for m in merged_markers(pts) {
        amp = amp.with_marker(m);
    }
    Figure::new(title(model, "unbalance response"))
        .with_panel(amp)
        .with_panel(ph)
}

/// Envelope-preserving decimation for plotting: at most `2·buckets` points,
/// the min and max of each bucket in time order (a 178 000-sample record
/// draws as its visible envelope, fast).
fn decimate(t: &[f64], x: &[f64], buckets: usize) -> (Vec<f64>, Vec<f64>) {
    let n = t.len().min(x.len());
    if n <= 2 * buckets {
        return (t[..n].to_vec(), x[..n].to_vec());
    }
    let (mut tt, mut xx) = (
        Vec::with_capacity(2 * buckets),
        Vec::with_capacity(2 * buckets),
    );
    for b in 0..buckets {
        let (a, e) = (
            b * n / buckets,
            ((b + 1) * n / buckets).max(b * n / buckets + 1),
        );
        let (mut lo, mut hi) = (a, a);
        for k in a..e {
            if x[k] < x[lo] {
                lo = k;
            }
            if x[k] > x[hi] {
                hi = k;
            }
        }
        for k in if lo <= hi { [lo, hi] } else { [hi, lo] } {
            tt.push(t[k]);
            xx.push(x[k]);
        }
    }
    (tt, xx)
}

/// A clearance circle of radius `c` (m), dashed black, for orbit-like figures.
pub fn clearance_circle(c: f64) -> Series {
    let th: Vec<f64> = (0..=360).map(|k| (k as f64).to_radians()).collect();
    Series::dashed(
        format!("clearance {c:.3e} m"),
        th.iter().map(|a| c * a.cos()).collect(),
        th.iter().map(|a| c * a.sin()).collect(),
    )
    .with_color(6)
}

/// Most samples the orbit figure draws.
const ORBIT_POINTS: usize = 8000;

/// What the transient figures need besides the result.
pub struct TransientContext {
    /// Running speed of the steady part, rpm (None: not constant).
    pub rpm: Option<f64>,
    /// The lateral pair drawn as the orbit (DOFs y, z; the displacement
    /// channels recording them are drawn).
    pub orbit: Option<(usize, usize)>,
    /// A second body drawn in the orbit figure (a ball bearing's outer
    /// ring: paper 003's rotor and outer-ring orbits), DOFs y, z.
    pub ring: Option<(usize, usize)>,
    /// Ball bearings: (name, cage turns per revolution of the reference
    /// rotor) — the per-ball load figure of the first one whose ball loads
    /// were recorded.
    pub bearings: Vec<(String, f64)>,

    /// Stator boundary for the orbit: annular clearances, m.
    pub circles: Vec<f64>,
    /// Flat stops (angle rad, clearance m).
    pub stops: Vec<(f64, f64)>,
    /// The model's name, for the titles (see [`model_name`]).
    pub model: String,
}

impl TransientContext {
    /// The displacement channels (names) recording a DOF pair.
    pub fn channels_of(
        r: &whirl::solve::transient::TransientResult,
        pair: Option<(usize, usize)>,
    ) -> Option<(String, String)> {
        let of_dof = |d: usize| {
            r.channels
                .iter()
                .find(|(p, _)| {
                    p.dof == d && p.kind == whirl::solve::transient::ProbeKind::Displacement
                })
                .map(|(p, _)| p.name.clone())
        };
        let (y, z) = pair?;
        Some((of_dof(y)?, of_dof(z)?))
    }
}

/// Paper 001's layout of a rub run, one figure each: time waveform,
/// amplitude spectrum (peaks labelled in orders of the running speed),
/// orbit (with the stator boundary), normal contact forces, stator
/// accelerations; then the full spectrum and waterfall of the orbit pair,
/// its Poincaré map and the spin speed. Figures without data are left out.
pub fn transient(
    r: &whirl::solve::transient::TransientResult,
    ctx: &TransientContext,
) -> Vec<(&'static str, Figure)> {
    use whirl::signal::{amplitude_spectrum, find_peaks, label_peaks, Window};
    use whirl::solve::transient::ProbeKind;
    let t = &r.t;
    let mut figs = Vec::new();
    let chan = |name: &str| {
        r.channels
            .iter()
            .find(|(p, _)| p.name == name)
            .map(|(_, c)| c)
    };
    let orbit = TransientContext::channels_of(r, ctx.orbit);
    let ring = TransientContext::channels_of(r, ctx.ring);
    // waveform: the orbit pair, else every displacement channel (≤ 4)
    let disp: Vec<&(whirl::solve::transient::Probe, Vec<f64>)> = match &orbit {
        Some((y, z)) => r
            .channels
            .iter()
            .filter(|(p, _)| &p.name == y || &p.name == z)
            .collect(),
        None => r
            .channels
            .iter()
            .filter(|(p, _)| p.kind == ProbeKind::Displacement)
            .take(4)
            .collect(),
    };
    if !disp.is_empty() && t.len() > 1 {
        let mut p = Panel::new("Time waveform", "time [s]", "displacement [m]");
        for (pr, c) in &disp {
            let (tt, xx) = decimate(t, c, 2000);
            p = p.with_series(Series::line(pr.name.clone(), tt, xx));
        }
        figs.push((
            "waveform",
            Figure::new(title(&ctx.model, "time waveform")).with_panel(p),
        ));
        // spectrum of the second half (the steady part after the start)
        let a = t.len() / 2;
        let dt = (t[t.len() - 1] - t[a]) / (t.len() - 1 - a).max(1) as f64;
        let mut p = Panel::new(
            "Amplitude spectrum (Hann, second half of the record)",
            "frequency [Hz]",
            "amplitude [m]",
        )
        .log_y();
        let f_rot = ctx.rpm.map(|rpm| rpm / 60.0);
        let fmax = f_rot.map_or(0.5 / dt, |f| (10.0 * f).min(0.5 / dt));
        for (k, (pr, c)) in disp.iter().enumerate() {
            let s = amplitude_spectrum(&c[a..], dt, Window::Hann);
            let keep: Vec<usize> = (1..s.freq.len()).filter(|&i| s.freq[i] <= fmax).collect();
            let top = keep.iter().map(|&i| s.amp[i]).fold(0.0, f64::max);
            // floor the log axis 6 decades below the top
            let xs = keep.iter().map(|&i| s.freq[i]).collect();
            let ys = keep.iter().map(|&i| s.amp[i].max(top * 1e-6)).collect();
            p = p.with_series(Series::line(pr.name.clone(), xs, ys));
            if k == 0 {
                if let Some(f1) = f_rot {
                    let df = s.freq.get(1).copied().unwrap_or(0.0);
                    let mut peaks = find_peaks(&s, 1e-4, 8);
                    peaks.retain(|pk| pk.freq <= fmax);
                    // orders up to quarters (1/2×, 1/3×, 1/4×, 3/2×…), within 1.5 bins
                    label_peaks(&mut peaks, f1, 4, 1.5 * df, None);
                    for pk in peaks.iter().filter(|pk| !pk.label.is_empty()) {
                        p = p.with_marker(Marker::new(pk.freq, pk.amp, pk.label.clone()));
                    }
                }
            }
        }
        figs.push((
            "spectrum",
            Figure::new(title(&ctx.model, "amplitude spectrum")).with_panel(p),
        ));
    }
    // orbit over the last fifth of the record, with the stator boundary
    if let Some((yn, zn)) = &orbit {
        if let (Some(y), Some(z)) = (chan(yn), chan(zn)) {
            let a = 4 * y.len() / 5;
            let mut p = Panel::new(
                "Orbit (last fifth of the record)",
                format!("{yn} [m]"),
                format!("{zn} [m]"),
            )
            .with_series({
                // every k-th sample, ≤ ORBIT_POINTS drawn: the SVG (and the
                // report that inlines it) stays small; at case 3's 1780
                // samples per revolution that still leaves ~350 per turn
                let k = (y.len() - a).div_ceil(ORBIT_POINTS).max(1);
                let thin = |c: &[f64]| -> Vec<f64> {
                    let mut v: Vec<f64> = c[a..].iter().step_by(k).copied().collect();
                    if !(c.len() - 1 - a).is_multiple_of(k) {
                        v.push(c[c.len() - 1]);
                    }
                    v
                };
                Series::line("orbit", thin(y), thin(z))
            });
            let mut reach = whirl::signal::max_radius(&y[a..], &z[a..]);
            // a bearing's outer ring, in the same axes
            if let Some((ry, rz)) = ring.as_ref().and_then(|(a, b)| Some((chan(a)?, chan(b)?))) {
                let k = (ry.len() - a).div_ceil(ORBIT_POINTS).max(1);
                let thin = |c: &[f64]| -> Vec<f64> { c[a..].iter().step_by(k).copied().collect() };
                reach = reach.max(whirl::signal::max_radius(&ry[a..], &rz[a..]));
                p = p.with_series(Series::line("outer ring", thin(ry), thin(rz)).with_color(3));
            }
            for &c in &ctx.circles {
                reach = reach.max(c);
                p = p.with_series(clearance_circle(c));
            }
            for &(ang, c) in &ctx.stops {
                reach = reach.max(c);
                // the stop's face: a segment normal to its direction
                let (e, s) = ([ang.cos(), ang.sin()], [-ang.sin(), ang.cos()]);
                let h = 0.6 * c;
                p = p.with_series(
                    Series::line(
                        format!("stop {:.0}°", ang.to_degrees()),
                        vec![c * e[0] - h * s[0], c * e[0] + h * s[0]],
                        vec![c * e[1] - h * s[1], c * e[1] + h * s[1]],
                    )
                    .with_color(6),
                );
            }
            let m = 1.1 * reach.max(1e-12);
            p = p
                .with_x_range(-m, m)
                .with_y_range(-m, m)
                .with_equal_aspect();
            figs.push((
                "orbit",
                Figure::new(title(&ctx.model, &format!("orbit at {}", probe_of(yn, zn))))
                    .with_panel(p)
                    .with_size(900, 900),
            ));
        }
    }
    // the signal-analysis figures of the orbit pair
    let speed = r
        .channels
        .iter()
        .find(|(p, _)| p.kind == ProbeKind::Speed)
        .map(|(_, c)| c.as_slice());
    let f_rot = ctx.rpm.map(|rpm| rpm / 60.0).or_else(|| {
        // the mean speed of the second half
        let w = &speed?[t.len() / 2..];
        let mean = w.iter().sum::<f64>() / w.len().max(1) as f64;
        (mean > 0.0).then_some(mean / std::f64::consts::TAU)
    });
    let pair = orbit.as_ref().and_then(|(yn, zn)| {
        Some((
            (yn.as_str(), chan(yn)?.as_slice()),
            (zn.as_str(), chan(zn)?.as_slice()),
        ))
    });
    if let Some((y, z)) = pair {
        if let Some(f) = signal::full_spectrum_figure(t, y, z, f_rot) {
            figs.push(("full_spectrum", named(f, &ctx.model)));
        }
    }
    let wf_chan = pair
        .map(|(y, _)| y)
        .or_else(|| disp.first().map(|(p, c)| (p.name.as_str(), c.as_slice())));
    if let Some(x) = wf_chan {
        if let Some(f) = signal::waterfall_figure(t, x, speed, f_rot) {
            figs.push(("waterfall", named(f, &ctx.model)));
        }
    }
    if let (Some((y, z)), Some(phi)) = (pair, spin_angle(r, t, speed, ctx.rpm)) {
        if let Some(f) = signal::poincare_figure(t, y, z, &phi, &ctx.circles) {
            figs.push(("poincare", named(f, &ctx.model)));
        }
    }
    // contact forces and stator accelerations
    for (name, what, suffix, unit) in [
        (
            "contact_force",
            "Normal contact force",
            ".normal_force",
            "force [N]",
        ),
        (
            "stator_acceleration",
            "Stator acceleration",
            ".acc",
            "acceleration [m/s²]",
        ),
    ] {
        let chans: Vec<_> = r
            .channels
            .iter()
            .filter(|(p, _)| p.name.ends_with(suffix))
            .collect();
        if chans.is_empty() || t.len() < 2 {
            continue;
        }
        let mut p = Panel::new(what, "time [s]", unit);
        for (pr, c) in chans {
            let (tt, xx) = decimate(t, c, 2000);
            p = p.with_series(Series::line(pr.name.clone(), tt, xx));
        }
        figs.push((
            name,
            Figure::new(self::title(&ctx.model, &what.to_lowercase())).with_panel(p),
        ));
    }
    if let Some(f) = speed.and_then(|w| signal::spin_speed_figure(t, w)) {
        figs.push(("spin_speed", named(f, &ctx.model)));
    }
    if let Some(f) = ball_loads_figure(r, ctx) {
        figs.push(("ball_loads", f));
    }
    figs
}

/// Paper 003 Fig. 22's view of a ball bearing: each ball's load over the
/// last cage revolution of the record (a map: time × ball number), and the
/// number of balls loaded at a time. None unless a bearing's ball loads
/// were recorded and the speed is constant.
fn ball_loads_figure(
    r: &whirl::solve::transient::TransientResult,
    ctx: &TransientContext,
) -> Option<Figure> {
    let t = &r.t;
    let (name, balls) = ctx.bearings.iter().find_map(|(n, kappa)| {
        let balls: Vec<&Vec<f64>> = (1..)
            .map_while(|j| {
                let want = format!("{n}.ball{j}");
                r.channels
                    .iter()
                    .find(|(p, _)| p.name == want)
                    .map(|(_, c)| c)
            })
            .collect();
        (!balls.is_empty()).then_some(((n.clone(), *kappa), balls))
    })?;
    let (bearing, kappa) = name;
    let f_cage = ctx.rpm? / 60.0 * kappa.abs();
    if f_cage <= 0.0 || t.len() < 4 {
        return None;
    }
    let t_end = t[t.len() - 1];
    let a = t.partition_point(|&x| x < t_end - 1.0 / f_cage);
    if t.len() - a < 4 {
        return None;
    }
    // at most 600 time columns
    let step = (t.len() - a).div_ceil(600).max(1);
    let idx: Vec<usize> = (a..t.len()).step_by(step).collect();
    let xs: Vec<f64> = idx.iter().map(|&i| t[i]).collect();
    let ys: Vec<f64> = (1..=balls.len()).map(|j| j as f64).collect();
    let z: Vec<Vec<f64>> = idx
        .iter()
        .map(|&i| balls.iter().map(|c| c[i]).collect())
        .collect();
    let top = z.iter().flatten().cloned().fold(0.0, f64::max);
    let mut fig = Figure::new(title(
        &ctx.model,
        &format!("ball loads of {bearing} over the last cage revolution"),
    ));
    if top > 0.0 {
        let heat = Heatmap::new(xs.clone(), ys, z.clone(), "ball load [N]".to_string())
            .with_range(0.0, top);
        fig = fig.with_panel(
            Panel::new(
                format!(
                    "{bearing}: load of each ball (cage period {:.4e} s)",
                    1.0 / f_cage
                ),
                "time [s]",
                "ball number",
            )
            .with_heatmap(heat),
        );
    }
    let loaded: Vec<f64> = z
        .iter()
        .map(|row| row.iter().filter(|q| **q > 0.0).count() as f64)
        .collect();
    fig = fig.with_panel(
        Panel::new(
            format!("{bearing}: balls loaded at a time"),
            "time [s]",
            "balls",
        )
        .with_series(Series::line("loaded balls", xs, loaded)),
    );
    Some(fig)
}

/// The spin angle at the recorded times (rad): the angle channel if one was
/// recorded; else the speed channel integrated by the trapezoidal rule
/// (exact for a constant speed or a linear ramp) from Ω(t0)·t0 at the first
/// recorded time t0 (the angle itself when the record starts at 0 or the
/// speed is constant); else Ω·t at a constant `rpm`. None without any.
fn spin_angle(
    r: &whirl::solve::transient::TransientResult,
    t: &[f64],
    speed: Option<&[f64]>,
    rpm: Option<f64>,
) -> Option<Vec<f64>> {
    use whirl::solve::transient::ProbeKind;
    if let Some((_, c)) = r.channels.iter().find(|(p, _)| p.kind == ProbeKind::Angle) {
        return Some(c.clone());
    }
    let (t0, n) = (*t.first()?, t.len());
    if let Some(w) = speed.filter(|w| w.len() == n && n >= 2) {
        let dt = (t[n - 1] - t0) / (n - 1) as f64;
        return Some(whirl::signal::angle_from_speed(w, dt, w[0] * t0));
    }
    let om = rpm? * std::f64::consts::TAU / 60.0;
    Some(t.iter().map(|t| om * t).collect())
}

/// A transient sweep's amplitudes of one probe drawn over a branch: (probe
/// name, parameter values in the branch's unit, the largest |x|).
pub type Overlay = (String, Vec<f64>, Vec<f64>);

/// A harmonic-balance branch: each displacement probe's largest |x| over
/// the period against the parameter, stable parts solid and unstable ones
/// dashed (the same colour per probe), the bifurcations marked.
pub fn branch(
    b: &whirl::solve::hb::continuation::Branch,
    r: &[whirl::solve::hb::response::PointResponse],
    located: &[whirl::solve::hb::response::PointResponse],
    (scale, path, unit): (f64, &str, &str),
    overlay: &[Overlay],
    model: &str,
) -> Figure {
    let mut panel = Panel::new(
        "Periodic steady states (harmonic balance)",
        format!("{path} [{unit}]"),
        "largest |x| over the period [m]",
    );
    let x: Vec<f64> = b.points.iter().map(|p| p.lambda / scale).collect();
    let probes = r.first().map_or(0, |f| f.probes.len());
    for i in 0..probes {
        let name = &r[0].probes[i].name;
        let y: Vec<f64> = r.iter().map(|p| p.probes[i].max_abs).collect();
        // runs of equal stability, each sharing its end point with the next
        let mut start = 0;
        let (mut solid_named, mut dashed_named) = (false, false);
        while start + 1 < x.len() {
            let s = b.points[start].stable;
            let mut end = start + 1;
            while end + 1 < x.len() && b.points[end].stable == s {
                end += 1;
            }
            let unstable = s == Some(false);
            let label = match (unstable, solid_named, dashed_named) {
                (false, false, _) => {
                    solid_named = true;
                    name.clone()
                }
                (true, _, false) => {
                    dashed_named = true;
                    format!("{name} (unstable)")
                }
                _ => String::new(),
            };
            let (xs, ys) = (x[start..=end].to_vec(), y[start..=end].to_vec());
            let series = if unstable {
                Series::dashed(label, xs, ys)
            } else {
                Series::line(label, xs, ys)
            };
            panel = panel.with_series(series.with_color(i));
            start = end;
        }
        // a transient sweep's end states of the same probe, as points
        if let Some((_, xs, ys)) = overlay.iter().find(|(p, _, _)| p == name) {
            panel = panel.with_series(
                Series::points(format!("{name} (transient sweep)"), xs.clone(), ys.clone())
                    .with_color(i),
            );
        }
    }
    if probes > 0 {
        for (f, at) in b.bifurcations.iter().zip(located) {
            let kind = match f.kind {
                whirl::solve::hb::continuation::BifurcationKind::Fold => "fold",
                whirl::solve::hb::continuation::BifurcationKind::BranchPoint => "branch point",
                whirl::solve::hb::continuation::BifurcationKind::PeriodDoubling => {
                    "period doubling"
                }
                whirl::solve::hb::continuation::BifurcationKind::NeimarkSacker => "Neimark–Sacker",
                whirl::solve::hb::continuation::BifurcationKind::NonSmooth => "non-smooth",
            };
            panel = panel.with_marker(Marker::new(
                f.lambda / scale,
                at.probes[0].max_abs,
                format!("{kind} {:.4} {unit}", f.lambda / scale),
            ));
        }
    }
    Figure::new(title(model, "periodic steady-state branch")).with_panel(panel)
}

/// Periodic orbits of a branch in the plane of a DOF pair (the first
/// contact's rotor point), stable ones solid and unstable ones dashed, with
/// the stator's clearance circles: the coexisting orbits at one parameter
/// value side by side. Each orbit is (label, stability, its time series).
pub fn hb_orbits(
    orbits: &[(String, Option<bool>, &whirl::solve::hb::response::Orbit)],
    (yn, zn): (&str, &str),
    circles: &[f64],
    model: &str,
) -> Figure {
    let mut p = Panel::new(
        "Periodic orbits (harmonic balance, one period)",
        format!("{yn} [m]"),
        format!("{zn} [m]"),
    );
    for (k, (label, stable, o)) in orbits.iter().enumerate() {
        let chan = |n: &str| o.channels.iter().find(|(c, _)| c == n).map(|(_, x)| x);
        let (Some(y), Some(z)) = (chan(yn), chan(zn)) else {
            continue;
        };
        // closed: the period's first sample again at its end
        let close = |c: &[f64]| c.iter().chain(c.first()).copied().collect::<Vec<f64>>();
        let series = if *stable == Some(false) {
            Series::dashed(format!("{label}, unstable"), close(y), close(z))
        } else {
            Series::line(label.clone(), close(y), close(z))
        };
        p = p.with_series(series.with_color(k));
    }
    for &c in circles {
        p = p.with_series(clearance_circle(c));
    }
    Figure::new(title(model, "periodic orbits")).with_panel(p.with_equal_aspect())
}

#[cfg(test)]
mod tests {
    use super::decimate;

    #[test]
    fn decimation_keeps_the_envelope() {
        let t: Vec<f64> = (0..100_000).map(|k| k as f64).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|k| (k * 0.37).sin() * (1.0 + k / 1e5))
            .collect();
        let (tt, xx) = decimate(&t, &x, 500);
        assert!(tt.len() <= 1000 && tt.windows(2).all(|w| w[0] <= w[1]));
        let max = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let min = |v: &[f64]| v.iter().cloned().fold(f64::INFINITY, f64::min);
        assert_eq!(max(&xx), max(&x));
        assert_eq!(min(&xx), min(&x));
    }
}
