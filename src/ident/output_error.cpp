// The output-error estimator by multiple shooting (liedyn/ident/estimators.hpp).
//
// The one translation unit with ceres::Jet through the integrators. A
// window's cost function (WindowCostFunction) has the pose, velocity and rate
// of the window start and the free scalars as parameter blocks; the fixed
// constants are doubles inside. Its Jets carry only what the free
// parameters move through the integration (the attitude tangent, omega_B,
// v_E with drag, the free vehicle constants), in one of two Jet sizes
// (kSmallJet, kLargeJet), over the three fixed-step methods of the registry
// (integrate/registry.hpp) that the output error accepts; the blocks that
// are exact and linear (s_E(t0), v_E(t0) without drag, the gyro biases) are
// filled in without Jets.
#include <ceres/dynamic_numeric_diff_cost_function.h>

#include <algorithm>
#include <cmath>
#include <span>

#include "liedyn/core/error.hpp"
#include "liedyn/integrate/commutator_free.hpp"
#include "liedyn/integrate/registry.hpp"
#include "liedyn/integrate/rkmk.hpp"
#include "liedyn/lie/ceres_manifold.hpp"
#include "liedyn/quad/detail/mixer_impl.hpp"
#include "liedyn/quad/detail/params_impl.hpp"
#include "liedyn/quad/dynamics.hpp"
#include "problem_impl.hpp"

namespace liedyn::ident {
namespace {

using internal::Channel;
using internal::Core;
using internal::Param;

/// The fixed-step methods the output error integrates with. A step-size
/// controller would make the residuals depend on its (non-differentiable)
/// step choices, and the baselines integrate double only; of the other
/// fixed-step Lie-group methods three are instantiated, because every one
/// costs about a minute of compile time per compiler here (double and two Jet
/// sizes; all nine took 7.3 min of CPU for this file alone): Lie-Euler (order 1,
/// seed 001 eq 63), RKMK4 and the commutator-free CF4 (order 4).
constexpr std::array<std::string_view, 3> kOutputErrorMethods = {"lie-euler", "rkmk4", "cf4"};

std::string outputErrorMethodList() {
  std::string s;
  for (auto m : kOutputErrorMethods) s += (s.empty() ? "" : ", ") + std::string(m);
  return s;
}

/// The interval [t_k, t_k+1] of n sample times holding tq (clamped to the
/// first and last; tq = t_k+1 starts the next one).
std::size_t intervalOf(const double* t, std::size_t n, double tq) {
  if (tq <= t[0]) return 0;
  if (tq >= t[n - 1]) return n - 2;
  return static_cast<std::size_t>(std::upper_bound(t, t + n, tq) - t) - 1;
}

/// The rotor speeds that drive a window (signed, rad/s).
///
/// Without a motor lag (lag == false): the logged rotor speeds, or those of
/// the logged commands through the actuator map, linear between the samples.
///
/// With the first-order motor lag of seed-independent motor models,
///   d phi_dot / dt = (u(t) - phi_dot) / tau                  (quad/dynamics.hpp, QuadcopterWithMotors)
/// driven by the commanded speeds u (the map's speeds of the commands), held
/// between samples either linearly, u = u_k + s (t - t_k) with
/// s = (u_k+1 - u_k) / (t_k+1 - t_k), or constant (zero-order hold, s = 0),
/// the rotor speed is the exact solution of that linear equation over each
/// sample interval,
///   phi_dot(t) = u(t) - tau s + (phi_dot_k - u_k + tau s) exp(-(t - t_k) / tau),
/// so it is continuous, and smooth inside each interval: with the step h a
/// divisor of the spacing (h = the spacing by default), every stage of the
/// integrator sees a smooth input, the method keeps its order, and the
/// speeds agree with those of the rotor-speed state of QuadcopterWithMotors
/// to that method's accuracy (the state is eliminated exactly, which needs
/// no new integrator instantiation). knot[k] = phi_dot(t_k) is computed
/// once per evaluation (knotSpeeds); T carries the derivative in tau.
template <typename T>
struct WindowRotorSpeeds {
  using Vector4 = Eigen::Matrix<T, 4, 1>;
  const double* t = nullptr;
  const Eigen::Vector4d* u = nullptr;  ///< logged or commanded speeds at t
  std::size_t n = 0;
  bool lag = false;
  bool linear_hold = true;
  T tau = T(0.0);
  std::vector<Vector4> knot;  ///< phi_dot(t_k) (lag only)

  /// The lagged speed a (>= 0) after the start of interval k from its knot.
  Vector4 lagged(std::size_t k, double a, const Vector4& wk) const {
    using std::exp;
    const double dt = t[k + 1] - t[k];
    const Eigen::Vector4d s = linear_hold ? Eigen::Vector4d((u[k + 1] - u[k]) / dt) : Eigen::Vector4d::Zero();
    const T e = exp(-a / tau);
    Vector4 w;
    for (int i = 0; i < 4; ++i) w(i) = (u[k](i) + s(i) * a) - tau * s(i) + (wk(i) - u[k](i) + tau * s(i)) * e;
    return w;
  }
  /// knot[0] = w0 and the knots of the window's samples after it.
  void knotSpeeds(const Vector4& w0) {
    knot.assign(n, w0);
    for (std::size_t k = 0; k + 1 < n; ++k) knot[k + 1] = lagged(k, t[k + 1] - t[k], knot[k]);
  }
  Vector4 rotorSpeeds(double tq) const {
    const std::size_t k = intervalOf(t, n, tq);
    if (lag) return lagged(k, std::clamp(tq, t[0], t[n - 1]) - t[k], knot[k]);
    const double a = std::clamp((tq - t[k]) / (t[k + 1] - t[k]), 0.0, 1.0);
    const Eigen::Vector4d w = (1 - a) * u[k] + a * u[k + 1];
    return w.template cast<T>();
  }
};


// The scalar parameters of a window, in this order: nine vehicle constants
// and the motor time constant, which flow through the integrator, then the
// three gyro biases, which enter only the body-rate residuals (additively).
enum ScalarIndex { kK2, kKappa, kMass, kJx, kJy, kJz, kDx, kDy, kDz, kTau, kGx, kGy, kGz, kScalars };

// Partials of the Jets (WindowCostFunction): the attitude's body-frame
// tangent (3) and omega_B (3) of the window start, then v_E (3) when the
// linear drag is free or nonzero, then the free vehicle constants. The two
// sizes instantiated (compile time, docs/performance.md):
//   kSmallJet =  8: 3 + 3 + k2, kappa (the usual fit);
//   kLargeJet = 19: 3 + 3 + 3 + all nine constants and motor_tau.
// A window uses the smaller one that holds its partials.
constexpr int kStartPartials = 6;
constexpr int kSmallJet = kStartPartials + 2;
constexpr int kLargeJet = kStartPartials + 3 + kGx;

/// Default command history before a window with a motor lag, in time
/// constants: the start speeds' error decays as exp(-10) = 4.5e-5 of the
/// command's change over the history.
constexpr double kHistoryTaus = 10.0;

/// One window of one log: the samples it fits, and where its parameters are.
struct Window {
  std::vector<double> t;
  /// The logged rotor speeds, or the commanded ones (the actuator map's speeds
  /// of the logged commands, signed by the spins).
  std::vector<Eigen::Vector4d> rotor_speed;
  /// With a motor lag: the commanded speeds over the history before the
  /// window (its last sample is the window's first), from which the rotor
  /// speeds at the window start follow (the lag's exact solution from the
  /// steady state phi_dot = u at the history's start; its error decays as
  /// exp(-history / tau)).
  bool lag = false;
  bool linear_hold = true;
  std::vector<double> history_t;
  std::vector<Eigen::Vector4d> history_u;
  /// The robust loss applied to each residual (not to the window's sum:
  /// robustify()); nullptr: least squares.
  std::shared_ptr<const ceres::LossFunction> loss;
  std::vector<Eigen::Vector3d> s, v, omega;
  std::vector<Eigen::Quaterniond> q;
  double h = 0.0;
  std::string method;
  bool use_s = false, use_v = false, use_q = false, use_w = false;
  std::array<const Channel*, 4> ch{};  // position, velocity, attitude, body rate
  quad::VehicleParams vehicle;
  std::array<double, kScalars> scale{};  // theta = scale x
  std::array<double, kScalars> fixed{};  // theta of the fixed scalars (not parameter blocks)
  /// Parameter block (2, 3, ...) of a free scalar; -1 when it is fixed.
  std::array<int, kScalars> block{};
  /// Jet partial of a free vehicle constant; -1 for fixed ones and gyro biases.
  std::array<int, kScalars> partial{};
  /// v_E(t0) flows through the model only through the linear drag; without
  /// it (fixed at zero) the exact derivatives of a window's states with
  /// respect to s_E(t0) and v_E(t0) are ds/ds0 = I, ds/dv0 = (t - t0) I,
  /// dv/dv0 = I and zero for the attitude and body rate, for every
  /// Runge-Kutta-type method (the translational stages are sums of stage
  /// velocities with weights summing to h), so they are not carried as partials.
  bool velocity_in_jet = false;
  int partials = kStartPartials;  ///< Jet partials in use
  /// The small Jets (kSmallJet) hold the partials and the only free vehicle
  /// constants are k2 and kappa (the model's other constants are then
  /// doubles: ThrustsOfFreeK2Kappa); otherwise the large Jets, with every
  /// vehicle constant a Jet.
  bool small_jet = false;
  int residualsPerSample() const { return 3 * (use_s + use_v + use_q + use_w); }
  int residuals() const { return static_cast<int>(t.size()) * residualsPerSample(); }
  /// Residuals are ordered by component, then time: row o * n + i for
  /// component o (0 .. residualsPerSample() - 1: channel offset + axis) at
  /// sample i, so that each component's residuals are contiguous in time
  /// (the report's autocorrelation of a channel reads them in this order;
  /// interleaved axes made its lag-1 term the x-y correlation).
  int row(int o, std::size_t i) const { return o * static_cast<int>(t.size()) + static_cast<int>(i); }
  /// Offset of channel c (0 position .. 3 body rate) within a sample's residuals, or -1.
  int offset(int c) const {
    const bool used[4] = {use_s, use_v, use_q, use_w};
    if (!used[c]) return -1;
    int o = 0;
    for (int i = 0; i < c; ++i) o += used[i] ? 3 : 0;
    return o;
  }
};

/// The window start and the constants a residual evaluation needs.
template <typename T>
struct WindowInputs {
  State<SO3xR3<T>, 6> y0;
  T theta[kGx];           // k2 .. motor_tau
  double gyro_bias[3] = {0, 0, 0};
};

/// v, with the partial k set to `d` (Jets; k < 0: a constant).
template <typename T>
T seeded(double v, int k, double d = 1.0) {
  if constexpr (IsJet<T>::value) {
    T j(v);
    if (k >= 0) j.v[k] = d;
    return j;
  } else {
    (void)k;
    (void)d;
    return v;
  }
}

/// The rotation of a pose block (unit quaternion x, y, z, w first).
Eigen::Quaterniond poseQuaternion(const double* pose) {
  return Eigen::Quaterniond(pose[3], pose[0], pose[1], pose[2]).normalized();
}

/// The inputs at the parameter blocks x (pose 7, velocity and rate 6, then
/// the free scalars one by one). With Jets the attitude is R(x) exp(delta),
/// delta seeded as the first three partials (the manifold's tangent,
/// lie/ceres_manifold.hpp), omega_B the next three, then v_E (when
/// velocity_in_jet) and the free constants (d theta / dx = scale).
template <typename T>
WindowInputs<T> windowInputs(const Window& w, double const* const* x) {
  WindowInputs<T> in;
  const double* pose = x[0];
  const double* vel = x[1];
  SO3<T> R0 = SO3d::fromQuaternionUnchecked(poseQuaternion(pose)).template cast<T>();
  if constexpr (IsJet<T>::value) {
    Eigen::Matrix<T, 3, 1> delta;
    for (int a = 0; a < 3; ++a) delta(a) = seeded<T>(0.0, a);
    R0 = R0.rplus(delta);
  }
  in.y0.X = SO3xR3<T>::fromRotationTranslationUnchecked(R0, Eigen::Matrix<T, 3, 1>(T(pose[4]), T(pose[5]), T(pose[6])));
  for (int a = 0; a < 3; ++a) {
    in.y0.x(a) = seeded<T>(vel[a], w.velocity_in_jet ? kStartPartials + a : -1);
    in.y0.x(3 + a) = seeded<T>(vel[3 + a], 3 + a);
  }
  for (int i = 0; i < kScalars; ++i) {
    const std::size_t u = static_cast<std::size_t>(i);
    const int b = w.block[u];
    if (i < kGx) {
      in.theta[i] = b < 0 ? T(w.fixed[u]) : seeded<T>(w.scale[u] * x[b][0], w.partial[u], w.scale[u]);
    } else {
      in.gyro_bias[i - kGx] = b < 0 ? w.fixed[u] : w.scale[u] * x[b][0];
    }
  }
  return in;
}

/// The window's rotor-speed input (and, with a lag, its knot speeds).
template <typename T>
WindowRotorSpeeds<T> windowInput(const Window& w, const T& tau) {
  WindowRotorSpeeds<T> in;
  in.t = w.t.data();
  in.u = w.rotor_speed.data();
  in.n = w.t.size();
  in.lag = w.lag;
  in.linear_hold = w.linear_hold;
  in.tau = tau;
  if (w.lag) {
    WindowRotorSpeeds<T> hist = in;  // the same exact solution over the history
    hist.t = w.history_t.data();
    hist.u = w.history_u.data();
    hist.n = w.history_t.size();
    hist.knotSpeeds(w.history_u.front().template cast<T>());
    in.knotSpeeds(hist.knot.back());
  }
  return in;
}

/// The thrusts of the window's rotor speeds, c_i = spin_i k2 |phi_dot_i|
/// phi_dot_i (seed 001 eqs 3-6), with k2 and kappa as Jets, for a model
/// whose vehicle constants are all doubles (QuadcopterSystem<Input, Jet,
/// double>: every parameter product there is Jet x double, and the zero
/// drag is skipped). kappa enters the model only through the yaw row of the
/// allocation M (seed 000 eq 5.12: n_3 = -kappa sum spin_i c_i, a row
/// proportional to kappa), so M(kappa) c = M0 c + (kappa / kappa0 - 1) e_4
/// (M0.row(3) c) with M0 = M(kappa0), kappa0 the value of the Jet kappa:
/// the model's M0 applied to
///   c' = c + (kappa / kappa0 - 1) (M0.row(3) c) M0^-1 e_4
/// gives the wrench of kappa with its derivative, the value unchanged.
template <typename T>
struct ThrustsOfFreeK2Kappa {
  WindowRotorSpeeds<T> speeds;
  std::array<int, 4> spin{};
  T k2;
  T kappa_ratio_minus_one;  ///< kappa / kappa0 - 1 (value 0)
  Eigen::Matrix<double, 1, 4> yaw_row;  ///< M0.row(3)
  Eigen::Vector4d mixing_yaw;           ///< M0^-1 e_4
  template <typename G, typename V>
  Eigen::Matrix<T, 4, 1> operator()(double t, const G&, const V&) const {
    const Eigen::Matrix<T, 4, 1> w = speeds.rotorSpeeds(t);
    Eigen::Matrix<T, 4, 1> c;
    for (int i = 0; i < 4; ++i) c(i) = quad::rotorThrust<T>(spin[static_cast<std::size_t>(i)], k2, w(i));
    const T d = kappa_ratio_minus_one * (yaw_row(0) * c(0) + yaw_row(1) * c(1) + yaw_row(2) * c(2) + yaw_row(3) * c(3));
    for (int i = 0; i < 4; ++i) c(i) += mixing_yaw(i) * d;
    return c;
  }
};

template <typename Method, typename Sys, typename T>
bool integrateWindow(const Window& w, const Sys& sys, const State<SO3xR3<T>, 6>& y0, const double* gyro_bias,
                     T* r) {
  Method method{};
  State<SO3xR3<T>, 6> y = y0;
  const IntegrationSummary summary = method.solveOnGrid(
      sys, y, std::span<const double>(w.t), w.h, [&](std::size_t i, double, const State<SO3xR3<T>, 6>& yi) {
        int k = 0;
        auto ri = [&](int o) -> T& { return r[w.row(o, i)]; };
        if (w.use_s) {
          const double wt = w.ch[0]->weight;
          for (int a = 0; a < 3; ++a) ri(k++) = wt * (yi.X.translation()(a) - w.s[i](a));
        }
        if (w.use_v) {
          const double wt = w.ch[1]->weight;
          for (int a = 0; a < 3; ++a) ri(k++) = wt * (yi.x(a) - w.v[i](a));
        }
        if (w.use_q) {
          const double wt = w.ch[2]->weight;
          const SO3<T> Rm = SO3<T>::fromQuaternionUnchecked(w.q[i].cast<T>());
          const Eigen::Matrix<T, 3, 1> e = yi.X.rotation().rminus(Rm);  // log(R_meas^-1 R), body frame
          for (int a = 0; a < 3; ++a) ri(k++) = wt * e(a);
        }
        if (w.use_w) {
          const double wt = w.ch[3]->weight;
          for (int a = 0; a < 3; ++a) ri(k++) = wt * (yi.x(3 + a) + gyro_bias[a] - w.omega[i](a));
        }
      });
  return summary.ok();
}

template <typename Sys, typename T>
bool integrateWithMethod(const Window& w, const Sys& sys, const WindowInputs<T>& in, T* r) {
  const std::string& m = w.method;
  if (m == "lie-euler") return integrateWindow<LieEuler>(w, sys, in.y0, in.gyro_bias, r);
  if (m == "cf4") return integrateWindow<CommutatorFree4>(w, sys, in.y0, in.gyro_bias, r);
  return integrateWindow<Rkmk4>(w, sys, in.y0, in.gyro_bias, r);  // "rkmk4" (checked at construction)
}

/// The residuals of one window (double for the values and the central
/// differences, Jets for the derivatives).
template <typename T>
bool windowResiduals(const Window& w, const WindowInputs<T>& in, T* r) {
  try {
    quad::VehicleParamsT<T> p = w.vehicle.template cast<T>();
    const T* th = in.theta;
    p.k2 = th[kK2];
    p.k1 = th[kKappa] * th[kK2];
    p.mass = th[kMass];
    p.inertia = Eigen::Matrix<T, 3, 1>(th[kJx], th[kJy], th[kJz]);
    p.linear_drag = Eigen::Matrix<T, 3, 1>(th[kDx], th[kDy], th[kDz]);
    p.validate();  // a step that leaves the valid vehicles is infeasible
    const T& tau = th[kTau];
    if (w.lag && !(value(tau) > 0.0)) return false;
    if constexpr (std::is_same_v<T, ceres::Jet<double, kSmallJet>>) {
      // The small Jets (Window::small_jet): k2 and kappa are the only free
      // constants, so the model's constants are doubles (ThrustsOfFreeK2Kappa).
      quad::VehicleParams pd = w.vehicle;
      pd.k2 = value(th[kK2]);
      pd.k1 = value(th[kKappa]) * pd.k2;
      pd.mass = value(th[kMass]);
      pd.inertia = Eigen::Vector3d(value(th[kJx]), value(th[kJy]), value(th[kJz]));
      pd.linear_drag = Eigen::Vector3d(value(th[kDx]), value(th[kDy]), value(th[kDz]));
      const quad::Mixer mixer(pd);
      ThrustsOfFreeK2Kappa<T> input{windowInput(w, tau), {}, th[kK2], th[kKappa] / value(th[kKappa]) - 1.0,
                                    mixer.allocation().row(3), mixer.mixing().col(3)};
      for (std::size_t i = 0; i < 4; ++i) input.spin[i] = pd.rotors[i].spin;
      const quad::QuadcopterSystem<ThrustsOfFreeK2Kappa<T>, T, double> sys(pd, std::move(input));
      return integrateWithMethod(w, sys, in, r);
    } else {
      const quad::QuadcopterSystem<WindowRotorSpeeds<T>, T> sys(p, windowInput(w, tau));
      return integrateWithMethod(w, sys, in, r);
    }
  } catch (const std::exception&) {
    return false;
  }
}

/// A robust loss on each residual of a window: r -> sign(r) sqrt(rho(r^2))
/// makes the window's sum of squares the sum of rho over its residuals, the
/// cost Ceres minimises with that loss on one-residual blocks; each
/// Jacobian row is scaled by d r~/d r = rho'(r^2) r / r~ (1 at r = 0), so
/// the gradient is exact. A Ceres loss on the whole block would act on the
/// window's sum instead and could not tell one glitched sample from a
/// window that fits badly. `sizes`: the parameter blocks' sizes.
void robustify(const Window& w, int nr, double* residuals, double** jacobians, const std::vector<int>* sizes) {
  if (!w.loss) return;
  for (int i = 0; i < nr; ++i) {
    const double r = residuals[i];
    double rho[3];
    w.loss->Evaluate(r * r, rho);
    const double rr = std::copysign(std::sqrt(std::max(rho[0], 0.0)), r);
    const double f = rr != 0.0 ? rho[1] * r / rr : rho[1];
    residuals[i] = rr;
    if (jacobians == nullptr || sizes == nullptr) continue;
    for (std::size_t b = 0; b < sizes->size(); ++b) {
      double* J = jacobians[b];
      if (J == nullptr) continue;
      const int m = (*sizes)[b];
      for (int k = 0; k < m; ++k) J[m * i + k] *= f;
    }
  }
}

/// The Jacobians of one window from Jets of N partials, plus the exact
/// blocks that are not carried as partials (s_E(t0), v_E(t0) without drag,
/// the gyro biases). Ceres wants them with respect to the ambient
/// parameters; the attitude's tangent columns are mapped by the manifold's
/// Minus Jacobian, the left inverse of its Plus Jacobian, so that Ceres'
/// product (ambient Jacobian) x (Plus Jacobian) gives them back exactly.
template <int N>
bool evaluateWithJets(const Window& w, double const* const* x, double* residuals, double** jacobians) {
  using Jet = ceres::Jet<double, N>;
  const int nr = w.residuals();
  std::vector<Jet> r(static_cast<std::size_t>(nr));
  if (!windowResiduals<Jet>(w, windowInputs<Jet>(w, x), r.data())) return false;
  for (int i = 0; i < nr; ++i) residuals[i] = r[static_cast<std::size_t>(i)].a;
  const int os = w.offset(0), ov = w.offset(1), ow = w.offset(3);
  const double wt_s = w.ch[0]->weight, wt_v = w.ch[1]->weight, wt_w = w.ch[3]->weight;
  if (double* J = jacobians[0]; J != nullptr) {  // pose: nr x 7, row-major
    const Eigen::Matrix<double, 3, 4> minus = detail::quaternionMinusJacobian(poseQuaternion(x[0]));
    for (int i = 0; i < nr; ++i) {
      Eigen::Map<Eigen::Matrix<double, 1, 7>> row(J + 7 * i);
      row.head<4>() = r[static_cast<std::size_t>(i)].v.template head<3>().transpose() * minus;
      row.tail<3>().setZero();
    }
    if (os >= 0)
      for (std::size_t k = 0; k < w.t.size(); ++k)
        for (int a = 0; a < 3; ++a) J[7 * w.row(os + a, k) + 4 + a] = wt_s;
  }
  if (double* J = jacobians[1]; J != nullptr) {  // v_E, omega_B: nr x 6
    for (int i = 0; i < nr; ++i) {
      const auto& v = r[static_cast<std::size_t>(i)].v;
      for (int a = 0; a < 3; ++a) {
        J[6 * i + a] = w.velocity_in_jet ? v(kStartPartials + a) : 0.0;
        J[6 * i + 3 + a] = v(3 + a);
      }
    }
    if (!w.velocity_in_jet) {
      for (std::size_t k = 0; k < w.t.size(); ++k) {
        for (int a = 0; a < 3; ++a) {
          if (os >= 0) J[6 * w.row(os + a, k) + a] = wt_s * (w.t[k] - w.t[0]);
          if (ov >= 0) J[6 * w.row(ov + a, k) + a] = wt_v;
        }
      }
    }
  }
  for (int s = 0; s < kScalars; ++s) {
    const std::size_t u = static_cast<std::size_t>(s);
    const int b = w.block[u];
    if (b < 0 || jacobians[b] == nullptr) continue;
    double* J = jacobians[b];  // nr x 1
    if (s < kGx) {
      for (int i = 0; i < nr; ++i) J[i] = r[static_cast<std::size_t>(i)].v(w.partial[u]);
    } else {
      std::fill(J, J + nr, 0.0);
      if (ow >= 0)
        for (std::size_t k = 0; k < w.t.size(); ++k) J[w.row(ow + s - kGx, k)] = wt_w * w.scale[u];
    }
  }
  if (w.loss) {
    std::vector<int> sizes = {7, 6};
    for (int b : w.block)
      if (b >= 0) sizes.push_back(1);
    robustify(w, nr, residuals, jacobians, &sizes);
  }
  return true;
}

/// The window's residuals as a Ceres cost function over the pose, the
/// velocity and rate, and the free scalars only (the fixed ones are plain
/// doubles inside: a Jet carries only what is estimated).
class WindowCostFunction final : public ceres::CostFunction {
 public:
  explicit WindowCostFunction(std::shared_ptr<const Window> w) : w_(std::move(w)) {
    set_num_residuals(w_->residuals());
    mutable_parameter_block_sizes()->push_back(7);
    mutable_parameter_block_sizes()->push_back(6);
    for (int b : w_->block)
      if (b >= 0) mutable_parameter_block_sizes()->push_back(1);
  }
  bool Evaluate(double const* const* x, double* residuals, double** jacobians) const override {
    if (jacobians == nullptr) {
      if (!windowResiduals<double>(*w_, windowInputs<double>(*w_, x), residuals)) return false;
      robustify(*w_, w_->residuals(), residuals, nullptr, nullptr);
      return true;
    }
    if (w_->small_jet) return evaluateWithJets<kSmallJet>(*w_, x, residuals, jacobians);
    return evaluateWithJets<kLargeJet>(*w_, x, residuals, jacobians);
  }

 private:
  std::shared_ptr<const Window> w_;
};

/// The same residuals for ceres::DynamicNumericDiffCostFunction.
struct NumericWindowCost {
  std::shared_ptr<const Window> w;
  bool operator()(double const* const* x, double* r) const {
    if (!windowResiduals<double>(*w, windowInputs<double>(*w, x), r)) return false;
    robustify(*w, w->residuals(), r, nullptr, nullptr);
    return true;
  }
};

ceres::CostFunction* makeCost(const std::shared_ptr<const Window>& w, bool numeric) {
  if (!numeric) return new WindowCostFunction(w);
  auto* f = new ceres::DynamicNumericDiffCostFunction<NumericWindowCost, ceres::CENTRAL>(new NumericWindowCost{w});
  f->AddParameterBlock(7);
  f->AddParameterBlock(6);
  for (int b : w->block)
    if (b >= 0) f->AddParameterBlock(1);
  f->SetNumResiduals(w->residuals());
  return f;
}

std::string suffix(std::size_t log, std::size_t logs) {
  return logs > 1 ? "[log " + std::to_string(log + 1) + "]" : "";
}

/// The doubles of a window's start state blocks: pose (quaternion x, y, z,
/// w and position, on SO3xR3Manifold) and velocity (v_E, omega_B).
constexpr std::size_t kPoseSize = 7, kVelocitySize = 6;

}  // namespace

struct OutputErrorStorage {
  /// Every window with its parameter blocks (the raw residuals of the report).
  std::vector<std::pair<std::shared_ptr<const Window>, std::vector<double*>>> windows;
};

namespace {

/// The commanded rotor speeds of a log's samples: the actuator map's speed of
/// each rotor's command (and battery voltage), signed by the rotor's spin.
std::vector<Eigen::Vector4d> commandedSpeeds(const FlightData& d, const ActuatorMap& map,
                                             const quad::VehicleParams& vehicle) {
  std::vector<Eigen::Vector4d> u(d.size());
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double vbat = map.needsVoltage() ? d.battery_voltage[i] : 0.0;
    for (int r = 0; r < 4; ++r) {
      const double speed = map.evaluate(d.command[i](r), vbat);
      if (!std::isfinite(speed))
        detail::throwInvalid(d.source, ": output error: the actuator map gives a rotor speed of ", speed,
                             " for the command ", d.command[i](r), " of rotor ", r + 1, " at t = ", d.t[i], " s");
      u[i](r) = static_cast<double>(vehicle.rotors[static_cast<std::size_t>(r)].spin) * std::max(speed, 0.0);
    }
  }
  return u;
}

}  // namespace

Problem Problem::outputError(std::vector<FlightData> logs, const quad::VehicleParams& vehicle,
                             const ProblemOptions& options, const OutputErrorOptions& oe) {
  vehicle.validate();
  internal::checkFreeNames(options.free, {"k2", "kappa", "mass", "Jxx", "Jyy", "Jzz", "drag_x", "drag_y", "drag_z",
                                          "motor_tau", "gyro_bias"},
                           "output error");
  const bool by_command = oe.actuator_map.has_value();
  const double tau0 = vehicle.motor_time_constant;
  const bool tau_free = std::find(options.free.begin(), options.free.end(), "motor_tau") != options.free.end();
  const bool lag = by_command && tau0 > 0.0;
  if (by_command) {
    oe.actuator_map->validate();
    if (oe.actuator_map->output != ActuatorMap::Output::kRotorSpeed)
      detail::throwInvalid("output error: the actuator map's output is '", outputName(oe.actuator_map->output),
                           "'; the windows are driven by rotor speeds, so it must be 'rotor_speed'");
    for (bool f : oe.actuator_map->free)
      if (f)
        detail::throwInvalid("output error: the actuator map's coefficients must be fixed here (estimating them "
                             "in the output error is not implemented; the thrust stand fits them)");
  }
  if (tau_free && !lag)
    detail::throwInvalid("output error: 'motor_tau' can be estimated only for windows driven by commands "
                         "(OutputErrorOptions::actuator_map) and from a positive initial motor_time_constant "
                         "of the vehicle (it is ", tau0, " s)");
  if (!(oe.command_history >= 0) || !std::isfinite(oe.command_history))
    detail::throwInvalid("output error: command_history ", oe.command_history, " s must be >= 0");
  if (logs.empty()) detail::throwInvalid("output error: no logs");
  // The window sandwich takes the estimating equations of least squares: with
  // a robust loss its bread would need the loss's second derivative (the
  // windows' robustified residuals give rho'^2 r^2 / rho instead of
  // rho' + 2 rho'' r^2), so its sigma would be biased (low, for Cauchy at its
  // default scale: about 16 % on Gaussian residuals). Refused, not approximated.
  if (oe.window_sandwich && options.loss != Loss::kNone)
    detail::throwInvalid("output error: window_sandwich needs loss 'none' (the sandwich is for least squares; with a "
                         "robust loss its standard deviations would be biased), got loss '", lossName(options.loss),
                         "'");
  methodInfo(oe.integrator);  // an unknown name lists the registry
  if (std::find(kOutputErrorMethods.begin(), kOutputErrorMethods.end(), oe.integrator) == kOutputErrorMethods.end())
    detail::throwInvalid("output error: integrator '", oe.integrator,
                         "' cannot be used (adaptive step control and the double-only baselines are not "
                         "differentiable with Jets); use one of: ", outputErrorMethodList());
  if (!(oe.window > 0) || !std::isfinite(oe.window))
    detail::throwInvalid("output error: the window ", oe.window, " s must be positive");
  if (!(oe.step >= 0) || !std::isfinite(oe.step)) detail::throwInvalid("output error: step ", oe.step, " must be >= 0");
  auto impl = std::make_unique<Impl>();
  Core& c = impl->core;
  c.method = Method::kOutputError;
  c.options = options;
  c.vehicle = vehicle;
  c.integrator = oe.integrator;
  c.window = oe.window;
  // Channels: a channel is used when asked for and present in every log.
  bool use_s = oe.use_position, use_v = oe.use_velocity, use_q = oe.use_attitude, use_w = oe.use_body_rate;
  for (const FlightData& d : logs) {
    d.require({by_command ? Signal::kCommand : Signal::kRotorSpeed, Signal::kAttitude, Signal::kBodyRate,
               Signal::kPosition},
              by_command ? "output error driven by commands" : "output error");
    if (by_command && oe.actuator_map->needsVoltage())
      d.require({Signal::kBatteryVoltage}, "output error with a voltage-scaled actuator map");
    use_v = use_v && d.has(Signal::kVelocity);
  }
  if (!(use_s || use_v || use_q || use_w)) detail::throwInvalid("output error: no channel to fit");
  c.addChannel("position", "m", oe.position_sigma);
  c.addChannel("velocity", "m/s", oe.velocity_sigma);
  c.addChannel("attitude", "rad", oe.attitude_sigma);
  c.addChannel("body_rate", "rad/s", oe.body_rate_sigma);
  std::array<const Channel*, 4> ch = {&c.channels[0], &c.channels[1], &c.channels[2], &c.channels[3]};

  // Each log's windows: n_w samples spanning about oe.window, after the
  // n_hist samples of command history a lag needs for its start speeds.
  struct Layout {
    double dt;
    std::size_t n_w, n_hist;
  };
  std::vector<Layout> layouts;
  // Parameter blocks: the constants, motor_tau, per log mass and gyro
  // biases, per window its start state (one arena, in this order).
  std::size_t arena_size = internal::Core::kConstantBlocks + 1;
  for (const FlightData& d : logs) {
    const double dt = (d.t.back() - d.t.front()) / static_cast<double>(d.size() - 1);
    const std::size_t n_w = static_cast<std::size_t>(std::llround(oe.window / dt)) + 1;
    if (n_w < 3 || d.size() < n_w)
      detail::throwInvalid(d.source, ": the output-error window of ", oe.window, " s holds ", n_w,
                           " samples at this log's spacing of ", dt, " s, and the log has ", d.size(),
                           " (needs at least 3 per window and one window)");
    const double history = oe.command_history > 0 ? oe.command_history : kHistoryTaus * tau0;
    const std::size_t n_hist = lag ? static_cast<std::size_t>(std::ceil(history / dt - 1e-9)) : 0;
    if (n_hist + n_w > d.size())
      detail::throwInvalid(d.source, ": the output error's command history of ", history, " s (", n_hist,
                           " samples) and one window of ", n_w, " samples are longer than the log (", d.size(),
                           " samples)");
    layouts.push_back({dt, n_w, n_hist});
    arena_size += 4 + (d.size() - n_hist) / n_w * (kPoseSize + kVelocitySize);
  }
  c.arena.reserve(arena_size);
  const internal::Constants consts = c.addConstants();
  Param *k2 = consts.k2, *kappa = consts.kappa, *shared_mass = consts.mass;
  const std::array<Param*, 3>&J = consts.J, &D = consts.D;
  // The first-order motor lag [s]: a constant of the vehicle when the
  // windows are driven by commands with a lag, else fixed and unused.
  Param* tau = c.addParam("motor_tau", "s", tau0, tau0 > 0.0 ? tau0 : 1.0, true, "motor_tau");
  std::shared_ptr<const ceres::LossFunction> loss(c.makeLoss());
  constexpr double kGyroBiasScale = 0.01;  // [rad/s], a MEMS gyro's turn-on bias
  const char axis[3] = {'x', 'y', 'z'};
  auto storage = std::make_shared<OutputErrorStorage>();
  for (std::size_t l = 0; l < logs.size(); ++l) {
    const FlightData& d = logs[l];
    c.sources.push_back(d.source);
    Param* mass = shared_mass != nullptr ? shared_mass
                                         : c.addParam("mass" + suffix(l, logs.size()), "kg", vehicle.mass,
                                                      vehicle.mass, true, "mass");
    std::array<Param*, 3> gb{};
    for (int a = 0; a < 3; ++a)
      gb[static_cast<std::size_t>(a)] = c.addParam(std::string("gyro_bias_") + axis[a] + suffix(l, logs.size()),
                                                   "rad/s", 0.0, kGyroBiasScale, false, "gyro_bias");
    Param* blocks[kScalars] = {k2, kappa, mass, J[0], J[1], J[2], D[0], D[1], D[2], tau, gb[0], gb[1], gb[2]};
    // v_E(t0) is carried in the Jets only when the drag makes it act on the dynamics.
    bool velocity_in_jet = false;
    for (int a = 0; a < 3; ++a)
      velocity_in_jet = velocity_in_jet || D[static_cast<std::size_t>(a)]->free || vehicle.linear_drag(a) != 0.0;
    const double dt = layouts[l].dt;
    const std::size_t n_w = layouts[l].n_w, n_hist = layouts[l].n_hist;
    const std::vector<Eigen::Vector4d> speeds = by_command ? commandedSpeeds(d, *oe.actuator_map, vehicle)
                                                           : d.rotor_speed;
    for (std::size_t i0 = n_hist; i0 + n_w <= d.size(); i0 += n_w) {
      auto w = std::make_shared<Window>();
      w->method = oe.integrator;
      w->h = oe.step > 0 ? oe.step : dt;
      w->use_s = use_s;
      w->use_v = use_v;
      w->use_q = use_q;
      w->use_w = use_w;
      w->ch = ch;
      w->vehicle = vehicle;
      int next_block = 2, next_partial = kStartPartials + (velocity_in_jet ? 3 : 0);
      for (int i = 0; i < kScalars; ++i) {
        const std::size_t u = static_cast<std::size_t>(i);
        w->scale[u] = blocks[i]->scale;
        w->fixed[u] = blocks[i]->value();
        w->block[u] = blocks[i]->free ? next_block++ : -1;
        w->partial[u] = blocks[i]->free && i < kGx ? next_partial++ : -1;
      }
      w->velocity_in_jet = velocity_in_jet;
      w->partials = next_partial;
      w->small_jet = next_partial <= kSmallJet;
      for (int i = kMass; i < kGx; ++i) w->small_jet = w->small_jet && w->partial[static_cast<std::size_t>(i)] < 0;
      w->lag = lag;
      w->linear_hold = !oe.command_zero_order_hold;
      w->loss = loss;
      for (std::size_t i = i0 - n_hist; lag && i <= i0; ++i) {
        w->history_t.push_back(d.t[i]);
        w->history_u.push_back(speeds[i]);
      }
      for (std::size_t i = i0; i < i0 + n_w; ++i) {
        w->t.push_back(d.t[i]);
        w->rotor_speed.push_back(speeds[i]);
        w->s.push_back(d.s_E[i]);
        if (use_v) w->v.push_back(d.v_E[i]);
        w->q.push_back(d.q_EB[i]);
        w->omega.push_back(d.omega_B[i]);
      }
      double* pose = c.arena.allocate(kPoseSize);
      double* vel = c.arena.allocate(kVelocitySize);
      const Eigen::Quaterniond& q = d.q_EB[i0];
      const std::array<double, kPoseSize> pose0 = {q.x(), q.y(), q.z(), q.w(),
                                                   d.s_E[i0].x(), d.s_E[i0].y(), d.s_E[i0].z()};
      const Eigen::Vector3d v0 = use_v ? d.v_E[i0] : Eigen::Vector3d(
          (d.s_E[i0 + 1] - d.s_E[i0]) / (d.t[i0 + 1] - d.t[i0]));
      const std::array<double, kVelocitySize> vel0 = {v0.x(), v0.y(), v0.z(),
                                                      d.omega_B[i0].x(), d.omega_B[i0].y(), d.omega_B[i0].z()};
      std::copy(pose0.begin(), pose0.end(), pose);
      std::copy(vel0.begin(), vel0.end(), vel);
      std::vector<double*> ptrs = {pose, vel};
      for (Param* p : blocks)
        if (p->free) ptrs.push_back(p->x);
      internal::BlockRecord rec;
      // The loss is applied per residual inside the cost function (robustify).
      rec.id = c.problem.AddResidualBlock(makeCost(w, oe.numeric_diff), nullptr, ptrs);
      storage->windows.emplace_back(w, ptrs);
      c.problem.SetManifold(pose, new SO3xR3Manifold);
      c.nuisance_blocks.push_back(pose);
      c.nuisance_sizes.push_back(6);
      c.nuisance_blocks.push_back(vel);
      c.nuisance_sizes.push_back(6);
      const std::vector<int> per = [&] {
        std::vector<int> ids;
        if (use_s) ids.insert(ids.end(), {0, 0, 0});
        if (use_v) ids.insert(ids.end(), {1, 1, 1});
        if (use_q) ids.insert(ids.end(), {2, 2, 2});
        if (use_w) ids.insert(ids.end(), {3, 3, 3});
        return ids;
      }();
      for (int o : per) rec.channel_of_residual.insert(rec.channel_of_residual.end(), n_w, o);  // Window::row's order
      rec.series = static_cast<int>(l);
      c.blocks.push_back(std::move(rec));
      c.samples += n_w;
    }
  }
  c.keep_alive = storage;
  c.covariance_from_information = !oe.covariance_by_ceres;
  c.block_sandwich = oe.window_sandwich;
  if (oe.window_sandwich && storage->windows.size() < 2)
    detail::throwInvalid("output error: window_sandwich needs at least 2 windows, the logs give ",
                         storage->windows.size(), " of ", oe.window, " s");
  // The raw residuals (not robustified) per channel and log, in the order of
  // the blocks (Window::row's order within each).
  const Core* core = &c;
  const std::size_t n_logs = logs.size();
  c.raw_residuals = [core, st = storage.get(), n_logs]() {
    std::vector<std::vector<std::vector<double>>> out(core->channels.size(),
                                                      std::vector<std::vector<double>>(n_logs));
    std::vector<double> r;
    for (std::size_t b = 0; b < st->windows.size(); ++b) {
      const Window& w = *st->windows[b].first;
      r.assign(static_cast<std::size_t>(w.residuals()), 0.0);
      if (!windowResiduals<double>(w, windowInputs<double>(w, st->windows[b].second.data()), r.data()))
        throw std::runtime_error(
            "identification: a residual cannot be evaluated at the estimate (a window does not integrate, or a "
            "vehicle constant is outside its valid range)");
      const internal::BlockRecord& rec = core->blocks[b];
      for (std::size_t i = 0; i < r.size(); ++i) {
        const int channel = rec.channel_of_residual[i];
        out[static_cast<std::size_t>(channel)][static_cast<std::size_t>(rec.series)].push_back(
            r[i] / core->channels[static_cast<std::size_t>(channel)].weight);
      }
    }
    return out;
  };
  c.finalizeParams();
  return Problem(std::move(impl));
}

}  // namespace liedyn::ident
