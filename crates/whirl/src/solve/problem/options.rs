//! The integrators' settings as plain data: what every run shares
//! ([`RunSettings`]) and each method's own options.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use crate::system::speed::SpeedProfile;

/// Progress reporting and cancellation of a run, shared with the caller.
#[derive(Clone, Default)]
pub struct Control {
    /// When set to true, the integrator stops after the current step with
    /// [`RunStatus::Interrupted`].
    pub cancel: Option<Arc<AtomicBool>>,
    /// Called with the current time about 200 times per run.
    pub progress: Option<Arc<dyn Fn(f64) + Send + Sync>>,
}

impl std::fmt::Debug for Control {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Control")
            .field("cancel", &self.cancel.is_some())
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl PartialEq for Control {
    /// Controls carry no settings: any two compare equal.
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// What every transient run shares, whatever its method.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    /// End time, s.
    pub t_end: f64,
    /// Imposed spin speed (ignored with a non-ideal drive, `spin_dof`).
    pub speed: SpeedProfile,
    /// Record every k-th accepted step (default 1); unused with `output_dt`.
    pub record_every: usize,
    /// Record on a uniform grid of this spacing, s, through the method's
    /// dense output (`None`, the default: at the steps, see `record_every`).
    pub output_dt: Option<f64>,
    /// Record only from this time on, s (default 0).
    pub record_from: f64,
    /// A displacement beyond this magnitude (m, rad) stops the run as
    /// diverged (default 1 m).
    pub displacement_limit: f64,
    /// Progress and cancellation.
    pub control: Control,
    /// A non-ideal drive's spin DOF: the spin angle and speed are then
    /// states of the integration, not the imposed `speed` (default none).
    pub spin_dof: Option<usize>,
    /// Locate the force elements' events (contact closing and opening) on
    /// the dense output of a fixed-step method: reported as events, and the
    /// contact statistics count from the located times (default false;
    /// DOPRI5 always locates them, ending its steps there).
    pub locate_events: bool,
}

impl RunSettings {
    /// A run to `t_end` under `speed`, recording every step from t = 0,
    /// with a 1 m displacement limit.
    pub fn new(t_end: f64, speed: impl Into<SpeedProfile>) -> Self {
        RunSettings {
            t_end,
            speed: speed.into(),
            record_every: 1,
            output_dt: None,
            record_from: 0.0,
            displacement_limit: 1.0,
            control: Control::default(),
            spin_dof: None,
            locate_events: false,
        }
    }
}

/// Member of the generalized-α family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scheme {
    /// Average-acceleration Newmark (trapezoidal rule): no numerical damping.
    Newmark,
    /// Hilber–Hughes–Taylor with α ∈ [−1/3, 0] (0 = Newmark).
    Hht {
        /// α, −1/3 ≤ α ≤ 0.
        alpha: f64,
    },
    /// Chung–Hulbert generalized-α with high-frequency spectral radius ρ∞ ∈ [0, 1].
    GeneralizedAlpha {
        /// ρ∞ (1 = no numerical damping).
        rho_inf: f64,
    },
}

/// The Newmark integration constants of step h: a0 = 1/(βh²), a1 = γ/(βh),
/// a2 = 1/(βh), a3 = 1/(2β) − 1, a4 = γ/β − 1, a5 = h(γ/(2β) − 1).
pub(crate) fn coefficients(beta: f64, gamma: f64, h: f64) -> [f64; 6] {
    [
        1.0 / (beta * h * h),
        gamma / (beta * h),
        1.0 / (beta * h),
        1.0 / (2.0 * beta) - 1.0,
        gamma / beta - 1.0,
        h * (gamma / (2.0 * beta) - 1.0),
    ]
}

impl Scheme {
    /// (αm, αf, β, γ), or why the parameter is out of range.
    pub fn parameters(self) -> Result<(f64, f64, f64, f64), String> {
        match self {
            Scheme::Newmark => Ok((0.0, 0.0, 0.25, 0.5)),
            Scheme::Hht { alpha } if (-1.0 / 3.0..=0.0).contains(&alpha) => {
                Ok((0.0, -alpha, 0.25 * (1.0 - alpha).powi(2), 0.5 - alpha))
            }
            Scheme::Hht { alpha } => Err(format!("HHT α = {alpha} is outside [−1/3, 0]")),
            Scheme::GeneralizedAlpha { rho_inf } if (0.0..=1.0).contains(&rho_inf) => {
                let am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
                let af = rho_inf / (rho_inf + 1.0);
                Ok((am, af, 0.25 * (1.0 - am + af).powi(2), 0.5 - am + af))
            }
            Scheme::GeneralizedAlpha { rho_inf } => {
                Err(format!("generalized-α ρ∞ = {rho_inf} is outside [0, 1]"))
            }
        }
    }
}

/// Options of an implicit run (Newmark, HHT-α, generalized-α).
#[derive(Debug, Clone, PartialEq)]
pub struct NewmarkOptions {
    /// What every run shares.
    pub run: RunSettings,
    /// Time step, s.
    pub dt: f64,
    /// Newton tolerance on the nonlinear DOFs: |Δx| ≤ tol·(max|x| + scale), m
    /// (default 1e-10).
    pub newton_tol: f64,
    /// Newton iteration limit per step (per multiplier-update round; default 30).
    pub max_newton: usize,
    /// Augmented Lagrangian: multiplier-update rounds per step at most (default 20).
    pub max_augmentations: usize,
    /// Member of the family (default average-acceleration Newmark).
    pub scheme: Scheme,
}

impl NewmarkOptions {
    /// Average-acceleration Newmark with default Newton settings (tolerance
    /// 1e-10, 30 iterations, 20 multiplier-update rounds) and the
    /// [`RunSettings::new`] defaults.
    pub fn new(dt: f64, t_end: f64, speed: impl Into<SpeedProfile>) -> Self {
        NewmarkOptions {
            run: RunSettings::new(t_end, speed),
            dt,
            newton_tol: 1e-10,
            max_newton: 30,
            max_augmentations: 20,
            scheme: Scheme::Newmark,
        }
    }
}

/// Options of a fixed-step RK4 run.
#[derive(Debug, Clone, PartialEq)]
pub struct Rk4Options {
    /// What every run shares.
    pub run: RunSettings,
    /// Time step, s.
    pub dt: f64,
}

impl Rk4Options {
    /// RK4 at step `dt` with the [`RunSettings::new`] defaults.
    pub fn new(dt: f64, t_end: f64, speed: impl Into<SpeedProfile>) -> Self {
        Rk4Options {
            run: RunSettings::new(t_end, speed),
            dt,
        }
    }
}

/// Options of an adaptive Dormand–Prince 5(4) run.
#[derive(Debug, Clone, PartialEq)]
pub struct DopriOptions {
    /// What every run shares.
    pub run: RunSettings,
    /// Relative tolerance (default 1e-6).
    pub rtol: f64,
    /// Absolute tolerance, m and m/s (default 1e-10).
    pub atol: f64,
    /// Initial step, s (default 1e-6).
    pub h0: f64,
    /// Largest step, s (default t_end/10).
    pub h_max: f64,
    /// Step limit, accepted + rejected (default ten million).
    pub max_steps: usize,
    /// Event time tolerance relative to the step (default 1e-12).
    pub event_tol: f64,
}

impl DopriOptions {
    /// Defaults: rtol 1e-6, atol 1e-10, h0 1e-6 s, h_max t_end/10, ten
    /// million steps, event tolerance 1e-12, and the [`RunSettings::new`]
    /// defaults.
    pub fn new(t_end: f64, speed: impl Into<SpeedProfile>) -> Self {
        DopriOptions {
            run: RunSettings::new(t_end, speed),
            rtol: 1e-6,
            atol: 1e-10,
            h0: 1e-6,
            h_max: t_end / 10.0,
            max_steps: 10_000_000,
            event_tol: 1e-12,
        }
    }
}

/// The integrator with its options.
#[derive(Debug, Clone, PartialEq)]
pub enum Integrator {
    /// Newmark / HHT-α / generalized-α.
    Implicit(NewmarkOptions),
    /// Fixed-step RK4.
    Rk4(Rk4Options),
    /// Adaptive DOPRI5.
    Dopri(DopriOptions),
}

impl Integrator {
    /// The settings every method shares.
    pub fn run(&self) -> &RunSettings {
        match self {
            Integrator::Implicit(o) => &o.run,
            Integrator::Rk4(o) => &o.run,
            Integrator::Dopri(o) => &o.run,
        }
    }

    /// [`Integrator::run`], mutable.
    pub fn run_mut(&mut self) -> &mut RunSettings {
        match self {
            Integrator::Implicit(o) => &mut o.run,
            Integrator::Rk4(o) => &mut o.run,
            Integrator::Dopri(o) => &mut o.run,
        }
    }
}
