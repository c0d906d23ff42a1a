"""Sweeps on a Dask cluster.

:func:`sweep` deals the sweep's lines of cases into shards, runs each shard as
one task on a ``dask.distributed`` client (a laptop ``LocalCluster``,
dask-jobqueue on Slurm/PBS, dask-kubernetes), and merges the shard stores into
``out`` — the same Parquet store as ``whirl sweep --out`` and ``whirl merge``.
Tasks take and return plain data (the model as TOML text, lists, paths), so
nothing Rust-side is pickled. A task is idempotent (a shard store resumes), so
failed tasks are retried. The shard stores live under ``out/shards``: the
workers must see the same file system as the client (true on a laptop and on
clusters with a shared file system).

How many shards: unless ``tasks`` is given, the client times the sweep's first
case (run locally, nothing stored) and :func:`shard_count` chooses shards of
about ``target_task_seconds`` (default 1 s) of work or more — a task much
shorter than that costs more in scheduling than it computes — but at least one
per worker thread once the sweep holds that much work.

Example::

    from dask.distributed import Client, LocalCluster
    import whirl, whirl.distributed

    if __name__ == "__main__":          # LocalCluster starts processes
        with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
            m = whirl.load("examples/sweeps/jeffcott_ring.toml")
            whirl.distributed.sweep(m, [("speed.rpm", [800.0, 1200.0, 1600.0, 2000.0])],
                                    client, "out/dask", discard_revs=50, record_revs=10)
"""

import logging
import math
import numbers
import os
import shutil
import time

from . import _whirl

log = logging.getLogger(__name__)


def _run_shard(model_toml, params, options, shard, shard_dir):
    # runs on a worker: plain data in, a path out
    model = _whirl.Model.loads(model_toml)
    _whirl.sweep(model, params, out=shard_dir, shard=shard, **options)
    return shard_dir


def sweep_size(params, listed=False, continuation=None):
    """``(cases, lines)`` of a sweep over ``params`` (as for
    :func:`whirl.sweep`): a grid has one case per point (two with
    ``continuation="both"``) and, continued, one line per direction and point
    of the other parameters; a list of cases (``listed=True``) or an
    independent grid has one line per case. Shards are dealt by line."""
    if not params:
        return 0, 0
    if listed:
        n = len(params[0][1])
        return n, n
    points = math.prod(len(values) for _, values in params)
    if continuation is None:
        return points, points
    directions = 2 if continuation == "both" else 1
    first = len(params[0][1])
    return directions * points, directions * (points // first if first else 0)


def shard_count(case_seconds, cases, lines, workers, target_task_seconds=1.0, threads=1,
                min_task_seconds=0.1):
    """The number of shards (tasks) for a sweep of ``cases`` cases in
    ``lines`` lines, one case taking about ``case_seconds`` on one thread,
    on a cluster of ``workers`` worker threads, each task running
    ``threads`` threads.

    With ``work = cases · case_seconds / threads`` the wall time of the whole
    sweep on one task, the rule is ``n = floor(work / target_task_seconds)``
    — every task takes about ``target_task_seconds`` or more — except that
    once ``work / target_task_seconds ≥ workers`` (enough work for every
    worker thread) ``n`` is a multiple of ``workers``, at least ``workers``
    (no thread idles in the last wave); then ``n`` is clamped to
    ``[1, lines]`` (a shard is a set of lines).

    A sweep too short to give every worker a task of ``target_task_seconds``
    still uses every worker while each task keeps at least
    ``min_task_seconds`` (default 0.1 s, far above Dask's few milliseconds of
    overhead per task): one task per worker thread. Below that it runs as
    ``floor(work / target_task_seconds)`` tasks (at least one)."""
    if not target_task_seconds > 0:
        raise _whirl.InputError(f"target_task_seconds = {target_task_seconds}: must be > 0")
    workers = max(1, int(workers))
    work = max(0.0, float(case_seconds)) * cases / max(1, int(threads))
    share = work / target_task_seconds
    n = int(share) if math.isfinite(share) else lines
    if share >= workers:
        n = max(workers, n - n % workers)
    elif min_task_seconds > 0 and work / min_task_seconds >= workers:
        n = workers
    return max(1, min(n, lines))


def _first_case(params, listed, continuation):
    """The sweep's first case as a listed one-case sweep (a grid's first
    point; sweeping only down, the first parameter's last value)."""
    first = [(p, [vals[0]]) for p, vals in params]
    if not listed and continuation == "down":
        first[0] = (params[0][0], [params[0][1][-1]])
    return first


def case_seconds(model, params, *, listed=False, continuation=None, discard_revs=None,
                 record_revs=None, steps_per_rev=None):
    """Seconds the sweep's first case takes here on one thread (run without a
    store, so nothing is written). A first case the sweep cannot set up
    (a bad path or value) raises here as it would in the sweep."""
    one = _first_case(params, listed, continuation)
    t0 = time.perf_counter()
    _whirl.sweep(model, one, listed=True, discard_revs=discard_revs,
                 record_revs=record_revs, steps_per_rev=steps_per_rev, threads=1)
    return time.perf_counter() - t0


def sweep(model, params, client, out, *, continuation=None, discard_revs=None,
          record_revs=None, steps_per_rev=None, listed=False, chunk=8,
          threads=1, tasks=None, target_task_seconds=1.0, retries=2):
    """Run the sweep on ``client`` and merge it into ``out``; returns the number
    of cases.

    ``params``, ``continuation``, the window, ``listed`` and ``chunk`` are as
    for :func:`whirl.sweep`; ``threads`` worker threads per task. ``tasks``
    shards, one task each (at most one per line of cases); by default the
    client first times the sweep's first case (:func:`case_seconds`) and
    :func:`shard_count` chooses shards of about ``target_task_seconds`` of
    work or more, at least one per worker thread when there is that much
    work (``target_task_seconds`` is ignored when ``tasks`` is given). The
    stored results do not depend on the number of shards: the store is
    bit-identical to ``whirl sweep``'s. ``retries``: how often Dask reruns a
    failed task."""
    if os.path.exists(os.path.join(out, "results")):
        raise _whirl.InputError(f"{out}: already holds a sweep; use another directory")
    if tasks is not None and not (isinstance(tasks, numbers.Integral) and tasks >= 1):
        raise _whirl.InputError(f"tasks = {tasks!r}: must be an integer ≥ 1")
    if continuation not in (None, "up", "down", "both"):
        raise _whirl.InputError(f"continuation {continuation!r}: write None, 'up', 'down' or 'both'")
    plain = [(str(p), [float(v) for v in vals]) for p, vals in params]
    if listed and len({len(vals) for _, vals in plain}) > 1:
        raise _whirl.InputError("listed=True needs the same number of values for every path")
    cases, lines = sweep_size(plain, listed, continuation)
    if cases == 0:
        raise _whirl.InputError("nothing to sweep: give at least one (path, values) with values")
    if tasks is not None:
        n = max(1, min(int(tasks), lines))
    else:
        per_case = case_seconds(model, plain, listed=listed, continuation=continuation,
                                discard_revs=discard_revs, record_revs=record_revs,
                                steps_per_rev=steps_per_rev)
        workers = sum(client.nthreads().values()) or 1
        n = shard_count(per_case, cases, lines, workers, target_task_seconds, threads)
        log.info("%d cases in %d lines, the first case %.3g s, %d worker threads: %d shards",
                 cases, lines, per_case, workers, n)
    text = model.to_toml()
    options = dict(continuation=continuation, discard_revs=discard_revs,
                   record_revs=record_revs, steps_per_rev=steps_per_rev,
                   listed=listed, chunk=chunk, threads=threads)
    shard_root = os.path.join(out, "shards")
    os.makedirs(shard_root, exist_ok=True)
    futures = [
        client.submit(_run_shard, text, plain, options, (i, n),
                      os.path.join(shard_root, f"s{i}"), retries=retries, pure=False)
        for i in range(n)
    ]
    dirs = client.gather(futures)
    merged = _whirl.merge(dirs, out)
    shutil.rmtree(shard_root)
    return merged
