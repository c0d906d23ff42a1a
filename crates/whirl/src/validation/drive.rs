//! Non-ideal drive (issue 8): the Sommerfeld effect on the shipped
//! `examples/drive/sommerfeld.toml` — an unbalanced rotor on an isotropic
//! support run up from rest by a linear motor — against the stationary
//! energy balance, and the energy balance of the run itself.

use super::{Case, Criterion, Row};
use crate::model::Model;
use crate::solve::problem::TransientProblem;

pub(super) fn cases() -> Vec<Case> {
    vec![Case {
        name: "sommerfeld_capture",
        description: "unbalanced rotor (M = 10 kg, k = 1e5 N/m, c = 20 N·s/m, m e = 0.01 kg·m, J = 1 kg·m²) run up from rest by T₀(1 − Ω/Ω₀), T₀ = 8 N·m (examples/drive/sommerfeld.toml, DOPRI5 and Newmark h = 5e-4 s): with Ω₀ = 200 rad/s captured at the lower stable root below resonance, with Ω₀ = 400 rad/s through resonance to the upper root; energy balance of the runs",
        source: "stationary speeds: T₀(1 − Ω/Ω₀) = L(Ω) = (m e)² c Ω⁵ / ((k − MΩ²)² + (cΩ)²) (the damping's power per rad/s of the synchronous circular whirl), stable where d(H − L)/dΩ < 0; roots by bisection",
        run: sommerfeld,
    }, Case {
        name: "spin_stick",
        description: "paper 004's friction law on a non-ideal drive (examples/drive/spin_stick.toml, DOPRI5, 2 s): a disc pressed onto a flat stop by F(t) = 30 + 25 cos 2πt N, spun by T₀ = 0.05 N·m against μRN (μ = 0.2, R = 0.05 m): the spin stops and sticks (eq. 20), slips when μRN < T₀, sticks again — transition times, the held spin and torque, the motor's work",
        source: "closed form: N(t) = k_c(F₀ − k c)/(k + k_c) + Re(k_c F₁ e^{iωt}/(k + k_c − mω² + icω)) (the linear contact's harmonic steady state), J φ̈ = T₀ − μRN(t) while slipping, integrated in closed form; roots by bisection. Motor work T₀·Δφ (constant torque)",
        run: spin_stick,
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
        let mut run = TransientProblem::from_model(&m, &sys).map_err(|e| e.to_string())?;
        let r = super::completed(run.run(&sys).map_err(|e| e.to_string())?, "sommerfeld")?;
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
        // the implicit family: Newmark (average acceleration), h = 5e-4 s
        if let Some(s) = m.solver.as_mut() {
            s.method = crate::model::Method::Newmark;
            (s.rtol, s.atol, s.output_dt) = (None, None, None);
            s.dt = Some(5e-4);
            s.record_every = Some(20);
        }
        let mut run = TransientProblem::from_model(&m, &sys).map_err(|e| e.to_string())?;
        let rn = super::completed(
            run.run(&sys).map_err(|e| e.to_string())?,
            "sommerfeld newmark",
        )?;
        let speed = &rn
            .channels
            .iter()
            .find(|(p, _)| p.name == "speed")
            .ok_or("no speed channel")?
            .1;
        let tail = &speed[speed.len().saturating_sub(100)..];
        let mean = tail.iter().sum::<f64>() / tail.len() as f64;
        rows.push(Row::new(
            CASE,
            format!("Ω₀ = {w0} rad/s: Newmark (h = 5e-4 s) settled spin speed, rad/s ({what})"),
            expected,
            mean,
            // Newmark's frequency error (ωh)²/12 = 2.1e-4 at ω ≈ 100 rad/s
            // moves the resonance and the captured root with it; past the
            // fold the speed still creeps (3e-4 short after 400 s)
            1e-3,
            Criterion::Relative,
        ));
        rows.push(Row::new(
            CASE,
            format!("Ω₀ = {w0} rad/s: Newmark relative energy residual"),
            0.0,
            rn.energy.relative_residual,
            1e-6,
            Criterion::Absolute,
        ));
    }
    Ok(rows)
}

/// The closed form of `examples/drive/spin_stick.toml`: N(t) and the slip
/// integral ∫(T₀ − μRN) dt.
struct StickForm {
    /// (T₀, μR, J, ω₀).
    drive: (f64, f64, f64, f64),
    /// N(t) = a + b cos(ωt + θ).
    a: f64,
    b: f64,
    theta: f64,
    omega: f64,
}

impl StickForm {
    fn new() -> StickForm {
        // the shipped file's values
        let (m, k, c, kc, clearance) = (1.0, 1e4, 100.0, 1e6, 1e-4);
        let (f0, f1, omega) = (30.0, 25.0, 2.0 * std::f64::consts::PI);
        let a = kc * (f0 - k * clearance) / (k + kc);
        // B = k_c F₁ / (K − mω² + icω), K = k + k_c
        let (re, im) = (k + kc - m * omega * omega, c * omega);
        let den = re * re + im * im;
        let (br, bi) = (kc * f1 * re / den, -kc * f1 * im / den);
        StickForm {
            drive: (0.05, 0.2 * 0.05, 1e-3, 20.0),
            a,
            b: br.hypot(bi),
            theta: bi.atan2(br),
            omega,
        }
    }

    fn normal(&self, t: f64) -> f64 {
        self.a + self.b * (self.omega * t + self.theta).cos()
    }

    /// ∫_{ta}^{t} (T₀ − μRN) dτ.
    fn slip(&self, ta: f64, t: f64) -> f64 {
        let (t0, mur, _, _) = self.drive;
        let s = |x: f64| (self.omega * x + self.theta).sin() / self.omega;
        (t0 - mur * self.a) * (t - ta) - mur * self.b * (s(t) - s(ta))
    }

    /// The first root of `f` after `from` (a sign change on a 1e-4 s grid,
    /// then bisection).
    fn root(from: f64, f: impl Fn(f64) -> f64) -> f64 {
        let h = 1e-4;
        let mut a = from + 1e-9;
        let fa = f(a);
        for _ in 0..100_000 {
            let b = a + h;
            if f(b).signum() != fa.signum() {
                let (mut lo, mut hi) = (a, b);
                for _ in 0..80 {
                    let mid = 0.5 * (lo + hi);
                    if f(mid).signum() == fa.signum() {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                return 0.5 * (lo + hi);
            }
            a = b;
        }
        f64::NAN
    }

    /// Stick, slip, stick, slip, stick times.
    fn transitions(&self) -> [f64; 5] {
        let (t0, mur, j, w0) = self.drive;
        let t1 = Self::root(0.0, |t| j * w0 + self.slip(0.0, t));
        let t2 = Self::root(t1, |t| mur * self.normal(t) - t0);
        // φ̇ rises from 0 at t2 and returns to 0 at t3
        let t3 = Self::root(t2 + 1e-3, |t| self.slip(t2, t));
        // then periodic (period 1 s) from t2 on
        let t4 = Self::root(t3, |t| mur * self.normal(t) - t0);
        let t5 = Self::root(t4 + 1e-3, |t| self.slip(t4, t));
        [t1, t2, t3, t4, t5]
    }
}

fn spin_stick() -> Result<Vec<Row>, String> {
    const CASE: &str = "spin_stick";
    let m: Model = super::example_model("drive", "spin_stick.toml")?;
    let sys = crate::build_system(&m).map_err(|e| e.to_string())?;
    let mut run = TransientProblem::from_model(&m, &sys).map_err(|e| e.to_string())?;
    let r = super::completed(run.run(&sys).map_err(|e| e.to_string())?, "spin_stick")?;
    let form = StickForm::new();
    let expected = form.transitions();
    let events: Vec<f64> = r
        .events
        .iter()
        .filter(|e| e.element == "stop" && e.index == 1)
        .map(|e| e.t)
        .collect();
    let mut rows = vec![Row::new(
        CASE,
        "stick/slip transitions located as events in 2 s",
        5.0,
        events.len() as f64,
        0.0,
        Criterion::Absolute,
    )];
    let what = ["sticks", "slips", "sticks", "slips", "sticks"];
    for (i, (&e, w)) in expected.iter().zip(what).enumerate() {
        rows.push(Row::new(
            CASE,
            format!("transition {}: the spin {w} at t, s", i + 1),
            e,
            events.get(i).copied().unwrap_or(f64::NAN),
            // the closed form leaves out the start's decaying contact
            // transient (the harmonic steady state differs from the static
            // start by mω²/K ≈ 4e-5 of F₁, ζ = 0.05 at 160 Hz) — below 1e-6
            // of a transition time; the integration is at rtol 1e-9
            1e-6,
            Criterion::Relative,
        ));
    }
    let channel = |name: &str| -> Result<&Vec<f64>, String> {
        r.channels
            .iter()
            .find(|(p, _)| p.name == name)
            .map(|c| &c.1)
            .ok_or_else(|| format!("no channel {name}"))
    };
    let (speed, torque, angle) = (
        channel("speed")?,
        channel("stop.friction_torque")?,
        channel("angle")?,
    );
    // samples strictly inside the first two stuck intervals
    let stuck: Vec<usize> = (0..r.t.len())
        .filter(|&i| {
            let t = r.t[i];
            (t > expected[0] + 1e-3 && t < expected[1] - 1e-3)
                || (t > expected[2] + 1e-3 && t < expected[3] - 1e-3)
        })
        .collect();
    let held = stuck.iter().map(|&i| speed[i].abs()).fold(0.0, f64::max);
    rows.push(Row::new(
        CASE,
        format!("largest |φ̇| while stuck ({} samples), rad/s", stuck.len()),
        0.0,
        if stuck.is_empty() { f64::NAN } else { held },
        0.0,
        Criterion::Absolute,
    ));
    let off = stuck
        .iter()
        .map(|&i| (torque[i] + form.drive.0).abs())
        .fold(0.0, f64::max);
    rows.push(Row::new(
        CASE,
        "largest |friction torque + T₀| while stuck (eq. 20: F_f = F_motor), N·m",
        0.0,
        off,
        1e-15,
        Criterion::Absolute,
    ));
    let dphi = angle.last().copied().unwrap_or(f64::NAN) - angle[0];
    let motor = r
        .element_works
        .iter()
        .find(|(n, _)| n == "drive")
        .map_or(f64::NAN, |w| w.1);
    rows.push(Row::new(
        CASE,
        "motor work (the drive element's) = T₀·Δφ, J",
        form.drive.0 * dphi,
        motor,
        // the 5th-order quadrature of T₀φ̇ against the exact integral T₀Δφ
        1e-9,
        Criterion::Relative,
    ));
    let contact = r
        .element_works
        .iter()
        .find(|(n, _)| n == "stop")
        .map_or(f64::NAN, |w| w.1);
    rows.push(Row::new(
        CASE,
        "friction and contact work (the stop's), J (reported; negative: dissipated)",
        0.0,
        contact,
        0.0,
        Criterion::Report,
    ));
    rows.push(Row::new(
        CASE,
        "relative energy residual: motor + contact work = ΔT + ΔV + damping",
        0.0,
        r.energy.relative_residual,
        1e-9,
        Criterion::Absolute,
    ));
    Ok(rows)
}
