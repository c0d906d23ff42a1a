//! `[drive]`: a non-ideal drive, where the spin of the reference rotor is
//! a state driven by a motor torque–speed curve (issue 8; paper 004), and
//! the motor curves themselves.
//!
//! Motor curves (`motor.type`):
//! - `linear`: T = T₀(1 − Ω/Ω₀) (stall torque T₀, no-load speed Ω₀);
//! - `polynomial`: T = u·C·P(Ω/C), P(x) = Σ aₖ xᵏ (ascending `coefficients`),
//!   C = `scale`, u = the unit of P (`torque_unit`, N·m or N·mm). Paper 004
//!   eq. 21 is P(x) = −0.002441x³ + 0.177x² − 5.608x + 290.65 with P in N·mm
//!   and Ω in rad/s, C = the inverter frequency in rad/s divided by 66;
//! - `table`: piecewise linear in Ω (held beyond the ends);
//! - `constant`: T = T₀ at every speed.

use super::validate::{err, finite};
use crate::InputError;
use serde::{Deserialize, Serialize};

/// `[drive]`: the spin φ of the reference rotor is a state,
/// J φ̈ = T_motor(φ̇) − T_load − c_b φ̇ − (contact friction torques) + (unbalance coupling).
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Moment of inertia about the spin axis of everything the motor turns,
    /// kg·m² (required: the motor's rotor and couplings are not in the model).
    pub inertia: Option<f64>,
    /// Initial spin speed, rad/s (default 0: start from rest).
    #[serde(default)]
    pub initial_speed_rad_s: f64,
    /// Constant load torque opposing the spin, N·m (default 0).
    #[serde(default)]
    pub load_torque: f64,
    /// Viscous torque coefficient of the drive line, N·m·s (default 0).
    #[serde(default)]
    pub viscous_torque: f64,
    /// The motor's torque–speed curve.
    pub motor: Option<MotorSpec>,
}

/// A motor torque–speed curve (`motor = { type = "linear", … }`).
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MotorSpec {
    /// `linear`, `polynomial`, `table` or `constant`.
    #[serde(rename = "type")]
    pub kind: String,
    /// linear: stall torque T₀; constant: the torque, N·m.
    #[serde(default)]
    pub torque: Option<f64>,
    /// linear: no-load speed Ω₀, rad/s.
    #[serde(default)]
    pub no_load_speed_rad_s: Option<f64>,
    /// polynomial: a₀, a₁, … of P(x), ascending powers of x = Ω/C (Ω in rad/s).
    #[serde(default)]
    pub coefficients: Vec<f64>,
    /// polynomial: C (default 1).
    #[serde(default)]
    pub scale: Option<f64>,
    /// polynomial: the unit of P, `"N·m"` (default) or `"N·mm"` (also `N*m`, `N*mm`, `Nm`, `Nmm`).
    #[serde(default)]
    pub torque_unit: Option<String>,
    /// table: speeds, rad/s, strictly increasing.
    #[serde(default)]
    pub speed_rad_s: Vec<f64>,
    /// table: torques, N·m, one per speed.
    #[serde(default)]
    pub torques: Vec<f64>,
}

/// A validated motor curve.
#[derive(Debug, Clone, PartialEq)]
pub enum Motor {
    /// T₀(1 − Ω/Ω₀).
    Linear {
        /// Stall torque, N·m.
        stall_torque: f64,
        /// No-load speed, rad/s.
        no_load_speed: f64,
    },
    /// unit·C·P(Ω/C).
    Polynomial {
        /// Ascending coefficients of P.
        coefficients: Vec<f64>,
        /// C.
        scale: f64,
        /// N·m per unit of P.
        unit: f64,
    },
    /// Piecewise linear (speed rad/s, torque N·m), held beyond the ends.
    Table {
        /// Speeds, rad/s, increasing.
        speed: Vec<f64>,
        /// Torques, N·m.
        torque: Vec<f64>,
    },
    /// T₀.
    Constant {
        /// N·m.
        torque: f64,
    },
}

impl Motor {
    /// Torque at spin speed `w` (rad/s), N·m, and its derivative dT/dΩ.
    pub fn torque(&self, w: f64) -> (f64, f64) {
        match self {
            Motor::Linear {
                stall_torque,
                no_load_speed,
            } => (
                stall_torque * (1.0 - w / no_load_speed),
                -stall_torque / no_load_speed,
            ),
            Motor::Polynomial {
                coefficients,
                scale,
                unit,
            } => {
                // Horner for P and P' at x = w/C; T = u C P(x), dT/dw = u P'(x)
                let x = w / scale;
                let (mut p, mut dp) = (0.0, 0.0);
                for &a in coefficients.iter().rev() {
                    dp = dp * x + p;
                    p = p * x + a;
                }
                (unit * scale * p, unit * dp)
            }
            Motor::Table { speed, torque } => {
                let n = speed.len();
                if n == 1 || w <= speed[0] {
                    return (torque[0], 0.0);
                }
                if w >= speed[n - 1] {
                    return (torque[n - 1], 0.0);
                }
                let k = speed.partition_point(|&s| s <= w).clamp(1, n - 1);
                let slope = (torque[k] - torque[k - 1]) / (speed[k] - speed[k - 1]);
                (torque[k - 1] + slope * (w - speed[k - 1]), slope)
            }
            Motor::Constant { torque } => (*torque, 0.0),
        }
    }
}

impl MotorSpec {
    /// Check the fields of `type` (errors name `field.…`) and build the curve.
    pub fn build(&self, field: &str) -> Result<Motor, InputError> {
        let f = |k: &str| format!("{field}.{k}");
        let unused = |names: &[&str]| -> Result<(), InputError> {
            let given = [
                ("torque", self.torque.is_some()),
                ("no_load_speed_rad_s", self.no_load_speed_rad_s.is_some()),
                ("coefficients", !self.coefficients.is_empty()),
                ("scale", self.scale.is_some()),
                ("torque_unit", self.torque_unit.is_some()),
                ("speed_rad_s", !self.speed_rad_s.is_empty()),
                ("torques", !self.torques.is_empty()),
            ];
            match given.iter().find(|(n, g)| *g && !names.contains(n)) {
                Some((n, _)) => Err(err(f(n), format!("is not used by a `{}` motor", self.kind))),
                None => Ok(()),
            }
        };
        let need = |v: Option<f64>, k: &str| -> Result<f64, InputError> {
            let v = v.ok_or_else(|| err(f(k), format!("required by a `{}` motor", self.kind)))?;
            finite(&f(k), v)?;
            Ok(v)
        };
        match self.kind.as_str() {
            "linear" => {
                unused(&["torque", "no_load_speed_rad_s"])?;
                let t0 = need(self.torque, "torque")?;
                let w0 = need(self.no_load_speed_rad_s, "no_load_speed_rad_s")?;
                if w0 <= 0.0 {
                    return Err(err(
                        f("no_load_speed_rad_s"),
                        format!("must be > 0, got {w0}"),
                    ));
                }
                Ok(Motor::Linear {
                    stall_torque: t0,
                    no_load_speed: w0,
                })
            }
            "polynomial" => {
                unused(&["coefficients", "scale", "torque_unit"])?;
                if self.coefficients.is_empty() {
                    return Err(err(f("coefficients"), "required by a `polynomial` motor"));
                }
                for (i, &a) in self.coefficients.iter().enumerate() {
                    finite(&format!("{field}.coefficients[{i}]"), a)?;
                }
                let scale = self.scale.unwrap_or(1.0);
                finite(&f("scale"), scale)?;
                if scale <= 0.0 {
                    return Err(err(f("scale"), format!("must be > 0, got {scale}")));
                }
                let unit = match self.torque_unit.as_deref() {
                    None | Some("N·m" | "N*m" | "Nm" | "N m") => 1.0,
                    Some("N·mm" | "N*mm" | "Nmm" | "N mm") => 1e-3,
                    Some(u) => {
                        return Err(err(
                            f("torque_unit"),
                            format!("unknown unit `{u}`: \"N·m\" or \"N·mm\""),
                        ))
                    }
                };
                Ok(Motor::Polynomial {
                    coefficients: self.coefficients.clone(),
                    scale,
                    unit,
                })
            }
            "table" => {
                unused(&["speed_rad_s", "torques"])?;
                if self.speed_rad_s.is_empty() {
                    return Err(err(f("speed_rad_s"), "required by a `table` motor"));
                }
                if self.torques.len() != self.speed_rad_s.len() {
                    return Err(err(
                        f("torques"),
                        format!(
                            "needs one torque per speed: {} speeds, {} torques",
                            self.speed_rad_s.len(),
                            self.torques.len()
                        ),
                    ));
                }
                for (i, (&s, &t)) in self.speed_rad_s.iter().zip(&self.torques).enumerate() {
                    finite(&format!("{field}.speed_rad_s[{i}]"), s)?;
                    finite(&format!("{field}.torques[{i}]"), t)?;
                    if i > 0 && s <= self.speed_rad_s[i - 1] {
                        return Err(err(
                            format!("{field}.speed_rad_s[{i}]"),
                            "speeds must be strictly increasing",
                        ));
                    }
                }
                Ok(Motor::Table {
                    speed: self.speed_rad_s.clone(),
                    torque: self.torques.clone(),
                })
            }
            "constant" => {
                unused(&["torque"])?;
                Ok(Motor::Constant {
                    torque: need(self.torque, "torque")?,
                })
            }
            k => Err(err(
                f("type"),
                format!("unknown motor `{k}`: linear, polynomial, table or constant"),
            )),
        }
    }
}

/// A validated drive.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveSpec {
    /// J, kg·m².
    pub inertia: f64,
    /// Initial spin speed, rad/s.
    pub initial_speed: f64,
    /// Constant load torque, N·m.
    pub load_torque: f64,
    /// Viscous torque coefficient, N·m·s.
    pub viscous_torque: f64,
    /// Motor curve.
    pub motor: Motor,
}

impl Drive {
    /// Check every field (errors name `drive.…`) and build the drive.
    pub fn build(&self) -> Result<DriveSpec, InputError> {
        let inertia = self
            .inertia
            .ok_or_else(|| err("drive.inertia", "required: J about the spin axis, kg·m²"))?;
        finite("drive.inertia", inertia)?;
        if inertia <= 0.0 {
            return Err(err("drive.inertia", format!("must be > 0, got {inertia}")));
        }
        for (k, v) in [
            ("initial_speed_rad_s", self.initial_speed_rad_s),
            ("load_torque", self.load_torque),
            ("viscous_torque", self.viscous_torque),
        ] {
            finite(&format!("drive.{k}"), v)?;
        }
        if self.viscous_torque < 0.0 {
            return Err(err(
                "drive.viscous_torque",
                format!("must be ≥ 0, got {}", self.viscous_torque),
            ));
        }
        let motor = self
            .motor
            .as_ref()
            .ok_or_else(|| {
                err(
                    "drive.motor",
                    "required: { type = \"linear\" | \"polynomial\" | \"table\" | \"constant\", … }",
                )
            })?
            .build("drive.motor")?;
        Ok(DriveSpec {
            inertia,
            initial_speed: self.initial_speed_rad_s,
            load_torque: self.load_torque,
            viscous_torque: self.viscous_torque,
            motor,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(kind: &str) -> MotorSpec {
        MotorSpec {
            kind: kind.into(),
            ..Default::default()
        }
    }

    #[test]
    fn linear_and_constant_curves() {
        let m = MotorSpec {
            torque: Some(2.0),
            no_load_speed_rad_s: Some(100.0),
            ..spec("linear")
        }
        .build("m")
        .unwrap();
        assert_eq!(m.torque(0.0), (2.0, -0.02));
        assert_eq!(m.torque(100.0).0, 0.0);
        assert_eq!(m.torque(25.0).0, 1.5);
        let c = MotorSpec {
            torque: Some(0.3),
            ..spec("constant")
        }
        .build("m")
        .unwrap();
        assert_eq!(c.torque(1e3), (0.3, 0.0));
    }

    /// Paper 004 eq. 21 at a 10 Hz inverter: C = 2π·10/66; the stall torque
    /// is C·290.65 N·mm, the torque vanishes at C·x₀ with x₀ = 65.2640398 the
    /// real root of P (numpy.roots; P(x₀) ≈ 0 to the 9 digits given), and
    /// dT/dΩ is the derivative of the polynomial (central differences).
    #[test]
    fn paper004_polynomial() {
        let c = std::f64::consts::TAU * 10.0 / 66.0;
        let m = MotorSpec {
            coefficients: vec![290.65, -5.608, 0.177, -0.002441],
            scale: Some(c),
            torque_unit: Some("N·mm".into()),
            ..spec("polynomial")
        }
        .build("m")
        .unwrap();
        assert!((m.torque(0.0).0 - c * 0.29065).abs() < 1e-15);
        let x0 = 65.264_039_8;
        assert!(m.torque(c * x0).0.abs() < 1e-9, "{:?}", m.torque(c * x0));
        for w in [5.0, 30.0, 60.0] {
            let h = 1e-4;
            let fd = (m.torque(w + h).0 - m.torque(w - h).0) / (2.0 * h);
            assert!(
                (m.torque(w).1 - fd).abs() < 1e-9,
                "{w}: {} vs {fd}",
                m.torque(w).1
            );
        }
    }

    #[test]
    fn table_interpolates_and_holds() {
        let m = MotorSpec {
            speed_rad_s: vec![0.0, 10.0, 30.0],
            torques: vec![1.0, 0.8, 0.0],
            ..spec("table")
        }
        .build("m")
        .unwrap();
        assert_eq!(m.torque(-1.0), (1.0, 0.0));
        assert!((m.torque(5.0).0 - 0.9).abs() < 1e-15);
        assert!((m.torque(20.0).0 - 0.4).abs() < 1e-15);
        assert!((m.torque(20.0).1 + 0.04).abs() < 1e-15);
        assert_eq!(m.torque(40.0), (0.0, 0.0));
    }

    #[test]
    fn errors_name_the_field() {
        for (s, field, reason) in [
            (spec("linear"), "m.torque", "required"),
            (
                MotorSpec {
                    torque: Some(1.0),
                    no_load_speed_rad_s: Some(-1.0),
                    ..spec("linear")
                },
                "m.no_load_speed_rad_s",
                "> 0",
            ),
            (
                MotorSpec {
                    torque: Some(1.0),
                    coefficients: vec![1.0],
                    ..spec("constant")
                },
                "m.coefficients",
                "not used",
            ),
            (
                MotorSpec {
                    coefficients: vec![1.0, f64::NAN],
                    ..spec("polynomial")
                },
                "m.coefficients[1]",
                "finite",
            ),
            (
                MotorSpec {
                    coefficients: vec![1.0],
                    torque_unit: Some("lbf·ft".into()),
                    ..spec("polynomial")
                },
                "m.torque_unit",
                "unknown unit",
            ),
            (
                MotorSpec {
                    speed_rad_s: vec![0.0, 0.0],
                    torques: vec![1.0, 1.0],
                    ..spec("table")
                },
                "m.speed_rad_s[1]",
                "increasing",
            ),
            (
                MotorSpec {
                    speed_rad_s: vec![0.0],
                    torques: vec![],
                    ..spec("table")
                },
                "m.torques",
                "one torque per speed",
            ),
            (spec("diesel"), "m.type", "unknown motor"),
        ] {
            let e = s.build("m").unwrap_err();
            assert_eq!(e.field, field, "{e}");
            assert!(e.reason.contains(reason), "{e}");
        }
        let d = Drive::default();
        assert_eq!(d.build().unwrap_err().field, "drive.inertia");
        let d = Drive {
            inertia: Some(1e-3),
            ..Default::default()
        };
        assert_eq!(d.build().unwrap_err().field, "drive.motor");
    }
}
