//! The first-order right-hand side u̇ = v, M v̇ = f(t) + f_nl(u, v, t) −
//! (C + Ω(t)G) v − K u of the explicit methods: M factored once (or M⁻¹
//! dense for a small model), the varying masses by a low-rank update, the
//! held spin of paper 004 eq. 20, and each stage's powers for the energy
//! balance.

use super::super::Elements;
use super::super::{dense_of, spin};
use crate::forces::{ElementOutput, ElementState};
use crate::linalg::banded::Pencil;
use crate::linalg::{BandedLu, Sparse};
use crate::solve::problem::Loads;
use crate::system::speed::SpeedProfile;
use crate::system::System;
use crate::SolveError;

/// The first-order right-hand side shared by the explicit integrators.
pub(crate) struct Rhs<'a> {
    sys: &'a System,
    d: Sparse,
    /// K at the reference speed, K − Ω_ref²K_Ω².
    k: Sparse,
    /// The spin DOF of a non-ideal drive (the spin is then a state).
    spin_dof: Option<usize>,
    /// Whether the system has a spin-softening K_Ω² (checked once).
    soft: bool,
    k_skew: Sparse,
    pencil: Pencil,
    mlu: BandedLu<f64>,
    loads: &'a Loads,
    speed: &'a SpeedProfile,
    w_ref: f64,
    f: Vec<f64>,
    r: Vec<f64>,
    s: Vec<f64>,
    tmp: Vec<f64>,
    /// The elements' local states and forces.
    local: LocalStates,
    /// The (t, φ, Ω, Ω̇) bits `f` holds the loads at (NaN's at first).
    loads_at: [u64; 4],
    /// The low-rank update for elements with a varying mass (None: none).
    mass: Option<MassUpdate>,
    /// Small systems: M⁻¹, D and K as dense row-major n×n matrices (None
    /// for larger ones, which take the sparse products and the banded
    /// solve).
    dense: Option<DenseRhs>,
    /// The dense D and K by their nonzeros.
    dk: DkRows,
    /// Each element's power in the last evaluation (force and varying
    /// inertia), W: the integrators weight it into per-element works.
    pub(crate) el_power: Vec<f64>,
    /// Whether an element holds the drive's spin at rest (paper 004 eq.
    /// 20): φ̈ = 0 is then a constraint of the acceleration solve.
    held: bool,
    /// Work: (M + M_e)⁻¹ e_spin for the held spin.
    hold_col: Vec<f64>,
}

/// Below this many DOFs the explicit right-hand side is dense: for a
/// lumped model of a few DOFs three n×n products cost less than the sparse
/// products, the band permutations and the banded solve (9× a plain
/// hand-written RK4 on paper 002's 5-DOF system before, bench `paper002`).
const DENSE_RHS_MAX: usize = 24;

/// M⁻¹ by its nonzeros (i, j, value) in row order (diagonal for a lumped
/// model: a fifth of the dense product's work on paper 002's 5 DOFs), D (at
/// the reference speed) and K as dense row-major n×n matrices of a small
/// system.
struct DenseRhs {
    minv: Vec<(usize, usize, f64)>,
    /// M⁻¹'s diagonal when that is all it has (a lumped model).
    minv_diag: Option<Vec<f64>>,
    d: Vec<f64>,
    k: Vec<f64>,
}

/// The rows of a [`DenseRhs`]'s D and K by their nonzero columns: row i is
/// (j, d_ij, k_ij) for `entries[ends[i − 1]..ends[i]]` (paper 002: 7 of
/// the 25; empty without a dense right-hand side).
#[derive(Default)]
struct DkRows {
    entries: Vec<(usize, f64, f64)>,
    ends: Vec<usize>,
}

impl DkRows {
    fn of(dense: Option<&DenseRhs>, n: usize) -> DkRows {
        let mut rows = DkRows::default();
        if let Some(dn) = dense {
            for i in 0..n {
                for j in 0..n {
                    let (dij, kij) = (dn.d[i * n + j], dn.k[i * n + j]);
                    if dij != 0.0 || kij != 0.0 {
                        rows.entries.push((j, dij, kij));
                    }
                }
                rows.ends.push(rows.entries.len());
            }
        }
        rows
    }
}

/// The elements' local DOFs, states and forces in flat buffers, element e
/// at `ranges[e]` (the explicit right-hand side's hot loop: one slice per
/// element, no virtual `dofs()` call and no per-element vectors).
pub(crate) struct LocalStates {
    ranges: Vec<(usize, usize)>,
    dofs: Vec<usize>,
    q: Vec<f64>,
    v: Vec<f64>,
    f: Vec<f64>,
}

impl LocalStates {
    fn new(elements: &Elements) -> LocalStates {
        let mut ranges = Vec::with_capacity(elements.len());
        let mut dofs = Vec::new();
        for el in elements {
            let start = dofs.len();
            dofs.extend_from_slice(el.dofs());
            ranges.push((start, dofs.len()));
        }
        let m = dofs.len();
        LocalStates {
            ranges,
            dofs,
            q: vec![0.0; m],
            v: vec![0.0; m],
            f: vec![0.0; m],
        }
    }

    /// Element e's state as last evaluated.
    fn state(&self, e: usize, t: f64, phi: f64, omega: f64) -> ElementState<'_> {
        let (start, end) = self.ranges[e];
        ElementState {
            t,
            phi,
            omega,
            q: &self.q[start..end],
            v: &self.v[start..end],
        }
    }
}

/// Elements with a varying mass M_e(t, q) on a few DOFs P: the explicit
/// acceleration solves (M + P M_l Pᵀ) a = r with M's factorization and the
/// Woodbury identity, a = a₀ − B (I + M_l G)⁻¹ M_l Pᵀa₀, a₀ = M⁻¹r,
/// B = M⁻¹P and G = PᵀM⁻¹P computed once (valid for any M_l, singular or
/// not, while M + P M_l Pᵀ is regular). p = |P| is a handful of DOFs, so an
/// evaluation adds a p×p solve and p axpys — nothing for other models.
struct MassUpdate {
    /// Global DOFs P.
    dofs: Vec<usize>,
    /// Per mass element: its index and the position in `dofs` of each local DOF.
    elements: Vec<(usize, Vec<usize>)>,
    /// B = M⁻¹P, column j in global order.
    b: Vec<Vec<f64>>,
    /// G = PᵀM⁻¹P, row-major p×p.
    g: Vec<f64>,
    /// Work: M_l (p×p), the system matrix (p×p), the right side and the
    /// local mass of each element (row-major k×k).
    ml: Vec<f64>,
    sys: Vec<f64>,
    y: Vec<f64>,
    locals: Vec<Vec<f64>>,
}

impl MassUpdate {
    fn new(elements: &Elements, n: usize, solve: &mut dyn FnMut(&mut [f64])) -> Option<MassUpdate> {
        let mut dofs: Vec<usize> = Vec::new();
        let mut list = Vec::new();
        for (e, el) in elements.iter().enumerate().filter(|(_, el)| el.has_mass()) {
            let pos = el
                .dofs()
                .iter()
                .map(|&d| match dofs.iter().position(|&x| x == d) {
                    Some(k) => k,
                    None => {
                        dofs.push(d);
                        dofs.len() - 1
                    }
                })
                .collect();
            list.push((e, pos));
        }
        if list.is_empty() {
            return None;
        }
        let p = dofs.len();
        let mut b = Vec::with_capacity(p);
        for &d in &dofs {
            let mut col = vec![0.0; n];
            col[d] = 1.0;
            solve(&mut col);
            b.push(col);
        }
        let mut g = vec![0.0; p * p];
        for i in 0..p {
            for j in 0..p {
                g[i * p + j] = b[j][dofs[i]];
            }
        }
        let locals = list
            .iter()
            .map(|(_, pos): &(usize, Vec<usize>)| vec![0.0; pos.len() * pos.len()])
            .collect();
        Some(MassUpdate {
            dofs,
            elements: list,
            b,
            g,
            ml: vec![0.0; p * p],
            sys: vec![0.0; p * p],
            y: vec![0.0; p],
            locals,
        })
    }

    /// The elements' mass M_l at this state.
    fn assemble(
        &mut self,
        elements: &Elements,
        states: &LocalStates,
        (t, phi, w): (f64, f64, f64),
    ) {
        let p = self.dofs.len();
        self.ml.iter_mut().for_each(|x| *x = 0.0);
        for ((e, pos), local) in self.elements.iter().zip(self.locals.iter_mut()) {
            let k = pos.len();
            local.iter_mut().for_each(|x| *x = 0.0);
            elements[*e].mass(&states.state(*e, t, phi, w), local);
            for (i, &pi) in pos.iter().enumerate() {
                for (j, &pj) in pos.iter().enumerate() {
                    self.ml[pi * p + pj] += local[i * k + j];
                }
            }
        }
    }

    /// Correct a = M⁻¹r in place to (M + P M_l Pᵀ)⁻¹r for the assembled M_l.
    fn correct(&mut self, a: &mut [f64]) {
        // a few DOFs (a drive's spin and its unbalance nodes) with p a
        // constant: the p×p products unrolled, the same operations
        match self.dofs.len() {
            1 => self.correct_p(a, 1),
            2 => self.correct_p(a, 2),
            3 => self.correct_p(a, 3),
            4 => self.correct_p(a, 4),
            p => self.correct_p(a, p),
        }
    }

    /// [`MassUpdate::correct`] for p = |P|.
    #[inline(always)]
    fn correct_p(&mut self, a: &mut [f64], p: usize) {
        // (I + M_l G) y = M_l Pᵀa₀
        for i in 0..p {
            self.y[i] = (0..p).map(|j| self.ml[i * p + j] * a[self.dofs[j]]).sum();
            for j in 0..p {
                let mg: f64 = (0..p).map(|k| self.ml[i * p + k] * self.g[k * p + j]).sum();
                self.sys[i * p + j] = mg + if i == j { 1.0 } else { 0.0 };
            }
        }
        crate::linalg::dense::solve_small(&mut self.sys, &mut self.y, p);
        for (j, col) in self.b.iter().enumerate() {
            let yj = self.y[j];
            if yj != 0.0 {
                for (ai, bi) in a.iter_mut().zip(col) {
                    *ai -= bi * yj;
                }
            }
        }
    }

    /// The inertia power −vᵀ P M_l Pᵀ a of each mass element, added to
    /// `powers` (by element index); returns their sum.
    fn power(&self, v: &[f64], a: &[f64], powers: &mut [f64]) -> f64 {
        let mut total = 0.0;
        for ((e, pos), local) in self.elements.iter().zip(&self.locals) {
            let k = pos.len();
            let mut power = 0.0;
            for (i, &pi) in pos.iter().enumerate() {
                let mi: f64 = (0..k)
                    .map(|j| local[i * k + j] * a[self.dofs[pos[j]]])
                    .sum();
                power -= v[self.dofs[pi]] * mi;
            }
            powers[*e] += power;
            total += power;
        }
        total
    }
}

/// Powers at one stage: (load, elements, dissipation, circulatory), W.
pub(crate) type Powers = [f64; 4];

impl Rhs<'_> {
    /// Spin angle, speed and acceleration at (t, u, v): the imposed profile,
    /// or a drive's spin DOF (its acceleration is unknown before the solve
    /// and unused: the loads hold no unbalance then).
    pub(crate) fn spin(&self, t: f64, u: &[f64], v: &[f64]) -> (f64, f64, f64) {
        match (self.spin_dof, self.speed) {
            (Some(k), _) => (u[k], v[k], 0.0),
            // SpeedProfile's own (w t, w, 0), inline: every stage asks
            (None, SpeedProfile::Constant(w)) => (w * t, *w, 0.0),
            (None, profile) => spin(profile, t),
        }
    }

    /// (φ, Ω) at (t, u, v), for commits and recording.
    pub(crate) fn spin_pair(&self, t: f64, u: &[f64], v: &[f64]) -> (f64, f64) {
        let (p, w, _) = self.spin(t, u, v);
        (p, w)
    }

    /// a = M⁻¹(f + f_nl − D v − K u); returns the stage powers.
    pub(crate) fn eval(
        &mut self,
        elements: &Elements,
        t: f64,
        u: &[f64],
        v: &[f64],
        a: &mut [f64],
    ) -> Powers {
        let mut p = [0.0; 4];
        // the element powers into `el_power` (taken out for the call: no
        // allocation, the buffer goes back)
        let mut el_power = std::mem::take(&mut self.el_power);
        self.eval_into(elements, t, u, v, a, (&mut p, &mut el_power));
        self.el_power = el_power;
        p
    }

    /// [`eval`](Self::eval), the stage powers written into `powers`.
    pub(crate) fn eval_into(
        &mut self,
        elements: &Elements,
        t: f64,
        u: &[f64],
        v: &[f64],
        a: &mut [f64],
        (powers, el_power): (&mut Powers, &mut [f64]),
    ) {
        let n = u.len();
        let (phi, w, wd) = self.spin(t, u, v);
        // the loads are a function of (t, φ, Ω, Ω̇) only: RK4's two
        // mid-step stages and a step end evaluated again share them
        // (compared one scalar at a time: an array compare loads the key
        // just stored as 16-byte words, a store-forwarding stall)
        let key = [t.to_bits(), phi.to_bits(), w.to_bits(), wd.to_bits()];
        let at = &self.loads_at;
        if !(at[0] == key[0] && at[1] == key[1] && at[2] == key[2] && at[3] == key[3]) {
            self.loads.eval(t, phi, w, wd, &mut self.f);
            self.loads_at = key;
        }
        // r = f and its power in one pass (the sum from −0, as f64's Sum)
        let mut p_load = -0.0;
        for ((r, f), v) in self.r.iter_mut().zip(&self.f).zip(v) {
            *r = *f;
            p_load += f * v;
        }
        let mut p_el = 0.0;
        let lo = &mut self.local;
        for (e, el) in elements.iter().enumerate() {
            let (start, end) = lo.ranges[e];
            let dofs = &lo.dofs[start..end];
            let (q, qv, f) = (
                &mut lo.q[start..end],
                &mut lo.v[start..end],
                &mut lo.f[start..end],
            );
            for (((q, qv), f), &dof) in q.iter_mut().zip(qv.iter_mut()).zip(f.iter_mut()).zip(dofs)
            {
                *q = u[dof];
                *qv = v[dof];
                *f = 0.0;
            }
            // the force only: explicit methods need no Jacobians
            el.eval(
                &ElementState {
                    t,
                    phi,
                    omega: w,
                    q,
                    v: qv,
                },
                &mut ElementOutput {
                    f,
                    dfdq: &mut [],
                    dfdv: &mut [],
                },
            );
            let mut power = 0.0;
            for (f, &dof) in f.iter().zip(dofs) {
                self.r[dof] += f;
                power += f * v[dof];
            }
            el_power[e] = power;
            p_el += power;
        }
        // D v once: its part in the balance, and vᵀDv = vᵀCv (G is skew:
        // vᵀGv = 0) is the dissipated power
        let mut p_diss = 0.0;
        if self.dense.is_some() {
            let mut start = 0;
            for (i, &end) in self.dk.ends.iter().enumerate() {
                let mut dv = 0.0;
                let mut ku = 0.0;
                for &(j, dij, kij) in &self.dk.entries[start..end] {
                    dv += dij * v[j];
                    ku += kij * u[j];
                }
                start = end;
                self.r[i] -= dv + ku;
                p_diss += dv * v[i];
            }
        } else {
            self.tmp.iter_mut().for_each(|x| *x = 0.0);
            self.d.matvec_add(1.0, v, &mut self.tmp);
            for ((r, dv), vi) in self.r.iter_mut().zip(&self.tmp).zip(v) {
                *r -= dv;
                p_diss += dv * vi;
            }
            self.k.matvec_add(-1.0, u, &mut self.r);
        }
        let soft = self.soft && w != self.w_ref;
        if w != self.w_ref {
            self.sys.g.matvec_add(self.w_ref - w, v, &mut self.r);
        }
        let p_circ = if self.k_skew.entries.is_empty() && !soft {
            0.0
        } else {
            // absorbed power: skew stiffness, and the spin softening's
            // (Ω² − Ω_ref²)K_Ω²u off the reference speed (not in the potential)
            self.tmp.iter_mut().for_each(|x| *x = 0.0);
            self.k_skew.matvec_add(1.0, u, &mut self.tmp);
            if soft {
                let dw2 = w * w - self.w_ref * self.w_ref;
                self.sys.k2.matvec_add(dw2, u, &mut self.r);
                self.sys.k2.matvec_add(-dw2, u, &mut self.tmp);
            }
            self.tmp.iter().zip(v).map(|(a, b)| a * b).sum()
        };
        if let Some(dn) = &self.dense {
            if let Some(diag) = &dn.minv_diag {
                for ((a, m), r) in a[..n].iter_mut().zip(diag).zip(&self.r) {
                    *a = m * r;
                }
            } else {
                a[..n].fill(0.0);
                for &(i, j, m) in &dn.minv {
                    a[i] += m * self.r[j];
                }
            }
        } else {
            self.pencil.layout.to_solver(&self.r, &mut self.s);
            self.mlu.solve_in_place(&mut self.s);
            self.pencil.layout.from_solver(&self.s, &mut a[..n]);
        }
        if let Some(mu) = self.mass.as_mut() {
            mu.assemble(elements, &self.local, (t, phi, w));
            mu.correct(&mut a[..n]);
        }
        if let (true, Some(k)) = (self.held, self.spin_dof) {
            self.hold_spin(k, &mut a[..n]);
        }
        if let Some(mu) = &self.mass {
            p_el += mu.power(v, &a[..n], el_power);
        }
        powers[0] = p_load;
        powers[1] = p_el;
        powers[2] = p_diss;
        powers[3] = p_circ;
    }

    /// The held spin: a ← a − c a_k / c_k with c = (M + M_e)⁻¹e_k, the
    /// accelerations under the constraint φ̈ = 0 (its reaction, the part
    /// of the stuck friction torque beyond the drive's torque at rest, does
    /// no work: φ̇ = 0).
    fn hold_spin(&mut self, k: usize, a: &mut [f64]) {
        let n = a.len();
        let c = &mut self.hold_col;
        c.fill(0.0);
        if let Some(dn) = &self.dense {
            for &(i, j, m) in &dn.minv {
                if j == k {
                    c[i] += m;
                }
            }
        } else {
            self.tmp.fill(0.0);
            self.tmp[k] = 1.0;
            self.pencil.layout.to_solver(&self.tmp, &mut self.s);
            self.mlu.solve_in_place(&mut self.s);
            self.pencil.layout.from_solver(&self.s, &mut c[..n]);
        }
        if let Some(mu) = self.mass.as_mut() {
            mu.correct(c);
        }
        let ratio = a[k] / c[k];
        for (ai, ci) in a.iter_mut().zip(c.iter()) {
            *ai -= ratio * ci;
        }
        a[k] = 0.0;
    }

    /// Whether an element holds the drive's spin at rest (a state of the run).
    pub(crate) fn held(&self) -> bool {
        self.held
    }

    /// Set [`Rhs::held`] (a restored state).
    pub(crate) fn set_held(&mut self, held: bool) {
        self.held = held;
    }

    /// After the commits of an accepted state: whether an element now
    /// holds the spin (paper 004 eq. 20), setting φ̇ = 0 exactly if so;
    /// returns whether that changed (the integrator then re-evaluates the
    /// accelerations and the switching functions).
    pub(crate) fn update_hold(&mut self, elements: &Elements, v: &mut [f64]) -> bool {
        let Some(k) = self.spin_dof else {
            return false;
        };
        let held = elements.iter().any(|e| e.holds_spin());
        if held {
            v[k] = 0.0;
        }
        let changed = held != self.held;
        self.held = held;
        changed
    }
}

impl<'a> Rhs<'a> {
    /// Factor M and prepare buffers; also returns the symmetric part of K
    /// (for the potential energy).
    pub(crate) fn new(
        sys: &'a System,
        loads: &'a Loads,
        elements: &Elements,
        speed: &'a SpeedProfile,
        spin_dof: Option<usize>,
    ) -> Result<(Self, Sparse), SolveError> {
        let n = sys.n();
        crate::solve::transient::newmark::check_elements(elements, n)?;
        loads.check(n)?;
        let w = speed.omega(0.0);
        let pencil = Pencil::new(&[&sys.m], &[]);
        let mut mlu = BandedLu::<f64>::new(&pencil.layout);
        pencil.fill(&mut mlu, &[1.0]);
        mlu.factor().map_err(|_| SolveError::Singular {
            what: "mass matrix".into(),
            hint: "every DOF needs mass".into(),
        })?;
        let k = sys.k_at(w);
        let (k_sym, k_skew) = k.sym_skew();
        let mut s = vec![0.0; n];
        let mut solve = |col: &mut [f64]| {
            pencil.layout.to_solver(col, &mut s);
            mlu.solve_in_place(&mut s);
            pencil.layout.from_solver(&s, col);
        };
        let mass = MassUpdate::new(elements, n, &mut solve);
        let d = Sparse::combine(1.0, &sys.c, w, &sys.g);
        let dense = (n <= DENSE_RHS_MAX).then(|| {
            // M⁻¹ column by column from the banded factorization
            let mut minv = vec![0.0; n * n];
            let mut col = vec![0.0; n];
            for j in 0..n {
                col.iter_mut().for_each(|x| *x = 0.0);
                col[j] = 1.0;
                solve(&mut col);
                for i in 0..n {
                    minv[i * n + j] = col[i];
                }
            }
            let minv: Vec<(usize, usize, f64)> = (0..n * n)
                .filter(|&ij| minv[ij] != 0.0)
                .map(|ij| (ij / n, ij % n, minv[ij]))
                .collect();
            // a[i] = m_ii r_i is the general product's 0 + m_ii r_i
            let minv_diag = minv.iter().all(|&(i, j, _)| i == j).then(|| {
                let mut diag = vec![0.0; n];
                for &(i, _, m) in &minv {
                    diag[i] = m;
                }
                diag
            });
            DenseRhs {
                minv,
                minv_diag,
                d: dense_of(&d, n),
                k: dense_of(&k, n),
            }
        });
        let rhs = Rhs {
            dense,
            mass,
            sys,
            d,
            k,
            spin_dof,
            soft: sys.has_spin_softening(),
            k_skew,
            pencil,
            mlu,
            loads,
            speed,
            w_ref: w,
            f: vec![0.0; n],
            r: vec![0.0; n],
            s: vec![0.0; n],
            tmp: vec![0.0; n],
            local: LocalStates::new(elements),
            loads_at: [f64::NAN.to_bits(); 4],
            dk: DkRows::default(),
            el_power: vec![0.0; elements.len()],
            held: false,
            hold_col: vec![0.0; n],
        };
        let rhs = Rhs {
            dk: DkRows::of(rhs.dense.as_ref(), n),
            ..rhs
        };
        Ok((rhs, k_sym))
    }
}

impl Rhs<'_> {
    /// Commit the history of every element that needs it
    /// ([`needs_commit`](crate::forces::ForceElement::needs_commit)) at an
    /// accepted state, through the local buffers (no allocation; only the
    /// next evaluation reads them).
    pub(crate) fn commit_all(
        &mut self,
        elements: &mut Elements,
        u: &[f64],
        v: &[f64],
        t: f64,
        (phi, w): (f64, f64),
    ) {
        let lo = &mut self.local;
        for (el, &(start, end)) in elements.iter_mut().zip(&lo.ranges) {
            if !el.needs_commit() {
                continue;
            }
            let (q, qv) = (&mut lo.q[start..end], &mut lo.v[start..end]);
            for ((q, qv), &d) in q.iter_mut().zip(qv.iter_mut()).zip(&lo.dofs[start..end]) {
                *q = u[d];
                *qv = v[d];
            }
            el.commit(&ElementState {
                t,
                phi,
                omega: w,
                q,
                v: qv,
            });
        }
    }
}
