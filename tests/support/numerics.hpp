// Test support: central finite differences in tangent spaces, and random
// elements. Shared by the tests of every group (tests/lie/).
#pragma once

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "liedyn/core/random.hpp"

namespace liedyn::test {

/// Step of the central differences. Why 1e-6: the truncation error is
/// O(h^2) ~ 1e-12 and the round-off error O(eps/h) ~ 2e-10, so derivatives
/// come out good to ~1e-9, and the tests compare them with 1e-7.
inline constexpr double kFdStep = 1e-6;
inline constexpr double kFdTolerance = 1e-7;

/// J(:, i) = (minus(f(plus(x, h e_i)), f(plus(x, -h e_i)))) / 2h: the
/// Jacobian of f in the tangent spaces that plus and minus define.
template <int OutDim, int InDim, typename In, typename F, typename Plus, typename Minus>
Eigen::Matrix<double, OutDim, InDim> tangentJacobian(const F& f, const In& x, const Plus& plus,
                                                     const Minus& minus) {
  Eigen::Matrix<double, OutDim, InDim> J;
  for (int i = 0; i < InDim; ++i) {
    Eigen::Matrix<double, InDim, 1> d = Eigen::Matrix<double, InDim, 1>::Zero();
    d(i) = kFdStep;
    const auto fp = f(plus(x, d));
    const auto fm = f(plus(x, (-d).eval()));
    J.col(i) = minus(fp, fm) / (2.0 * kFdStep);
  }
  return J;
}

/// Vector-space plus and minus, for inputs and outputs in R^n.
inline constexpr auto vecPlus = [](const auto& x, const auto& d) { return (x + d).eval(); };
inline constexpr auto vecMinus = [](const auto& a, const auto& b) { return (a - b).eval(); };
/// Group plus and minus with the right (body) convention: X exp(d), log(B^-1 A).
inline constexpr auto grpPlus = [](const auto& X, const auto& d) { return X.rplus(d); };
inline constexpr auto grpMinus = [](const auto& A, const auto& B) { return A.rminus(B); };

/// A vector with uniformly random direction and norm `norm`.
template <typename URBG>
Eigen::Vector3d randomVectorOfNorm(URBG& rng, double norm) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  Eigen::Vector3d v = drawVector3(gauss, rng);
  return v.normalized() * norm;
}

/// Least-squares slope of log(y) against log(x): a measured convergence order
/// (errors against step sizes) or an error's exponent in a tolerance.
inline double logLogSlope(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

/// The message of the exception of type E that f throws ("" if none).
template <typename E, typename F>
std::string messageOf(const F& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

}  // namespace liedyn::test
