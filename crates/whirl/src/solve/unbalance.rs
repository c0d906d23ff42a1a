//! Steady unbalance response: at each speed Ω solve
//! (K + K_s(Ω) − Ω²M + iΩ(C + C_s(Ω) + ΩG)) Q = F(Ω)
//! with F_y = Σ m e (rΩ)² e^{iβ}, F_z = −i F_y per unbalance (r the rotor's
//! speed ratio), i.e. forces m e (rΩ)² (cos(rΩt+β), sin(rΩt+β)); the dynamic
//! stiffness is then evaluated at the excitation frequency rΩ (with the
//! gyroscopic term at the spin speeds), K − (rΩ)²M + i rΩ(C + ΩG).
//! The response of a DOF is q(t) = |Q| cos(Ωt + arg Q): the phase is relative
//! to the spin angle reference (unbalance at β = 0 lies on +y at t = 0).
//!
//! One banded complex LU per speed (no dense solve, no modal truncation).
//!
//! ```
//! // a Jeffcott rotor as a lumped body: m = 10 kg, k = 1e5 N/m
//! // (ω_n = 100 rad/s), ζ = 0.05, unbalance m·e = 1e-3 kg·m
//! let src = r#"
//! [meta]
//! name = "jeffcott"
//! [[body]]
//! name = "disc"
//! mass = 10.0
//! ky = 1e5
//! kz = 1e5
//! cy = 100.0
//! cz = 100.0
//! [[unbalance]]
//! body = "disc"
//! magnitude = 1e-3
//! "#;
//! let model = whirl::model::Model::from_toml_str(src, "jeffcott.toml").unwrap();
//! let system = whirl::build_system(&model).unwrap();
//! let y = system.dofs.find("disc.y").unwrap();
//! let mut solver = whirl::solve::unbalance::UnbalanceSolver::new(&system);
//! let (m, k, c, me) = (10.0f64, 1e5f64, 100.0f64, 1e-3f64);
//! let (mut best, mut amp_max) = (0.0, 0.0);
//! for i in 0..=400 {
//!     let w = 50.0 + 0.25 * i as f64;
//!     let amp = solver.solve(w).unwrap()[y].norm();
//!     // the closed form m e Ω² / |k − mΩ² + icΩ|, to round-off
//!     let exact = me * w * w / ((k - m * w * w).powi(2) + (c * w).powi(2)).sqrt();
//!     assert!((amp - exact).abs() < 1e-9 * exact);
//!     if amp > amp_max {
//!         (best, amp_max) = (w, amp);
//!     }
//! }
//! // the peak of a rotating unbalance's response: ω_n/√(1 − 2ζ²) = 100.25
//! // rad/s, within the grid's 0.25 rad/s
//! let zeta = c / (2.0 * (k * m).sqrt());
//! let peak = (k / m).sqrt() / (1.0 - 2.0 * zeta * zeta).sqrt();
//! assert!((best - peak).abs() <= 0.25, "{best} vs {peak}");
//! ```

use crate::linalg::banded::Pencil;
use crate::linalg::{BandedLu, C64};
use crate::system::System;
use crate::SolveError;
use serde::Serialize;

/// Response of one rotor node over the speed grid.
#[derive(Debug, Clone, Serialize)]
pub struct NodeResponse {
    /// Label such as `rotor.n10`.
    pub label: String,
    /// Rotor index.
    pub rotor: usize,
    /// Node (1-based).
    pub node: usize,
    /// Complex y amplitude per speed, m.
    #[serde(skip)]
    pub y: Vec<C64>,
    /// Complex z amplitude per speed, m.
    #[serde(skip)]
    pub z: Vec<C64>,
}

pub use crate::signal::orbit::{ellipse, Ellipse};

/// Unbalance response over a speed grid.
#[derive(Debug, Clone, Serialize)]
pub struct UnbalanceResponse {
    /// Speeds, rpm.
    pub speeds_rpm: Vec<f64>,
    /// Responses of the requested nodes.
    pub nodes: Vec<NodeResponse>,
}

/// A resonance peak of one node and direction.
#[derive(Debug, Clone, Serialize)]
pub struct Peak {
    /// Node label.
    pub label: String,
    /// Node number.
    pub node: usize,
    /// "y" or "z".
    pub direction: String,
    /// Speed of the peak, rpm (refined between grid points).
    pub speed_rpm: f64,
    /// Amplitude at the peak, m; `None` when the response is unbounded
    /// there ([`Peak::unbounded`]).
    pub amplitude_m: Option<f64>,
    /// The peak is a critical speed of an undamped mode: its half-power
    /// width is below [`UNBOUNDED_WIDTH`] of its speed (ζ below about half
    /// of that), so the linear response grows without bound as the speed
    /// approaches it and no amplitude is reported.
    pub unbounded: bool,
}

/// Relative half-power width below which a peak is reported as unbounded:
/// the response at (1 ± this)·Ω_peak is below 1/√2 of the peak's, i.e. the
/// mode's damping ratio is below about 1e-6 — an undamped model, whose
/// refined "peak" would be whatever the search's last bracket gives.
pub const UNBOUNDED_WIDTH: f64 = 2e-6;

/// The dynamic stiffness of the assembled system at spin speed Ω and
/// excitation frequency ν (rad/s),
/// Z = K + K_s(Ω) − Ω²K_Ω² − ν²M + iν(C + C_s(Ω) + ΩG),
/// as one banded complex LU (the speed-dependent connections' k, c at Ω):
/// the unbalance response's and the harmonic balance's linear part.
pub struct DynamicStiffness {
    /// The speed-dependent connections (their k, c are refilled per spin).
    speed_dependent: Vec<crate::system::LinearConnection>,
    pencil: Pencil,
    lu: BandedLu<C64>,
    sd_pos: Vec<usize>,
}

impl DynamicStiffness {
    /// Pattern and factor storage for `sys` (its matrices copied in).
    pub fn new(sys: &System) -> Self {
        let extra = sys.speed_dependent_pattern();
        let pencil = Pencil::new(&[&sys.m, &sys.c, &sys.g, &sys.k, &sys.k2], &extra);
        let sd_pos = extra
            .iter()
            .map(|&(i, j)| pencil.layout.index(i, j))
            .collect();
        let lu = BandedLu::new(&pencil.layout);
        DynamicStiffness {
            speed_dependent: sys.speed_dependent_connections().cloned().collect(),
            pencil,
            lu,
            sd_pos,
        }
    }

    /// Fill and factor Z at spin `w` and frequency `we` (rad/s); false
    /// when it is singular.
    pub fn factor(&mut self, w: f64, we: f64) -> bool {
        let i = C64::new(0.0, 1.0);
        let one = C64::new(1.0, 0.0);
        self.pencil.fill(
            &mut self.lu,
            &[
                C64::new(-we * we, 0.0),
                i * we,
                i * we * w,
                one,
                C64::new(-w * w, 0.0),
            ],
        );
        let mut k = 0;
        for con in &self.speed_dependent {
            con.for_each_entry(w, |_, _, kv, cv| {
                self.lu.add_at(self.sd_pos[k], C64::new(kv, we * cv));
                k += 1;
            });
        }
        self.lu.factor().is_ok()
    }

    /// The bytes its factor storage holds.
    pub fn bytes(&self) -> usize {
        self.lu.bytes()
    }

    /// Solve Z x = b in place for `b` in global order (`work`: n entries).
    pub fn solve(&self, b: &mut [C64], work: &mut [C64]) {
        let lay = &self.pencil.layout;
        lay.to_solver(b, work);
        self.lu.solve_in_place(work);
        lay.from_solver(work, b);
    }
}

/// Solver reused across speeds: the dynamic stiffness and work vectors.
pub struct UnbalanceSolver<'a> {
    sys: &'a System,
    z: DynamicStiffness,
    rhs: Vec<C64>,
    sol: Vec<C64>,
}

impl<'a> UnbalanceSolver<'a> {
    /// Prepare for `sys`.
    pub fn new(sys: &'a System) -> Self {
        let n = sys.n();
        UnbalanceSolver {
            sys,
            z: DynamicStiffness::new(sys),
            rhs: vec![C64::new(0.0, 0.0); n],
            sol: vec![C64::new(0.0, 0.0); n],
        }
    }

    /// Solve at speed `w` (rad/s); the full complex response (global order) is
    /// returned as a slice valid until the next call. The excitation
    /// frequency is r·w for unbalances on a rotor of speed ratio r (all
    /// unbalances must share one ratio; see [`unbalance_response`]).
    pub fn solve(&mut self, w: f64) -> Result<&[C64], SolveError> {
        let i = C64::new(0.0, 1.0);
        let sys = self.sys;
        let r = sys.unbalances.first().map(|u| u.speed_ratio).unwrap_or(1.0);
        let we = r * w;
        if !self.z.factor(w, we) {
            return Err(SolveError::Singular {
                what: format!("dynamic stiffness at {:.3} rpm", crate::rad_s_to_rpm(w)),
                hint: "undamped resonance or unsupported rigid-body motion".into(),
            });
        }
        self.sol.iter_mut().for_each(|v| *v = C64::new(0.0, 0.0));
        // F = m e (rΩ)² (cos(rΩt + β), sin(rΩt + β)) = Re((1, −i) m e (rΩ)² e^{iβ} e^{i rΩ t})
        for u in &sys.unbalances {
            let fy = C64::from_polar(u.me * we * we, u.phase);
            self.sol[u.y] += fy;
            self.sol[u.z] += -i * fy;
        }
        self.z.solve(&mut self.sol, &mut self.rhs);
        Ok(&self.sol)
    }
}

/// Response at the given (rotor, node) pairs over `speeds_rpm`.
pub fn unbalance_response(
    sys: &System,
    speeds_rpm: &[f64],
    nodes: &[(usize, usize)],
) -> Result<UnbalanceResponse, SolveError> {
    if sys.unbalances.is_empty() {
        return Err(SolveError::Argument {
            name: "unbalance".into(),
            reason: "the model has no [[unbalance]]".into(),
        });
    }
    let r0 = sys.unbalances[0].speed_ratio;
    if sys.unbalances.iter().any(|u| u.speed_ratio != r0) {
        return Err(SolveError::Argument {
            name: "unbalance".into(),
            reason: "unbalances on rotors with different speed ratios excite different frequencies; \
                     the steady harmonic response of one frequency cannot hold them (run them as separate models)"
                .into(),
        });
    }
    if r0 == 0.0 {
        return Err(SolveError::Argument {
            name: "unbalance".into(),
            reason: "unbalance on a non-rotating structure (speed_ratio = 0)".into(),
        });
    }
    for &(r, n) in nodes {
        if r >= sys.dofs.rotor_nodes.len() || n == 0 || n > sys.dofs.rotor_nodes[r] {
            return Err(SolveError::Argument {
                name: "node".into(),
                reason: format!("node {n} does not exist"),
            });
        }
    }
    let mut solver = UnbalanceSolver::new(sys);
    let mut out: Vec<NodeResponse> = nodes
        .iter()
        .map(|&(r, n)| NodeResponse {
            label: format!("{}.n{}", sys.dofs.rotor_names[r], n),
            rotor: r,
            node: n,
            y: Vec::with_capacity(speeds_rpm.len()),
            z: Vec::with_capacity(speeds_rpm.len()),
        })
        .collect();
    for &s in speeds_rpm {
        let q = solver.solve(crate::rpm_to_rad_s(s))?;
        for nr in out.iter_mut() {
            nr.y.push(q[sys.dofs.rotor_dof(nr.rotor, nr.node, 0)]);
            nr.z.push(q[sys.dofs.rotor_dof(nr.rotor, nr.node, 1)]);
        }
    }
    Ok(UnbalanceResponse {
        speeds_rpm: speeds_rpm.to_vec(),
        nodes: out,
    })
}

/// Local maxima of |y| and |z| of each node above `rel` × the node's largest
/// amplitude, refined by golden-section search on the exact response between
/// the neighbouring grid speeds.
pub fn peaks(sys: &System, resp: &UnbalanceResponse, rel: f64) -> Result<Vec<Peak>, SolveError> {
    let mut solver = UnbalanceSolver::new(sys);
    let mut out = Vec::new();
    let s = &resp.speeds_rpm;
    for nr in &resp.nodes {
        for (dir, series) in [("y", &nr.y), ("z", &nr.z)] {
            let amp: Vec<f64> = series.iter().map(|c| c.norm()).collect();
            let top = amp.iter().cloned().fold(0.0, f64::max);
            for k in 1..amp.len().saturating_sub(1) {
                if amp[k] >= amp[k - 1] && amp[k] > amp[k + 1] && amp[k] >= rel * top {
                    let dof = sys
                        .dofs
                        .rotor_dof(nr.rotor, nr.node, if dir == "y" { 0 } else { 1 });
                    let mut f = |rpm: f64| -> Result<f64, SolveError> {
                        Ok(solver.solve(crate::rpm_to_rad_s(rpm))?[dof].norm())
                    };
                    let (sp, a) = golden_max(&mut f, s[k - 1], s[k + 1])?;
                    let h = 0.5 * UNBOUNDED_WIDTH * sp;
                    let side = f(sp - h)?.max(f(sp + h)?);
                    let unbounded = !a.is_finite() || side < a / std::f64::consts::SQRT_2;
                    out.push(Peak {
                        label: nr.label.clone(),
                        node: nr.node,
                        direction: dir.into(),
                        speed_rpm: sp,
                        amplitude_m: (!unbounded).then_some(a),
                        unbounded,
                    });
                }
            }
        }
    }
    Ok(out)
}

fn golden_max(
    f: &mut impl FnMut(f64) -> Result<f64, SolveError>,
    mut a: f64,
    mut b: f64,
) -> Result<(f64, f64), SolveError> {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    for _ in 0..60 {
        if (b - a).abs() <= 1e-9 * b.abs().max(1.0) {
            break;
        }
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d)?;
        }
    }
    let x = 0.5 * (a + b);
    Ok((x, f(x)?))
}
