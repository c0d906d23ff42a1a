//! The implicit generalized-α family (Newmark, HHT-α, generalized-α; see
//! [`super::newmark`]) with a non-ideal drive (issue 8): the spin angle φ,
//! the drive's `spin` DOF s, is an unknown of the Newton iteration like any
//! other DOF, so φ and φ̇ come from the iterate, not from a speed profile.
//!
//! Each step solves, for u = u_{n+1} (v, a from the Newmark updates,
//! ∂v/∂u = γ/(βh), ∂a/∂u = 1/(βh²)),
//!
//! R(u) = (1−αm)(M a + M_e(u) a) + αm(M a_n + M_e(u_n) a_n)
//!        + (1−αf) h(u, v, t_{n+1}) + αf h(u_n, v_n, t_n) = 0,
//! h = C v + φ̇ G v + (K − φ̇² K_Ω²) u − f(t) − f_nl(u, v),
//!
//! with φ = u_s, φ̇ = v_s, f_nl the force elements (the drive's motor, load
//! and viscous torques and unbalance forces, the contacts' friction torque
//! on the spin) and M_e the elements' state-dependent mass (the unbalance's
//! coupling −m e r sin(rφ + β) …, which turns with φ). Its exact Jacobian is
//!
//! J = A(φ̇) + W E_Nᵀ,  A(φ̇) = (1−αm)/(βh²) M + (1−αf)(γ/(βh)(C + φ̇G) + K − φ̇²K_Ω²),
//!
//! the banded pencil at the iterate's speed, plus columns on the small set N
//! of the elements' DOFs (which holds s): −(1−αf)(∂f_nl/∂q + γ/(βh) ∂f_nl/∂q̇),
//! (1−αm)(M_e/(βh²) + ∂(M_e a)/∂q), and in the spin column the derivative
//! of the gyroscopic and spin-softening terms in φ̇,
//! (1−αf) γ/(βh) (G v − 2φ̇ K_Ω² u) (a dense column). A Newton correction is
//! then the Woodbury solve δ = −(y − Z(I + E_Nᵀ Z)⁻¹ E_Nᵀ y), y = A⁻¹R,
//! Z = A⁻¹W: one banded factorisation and |N| + 1 banded solves.
//!
//! Cost: A changes with φ̇, which changes every iteration, so A is
//! refactorised per Newton iteration (models without a drive keep the
//! factor-once fast path of [`super::newmark`]: this path is only taken
//! with a drive). Work vectors are allocated before the step loop. A small
//! model (n ≤ [`DENSE_MAX`] DOFs: the lumped rigs, paper 004's has 5) skips
//! the band and the Woodbury identity: J = A(φ̇) + W E_Nᵀ is filled as one
//! dense n×n matrix from dense copies of M, C, G, K, K_Ω² and factored by
//! partial pivoting — the same matrix, so the same Newton iterates to
//! round-off, at a fraction of the cost (at n = 5 the band's bookkeeping
//! and the |N| + 1 solves cost several times the 5×5 elimination).
//!
//! Newton starts from the Newmark update with the acceleration extrapolated
//! from the last two steps and stops when the correction, or from the
//! second iteration on the geometric tail θ/(1 − θ)·|δ| of the corrections
//! (θ = |δ_k|/|δ_(k−1)| < 1/2), is within `newton_tol`. When plain Newton
//! does not converge in `max_newton` iterations (or meets a singular
//! matrix), the step is solved again from the same predictor (up to
//! 3 × `max_newton` iterations) with a backtracking line search
//! (`crate::solve::newton`) on ‖W R‖, W the inverse diagonal of A(0)
//! (so W R is a displacement-like correction,
//! comparable between the lateral rows in N and the spin row in N·m); after
//! a shortened step the tail test restarts from the plain one. This is what
//! paper 004's dry guide with tanh friction at v_s = 1 mm/s needs where the
//! sliding speed crosses zero (issue 22, item 13); runs whose plain Newton
//! converges are unchanged to the bit.
//!
//! Energy: for Newmark (αm = αf = 0) the step identity of [`super::newmark`]
//! holds with the inertia −M_e a and the motor, load and friction torques
//! booked as element work (the motor's work enters there), the gyroscopic
//! (φ̇Gv)‾ and the spin softening off the reference speed as circulatory
//! work, so the balance closes to round-off and the Newton tolerance. The
//! element term is booked element by element, each on its own
//! ½((f − M_e a)_n + (f − M_e a)_(n+1)) against v̄ (the motor's work, each
//! contact's), and the balance takes their sum.

use super::newmark::{keff_coefficients, singular};
use super::stepper::{Clock, Observed, Snapshot, StateView, StepOutcome, Stepper, Totals};
use super::Elements;
use super::{bad_dof_spin, diagnose, displacement_stop, EnergyBalance, Method};
use crate::forces::{ElementScratch, ForceElement};
use crate::linalg::banded::Pencil;
use crate::linalg::dense::dense_solve;
use crate::linalg::{BandedLayout, BandedLu};
use crate::solve::newton::{LineSearch, Trial, SEARCH_ITERATIONS};
use crate::solve::problem::{Loads, NewmarkOptions};
use crate::system::System;
use crate::SolveError;

/// Coefficients of the Jacobian's element columns: ∂f/∂q, ∂f/∂q̇, M_e,
/// ∂(M_e a)/∂q.
#[derive(Clone, Copy)]
struct Weights {
    q: f64,
    v: f64,
    m: f64,
    mj: f64,
}

/// An element's local M_e, ∂(M_e a)/∂q and a.
type MassBuffers = (Vec<f64>, Vec<f64>, Vec<f64>);

/// The small set N, the element buffers and the Woodbury work.
struct Drive {
    n: usize,
    /// Global DOFs of N (sorted) and, per element, the positions of its
    /// local DOFs in N.
    set: Vec<usize>,
    map: Vec<Vec<usize>>,
    /// Position of the spin DOF in N.
    js: usize,
    el: ElementScratch,
    /// Per element with a varying mass: local M_e, ∂(M_e a)/∂q and a.
    mass: Vec<Option<MassBuffers>>,
    /// Element forces and the inertia M_e a, global order.
    fnl: Vec<f64>,
    me: Vec<f64>,
    /// Per element, its local f − M_e a (what its work is booked on).
    load: Vec<Vec<f64>>,
    /// W, then Z = A⁻¹W (n×|N|, column j at j·n).
    w: Vec<f64>,
    /// I + E_NᵀZ and its right side.
    b: Vec<f64>,
    xi: Vec<f64>,
    /// Solver-order scratch.
    s: Vec<f64>,
}

impl Drive {
    fn new(elements: &Elements, n: usize, spin: usize) -> Drive {
        let (set, map) = super::dof_set(elements, Some(spin));
        let m = set.len();
        let js = set.binary_search(&spin).expect("collected above");
        let mass = elements
            .iter()
            .map(|e| {
                let k = e.dofs().len();
                e.has_mass()
                    .then(|| (vec![0.0; k * k], vec![0.0; k * k], vec![0.0; k]))
            })
            .collect();
        Drive {
            n,
            set,
            map,
            js,
            el: ElementScratch::new(elements),
            mass,
            fnl: vec![0.0; n],
            me: vec![0.0; n],
            load: elements.iter().map(|e| vec![0.0; e.dofs().len()]).collect(),
            w: vec![0.0; n * m],
            b: vec![0.0; m * m],
            xi: vec![0.0; m],
            s: vec![0.0; n],
        }
    }

    /// Element forces (into `fnl`) and the inertia M_e a (into `me`) at
    /// (u, v, a), spin from the spin DOF; with `weights`, also the element
    /// columns of the Jacobian into `w` (zeroed first).
    #[allow(clippy::too_many_arguments)]
    fn forces(
        &mut self,
        elements: &Elements,
        t: f64,
        spin: usize,
        u: &[f64],
        v: &[f64],
        a: &[f64],
        weights: Option<Weights>,
    ) {
        let n = self.n;
        let (phi, om) = (u[spin], v[spin]);
        self.fnl.iter_mut().for_each(|x| *x = 0.0);
        self.me.iter_mut().for_each(|x| *x = 0.0);
        if weights.is_some() {
            self.w.iter_mut().for_each(|x| *x = 0.0);
        }
        for (e, el) in elements.iter().enumerate() {
            let dofs = el.dofs();
            let k = dofs.len();
            for (l, &d) in dofs.iter().enumerate() {
                self.el.q[e][l] = u[d];
                self.el.v[e][l] = v[d];
            }
            match weights {
                Some(_) => self.el.eval(e, el.as_ref(), t, phi, om),
                None => self.el.eval_force(e, el.as_ref(), t, phi, om),
            }
            for (l, &d) in dofs.iter().enumerate() {
                self.fnl[d] += self.el.f[e][l];
                self.load[e][l] = self.el.f[e][l];
            }
            let map = &self.map[e];
            if let Some(c) = weights {
                for (r, &dr) in dofs.iter().enumerate() {
                    for (l, &j) in map.iter().enumerate() {
                        self.w[j * n + dr] -=
                            c.q * self.el.dfdq[e][r * k + l] + c.v * self.el.dfdv[e][r * k + l];
                    }
                }
            }
            if let Some((lm, lj, la)) = self.mass[e].as_mut() {
                lm.iter_mut().for_each(|x| *x = 0.0);
                lj.iter_mut().for_each(|x| *x = 0.0);
                for (x, &d) in la.iter_mut().zip(dofs) {
                    *x = a[d];
                }
                let s = self.el.state(e, t, phi, om);
                el.mass(&s, lm);
                if weights.is_some_and(|c| c.mj != 0.0) {
                    el.mass_jacobian(&s, la, lj);
                }
                for (r, &dr) in dofs.iter().enumerate() {
                    let inertia = (0..k).map(|l| lm[r * k + l] * la[l]).sum::<f64>();
                    self.me[dr] += inertia;
                    self.load[e][r] -= inertia;
                    if let Some(c) = weights {
                        for (l, &j) in map.iter().enumerate() {
                            self.w[j * n + dr] += c.m * lm[r * k + l] + c.mj * lj[r * k + l];
                        }
                    }
                }
            }
        }
    }

    /// Solve (A + W E_Nᵀ) x = y in place (A factored in `lu`, W in `self.w`,
    /// overwritten by A⁻¹W); false if I + E_NᵀA⁻¹W is singular.
    fn woodbury(&mut self, lu: &BandedLu<f64>, lay: &BandedLayout, y: &mut [f64]) -> bool {
        let (n, m) = (self.n, self.set.len());
        let solve = |x: &mut [f64], s: &mut [f64]| {
            lay.to_solver(x, s);
            lu.solve_in_place(s);
            lay.from_solver(s, x);
        };
        solve(y, &mut self.s);
        for j in 0..m {
            let col = &mut self.w[j * n..(j + 1) * n];
            if col.iter().any(|&x| x != 0.0) {
                solve(col, &mut self.s);
            }
        }
        for (r, &dr) in self.set.iter().enumerate() {
            for c in 0..m {
                self.b[r * m + c] = self.w[c * n + dr] + if r == c { 1.0 } else { 0.0 };
            }
            self.xi[r] = y[dr];
        }
        if !dense_solve(&mut self.b, &mut self.xi, m) {
            return false;
        }
        for (j, &x) in self.xi.iter().enumerate() {
            if x != 0.0 {
                for (yi, zi) in y.iter_mut().zip(&self.w[j * n..(j + 1) * n]) {
                    *yi -= zi * x;
                }
            }
        }
        true
    }
}

/// Largest model (DOFs) whose Newton matrix is filled and factored dense.
/// The elimination costs n³/3 against the band's ~n·b² plus |N| + 1 solves
/// and its fill and permutation passes; at 24 DOFs the dense factor is
/// ~4.6e3 multiply–adds, still below the band's overhead for the lumped
/// models that use it, and FE rotors (hundreds of DOFs) keep the band.
pub(super) const DENSE_MAX: usize = 24;

/// The Newton matrix of a small model as one dense row-major n×n matrix:
/// M, C, G, K, K_Ω² dense (filled once), J = Σ c_k X_k + W E_Nᵀ per iteration.
struct DenseJacobian {
    n: usize,
    mats: [Vec<f64>; 5],
    j: Vec<f64>,
}

impl DenseJacobian {
    fn new(sys: &System) -> DenseJacobian {
        let n = sys.n();
        let mats = [&sys.m, &sys.c, &sys.g, &sys.k, &sys.k2].map(|a| super::dense_of(a, n));
        let j = vec![0.0; n * n];
        DenseJacobian { n, mats, j }
    }

    /// Solve (Σ c_k X_k + W E_Nᵀ) x = y in place (W in `dr.w`, untouched);
    /// false if the matrix is singular.
    fn solve(&mut self, c: &[f64; 5], dr: &Drive, y: &mut [f64]) -> bool {
        let n = self.n;
        let [m, cm, g, k, k2] = &self.mats;
        for (i, x) in self.j.iter_mut().enumerate() {
            *x = c[0] * m[i] + c[1] * cm[i] + c[2] * g[i] + c[3] * k[i] + c[4] * k2[i];
        }
        for (jn, &col) in dr.set.iter().enumerate() {
            for (r, &w) in dr.w[jn * n..(jn + 1) * n].iter().enumerate() {
                self.j[r * n + col] += w;
            }
        }
        dense_solve(&mut self.j, y, n)
    }
}

/// The scheme's constants: (αm, αf) and the Newmark update coefficients
/// a0 = 1/(βh²), a1 = γ/(βh), a2 = 1/(βh), a3 = 1/(2β) − 1, a4 = γ/β − 1,
/// a5 = h(γ/(2β) − 1).
#[derive(Clone, Copy)]
struct Scheme {
    am: f64,
    af: f64,
    a: [f64; 6],
}

impl Scheme {
    /// v, a at u_{n+1} = `u1` from the previous (u, v, a).
    fn kinematics(
        &self,
        u1: &[f64],
        (u, v, acc): (&[f64], &[f64], &[f64]),
        v1: &mut [f64],
        a1: &mut [f64],
    ) {
        let [a0, c1, a2, a3, a4, a5] = self.a;
        for i in 0..u1.len() {
            let du = u1[i] - u[i];
            v1[i] = c1 * du - a4 * v[i] - a5 * acc[i];
            a1[i] = a0 * du - a2 * v[i] - a3 * acc[i];
        }
    }

    /// Coefficients of [M, C, G, K, K_Ω²] in the banded part A(φ̇) of the Jacobian.
    fn pencil(&self, w: f64) -> [f64; 5] {
        keff_coefficients((self.am, self.af, self.a[0], self.a[1]), w)
    }

    /// Weights of the element columns of the Jacobian.
    fn weights(&self) -> Weights {
        Weights {
            q: 1.0 - self.af,
            v: (1.0 - self.af) * self.a[1],
            m: (1.0 - self.am) * self.a[0],
            mj: 1.0 - self.am,
        }
    }
}

/// The residual R(u1) of a step into `r` (v1, acc1: the Newmark updates;
/// hv: scratch), with the forces of the state left in `dr`; with `jac`,
/// also the Jacobian's columns on N into `dr.w` (element terms, the mass
/// coupling and the spin column of −φ̇Gq̇ and −φ̇²K_Ω²q), which with the
/// pencil at [`Scheme::pencil`]`(v1[spin])` make the exact Jacobian.
#[allow(clippy::too_many_arguments)]
fn residual(
    sys: &System,
    sc: &Scheme,
    dr: &mut Drive,
    elements: &Elements,
    (t, spin): (f64, usize),
    u1: &[f64],
    prev: (&[f64], &[f64], &[f64]),
    (f1, hist): (&[f64], &[f64]),
    jac: bool,
    (v1, acc1, hv, r): (&mut [f64], &mut [f64], &mut [f64], &mut [f64]),
) {
    let n = u1.len();
    let (am, af, a1) = (sc.am, sc.af, sc.a[1]);
    sc.kinematics(u1, prev, v1, acc1);
    let w1 = v1[spin];
    dr.forces(elements, t, spin, u1, v1, acc1, jac.then(|| sc.weights()));
    // R = (1−αm)(M a + M_e a) + (1−αf) h + history
    balance(sys, u1, v1, w1, f1, &dr.fnl, hv);
    for i in 0..n {
        r[i] = (1.0 - am) * dr.me[i] + (1.0 - af) * hv[i] + hist[i];
    }
    sys.m.matvec_add(1.0 - am, acc1, r);
    if jac {
        // the spin column of the gyroscopic and spin-softening terms
        let col = &mut dr.w[dr.js * n..(dr.js + 1) * n];
        sys.g.matvec_add((1.0 - af) * a1, v1, col);
        if sys.has_spin_softening() {
            sys.k2.matvec_add(-2.0 * (1.0 - af) * a1 * w1, u1, col);
        }
    }
}

/// The line search's residual weights: 1/|A_ii| of the Jacobian's linear
/// part at zero speed, A = (1−αm)a0 M + (1−αf)(a1 C + K); a row with no
/// diagonal (none in a physical model) takes the largest weight's scale.
fn residual_weights(sys: &System, sc: &Scheme) -> Vec<f64> {
    let n = sys.n();
    let mut d = vec![0.0; n];
    let terms = [
        (&sys.m, (1.0 - sc.am) * sc.a[0]),
        (&sys.c, (1.0 - sc.af) * sc.a[1]),
        (&sys.k, 1.0 - sc.af),
    ];
    for (mat, c) in terms {
        for &(i, j, x) in &mat.entries {
            if i == j {
                d[i] += c * x;
            }
        }
    }
    let big = d.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    d.iter()
        .map(|&x| {
            if x.abs() > 1e-12 * big {
                1.0 / x.abs()
            } else if big > 0.0 {
                1.0 / big
            } else {
                1.0
            }
        })
        .collect()
}

/// Commit element `e`'s history at an accepted state through its scratch buffers.
fn commit(
    el: &mut dyn ForceElement,
    e: usize,
    sc: &mut ElementScratch,
    t: f64,
    u: &[f64],
    v: &[f64],
    (phi, w): (f64, f64),
) {
    for (l, &d) in el.dofs().iter().enumerate() {
        sc.q[e][l] = u[d];
        sc.v[e][l] = v[d];
    }
    el.commit(&sc.state(e, t, phi, w));
}

/// h = C v + φ̇ G v + (K − φ̇²K_Ω²) u − f − f_nl into `out`.
fn balance(sys: &System, u: &[f64], v: &[f64], w: f64, f: &[f64], fnl: &[f64], out: &mut [f64]) {
    for ((o, a), b) in out.iter_mut().zip(f).zip(fnl) {
        *o = -a - b;
    }
    sys.c.matvec_add(1.0, v, out);
    sys.g.matvec_add(w, v, out);
    sys.k.matvec_add(1.0, u, out);
    sys.k2.matvec_add(-w * w, u, out);
}

/// The previous step's share of the residual, αm(M a + M_e a) + αf h.
fn history(
    sys: &System,
    (am, af): (f64, f64),
    acc: &[f64],
    me: &[f64],
    hv: &[f64],
    out: &mut [f64],
) {
    for ((o, m), h) in out.iter_mut().zip(me).zip(hv) {
        *o = am * m + af * h;
    }
    sys.m.matvec_add(am, acc, out);
}

/// The implicit methods with a non-ideal drive on DOF `spin`, as a
/// [`Stepper`] (global DOF order throughout).
pub(super) struct NewmarkDrive<'a> {
    sys: &'a System,
    opts: &'a NewmarkOptions,
    loads: &'a Loads,
    spin: usize,
    sc: Scheme,
    beta: f64,
    pencil: Pencil,
    keff: BandedLu<f64>,
    w_ref: f64,
    k_sym: crate::linalg::Sparse,
    k_skew: crate::linalg::Sparse,
    soft: bool,
    dr: Drive,
    dense: Option<DenseJacobian>,
    /// State (u, v, a) and the pending step's (u1, v1, acc1 in `m`, f1).
    u: Vec<f64>,
    v: Vec<f64>,
    acc: Vec<f64>,
    u1: Vec<f64>,
    v1: Vec<f64>,
    f1: Vec<f64>,
    hv: Vec<f64>,
    r: Vec<f64>,
    work: Vec<f64>,
    ubar: Vec<f64>,
    /// The line search's last accepted iterate and correction, the
    /// predictor, and its residual weights W = diag(A)⁻¹.
    u_acc: Vec<f64>,
    dlt: Vec<f64>,
    u_pred: Vec<f64>,
    wt: Vec<f64>,
    /// What a snapshot saves besides u, v, a.
    m: Memory,
}

/// The drive path's evolving state besides u, v, a (what a snapshot
/// saves).
#[derive(Clone)]
struct Memory {
    n: usize,
    /// Steps taken, the start time and the step.
    clock: Clock,
    /// The previous step's acceleration (the predictor's extrapolation;
    /// the pending step's while it is computed), the load, and the
    /// residual's history.
    acc1: Vec<f64>,
    f: Vec<f64>,
    hist: Vec<f64>,
    /// Per element, the previous step's f − M_e a (its work is booked on it).
    load: Vec<Vec<f64>>,
    el_work: Vec<f64>,
    works: [f64; 4],
    /// The counters: factorisations, Newton iterations, line searches.
    totals: Totals,
    e0: (f64, f64),
}

impl<'a> NewmarkDrive<'a> {
    /// Set up the run from (u0, v0) at time `t0` (zeros when `None`); the
    /// Newton matrix is dense up to `dense_max` DOFs ([`DENSE_MAX`]; the
    /// tests compare both paths on one model).
    pub(super) fn new(
        sys: &'a System,
        opts: &'a NewmarkOptions,
        loads: &'a Loads,
        elements: &mut Elements,
        (t0, initial): super::stepper::Start<'_>,
        (spin, dense_max): (usize, usize),
    ) -> Result<Self, SolveError> {
        let n = sys.n();
        let h = opts.dt;
        let (am, af, beta, gamma) = super::newmark::parameters(opts)?;
        if spin >= n {
            return Err(SolveError::Argument {
                name: "spin_dof".into(),
                reason: format!("DOF {spin} out of range ({n} DOFs)"),
            });
        }
        if let Some(e) = elements.iter().find(|e| e.has_multipliers()) {
            return Err(SolveError::Argument {
                name: e.name().into(),
                reason: "rigid (augmented Lagrangian) contacts are not supported with a non-ideal drive on the implicit methods: use a penalty or Hertz law, or dopri5".into(),
            });
        }
        let sc = Scheme {
            am,
            af,
            a: crate::solve::problem::coefficients(beta, gamma, h),
        };
        let pencil = Pencil::new(&[&sys.m, &sys.c, &sys.g, &sys.k, &sys.k2], &[]);
        let lay = &pencil.layout;
        let keff = BandedLu::<f64>::new(lay);
        let mut mlu = BandedLu::<f64>::new(lay);
        pencil.fill(&mut mlu, &[1.0, 0.0, 0.0, 0.0, 0.0]);
        mlu.factor()
            .map_err(|p| singular("mass matrix", sys, lay, p.row))?;

        // potential and circulatory split at the reference speed, as the
        // explicit integrators book it
        let w_ref = opts.run.speed.omega(0.0);
        let k_ref = sys.k_at(w_ref);
        let (k_sym, k_skew) = k_ref.sym_skew();
        let soft = sys.has_spin_softening();
        let mut dr = Drive::new(elements, n, spin);
        let dense = (n <= dense_max).then(|| DenseJacobian::new(sys));

        // initial acceleration: (M + M_e(u0)) a0 = f + f_nl − h-terms
        let (u, v) = super::initial_state(n, initial)?;
        let mut acc = vec![0.0; n];
        let mut f = vec![0.0; n];
        let mut hv = vec![0.0; n];
        loads.eval(t0, u[spin], v[spin], 0.0, &mut f);
        let mass_only = Weights {
            q: 0.0,
            v: 0.0,
            m: 1.0,
            mj: 0.0,
        };
        dr.forces(elements, t0, spin, &u, &v, &acc, Some(mass_only));
        balance(sys, &u, &v, v[spin], &f, &dr.fnl, &mut hv);
        for (a, x) in acc.iter_mut().zip(&hv) {
            *a = -x;
        }
        if !dr.woodbury(&mlu, lay, &mut acc) {
            return Err(SolveError::Singular {
                what: "mass matrix with the drive's coupling".into(),
                hint: "M + M_e is singular".into(),
            });
        }
        dr.forces(elements, t0, spin, &u, &v, &acc, None);
        // the element term of the balance, element by element (the motor's,
        // each contact's): h Σ v̄ᵀ(½(f − M_e a)_n + ½(f − M_e a)_(n+1)) on each
        // element's DOFs, the previous step's f − M_e a kept in `load`
        let load = dr.load.clone();
        let e0 = super::energies(&sys.m, &k_sym, &u, &v, &mut hv);
        balance(sys, &u, &v, v[spin], &f, &dr.fnl, &mut hv);
        let mut hist = vec![0.0; n];
        history(sys, (am, af), &acc, &dr.me, &hv, &mut hist);
        for (e, el) in elements.iter_mut().enumerate() {
            commit(el.as_mut(), e, &mut dr.el, t0, &u, &v, (u[spin], v[spin]));
        }
        let wt = residual_weights(sys, &sc);
        Ok(NewmarkDrive {
            sys,
            opts,
            loads,
            spin,
            sc,
            beta,
            pencil,
            keff,
            w_ref,
            k_sym,
            k_skew,
            soft,
            dr,
            dense,
            u,
            v,
            acc,
            u1: vec![0.0; n],
            v1: vec![0.0; n],
            f1: vec![0.0; n],
            hv,
            r: vec![0.0; n],
            work: vec![0.0; n],
            ubar: vec![0.0; n],
            u_acc: vec![0.0; n],
            dlt: vec![0.0; n],
            u_pred: vec![0.0; n],
            wt,
            m: Memory {
                n,
                clock: Clock::new(h, t0),
                acc1: vec![0.0; n],
                f,
                hist,
                load,
                el_work: vec![0.0; elements.len()],
                works: [0.0; 4],
                totals: Totals {
                    factorizations: 1,
                    ..Totals::default()
                },
                e0,
            },
        })
    }

    /// The predictor of step k at time t: the Newmark displacement update
    /// with the acceleration extrapolated from the last two steps, and the
    /// loads at t.
    fn predict(&mut self, k: usize, t: f64) {
        let (n, h, beta, spin) = (self.sys.n(), self.m.clock.h, self.beta, self.spin);
        let (u, v, acc, acc1, u1) = (&self.u, &self.v, &self.acc, &self.m.acc1, &mut self.u1);
        // predictor: the Newmark displacement update with the acceleration
        // extrapolated linearly from the last two steps (acc1 still holds
        // the previous step's; constant on the first step): one Newton
        // iteration fewer than a constant acceleration on smooth motion
        for i in 0..n {
            let a_next = if k > 1 {
                2.0 * acc[i] - acc1[i]
            } else {
                acc[i]
            };
            u1[i] = u[i] + h * v[i] + h * h * ((0.5 - beta) * acc[i] + beta * a_next);
        }
        // with a drive the loads hold no unbalance (it moved into the
        // drive element), so they do not depend on the spin
        self.loads
            .eval(t, u1[spin], v[spin] + h * acc[spin], 0.0, &mut self.f1);
    }

    /// Newton with the drive's spin from the predictor in `u1` (the line
    /// search when plain Newton fails): Ok(iterations, whether the line
    /// search ran, its backtracks), or the outcome of a failed step.
    #[allow(clippy::type_complexity)]
    fn newton(
        &mut self,
        elements: &mut Elements,
        t: f64,
    ) -> Result<Result<(usize, bool, usize), StepOutcome>, SolveError> {
        let NewmarkDrive {
            sys,
            opts,
            spin,
            sc,
            pencil,
            keff,
            dr,
            dense,
            u,
            v,
            acc,
            u1,
            v1,
            f1,
            hv,
            r,
            u_acc,
            dlt,
            u_pred,
            wt,
            m:
                Memory {
                    clock,
                    totals,
                    acc1,
                    hist,
                    ..
                },
            ..
        } = self;
        let h = &clock.h;
        let (sys, opts, spin, sc, h) = (*sys, *opts, *spin, *sc, *h);
        let n = sys.n();
        let (u, v, acc) = (&**u, &**v, &**acc);
        let mut it = 0;
        // the last iteration's corrections (lateral, spin), for the rate θ
        let mut last = (f64::INFINITY, f64::INFINITY);
        // plain Newton first (every run that converged before this line
        // search existed is unchanged to the bit); when it fails — the
        // iteration limit, or a singular matrix — the step restarts from
        // the predictor with the line search (`search`)
        let mut ls = LineSearch::new();
        let (mut search, mut restart, mut plain_its) = (false, false, 0usize);
        u_pred.copy_from_slice(u1);
        loop {
            it += 1;
            if (it > opts.max_newton || restart) && !search {
                search = true;
                restart = false;
                plain_its = it - 1;
                it = 1;
                u1.copy_from_slice(u_pred);
                last = (f64::INFINITY, f64::INFINITY);
            }
            if it > SEARCH_ITERATIONS * opts.max_newton {
                let what = format!(
                    "Newton with the drive's spin did not converge in {} iterations, nor in \
                     {} with the line search ({} backtracks, weighted residual {:.3e} m)",
                    opts.max_newton,
                    SEARCH_ITERATIONS * opts.max_newton,
                    ls.backtracks,
                    ls.accepted_norm()
                );
                return Ok(Err(failed(sys, elements, (h, t), &what)));
            }
            // globalisation (crate::solve::newton): the full correction
            // when it lowers the weighted residual ‖W R‖, W = diag(A)⁻¹
            // (displacement units), else backtrack along it from the last
            // accepted iterate
            let mut damped = false;
            loop {
                let prev = (u, v, acc);
                let out = (&mut **v1, &mut **acc1, &mut **hv, &mut **r);
                residual(
                    sys,
                    &sc,
                    dr,
                    elements,
                    (t, spin),
                    u1,
                    prev,
                    (f1, hist),
                    true,
                    out,
                );
                if !search {
                    break;
                }
                match ls.check(weighted_norm(r, wt)) {
                    Trial::Accept => break,
                    Trial::Retry(lambda) => {
                        damped = true;
                        for i in 0..n {
                            u1[i] = u_acc[i] - lambda * dlt[i];
                        }
                    }
                    Trial::Exhausted => {
                        let what = format!(
                            "Newton with the drive's spin stalled at iteration {it}: no step \
                             along its correction lowers the weighted residual {:.3e} m \
                             (a singular or inexact Jacobian)",
                            ls.accepted_norm()
                        );
                        return Ok(Err(failed(sys, elements, (h, t), &what)));
                    }
                }
            }
            if damped {
                // a shortened step says nothing about Newton's contraction
                last = (f64::INFINITY, f64::INFINITY);
            }
            // A at this iterate's φ̇: refactorised per iteration (φ̇ is an unknown)
            let solved = if let Some(dj) = dense.as_mut() {
                dj.solve(&sc.pencil(v1[spin]), dr, r)
            } else {
                pencil.fill(keff, &sc.pencil(v1[spin]));
                keff.factor().map_err(|p| {
                    singular("Newmark effective matrix", sys, &pencil.layout, p.row)
                })?;
                dr.woodbury(keff, &pencil.layout, r)
            };
            totals.factorizations += 1;
            if !solved && !search {
                restart = true;
                continue;
            }
            if !solved {
                let what = "singular Newton matrix with the drive's spin";
                return Ok(Err(failed(sys, elements, (h, t), what)));
            }
            u_acc.copy_from_slice(u1);
            dlt.copy_from_slice(r);
            let done;
            (done, last) = converged(u1, r, u, spin, last, opts.newton_tol);
            if done {
                break;
            }
        }
        Ok(Ok((plain_its + it, search, ls.backtracks)))
    }

    /// Step k to time t: the predictor, Newton, the displacement check and
    /// the step's energy increments.
    fn solve_step(
        &mut self,
        elements: &mut Elements,
        (k, t): (usize, f64),
    ) -> Result<StepOutcome, SolveError> {
        self.predict(k, t);
        let (its, search, backtracks) = match self.newton(elements, t)? {
            Ok(x) => x,
            Err(outcome) => return Ok(outcome),
        };
        let c = &mut self.m.totals;
        c.newton_iterations_total += its;
        c.newton_iterations_max = c.newton_iterations_max.max(its);
        c.newton_backtracks += backtracks;
        c.newton_globalised_steps += usize::from(search);
        let (sys, spin, h) = (self.sys, self.spin, self.m.clock.h);
        self.sc.kinematics(
            &self.u1,
            (&self.u, &self.v, &self.acc),
            &mut self.v1,
            &mut self.m.acc1,
        );
        let limit = self.opts.run.displacement_limit;
        if let Some(dof) = bad_dof_spin(&self.u1, limit, Some(spin)) {
            let at = (dof, self.u1[dof], limit);
            return Ok(displacement_stop(
                sys,
                elements,
                Method::Implicit,
                (h, t),
                at,
            ));
        }
        // forces at the converged state, for the energy and the history
        self.dr
            .forces(elements, t, spin, &self.u1, &self.v1, &self.m.acc1, None);
        self.energy_increments(elements);
        Ok(StepOutcome::Step)
    }

    /// Discrete energy increments of the step (exact for Newmark, see the
    /// module docs), and the residual's history for the next step.
    fn energy_increments(&mut self, elements: &Elements) {
        let NewmarkDrive {
            sys,
            spin,
            sc,
            w_ref,
            k_skew,
            soft,
            dr,
            u,
            v,
            u1,
            v1,
            f1,
            hv,
            work,
            ubar,
            m:
                Memory {
                    clock,
                    f,
                    acc1,
                    hist,
                    load,
                    el_work,
                    works,
                    ..
                },
            ..
        } = self;
        let h = &clock.h;
        let (sys, spin, sc, h, w_ref, soft) = (*sys, *spin, *sc, *h, *w_ref, *soft);
        let (am, af) = (sc.am, sc.af);
        let n = sys.n();
        let (w0, w1) = (v[spin], v1[spin]);
        let mut p_in = 0.0;
        for i in 0..n {
            let vb = 0.5 * (v[i] + v1[i]);
            p_in += vb * 0.5 * (f[i] + f1[i]);
            ubar[i] = 0.5 * (u[i] + u1[i]);
            work[i] = vb; // v̄
        }
        works[0] += h * p_in;
        for ((w, prev), (now, el)) in el_work
            .iter_mut()
            .zip(load.iter_mut())
            .zip(dr.load.iter().zip(elements.iter()))
        {
            let p: f64 = el
                .dofs()
                .iter()
                .zip(prev.iter().zip(now))
                .map(|(&d, (a, b))| work[d] * 0.5 * (a + b))
                .sum();
            *w += h * p;
            works[1] += h * p;
            prev.copy_from_slice(now);
        }
        // v̄ᵀCv̄ and the circulatory ½(φ̇Gv)_n + ½(φ̇Gv)_{n+1} + K_a ū
        // − ½Σ(φ̇² − Ω_ref²)K_Ω²u
        hv.iter_mut().for_each(|x| *x = 0.0);
        sys.c.matvec_add(1.0, work, hv);
        works[2] += h * hv.iter().zip(work.iter()).map(|(a, b)| a * b).sum::<f64>();
        hv.iter_mut().for_each(|x| *x = 0.0);
        sys.g.matvec_add(0.5 * w0, v, hv);
        sys.g.matvec_add(0.5 * w1, v1, hv);
        k_skew.matvec_add(1.0, ubar, hv);
        if soft {
            sys.k2.matvec_add(-0.5 * (w0 * w0 - w_ref * w_ref), u, hv);
            sys.k2.matvec_add(-0.5 * (w1 * w1 - w_ref * w_ref), u1, hv);
        }
        works[3] += h * hv.iter().zip(work.iter()).map(|(a, b)| a * b).sum::<f64>();
        if am != 0.0 || af != 0.0 {
            balance(sys, u1, v1, w1, f1, &dr.fnl, hv);
            history(sys, (am, af), acc1, &dr.me, hv, hist);
        }
    }
}

/// A Newton failure at time t (step h): the diagnosis as a step outcome.
fn failed(sys: &System, elements: &Elements, (h, t): (f64, f64), what: &str) -> StepOutcome {
    StepOutcome::Diverged(diagnose(sys, elements, Method::Newton, h, t, what))
}

/// ‖W R‖, the line search's weighted residual (displacement units).
fn weighted_norm(r: &[f64], wt: &[f64]) -> f64 {
    r.iter()
        .zip(wt.iter())
        .map(|(x, w)| (x * w) * (x * w))
        .sum::<f64>()
        .sqrt()
}

/// Apply the Newton correction r to the iterate u1 (u ← u − J⁻¹R) and test
/// convergence: the lateral correction below tol·max|u| and the spin's
/// below tol·|Δφ| of the step (φ itself grows without bound) or at its
/// round-off; `last` holds the previous corrections (lateral, spin) for the
/// contraction rate. Returns whether converged and this step's corrections.
fn converged(
    u1: &mut [f64],
    r: &[f64],
    u: &[f64],
    spin: usize,
    last: (f64, f64),
    tol: f64,
) -> (bool, (f64, f64)) {
    let n = u1.len();
    let (mut lat, mut scale) = (0.0f64, 1e-12f64);
    for i in 0..n {
        u1[i] -= r[i];
        if i != spin {
            lat = lat.max(r[i].abs());
            scale = scale.max(u1[i].abs()).max(u[i].abs());
        }
    }
    // The iterate's remaining error is bounded by the correction
    // just taken (the plain test) or, once two corrections show
    // the contraction θ = |δ_k|/|δ_(k−1)| < 1, by θ/(1 − θ)·|δ_k|
    // (the geometric tail; Hairer & Wanner, Solving ODEs II, §IV.8):
    // Newton's θ is small, so this stops an iteration earlier
    // where the plain test needs one more correction to see it.
    let ds = r[spin].abs();
    let tail = |d: f64, prev: f64| {
        let th = d / prev;
        if prev.is_finite() && th < 0.5 {
            d * th / (1.0 - th)
        } else {
            d
        }
    };
    let (lat_err, ds_err) = (tail(lat, last.0), tail(ds, last.1));
    let spin_ok = ds_err <= tol * (u1[spin] - u[spin]).abs().max(1e-12)
        || ds <= 4.0 * f64::EPSILON * u1[spin].abs();
    (lat_err <= tol * scale && spin_ok, (lat, ds))
}

impl Stepper for NewmarkDrive<'_> {
    super::stepper::clock_methods!(m.clock);

    fn step(&mut self, elements: &mut Elements, _t_stop: f64) -> Result<StepOutcome, SolveError> {
        let k = self.m.clock.k + 1;
        let t = self.m.clock.at(k);
        self.solve_step(elements, (k, t))
    }

    fn dense(
        &mut self,
        _elements: &Elements,
        (_, theta): (f64, f64),
        u: &mut [f64],
        v: &mut [f64],
        a: Option<&mut [f64]>,
    ) -> (f64, f64) {
        let h = self.m.clock.h;
        for i in 0..u.len() {
            u[i] = super::hermite(theta, h, (self.u[i], self.v[i]), (self.u1[i], self.v1[i]));
            v[i] = super::hermite(
                theta,
                h,
                (self.v[i], self.acc[i]),
                (self.v1[i], self.m.acc1[i]),
            );
        }
        if let Some(a) = a {
            for (i, a) in a.iter_mut().enumerate() {
                *a = (1.0 - theta) * self.acc[i] + theta * self.m.acc1[i];
            }
        }
        (u[self.spin], v[self.spin])
    }

    fn accept(&mut self, elements: &mut Elements) {
        std::mem::swap(&mut self.u, &mut self.u1);
        std::mem::swap(&mut self.v, &mut self.v1);
        std::mem::swap(&mut self.acc, &mut self.m.acc1);
        std::mem::swap(&mut self.m.f, &mut self.f1);
        self.m.clock.k += 1;
        let t = self.time();
        let sp = (self.u[self.spin], self.v[self.spin]);
        for (e, el) in elements.iter_mut().enumerate() {
            commit(el.as_mut(), e, &mut self.dr.el, t, &self.u, &self.v, sp);
        }
    }

    fn observed(&mut self) -> Observed<'_> {
        Observed::Global(&self.u, &self.v, (self.u[self.spin], self.v[self.spin]))
    }

    fn state(&mut self, _elements: &Elements, _acc: bool) -> StateView<'_> {
        StateView {
            t: self.time(),
            u: &self.u,
            v: &self.v,
            a: &self.acc,
            spin: (self.u[self.spin], self.v[self.spin]),
        }
    }

    fn save(&mut self, elements: &Elements) -> Snapshot {
        let uva = (self.u.clone(), self.v.clone(), self.acc.clone());
        Snapshot::new(self.m.clock.t(), uva, elements, self.m.clone())
    }

    fn restore(&mut self, snapshot: &Snapshot, elements: &mut Elements) -> Result<(), SolveError> {
        let n = self.sys.n();
        self.m = snapshot.restore_into(elements, "Newmark with a drive", |m: &Memory| m.n == n)?;
        self.u.copy_from_slice(&snapshot.u);
        self.v.copy_from_slice(&snapshot.v);
        self.acc.copy_from_slice(&snapshot.a);
        Ok(())
    }

    fn finish(&mut self, elements: &mut Elements) -> Totals {
        let end = super::energies(&self.sys.m, &self.k_sym, &self.u, &self.v, &mut self.hv);
        Totals {
            energy: EnergyBalance::close(self.m.works, self.m.e0, end),
            element_works: super::named_works(elements, &self.m.el_work),
            final_state: (self.u.clone(), self.v.clone(), self.acc.clone()),
            ..std::mem::take(&mut self.m.totals)
        }
    }
}

/// [`NewmarkDrive`] run to its end with the Newton matrix dense up to
/// `dense_max` DOFs (the tests compare both paths on one model).
#[cfg(test)]
#[allow(clippy::too_many_arguments)]
fn newmark_drive(
    sys: &System,
    opts: &NewmarkOptions,
    loads: &Loads,
    elements: &mut Elements,
    probes: &[crate::solve::problem::Probe],
    initial: Option<(&[f64], &[f64])>,
    spin: usize,
    dense_max: usize,
) -> Result<super::TransientResult, SolveError> {
    use super::WithStepper;
    let run = super::driver::RunToEnd(super::driver::Build::new(sys));
    let stepper = NewmarkDrive::new(
        sys,
        opts,
        loads,
        elements,
        (0.0, initial),
        (spin, dense_max),
    )?;
    run.with(stepper, (elements, probes, &opts.run))
}

#[cfg(test)]
mod tests;
