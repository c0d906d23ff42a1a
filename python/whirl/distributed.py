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

Example::

    from dask.distributed import Client, LocalCluster
    import whirl, whirl.distributed

    if __name__ == "__main__":          # LocalCluster starts processes
        with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
            m = whirl.load("examples/sweeps/jeffcott_ring.toml")
            whirl.distributed.sweep(m, [("speed.rpm", [800.0, 1200.0, 1600.0, 2000.0])],
                                    client, "out/dask", discard_revs=50, record_revs=10)
"""

import os
import shutil

from . import _whirl


def _run_shard(model_toml, params, options, shard, shard_dir):
    # runs on a worker: plain data in, a path out
    model = _whirl.Model.loads(model_toml)
    _whirl.sweep(model, params, out=shard_dir, shard=shard, **options)
    return shard_dir


def sweep(model, params, client, out, *, continuation=None, discard_revs=None,
          record_revs=None, steps_per_rev=None, listed=False, chunk=8,
          threads=1, tasks=None, retries=2):
    """Run the sweep on ``client`` and merge it into ``out``; returns the number
    of cases. ``tasks`` shards (default: four per worker thread, at most one
    per line of cases), ``threads`` worker threads per task."""
    if os.path.exists(os.path.join(out, "results")):
        raise _whirl.InputError(f"{out}: already holds a sweep; use another directory")
    workers = sum(client.nthreads().values()) or 1
    cases = 1
    for _, values in params:
        cases *= len(values)
    if listed:
        cases = len(params[0][1]) if params else 0
    lines = cases
    if continuation is not None and params:
        lines = max(1, cases // len(params[0][1]))
    n = max(1, min(tasks or 4 * workers, lines))
    text = model.to_toml()
    options = dict(continuation=continuation, discard_revs=discard_revs,
                   record_revs=record_revs, steps_per_rev=steps_per_rev,
                   listed=listed, chunk=chunk, threads=threads)
    plain = [(str(p), [float(v) for v in vals]) for p, vals in params]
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
