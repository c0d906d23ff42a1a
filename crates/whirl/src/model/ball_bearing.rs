//! `[[ball_bearing]]`: a rolling-element bearing with radial clearance
//! between an inner ring (a rotor node or body, point `a`) and an outer ring
//! (point `b`: a body, another rotor's node, or ground when absent) —
//! paper 003 eq. 2. The physics is in `forces::ball_bearing`.

use super::{Model, Point};
use serde::{Deserialize, Serialize};

/// The outputs of a ball bearing, `<name>.<output>`, before the load of
/// each ball `ball1` … `ballN` (the element's recorded channels and the
/// outputs a ball-bearing probe may name).
pub const BALL_BEARING_OUTPUTS: &[&str] = &["force_y", "force_z", "loaded_balls", "cage_angle"];

/// A ball (or roller) bearing with N_b rolling elements and clearance r₀.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BallBearingSpec {
    /// Name for outputs (default `ball_bearingK`).
    #[serde(default)]
    pub name: Option<String>,
    /// Inner ring: a rotor node or a body.
    pub a: Point,
    /// Outer ring: a body, a rotor node, or ground when absent.
    #[serde(default)]
    pub b: Option<Point>,
    /// Number of balls (rollers) N_b.
    pub balls: usize,
    /// Outer raceway radius R, m.
    pub outer_race_radius: f64,
    /// Inner raceway radius r, m.
    pub inner_race_radius: f64,
    /// Hertzian contact stiffness C_b of one ball, N/m^n.
    pub contact_stiffness: f64,
    /// Load–deflection exponent n: 1.5 for balls (default), 10/9 for rollers.
    #[serde(default = "three_halves")]
    pub exponent: f64,
    /// Radial clearance r₀, m (negative: a preloaded set).
    pub clearance: f64,
    /// Speed of the inner ring relative to the reference rotor (default:
    /// the speed ratio of `a`'s rotor; 1 for a body).
    #[serde(default)]
    pub inner_speed_ratio: Option<f64>,
    /// Speed of the outer ring relative to the reference rotor (default:
    /// the speed ratio of `b`'s rotor; 0 for a body or ground).
    #[serde(default)]
    pub outer_speed_ratio: Option<f64>,
    /// Angle of ball 1 at spin angle 0, degrees from +y towards +z.
    #[serde(default)]
    pub cage_angle_deg: f64,
    /// Smoothing length ε of the contact transition, m (0: the exact law).
    #[serde(default)]
    pub smoothing: f64,
}

fn three_halves() -> f64 {
    1.5
}

/// Raceway geometry and ring speeds of a bearing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Raceways {
    /// Outer raceway radius R, m.
    pub outer_radius: f64,
    /// Inner raceway radius r, m.
    pub inner_radius: f64,
    /// Speed ratio of the inner ring to the reference rotor.
    pub inner_speed_ratio: f64,
    /// Speed ratio of the outer ring to the reference rotor (0 = fixed).
    pub outer_speed_ratio: f64,
}

impl Raceways {
    /// The cage's speed relative to the reference rotor, κ =
    /// (s_in r + s_out R)/(R + r) (rolling without slip on both races).
    pub fn cage_ratio(&self) -> f64 {
        let (r_o, r_i) = (self.outer_radius, self.inner_radius);
        (self.inner_speed_ratio * r_i + self.outer_speed_ratio * r_o) / (r_o + r_i)
    }

    /// Balls passing a point of the outer ring per revolution of the
    /// reference rotor: the varying-compliance order N_b |κ − s_out|
    /// (paper 003's B_N = N_b r/(R + r) for a fixed outer race).
    pub fn varying_compliance_order(&self, balls: usize) -> f64 {
        balls as f64 * (self.cage_ratio() - self.outer_speed_ratio).abs()
    }
}

impl Model {
    /// Name of `[[ball_bearing]]` number i.
    pub fn ball_bearing_name(&self, i: usize) -> String {
        self.ball_bearings[i]
            .name
            .clone()
            .unwrap_or_else(|| format!("ball_bearing{}", i + 1))
    }

    /// Speed ratio of a bearing ring at a point (`inner`: default for a
    /// body is 1, else 0).
    fn ring_speed_ratio(&self, p: Option<&Point>, inner: bool) -> f64 {
        match p {
            Some(p) if p.node.is_some() => self
                .rotor_index(p.rotor.as_deref())
                .map_or(0.0, |r| self.rotors[r].speed_ratio),
            Some(_) if inner => 1.0,
            _ => 0.0,
        }
    }

    /// The raceways and ring speeds of `[[ball_bearing]]` number i.
    pub fn ball_bearing_raceways(&self, i: usize) -> Raceways {
        let b = &self.ball_bearings[i];
        Raceways {
            outer_radius: b.outer_race_radius,
            inner_radius: b.inner_race_radius,
            inner_speed_ratio: b
                .inner_speed_ratio
                .unwrap_or_else(|| self.ring_speed_ratio(Some(&b.a), true)),
            outer_speed_ratio: b
                .outer_speed_ratio
                .unwrap_or_else(|| self.ring_speed_ratio(b.b.as_ref(), false)),
        }
    }
}
