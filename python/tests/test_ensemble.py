"""liedyn.ensemble on local threads and on a 2-worker Dask LocalCluster:
the results equal the serial run, bit for bit."""

import sys
import threading
import time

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


def test_dask_local_cluster_equals_serial(distributed):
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


def test_empty_list_on_a_client_gives_an_empty_list(distributed):
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as cluster:
        with distributed.Client(cluster) as client:
            assert liedyn.ensemble(quad.fly, [], client=client) == []
            assert liedyn.ensemble(quad.fly, [], client=client, batch_size=5) == []
            assert liedyn.ensemble(quad.fly, [], client=client, chunk_size=4) == []


def test_errors_come_back():
    with pytest.raises(ValueError, match="unknown scenario"):
        liedyn.ensemble(quad.fly, [{"scenario": "loop"}, {"scenario": "hover"}], max_workers=2)


def test_dask_results_keep_the_order_of_the_items_and_errors_come_back(distributed):
    # Results are fetched as their tasks end (ensemble._gather_as_completed):
    # flights of decreasing length on 2 workers end in about the reverse
    # order, and must still come back in the order of the items.
    items = [dict(s, T=T) for s, T in zip(specs(4), (2.0, 1.5, 0.5, 0.2))]
    serial = [quad.fly(s) for s in items]
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as cluster:
        with distributed.Client(cluster) as client:
            assert_same(liedyn.ensemble(quad.fly, items, client=client), serial)
            assert_same(liedyn.ensemble(quad.fly, items, client=client, chunk_size=2), serial)
            bad = items[:2] + [{"scenario": "loop"}] + items[2:]
            for chunk in (1, 2):
                with pytest.raises(ValueError, match="unknown scenario 'loop'"):
                    liedyn.ensemble(quad.fly, bad, client=client, chunk_size=chunk)


def test_a_thread_reusing_its_log_storage_leaves_nothing_behind():
    # quad.fly flies into one log per thread (storage reused across calls):
    # a long flight with sensors, then a short one without, then the long
    # one again, must equal each flown on its own.
    long = {"vehicle": "hummingbird", "scenario": "figure-eight", "T": 3.0, "h": 2e-3, "log_dt": 0.01,
            "sensors": "realistic", "sensor_seed": 5}
    short = {"vehicle": "crazyflie2", "scenario": "hover", "T": 0.5, "h": 1e-3, "log_dt": 0.05}
    a, b, a2 = quad.fly(long), quad.fly(short), quad.fly(long)
    assert len(b["t"]) == 11 and b["vehicle"] == quad.preset("crazyflie2").name
    assert_same([a2], [a])
    b2 = liedyn.ensemble(quad.fly, [short], max_workers=1)[0]  # the same thread, long storage left over
    assert_same([b2], [b])


def count_steps_while(busy):
    """(Python loop steps taken by this thread, wall seconds) while busy() runs
    on another thread."""
    done = threading.Event()

    def run():
        busy()
        done.set()

    worker = threading.Thread(target=run)
    steps = 0
    t0 = time.perf_counter()
    worker.start()
    while not done.is_set():
        steps += 1
    seconds = time.perf_counter() - t0
    worker.join()
    return steps, seconds


def steps_per_second(seconds):
    """The rate of the same counting loop with no other thread of ours running."""
    steps = 0
    t_end = time.perf_counter() + seconds
    while time.perf_counter() < t_end:
        steps += 1
    # the loop above also calls perf_counter each step; the counting loop of
    # count_steps_while calls Event.is_set: both are one C call per step
    return steps / seconds


def test_flights_release_the_gil():
    # While a flight runs in another thread, this thread keeps running Python:
    # it could not if the C++ loop held the GIL (pybind11 would then hold it
    # for the whole call). Not a fixed count of steps (load-dependent: the
    # margin of the first version): the steps this thread takes during the
    # flight as a fraction of the steps it takes in the same wall time on its
    # own, measured right after, so the machine's load scales both. A held
    # GIL leaves this thread only the switch-interval slices before the flight
    # takes it: one 0.1 ms slice of a >= 0.2 s flight, a fraction < 1e-3
    # (the 20 000-step bound of the first version). Released, this thread
    # runs through the flight: a fraction near its CPU share (0.3-1 on the
    # loaded 2-core machine). 0.02 sits 20x above the one and 15x below the other.
    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)  # the slices this thread gets while the other runs Python: 0.1 ms
    try:
        def flight():
            quad.simulate("hummingbird", trajectory=quad.circle([0, 0, 1], 1.0, 0.5), T=30.0, h=1e-3,
                          log_dt=0.1)

        steps, seconds = count_steps_while(flight)
    finally:
        sys.setswitchinterval(interval)
    rate = steps_per_second(seconds)
    fraction = steps / (rate * seconds)
    assert fraction > 0.02, (fraction, steps, seconds, rate)


def stacked(logs):
    return {k: np.stack([log[k] for log in logs]) for k in logs[0]}


def assert_same_stack(a, b):
    assert a.keys() == b.keys()
    for k in a:
        assert a[k].shape == b[k].shape and a[k].dtype == b[k].dtype
        np.testing.assert_array_equal(a[k], b[k])


def test_stacked_results_equal_the_stacked_serial_run(distributed):
    items = specs(5)
    serial = stacked([quad.fly(s) for s in items])
    assert serial["s_x"].shape == (5, 21)
    assert_same_stack(liedyn.ensemble(quad.fly, items, stack=True), serial)
    assert_same_stack(liedyn.ensemble(quad.fly, items, max_workers=1, stack=True), serial)
    plain = liedyn.ensemble(lambda s: quad.fly(s)["s_x"], items, stack=True)  # arrays, not dicts
    np.testing.assert_array_equal(plain, serial["s_x"])
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as cluster:
        with distributed.Client(cluster) as client:
            for chunk, batch in ((1, None), (2, None), (2, 3), (5, None), (9, None)):
                got = liedyn.ensemble(quad.fly, items, client=client, chunk_size=chunk, batch_size=batch,
                                      stack=True)
                assert_same_stack(got, serial)


def test_stacking_results_that_do_not_match_names_the_item(distributed):
    items = specs(4)
    items[2] = dict(items[2], T=2.0)  # 41 rows where the others have 21
    with pytest.raises(ValueError, match=r"stack=True\): 't' of item 2's result is float64 of shape \(41,\), "
                                         r"item 0's is float64 of shape \(21,\)"):
        liedyn.ensemble(quad.fly, items, stack=True)
    other_keys = [dict(s) for s in specs(3)]
    other_keys[1]["keep"] = ["t", "s_x"]
    with pytest.raises(ValueError, match=r"item 1's result is \['s_x', 't'\], item 0's has the keys"):
        liedyn.ensemble(quad.fly, other_keys, max_workers=2, stack=True)
    with pytest.raises(ValueError, match="no items"):
        liedyn.ensemble(quad.fly, [], stack=True)
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as cluster:
        with distributed.Client(cluster) as client:
            # within a chunk (found on the worker), at the head of a chunk (the
            # worker sends it back unstacked) and across chunks (the client):
            # always the odd item against item 0, as on threads
            for chunk, batch in ((3, None), (2, None), (2, 3), (1, None)):
                with pytest.raises(ValueError, match=r"'t' of item 2's result is float64 of shape \(41,\), "
                                                     r"item 0's is float64 of shape \(21,\)"):
                    liedyn.ensemble(quad.fly, items, client=client, chunk_size=chunk, batch_size=batch,
                                    stack=True)
            # results that are not arrays are refused by name, not stacked as objects
            with pytest.raises(ValueError, match=r"item 0's result is not numeric \(NoneType\)"):
                liedyn.ensemble(_returns_none, [1, 2, 3], client=client, chunk_size=2, stack=True)
    with pytest.raises(ValueError, match=r"item 0's result is not numeric \(NoneType\)"):
        liedyn.ensemble(_returns_none, [1, 2, 3], max_workers=2, stack=True)
    # dicts with the same keys in another order stack (in the first item's order)
    got = liedyn.ensemble(_keys_in_order, [0, 1, 2], stack=True)
    assert list(got) == ["a", "b"] and got["b"].tolist() == [0, 1, 2]


def _returns_none(_):
    return None


def _keys_in_order(k):
    return {"a": np.float64(k), "b": np.int64(k)} if k % 2 == 0 else {"b": np.int64(k), "a": np.float64(k)}
