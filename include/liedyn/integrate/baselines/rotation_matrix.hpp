// liedyn/integrate/baselines/rotation_matrix.hpp — classical RK4 on the
// rotation matrix itself, seed 000 eq (5.15c): d[T]^EB/dt = [T]^EB hat(omega_B),
// with no re-orthonormalisation, so that its drift off SO(3) shows.
//
// The state is (R in R^{3x3}, x). The system is evaluated at
// SO3::fromMatrixUnchecked(R) (Shepperd, which normalises): the dynamics see
// a rotation, while the integrated matrix R itself leaves SO(3).
#pragma once

#include "liedyn/integrate/integrator.hpp"
#include "liedyn/lie/so3.hpp"

namespace liedyn {

template <int N>
struct MatrixState {
  Eigen::Matrix3d R;
  Eigen::Matrix<double, N, 1> x;
};

class RotationMatrixRk4 {
 public:
  static constexpr int kOrder = 4;
  static constexpr const char* kName = "rotation-matrix RK4";

  template <BodySystem Sys>
  MatrixState<Sys::kVectorDim> step(const Sys& sys, double t, const MatrixState<Sys::kVectorDim>& y,
                                    double h) {
    constexpr int N = Sys::kVectorDim;
    using S = MatrixState<N>;
    const auto rhs = [&](double ti, const S& z) {  // (dR/dt, dx/dt) = (R hat(omega), g)
      ++stats_.rhs_evaluations;
      const auto r = sys.rates(ti, SO3d::fromMatrixUnchecked(z.R), z.x);
      return S{z.R * SO3d::hat(r.xi), r.xdot};
    };
    const auto axpy = [](const S& a, double s, const S& b) { return S{a.R + s * b.R, a.x + s * b.x}; };
    const S k1 = rhs(t, y);  // classical RK4, entrywise in R^9 x R^N
    const S k2 = rhs(t + 0.5 * h, axpy(y, 0.5 * h, k1));
    const S k3 = rhs(t + 0.5 * h, axpy(y, 0.5 * h, k2));
    const S k4 = rhs(t + h, axpy(y, h, k3));
    ++stats_.steps;
    return S{y.R + (h / 6.0) * (k1.R + 2.0 * k2.R + 2.0 * k3.R + k4.R),
             y.x + (h / 6.0) * (k1.x + 2.0 * k2.x + 2.0 * k3.x + k4.x)};
  }

  template <BodySystem Sys, typename Observer>
  MatrixState<Sys::kVectorDim> integrate(const Sys& sys, MatrixState<Sys::kVectorDim> y, double t0,
                                         double tf, double h, Observer&& observer) {
    observer(t0, y);
    detail::forEachStep(t0, tf, h, [&](long long, double t, double t_next) {
      y = step(sys, t, y, t_next - t);
      observer(t_next, y);
    });
    return y;
  }
  template <BodySystem Sys>
  MatrixState<Sys::kVectorDim> integrate(const Sys& sys, const MatrixState<Sys::kVectorDim>& y,
                                         double t0, double tf, double h) {
    return integrate(sys, y, t0, tf, h, [](double, const auto&) {});
  }

  const StepStats& stats() const { return stats_; }

 private:
  StepStats stats_;
};

}  // namespace liedyn
