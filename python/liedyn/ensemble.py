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


def ensemble(fn, items, client=None, max_workers=None, batch_size=None):
    """Map ``fn`` over ``items``: on the Dask ``client`` if given, else on threads.

    Returns the list of results in the order of ``items``. An exception in one
    task is raised here (the first one, as ``client.gather`` and
    ``Executor.map`` do). ``batch_size`` (Dask only) submits that many items
    at a time to bound the scheduler's memory on very large studies.
    """
    items = list(items)
    if client is not None:
        if batch_size is None or batch_size >= len(items):
            futures = client.map(fn, items, pure=False)
            return client.gather(futures)
        out = []
        for start in range(0, len(items), batch_size):
            futures = client.map(fn, items[start:start + batch_size], pure=False)
            out.extend(client.gather(futures))
        return out
    workers = max_workers or os.cpu_count() or 1
    if workers == 1 or len(items) <= 1:
        return [fn(item) for item in items]
    with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(fn, items))
