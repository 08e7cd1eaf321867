"""The quadcopter from Python: parameters and files, presets, scenarios,
controllers, simulate (hover holds), open loop, sensors, logs."""

import numpy as np
import pytest

import liedyn
from liedyn import SO3, SO3xR3, quad


def test_presets_and_parameters():
    assert quad.presets() == ["seed-generic", "crazyflie2", "hummingbird", "iris"]
    p = quad.preset("hummingbird")
    assert p.name == "AscTec Hummingbird"
    assert p.rotor_positions.shape == (4, 3)
    assert p.rotor_spins == [-1, 1, -1, 1]
    assert abs(p.kappa - p.k1 / p.k2) < 1e-18
    with pytest.raises(ValueError, match="unknown vehicle preset 'x'; the presets are: seed-generic"):
        quad.preset("x")


def test_replace_validates():
    p = quad.preset("seed-generic")
    q = p.replace(mass=1.25, linear_drag=[0.1, 0.1, 0.2])
    assert q.mass == 1.25 and p.mass == 1.0
    with pytest.raises(ValueError, match="mass"):
        p.replace(mass=-1.0)
    with pytest.raises(ValueError, match="unknown field 'colour'"):
        p.replace(colour="red")


def test_parameter_files_round_trip(tmp_path):
    p = quad.preset("iris")
    path = str(tmp_path / "iris.json")
    p.save(path)
    q = quad.VehicleParams.load(path)
    assert q.to_json() == p.to_json()
    assert np.array_equal(q.rotor_positions, p.rotor_positions)
    with pytest.raises(ValueError, match="rotor_constants"):
        quad.VehicleParams.from_json('{"mass": 1, "inertia": [0.01, 0.01, 0.02], "layout": "x", '
                                     '"arm_length": 0.2}', "mine.json")
    with pytest.raises(ValueError, match="cannot open the file"):
        quad.VehicleParams.load(str(tmp_path / "missing.json"))


def test_layouts():
    x = quad.VehicleParams.x_frame("x", 1.0, [0.01, 0.01, 0.02], 0.2, k2=1e-5, kappa=0.02)
    p = quad.VehicleParams.plus_frame("p", 1.0, [0.01, 0.01, 0.02], 0.2, k2=1e-5, k1=2e-7)
    np.testing.assert_allclose(x.rotor_positions[0], [0.2, 0.2, 0.0])
    np.testing.assert_allclose(p.rotor_positions[0], [0.2, 0.0, 0.0])
    with pytest.raises(ValueError, match="exactly one of k1 and kappa"):
        quad.VehicleParams.x_frame("x", 1.0, [0.01, 0.01, 0.02], 0.2, k2=1e-5)


def test_scenarios_are_callable():
    c = quad.circle([0.0, 0.0, 1.0], 2.0, 0.5)
    ref = c(0.0)
    np.testing.assert_allclose(ref["s"], [2.0, 0.0, 1.0])
    assert set(ref) == {"s", "v", "a", "yaw"}
    assert "circle" in repr(c)


def test_hover_holds():
    p = quad.preset("seed-generic")
    for controller in ("geometric", "lqr"):
        log = quad.simulate(p, controller, quad.hover([0.0, 0.0, 1.0]), T=5.0, h=2e-3, log_dt=0.05)
        s = np.stack([log["s_x"], log["s_y"], log["s_z"]], axis=1)
        assert np.max(np.abs(s - [0.0, 0.0, 1.0])) < 1e-9, controller
        v = np.stack([log["v_x"], log["v_y"], log["v_z"]], axis=1)
        assert np.max(np.abs(v)) < 1e-9, controller
        hover_speed = np.sqrt(p.mass * p.gravity / 4 / p.k2)
        for i in range(1, 5):
            np.testing.assert_allclose(np.abs(log[f"rotor_{i}"]), hover_speed, rtol=1e-9)
        # the accelerometer reads +|g| along 3^B
        np.testing.assert_allclose(log["f_z"], p.gravity, rtol=1e-9)


def test_hover_recovers_from_an_offset():
    p = quad.preset("hummingbird")
    start = (SO3xR3(SO3.from_yaw_pitch_roll(0.3, 0.1, -0.1), [0.3, -0.2, 0.8]), np.zeros(6))
    log = quad.simulate(p, "geometric", quad.hover([0.0, 0.0, 1.0]), T=8.0, start=start)
    assert quad.rms_position_error(log, 6.0) < 1e-2
    assert quad.rms_position_error(log, 0.0) > 0.05


def test_log_columns_and_frame():
    log = quad.simulate("crazyflie2", T=0.5, h=1e-3, log_dt=0.1)
    assert list(log)[:29] == quad.log_columns()
    assert all(log[c].shape == (6,) for c in quad.log_columns())
    assert log["vehicle"] == quad.preset("crazyflie2").name and log["method"] == "RKMK4 (classical)"
    pd = pytest.importorskip("pandas")
    frame = quad.simulate("crazyflie2", T=0.5, h=1e-3, log_dt=0.1, as_frame=True)
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == quad.log_columns()
    assert frame.attrs["vehicle"] == log["vehicle"]
    np.testing.assert_array_equal(frame["s_z"].to_numpy(), log["s_z"])


def test_csv_round_trip(tmp_path):
    log = quad.simulate("hummingbird", trajectory=quad.circle([0, 0, 1], 1.0, 0.5), T=1.0)
    path = str(tmp_path / "flight.csv")
    quad.write_csv(log, path, lossless=True)
    back = quad.read_csv(path)
    for c in quad.log_columns():
        np.testing.assert_array_equal(back[c], log[c])
    broken = {k: v for k, v in log.items() if k != "omega_y"}
    with pytest.raises(ValueError, match="write_csv: log: the log has no column 'omega_y'"):
        quad.write_csv(broken, path)
    short = dict(log)
    short["f_x"] = log["f_x"][:-1]
    with pytest.raises(ValueError, match="column 'f_x': expected shape"):
        quad.write_csv(short, path)
    with pytest.raises(RuntimeError, match="cannot"):
        quad.write_csv(log, str(tmp_path / "no" / "dir" / "f.csv"))


def test_every_method_flies_the_circle():
    p = quad.preset("hummingbird")
    traj = quad.circle([0.0, 0.0, 1.0], 1.0, 0.5)
    ref = quad.simulate(p, "geometric", traj, T=2.0, h=1e-3, method="rkmk-dp5")
    for m in liedyn.integrators():
        log = quad.simulate(p, "geometric", traj, T=2.0, h=2e-3, method=m["name"], atol=1e-10, rtol=1e-10)
        err = np.hypot(log["s_x"][-1] - ref["s_x"][-1], log["s_y"][-1] - ref["s_y"][-1])
        assert err < (1e-2 if m["order"] == 1 else 1e-4), (m["name"], err)


def test_simulate_errors():
    with pytest.raises(ValueError, match="unknown integrator"):
        quad.simulate("hummingbird", method="rk42")
    with pytest.raises(ValueError, match="simulate: T"):
        quad.simulate("hummingbird", T=-1.0)
    with pytest.raises(ValueError, match="unknown controller"):
        quad.simulate("hummingbird", controller="pid")
    with pytest.raises(ValueError, match=r"x0 \(v_E, omega_B\): expected shape \(6,\)"):
        quad.simulate("hummingbird", start=(SO3xR3(), np.zeros(3)))


def test_open_loop_square_returns_to_its_start():
    p = quad.preset("hummingbird")
    sq = quad.square_pattern(p, 2.0)
    log = quad.simulate_open_loop(sq, h=1e-3, log_dt=0.01)
    assert abs(log["t"][-1] - sq.duration) < 1e-12
    end = np.array([log["s_x"][-1], log["s_y"][-1], log["s_z"][-1]])
    assert np.linalg.norm(end - [0.0, 0.0, 1.0]) < 0.1


def test_sensor_model_is_seeded():
    log = quad.simulate("hummingbird", T=1.0)
    model = quad.SensorModel(gyro_sigma=0.01, gyro_bias_sigma=0.005, mocap_position_sigma=0.001, seed=7)
    a, biases = quad.measure(log, model, return_biases=True)
    b = quad.measure(log, model)
    np.testing.assert_array_equal(a["omega_x"], b["omega_x"])
    assert np.std(a["omega_x"] - log["omega_x"]) > 0.005
    assert biases["gyro"].shape == (3,)
    np.testing.assert_array_equal(a["t"], log["t"])
    with pytest.raises(ValueError, match="gyro_sigma"):
        quad.SensorModel(gyro_sigma=-1.0)


def test_wind_acts_through_the_drag():
    p = quad.preset("hummingbird").replace(linear_drag=[0.3, 0.3, 0.3])
    calm = quad.simulate(p, T=3.0)
    windy = quad.simulate(p, T=3.0, wind=quad.Wind([3.0, 0.0, 0.0], 0.5, 4))
    assert np.max(np.abs(windy["s_x"] - calm["s_x"])) > 1e-3


def test_fly_spec():
    spec = {"vehicle": "hummingbird", "scenario": "circle", "T": 1.0, "h": 2e-3,
            "sensors": {"gyro_sigma": 0.01, "seed": 3}, "keep": ["t", "s_x", "omega_x"]}
    a = quad.fly(spec)
    assert list(a) == ["t", "s_x", "omega_x"]
    np.testing.assert_array_equal(a["omega_x"], quad.fly(spec)["omega_x"])
    # the sensors act: the same flight without them differs only by the noise
    truth = quad.fly(dict(spec, sensors=None))
    np.testing.assert_array_equal(truth["t"], a["t"])
    assert 0.005 < np.std(a["omega_x"] - truth["omega_x"]) < 0.02
    # "realistic" with its seed is the sensor model of that name
    full = quad.fly({"scenario": "circle", "T": 1.0, "h": 2e-3})
    real = quad.fly({"scenario": "circle", "T": 1.0, "h": 2e-3, "sensors": "realistic", "sensor_seed": 5})
    np.testing.assert_array_equal(real["omega_x"], quad.measure(full, quad.realistic_sensors(5))["omega_x"])
    assert full["scenario"] == "circle" and full["method"] == "rkmk4"


def test_fly_uses_the_registry_scenarios():
    names = [s["name"] for s in quad.scenarios()]
    assert names[:5] == ["hover", "step", "circle", "figure-eight", "square"]
    assert "square-open-loop" in names and "take-off-forward" in names
    for s in quad.scenarios():
        if s["kind"] == "open loop" and not hasattr(liedyn, "compare"):
            continue
        log = quad.fly({"scenario": s["name"], "T": 0.2, "h": 2e-3, "keep": ["t", "s_z"]})
        assert log["t"][-1] == pytest.approx(0.2) and np.all(np.isfinite(log["s_z"])), s["name"]
    # T = 0: the scenario's default duration
    hover = quad.fly({"scenario": "hover", "h": 2e-3, "log_dt": 0.05, "keep": ["t"]})
    assert hover["t"][-1] == pytest.approx(quad.scenarios()[0]["default_duration"])


@pytest.mark.skipif(not hasattr(liedyn, "compare"), reason="liedyn.compare not built")
def test_fly_is_liedyn_simulates_flight():
    # the same scenario, vehicle, integrator and step as compare.fly (`liedyn simulate`),
    # for every scenario of the registry (docs/python.md: "every registry scenario")
    names = [s["name"] for s in quad.scenarios()]
    assert len(names) >= 7 and "take-off-forward" in names
    for name in names:
        a = quad.fly({"scenario": name, "T": 1.5, "h": 1e-3})
        b = liedyn.compare.fly(name, "hummingbird", duration=1.5, h=1e-3)
        for c in quad.log_columns():
            np.testing.assert_array_equal(a[c], b[c], err_msg=f"{name}: {c}")
    # a controller override changes a closed-loop flight, and is refused for an open-loop one
    lqr = quad.fly({"scenario": "circle", "T": 1.5, "h": 1e-3, "controller": "lqr", "keep": ["s_x"]})
    assert not np.array_equal(lqr["s_x"], quad.fly({"scenario": "circle", "T": 1.5, "h": 1e-3})["s_x"])
    with pytest.raises(ValueError, match="scenario 'square-open-loop' is open loop"):
        quad.fly({"scenario": "square-open-loop", "controller": "lqr"})


def test_fly_rejects_unknown_keys_and_names():
    with pytest.raises(ValueError, match="unknown scenario 'loop'; the scenarios are: hover, step, circle"):
        quad.fly({"scenario": "loop"})
    with pytest.raises(ValueError, match="unknown scenario 'figure_eight'"):
        quad.fly({"scenario": "figure_eight"})  # the old Python-only name
    with pytest.raises(ValueError, match=r"fly: unknown key 'scenario_args'; the keys are: vehicle, params, "
                                         r"scenario, controller, T, h, log_dt, method, atol, rtol, wind, "
                                         r"sensors, sensor_seed, keep"):
        quad.fly({"scenario": "circle", "scenario_args": {"radius": 0.5}})
    with pytest.raises(ValueError, match="fly: unknown key 'Tend'"):
        quad.fly({"Tend": 3.0})
    with pytest.raises(ValueError, match="fly: wind: unknown key 'gust'; the keys are: mean, gust_rms, seed"):
        quad.fly({"wind": {"gust": 1.0}})
    with pytest.raises(ValueError, match="fly: keep: unknown column 'x'; the columns are: t, s_x"):
        quad.fly({"T": 0.1, "keep": ["t", "x"]})
    with pytest.raises(ValueError, match="fly: unknown controller 'pid'"):
        quad.fly({"scenario": "circle", "controller": "pid"})
    with pytest.raises(ValueError, match="fly: unknown sensors 'noisy'"):
        quad.fly({"sensors": "noisy"})
    with pytest.raises(ValueError, match="unknown integrator 'rk99'"):
        quad.fly({"method": "rk99"})
    with pytest.raises(ValueError, match="unknown vehicle 'nonesuch'"):
        quad.fly({"vehicle": "nonesuch"})


def test_presets_come_from_the_cpp_table(tmp_path):
    # one table (quad/scenario_registry.hpp vehiclePresets): preset(), presets(),
    # by_name_or_file() and `liedyn simulate --vehicle` agree
    for name in quad.presets():
        assert quad.preset(name).to_json() == quad.VehicleParams.by_name_or_file(name).to_json()
    path = tmp_path / "mine.json"
    quad.preset("iris").replace(name="mine", mass=1.7).save(str(path))
    assert quad.VehicleParams.by_name_or_file(str(path)).mass == 1.7
    assert quad.fly({"vehicle": str(path), "T": 0.1, "h": 2e-3})["vehicle"] == "mine"
