// liedyn/lie/detail/so3_conversions.hpp — checked conversions of SO3 (matrix,
// quaternion, axis-angle, ZYX yaw-pitch-roll). Out of line of the class so
// that the explicit instantiations in src/lie/so3.cpp carry them.
#pragma once

#include <algorithm>
#include <cmath>

#include "liedyn/lie/so3.hpp"

namespace liedyn {

template <typename Scalar>
SO3<Scalar> SO3<Scalar>::fromMatrix(const Matrix3& R, double tolerance) {
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) {
      if (!isFiniteValue(R(r, c))) {
        detail::throwInvalid("SO3::fromMatrix: entry (", r, ", ", c, ") is ", value(R(r, c)),
                             ", not a finite number");
      }
    }
  }
  const Matrix3 gram = R.transpose() * R - Matrix3::Identity();
  double worst = 0.0;
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) worst = std::max(worst, std::abs(value(gram(r, c))));
  }
  if (!(worst <= tolerance)) {
    detail::throwInvalid("SO3::fromMatrix: matrix is not orthonormal: max |R^T R - I| = ", worst,
                         " exceeds the tolerance ", tolerance,
                         " (liedyn::nearestRotation projects a matrix onto SO(3))");
  }
  const double det = value(R.determinant());
  if (!(det > 0.0)) {
    detail::throwInvalid("SO3::fromMatrix: determinant is ", det,
                         ", so the matrix is a reflection, not a rotation");
  }
  return fromMatrixUnchecked(R);
}

template <typename Scalar>
SO3<Scalar> SO3<Scalar>::fromMatrixUnchecked(const Matrix3& R) {
  using std::sqrt;
  // Shepperd (1978), "Quaternion from rotation matrix": take the square root of
  // the largest of 1 + tr R, 1 + 2 R_ii - tr R (= 4 w^2, 4 x^2, 4 y^2, 4 z^2),
  // so the divisor is at least 1 and no component is found by cancellation.
  const Scalar trace = R.trace();
  Quaternion q;
  const double t = value(trace), r00 = value(R(0, 0)), r11 = value(R(1, 1)), r22 = value(R(2, 2));
  if (t >= r00 && t >= r11 && t >= r22) {
    const Scalar s = Scalar(2) * sqrt(Scalar(1) + trace);  // 4 w
    q = Quaternion(Scalar(0.25) * s, (R(2, 1) - R(1, 2)) / s, (R(0, 2) - R(2, 0)) / s,
                   (R(1, 0) - R(0, 1)) / s);
  } else if (r00 >= r11 && r00 >= r22) {
    const Scalar s = Scalar(2) * sqrt(Scalar(1) + R(0, 0) - R(1, 1) - R(2, 2));  // 4 x
    q = Quaternion((R(2, 1) - R(1, 2)) / s, Scalar(0.25) * s, (R(0, 1) + R(1, 0)) / s,
                   (R(0, 2) + R(2, 0)) / s);
  } else if (r11 >= r22) {
    const Scalar s = Scalar(2) * sqrt(Scalar(1) + R(1, 1) - R(0, 0) - R(2, 2));  // 4 y
    q = Quaternion((R(0, 2) - R(2, 0)) / s, (R(0, 1) + R(1, 0)) / s, Scalar(0.25) * s,
                   (R(1, 2) + R(2, 1)) / s);
  } else {
    const Scalar s = Scalar(2) * sqrt(Scalar(1) + R(2, 2) - R(0, 0) - R(1, 1));  // 4 z
    q = Quaternion((R(1, 0) - R(0, 1)) / s, (R(0, 2) + R(2, 0)) / s, (R(1, 2) + R(2, 1)) / s,
                   Scalar(0.25) * s);
  }
  q.normalize();
  return fromQuaternionUnchecked(q);
}

namespace detail {
// Throws, naming `where` and the component, unless every component is finite.
template <typename Scalar>
void requireFiniteQuaternion(const Eigen::Quaternion<Scalar>& q, const char* where) {
  for (int i = 0; i < 4; ++i) {
    if (!isFiniteValue(q.coeffs()[i])) {
      throwInvalid(where, ": component ", "xyzw"[i], " is ", value(q.coeffs()[i]),
                   ", not a finite number");
    }
  }
}
}  // namespace detail

template <typename Scalar>
SO3<Scalar> SO3<Scalar>::fromQuaternion(const Quaternion& q, double tolerance) {
  detail::requireFiniteQuaternion(q, "SO3::fromQuaternion");
  const double norm = value(q.norm());
  if (!(std::abs(norm - 1.0) <= tolerance)) {
    detail::throwInvalid("SO3::fromQuaternion: |q| = ", norm, " is not 1 within ", tolerance,
                         " (SO3::fromQuaternionNormalizing accepts any nonzero norm)");
  }
  return fromQuaternionUnchecked(q.normalized());
}

template <typename Scalar>
SO3<Scalar> SO3<Scalar>::fromQuaternionNormalizing(const Quaternion& q) {
  detail::requireFiniteQuaternion(q, "SO3::fromQuaternionNormalizing");
  const double norm = value(q.norm());
  if (!(norm > 0.0)) {
    detail::throwInvalid("SO3::fromQuaternionNormalizing: the quaternion has zero norm "
                         "(or its squared norm underflows)");
  }
  return fromQuaternionUnchecked(q.normalized());
}

template <typename Scalar>
SO3<Scalar> SO3<Scalar>::fromAxisAngle(const Vector3& axis, const Scalar& angle) {
  using std::cos;
  using std::sin;
  if (!allFinite(axis) || !isFiniteValue(angle)) {
    detail::throwInvalid("SO3::fromAxisAngle: axis (", value(axis.x()), ", ", value(axis.y()), ", ",
                         value(axis.z()), ") or angle ", value(angle), " is not finite");
  }
  const double length = value(axis.norm());
  if (!(length > 0.0)) detail::throwInvalid("SO3::fromAxisAngle: the axis has zero length");
  const Scalar half = Scalar(0.5) * angle;
  const Vector3 v = (sin(half) / axis.norm()) * axis;
  return fromQuaternionUnchecked(Quaternion(cos(half), v.x(), v.y(), v.z()));
}

template <typename Scalar>
AxisAngle<Scalar> SO3<Scalar>::toAxisAngle() const {
  const Tangent w = log();
  const Scalar angle = w.norm();
  if (value(angle) == 0.0) return {Vector3::UnitX(), angle};
  return {w / angle, angle};
}

template <typename Scalar>
SO3<Scalar> SO3<Scalar>::fromYawPitchRoll(const Scalar& yaw, const Scalar& pitch,
                                          const Scalar& roll) {
  using std::cos;
  using std::sin;
  if (!isFiniteValue(yaw) || !isFiniteValue(pitch) || !isFiniteValue(roll)) {
    detail::throwInvalid("SO3::fromYawPitchRoll: yaw ", value(yaw), ", pitch ", value(pitch),
                         ", roll ", value(roll), ": every angle must be finite");
  }
  const Scalar h(0.5);
  const Quaternion qz(cos(h * yaw), Scalar(0), Scalar(0), sin(h * yaw));
  const Quaternion qy(cos(h * pitch), Scalar(0), sin(h * pitch), Scalar(0));
  const Quaternion qx(cos(h * roll), sin(h * roll), Scalar(0), Scalar(0));
  return fromQuaternionUnchecked((qz * qy * qx).normalized());
}

template <typename Scalar>
YawPitchRoll<Scalar> SO3<Scalar>::toYawPitchRoll() const {
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const Matrix3 R = matrix();
  // R = Rz(psi) Ry(theta) Rx(phi): row 3 is (-s theta, c theta s phi, c theta c phi)
  // (seed 000 eq 5.16), so cos(theta) = |(r21, r22)| >= 0 and theta is exact
  // near +-90 deg, where asin(-r20) would lose half of its digits.
  const Scalar cos_pitch = sqrt(R(2, 1) * R(2, 1) + R(2, 2) * R(2, 2));
  const Scalar pitch = atan2(-R(2, 0), cos_pitch);
  const Scalar roll =
      value(cos_pitch) < kGimbalLockCosPitch ? Scalar(0) : atan2(R(2, 1), R(2, 2));
  // R Rx(phi)^T = Rz(psi) Ry(theta), whose second column is (-s psi, c psi, 0):
  // yaw from it is exact whatever theta is, which makes the round trip exact.
  const Scalar c = cos(roll), s = sin(roll);
  const Scalar m01 = R(0, 1) * c - R(0, 2) * s;
  const Scalar m11 = R(1, 1) * c - R(1, 2) * s;
  return {atan2(-m01, m11), pitch, roll};
}

}  // namespace liedyn
