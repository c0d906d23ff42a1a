//! Alternating frequency–time: the force elements' Fourier coefficients
//! and their exact Jacobian from the coefficients of the nonlinear DOFs.
//!
//! The displacements and velocities are synthesised at N samples of the
//! period, every element is evaluated at each (with its own ∂f/∂q and
//! ∂f/∂q̇), and the forces are analysed back. The Jacobian of coefficient
//! (k, ·) of a force with respect to coefficient (l, ·) of a DOF is a
//! moment of the sampled ∂f/∂q (or ∂f/∂q̇) against cos/sin kτ · cos/sin lτ,
//! i.e. by the product-to-sum rules a combination of the sampled
//! Jacobian's own harmonics k ± l: one transform per nonzero (force, DOF)
//! pair instead of one per unknown — the same numbers as transforming
//! the sampled derivative of every column, to round-off.

use super::crossing::Crossings;
use super::fourier::{cos_index, derivative, Fourier};
use crate::forces::{ElementScratch, Explicit, ForceElement};

/// Buffers of the AFT on m nonlinear DOFs, H harmonics, N samples.
#[derive(Debug)]
pub struct Aft {
    m: usize,
    h: usize,
    n: usize,
    fourier: Fourier,
    /// Per element: local DOF → nonlinear-DOF index.
    map: Vec<Vec<usize>>,
    /// Samples per nonlinear DOF i at [i·N, (i + 1)·N): q, q̇, force.
    q: Vec<f64>,
    v: Vec<f64>,
    f: Vec<f64>,
    /// The (force row, DOF column) pairs some element couples, and the
    /// index of each pair (r·m + d) in them (usize::MAX: none).
    pairs: Vec<(usize, usize)>,
    pair_of: Vec<usize>,
    /// Samples of ∂f/∂q and ∂f/∂q̇ per pair.
    jq: Vec<f64>,
    jv: Vec<f64>,
    /// Per pair, the harmonics 0…2H of the sampled ∂f/∂q and ∂f/∂q̇ at
    /// the last evaluation with the Jacobian: [C_q, S_q, C_v, S_v], each
    /// 2H + 1 long (the moments of [`Fourier::moments`]).
    jh: Vec<f64>,
    scratch: ElementScratch,
    /// Samples of the elements' explicit λ-derivative per nonlinear DOF
    /// ([`explicit_derivative`](Aft::explicit_derivative)), and one
    /// element's force at λ + d there.
    fw: Vec<f64>,
    fplus: Vec<f64>,
    /// Each element's [`Explicit`].
    kinds: Vec<Explicit>,
    /// Whether [`eval`](Aft::eval) with the Jacobian records ∂f/∂Ω of the
    /// [`Explicit::SpinSpeed`] elements into `fw` (the speed parameter),
    /// and whether `fw` holds them now.
    pub record_spin_speed: bool,
    recorded: bool,
    c: Vec<f64>,
    cv: Vec<f64>,
    gc: Vec<f64>,
    gs: Vec<f64>,
    /// The corrections at the switching instants of the state-only
    /// switching elements ([`Crossings`]).
    crossings: Crossings,
    /// The coefficients and (Ω, ω) of the last evaluation with the
    /// Jacobian, where [`along`](Self::along) is needed.
    last: (Vec<f64>, (f64, f64)),
}

/// The elements' ∂f/∂q and ∂f/∂q̇ along an orbit ([`Aft::along`]).
pub struct Along<'a> {
    aft: &'a Aft,
    elements: &'a [Box<dyn ForceElement>],
    scratch: ElementScratch,
    basis: Vec<f64>,
    q: Vec<f64>,
}

impl Along<'_> {
    /// The impulses (τ, pair, D_q, D_v) by τ ∈ [0, 2π)
    /// ([`Crossings::impulses`]).
    pub fn impulses(&self) -> &[(f64, usize, f64, f64)] {
        self.aft.crossings.impulses()
    }

    /// ∂f/∂q and ∂f/∂q̇ of every (force, DOF) pair at τ on the orbit into
    /// `jq`, `jv` (one per pair).
    pub fn jacobians(&mut self, tau: f64, jq: &mut [f64], jv: &mut [f64]) {
        let a = self.aft;
        let (m, h, nc) = (a.m, a.h, 2 * a.h + 1);
        let (z, (spin, omega)) = (&a.last.0, a.last.1);
        let (b0, b1) = self.basis.split_at_mut(nc);
        b0[0] = 1.0;
        b1[0] = 0.0;
        for k in 1..=h {
            let i = cos_index(k);
            let (sn, cs) = (k as f64 * tau).sin_cos();
            (b0[i], b0[i + 1]) = (cs, sn);
            (b1[i], b1[i + 1]) = (-(k as f64) * sn, k as f64 * cs);
        }
        for i in 0..m {
            let (mut x, mut v) = (0.0, 0.0);
            for c in 0..nc {
                x += z[c * m + i] * b0[c];
                v += z[c * m + i] * b1[c];
            }
            self.q[i] = x;
            self.q[m + i] = omega * v;
        }
        jq.fill(0.0);
        jv.fill(0.0);
        let t = tau / omega;
        for (e, el) in self.elements.iter().enumerate() {
            let loc = &a.map[e];
            for (l, &i) in loc.iter().enumerate() {
                self.scratch.q[e][l] = self.q[i];
                self.scratch.v[e][l] = self.q[m + i];
            }
            self.scratch.eval(e, el.as_ref(), t, spin * t, spin);
            let me = loc.len();
            for (l, &r) in loc.iter().enumerate() {
                for (l2, &d) in loc.iter().enumerate() {
                    let p = a.pair_of[r * m + d];
                    jq[p] += self.scratch.dfdq[e][l * me + l2];
                    jv[p] += self.scratch.dfdv[e][l * me + l2];
                }
            }
        }
    }
}

impl Aft {
    /// For `elements` acting on the nonlinear DOFs `nl` (global indices,
    /// every element DOF among them), H harmonics on N samples.
    pub fn new(elements: &[Box<dyn ForceElement>], nl: &[usize], h: usize, n: usize) -> Aft {
        let m = nl.len();
        let map: Vec<Vec<usize>> = elements
            .iter()
            .map(|e| {
                e.dofs()
                    .iter()
                    .map(|d| {
                        nl.iter()
                            .position(|x| x == d)
                            .expect("element DOF in the set")
                    })
                    .collect()
            })
            .collect();
        let mut pair_of = vec![usize::MAX; m * m];
        let mut pairs = Vec::new();
        for loc in &map {
            for &r in loc {
                for &d in loc {
                    if pair_of[r * m + d] == usize::MAX {
                        pair_of[r * m + d] = pairs.len();
                        pairs.push((r, d));
                    }
                }
            }
        }
        let np = pairs.len();
        Aft {
            m,
            h,
            n,
            fourier: Fourier::new(h, n),
            map,
            q: vec![0.0; m * n],
            v: vec![0.0; m * n],
            f: vec![0.0; m * n],
            jq: vec![0.0; np * n],
            jv: vec![0.0; np * n],
            jh: vec![0.0; np * 4 * (2 * h + 1)],
            pairs,
            pair_of,
            scratch: ElementScratch::new(elements),
            fw: vec![0.0; m * n],
            fplus: vec![0.0; elements.iter().map(|e| e.dofs().len()).max().unwrap_or(0)],
            kinds: elements.iter().map(|e| e.explicit_dependence()).collect(),
            record_spin_speed: false,
            recorded: false,
            c: vec![0.0; 2 * h + 1],
            cv: vec![0.0; 2 * h + 1],
            gc: vec![0.0; 2 * h + 1],
            gs: vec![0.0; 2 * h + 1],
            crossings: Crossings::new(elements, m, h, n),
            last: (vec![0.0; m * (2 * h + 1)], (0.0, 0.0)),
        }
    }

    /// Samples N.
    pub fn samples(&self) -> usize {
        self.n
    }

    /// The (force row, DOF column) pairs of nonlinear-DOF indices some
    /// element couples, and per pair the harmonics 0…2H of its ∂f/∂q and
    /// ∂f/∂q̇ at the last [`eval`](Self::eval) with the Jacobian:
    /// [C_q, S_q, C_v, S_v] (2H + 1 each) with the derivative
    /// g(τ) = C₀ + 2 Σₖ (Cₖ cos kτ + Sₖ sin kτ) — the time-varying
    /// Jacobian the balance's harmonic blocks hold.
    pub fn jacobian_harmonics(&self) -> (&[(usize, usize)], &[f64]) {
        (&self.pairs, &self.jh)
    }

    /// Sampled displacement of nonlinear DOF i after [`eval`](Self::eval).
    pub fn q_samples(&self, i: usize) -> &[f64] {
        &self.q[i * self.n..(i + 1) * self.n]
    }

    /// The force coefficients `fz` (m(2H + 1), coefficient-major: entry
    /// c·m + i) of the elements at the coefficients `z` (same layout), at
    /// spin speed `spin` (φ = spin·t) and base frequency ω; with `jac`,
    /// ∂F/∂z from ∂f/∂q and from ∂f/∂q̇ (row-major nz × nz each; the total
    /// Jacobian is J_q + J_v ∇): the blocks of the coupled (force, DOF)
    /// pairs are written whole, the others — zero — are not touched, so
    /// the buffers must start zeroed (and be used for this AFT only).
    pub fn eval(
        &mut self,
        elements: &[Box<dyn ForceElement>],
        z: &[f64],
        (spin, omega): (f64, f64),
        fz: &mut [f64],
        jac: Option<(&mut [f64], &mut [f64])>,
    ) {
        let (m, n, nc) = (self.m, self.n, 2 * self.h + 1);
        if jac.is_some() && self.crossings.any() {
            self.last.0.copy_from_slice(z);
            self.last.1 = (spin, omega);
        }
        for i in 0..m {
            for (c, cz) in self.c.iter_mut().zip(z.iter().skip(i).step_by(m)) {
                *c = *cz;
            }
            derivative(&self.c, omega, &mut self.cv);
            self.fourier
                .synthesize(&self.c, &mut self.q[i * n..(i + 1) * n]);
            self.fourier
                .synthesize(&self.cv, &mut self.v[i * n..(i + 1) * n]);
        }
        let want = jac.is_some();
        self.f.fill(0.0);
        if want {
            self.jq.fill(0.0);
            self.jv.fill(0.0);
        }
        let record = want && self.record_spin_speed;
        self.recorded = record;
        if record {
            self.fw.fill(0.0);
        }
        let period = std::f64::consts::TAU / omega;
        for j in 0..n {
            let t = period * j as f64 / n as f64;
            for (e, el) in elements.iter().enumerate() {
                let loc = &self.map[e];
                for (l, &i) in loc.iter().enumerate() {
                    self.scratch.q[e][l] = self.q[i * n + j];
                    self.scratch.v[e][l] = self.v[i * n + j];
                }
                if record && self.kinds[e] == Explicit::SpinSpeed {
                    self.scratch
                        .eval_spin_speed(e, el.as_ref(), t, spin * t, spin);
                    for (l, &r) in loc.iter().enumerate() {
                        self.fw[r * n + j] += self.scratch.dfdw[e][l];
                    }
                } else if want {
                    self.scratch.eval(e, el.as_ref(), t, spin * t, spin);
                } else {
                    self.scratch.eval_force(e, el.as_ref(), t, spin * t, spin);
                }
                let me = loc.len();
                for (l, &r) in loc.iter().enumerate() {
                    self.f[r * n + j] += self.scratch.f[e][l];
                    if want {
                        for (l2, &d) in loc.iter().enumerate() {
                            let p = self.pair_of[r * m + d];
                            self.jq[p * n + j] += self.scratch.dfdq[e][l * me + l2];
                            self.jv[p * n + j] += self.scratch.dfdv[e][l * me + l2];
                        }
                    }
                }
            }
        }
        for i in 0..m {
            self.fourier
                .analyse(&self.f[i * n..(i + 1) * n], &mut self.c);
            for (c, &v) in self.c.iter().enumerate() {
                fz[c * m + i] = v;
            }
        }
        let mut jac = jac;
        if let Some((jq, jv)) = &mut jac {
            // every pair's block is written whole, the others stay zero
            for (p, &(r, d)) in self.pairs.iter().enumerate() {
                let jh = &mut self.jh[p * 4 * nc..(p + 1) * 4 * nc];
                self.fourier
                    .moments(&self.jq[p * n..(p + 1) * n], &mut self.gc, &mut self.gs);
                fill_block(jq, (m, self.h), (r, d), (&self.gc, &self.gs));
                jh[..nc].copy_from_slice(&self.gc);
                jh[nc..2 * nc].copy_from_slice(&self.gs);
                self.fourier
                    .moments(&self.jv[p * n..(p + 1) * n], &mut self.gc, &mut self.gs);
                fill_block(jv, (m, self.h), (r, d), (&self.gc, &self.gs));
                jh[2 * nc..3 * nc].copy_from_slice(&self.gc);
                jh[3 * nc..].copy_from_slice(&self.gs);
            }
        }
        if self.crossings.any() {
            self.crossings.apply(
                elements,
                &self.map,
                &mut self.scratch,
                &mut self.fourier,
                z,
                omega,
                fz,
                jac.map(|(jq, jv)| (jq, jv, &mut self.jh[..], &self.pair_of[..])),
            );
        }
    }

    /// The elements' Jacobian along the orbit of the last
    /// [`eval`](Self::eval) with the Jacobian, evaluated at any instant
    /// and with its impulses at the switching instants: what the
    /// monodromy integrates where J(t) jumps (its series would ring).
    /// None when no switching instant is corrected on this orbit.
    pub fn along<'a>(&'a self, elements: &'a [Box<dyn ForceElement>]) -> Option<Along<'a>> {
        if !self.crossings.any() || self.crossings.impulses().is_empty() {
            return None;
        }
        Some(Along {
            aft: self,
            elements,
            scratch: ElementScratch::new(elements),
            basis: vec![0.0; 2 * (2 * self.h + 1)],
            q: vec![0.0; 2 * self.m],
        })
    }

    /// Whether some element's switching instants are corrected
    /// ([`Crossings`]): then ∂F/∂λ has their share
    /// ([`crossing_rate`](Self::crossing_rate)).
    pub fn corrects_crossings(&self) -> bool {
        self.crossings.any()
    }

    /// The crossing corrections' share of ∂F/∂λ at fixed z less what the
    /// velocity part ω′ J_v D z counts of them, into `out`, after
    /// [`eval`](Self::eval) with the Jacobian at the same (z, ω);
    /// `domega` the rate ω′, `d` the step in λ.
    pub fn crossing_rate(
        &mut self,
        elements: &[Box<dyn ForceElement>],
        z: &[f64],
        (omega, domega, d): (f64, f64, f64),
        out: &mut [f64],
    ) {
        self.crossings.lambda_rate(
            elements,
            &self.map,
            &mut self.scratch,
            &mut self.fourier,
            z,
            (omega, domega, d),
            out,
        );
    }

    /// The coefficients of ∂F/∂λ at fixed samples (q, q̇) into `fz` — the
    /// explicit part of the force's derivative in a parameter λ that moves
    /// the spin Ω and the base frequency ω at rates (Ω′, ω′) = `rates`
    /// (the velocities' part, J_v ∂q̇/∂λ, is the caller's) — at the samples
    /// of the last [`eval`](Self::eval), with the same (Ω, ω). At sample
    /// τ_j the time is t_j = τ_j/ω and the angle φ_j = Ω t_j, so
    /// ∂t_j/∂λ = −t_j ω′/ω and ∂φ_j/∂λ = t_j (Ω′ − Ω ω′/ω), zero when λ is
    /// the speed: the period's angles stay put. Per element by its
    /// [`Explicit`]: nothing for a force of the state alone; Ω′ ∂f/∂Ω as
    /// the last `eval` with the Jacobian recorded it
    /// ([`record_spin_speed`](Self::record_spin_speed), for the speed);
    /// otherwise a central difference of the element's force in λ with
    /// step `d` (t, φ and Ω moved together). Returns false, `fz`
    /// untouched, when no element has an explicit dependence.
    pub fn explicit_derivative(
        &mut self,
        elements: &[Box<dyn ForceElement>],
        (spin, omega): (f64, f64),
        (dspin, domega): (f64, f64),
        d: f64,
        fz: &mut [f64],
    ) -> bool {
        if self.kinds.iter().all(|k| *k == Explicit::StateOnly) {
            return false;
        }
        let (m, n) = (self.m, self.n);
        let recorded = self.recorded;
        if recorded {
            self.fw.iter_mut().for_each(|x| *x *= dspin);
        } else {
            self.fw.fill(0.0);
        }
        let differenced = |k: Explicit| match k {
            Explicit::StateOnly => false,
            Explicit::SpinSpeed => !recorded,
            Explicit::Unknown => true,
        };
        if self.kinds.iter().any(|&k| differenced(k)) {
            let period = std::f64::consts::TAU / omega;
            let (wp, wm) = (omega + domega * d, omega - domega * d);
            let (sp, sm) = (spin + dspin * d, spin - dspin * d);
            for j in 0..n {
                let tau = period * omega * j as f64 / n as f64;
                let (tp, tm) = (tau / wp, tau / wm);
                for (e, el) in elements.iter().enumerate() {
                    if !differenced(self.kinds[e]) {
                        continue;
                    }
                    let loc = &self.map[e];
                    for (l, &i) in loc.iter().enumerate() {
                        self.scratch.q[e][l] = self.q[i * n + j];
                        self.scratch.v[e][l] = self.v[i * n + j];
                    }
                    let me = loc.len();
                    self.scratch.eval_force(e, el.as_ref(), tp, sp * tp, sp);
                    self.fplus[..me].copy_from_slice(&self.scratch.f[e]);
                    self.scratch.eval_force(e, el.as_ref(), tm, sm * tm, sm);
                    for (l, &r) in loc.iter().enumerate() {
                        self.fw[r * n + j] += (self.fplus[l] - self.scratch.f[e][l]) / (2.0 * d);
                    }
                }
            }
        }
        self.recorded = false;
        for i in 0..m {
            self.fourier
                .analyse(&self.fw[i * n..(i + 1) * n], &mut self.c);
            for (c, &v) in self.c.iter().enumerate() {
                fz[c * m + i] = v;
            }
        }
        true
    }
}

/// The coefficient block of force row r and DOF column d from the moments
/// (gc, gs) of the sampled derivative (n = 0 … 2H), by product to sum:
/// with w_k = 1 for k = 0, 2 otherwise,
/// (cos k, cos l): w_k/2 (C_{k−l} + C_{k+l}), (cos k, sin l): w_k/2 (S_{l+k} + S_{l−k}),
/// (sin k, cos l): S_{k+l} + S_{k−l}, (sin k, sin l): C_{k−l} − C_{k+l},
/// with C₋ₙ = Cₙ and S₋ₙ = −Sₙ. Every entry of the block is written (and
/// no other): the blocks of distinct pairs need no zeroing in between.
fn fill_block(
    mat: &mut [f64],
    (m, h): (usize, usize),
    (r, d): (usize, usize),
    (gc, gs): (&[f64], &[f64]),
) {
    let nz = m * (2 * h + 1);
    let col = |l: usize| cos_index(l) * m + d;
    // k = 0 (w_k/2 = 1/2 of two equal terms), then l = 0 (two equal terms)
    let row = &mut mat[r * nz..(r + 1) * nz];
    row[d] = gc[0];
    for l in 1..=h {
        row[col(l)] = gc[l];
        row[col(l) + m] = gs[l];
    }
    for k in 1..=h {
        let ra = cos_index(k) * m + r;
        let (top, bottom) = mat.split_at_mut((ra + m) * nz);
        let (a, b) = (&mut top[ra * nz..(ra + 1) * nz], &mut bottom[..nz]);
        a[d] = 2.0 * gc[k];
        b[d] = 2.0 * gs[k];
        for l in 1..=h {
            let (cm, cp, sp) = (gc[k.abs_diff(l)], gc[k + l], gs[k + l]);
            // S_{k−l}
            let sm = if k >= l { gs[k - l] } else { -gs[l - k] };
            let c = col(l);
            a[c] = cm + cp;
            a[c + m] = sp - sm;
            b[c] = sp + sm;
            b[c + m] = cm - cp;
        }
    }
}

/// J_q + J_v ∇ into `out` (nz × nz, row-major): the total derivative of
/// the force coefficients, the velocity's coefficients being ∇z.
pub fn total_jacobian(jq: &[f64], jv: &[f64], (m, h): (usize, usize), omega: f64, out: &mut [f64]) {
    let nz = m * (2 * h + 1);
    out[..nz * nz].copy_from_slice(&jq[..nz * nz]);
    // (J_v ∇)[:, a_l] = −lω J_v[:, b_l], (J_v ∇)[:, b_l] = lω J_v[:, a_l]
    for row in 0..nz {
        let (o, v) = (
            &mut out[row * nz..(row + 1) * nz],
            &jv[row * nz..(row + 1) * nz],
        );
        for l in 1..=h {
            let lw = l as f64 * omega;
            let (a, b) = (cos_index(l) * m, (cos_index(l) + 1) * m);
            for d in 0..m {
                o[a + d] -= lw * v[b + d];
                o[b + d] += lw * v[a + d];
            }
        }
    }
}
