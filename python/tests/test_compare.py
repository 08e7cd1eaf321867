"""liedyn.compare against the harness called from C++ (liedyn_py_reference
compare ...): the same runs, errors, counters and slopes to the last bit;
tables as arrays; errors; compare.fly as `liedyn simulate` flies."""

import os

import numpy as np
import pytest
from conftest import reference_output

import liedyn

compare = pytest.importorskip("liedyn.compare")

PROBLEM = "free-rigid-body"
METHODS = ["rkmk4", "lgvi", "rkmk-dp45"]
STEPS = [0.1, 0.05, 0.025, 0.0125]
TOLERANCES = [1e-6, 1e-8]
LONG_STEPS = 2000


def bits(a):
    return np.asarray(a, dtype=np.float64).ravel().view(np.uint64)


def reference(*args):
    runs, slopes, longs = [], [], []
    for line in reference_output(*args).splitlines():
        w = line.split()
        if w[0] == "run":
            runs.append((w[1], w[2], float.fromhex(w[3]), float.fromhex(w[4]), w[5], float.fromhex(w[6]),
                         int(w[7]), int(w[8]), int(w[9])))
        elif w[0] == "slope":
            slopes.append((w[1], w[2], float.fromhex(w[3]), int(w[4])))
        elif w[0] == "long":
            longs.append((w[1], w[2], float.fromhex(w[3]), float.fromhex(w[4])))
    return runs, slopes, longs


@pytest.fixture(scope="module")
def results():
    return compare.run(problems=[PROBLEM], integrators=METHODS, steps=STEPS, tolerances=TOLERANCES,
                       long_steps=LONG_STEPS, threads=1, repeats=1)


def test_problems_listed():
    names = [p["name"] for p in compare.problems()]
    assert PROBLEM in names and "quadcopter" in " ".join(names)
    p = compare.problems()[names.index(PROBLEM)]
    assert p["final_time"] > 0 and len(p["steps"]) >= 3 and p["conservative"]


def test_runs_equal_cpp(results):
    runs, slopes, longs = reference("compare", PROBLEM, ",".join(METHODS), ",".join(map(repr, STEPS)),
                                    ",".join(map(repr, TOLERANCES)), LONG_STEPS)
    t = results.runs
    assert len(t["method"]) == len(runs) == 2 * len(STEPS) + len(TOLERANCES)
    got = list(zip(t["problem"], t["method"], t["step"], t["tolerance"], t["status"], t["error"], t["steps"],
                   t["rhs_evaluations"], t["exps"]))
    for g, r in zip(got, runs):
        assert g[:2] == r[:2] and g[4] == r[4]
        np.testing.assert_array_equal(bits(g[2:4] + (g[5],)), bits(r[2:4] + (r[5],)))
        assert tuple(int(x) for x in g[6:]) == r[6:]
    s = results.slopes
    assert list(zip(s["problem"], s["method"])) == [r[:2] for r in slopes]
    np.testing.assert_array_equal(bits(s["slope"]), bits([r[2] for r in slopes]))
    assert list(s["points"]) == [r[3] for r in slopes]
    lr = results.long_runs
    assert list(lr["method"]) == [r[1] for r in longs]
    np.testing.assert_array_equal(bits(lr["max_energy_error"]), bits([r[2] for r in longs]))
    np.testing.assert_array_equal(bits(lr["final_group_error"]), bits([r[3] for r in longs]))


def test_tables_are_arrays(results, tmp_path):
    t = results.runs
    assert t["error"].dtype == np.float64 and t["steps"].dtype == np.int64 and t["adaptive"].dtype == bool
    assert all(s == "success" for s in t["status"])
    # RKMK4's measured order is its nominal 4 (the harness's own fit), the LGVI's 2
    slope = dict(zip(results.slopes["method"], results.slopes["slope"]))
    assert abs(slope["rkmk4"] - 4) < 0.2 and abs(slope["lgvi"] - 2) < 0.2
    wp = compare.work_precision(results, PROBLEM)
    cost, err = wp["rkmk4"]
    assert len(cost) == len(STEPS) and np.all(np.diff(cost) > 0) and np.all(np.diff(err) < 0)
    samples = results.long_runs["samples"][0]
    assert samples.ndim == 2 and samples.shape[1] == 4 and samples.shape[0] > 10
    assert results.references["agreement"][0] < 1e-10
    assert results.recommendations and results.recommendations[0]["problem"] == PROBLEM
    assert results.machine["threads"] == 1 and results.options["long_steps"] == LONG_STEPS
    assert "rkmk4" in results.summary_table() and "rkmk4" in results.markdown_report()
    paths = results.write_csv(str(tmp_path / "out"))
    assert any(p.endswith("work_precision.csv") for p in paths)
    assert all(os.path.exists(p) for p in paths)


def test_errors_carry_the_cpp_message():
    with pytest.raises(liedyn.InvalidArgument, match="no-such-problem"):
        compare.run(problems=["no-such-problem"], long_steps=0)
    with pytest.raises(ValueError, match="rkmk9"):
        compare.run(problems=[PROBLEM], integrators=["rkmk9"], long_steps=0)
    with pytest.raises(ValueError, match="repeats"):
        compare.run(problems=[PROBLEM], repeats=0, long_steps=0)
    with pytest.raises(TypeError):
        compare.run(problems=[PROBLEM], steps="0.1")
    with pytest.raises(ValueError, match="unknown-scenario"):
        compare.fly("unknown-scenario")
    with pytest.raises(ValueError, match="log rate"):
        compare.fly("hover", log_rate=-1)


def test_fly_a_named_scenario():
    names = [s["name"] for s in compare.scenarios()]
    assert "circle" in names and "excitation" in names
    log = compare.fly("hover", "hummingbird", duration=2.0)
    assert log["t"][-1] == pytest.approx(2.0) and len(log["t"]) == 201
    assert log["method"] == "rkmk4" and log["vehicle"]
    noisy = compare.fly("hover", "hummingbird", duration=2.0, sensors="realistic", seed=3)
    assert np.any(noisy["s_x"] != log["s_x"]) and np.array_equal(noisy["t"], log["t"])
    again = compare.fly("hover", "hummingbird", duration=2.0, sensors="realistic", seed=3)
    np.testing.assert_array_equal(bits(again["omega_x"]), bits(noisy["omega_x"]))
