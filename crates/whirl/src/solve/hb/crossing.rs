//! The AFT across switching instants: the exact Fourier coefficients of a
//! force whose law changes where an element's switching function changes
//! sign (a loose support locking, paper 002 eqs. 9–10), rather than the
//! sampled ones.
//!
//! Sampled at N points, a force that jumps by J₀ at an instant t_s between
//! two samples has coefficients off by O(J₀/N), and the error jumps as t_s
//! passes a sample: the balance R(z) is then discontinuous in z on a scale
//! of 1/N, and the corrector settles on none of the steps (paper 002's
//! loose pedestal: its damping switches from c₂ to c₁ at the stop, and the
//! branch stopped at 117.5 rad/s). A kink (a jump J₁ in df/dt, the
//! stiffness switching) leaves R continuous but its Jacobian jumping.
//!
//! The correction (Eckhoff's, as in spectral methods for piecewise-smooth
//! functions): with s₀ the periodic sawtooth of unit jump at t_s and s₁ its
//! integral (a unit jump in slope), f − J₀s₀ − J₁s₁ is smooth to its second
//! derivative, so its samples give its coefficients to O(N⁻³); the
//! sawtooths' own are known exactly. Per crossing the coefficients gain
//! J₀E₀ + J₁E₁, Eₙ the exact minus the sampled coefficients of sₙ. The
//! crossing is located on the switching function along the Fourier series
//! of the state (Illinois' method between the two samples), the one-sided
//! forces and Jacobians come from the element evaluated just before and
//! just after it (extrapolated back to t_s with their own Jacobians), and
//! the Jacobian of the correction is exact but for the elements' second
//! derivatives: moving t_s moves the jump, an impulse J₀ ∇gᵀ/ġ δ(t − t_s)
//! in the time-varying Jacobian (the saltation Hill's and the monodromy's
//! linearisation then see), plus terms of order E₀ and E₁.
//!
//! Only for elements whose force and switches are functions of the state
//! alone ([`Explicit::StateOnly`]): a contact's switches turn with the spin
//! angle, and its sampled balance is left as it was.

use super::fourier::{cos_index, Fourier};
use crate::forces::{ElementScratch, Explicit, ForceElement};
use std::f64::consts::{PI, TAU};

/// Where [`Crossings::apply`] adds to the Jacobian: ∂F/∂z from q and from
/// q̇ (nz × nz each), the Jacobian's harmonics and the AFT's pair indices.
pub type JacobianOut<'a> = (&'a mut [f64], &'a mut [f64], &'a mut [f64], &'a [usize]);

/// Buffers of the corrections for the switching elements of one AFT.
#[derive(Debug)]
pub struct Crossings {
    /// The corrected elements: (index, switching functions).
    which: Vec<(usize, usize)>,
    h: usize,
    n: usize,
    m: usize,
    /// The element's DOFs' coefficients (DOF-major, 2H + 1 each) and their
    /// τ-derivatives.
    zl: Vec<f64>,
    dzl: Vec<f64>,
    /// cos/sin kτ and their first four τ-derivatives at one instant.
    basis: [Vec<f64>; 5],
    /// Switch values at the samples (N × switches) and at one state.
    gsamp: Vec<f64>,
    gone: Vec<f64>,
    /// One-sided forces and Jacobians (before, after).
    side_f: [Vec<f64>; 2],
    side_jq: [Vec<f64>; 2],
    side_jv: [Vec<f64>; 2],
    /// q and its first four time derivatives at the crossing (element DOFs).
    at: [Vec<f64>; 5],
    /// ∂g/∂q, ∂g/∂q̇ of the crossing switch.
    gq: Vec<f64>,
    gv: Vec<f64>,
    /// The jumps J₀ … J₃ of f and its first three time derivatives per
    /// element DOF.
    jump: [Vec<f64>; 4],
    /// The sawtooths' errors E₀, E₁, E₂ and the sampled sawtooth.
    e: [Vec<f64>; 3],
    w: Vec<f64>,
    wc: Vec<f64>,
    /// The corrections' J_v entries times D z per row at the last
    /// evaluation with the Jacobian ([`lambda_rate`](Self::lambda_rate)).
    vdz: Vec<f64>,
    /// Force coefficients of a correction alone (λ-derivative).
    fc: [Vec<f64>; 2],
    /// The impulses of the last evaluation with the Jacobian, by τ:
    /// (τ_s, pair, D_q, D_v) with J₀ ∇gᵀ/ġ δ(t − t_s) in ∂f/∂q, ∂f/∂q̇
    /// (the saltation of the monodromy, [`impulses`](Self::impulses)).
    impulses: Vec<(f64, usize, f64, f64)>,
}

impl Crossings {
    /// For the switching, state-only `elements` of an AFT on m nonlinear
    /// DOFs, H harmonics, N samples.
    pub fn new(elements: &[Box<dyn ForceElement>], m: usize, h: usize, n: usize) -> Crossings {
        let which: Vec<(usize, usize)> = elements
            .iter()
            .enumerate()
            .filter(|(_, e)| e.n_switches() > 0 && e.explicit_dependence() == Explicit::StateOnly)
            .map(|(i, e)| (i, e.n_switches()))
            .collect();
        let me = which
            .iter()
            .map(|&(i, _)| elements[i].dofs().len())
            .max()
            .unwrap_or(0);
        let ns = which.iter().map(|w| w.1).max().unwrap_or(0);
        let nc = 2 * h + 1;
        let v = |k: usize| vec![0.0; k];
        let used = !which.is_empty();
        let nz = if used { m * nc } else { 0 };
        Crossings {
            h,
            n,
            m,
            zl: v(me * nc),
            dzl: v(me * nc),
            basis: [v(nc), v(nc), v(nc), v(nc), v(nc)],
            gsamp: v(if used { n * ns } else { 0 }),
            gone: v(ns),
            side_f: [v(me), v(me)],
            side_jq: [v(me * me), v(me * me)],
            side_jv: [v(me * me), v(me * me)],
            at: [v(me), v(me), v(me), v(me), v(me)],
            gq: v(me),
            gv: v(me),
            jump: [v(me), v(me), v(me), v(me)],
            e: [v(nc), v(nc), v(nc)],
            w: v(if used { n } else { 0 }),
            wc: v(nc),
            vdz: v(nz),
            fc: [v(nz), v(nz)],
            // at most one crossing per sample interval and switch
            impulses: Vec::with_capacity(
                which
                    .iter()
                    .map(|&(i, ns)| n * ns * elements[i].dofs().len().pow(2))
                    .sum(),
            ),
            which,
        }
    }

    /// Whether any element is corrected.
    pub fn any(&self) -> bool {
        !self.which.is_empty()
    }

    /// Adds the corrections of every crossing of the coefficients `z` at
    /// base frequency ω to the force coefficients `fz`; with `jac`, to
    /// ∂F/∂z from q and q̇ (`jq`, `jv`, nz × nz) and the impulses to the
    /// Jacobian's harmonics `jh` (the AFT's layout, pairs `pair_of`).
    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &mut self,
        elements: &[Box<dyn ForceElement>],
        map: &[Vec<usize>],
        scratch: &mut ElementScratch,
        fourier: &mut Fourier,
        z: &[f64],
        omega: f64,
        fz: &mut [f64],
        mut jac: Option<JacobianOut<'_>>,
    ) {
        if jac.is_some() {
            self.vdz.fill(0.0);
            self.impulses.clear();
        }
        for wi in 0..self.which.len() {
            let (e, ns) = self.which[wi];
            let el = elements[e].as_ref();
            let loc = &map[e];
            self.gather(loc, z);
            // the switches at the samples
            for j in 0..self.n {
                let tau = TAU * j as f64 / self.n as f64;
                self.state_at(tau, omega, loc.len());
                self.put_state(scratch, e);
                el.switches(&scratch.state(e, tau / omega, 0.0, 0.0), &mut self.gone);
                self.gsamp[j * ns..(j + 1) * ns].copy_from_slice(&self.gone[..ns]);
            }
            for j in 0..self.n {
                let j1 = (j + 1) % self.n;
                for i in 0..ns {
                    let (g0, g1) = (self.gsamp[j * ns + i], self.gsamp[j1 * ns + i]);
                    if (g0 > 0.0) == (g1 > 0.0) {
                        continue;
                    }
                    let span = (
                        TAU * j as f64 / self.n as f64,
                        TAU * (j + 1) as f64 / self.n as f64,
                    );
                    let jac = jac
                        .as_mut()
                        .map(|(a, b, c, d)| (&mut **a, &mut **b, &mut **c, *d));
                    self.crossing(
                        el,
                        (e, loc),
                        scratch,
                        fourier,
                        (span, (g0, g1), i),
                        z,
                        omega,
                        fz,
                        jac,
                    );
                }
            }
        }
        self.impulses.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    }

    /// The impulses (τ_s, pair, D_q, D_v) of the last [`apply`](Self::apply)
    /// with the Jacobian, by τ_s ∈ [0, 2π): the elements' ∂f/∂q and ∂f/∂q̇
    /// hold D δ(t − t_s) there, D = J₀ ∇gᵀ/ġ.
    pub fn impulses(&self) -> &[(f64, usize, f64, f64)] {
        &self.impulses
    }

    /// The corrections' share of ∂F/∂λ at fixed z, less what the velocity
    /// part ω′ J_v D z of the caller already counts of them, into `out`
    /// (nz), for a parameter moving ω at rate `domega`: a central
    /// difference of the corrections in ω (step `d`·ω′), after
    /// [`apply`](Self::apply) with the Jacobian at the same (z, ω).
    #[allow(clippy::too_many_arguments)]
    pub fn lambda_rate(
        &mut self,
        elements: &[Box<dyn ForceElement>],
        map: &[Vec<usize>],
        scratch: &mut ElementScratch,
        fourier: &mut Fourier,
        z: &[f64],
        (omega, domega, d): (f64, f64, f64),
        out: &mut [f64],
    ) {
        let step = domega * d;
        let mut fc = std::mem::take(&mut self.fc);
        for (side, f) in fc.iter_mut().enumerate() {
            f.fill(0.0);
            let w = if side == 0 {
                omega + step
            } else {
                omega - step
            };
            self.apply(elements, map, scratch, fourier, z, w, f, None);
        }
        for (i, o) in out.iter_mut().enumerate() {
            *o = (fc[0][i] - fc[1][i]) / (2.0 * d) - domega * self.vdz[i];
        }
        self.fc = fc;
    }

    fn gather(&mut self, loc: &[usize], z: &[f64]) {
        let (m, h, nc) = (self.m, self.h, 2 * self.h + 1);
        for (l, &d) in loc.iter().enumerate() {
            for c in 0..nc {
                self.zl[l * nc + c] = z[c * m + d];
            }
            self.dzl[l * nc] = 0.0;
            for k in 1..=h {
                let a = cos_index(k);
                self.dzl[l * nc + a] = k as f64 * z[(a + 1) * m + d];
                self.dzl[l * nc + a + 1] = -(k as f64) * z[a * m + d];
            }
        }
    }

    /// The basis and its τ-derivatives at τ, and the element's q and its
    /// first four time derivatives there (me DOFs).
    fn state_at(&mut self, tau: f64, omega: f64, me: usize) {
        let nc = 2 * self.h + 1;
        let [b0, b1, b2, b3, b4] = &mut self.basis;
        b0[0] = 1.0;
        (b1[0], b2[0], b3[0], b4[0]) = (0.0, 0.0, 0.0, 0.0);
        for k in 1..=self.h {
            let i = cos_index(k);
            let kf = k as f64;
            let (sn, cs) = (kf * tau).sin_cos();
            (b0[i], b0[i + 1]) = (cs, sn);
            (b1[i], b1[i + 1]) = (-kf * sn, kf * cs);
            (b2[i], b2[i + 1]) = (-kf * kf * cs, -kf * kf * sn);
            let k3 = kf * kf * kf;
            (b3[i], b3[i + 1]) = (k3 * sn, -k3 * cs);
            (b4[i], b4[i + 1]) = (k3 * kf * cs, k3 * kf * sn);
        }
        let mut scale = 1.0;
        for (b, at) in self.basis.iter().zip(self.at.iter_mut()) {
            for (l, x) in at[..me].iter_mut().enumerate() {
                let zl = &self.zl[l * nc..(l + 1) * nc];
                *x = scale * zl.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
            }
            scale *= omega;
        }
    }

    /// q and q̇ of the last [`state_at`](Self::state_at) into the element's
    /// scratch.
    fn put_state(&self, scratch: &mut ElementScratch, e: usize) {
        let me = scratch.q[e].len();
        scratch.q[e].copy_from_slice(&self.at[0][..me]);
        scratch.v[e].copy_from_slice(&self.at[1][..me]);
    }

    /// Switch i at τ along the series.
    fn switch_at(
        &mut self,
        el: &dyn ForceElement,
        e: usize,
        scratch: &mut ElementScratch,
        (tau, omega, i): (f64, f64, usize),
    ) -> f64 {
        self.state_at(tau, omega, scratch.q[e].len());
        self.put_state(scratch, e);
        el.switches(&scratch.state(e, tau / omega, 0.0, 0.0), &mut self.gone);
        self.gone[i]
    }

    /// One crossing of switch i between the samples at `span` (values g₀,
    /// g₁): locate it, and add its corrections.
    #[allow(clippy::too_many_arguments)]
    fn crossing(
        &mut self,
        el: &dyn ForceElement,
        (e, loc): (usize, &[usize]),
        scratch: &mut ElementScratch,
        fourier: &mut Fourier,
        ((mut a, mut b), (mut fa, mut fb), i): ((f64, f64), (f64, f64), usize),
        z: &[f64],
        omega: f64,
        fz: &mut [f64],
        jac: Option<JacobianOut<'_>>,
    ) {
        let me = loc.len();
        let (h, n, m, nc) = (self.h, self.n, self.m, 2 * self.h + 1);
        let after = fb > 0.0;
        // Illinois' method on the bracket [a, b]
        let mut ts = 0.5 * (a + b);
        let mut last = 0;
        for _ in 0..100 {
            let mut c = (a * fb - b * fa) / (fb - fa);
            if !(c > a && c < b) {
                c = 0.5 * (a + b);
            }
            let moved = (c - ts).abs();
            ts = c;
            let fc = self.switch_at(el, e, scratch, (c, omega, i));
            if fc == 0.0 || moved < 1e-15 * TAU {
                break;
            }
            if (fc > 0.0) == after {
                (b, fb) = (c, fc);
                if last == -1 {
                    fa *= 0.5;
                }
                last = -1;
            } else {
                (a, fa) = (c, fc);
                if last == 1 {
                    fb *= 0.5;
                }
                last = 1;
            }
            if b - a < 1e-15 * TAU {
                break;
            }
        }
        // the one-sided forces and Jacobians, a small fraction of a sample
        // interval either side, extrapolated back to t_s
        let eps = 1e-6 * TAU / n as f64;
        let mut gside = [0.0; 2];
        for (s, sign) in [(0usize, -1.0), (1, 1.0)] {
            gside[s] = self.switch_at(el, e, scratch, (ts + sign * eps, omega, i));
            scratch.eval(e, el, (ts + sign * eps) / omega, 0.0, 0.0);
            self.side_f[s][..me].copy_from_slice(&scratch.f[e]);
            self.side_jq[s][..me * me].copy_from_slice(&scratch.dfdq[e]);
            self.side_jv[s][..me * me].copy_from_slice(&scratch.dfdv[e]);
            for l in 0..me {
                let mut fd = 0.0;
                for l2 in 0..me {
                    fd += self.side_jq[s][l * me + l2] * self.at[1][l2]
                        + self.side_jv[s][l * me + l2] * self.at[2][l2];
                }
                self.side_f[s][l] -= sign * eps / omega * fd;
            }
        }
        if (gside[0] > 0.0) == after || (gside[1] > 0.0) != after {
            // a grazing touch the bracket cannot resolve: left sampled
            return;
        }
        let gdot = (gside[1] - gside[0]) / (2.0 * eps / omega);
        // the state at t_s, the switch's gradient there
        self.state_at(ts, omega, me);
        self.put_state(scratch, e);
        for l in 0..me {
            let zl = &self.zl[l * nc..(l + 1) * nc];
            let amp: f64 = zl.iter().map(|x| x.abs()).sum();
            let vamp: f64 = omega
                * self.dzl[l * nc..(l + 1) * nc]
                    .iter()
                    .map(|x| x.abs())
                    .sum::<f64>();
            for (part, scale) in [(0, amp), (1, vamp)] {
                let step = 1e-6 * scale.max(1e-300) + 1e-300;
                let x0 = if part == 0 {
                    scratch.q[e][l]
                } else {
                    scratch.v[e][l]
                };
                let mut g = [0.0; 2];
                for (k, sgn) in [(0usize, 1.0), (1, -1.0)] {
                    if part == 0 {
                        scratch.q[e][l] = x0 + sgn * step;
                    } else {
                        scratch.v[e][l] = x0 + sgn * step;
                    }
                    el.switches(&scratch.state(e, ts / omega, 0.0, 0.0), &mut self.gone);
                    g[k] = self.gone[i];
                }
                if part == 0 {
                    scratch.q[e][l] = x0;
                    self.gq[l] = (g[0] - g[1]) / (2.0 * step);
                } else {
                    scratch.v[e][l] = x0;
                    self.gv[l] = (g[0] - g[1]) / (2.0 * step);
                }
            }
        }
        // the jumps J₀ = f⁺ − f⁻ and of its time derivatives,
        // Jₙ = ΔJ_q q⁽ⁿ⁾ + ΔJ_v q⁽ⁿ⁺¹⁾ (n = 1 … 3; the elements' second
        // derivatives left out: exact for a piecewise-linear law)
        for l in 0..me {
            self.jump[0][l] = self.side_f[1][l] - self.side_f[0][l];
            for order in 1..4 {
                let mut jn = 0.0;
                for l2 in 0..me {
                    let dq = self.side_jq[1][l * me + l2] - self.side_jq[0][l * me + l2];
                    let dv = self.side_jv[1][l * me + l2] - self.side_jv[0][l * me + l2];
                    jn += dq * self.at[order][l2] + dv * self.at[order + 1][l2];
                }
                self.jump[order][l] = jn;
            }
        }
        // Eₙ: the sawtooths' exact coefficients less their samples'. With
        // x = τ − τ_s ∈ [0, 2π): s₀ = 1/2 − x/2π = Σ sin kx/(πk) (unit jump),
        // s₁ = −(π²/6 − πx/2 + x²/4)/(πω) = −Σ cos kx/(πk²ω) (unit jump of
        // the slope in t), s₂ = −(π²x/6 − πx²/4 + x³/12)/(πω²) =
        // −Σ sin kx/(πk³ω²) (of the second derivative)
        let tau_s = ts;
        for order in 0..3 {
            for (j, w) in self.w.iter_mut().enumerate() {
                let x = (TAU * j as f64 / n as f64 - tau_s).rem_euclid(TAU);
                *w = match order {
                    0 => 0.5 - x / TAU,
                    1 => -(PI * PI / 6.0 - PI * x / 2.0 + x * x / 4.0) / (PI * omega),
                    _ => {
                        -(PI * PI * x / 6.0 - PI * x * x / 4.0 + x * x * x / 12.0)
                            / (PI * omega * omega)
                    }
                };
            }
            fourier.analyse(&self.w, &mut self.wc);
            let ex = &mut self.e[order];
            ex[0] = -self.wc[0];
            for k in 1..=h {
                let c = cos_index(k);
                let kf = k as f64;
                let (sn, cs) = (kf * tau_s).sin_cos();
                let (ea, eb) = match order {
                    0 => (-sn / (PI * kf), cs / (PI * kf)),
                    1 => (-cs / (PI * kf * kf * omega), -sn / (PI * kf * kf * omega)),
                    _ => {
                        let d = PI * kf * kf * kf * omega * omega;
                        (sn / d, -cs / d)
                    }
                };
                ex[c] = ea - self.wc[c];
                ex[c + 1] = eb - self.wc[c + 1];
            }
        }
        for (l, &r) in loc.iter().enumerate() {
            for c in 0..nc {
                fz[c * m + r] += (0..3).map(|o| self.jump[o][l] * self.e[o][c]).sum::<f64>();
            }
        }
        let Some((jq, jv, jh, pair_of)) = jac else {
            return;
        };
        let nz = m * nc;
        let period = TAU / omega;
        let [b0, b1, b2, ..] = &self.basis;
        // D z at the column coefficients, for the λ-derivative's bookkeeping
        let dzc = |c: usize, d: usize| -> f64 {
            if c == 0 {
                0.0
            } else {
                let k = c.div_ceil(2);
                let a = cos_index(k);
                if c == a {
                    k as f64 * z[(a + 1) * m + d]
                } else {
                    -(k as f64) * z[a * m + d]
                }
            }
        };
        let j0 = &self.jump[0];
        for (l, &r) in loc.iter().enumerate() {
            for (l2, &d) in loc.iter().enumerate() {
                let dq = self.side_jq[1][l * me + l2] - self.side_jq[0][l * me + l2];
                let dv = self.side_jv[1][l * me + l2] - self.side_jv[0][l * me + l2];
                // the impulse J₀ ∇gᵀ/ġ δ(t − t_s)
                let (iq, iv) = if gdot != 0.0 {
                    (j0[l] * self.gq[l2] / gdot, j0[l] * self.gv[l2] / gdot)
                } else {
                    (0.0, 0.0)
                };
                // E₂'s share of moving t_s: −E₂ J₃ ∇gᵀ/ġ (those of E₀, E₁
                // cancel against the next order's, ∂Eₙ/∂t_s = −Eₙ₋₁)
                let (tq, tv) = if gdot != 0.0 {
                    let j3 = self.jump[3][l];
                    (j3 * self.gq[l2] / gdot, j3 * self.gv[l2] / gdot)
                } else {
                    (0.0, 0.0)
                };
                for c in 0..nc {
                    let wc = if c == 0 { 1.0 } else { 2.0 } * b0[c] / period;
                    let [e0, e1, e2] = [self.e[0][c], self.e[1][c], self.e[2][c]];
                    let row = (c * m + r) * nz;
                    // Σₙ Eₙ (ΔJ_q φ⁽ⁿ⁾ + ΔJ_v φ⁽ⁿ⁺¹⁾) at t_s: on z through
                    // b₀ (J_q), on the velocities' coefficients through
                    // b₀, ω b₁, ω² b₂ (J_v)
                    let aq = wc * iq + e0 * dq - e2 * tq;
                    let av = wc * iv + e0 * dv + e1 * dq - e2 * tv;
                    let a1 = omega * (e1 * dv + e2 * dq);
                    let a2 = omega * omega * e2 * dv;
                    let mut vd = 0.0;
                    for c2 in 0..nc {
                        let col = c2 * m + d;
                        jq[row + col] += aq * b0[c2];
                        let add = av * b0[c2] + a1 * b1[c2] + a2 * b2[c2];
                        jv[row + col] += add;
                        vd += add * dzc(c2, d);
                    }
                    self.vdz[c * m + r] += vd;
                }
                // the impulse in the Jacobian's harmonics [C_q, S_q, C_v, S_v]
                let p = pair_of[r * m + d];
                if self.impulses.len() < self.impulses.capacity() && (iq != 0.0 || iv != 0.0) {
                    self.impulses.push((tau_s.rem_euclid(TAU), p, iq, iv));
                }
                let n2 = 2 * h + 1;
                let hp = &mut jh[p * 4 * n2..(p + 1) * 4 * n2];
                for k in 0..n2 {
                    let (sn, cs) = (k as f64 * tau_s).sin_cos();
                    hp[k] += iq * cs / period;
                    hp[n2 + k] += iq * sn / period;
                    hp[2 * n2 + k] += iv * cs / period;
                    hp[3 * n2 + k] += iv * sn / period;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::aft::{total_jacobian, Aft};
    use crate::forces::looseness::Looseness;
    use crate::forces::ForceElement;

    fn loose() -> Vec<Box<dyn ForceElement>> {
        vec![Box::new(Looseness::new(
            "l",
            0,
            None,
            3e-3,
            (1e7, 350.0),
            (2.2e8, 500.0),
        ))]
    }

    /// An orbit crossing both stops: x = 1e-3 + 2.5e-3 cos τ + 4e-4 sin 2τ …
    fn orbit(h: usize) -> Vec<f64> {
        let mut z = vec![0.0; 2 * h + 1];
        z[0] = 1.0e-3;
        z[1] = 2.5e-3;
        z[4] = 4e-4;
        z[5] = -3e-4;
        z
    }

    fn coefficients(h: usize, n: usize, z: &[f64], jac: bool) -> (Vec<f64>, Vec<f64>) {
        let els = loose();
        let mut aft = Aft::new(&els, &[0], h, n);
        let nz = 2 * h + 1;
        let mut fz = vec![0.0; nz];
        let (mut jq, mut jv) = (vec![0.0; nz * nz], vec![0.0; nz * nz]);
        let omega = 150.0;
        aft.eval(
            &els,
            z,
            (omega, omega),
            &mut fz,
            jac.then_some((&mut jq[..], &mut jv[..])),
        );
        let mut jt = vec![0.0; nz * nz];
        if jac {
            total_jacobian(&jq, &jv, (1, h), omega, &mut jt);
        }
        (fz, jt)
    }

    /// The corrected coefficients on 64 samples against the sampled ones
    /// on 2^18 (whose error, O(1/N) at the jumps, is ~1e-6 of the force).
    #[test]
    fn corrected_coefficients_match_a_fine_sampling() {
        let h = 5;
        let z = orbit(h);
        let (fine, _) = coefficients(h, 1 << 18, &z, false);
        let (coarse, _) = coefficients(h, 64, &z, false);
        let scale = fine.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (a, b) in coarse.iter().zip(&fine) {
            assert!((a - b).abs() < 1e-5 * scale, "{a} vs {b} (scale {scale})");
        }
    }

    /// The Jacobian against central differences of the corrected
    /// coefficients.
    #[test]
    fn corrected_jacobian_matches_differences() {
        let h = 5;
        let nz = 2 * h + 1;
        let z = orbit(h);
        let (_, jt) = coefficients(h, 64, &z, true);
        let d = 1e-9;
        let big = jt.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mut worst = 0.0f64;
        for col in 0..nz {
            let (mut zp, mut zm) = (z.clone(), z.clone());
            zp[col] += d;
            zm[col] -= d;
            let (fp, _) = coefficients(h, 64, &zp, false);
            let (fm, _) = coefficients(h, 64, &zm, false);
            for row in 0..nz {
                let fd = (fp[row] - fm[row]) / (2.0 * d);
                let an = jt[row * nz + col];
                worst = worst.max((fd - an).abs() / big);
            }
        }
        assert!(worst < 1e-7, "{worst:e}");
    }
}

#[cfg(test)]
mod along_tests {
    use super::super::aft::Aft;
    use super::super::monodromy::multipliers;
    use crate::forces::looseness::Looseness;
    use crate::forces::{ElementScratch, ForceElement};
    use faer::Mat;

    /// The monodromy along a switching orbit (J(t) from the element, the
    /// saltation at each crossing) against a second method: central
    /// differences of the nonlinear flow over one period. The orbit
    /// x = x₀ + a cos τ + b sin 3τ of a mass on the locked stiffness k₂
    /// with a loose support (k₁, c₁ for 0 ≤ x ≤ δ_L; c₂ ≠ c₁: the
    /// damping force jumps at x = 0) is made exact by the forcing
    /// F(t) = m ẍ + c ẋ + k₂ x − f(x, ẋ); the flow is integrated by RK4
    /// with 2·10⁵ steps a period (its O(h) error at the two jumps:
    /// ~1e-5 of Φ). Multipliers agree to 1e-4.
    #[test]
    fn monodromy_along_a_switching_orbit_matches_the_flow() {
        let (m, c, k2, omega) = (58.0, 40.0, 2.2e8, 100.0);
        let els: Vec<Box<dyn ForceElement>> = vec![Box::new(Looseness::new(
            "l",
            0,
            None,
            3e-3,
            (1e7, 350.0),
            (k2, 500.0),
        ))];
        let h = 5;
        let nc = 2 * h + 1;
        let mut z = vec![0.0; nc];
        z[0] = 1.0e-5;
        z[1] = 3.0e-5;
        z[6] = 4.0e-6;
        let mut aft = Aft::new(&els, &[0], h, 64);
        let mut fz = vec![0.0; nc];
        let (mut jq, mut jv) = (vec![0.0; nc * nc], vec![0.0; nc * nc]);
        aft.eval(&els, &z, (omega, omega), &mut fz, Some((&mut jq, &mut jv)));
        let mut along = aft.along(&els).expect("the orbit crosses x = 0");
        assert_eq!(along.impulses().len(), 2);
        let one = |x: f64| Mat::<f64>::from_fn(1, 1, |_, _| x);
        let mu = multipliers(
            (&one(m), &one(c), &one(k2)),
            &[0],
            aft.jacobian_harmonics(),
            (h, omega),
            f64::INFINITY,
            &mut realfft::RealFftPlanner::new(),
            Some(&mut along),
        )
        .expect("converges");
        // the flow
        let series = |tau: f64| -> (f64, f64, f64) {
            let (mut x, mut v, mut a) = (z[0], 0.0, 0.0);
            for k in 1..=h {
                let kf = k as f64;
                let (sn, cs) = (kf * tau).sin_cos();
                let (ca, cb) = (z[2 * k - 1], z[2 * k]);
                x += ca * cs + cb * sn;
                v += kf * omega * (cb * cs - ca * sn);
                a -= kf * kf * omega * omega * (ca * cs + cb * sn);
            }
            (x, v, a)
        };
        let mut scratch = ElementScratch::new(&els);
        let mut force = |x: f64, v: f64| -> f64 {
            scratch.q[0][0] = x;
            scratch.v[0][0] = v;
            scratch.eval_force(0, els[0].as_ref(), 0.0, 0.0, 0.0);
            scratch.f[0][0]
        };
        let period = std::f64::consts::TAU / omega;
        let steps = 200_000;
        let dt = period / steps as f64;
        let mut flow = |y0: [f64; 2]| -> [f64; 2] {
            // m ÿ + c ẏ + k₂ y = f(y, ẏ) + F(t), F making the orbit exact
            let mut rhs = |t: f64, y: [f64; 2]| -> [f64; 2] {
                let (x, v, a) = series(omega * t);
                let f = m * a + c * v + k2 * x - force(x, v) + force(y[0], y[1]);
                [y[1], (f - c * y[1] - k2 * y[0]) / m]
            };
            let mut y = y0;
            for s in 0..steps {
                let t = s as f64 * dt;
                let k1 = rhs(t, y);
                let k2 = rhs(
                    t + dt / 2.0,
                    [y[0] + dt / 2.0 * k1[0], y[1] + dt / 2.0 * k1[1]],
                );
                let k3 = rhs(
                    t + dt / 2.0,
                    [y[0] + dt / 2.0 * k2[0], y[1] + dt / 2.0 * k2[1]],
                );
                let k4 = rhs(t + dt, [y[0] + dt * k3[0], y[1] + dt * k3[1]]);
                for i in 0..2 {
                    y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
            y
        };
        let (x0, v0, _) = series(0.0);
        let dx = [1e-8, 1e-8 * omega];
        let mut phi = Mat::<f64>::zeros(2, 2);
        for j in 0..2 {
            let (mut p, mut q) = ([x0, v0], [x0, v0]);
            p[j] += dx[j];
            q[j] -= dx[j];
            let (yp, yq) = (flow(p), flow(q));
            for i in 0..2 {
                phi[(i, j)] = (yp[i] - yq[i]) / (2.0 * dx[j]);
            }
        }
        let mut want = crate::linalg::dense::real_eigenvalues(&phi).unwrap();
        want.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        for (a, b) in mu.iter().zip(&want) {
            assert!(
                (a - b).norm() < 1e-4 * b.norm().max(1e-3),
                "{mu:?} vs {want:?}"
            );
        }
    }
}
