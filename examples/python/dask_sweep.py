"""A Jeffcott rub sweep (speed × clearance) on a Dask cluster.

    python examples/python/dask_sweep.py [OUT]

Starts a LocalCluster with two single-threaded workers; for a real cluster pass
a Client of dask-jobqueue (SLURMCluster, PBSCluster) or dask-kubernetes instead —
the workers must see OUT's file system. The result is the same Parquet store as
`whirl sweep --out OUT` (read it with pandas.read_parquet(OUT + "/results")).
"""

import sys

import numpy as np
from dask.distributed import Client, LocalCluster

import whirl
import whirl.distributed

if __name__ == "__main__":  # LocalCluster starts worker processes
    out = sys.argv[1] if len(sys.argv) > 1 else "out/dask_jeffcott"
    model = whirl.load("examples/sweeps/jeffcott_ring.toml")
    params = whirl.grid({
        "speed.rpm": np.linspace(465.0, 2327.0, 16),
        "contact[0].clearance": [0.7e-4, 1.0e-4, 1.3e-4, 1.6e-4],
    })
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        n = whirl.distributed.sweep(model, params, client, out,
                                    discard_revs=100, record_revs=20, steps_per_rev=100)
    print(f"{n} cases in {out}/results")
