// python/src/lie.cpp — SO3, SE3 and SO3xR3 (liedyn/lie/) as Python classes.
//
// Every method calls the C++ one of the same name; optional Jacobians
// (docs/conventions.md, "Jacobians": J_out_in, right convention) are returned
// as a tuple after the value when asked for: `R, J = SO3.exp(w, jacobian=True)`.
#include <random>
#include <sstream>

#include "common.hpp"
#include "liedyn/core/error.hpp"
#include "liedyn/lie/se3.hpp"
#include "liedyn/lie/so3.hpp"
#include "liedyn/lie/so3xr3.hpp"

namespace liedyn::python {
namespace {

template <typename G>
std::string repr(const G& X) {
  std::ostringstream out;
  out.precision(17);
  out << X;
  return out.str();
}

/// The tangent of G from obj, shape (DoF,).
template <typename G>
typename G::Tangent tangent(const py::handle& obj, const char* what) {
  return toFiniteMatrix<G::DoF, 1>(obj, what);
}

/// What the three groups share: the group law, exp/log, Jacobians, plus and minus.
template <typename G, typename Class>
void bindGroupCommon(Class& c, const char* name) {
  using Tangent = typename G::Tangent;
  using Jacobian = typename G::Jacobian;
  const std::string n = name;
  c.def(py::init<>(), "The identity.")
      .def_static("identity", &G::identity, "The identity element.")
      .def_static(
          "exp",
          [n](const py::handle& u, bool jacobian) -> py::object {
            const Tangent t = tangent<G>(u, (n + ".exp: u").c_str());
            if (!jacobian) return py::cast(G::exp(t));
            Jacobian J;
            const G X = G::exp(t, &J);
            return py::make_tuple(X, J);
          },
          py::arg("u"), py::arg("jacobian") = false,
          "exp(u): the element exp(hat(u)), u a tangent of shape (DoF,) (rotation first).\n"
          "jacobian=True returns (X, J_X_u) with J_X_u = Jr(u), the right Jacobian.")
      .def(
          "log",
          [](const G& X, bool jacobian) -> py::object {
            if (!jacobian) return py::cast(Tangent(X.log()));
            Jacobian J;
            const Tangent u = X.log(&J);
            return py::make_tuple(u, J);
          },
          py::arg("jacobian") = false,
          "log(): the tangent u with exp(u) = self (rotation angle <= pi).\n"
          "jacobian=True returns (u, J_u_X) with J_u_X = Jr^-1(u).")
      .def(
          "compose",
          [](const G& a, const G& b, bool jacobians) -> py::object {
            if (!jacobians) return py::cast(a.compose(b));
            Jacobian Ja, Jb;
            const G ab = a.compose(b, &Ja, &Jb);
            return py::make_tuple(ab, Ja, Jb);
          },
          py::arg("other"), py::arg("jacobians") = false,
          "compose(b): self * b. jacobians=True returns (ab, J_ab_a, J_ab_b).")
      .def("__mul__", [](const G& a, const G& b) { return a.compose(b); }, py::is_operator())
      .def(
          "inverse",
          [](const G& X, bool jacobian) -> py::object {
            if (!jacobian) return py::cast(X.inverse());
            Jacobian J;
            const G inv = X.inverse(&J);
            return py::make_tuple(inv, J);
          },
          py::arg("jacobian") = false, "The inverse; jacobian=True returns (inv, J_inv_X = -Ad(X)).")
      .def("adjoint", &G::Adj, "Ad(X), the adjoint matrix (DoF x DoF).")
      .def_static("ad", [n](const py::handle& u) { return Jacobian(G::ad(tangent<G>(u, (n + ".ad: u").c_str()))); },
                  py::arg("u"), "ad(u): the adjoint of the algebra, ad(u) v = [u, v].")
      .def_static(
          "bracket",
          [n](const py::handle& u, const py::handle& v) {
            return Tangent(G::bracket(tangent<G>(u, (n + ".bracket: u").c_str()),
                                      tangent<G>(v, (n + ".bracket: v").c_str())));
          },
          py::arg("u"), py::arg("v"), "The Lie bracket [u, v].")
      .def_static("right_jacobian",
                  [n](const py::handle& u) { return Jacobian(G::rightJacobian(tangent<G>(u, (n + ".right_jacobian: u").c_str()))); },
                  py::arg("u"), "Jr(u): exp(u + d) ~ exp(u) exp(Jr(u) d).")
      .def_static("left_jacobian",
                  [n](const py::handle& u) { return Jacobian(G::leftJacobian(tangent<G>(u, (n + ".left_jacobian: u").c_str()))); },
                  py::arg("u"), "Jl(u): exp(u + d) ~ exp(Jl(u) d) exp(u).")
      .def_static("right_jacobian_inverse",
                  [n](const py::handle& u) {
                    return Jacobian(G::rightJacobianInverse(tangent<G>(u, (n + ".right_jacobian_inverse: u").c_str())));
                  },
                  py::arg("u"),
                  "Jr(u)^-1; ValueError within 1.5e-8 (relative) of |phi| = 2 pi k, where Jr is singular.")
      .def_static("left_jacobian_inverse",
                  [n](const py::handle& u) {
                    return Jacobian(G::leftJacobianInverse(tangent<G>(u, (n + ".left_jacobian_inverse: u").c_str())));
                  },
                  py::arg("u"), "Jl(u)^-1 (checked as right_jacobian_inverse).")
      .def("plus", [n](const G& X, const py::handle& d) { return X.rplus(tangent<G>(d, (n + ".plus: d").c_str())); },
           py::arg("d"), "plus(d) = rplus(d) = self * exp(d).")
      .def("lplus", [n](const G& X, const py::handle& d) { return X.lplus(tangent<G>(d, (n + ".lplus: d").c_str())); },
           py::arg("d"), "Left plus: exp(d) * self.")
      .def("minus", [](const G& Y, const G& X) { return Tangent(Y.rminus(X)); }, py::arg("x"),
           "minus(x) = rminus(x) = log(x^-1 self).")
      .def("lminus", [](const G& Y, const G& X) { return Tangent(Y.lminus(X)); }, py::arg("x"),
           "Left minus: log(self x^-1).")
      .def("is_approx", [n](const G& a, const G& b, double tol) { return a.isApprox(b, checkedTolerance(tol, n + ".is_approx: tol")); }, py::arg("other"), py::arg("tol") = 1e-12,
           "The same element within tol (q and -q are one rotation).")
      .def("__repr__", &repr<G>);
  if constexpr (!std::is_same_v<G, SO3d>) {  // SO3's own, with Jacobians, are in initLie
    c.def("rplus", [n](const G& X, const py::handle& d) { return X.rplus(tangent<G>(d, (n + ".rplus: d").c_str())); },
          py::arg("d"), "Right plus: self * exp(d) (body perturbation, the default).")
        .def("rminus", [](const G& Y, const G& X) { return Tangent(Y.rminus(X)); }, py::arg("x"),
             "Right minus: log(x^-1 self), so x.rplus(self.rminus(x)) == self.");
  }
}

/// Pickling and copying: the stored parameters, checked as
/// SO3.from_quaternion checks them (finite, | |q| - 1 | <= ROTATION_TOLERANCE:
/// a corrupted or hand-made pickle is a ValueError, not a non-rotation), then
/// restored as stored (exact bits: the checked constructor would renormalise).
template <typename G>
G fromParameters(const Eigen::Quaterniond& q, const Eigen::Vector3d& t, const char* what) {
  try {
    (void)SO3d::fromQuaternion(q, kRotationTolerance);
  } catch (const InvalidArgument& e) {
    detail::throwInvalid(what, ": ", e.what());
  }
  if constexpr (std::is_same_v<G, SO3d>) {
    (void)t;
    return SO3d::fromQuaternionUnchecked(q);
  } else {
    return G::fromRotationTranslationUnchecked(SO3d::fromQuaternionUnchecked(q), t);
  }
}

/// SE3 and SO3xR3 from a quaternion, an axis-angle or ZYX angles plus a
/// translation: the rotation by SO3's own checked constructor (the same
/// checks and ValueError messages), then the translation (checked finite).
template <typename G, typename Class>
void bindRotationTranslationConstructors(Class& c, const char* name, const char* t_name) {
  const std::string n = name;
  const std::string tn = t_name;
  c.def_static(
       "from_quaternion",
       [n, tn](const py::handle& q, const py::handle& t, double tol) {
         const SO3d R = SO3d::fromQuaternion(toQuaternion(q, (n + ".from_quaternion: q").c_str()), checkedTolerance(tol, n + ".from_quaternion: tolerance"));
         return G(R, toMatrix<3, 1>(t, (n + ".from_quaternion: " + tn).c_str()));
       },
       py::arg("q"), py::arg(t_name), py::arg("tolerance") = kRotationTolerance,
       "From a unit quaternion (w, x, y, z) (docs/conventions.md) and a translation (3,);\n"
       "ValueError unless finite and | |q| - 1 | <= tolerance (SO3.from_quaternion's checks).")
      .def_static(
          "from_axis_angle",
          [n, tn](const py::handle& axis, double angle, const py::handle& t) {
            const SO3d R = SO3d::fromAxisAngle(toMatrix<3, 1>(axis, (n + ".from_axis_angle: axis").c_str()), angle);
            return G(R, toMatrix<3, 1>(t, (n + ".from_axis_angle: " + tn).c_str()));
          },
          py::arg("axis"), py::arg("angle"), py::arg(t_name),
          "From an axis (any nonzero length), an angle [rad] and a translation (3,).")
      .def_static(
          "from_yaw_pitch_roll",
          [n, tn](double yaw, double pitch, double roll, const py::handle& t) {
            const SO3d R = SO3d::fromYawPitchRoll(yaw, pitch, roll);
            return G(R, toMatrix<3, 1>(t, (n + ".from_yaw_pitch_roll: " + tn).c_str()));
          },
          py::arg("yaw"), py::arg("pitch"), py::arg("roll"), py::arg(t_name),
          "R = Rz(yaw) Ry(pitch) Rx(roll) (ZYX, seed 000 eq 5.16) and a translation (3,).");
}

}  // namespace

void initLie(py::module_& m) {
  m.attr("ROTATION_TOLERANCE") = kRotationTolerance;

  // ------------------------------------------------------------------ SO3
  py::class_<SO3d> so3(m, "SO3",
                       "A rotation R_EB in SO(3), stored as a unit quaternion.\n\n"
                       "Quaternions are given and returned as (w, x, y, z) (Hamilton, w = cos(theta/2));\n"
                       "the tangent is the body rotation vector, X.rplus(w) = X exp(w) (docs/conventions.md).\n"
                       "Constructors from data check their input (ValueError with the C++ message).");
  bindGroupCommon<SO3d>(so3, "SO3");
  so3.def_static("from_matrix",
                 [](const py::handle& R, double tol) {
                   return SO3d::fromMatrix(toMatrix<3, 3>(R, "SO3.from_matrix: R"), checkedTolerance(tol, "SO3.from_matrix: tolerance"));
                 },
                 py::arg("R"), py::arg("tolerance") = kRotationTolerance,
                 "From a rotation matrix (3, 3); ValueError unless finite, max|R^T R - I| <= tolerance, det > 0.")
      .def_static("from_quaternion",
                  [](const py::handle& q, double tol) {
                    return SO3d::fromQuaternion(toQuaternion(q, "SO3.from_quaternion: q"), checkedTolerance(tol, "SO3.from_quaternion: tolerance"));
                  },
                  py::arg("q"), py::arg("tolerance") = kRotationTolerance,
                  "From a unit quaternion (w, x, y, z); ValueError unless finite and | |q| - 1 | <= tolerance.")
      .def_static("from_quaternion_normalizing",
                  [](const py::handle& q) {
                    return SO3d::fromQuaternionNormalizing(toQuaternion(q, "SO3.from_quaternion_normalizing: q"));
                  },
                  py::arg("q"), "From any finite nonzero quaternion (w, x, y, z), divided by its norm.")
      .def_static("from_axis_angle",
                  [](const py::handle& axis, double angle) {
                    return SO3d::fromAxisAngle(toMatrix<3, 1>(axis, "SO3.from_axis_angle: axis"), angle);
                  },
                  py::arg("axis"), py::arg("angle"), "From an axis (any nonzero length) and an angle [rad].")
      .def_static("from_yaw_pitch_roll", &SO3d::fromYawPitchRoll, py::arg("yaw"), py::arg("pitch"),
                  py::arg("roll"), "R = Rz(yaw) Ry(pitch) Rx(roll) (ZYX, seed 000 eq 5.16).")
      .def_static(
          "sample_uniform",
          [](std::uint64_t seed) {
            std::mt19937_64 rng(seed);
            return SO3d::sampleUniform(rng);
          },
          py::arg("seed"), "A uniformly distributed rotation (Shoemake), from std::mt19937_64(seed).")
      .def_static("hat", [](const py::handle& w) { return Eigen::Matrix3d(SO3d::hat(toFiniteMatrix<3, 1>(w, "SO3.hat: w"))); },
                  py::arg("w"), "hat(w): the skew matrix with hat(w) v = w x v.")
      .def_static("vee", [](const py::handle& W) { return Eigen::Vector3d(SO3d::vee(toFiniteMatrix<3, 3>(W, "SO3.vee: W"))); },
                  py::arg("W"), "vee(W): the vector of the skew part of W (inverse of hat).")
      .def("matrix", &SO3d::matrix, "The rotation matrix R_EB (3, 3).")
      .def("quaternion", [](const SO3d& R) { return quaternionArray(R.quaternion()); },
           "The unit quaternion as (w, x, y, z).")
      .def("to_axis_angle",
           [](const SO3d& R) {
             const AxisAngle<double> a = R.toAxisAngle();
             return py::make_tuple(Eigen::Vector3d(a.axis), a.angle);
           },
           "(axis, angle) with angle in [0, pi].")
      .def("to_yaw_pitch_roll",
           [](const SO3d& R) {
             const YawPitchRoll<double> a = R.toYawPitchRoll();
             return py::make_tuple(a.yaw, a.pitch, a.roll);
           },
           "(yaw, pitch, roll) of the ZYX sequence; roll = 0 at gimbal lock.")
      .def(
          "act",
          [](const SO3d& R, const py::handle& v, bool jacobians) -> py::object {
            const Eigen::Vector3d x = toFiniteMatrix<3, 1>(v, "SO3.act: v");
            if (!jacobians) return py::cast(Eigen::Vector3d(R.act(x)));
            Eigen::Matrix3d JR, Jv;
            const Eigen::Vector3d out = R.act(x, &JR, &Jv);
            return py::make_tuple(out, JR, Jv);
          },
          py::arg("v"), py::arg("jacobians") = false,
          "R v. jacobians=True returns (R v, J_Rv_R = -R hat(v), J_Rv_v = R).")
      .def("__matmul__", [](const SO3d& R, const py::handle& v) {
        return Eigen::Vector3d(R.act(toFiniteMatrix<3, 1>(v, "SO3 @ v")));
      })
      .def(
          "rplus",
          [](const SO3d& X, const py::handle& d, bool jacobians) -> py::object {
            const Eigen::Vector3d t = toMatrix<3, 1>(d, "SO3.rplus: d");
            if (!jacobians) return py::cast(X.rplus(t));
            Eigen::Matrix3d Jx, Jd;
            const SO3d out = X.rplus(t, &Jx, &Jd);
            return py::make_tuple(out, Jx, Jd);
          },
          py::arg("d"), py::arg("jacobians") = false,
          "self * exp(d) (seed 001 eq 63). jacobians=True returns (out, J_out_self, J_out_d = Jr(d)).")
      .def(
          "rminus",
          [](const SO3d& Y, const SO3d& X, bool jacobians) -> py::object {
            if (!jacobians) return py::cast(Eigen::Vector3d(Y.rminus(X)));
            Eigen::Matrix3d Jy, Jx;
            const Eigen::Vector3d out = Y.rminus(X, &Jy, &Jx);
            return py::make_tuple(out, Jy, Jx);
          },
          py::arg("x"), py::arg("jacobians") = false,
          "log(x^-1 self). jacobians=True returns (out, J_out_self = Jr^-1, J_out_x = -Jl^-1).")
      .def_static("interpolate",
                  [](const SO3d& a, const SO3d& b, double t) {
                    return SO3d::interpolate(a, b, finiteScalar(t, "SO3.interpolate: t"));
                  },
                  py::arg("a"), py::arg("b"), py::arg("t"),
                  "Geodesic interpolation a exp(t log(a^-1 b)): a at t = 0, b at t = 1.")
      .def_static("angular_distance", &SO3d::angularDistance, py::arg("a"), py::arg("b"),
                  "The rotation angle between a and b, in [0, pi].")
      .def(py::pickle([](const SO3d& R) { return py::make_tuple(quaternionArray(R.quaternion())); },
                      [](const py::tuple& t) {
                        return fromParameters<SO3d>(toQuaternion(t[0], "SO3 pickle"), Eigen::Vector3d::Zero(), "SO3 pickle");
                      }));
  m.def("nearest_rotation",
        [](const py::handle& M) { return Eigen::Matrix3d(nearestRotation(toMatrix<3, 3>(M, "nearest_rotation: M"))); },
        py::arg("M"), "The rotation matrix nearest to M in the Frobenius norm (Higham 1989).");

  // ------------------------------------------------------------------ SE3
  py::class_<SE3d> se3(m, "SE3",
                       "A rigid transform (R, t) in SE(3): p -> R p + t. Tangent (phi, rho), rotation first.");
  bindGroupCommon<SE3d>(se3, "SE3");
  bindRotationTranslationConstructors<SE3d>(se3, "SE3", "t");
  se3.def(py::init([](const SO3d& R, const py::handle& t) { return SE3d(R, toMatrix<3, 1>(t, "SE3: t")); }),
          py::arg("R"), py::arg("t"), "From a rotation and a translation (checked finite).")
      .def_static("from_matrix",
                  [](const py::handle& T, double tol) {
                    return SE3d::fromMatrix(toMatrix<4, 4>(T, "SE3.from_matrix: T"), checkedTolerance(tol, "SE3.from_matrix: tolerance"));
                  },
                  py::arg("T"), py::arg("tolerance") = kRotationTolerance,
                  "From a homogeneous matrix (4, 4), checked (last row 0 0 0 1, rotation block).")
      .def("matrix", &SE3d::matrix, "The homogeneous matrix (4, 4).")
      .def("rotation", &SE3d::rotation, "The rotation part (SO3).")
      .def("translation", [](const SE3d& X) { return Eigen::Vector3d(X.translation()); }, "The translation t.")
      .def(
          "act",
          [](const SE3d& X, const py::handle& p, bool jacobians) -> py::object {
            const Eigen::Vector3d x = toFiniteMatrix<3, 1>(p, "SE3.act: p");
            if (!jacobians) return py::cast(Eigen::Vector3d(X.act(x)));
            Eigen::Matrix<double, 3, 6> JX;
            Eigen::Matrix3d Jp;
            const Eigen::Vector3d out = X.act(x, &JX, &Jp);
            return py::make_tuple(out, JX, Jp);
          },
          py::arg("p"), py::arg("jacobians") = false,
          "R p + t. jacobians=True returns (out, J_out_X (3, 6), J_out_p (3, 3)).")
      .def("__matmul__",
           [](const SE3d& X, const py::handle& p) { return Eigen::Vector3d(X.act(toFiniteMatrix<3, 1>(p, "SE3 @ p"))); })
      .def_static(
          "interpolate",
          [](const SE3d& a, const SE3d& b, double t) {
            return a.rplus(finiteScalar(t, "SE3.interpolate: t") * b.rminus(a));
          }, py::arg("a"),
          py::arg("b"), py::arg("t"), "Geodesic interpolation a exp(t log(a^-1 b)) (screw motion).")
      .def(py::pickle(
          [](const SE3d& X) {
            return py::make_tuple(quaternionArray(X.rotation().quaternion()), Eigen::Vector3d(X.translation()));
          },
          [](const py::tuple& t) {
            return fromParameters<SE3d>(toQuaternion(t[0], "SE3 pickle"), toMatrix<3, 1>(t[1], "SE3 pickle"), "SE3 pickle");
          }));

  // --------------------------------------------------------------- SO3xR3
  py::class_<SO3xR3d> sr(m, "SO3xR3",
                         "The direct product SO(3) x R^3, (R_EB, s_E): the quadcopter's configuration.\n"
                         "Tangent (phi, rho): exp(phi, rho) = (exp(phi), rho); translations add in E.");
  bindGroupCommon<SO3xR3d>(sr, "SO3xR3");
  bindRotationTranslationConstructors<SO3xR3d>(sr, "SO3xR3", "s");
  sr.def(py::init([](const SO3d& R, const py::handle& s) { return SO3xR3d(R, toMatrix<3, 1>(s, "SO3xR3: s")); }),
         py::arg("R"), py::arg("s"), "From an attitude and a position (checked finite).")
      .def("rotation", &SO3xR3d::rotation, "The attitude (SO3).")
      .def("translation", [](const SO3xR3d& X) { return Eigen::Vector3d(X.translation()); }, "The position s_E.")
      .def_static(
          "interpolate",
          [](const SO3xR3d& a, const SO3xR3d& b, double t) {
            return a.rplus(finiteScalar(t, "SO3xR3.interpolate: t") * b.rminus(a));
          },
          py::arg("a"), py::arg("b"), py::arg("t"), "a exp(t log(a^-1 b)): slerp and a straight line.")
      .def(py::pickle(
          [](const SO3xR3d& X) {
            return py::make_tuple(quaternionArray(X.rotation().quaternion()), Eigen::Vector3d(X.translation()));
          },
          [](const py::tuple& t) {
            return fromParameters<SO3xR3d>(toQuaternion(t[0], "SO3xR3 pickle"),
                                           toMatrix<3, 1>(t[1], "SO3xR3 pickle"), "SO3xR3 pickle");
          }));
}

}  // namespace liedyn::python
