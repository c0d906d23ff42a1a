//! Butcher tableaux of the explicit methods, as data.
//!
//! A method is its stage nodes c, its coupling rows a (stored with their
//! zeros: the engine skips them), how the solution is formed, and for an
//! embedded pair the error weights and dense-output coefficients. The
//! numbers are the methods' published ones: classic RK4 (Kutta 1901) and
//! Dormand & Prince (1980) 5(4) with Shampine's dense output (Hairer,
//! Nørsett & Wanner, *Solving ODEs I*, §II.5–II.6, Table 5.2).

/// How a step's solution is formed from the stages k_l.
#[derive(Debug)]
pub(crate) enum Solution {
    /// y + (h/divisor)·Σ w_l k_l, the weights as small integers (RK4's
    /// 1, 2, 2, 1 over 6): the classic formula's own rounding.
    Weighted {
        /// Common divisor of the weights.
        divisor: f64,
        /// Integer-valued weights, one per stage.
        weights: &'static [f64],
    },
    /// The last stage is evaluated at the solution (first same as last:
    /// its state is the step's end and its slope the next step's first
    /// stage); b is the last row of a.
    Fsal,
}

/// An explicit Runge–Kutta method.
#[derive(Debug)]
pub(crate) struct Tableau {
    /// Name, for messages.
    pub name: &'static str,
    /// Stage nodes c_s.
    pub c: &'static [f64],
    /// Coupling rows a_s (row s has s entries).
    pub a: &'static [&'static [f64]],
    /// How the solution is formed.
    pub solution: Solution,
    /// Error weights e_l = b_l − b̂_l of an embedded pair.
    pub error: Option<&'static [f64]>,
    /// Dense-output coefficients d_l of the continuous extension.
    pub dense: Option<&'static [f64]>,
    /// Whether a stage's sum Σ_l a_sl k_l starts from 0 (0 + a_s0 k_0 + …,
    /// as Hairer's DOPRI5 code forms it) or from its first term (the
    /// classic RK4 formula's u + (a h) k): the two differ only in the sign
    /// of an exact zero, which the methods keep as they always computed it.
    pub sum_from_zero: bool,
}

impl Tableau {
    /// Number of stages.
    pub const fn stages(&self) -> usize {
        self.c.len()
    }
}

/// A method given by its tableau as a type: the engine is compiled per
/// method, so that the coefficients are constants there — the zero
/// couplings drop out, and RK4's stages are unrolled
/// (`Explicit::stages`; DOPRI5's stay a loop, its code kept small).
pub(crate) trait Butcher: 'static {
    /// The method's tableau.
    const TAB: &'static Tableau;
}

/// Classic RK4, [`RK4`].
pub(crate) struct Rk4;
impl Butcher for Rk4 {
    const TAB: &'static Tableau = &RK4;
}

/// Dormand–Prince 5(4), [`DOPRI5`].
pub(crate) struct Dopri5;
impl Butcher for Dopri5 {
    const TAB: &'static Tableau = &DOPRI5;
}

/// Classic fourth-order Runge–Kutta.
pub(crate) const RK4: Tableau = Tableau {
    name: "rk4",
    c: &[0.0, 0.5, 0.5, 1.0],
    a: &[&[], &[0.5], &[0.0, 0.5], &[0.0, 0.0, 1.0]],
    solution: Solution::Weighted {
        divisor: 6.0,
        weights: &[1.0, 2.0, 2.0, 1.0],
    },
    error: None,
    dense: None,
    sum_from_zero: false,
};

/// Dormand–Prince 5(4), first same as last, with its 4th-order continuous
/// extension.
pub(crate) const DOPRI5: Tableau = Tableau {
    name: "dopri5",
    c: &[0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0],
    a: &[
        &[],
        &[0.2],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ],
    solution: Solution::Fsal,
    error: Some(&[
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ]),
    dense: Some(&[
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ]),
    sum_from_zero: true,
};
