// python/src/module.cpp — the extension module liedyn._liedyn: the exception
// mapping, the shared NumPy conversions (common.hpp), and the init call of
// every binding unit.
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "common.hpp"
#include "liedyn/core/error.hpp"
#include "liedyn/version.hpp"

namespace liedyn::python {

py::array_t<double, py::array::c_style> asDoubleArray(const py::handle& obj, const std::string& what) {
  // np.asarray first: lists and tuples become arrays whose dtype we can judge
  const py::array a = py::module_::import("numpy").attr("asarray")(obj);
  // the dtype's kind through Python: numpy.h's inline accessor trips GCC's
  // -Wnull-dereference
  const py::object dtype = a.attr("dtype");
  const std::string kind = py::str(dtype.attr("kind"));
  if (kind != "f" && kind != "i" && kind != "u") {
    throw py::type_error(what + ": expected an array of real numbers (float64), got dtype " +
                         std::string(py::str(dtype)));
  }
  // float16 and float32 widen exactly; long double (float96/float128 on
  // x86-64) would be rounded to double silently, losing the precision its
  // user chose it for: rejected, the user converts explicitly.
  const auto itemsize = dtype.attr("itemsize").cast<py::ssize_t>();
  if (kind == "f" && itemsize > static_cast<py::ssize_t>(sizeof(double))) {
    throw py::type_error(what + ": got dtype " + std::string(py::str(dtype)) +
                         ", which float64 cannot hold exactly; convert it with .astype(numpy.float64) first");
  }
  return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
}

void requireFinite(const py::array_t<double, py::array::c_style>& a, const std::string& what) {
  const double* p = a.data();
  const py::ssize_t n = a.size();
  for (py::ssize_t i = 0; i < n; ++i) {
    if (std::isfinite(p[i])) continue;
    std::ostringstream out;
    out << what << ": ";
    if (a.ndim() > 1) {
      const py::ssize_t row = a.shape(0) > 0 ? i / (n / a.shape(0)) : 0;
      out << "row " << row << " has ";
    } else {
      out << "element " << i << " is ";
    }
    out << p[i] << "; expected finite values";
    throw py::value_error(out.str());
  }
}

double finiteScalar(double v, const std::string& what) {
  if (!std::isfinite(v)) {
    std::ostringstream out;
    out << what << " = " << v << ": expected a finite number";
    throw py::value_error(out.str());
  }
  return v;
}

double checkedTolerance(double tol, const std::string& what) {
  if (!std::isfinite(tol) || tol < 0.0) {
    std::ostringstream out;
    out << what << " = " << tol << ": expected a finite number >= 0";
    throw py::value_error(out.str());
  }
  return tol;
}

namespace {
std::string typeName(const py::handle& obj) { return py::str(py::type::handle_of(obj).attr("__name__")); }
}  // namespace

double fieldDouble(const py::handle& obj, const std::string& what) {
  // bool is an int in Python, but True as a mass is a mistake, not a number
  const bool number = !py::isinstance<py::bool_>(obj) &&
                      (py::isinstance<py::float_>(obj) || py::isinstance<py::int_>(obj) ||
                       py::hasattr(obj, "__float__")) &&
                      !PyComplex_Check(obj.ptr());
  if (!number) throw py::type_error(what + ": expected a real number, got " + typeName(obj));
  const double v = PyFloat_AsDouble(obj.ptr());
  if (v == -1.0 && PyErr_Occurred()) throw py::error_already_set();
  return finiteScalar(v, what);
}

std::uint64_t fieldSeed(const py::handle& obj, const std::string& what) {
  const bool integer = !py::isinstance<py::bool_>(obj) &&
                       (py::isinstance<py::int_>(obj) || py::hasattr(obj, "__index__"));
  if (!integer) throw py::type_error(what + ": expected an integer >= 0, got " + typeName(obj));
  const py::int_ i = py::reinterpret_steal<py::int_>(PyNumber_Index(obj.ptr()));
  if (!i) throw py::error_already_set();
  if (i < py::int_(0)) throw py::value_error(what + " = " + std::string(py::repr(i)) + ": expected an integer >= 0");
  const unsigned long long v = PyLong_AsUnsignedLongLong(i.ptr());
  if (PyErr_Occurred()) {
    PyErr_Clear();
    throw py::value_error(what + " = " + std::string(py::repr(i)) + ": expected an integer < 2**64");
  }
  return static_cast<std::uint64_t>(v);
}

std::string shapeString(const py::array& a) {
  std::ostringstream out;
  out << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) out << (i ? ", " : "") << a.shape(i);
  out << (a.ndim() == 1 ? ",)" : ")");
  return out.str();
}

py::array_t<double, py::array::c_style> asShape(const py::handle& obj, const std::string& what,
                                                const std::vector<py::ssize_t>& shape) {
  auto a = asDoubleArray(obj, what);
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t i = 0; ok && i < shape.size(); ++i) {
    ok = shape[i] < 0 || a.shape(static_cast<py::ssize_t>(i)) == shape[i];
  }
  if (!ok) {
    std::ostringstream want;
    want << "(";
    for (std::size_t i = 0; i < shape.size(); ++i) {
      want << (i ? ", " : "");
      if (shape[i] < 0) {
        want << "N";
      } else {
        want << shape[i];
      }
    }
    want << (shape.size() == 1 ? ",)" : ")");
    throw py::value_error(what + ": expected shape " + want.str() + ", got " + shapeString(a));
  }
  return a;
}

Eigen::Quaterniond toQuaternion(const py::handle& obj, const std::string& what) {
  const auto a = asShape(obj, what + " (w, x, y, z)", {4});
  const double* p = a.data();
  return Eigen::Quaterniond(p[0], p[1], p[2], p[3]);
}

py::array_t<double> quaternionArray(const Eigen::Quaterniond& q) {
  py::array_t<double> out(4);
  double* p = out.mutable_data();
  p[0] = q.w();
  p[1] = q.x();
  p[2] = q.y();
  p[3] = q.z();
  return out;
}

py::array_t<double> newArray(const std::vector<py::ssize_t>& shape) { return py::array_t<double>(shape); }

std::vector<double> toTimes(const py::handle& obj, const std::string& what) {
  const auto a = asShape(obj, what, {-1});
  return std::vector<double>(a.data(), a.data() + a.size());
}

}  // namespace liedyn::python

PYBIND11_MODULE(_liedyn, m) {
  namespace py = pybind11;
  m.doc() =
      "liedyn: Lie-group integration of rigid bodies and quadcopters (the compiled core).\n\n"
      "Import the package `liedyn`, not this module. Quaternions are (w, x, y, z);\n"
      "tangents are rotation first; perturbations are on the right (body frame),\n"
      "as in docs/conventions.md.";
  m.attr("__version__") = LIEDYN_VERSION_STRING;

  // liedyn::InvalidArgument is a ValueError, IntegrationError a RuntimeError:
  // Python subclasses, so `except ValueError` catches them and the message is
  // the C++ one. Other std::runtime_error (I/O) stay RuntimeError (pybind11).
  static py::exception<liedyn::InvalidArgument> invalid(m, "InvalidArgument", PyExc_ValueError);
  static py::exception<liedyn::IntegrationError> integration(m, "IntegrationError", PyExc_RuntimeError);
  invalid.attr("__doc__") =
      "Bad input (liedyn::InvalidArgument): a ValueError carrying the C++ message unchanged.";
  integration.attr("__doc__") =
      "A failed integration (liedyn::IntegrationError): a RuntimeError with the C++ message and\n"
      ".status ('non-finite state', 'step size underflow', ...).";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const liedyn::InvalidArgument& e) {
      invalid(e.what());
    } catch (const liedyn::IntegrationError& e) {
      py::object err = integration;
      py::object inst = err(e.what());
      inst.attr("status") = liedyn::toString(e.status());
      PyErr_SetObject(integration.ptr(), inst.ptr());
    }
  });

  liedyn::python::initLie(m);
  liedyn::python::initLieMany(m);
  liedyn::python::initIntegrate(m);
  liedyn::python::initIntegratePython(m);
  liedyn::python::initQuad(m);
  liedyn::python::initQuadSimulate(m);
  liedyn::python::initIdent(m);
#ifdef LIEDYN_PY_HAVE_COMPARE
  liedyn::python::initCompare(m);
#endif
}
