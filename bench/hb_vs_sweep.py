#!/usr/bin/env python3
"""Harmonic balance against the transient sweep it replaces, timed in the
same run (the machine is shared: ratios, not absolute times), and the two
answers side by side.

- examples/rotor_casing_nes/rub.toml (paper 002, blade rub on the casing):
  `whirl branch --param speed.rad_s=100:300` against the shipped
  `whirl sweep --set speed.rad_s=100:300:201 --discard-revs 250
  --record-revs 50` (DOPRI5, rtol 1e-7, every core);
- examples/sweeps/jeffcott_ring.toml (the Jeffcott rotor in a friction
  ring): `whirl branch --param speed.rpm=465:2327` against its header's
  41-speed sweep up (`--discard-revs 100 --record-revs 20
  --steps-per-rev 200`).

Prints per model the median wall time of each (RUNS runs, default 3), the
ratio, and the largest amplitude each finds at the first probe with its
speed. Run from the repository root after `cargo build --release -p
whirl-cli`:

    python3 bench/hb_vs_sweep.py [RUNS]

Needs pyarrow for the sweep's Parquet results (`pip install pyarrow`);
without it the answers are not compared. WHIRL_BIN names another binary.
"""
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

WHIRL = os.environ.get("WHIRL_BIN", "target/release/whirl")
CASES = [
    ("examples/rotor_casing_nes/rub.toml",
     ["--param", "speed.rad_s=100:300"],
     ["--set", "speed.rad_s=100:300:201", "--discard-revs", "250", "--record-revs", "50"]),
    ("examples/sweeps/jeffcott_ring.toml",
     ["--param", "speed.rpm=465:2327"],
     ["--set", "speed.rpm=465:2327:41", "--discard-revs", "100", "--record-revs", "20",
      "--steps-per-rev", "200"]),
]


def timed(cmd):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode not in (0, 1):
        sys.exit(f"{' '.join(cmd)} failed: {r.stderr}")
    return time.perf_counter() - t0


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    tmp = tempfile.mkdtemp()
    try:
        for c, (model, hb, sweep) in enumerate(CASES):
            tb, ts = [], []
            for k in range(runs):
                tb.append(timed([WHIRL, "branch", model, *hb, "--out", f"{tmp}/b{c}_{k}"]))
                ts.append(timed([WHIRL, "sweep", model, *sweep, "--out", f"{tmp}/s{c}_{k}", "--quiet"]))
            mb, ms = statistics.median(tb), statistics.median(ts)
            s = json.load(open(f"{tmp}/b{c}_0/summary.json"))
            print(f"{model}: branch {mb:.3f} s ({s['points']} points, {len(s['bifurcations'])} "
                  f"bifurcations), sweep {ms:.2f} s: sweep/branch = {ms / mb:.2f}")
            try:
                import pyarrow.parquet as pq
                import glob
                b = pq.read_table(f"{tmp}/b{c}_0/branch.parquet").to_pydict()
                col = next(c for c in b if c.endswith(".max_abs"))
                i = max(range(len(b[col])), key=lambda j: b[col][j])
                par = hb[1].split("=")[0]
                print(f"  branch: largest {col} {b[col][i]:.4e} at {par} = {b[par][i]:.2f}")
                parts = [pq.read_table(p).to_pydict() for p in glob.glob(f"{tmp}/s{c}_0/results/*.parquet")]
                name = col.replace(".max_abs", "")
                keys = [c for c in parts[0] if c.startswith(name) and c.endswith("amplitude")]
                if keys:
                    rows = [(p[par][j], p[keys[0]][j]) for p in parts for j in range(len(p[par]))]
                    sp, amp = max(rows, key=lambda r: r[1])
                    print(f"  sweep:  largest {keys[0]} {amp:.4e} at {par} = {sp:.2f}")
            except ImportError:
                print("  (pyarrow not installed: answers not compared)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
