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

On one machine, for liedyn's own calls (which release the GIL), a
``LocalCluster(processes=False)`` runs the workers in this process, so no
result is pickled or sent: 200 60-s flights on 2 in-process workers ran
at 1.64-1.77x the serial rate on a 2-core machine, against 1.43-1.57x on 2
worker processes (docs/python.md, "200 Monte Carlo flights on Dask").

With ``stack=True`` the results (each a NumPy array, or a dict of arrays
with the same keys, such as a ``quad.fly`` log with ``keep``) come back as
one array, or one dict of arrays, with the items along a new first axis.
On Dask each task stacks its chunk on the worker, so a chunk crosses to
the client as a few large arrays instead of one small array per item and
column (docs/python.md, "Results as arrays").

Dask is imported only when a client is given: it is never required.
"""

import concurrent.futures
import os

from . import _liedyn


def _run_chunk(fn, chunk):
    """One Dask task: fn over a chunk of items, in order (module level: it pickles)."""
    return [fn(item) for item in chunk]


class _Unstacked:
    """A chunk whose results do not stack (returned by a task as they are, so
    that the client, which has item 0's result, names the item against it)."""

    def __init__(self, results):
        self.results = results


def _run_chunk_stacked(fn, chunk):
    """One Dask task with stack=True: fn over a chunk, the results stacked
    here, on the worker; a chunk that does not stack goes back unstacked, and
    the client, which has item 0's result, names the item against it."""
    results = [fn(item) for item in chunk]
    try:
        return _stack(results)
    except _liedyn.InvalidArgument:
        return _Unstacked(results)


def _as_array(a, index, what):
    import numpy as np

    try:
        out = np.asarray(a)
    except (ValueError, TypeError) as e:
        raise _liedyn.InvalidArgument(f"ensemble(stack=True): {what}item {index}'s result is not an array: {e}")
    if out.dtype == object:
        raise _liedyn.InvalidArgument(
            f"ensemble(stack=True): {what}item {index}'s result is not numeric ({type(a).__name__}): "
            f"results must be NumPy arrays or dicts of them")
    return out


def _stack_arrays(arrays, what):
    import numpy as np

    arrays = [_as_array(a, i, what) for i, a in enumerate(arrays)]
    ref = arrays[0]
    for i, a in enumerate(arrays):
        if a.shape != ref.shape or a.dtype != ref.dtype:
            raise _liedyn.InvalidArgument(
                f"ensemble(stack=True): {what}item {i}'s result is {a.dtype} of shape {a.shape}, "
                f"item 0's is {ref.dtype} of shape {ref.shape}: results must match to be stacked")
    return np.stack(arrays)


def _stack(results):
    """The results as one array (items first), or, when they are dicts, one
    dict of such arrays (the first item's key order); a result of another
    shape, dtype or set of keys is an InvalidArgument naming its item."""
    head = results[0]
    if not isinstance(head, dict):
        return _stack_arrays(results, "")
    keys = list(head)
    for i, r in enumerate(results):
        if not isinstance(r, dict) or set(r) != set(keys):
            got = sorted(r) if isinstance(r, dict) else type(r).__name__
            raise _liedyn.InvalidArgument(
                f"ensemble(stack=True): item {i}'s result is {got}, item 0's has the keys "
                f"{sorted(keys)}: results must match to be stacked")
    return {k: _stack_arrays([r[k] for r in results], f"'{k}' of ") for k in keys}


def _unstack(part):
    """A stacked chunk back as its items' results."""
    if isinstance(part, _Unstacked):
        return part.results
    if isinstance(part, dict):
        n = len(next(iter(part.values())))
        return [{k: v[i] for k, v in part.items()} for i in range(n)]
    return list(part)


def _concatenate(parts):
    """Stacked chunks, in the order of their items, as one stack, with the
    same checks across chunks as _stack within one (against item 0). A chunk
    that did not stack on its worker, or that does not match the first, is
    diagnosed item by item from its results."""
    import numpy as np

    def same(a, b):
        return a.shape[1:] == b.shape[1:] and a.dtype == b.dtype

    head = parts[0]
    if not any(isinstance(p, _Unstacked) for p in parts):
        if isinstance(head, dict):
            if all(isinstance(p, dict) and list(p) == list(head) and all(same(p[k], head[k]) for k in head)
                   for p in parts):
                return {k: np.concatenate([p[k] for p in parts]) for k in head}
        elif all(not isinstance(p, dict) and same(p, head) for p in parts):
            return np.concatenate(parts)
    # raises, naming the first item that does not match item 0 (or stacks
    # dicts whose keys only came in another order)
    return _stack([r for p in parts for r in _unstack(p)])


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


def ensemble(fn, items, client=None, max_workers=None, batch_size=None, chunk_size=1, stack=False):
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

    ``stack=True``: the results (arrays, or dicts of arrays with the same
    keys, of one shape and dtype per key) are returned as one array, or one
    dict of arrays, with the items along the first axis; on Dask each task
    stacks its chunk before it is sent (``batch_size`` is then rounded up to
    whole chunks). Needs at least one item; a result that is not numeric or
    does not match the first item's (in shape, dtype or keys) is an
    ``InvalidArgument`` naming the item.
    """
    items = list(items)
    if stack and not items:
        raise _liedyn.InvalidArgument("ensemble(stack=True): no items (an empty stack has no shape)")
    if client is not None:
        if chunk_size < 1:
            raise _liedyn.InvalidArgument(f"ensemble: chunk_size must be >= 1, got {chunk_size}")
        if not items:
            return []
        if stack:
            chunks = [items[k:k + chunk_size] for k in range(0, len(items), chunk_size)]
            step = len(chunks) if batch_size is None else max(-(-batch_size // chunk_size), 1)
            parts = []
            for b in range(0, len(chunks), step):
                batch = chunks[b:b + step]
                parts.extend(_gather_as_completed(
                    client, client.map(_run_chunk_stacked, [fn] * len(batch), batch, pure=False)))
            return _concatenate(parts)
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
        results = [fn(item) for item in items]
    else:
        with concurrent.futures.ThreadPoolExecutor(max_workers=workers) as pool:
            results = list(pool.map(fn, items))
    return _stack(results) if stack else results
