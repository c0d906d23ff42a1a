#!/usr/bin/env python3
"""Paper 002's amplitude-speed curves by harmonic balance against the shipped
transient sweeps (examples/rotor_casing_nes/README.md: every speed from rest,
`--discard-revs 250 --record-revs 50`, DOPRI5 rtol 1e-7).

For each model: `whirl branch --param speed.rad_s=100:300 --csv` and the
201-speed `whirl sweep`; every sweep speed's steady state (the largest
vertical disc displacement, `disc.z.peak`) is looked up among the branch's
*stable* orbits at that speed (linear interpolation on each stretch of the
branch monotone in the speed, between points of one stability) and the
relative miss to the nearest is reported (the branch drawn with
`--max-step 0.01` so that the interpolation between its points is well below
1 %): a transient's end state must be
one of the stable periodic orbits (or not periodic: quasi-periodic rub,
counted apart by the sweep's own classification). Also: the sweep's peak
against the branch at that speed, and the branch's folds (the sweep from
rest does not jump at a fold but where the rest state leaves an orbit's
basin; the fold bounds where that can happen).

    python3 -m venv /tmp/venv_pa && /tmp/venv_pa/bin/pip install pyarrow
    /tmp/venv_pa/bin/python bench/hb_paper002.py [MODEL ...]

Run from the repository root after `cargo build --release -p whirl-cli`.
"""
import csv
import glob
import json
import os
import subprocess
import sys
import tempfile
import time

WHIRL = os.environ.get("WHIRL_BIN", "target/release/whirl")
MODELS = sys.argv[1:] or ["base", "rub", "looseness"]


def run(cmd):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode not in (0, 1):
        sys.exit(f"{' '.join(cmd)}: {r.stderr}")
    return time.perf_counter() - t0, r


def segments(rows, col):
    """Stretches of the branch monotone in the speed with one stability."""
    segs, cur = [], [rows[0]]
    for a, b in zip(rows, rows[1:]):
        turn = len(cur) > 1 and (b["w"] - a["w"]) * (a["w"] - cur[-2]["w"]) < 0
        if turn or b["stable"] != a["stable"]:
            segs.append(cur)
            cur = [a]
        cur.append(b)
    segs.append(cur)
    return segs


def stable_at(segs, w, col):
    out = []
    for s in segs:
        if s[-1]["stable"] != "stable":
            continue
        for a, b in zip(s, s[1:]):
            lo, hi = sorted((a["w"], b["w"]))
            if lo <= w <= hi and hi > lo:
                t = (w - a["w"]) / (b["w"] - a["w"])
                out.append(a[col] + t * (b[col] - a[col]))
    return out


def main():
    import pyarrow.parquet as pq
    tmp = tempfile.mkdtemp()
    for name in MODELS:
        model = f"examples/rotor_casing_nes/{name}.toml"
        tb, rb = run([WHIRL, "branch", model, "--param", "speed.rad_s=100:300", "--csv",
                      "--max-step", "0.01", "--out", f"{tmp}/b_{name}"])
        ts, _ = run([WHIRL, "sweep", model, "--set", "speed.rad_s=100:300:201",
                     "--discard-revs", "250", "--record-revs", "50", "--quiet",
                     "--out", f"{tmp}/s_{name}"])
        summary = json.load(open(f"{tmp}/b_{name}/summary.json"))
        rows = []
        for r in csv.DictReader(open(f"{tmp}/b_{name}/branch.csv")):
            rows.append({"w": float(r["speed.rad_s"]), "stable": r["stability"],
                         "z": float(r["disc.z.max_abs"])})
        segs = segments(rows, "z")
        parts = [pq.read_table(p).to_pydict()
                 for p in glob.glob(f"{tmp}/s_{name}/results/*.parquet")]
        sweep = sorted((w, z, k) for p in parts
                       for w, z, k in zip(p["speed.rad_s"], p["disc.z.peak"],
                                          p.get("classification", [""] * len(p["speed.rad_s"]))))
        reach = rows[-1]["w"] if summary["stop"] != "range_end" else 300.0
        misses, other = [], 0
        for w, z, k in sweep:
            if w > max(r["w"] for r in rows):
                continue
            cands = stable_at(segs, w, "z")
            if not cands or (k and k != "periodic"):
                other += 1
                continue
            misses.append((min(abs(c - z) / z for c in cands), w, z))
        folds = [round(b["parameter"], 3) for b in summary["bifurcations"] if b["kind"] == "fold"]
        print(f"{name}: branch {tb:.2f} s ({summary['points']} points, stop {summary['stop']}, "
              f"reached {reach:.1f} rad/s), sweep {ts:.2f} s; folds {folds}")
        if misses:
            within = sum(1 for m in misses if m[0] <= 1e-2)
            worst = max(misses)
            print(f"  {len(misses)} periodic sweep states: {within} within 1 % of a stable HB orbit; "
                  f"worst {worst[0]:.2%} at {worst[1]:.0f} rad/s ({worst[2]*1e3:.3f} mm); "
                  f"{other} not compared (no stable orbit there or not periodic)")
        wp, zp, _ = max(sweep, key=lambda s: s[1])
        c = stable_at(segs, wp, "z")
        print(f"  sweep peak {zp*1e3:.3f} mm at {wp:.0f} rad/s; stable HB orbits there "
              f"{[round(x*1e3, 3) for x in c]} mm")


if __name__ == "__main__":
    main()
