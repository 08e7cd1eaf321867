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

``fly(spec)`` runs one flight from a plain dict (picklable: what
``liedyn.ensemble`` sends to Dask workers).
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
    return VehicleParams.preset(params) if isinstance(params, str) else params


def _controller(controller, params):
    if isinstance(controller, str):
        if controller == "geometric":
            return GeometricController(params)
        if controller == "lqr":
            return LqrController.bryson(params)
        raise ValueError(f"unknown controller '{controller}'; the controllers are: geometric, lqr")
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

    params: a VehicleParams or a preset name; controller: 'geometric', 'lqr'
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


_SCENARIOS = {
    "hover": lambda a: hover(a.get("point", [0.0, 0.0, 1.0]), a.get("yaw", 0.0)),
    "step": lambda a: step(a.get("start", [0.0, 0.0, 1.0]), a["end"], a.get("t_step", 1.0)),
    "circle": lambda a: circle(a.get("center", [0.0, 0.0, 1.0]), a.get("radius", 1.0), a.get("omega", 0.5)),
    "figure_eight": lambda a: figure_eight(a.get("center", [0.0, 0.0, 1.0]), a.get("size", 1.0),
                                           a.get("omega", 0.5)),
    "square_waypoints": lambda a: square_waypoints(a.get("corner", [0.0, 0.0, 1.0]), a.get("side", 1.0),
                                                   a.get("leg_time", 2.0)),
}


def fly(spec):
    """One closed-loop flight from a plain dict, for ensembles::

        {"vehicle": "hummingbird" or a VehicleParams or JSON text,
         "params": {field: value, ...}        # optional VehicleParams.replace
         "controller": "geometric" | "lqr",
         "scenario": "circle", "scenario_args": {"radius": 1.0, ...},
         "T": 10.0, "h": 2e-3, "log_dt": 0.01, "method": "rkmk4",
         "wind": {"mean": [1, 0, 0], "gust_rms": 0.5, "seed": 3},   # optional
         "sensors": {"gyro_sigma": 0.01, ..., "seed": 7},          # optional, or
         "sensors": "realistic", "sensor_seed": 7,                 # realistic_sensors(7)
         "keep": ["t", "s_x", ...]}            # optional: columns to return

    Returns the log dict (measured by the sensor model if "sensors" is given),
    restricted to "keep" when given.
    """
    vehicle = spec.get("vehicle", "hummingbird")
    if isinstance(vehicle, str) and vehicle.lstrip().startswith("{"):
        vehicle = VehicleParams.from_json(vehicle, "<spec>")
    params = _vehicle(vehicle)
    if spec.get("params"):
        params = params.replace(**spec["params"])
    name = spec.get("scenario", "hover")
    if name not in _SCENARIOS:
        raise ValueError(f"unknown scenario '{name}'; the scenarios are: {', '.join(_SCENARIOS)}")
    trajectory = _SCENARIOS[name](spec.get("scenario_args", {}))
    wind = spec.get("wind")
    if wind is not None:
        wind = Wind(wind.get("mean", [0.0, 0.0, 0.0]), wind.get("gust_rms", 0.0), wind.get("seed", 1))
    log = simulate(params, spec.get("controller", "geometric"), trajectory, T=spec.get("T", 10.0),
                   h=spec.get("h", 2e-3), log_dt=spec.get("log_dt", 0.01), method=spec.get("method", "rkmk4"),
                   wind=wind, scenario=name)
    sensors = spec.get("sensors")
    if sensors == "realistic":
        log = measure(log, realistic_sensors(spec.get("sensor_seed", 1)))
    elif isinstance(sensors, str):
        raise ValueError(f"fly: unknown sensors '{sensors}'; give 'realistic' or a dict of SensorModel fields")
    elif sensors is not None:
        log = measure(log, SensorModel(**sensors))
    keep = spec.get("keep")
    if keep is not None:
        log = {k: log[k] for k in keep}
    return log
