//! The contact's `ForceElement` impl: force and Jacobian assembly, commit, multipliers, outputs, switches.

use super::point::PointSums;
use super::{Contact, Friction, NormalLaw};
use crate::forces::{ElementOutput, ElementState, ForceElement};
use crate::model::CONTACT_OUTPUTS;

impl ForceElement for Contact {
    fn name(&self) -> &str {
        &self.name
    }
    fn dofs(&self) -> &[usize] {
        &self.dofs
    }
    fn eval(&self, s: &ElementState<'_>, out: &mut ElementOutput<'_>) {
        let d = self.relative(s.q);
        let dd = self.relative_rate(s.v);
        let jac = out.jacobians();
        let sums = self.point_sums(s, (d, dd), jac, false);
        self.scatter(s, out, sums, jac);
    }

    fn commit(&mut self, s: &ElementState<'_>) {
        let d = self.relative(s.q);
        let dd = self.relative_rate(s.v);
        let stick_slip = matches!(self.friction, Friction::StickSlip { .. });
        let rot = self.rotation(s.phi);
        self.commit_spin_stick(s, d, dd);
        for i in 0..self.geometry.points() {
            let geom = self.geometry.point(i, d, rot);
            // the stick state first: it is evaluated with the history of
            // the step that is being committed
            if stick_slip {
                self.stick[i] = self
                    .point_force_at(i, s.phi, d, dd, s.omega, geom, 0.0)
                    .map_or(0.0, |(p, _)| p.z);
            }
            let (delta, n, _, turn) = geom;
            // an opened point forgets its multiplier (none but for the
            // augmented Lagrangian)
            if self.shifted(i, delta) <= 0.0 {
                self.multiplier[i] = 0.0;
            }
            if delta <= 0.0 {
                // an opened point forgets its impact: the next one latches
                // its own approach velocity δ̇⁻
                self.impact[i] = 0.0;
            } else if self.impact[i] == 0.0 {
                let (rate, _) = self.rate(dd, s.omega, n, turn);
                self.impact[i] = if rate > 0.0 { rate } else { f64::MIN_POSITIVE };
            }
        }
        self.d_commit = d;
        self.phi_commit = s.phi;
    }

    /// Multiplier update of the augmented Lagrangian at a converged state,
    /// for every closed point whose penetration is outside ±tolerance:
    /// the first round of a step is Uzawa's λ ← ⟨λ + εδ⟩ (paper 001 eq. 8);
    /// later rounds take the secant root of δ(λ) through this round's and
    /// the previous round's (λ, δ), floored at Uzawa's value while the
    /// point still penetrates. Uzawa alone gains a factor ≈ ε/(ε + k_eff)
    /// per round, k_eff ~ m/(βh²) the implicit step's stiffness at the
    /// contact DOF — 1 % per round at the paper's ε_N and dt — while the
    /// secant root is exact for the (almost) linear δ(λ) of one step.
    /// An opened point (λ + εδ ≤ 0) gets λ = 0. Returns the number of
    /// points updated.
    fn augment(&mut self, s: &ElementState<'_>, round: usize) -> usize {
        let Some((eps, tol)) = self.law.augmented() else {
            return 0;
        };
        let d = self.relative(s.q);
        if round == 0 {
            self.secant.iter_mut().for_each(|x| x.1 = f64::NAN);
        }
        let mut changed = 0;
        let rot = self.rotation(s.phi);
        for i in 0..self.multiplier.len() {
            let delta = self.geometry.point(i, d, rot).0;
            let lam = self.multiplier[i];
            let uzawa = (lam + eps * delta).max(0.0);
            if uzawa == 0.0 {
                self.multiplier[i] = 0.0;
                continue;
            }
            if delta.abs() <= tol {
                continue;
            }
            let (lp, dp) = self.secant[i];
            let mut new = uzawa;
            if round > 0 && dp.is_finite() && dp != delta {
                let root = lam - delta * (lam - lp) / (delta - dp);
                if root.is_finite() {
                    new = if delta > 0.0 { root.max(uzawa) } else { root };
                }
            }
            self.secant[i] = (lam, delta);
            self.multiplier[i] = new.max(0.0);
            changed += 1;
        }
        changed
    }

    fn has_multipliers(&self) -> bool {
        self.law.augmented().is_some()
    }

    fn impact_restitution(&self) -> f64 {
        match self.law {
            NormalLaw::AugmentedLagrangian { e, .. } => e,
            _ => 0.0,
        }
    }

    fn max_rows(&self) -> usize {
        if self.law.augmented().is_some() {
            self.geometry.points()
        } else {
            0
        }
    }

    /// ∂δ/∂q of the closed points: n on the rotor, −Sᵀn on the stator.
    fn active_rows(&self, s: &ElementState<'_>, out: &mut [f64]) -> usize {
        if self.law.augmented().is_none() {
            return 0;
        }
        let d = self.relative(s.q);
        let m = self.dofs.len();
        let mut k = 0;
        let rot = self.rotation(s.phi);
        for i in 0..self.geometry.points() {
            if (k + 1) * m > out.len() {
                break;
            }
            let (delta, n, _, _) = self.geometry.point(i, d, rot);
            if self.shifted(i, delta) <= 0.0 {
                continue;
            }
            let row = &mut out[k * m..(k + 1) * m];
            row[0] = n[0];
            row[1] = n[1];
            let ms = self.structural();
            for (l, x) in row[2..ms].iter_mut().enumerate() {
                *x = -(self.stator_map(0, l) * n[0] + self.stator_map(1, l) * n[1]);
            }
            k += 1;
        }
        k
    }

    fn output_names(&self) -> Vec<String> {
        CONTACT_OUTPUTS
            .iter()
            .map(|o| format!("{}.{o}", self.name))
            .collect()
    }

    /// Normal force N (sum over points), tangential (friction) force T
    /// (sum), largest penetration (negative: the smallest gap), contact
    /// flag (1/0), friction torque on the rotor's spin (N·m), and the
    /// direction of the deepest point's normal (degrees in [0, 360) from +y
    /// towards +z: where the rotor touches, or comes closest).
    fn outputs(&self, s: &ElementState<'_>, out: &mut [f64]) {
        let d = self.relative(s.q);
        let dd = self.relative_rate(s.v);
        let (mut nsum, mut tsum, mut torque) = (0.0, 0.0, 0.0);
        let mut pen = f64::NEG_INFINITY;
        let mut normal = [1.0, 0.0];
        let rot = self.rotation(s.phi);
        let lock = self.lock_coefficient(s.phi, d, dd, s.omega);
        for i in 0..self.geometry.points() {
            let geom = self.geometry.point(i, d, rot);
            if geom.0 > pen {
                normal = geom.1;
            }
            pen = pen.max(geom.0);
            if let Some((p, _)) = self.point_force_at(i, s.phi, d, dd, s.omega, geom, lock) {
                nsum += p.normal;
                tsum += p.friction;
                torque -= p.friction * self.radius;
            }
        }
        out[0] = nsum;
        out[1] = tsum;
        out[2] = pen;
        out[3] = if nsum > 0.0 { 1.0 } else { 0.0 };
        out[4] = torque;
        out[5] = normal[1].atan2(normal[0]).to_degrees().rem_euclid(360.0);
    }

    fn n_switches(&self) -> usize {
        self.geometry.points() + usize::from(self.hold.is_some())
    }

    /// δ_i: positive in contact; then the stick rule's switch, if any.
    fn switches(&self, s: &ElementState<'_>, out: &mut [f64]) {
        let d = self.relative(s.q);
        let rot = self.rotation(s.phi);
        let points = self.geometry.points();
        for (i, o) in out[..points].iter_mut().enumerate() {
            *o = self.geometry.point(i, d, rot).0;
        }
        if self.hold.is_some() {
            out[points] = self.stick_switch(s);
        }
    }

    fn holds_spin(&self) -> bool {
        self.locked
    }

    fn periodic_limit(&self, turns: f64) -> Option<String> {
        let why = match (&self.law, &self.friction) {
            (NormalLaw::HuntCrossley { .. }, _)
            | (NormalLaw::LankaraniNikravesh { .. }, _)
            | (NormalLaw::Flores { .. }, _) => {
                "its dissipative term divides by the approach velocity latched at each impact (a history); Hunt–Crossley's own form with a constant `damping_factor` instead of `restitution` is memoryless"
            }
            (NormalLaw::AugmentedLagrangian { .. }, _) => {
                "its multipliers are updated from step to step (a history); use the penalty law"
            }
            (_, Friction::StickSlip { .. }) => {
                "its elastic stick keeps an anchor from step to step (a history); use regularised friction (\"tanh\" or \"linear\")"
            }
            _ if self.spin || self.hold.is_some() => {
                "its friction acts on a non-ideal drive's spin, which is a state"
            }
            _ if matches!(self.geometry, super::Geometry::Blades { .. })
                && !crate::forces::is_whole(self.speed_ratio * turns) =>
            {
                "its blade pattern turns at a speed ratio that is not periodic in the orbit's period"
            }
            _ => return None,
        };
        Some(why.into())
    }

    /// The spin angle turns the blades and pins; the speed enters the
    /// sliding velocity rRΩ and, for blades, the penetration rate. A
    /// stick anchor or a drive's spin is history: left to numerical
    /// differentiation.
    fn explicit_dependence(&self) -> crate::forces::Explicit {
        if self.spin || self.hold.is_some() || matches!(self.friction, Friction::StickSlip { .. }) {
            crate::forces::Explicit::Unknown
        } else {
            crate::forces::Explicit::SpinSpeed
        }
    }

    /// ∂f/∂Ω = −Σ [n N_r ∂δ̇/∂Ω + t (T_N N_r ∂δ̇/∂Ω + T_v rR)] over the closed
    /// points (∂δ̇/∂Ω = r·w for blades, the rate's turning term, else 0),
    /// summed in the Jacobians' pass; the stator gets −Sᵀ of it.
    fn eval_spin_speed(&self, s: &ElementState<'_>, out: &mut ElementOutput<'_>, dfdw: &mut [f64]) {
        let d = self.relative(s.q);
        let dd = self.relative_rate(s.v);
        let sums = self.point_sums(s, (d, dd), true, true);
        let fw = sums.fw;
        self.scatter(s, out, sums, true);
        dfdw[0] = fw[0];
        dfdw[1] = fw[1];
        for k in 0..self.structural() - 2 {
            dfdw[2 + k] = self.stator_reaction(k, fw);
        }
    }

    fn max_stiffness(&self) -> f64 {
        let normal = self.normal_stiffness();
        match self.friction {
            Friction::StickSlip { stiffness, .. } => normal.max(stiffness),
            _ => normal,
        }
    }
}

impl Contact {
    /// The sums over the contact points at relative displacement `d` and
    /// rate `dd` (with their Jacobians when `jac`; with `spin_speed` and
    /// `jac`, ∂f/∂Ω too).
    #[allow(clippy::needless_range_loop)] // 2-vectors in index form
    fn point_sums(
        &self,
        s: &ElementState<'_>,
        (d, dd): ([f64; 2], [f64; 2]),
        jac: bool,
        spin_speed: bool,
    ) -> PointSums {
        let mut sums = PointSums::default();
        let rot = self.rotation(s.phi);
        let lock = self.lock_coefficient(s.phi, d, dd, s.omega);
        // paper 004's law: no dependence of T on the lateral sliding tᵀḋ
        let lat = if self.friction.spin_only() { 0.0 } else { 1.0 };
        let blades = matches!(self.geometry, super::Geometry::Blades { .. });
        for i in 0..self.geometry.points() {
            let geom = self.geometry.point(i, d, rot);
            let Some((p, sl)) = self.point_force_at(i, s.phi, d, dd, s.omega, geom, lock) else {
                continue;
            };
            let (n, t, nf, tf) = (p.n, p.t, p.normal, p.friction);
            sums.torque += tf;
            if !jac {
                for a in 0..2 {
                    sums.f[a] -= nf * n[a] + tf * t[a];
                }
                continue;
            }
            if spin_speed {
                // ∂f/∂Ω: the sliding speed rRΩ, and a blade's turning rate
                let rate_w = if blades {
                    self.speed_ratio * geom.3
                } else {
                    0.0
                };
                let dn = sl.n_r * rate_w;
                let dt = sl.t_n * dn + sl.t_v * self.speed_ratio * self.radius;
                for a in 0..2 {
                    sums.fw[a] -= n[a] * dn + t[a] * dt;
                }
            }
            self.add_point_jacobians(&mut sums, &p, sl, dd, lat);
        }
        sums
    }

    /// Write the point sums into the element's force (rotor, stator, the
    /// spin's torque) and, when `jac`, its Jacobians.
    #[allow(clippy::needless_range_loop)] // 2×2 blocks in index form
    fn scatter(
        &self,
        s: &ElementState<'_>,
        out: &mut ElementOutput<'_>,
        sums: PointSums,
        jac: bool,
    ) {
        let PointSums {
            f,
            torque,
            jd,
            jv,
            tq_d,
            tq_v,
            tq_s,
            col,
            fw: _,
        } = sums;
        let m = self.dofs.len();
        out.f[0] = f[0];
        out.f[1] = f[1];
        // the friction torque on a drive's spin: −r R ΣT
        if self.spin {
            out.f[m - 1] = -self.speed_ratio * self.radius * torque;
        }
        let ms = self.structural();
        if !jac {
            for k in 0..ms - 2 {
                out.f[2 + k] = self.stator_reaction(k, f);
            }
            return;
        }
        for a in 0..2 {
            for b in 0..2 {
                out.dfdq[a * m + b] = jd[a][b];
                out.dfdv[a * m + b] = jv[a][b];
            }
        }
        self.scatter_stator(out, f, jd, jv);
        if self.spin {
            self.spin_jacobians(s, out, (tq_d, tq_v, tq_s), col);
        }
    }

    /// The stator's rows and columns of the force and Jacobians from the
    /// rotor's lateral force f and its Jacobians jd = ∂f/∂d, jv = ∂f/∂ḋ.
    #[allow(clippy::needless_range_loop)] // 2×2 blocks in index form
    fn scatter_stator(
        &self,
        out: &mut ElementOutput<'_>,
        f: [f64; 2],
        jd: [[f64; 2]; 2],
        jv: [[f64; 2]; 2],
    ) {
        let m = self.dofs.len();
        let ms = self.structural();
        // the stator (u_s = S q_s) gets −Sᵀf: blocks −J S, −SᵀJ, SᵀJ S
        for k in 0..ms - 2 {
            out.f[2 + k] = self.stator_reaction(k, f);
            for a in 0..2 {
                let (mut js, mut vs) = (0.0, 0.0);
                for b in 0..2 {
                    js += jd[a][b] * self.stator_map(b, k);
                    vs += jv[a][b] * self.stator_map(b, k);
                }
                out.dfdq[a * m + 2 + k] = -js;
                out.dfdv[a * m + 2 + k] = -vs;
                let (mut sj, mut sv) = (0.0, 0.0);
                for b in 0..2 {
                    sj += self.stator_map(b, k) * jd[b][a];
                    sv += self.stator_map(b, k) * jv[b][a];
                }
                out.dfdq[(2 + k) * m + a] = -sj;
                out.dfdv[(2 + k) * m + a] = -sv;
            }
            for l in 0..ms - 2 {
                let (mut sjs, mut svs) = (0.0, 0.0);
                for a in 0..2 {
                    for b in 0..2 {
                        sjs += self.stator_map(a, k) * jd[a][b] * self.stator_map(b, l);
                        svs += self.stator_map(a, k) * jv[a][b] * self.stator_map(b, l);
                    }
                }
                out.dfdq[(2 + k) * m + 2 + l] = sjs;
                out.dfdv[(2 + k) * m + 2 + l] = svs;
            }
        }
    }
}
