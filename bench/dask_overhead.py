"""Dask overhead of a 64-case sweep: the CLI sweep (2 threads) against
whirl.distributed.sweep on a LocalCluster of 2 single-threaded workers, in the
same run, 3 repetitions each, medians reported with the ratio
(Dask − cluster start-up) / CLI. Issue 6's bar: ≤ 1.5.

    python bench/dask_overhead.py      (with the wheel installed; WHIRL_BIN = the CLI)
"""

import os
import shutil
import statistics
import subprocess
import tempfile
import time

import numpy as np
from dask.distributed import Client, LocalCluster

import whirl
import whirl.distributed

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODEL = os.path.join(ROOT, "examples", "sweeps", "jeffcott_ring.toml")
BIN = os.environ.get("WHIRL_BIN", os.path.join(ROOT, "target", "release", "whirl"))
SPEEDS = np.linspace(465.0, 2327.0, 16)
CLEARANCES = [0.7e-4, 1.0e-4, 1.3e-4, 1.6e-4]
WINDOW = dict(discard_revs=100, record_revs=20, steps_per_rev=100)

if __name__ == "__main__":
    tmp = tempfile.mkdtemp()
    cli, start, dask = [], [], []
    model = whirl.load(MODEL)
    params = whirl.grid({"speed.rpm": SPEEDS, "contact[0].clearance": CLEARANCES})
    for k in range(3):
        out = os.path.join(tmp, f"cli{k}")
        t0 = time.perf_counter()
        subprocess.run([BIN, "sweep", MODEL, "--quiet", "--out", out,
                        "--set", "speed.rpm=" + ",".join(repr(float(v)) for v in SPEEDS),
                        "--set", "contact[0].clearance=" + ",".join(repr(v) for v in CLEARANCES),
                        "--discard-revs", "100", "--record-revs", "20", "--steps-per-rev", "100",
                        "--threads", "2"], check=True)
        cli.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as c, Client(c) as client:
            client.wait_for_workers(2)
            t1 = time.perf_counter()
            whirl.distributed.sweep(model, params, client, os.path.join(tmp, f"dask{k}"), **WINDOW)
            t2 = time.perf_counter()
        start.append(t1 - t0)
        dask.append(t2 - t1)
    shutil.rmtree(tmp)
    m = statistics.median
    print(f"CLI sweep          {m(cli):.3f} s  (runs {', '.join(f'{x:.3f}' for x in cli)})")
    print(f"cluster start-up   {m(start):.3f} s")
    print(f"Dask sweep         {m(dask):.3f} s  (runs {', '.join(f'{x:.3f}' for x in dask)})")
    print(f"ratio Dask / CLI   {m(dask) / m(cli):.2f}")
