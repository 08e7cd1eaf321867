// The equation-error estimator (liedyn/ident/estimators.hpp): per sample the
// specific force (seed 000 eq 5.11, seed 001 eqs 47-49) and Euler's equation
// with the gyroscopic term (seed 000 eq 5.15d), residuals with analytic
// Jacobians (they are polynomials in the parameters).
#include <Eigen/Eigenvalues>

#include <array>
#include <cmath>
#include <memory>
#include <sstream>

#include "liedyn/core/error.hpp"
#include "liedyn/lie/so3.hpp"
#include "problem_impl.hpp"

namespace liedyn::ident {
namespace {

using internal::Channel;
using internal::Core;
using internal::Param;

// Parameter block order of a sample's cost function.
enum Block { kK2, kKappa, kMass, kJx, kJy, kJz, kDx, kDy, kDz, kBx, kBy, kBz, kBlocks };

/// What one sample contributes, precomputed from the log.
struct Sample {
  double U, A, B, C;            // sum u, sum r_y u, -sum r_x u, -sum spin u  (u = spin |w| w)
  Eigen::Vector3d w, wdot, f, vB;
};

class SampleCost final : public ceres::CostFunction {
 public:
  SampleCost(const Sample& s, const std::array<const Channel*, 6>& ch, const std::array<double, kBlocks>& scale,
             bool lateral)
      : s_(s), ch_(ch), scale_(scale), lateral_(lateral) {
    set_num_residuals(lateral ? 6 : 4);
    for (int i = 0; i < kBlocks; ++i) mutable_parameter_block_sizes()->push_back(1);
  }

  bool Evaluate(double const* const* x, double* r, double** jac) const override {
    std::array<double, kBlocks> th;
    for (int i = 0; i < kBlocks; ++i) th[static_cast<std::size_t>(i)] = scale_[static_cast<std::size_t>(i)] * x[i][0];
    const double k2 = th[kK2], kappa = th[kKappa], m = th[kMass];
    const double Jx = th[kJx], Jy = th[kJy], Jz = th[kJz];
    const Eigen::Vector3d D(th[kDx], th[kDy], th[kDz]), b(th[kBx], th[kBy], th[kBz]);
    const Eigen::Vector3d& w = s_.w;
    const Eigen::Vector3d& wd = s_.wdot;
    const int nr = num_residuals();
    // raw residuals
    std::array<double, 6> raw{};
    raw[0] = s_.f.z() - b.z() - (k2 * s_.U - D.z() * s_.vB.z()) / m;
    // Euler's equation solved for the angular acceleration (rad/s^2), so
    // that its residual does not scale with J: (k2, m, J) -> s (k2, m, J)
    // then leaves every residual unchanged, as it leaves the physics.
    const double gx = w.y() * w.z() * (Jz - Jy), gy = w.z() * w.x() * (Jx - Jz), gz = w.x() * w.y() * (Jy - Jx);
    raw[1] = wd.x() + (gx - k2 * s_.A) / Jx;
    raw[2] = wd.y() + (gy - k2 * s_.B) / Jy;
    raw[3] = wd.z() + (gz - k2 * kappa * s_.C) / Jz;
    if (lateral_) {
      raw[4] = s_.f.x() - b.x() + D.x() * s_.vB.x() / m;
      raw[5] = s_.f.y() - b.y() + D.y() * s_.vB.y() / m;
    }
    for (int i = 0; i < nr; ++i) r[i] = ch_[static_cast<std::size_t>(i)]->weight * raw[static_cast<std::size_t>(i)];
    if (jac == nullptr) return true;
    // d raw / d theta, row per residual
    double d[6][kBlocks] = {};
    d[0][kK2] = -s_.U / m;
    d[0][kMass] = (k2 * s_.U - D.z() * s_.vB.z()) / (m * m);
    d[0][kDz] = s_.vB.z() / m;
    d[0][kBz] = -1.0;
    d[1][kK2] = -s_.A / Jx;
    d[1][kJx] = -(gx - k2 * s_.A) / (Jx * Jx);
    d[1][kJy] = -w.y() * w.z() / Jx;
    d[1][kJz] = w.y() * w.z() / Jx;
    d[2][kK2] = -s_.B / Jy;
    d[2][kJx] = w.z() * w.x() / Jy;
    d[2][kJy] = -(gy - k2 * s_.B) / (Jy * Jy);
    d[2][kJz] = -w.z() * w.x() / Jy;
    d[3][kK2] = -kappa * s_.C / Jz;
    d[3][kKappa] = -k2 * s_.C / Jz;
    d[3][kJx] = -w.x() * w.y() / Jz;
    d[3][kJy] = w.x() * w.y() / Jz;
    d[3][kJz] = -(gz - k2 * kappa * s_.C) / (Jz * Jz);
    if (lateral_) {
      d[4][kMass] = -D.x() * s_.vB.x() / (m * m);
      d[4][kDx] = s_.vB.x() / m;
      d[4][kBx] = -1.0;
      d[5][kMass] = -D.y() * s_.vB.y() / (m * m);
      d[5][kDy] = s_.vB.y() / m;
      d[5][kBy] = -1.0;
    }
    for (int j = 0; j < kBlocks; ++j) {
      if (jac[j] == nullptr) continue;
      for (int i = 0; i < nr; ++i)
        jac[j][i] = ch_[static_cast<std::size_t>(i)]->weight * d[i][j] * scale_[static_cast<std::size_t>(j)];
    }
    return true;
  }

 private:
  Sample s_;
  std::array<const Channel*, 6> ch_;
  std::array<double, kBlocks> scale_;
  bool lateral_;
};

/// Each component of x smoothed by the Savitzky-Golay fit of the readers'
/// differentiator (preprocess.hpp's weights, derivative 0), with the same
/// window placement at the ends as its derivative: the window shifted inside
/// the data and the fit evaluated at the sample's offset.
/// `gain2`, when given, receives each sample's noise gain sum_k w_k^2 (the
/// variance of the smoothed value of white noise of unit variance).
template <int N>
void smooth(std::vector<Eigen::Matrix<double, N, 1>>& x, const SavitzkyGolayOptions& o,
            std::vector<double>* gain2 = nullptr) {
  const int m = o.half_window;
  const std::size_t n = x.size();
  const std::size_t len = static_cast<std::size_t>(2 * m + 1);
  if (n < len) return;  // differentiate() has already rejected such a log
  std::vector<std::vector<double>> weights(len);
  for (int at = -m; at <= m; ++at) weights[static_cast<std::size_t>(at + m)] = savitzkyGolayWeights(m, o.order, 0, at);
  std::vector<Eigen::Matrix<double, N, 1>> out(n);
  if (gain2 != nullptr) gain2->assign(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j0 = std::min(i >= static_cast<std::size_t>(m) ? i - static_cast<std::size_t>(m) : 0, n - len);
    const std::vector<double>& w = weights[i - j0];
    Eigen::Matrix<double, N, 1> s = Eigen::Matrix<double, N, 1>::Zero();
    double g2 = 0.0;
    for (std::size_t k = 0; k < len; ++k) {
      s += w[k] * x[j0 + k];
      g2 += w[k] * w[k];
    }
    out[i] = s;
    if (gain2 != nullptr) (*gain2)[i] = g2;
  }
  x = std::move(out);
}

// ---------------------------------------------------------------------------
// The compressed formulation (EquationErrorOptions::compress).

/// The channels of the equation error, in the order they are added.
enum Kind { kFz, kWx, kWy, kWz, kFx, kFy };
constexpr int kMaxFeatures = 4;
using Coeffs = Eigen::Matrix<double, kMaxFeatures, 1>;
using CoeffJac = Eigen::Matrix<double, kMaxFeatures, kBlocks>;

int featureCount(int kind) { return kind == kFz ? 4 : 3; }

/// raw_kind = phi . a(theta); a and da/dtheta (unscaled theta, the 12
/// blocks of `Block`). The features: kFz (f_3, 1, sum u, v_B3);
/// kWx (domega_x, omega_y omega_z, sum r_y u); kWy (domega_y, omega_z
/// omega_x, -sum r_x u); kWz (domega_z, omega_x omega_y, -sum spin u);
/// kFx, kFy (f, 1, v_B) — the per-sample residuals of SampleCost, term by term.
void coefficients(int kind, const std::array<double, kBlocks>& th, Coeffs& a, CoeffJac* da, bool reverse) {
  const double k2 = th[kK2], kappa = th[kKappa], m = th[kMass];
  const double Jx = th[kJx], Jy = th[kJy], Jz = th[kJz];
  a.setZero();
  a(0) = 1.0;
  if (da != nullptr) da->setZero();
  if (reverse && (kind == kWx || kind == kWy || kind == kWz)) {
    // rho = regressor - (J_a domega_a + (J_c - J_b) omega_b omega_c) / q,
    // q = k2 (roll, pitch) or k2 kappa (yaw): a = (-J_a/q, -(J_c - J_b)/q, 1).
    const int ia = kind == kWx ? kJx : kind == kWy ? kJy : kJz;
    const int ic = kind == kWx ? kJz : kind == kWy ? kJx : kJy;  // + in the gyroscopic term
    const int ib = kind == kWx ? kJy : kind == kWy ? kJz : kJx;  // -
    const double q = kind == kWz ? k2 * kappa : k2;
    const double Ja = th[static_cast<std::size_t>(ia)];
    const double Jg = th[static_cast<std::size_t>(ic)] - th[static_cast<std::size_t>(ib)];
    a(0) = -Ja / q;
    a(1) = -Jg / q;
    a(2) = 1.0;
    if (da != nullptr) {
      (*da)(0, ia) = -1.0 / q;
      (*da)(1, ic) = -1.0 / q;
      (*da)(1, ib) = 1.0 / q;
      // d(-X/q)/dk2 = X/(q k2) (q is proportional to k2), and for kappa alike.
      (*da)(0, kK2) = Ja / (q * k2);
      (*da)(1, kK2) = Jg / (q * k2);
      if (kind == kWz) {
        (*da)(0, kKappa) = Ja / (q * kappa);
        (*da)(1, kKappa) = Jg / (q * kappa);
      }
    }
    return;
  }
  switch (kind) {
    case kFz:
      a(1) = -th[kBz];
      a(2) = -k2 / m;
      a(3) = th[kDz] / m;
      if (da != nullptr) {
        (*da)(1, kBz) = -1.0;
        (*da)(2, kK2) = -1.0 / m;
        (*da)(2, kMass) = k2 / (m * m);
        (*da)(3, kDz) = 1.0 / m;
        (*da)(3, kMass) = -th[kDz] / (m * m);
      }
      break;
    case kWx:
      a(1) = (Jz - Jy) / Jx;
      a(2) = -k2 / Jx;
      if (da != nullptr) {
        (*da)(1, kJz) = 1.0 / Jx;
        (*da)(1, kJy) = -1.0 / Jx;
        (*da)(1, kJx) = -(Jz - Jy) / (Jx * Jx);
        (*da)(2, kK2) = -1.0 / Jx;
        (*da)(2, kJx) = k2 / (Jx * Jx);
      }
      break;
    case kWy:
      a(1) = (Jx - Jz) / Jy;
      a(2) = -k2 / Jy;
      if (da != nullptr) {
        (*da)(1, kJx) = 1.0 / Jy;
        (*da)(1, kJz) = -1.0 / Jy;
        (*da)(1, kJy) = -(Jx - Jz) / (Jy * Jy);
        (*da)(2, kK2) = -1.0 / Jy;
        (*da)(2, kJy) = k2 / (Jy * Jy);
      }
      break;
    case kWz:
      a(1) = (Jy - Jx) / Jz;
      a(2) = -k2 * kappa / Jz;
      if (da != nullptr) {
        (*da)(1, kJy) = 1.0 / Jz;
        (*da)(1, kJx) = -1.0 / Jz;
        (*da)(1, kJz) = -(Jy - Jx) / (Jz * Jz);
        (*da)(2, kK2) = -kappa / Jz;
        (*da)(2, kKappa) = -k2 / Jz;
        (*da)(2, kJz) = k2 * kappa / (Jz * Jz);
      }
      break;
    default: {  // kFx, kFy
      const int b = kind == kFx ? kBx : kBy, dd = kind == kFx ? kDx : kDy;
      a(1) = -th[static_cast<std::size_t>(b)];
      a(2) = th[static_cast<std::size_t>(dd)] / m;
      if (da != nullptr) {
        (*da)(1, b) = -1.0;
        (*da)(2, dd) = 1.0 / m;
        (*da)(2, kMass) = -th[static_cast<std::size_t>(dd)] / (m * m);
      }
    }
  }
}

/// One channel of one log: its per-sample features, robust weights, and
/// the factor R with ||R a||^2 = a^T (sum_i w_i phi_i phi_i^T - C) a.
struct ChannelSeries {
  int kind = kFz, channel = 0, series = 0, p = 4;
  bool reverse = false;  ///< torque rows in rotor units (EquationErrorOptions)
  std::array<const Param*, kBlocks> params{};  ///< theta = params[b]->value()
  std::vector<Coeffs> phi;
  /// Variance of the rotor regressor (feature 2) per sample (empty: none).
  std::vector<double> regressor_var;
  std::vector<double> w;  ///< IRLS weights (1 without a robust loss)
  Eigen::Matrix4d R = Eigen::Matrix4d::Zero();
  int clamped = 0;  ///< eigenvalues of the corrected G below 0, set to 0

  void factor() {
    Eigen::Matrix4d G = Eigen::Matrix4d::Zero();
    double correction = 0.0;
    for (std::size_t i = 0; i < phi.size(); ++i) {
      G.noalias() += w[i] * phi[i] * phi[i].transpose();
      if (!regressor_var.empty()) correction += w[i] * regressor_var[i];
    }
    G(2, 2) -= correction;
    // Scaled to unit diagonal for the eigen-decomposition (the features
    // differ by orders of magnitude: rad/s^2 against (rad/s)^2 sums).
    Eigen::Vector4d d = Eigen::Vector4d::Ones();
    for (int j = 0; j < p; ++j) d(j) = G(j, j) > 0 ? 1.0 / std::sqrt(G(j, j)) : 1.0;
    const Eigen::Matrix4d Gs = d.asDiagonal() * G * d.asDiagonal();
    R.setZero();
    clamped = 0;
    // Only the leading p x p block is used (the others are 0 for p < 4).
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> e(Gs.topLeftCorner(p, p));
    for (int k = 0; k < p; ++k) {
      double lambda = e.eigenvalues()(k);
      if (lambda < 0) {
        ++clamped;
        lambda = 0.0;
      }
      for (int j = 0; j < p; ++j) R(k, j) = std::sqrt(lambda) * e.eigenvectors()(j, k) / d(j);
    }
  }
};

/// The residual block of one ChannelSeries: weight * R a(theta), p residuals.
class CompressedCost final : public ceres::CostFunction {
 public:
  CompressedCost(const ChannelSeries* cs, const Channel* ch, const std::array<double, kBlocks>& scale)
      : cs_(cs), ch_(ch), scale_(scale) {
    set_num_residuals(cs->p);
    for (int i = 0; i < kBlocks; ++i) mutable_parameter_block_sizes()->push_back(1);
  }

  bool Evaluate(double const* const* x, double* r, double** jac) const override {
    std::array<double, kBlocks> th;
    for (int i = 0; i < kBlocks; ++i) th[static_cast<std::size_t>(i)] = scale_[static_cast<std::size_t>(i)] * x[i][0];
    Coeffs a;
    CoeffJac da;
    coefficients(cs_->kind, th, a, jac != nullptr ? &da : nullptr, cs_->reverse);
    const int p = cs_->p;
    const double wt = ch_->weight;
    for (int k = 0; k < p; ++k) r[k] = wt * cs_->R.row(k).head(p).dot(a.head(p));
    if (jac == nullptr) return true;
    for (int j = 0; j < kBlocks; ++j) {
      if (jac[j] == nullptr) continue;
      for (int k = 0; k < p; ++k)
        jac[j][k] = wt * cs_->R.row(k).head(p).dot(da.col(j).head(p)) * scale_[static_cast<std::size_t>(j)];
    }
    return true;
  }

 private:
  const ChannelSeries* cs_;
  const Channel* ch_;
  std::array<double, kBlocks> scale_;
};

struct CompressedStore {
  std::vector<std::unique_ptr<ChannelSeries>> series;
};

Coeffs currentCoefficients(const ChannelSeries& cs) {
  std::array<double, kBlocks> th;
  for (int b = 0; b < kBlocks; ++b) th[static_cast<std::size_t>(b)] = cs.params[static_cast<std::size_t>(b)]->value();
  Coeffs a;
  coefficients(cs.kind, th, a, nullptr, cs.reverse);
  return a;
}

// At most this many reweighting passes (each a Ceres solve of a few
// 4-residual blocks); they stop earlier when no parameter moves by more
// than Core::pass_tolerance.
constexpr int kMaxReweightingPasses = 60;

void installCompressedHooks(Core& c, const std::shared_ptr<CompressedStore>& store, std::size_t n_logs) {
  c.keep_alive = store;
  c.sample_residuals = c.samples * c.channels.size();
  Core* core = &c;
  const CompressedStore* st = store.get();
  c.raw_residuals = [core, st, n_logs]() {
    std::vector<std::vector<std::vector<double>>> out(core->channels.size(),
                                                      std::vector<std::vector<double>>(n_logs));
    for (const auto& cs : st->series) {
      const Coeffs a = currentCoefficients(*cs);
      std::vector<double>& r = out[static_cast<std::size_t>(cs->channel)][static_cast<std::size_t>(cs->series)];
      r.reserve(cs->phi.size());
      for (const Coeffs& f : cs->phi) r.push_back(f.dot(a));
    }
    return out;
  };
  if (c.options.loss == Loss::kNone) return;
  c.max_passes = kMaxReweightingPasses;
  c.before_pass = [core, st]() {
    const double k = core->lossScale();
    const bool huber = core->options.loss == Loss::kHuber;
    for (const auto& cs : st->series) {
      const Coeffs a = currentCoefficients(*cs);
      const double sigma = core->channels[static_cast<std::size_t>(cs->channel)].sigma;
      for (std::size_t i = 0; i < cs->phi.size(); ++i) {
        // rho'(t^2) of t = r / sigma: Huber min(1, k / |t|), Cauchy 1 / (1 + t^2 / k^2).
        const double t = cs->phi[i].dot(a) / sigma;
        cs->w[i] = huber ? (std::abs(t) <= k ? 1.0 : k / std::abs(t)) : 1.0 / (1.0 + t * t / (k * k));
      }
      cs->factor();
    }
  };
}

std::string suffix(std::size_t log, std::size_t logs) {
  return logs > 1 ? "[log " + std::to_string(log + 1) + "]" : "";
}

}  // namespace

Problem Problem::equationError(std::vector<FlightData> logs, const quad::VehicleParams& vehicle,
                               const ProblemOptions& options, const EquationErrorOptions& ee) {
  vehicle.validate();
  internal::checkFreeNames(options.free, {"k2", "kappa", "mass", "Jxx", "Jyy", "Jzz", "drag_x", "drag_y", "drag_z",
                                          "accel_bias"},
                           "equation error");
  if (logs.empty()) detail::throwInvalid("equation error: no logs");
  if (!(ee.specific_force_sigma > 0) || !(ee.body_rate_derivative_sigma > 0))
    detail::throwInvalid("equation error: the initial noise levels must be positive");
  if (!(ee.rotor_speed_relative_sigma >= 0) || !std::isfinite(ee.rotor_speed_relative_sigma))
    detail::throwInvalid("equation error: rotor_speed_relative_sigma = ", ee.rotor_speed_relative_sigma,
                         " must be >= 0 and finite");
  if (ee.torque_rows_in_rotor_units && !ee.compress)
    detail::throwInvalid("equation error: torque rows in rotor units need the compressed formulation (compress = true)");
  if (ee.rotor_speed_relative_sigma > 0 && !ee.compress)
    detail::throwInvalid("equation error: the errors-in-variables correction (rotor_speed_relative_sigma) needs "
                         "the compressed formulation (compress = true)");
  auto impl = std::make_unique<Impl>();
  Core& c = impl->core;
  auto store = std::make_shared<CompressedStore>();
  c.method = Method::kEquationError;
  c.options = options;
  c.vehicle = vehicle;
  const auto isFree = [&](const char* n) {
    return std::find(options.free.begin(), options.free.end(), n) != options.free.end();
  };
  const bool drag_free = isFree("drag_x") || isFree("drag_y") || isFree("drag_z");
  const bool lateral = isFree("drag_x") || isFree("drag_y") || isFree("accel_bias");
  const bool need_velocity = drag_free || vehicle.linear_drag.any();

  // Channels (initial noise levels; then estimated).
  const double sf = ee.specific_force_sigma, sw = ee.body_rate_derivative_sigma;
  c.addChannel("specific_force_z", "m/s^2", sf);
  if (ee.torque_rows_in_rotor_units) {
    // Initial levels: the angular-acceleration level times J / k2 (the
    // reverse residual is the forward one times -J/k2, or J/(k2 kappa)).
    const double k2 = vehicle.k2;
    c.addChannel("roll_rotor_regressor", "m (rad/s)^2", sw * vehicle.inertia(0) / k2);
    c.addChannel("pitch_rotor_regressor", "m (rad/s)^2", sw * vehicle.inertia(1) / k2);
    c.addChannel("yaw_rotor_regressor", "(rad/s)^2", sw * vehicle.inertia(2) / (k2 * vehicle.kappa()));
  } else {
    c.addChannel("angular_acceleration_x", "rad/s^2", sw);
    c.addChannel("angular_acceleration_y", "rad/s^2", sw);
    c.addChannel("angular_acceleration_z", "rad/s^2", sw);
  }
  if (lateral) {
    c.addChannel("specific_force_x", "m/s^2", sf);
    c.addChannel("specific_force_y", "m/s^2", sf);
  }
  std::array<const Channel*, 6> ch{};
  // Pointers are taken once every channel is in (the vector no longer grows).
  for (std::size_t i = 0; i < c.channels.size(); ++i) ch[i] = &c.channels[i];

  const internal::Constants consts = c.addConstants();
  Param *k2 = consts.k2, *kappa = consts.kappa, *shared_mass = consts.mass;
  const std::array<Param*, 3>&J = consts.J, &D = consts.D;
  constexpr double kBiasScale = 0.1;  // [m/s^2], the size of a MEMS accelerometer's bias
  const char axis[3] = {'x', 'y', 'z'};

  for (std::size_t l = 0; l < logs.size(); ++l) {
    FlightData& d = logs[l];
    std::vector<Signal> need = {Signal::kBodyRate, Signal::kSpecificForce, Signal::kRotorSpeed};
    if (need_velocity) {
      need.push_back(Signal::kVelocity);
      need.push_back(Signal::kAttitude);
    }
    d.require(need, "equation error");
    if (d.size() < 2 * ee.trim + 10)
      detail::throwInvalid(d.source, ": ", d.size(), " samples are too few for the equation error (trim ", ee.trim,
                           " at each end, then at least 10)");
    c.sources.push_back(d.source);
    // Savitzky-Golay needs uniform samples: a log whose spacing varies by
    // more than its tolerance is resampled onto its mean rate (stated in the
    // report).
    const double mean_dt = (d.t.back() - d.t.front()) / static_cast<double>(d.size() - 1);
    bool uniform = true;
    for (std::size_t i = 1; i < d.size() && uniform; ++i)
      uniform = std::abs(d.t[i] - d.t[i - 1] - mean_dt) <= ee.differentiator.uniform_tolerance * mean_dt;
    if (!uniform) d = resampleUniform(d, 1.0 / mean_dt);
    const Derivatives der = differentiate(d, ee.differentiator);
    const std::vector<Eigen::Vector3d>& wdot = der.omega_dot_B;
    if (l == 0) {
      std::ostringstream os;
      os << "domega/dt by Savitzky-Golay, degree " << ee.differentiator.order << ", " << 2 * ee.differentiator.half_window + 1
         << " samples (" << der.window_s << " s)"
         << (ee.smooth_regressors ? "; regressors smoothed by the same window" : "; regressors as logged")
         << (uniform ? "" : "; resampled onto the mean rate (non-uniform times)");
      if (ee.rotor_speed_relative_sigma > 0)
        os << "; errors-in-variables correction for rotor-speed noise " << ee.rotor_speed_relative_sigma
           << " (relative)";
      if (ee.compress && options.loss != Loss::kNone) os << "; robust loss per residual by reweighting";
      if (ee.torque_rows_in_rotor_units) os << "; torque rows in rotor units (reverse regression)";
      c.preprocessing = os.str();
    }
    std::vector<double> gain2;  // noise gain of the smoothed rotor speeds per sample
    if (ee.smooth_regressors) {
      smooth(d.omega_B, ee.differentiator);
      smooth(d.rotor_speed, ee.differentiator, &gain2);
    }
    Param* mass = shared_mass != nullptr ? shared_mass
                                         : c.addParam("mass" + suffix(l, logs.size()), "kg", vehicle.mass,
                                                      vehicle.mass, true, "mass");
    std::array<Param*, 3> bias{};
    for (int a = 0; a < 3; ++a)
      bias[static_cast<std::size_t>(a)] = c.addParam(std::string("accel_bias_") + axis[a] + suffix(l, logs.size()),
                                                     "m/s^2", 0.0, kBiasScale, false, "accel_bias");
    if (!lateral) bias[0]->free = bias[1]->free = false;  // not in the residuals
    std::array<double, kBlocks> scale{};
    Param* blocks[kBlocks] = {k2, kappa, mass, J[0], J[1], J[2], D[0], D[1], D[2], bias[0], bias[1], bias[2]};
    for (int i = 0; i < kBlocks; ++i) scale[static_cast<std::size_t>(i)] = blocks[i]->scale;
    std::vector<double*> ptrs;
    for (Param* p : blocks) ptrs.push_back(&p->x);
    // This log's channels (compressed formulation).
    std::vector<ChannelSeries*> series;
    if (ee.compress) {
      for (int k = 0; k < static_cast<int>(c.channels.size()); ++k) {
        store->series.push_back(std::make_unique<ChannelSeries>());
        ChannelSeries* cs = store->series.back().get();
        cs->kind = k;  // channels are added in Kind order
        cs->channel = k;
        cs->series = static_cast<int>(l);
        cs->p = featureCount(k);
        cs->reverse = ee.torque_rows_in_rotor_units;
        for (int b = 0; b < kBlocks; ++b) cs->params[static_cast<std::size_t>(b)] = blocks[b];
        series.push_back(cs);
      }
    }
    const double s_rel = ee.rotor_speed_relative_sigma;
    for (std::size_t i = ee.trim; i + ee.trim < d.size(); ++i) {
      if (!wdot[i].allFinite()) detail::throwInvalid(d.source, ": the body-rate derivative at sample ", i, " is not finite");
      Sample s{};
      s.U = s.A = s.B = s.C = 0.0;
      // Variances of the regressors from the telemetry noise: var(|w|) =
      // (s_rel |w|)^2 g^2 after smoothing, so var(u) = 4 w^2 var(|w|).
      double vU = 0.0, vA = 0.0, vB = 0.0;
      const double g2 = gain2.empty() ? 1.0 : gain2[i];
      for (int k = 0; k < 4; ++k) {
        const quad::Rotor& rot = vehicle.rotors[static_cast<std::size_t>(k)];
        const double w = d.rotor_speed[i](k);
        const double u = rot.spin * std::abs(w) * w;
        s.U += u;
        s.A += rot.position_B.y() * u;
        s.B -= rot.position_B.x() * u;
        s.C -= rot.spin * u;
        const double vu = 4.0 * s_rel * s_rel * g2 * w * w * w * w;
        vU += vu;
        vA += rot.position_B.y() * rot.position_B.y() * vu;
        vB += rot.position_B.x() * rot.position_B.x() * vu;
      }
      s.w = d.omega_B[i];
      s.wdot = wdot[i];
      s.f = d.specific_force_B[i];
      s.vB = need_velocity ? SO3d::fromQuaternionUnchecked(d.q_EB[i]).inverse().act(d.v_E[i]) : Eigen::Vector3d::Zero();
      ++c.samples;
      if (ee.compress) {
        const Eigen::Vector3d& w = s.w;
        for (ChannelSeries* cs : series) {
          Coeffs f = Coeffs::Zero();
          double var = -1.0;  // none
          switch (cs->kind) {
            case kFz: f << s.f.z(), 1.0, s.U, s.vB.z(); var = vU; break;
            case kWx: f << s.wdot.x(), w.y() * w.z(), s.A, 0.0; var = vA; break;
            case kWy: f << s.wdot.y(), w.z() * w.x(), s.B, 0.0; var = vB; break;
            case kWz: f << s.wdot.z(), w.x() * w.y(), s.C, 0.0; var = vU; break;
            case kFx: f << s.f.x(), 1.0, s.vB.x(), 0.0; break;
            default: f << s.f.y(), 1.0, s.vB.y(), 0.0; break;
          }
          cs->phi.push_back(f);
          if (s_rel > 0 && var >= 0) cs->regressor_var.push_back(var);
        }
        continue;
      }
      internal::BlockRecord rec;
      rec.id = c.problem.AddResidualBlock(new SampleCost(s, ch, scale, lateral), c.makeLoss(), ptrs);
      rec.channel_of_residual = lateral ? std::vector<int>{0, 1, 2, 3, 4, 5} : std::vector<int>{0, 1, 2, 3};
      rec.series = static_cast<int>(l);
      c.blocks.push_back(std::move(rec));
    }
    for (ChannelSeries* cs : series) {
      cs->w.assign(cs->phi.size(), 1.0);
      cs->factor();
      c.problem.AddResidualBlock(new CompressedCost(cs, ch[static_cast<std::size_t>(cs->channel)], scale), nullptr, ptrs);
    }
  }
  if (ee.compress) installCompressedHooks(c, store, logs.size());
  c.finalizeParams();
  return Problem(std::move(impl));
}

}  // namespace liedyn::ident
