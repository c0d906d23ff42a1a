#!/usr/bin/env python3
"""Paper 004's 10 s backup-bearing runs (issue 8) at four DOPRI5 tolerances
and three Newmark steps: what the step count, and so the wall time, buys.

For each of examples/backup_bearing/dry.toml and greased.toml, the run is
repeated with DOPRI5 at rtol = 1e-5, 1e-6, 1e-7 (as shipped) and 1e-8,
atol = 1e-4·rtol (the shipped ratio), and on Newmark (average acceleration)
at dt = 10, 20 and 50 µs (the *_newmark.toml files ship 50 µs). Printed per
run: accepted and rejected steps, events, the solver's wall time, the
energy-balance residual (relative), and the outcomes issue 8 asks to report:
the time the spin first falls below 1 Hz, the collapse (the centre of the
first 10 ms window whose mean spin is below half the initial spin: the raw
spin rings at the stuck contact's ~180 Hz, so its first dip moves with the
ring's phase), the mean spin over the last second, the whirl direction and
contact fraction of summary.json's classification, and the largest
penetration. ONLY=dopri5 or ONLY=newmark runs one family.

DOPRI5's outcomes settle at 1e-5 already; its energy balance needs 1e-7 for
the issue's 1e-4. Newmark's closes to round-off at any step; at 50 µs its
outcomes agree with DOPRI5's but for the dry collapse, which converges to
first order in the step (examples/backup_bearing/README.md has the table).

Run from the repository root after `cargo build --release -p whirl-cli`:

    python3 bench/paper004_tolerance.py

WHIRL_BIN names another binary. Standard library only (reads the runs' CSV).
"""
import csv
import json
import math
import os
import re
import shutil
import subprocess
import tempfile

WHIRL = os.environ.get("WHIRL_BIN", "target/release/whirl")
CASES = ["dry", "greased"]
RTOLS = [1e-5, 1e-6, 1e-7, 1e-8]
# the implicit average-acceleration rule at fixed steps (its energy balance
# closes to round-off at any step; the step only has to resolve the motion)
NEWMARK_DTS = [1e-5, 2e-5, 5e-5]


def outcomes(out):
    """(first t with spin < 1 Hz or None, mean spin over the last second,
    centre of the first 10 ms window whose mean spin is below half the
    initial spin, or None)."""
    with open(os.path.join(out, "timeseries.csv"), newline="") as f:
        rows = csv.reader(f)
        head = next(rows)
        it, isp = head.index("t"), next(i for i, h in enumerate(head) if "speed" in h)
        data = [(float(r[it]), float(r[isp])) for r in rows]
    below = next((t for t, w in data if w < 2.0 * math.pi), None)
    t_end = data[-1][0]
    last = [w for t, w in data if t >= t_end - 1.0]
    # the collapse: the spin's 10 ms running mean first below half the
    # initial spin (the raw spin rings at the stuck contact's ~180 Hz by
    # ±15 rad/s, so its first dip below 1 Hz moves by a whole ring period
    # with the ring's phase; the mean does not)
    collapse, acc, win = None, 0.0, []
    for t, w in data:
        win.append((t, w))
        acc += w
        while win[0][0] <= t - 0.01:
            acc -= win.pop(0)[1]
        if t >= 0.01 and acc / len(win) < 0.5 * data[0][1]:
            collapse = t - 0.005
            break
    return below, sum(last) / len(last), collapse


def main():
    tmp = tempfile.mkdtemp()
    try:
        print("case     rtol   steps    rejected events wall_s energy_res below_1Hz_s "
              "collapse_s spin_last_s whirl    contact max_pen_m")
        for case in CASES:
            src = open(f"examples/backup_bearing/{case}.toml").read()
            runs = [("dopri5", r) for r in RTOLS] + [("newmark", d) for d in NEWMARK_DTS]
            if os.environ.get("ONLY"):
                runs = [r for r in runs if r[0] == os.environ["ONLY"]]
            for method, x in runs:
                if method == "dopri5":
                    text = re.sub(r"(?m)^rtol = .*$", f"rtol = {x:g}", src)
                    text = re.sub(r"(?m)^atol = .*$", f"atol = {x * 1e-4:g}", text)
                else:
                    every = max(1, round(1e-4 / x))
                    solver = (f'[solver]\nmethod = "newmark"\nt_end = 10.0\ndt = {x:g}\n'
                              f"record_every = {every}\n\n")
                    text = re.sub(r"(?ms)^\[solver\].*?(?=^\[)", solver, src)
                # beside the original, so that its include resolves
                model = f"examples/backup_bearing/_tolerance_{case}.toml"
                with open(model, "w") as f:
                    f.write(text)
                out = os.path.join(tmp, f"{case}_{method}_{x:g}")
                try:
                    subprocess.run([WHIRL, "simulate", model, "--out", out, "--csv", "--quiet"],
                                   check=True, capture_output=True, text=True)
                finally:
                    os.remove(model)
                s = json.load(open(os.path.join(out, "summary.json")))
                below, spin_last, collapse = outcomes(out)
                c = s["classification"]
                cf = c["contacts"]["guide"]["contact_fraction"]
                pen = s["probes"]["guide.penetration"]["max"]
                below_txt = f"{below:.4f}" if below is not None else "never"
                collapse_txt = f"{collapse:.4f}" if collapse is not None else "never"
                print(f"{case:8} {method[0]}{x:<6g} {s['steps']:<8} {s['rejected_steps']:<8} "
                      f"{s['events']:<6} {s['wall_time_s']:<6.2f} {s['energy_residual']:<10.2e} "
                      f"{below_txt:<11} {collapse_txt:<10} {spin_last:<11.3f} {c['whirl']:<8} {cf:<7.3f} {pen:.4e}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
