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
gathered as arrays and summarised here.

The workers start with both glibc malloc thresholds raised (WORKER_MALLOC,
the setting docs/python.md "Ensembles on Dask: memory" recommends): set in
this process's environment before the LocalCluster starts, which its nanny
passes on to the workers. Workers of a remote scheduler take it from the
environment they were started in (`export MALLOC_TRIM_THRESHOLD_=...` before
`dask worker`).
"""

import os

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

# Both glibc thresholds at 256 MiB (docs/python.md, "Ensembles on Dask:
# memory"): the flight's large row buffers stay in the heap instead of an
# mmap, and page faults, per allocation (Dask's own MALLOC_TRIM_THRESHOLD_=65536
# turns that on). The same values as python/bench/bench_python.py TUNED_MALLOC.
WORKER_MALLOC = {"MALLOC_TRIM_THRESHOLD_": "268435456", "MALLOC_MMAP_THRESHOLD_": "268435456"}


def chunk_size_for(spec):
    """Flights per task for tasks of ~TASK_SECONDS: one flight timed here."""
    quad.fly(spec)  # warm-up
    t0 = time.perf_counter()
    quad.fly(spec)
    return max(1, int(round(TASK_SECONDS / (time.perf_counter() - t0))))


def tracking_error(log, after):
    """RMS of |s - s_ref| over the rows with t >= after."""
    rows = log["t"] >= after
    d = [log[f"s_{a}"][rows] - log[f"s_ref_{a}"][rows] for a in "xyz"]
    return float(np.sqrt(np.mean(d[0] ** 2 + d[1] ** 2 + d[2] ** 2)))


def main(argv):
    address = argv[1] if len(argv) > 1 else "local"
    n = int(argv[2]) if len(argv) > 2 else 40
    from distributed import Client, LocalCluster

    # before the first cluster: the nanny prefers these to Dask's config
    # (and a started cluster writes Dask's value into os.environ)
    os.environ.update(WORKER_MALLOC)
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True) if address == "local" else None
    client = Client(cluster if cluster is not None else address)
    specs = flight_specs(n)
    chunk = chunk_size_for(specs[0])
    print(f"{client}; {n} flights, {chunk} per task")
    env = client.run(lambda: {v: os.environ.get(v) for v in WORKER_MALLOC})
    print(f"workers' glibc settings: {env}")
    start = time.perf_counter()
    logs = liedyn.ensemble(quad.fly, specs, client=client, chunk_size=chunk)
    elapsed = time.perf_counter() - start
    errors = [tracking_error(log, 4.0) for log in logs]
    print(f"{n} flights in {elapsed:.2f} s ({n / elapsed:.1f} flights/s)")
    print(f"RMS tracking error after 4 s: median {1e3 * np.median(errors):.2f} mm, max {1e3 * np.max(errors):.2f} mm")
    client.close()
    if cluster is not None:
        cluster.close()


if __name__ == "__main__":
    main(sys.argv)
