// liedyn/integrate/system.hpp — what every integrator integrates.
//
// A system is given in body (right-trivialised) form on the product G x R^N:
//   dX/dt = X hat(xi(t, X, x)),     dx/dt = g(t, X, x),
// the convention of seed 001 eq (63) (X_{k+1} = X_k exp(h xi)). A system type
// provides
//   using Group = ...;  static constexpr int kVectorDim = N;
//   Rates<Group, N> rates(double t, const Group& X, const Vector& x) const;
// and time-varying inputs (controls) enter through t. The same description
// feeds every method, Lie-group and baseline alike.
//
// The integrators work on the product group G x R^N through ProductOps:
// tangent u = (u_G, u_x), y exp(u) = (X exp(u_G), x + u_x), and
// dexp^-1_{-u} = diag(Jr(u_G)^-1, I), [u, v] = ([u_G, v_G], 0).
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "liedyn/core/scalar.hpp"
#include "liedyn/lie/concept.hpp"

namespace liedyn {

template <LieGroup G, int N>
struct State {
  using Group = G;
  using Scalar = typename G::Scalar;
  using Vector = Eigen::Matrix<Scalar, N, 1>;
  static constexpr int kVectorDim = N;
  G X;       ///< the group part (attitude, pose, ...)
  Vector x;  ///< the vector part (momenta, velocities, positions, ...)
};

/// Right-hand side in body form: xi (G's algebra, body frame) and dx/dt.
template <LieGroup G, int N>
struct Rates {
  typename G::Tangent xi;
  Eigen::Matrix<typename G::Scalar, N, 1> xdot;
};

template <typename S>
concept BodySystem = requires(const S& sys, double t, const typename S::Group& X,
                              const Eigen::Matrix<typename S::Group::Scalar, S::kVectorDim, 1>& x) {
  requires LieGroup<typename S::Group>;
  { S::kVectorDim } -> std::convertible_to<int>;
  { sys.rates(t, X, x) } -> std::same_as<Rates<typename S::Group, S::kVectorDim>>;
};

template <BodySystem S>
using StateOf = State<typename S::Group, S::kVectorDim>;

/// Counters every integrator keeps. Filled in place; no allocation.
struct StepStats {
  std::int64_t steps = 0;           ///< accepted steps
  std::int64_t rejected = 0;        ///< rejected steps (adaptive methods)
  std::int64_t rhs_evaluations = 0; ///< calls of System::rates
  std::int64_t exps = 0;            ///< group exponentials
  std::int64_t newton_iterations = 0;  ///< implicit methods (LGVI)
};

namespace detail {

/// The rotation part of SO3, SE3 and SO3xR3.
template <typename G>
decltype(auto) rotationPart(const G& X) {
  if constexpr (requires { X.rotation(); }) {
    return X.rotation();
  } else {
    return (X);
  }
}

/// A scalar finite in its value and, for a Jet, in every derivative (a
/// derivative can turn NaN while the value stays finite).
template <typename Scalar>
bool isFiniteScalar(const Scalar& x) {
  if constexpr (IsJet<Scalar>::value) {
    return isFiniteScalar(x.a) && x.v.allFinite();
  } else {
    return std::isfinite(static_cast<double>(x));
  }
}

/// All stored parameters of a group element finite.
template <LieGroup G>
bool isFiniteGroup(const G& X) {
  typename G::Scalar p[G::RepSize];
  X.toParameters(p);
  for (int i = 0; i < G::RepSize; ++i) {
    if (!isFiniteScalar(p[i])) return false;
  }
  return true;
}

/// The check after every step: a handful of comparisons (integrators_bench
/// measures its cost, docs/performance.md).
template <typename G, int N>
bool isFiniteState(const State<G, N>& y) {
  if (!isFiniteGroup(y.X)) return false;
  for (int i = 0; i < N; ++i) {
    if (!isFiniteScalar(y.x(i))) return false;
  }
  return true;
}

/// | |q| - 1 | of the group's rotation quaternion: how far a state is from
/// the group (round-off for the Lie methods, drift for unnormalised ones).
template <typename G>
double quaternionNormError(const G& X) {
  const auto& R = rotationPart(X);
  double n2 = 0.0;
  for (int i = 0; i < 4; ++i) n2 += value(R.quaternion().coeffs()(i)) * value(R.quaternion().coeffs()(i));
  return std::abs(std::sqrt(n2) - 1.0);
}

/// The product group G x R^N as the integrators see it.
template <LieGroup G, int N>
struct ProductOps {
  using Scalar = typename G::Scalar;
  static constexpr int kG = G::DoF;
  static constexpr int kDim = G::DoF + N;
  using Tangent = Eigen::Matrix<Scalar, kDim, 1>;
  using StateT = State<G, N>;

  /// y exp(u) = (X exp(u_G), x + u_x).
  static StateT retract(const StateT& y, const Tangent& u, StepStats& stats) {
    ++stats.exps;
    return {y.X.rplus(u.template head<kG>()), y.x + u.template tail<N>()};
  }

  /// The right-hand side stacked as one tangent vector (xi, dx/dt).
  template <typename Sys>
  static Tangent rates(const Sys& sys, double t, const StateT& y, StepStats& stats) {
    ++stats.rhs_evaluations;
    const Rates<G, N> r = sys.rates(t, y.X, y.x);
    Tangent out;
    out << r.xi, r.xdot;
    return out;
  }

  /// [u, v] = ([u_G, v_G], 0).
  static Tangent bracket(const Tangent& u, const Tangent& v) {
    Tangent out = Tangent::Zero();
    out.template head<kG>() = G::bracket(u.template head<kG>(), v.template head<kG>());
    return out;
  }

  /// dexp^-1_{-u}(v) = Jr(u_G)^-1 v_G (vector part unchanged), exact.
  static Tangent dexpInvExact(const Tangent& u, const Tangent& v) {
    Tangent out = v;
    if constexpr (requires { G::rightJacobianInverseTimes(u.template head<kG>(), v.template head<kG>()); }) {
      // SO(3): applied to v, the matrix not formed (SO3::rightJacobianInverseTimes)
      out.template head<kG>() =
          G::rightJacobianInverseTimes(u.template head<kG>(), v.template head<kG>());
    } else {
      out.template head<kG>() =
          G::rightJacobianInverse(u.template head<kG>()) * v.template head<kG>();
    }
    return out;
  }

  /// The series dexp^-1_{-u}(v) = v + [u, v]/2 + [u, [u, v]]/12 + 0 [u,[u,[u,v]]] - ...
  /// truncated after `Terms` brackets (Munthe-Kaas 1999 §4: an RKMK method of
  /// order p needs Terms >= p - 2). Coefficients B_k/k! of ad_{-u}^k:
  /// 1, 1/2, 1/12, 0, -1/720.
  template <int Terms>
  static Tangent dexpInvSeries(const Tangent& u, const Tangent& v) {
    static_assert(Terms >= 0 && Terms <= 4, "series kept up to ad^4");
    Tangent out = v;
    if constexpr (Terms >= 1) {
      const Tangent uv = bracket(u, v);  // [u, v]
      out += Scalar(0.5) * uv;
      if constexpr (Terms >= 2) {
        const Tangent uuv = bracket(u, uv);  // [u, [u, v]]
        out += Scalar(1.0 / 12.0) * uuv;
        if constexpr (Terms >= 4) {
          out -= Scalar(1.0 / 720.0) * bracket(u, bracket(u, uuv));
        }
      }
    }
    return out;
  }
};

}  // namespace detail
}  // namespace liedyn
