"""liedyn.ensemble — many simulations at once, on Dask or on local threads.

``ensemble(fn, items, client=None)`` returns ``[fn(item) for item in items]``,
in order, computed

* on a ``dask.distributed.Client`` when one is given: one task per item
  (``client.map``), results gathered; the cluster can be a ``LocalCluster``
  or any scheduler address (``Client("tcp://host:8786")``); ``fn`` and the
  items must pickle (a function of an importable module, such as
  ``liedyn.quad.fly``, and plain data such as the flight specs it takes);
* otherwise on a thread pool of ``max_workers`` threads (default: the CPU
  count). The liedyn calls release the GIL while their C++ loop runs
  (``quad.simulate``, ``integrate`` of a built-in problem, the vectorised
  group operations), so threads run in parallel; a Python right-hand side
  holds the GIL and does not scale on threads (use processes, i.e. a
  ``LocalCluster(processes=True)``).

Dask is imported only when a client is given: it is never required.
"""

import concurrent.futures
import os

from . import _liedyn


def _run_chunk(fn, chunk):
    """One Dask task: fn over a chunk of items, in order (module level: it pickles)."""
    return [fn(item) for item in chunk]


def _gather_as_completed(client, futures):
    """The futures' results in their order, each fetched as soon as its task
    ends, so the transfer of finished results overlaps the tasks still
    running (``client.gather`` after the last task would leave the workers
    idle while the whole study crossed the network: 0.3-0.4 s of a 3 s
    study of 77 MB on the project's machine, docs/python.md). The first
    failed task to come back raises its exception here, and the tasks not
    yet done are cancelled."""
    from distributed import CancelledError, as_completed

    slot = {f.key: i for i, f in enumerate(futures)}
    results = [None] * len(futures)
    try:
        for future, result in as_completed(futures, with_results=True):
            # as_completed raises a task's error, but yields a cancelled task
            # (client.cancel or restart elsewhere) with a CancelledError as its
            # "result" (distributed 2022.12): raise it, as client.gather does
            if future.status == "cancelled" or isinstance(result, CancelledError):
                raise CancelledError(future.key)
            results[slot[future.key]] = result
    except BaseException:
        client.cancel(futures)
        raise
    return results


def ensemble(fn, items, client=None, max_workers=None, batch_size=None, chunk_size=1):
    """Map ``fn`` over ``items``: on the Dask ``client`` if given, else on threads.

    Returns the list of results in the order of ``items``. An exception in one
    task is raised here: on Dask the first failed task to come back (the
    tasks not yet done are then cancelled), on threads the first in the
    order of ``items`` (as ``Executor.map``). Results come back from Dask as
    their tasks end, overlapping the tasks still running. Dask only: ``chunk_size`` items make one task (a
    task should take ~1 s to amortise Dask's per-task cost of about a
    millisecond, the transfer of its result and the scheduler's round trip;
    a 10 s flight of ``quad.fly`` takes 3-7 ms on the project's machine, so
    ~150-300 of them make a task: docs/python.md, "Ensembles"), and ``batch_size`` items are submitted at a time, to bound
    the scheduler's memory on very large studies.
    """
    items = list(items)
    if client is not None:
        if chunk_size < 1:
            raise _liedyn.InvalidArgument(f"ensemble: chunk_size must be >= 1, got {chunk_size}")
        if not items:
            return []
        step = len(items) if batch_size is None else max(batch_size, 1)
        out = []
        for start in range(0, len(items), step):
            batch = items[start:start + step]
            if chunk_size == 1:
                out.extend(_gather_as_completed(client, client.map(fn, batch, pure=False)))
            else:
                chunks = [batch[k:k + chunk_size] for k in range(0, len(batch), chunk_size)]
                futures = client.map(_run_chunk, [fn] * len(chunks), chunks, pure=False)
                for results in _gather_as_completed(client, futures):
                    out.extend(results)
        return out
    workers = max_workers or os.cpu_count() or 1
    if workers == 1 or len(items) <= 1:
        return [fn(item) for item in items]
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(fn, items))
