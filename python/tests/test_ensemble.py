"""liedyn.ensemble on local threads and on a 2-worker Dask LocalCluster:
the results equal the serial run, bit for bit."""

import numpy as np
import pytest

import liedyn
from liedyn import quad


def specs(n):
    # different parameters and wind seeds: every flight differs
    return [{"vehicle": "hummingbird", "params": {"mass": 0.7 + 0.01 * k},
             "scenario": "circle",
             "T": 1.0, "h": 2e-3, "log_dt": 0.05, "keep": ["t", "s_x", "s_y", "s_z", "q_w"]}
            for k in range(n)]


def assert_same(a, b):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        assert x.keys() == y.keys()
        for k in x:
            np.testing.assert_array_equal(x[k], y[k])


def test_threads_equal_serial():
    items = specs(6)
    serial = [quad.fly(s) for s in items]
    assert_same(liedyn.ensemble(quad.fly, items, max_workers=3), serial)
    # the flights differ from each other (the test would not see a mix-up otherwise)
    assert not np.array_equal(serial[0]["s_x"], serial[1]["s_x"])


def test_dask_local_cluster_equals_serial():
    distributed = pytest.importorskip("distributed")
    items = specs(4)
    serial = [quad.fly(s) for s in items]
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as cluster:
        with distributed.Client(cluster) as client:
            assert_same(liedyn.ensemble(quad.fly, items, client=client), serial)
            assert_same(liedyn.ensemble(quad.fly, items, client=client, batch_size=3), serial)
            assert_same(liedyn.ensemble(quad.fly, items, client=client, chunk_size=3), serial)


def test_empty_list_gives_an_empty_list():
    assert liedyn.ensemble(quad.fly, []) == []
    assert liedyn.ensemble(quad.fly, [], max_workers=3) == []
    assert liedyn.ensemble(quad.fly, iter(())) == []


def test_empty_list_on_a_client_gives_an_empty_list():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as cluster:
        with distributed.Client(cluster) as client:
            assert liedyn.ensemble(quad.fly, [], client=client) == []
            assert liedyn.ensemble(quad.fly, [], client=client, batch_size=5) == []
            assert liedyn.ensemble(quad.fly, [], client=client, chunk_size=4) == []


def test_errors_come_back():
    with pytest.raises(ValueError, match="unknown scenario"):
        liedyn.ensemble(quad.fly, [{"scenario": "loop"}, {"scenario": "hover"}], max_workers=2)


def test_flights_release_the_gil():
    # While a flight runs in another thread, this thread keeps running Python:
    # it could not if the C++ loop held the GIL (pybind11 would then hold it
    # for the whole call). Not a timing: a count of Python steps taken.
    import sys
    import threading

    done = threading.Event()
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)  # the slices this thread gets while the other runs Python: 0.1 ms

    def fly():
        quad.simulate("hummingbird", trajectory=quad.circle([0, 0, 1], 1.0, 0.5), T=30.0, h=1e-3, log_dt=0.1)
        done.set()

    worker = threading.Thread(target=fly)
    worker.start()
    steps = 0
    while not done.is_set():
        steps += 1
    worker.join()
    sys.setswitchinterval(interval)
    # a held GIL leaves this thread a few 0.1 ms slices (< 20 000 steps); a
    # released one the whole flight (0.2 s and more: millions of steps)
    assert steps > 100_000, steps
