"""liedyn.quad — the quadcopter of seeds 000 and 001 (docs/quadcopter.md).

Vehicle parameters (``VehicleParams``: presets, layouts, JSON files),
reference trajectories (``hover``, ``step``, ``circle``, ``figure_eight``,
``square_waypoints``), controllers (``GeometricController``,
``LqrController``), ``Wind``, open-loop schedules (``square_pattern``,
``take_off_forward``), the sensor model (``SensorModel``, ``measure``) and
``simulate``, which returns the flight log as a dict of NumPy arrays, one per
column of docs/log-format.md (``log_columns()``), plus the strings
'vehicle', 'method' and 'scenario' — or a pandas DataFrame with
``as_frame=True`` (the strings in ``DataFrame.attrs``).

``fly(spec)`` runs one flight of a named scenario (``scenarios()``, the C++
registry that ``liedyn list scenarios`` prints) from a plain dict
(picklable: what ``liedyn.ensemble`` sends to Dask workers).
"""

import numpy as _np

from . import _liedyn
from ._liedyn import SO3 as _SO3, SO3xR3 as _SO3xR3

_q = _liedyn.quad

VehicleParams = _q.VehicleParams
Trajectory = _q.Trajectory
hover = _q.hover
step = _q.step
circle = _q.circle
figure_eight = _q.figure_eight
square_waypoints = _q.square_waypoints
LqrController = _q.LqrController
GeometricController = _q.GeometricController
GeometricGains = _q.GeometricGains
Wind = _q.Wind
RotorSpeedSchedule = _q.RotorSpeedSchedule
square_pattern = _q.square_pattern
take_off_forward = _q.take_off_forward
SensorModel = _q.SensorModel
measure = _q.measure
realistic_sensors = _q.realistic_sensors
log_columns = _q.log_columns
write_csv = _q.write_csv
read_csv = _q.read_csv
rms_position_error = _q.rms_position_error

_META = ("vehicle", "method", "scenario")


def presets():
    """The names of the vehicle presets."""
    return VehicleParams.presets()


def preset(name):
    """The preset vehicle of that name (ValueError listing the names otherwise)."""
    return VehicleParams.preset(name)


def _vehicle(params):
    return VehicleParams.by_name_or_file(params) if isinstance(params, str) else params


def _controller(controller, params):
    if isinstance(controller, str):
        if controller == "geometric":
            return GeometricController(params)
        if controller == "lqr":
            return LqrController.bryson(params)
        raise _liedyn.InvalidArgument(f"unknown controller '{controller}'; the controllers are: geometric, lqr")
    return controller


def rest_at(trajectory, t=0.0):
    """(X0, x0): at rest on the reference at t, level, at its yaw."""
    ref = trajectory(t)
    return _SO3xR3(_SO3.from_yaw_pitch_roll(ref["yaw"], 0.0, 0.0), ref["s"]), _np.zeros(6)


def to_frame(log):
    """The log dict as a pandas DataFrame (pandas needed only here)."""
    import pandas as pd

    frame = pd.DataFrame({c: log[c] for c in log_columns()})
    frame.attrs.update({k: log.get(k, "") for k in _META})
    return frame


def simulate(params, controller="geometric", trajectory=None, T=10.0, h=2e-3, log_dt=0.01,
             method="rkmk4", start=None, wind=None, atol=1e-9, rtol=1e-9, max_step=0.0,
             max_steps=10_000_000, scenario="", as_frame=False):
    """Fly ``trajectory`` under ``controller`` for [0, T]; the log every ``log_dt``.

    params: a VehicleParams, a preset name or a parameter file; controller: 'geometric', 'lqr'
    (Bryson weights) or a controller object; trajectory: default hover at
    (0, 0, 1); start: (X0, x0) with X0 an SO3xR3 (R_EB, s_E) and x0 = (v_E,
    omega_B), default at rest on the reference at t = 0; method: a registry
    name (h its step, or the first step of an adaptive one, with atol/rtol).
    The C++ loop runs with the GIL released. Returns the dict of arrays (or a
    DataFrame with as_frame=True; pandas is needed only then).
    """
    params = _vehicle(params)
    controller = _controller(controller, params)
    if trajectory is None:
        trajectory = hover([0.0, 0.0, 1.0])
    X0, x0 = start if start is not None else rest_at(trajectory)
    log = _q.simulate(params, controller, trajectory, X0, x0, T, h, log_dt, method, atol, rtol,
                      max_step, max_steps, wind, scenario or repr(trajectory))
    return to_frame(log) if as_frame else log


def simulate_open_loop(schedule, start=None, h=1e-3, log_dt=0.01, method="rkmk4", wind=None,
                       atol=1e-9, rtol=1e-9, scenario="", as_frame=False):
    """Fly a rotor-speed schedule (square_pattern, take_off_forward) from start
    (default: at rest, level, at (0, 0, 1)); returns the log as simulate does."""
    if start is None:
        start = (_SO3xR3(_SO3(), [0.0, 0.0, 1.0]), _np.zeros(6))
    X0, x0 = start
    log = _q.simulate_open_loop(schedule, X0, x0, h, log_dt, method, atol, rtol, wind, scenario)
    return to_frame(log) if as_frame else log


def scenarios():
    """The named scenarios of ``liedyn simulate`` (quad/scenario_registry.hpp), in
    the order ``liedyn list scenarios`` prints them: dicts of name, kind,
    controller, default_duration, description. ``fly`` flies them by name."""
    return _q.scenarios()


# The keys of a fly() spec and their defaults (None: see fly's docstring).
_FLY_DEFAULTS = {
    "vehicle": "hummingbird", "params": None, "scenario": "hover", "controller": None, "T": 0.0,
    "h": 1e-3, "log_dt": 0.01, "method": "rkmk4", "atol": 1e-9, "rtol": 1e-9, "wind": None,
    "sensors": None, "sensor_seed": 1, "keep": None,
}
_WIND_KEYS = ("mean", "gust_rms", "seed")


def _check_keys(d, valid, what):
    for key in d:
        if key not in valid:
            raise _liedyn.InvalidArgument(f"{what}: unknown key '{key}'; the keys are: {', '.join(valid)}")


def fly(spec):
    """One flight of a named scenario from a plain dict, for ensembles::

        {"vehicle": "hummingbird",   # a preset, a parameter file, JSON text or a VehicleParams
         "params": {field: value, ...},         # optional VehicleParams.replace
         "scenario": "circle",       # a name of scenarios() (`liedyn list scenarios`)
         "controller": "lqr",        # optional: override a closed-loop scenario's controller
         "T": 0.0,                   # [s]; 0: the scenario's default_duration
         "h": 1e-3, "log_dt": 0.01, "method": "rkmk4", "atol": 1e-9, "rtol": 1e-9,
         "wind": {"mean": [1, 0, 0], "gust_rms": 0.5, "seed": 3},   # optional
         "sensors": {"gyro_sigma": 0.01, ..., "seed": 7},          # optional, or
         "sensors": "realistic", "sensor_seed": 7,                 # realistic_sensors(7)
         "keep": ["t", "s_x", ...]}  # optional: the columns to return

    The scenario is the registry's (its reference, controller, start state,
    duration: ``liedyn simulate <scenario>`` flies the same one). The flight,
    the sensor model and the column selection run in one C++ call with the
    GIL released; only the kept columns become NumPy arrays. Returns the log
    dict (all columns and the strings 'vehicle', 'method', 'scenario' without
    "keep"). An unknown key, scenario, column or sensors value is a
    ValueError naming it and listing the valid ones.
    """
    _check_keys(spec, _FLY_DEFAULTS, "fly")
    a = dict(_FLY_DEFAULTS, **spec)
    vehicle = a["vehicle"]
    if isinstance(vehicle, str):
        vehicle = (VehicleParams.from_json(vehicle, "<spec>") if vehicle.lstrip().startswith("{")
                   else VehicleParams.by_name_or_file(vehicle))
    if a["params"]:
        vehicle = vehicle.replace(**a["params"])
    wind = a["wind"]
    if wind is not None:
        _check_keys(wind, _WIND_KEYS, "fly: wind")
        wind = Wind(wind.get("mean", [0.0, 0.0, 0.0]), wind.get("gust_rms", 0.0), wind.get("seed", 1))
    sensors = a["sensors"]
    if sensors == "realistic":
        sensors = realistic_sensors(a["sensor_seed"])
    elif sensors == "none":
        sensors = None
    elif isinstance(sensors, str):
        raise _liedyn.InvalidArgument(f"fly: unknown sensors '{sensors}'; give 'none', 'realistic' or a dict of SensorModel fields")
    elif sensors is not None:
        sensors = SensorModel(**sensors)
    keep = None if a["keep"] is None else list(a["keep"])
    return _q._fly(a["scenario"], vehicle, a["controller"] or "", a["T"], a["h"], a["log_dt"], a["method"],
                   a["atol"], a["rtol"], wind, sensors, keep)
