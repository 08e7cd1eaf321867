#!/usr/bin/env python3
"""Benchmarks of the Python bindings (not timed tests): ratios against a C++
baseline measured in the same run, on the same machine.

    PYTHONPATH=build/ci/python /usr/bin/python3 python/bench/bench_python.py [--flights 200]

1. SO3.exp_many on 1e6 vectors vs the same C++ loop timed inside C++
   (liedyn._liedyn._bench_exp_loop, the very loop exp_many runs): the cost of
   the call, the checks and the output array. Target: within 1.5x.
2. A 10 s quadcopter flight (hummingbird, geometric controller, circle,
   RKMK4, h = 2 ms, rows every 10 ms) with liedyn.quad.simulate vs the C++
   simulate() call alone, timed inside C++ (liedyn.quad._bench_simulate_cpp,
   bound directly; the `liedyn simulate` command is not in this branch).
   Target: within 1.1x.
3. N flights of 10 s through liedyn.ensemble on a 2-worker LocalCluster
   (processes, one thread each) vs the same N flights serially. Target >= 1.6x
   the serial rate (2 cores: 2x at best).

Each figure is the best (minimum) of several repeats, since noise from other
processes only ever adds time.
"""

import argparse
import time

import numpy as np

import liedyn
from liedyn import SO3, SO3xR3, _liedyn, quad


def best_of(f, repeats):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best


def bench_exp_many(n, repeats):
    w = np.random.default_rng(0).normal(size=(n, 3))
    t_py = best_of(lambda: SO3.exp_many(w), repeats)
    t_cpp = _liedyn._bench_exp_loop(w, repeats)
    print(f"SO3.exp_many, {n} vectors: Python {1e3 * t_py:.1f} ms, C++ loop {1e3 * t_cpp:.1f} ms, "
          f"ratio {t_py / t_cpp:.2f} (target <= 1.5)")
    return t_py / t_cpp


def flight_args():
    p = quad.preset("hummingbird")
    traj = quad.circle([0.0, 0.0, 1.0], 1.0, 0.5)
    start = (SO3xR3(SO3(), traj(0.0)["s"]), np.zeros(6))
    return p, traj, start


def bench_flight(repeats):
    p, traj, (X0, x0) = flight_args()
    ctrl = quad.GeometricController(p)
    t_py = best_of(lambda: quad.simulate(p, ctrl, traj, T=10.0, h=2e-3, log_dt=0.01, start=(X0, x0)), repeats)
    t_cpp = min(_liedyn.quad._bench_simulate_cpp(p, ctrl, traj, X0, x0, 10.0, 2e-3, 0.01, "rkmk4")
                for _ in range(repeats))
    print(f"10 s flight: Python {1e3 * t_py:.1f} ms, C++ simulate() {1e3 * t_cpp:.1f} ms, "
          f"ratio {t_py / t_cpp:.3f} (target <= 1.1)")
    return t_py / t_cpp


def specs(n):
    return [{"vehicle": "hummingbird", "params": {"mass": 0.7 + 1e-4 * k}, "scenario": "circle",
             "T": 10.0, "h": 2e-3, "log_dt": 0.01, "keep": ["t", "s_x", "s_y", "s_z"]} for k in range(n)]


def bench_cluster(n):
    from distributed import Client, LocalCluster

    items = specs(n)
    t0 = time.perf_counter()
    serial = [quad.fly(s) for s in items]
    t_serial = time.perf_counter() - t0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        liedyn.ensemble(quad.fly, items[:4], client=client)  # warm-up: workers import liedyn
        t0 = time.perf_counter()
        parallel = liedyn.ensemble(quad.fly, items, client=client)
        t_cluster = time.perf_counter() - t0
        chunk = max(1, n // 8)  # 8 tasks: each a chunk of flights, ~0.1 s and more
        t0 = time.perf_counter()
        chunked = liedyn.ensemble(quad.fly, items, client=client, chunk_size=chunk)
        t_chunked = time.perf_counter() - t0
    assert all(np.array_equal(a["s_x"], b["s_x"]) for a, b in zip(serial, chunked))
    assert all(np.array_equal(a["s_x"], b["s_x"]) for a, b in zip(serial, parallel))
    t0 = time.perf_counter()
    liedyn.ensemble(quad.fly, items, max_workers=2)
    t_threads = time.perf_counter() - t0
    print(f"{n} flights of 10 s: serial {t_serial:.2f} s ({n / t_serial:.1f}/s), 2-worker LocalCluster "
          f"{t_cluster:.2f} s ({n / t_cluster:.1f}/s), speed-up {t_serial / t_cluster:.2f} with one task per "
          f"flight, {t_chunked:.2f} s, speed-up {t_serial / t_chunked:.2f} with {chunk} flights per task "
          f"(target >= 1.6); 2 threads {t_threads:.2f} s, speed-up {t_serial / t_threads:.2f}")
    return t_serial / t_chunked


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vectors", type=int, default=1_000_000)
    ap.add_argument("--flights", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    print(f"liedyn {liedyn.__version__} from {liedyn.__file__}")
    bench_exp_many(args.vectors, args.repeats)
    bench_flight(args.repeats)
    if args.flights > 0:
        bench_cluster(args.flights)


if __name__ == "__main__":
    main()
