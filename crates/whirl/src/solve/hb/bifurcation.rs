//! The bifurcations a branch meets, told from its Floquet multipliers
//! between two points: folds and branch points (a real multiplier
//! through +1), period doubling (through −1), Neimark–Sacker (a complex
//! pair through the unit circle). The continuation locates them.

use super::stability::UNIT_TOL;
use crate::linalg::C64;
use serde::Serialize;

/// The kind of a bifurcation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BifurcationKind {
    /// Turning point (saddle-node): a real multiplier through +1, dλ/ds = 0.
    Fold,
    /// A real multiplier through +1 without a fold: branches cross.
    BranchPoint,
    /// A real multiplier through −1: a period-2ν orbit is born.
    PeriodDoubling,
    /// A complex pair leaves (or enters) the unit circle: quasi-periodic motion.
    NeimarkSacker,
    /// The stability changes between two points but no multiplier passes
    /// through the unit circle on the way: they jump across it where the
    /// orbit's smoothness breaks (a contact starting to touch at one
    /// instant of the period — grazing — or a support reaching its stop).
    /// Located where the jump is, reported with the multiplier there.
    NonSmooth,
}

/// How far from its crossing value (+1, −1, or the unit circle) the
/// located critical multiplier of a smooth bifurcation may be: beyond it
/// the change is [`BifurcationKind::NonSmooth`]. The regula falsi brings a
/// smooth crossing within ~1e-8; a multiplier jumping across stays O(1)
/// away (0.37 at the Jeffcott ring's grazing).
pub const SMOOTH_TOL: f64 = 1e-2;

/// The distance of `mu` from where `kind`'s critical multiplier crosses.
pub fn miss(mu: C64, kind: BifurcationKind) -> f64 {
    match kind {
        BifurcationKind::Fold | BifurcationKind::BranchPoint => (mu - 1.0).norm(),
        BifurcationKind::PeriodDoubling => (mu + 1.0).norm(),
        BifurcationKind::NeimarkSacker => (mu.norm() - 1.0).abs(),
        BifurcationKind::NonSmooth => 0.0,
    }
}

impl BifurcationKind {
    /// The name used in outputs: fold, branch_point, period_doubling,
    /// neimark_sacker, non_smooth.
    pub fn as_str(self) -> &'static str {
        match self {
            BifurcationKind::Fold => "fold",
            BifurcationKind::BranchPoint => "branch_point",
            BifurcationKind::PeriodDoubling => "period_doubling",
            BifurcationKind::NeimarkSacker => "neimark_sacker",
            BifurcationKind::NonSmooth => "non_smooth",
        }
    }
}

/// A located bifurcation.
#[derive(Debug, Clone, Serialize)]
pub struct Bifurcation {
    /// Kind.
    pub kind: BifurcationKind,
    /// λ at the located point, rad/s.
    pub lambda: f64,
    /// Between branch points `after` and `after + 1`.
    pub after: usize,
    /// The critical multiplier at the located point (re, im).
    pub multiplier: (f64, f64),
    /// The located point's coefficients at the nonlinear DOFs.
    #[serde(skip)]
    pub z: Vec<f64>,
}

/// Which kind of multiplier left or entered the unit circle from `a` to `b`
/// (None: the count outside did not change). A real one through +1 is
/// reported as a branch point (the caller tells a fold by dλ/ds).
pub fn crossing(a: &[C64], b: &[C64]) -> Option<BifurcationKind> {
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let outside = |m: &[C64], f: &dyn Fn(&C64) -> bool| {
        m.iter()
            .filter(|x| x.norm() > 1.0 + UNIT_TOL && f(x))
            .count()
    };
    let real_pos = |x: &C64| is_real(x) && x.re > 0.0;
    let real_neg = |x: &C64| is_real(x) && x.re < 0.0;
    let complex = |x: &C64| !is_real(x);
    if outside(a, &real_neg) != outside(b, &real_neg) {
        Some(BifurcationKind::PeriodDoubling)
    } else if outside(a, &complex) != outside(b, &complex) {
        Some(BifurcationKind::NeimarkSacker)
    } else if outside(a, &real_pos) != outside(b, &real_pos) {
        Some(BifurcationKind::BranchPoint)
    } else {
        None
    }
}

fn is_real(x: &C64) -> bool {
    x.im.abs() <= 1e-7 * x.norm().max(1e-300)
}

/// The critical multiplier of `kind`: the one nearest +1 (fold, branch
/// point), nearest −1 (period doubling), the complex one nearest the unit
/// circle (Neimark–Sacker).
pub fn critical(mults: &[C64], kind: BifurcationKind) -> C64 {
    let near = |target: f64| {
        mults
            .iter()
            .min_by(|a, b| (**a - target).norm().total_cmp(&(**b - target).norm()))
            .copied()
    };
    match kind {
        BifurcationKind::Fold | BifurcationKind::BranchPoint | BifurcationKind::NonSmooth => {
            near(1.0)
        }
        BifurcationKind::PeriodDoubling => near(-1.0),
        BifurcationKind::NeimarkSacker => mults
            .iter()
            .filter(|x| !is_real(x))
            .min_by(|a, b| (a.norm() - 1.0).abs().total_cmp(&(b.norm() - 1.0).abs()))
            .copied(),
    }
    .unwrap_or(C64::new(f64::NAN, f64::NAN))
}
