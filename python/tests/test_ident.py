"""liedyn.ident against the C++ library called from C++ (liedyn_py_reference
ident ...): the same log files, the same vehicle file, the same results
(the estimates to the bit, the covariance to rounding: see check_same); the
report as Python objects; errors and shapes."""

import json
import math
import pathlib

import numpy as np
import pytest
from conftest import reference_output

import liedyn
from liedyn import ident, quad

ROOT = pathlib.Path(__file__).resolve().parents[2]
STAND_CSV = ROOT / "data" / "third_party" / "crazyflie21-thrust-stand" / "cf2.1-stock-prop.csv"
STAND_MAP = ROOT / "tests" / "data" / "maps" / "crazyflie21-thrust-stand.json"
ULOG = ROOT / "data" / "third_party" / "px4-ulog-sample" / "sample.ulg"
ULOG_MAP = ROOT / "tests" / "data" / "maps" / "px4-ulog-sample.json"
# The start of the fit: k2 15 % off the truth (as examples/identify_from_log.cpp).
GUESS_FACTOR = 1.15
FLIGHT_SECONDS = 8.0
K2_BOUND, KAPPA_BOUND = 0.005, 0.02  # issue 8's accuracy bounds  # of the 'excitation' scenario: long enough for k2 and kappa, short for a test


def reference(*args):
    out = {"estimates": {}, "rms": {}}
    lines = reference_output(*args).split("\n")
    for k, line in enumerate(lines):
        w = line.split()
        if not w:
            continue
        if w[0] == "estimate":
            out["estimates"][w[1]] = (float.fromhex(w[2]), float.fromhex(w[3]), w[4] == "1")
        elif w[0] == "rms":
            out["rms"][w[1]] = float.fromhex(w[2])
        elif w[0] == "correlation":
            out["correlation"] = [float.fromhex(x) for x in w[1:]]
        elif w[0] == "iterations":
            out["iterations"] = int(w[1])
        elif w[0] == "json":
            out["json"] = json.loads("\n".join(lines[k + 1:]))
            break
    return out


def without_time(report_json):
    report_json.pop("solve_seconds", None)
    return report_json


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    """A measured 'excitation' flight of the Iris (realistic sensors) as the
    project's CSV, and a vehicle file with k2 15 % off."""
    d = tmp_path_factory.mktemp("ident")
    truth = quad.preset("iris")
    log = liedyn.compare.fly("excitation", truth, duration=FLIGHT_SECONDS, h=2e-3, log_rate=100.0,
                             sensors="realistic", seed=1)
    csv = d / "excitation.csv"
    quad.write_csv(log, str(csv), lossless=True)
    guess = truth.replace(k2=GUESS_FACTOR * truth.k2, k1=truth.k1)
    vehicle = d / "guess.json"
    guess.save(str(vehicle))
    return truth, csv, vehicle


def check_same(sol, ref):
    """The Python solve equals the C++ one to the bit: estimates, sigmas,
    correlations, RMS per channel, verdicts, iterations and the JSON report.

    Sigmas and correlations are the same bits only because the library keeps
    every parameter block in one buffer in declaration order
    (src/ident/problem_impl.hpp, BlockArena): ceres::Covariance orders the
    blocks by their addresses (Ceres 2.1 covariance_impl.cc,
    ComputeCovarianceSparsity) and so does the solver's Schur ordering, so
    blocks allocated one by one made the last bits follow the heap layout of
    the process (a Python interpreter's against a fresh C++ one;
    test_cpp_covariance_is_the_same_bits_whatever_the_heap_layout)."""
    r = sol.report
    assert [e.name for e in r.estimates] == list(ref["estimates"])
    for e in r.estimates:
        value, sigma, identifiable = ref["estimates"][e.name]
        assert e.value.hex() == value.hex(), e.name
        assert e.sigma.hex() == sigma.hex(), e.name
        assert e.identifiable == identifiable
    assert {c.name: c.rms for c in r.channels}.keys() == ref["rms"].keys()
    for c in r.channels:
        assert c.rms.hex() == ref["rms"][c.name].hex(), c.name
    assert [x.hex() for x in r.correlation.ravel()] == [x.hex() for x in ref["correlation"]]
    assert r.iterations == ref["iterations"]
    mine, theirs = without_time(json.loads(r.json())), without_time(ref["json"])
    # compared as text: a NaN (an unidentifiable sigma) is not == itself; float repr is exact
    assert json.dumps(mine, sort_keys=True) == json.dumps(theirs, sort_keys=True), (mine, theirs)


def covariance_bits(out):
    return ([v[1].hex() for v in out["estimates"].values()], [x.hex() for x in out["correlation"]])


@pytest.mark.parametrize("method,free", [("output-error", "k2,kappa"), ("equation-error", "k2,kappa,accel_bias")])
def test_cpp_covariance_is_the_same_bits_whatever_the_heap_layout(flight, monkeypatch, method, free):
    # The C++ library alone, twice on the same files: in a fresh process and
    # after scrambling glibc's free lists (liedyn_py_reference with
    # LIEDYN_PY_REFERENCE_SCRAMBLE: later small allocations come back in
    # descending address order). The output error's covariance comes from
    # the Schur-reduced information, the equation error's from
    # ceres::Covariance (DENSE_SVD): both the same bits, as are the estimates
    # and the RMS residuals.
    _, csv, vehicle = flight
    args = ("ident", method, vehicle, free, csv)
    plain = reference(*args)
    monkeypatch.setenv("LIEDYN_PY_REFERENCE_SCRAMBLE", "64")
    scrambled = reference(*args)
    assert {k: v[0].hex() for k, v in plain["estimates"].items()} == \
        {k: v[0].hex() for k, v in scrambled["estimates"].items()}
    assert {k: v.hex() for k, v in plain["rms"].items()} == {k: v.hex() for k, v in scrambled["rms"].items()}
    assert covariance_bits(plain) == covariance_bits(scrambled)
    assert json.dumps(without_time(plain["json"]), sort_keys=True) == \
        json.dumps(without_time(scrambled["json"]), sort_keys=True)


def test_equation_error_equals_cpp_and_finds_k2(flight):
    truth, csv, vehicle = flight
    data = ident.FlightData.read_csv(str(csv))
    assert len(data) == int(round(FLIGHT_SECONDS * 100)) + 1
    assert data.has("rotor_speed") and data.has("specific_force") and not data.has("thrust")
    sol = ident.equation_error([data], str(vehicle), free=["k2", "kappa"]).solve()
    check_same(sol, reference("ident", "equation-error", vehicle, "k2,kappa", csv))
    r = sol.report
    assert r.method == "equation-error" and r.converged, r.text()
    # the report as Python objects
    k2 = r.estimate("k2")
    assert isinstance(k2, ident.Estimate) and k2.unit and k2.identifiable
    assert k2.initial == pytest.approx(GUESS_FACTOR * truth.k2, rel=1e-15)
    assert r.values["k2"] == k2.value and r.sigmas["k2"] == k2.sigma and k2.sigma > 0
    # from 15 % off to issue 8's bounds (k2 0.5 %, kappa 2 %)
    assert abs(k2.value / truth.k2 - 1) < K2_BOUND, r.text()
    assert abs(r.values["kappa"] / truth.kappa - 1) < KAPPA_BOUND, r.text()
    assert r.correlation_names == ["k2", "kappa"] and r.correlation.shape == (2, 2)
    np.testing.assert_allclose(np.diag(r.correlation), 1.0, rtol=1e-12)
    assert set(r.rms) == {c.name for c in r.channels} and all(v > 0 for v in r.rms.values())
    assert r.identifiability == [] and isinstance(r.termination, str) and "CONVERGENCE" in r.termination
    assert "k2" in r.text()
    assert sol.vehicle_valid and sol.vehicle.k2 == k2.value
    with pytest.raises(KeyError, match="no estimate 'k9'"):
        r.estimate("k9")


def test_identifiability_verdict_equals_cpp(flight):
    """With the accelerometer bias free, 8 s of this flight do not separate
    k2 from the z bias (correlation beyond 0.995): the verdict says so, as in C++."""
    truth, csv, vehicle = flight
    data = ident.FlightData.read_csv(str(csv))
    sol = ident.equation_error(data, str(vehicle), free=["k2", "kappa", "accel_bias"]).solve()
    check_same(sol, reference("ident", "equation-error", vehicle, "k2,kappa,accel_bias", csv))
    r = sol.report
    assert r.correlation_names == ["k2", "kappa", "accel_bias_x", "accel_bias_y", "accel_bias_z"]
    verdicts = [v for v in r.identifiability if v.startswith("badly conditioned")]
    assert verdicts and "k2" in verdicts[0] and "accel_bias_z" in verdicts[0], r.identifiability
    assert abs(r.correlation[0, 4]) > 0.995


def test_output_error_equals_cpp(flight):
    truth, csv, vehicle = flight
    data = ident.cut_window(ident.FlightData.read_csv(str(csv)), 0.0, FLIGHT_SECONDS)
    sol = ident.Problem.output_error(data, str(vehicle), {"free": ["k2", "kappa"]}).solve()
    check_same(sol, reference("ident", "output-error", vehicle, "k2,kappa", csv))
    assert sol.report.method == "output-error" and sol.report.integrator == "rkmk4"
    assert sol.report.window == 0.5
    assert sol.report.covariance == "model" and sol.report.covariance_clusters == 0
    # the window sandwich: the same estimate, its own standard deviations
    sw = ident.output_error(data, str(vehicle), free=["k2", "kappa"], window_sandwich=True).solve()
    assert sw.report.covariance == "window sandwich" and sw.report.covariance_clusters > 1
    assert sw.report.values == sol.report.values
    assert sw.report.sigmas["k2"] != sol.report.sigmas["k2"]


def test_thrust_stand_equals_cpp():
    spins = quad.preset("crazyflie2").rotor_spins
    cmap = ident.ColumnMap.read_file(str(STAND_MAP))
    assert cmap.format == "csv" and "weight[g]" in cmap.columns()
    stand, read = ident.read_log(str(STAND_CSV), cmap, vehicle_spin=spins, with_report=True)
    assert read["rows_kept"] == len(stand) and stand.has("thrust") and stand.has("battery_voltage")
    sol = ident.thrust_stand(stand, "crazyflie2").solve()
    check_same(sol, reference("ident", "static", "crazyflie2", "k2", STAND_CSV, STAND_MAP, *spins))
    assert sol.report.method == "static"
    fitted = sol.actuator_map
    assert isinstance(fitted, ident.FittedActuatorMap) and fitted.samples > 100
    assert len(fitted.coefficients) == len(fitted.sigma)
    assert json.loads(fitted.to_json())["coefficients"] == pytest.approx(fitted.coefficients, rel=1e-15)


def test_ulog_through_a_map():
    cmap = ident.ColumnMap.read_file(str(ULOG_MAP))
    assert cmap.format == "ulog"
    d = ident.read_log(str(ULOG), cmap)
    assert len(d) > 100 and d.has("attitude") and d.has("body_rate") and not d.has("rotor_speed")
    q = d.attitude
    assert q.shape == (len(d), 4)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-6)
    assert np.all(np.diff(d.t) > 0)


def test_flight_data_from_arrays_and_log():
    log = quad.simulate("hummingbird", "geometric", quad.hover([0, 0, 1]), T=1.0)
    d = ident.FlightData.from_log(log, "hover")
    np.testing.assert_array_equal(d.t, log["t"])
    np.testing.assert_array_equal(d.position[:, 2], log["s_z"])
    np.testing.assert_array_equal(d.attitude[:, 0], log["q_w"])
    np.testing.assert_array_equal(d.rotor_speed[:, 3], log["rotor_4"])
    assert d.command.shape == (0, 4) and not d.has("command")  # controller outputs are not commands
    e = ident.FlightData(d.t, source="copy", position=d.position, attitude=d.attitude, body_rate=d.body_rate,
                         rotor_speed=d.rotor_speed, extra={"x": list(d.t)})
    assert e.has("position") and not e.has("velocity") and e.extra["x"][-1] == d.t[-1]
    import pickle
    f = pickle.loads(pickle.dumps(e))
    np.testing.assert_array_equal(f.attitude, e.attitude)
    assert f.source == "copy" and "FlightData('copy'" in repr(f)
    half = ident.cut_window(d, 0.0, 0.5)
    assert half.t[-1] <= 0.5 and len(half) == 51
    assert ident.resample_uniform(d, 50.0).t[1] == pytest.approx(0.02)


def test_errors_carry_the_cpp_message(flight, tmp_path):
    _, csv, vehicle = flight
    t = np.linspace(0, 1, 11)
    with pytest.raises(ValueError, match=r"FlightData: position: expected shape \(N, 3\), got \(11, 4\)"):
        ident.FlightData(t, position=np.zeros((11, 4)))
    with pytest.raises(TypeError, match="dtype"):
        ident.FlightData(t.astype(complex))
    with pytest.raises(ValueError, match="position") as err:
        ident.FlightData(t, position=np.zeros((10, 3)))  # length mismatch: the C++ validate()
    assert isinstance(err.value, liedyn.InvalidArgument)
    bad = np.zeros((11, 3))
    bad[4, 1] = math.nan
    with pytest.raises(liedyn.InvalidArgument, match="position"):
        ident.FlightData(t, position=bad)
    with pytest.raises(ValueError, match="unknown signal 'wind'"):
        ident.FlightData(t).has("wind")
    data = ident.FlightData.read_csv(str(csv))
    with pytest.raises(ValueError, match="unknown option 'windw'"):
        ident.Problem.output_error(data, "iris", {"windw": 0.5})
    with pytest.raises(ValueError, match="huber"):
        ident.equation_error(data, "iris", loss="tukey")
    with pytest.raises(ValueError, match="k7"):
        ident.equation_error(data, "iris", free=["k7"])
    with pytest.raises(ValueError, match="needs"):  # no thrust on a flight log
        ident.thrust_stand(data, "iris")
    with pytest.raises(TypeError, match="FlightData"):
        ident.equation_error([data, 3], "iris")
    p = ident.equation_error(data, "iris")
    p.solve()
    with pytest.raises(ValueError, match=r"solve\(\) was already called"):
        p.solve()
    broken = tmp_path / "map.json"
    broken.write_text('{"format": "csv", "time": {"column": "t", "unit": "s"}, "position": {"columns": ["x"]}}')
    with pytest.raises(ValueError, match="map.json"):
        ident.ColumnMap.read_file(str(broken))
    with pytest.raises(ValueError, match="non_finite"):
        ident.read_log(str(STAND_CSV), ident.ColumnMap.read_file(str(STAND_MAP)), non_finite="skip")
    with pytest.raises(ValueError, match="unknown method 'magic'"):
        ident.identify(data, "iris", method="magic")


def test_every_estimator_option_reaches_cpp(flight):
    """The options added to the C++ estimators since the first bindings
    (robust-then-refit, the errors-in-variables forms, actuator maps, the
    command-driven output error) are keywords. Those checked here change the
    C++ run or are rejected with its message; that every option is a keyword
    is test_the_python_keywords_are_the_bindings_options."""
    truth, csv, vehicle = flight
    data = ident.FlightData.read_csv(str(csv))
    refit = ident.equation_error(data, str(vehicle), loss="cauchy").solve().report
    assert refit.refit and refit.refit_cutoff > 0, refit.text()
    # a clean log: only false rejections, a few percent (measured 25 of 801,
    # 3.1 %, with the default smoothing on this 8 s Iris flight: the
    # per-channel noise levels are one per channel while the noise is not,
    # docs/identification.md), and the estimate stays as good
    assert 0 < refit.rejected_samples < 0.05 * len(data)
    assert abs(refit.values["k2"] / truth.k2 - 1) < K2_BOUND, refit.text()
    robust_only = ident.equation_error(data, str(vehicle), loss="cauchy", refit_inliers=False).solve().report
    assert not robust_only.refit and robust_only.rejected_samples == 0
    per_channel = ident.equation_error(data, str(vehicle), loss="cauchy", refit_rule="per-channel").solve().report
    assert per_channel.refit and per_channel.refit_cutoff != refit.refit_cutoff  # |t| per channel, not t^2
    plain = ident.equation_error(data, str(vehicle)).solve().report
    corrected = ident.equation_error(data, str(vehicle), rotor_speed_relative_sigma=0.002).solve().report
    assert corrected.values["k2"] != plain.values["k2"]  # the errors-in-variables correction acts
    rotor_units = ident.equation_error(data, str(vehicle), torque_rows_in_rotor_units=True).solve().report
    assert rotor_units.values["kappa"] != plain.values["kappa"]
    uncompressed = ident.equation_error(data, str(vehicle), compress=False).solve().report
    assert uncompressed.values["k2"] == pytest.approx(plain.values["k2"], rel=1e-9)  # the same cost, another form
    with pytest.raises(ValueError, match="the rules are pooled, per-channel"):
        ident.equation_error(data, str(vehicle), loss="cauchy", refit_rule="trimmed")
    with pytest.raises(TypeError, match="FittedActuatorMap or the JSON text"):
        ident.equation_error(data, str(vehicle), actuator_map=3)
    with pytest.raises(ValueError, match="actuator_map"):
        ident.output_error(data, str(vehicle), actuator_map="{not json")
    with pytest.raises(ValueError, match="unknown option 'refit'"):
        ident.Problem.equation_error(data, str(vehicle), {"refit": True})


def test_the_python_keywords_are_the_bindings_options(flight):
    """Each wrapper (ident.equation_error, output_error, thrust_stand) spells
    out exactly the options its C++ binding reads (the list its
    "unknown option" error gives), so none is reachable only through the
    options dict and none is silently dropped."""
    import inspect

    _, csv, _ = flight
    data = ident.FlightData.read_csv(str(csv))
    for wrapper, factory in ((ident.equation_error, ident.Problem.equation_error),
                             (ident.output_error, ident.Problem.output_error),
                             (ident.thrust_stand, ident.Problem.thrust_stand)):
        with pytest.raises(ValueError, match="the options are: ") as err:
            factory(data, "iris", {"no_such_option": 0})
        known = set(str(err.value).split("the options are: ")[1].split(", "))
        params = inspect.signature(wrapper).parameters
        keywords = {n for n, p in params.items() if p.kind == inspect.Parameter.KEYWORD_ONLY} | {"free"}
        if wrapper is ident.thrust_stand:
            keywords.add("mass_per_log")  # fixed False: a stand has one log
        assert keywords == known, (wrapper.__name__, keywords ^ known)


def _identify_k2(data):
    return ident.equation_error(data, "iris", free=["k2", "kappa"]).solve().report.values["k2"]


def test_ensemble_of_identifications_equals_serial(flight):
    """A fleet of logs through liedyn.ensemble (threads: solve() releases the
    GIL) gives the serial results; FlightData pickles, for Dask."""
    import pickle
    _, csv, _ = flight
    full = ident.FlightData.read_csv(str(csv))
    logs = [ident.cut_window(full, 0.0, t1) for t1 in (6.0, 7.0, 8.0)]
    serial = [_identify_k2(d) for d in logs]
    assert liedyn.ensemble(_identify_k2, logs, max_workers=2) == serial
    assert _identify_k2(pickle.loads(pickle.dumps(logs[0]))) == serial[0]


def test_ensemble_of_identifications_on_worker_processes_equals_serial(flight, distributed):
    """The same fleet on a 2-worker Dask LocalCluster of processes: the logs
    are pickled to the workers and the estimates come back as the serial
    ones, bit for bit (issue 12: "identification over a fleet of logs")."""
    _, csv, _ = flight
    full = ident.FlightData.read_csv(str(csv))
    logs = [ident.cut_window(full, 0.0, t1) for t1 in (6.0, 7.0, 8.0)]
    serial = [_identify_k2(d) for d in logs]
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None, silence_logs=40) as cluster:
        with distributed.Client(cluster) as client:
            got = liedyn.ensemble(_identify_k2, logs, client=client)
    assert [x.hex() for x in got] == [x.hex() for x in serial]
