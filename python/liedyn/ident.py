"""liedyn.ident — system identification from logs (docs/identification.md).

The pipeline of the C++ library (liedyn/ident/estimators.hpp)::

    log -> FlightData -> problem -> solve() -> Solution (vehicle, report)

* readers: ``FlightData.read_csv(path)`` (the project's CSV),
  ``FlightData.from_log(log)`` (a log dict of ``quad.simulate``/``measure``),
  ``read_log(path, ColumnMap.read_file(map))`` (any CSV or PX4 ULog through a
  column map), or ``FlightData(t, position=..., ...)`` from arrays;
  ``cut_window``, ``resample_uniform``;
* problems: ``equation_error``, ``output_error``, ``thrust_stand`` (keyword
  options spelled out below; the C++ defaults), each returning a ``Problem``
  whose ``solve()`` (Ceres, the GIL released) returns a ``Solution``;
* the report (``Solution.report``): ``estimates`` (``Estimate``: name, unit,
  initial, value, sigma, identifiable, note), ``values``/``sigmas`` dicts,
  ``correlation`` (NumPy, rows ``correlation_names``), ``identifiability``
  (the verdicts), ``channels`` / ``rms`` (residuals per channel),
  ``termination``, ``converged``, ``iterations``; ``text()`` and ``json()``
  are the C++ report's texts.

Errors are ``ValueError`` (``liedyn.InvalidArgument``) with the C++ message.
"""

from . import _liedyn

_i = _liedyn.ident

FlightData = _i.FlightData
ColumnMap = _i.ColumnMap
Problem = _i.Problem
Solution = _i.Solution
Report = _i.Report
Estimate = _i.Estimate
ChannelStats = _i.ChannelStats
FittedActuatorMap = _i.FittedActuatorMap
read_log = _i.read_log
cut_window = _i.cut_window
resample_uniform = _i.resample_uniform
parameter_names = _i.parameter_names
signal_names = _i.signal_names


def _common(free, loss, loss_scale, max_iterations, mass_per_log, max_relative_sigma,
            min_reciprocal_condition, max_correlation, estimate_noise, verbose):
    return {"free": list(free), "loss": loss, "loss_scale": loss_scale, "max_iterations": max_iterations,
            "mass_per_log": mass_per_log, "max_relative_sigma": max_relative_sigma,
            "min_reciprocal_condition": min_reciprocal_condition, "max_correlation": max_correlation,
            "estimate_noise": estimate_noise, "verbose": verbose}


def equation_error(logs, vehicle, free=("k2", "kappa"), *, half_window=5, order=3, uniform_tolerance=1e-6,
                   smooth_regressors=True,
                   trim=0, specific_force_sigma=0.1, body_rate_derivative_sigma=1.0, compress=True,
                   rotor_speed_relative_sigma=0.0, torque_rows_in_rotor_units=False,
                   robust_weight_per_sample=False, refit_inliers=True, refit_rule="pooled", actuator_map=None,
                   motor_lag=False, loss="none",
                   loss_scale=0.0, max_iterations=100, mass_per_log=False, max_relative_sigma=1.0 / 3.0,
                   min_reciprocal_condition=1e-10, max_correlation=0.995, estimate_noise=True, verbose=False):
    """The equation-error problem on one log or a list of FlightData.

    Specific force along 3^B and Euler's equation with the gyroscopic term,
    the body-rate derivative by a Savitzky-Golay filter of ``half_window``
    and ``order`` (seed 000 eqs 5.11, 5.15d; seed 001 eqs 47-52). ``vehicle``:
    a ``quad.VehicleParams``, a preset name or a parameter file (the start
    values and the fixed constants). ``free``: names of ``parameter_names()``.
    With a robust ``loss`` the fit is robust-then-refit by default
    (``refit_inliers``, ``refit_rule`` "pooled" or "per-channel"; the report's
    ``rejected_samples``). ``rotor_speed_relative_sigma`` corrects the
    rotor-speed noise (errors in variables), ``torque_rows_in_rotor_units``
    is the reverse regression, ``actuator_map`` (a FittedActuatorMap or a
    map's JSON) drives the model by commands, ``motor_lag`` adds the motor
    time constant; every keyword is the C++ EquationErrorOptions field of the
    same name, with its default (docs/identification.md).
    Returns a Problem; ``.solve()`` it.
    """
    opts = _common(free, loss, loss_scale, max_iterations, mass_per_log, max_relative_sigma,
                   min_reciprocal_condition, max_correlation, estimate_noise, verbose)
    opts.update(half_window=half_window, order=order, uniform_tolerance=uniform_tolerance,
                smooth_regressors=smooth_regressors, trim=trim,
                specific_force_sigma=specific_force_sigma, body_rate_derivative_sigma=body_rate_derivative_sigma,
                compress=compress, rotor_speed_relative_sigma=rotor_speed_relative_sigma,
                torque_rows_in_rotor_units=torque_rows_in_rotor_units,
                robust_weight_per_sample=robust_weight_per_sample, refit_inliers=refit_inliers,
                refit_rule=refit_rule, actuator_map=actuator_map, motor_lag=motor_lag)
    return Problem.equation_error(logs, vehicle, opts)


def output_error(logs, vehicle, free=("k2", "kappa"), *, integrator="rkmk4", window=0.5, step=0.0,
                 position_sigma=0.01, velocity_sigma=0.05, attitude_sigma=0.01, body_rate_sigma=0.05,
                 use_position=True, use_velocity=True, use_attitude=True, use_body_rate=True,
                 numeric_diff=False, actuator_map=None, command_zero_order_hold=False, command_history=0.0,
                 covariance_by_ceres=False, window_sandwich=False, loss="none", loss_scale=0.0,
                 max_iterations=100, mass_per_log=False,
                 max_relative_sigma=1.0 / 3.0, min_reciprocal_condition=1e-10, max_correlation=0.995,
                 estimate_noise=True, verbose=False):
    """The output-error problem by multiple shooting: the model integrated by
    ``integrator`` (a fixed-step registry method) over windows of ``window``
    seconds from free start states, driven by the logged rotor speeds;
    residuals in the ``use_*`` channels. ``actuator_map`` (a FittedActuatorMap
    or a map's JSON) drives the windows by the logged commands instead
    (``command_zero_order_hold``, ``command_history``); ``window_sandwich``
    reports the cluster-robust standard deviations over the windows (the
    report's ``covariance``); every keyword is the
    C++ OutputErrorOptions field of the same name, with its default.
    Returns a Problem; ``.solve()`` it."""
    opts = _common(free, loss, loss_scale, max_iterations, mass_per_log, max_relative_sigma,
                   min_reciprocal_condition, max_correlation, estimate_noise, verbose)
    opts.update(integrator=integrator, window=window, step=step, position_sigma=position_sigma,
                velocity_sigma=velocity_sigma, attitude_sigma=attitude_sigma, body_rate_sigma=body_rate_sigma,
                use_position=use_position, use_velocity=use_velocity, use_attitude=use_attitude,
                use_body_rate=use_body_rate, numeric_diff=numeric_diff, actuator_map=actuator_map,
                command_zero_order_hold=command_zero_order_hold, command_history=command_history,
                covariance_by_ceres=covariance_by_ceres, window_sandwich=window_sandwich)
    return Problem.output_error(logs, vehicle, opts)


def thrust_stand(stand, vehicle, free=("k2",), *, loss="none", loss_scale=0.0, max_iterations=100,
                 max_relative_sigma=1.0 / 3.0, min_reciprocal_condition=1e-10, max_correlation=0.995,
                 estimate_noise=True, verbose=False):
    """The static thrust stand (a FlightData with thrust and rotor_speed; torque,
    command, battery_voltage when measured): T = k2 sum w_i^2 (seed 001 eq 2),
    Q = k1 sum spin_i w_i^2 (eq 1). Returns a Problem; ``.solve()`` it."""
    opts = _common(free, loss, loss_scale, max_iterations, False, max_relative_sigma,
                   min_reciprocal_condition, max_correlation, estimate_noise, verbose)
    return Problem.thrust_stand(stand, vehicle, opts)


def identify(logs, vehicle, method="equation-error", **options):
    """One call: ``method`` 'equation-error', 'output-error' or 'static' with the
    options of the function of that name; returns the Solution."""
    makers = {"equation-error": equation_error, "output-error": output_error, "static": thrust_stand}
    if method not in makers:
        raise _liedyn.InvalidArgument(f"identify: unknown method '{method}'; the methods are: {', '.join(makers)}")
    return makers[method](logs, vehicle, **options).solve()
