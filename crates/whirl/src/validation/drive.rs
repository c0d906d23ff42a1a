//! Non-ideal drive (issue 8): the Sommerfeld effect on the shipped
//! `examples/drive/sommerfeld.toml` — an unbalanced rotor on an isotropic
//! support run up from rest by a linear motor — against the stationary
//! energy balance, and the energy balance of the run itself.

use super::{Case, Criterion, Row};
use crate::model::Model;
use crate::solve::transient::setup::TransientRun;

pub(super) fn cases() -> Vec<Case> {
    vec![Case {
        name: "sommerfeld_capture",
        description: "unbalanced rotor (M = 10 kg, k = 1e5 N/m, c = 20 N·s/m, m e = 0.01 kg·m, J = 1 kg·m²) run up from rest by T₀(1 − Ω/Ω₀), T₀ = 8 N·m (examples/drive/sommerfeld.toml, DOPRI5, 60 s): with Ω₀ = 200 rad/s captured at the lower stable root below resonance, with Ω₀ = 400 rad/s through resonance to the upper root; energy balance of the runs",
        source: "stationary speeds: T₀(1 − Ω/Ω₀) = L(Ω) = (m e)² c Ω⁵ / ((k − MΩ²)² + (cΩ)²) (the damping's power per rad/s of the synchronous circular whirl), stable where d(H − L)/dΩ < 0; roots by bisection",
        run: sommerfeld,
    }]
}

/// (M, k, c, m e, T₀) of the shipped model.
const P: (f64, f64, f64, f64, f64) = (10.0, 1e5, 20.0, 0.01, 8.0);

/// L(Ω) − H(Ω) for no-load speed `w0`.
fn balance(w: f64, w0: f64) -> f64 {
    let (m, k, c, me, t0) = P;
    let l = me * me * c * w.powi(5) / ((k - m * w * w).powi(2) + (c * w).powi(2));
    l - t0 * (1.0 - w / w0)
}

/// Stationary speeds below `w0`: the sign changes of L − H on a fine grid,
/// refined by bisection; (speed, stable).
fn roots(w0: f64) -> Vec<(f64, bool)> {
    let mut out = Vec::new();
    let n = 200_000;
    for i in 0..n {
        let (a, b) = (w0 * i as f64 / n as f64, w0 * (i + 1) as f64 / n as f64);
        let (fa, fb) = (balance(a, w0), balance(b, w0));
        if fa.signum() != fb.signum() {
            let (mut lo, mut hi) = (a, b);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if balance(mid, w0).signum() == fa.signum() {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            // stable: L − H rises through the root (Ω̇ ∝ H − L pushes back)
            out.push((0.5 * (lo + hi), fb > fa));
        }
    }
    out
}

fn sommerfeld() -> Result<Vec<Row>, String> {
    const CASE: &str = "sommerfeld_capture";
    let mut rows = Vec::new();
    for w0 in [200.0, 400.0] {
        let mut m: Model = super::example_model("drive", "sommerfeld.toml")?;
        if let Some(motor) = m.drive.as_mut().and_then(|d| d.motor.as_mut()) {
            motor.no_load_speed_rad_s = Some(w0);
        }
        // past resonance the speed creeps up to the root at the rate
        // T₀/(JΩ₀) = 0.02 1/s: 400 s leave e^{−8}·Ω₀ ≈ 0.13 rad/s (3e-4)
        let t_end = if w0 == 200.0 { 60.0 } else { 400.0 };
        if let Some(s) = m.solver.as_mut() {
            s.t_end = t_end;
            s.output_dt = Some(1e-2);
        }
        let sys = crate::build_system(&m).map_err(|e| e.to_string())?;
        let mut run = TransientRun::from_model(&m, &sys).map_err(|e| e.to_string())?;
        let r =
            super::transient::completed(run.run(&sys).map_err(|e| e.to_string())?, "sommerfeld")?;
        let speed = &r
            .channels
            .iter()
            .find(|(p, _)| p.name == "speed")
            .ok_or("no speed channel")?
            .1;
        // the last second's mean speed (constant at a stationary point)
        let n = speed.len();
        let tail = &speed[n.saturating_sub(100)..];
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        let rts = roots(w0);
        let stable: Vec<f64> = rts.iter().filter(|r| r.1).map(|r| r.0).collect();
        rows.push(Row::new(
            CASE,
            format!("Ω₀ = {w0} rad/s: number of stationary speeds (reported)"),
            0.0,
            rts.len() as f64,
            0.0,
            Criterion::Report,
        ));
        let (expected, what) = if w0 == 200.0 {
            (
                stable.first().copied().unwrap_or(f64::NAN),
                "lower stable root (captured)",
            )
        } else {
            (
                stable.last().copied().unwrap_or(f64::NAN),
                "upper stable root (passed)",
            )
        };
        rows.push(Row::new(
            CASE,
            format!("Ω₀ = {w0} rad/s: settled spin speed, rad/s ({what})"),
            expected,
            mean,
            // captured: the lower root attracts fast (settled after 60 s to
            // ~2e-7); passed: 3e-4 short of the root after 400 s
            if w0 == 200.0 { 1e-5 } else { 1e-3 },
            Criterion::Relative,
        ));
        rows.push(Row::new(
            CASE,
            format!("Ω₀ = {w0} rad/s: relative energy residual of the run"),
            0.0,
            r.energy.relative_residual,
            1e-6,
            Criterion::Absolute,
        ));
    }
    Ok(rows)
}
