// python/src/common.hpp — what the binding translation units share: the
// NumPy conversions with clear errors, and one init function per unit.
//
// Conventions (docs/python.md, docs/conventions.md): quaternions cross the
// boundary as (w, x, y, z) — the order of Eigen::Quaternion's constructor —
// and tangents rotation first. Inputs are checked here for shape and dtype
// (ValueError for a shape, TypeError for a dtype); the library's own checks
// (liedyn::InvalidArgument) reach Python as ValueError with the C++ message.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace liedyn::python {

namespace py = pybind11;

/// A C-contiguous float64 view of obj (converted when obj is a list, or an
/// array of integers or floats). TypeError naming `what` for any other dtype
/// (complex, bool, object, strings): a silent conversion would hide a mistake.
py::array_t<double, py::array::c_style> asDoubleArray(const py::handle& obj, const std::string& what);

/// "(3,)", "(N, 4)", ...: the shape as NumPy prints it.
std::string shapeString(const py::array& a);

/// The array of shape `shape` (-1: any length), else ValueError naming
/// `what`, the expected and the actual shape.
py::array_t<double, py::array::c_style> asShape(const py::handle& obj, const std::string& what,
                                                const std::vector<py::ssize_t>& shape);

/// ValueError naming `what` and the first non-finite element (NaN or
/// +-inf) of a, with its row when a has more than one dimension; one pass
/// over the doubles (a few ns each: cheap next to any group operation).
void requireFinite(const py::array_t<double, py::array::c_style>& a, const std::string& what);

/// v, else ValueError "what = nan: expected a finite number".
double finiteScalar(double v, const std::string& what);

/// A tolerance argument: finite and >= 0, else ValueError naming `what`.
double checkedTolerance(double tol, const std::string& what);

/// A Python number as a double for a named field: TypeError naming `what`
/// and the type given when obj is not a real number (a string, None, a
/// complex), ValueError when it is not finite.
double fieldDouble(const py::handle& obj, const std::string& what);

/// A Python integer >= 0 for a named field (seeds): TypeError when obj is
/// not an integer, ValueError when it is negative or too large.
std::uint64_t fieldSeed(const py::handle& obj, const std::string& what);

/// A fixed-size Eigen matrix (row-major in the array, as NumPy prints it)
/// from obj, with the shape checked ((R,) for a vector). Values are not
/// checked: constructors that check them (SO3.from_matrix, SE3(R, t),
/// Wind, VehicleParams.validate) keep the C++ message.
template <int R, int C>
Eigen::Matrix<double, R, C> toMatrix(const py::handle& obj, const std::string& what) {
  const auto a = (C == 1) ? asShape(obj, what, {R}) : asShape(obj, what, {R, C});
  const double* p = a.data();
  Eigen::Matrix<double, R, C> M;
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) M(r, c) = p[r * C + c];
  }
  return M;
}

/// toMatrix with every element finite (ValueError naming `what` and the
/// element): for the inputs the library takes unchecked (tangents, points,
/// trajectory waypoints), where a NaN would otherwise come back as NaN.
template <int R, int C>
Eigen::Matrix<double, R, C> toFiniteMatrix(const py::handle& obj, const std::string& what) {
  const auto a = (C == 1) ? asShape(obj, what, {R}) : asShape(obj, what, {R, C});
  requireFinite(a, what);
  return toMatrix<R, C>(a, what);
}

/// The (w, x, y, z) of obj, shape (4,).
Eigen::Quaterniond toQuaternion(const py::handle& obj, const std::string& what);
/// (w, x, y, z) as a NumPy array of shape (4,).
py::array_t<double> quaternionArray(const Eigen::Quaterniond& q);

/// A new C-contiguous float64 array of that shape.
py::array_t<double> newArray(const std::vector<py::ssize_t>& shape);

/// A 1-D float64 array of a time grid, copied.
std::vector<double> toTimes(const py::handle& obj, const std::string& what);

void initLie(py::module_& m);
void initLieMany(py::module_& m);
void initIntegrate(py::module_& m);
void initIntegratePython(py::module_& m);
void initQuad(py::module_& m);
void initQuadSimulate(py::module_& m);
void initIdent(py::module_& m);
void initCompare(py::module_& m);  // only with liedyn_compare (LIEDYN_PY_HAVE_COMPARE)

}  // namespace liedyn::python
