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

}  // namespace

void initLieMany(py::module_& m) {
  auto so3 = py::reinterpret_borrow<py::class_<SO3d>>(m.attr("SO3"));
  so3.def_static(
         "exp_many",
         [](const py::handle& w_obj) {
           const auto w = asShape(w_obj, "SO3.exp_many: w", {-1, 3});
           const py::ssize_t n = rows(w);
           auto q = newArray({n, 4});
           const double* in = w.data();
           double* out = q.mutable_data();
           {
             py::gil_scoped_release release;
             expLoop(in, out, n);
           }
           return q;
         },
         py::arg("w"), "exp of each row of w (N, 3): quaternions (N, 4) as (w, x, y, z).")
      .def_static(
          "log_many",
          [](const py::handle& q_obj, double tolerance) {
            const auto q = asShape(q_obj, "SO3.log_many: q", {-1, 4});
            const py::ssize_t n = rows(q);
            auto w = newArray({n, 3});
            const double* in = q.data();
            double* out = w.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                putMatrix(out + 3 * i, checkedRow(in + 4 * i, i, tolerance, "SO3.log_many").log());
              }
            }
            return w;
          },
          py::arg("q"), py::arg("tolerance") = kRotationTolerance,
          "log of each unit quaternion row (N, 4) (w, x, y, z), checked as from_quaternion: (N, 3).")
      .def_static(
          "matrix_many",
          [](const py::handle& q_obj, double tolerance) {
            const auto q = asShape(q_obj, "SO3.matrix_many: q", {-1, 4});
            const py::ssize_t n = rows(q);
            auto R = newArray({n, 3, 3});
            const double* in = q.data();
            double* out = R.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                putMatrix(out + 9 * i, checkedRow(in + 4 * i, i, tolerance, "SO3.matrix_many").matrix());
              }
            }
            return R;
          },
          py::arg("q"), py::arg("tolerance") = kRotationTolerance,
          "Rotation matrices (N, 3, 3) of unit quaternions (N, 4) (w, x, y, z).")
      .def_static(
          "from_matrix_many",
          [](const py::handle& R_obj, double tolerance) {
            const auto R = asShape(R_obj, "SO3.from_matrix_many: R", {-1, 3, 3});
            const py::ssize_t n = rows(R);
            auto q = newArray({n, 4});
            const double* in = R.data();
            double* out = q.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                try {
                  putQuaternion(out + 4 * i, SO3d::fromMatrix(matrixAt<3, 3>(in + 9 * i), tolerance).quaternion());
                } catch (const InvalidArgument& e) {
                  detail::throwInvalid("SO3.from_matrix_many: row ", i, ": ", e.what());
                }
              }
            }
            return q;
          },
          py::arg("R"), py::arg("tolerance") = kRotationTolerance,
          "Quaternions (N, 4) (w, x, y, z) of rotation matrices (N, 3, 3), checked as from_matrix.")
      .def_static(
          "act_many",
          [](const py::handle& q_obj, const py::handle& v_obj) {
            const auto v = asShape(v_obj, "SO3.act_many: v", {-1, 3});
            const py::ssize_t n = rows(v);
            const bool one = py::isinstance<SO3d>(q_obj);
            const SO3d single = one ? q_obj.cast<SO3d>() : SO3d();
            py::array_t<double, py::array::c_style> q;
            if (!one) {
              q = asShape(q_obj, "SO3.act_many: q", {n, 4});
            }
            auto out_arr = newArray({n, 3});
            const double* vin = v.data();
            const double* qin = one ? nullptr : q.data();
            double* out = out_arr.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                const SO3d R = one ? single : checkedRow(qin + 4 * i, i, kRotationTolerance, "SO3.act_many");
                putMatrix(out + 3 * i, R.act(Vec3(vin[3 * i], vin[3 * i + 1], vin[3 * i + 2])));
              }
            }
            return out_arr;
          },
          py::arg("q"), py::arg("v"),
          "R_i v_i for quaternion rows q (N, 4) (or one SO3 for every row) and vectors v (N, 3).")
      .def_static(
          "compose_many",
          [](const py::handle& a_obj, const py::handle& b_obj) {
            const auto a = asShape(a_obj, "SO3.compose_many: a", {-1, 4});
            const py::ssize_t n = rows(a);
            const auto b = asShape(b_obj, "SO3.compose_many: b", {n, 4});
            auto out_arr = newArray({n, 4});
            const double *ain = a.data(), *bin = b.data();
            double* out = out_arr.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                const SO3d A = checkedRow(ain + 4 * i, i, kRotationTolerance, "SO3.compose_many: a");
                const SO3d B = checkedRow(bin + 4 * i, i, kRotationTolerance, "SO3.compose_many: b");
                putQuaternion(out + 4 * i, A.compose(B).quaternion());
              }
            }
            return out_arr;
          },
          py::arg("a"), py::arg("b"), "a_i * b_i for quaternion rows (N, 4): (N, 4).")
      .def_static(
          "rplus_many",
          [](const py::handle& q_obj, const py::handle& d_obj) {
            const auto q = asShape(q_obj, "SO3.rplus_many: q", {-1, 4});
            const py::ssize_t n = rows(q);
            const auto d = asShape(d_obj, "SO3.rplus_many: d", {n, 3});
            auto out_arr = newArray({n, 4});
            const double *qin = q.data(), *din = d.data();
            double* out = out_arr.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                const SO3d R = checkedRow(qin + 4 * i, i, kRotationTolerance, "SO3.rplus_many");
                putQuaternion(out + 4 * i, R.rplus(Vec3(din[3 * i], din[3 * i + 1], din[3 * i + 2])).quaternion());
              }
            }
            return out_arr;
          },
          py::arg("q"), py::arg("d"), "q_i exp(d_i) for quaternion rows (N, 4) and tangents (N, 3).")
      .def_static(
          "rminus_many",
          [](const py::handle& y_obj, const py::handle& x_obj) {
            const auto y = asShape(y_obj, "SO3.rminus_many: y", {-1, 4});
            const py::ssize_t n = rows(y);
            const auto x = asShape(x_obj, "SO3.rminus_many: x", {n, 4});
            auto out_arr = newArray({n, 3});
            const double *yin = y.data(), *xin = x.data();
            double* out = out_arr.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                const SO3d Y = checkedRow(yin + 4 * i, i, kRotationTolerance, "SO3.rminus_many: y");
                const SO3d X = checkedRow(xin + 4 * i, i, kRotationTolerance, "SO3.rminus_many: x");
                putMatrix(out + 3 * i, Y.rminus(X));
              }
            }
            return out_arr;
          },
          py::arg("y"), py::arg("x"), "log(x_i^-1 y_i) for quaternion rows (N, 4): (N, 3).")
      .def_static(
          "right_jacobian_many",
          [](const py::handle& w_obj) {
            const auto w = asShape(w_obj, "SO3.right_jacobian_many: w", {-1, 3});
            const py::ssize_t n = rows(w);
            auto J = newArray({n, 3, 3});
            const double* in = w.data();
            double* out = J.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                putMatrix(out + 9 * i, SO3d::rightJacobian(Vec3(in[3 * i], in[3 * i + 1], in[3 * i + 2])));
              }
            }
            return J;
          },
          py::arg("w"), "Jr of each row of w (N, 3): (N, 3, 3).");

  auto se3 = py::reinterpret_borrow<py::class_<SE3d>>(m.attr("SE3"));
  se3.def_static(
         "exp_many",
         [](const py::handle& u_obj) {
           const auto u = asShape(u_obj, "SE3.exp_many: u", {-1, 6});
           const py::ssize_t n = rows(u);
           auto T = newArray({n, 4, 4});
           const double* in = u.data();
           double* out = T.mutable_data();
           {
             py::gil_scoped_release release;
             for (py::ssize_t i = 0; i < n; ++i) putMatrix(out + 16 * i, SE3d::exp(matrixAt<6, 1>(in + 6 * i)).matrix());
           }
           return T;
         },
         py::arg("u"), "exp of each row of u (N, 6) (rotation first): homogeneous matrices (N, 4, 4).")
      .def_static(
          "log_many",
          [](const py::handle& T_obj, double tolerance) {
            const auto T = asShape(T_obj, "SE3.log_many: T", {-1, 4, 4});
            const py::ssize_t n = rows(T);
            auto u = newArray({n, 6});
            const double* in = T.data();
            double* out = u.mutable_data();
            {
              py::gil_scoped_release release;
              for (py::ssize_t i = 0; i < n; ++i) {
                try {
                  putMatrix(out + 6 * i, SE3d::fromMatrix(matrixAt<4, 4>(in + 16 * i), tolerance).log());
                } catch (const InvalidArgument& e) {
                  detail::throwInvalid("SE3.log_many: row ", i, ": ", e.what());
                }
              }
            }
            return u;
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
