"""liedyn.compare — the integrator comparison of ``liedyn compare`` (docs/cli.md).

``run(...)`` runs every registered method (or those named) on the reference
problems (``problems()``): work-precision (global error at T against a
cross-checked reference, counters, median wall time), measured orders, and
long runs (energy, Casimir and group drift). Its ``Results`` hold the tables
as dicts of columns: NumPy arrays for numbers, lists for strings
(``results.runs["error"]``, ``results.slopes["slope"]``, ...), plus
``summary_table()``, ``markdown_report()`` and ``write_csv(dir)``.

``fly(scenario, ...)`` flies a named scenario (``scenarios()``) with an
integrator by name, as ``liedyn simulate`` does; returns the log dict.

``work_precision(results, problem)`` groups the runs of one problem by method
for a plot: ``{method: (cost, error)}`` arrays.
"""

import numpy as _np

from . import _liedyn

_c = _liedyn.compare

Results = _c.Results
problems = _c.problems
scenarios = _liedyn.quad.scenarios  # the registry's (quad/scenario_registry.hpp)
fly = _c.fly
log_log_slope = _c.log_log_slope
DEFAULT_TOLERANCES = _c.DEFAULT_TOLERANCES
TARGET_ERROR = _c.TARGET_ERROR


def _worker_threads():
    """The threads of the Dask worker this runs in, or None outside one."""
    try:
        from distributed import get_worker
    except ImportError:
        return None
    try:
        return get_worker().state.nthreads
    except (ValueError, AttributeError):
        return None


def run(problems=(), integrators=(), steps=(), tolerances=(), duration=0.0, long_steps=100000, threads=None,
        repeats=3):
    """The comparison (compare::runComparison); returns Results.

    Empty lists: all problems / all methods / each problem's default steps /
    DEFAULT_TOLERANCES; duration 0: each problem's final time; long_steps 0:
    no long runs; repeats: timed repeats per run (median). threads: oneTBB
    threads of the harness (0: all cores); None: all cores, except inside a
    Dask worker, where it is the worker's own thread count (1 in a
    ``LocalCluster(threads_per_worker=1)``), so that workers do not
    oversubscribe the machine. Results other than wall times are the same
    for any thread count. Bad options: ValueError with the C++ message.
    """
    if threads is None:
        threads = _worker_threads() or 0
    return _c.run(list(problems), list(integrators), list(steps), list(tolerances), duration, long_steps,
                  threads, repeats)


def work_precision(results, problem, cost="rhs_evaluations"):
    """``{method: (cost, error)}`` for the successful runs of ``problem``, each
    a pair of float64 arrays in the order of the runs (``cost``: a column of
    ``results.runs`` such as 'rhs_evaluations', 'steps' or 'wall_seconds')."""
    runs = results.runs
    out = {}
    for k, (p, m, s) in enumerate(zip(runs["problem"], runs["method"], runs["status"])):
        if p != problem or s != "success":
            continue
        c, e = out.setdefault(m, ([], []))
        c.append(float(runs[cost][k]))
        e.append(float(runs["error"][k]))
    return {m: (_np.asarray(c), _np.asarray(e)) for m, (c, e) in out.items()}
