#!/usr/bin/env python3
"""Time ROSS (the open-source Python rotordynamics package) on the same model
and the same analyses as whirl's criterion benchmark
(crates/whirl/benches/linear.rs): paper 001's two-disk rotor
(examples/two_disk_rotor.toml), Campbell over 50 speeds 0..8000 rpm with 6
and 8 modes, unbalance response over 1000 speeds 100..10000 rpm, and single
modal solves for scale. Optionally prints the ratios ROSS / whirl against the
latest criterion run.

ROSS is not a dependency of whirl: install it in a virtual environment
outside the repository, e.g.

    python3 -m venv /tmp/rossenv
    /tmp/rossenv/bin/pip install ross-rotordynamics
    # ross-rotordynamics 2.3.0 fails on import with plotly 7
    # ("Invalid property ... 'scattermapbox'"); pin plotly below 7:
    /tmp/rossenv/bin/pip install "plotly<7"

then, in one shell session with nothing else running (run ROSS and whirl
back to back so the machine state is comparable):

    /tmp/rossenv/bin/python bench/peer_ross.py            # ROSS only
    cargo bench -p whirl --bench linear                   # whirl
    /tmp/rossenv/bin/python bench/peer_ross.py target/criterion/two_disk_rotor

The optional argument is whirl's criterion output directory; the script
reads `<dir>/<bench>/new/estimates.json` (median.point_estimate, ns) and
prints ROSS / whirl. Options: `--reps N` (default 5), `--blas-threads N`
(limit OpenBLAS threads via threadpoolctl; default: leave as is; whirl's
benchmark is single-threaded), `--quick` (2 repetitions, for a smoke test).

Method: one Python process; each analysis is called once as warm-up (numba
JIT, imports), then N times, timed with time.perf_counter; the median is
reported. ROSS memoises `Rotor.run_modal` and `Rotor._run_freq_response`
(methodtools.lru_cache), so without care every repetition after the warm-up
would just read the cache (a Campbell "takes" ~40 ms instead of seconds):
the caches are cleared before every timed call, so each call does the full
work.

Model mapping (whirl → ROSS): nodes 1..25 → 0..24; whirl y (vertical,
k = 20 MN/m) → ROSS y (kyy), whirl z (horizontal, 10 MN/m) → ROSS x (kxx).
Damping: whirl adds Rayleigh damping α M + β (K + K_bearings) on the whole
system. ROSS has α, β only per shaft element, so the script gives the shaft
elements α, β, adds β k to the bearings' damping, and puts a massless,
stiffness-free damper c = α m_disk (translational) at each disk node; the
disks' rotational α I_d term has no ROSS counterpart and is left out (the
damping ratios then agree with whirl's to ~0.5 %). ROSS's model has 6 DOFs
per node (150 DOFs; axial and torsion are free), whirl's 4 (100 DOFs).
"""
import argparse
import json
import pathlib
import statistics
import sys
import time
import warnings

import numpy as np

warnings.filterwarnings("ignore")
try:
    import ross as rs
except ImportError:  # pragma: no cover
    sys.exit("ross is not importable: see the docstring of bench/peer_ross.py for the venv setup")

# --- model: paper 001 two-disk rotor (examples/two_disk_rotor.toml) -------------------------
E, NU, RHO = 2.07e11, 0.3, 7850.0
D = 0.010
ELEMENTS = [0.016812] * 9 + [0.031642] * 6 + [0.022715] * 9  # m; 24 elements, 25 nodes
DISK_NODES = (9, 15)  # whirl nodes 10 and 16
DISK_M, DISK_ID, DISK_IP = 0.5674, 2.5e-4, 4.7e-4
BEARING_NODES = (0, 24)  # whirl nodes 1 and 25
K_VERT, K_HORIZ, C_BRG = 2.0e7, 1.0e7, 2.0e3
# Rayleigh coefficients as whirl computes them (`whirl check examples/two_disk_rotor.toml`)
ALPHA, BETA = 1.116621e1, 9.396280e-5
UNBALANCE = 1.56e-4  # kg·m at both disks, in phase

RPM = np.pi / 30.0
CAMPBELL_SPEEDS = np.linspace(0.0, 8000.0, 50) * RPM
UNBALANCE_SPEEDS = np.linspace(100.0, 10000.0, 1000) * RPM
MODAL_SPEED = 500.0 * RPM  # whirl's dense_modes_1_speed_baseline speed


def build_rotor(damping=True):
    steel = rs.Material(name="steel_paper001", rho=RHO, E=E, G_s=E / (2.0 * (1.0 + NU)))
    a, b = (ALPHA, BETA) if damping else (0.0, 0.0)
    shaft = [
        rs.ShaftElement(L=l, idl=0.0, odl=D, material=steel, n=i, shear_effects=True,
                        rotary_inertia=True, gyroscopic=True, alpha=a, beta=b)
        for i, l in enumerate(ELEMENTS)
    ]
    disks = [rs.DiskElement(n=n, m=DISK_M, Id=DISK_ID, Ip=DISK_IP) for n in DISK_NODES]
    bearings = [
        rs.BearingElement(n=n, kxx=K_HORIZ, kyy=K_VERT, cxx=C_BRG + b * K_HORIZ,
                          cyy=C_BRG + b * K_VERT, tag=f"bearing_{n}")
        for n in BEARING_NODES
    ]
    if damping:  # α m of the rigid disks (translation only)
        bearings += [
            rs.BearingElement(n=n, kxx=0.0, kyy=0.0, cxx=a * DISK_M, cyy=a * DISK_M,
                              tag=f"disk_rayleigh_{n}")
            for n in DISK_NODES
        ]
    return rs.Rotor(shaft, disks, bearings)


def clear_caches(rotor):
    for name in ("run_modal", "_run_freq_response"):
        f = getattr(rotor, name, None)
        if f is not None and hasattr(f, "cache_clear"):
            f.cache_clear()


def timed(rotor, fn, reps):
    clear_caches(rotor)
    fn()  # warm-up
    times = []
    for _ in range(reps):
        clear_caches(rotor)
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), times


def sanity(rotor):
    print("sanity (ROSS):")
    m = rotor.run_modal(0.0, num_modes=16)
    wd, wn, zeta = m.wd / (2 * np.pi), m.wn / (2 * np.pi), m.damping_ratio
    for i in range(min(6, len(wd))):
        print(f"  mode {i + 1} at rest: f_n {wn[i]:9.4f} Hz  f_d {wd[i]:9.4f} Hz  zeta {zeta[i]:.5f}"
              f"  ({m.whirl_direction()[i]})")
    print("  (whirl at rest: f_n 27.8700 27.8849 106.3595 106.4830 Hz, f_d 27.8476 27.8625"
          " 106.2741 106.3983 Hz, zeta ~0.040; ROSS's 'None' mode near 210 Hz is torsional:"
          " whirl has no torsion DOFs)")
    clear_caches(rotor)
    t0 = time.perf_counter()
    cs = rotor.run_critical_speed(num_modes=16)
    t_cs = time.perf_counter() - t0
    fwd = [s for s, w in zip(cs.wd("rpm"), cs.whirl_direction) if w == "Forward"]
    print("  forward 1x critical speeds (damped): "
          + ", ".join(f"{s:.1f}" for s in fwd[:2]) + " rpm   (whirl: 1678.7, 6445.1)"
          + f"   [run_critical_speed: {t_cs:.2f} s, one cold call]")
    return t_cs


def criterion_median_ms(crit_dir, name):
    p = pathlib.Path(crit_dir) / name / "new" / "estimates.json"
    if not p.exists():
        return None
    return json.loads(p.read_text())["median"]["point_estimate"] / 1e6


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("criterion_dir", nargs="?", help="whirl's target/criterion/two_disk_rotor")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--quick", action="store_true", help="2 repetitions")
    ap.add_argument("--blas-threads", type=int, default=None)
    args = ap.parse_args()
    reps = 2 if args.quick else args.reps

    limiter = None
    try:
        import threadpoolctl
        if args.blas_threads:
            limiter = threadpoolctl.threadpool_limits(limits=args.blas_threads)
        import scipy.linalg  # noqa: F401  (load scipy's BLAS too before reporting)
        blas = [f"{i['internal_api']} {i['version']} {i['num_threads']} threads"
                for i in threadpoolctl.threadpool_info()]
    except ImportError:
        blas = ["threadpoolctl not installed"]
    import scipy
    print(f"ROSS {rs.__version__}, numpy {np.__version__}, scipy {scipy.__version__}, "
          f"Python {sys.version.split()[0]}; BLAS: {'; '.join(blas)}")

    rotor = build_rotor()
    print(f"model: {rotor.ndof} DOFs ({rotor.number_dof} per node), {len(rotor.shaft_elements)}"
          f" shaft elements, {len(rotor.disk_elements)} disks")
    t_cs = sanity(rotor)

    unb = dict(node=list(DISK_NODES), unbalance_magnitude=[UNBALANCE, UNBALANCE],
               unbalance_phase=[0.0, 0.0], frequency=UNBALANCE_SPEEDS)
    cases = [
        # (label, whirl criterion bench or None, callable)
        ("campbell_50_speeds_6_modes", "campbell_50_speeds_6_modes",
         lambda: rotor.run_campbell(speed_range=CAMPBELL_SPEEDS, frequencies=6)),
        ("campbell_50_speeds_8_modes", "campbell_50_speeds_8_modes",
         lambda: rotor.run_campbell(speed_range=CAMPBELL_SPEEDS, frequencies=8)),
        ("unbalance_1000_speeds", "unbalance_1000_speeds",
         lambda: rotor.run_unbalance_response(**unb)),
        ("modal_1_speed_dense (scipy eig)", "dense_modes_1_speed_baseline",
         lambda: rotor.run_modal(speed=MODAL_SPEED, sparse=False)),
        ("modal_1_speed_arpack_20", None,
         lambda: rotor.run_modal(speed=MODAL_SPEED, num_modes=20)),
    ]
    results = []
    for label, wname, fn in cases:
        med, times = timed(rotor, fn, reps)
        results.append((label, wname, med, times))
        print(f"  timed {label}: median {med * 1e3:.1f} ms", flush=True)

    print(f"\nROSS, median of {reps} (after one warm-up, caches cleared each call):")
    print(f"  {'analysis':34s} {'ROSS ms':>10s} {'whirl ms':>10s} {'ROSS/whirl':>11s}   ROSS runs (ms)")
    for label, wname, med, times in results:
        w = criterion_median_ms(args.criterion_dir, wname) if (args.criterion_dir and wname) else None
        ws = f"{w:10.3f}" if w else f"{'':10s}"
        rs_ = f"{med * 1e3 / w:11.0f}" if w else f"{'':11s}"
        print(f"  {label:34s} {med * 1e3:10.1f} {ws} {rs_}   "
              + ", ".join(f"{t * 1e3:.1f}" for t in times))
    print(f"  {'critical speeds (run_critical_speed)':34s} {t_cs * 1e3:10.1f}   (one cold call;"
          " whirl's campbell_* include critical speeds, ROSS's run_campbell does not)")
    if args.criterion_dir:
        print(f"  whirl: criterion median of the latest run in {args.criterion_dir}")
    if limiter is not None:
        limiter.restore_original_limits()


if __name__ == "__main__":
    main()
