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

/// Rotor speeds of a window, linear between the logged samples.
struct LoggedRotorSpeeds {
  const double* t = nullptr;
  const Eigen::Vector4d* w = nullptr;
  std::size_t n = 0;
  Eigen::Vector4d rotorSpeeds(double tq) const {
    if (tq <= t[0]) return w[0];
    if (tq >= t[n - 1]) return w[n - 1];
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(t, t + n, tq) - t) - 1;
    const double a = (tq - t[k]) / (t[k + 1] - t[k]);
    return (1 - a) * w[k] + a * w[k + 1];
  }
};


// The scalar parameters of a window, in this order: nine vehicle constants
// that flow through the integrator, then the three gyro biases, which enter
// only the body-rate residuals (additively).
enum ScalarIndex { kK2, kKappa, kMass, kJx, kJy, kJz, kDx, kDy, kDz, kGx, kGy, kGz, kScalars };

// Partials of the Jets (WindowCostFunction): the attitude's body-frame
// tangent (3) and omega_B (3) of the window start, then v_E (3) when the
// linear drag is free or nonzero, then the free vehicle constants. The two
// sizes instantiated (compile time, docs/performance.md):
//   kSmallJet =  8: 3 + 3 + k2, kappa (the usual fit);
//   kLargeJet = 18: 3 + 3 + 3 + all nine constants.
// A window uses the smaller one that holds its partials.
constexpr int kStartPartials = 6;
constexpr int kSmallJet = kStartPartials + 2;
constexpr int kLargeJet = kStartPartials + 3 + kGx;

/// One window of one log: the samples it fits, and where its parameters are.
struct Window {
  std::vector<double> t;
  std::vector<Eigen::Vector4d> rotor_speed;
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
  T theta[kGx];           // k2 .. drag_z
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

template <typename Method, typename T>
bool integrateWindow(const Window& w, const quad::VehicleParamsT<T>& p, const State<SO3xR3<T>, 6>& y0,
                     const double* gyro_bias, T* r) {
  using Sys = quad::QuadcopterSystem<LoggedRotorSpeeds, T>;
  const Sys sys(p, LoggedRotorSpeeds{w.t.data(), w.rotor_speed.data(), w.t.size()});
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
    const std::string& m = w.method;
    if (m == "lie-euler") return integrateWindow<LieEuler>(w, p, in.y0, in.gyro_bias, r);
    if (m == "cf4") return integrateWindow<CommutatorFree4>(w, p, in.y0, in.gyro_bias, r);
    return integrateWindow<Rkmk4>(w, p, in.y0, in.gyro_bias, r);  // "rkmk4" (checked at construction)
  } catch (const std::exception&) {
    return false;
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
    if (jacobians == nullptr) return windowResiduals<double>(*w_, windowInputs<double>(*w_, x), residuals);
    if (w_->partials <= kSmallJet) return evaluateWithJets<kSmallJet>(*w_, x, residuals, jacobians);
    return evaluateWithJets<kLargeJet>(*w_, x, residuals, jacobians);
  }

 private:
  std::shared_ptr<const Window> w_;
};

/// The same residuals for ceres::DynamicNumericDiffCostFunction.
struct NumericWindowCost {
  std::shared_ptr<const Window> w;
  bool operator()(double const* const* x, double* r) const {
    return windowResiduals<double>(*w, windowInputs<double>(*w, x), r);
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

/// Pose and velocity blocks of one window (owned by the Problem's Impl).
struct StartState {
  std::array<double, 7> pose;
  std::array<double, 6> vel;
};

}  // namespace

struct OutputErrorStorage {
  std::vector<std::unique_ptr<StartState>> starts;
};

Problem Problem::outputError(std::vector<FlightData> logs, const quad::VehicleParams& vehicle,
                             const ProblemOptions& options, const OutputErrorOptions& oe) {
  vehicle.validate();
  internal::checkFreeNames(options.free, {"k2", "kappa", "mass", "Jxx", "Jyy", "Jzz", "drag_x", "drag_y", "drag_z",
                                          "gyro_bias"},
                           "output error");
  if (logs.empty()) detail::throwInvalid("output error: no logs");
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
    d.require({Signal::kRotorSpeed, Signal::kAttitude, Signal::kBodyRate, Signal::kPosition}, "output error");
    use_v = use_v && d.has(Signal::kVelocity);
  }
  if (!(use_s || use_v || use_q || use_w)) detail::throwInvalid("output error: no channel to fit");
  c.addChannel("position", "m", oe.position_sigma);
  c.addChannel("velocity", "m/s", oe.velocity_sigma);
  c.addChannel("attitude", "rad", oe.attitude_sigma);
  c.addChannel("body_rate", "rad/s", oe.body_rate_sigma);
  std::array<const Channel*, 4> ch = {&c.channels[0], &c.channels[1], &c.channels[2], &c.channels[3]};

  const internal::Constants consts = c.addConstants();
  Param *k2 = consts.k2, *kappa = consts.kappa, *shared_mass = consts.mass;
  const std::array<Param*, 3>&J = consts.J, &D = consts.D;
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
    Param* blocks[kScalars] = {k2, kappa, mass, J[0], J[1], J[2], D[0], D[1], D[2], gb[0], gb[1], gb[2]};
    // v_E(t0) is carried in the Jets only when the drag makes it act on the dynamics.
    bool velocity_in_jet = false;
    for (int a = 0; a < 3; ++a)
      velocity_in_jet = velocity_in_jet || D[static_cast<std::size_t>(a)]->free || vehicle.linear_drag(a) != 0.0;
    // Windows of whole samples: n_w samples spanning about oe.window.
    const double dt = (d.t.back() - d.t.front()) / static_cast<double>(d.size() - 1);
    const std::size_t n_w = static_cast<std::size_t>(std::llround(oe.window / dt)) + 1;
    if (n_w < 3 || d.size() < n_w)
      detail::throwInvalid(d.source, ": the output-error window of ", oe.window, " s holds ", n_w,
                           " samples at this log's spacing of ", dt, " s, and the log has ", d.size(),
                           " (needs at least 3 per window and one window)");
    for (std::size_t i0 = 0; i0 + n_w <= d.size(); i0 += n_w) {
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
      for (std::size_t i = i0; i < i0 + n_w; ++i) {
        w->t.push_back(d.t[i]);
        w->rotor_speed.push_back(d.rotor_speed[i]);
        w->s.push_back(d.s_E[i]);
        if (use_v) w->v.push_back(d.v_E[i]);
        w->q.push_back(d.q_EB[i]);
        w->omega.push_back(d.omega_B[i]);
      }
      auto st = std::make_unique<StartState>();
      const Eigen::Quaterniond& q = d.q_EB[i0];
      st->pose = {q.x(), q.y(), q.z(), q.w(), d.s_E[i0].x(), d.s_E[i0].y(), d.s_E[i0].z()};
      const Eigen::Vector3d v0 = use_v ? d.v_E[i0] : Eigen::Vector3d(
          (d.s_E[i0 + 1] - d.s_E[i0]) / (d.t[i0 + 1] - d.t[i0]));
      st->vel = {v0.x(), v0.y(), v0.z(), d.omega_B[i0].x(), d.omega_B[i0].y(), d.omega_B[i0].z()};
      std::vector<double*> ptrs = {st->pose.data(), st->vel.data()};
      for (Param* p : blocks)
        if (p->free) ptrs.push_back(&p->x);
      internal::BlockRecord rec;
      rec.id = c.problem.AddResidualBlock(makeCost(w, oe.numeric_diff), c.makeLoss(), ptrs);
      c.problem.SetManifold(st->pose.data(), new SO3xR3Manifold);
      c.nuisance_blocks.push_back(st->pose.data());
      c.nuisance_sizes.push_back(6);
      c.nuisance_blocks.push_back(st->vel.data());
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
      storage->starts.push_back(std::move(st));
    }
  }
  c.keep_alive = storage;
  c.finalizeParams();
  return Problem(std::move(impl));
}

}  // namespace liedyn::ident
