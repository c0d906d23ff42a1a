#!/usr/bin/env python3
"""How paper 000's parameter set (whirl::validation::paper000::PAPER000) was found.

The paper's appendix with its parameters is missing. With steel (E = 210 GPa, 7850 kg/m³) and the
paper's support (5000 N/m, 10 N·s/m at 3l/4), four unknowns — shaft length l and radius r, disc
mass m_d and radius R (thickness h = m_d/(ρπR²)) — are solved for four conditions:

  the three natural frequencies at rest 25.64, 163.77, 926.14 rad/s, and
  the resonant disc amplitude for 87 g·mm at 25.64 rad/s = 10 mm·√(87/80)
  (87 g·mm reaches the 10 mm gap and 80 g·mm does not: the middle of that window on a log scale).

Two discs share m_d and I_d (a thin one, R = 60.9 mm, and a thick one, R = 18.3 mm): with K_Ω² = the
gyroscopic coefficients, the forward synchronous response depends on I_d only. whirl uses the thin
one (a disc); the thick one gives the same frequencies and thresholds.

This is a design-time search (numpy + scipy, not needed by whirl or its tests); it re-implements the
model's matrices of crates/whirl/src/validation/paper000.rs in numpy for the search only — whirl's
validation (`whirl validate --case paper000_model`, `paper000_thresholds`) checks the result.

    python3 -m pip install numpy scipy && python3 examples/vertical_rotor/fit_parameters.py
"""
import itertools

import numpy as np
from numpy import pi
from scipy.optimize import least_squares

E, RHO, G, K, C = 2.1e11, 7850.0, 9.81, 5000.0, 10.0
TARGET = np.array([25.64, 163.77, 926.14])
A_TARGET = 10e-3 * np.sqrt(87.0 / 80.0)


def plane(l, r, md, i_d, i_p):
    """One plane's M, K, C, S in (x_d, a1, a2); S is the gyroscopic = spin-softening coefficient."""
    a, i_a = pi * r * r, pi * r**4 / 4
    ms = RHO * a * l
    pp = np.array([[l / 3, l / pi, -l / (2 * pi)], [l / pi, l / 2, 0], [-l / (2 * pi), 0, l / 2]])
    dd = np.diag([1 / l, pi**2 / (2 * l), 2 * pi**2 / l])
    tip = np.array([1 / l, -pi / l, 2 * pi / l])
    m = RHO * a * pp + RHO * i_a * dd + i_d * np.outer(tip, tip)
    m[0, 0] += md
    tension = np.array([[(md + ms / 2) / l, 2 * ms / (pi * l), 0],
                        [2 * ms / (pi * l), pi**2 * (md / 2 + ms / 4) / l, 20 * ms / (9 * l)],
                        [0, 20 * ms / (9 * l), 4 * pi**2 * (md / 2 + ms / 4) / l]])
    k = np.diag([0, pi**4 * E * i_a / (2 * l**3), 8 * pi**4 * E * i_a / l**3]) + G * tension
    p = np.array([0.75, np.sqrt(0.5), -1.0])
    s = i_p * np.outer(tip, tip) + 2 * RHO * i_a * dd
    return m, k + K * np.outer(p, p), C * np.outer(p, p), s


def disc(md, rd):
    h = md / (RHO * pi * rd * rd)
    return h, md * (rd * rd / 4 + h * h / 12), md * rd * rd / 2


def frequencies(l, r, md, i_d, i_p):
    m, k, _, _ = plane(l, r, md, i_d, i_p)
    return np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(m, k)).real))


def amplitude(w, l, r, md, i_d, i_p, me=87e-6):
    """Forward synchronous response of the disc (complex form s = y + iz), gyroscopics and K_Ω² on."""
    m, k, c, s = plane(l, r, md, i_d, i_p)
    d = -w * w * m + 1j * w * c + w * w * s + k - w * w * s
    return abs(np.linalg.solve(d, np.array([me * w * w, 0, 0]))[0])


def residual(x):
    l, r, rd, md = x
    _, i_d, i_p = disc(md, rd)
    return np.r_[frequencies(l, r, md, i_d, i_p) / TARGET - 1, amplitude(25.64, l, r, md, i_d, i_p) / A_TARGET - 1]


found = []
for r0, rd0 in itertools.product([1.0e-3, 1.1e-3, 1.2e-3], [0.015, 0.02, 0.05, 0.06, 0.07]):
    s = least_squares(residual, [0.25, r0, rd0, 0.85], bounds=([0.05, 2e-4, 3e-3, 0.05], [3, 0.05, 0.5, 10]),
                      xtol=1e-15, ftol=1e-15, gtol=1e-15)
    if s.cost < 1e-20 and not any(np.allclose(s.x, t, rtol=1e-5) for t in found):
        found.append(s.x)
for l, r, rd, md in found:
    h, i_d, i_p = disc(md, rd)
    print(f"l = {l:.6f} m, shaft d = {2 * r * 1e3:.6f} mm, disc R = {rd * 1e3:.4f} mm, h = {h * 1e3:.3f} mm, "
          f"m_d = {md:.5f} kg, I_d = {i_d:.4e}, I_p = {i_p:.4e} kg·m²")
