"""Tests of the Python package (run by .ci/run after building the wheel).

The CLI binary for the comparisons is $WHIRL_BIN (default target/release/whirl).
"""

import _thread
import os
import pathlib
import subprocess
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
    threading.Timer(0.3, _thread.interrupt_main).start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        whirl.simulate(m)
    assert time.monotonic() - t0 < 5.0


def test_cli_python_and_dask_sweeps_are_bit_identical(tmp_path):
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

    from dask.distributed import Client, LocalCluster

    dask_out = tmp_path / "dask"
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            n = whirl.distributed.sweep(m, GRID, client, str(dask_out), **WINDOW)
    assert n == 64
    assert same(a, table(dask_out))
    for name in ("poincare", "spectra"):
        assert same(table(cli, name), table(dask_out, name))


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
