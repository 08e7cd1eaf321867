#!/usr/bin/env python3
"""A Monte Carlo study of quadcopter flights on a Dask cluster.

    /usr/bin/python3 python/examples/ensemble_cluster.py tcp://scheduler:8786 [flights]
    /usr/bin/python3 python/examples/ensemble_cluster.py local [flights]   # a 2-worker LocalCluster

The same code runs on a laptop's LocalCluster and on a cluster's scheduler:
only the Client changes. Every worker needs liedyn importable (the same
PYTHONPATH, or the package installed, docs/python.md). Each flight is the
registry's "circle" (quad.scenarios()), flown for 10 s with its own mass and wind seed
and returns the columns it keeps. A flight takes a few milliseconds (3-7 ms
measured on the project machine, docs/python.md "Ensembles"), far less than
Dask's per-task overhead is worth, so flights are chunked into tasks of ~1 s
each (TASK_SECONDS; chunk_size from one flight timed here); the results are
gathered as one array per column (stack=True: each task stacks its chunk on
its worker) and summarised here, vectorised over the flights.

Dask's own worker environment is fine for quad.fly (it reuses each
thread's log storage; docs/python.md, "Ensembles on Dask: memory").
"""

import sys
import time

import numpy as np

import liedyn
from liedyn import quad


def flight_specs(n):
    rng = np.random.default_rng(1)
    return [{"vehicle": "hummingbird",
             "params": {"mass": float(0.716 * rng.uniform(0.9, 1.1)), "linear_drag": [0.1, 0.1, 0.2]},
             "scenario": "circle",
             "wind": {"mean": [1.0, 0.0, 0.0], "gust_rms": 0.5, "seed": k},
             "T": 10.0, "h": 2e-3, "log_dt": 0.01,
             "keep": ["t", "s_x", "s_y", "s_z", "s_ref_x", "s_ref_y", "s_ref_z"]}
            for k in range(n)]


# The length of one Dask task: long enough to amortise the per-task cost
# (about a millisecond of scheduling, the result's transfer), short enough to
# balance the load (docs/python.md, "Ensembles").
TASK_SECONDS = 1.0

def chunk_size_for(spec):
    """Flights per task for tasks of ~TASK_SECONDS: one flight timed here."""
    quad.fly(spec)  # warm-up
    t0 = time.perf_counter()
    quad.fly(spec)
    return max(1, int(round(TASK_SECONDS / (time.perf_counter() - t0))))


def tracking_errors(logs, after):
    """Per flight, the RMS of |s - s_ref| over the rows with t >= after;
    logs: {column: (flights, rows)} as ensemble(..., stack=True) returns it."""
    rows = logs["t"][0] >= after  # every flight has the same time grid
    d2 = sum((logs[f"s_{a}"][:, rows] - logs[f"s_ref_{a}"][:, rows]) ** 2 for a in "xyz")
    return np.sqrt(d2.mean(axis=1))


def main(argv):
    address = argv[1] if len(argv) > 1 else "local"
    n = int(argv[2]) if len(argv) > 2 else 40
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True) if address == "local" else None
    client = Client(cluster if cluster is not None else address)
    specs = flight_specs(n)
    chunk = chunk_size_for(specs[0])
    print(f"{client}; {n} flights, {chunk} per task")
    start = time.perf_counter()
    logs = liedyn.ensemble(quad.fly, specs, client=client, chunk_size=chunk, stack=True)
    elapsed = time.perf_counter() - start
    errors = tracking_errors(logs, 4.0)
    # the example is also a test (ctest python_example_ensemble_cluster): one
    # finite error per flight, each flight's rows in place
    assert logs["s_x"].shape == (n, len(logs["t"][0])) and errors.shape == (n,), logs["s_x"].shape
    assert np.all(np.isfinite(errors)) and np.all(errors < 0.5), errors
    print(f"{n} flights in {elapsed:.2f} s ({n / elapsed:.1f} flights/s)")
    print(f"RMS tracking error after 4 s: median {1e3 * np.median(errors):.2f} mm, max {1e3 * np.max(errors):.2f} mm")
    client.close()
    if cluster is not None:
        cluster.close()


if __name__ == "__main__":
    main(sys.argv)
