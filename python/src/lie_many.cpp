// python/src/lie_many.cpp — the vectorised forms: one call over N rows of a
// NumPy array, the loop in C++ with the GIL released. Each row is exactly the
// scalar call (the same C++ function on the same doubles), so
// SO3.exp_many(w)[i] == SO3.exp(w[i]).quaternion() bit for bit
// (tests/test_lie.py). Rows that are user data (quaternions, matrices) get
// the checks of the scalar constructors, with the row named in the message.
#include <chrono>

#include "common.hpp"
#include "liedyn/lie/se3.hpp"
#include "liedyn/lie/so3.hpp"

namespace liedyn::python {
namespace {

using Vec3 = Eigen::Vector3d;

/// Rows of an (N, k...) array as checked by asShape.
py::ssize_t rows(const py::array& a) { return a.shape(0); }

void putQuaternion(double* out, const Eigen::Quaterniond& q) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}

/// Row i of an (N, 4) array of (w, x, y, z) as a checked rotation, the
/// row's index prefixed to the C++ message.
SO3d checkedRow(const double* q, py::ssize_t i, double tolerance, const char* what) {
  try {
    return SO3d::fromQuaternion(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), tolerance);
  } catch (const InvalidArgument& e) {
    detail::throwInvalid(what, ": row ", i, ": ", e.what());
  }
}

template <int R, int C>
Eigen::Matrix<double, R, C> matrixAt(const double* p) {
  Eigen::Matrix<double, R, C> M;
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) M(r, c) = p[r * C + c];
  }
  return M;
}
template <typename Derived>
void putMatrix(double* out, const Eigen::MatrixBase<Derived>& M) {
  for (int r = 0; r < M.rows(); ++r) {
    for (int c = 0; c < M.cols(); ++c) out[r * M.cols() + c] = M(r, c);
  }
}

/// The loop of exp_many, shared by it and by the benchmark baseline.
void expLoop(const double* w, double* q, py::ssize_t n) {
  for (py::ssize_t i = 0; i < n; ++i) {
    putQuaternion(q + 4 * i, SO3d::exp(Vec3(w[3 * i], w[3 * i + 1], w[3 * i + 2])).quaternion());
  }
}

/// The shape (N, tail...) and the number of doubles of one row.
std::vector<py::ssize_t> withRows(py::ssize_t n, const std::vector<py::ssize_t>& tail) {
  std::vector<py::ssize_t> shape{n};
  shape.insert(shape.end(), tail.begin(), tail.end());
  return shape;
}
py::ssize_t rowSize(const std::vector<py::ssize_t>& tail) {
  py::ssize_t k = 1;
  for (const py::ssize_t d : tail) k *= d;
  return k;
}

/// Rows of tangents or points ((N, 3), (N, 6)), which the library takes
/// unchecked: NaN/inf rejected here, the row named. Quaternion and matrix
/// rows ((N, 4), (N, 3, 3), (N, 4, 4)) get the C++ constructors' checks
/// instead (checkedRow, fromMatrix: the C++ message with the row).
bool tangentRows(const std::vector<py::ssize_t>& tail) { return tail.size() == 1 && tail[0] != 4; }

/// out[i] = f(in[i], i) for the N rows of in (shape (N, in_tail...)) into a
/// new array (N, out_tail...), the loop without the GIL.
template <typename F>
py::array_t<double> mapRows(const py::handle& in_obj, const std::string& what,
                            const std::vector<py::ssize_t>& in_tail, const std::vector<py::ssize_t>& out_tail,
                            F f) {
  const auto in = asShape(in_obj, what, withRows(-1, in_tail));
  if (tangentRows(in_tail)) requireFinite(in, what);
  const py::ssize_t n = rows(in), k_in = rowSize(in_tail), k_out = rowSize(out_tail);
  auto out = newArray(withRows(n, out_tail));
  const double* p = in.data();
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) f(p + k_in * i, o + k_out * i, i);
  }
  return out;
}

/// out[i] = f(a[i], b[i], i) for two arrays of N rows each.
template <typename F>
py::array_t<double> mapRows2(const py::handle& a_obj, const std::string& what_a,
                             const std::vector<py::ssize_t>& a_tail, const py::handle& b_obj,
                             const std::string& what_b, const std::vector<py::ssize_t>& b_tail,
                             const std::vector<py::ssize_t>& out_tail, F f) {
  const auto a = asShape(a_obj, what_a, withRows(-1, a_tail));
  const py::ssize_t n = rows(a);
  if (tangentRows(a_tail)) requireFinite(a, what_a);
  const auto b = asShape(b_obj, what_b, withRows(n, b_tail));
  if (tangentRows(b_tail)) requireFinite(b, what_b);
  const py::ssize_t ka = rowSize(a_tail), kb = rowSize(b_tail), ko = rowSize(out_tail);
  auto out = newArray(withRows(n, out_tail));
  const double *pa = a.data(), *pb = b.data();
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) f(pa + ka * i, pb + kb * i, o + ko * i, i);
  }
  return out;
}

Vec3 vec3At(const double* p) { return Vec3(p[0], p[1], p[2]); }

}  // namespace

void initLieMany(py::module_& m) {
  auto so3 = py::reinterpret_borrow<py::class_<SO3d>>(m.attr("SO3"));
  so3.def_static(
         "exp_many",
         [](const py::handle& w) {
           const auto in = asShape(w, "SO3.exp_many: w", {-1, 3});
           requireFinite(in, "SO3.exp_many: w");
           auto q = newArray({rows(in), 4});
           double* out = q.mutable_data();
           {
             py::gil_scoped_release release;
             expLoop(in.data(), out, rows(in));
           }
           return q;
         },
         py::arg("w"), "exp of each row of w (N, 3): quaternions (N, 4) as (w, x, y, z).")
      .def_static(
          "log_many",
          [](const py::handle& q, double tol) {
            checkedTolerance(tol, "SO3.log_many: tolerance");
            return mapRows(q, "SO3.log_many: q", {4}, {3}, [tol](const double* in, double* out, py::ssize_t i) {
              putMatrix(out, checkedRow(in, i, tol, "SO3.log_many").log());
            });
          },
          py::arg("q"), py::arg("tolerance") = kRotationTolerance,
          "log of each unit quaternion row (N, 4) (w, x, y, z), checked as from_quaternion: (N, 3).")
      .def_static(
          "matrix_many",
          [](const py::handle& q, double tol) {
            checkedTolerance(tol, "SO3.matrix_many: tolerance");
            return mapRows(q, "SO3.matrix_many: q", {4}, {3, 3}, [tol](const double* in, double* out, py::ssize_t i) {
              putMatrix(out, checkedRow(in, i, tol, "SO3.matrix_many").matrix());
            });
          },
          py::arg("q"), py::arg("tolerance") = kRotationTolerance,
          "Rotation matrices (N, 3, 3) of unit quaternions (N, 4) (w, x, y, z).")
      .def_static(
          "from_matrix_many",
          [](const py::handle& R, double tol) {
            checkedTolerance(tol, "SO3.from_matrix_many: tolerance");
            return mapRows(R, "SO3.from_matrix_many: R", {3, 3}, {4},
                           [tol](const double* in, double* out, py::ssize_t i) {
                             try {
                               putQuaternion(out, SO3d::fromMatrix(matrixAt<3, 3>(in), tol).quaternion());
                             } catch (const InvalidArgument& e) {
                               detail::throwInvalid("SO3.from_matrix_many: row ", i, ": ", e.what());
                             }
                           });
          },
          py::arg("R"), py::arg("tolerance") = kRotationTolerance,
          "Quaternions (N, 4) (w, x, y, z) of rotation matrices (N, 3, 3), checked as from_matrix.")
      .def_static(
          "act_many",
          [](const py::handle& q, const py::handle& v) {
            if (py::isinstance<SO3d>(q)) {  // one rotation for every row
              const SO3d R = q.cast<SO3d>();
              return mapRows(v, "SO3.act_many: v", {3}, {3}, [R](const double* in, double* out, py::ssize_t) {
                putMatrix(out, R.act(vec3At(in)));
              });
            }
            return mapRows2(v, "SO3.act_many: v", {3}, q, "SO3.act_many: q", {4}, {3},
                            [](const double* x, const double* qi, double* out, py::ssize_t i) {
                              putMatrix(out, checkedRow(qi, i, kRotationTolerance, "SO3.act_many").act(vec3At(x)));
                            });
          },
          py::arg("q"), py::arg("v"),
          "R_i v_i for quaternion rows q (N, 4) (or one SO3 for every row) and vectors v (N, 3).")
      .def_static(
          "compose_many",
          [](const py::handle& a, const py::handle& b) {
            return mapRows2(a, "SO3.compose_many: a", {4}, b, "SO3.compose_many: b", {4}, {4},
                            [](const double* x, const double* y, double* out, py::ssize_t i) {
                              const SO3d A = checkedRow(x, i, kRotationTolerance, "SO3.compose_many: a");
                              const SO3d B = checkedRow(y, i, kRotationTolerance, "SO3.compose_many: b");
                              putQuaternion(out, A.compose(B).quaternion());
                            });
          },
          py::arg("a"), py::arg("b"), "a_i * b_i for quaternion rows (N, 4): (N, 4).")
      .def_static(
          "rplus_many",
          [](const py::handle& q, const py::handle& d) {
            return mapRows2(q, "SO3.rplus_many: q", {4}, d, "SO3.rplus_many: d", {3}, {4},
                            [](const double* x, const double* y, double* out, py::ssize_t i) {
                              const SO3d R = checkedRow(x, i, kRotationTolerance, "SO3.rplus_many");
                              putQuaternion(out, R.rplus(vec3At(y)).quaternion());
                            });
          },
          py::arg("q"), py::arg("d"), "q_i exp(d_i) for quaternion rows (N, 4) and tangents (N, 3).")
      .def_static(
          "rminus_many",
          [](const py::handle& y, const py::handle& x) {
            return mapRows2(y, "SO3.rminus_many: y", {4}, x, "SO3.rminus_many: x", {4}, {3},
                            [](const double* a, const double* b, double* out, py::ssize_t i) {
                              const SO3d Y = checkedRow(a, i, kRotationTolerance, "SO3.rminus_many: y");
                              const SO3d X = checkedRow(b, i, kRotationTolerance, "SO3.rminus_many: x");
                              putMatrix(out, Y.rminus(X));
                            });
          },
          py::arg("y"), py::arg("x"), "log(x_i^-1 y_i) for quaternion rows (N, 4): (N, 3).")
      .def_static(
          "right_jacobian_many",
          [](const py::handle& w) {
            return mapRows(w, "SO3.right_jacobian_many: w", {3}, {3, 3}, [](const double* in, double* out, py::ssize_t) {
              putMatrix(out, SO3d::rightJacobian(vec3At(in)));
            });
          },
          py::arg("w"), "Jr of each row of w (N, 3): (N, 3, 3).");

  auto se3 = py::reinterpret_borrow<py::class_<SE3d>>(m.attr("SE3"));
  se3.def_static(
         "exp_many",
         [](const py::handle& u) {
           return mapRows(u, "SE3.exp_many: u", {6}, {4, 4}, [](const double* in, double* out, py::ssize_t) {
             putMatrix(out, SE3d::exp(matrixAt<6, 1>(in)).matrix());
           });
         },
         py::arg("u"), "exp of each row of u (N, 6) (rotation first): homogeneous matrices (N, 4, 4).")
      .def_static(
          "log_many",
          [](const py::handle& T, double tol) {
            checkedTolerance(tol, "SE3.log_many: tolerance");
            return mapRows(T, "SE3.log_many: T", {4, 4}, {6}, [tol](const double* in, double* out, py::ssize_t i) {
              try {
                putMatrix(out, SE3d::fromMatrix(matrixAt<4, 4>(in), tol).log());
              } catch (const InvalidArgument& e) {
                detail::throwInvalid("SE3.log_many: row ", i, ": ", e.what());
              }
            });
          },
          py::arg("T"), py::arg("tolerance") = kRotationTolerance,
          "log of each homogeneous matrix (N, 4, 4), checked as from_matrix: (N, 6).");

  // The benchmark baseline (python/bench/bench_python.py): the exp_many loop
  // timed inside C++, on an array already in memory; returns seconds.
  m.def(
      "_bench_exp_loop",
      [](const py::handle& w_obj, int repeats) {
        const auto w = asShape(w_obj, "_bench_exp_loop: w", {-1, 3});
        const py::ssize_t n = rows(w);
        std::vector<double> q(static_cast<std::size_t>(4 * n));
        py::gil_scoped_release release;
        double best = 1e300;
        for (int r = 0; r < repeats; ++r) {
          const auto t0 = std::chrono::steady_clock::now();
          expLoop(w.data(), q.data(), n);
          const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          best = std::min(best, s);
        }
        return best;
      },
      py::arg("w"), py::arg("repeats") = 5,
      "Benchmark helper: the best of `repeats` timings [s] of the C++ loop of SO3.exp_many over w.");
}

}  // namespace liedyn::python
