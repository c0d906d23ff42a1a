//! Contact geometry: each point's penetration, normal and rate, and the rotor–stator kinematics.
//!
//! The geometries are annular clearances, flat stops, pins and blade tips
//! (see the parent module's docs for the formulas).

use super::Contact;

/// Contact geometry.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// Circular stator with radial clearance c.
    Annular {
        /// Radial clearance, m.
        clearance: f64,
    },
    /// Flat stops facing the rotor at angles θ_i (from +y towards +z), each
    /// with its own clearance.
    Stops {
        /// (angle rad, clearance m) per stop.
        stops: Vec<(f64, f64)>,
    },
    /// Point pins at angles θ_i with clearances c_i, touched by a rotor of
    /// radius R (exact circle–point geometry).
    Pins {
        /// (angle rad, clearance m) per pin.
        pins: Vec<(f64, f64)>,
        /// Rotor radius at the contact, m.
        radius: f64,
    },
    /// N blade tips turning with the rotor against a casing with the
    /// nominal gap `clearance`, reduced in `zones` (build with
    /// [`Geometry::blades`]).
    Blades {
        /// Number of blades N.
        count: usize,
        /// Nominal blade–casing gap δ0, m.
        clearance: f64,
        /// Zones of reduced gap.
        zones: Vec<crate::model::GapZone>,
        /// (cos, sin) of each blade's angle 2π i/N on the rotor.
        offsets: Vec<[f64; 2]>,
        /// Per zone: (cos, sin) of its centre, cos of its range (beyond
        /// which it reduces nothing) and cos of half its range (within
        /// which it reduces the gap by its full depth).
        axes: Vec<([f64; 2], f64, f64)>,
    },
}

impl Geometry {
    /// Blade tips: `count` blades against a casing with gap `clearance`
    /// reduced in `zones`; the blades' and zones' directions are computed
    /// once, so an evaluation takes one sine and cosine of the spin angle
    /// for all blades (trigonometry was half of a rub run's time).
    pub fn blades(count: usize, clearance: f64, zones: Vec<crate::model::GapZone>) -> Geometry {
        let offsets = (0..count)
            .map(|i| {
                let (s, c) = (std::f64::consts::TAU * i as f64 / count as f64).sin_cos();
                [c, s]
            })
            .collect();
        let axes = zones
            .iter()
            .map(|z| {
                let (s, c) = z.location_deg.to_radians().sin_cos();
                let range = z.range_deg.to_radians();
                let pi = std::f64::consts::PI;
                ([c, s], range.min(pi).cos(), (0.5 * range).min(pi).cos())
            })
            .collect();
        Geometry::Blades {
            count,
            clearance,
            zones,
            offsets,
            axes,
        }
    }

    /// Number of contact points.
    pub fn points(&self) -> usize {
        match self {
            Geometry::Annular { .. } => 1,
            Geometry::Stops { stops } => stops.len(),
            Geometry::Pins { pins, .. } => pins.len(),
            Geometry::Blades { count, .. } => *count,
        }
    }

    /// (δ, n, κ, w) of point i at relative displacement d and rotor spin
    /// angle φ_r given as rot = (cos φ_r, sin φ_r) (used by the blades
    /// only); w is the part of the penetration rate from the turning per
    /// unit spin speed, d·t + g_r'(θ) (blades; 0 otherwise).
    #[inline]
    pub(super) fn point(&self, i: usize, d: [f64; 2], rot: [f64; 2]) -> (f64, [f64; 2], f64, f64) {
        match self {
            Geometry::Blades {
                clearance,
                zones,
                offsets,
                axes,
                ..
            } => {
                let o = offsets[i];
                let e = [rot[0] * o[0] - rot[1] * o[1], rot[1] * o[0] + rot[0] * o[1]];
                let (mut red, mut dred) = (0.0, 0.0);
                for (z, (a, cos_range, cos_half)) in zones.iter().zip(axes) {
                    let c = e[0] * a[0] + e[1] * a[1];
                    if c <= *cos_range {
                        continue;
                    }
                    if c >= *cos_half {
                        // the flat part: the full depth, no slope (as
                        // reduction_rel there, without the angle's atan2)
                        red += z.depth;
                        continue;
                    }
                    let sn = a[0] * e[1] - a[1] * e[0];
                    let (r, dr) = z.reduction_rel(sn.atan2(c));
                    red += r;
                    dred += dr;
                }
                let t = [-e[1], e[0]];
                (
                    d[0] * e[0] + d[1] * e[1] - (clearance - red),
                    e,
                    0.0,
                    d[0] * t[0] + d[1] * t[1] + dred,
                )
            }
            Geometry::Annular { clearance } => {
                // √(y² + z²), not hypot: displacements are far from
                // overflow, and libm's hypot was 8 % of a rub run
                let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                if r == 0.0 {
                    return (-clearance, [1.0, 0.0], 0.0, 0.0);
                }
                (r - clearance, [d[0] / r, d[1] / r], 1.0 / r, 0.0)
            }
            Geometry::Stops { stops } => {
                let (th, c) = stops[i];
                let e = [th.cos(), th.sin()];
                (d[0] * e[0] + d[1] * e[1] - c, e, 0.0, 0.0)
            }
            Geometry::Pins { pins, radius } => {
                let (th, c) = pins[i];
                let p = [(radius + c) * th.cos(), (radius + c) * th.sin()];
                let w = [p[0] - d[0], p[1] - d[1]];
                let rho = (w[0] * w[0] + w[1] * w[1]).sqrt();
                (radius - rho, [w[0] / rho, w[1] / rho], -1.0 / rho, 0.0)
            }
        }
    }
}

impl Contact {
    /// Local DOFs of rotor and stator (without the spin DOF).
    pub(super) fn structural(&self) -> usize {
        self.dofs.len() - usize::from(self.spin)
    }

    /// Stator displacement (y, z) from the local stator values.
    pub(super) fn stator(&self, x: &[f64]) -> [f64; 2] {
        match self.structural() {
            4 => [x[2], x[3]],
            3 => [x[2] * self.axis[0], x[2] * self.axis[1]],
            _ => [0.0; 2],
        }
    }

    /// S[a][k]: ∂(stator displacement a)/∂(stator DOF k).
    pub(super) fn stator_map(&self, a: usize, k: usize) -> f64 {
        match self.structural() {
            3 => self.axis[a],
            _ => f64::from(u8::from(a == k)),
        }
    }

    /// The stator's share −Σ_a S[a][k] f_a of the rotor's lateral `f`
    /// at stator DOF k.
    pub(super) fn stator_reaction(&self, k: usize, f: [f64; 2]) -> f64 {
        -(0..2).map(|a| self.stator_map(a, k) * f[a]).sum::<f64>()
    }

    pub(super) fn relative(&self, q: &[f64]) -> [f64; 2] {
        let us = self.stator(q);
        [q[0] - us[0] - self.offset[0], q[1] - us[1] - self.offset[1]]
    }

    pub(super) fn relative_rate(&self, v: &[f64]) -> [f64; 2] {
        let vs = self.stator(v);
        [v[0] - vs[0], v[1] - vs[1]]
    }

    /// (cos, sin) of the rotor's own spin angle at reference angle `phi`.
    pub(super) fn rotation(&self, phi: f64) -> [f64; 2] {
        if matches!(self.geometry, Geometry::Blades { .. }) {
            let (s, c) = crate::forces::spin::sin_cos(self.speed_ratio * phi);
            [c, s]
        } else {
            [1.0, 0.0]
        }
    }

    /// Penetration rate of a point with normal n and turning part w (and
    /// the turning part's gradient in d, ω_r t for blades).
    pub(super) fn rate(&self, dd: [f64; 2], omega: f64, n: [f64; 2], turn: f64) -> (f64, [f64; 2]) {
        let rate = n[0] * dd[0] + n[1] * dd[1];
        if !matches!(self.geometry, Geometry::Blades { .. }) {
            return (rate, [0.0; 2]);
        }
        let w = self.speed_ratio * omega;
        (rate + w * turn, [-w * n[1], w * n[0]])
    }
}
