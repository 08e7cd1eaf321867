// liedyn/core/scalar.hpp — what liedyn needs to know about a Scalar type.
//
// Every model and group is a template on Scalar so that ceres::Jet (forward
// mode automatic differentiation) flows through it. Branches (small-angle
// series, choice of the largest quaternion component, ...) are decided on the
// value part of a Jet only, via value(); the derivative part then follows the
// branch that was taken, which is correct as long as each branch is a smooth
// function that agrees with the exact one to round-off, value and derivative.
#pragma once

#include <cmath>
#include <type_traits>

#include <Eigen/Core>
#include <ceres/jet.h>

namespace liedyn {

/// The Jet type that liedyn instantiates explicitly in src/ (with double).
/// Four partials cover one quaternion parameter block in a Ceres AutoDiff
/// problem; other Jet sizes work too and are instantiated where used.
using Jet4 = ceres::Jet<double, 4>;

template <typename T>
struct IsJet : std::false_type {};
template <typename T, int N>
struct IsJet<ceres::Jet<T, N>> : std::true_type {};

/// The value part of a scalar: the number itself, or a Jet's .a.
template <typename Scalar>
constexpr double value(const Scalar& x) {
  if constexpr (IsJet<Scalar>::value) {
    return value(x.a);
  } else {
    return static_cast<double>(x);
  }
}

/// True when the value part is finite (neither NaN nor ±Inf).
template <typename Scalar>
bool isFiniteValue(const Scalar& x) {
  return std::isfinite(value(x));
}

/// True when every entry of an Eigen expression has a finite value part.
template <typename Derived>
bool allFinite(const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index c = 0; c < m.cols(); ++c) {
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      if (!isFiniteValue(m(r, c))) return false;
    }
  }
  return true;
}

}  // namespace liedyn
