//! Velocity-level treatment of rigid (augmented-Lagrangian) contacts in the
//! implicit integrators.
//!
//! An augmented Lagrangian converged to a small penetration tolerance makes
//! a contact rigid. A rigid unilateral constraint enforced on displacements
//! alone rebounds elastically under the energy-conserving Newmark rule (the
//! trapezoidal velocity update reverses the approach velocity), and a
//! persistent contact chatters: the multiplier alternates from step to
//! step. The cure is an impact law at velocity level (Moreau; Laursen &
//! Love, IJNME 53, 2002): after a converged step, every closed point that
//! still approaches gets the impulse that sets its approach rate to
//! −e·(its rate) — e the contact's restitution, 0 by default —
//! in the mass metric, Δv = M⁻¹Bᵀp with (B M⁻¹ Bᵀ) p = −(1 + e) B v and
//! p ≤ 0 (compressive), B the rows ∂δ/∂q of those points. The kinetic
//! energy it removes, −ΔT = −(pᵀBv + ½pᵀWp) = −½(1 − e)pᵀBv ≥ 0, is booked
//! as dissipated, so the run's energy balance stays closed.
//!
//! M⁻¹ is needed only on the nonlinear DOFs: its m columns are solved once
//! before the step loop; a step with active points costs a k×k solve
//! (k closed points) and one axpy of length n per nonlinear DOF.

use super::Elements;
use crate::forces::ElementState;

/// The columns scale·A⁻¹e_p at the positions p of `pos` into `full` (n
/// entries each, one after the other) by `solve` (A⁻¹ in place on an
/// n-vector), and their entries at `pos` into `nn` (m×m, row-major).
pub(super) fn influence(
    pos: &[usize],
    scale: f64,
    solve: &mut impl FnMut(&mut [f64]),
    full: &mut [f64],
    nn: &mut [f64],
) {
    let m = pos.len();
    let n = full.len().checked_div(m).unwrap_or(0);
    for (j, &p) in pos.iter().enumerate() {
        let col = &mut full[j * n..(j + 1) * n];
        col.fill(0.0);
        col[p] = scale;
        solve(col);
    }
    for r in 0..m {
        for c in 0..m {
            nn[r * m + c] = full[c * n + pos[r]];
        }
    }
}

/// Precomputed M⁻¹ columns of the nonlinear DOFs and work buffers.
#[derive(Debug)]
pub(super) struct Impact {
    /// M⁻¹ e_j for each nonlinear DOF j (solver order), n each.
    minv_full: Vec<f64>,
    /// M⁻¹ restricted to the nonlinear DOFs (m×m, row-major).
    minv_nn: Vec<f64>,
    n: usize,
    m: usize,
    /// Per row: restitution of the element that reported it.
    restitution: Vec<f64>,
    // work: rows (k_max × m, N order), rates, W (and its factor copy), p,
    // the impulse on N, the kept rows, the elements' local rows
    rows: Vec<f64>,
    rate: Vec<f64>,
    w: Vec<f64>,
    wf: Vec<f64>,
    p: Vec<f64>,
    pn: Vec<f64>,
    idx: Vec<usize>,
    local: Vec<f64>,
    keep: Vec<bool>,
    k_max: usize,
}

impl Impact {
    /// Columns of M⁻¹ at the nonlinear DOFs at positions `pos` (solver
    /// order) by `solve` (in-place M⁻¹ on an n-vector); `points` is the
    /// largest number of constraint rows the elements report.
    pub(super) fn new(
        n: usize,
        pos: &[usize],
        points: usize,
        mut solve: impl FnMut(&mut [f64]),
    ) -> Impact {
        let m = pos.len();
        let (mut minv_full, mut minv_nn) = (vec![0.0; n * m], vec![0.0; m * m]);
        influence(pos, 1.0, &mut solve, &mut minv_full, &mut minv_nn);
        let k_max = points.max(1);
        Impact {
            minv_full,
            minv_nn,
            n,
            m,
            restitution: vec![0.0; k_max],
            rows: vec![0.0; k_max * m],
            rate: vec![0.0; k_max],
            w: vec![0.0; k_max * k_max],
            wf: vec![0.0; k_max * k_max],
            p: vec![0.0; k_max],
            pn: vec![0.0; m],
            idx: Vec::with_capacity(k_max),
            local: vec![0.0; 16 * k_max],
            keep: vec![false; k_max],
            k_max,
        }
    }

    /// Project the velocity `v` (solver order, length ≥ n; `vn` its values
    /// on the nonlinear DOFs) after a converged step: the elements report
    /// their closed, approaching points through
    /// [`ForceElement::active_rows`]. Adds the velocity change to `v` and
    /// `dv` (zeroed first) and returns the kinetic energy removed (≥ 0).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn project(
        &mut self,
        elements: &Elements,
        map: &[Vec<usize>],
        q_local: &[Vec<f64>],
        v_local: &[Vec<f64>],
        vn: &[f64],
        spin: (f64, f64, f64),
        v: &mut [f64],
        dv: &mut [f64],
    ) -> f64 {
        let m = self.m;
        let (t, phi, omega) = spin;
        let mut k = 0;
        for (e, el) in elements.iter().enumerate() {
            if !el.has_multipliers() {
                continue;
            }
            let dofs = map[e].len();
            let room = (self.k_max - k).min(self.local.len() / dofs.max(1));
            let got = el.active_rows(
                &ElementState {
                    t,
                    phi,
                    omega,
                    q: &q_local[e],
                    v: &v_local[e],
                },
                &mut self.local[..room * dofs],
            );
            let e_el = el.impact_restitution();
            for r in 0..got {
                self.restitution[k + r] = e_el;
                let row = &mut self.rows[(k + r) * m..(k + r + 1) * m];
                row.iter_mut().for_each(|x| *x = 0.0);
                for (l, &j) in map[e].iter().enumerate() {
                    row[j] += self.local[r * dofs + l];
                }
            }
            k += got;
        }
        dv[..self.n].iter_mut().for_each(|x| *x = 0.0);
        if k == 0 {
            return 0.0;
        }
        for r in 0..k {
            let row = &self.rows[r * m..(r + 1) * m];
            self.rate[r] = row.iter().zip(vn).map(|(a, b)| a * b).sum();
            self.keep[r] = self.rate[r] > 0.0;
        }
        // active set: drop rows whose impulse would pull (p > 0) and solve
        // again; at most k rounds
        for _ in 0..k {
            self.idx.clear();
            self.idx.extend((0..k).filter(|&r| self.keep[r]));
            let kk = self.idx.len();
            if kk == 0 {
                return 0.0;
            }
            for a in 0..kk {
                let ra = self.idx[a];
                for b in 0..kk {
                    let rb = self.idx[b];
                    let mut s = 0.0;
                    for i in 0..m {
                        let x = self.rows[ra * m + i];
                        if x == 0.0 {
                            continue;
                        }
                        let mut t = 0.0;
                        for j in 0..m {
                            t += self.minv_nn[i * m + j] * self.rows[rb * m + j];
                        }
                        s += x * t;
                    }
                    self.w[a * kk + b] = s;
                    self.wf[a * kk + b] = s;
                }
                self.p[a] = -(1.0 + self.restitution[ra]) * self.rate[ra];
            }
            if !crate::linalg::dense::dense_solve(&mut self.wf[..kk * kk], &mut self.p[..kk], kk) {
                return 0.0;
            }
            let mut pulling = false;
            for a in 0..kk {
                if self.p[a] > 0.0 {
                    self.keep[self.idx[a]] = false;
                    pulling = true;
                }
            }
            if pulling {
                continue;
            }
            // impulse on the nonlinear DOFs: P = Bᵀp; Δv = M⁻¹ P
            let mut loss = 0.0;
            self.pn.iter_mut().for_each(|x| *x = 0.0);
            for a in 0..kk {
                let ra = self.idx[a];
                for i in 0..m {
                    self.pn[i] += self.rows[ra * m + i] * self.p[a];
                }
                loss -= self.p[a] * self.rate[ra];
            }
            let mut quad = 0.0;
            for a in 0..kk {
                for b in 0..kk {
                    quad += self.p[a] * self.w[a * kk + b] * self.p[b];
                }
            }
            loss -= 0.5 * quad;
            for (j, &pj) in self.pn.iter().enumerate() {
                if pj != 0.0 {
                    let col = &self.minv_full[j * self.n..(j + 1) * self.n];
                    for ((vi, di), c) in v.iter_mut().zip(dv.iter_mut()).zip(col) {
                        *vi += c * pj;
                        *di += c * pj;
                    }
                }
            }
            return loss;
        }
        0.0
    }
}
