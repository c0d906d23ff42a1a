//! Paper 000 (vertical rotor inside a casing with a 10 mm annular gap): its
//! six-DOF assumed-mode model, rebuilt with a consistent derivation and a
//! physical parameter set chosen to give the paper's natural frequencies
//! at rest (the paper's appendix with its parameters is missing).
//!
//! Per lateral plane the shaft deflection is
//! u(s) = x_d·s/l + a₁ sin(πs/l) + a₂ sin(2πs/l), s from the coupling (a
//! pin at the top) down to the disc at s = l: the paper's rigid pendulum
//! mode and its two shaft-flexing modes. The energies (shaft ρA, ρI, EI;
//! disc m_d, I_d, I_p at s = l; the tension T(s) = g(m_d + ρA(l − s)) of
//! the hanging rotor; support spring k and damper c at s = 3l/4) give M, K,
//! C, the gyroscopic G and the paper's spin softening K_Ω² (the same
//! coefficients as G: K − Ω²K_Ω², so the forward synchronous critical speed
//! equals the frequency at rest). The coordinates written to the model
//! file are (x_d, x_s, a₂) with x_s = u(3l/4) the displacement at the
//! support, so that the support is a plain `[[dof]]` spring and damper
//! (`--set dof[0].stiffness=5100` is the paper's stiffer support).
//! docs/validation.md gives the derivation's integrals and the choice of
//! parameters.

use super::{Case, Criterion, Row};
use crate::model::Model;
use std::f64::consts::{PI, SQRT_2};

/// Paper 000's rotor: physical parameters (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerticalRotor {
    /// Shaft length from the coupling to the disc, m.
    pub length: f64,
    /// Shaft diameter, m.
    pub shaft_diameter: f64,
    /// Disc radius, m.
    pub disc_radius: f64,
    /// Disc thickness, m.
    pub disc_thickness: f64,
    /// Young's modulus of the shaft, Pa.
    pub e: f64,
    /// Density of shaft and disc, kg/m³.
    pub density: f64,
    /// Gravity, m/s².
    pub g: f64,
}

/// The parameter set whirl uses for paper 000 (steel shaft and disc): the
/// three frequencies at rest are 25.64, 163.77 and 926.14 rad/s, and with
/// the paper's support (5000 N/m, 10 N·s/m at 3l/4) the resonant amplitude
/// for 87 g·mm is 10·√(87/80) mm, so that 87 g·mm reaches the 10 mm gap and
/// 80 g·mm does not (the paper's critical rubbing excitation lies between;
/// this value sits in the middle of that window on a log scale).
pub const PAPER000: VerticalRotor = VerticalRotor {
    length: 0.253654,
    shaft_diameter: 2.160614e-3,
    disc_radius: 60.8707e-3,
    disc_thickness: 9.157e-3,
    e: 2.1e11,
    density: 7850.0,
    g: 9.81,
};

/// One plane's matrices in the model file's coordinates (x_d, x_s, a₂).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneMatrices {
    /// Mass without the disc's translational mass m_d (the `[[body]]`'s), kg.
    pub mass: [[f64; 3]; 3],
    /// Shaft bending plus the hanging rotor's tension (no support), N/m.
    pub stiffness: [[f64; 3]; 3],
    /// Gyroscopic coefficient per rad/s (G = [[0, S], [−S, 0]] over the
    /// planes y, z) and the spin softening (K_Ω² = diag(S, S)), N·s²/m.
    pub gyro: [[f64; 3]; 3],
}

impl VerticalRotor {
    /// Disc mass, kg.
    pub fn disc_mass(&self) -> f64 {
        self.density * PI * self.disc_radius.powi(2) * self.disc_thickness
    }

    /// Disc diametral and polar inertia (solid cylinder), kg·m².
    pub fn disc_inertia(&self) -> (f64, f64) {
        let (m, r, h) = (self.disc_mass(), self.disc_radius, self.disc_thickness);
        (m * (r * r / 4.0 + h * h / 12.0), m * r * r / 2.0)
    }

    /// Shaft mass, kg.
    pub fn shaft_mass(&self) -> f64 {
        self.density * PI * self.shaft_diameter.powi(2) / 4.0 * self.length
    }

    /// The plane matrices in the assumed-mode coordinates (x_d, a₁, a₂):
    /// closed-form integrals of the shape functions ψ₀ = s/l, ψ₁ = sin(πs/l),
    /// ψ₂ = sin(2πs/l).
    fn modal(&self) -> PlaneMatrices {
        let (l, d) = (self.length, self.shaft_diameter);
        let (area, i_a) = (PI * d * d / 4.0, PI * d.powi(4) / 64.0);
        let (rho, e, g) = (self.density, self.e, self.g);
        let (ms, md) = (self.shaft_mass(), self.disc_mass());
        let (id, ip) = self.disc_inertia();
        // ∫ψᵢψⱼ ds and ∫ψᵢ'ψⱼ' ds over 0..l, and the slopes at the disc
        let pp = [
            [l / 3.0, l / PI, -l / (2.0 * PI)],
            [l / PI, l / 2.0, 0.0],
            [-l / (2.0 * PI), 0.0, l / 2.0],
        ];
        let dd = [1.0 / l, PI * PI / (2.0 * l), 2.0 * PI * PI / l];
        let tip = [1.0 / l, -PI / l, 2.0 * PI / l];
        // ∫T ψᵢ'ψⱼ' ds with T(s) = g(m_d + ρA(l − s))
        let tension = [
            [(md + ms / 2.0) / l, 2.0 * ms / (PI * l), 0.0],
            [
                2.0 * ms / (PI * l),
                PI * PI * (md / 2.0 + ms / 4.0) / l,
                20.0 * ms / (9.0 * l),
            ],
            [
                0.0,
                20.0 * ms / (9.0 * l),
                4.0 * PI * PI * (md / 2.0 + ms / 4.0) / l,
            ],
        ];
        let bending = [
            0.0,
            PI.powi(4) * e * i_a / (2.0 * l.powi(3)),
            8.0 * PI.powi(4) * e * i_a / l.powi(3),
        ];
        let mut out = PlaneMatrices {
            mass: [[0.0; 3]; 3],
            stiffness: [[0.0; 3]; 3],
            gyro: [[0.0; 3]; 3],
        };
        for i in 0..3 {
            for j in 0..3 {
                let diag = if i == j { 1.0 } else { 0.0 };
                out.mass[i][j] =
                    rho * area * pp[i][j] + rho * i_a * dd[i] * diag + id * tip[i] * tip[j];
                out.stiffness[i][j] = bending[i] * diag + g * tension[i][j];
                out.gyro[i][j] = ip * tip[i] * tip[j] + 2.0 * rho * i_a * dd[i] * diag;
            }
        }
        out
    }

    /// The plane matrices in the model file's coordinates (x_d, x_s, a₂),
    /// x_s = u(3l/4) = ¾x_d + (√2/2)a₁ − a₂: Tᵀ A T with (x_d, a₁, a₂) = T (x_d, x_s, a₂).
    pub fn plane(&self) -> PlaneMatrices {
        let t = [
            [1.0, 0.0, 0.0],
            [-0.75 * SQRT_2, SQRT_2, SQRT_2],
            [0.0, 0.0, 1.0],
        ];
        let tr = |a: &[[f64; 3]; 3]| {
            let mut r = [[0.0; 3]; 3];
            for (i, row) in r.iter_mut().enumerate() {
                for (j, x) in row.iter_mut().enumerate() {
                    for p in 0..3 {
                        for q in 0..3 {
                            // symmetric part: exact symmetry in the file
                            *x += t[p][i] * 0.5 * (a[p][q] + a[q][p]) * t[q][j];
                        }
                    }
                }
            }
            r
        };
        let m = self.modal();
        PlaneMatrices {
            mass: tr(&m.mass),
            stiffness: tr(&m.stiffness),
            gyro: tr(&m.gyro),
        }
    }

    /// The model file's `[[body]]`, `[[dof]]` and `[[matrix]]` blocks: the
    /// disc body, the support point (spring k, damper c to the casing) and
    /// the second shaft mode in each plane, and one 6×6 matrix block.
    pub fn model_blocks(&self, k: f64, c: f64) -> String {
        let p = self.plane();
        let m_d = self.disc_mass();
        let mut s = format!(
            "[[body]]\nname = \"disc\"\nmass = {m_d:e}\n\n\
             [[dof]]\nname = \"support_y\"\nstiffness = {k:e}\ndamping = {c:e}\ndirection = \"y\"\n\n\
             [[dof]]\nname = \"support_z\"\nstiffness = {k:e}\ndamping = {c:e}\ndirection = \"z\"\n\n\
             [[dof]]\nname = \"mode2_y\"\n\n[[dof]]\nname = \"mode2_z\"\n\n"
        );
        s += "[[matrix]]\nname = \"shaft and disc (assumed modes)\"\n";
        s += "dofs = [\"disc.y\", \"support_y\", \"mode2_y\", \"disc.z\", \"support_z\", \"mode2_z\"]\n";
        let full = |f: &dyn Fn(usize, usize) -> f64| {
            let mut out = String::from("[\n");
            for i in 0..6 {
                let row: Vec<String> = (0..6).map(|j| format!("{:e}", f(i, j))).collect();
                out += &format!("  [{}],\n", row.join(", "));
            }
            out + "]\n"
        };
        // block-diagonal over the planes y, z
        let diag = |a: [[f64; 3]; 3]| {
            move |i: usize, j: usize| {
                if i / 3 == j / 3 {
                    a[i % 3][j % 3]
                } else {
                    0.0
                }
            }
        };
        let gyro = |i: usize, j: usize| match (i / 3, j / 3) {
            (0, 1) => p.gyro[i % 3][j % 3],
            (1, 0) => -p.gyro[i % 3][j % 3],
            _ => 0.0,
        };
        s += &format!("mass = {}", full(&diag(p.mass)));
        s += &format!("stiffness = {}", full(&diag(p.stiffness)));
        s += &format!("gyroscopic = {}", full(&gyro));
        s += &format!("spin_softening = {}", full(&diag(p.gyro)));
        s
    }
}

/// The paper's frequencies at rest, rad/s (paper 000, "Results and Discussion").
const PAPER_FREQUENCIES: [f64; 3] = [25.64, 163.77, 926.14];
/// The casing gap, m.
const GAP: f64 = 10e-3;

pub(super) fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "paper000_model",
            description: "paper 000 vertical rotor (6-DOF assumed-mode model, examples/vertical_rotor/rotor.toml): the file holds the derived matrices; undamped natural frequencies at rest; the same rotor as a whirl FE model (Timoshenko beam, pinned top, tension of the hanging rotor) bounds them from below (Rayleigh–Ritz); forward synchronous critical speed",
            source: "paper 000: ω = 25.64, 163.77, 926.14 rad/s at rest (±1 %); second method: whirl's FE rotor of the same physical parameters (the three-shape Ritz model is an upper bound, reported); with K_Ω² = the gyroscopic coefficients the forward synchronous resonance is the frequency at rest (the paper's \"at 25.64 rad/s, i.e. at resonance\")",
            run: model_case,
        },
        Case {
            name: "paper000_thresholds",
            description: "paper 000 steady-state disc amplitude (unbalance response, linear) against the 10 mm gap: 87 vs 80 g·mm at 25.64 rad/s, 24 and 30 rad/s, C = 20 N·s/m, K = 5100 N/m, without the gyroscopic matrix",
            source: "paper 000, Figs. 3–4 and 7–14: the disc reaches the gap with 87 g·mm at 25.64 rad/s and not with 80; not at 24 or 30 rad/s; not with C = 20 or K = 5100; without gyroscopic terms about 6.5 mm instead of 10 (reported)",
            run: thresholds,
        },
        Case {
            name: "paper000_rub",
            description: "paper 000 transient from rest (DOPRI5, 120 s) inside a rigid casing with the 10 mm gap (examples/vertical_rotor/rub.toml): 87 g·mm touches, 80 g·mm does not; without the casing the transient settles on the unbalance response",
            source: "paper 000, Figs. 5 and 13–14 (orbit reaching the casing with 87 g·mm, not with 80); second method: the frequency-domain unbalance response",
            run: rub_case,
        },
    ]
}

fn example(name: &str) -> Result<Model, String> {
    super::example_model("vertical_rotor", name)
}

/// The largest relative difference between the shipped file's lumped
/// blocks and the derivation's.
fn file_vs_derivation(file: &Model) -> Result<f64, String> {
    let src = format!(
        "[meta]\nname = \"derived\"\n{}",
        PAPER000.model_blocks(5000.0, 10.0)
    );
    let d = Model::from_toml_str(&src, "<derivation>").map_err(|e| e.to_string())?;
    let (a, b) = (
        file.matrices.first().ok_or("no [[matrix]]")?,
        d.matrices.first().ok_or("no [[matrix]]")?,
    );
    if a.dofs != b.dofs || file.scalar_dofs.len() != d.scalar_dofs.len() {
        return Err("the file's DOFs differ from the derivation's".into());
    }
    let scale = |m: &[Vec<f64>]| m.iter().flatten().fold(0.0f64, |s, x| s.max(x.abs()));
    let mut worst = 0.0f64;
    for (x, y) in [
        (&a.mass, &b.mass),
        (&a.stiffness, &b.stiffness),
        (&a.gyroscopic, &b.gyroscopic),
        (&a.spin_softening, &b.spin_softening),
    ] {
        let s = scale(y);
        if x.len() != y.len() {
            return Err("a matrix of the file has the wrong size".into());
        }
        for (rx, ry) in x.iter().zip(y.iter()) {
            for (p, q) in rx.iter().zip(ry) {
                worst = worst.max((p - q).abs() / s);
            }
        }
    }
    let mass = |m: &Model| m.bodies.first().map(|b| b.mass).unwrap_or(f64::NAN);
    worst = worst.max((mass(file) - mass(&d)).abs() / mass(&d));
    Ok(worst)
}

/// Natural frequencies at rest, rad/s, sorted, one per pair of equal ones
/// (the y and z planes).
fn frequencies_at_rest(sys: &crate::system::System, n: usize) -> Result<Vec<f64>, String> {
    let r = crate::solve::modal::modes(sys, 0.0, n).map_err(|e| e.to_string())?;
    let mut w: Vec<f64> = r
        .modes
        .iter()
        .map(|m| m.natural_frequency_hz * std::f64::consts::TAU)
        .collect();
    w.sort_by(f64::total_cmp);
    w.dedup_by(|a, b| (*a - *b).abs() < 1e-6 * *b);
    Ok(w)
}

/// Undamped natural frequencies at rest, rad/s, one per plane pair.
fn undamped(m: &Model) -> Result<Vec<f64>, String> {
    let mut m = m.clone();
    m.scalar_dofs.iter_mut().for_each(|d| d.damping = 0.0);
    let sys = crate::build_system(&m).map_err(|e| e.to_string())?;
    frequencies_at_rest(&sys, 6)
}

/// The same physical rotor as an FE model: 32 Timoshenko elements (8
/// sections, each with the tension at its middle), a stiff pin at the top,
/// the support at 3l/4, the disc at the lower end.
fn fe_model(p: &VerticalRotor) -> String {
    let (l, n_sec, per) = (p.length, 8usize, 4usize);
    let (md, ms) = (p.disc_mass(), p.shaft_mass());
    let (id, ip) = p.disc_inertia();
    let mut s = format!(
        "[meta]\nname = \"vertical_fe\"\n[[material]]\nname = \"steel\"\ndensity = {}\nyoungs_modulus = {}\npoisson_ratio = 0.3\n[[rotor]]\nmaterial = \"steel\"\n",
        p.density, p.e
    );
    for k in 0..n_sec {
        let mid = (k as f64 + 0.5) / n_sec as f64;
        let tension = p.g * (md + ms * (1.0 - mid));
        s += &format!(
            "[[rotor.section]]\nlength = {}\nouter_diameter = {}\nn_elements = {per}\naxial_force = {tension}\n",
            l / n_sec as f64,
            p.shaft_diameter
        );
    }
    let last = n_sec * per + 1;
    let support = 6 * per + 1;
    s += &format!(
        "[[disk]]\nnode = {last}\nmass = {md}\ndiametral_inertia = {id}\npolar_inertia = {ip}\n\
         [[bearing]]\nname = \"coupling\"\nnode = 1\nkyy = 1e12\nkzz = 1e12\n\
         [[bearing]]\nname = \"support\"\nnode = {support}\nkyy = 5000.0\nkzz = 5000.0\n"
    );
    s
}

fn model_case() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper000_model";
    let m = example("rotor.toml")?;
    let mut rows = vec![Row::new(
        CASE,
        "largest relative difference: rotor.toml's blocks vs the derivation",
        0.0,
        file_vs_derivation(&m)?,
        1e-12,
        Criterion::Absolute,
    )];
    let w = undamped(&m)?;
    if w.len() < 3 {
        return Err(format!("expected three frequency pairs, got {w:?}"));
    }
    let wf = frequencies_at_rest(&system_fe()?, 12)?;
    for (i, (&paper, &whirl)) in PAPER_FREQUENCIES.iter().zip(&w).enumerate() {
        rows.push(Row::new(
            CASE,
            format!("natural frequency {} at rest, rad/s", i + 1),
            paper,
            whirl,
            1e-2,
            Criterion::Relative,
        ));
        let f = wf.get(i).copied().unwrap_or(f64::NAN);
        rows.push(Row::new(
            CASE,
            format!(
                "FE model (32 elements) frequency {}, rad/s: below the Ritz value (expected)",
                i + 1
            ),
            whirl * (1.0 + 1e-9),
            f,
            0.0,
            Criterion::Below,
        ));
        rows.push(Row::new(
            CASE,
            format!(
                "assumed-mode / FE frequency {} − 1 (truncation of the three shapes)",
                i + 1
            ),
            0.0,
            whirl / f - 1.0,
            0.0,
            Criterion::Report,
        ));
    }
    // forward synchronous resonance: the peak of the unbalance response
    let sys = crate::build_system(&m).map_err(|e| e.to_string())?;
    let y = sys.dofs.find("disc.y").ok_or("no disc.y")?;
    let mut s = crate::solve::unbalance::UnbalanceSolver::new(&sys);
    let mut best = (0.0, 0.0);
    for k in 0..=4000 {
        let w = 25.0 + 1.5 * k as f64 / 4000.0;
        let a = s.solve(w).map_err(|e| e.to_string())?[y].norm();
        if a > best.1 {
            best = (w, a);
        }
    }
    // the paper's spin softening destabilises the backward pendulum mode:
    // the lowest speed with a growing mode, by bisection (reported)
    let unstable = |w: f64| -> Result<bool, String> {
        let r = crate::solve::modal::modes_dense(&sys, w, 6).map_err(|e| e.to_string())?;
        Ok(r.modes.iter().any(|m| m.eigenvalue.re > 0.0))
    };
    let (mut lo, mut hi) = (0.0, 100.0);
    if unstable(hi)? {
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if unstable(mid)? {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        rows.push(Row::new(
            CASE,
            "onset of instability (a growing mode), rad/s: static divergence det(K − Ω²K_Ω²) = 0 per plane expected",
            divergence_speed(&PAPER000, 5000.0),
            hi,
            // the bisection resolves 1e-10; the eigenvalue crossing, linear
            // in Ω − Ω_c, is located to ~1e-9 relative
            1e-6,
            Criterion::Relative,
        ));
    }
    rows.push(Row::new(
        CASE,
        "speed of the largest disc unbalance response, rad/s (step 3.75e-4)",
        PAPER_FREQUENCIES[0],
        best.0,
        // the damped peak of a lightly damped mode (ζ = 0.4 %) lies within
        // ζ² of ω₁, plus the scan step
        2e-4,
        Criterion::Relative,
    ));
    Ok(rows)
}

/// The lowest speed where one plane's K + k·e_s e_sᵀ − Ω²K_Ω² (3×3) is
/// singular, by bisection on its determinant (rad/s; NaN if none below 1e3).
fn divergence_speed(p: &VerticalRotor, k: f64) -> f64 {
    let pl = p.plane();
    let det = |w: f64| {
        let mut a = pl.stiffness;
        a[1][1] += k;
        for (i, row) in a.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x -= w * w * pl.gyro[i][j];
            }
        }
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    // K is positive definite at rest: the first sign change on a fine grid
    let Some(mut hi) = (1..=100_000)
        .map(|i| i as f64 * 1e-2)
        .find(|&w| det(w) <= 0.0)
    else {
        return f64::NAN;
    };
    let mut lo = hi - 1e-2;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if det(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

fn system_fe() -> Result<crate::system::System, String> {
    super::system_from_str(&fe_model(&PAPER000))
}

/// Steady disc amplitude (the orbit radius: the response is a forward
/// circle) at `w` for a variant of rotor.toml.
fn amplitude(m: &Model, w: f64) -> Result<f64, String> {
    let sys = crate::build_system(m).map_err(|e| e.to_string())?;
    let y = sys.dofs.find("disc.y").ok_or("no disc.y")?;
    let mut s = crate::solve::unbalance::UnbalanceSolver::new(&sys);
    Ok(s.solve(w).map_err(|e| e.to_string())?[y].norm())
}

fn thresholds() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper000_thresholds";
    let base = example("rotor.toml")?;
    let w1 = PAPER_FREQUENCIES[0];
    let with = |f: &dyn Fn(&mut Model)| {
        let mut m = base.clone();
        f(&mut m);
        m
    };
    let a87 = amplitude(&base, w1)?;
    let a80 = amplitude(&with(&|m| m.unbalances[0].magnitude = 80e-6), w1)?;
    let support = |k: Option<f64>, c: Option<f64>| {
        with(&move |m: &mut Model| {
            for d in m
                .scalar_dofs
                .iter_mut()
                .filter(|d| d.name.starts_with("support"))
            {
                if let Some(k) = k {
                    d.stiffness = k;
                }
                if let Some(c) = c {
                    d.damping = c;
                }
            }
        })
    };
    let a_c20 = amplitude(&support(None, Some(20.0)), w1)?;
    let a_k5100 = amplitude(&support(Some(5100.0), None), w1)?;
    let no_gyro = with(&|m| m.matrices[0].gyroscopic.clear());
    let a_ng = amplitude(&no_gyro, w1)?;
    let mm = |x: f64| x * 1e3;
    Ok(vec![
        Row::new(CASE, "87 g·mm at 25.64 rad/s: disc amplitude, mm (> the 10 mm gap)", mm(GAP), mm(a87), 0.0, Criterion::Above),
        Row::new(CASE, "80 g·mm at 25.64 rad/s: disc amplitude, mm (< gap)", mm(GAP), mm(a80), 0.0, Criterion::Below),
        Row::new(CASE, "87 g·mm at 24 rad/s: disc amplitude, mm (< gap)", mm(GAP), mm(amplitude(&base, 24.0)?), 0.0, Criterion::Below),
        Row::new(CASE, "87 g·mm at 30 rad/s: disc amplitude, mm (< gap)", mm(GAP), mm(amplitude(&base, 30.0)?), 0.0, Criterion::Below),
        Row::new(CASE, "C = 20 N·s/m: disc amplitude, mm (< gap)", mm(GAP), mm(a_c20), 0.0, Criterion::Below),
        Row::new(CASE, "K = 5100 N/m: disc amplitude, mm (< gap)", mm(GAP), mm(a_k5100), 0.0, Criterion::Below),
        Row::new(CASE, "K = 5100 N/m: amplitude / the K = 5000 amplitude (< 80/87 holds for every 87-reaches-80-does-not reading; reported)", 80.0 / 87.0, a_k5100 / a87, 0.0, Criterion::Report),
        Row::new(CASE, "without the gyroscopic matrix (K_Ω² kept): disc amplitude, mm (lower than with it)", mm(a87), mm(a_ng), 0.0, Criterion::Below),
        Row::new(CASE, "without the gyroscopic matrix: amplitude, mm (paper: about 6.5; reported)", 6.5, mm(a_ng), 0.0, Criterion::Report),
    ])
}

fn rub_case() -> Result<Vec<Row>, String> {
    const CASE: &str = "paper000_rub";
    let run = |m: &Model| -> Result<crate::solve::transient::TransientResult, String> {
        let sys = crate::build_system(m).map_err(|e| e.to_string())?;
        let mut r = crate::solve::problem::TransientProblem::from_model(m, &sys)
            .map_err(|e| e.to_string())?;
        super::completed(r.run(&sys).map_err(|e| e.to_string())?, "vertical rotor")
    };
    let rub = example("rub.toml")?;
    let r87 = run(&rub)?;
    let mut m80 = rub.clone();
    m80.unbalances[0].magnitude = 80e-6;
    let r80 = run(&m80)?;
    let stats = |r: &crate::solve::transient::TransientResult| {
        r.contact_stats
            .first()
            .map(|c| (c.fraction(), c.max_normal))
            .unwrap_or((f64::NAN, f64::NAN))
    };
    let (f87, n87) = stats(&r87);
    let (f80, n80) = stats(&r80);
    // without the casing: the settled orbit radius against the unbalance response
    let free = example("rotor.toml")?;
    let rf = run(&free)?;
    let radii: Vec<f64> = rf.channels[0]
        .1
        .iter()
        .zip(&rf.channels[1].1)
        .map(|(y, z)| y.hypot(*z))
        .collect();
    let mean = radii.iter().sum::<f64>() / radii.len().max(1) as f64;
    let (lo, hi) = radii
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
    let lin = amplitude(&free, PAPER_FREQUENCIES[0])?;
    Ok(vec![
        Row::new(CASE, "87 g·mm: share of the last 10 s in contact (> 0)", 0.0, f87, 0.0, Criterion::Above),
        Row::new(CASE, "87 g·mm: largest contact force, N (reported)", 0.0, n87, 0.0, Criterion::Report),
        Row::new(CASE, "80 g·mm: largest contact force over the last 10 s, N (none)", 0.0, n80, 0.0, Criterion::Absolute),
        Row::new(CASE, "80 g·mm: share in contact (none)", 0.0, f80, 0.0, Criterion::Absolute),
        // From rest, the start also excites the backward mode, which at
        // 25.64 rad/s is at 16.1 rad/s with ζ = 0.15 %: after 110 s it is
        // still a ripple of ~2e-4 on the radius (beating at the sum of the
        // two whirl frequencies), whose mean over the window is zero to
        // second order (~1e-7): 1e-5 on the mean radius.
        Row::new(CASE, "no casing, 87 g·mm: mean orbit radius over 110–120 s, mm (unbalance response expected)", lin * 1e3, mean * 1e3, 1e-5, Criterion::Relative),
        Row::new(CASE, "no casing: ripple (max − min)/2 of the radius / the mean (the slow backward mode's rest; reported)", 0.0, 0.5 * (hi - lo) / mean, 0.0, Criterion::Report),
    ])
}
