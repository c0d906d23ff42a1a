#!/usr/bin/env python3
"""Wall time of paper 002's 201-point speed sweeps (issue 7's sweep figure),
with the release binary: 100–300 rad/s in 1 rad/s steps, zero initial state
per speed, 300 revolutions each (250 discarded, 50 recorded), on every core,
as the example files ship them (DOPRI5, rtol 1e-7):

- examples/rotor_casing_nes/looseness.toml (cubic shaft, loose pedestal);
- examples/rotor_casing_nes/absorber.toml (the same with the absorber);
- examples/rotor_casing_nes/looseness_rub.toml (loose pedestal and rub).

Each sweep runs RUNS times into a fresh directory; the median and the
spread are printed. Run from the repository root after
`cargo build --release -p whirl-cli`:

    python3 bench/paper002_sweep.py [RUNS]

WHIRL_BIN names another binary (e.g. an older build, to time both in the
same session: the machine is shared and its speed drifts). Standard library
only.
"""
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

WHIRL = os.environ.get("WHIRL_BIN", "target/release/whirl")
FILES = ["looseness.toml", "absorber.toml", "looseness_rub.toml"]


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    tmp = tempfile.mkdtemp()
    try:
        for f in FILES:
            wall = []
            for k in range(runs):
                t0 = time.perf_counter()
                subprocess.run(
                    [WHIRL, "sweep", f"examples/rotor_casing_nes/{f}",
                     "--set", "speed.rad_s=100:300:201",
                     "--discard-revs", "250", "--record-revs", "50",
                     "--out", f"{tmp}/{f}{k}", "--quiet"],
                    check=True, capture_output=True, text=True)
                wall.append(time.perf_counter() - t0)
            print(f"{f}: 201 speeds, {runs} runs: median {statistics.median(wall):.1f} s "
                  f"(min {min(wall):.1f}, max {max(wall):.1f})")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
