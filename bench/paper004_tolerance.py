#!/usr/bin/env python3
"""Paper 004's 10 s backup-bearing runs (issue 8) at four DOPRI5 tolerances:
what the step count, and so the wall time, buys.

For each of examples/backup_bearing/dry.toml and greased.toml, the run is
repeated with rtol = 1e-5, 1e-6, 1e-7 (as shipped) and 1e-8, atol = 1e-4·rtol
(the shipped ratio). Printed per run: accepted and rejected steps, events,
the solver's wall time, the energy-balance residual (relative), and the
outcomes issue 8 asks to report: the time the spin first falls below 1 Hz,
the mean spin over the last second, the whirl direction and contact fraction
of summary.json's classification, and the largest penetration.

The outcomes settle at 1e-5 already; the energy balance needs 1e-7 for the
issue's 1e-4 (dry: 7.6e-3, 5.2e-4, 3.5e-5, 2.4e-6 on 2026-12-15). The
steps are what the 1 s bar has to pay for: at 1e-5, 0.75 M (dry) and 2.0 M
(greased).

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


def outcomes(out):
    """(first t with spin < 1 Hz or None, mean spin over the last second)."""
    with open(os.path.join(out, "timeseries.csv"), newline="") as f:
        rows = csv.reader(f)
        head = next(rows)
        it, isp = head.index("t"), next(i for i, h in enumerate(head) if "speed" in h)
        data = [(float(r[it]), float(r[isp])) for r in rows]
    below = next((t for t, w in data if w < 2.0 * math.pi), None)
    t_end = data[-1][0]
    last = [w for t, w in data if t >= t_end - 1.0]
    return below, sum(last) / len(last)


def main():
    tmp = tempfile.mkdtemp()
    try:
        print("case     rtol   steps    rejected events wall_s energy_res below_1Hz_s "
              "spin_last_s whirl    contact max_pen_m")
        for case in CASES:
            src = open(f"examples/backup_bearing/{case}.toml").read()
            for rtol in RTOLS:
                text = re.sub(r"(?m)^rtol = .*$", f"rtol = {rtol:g}", src)
                text = re.sub(r"(?m)^atol = .*$", f"atol = {rtol * 1e-4:g}", text)
                # beside the original, so that its include resolves
                model = f"examples/backup_bearing/_tolerance_{case}.toml"
                with open(model, "w") as f:
                    f.write(text)
                out = os.path.join(tmp, f"{case}_{rtol:g}")
                try:
                    subprocess.run([WHIRL, "simulate", model, "--out", out, "--csv", "--quiet"],
                                   check=True, capture_output=True, text=True)
                finally:
                    os.remove(model)
                s = json.load(open(os.path.join(out, "summary.json")))
                below, spin_last = outcomes(out)
                c = s["classification"]
                cf = c["contacts"]["guide"]["contact_fraction"]
                pen = s["probes"]["guide.penetration"]["max"]
                below_txt = f"{below:.4f}" if below is not None else "never"
                print(f"{case:8} {rtol:<6g} {s['steps']:<8} {s['rejected_steps']:<8} "
                      f"{s['events']:<6} {s['wall_time_s']:<6.2f} {s['energy_residual']:<10.2e} "
                      f"{below_txt:<11} {spin_last:<11.3f} {c['whirl']:<8} {cf:<7.3f} {pen:.4e}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
