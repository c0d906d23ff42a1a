#!/usr/bin/env python3
"""Run the criterion benchmarks of the linear analyses several times and
report the median of the per-run medians, with ratios to the baselines
measured in the same runs (the machines are shared and noisy: compare
ratios, not absolute times).

    python3 bench/linear.py [RUNS]
"""
import json
import pathlib
import statistics
import subprocess
import sys

RUNS = int(sys.argv[1]) if len(sys.argv) > 1 else 5
ROOT = pathlib.Path(__file__).resolve().parent.parent
CRIT = ROOT / "target" / "criterion" / "two_disk_rotor"
NAMES = [
    "campbell_50_speeds_8_modes",
    "campbell_50_speeds_6_modes",
    "dense_modes_1_speed_baseline",
    "unbalance_1000_speeds",
    "dense_lu_1_speed_baseline",
    "newmark_linear_1s_dt_1e-4",
    "newmark_ring_1s_dt_1e-4",
]

runs = {n: [] for n in NAMES}
for r in range(RUNS):
    subprocess.run(["cargo", "bench", "-q", "-p", "whirl", "--bench", "linear"], cwd=ROOT, check=True,
                   stdout=subprocess.DEVNULL)
    for n in NAMES:
        est = json.loads((CRIT / n / "new" / "estimates.json").read_text())
        runs[n].append(est["median"]["point_estimate"] / 1e6)  # ns -> ms

def med(n):
    return statistics.median(runs[n])

print(f"two-disk rotor (100 DOF), median of {RUNS} criterion runs (ms):")
for n in NAMES:
    print(f"  {n:32s} {med(n):9.3f}   runs: {', '.join(f'{v:.3f}' for v in runs[n])}")
ratio_c = statistics.median(a / b for a, b in zip(runs[NAMES[0]], runs[NAMES[2]]))
ratio_c6 = statistics.median(a / b for a, b in zip(runs[NAMES[1]], runs[NAMES[2]]))
ratio_u = statistics.median(a / b for a, b in zip(runs[NAMES[3]], runs[NAMES[4]]))
print(f"  Campbell 50 speeds, 8 modes / one dense eigen-solve (same run): {ratio_c:.2f}  (a dense Campbell costs 50)")
print(f"  Campbell 50 speeds, 6 modes / one dense eigen-solve (same run): {ratio_c6:.2f}")
print(f"  unbalance 1000 speeds / one dense complex LU (same run): {ratio_u:.1f}  (a dense sweep costs 1000)")
print(f"  Newmark 10 000 steps: linear {med(NAMES[5]):.1f} ms (bar 20), with a ring {med(NAMES[6]):.1f} ms (bar 25)")
