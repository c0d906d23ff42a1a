//! Rayleigh damping from two modal damping ratios (paper 001 eqs. 11–12):
//! with ξ1, ξ2 at ω1, ω2,
//! α = 2ω1ω2(ξ1ω2 − ξ2ω1)/(ω2² − ω1²), β = 2(ξ2ω2 − ξ1ω1)/(ω2² − ω1²),
//! so that C = αM + βK gives ξ_i = α/(2ω_i) + βω_i/2 at both frequencies.
//! When the frequencies are not given, ω1, ω2 are the first two forward
//! critical speeds (1×) of the system without this damping.

use super::campbell::{campbell, forward_critical_speeds_rpm, linspace, search_limit};
use super::modal::modes;
use crate::system::System;
use crate::SolveError;
use std::f64::consts::PI;

/// α, β from ξ1, ξ2 at ω1, ω2 (rad/s).
pub fn rayleigh_coefficients(zeta: [f64; 2], w: [f64; 2]) -> (f64, f64) {
    let (w1, w2) = (w[0], w[1]);
    let den = w2 * w2 - w1 * w1;
    let alpha = 2.0 * w1 * w2 * (zeta[0] * w2 - zeta[1] * w1) / den;
    let beta = 2.0 * (zeta[1] * w2 - zeta[0] * w1) / den;
    (alpha, beta)
}

/// First two forward 1× critical speeds, rad/s.
pub fn first_two_forward_critical_speeds(sys: &System) -> Result<[f64; 2], SolveError> {
    let rest = modes(sys, 0.0, 8)?;
    let mut limit = search_limit(&rest, 2, 1.0);
    for _ in 0..4 {
        // the grid only brackets the crossings (each is then converged by
        // Illinois on the full system, to 1e-10): 41 speeds bracket the
        // same ones as the 81 used before (α, β of the two-disk rotor move
        // by 1.3e-12 relative) at half the banded factorisations — this
        // set-up was 0.45 of `whirl modal`'s 0.57 s on an 800-element rotor
        let grid = linspace(0.0, crate::rad_s_to_rpm(limit), 41);
        let c = campbell(sys, &grid, 8, 1.0)?;
        let f = forward_critical_speeds_rpm(&c);
        if f.len() >= 2 {
            return Ok([crate::rpm_to_rad_s(f[0]), crate::rpm_to_rad_s(f[1])]);
        }
        limit *= 2.0;
    }
    Err(SolveError::NoConvergence {
        what: "modal Rayleigh damping".into(),
        detail: "fewer than two forward critical speeds found; give damping.modal.frequencies_hz"
            .into(),
    })
}

/// Replace a pending `[damping] modal = …` by Rayleigh coefficients.
pub fn resolve_modal_rayleigh(sys: &mut System) -> Result<(), SolveError> {
    let Some(md) = sys.pending_modal_damping.take() else {
        return Ok(());
    };
    let w = match md.frequencies_hz {
        Some(f) => [2.0 * PI * f[0], 2.0 * PI * f[1]],
        None => first_two_forward_critical_speeds(sys)?,
    };
    if (w[1] - w[0]).abs() <= 1e-9 * w[1].abs() {
        return Err(SolveError::Input(crate::InputError {
            file: String::new(),
            field: "damping.modal".into(),
            position: None,
            reason: format!(
                "the two frequencies coincide ({:.6} rad/s): α, β are undefined",
                w[0]
            ),
        }));
    }
    let (a, b) = rayleigh_coefficients(md.zeta, w);
    if a < 0.0 || b < 0.0 {
        return Err(SolveError::Input(crate::InputError {
            file: String::new(),
            field: "damping.modal.zeta".into(),
            position: None,
            reason: format!(
                "ξ = {:?} at {:.4}/{:.4} Hz gives α = {a:.4e}, β = {b:.4e}; a negative coefficient makes some modes unstable",
                md.zeta,
                w[0] / (2.0 * PI),
                w[1] / (2.0 * PI)
            ),
        }));
    }
    sys.apply_rayleigh(a, b);
    Ok(())
}
