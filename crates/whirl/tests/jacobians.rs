//! One harness for every force element's Jacobians: ∂f/∂q and ∂f/∂q̇
//! (row-major k×k, k = `dofs().len()`) against central finite differences
//! of the force, and, for elements with a varying mass, `mass_jacobian`
//! (∂(M_e(q) a)/∂q) against central differences of `mass(q)·a`.
//!
//! States are seeded pseudo-random (a small LCG, no dependency), chosen
//! away from the elements' kinks: contacts clearly closed (or clearly open,
//! where the Jacobian must then be zero), stick–slip clearly sticking or
//! clearly sliding, loose supports inside a regime, no ball of a bearing at
//! its contact transition, a motor table inside a segment. Each state's
//! regime is confirmed from the element's own public outputs (normal and
//! tangential force), not assumed.
//!
//! Step: h_k = 1e-5·max(|x_k|, s_k), with s_k the case's scale of that
//! coordinate (10 µm for contact displacements — the order of the
//! penetrations —, 1 rad for a spin angle, the speed for a spin rate).
//! Central differences then err by ≈ (h/L)²/6 relative (L ≥ 5 µm the
//! smallest length over which a force bends, h ≤ 1.2e-9 m: ≤ 1e-8) plus
//! the round-off of the difference quotient. That round-off is ≤ 64ε·|f|/h
//! (f a sum of at most ~15 terms of a few roundings each; 64 ulp of the
//! largest force bounds its evaluation error at either point), which the
//! comparison subtracts from each entry's difference: a saturated friction
//! law or an open damper has ∂f/∂q̇ ≈ 0 and the quotient is round-off
//! alone. (The pins' geometry R − |P − d| cancels R = 20 mm: its round-off
//! εRk/h ≈ 4e-9 of the largest entry, inside the tolerance.) The tolerance
//! 1e-6 on the largest entry of each matrix is two decades above what is
//! left, and a wrong term is an O(1) error of its entry. A case that
//! mismatches is listed in [`KNOWN_MISMATCH`], and the harness asserts it
//! still does, so a fix flips the test.

use whirl::forces::absorber::Absorber;
use whirl::forces::ball_bearing::{BallBearing, Raceways};
use whirl::forces::contact::{Contact, DampingMode, Friction, Geometry, NormalLaw};
use whirl::forces::drive::DriveElement;
use whirl::forces::looseness::Looseness;
use whirl::forces::radial::RadialCubic;
use whirl::forces::{ElementOutput, ElementState, ForceElement};
use whirl::model::drive::Motor;
use whirl::model::GapZone;

/// Relative error (on the largest entry of the matrix) allowed: see the
/// module docs.
const TOL: f64 = 1e-6;

/// Cases whose analytic Jacobian disagrees with the finite differences
/// (a library bug, reported, not fixed here). Each must still mismatch.
///
/// - A spin stuck by paper 004's eq. 20 (`with_spin_stick`, committed at
///   φ̇ = 0): the friction is T_i = T_h N_i/(rRΣN) — on one point the
///   constant T_h/(rR) — but the Jacobian takes ∂T_i/∂N_i = T_h/(rRΣN)
///   (`t_n = lock`) and drops ∂(1/ΣN)/∂(q, q̇): an extra −t·lock·∂N/∂(q, q̇)
///   of relative size lock·k/k = T_h/(rRΣN) (3 % here). Only an implicit
///   run with a stuck spin would see it; the explicit integrators, which
///   implement eq. 20's stick, use no Jacobian.
const KNOWN_MISMATCH: &[&str] = &[
    "contact annular / spin stuck (eq. 20) / penalty / spin-coulomb",
    "contact stops / spin stuck (eq. 20) / penalty / spin-coulomb",
];

/// Knuth's MMIX LCG; uniform in [0, 1) from the top 53 bits.
struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [−1, 1).
    fn sym(&mut self) -> f64 {
        2.0 * self.uniform() - 1.0
    }
    /// Uniform in [a, b).
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.uniform()
    }
}

/// One state of an element, with the finite-difference scale of each
/// coordinate. With `spin = Some(k)` the local DOF k is the spin (a
/// drive's φ): the state's φ, Ω are q[k], v[k], as the integrators pass
/// them, so its column is differenced too.
#[derive(Debug, Clone)]
struct State {
    q: Vec<f64>,
    v: Vec<f64>,
    phi: f64,
    omega: f64,
    spin: Option<usize>,
    /// Scales s_k of q and v.
    sq: Vec<f64>,
    sv: Vec<f64>,
}

impl State {
    fn with(&self, q: &[f64], v: &[f64]) -> State {
        State {
            q: q.to_vec(),
            v: v.to_vec(),
            ..self.clone()
        }
    }
    fn element_state(&self) -> ElementState<'_> {
        let (phi, omega) = match self.spin {
            Some(k) => (self.q[k], self.v[k]),
            None => (self.phi, self.omega),
        };
        ElementState {
            t: 0.1,
            phi,
            omega,
            q: &self.q,
            v: &self.v,
        }
    }
}

/// Force and Jacobians at a state.
fn eval(el: &dyn ForceElement, s: &State) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let m = el.dofs().len();
    let (mut f, mut jq, mut jv) = (vec![0.0; m], vec![0.0; m * m], vec![0.0; m * m]);
    el.eval(
        &s.element_state(),
        &mut ElementOutput {
            f: &mut f,
            dfdq: &mut jq,
            dfdv: &mut jv,
        },
    );
    (f, jq, jv)
}

/// M_e(q)·a at a state.
fn mass_times(el: &dyn ForceElement, s: &State, a: &[f64]) -> Vec<f64> {
    let m = el.dofs().len();
    let mut me = vec![0.0; m * m];
    el.mass(&s.element_state(), &mut me);
    (0..m)
        .map(|i| (0..m).map(|j| me[i * m + j] * a[j]).sum())
        .collect()
}

/// Round-off bound of a difference quotient with step h of forces of
/// magnitude up to `f` (see the module docs).
fn noise(f: &[f64], g: &[f64], h: f64) -> f64 {
    let fmax = f.iter().chain(g).fold(0.0f64, |m, x| m.max(x.abs()));
    64.0 * f64::EPSILON * fmax / h
}

/// An error of a matrix relative to its largest entry: (beyond the
/// difference quotient's round-off bound — the criterion —, raw).
type Err2 = (f64, f64);

/// max over (i, k) of (|a − b| − noise_k)⁺ and of |a − b|, over
/// max(max|a|, max|b|) (0 when both vanish); a, b row-major m×m, `noise`
/// per column k.
fn matrix_error(a: &[f64], b: &[f64], noise: &[f64]) -> Err2 {
    let m = noise.len();
    let scale = a.iter().chain(b).fold(0.0f64, |m, x| m.max(x.abs()));
    let (mut excess, mut raw) = (0.0f64, 0.0f64);
    for (idx, (x, y)) in a.iter().zip(b).enumerate() {
        excess = excess.max((x - y).abs() - noise[idx % m]);
        raw = raw.max((x - y).abs());
    }
    if scale == 0.0 {
        (0.0, 0.0)
    } else {
        (excess.max(0.0) / scale, raw / scale)
    }
}

fn max2(a: Err2, b: Err2) -> Err2 {
    (a.0.max(b.0), a.1.max(b.1))
}

/// Worst errors of one element over its states: (∂f/∂q, ∂f/∂q̇, mass).
#[derive(Debug, Clone, Copy, Default)]
struct Errors {
    dfdq: Err2,
    dfdv: Err2,
    mass: Err2,
}

impl Errors {
    fn worst(&self) -> f64 {
        self.dfdq.0.max(self.dfdv.0).max(self.mass.0)
    }
    fn max(self, o: Errors) -> Errors {
        Errors {
            dfdq: max2(self.dfdq, o.dfdq),
            dfdv: max2(self.dfdv, o.dfdv),
            mass: max2(self.mass, o.mass),
        }
    }
}

/// The generic check: the worst error of the element's Jacobians against
/// central differences over `states`. Asserts nothing itself (the caller
/// compares with `tol` or the known-mismatch list) except that a state
/// meant to be active exerts a force.
fn check(el: &dyn ForceElement, states: &[State], rng: &mut Lcg) -> Errors {
    let m = el.dofs().len();
    let mut worst = Errors::default();
    for s in states {
        assert_eq!(s.q.len(), m, "{}: state size", el.name());
        let (_, jq, jv) = eval(el, s);
        let (mut nq, mut nv) = (vec![0.0; m * m], vec![0.0; m * m]);
        let (mut noise_q, mut noise_v) = (vec![0.0; m], vec![0.0; m]);
        for k in 0..m {
            let h = 1e-5 * s.q[k].abs().max(s.sq[k]);
            let (mut qp, mut qm) = (s.q.clone(), s.q.clone());
            qp[k] += h;
            qm[k] -= h;
            let fp = eval(el, &s.with(&qp, &s.v)).0;
            let fm = eval(el, &s.with(&qm, &s.v)).0;
            let hv = 1e-5 * s.v[k].abs().max(s.sv[k]);
            let (mut vp, mut vm) = (s.v.clone(), s.v.clone());
            vp[k] += hv;
            vm[k] -= hv;
            let gp = eval(el, &s.with(&s.q, &vp)).0;
            let gm = eval(el, &s.with(&s.q, &vm)).0;
            noise_q[k] = noise(&fp, &fm, h);
            noise_v[k] = noise(&gp, &gm, hv);
            for i in 0..m {
                nq[i * m + k] = (fp[i] - fm[i]) / (2.0 * h);
                nv[i * m + k] = (gp[i] - gm[i]) / (2.0 * hv);
            }
        }
        let mut e = Errors {
            dfdq: matrix_error(&jq, &nq, &noise_q),
            dfdv: matrix_error(&jv, &nv, &noise_v),
            mass: (0.0, 0.0),
        };
        if el.has_mass() {
            // a seeded acceleration of unit scale per coordinate
            let a: Vec<f64> = (0..m).map(|_| rng.sym()).collect();
            let mut mj = vec![0.0; m * m];
            el.mass_jacobian(&s.element_state(), &a, &mut mj);
            let mut nm = vec![0.0; m * m];
            let mut noise_m = vec![0.0; m];
            for k in 0..m {
                let h = 1e-5 * s.q[k].abs().max(s.sq[k]);
                let (mut qp, mut qm) = (s.q.clone(), s.q.clone());
                qp[k] += h;
                qm[k] -= h;
                let mp = mass_times(el, &s.with(&qp, &s.v), &a);
                let mm = mass_times(el, &s.with(&qm, &s.v), &a);
                noise_m[k] = noise(&mp, &mm, h);
                for i in 0..m {
                    nm[i * m + k] = (mp[i] - mm[i]) / (2.0 * h);
                }
            }
            e.mass = matrix_error(&mj, &nm, &noise_m);
        }
        if std::env::var("JAC_DEBUG").is_ok() && e.worst() > TOL {
            eprintln!(
                "{} q={:?} v={:?}\n jq={jq:?}\n nq={nq:?}\n jv={jv:?}\n nv={nv:?}",
                el.name(),
                s.q,
                s.v
            );
        }
        worst = worst.max(e);
    }
    worst
}

/// A case: an element (committed/prepared as needed), its states, and
/// whether the states must be active (a non-zero force).
struct Case {
    group: String,
    label: String,
    element: Box<dyn ForceElement>,
    states: Vec<State>,
    active: bool,
}

// ---------------------------------------------------------------- contacts

/// Contact output indices (see `Contact::output_names`).
const NORMAL: usize = 0;
const TANGENTIAL: usize = 1;

fn outputs(el: &dyn ForceElement, s: &State) -> Vec<f64> {
    let mut o = vec![0.0; el.output_names().len()];
    el.outputs(&s.element_state(), &mut o);
    o
}

/// Relative displacement d (y, z) of the contact geometry with the
/// active points penetrated by δ ∈ [8, 20] µm, and the blade spin angle.
fn closed_d(geom: &Geometry, rng: &mut Lcg) -> ([f64; 2], f64) {
    match geom {
        Geometry::Annular { clearance } => {
            let a = rng.range(0.0, std::f64::consts::TAU);
            let r = clearance + rng.range(8e-6, 2e-5);
            ([r * a.cos(), r * a.sin()], 0.0)
        }
        Geometry::Stops { stops } => {
            // both stops closed: solve e_iᵀd = c_i + δ_i
            let (t0, c0) = stops[0];
            let (t1, c1) = stops[1];
            let (b0, b1) = (c0 + rng.range(8e-6, 2e-5), c1 + rng.range(8e-6, 2e-5));
            let (a, b, c, d) = (t0.cos(), t0.sin(), t1.cos(), t1.sin());
            let det = a * d - b * c;
            ([(d * b0 - b * b1) / det, (a * b1 - c * b0) / det], 0.0)
        }
        Geometry::Pins { pins, .. } => {
            let (th, c) = pins[0];
            let r = c + rng.range(8e-6, 2e-5);
            let off = 2e-5 * rng.sym();
            (
                [r * th.cos() - off * th.sin(), r * th.sin() + off * th.cos()],
                0.0,
            )
        }
        Geometry::Blades { clearance, .. } => {
            // blade 0 at φ ∈ ±3°, inside the taper (−5°, 5°) of the zone
            // at 15° ± 20° (gap 82–98 µm): pushed out by |d| = c + 5..15 µm
            let phi = rng.range(-3.0, 3.0).to_radians();
            let r = clearance + rng.range(5e-6, 1.5e-5);
            ([r * phi.cos(), r * phi.sin()], phi)
        }
    }
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Stator {
    Rigid,
    Body,
    Pin,
}

/// Local state of a contact: rotor d + stator displacement, the stator's
/// own small random motion, spin last if any.
#[allow(clippy::too_many_arguments)]
fn contact_state(
    stator: Stator,
    spin: bool,
    d: [f64; 2],
    phi: f64,
    omega: f64,
    vel: [f64; 2],
    rng: &mut Lcg,
    noise: f64,
) -> State {
    let axis = [0.8, 0.6];
    let (mut q, mut v) = (Vec::new(), Vec::new());
    let us = match stator {
        Stator::Rigid => [0.0, 0.0],
        Stator::Body => [3e-6 * rng.sym(), 3e-6 * rng.sym()],
        Stator::Pin => {
            let x = 3e-6 * rng.sym();
            [x * axis[0], x * axis[1]]
        }
    };
    let vs = [0.01 * rng.sym(), 0.01 * rng.sym()];
    q.push(d[0] + us[0] + noise * rng.sym());
    q.push(d[1] + us[1] + noise * rng.sym());
    v.push(vel[0] + vs[0]);
    v.push(vel[1] + vs[1]);
    match stator {
        Stator::Rigid => {}
        Stator::Body => {
            q.extend(us);
            v.extend(vs);
        }
        Stator::Pin => {
            q.push(us[0] / axis[0]);
            v.push(0.01 * rng.sym());
        }
    }
    let n = q.len();
    let mut sq = vec![1e-5; n];
    let mut sv = vec![1e-2; n];
    if spin {
        q.push(phi + 1e-5 * rng.sym());
        v.push(omega * (1.0 + 0.05 * rng.sym()));
        sq.push(1.0);
        sv.push(omega.abs());
    }
    State {
        q,
        v,
        phi,
        omega,
        spin: spin.then_some(n),
        sq,
        sv,
    }
}

fn laws() -> Vec<(&'static str, NormalLaw)> {
    vec![
        (
            "penalty/floor",
            NormalLaw::Penalty {
                k: 8e7,
                c: 200.0,
                mode: DampingMode::Floor,
            },
        ),
        (
            "penalty/approach",
            NormalLaw::Penalty {
                k: 8e7,
                c: 200.0,
                mode: DampingMode::Approach,
            },
        ),
        (
            "penalty/linear",
            NormalLaw::Penalty {
                k: 8e7,
                c: 200.0,
                mode: DampingMode::Linear,
            },
        ),
        ("hertz", NormalLaw::Hertz { k: 5e9, n: 1.5 }),
        (
            "hunt-crossley/factor",
            NormalLaw::HuntCrossleyFactor {
                k: 5e9,
                n: 1.5,
                alpha: 20.0,
            },
        ),
        (
            "hunt-crossley",
            NormalLaw::HuntCrossley {
                k: 5e9,
                n: 1.5,
                e: 0.7,
            },
        ),
        (
            "lankarani-nikravesh",
            NormalLaw::LankaraniNikravesh {
                k: 5e9,
                n: 1.5,
                e: 0.5,
            },
        ),
        (
            "flores",
            NormalLaw::Flores {
                k: 5e9,
                n: 1.5,
                e: 0.5,
            },
        ),
        (
            "augmented-lagrangian",
            NormalLaw::AugmentedLagrangian {
                k: 8e7,
                tol: 1e-9,
                e: 0.0,
            },
        ),
    ]
}

/// Friction laws with the regime the states must be in.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Regime {
    Any,
    Stick,
    Slip,
}

fn frictions() -> Vec<(&'static str, Friction, Regime)> {
    vec![
        ("none", Friction::None, Regime::Any),
        (
            "tanh",
            Friction::Tanh {
                mu: 0.3,
                velocity: 0.05,
            },
            Regime::Any,
        ),
        // v_rel ≈ ΩR = 2.4 m/s inside the band ±10 m/s: the linear part
        (
            "linear/band",
            Friction::Linear {
                mu: 0.2,
                velocity: 10.0,
            },
            Regime::Any,
        ),
        // v_rel ≈ 2.4 m/s ≫ 0.05 m/s: saturated
        (
            "linear/saturated",
            Friction::Linear {
                mu: 0.2,
                velocity: 0.05,
            },
            Regime::Any,
        ),
        // k_t|z| ≲ 1e5 × 1e-5 = 1 N ≪ μN ≳ 50 N: sticking
        (
            "stick-slip/stick",
            Friction::StickSlip {
                mu: 0.3,
                stiffness: 1e5,
            },
            Regime::Stick,
        ),
        // k_t|z| ~ 1e10 × 1e-6 ≫ μN: sliding
        (
            "stick-slip/slip",
            Friction::StickSlip {
                mu: 0.3,
                stiffness: 1e10,
            },
            Regime::Slip,
        ),
        (
            "spin-coulomb",
            Friction::SpinCoulomb { mu: 0.4 },
            Regime::Any,
        ),
        (
            "spin-tanh",
            Friction::SpinTanh {
                mu: 0.25,
                velocity: 0.2,
            },
            Regime::Any,
        ),
    ]
}

fn geometries() -> Vec<(&'static str, Geometry)> {
    vec![
        ("annular", Geometry::Annular { clearance: 1e-4 }),
        (
            "stops",
            Geometry::Stops {
                stops: vec![(0.3, 1e-4), (2.0, 1.2e-4)],
            },
        ),
        (
            "pins",
            Geometry::Pins {
                pins: vec![(0.5, 1e-4)],
                radius: 0.02,
            },
        ),
        (
            "blades",
            Geometry::blades(
                3,
                1e-4,
                vec![GapZone {
                    location_deg: 15.0,
                    range_deg: 20.0,
                    depth: 2e-5,
                }],
            ),
        ),
    ]
}

/// Whether a state and its neighbours ±3 difference steps away in every
/// coordinate are in the regime the case claims, with the friction force
/// of the same sign (a sliding contact whose slip z changes sign jumps
/// from −μN to μN), so that no difference crosses a switch.
fn robustly_in_regime(el: &dyn ForceElement, s: &State, regime: Regime, mu: f64) -> bool {
    if !in_regime(el, s, regime, mu) {
        return false;
    }
    let sign = outputs(el, s)[TANGENTIAL].signum();
    let same =
        |x: &State| in_regime(el, x, regime, mu) && outputs(el, x)[TANGENTIAL].signum() == sign;
    for k in 0..s.q.len() {
        for step in [-3.0, 3.0] {
            let mut q = s.q.clone();
            q[k] += step * 1e-5 * s.q[k].abs().max(s.sq[k]);
            let mut v = s.v.clone();
            v[k] += step * 1e-5 * s.v[k].abs().max(s.sv[k]);
            if !same(&s.with(&q, &s.v)) || !same(&s.with(&s.q, &v)) {
                return false;
            }
        }
    }
    true
}

/// Whether a state is in the regime the case claims: closed (a positive
/// normal force), and for stick–slip sticking (|T| < μN/2) or sliding (|T| = μN,
/// every point the same way).
fn in_regime(el: &dyn ForceElement, s: &State, regime: Regime, mu: f64) -> bool {
    let o = outputs(el, s);
    let (n, t) = (o[NORMAL], o[TANGENTIAL]);
    n > 0.0
        && match regime {
            Regime::Any => true,
            Regime::Stick => t.abs() < 0.5 * mu * n,
            Regime::Slip => (t.abs() - mu * n).abs() <= 1e-12 * mu * n,
        }
}

fn contact_cases(rng: &mut Lcg) -> Vec<Case> {
    let mut cases = Vec::new();
    let omega = 120.0;
    for (gname, geom) in geometries() {
        for stator in [Stator::Rigid, Stator::Body, Stator::Pin] {
            for spin in [false, true] {
                for (lname, law) in laws() {
                    for (fname, fr, regime) in frictions() {
                        let mu = match fr {
                            Friction::StickSlip { mu, .. } => mu,
                            _ => 0.0,
                        };
                        let stator_dofs = match stator {
                            Stator::Rigid => None,
                            _ => Some([2, 3]),
                        };
                        let mut c =
                            Contact::new("c", [0, 1], stator_dofs, geom.clone(), law, fr, 0.02);
                        if stator == Stator::Pin {
                            c = c.on_pin(2, [0.8, 0.6]);
                        }
                        if spin {
                            c = c.on_spin(4);
                        }
                        let label = format!(
                            "contact {gname} / {stator:?} / spin {spin} / {lname} / {fname}"
                        );
                        // the prepared state: closed, approaching at 0.2 m/s
                        // (the impact velocity the restitution laws latch)
                        let (d, phi) = closed_d(&geom, rng);
                        let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                        let approach = [0.2 * d[0] / r, 0.2 * d[1] / r];
                        let s0 = contact_state(stator, spin, d, phi, omega, approach, rng, 0.0);
                        // the augmented Lagrangian: a multiplier λ = εδ > 0
                        // (Uzawa's first round), so the shifted law is
                        // what is differenced
                        if law.augmented().is_some() {
                            assert!(c.augment(&s0.element_state(), 0) > 0, "{label}");
                        }
                        // latch δ̇⁻ and anchor the stick spring at s0
                        c.commit(&s0.element_state());
                        // states near s0: 1 µm of noise, slower velocities
                        // (|δ̇| ≤ 0.05 m/s, so 1 + χδ̇/δ̇⁻ stays > 0.5)
                        let mut states = Vec::new();
                        let mut tries = 0;
                        while states.len() < 3 {
                            tries += 1;
                            assert!(tries < 2000, "{label}: no state in the regime");
                            let vel = [0.02 * rng.sym(), 0.02 * rng.sym()];
                            let mut s = contact_state(stator, spin, d, phi, omega, vel, rng, 1e-6);
                            if !spin {
                                s.phi = phi;
                            }
                            if robustly_in_regime(&c, &s, regime, mu) {
                                states.push(s);
                            }
                        }
                        cases.push(Case {
                            group: format!("contact: {gname}"),
                            label,
                            element: Box::new(c),
                            states,
                            active: true,
                        });
                    }
                }
            }
        }
    }
    cases
}

/// Contact cases the cross product does not reach: the first step of a
/// contact (restitution laws before the latch), an open contact (zero
/// Jacobians), a moving stator's clearance offset, a stuck spin under
/// paper 004's eq. 20.
fn contact_special_cases(rng: &mut Lcg) -> Vec<Case> {
    let mut cases = Vec::new();
    let omega = 120.0;
    let fr = Friction::Tanh {
        mu: 0.3,
        velocity: 0.05,
    };
    let geom = Geometry::Annular { clearance: 1e-4 };
    // first contact step (nothing committed): δ̇⁻ is the current rate, the
    // bracket 1 + χ is independent of δ̇
    for (lname, law) in laws().into_iter().skip(4).take(3) {
        let c = Contact::new("c", [0, 1], Some([2, 3]), geom.clone(), law, fr, 0.02);
        let states = (0..3)
            .map(|_| {
                let (d, _) = closed_d(&geom, rng);
                let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                let vel = [0.1 * d[0] / r, 0.1 * d[1] / r];
                contact_state(Stator::Body, false, d, 0.0, omega, vel, rng, 1e-6)
            })
            .collect();
        cases.push(Case {
            group: "contact: first step".into(),
            label: format!("contact annular / first step / {lname}"),
            element: Box::new(c),
            states,
            active: true,
        });
    }
    // open: 20 µm clear of the ring; every Jacobian entry must vanish
    for (lname, law) in laws() {
        let c = Contact::new("c", [0, 1], Some([2, 3]), geom.clone(), law, fr, 0.02).on_spin(4);
        let states = (0..3)
            .map(|_| {
                let a = rng.range(0.0, std::f64::consts::TAU);
                let d = [8e-5 * a.cos(), 8e-5 * a.sin()];
                contact_state(Stator::Body, true, d, 0.0, omega, [0.01, 0.01], rng, 1e-6)
            })
            .collect();
        cases.push(Case {
            group: "contact: open".into(),
            label: format!("contact annular / open / {lname}"),
            element: Box::new(c),
            states,
            active: false,
        });
    }
    // the stator centre offset
    let mut c = Contact::new(
        "c",
        [0, 1],
        Some([2, 3]),
        geom.clone(),
        laws()[3].1,
        fr,
        0.02,
    );
    c.offset = [2e-5, -1e-5];
    c.speed_ratio = 1.7;
    let states = (0..3)
        .map(|_| {
            let (d, _) = closed_d(&geom, rng);
            let d = [d[0] + 2e-5, d[1] - 1e-5];
            contact_state(Stator::Body, false, d, 0.0, omega, [0.01, 0.0], rng, 1e-6)
        })
        .collect();
    cases.push(Case {
        group: "contact: annular".into(),
        label: "contact annular / offset stator, speed ratio 1.7 / hertz / tanh".into(),
        element: Box::new(c),
        states,
        active: true,
    });
    // paper 004 eq. 20: a spin stuck on a ring (committed at φ̇ = 0 with
    // the capacity μRΣN above the held torque), then slipping again
    for stops in [false, true] {
        let g = if stops {
            Geometry::Stops {
                stops: vec![(0.3, 1e-4), (2.0, 1.2e-4)],
            }
        } else {
            geom.clone()
        };
        let gname = if stops { "stops" } else { "annular" };
        let mut c = Contact::new(
            "c",
            [0, 1],
            None,
            g.clone(),
            laws()[0].1,
            Friction::SpinCoulomb { mu: 0.4 },
            0.02,
        )
        .on_spin(4)
        .with_spin_stick(0.5);
        let (d, _) = closed_d(&g, rng);
        let mut s0 = contact_state(Stator::Rigid, true, d, 0.0, 0.0, [0.0; 2], rng, 0.0);
        s0.v[2] = 0.0; // φ̇ = 0 at the commit: eq. 20's stop
        c.commit(&s0.element_state());
        assert!(c.holds_spin(), "{gname}: the spin must be stuck");
        let states = (0..3)
            .map(|_| {
                let mut s = contact_state(Stator::Rigid, true, d, 0.0, 1.0, [0.01, 0.0], rng, 1e-6);
                s.v[2] = 1e-3 * rng.sym();
                s
            })
            .collect();
        cases.push(Case {
            group: "contact: spin stick (eq. 20)".into(),
            label: format!("contact {gname} / spin stuck (eq. 20) / penalty / spin-coulomb"),
            element: Box::new(c),
            states,
            active: true,
        });
    }
    cases
}

// ---------------------------------------------------------- other elements

const S1: Raceways = Raceways {
    outer_radius: 0.0395,
    inner_radius: 0.029,
    inner_speed_ratio: 1.0,
    outer_speed_ratio: 0.0,
};

/// Lateral state of m DOFs of scale `x` (displacement) and `v` (velocity).
fn lateral(m: usize, x: f64, v: f64, phi: f64, omega: f64, rng: &mut Lcg) -> State {
    State {
        q: (0..m).map(|_| x * rng.sym()).collect(),
        v: (0..m).map(|_| v * rng.sym()).collect(),
        phi,
        omega,
        spin: None,
        sq: vec![x; m],
        sv: vec![v; m],
    }
}

fn other_cases(rng: &mut Lcg) -> Vec<Case> {
    let mut cases = Vec::new();
    // ball bearings: balls, rollers, preload, smoothing; both rings moving
    // or the outer on ground. No ball within 0.1 µm of its transition
    // (the law is C¹ there, its curvature unbounded).
    for (label, n, clearance, smooth) in [
        ("balls", 1.5, 1e-6, 0.0),
        ("rollers", 10.0 / 9.0, 1e-6, 0.0),
        ("balls, preload", 1.5, -2e-6, 0.0),
        ("balls, smoothed", 1.5, 1e-6, 1e-6),
    ] {
        for moving_outer in [false, true] {
            let b = if moving_outer {
                [Some(2), Some(3)]
            } else {
                [None, None]
            };
            let el = BallBearing::new("bb", [Some(0), Some(1)], b, 13, (12.4e9, n, clearance), S1)
                .with_cage_angle(0.1)
                .with_smoothing(smooth);
            let m = el.dofs().len();
            let mut states = Vec::new();
            while states.len() < 4 {
                let mut s = lateral(m, 3e-5, 0.01, rng.range(0.0, 6.3), 100.0, rng);
                if m == 4 {
                    s.q[2] *= 0.1;
                    s.q[3] *= 0.1;
                }
                let d = [
                    s.q[0] - s.q.get(2).unwrap_or(&0.0),
                    s.q[1] - s.q.get(3).unwrap_or(&0.0),
                ];
                let margin = (0..el.balls)
                    .map(|j| {
                        let (sn, c) = el.ball_angle(j, s.phi).sin_cos();
                        (d[0] * c + d[1] * sn - el.clearance).abs()
                    })
                    .fold(f64::INFINITY, f64::min);
                if margin > 1e-7 {
                    states.push(s);
                }
            }
            cases.push(Case {
                group: "ball bearing".into(),
                label: format!("ball bearing / {label} / outer moving {moving_outer}"),
                element: Box::new(el),
                states,
                active: true,
            });
        }
    }
    // looseness: each regime, on ground and relative to a DOF, and a held
    // regime continued past its switch
    let (gap, loose, locked) = (3e-5, (1e7, 350.0), (2.2e8, 500.0));
    for on in [None, Some(1)] {
        for (regime, lo, hi) in [
            ("below", -3e-5, -5e-6),
            ("loose", 5e-6, 2.5e-5),
            ("above", 3.5e-5, 6e-5),
        ] {
            let el = Looseness::new("loose", 0, on, gap, loose, locked);
            let m = el.dofs().len();
            let states = (0..3)
                .map(|_| {
                    let mut s = lateral(m, 1e-5, 0.05, 0.0, 0.0, rng);
                    let other = s.q.get(1).copied().unwrap_or(0.0);
                    s.q[0] = other + rng.range(lo, hi);
                    s
                })
                .collect();
            cases.push(Case {
                group: "looseness".into(),
                label: format!("looseness / {regime} / relative {}", on.is_some()),
                element: Box::new(el),
                states,
                // below: the locked k₂, c₂ are in K, C: the element adds nothing
                active: regime != "below",
            });
        }
        let mut el = Looseness::new("loose", 0, on, gap, loose, locked);
        assert!(el.hold_regime(true));
        let m = el.dofs().len();
        let mut s0 = lateral(m, 1e-5, 0.05, 0.0, 0.0, rng);
        s0.q[0] = s0.q.get(1).copied().unwrap_or(0.0) + 1.5e-5;
        el.commit(&s0.element_state());
        let states = (0..3)
            .map(|_| {
                let mut s = lateral(m, 1e-5, 0.05, 0.0, 0.0, rng);
                s.q[0] = s.q.get(1).copied().unwrap_or(0.0) + rng.range(3.5e-5, 6e-5);
                s
            })
            .collect();
        cases.push(Case {
            group: "looseness".into(),
            label: format!(
                "looseness / held loose beyond δ_L / relative {}",
                on.is_some()
            ),
            element: Box::new(el),
            states,
            active: true,
        });
    }
    // radial cubic spring: one end on ground in z, and two moving ends
    for b in [[None, Some(2)], [Some(2), Some(3)]] {
        let el = RadialCubic::new("shaft", [Some(0), Some(1)], b, 2e6, 2e10);
        let m = el.dofs().len();
        let states = (0..3)
            .map(|_| lateral(m, 1e-3, 0.1, 0.0, 0.0, rng))
            .collect();
        cases.push(Case {
            group: "radial cubic spring".into(),
            label: format!("radial cubic / {m} DOFs"),
            element: Box::new(el),
            states,
            active: true,
        });
    }
    // absorber (varying mass, turning with the imposed spin)
    let mut el = Absorber::new("nes", [0, 1], 2, (0.5, 1e9, 3.0), 0.05, 0.4);
    el.speed_ratio = 1.3;
    let states = (0..4)
        .map(|_| {
            let mut s = lateral(3, 1e-4, 0.05, rng.range(0.0, 6.3), 120.0, rng);
            s.q[2] = 2e-3 * rng.sym();
            s.sq[2] = 2e-3;
            s
        })
        .collect();
    cases.push(Case {
        group: "absorber".into(),
        label: "absorber".into(),
        element: Box::new(el),
        states,
        active: true,
    });
    // drive: each motor kind, two unbalances (ratios 1 and 2) on 4 DOFs
    let motors = [
        (
            "linear",
            Motor::Linear {
                stall_torque: 0.5,
                no_load_speed: 100.0,
            },
        ),
        (
            "polynomial",
            Motor::Polynomial {
                coefficients: vec![1.0, -0.5, 0.1, 0.02],
                scale: 100.0,
                unit: 0.3,
            },
        ),
        // speeds drawn in (62, 88) rad/s: inside the segment 50–100
        (
            "table",
            Motor::Table {
                speed: vec![0.0, 50.0, 100.0, 150.0],
                torque: vec![0.5, 0.45, 0.3, 0.0],
            },
        ),
        ("constant", Motor::Constant { torque: 0.4 }),
    ];
    for (mname, motor) in motors {
        for unbalances in [
            vec![],
            vec![(2e-4, 0.3, 1.0, 1, 2), (1e-4, -1.0, 2.0, 3, 4)],
        ] {
            let el = DriveElement::new(0, motor.clone(), 0.02, 1e-3, &unbalances);
            let m = el.dofs().len();
            let states = (0..4)
                .map(|_| {
                    let mut s = lateral(m, 1e-4, 0.05, 0.0, 0.0, rng);
                    s.q[0] = rng.range(0.0, 20.0);
                    s.v[0] = rng.range(62.0, 88.0);
                    s.spin = Some(0);
                    s.sq[0] = 1.0;
                    s.sv[0] = 75.0;
                    s
                })
                .collect();
            cases.push(Case {
                group: "drive".into(),
                label: format!("drive / {mname} / {} unbalances", unbalances.len()),
                element: Box::new(el),
                states,
                active: true,
            });
        }
    }
    cases
}

#[test]
fn every_force_element_jacobian_matches_central_differences() {
    let mut rng = Lcg(0x5eed_2024_0001);
    let mut cases = contact_cases(&mut rng);
    cases.extend(contact_special_cases(&mut rng));
    cases.extend(other_cases(&mut rng));
    let mut failures = Vec::new();
    let mut still_known = Vec::new();
    // worst per group: (errors, label of the worst case, cases)
    let mut groups: Vec<(String, Errors, String, usize)> = Vec::new();
    for case in &cases {
        let el = case.element.as_ref();
        for s in &case.states {
            let (f, jq, jv) = eval(el, s);
            let any = f.iter().chain(&jq).chain(&jv).any(|x| *x != 0.0);
            assert_eq!(any, case.active, "{}: active? f = {f:?}", case.label);
        }
        let e = check(el, &case.states, &mut rng);
        let known = KNOWN_MISMATCH.contains(&case.label.as_str());
        if known {
            still_known.push((case.label.clone(), e.worst() > TOL, e));
        } else if e.worst() > TOL {
            failures.push(format!("{}: {e:?}", case.label));
        }
        match groups.iter_mut().find(|g| g.0 == case.group) {
            Some(g) => {
                if !known && e.worst() > g.1.worst() {
                    g.2 = case.label.clone();
                }
                if !known {
                    g.1 = g.1.max(e);
                }
                g.3 += 1;
            }
            None => groups.push((
                case.group.clone(),
                if known { Errors::default() } else { e },
                case.label.clone(),
                1,
            )),
        }
    }
    // the contact cross product by stator, law and friction too
    for case in &cases {
        let parts: Vec<&str> = case.label.split(" / ").collect();
        if parts.len() != 5 || KNOWN_MISMATCH.contains(&case.label.as_str()) {
            continue;
        }
        let e = check(case.element.as_ref(), &case.states, &mut rng);
        for key in [
            format!("  stator {}", parts[1]),
            format!("  {}", parts[2]),
            format!("  law {}", parts[3]),
            format!("  friction {}", parts[4]),
        ] {
            match groups.iter_mut().find(|g| g.0 == key) {
                Some(g) => {
                    g.1 = g.1.max(e);
                    g.3 += 1;
                }
                None => groups.push((key, e, case.label.clone(), 1)),
            }
        }
    }
    // worst errors relative to each matrix's largest entry: the criterion
    // (what exceeds the round-off bound of the differences), then raw (a
    // matrix that is itself below the round-off, e.g. ∂f/∂q̇ of a saturated
    // friction law, shows a raw error of O(1))
    eprintln!(
        "{:<32} {:>6} {:>10} {:>10} {:>10} | raw {:>9} {:>9} {:>9}",
        "element", "cases", "∂f/∂q", "∂f/∂q̇", "mass", "∂f/∂q", "∂f/∂q̇", "mass"
    );
    for (g, e, _, n) in &groups {
        eprintln!(
            "{g:<32} {n:>6} {:>10.2e} {:>10.2e} {:>10.2e} | raw {:>9.2e} {:>9.2e} {:>9.2e}",
            e.dfdq.0, e.dfdv.0, e.mass.0, e.dfdq.1, e.dfdv.1, e.mass.1
        );
    }
    for (label, mismatching, e) in &still_known {
        eprintln!("known mismatch: {label}: still mismatching = {mismatching}, {e:?}");
    }
    assert!(
        failures.is_empty(),
        "Jacobian mismatches:\n{}",
        failures.join("\n")
    );
    // a fixed known mismatch must leave the list
    for (label, mismatching, _) in still_known {
        assert!(
            mismatching,
            "{label} now matches: remove it from KNOWN_MISMATCH"
        );
    }
    // every element type of forces/ is covered
    for g in [
        "contact: annular",
        "contact: stops",
        "contact: pins",
        "contact: blades",
        "ball bearing",
        "looseness",
        "radial cubic spring",
        "absorber",
        "drive",
    ] {
        assert!(groups.iter().any(|x| x.0 == g), "no case for {g}");
    }
}

/// An element whose Jacobian is wrong by 1e-4 of its largest entry in one
/// entry of ∂f/∂q and one of ∂f/∂q̇: the harness must see both (it is not blind below its
/// tolerance's margin).
#[derive(Debug, Clone)]
struct Skewed(RadialCubic, Contact);

impl ForceElement for Skewed {
    fn name(&self) -> &str {
        "skewed"
    }
    fn dofs(&self) -> &[usize] {
        self.1.dofs()
    }
    fn eval(&self, s: &ElementState<'_>, out: &mut ElementOutput<'_>) {
        self.1.eval(s, out);
        if out.jacobians() {
            let big = |x: &[f64]| x.iter().fold(0.0f64, |m, y| m.max(y.abs()));
            out.dfdq[1] += 1e-4 * big(out.dfdq);
            out.dfdv[0] += 1e-4 * big(out.dfdv);
        }
        let _ = &self.0;
    }
}

#[test]
fn the_harness_sees_a_jacobian_wrong_by_1e_4() {
    let mut rng = Lcg(7);
    let geom = Geometry::Annular { clearance: 1e-4 };
    let c = Contact::new(
        "c",
        [0, 1],
        None,
        geom.clone(),
        laws()[0].1,
        Friction::None,
        0.02,
    );
    let (d, _) = closed_d(&geom, &mut rng);
    let states = vec![contact_state(
        Stator::Rigid,
        false,
        d,
        0.0,
        120.0,
        [0.05, 0.02],
        &mut rng,
        0.0,
    )];
    let good = check(&c, &states, &mut rng);
    let el = Skewed(
        RadialCubic::new("r", [Some(0), Some(1)], [None, None], 0.0, 0.0),
        c,
    );
    let bad = check(&el, &states, &mut rng);
    assert!(good.worst() <= TOL, "{good:?}");
    // errors of 1e-4 (less the few 1e-9 of the differences) ≫ TOL
    for e in [bad.dfdq.0, bad.dfdv.0] {
        assert!((e - 1e-4).abs() < 1e-6, "{bad:?}");
    }
}
