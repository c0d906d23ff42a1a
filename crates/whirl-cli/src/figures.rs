//! Figures of the linear analyses, built from results as plain plot data.

use whirl::solve::campbell::Campbell;
use whirl::solve::modal::Whirl;
use whirl::solve::unbalance::{Peak, UnbalanceResponse};
use whirl_plot::{Figure, Marker, Panel, Series};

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
pub fn campbell(c: &Campbell) -> Figure {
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
    Figure::new("whirl campbell").with_panel(p)
}

/// Unbalance response: amplitude (log) and phase vs speed per node/direction.
pub fn unbalance(r: &UnbalanceResponse, peaks: &[Peak]) -> Figure {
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
    let pts = peaks
        .iter()
        .map(|pk| {
            (
                pk.speed_rpm,
                pk.amplitude_m,
                format!("{:.0} rpm", pk.speed_rpm),
            )
        })
        .collect();
    for m in merged_markers(pts) {
        amp = amp.with_marker(m);
    }
    Figure::new("whirl unbalance")
        .with_panel(amp)
        .with_panel(ph)
}
