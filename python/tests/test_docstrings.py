"""Every public callable of the package has a docstring that help() shows:
beyond the signature line pybind11 writes on its own (a binding without a
doc string would pass a bare "non-empty" check, so those lines are removed
before checking)."""

import inspect
import re

import liedyn

_SIGNATURE = re.compile(r"^\s*(\d+\.\s+)?[A-Za-z_][\w.]*\(.*\)(\s*->\s*.+)?\s*$")


def own_text(doc):
    """The docstring without pybind11's generated signature lines."""
    if not doc:
        return ""
    lines = [ln for ln in doc.splitlines()
             if not _SIGNATURE.match(ln) and ln.strip() != "Overloaded function."]
    return "\n".join(lines).strip()


def modules():
    mods = [liedyn, liedyn.quad, liedyn.ident, liedyn.ensemble]
    if hasattr(liedyn, "compare"):
        mods.append(liedyn.compare)
    return mods


def public_callables():
    """(qualified name, object) of every public function, class, method and property."""
    seen = set()
    for mod in modules():
        names = getattr(mod, "__all__", None) or [n for n in dir(mod) if not n.startswith("_")]
        for name in names:
            obj = getattr(mod, name)
            if inspect.ismodule(obj) or not (callable(obj) or isinstance(obj, property)):
                continue
            if id(obj) in seen:
                continue
            seen.add(id(obj))
            yield f"{mod.__name__}.{name}", obj
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    # the constructor too: help(Class) shows its signature
                    # and text (LqrController's Q, SensorModel's fields)
                    if attr.startswith("_") and attr != "__init__":
                        continue
                    if callable(member) or isinstance(member, (property, staticmethod, classmethod)):
                        yield f"{mod.__name__}.{name}.{attr}", member


def doc_of(obj):
    if isinstance(obj, (staticmethod, classmethod)):
        obj = obj.__func__
    return getattr(obj, "__doc__", None)


def test_every_public_callable_has_a_docstring():
    items = list(public_callables())
    assert len(items) > 150  # the walk found the bindings (groups, quad, ident, compare)
    missing = [name for name, obj in items if not own_text(doc_of(obj))]
    assert not missing, "no docstring beyond the signature: " + ", ".join(missing)


def test_constructors_are_checked_and_documented():
    names = {name for name, _ in public_callables()}
    for cls in ("GeometricController", "GeometricGains", "LqrController", "SensorModel", "Wind"):
        assert f"liedyn.quad.{cls}.__init__" in names, cls
    lqr = own_text(liedyn.quad.LqrController.__init__.__doc__)
    assert "s_x, s_y, s_z" in lqr and "omega_x, omega_y, omega_z" in lqr and "(12, 12)" in lqr
    sensors = own_text(liedyn.quad.SensorModel.__init__.__doc__)
    for field in ("mocap_position_sigma", "mocap_attitude_sigma", "gyro_sigma", "gyro_bias_sigma",
                  "accel_sigma", "accel_bias_sigma", "rotor_speed_relative_sigma", "seed"):
        assert field in sensors, field
    assert "X0, x0" in liedyn.integrate.__doc__ and "(R0, Pi0)" not in liedyn.integrate.__doc__.split("\n")[0]


def test_help_shows_the_docstrings():
    text = liedyn.ident.Report.__doc__ + (liedyn.ident.Report.estimate.__doc__ or "")
    assert "identifiability" in text and "KeyError" in text
    assert own_text("f(x: int) -> int\n") == ""  # the filter removes a bare signature
