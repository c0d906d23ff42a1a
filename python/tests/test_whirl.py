"""Tests of the Python package (run by .ci/run after building the wheel).

The CLI binary for the comparisons is $WHIRL_BIN (default target/release/whirl).
"""

import _thread
import logging
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import whirl
import whirl.distributed

ROOT = pathlib.Path(__file__).resolve().parents[2]
JEFFCOTT = ROOT / "examples" / "sweeps" / "jeffcott_ring.toml"
BIN = os.environ.get("WHIRL_BIN", str(ROOT / "target" / "release" / "whirl"))

# the 64-case grid of the acceptance: 16 speeds × 4 clearances, short window
GRID = [
    ("speed.rpm", list(np.linspace(500.0, 2300.0, 16))),
    ("contact[0].clearance", [0.7e-4, 1.0e-4, 1.3e-4, 1.6e-4]),
]
WINDOW = dict(discard_revs=20, record_revs=5, steps_per_rev=100)


def table(d, name="results"):
    files = sorted(pathlib.Path(d, name).glob("*.parquet"))
    t = pa.concat_tables([pq.read_table(f) for f in files])
    return t.sort_by([("case", "ascending")]) if name == "results" else t


def same(a, b):
    """Bit-identical tables: the same columns, floats equal bit for bit (NaN
    included), everything else equal."""
    if a.column_names != b.column_names or a.num_rows != b.num_rows:
        return False
    for name in a.column_names:
        x, y = a.column(name).to_numpy(), b.column(name).to_numpy()
        if x.dtype.kind == "f":
            if not np.array_equal(x.view(np.uint64), y.view(np.uint64)):
                return False
        elif list(x) != list(y):
            return False
    return True


def test_errors_form_one_hierarchy():
    assert issubclass(whirl.InputError, whirl.WhirlError)
    assert issubclass(whirl.SolveError, whirl.WhirlError)
    with pytest.raises(whirl.InputError, match="cannot read file"):
        whirl.load("no/such/model.toml")
    m = whirl.load(JEFFCOTT)
    with pytest.raises(whirl.InputError, match=r"speed\.rmp"):
        m.set("speed.rmp", 1.0)
    with pytest.raises(whirl.InputError, match=r"contact\[0\]\.clearance"):
        m.set("contact[0].clearance", -1.0)
    with pytest.raises(whirl.InputError):
        whirl.sweep(m, [("speed.rpm", [1.0])], continuation="sideways")


def test_model_paths_and_round_trip():
    m = whirl.load(JEFFCOTT)
    assert m.get("speed.rpm") == 1395.0
    m2 = m.set("speed.rpm", 2000.0)
    assert m2.get("speed.rpm") == 2000.0 and m.get("speed.rpm") == 1395.0
    again = whirl.loads(m2.to_toml())
    assert again.get("contact[0].stiffness") == 237500.0
    assert again.get("speed.rpm") == 2000.0


def test_modal_matches_the_jeffcott_closed_form():
    # the first mode: ω_n = √(k/m), k = 48EI/L³ (a Jeffcott rotor on stiff
    # bearings; the mid-span disk does not tilt in its first mode)
    m = whirl.load(JEFFCOTT)
    r = whirl.modal(m, speed_rpm=0.0, modes=2)
    k = 48 * 2.1e11 * (np.pi * 0.012**4 / 64) / 0.6**3
    fn = np.sqrt(k / 5.0) / (2 * np.pi)
    # 1e-5: the shaft's own 6.8e-5 kg (ρ = 1 kg/m³) is 1.4e-5 of the disk's
    # mass and lowers f by ≈ 3e-6; the 1e13 N/m bearings shift it by 5e-9
    assert abs(r["natural_frequency_hz"][0] - fn) < 1e-5 * fn


def test_simulate_gives_arrays_and_the_closed_form_free_orbit():
    # η = 0.8, ε = 0.5: the free orbit εη²/√((1−η²)² + (2ζη)²) = 0.8 c is
    # inside the clearance, so the settled orbit radius is that
    m = whirl.load(JEFFCOTT).set("speed.rpm", 0.8 * 930.806)
    r = whirl.simulate(m)
    assert r["status"] == "completed"
    y, z = r["channels"]["rotor.n2.y"], r["channels"]["rotor.n2.z"]
    assert isinstance(y, np.ndarray) and y.shape == r["t"].shape
    eta = 0.8 * 930.806 / (np.sqrt(48 * 2.1e11 * (np.pi * 0.012**4 / 64) / 0.6**3 / 5.0) * 60 / (2 * np.pi))
    free = 0.5 * eta**2 / np.sqrt((1 - eta**2) ** 2 + (0.2 * eta) ** 2) * 1e-4
    assert abs(np.hypot(y, z).max() - free) < 1e-3 * free
    assert r["contacts"][0]["contact_fraction"] == 0.0


def test_ctrl_c_interrupts_a_long_run():
    m = whirl.load(JEFFCOTT).set("solver.t_end", 500.0).set("solver.record_from", 499.0)
    # Python's own SIGINT handler, also when pytest was started with SIGINT
    # ignored (a background job of a non-interactive shell): interrupt_main
    # does nothing then, and the run would simply complete
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        threading.Timer(0.3, _thread.interrupt_main).start()
        t0 = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            whirl.simulate(m)
        assert time.monotonic() - t0 < 5.0
    finally:
        signal.signal(signal.SIGINT, previous)


# a Python process running a long sweep into a store, one case per chunk:
# two short cases (2400 rpm, ≈ 0.6 s each), then 200 long ones (300 rpm: the
# same 3050 revolutions at the model's fixed step are 8× the steps, ≈ 4 s
# each); it says "sweeping" before the sweep starts and "KeyboardInterrupt"
# if the sweep raises it
SWEEPER = textwrap.dedent("""
    import signal, sys
    import whirl
    # the default handler also when started with SIGINT ignored (a
    # background job of a non-interactive shell): Python would not install it
    signal.signal(signal.SIGINT, signal.default_int_handler)
    m = whirl.load(sys.argv[1])
    speeds = [2400.0] * 2 + [300.0] * 200
    print("sweeping", flush=True)
    try:
        whirl.sweep(m, [("speed.rpm", speeds)], listed=True, discard_revs=3000,
                    record_revs=50, out=sys.argv[2], chunk=1, threads=2)
    except KeyboardInterrupt:
        print("KeyboardInterrupt", flush=True)
        sys.exit(0)
    print("finished", flush=True)
    sys.exit(1)
""")


def test_ctrl_c_interrupts_a_long_sweep_and_keeps_the_stored_chunks(tmp_path):
    out = tmp_path / "s"
    child = subprocess.Popen([sys.executable, "-c", SWEEPER, str(JEFFCOTT), str(out)],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "sweeping"
        # a short case stored: the long ones have started, or are about to
        parts = lambda: sorted((out / "results").glob("part-*.parquet"))
        t0 = time.monotonic()
        while not parts() and time.monotonic() - t0 < 60 and child.poll() is None:
            time.sleep(0.01)
        assert parts(), "no case stored within 60 s"
        t0 = time.monotonic()
        child.send_signal(signal.SIGINT)
        stdout, stderr = child.communicate(timeout=30)
        waited = time.monotonic() - t0
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
    assert "KeyboardInterrupt" in stdout, stdout + stderr
    assert child.returncode == 0, stderr
    # the running long cases stopped mid-run (the Ctrl-C check is every
    # 50 ms; finishing one would take seconds)
    assert waited < 2.0, f"{waited:.2f} s from SIGINT to exit"
    # the store holds complete short cases only: the interrupted long ones
    # are not rows (a rerun runs them), nothing is half-written
    stored = table(out)
    assert 1 <= stored.num_rows <= 2
    assert stored.column("speed.rpm").to_pylist() == [2400.0] * stored.num_rows
    assert set(stored.column("status").to_pylist()) == {"completed"}
    assert not [f for f in (out / "results").iterdir() if f.name.startswith(".")]


def test_the_shard_count_follows_the_task_size_rule(tmp_path):
    D = whirl.distributed
    # cases and lines: a grid, continued (one line per direction and point of
    # the other parameters), a list of cases
    g = [("a", [1.0] * 16), ("b", [1.0] * 4)]
    assert D.sweep_size(g) == (64, 64)
    assert D.sweep_size(g, continuation="up") == (64, 4)
    assert D.sweep_size(g, continuation="both") == (128, 8)
    assert D.sweep_size([("a", [1.0] * 5), ("b", [2.0] * 5)], listed=True) == (5, 5)
    # the 64-case grid, 2 worker threads: 0.001 s cases are 0.064 s of work,
    # one task; 0.01 s: 0.64 s, short of 1 s per worker but ≥ 0.1 s per
    # worker: two tasks; 0.05 s: 3.2 s, two tasks (a multiple of the
    # workers, ≥ 1 s each); 0.1 s: 6 tasks; 1 s: 64, one per line; 10 s: 64
    for case_s, n in [(0.001, 1), (0.01, 2), (0.05, 2), (0.1, 6), (1.0, 64), (10.0, 64)]:
        assert D.shard_count(case_s, 64, 64, 2) == n, case_s
    assert D.shard_count(0.1, 64, 64, 2, target_task_seconds=0.5) == 12
    assert D.shard_count(0.1, 64, 64, 2, threads=2) == 2   # 3.2 s per task thread pair
    assert D.shard_count(1.0, 128, 8, 2) == 8               # at most one per line
    assert D.shard_count(1.0, 64, 4, 16) == 4
    assert D.shard_count(0.0, 64, 64, 2) == 1
    with pytest.raises(whirl.InputError, match="target_task_seconds"):
        D.shard_count(0.1, 64, 64, 2, target_task_seconds=0.0)
    # the rule over a range: within [1, lines]; every task ≥ the target (or
    # a single task); with work for every worker, a multiple of the workers
    # (or every line)
    for case_s in [1e-4, 3e-3, 0.02, 0.07, 0.3, 1.1, 7.0]:
        for cases, lines in [(64, 64), (200, 200), (128, 8), (30, 3), (1, 1)]:
            for workers in [1, 2, 3, 8, 50]:
                for target in [0.25, 1.0, 4.0]:
                    n = D.shard_count(case_s, cases, lines, workers, target)
                    work = case_s * cases
                    assert 1 <= n <= lines
                    # every task ≥ the target, or a short sweep spread over
                    # the workers with tasks ≥ 0.1 s
                    assert n == 1 or work / n >= target or (
                        n == min(workers, lines) and work / n >= 0.1 - 1e-12)
                    if work / target >= workers:
                        assert n == lines or (n >= workers and n % workers == 0)
                    if work / target >= 2 * workers:
                        assert n == lines or work / n < 2 * target   # not needlessly coarse
    # bad arguments, and a first case the sweep cannot set up, fail on the
    # client before a task is submitted (no client needed) or a file written
    m, out = whirl.load(JEFFCOTT), tmp_path / "x"
    for params, kw, msg in [
        ([], {}, "nothing to sweep"),
        (GRID, dict(continuation="sideways"), "continuation"),
        (GRID, dict(tasks=0), "tasks"),
        ([("speed.rpm", [1.0, 2.0]), ("contact[0].clearance", [1e-4])], dict(listed=True), "listed"),
        ([("speed.rmp", [1000.0])], {}, r"speed\.rmp"),
        ([("contact[0].clearance", [-1e-4, 1e-4])], {}, r"contact\[0\]\.clearance"),
    ]:
        with pytest.raises(whirl.InputError, match=msg):
            D.sweep(m, params, None, str(out), **kw, **WINDOW)
        assert not out.exists()


def test_cli_python_and_dask_sweeps_are_bit_identical(tmp_path, caplog):
    cli = tmp_path / "cli"
    args = [BIN, "sweep", str(JEFFCOTT), "--quiet", "--out", str(cli)]
    for p, vals in GRID:
        args += ["--set", f"{p}=" + ",".join(repr(float(v)) for v in vals)]
    args += ["--discard-revs", "20", "--record-revs", "5", "--steps-per-rev", "100"]
    subprocess.run(args, check=True, cwd=ROOT)
    m = whirl.load(JEFFCOTT)
    py = tmp_path / "py"
    cols = whirl.sweep(m, GRID, out=str(py), **WINDOW)
    assert len(cols["case"]) == 64
    a = table(cli)
    assert a.num_rows == 64
    assert same(a, table(py))
    for name in ("poincare", "spectra"):
        assert same(table(cli, name), table(py, name))
    # the returned columns are the stored ones
    assert np.array_equal(np.asarray(cols["orbit.max_radius"]), a.column("orbit.max_radius").to_numpy(), equal_nan=True)

    from dask.distributed import Client, LocalCluster, get_task_stream

    def shard_tasks(ts):
        return len({t["key"] for t in ts.data if str(t["key"]).startswith("_run_shard")})

    dask_out, fine_out = tmp_path / "dask", tmp_path / "dask_fine"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            # the shard count the rule gives for the timed first case …
            with caplog.at_level(logging.INFO, logger="whirl.distributed"), \
                    get_task_stream(client) as ts:
                n = whirl.distributed.sweep(m, GRID, client, str(dask_out), **WINDOW)
            [plan] = [r for r in caplog.records if r.name == "whirl.distributed"]
            cases, lines, per_case, workers, shards = plan.args
            assert (cases, lines, workers) == (64, 64, 2)
            assert shards == whirl.distributed.shard_count(per_case, 64, 64, 2)
            assert shard_tasks(ts) == shards
            # … and with tiny tasks one shard per case
            with get_task_stream(client) as ts:
                whirl.distributed.sweep(m, GRID, client, str(fine_out),
                                        target_task_seconds=1e-9, **WINDOW)
            assert shard_tasks(ts) == 64
    assert n == 64
    for d in (dask_out, fine_out):
        assert same(a, table(d))
        for name in ("poincare", "spectra"):
            assert same(table(cli, name), table(d, name))


def test_shards_resume_and_merge(tmp_path):
    m = whirl.load(JEFFCOTT)
    grid = [("speed.rpm", [600.0, 900.0, 1200.0, 1500.0, 1800.0])]
    dirs = []
    for i in range(2):
        d = tmp_path / f"s{i}"
        whirl.sweep(m, grid, out=str(d), shard=(i, 2), **WINDOW)
        # a rerun stores nothing new
        again = whirl.sweep(m, grid, out=str(d), shard=(i, 2), **WINDOW)
        assert len(again["case"]) == 0
        dirs.append(str(d))
    assert whirl.merge(dirs, str(tmp_path / "all")) == 5
    whole = tmp_path / "whole"
    whirl.sweep(m, grid, out=str(whole), **WINDOW)
    assert same(table(whole), table(tmp_path / "all"))


def test_campbell_and_unbalance_of_the_jeffcott_rotor():
    # the first critical speed is where the first mode's damped frequency
    # ω_n√(1 − ζ²), ζ = 0.1 at the disk, meets 1× (the mid-span disk does not
    # tilt: no gyroscopic split); the unbalance
    # response at η has the closed-form amplitude εc·η²/√((1−η²)² + (2ζη)²)
    m = whirl.load(JEFFCOTT)
    k = 48 * 2.1e11 * (np.pi * 0.012**4 / 64) / 0.6**3
    fn = np.sqrt(k / 5.0) / (2 * np.pi)
    c = whirl.campbell(m, list(np.linspace(0.0, 2000.0, 41)), modes=4)
    assert c["frequency_hz"].shape[1] == 41
    first = min(cs["speed_rpm"] for cs in c["critical_speeds"])
    crit = 60 * fn * np.sqrt(1 - 0.1**2)
    assert abs(first - crit) < 1e-4 * crit
    eta = np.array([0.5, 0.9, 1.5])
    u = whirl.unbalance(m, list(eta * 60 * fn), [2])
    amp = np.abs(u["rotor.n2"]["y"])
    exact = 0.5e-4 * eta**2 / np.sqrt((1 - eta**2) ** 2 + (0.2 * eta) ** 2)
    assert np.allclose(amp, exact, rtol=1e-4)


def test_branch_finds_the_ring_folds_and_matches_the_cli(tmp_path):
    """whirl.branch on the Jeffcott rotor in its ring: the two turning points
    of the closed form (η = 2.13398, 1.38501 of ω_n = 930.76 rpm, 1e-3 for
    the example's rounded ω_n), unstable points between them, and the same
    folds as `whirl branch` (one library call behind both)."""
    m = whirl.load(ROOT / "examples/sweeps/jeffcott_ring.toml")
    b = whirl.branch(m, "speed.rpm", 465.0, 2800.0)
    assert b["stop"] == "range_end" and b["unit"] == "rpm"
    folds = [f["parameter"] for f in b["bifurcations"] if f["kind"] == "fold"]
    assert len(folds) == 2
    for f, eta in zip(folds, [2.133981, 1.38501]):
        assert abs(f / 930.76 - eta) < 1e-3 * eta
    assert any(s is False for s in b["stable"]) and any(s is True for s in b["stable"])
    amp = b["probes"]["rotor.n2.y"]["max_abs"]
    assert isinstance(amp, np.ndarray) and amp.shape == b["parameter"].shape
    out = tmp_path / "b"
    subprocess.run([BIN, "branch", str(ROOT / "examples/sweeps/jeffcott_ring.toml"),
                    "--param", "speed.rpm=465:2800", "--out", str(out)], check=True,
                   capture_output=True)
    import json
    cli = [f["parameter"] for f in json.load(open(out / "summary.json"))["bifurcations"]]
    assert cli == folds
    with pytest.raises(whirl.InputError, match="harmonic balance cannot treat"):
        whirl.branch(whirl.load(ROOT / "examples/drive/sommerfeld.toml"), "speed.rpm", 100.0, 200.0)


def test_branch_in_a_field_and_from_a_transient():
    """whirl.branch in a model field (the lumped ring's clearance: the fold
    where the free orbit, R = e η²/√((1 − η²)² + (2ζη)²) = 87.515 µm at
    η = 1.5, meets the ring; 1e-4) and from a transient's steady state (the
    Neimark–Sacker ring at 280 rad/s, deep in full rub, where the linear
    start fails; the NS at the rotating-frame linearisation's 291.44064
    rad/s, 1e-5)."""
    m = whirl.load(ROOT / "examples/hb/jeffcott_ring_lumped.toml")
    b = whirl.branch(m, "contact[0].clearance", 2e-4, 0.5e-4)
    touch = 0.5e-4 * 2.25 / ((1 - 2.25) ** 2 + 0.09) ** 0.5
    folds = [f["parameter"] for f in b["bifurcations"] if f["kind"] == "fold"]
    assert any(abs(f - touch) < 1e-4 * touch for f in folds), folds
    ns = whirl.load(ROOT / "examples/hb/ns_jeffcott_ring.toml")
    with pytest.raises(whirl.SolveError):
        whirl.branch(ns, "speed.rad_s", 280.0, 400.0)
    b = whirl.branch(ns, "speed.rad_s", 280.0, 400.0, start_transient=2000)
    nsp = [f["parameter"] for f in b["bifurcations"] if f["kind"] == "neimark_sacker"]
    assert len(nsp) == 1 and abs(nsp[0] - 291.44064) < 1e-5 * 291.44064, nsp


def test_branch_orbits_at_a_speed():
    """whirl.branch(orbits=[300]) on the lumped ring: at η = 1.5 the three
    coexisting orbits as time series over one period, each circular with the
    closed form's radius (1e-6): the stable free orbit εη²/√((1 − η²)² +
    (2ζη)²) = 0.875 c, and the roots R > 1 of R²[(1 − η² + κ(1 − 1/R))² +
    (2ζη + μκ(1 − 1/R))²] = (εη²)², the larger stable, the smaller not."""
    m = whirl.load(ROOT / "examples/hb/jeffcott_ring_lumped.toml")
    b = whirl.branch(m, "speed.rad_s", 60.0, 600.0, orbits=[300.0])
    assert len(b["orbits"]) == 3
    eta, kappa, mu, zeta, eps = 1.5, 5.0, 0.1, 0.1, 0.5

    def f(r):
        g = kappa * (1 - 1 / r)
        return r * r * ((1 - eta**2 + g) ** 2 + (2 * zeta * eta + mu * g) ** 2) - (eps * eta**2) ** 2

    grid = np.linspace(1.0, 5.0, 4001)
    roots = []
    for a, c in zip(grid[:-1], grid[1:]):
        if f(a) * f(c) <= 0:
            for _ in range(100):
                mid = 0.5 * (a + c)
                a, c = (a, mid) if f(a) * f(mid) <= 0 else (mid, c)
            roots.append(0.5 * (a + c))
    assert len(roots) == 2
    free = eps * eta**2 / np.sqrt((1 - eta**2) ** 2 + (2 * zeta * eta) ** 2)
    for o in b["orbits"]:
        assert o["parameter"] == 300.0 and o["t"].shape == (512,)
        r = np.hypot(o["channels"]["disc.y"], o["channels"]["disc.z"]) / 1e-4
        want = free if r.max() < 1 else (roots[1] if o["stable"] else roots[0])
        assert abs(r.max() - want) < 1e-6 * want and abs(r.min() - want) < 1e-6 * want
