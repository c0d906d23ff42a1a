//! Periodic steady states by harmonic balance (HB): the Fourier
//! coefficients (harmonics 0 … H of the base frequency ω = Ω/ν, ν ≥ 1 for
//! period-ν orbits) of the displacements, the force elements by
//! alternating frequency–time ([`aft`]), the linear structure condensed
//! onto the elements' DOFs ([`linear`]), pseudo-arclength continuation in
//! the speed, the excitation frequency or any numeric model field
//! ([`continuation`], [`Family`]), and the
//! Floquet multipliers of every point by Hill's method ([`stability`]) or,
//! where it is the cheaper, by the monodromy matrix of the same
//! linearisation ([`monodromy`]).
//!
//! The residual at the nonlinear DOFs, in real coefficients z (entry c·m +
//! i: coefficient c of nonlinear DOF i), is R(z, λ) = S z − G − F(z): S
//! and G the condensed dynamic stiffness and load, F the elements' force
//! coefficients. Its Jacobian S − (J_q + J_v ∇) is exact: the elements'
//! own ∂f/∂q and ∂f/∂q̇ through the same transforms.
//!
//! Only elements whose force is a function of the state, the spin angle
//! and the speed can be balanced this way; the others say why
//! ([`ForceElement::periodic_limit`]) and the problem refuses them.

pub mod aft;
pub mod bifurcation;
pub mod continuation;
pub mod crossing;
pub mod fourier;
pub mod linear;
pub mod monodromy;
pub mod response;
pub mod shooting;
pub mod stability;

use crate::forces::ForceElement;
use crate::linalg::C64;
use crate::solve::problem::Loads;
use crate::system::System;
use crate::SolveError;
use aft::Aft;
use linear::{Linear, LoadHarmonic};
pub use shooting::{shooting_multipliers, SHOOT_MAX};

/// What the continuation parameter λ (rad/s) is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Parameter {
    /// The reference spin speed Ω = λ (unbalances and the elements' spin
    /// follow it); base frequency ω = λ/ν.
    Speed,
    /// The frequency of every harmonic excitation, λ (rad/s), at the fixed
    /// spin `spin` (rad/s); base frequency ω = λ/ν.
    Frequency {
        /// The spin speed, rad/s.
        spin: f64,
    },
    /// A model field, λ in the field's own unit, at the fixed spin `spin`
    /// (rad/s); base frequency ω = spin/ν. The structure, elements and
    /// loads are rebuilt from the model at each λ by the problem's
    /// [`Family`].
    Field {
        /// The spin speed, rad/s.
        spin: f64,
    },
}

/// What a [`Family`] builds at one value of its field.
pub struct Rebuilt {
    /// The assembled structure.
    pub sys: System,
    /// The force elements.
    pub elements: Vec<Box<dyn ForceElement>>,
    /// The loads.
    pub loads: Loads,
}

/// The problem as a function of a model field (the continuation parameter
/// of [`Parameter::Field`]): the model with the field set, validated and
/// assembled again (the `whirl sweep` path, so a value the model cannot
/// take is the same clear error as in a file). The structure's DOFs and the
/// elements' DOFs must not change with the field.
pub struct Family(pub Box<dyn Fn(f64) -> Result<Rebuilt, SolveError> + Send + Sync>);

impl std::fmt::Debug for Family {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Family(..)")
    }
}

impl Family {
    /// The family of `model` in the numeric field `path`
    /// ([`crate::model::path`]), the model's other fields as they are.
    pub fn of_model(model: &crate::model::Model, path: &str) -> Family {
        let (model, path) = (model.clone(), path.to_string());
        Family(Box::new(move |value: f64| {
            let m = crate::model::path::set_number(&model, &path, value)?;
            let sys = crate::build_system(&m)?;
            let parts = crate::solve::problem::SteadyParts::from_model(&m, &sys)?;
            Ok(Rebuilt {
                sys,
                elements: parts.elements,
                loads: parts.loads,
            })
        }))
    }
}

/// The truncation and sampling of the balance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HbSettings {
    /// Harmonics H ≥ 1 of the base frequency (default 7).
    pub harmonics: usize,
    /// The period in base periods of the forcing, ν ≥ 1 (1: synchronous;
    /// 2, 3…: period-ν subharmonic orbits).
    pub subharmonic: usize,
    /// Samples N of the period (`None`: [`fourier::default_samples`]).
    pub samples: Option<usize>,
}

impl Default for HbSettings {
    fn default() -> Self {
        HbSettings {
            harmonics: 7,
            subharmonic: 1,
            samples: None,
        }
    }
}

impl HbSettings {
    /// The AFT's samples N a period: `samples`, or the default for the
    /// harmonics and the subharmonic order ([`fourier::default_samples`]).
    pub fn sample_count(&self) -> usize {
        self.samples
            .unwrap_or(fourier::default_samples(self.harmonics, self.subharmonic))
    }
}

/// Unknowns above which the Newton system's memory is refused up front.
pub const MAX_UNKNOWNS: usize = 4096;

/// A harmonic-balance problem: the structure, its force elements and
/// loads, the truncation, and what λ is.
#[derive(Debug)]
pub struct HbProblem<'a> {
    /// The assembled structure.
    pub sys: &'a System,
    /// Force elements (all memoryless: checked by [`HbProblem::new`]).
    pub elements: Vec<Box<dyn ForceElement>>,
    /// External loads (unbalances, harmonic and constant forces).
    pub loads: Loads,
    /// Truncation and sampling.
    pub settings: HbSettings,
    /// The parameter.
    pub parameter: Parameter,
    /// The nonlinear DOFs (every element DOF, sorted), global.
    pub nl: Vec<usize>,
    /// The problem at each value of the field ([`Parameter::Field`]).
    pub family: Option<Family>,
}

impl<'a> HbProblem<'a> {
    /// Check and assemble the problem. Errors name the element or load HB
    /// cannot treat and why.
    pub fn new(
        sys: &'a System,
        elements: Vec<Box<dyn ForceElement>>,
        loads: Loads,
        settings: HbSettings,
        parameter: Parameter,
    ) -> Result<Self, SolveError> {
        let arg = |name: &str, reason: String| SolveError::Argument {
            name: name.into(),
            reason,
        };
        if settings.harmonics < 1 {
            return Err(arg("harmonics", "must be ≥ 1".into()));
        }
        if settings.subharmonic < 1 {
            return Err(arg("subharmonic", "must be ≥ 1 (1: synchronous)".into()));
        }
        for e in &elements {
            if let Some(why) = e.periodic_limit(settings.subharmonic as f64) {
                return Err(arg(
                    e.name(),
                    format!("harmonic balance cannot treat this element: {why}"),
                ));
            }
        }
        if !loads.impulses.is_empty() {
            return Err(arg(
                "excitation",
                "an impulse is not periodic: harmonic balance computes periodic steady states (remove the impulse)".into(),
            ));
        }
        if let Some(i) = loads.unbalances.iter().position(|u| u.change.is_some()) {
            return Err(arg(
                &format!("unbalance[{i}]"),
                "a sudden unbalance change is not periodic: harmonic balance computes periodic steady states (remove change_time/change_rev)".into(),
            ));
        }
        loads.check(sys.n())?;
        let mut nl: Vec<usize> = elements.iter().flat_map(|e| e.dofs().to_vec()).collect();
        nl.sort_unstable();
        nl.dedup();
        let n = settings.sample_count();
        if !n.is_multiple_of(2) || n <= 4 * settings.harmonics {
            return Err(arg(
                "samples",
                format!("must be even and above 4H = {} (the Jacobian needs the harmonics up to 2H unaliased)", 4 * settings.harmonics),
            ));
        }
        let nz = nl.len() * (2 * settings.harmonics + 1);
        if nz > MAX_UNKNOWNS {
            return Err(arg(
                "harmonics",
                format!(
                    "{} harmonics on {} nonlinear DOFs are {nz} unknowns (a {:.0} MB Newton matrix); at most {MAX_UNKNOWNS}",
                    settings.harmonics,
                    nl.len(),
                    (nz * nz * 8 * 4) as f64 / 1e6
                ),
            ));
        }
        Ok(HbProblem {
            sys,
            elements,
            loads,
            settings,
            parameter,
            nl,
            family: None,
        })
    }

    /// The problem continued in a model field: `sys`, `elements`, `loads`
    /// at the field's value in the file, `family` at any other, at the
    /// constant spin `spin` (rad/s).
    pub fn field(
        sys: &'a System,
        elements: Vec<Box<dyn ForceElement>>,
        loads: Loads,
        settings: HbSettings,
        spin: f64,
        family: Family,
    ) -> Result<Self, SolveError> {
        let mut p = HbProblem::new(sys, elements, loads, settings, Parameter::Field { spin })?;
        p.family = Some(family);
        Ok(p)
    }

    /// λ's unit in messages: rad/s, or the field's own.
    pub fn unit(&self) -> &'static str {
        match self.parameter {
            Parameter::Field { .. } => "(the field's unit)",
            _ => "rad/s",
        }
    }

    /// Unknowns of the condensed balance, m(2H + 1).
    pub fn unknowns(&self) -> usize {
        self.nl.len() * (2 * self.settings.harmonics + 1)
    }

    /// (spin Ω, base frequency ω) at λ, rad/s.
    pub fn frequencies(&self, lambda: f64) -> (f64, f64) {
        let nu = self.settings.subharmonic as f64;
        match self.parameter {
            Parameter::Speed => (lambda, lambda / nu),
            Parameter::Frequency { spin } => (spin, lambda / nu),
            Parameter::Field { spin } => (spin, spin / nu),
        }
    }

    /// (Ω′, ω′) = d(Ω, ω)/dλ, when the spin and the base frequency move
    /// with λ alone (the speed, a frequency); None for a model field,
    /// whose structure changes with λ.
    pub fn rates(&self) -> Option<(f64, f64)> {
        let nu = self.settings.subharmonic as f64;
        match self.parameter {
            Parameter::Speed => Some((1.0, 1.0 / nu)),
            Parameter::Frequency { .. } => Some((0.0, 1.0 / nu)),
            Parameter::Field { .. } => None,
        }
    }

    /// The harmonics of `loads` (the problem's, or a [`Family`]'s) at λ
    /// into `out` (cleared first; no allocation once its capacity is
    /// reached). Errors when a load's frequency is not a retained harmonic
    /// of the base frequency.
    pub fn load_harmonics(
        &self,
        loads: &Loads,
        lambda: f64,
        out: &mut Vec<LoadHarmonic>,
    ) -> Result<(), SolveError> {
        out.clear();
        let (spin, omega) = self.frequencies(lambda);
        let h = self.settings.harmonics;
        let harmonic = |freq: f64, what: &dyn Fn() -> String| -> Result<usize, SolveError> {
            let k = freq / omega;
            if !crate::forces::is_whole(k) || k.round() as usize > h {
                return Err(SolveError::Argument {
                    name: what(),
                    reason: format!(
                        "its frequency is {k:.6} times the base frequency: not one of the harmonics 0…{h} (raise harmonics or change subharmonic)"
                    ),
                });
            }
            Ok(k.round() as usize)
        };
        if !loads.constant.is_empty() {
            for (d, &f) in loads.constant.iter().enumerate() {
                if f != 0.0 {
                    out.push(LoadHarmonic {
                        k: 0,
                        dof: d,
                        amplitude: C64::new(f, 0.0),
                        rate: C64::new(0.0, 0.0),
                    });
                }
            }
        }
        let i = C64::new(0.0, 1.0);
        for (n, u) in loads.unbalances.iter().enumerate() {
            let we = u.speed_ratio * spin;
            if we == 0.0 {
                continue;
            }
            let k = harmonic(we.abs(), &|| format!("unbalance[{n}]"))?;
            // m e (rΩ)² (cos(rΩt + β), sin(rΩt + β)), as the unbalance response
            let fy = C64::from_polar(u.me * we * we, u.phase);
            let fz = if we > 0.0 { -i * fy } else { i * fy };
            // ∂(m e (rΩ)²)/∂λ = 2 m e r² Ω Ω′
            let dspin = self.rates().map_or(0.0, |r| r.0);
            let grow = 2.0 * u.speed_ratio * dspin / we;
            out.push(LoadHarmonic {
                k,
                dof: u.y,
                amplitude: fy,
                rate: fy * grow,
            });
            out.push(LoadHarmonic {
                k,
                dof: u.z,
                amplitude: fz,
                rate: fz * grow,
            });
        }
        for (n, x) in loads.harmonics.iter().enumerate() {
            let freq = match self.parameter {
                Parameter::Frequency { .. } => lambda,
                Parameter::Speed | Parameter::Field { .. } => std::f64::consts::TAU * x.frequency,
            };
            let k = harmonic(freq, &|| format!("excitation harmonic {n}"))?;
            out.push(LoadHarmonic {
                k,
                dof: x.dof,
                amplitude: C64::from_polar(x.amplitude, x.phase),
                rate: C64::new(0.0, 0.0),
            });
        }
        Ok(())
    }
}

/// The residual R(z, λ) = S z − G − F(z) and its Jacobian, with the work
/// buffers of one problem: allocated once, reused at every evaluation.
pub struct Evaluator<'p, 'a> {
    /// The problem.
    pub problem: &'p HbProblem<'a>,
    aft: Aft,
    lin: Linear,
    /// The problem rebuilt at `condensed_at` ([`Parameter::Field`]).
    own: Option<Rebuilt>,
    loads: Vec<LoadHarmonic>,
    /// λ the linear part is condensed at.
    condensed_at: Option<f64>,
    /// Force coefficients at the last evaluation.
    pub f: Vec<f64>,
    /// J_q and J_v of the last evaluation with the Jacobian.
    pub jq: Vec<f64>,
    /// See [`jq`](Self::jq).
    pub jv: Vec<f64>,
    jt: Vec<f64>,
    /// The coefficients' τ-derivative D z and the elements' explicit
    /// ∂F/∂λ (nz each), for [`lambda_column`](Self::lambda_column).
    dz: Vec<f64>,
    fl: Vec<f64>,
}

impl<'p, 'a> Evaluator<'p, 'a> {
    /// Whether some element's switching instants are corrected
    /// ([`crossing::Crossings`]): its orbits cross a switching surface.
    pub fn corrects_crossings(&self) -> bool {
        self.aft.corrects_crossings()
    }

    /// Buffers for `problem`.
    pub fn new(problem: &'p HbProblem<'a>) -> Self {
        let h = problem.settings.harmonics;
        let n = problem.settings.sample_count();
        let nz = problem.unknowns();
        let mut aft = Aft::new(&problem.elements, &problem.nl, h, n);
        // the speed keeps the period's angles: the elements' ∂f/∂Ω is
        // ∂R/∂λ's explicit part, from the Jacobians' pass
        aft.record_spin_speed = matches!(problem.parameter, Parameter::Speed);
        Evaluator {
            problem,
            aft,
            lin: Linear::new(problem.sys, &problem.nl, h, problem.rates().is_some()),
            loads: Vec::with_capacity(
                2 * problem.loads.unbalances.len()
                    + problem.loads.harmonics.len()
                    + problem.sys.n(),
            ),
            condensed_at: None,
            own: None,
            f: vec![0.0; nz],
            jq: vec![0.0; nz * nz],
            jv: vec![0.0; nz * nz],
            jt: vec![0.0; nz * nz],
            dz: vec![0.0; nz],
            fl: vec![0.0; nz],
        }
    }

    /// Condense the linear part at λ (kept while λ does not change).
    pub fn at(&mut self, lambda: f64) -> Result<(), SolveError> {
        if self.condensed_at == Some(lambda) {
            return Ok(());
        }
        self.condensed_at = None;
        if let Parameter::Field { .. } = self.problem.parameter {
            self.rebuild(lambda)?;
        }
        let loads = self.own.as_ref().map_or(&self.problem.loads, |r| &r.loads);
        self.problem
            .load_harmonics(loads, lambda, &mut self.loads)?;
        let (spin, omega) = self.problem.frequencies(lambda);
        self.lin.condense(spin, omega, &self.loads)?;
        self.condensed_at = Some(lambda);
        Ok(())
    }

    /// The problem at field value λ from the family (the model assembled
    /// again: allocates, once per λ), its linear part prepared.
    fn rebuild(&mut self, lambda: f64) -> Result<(), SolveError> {
        let p = self.problem;
        let family = p.family.as_ref().ok_or_else(|| SolveError::Argument {
            name: "parameter".into(),
            reason: "a field parameter needs the problem's family (HbProblem::field)".into(),
        })?;
        let r = (family.0)(lambda)?;
        let same = r.sys.n() == p.sys.n()
            && r.elements.len() == p.elements.len()
            && r.elements
                .iter()
                .zip(&p.elements)
                .all(|(a, b)| a.dofs() == b.dofs());
        if !same {
            return Err(SolveError::Argument {
                name: "parameter".into(),
                reason: format!(
                    "at {lambda:.6e} the model has other DOFs or its elements act on other DOFs than at the start: harmonic balance continues a field only while the model's layout stays the same"
                ),
            });
        }
        self.lin = Linear::new(&r.sys, &p.nl, p.settings.harmonics, false);
        self.own = Some(r);
        Ok(())
    }

    /// The structure at the λ evaluated last (the problem's, or the
    /// family's at that λ).
    pub fn sys(&self) -> &System {
        self.own.as_ref().map_or(self.problem.sys, |r| &r.sys)
    }

    /// The force elements at the λ evaluated last.
    pub fn elements(&self) -> &[Box<dyn ForceElement>] {
        self.own
            .as_ref()
            .map_or(&self.problem.elements, |r| &r.elements)
    }

    /// The AFT buffers (the elements' Jacobian harmonics of the last
    /// evaluation with the Jacobian).
    pub fn aft(&self) -> &Aft {
        &self.aft
    }

    /// Whether the structure changes with λ (a [`Family`]'s field).
    pub fn rebuilds(&self) -> bool {
        self.own.is_some()
    }

    /// The linear response's coefficients at the nonlinear DOFs at λ (the
    /// balance without the elements): S⁻¹G.
    pub fn linear_start(&mut self, lambda: f64, z: &mut [f64]) -> Result<(), SolveError> {
        self.at(lambda)?;
        let nz = z.len();
        self.jt[..nz * nz].copy_from_slice(&self.lin.s);
        z.copy_from_slice(&self.lin.g);
        if !crate::linalg::dense::dense_solve(&mut self.jt[..nz * nz], z, nz) {
            return Err(SolveError::Singular {
                what: "condensed dynamic stiffness".into(),
                hint: "an undamped resonance".into(),
            });
        }
        Ok(())
    }

    /// R(z, λ) into `r`; with `jac`, ∂R/∂z into it (nz × nz, row-major).
    pub fn residual(
        &mut self,
        z: &[f64],
        lambda: f64,
        r: &mut [f64],
        jac: Option<&mut [f64]>,
    ) -> Result<(), SolveError> {
        self.at(lambda)?;
        let nz = z.len();
        let (spin, omega) = self.problem.frequencies(lambda);
        let want = jac.is_some();
        let elements = self
            .own
            .as_ref()
            .map_or(&self.problem.elements, |r| &r.elements);
        self.aft.eval(
            elements,
            z,
            (spin, omega),
            &mut self.f,
            want.then_some((&mut self.jq[..], &mut self.jv[..])),
        );
        let s = &self.lin.s;
        for i in 0..nz {
            let row = &s[i * nz..(i + 1) * nz];
            let sz: f64 = row.iter().zip(z).map(|(a, b)| a * b).sum();
            r[i] = sz - self.lin.g[i] - self.f[i];
        }
        if let Some(j) = jac {
            let h = self.problem.settings.harmonics;
            let m = self.problem.nl.len();
            aft::total_jacobian(&self.jq, &self.jv, (m, h), omega, &mut self.jt);
            for ((o, s), t) in j[..nz * nz].iter_mut().zip(s).zip(&self.jt) {
                *o = s - t;
            }
        }
        Ok(())
    }

    /// ∂R/∂λ into `rl` at the (z, λ) of the last [`residual`](Self::residual)
    /// with the Jacobian, without evaluating R again: the linear part's
    /// derivative through the factorisations held
    /// ([`Linear::lambda_derivative`]), the velocities' part of the force
    /// ω′ J_v D z (the AFT's J_v, D the τ-derivative of the coefficients)
    /// and the elements' explicit dependence on (t, φ, Ω)
    /// ([`Aft::explicit_derivative`], with step `d` in λ where an element
    /// gives no derivative). False, `rl` untouched, for a model field
    /// (its structure is rebuilt at each λ) and for a structure too large
    /// to keep every harmonic's factorisation: the caller differentiates
    /// ([`closed_form_lambda`](Self::closed_form_lambda)).
    pub fn lambda_column(&mut self, z: &[f64], lambda: f64, d: f64, rl: &mut [f64]) -> bool {
        let (Some(rates), true) = (self.problem.rates(), self.lin.keeps_factorisations()) else {
            return false;
        };
        debug_assert_eq!(self.condensed_at, Some(lambda));
        let nz = z.len();
        let m = self.problem.nl.len();
        let h = self.problem.settings.harmonics;
        let (spin, omega) = self.problem.frequencies(lambda);
        self.lin
            .lambda_derivative((spin, omega), rates, &self.loads, z, rl);
        self.dz[..m].fill(0.0);
        for l in 1..=h {
            let (a, b) = (fourier::cos_index(l) * m, (fourier::cos_index(l) + 1) * m);
            for i in 0..m {
                self.dz[a + i] = l as f64 * z[b + i];
                self.dz[b + i] = -(l as f64) * z[a + i];
            }
        }
        let dw = rates.1;
        for (i, r) in rl[..nz].iter_mut().enumerate() {
            let row = &self.jv[i * nz..(i + 1) * nz];
            let jd: f64 = row.iter().zip(&self.dz).map(|(a, b)| a * b).sum();
            *r -= dw * jd;
        }
        let elements = self
            .own
            .as_ref()
            .map_or(&self.problem.elements, |r| &r.elements);
        if self
            .aft
            .explicit_derivative(elements, (spin, omega), rates, d, &mut self.fl)
        {
            for (r, f) in rl[..nz].iter_mut().zip(&self.fl) {
                *r -= f;
            }
        }
        if self.aft.corrects_crossings() {
            self.aft
                .crossing_rate(elements, z, (omega, rates.1, d), &mut self.fl);
            for (r, f) in rl[..nz].iter_mut().zip(&self.fl) {
                *r -= f;
            }
        }
        true
    }

    /// Whether [`lambda_column`](Self::lambda_column) gives ∂R/∂λ.
    pub fn closed_form_lambda(&self) -> bool {
        self.problem.rates().is_some() && self.lin.keeps_factorisations()
    }

    /// A scale of the residual at the last evaluation: the largest of |G|,
    /// |F| (what the balance weighs), for the convergence test.
    pub fn scale(&self) -> f64 {
        let g = self.lin.g.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let f = self.f.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        g.max(f)
    }

    /// The full response's coefficients (n(2H + 1), coefficient-major) at
    /// the converged (z, λ) (evaluated there last).
    pub fn recover(&mut self, z: &[f64], lambda: f64, out: &mut [f64]) -> Result<(), SolveError> {
        let nz = z.len();
        let mut r = vec![0.0; nz];
        self.residual(z, lambda, &mut r, None)?;
        let (spin, omega) = self.problem.frequencies(lambda);
        self.lin.recover(spin, omega, &self.loads, &self.f, out)
    }
}

/// A continuation parameter named as on the command line and in Python:
/// `speed.rpm`, `speed.rad_s`, `speed.hz` (the spin) or
/// `excitation.frequency_hz` (every harmonic excitation's frequency at the
/// model's constant speed). Returns (unit, rad/s per unit, is frequency).
pub fn parameter_path(path: &str) -> Option<(&'static str, f64, bool)> {
    let tau = std::f64::consts::TAU;
    Some(match path.trim() {
        "speed.rpm" => ("rpm", tau / 60.0, false),
        "speed.rad_s" => ("rad/s", 1.0, false),
        "speed.hz" => ("Hz", tau, false),
        "excitation.frequency_hz" => ("Hz", tau, true),
        _ => return None,
    })
}

/// The coefficients at `problem`'s nonlinear DOFs of the steady state a
/// transient run of `model` reaches at λ: the model with λ set (the speed
/// for `path` = `speed.*`, the field for a model field; the excitation
/// frequency is not one field and is refused), run from its initial state
/// (rest, or `[initial]`) for `revolutions` of the spin (rounded to whole
/// base periods) by its `[solver]`, recorded on a grid of 8(2H + 1) samples
/// a base period, the last base period's (ν revolutions') displacements
/// analysed by the trapezoid rule (exact for the retained harmonics on that
/// grid).
pub fn transient_start(
    model: &crate::model::Model,
    problem: &HbProblem<'_>,
    path: &str,
    lambda: f64,
    revolutions: f64,
) -> Result<Vec<f64>, SolveError> {
    let arg = |reason: String| SolveError::Argument {
        name: "start".into(),
        reason,
    };
    let (_, omega) = problem.frequencies(lambda);
    let nu = problem.settings.subharmonic as f64;
    if !(revolutions.is_finite() && revolutions >= nu) {
        return Err(arg(format!(
            "a transient start needs at least ν = {nu} revolutions, got {revolutions}"
        )));
    }
    let mut m = model_at(model, problem, path, lambda).map_err(|e| match e {
        SolveError::Argument { reason, .. } => arg(format!("a transient start {reason}")),
        e => e,
    })?;
    let period = std::f64::consts::TAU / omega;
    // whole base periods, recorded on a grid of 8(2H + 1) samples a period
    // aligned with them: the trapezoid rule is then exact for the retained
    // harmonics (on a misaligned grid it errs by ~(kωh)²/12)
    let periods = (revolutions / nu).round().max(1.0);
    let t_end = periods * period;
    let per = 8 * (2 * problem.settings.harmonics + 1);
    // the grid replaces the file's own recording (every k-th step)
    if let Some(s) = m.solver.as_mut() {
        s.record_every = None;
    }
    m = crate::model::path::set_number(&m, "solver.output_dt", period / per as f64)?;
    // recorded: the last two base periods (the file's own recording window
    // is for its run; moved first, as it must stay before either end)
    if crate::model::path::get_number(&m, "solver.record_from").is_some() {
        m = crate::model::path::set_number(&m, "solver.record_from", 0.0)?;
        m = crate::model::path::set_number(&m, "solver.t_end", t_end)?;
        m = crate::model::path::set_number(
            &m,
            "solver.record_from",
            (t_end - 2.0 * period).max(0.0),
        )?;
    } else {
        m = crate::model::path::set_number(&m, "solver.t_end", t_end)?;
    }
    let sys = crate::build_system(&m)?;
    let mut tp = crate::solve::problem::TransientProblem::from_model(&m, &sys)?;
    tp.probes = problem
        .nl
        .iter()
        .map(|&d| crate::solve::problem::Probe::displacement(&sys, d))
        .collect();
    let r = tp.run(&sys)?;
    if r.status != crate::solve::transient::RunStatus::Completed {
        return Err(SolveError::NoConvergence {
            what: format!("the transient start at λ = {lambda:.6e}"),
            detail: r
                .diagnosis
                .unwrap_or_else(|| "the run stopped early".into()),
        });
    }
    let t1 = r.t.last().copied().unwrap_or(0.0);
    let t0 = t1 - period;
    let (h, nl) = (problem.settings.harmonics, problem.nl.len());
    let mut z = vec![0.0; nl * (2 * h + 1)];
    for (i, (_, x)) in r.channels.iter().enumerate() {
        // (1/T)∫ x(t)(1, 2cos kωt, 2sin kωt) dt over [t₀, t₁], trapezoids
        for j in 1..r.t.len() {
            let (ta, tb) = (r.t[j - 1], r.t[j]);
            if tb <= t0 {
                continue;
            }
            let ta = ta.max(t0);
            let xa = x[j - 1] + (x[j] - x[j - 1]) * (ta - r.t[j - 1]) / (tb - r.t[j - 1]);
            let w = 0.5 * (tb - ta) / period;
            for (t, v) in [(ta, xa), (tb, x[j])] {
                z[i] += w * v;
                for k in 1..=h {
                    let (sn, cs) = (k as f64 * omega * t).sin_cos();
                    z[fourier::cos_index(k) * nl + i] += 2.0 * w * v * cs;
                    z[(fourier::cos_index(k) + 1) * nl + i] += 2.0 * w * v * sn;
                }
            }
        }
    }
    Ok(z)
}

/// The model at the branch's λ (its speed or field set there) for a
/// transient run; an argument error when that cannot be (the excitation
/// frequency is not one field; no `[solver]`).
fn model_at(
    model: &crate::model::Model,
    problem: &HbProblem<'_>,
    path: &str,
    lambda: f64,
) -> Result<crate::model::Model, SolveError> {
    let arg = |reason: &str| SolveError::Argument {
        name: "transient".into(),
        reason: reason.into(),
    };
    let m = match problem.parameter {
        // in the unit the file gives its speed in (one of them only)
        Parameter::Speed => {
            let get = |p: &str| crate::model::path::get_number(model, p).is_some();
            let (p, v) = if get("speed.rpm") {
                ("speed.rpm", lambda * 60.0 / std::f64::consts::TAU)
            } else if get("speed.hz") {
                ("speed.hz", lambda / std::f64::consts::TAU)
            } else {
                ("speed.rad_s", lambda)
            };
            crate::model::path::set_number(model, p, v)?
        }
        Parameter::Field { .. } => crate::model::path::set_number(model, path, lambda)?,
        Parameter::Frequency { .. } => {
            return Err(arg(
                "is for a speed or a field branch (the excitation frequency is not one field of the model)",
            ))
        }
    };
    if m.solver.is_none() {
        return Err(arg(
            "needs the model's [solver] (its method and tolerances)",
        ));
    }
    Ok(m)
}

/// The unit [`model_branch`] reports for a model field: its value as
/// written in the model file (docs/model-file.md gives each field's unit).
pub const FIELD_UNIT: &str = "(model-file unit)";

/// What [`model_branch`] computes: the branch, each point's response at
/// the model's probes, and the problem's sizes.
#[derive(Debug)]
pub struct ModelBranch {
    /// The branch (λ in rad/s).
    pub branch: continuation::Branch,
    /// Each point's response at the probes and contacts.
    pub responses: Vec<response::PointResponse>,
    /// Each located bifurcation's response.
    pub bifurcation_responses: Vec<response::PointResponse>,
    /// The parameter's unit and rad/s per unit.
    pub unit: (&'static str, f64),
    /// Samples N, unknowns m(2H + 1), DOFs n.
    pub sizes: (usize, usize, usize),
    /// The response of each [`continuation::Branch::at`] point.
    pub at_responses: Vec<response::PointResponse>,
    /// Each `at` point's base frequency ω = 2π/T, rad/s (T the orbit's
    /// period).
    pub at_frequencies: Vec<f64>,
    /// The probes the responses are of (displacement, velocity,
    /// acceleration ones).
    pub probes: Vec<crate::solve::problem::Probe>,
}

impl ModelBranch {
    /// The orbit of [`continuation::Branch::at`] point `k` over one
    /// period as time series at the branch's probes and the `extra` ones
    /// not among them (e.g. the DOFs an orbit figure draws), `samples` a
    /// period ([`response::orbit`]).
    pub fn orbit_at(
        &self,
        k: usize,
        extra: &[crate::solve::problem::Probe],
        samples: usize,
    ) -> response::Orbit {
        let probes: Vec<_> = self
            .probes
            .iter()
            .chain(extra.iter().filter(|e| {
                !self
                    .probes
                    .iter()
                    .any(|p| p.dof == e.dof && p.kind == e.kind)
            }))
            .cloned()
            .collect();
        response::orbit(
            &self.at_responses[k].coefficients,
            self.sizes.2,
            self.at_frequencies[k],
            &probes,
            samples,
        )
    }
}

/// The branch of a validated model over `range` (in the parameter's unit)
/// of `path` ([`parameter_path`], or any numeric field of the model by
/// its dotted path, continued through a [`Family`]): the model → problem step, the
/// continuation, every point's response. `set` gives the settings other
/// than the range (which this sets). With `transient` (revolutions) the
/// branch starts from the steady state a transient run reaches at the
/// range's start ([`transient_start`]) rather than the linear response.
pub fn model_branch(
    model: &crate::model::Model,
    path: &str,
    range: (f64, f64),
    settings: HbSettings,
    mut set: continuation::ContinuationSettings,
    transient: Option<f64>,
) -> Result<ModelBranch, SolveError> {
    let arg = |reason: String| SolveError::Argument {
        name: path.to_string(),
        reason,
    };
    let sys = crate::build_system(model)?;
    let parts = crate::solve::problem::SteadyParts::from_model(model, &sys)?;
    let constant_spin = || match crate::solve::problem::speed_profile(model) {
        crate::system::speed::SpeedProfile::Constant(w) => Some(w),
        _ => None,
    };
    let (unit, scale, problem) = match parameter_path(path) {
        Some((unit, scale, frequency)) => {
            let parameter = if frequency {
                let spin = constant_spin().ok_or_else(|| {
                    arg("the excitation-frequency branch needs a constant [speed]".into())
                })?;
                Parameter::Frequency { spin }
            } else {
                Parameter::Speed
            };
            let problem = HbProblem::new(&sys, parts.elements, parts.loads, settings, parameter)?;
            (unit, scale, problem)
        }
        None => {
            if crate::model::path::get_number(model, path).is_none() {
                return Err(arg(
                    "not a numeric field of the model (continuation is in the speed: speed.rpm, speed.rad_s, speed.hz; the excitation frequency: excitation.frequency_hz; or a number of the model file by its dotted path, e.g. contact[0].clearance, as in whirl sweep)".into(),
                ));
            }
            let spin = constant_spin()
                .ok_or_else(|| arg("a field branch needs a constant [speed]".into()))?;
            let family = Family::of_model(model, path);
            let problem =
                HbProblem::field(&sys, parts.elements, parts.loads, settings, spin, family)?;
            (FIELD_UNIT, 1.0, problem)
        }
    };
    set.range = (range.0 * scale, range.1 * scale);
    if let Some(revolutions) = transient {
        set.start = Some(transient_start(
            model,
            &problem,
            path,
            set.range.0,
            revolutions,
        )?);
    }
    let stability = set.stability;
    let mut continuer = continuation::Continuer::new(&problem, set)?;
    // an orbit crossing a switching surface (the looseness) gets the
    // multipliers of the flow's orbit next to it, by shooting with the
    // model's own integrator: the truncated series places a near-grazing
    // crossing slightly off, and its saltation (∝ 1/ġ) then decides the
    // balance's multipliers — paper 002's loose pedestal loses stability
    // at 135.66 rad/s by the balance, the flow's orbit there is stable
    // (|μ| 0.94) down to 134.2 rad/s, as the sweep continued down says
    let shoots = stability
        && model.solver.is_some()
        && sys.n() <= SHOOT_MAX
        && continuer.ev.corrects_crossings()
        && !matches!(problem.parameter, Parameter::Frequency { .. });
    if shoots {
        let problem = &problem;
        continuer = continuer.with_shooting(Box::new(move |z, lambda| {
            shooting::corrected_multipliers(model, problem, path, z, lambda)
        }));
    }
    let mut branch = continuer.run()?;
    // the orbits asked for whose Hill matrix is too large: by shooting
    // with the model's [solver] (4n transient runs of one period each)
    // (4n runs and a dense 2n × 2n matrix: up to SHOOT_MAX DOFs)
    if stability && model.solver.is_some() && sys.n() <= SHOOT_MAX {
        let mut shot = 0;
        for a in branch
            .at
            .iter_mut()
            .filter(|a| a.point.multipliers.is_empty())
        {
            match shooting_multipliers(model, &problem, path, &a.point.z, a.point.lambda) {
                Ok(mu) => {
                    a.point.stable = Some(mu.iter().all(|m| m.norm() <= 1.0 + stability::UNIT_TOL));
                    a.point.multipliers = mu;
                    shot += 1;
                }
                // the orbit stays without multipliers; the branch stands
                Err(e) => branch.notes.push(format!(
                    "no multipliers by shooting for the orbit at λ = {:.6e}: {e}",
                    a.point.lambda
                )),
            }
        }
        if shot > 0 {
            branch.notes.push(format!(
                "the multipliers of {shot} orbit(s) asked for (Hill's matrix too large) are by shooting: the model's [solver] over one period from the orbit, 4n runs"
            ));
        }
    }
    let mut ev = Evaluator::new(&problem);
    let probes: Vec<_> = parts
        .probes
        .iter()
        .filter(|p| {
            use crate::solve::problem::ProbeKind as K;
            matches!(p.kind, K::Displacement | K::Velocity | K::Acceleration)
        })
        .cloned()
        .collect();
    let mut fourier = response::transform(&ev);
    let responses = branch
        .points
        .iter()
        .map(|p| response::respond(&mut ev, &mut fourier, &p.z, p.lambda, &probes))
        .collect::<Result<Vec<_>, _>>()?;
    let bifurcation_responses = branch
        .bifurcations
        .iter()
        .map(|f| response::respond(&mut ev, &mut fourier, &f.z, f.lambda, &probes))
        .collect::<Result<Vec<_>, _>>()?;
    let samples = settings.sample_count();
    let at_responses = branch
        .at
        .iter()
        .map(|a| response::respond(&mut ev, &mut fourier, &a.point.z, a.point.lambda, &probes))
        .collect::<Result<Vec<_>, _>>()?;
    let at_frequencies = branch
        .at
        .iter()
        .map(|a| problem.frequencies(a.point.lambda).1)
        .collect();
    Ok(ModelBranch {
        sizes: (samples, problem.unknowns(), sys.n()),
        at_responses,
        at_frequencies,
        probes,
        branch,
        responses,
        bifurcation_responses,
        unit: (unit, scale),
    })
}
