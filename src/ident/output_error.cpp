// The output-error estimator by multiple shooting (liedyn/ident/estimators.hpp).
//
// The one translation unit with ceres::Jet through the integrators: the
// window cost is instantiated for double (the numeric-difference variant and
// the evaluation) and for one Jet size, kJetSize = 25 (pose 7 + velocity and
// rate 6 + nine constants + three gyro biases), over the fixed-step methods
// of the registry (integrate/registry.hpp) that the output error accepts.
#include <ceres/autodiff_cost_function.h>
#include <ceres/numeric_diff_cost_function.h>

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
/// costs about 45 s of compile time per compiler here (Jet of 25 and double;
/// all nine took 7.3 min of CPU for this file alone): Lie-Euler (order 1,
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

/// One window of one log: the samples it fits.
struct Window {
  std::vector<double> t;
  std::vector<Eigen::Vector4d> rotor_speed;
  std::vector<Eigen::Vector3d> s, v, omega;
  std::vector<Eigen::Quaterniond> q;
  double h = 0.0;
  std::string method;
  bool use_s = false, use_v = false, use_q = false, use_w = false;
  std::array<const Channel*, 4> ch{};  // position, velocity, attitude, body rate
  std::array<double, 12> scale{};      // of the scalar parameter blocks, in order
  quad::VehicleParams vehicle;
  int residualsPerSample() const { return 3 * (use_s + use_v + use_q + use_w); }
};

// Parameter blocks after pose (7) and velocity/rates (6).
enum Scalar { kK2, kKappa, kMass, kJx, kJy, kJz, kDx, kDy, kDz, kGx, kGy, kGz, kScalars };
constexpr int kJetSize = 7 + 6 + kScalars;
using Jet = ceres::Jet<double, kJetSize>;

template <typename Method, typename T>
bool integrateWindow(const Window& w, const quad::VehicleParamsT<T>& p, const State<SO3xR3<T>, 6>& y0,
                     const T* gyro_bias, T* r) {
  using Sys = quad::QuadcopterSystem<LoggedRotorSpeeds, T>;
  const Sys sys(p, LoggedRotorSpeeds{w.t.data(), w.rotor_speed.data(), w.t.size()});
  Method method{};
  State<SO3xR3<T>, 6> y = y0;
  const int per = w.residualsPerSample();
  const IntegrationSummary summary = method.solveOnGrid(
      sys, y, std::span<const double>(w.t), w.h, [&](std::size_t i, double, const State<SO3xR3<T>, 6>& yi) {
        T* ri = r + static_cast<std::ptrdiff_t>(i) * per;
        int k = 0;
        if (w.use_s) {
          const T wt = T(w.ch[0]->weight);
          for (int a = 0; a < 3; ++a) ri[k++] = wt * (yi.X.translation()(a) - w.s[i](a));
        }
        if (w.use_v) {
          const T wt = T(w.ch[1]->weight);
          for (int a = 0; a < 3; ++a) ri[k++] = wt * (yi.x(a) - w.v[i](a));
        }
        if (w.use_q) {
          const T wt = T(w.ch[2]->weight);
          const SO3<T> Rm = SO3<T>::fromQuaternionUnchecked(w.q[i].cast<T>());
          const Eigen::Matrix<T, 3, 1> e = yi.X.rotation().rminus(Rm);  // log(R_meas^-1 R), body frame
          for (int a = 0; a < 3; ++a) ri[k++] = wt * e(a);
        }
        if (w.use_w) {
          const T wt = T(w.ch[3]->weight);
          for (int a = 0; a < 3; ++a) ri[k++] = wt * (yi.x(3 + a) + gyro_bias[a] - w.omega[i](a));
        }
      });
  return summary.ok();
}

template <typename T>
bool dispatch(const Window& w, const quad::VehicleParamsT<T>& p, const State<SO3xR3<T>, 6>& y0, const T* gb, T* r) {
  const std::string& m = w.method;
  if (m == "lie-euler") return integrateWindow<LieEuler>(w, p, y0, gb, r);
  if (m == "cf4") return integrateWindow<CommutatorFree4>(w, p, y0, gb, r);
  return integrateWindow<Rkmk4>(w, p, y0, gb, r);  // "rkmk4" (checked at construction)
}

/// The residuals of one window (templated for AutoDiff and NumericDiff).
struct WindowCost {
  std::shared_ptr<const Window> w;

  template <typename T>
  bool operator()(T const* const* x, T* r) const {
    const T* pose = x[0];
    const T* vel = x[1];
    T th[kScalars];
    for (int i = 0; i < kScalars; ++i) th[i] = T(w->scale[static_cast<std::size_t>(i)]) * x[2 + i][0];
    quad::VehicleParamsT<T> p = w->vehicle.template cast<T>();
    p.k2 = th[kK2];
    p.k1 = th[kKappa] * th[kK2];
    p.mass = th[kMass];
    p.inertia = Eigen::Matrix<T, 3, 1>(th[kJx], th[kJy], th[kJz]);
    p.linear_drag = Eigen::Matrix<T, 3, 1>(th[kDx], th[kDy], th[kDz]);
    try {
      p.validate();  // a step that leaves the valid vehicles is infeasible
    } catch (const InvalidArgument&) {
      return false;
    }
    const Eigen::Quaternion<T> q = Eigen::Quaternion<T>(pose[3], pose[0], pose[1], pose[2]).normalized();
    State<SO3xR3<T>, 6> y0;
    y0.X = SO3xR3<T>::fromRotationTranslationUnchecked(SO3<T>::fromQuaternionUnchecked(q),
                                                       Eigen::Matrix<T, 3, 1>(pose[4], pose[5], pose[6]));
    for (int i = 0; i < 6; ++i) y0.x(i) = vel[i];
    const T gb[3] = {th[kGx], th[kGy], th[kGz]};
    try {
      return dispatch<T>(*w, p, y0, gb, r);
    } catch (const std::exception&) {
      return false;
    }
  }
};

/// WindowCost with the blocks one by one, as Ceres' fixed-size cost
/// functions call it: pose (7), velocity and rate (6), twelve scalars.
struct FixedWindowCost {
  WindowCost c;
  template <typename T>
  bool operator()(const T* p0, const T* p1, const T* a, const T* b, const T* cc, const T* d, const T* e,
                  const T* f, const T* g, const T* h, const T* i, const T* j, const T* k, const T* l,
                  T* r) const {
    const T* x[14] = {p0, p1, a, b, cc, d, e, f, g, h, i, j, k, l};
    return c.operator()<T>(x, r);
  }
};

ceres::CostFunction* makeCost(std::shared_ptr<const Window> w, bool numeric) {
  const int nr = static_cast<int>(w->t.size()) * w->residualsPerSample();
  if (numeric) {
    return new ceres::NumericDiffCostFunction<FixedWindowCost, ceres::CENTRAL, ceres::DYNAMIC, 7, 6, 1, 1, 1, 1,
                                              1, 1, 1, 1, 1, 1, 1, 1>(new FixedWindowCost{WindowCost{w}},
                                                                       ceres::TAKE_OWNERSHIP, nr);
  }
  return new ceres::AutoDiffCostFunction<FixedWindowCost, ceres::DYNAMIC, 7, 6, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1,
                                         1>(new FixedWindowCost{WindowCost{w}}, nr);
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
      for (int i = 0; i < kScalars; ++i) w->scale[static_cast<std::size_t>(i)] = blocks[i]->scale;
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
      for (Param* p : blocks) ptrs.push_back(&p->x);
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
      for (std::size_t i = 0; i < n_w; ++i) rec.channel_of_residual.insert(rec.channel_of_residual.end(), per.begin(), per.end());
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
