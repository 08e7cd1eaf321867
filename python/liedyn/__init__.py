"""liedyn — Lie-group integration of rigid bodies and quadcopters, from Python.

The groups, every integrator of the registry and the quadcopter of the C++
library liedyn, at C++ speed (docs/python.md):

* ``SO3``, ``SE3``, ``SO3xR3``: construction (checked: ``ValueError`` with the
  C++ message), exp/log, hat/vee, Jacobians (``SO3.exp(w, jacobian=True)``
  returns ``(R, Jr)``), compose, act, inverse, plus/minus, interpolation, and
  vectorised forms over NumPy arrays (``SO3.exp_many(w)`` for ``w`` of shape
  (N, 3)) whose loop runs in C++.
* ``integrators()``: the registry (name, order, kind, adaptive, ...);
  ``integrate(system, method, X0, x0, times, h)``: a built-in problem
  (``FreeRigidBody``, ``HeavyTop``, the loop in C++ without the GIL) or a
  system written in Python (a callable ``rates(t, X, x) -> (xi, xdot)``).
* ``liedyn.quad``: vehicle parameters, presets, scenarios, controllers,
  ``simulate(...)`` returning the flight log as a dict of arrays (or a pandas
  DataFrame), the sensor model.
* ``liedyn.ident``: identification from logs (FlightData, column maps, PX4
  ULog; equation error, output error, thrust stand) with the report as
  Python objects (estimates, sigmas, correlations, verdicts, residuals).
* ``liedyn.compare``: the integrator comparison of ``liedyn compare``
  (work-precision tables as arrays) and ``fly(scenario, ...)``.
* ``ensemble(fn, items, client=None)``: many runs on a Dask cluster or on
  local threads.

Conventions (docs/conventions.md): quaternions are (w, x, y, z), Hamilton,
w = cos(theta/2); tangents are rotation first; perturbations on the right,
X.rplus(d) = X exp(d), with d in the body frame; Jacobians J_out_in.

Errors: ``liedyn.InvalidArgument`` (a ``ValueError``) for bad input,
``liedyn.IntegrationError`` (a ``RuntimeError``, with ``.status``) for a run
that failed; both carry the C++ message. A NumPy input of the wrong shape is
a ``ValueError``, of the wrong dtype a ``TypeError``.

``liedyn.compare`` exists when the library was built with its command
(``LIEDYN_BUILD_CLI``, the default), which builds the harness it binds.
"""

from . import _liedyn as _liedyn_core
from ._liedyn import (  # noqa: F401
    ROTATION_TOLERANCE,
    SE3,
    SO3,
    SO3xR3,
    FreeRigidBody,
    HeavyTop,
    IntegrationError,
    InvalidArgument,
    __version__,
    integrate,
    integrators,
    method_info,
    nearest_rotation,
)
from . import quad  # noqa: F401,E402
from . import ident  # noqa: F401,E402
if hasattr(_liedyn_core, "compare"):
    from . import compare  # noqa: F401,E402
from .ensemble import ensemble  # noqa: F401,E402

__all__ = [
    "SO3", "SE3", "SO3xR3", "FreeRigidBody", "HeavyTop", "IntegrationError",
    "InvalidArgument", "integrate", "integrators", "method_info", "nearest_rotation",
    "quad", "ident", "ensemble", "ROTATION_TOLERANCE", "__version__",
] + (["compare"] if hasattr(_liedyn_core, "compare") else [])
