#!/usr/bin/env python3
"""Benchmarks of the Python bindings (not timed tests): ratios against a C++
baseline measured in the same run, on the same machine.

    PYTHONPATH=build/ci/python /usr/bin/python3 python/bench/bench_python.py [--flights 200]

1. SO3.exp_many on 1e6 vectors vs the same C++ loop timed inside C++
   (liedyn._liedyn._bench_exp_loop, the very loop exp_many runs): the cost of
   the call, the checks and the output array. Target: within 1.5x.
2. A 10 s quadcopter flight of the registry's "circle" scenario (hummingbird,
   geometric controller, RKMK4, h = 2 ms, rows every 10 ms, 1001 rows) from
   Python -- quad.fly({"scenario": "circle", ...}) and quad.simulate of the same
   reference and start -- against the same flight from the command: the
   library's flight that `liedyn simulate` runs (compare::fly, bound as
   liedyn.compare.fly, timed in-process) and the command itself
   (`liedyn simulate --vehicle hummingbird --scenario circle --dt 0.002
   --duration 10 --out <tmp>.csv`, wall time of the whole process, nothing
   subtracted: start-up and the CSV write are in it). Also the C++ simulate()
   call alone (liedyn.quad._bench_simulate_cpp). Target: within 1.1x of the
   command's flight.
3. N Monte Carlo flights (60 s figure-eight, gusty wind, realistic sensors,
   mass varied; see MC_SECONDS below) through liedyn.ensemble on a 2-worker
   LocalCluster (processes, one thread each, flights chunked into tasks of
   ~1 s) vs the same N flights serially, the results gathered as one array
   per column, (N, rows) (ensemble(..., stack=True); also as a list of logs
   stacked on the client, and on 2 threads). Target >= 1.6x the serial rate
   (2 cores: 2x at best). Three clusters: worker processes with Dask's
   defaults and with its statistical profiler off, and the same 2 workers
   in this process (LocalCluster(processes=False): no result is pickled or
   sent, the flights release the GIL), and, as the diagnosis of the
   processes' shortfall, the processes again with one number a flight
   returned; the minor page faults per flight of a chunk
   flown serially and inside each worker (getrusage(RUSAGE_THREAD)). Each
   speed-up is the median of --rounds ratios of a serial run and the
   parallel run timed back to back. Prints the load average: on a shared
   machine the figure measures the CPU share, not the code.

Figures 1 and 2 are the best (minimum) of several repeats, since noise from
other processes only ever adds time.
"""

import argparse
import os
import pathlib
import shutil
import subprocess
import tempfile
import time

import numpy as np

import liedyn
from liedyn import SO3, _liedyn, quad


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


# The flight of part 2: the registry's "circle" (quad.scenarios()) as
# `liedyn simulate --scenario circle` flies it, for 10 s at h = 2 ms.
FLIGHT_SECONDS = 10.0
FLIGHT_H = 2e-3
FLIGHT_LOG_DT = 0.01


def default_command():
    """The `liedyn` binary of the build tree this package was imported from
    (<build>/python/liedyn/__init__.py -> <build>/liedyn), else the PATH's."""
    here = pathlib.Path(liedyn.__file__).resolve().parents[2] / "liedyn"
    return str(here) if here.is_file() else shutil.which("liedyn")


def command_seconds(command, repeats):
    """Best wall time of `liedyn simulate` flying the circle, the whole process."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "circle.csv")
        argv = [command, "simulate", "--vehicle", "hummingbird", "--scenario", "circle", "--integrator", "rkmk4",
                "--dt", repr(FLIGHT_H), "--duration", repr(FLIGHT_SECONDS),
                "--log-rate", repr(1.0 / FLIGHT_LOG_DT), "--out", out]
        best = float("inf")
        for _ in range(repeats):
            t0 = time.perf_counter()
            subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
            best = min(best, time.perf_counter() - t0)
        rows = sum(1 for line in open(out) if not line.startswith("#")) - 1  # less the header
    return best, rows


def bench_flight(repeats, command):
    spec = {"vehicle": "hummingbird", "scenario": "circle", "T": FLIGHT_SECONDS, "h": FLIGHT_H,
            "log_dt": FLIGHT_LOG_DT, "method": "rkmk4"}
    log = quad.fly(spec)
    rows = len(log["t"])
    # quad.simulate of the same reference, controller and start state
    p = quad.preset("hummingbird")
    ctrl = quad.GeometricController(p)
    traj = quad.circle([0.0, 0.0, 1.0], 1.0, 0.5)
    X0, x0 = quad.rest_at(traj)
    times = {
        "quad.fly": best_of(lambda: quad.fly(spec), repeats),
        "quad.simulate": best_of(lambda: quad.simulate(p, ctrl, traj, T=FLIGHT_SECONDS, h=FLIGHT_H,
                                                       log_dt=FLIGHT_LOG_DT, start=(X0, x0)), repeats),
    }
    base = {"C++ simulate() alone": min(_liedyn.quad._bench_simulate_cpp(p, ctrl, traj, X0, x0, FLIGHT_SECONDS,
                                                                       FLIGHT_H, FLIGHT_LOG_DT, "rkmk4")
                                        for _ in range(repeats))}
    if hasattr(liedyn, "compare"):
        cl = liedyn.compare.fly("circle", "hummingbird", "rkmk4", FLIGHT_H, FLIGHT_SECONDS, 1.0 / FLIGHT_LOG_DT)
        assert len(cl["t"]) == rows and np.array_equal(cl["s_x"], log["s_x"]), "quad.fly != compare.fly"
        base["compare.fly (the command's flight, in-process)"] = best_of(
            lambda: liedyn.compare.fly("circle", "hummingbird", "rkmk4", FLIGHT_H, FLIGHT_SECONDS,
                                       1.0 / FLIGHT_LOG_DT), repeats)
    if command:
        t_cmd, cmd_rows = command_seconds(command, repeats)
        assert cmd_rows == rows, (cmd_rows, rows)
        base[f"`liedyn simulate` ({command}), whole process"] = t_cmd
    else:
        print("    (no `liedyn` command found: give --command)")
    print(f"10 s flight (circle, hummingbird, RKMK4, h = {FLIGHT_H}, {rows} rows), best of {repeats}:")
    for name, t in times.items():
        print(f"    {name}: {1e3 * t:.2f} ms")
    for name, t in base.items():
        print(f"    {name}: {1e3 * t:.2f} ms; quad.fly / it {times['quad.fly'] / t:.3f}, "
              f"quad.simulate / it {times['quad.simulate'] / t:.3f} (target <= 1.1)")
    return times, base


# The Monte Carlo flight of part 3: what a robustness study flies. The
# Hummingbird on the registry's "figure-eight" (quad.scenarios(): 1 m, 0.5
# rad/s, the geometric controller) for 60 s, RKMK4 at h = 2 ms, in a seeded
# gusty wind (a different mean and gust seed per flight), its mass varied
# +-5 %, measured by the realistic sensors (quad/sensors.hpp realisticSensors:
# Vicon-class motion capture, BMI088-class IMU with per-flight biases, 0.2 %
# rotor-speed telemetry), one noise seed per flight; kept: time, position and
# attitude (8 columns at 100 Hz, 6001 rows: 384 kB a flight to send back).
MC_SECONDS = 60.0
MC_KEEP = ["t", "s_x", "s_y", "s_z", "q_w", "q_x", "q_y", "q_z"]
TASK_SECONDS = 1.0  # the task length Dask amortises its per-task cost over (docs/python.md)
# The glibc variables of a worker's environment the bench prints (Dask's nanny
# sets MALLOC_TRIM_THRESHOLD_=65536: docs/python.md, "memory").
MALLOC_ENV = ("MALLOC_TRIM_THRESHOLD_", "MALLOC_MMAP_THRESHOLD_")


def specs(n):
    rng = np.random.default_rng(12)
    mass = quad.preset("hummingbird").mass
    out = []
    for k in range(n):
        wind = {"mean": list(rng.normal(0.0, 1.0, size=3) * [1, 1, 0.2]), "gust_rms": 0.5, "seed": 1000 + k}
        out.append({"vehicle": "hummingbird", "params": {"mass": mass * (1 + 0.05 * (2 * rng.random() - 1))},
                    "scenario": "figure-eight", "T": MC_SECONDS, "h": 2e-3, "log_dt": 0.01, "wind": wind,
                    "sensors": "realistic", "sensor_seed": k + 1, "keep": MC_KEEP})
    return out


def last_x(spec):
    """One flight reduced to one number on the worker (the bench's transfer-free row)."""
    return quad.fly(spec)["s_x"][-1:]


def stack_columns(logs):
    """The same study as ensemble(..., stack=True) returns it: {column: (flights, rows)}."""
    return {c: np.stack([log[c] for log in logs]) for c in MC_KEEP}


def worker_environment():
    import os

    import dask
    return {**{v: os.environ.get(v) for v in ("OMP_NUM_THREADS",) + MALLOC_ENV},
            "profile": dask.config.get("distributed.worker.profile.enabled")}


def faults_per_flight(items):
    """Flies items on this thread: (seconds per flight, minor page faults per
    flight, system seconds per flight), from getrusage(RUSAGE_THREAD)."""
    import resource

    a = resource.getrusage(resource.RUSAGE_THREAD)
    t0 = time.perf_counter()
    for s in items:
        quad.fly(s)
    t = time.perf_counter() - t0
    b = resource.getrusage(resource.RUSAGE_THREAD)
    n = len(items)
    return t / n, (b.ru_minflt - a.ru_minflt) / n, (b.ru_stime - a.ru_stime) / n


def fmt_faults(f):
    return f"{1e3 * f[0]:.1f} ms, {f[1]:.0f} minor faults, {1e3 * f[2]:.1f} ms system time per flight"


def timed(f):
    t0 = time.perf_counter()
    out = f()
    return time.perf_counter() - t0, out


def assert_same_columns(a, b):
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


# The Dask settings measured: its defaults, and its statistical profiler
# switched off. A worker's profiler thread wakes every 10 ms
# (distributed.worker.profile.interval) to sample the stacks of the task
# threads, which for a task inside one C++ call shows nothing; an idle
# 2-worker LocalCluster used 8-13 % of one core on this machine (psutil, CPU
# of the processes over 10 s; 8.4 % with the profiler off).
# Also the same 2 workers in the client's process (LocalCluster(processes=
# False)): Dask's documented choice for code that releases the GIL, as
# quad.fly does; its results are not serialised or sent.
DASK_SETTINGS = (("processes", "Dask's defaults", {}),
                 ("processes", "profiler off", {"distributed.worker.profile.enabled": False}),
                 ("in-process workers", "Dask's defaults", {}))


def bench_cluster(n, workers=2, repeats=5):
    """Each figure is the median over `repeats` rounds of the ratio of a serial
    run and a parallel run timed back to back (the machine's speed drifts by
    10-20 % over a minute, so a serial time taken once is not a baseline)."""
    import statistics

    import dask
    from distributed import Client, LocalCluster

    items = specs(n)
    quad.fly(items[0])  # warm-up
    t_flight = faults_per_flight(items[:5])[0]
    # Tasks of about TASK_SECONDS, and as many as a whole number of rounds
    # of the workers: 200 flights of 30 ms in 1 s tasks are 7 tasks of 33,
    # whose 4th round runs one task with the other worker idle (at best
    # 7/4 = 1.75x before any overhead); 6 tasks of 34 are 3 full rounds.
    rounds = max(1, int(round(n * t_flight / (workers * TASK_SECONDS))))
    chunk = -(-n // (workers * rounds))
    load0 = os.getloadavg()
    serial_faults = faults_per_flight(items[:chunk])
    print(f"{n} Monte Carlo flights of {MC_SECONDS:.0f} s (figure-eight, gusty wind, realistic sensors; "
          f"{t_flight:.3f} s each), {len(MC_KEEP)} columns of {int(MC_SECONDS / 0.01) + 1} rows kept, "
          f"{n} x {int(MC_SECONDS / 0.01) + 1} x {len(MC_KEEP)} doubles "
          f"({n * (int(MC_SECONDS / 0.01) + 1) * len(MC_KEEP) * 8 / 1e6:.0f} MB) gathered")
    print(f"  serial, this process: {fmt_faults(serial_faults)}")
    print(f"  medians of {repeats} rounds, each a serial run and the parallel run timed back to back; "
          f"{chunk} flights per task ({chunk * t_flight:.2f} s tasks, {-(-n // chunk)} tasks):")
    reference = None
    ratio = None

    def serial_run():
        nonlocal reference
        # the same result as the parallel runs', stacked in the timing as theirs is
        t, out = timed(lambda: stack_columns([quad.fly(x) for x in items]))
        if reference is None:
            reference = out
        assert_same_columns(out, reference)
        return t

    for kind, label, settings in DASK_SETTINGS:
        with dask.config.set(settings), \
                LocalCluster(n_workers=workers, threads_per_worker=1, processes=kind == "processes",
                             dashboard_address=None, silence_logs=40) as cluster, Client(cluster) as client:
            env = client.run(worker_environment)
            liedyn.ensemble(quad.fly, items[:2 * workers], client=client)  # warm-up: workers import liedyn
            faults = [client.submit(faults_per_flight, items[:chunk], workers=[w], pure=False).result()
                      for w in client.scheduler_info()["workers"]]
            stacked, lists = [], []
            for _ in range(repeats):
                ts = serial_run()
                t, out = timed(lambda: liedyn.ensemble(quad.fly, items, client=client, chunk_size=chunk,
                                                       stack=True))
                assert_same_columns(out, reference)
                stacked.append((ts, t))
                ts = serial_run()
                t, out = timed(lambda: stack_columns(liedyn.ensemble(quad.fly, items, client=client,
                                                                     chunk_size=chunk)))
                assert_same_columns(out, reference)
                lists.append((ts, t))
        print(f"  {workers}-worker LocalCluster ({kind}), {label}; workers' environment: "
              f"{sorted(set(str(e) for e in env.values()))}")
        for w, f in enumerate(faults):
            print(f"    a chunk of {chunk} flights inside worker {w}: {fmt_faults(f)}")
        for what, pairs in (("stack=True (each task stacks its chunk)", stacked),
                            ("a list of logs, stacked on the client", lists)):
            r = [a / b for a, b in pairs]
            print(f"    {what}: serial {statistics.median(a for a, _ in pairs):.2f} s, "
                  f"Dask {statistics.median(b for _, b in pairs):.2f} s; speed-up median "
                  f"{statistics.median(r):.2f} (min {min(r):.2f}, max {max(r):.2f}; target >= 1.6)")
        ratio = statistics.median(a / b for a, b in stacked) if ratio is None else ratio
    # The diagnosis of the processes' shortfall, kept: the same flights on a
    # fresh cluster of 2 worker processes, each flight returning one number
    # (its last x), so that almost nothing is pickled, sent, stacked on a
    # worker or concatenated on the client.
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=40) as cluster, Client(cluster) as client:
        liedyn.ensemble(last_x, items[:2 * workers], client=client)  # warm-up
        small = []
        for _ in range(repeats):
            ts, ref = timed(lambda: np.stack([last_x(x) for x in items]))
            t, out = timed(lambda: liedyn.ensemble(last_x, items, client=client, chunk_size=chunk, stack=True))
            assert np.array_equal(out, ref)
            small.append((ts, t))
    r = [a / b for a, b in small]
    print(f"  {workers}-worker LocalCluster (processes), Dask's defaults, one number a flight returned "
          f"(the flights' last x; diagnosis, not the target's workload): speed-up median "
          f"{statistics.median(r):.2f} (min {min(r):.2f}, max {max(r):.2f})")
    pairs = []
    for _ in range(repeats):
        ts = serial_run()
        t, out = timed(lambda: liedyn.ensemble(quad.fly, items, max_workers=workers, stack=True))
        assert_same_columns(out, reference)
        pairs.append((ts, t))
    r = [a / b for a, b in pairs]
    print(f"  {workers} threads (no Dask), stack=True: speed-up median {statistics.median(r):.2f} "
          f"(min {min(r):.2f}, max {max(r):.2f})")
    load1 = os.getloadavg()
    print(f"  load average before {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, "
          f"after {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f} (on {os.cpu_count()} cores)")
    return ratio


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vectors", type=int, default=1_000_000)
    ap.add_argument("--flights", type=int, default=200)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--only-cluster", action="store_true", help="part 3 alone")
    ap.add_argument("--rounds", type=int, default=5, help="part 3: serial/parallel pairs per figure")
    ap.add_argument("--command", default=default_command(),
                    help="the liedyn binary for part 2 (default: the build tree's, else the PATH's)")
    args = ap.parse_args()
    print(f"liedyn {liedyn.__version__} from {liedyn.__file__}")
    if not args.only_cluster:
        bench_exp_many(args.vectors, args.repeats)
        bench_flight(args.repeats, args.command)
    if args.flights > 0:
        bench_cluster(args.flights, repeats=args.rounds)


if __name__ == "__main__":
    main()
