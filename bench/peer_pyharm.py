#!/usr/bin/env python3
"""whirl's harmonic balance (`whirl branch`) against the open Python HB +
continuation package pyHarm-os 1.2.2, timed in the same run (the machine is
shared: ratios, not absolute times), and the two answers side by side.

Two problems, defined identically in both tools:

- the lumped Jeffcott rotor in a friction ring (examples/hb/jeffcott_ring_lumped.toml,
  the branch of crates/whirl/benches/hb.rs): m = 2 kg, k = 8e4 N/m in y and z
  (omega_n = 200 rad/s), zeta = 0.1, unbalance m e (e = 0.5 clearance), clearance
  0.1 mm, ring stiffness 5k on the radial penetration r - c, friction mu = 0.1 as
  mu N tanh(v_rel / 1e-3) with v_rel = Omega R + t.v (R = 0.05 m), continued in the
  spin Omega = 60 ... 600 rad/s at H = 5, 7, 9;
- a hardening Duffing oscillator (examples/hb/duffing.toml): y'' + 4 y' + 1e4 y
  + 1e7 y^3 = 10 cos(w t), w = 50 ... 200 rad/s, H = 7.

pyHarm has no radial (annular) contact and no sliding-velocity friction: its
gap elements act along one fixed direction and its friction is a Jenkins
(stick spring) element. The ring is therefore a pyHarm element written here
(`WhirlRing`, a NodeToNodeElement registered with pyHarm_plugin, AFT with an
exact Jacobian compiled by numba like pyHarm's own elements) with whirl's
force law; everything else is pyHarm's own: the substructure (M, C, K), the
unbalance as two GOForcing loads (om^2, harmonic 1, cos on y, sin on z),
CosinusForcing and CubicSpring for the Duffing, its default solver
(scipy root 'hybr'), tangent predictor, pseudo-arclength corrector, step
rule and bounds stopper, its non-dimensionalisation (lc = clearance or
10 mm, wc = omega_n). The AFT uses whirl's sample count (the power of two
>= 4(2H + 1)). pyHarm computes no stability; it flags a point where
det(dR/dx) changes sign (a fold, not located). whirl computes the Floquet
multipliers of every point and locates the bifurcations (its default); the
`--no-stability` line is the like-for-like cost of the branch alone.

Timing: pyHarm's `Solve` only (not the import, not building the Maestro),
after one untimed warm-up solve in the same process (numba's compilation
and cache loading); whirl as the `wall_time_s` of summary.json and,
separately, the wall time of the `whirl branch` process. Median of RUNS
runs (default 3). Per point = time / converged points of that tool.

Run (from anywhere; paths are taken from this file's place) after `cargo build --release -p whirl-cli`,
with the Python that has pyHarm (else pyHarm is skipped and whirl still
timed):

    python3 -m venv /tmp/venv_pyharm && /tmp/venv_pyharm/bin/pip install pyharm-os==1.2.2
    /tmp/venv_pyharm/bin/python bench/peer_pyharm.py [RUNS]

WHIRL_BIN names another binary; RING_H (default "5,7,9") the ring's
harmonics.
"""
import csv
import json
import logging
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import warnings

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WHIRL = os.path.abspath(os.environ.get("WHIRL_BIN", os.path.join(ROOT, "target/release/whirl")))
RING_H = [int(h) for h in os.environ.get("RING_H", "5,7,9").split(",")]

# the ring problem
M_R, K_R, ZETA, KAPPA, EPS, MU, CLR, VS, RAD = 2.0, 8e4, 0.1, 5.0, 0.5, 0.1, 1e-4, 1e-3, 0.05
WN_R = math.sqrt(K_R / M_R)  # 200 rad/s
C_R = 2 * ZETA * math.sqrt(K_R * M_R)
RING_RANGE = (0.3 * WN_R, 3.0 * WN_R)
# the Duffing problem
M_D, K_D, C_D, K3_D, F_D = 1.0, 1e4, 4.0, 1e7, 10.0
WN_D = math.sqrt(K_D / M_D)  # 100 rad/s
DUFF_RANGE = (0.5 * WN_D, 2.0 * WN_D)
HZ = 1 / (2 * math.pi)


def samples(h):
    """whirl's default AFT samples: the power of two >= 4(2H + 1)."""
    n = 1
    while n < 4 * (2 * h + 1):
        n *= 2
    return n


# ---------------------------------------------------------------- whirl


def whirl_branch(model, param, h, out, extra=()):
    cmd = [WHIRL, "branch", model, "--param", param, "--harmonics", str(h), "--out", out, *extra]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode not in (0, 1):
        sys.exit(f"{' '.join(cmd)} failed: {r.stderr}")
    s = json.load(open(os.path.join(out, "summary.json")))
    return s, wall


def whirl_case(tmp, tag, model, param, h, runs, to_rad_s, probe):
    """Median times of `whirl branch` (with and without stability) and its answers."""
    ws, wp, ns = [], [], []
    for k in range(runs):
        s, wall = whirl_branch(model, param, h, f"{tmp}/{tag}_{k}")
        ws.append(s["wall_time_s"])
        wp.append(wall)
        s0, _ = whirl_branch(model, param, h, f"{tmp}/{tag}_ns{k}", ["--no-stability"])
        ns.append(s0["wall_time_s"])
    # one more (untimed) for the answers as CSV (no pyarrow needed)
    s, _ = whirl_branch(model, param, h, f"{tmp}/{tag}_csv", ["--csv"])
    rows = list(csv.DictReader(open(f"{tmp}/{tag}_csv/branch.csv")))
    i = max(range(len(rows)), key=lambda j: float(rows[j][probe]))
    return dict(
        points=s["points"], points_ns=s0["points"], wall=statistics.median(ws),
        proc=statistics.median(wp), wall_ns=statistics.median(ns),
        peak=float(rows[i][probe]), peak_at=to_rad_s(float(rows[i][param.split("=")[0]])),
        unstable=sum(r["stability"] == "unstable" for r in rows),
        bif=[(b["kind"], to_rad_s(b["parameter"])) for b in s["bifurcations"]],
    )


# ---------------------------------------------------------------- pyHarm


def load_pyharm():
    """Import pyHarm (lazily) and register the ring element; None when absent."""
    try:
        warnings.filterwarnings("ignore", module="numba")
        warnings.filterwarnings("ignore", message=".*faster on contiguous arrays.*")
        import numpy as np
        from numba import njit
        import pyHarm
        from pyHarm.Maestro import Maestro
        from pyHarm.BaseUtilFuncs import pyHarm_plugin
        from pyHarm.DynamicOperator import compute_DFT
        from pyHarm.Elements.NodeToNodeElements.NodeToNodeElement import NodeToNodeElement
    except ImportError:
        return None
    logging.disable(logging.WARNING)  # pyHarm logs every point at INFO, folds at WARNING

    @njit(cache=False)  # compiled in the warm-up; writes nothing
    def ring_rj(x, om, ay, az, nab, dft, dtf, kn, g, mu, vs, rad, want_jac):
        """whirl's annular penalty contact with tanh friction, by AFT: the
        residual (minus the harmonics of the force on the rotor), its exact
        Jacobian in x and its derivative in om (physical units; zeros
        unless want_jac)."""
        qy = ay @ x
        qz = az @ x
        y = qy @ dft
        z = qz @ dft
        vy = (om * (nab @ qy)) @ dft
        vz = (om * (nab @ qz)) @ dft
        nt = y.shape[0]
        fy = np.zeros(nt)
        fz = np.zeros(nt)
        g_ = np.zeros((4, nt))   # d f_(y,z) / d (y, z): yy, yz, zy, zz
        h_ = np.zeros((4, nt))   # d f / d (vy, vz)
        fo = np.zeros((2, nt))   # d f / d om (explicit: the surface speed om R)
        for i in range(nt):
            r = math.sqrt(y[i] * y[i] + z[i] * z[i])
            if r <= g:
                continue
            ny, nz = y[i] / r, z[i] / r
            ty, tz = -nz, ny
            nf = kn * (r - g)
            v = om * rad + ty * vy[i] + tz * vz[i]
            s = math.tanh(v / vs)
            sp = (1.0 - s * s) / vs
            tf = mu * nf * s
            fy[i] = -nf * ny - tf * ty
            fz[i] = -nf * nz - tf * tz
            # P = (I - n n^T)/r; dv/dd = P Q^T v, Q^T v = (vz, -vy)
            p11, p12, p22 = (1 - ny * ny) / r, -ny * nz / r, (1 - nz * nz) / r
            w1, w2 = vz[i], -vy[i]
            dv1, dv2 = p11 * w1 + p12 * w2, p12 * w1 + p22 * w2
            dt1 = mu * s * kn * ny + mu * nf * sp * dv1
            dt2 = mu * s * kn * nz + mu * nf * sp * dv2
            # Q P = [[-p12, -p22], [p11, p12]]
            g_[0, i] = -kn * ny * ny - nf * p11 - ty * dt1 - tf * (-p12)
            g_[1, i] = -kn * ny * nz - nf * p12 - ty * dt2 - tf * (-p22)
            g_[2, i] = -kn * nz * ny - nf * p12 - tz * dt1 - tf * p11
            g_[3, i] = -kn * nz * nz - nf * p22 - tz * dt2 - tf * p12
            c = -mu * nf * sp
            h_[0, i] = c * ty * ty
            h_[1, i] = c * ty * tz
            h_[2, i] = c * tz * ty
            h_[3, i] = c * tz * tz
            fo[0, i] = c * rad * ty
            fo[1, i] = c * rad * tz
        a = (ay, az)
        res = -(ay.T @ (fy @ dtf) + az.T @ (fz @ dtf))
        n = x.shape[0]
        jac = np.zeros((n, n))
        djdom = np.zeros(n)
        if not want_jac:
            return res, jac, djdom
        vel = ((nab @ qy) @ dft, (nab @ qz) @ dft)  # d(v)/d om
        for d in range(2):
            dom_t = fo[d].copy()
            for e in range(2):
                gd = g_[2 * d + e]
                hd = h_[2 * d + e]
                bg = (dft @ (gd.reshape(-1, 1) * dtf)).T
                bh = (dft @ (hd.reshape(-1, 1) * dtf)).T
                jac -= a[d].T @ ((bg + om * (bh @ nab)) @ a[e])
                dom_t += hd * vel[e]
            djdom -= a[d].T @ (dom_t @ dtf)
        return res, jac, djdom

    class WhirlRing(NodeToNodeElement):
        """Annular penalty contact (clearance g, stiffness k_n) with tanh
        friction on the sliding speed om R + t.v, between the node and ground:
        whirl's `geometry = "annular"`, `law = "penalty"`, `friction_model = "tanh"`."""
        factory_keyword: str = "WhirlRing"

        def __post_init__(self):
            self.kn, self.g = self.data["k_n"], self.data["g"]
            self.mu, self.vs, self.rad = self.data["mu"], self.data["vs"], self.data["radius"]
            self.lc, self.wc = 1.0, 1.0

        def __flag_update__(self):
            self.flag_nonlinear = True
            self.flag_AFT = True

        def generateIndices(self, expl_dofs):
            super().generateIndices(expl_dofs)
            p = self.Pslave - self.Pmaster
            self.ay = np.ascontiguousarray(self.Pdir[0] @ p)
            self.az = np.ascontiguousarray(self.Pdir[1] @ p)
            self.nab = np.ascontiguousarray(self.nabla)
            self.dft = np.ascontiguousarray(self.D["ft"])
            self.dtf = np.ascontiguousarray(self.D["tf"])

        def adim(self, lc, wc):
            self.lc, self.wc = lc, wc
            self.flag_adim = True

        def _eval(self, xg, om, want_jac):
            x = np.ascontiguousarray(xg[self.indices]) * self.lc
            return ring_rj(x, om * self.wc, self.ay, self.az, self.nab, self.dft, self.dtf,
                           self.kn, self.g, self.mu, self.vs, self.rad, want_jac)

        def evalResidual(self, xg, om):
            self.R = self._eval(xg, om, False)[0]
            return self.R

        def evalJacobian(self, xg, om):
            _, j, jo = self._eval(xg, om, True)
            self.J, self.dJdom = j * self.lc, jo * self.wc
            return self.J, self.dJdom

    pyHarm_plugin(WhirlRing)
    return dict(np=np, Maestro=Maestro, compute_DFT=compute_DFT, version=pyHarm.__version__)


def frf(lo, hi, ds_max):
    return {"frf": {"study": "frf", "puls_inf": lo, "puls_sup": hi, "ds0": ds_max / 5,
                    "ds_min": 1e-8, "ds_max": ds_max, "sign_ds": 1, "verbose": False,
                    "stepsizer": "acceptance", "predictor": "tangent",
                    "corrector": "arc_length", "stopper": "bounds"}}


def ring_input(ph, h):
    np = ph["np"]
    I = np.eye(2)
    me = M_R * EPS * CLR
    return {
        "analysis": frf(*RING_RANGE, 0.1),
        "system": {"type": "Base", "nh": h, "nti": samples(h),
                   "adim": {"status": True, "lc": CLR, "wc": WN_R}},
        "substructures": {"disc": {"matrix": {"M": M_R * I, "C": C_R * I, "K": K_R * I,
                                              "G": 0 * I}, "ndofs": 2}},
        "connectors": {
            # m e om^2 (cos om t, sin om t): om^2 nabla^2 = -om^2 on harmonic 1
            "unb_y": {"type": "GOForcing", "connect": {"disc": [0]}, "dirs": [0],
                      "dto": 2, "ho": 1, "phi": 0.0, "amp": -me},
            "unb_z": {"type": "GOForcing", "connect": {"disc": [0]}, "dirs": [1],
                      "dto": 2, "ho": 1, "phi": math.pi / 2, "amp": -me},
            "ring": {"type": "WhirlRing", "connect": {"disc": [0]}, "dirs": [0, 1],
                     "k_n": KAPPA * K_R, "g": CLR, "mu": MU, "vs": VS, "radius": RAD},
        },
    }


def duffing_input(ph, h):
    np = ph["np"]
    return {
        "analysis": frf(*DUFF_RANGE, 0.1),
        "system": {"type": "Base", "nh": h, "nti": samples(h),
                   "adim": {"status": True, "lc": 0.01, "wc": WN_D}},
        "substructures": {"duff": {"matrix": {"M": np.array([[M_D]]), "C": np.array([[C_D]]),
                                              "K": np.array([[K_D]]), "G": np.zeros((1, 1))},
                                   "ndofs": 1}},
        "connectors": {
            "load": {"type": "CosinusForcing", "connect": {"duff": [0]}, "dirs": [0], "amp": F_D},
            "cubic": {"type": "CubicSpring", "connect": {"duff": [0]}, "dirs": [0], "k": K3_D},
        },
    }


def pyharm_solve(ph, data):
    np = ph["np"]
    m = ph["Maestro"](data)
    nl = m.nls["frf"]
    nl.Solve(None)
    acc = [s for s in nl.SolList if s.flag_accepted]
    return m, nl, acc, nl.timetosolve


def pyharm_case(ph, build, h, runs):
    np = ph["np"]
    pyharm_solve(ph, build(ph, h))  # warm-up: numba compilation / cache load
    times = []
    for _ in range(runs):
        m, nl, acc, t = pyharm_solve(ph, build(ph, h))
        times.append(t)
    lc, wc = m.system.lc, m.system.wc
    dft = ph["compute_DFT"](512, h)["ft"]
    # the harmonics of y (DOF 0), in the DFT's order (0, 1c, 1s, 2c, ...)
    edf = m.system.expl_dofs
    iy = np.sort(edf[edf["dof_num"] == 0].index.to_numpy())
    amp = [np.max(np.abs(s.x[iy] @ dft)) * lc for s in acc]
    i = int(np.argmax(amp))
    return dict(points=len(acc), tried=len(nl.SolList), wall=statistics.median(times),
                peak=amp[i], peak_at=acc[i].x[-1] * wc,
                flagged=[s.x[-1] * wc for s in nl.SolList if s.flag_bifurcation])


# ---------------------------------------------------------------- report


def report(name, w, p):
    wpp = 1e3 * w["wall"] / w["points"]
    wproc = 1e3 * w["proc"] / w["points"]
    wns = 1e3 * w["wall_ns"] / w["points_ns"]
    print(f"{name}")
    print(f"  whirl  : {w['points']} points, {w['wall']:.4f} s (process {w['proc']:.4f} s): "
          f"{wpp:.3f} ms/point ({wproc:.3f} with the process), stability + located bifurcations")
    print(f"  whirl  --no-stability: {w['points_ns']} points, {w['wall_ns']:.4f} s: {wns:.3f} ms/point")
    if p is None:
        print("  pyHarm not installed: skipped (pip install pyharm-os==1.2.2)")
    else:
        ppp = 1e3 * p["wall"] / p["points"]
        print(f"  pyHarm : {p['points']} points ({p['tried']} tried), {p['wall']:.4f} s: "
              f"{ppp:.3f} ms/point, no stability, folds flagged (not located)")
        print(f"  pyHarm/whirl per point: {ppp / wpp:.2f} (whirl process time: {ppp / wproc:.2f}; "
              f"whirl --no-stability: {ppp / wns:.2f})")
    print(f"  whirl  : peak |y| {w['peak']:.5e} m at {w['peak_at']:.3f} rad/s; {w['unstable']} unstable "
          f"points; " + ", ".join(f"{k} at {v:.3f}" for k, v in w["bif"]) + " rad/s")
    if p is not None:
        print(f"  pyHarm : peak |y| {p['peak']:.5e} m at {p['peak_at']:.3f} rad/s; flagged at "
              + ", ".join(f"{v:.3f}" for v in p["flagged"]) + " rad/s")


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    tmp = tempfile.mkdtemp()
    here = os.getcwd()
    os.chdir(tmp)  # pyHarm keeps its kernel state in ./.pyHarm: not in the work tree
    t0 = time.perf_counter()
    ph = load_pyharm()
    if ph is not None:
        print(f"pyHarm {ph['version']} (import {time.perf_counter() - t0:.2f} s, not timed); "
              f"median of {runs} runs")
    try:
        for h in RING_H:
            w = whirl_case(tmp, f"ring{h}", os.path.join(ROOT, "examples/hb/jeffcott_ring_lumped.toml"),
                           f"speed.rad_s={RING_RANGE[0]}:{RING_RANGE[1]}", h, runs,
                           lambda v: v, "disc.y.max_abs")
            p = pyharm_case(ph, ring_input, h, runs) if ph else None
            report(f"Jeffcott rotor in the friction ring, H = {h}, AFT samples {samples(h)}, "
                   f"Omega = {RING_RANGE[0]:.0f}..{RING_RANGE[1]:.0f} rad/s", w, p)
        h = 7
        w = whirl_case(tmp, "duff", os.path.join(ROOT, "examples/hb/duffing.toml"),
                       f"excitation.frequency_hz={DUFF_RANGE[0] * HZ:.9f}:{DUFF_RANGE[1] * HZ:.9f}",
                       h, runs, lambda v: v / HZ, "mass.y.max_abs")
        p = pyharm_case(ph, duffing_input, h, runs) if ph else None
        report(f"Hardening Duffing, H = {h}, AFT samples {samples(h)}, "
               f"w = {DUFF_RANGE[0]:.0f}..{DUFF_RANGE[1]:.0f} rad/s", w, p)
    finally:
        os.chdir(here)
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
