// The equation-error estimator (liedyn/ident/estimators.hpp): per sample the
// specific force (seed 000 eq 5.11, seed 001 eqs 47-49) and Euler's equation
// with the gyroscopic term (seed 000 eq 5.15d), residuals with analytic
// Jacobians (they are polynomials in the parameters).
#include <Eigen/Eigenvalues>

#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <algorithm>
#include <sstream>
#include <stdexcept>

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

/// Where the Savitzky-Golay fit of the readers' differentiator (preprocess.hpp's
/// weights, derivative 0) takes each sample's smoothed value from: the same
/// window placement at the ends as its derivative (the window shifted inside
/// the data, the fit evaluated at the sample's offset).
struct SmoothingPlan {
  std::size_t len = 0;
  std::vector<std::size_t> first;              ///< per sample: the window's first sample
  std::vector<std::vector<double>> weights;    ///< by the sample's offset in its window
  const std::vector<double>& at(std::size_t i) const { return weights[i - first[i]]; }

  SmoothingPlan(const SavitzkyGolayOptions& o, std::size_t n) {
    const int m = o.half_window;
    len = static_cast<std::size_t>(2 * m + 1);
    if (n < len) return;  // differentiate() has already rejected such a log
    weights.resize(len);
    for (int a = -m; a <= m; ++a) weights[static_cast<std::size_t>(a + m)] = savitzkyGolayWeights(m, o.order, 0, a);
    first.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      first[i] = std::min(i >= static_cast<std::size_t>(m) ? i - static_cast<std::size_t>(m) : 0, n - len);
  }
  bool usable() const { return !first.empty(); }
};

/// Each component of x smoothed by the SmoothingPlan.
/// `gain2`, when given, receives each sample's noise gain sum_k w_k^2 (the
/// variance of the smoothed value of white noise of unit variance).
template <int N>
void smooth(std::vector<Eigen::Matrix<double, N, 1>>& x, const SavitzkyGolayOptions& o,
            std::vector<double>* gain2 = nullptr) {
  const std::size_t n = x.size();
  const SmoothingPlan plan(o, n);
  if (!plan.usable()) return;
  std::vector<Eigen::Matrix<double, N, 1>> out(n);
  if (gain2 != nullptr) gain2->assign(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<double>& w = plan.at(i);
    Eigen::Matrix<double, N, 1> s = Eigen::Matrix<double, N, 1>::Zero();
    double g2 = 0.0;
    for (std::size_t k = 0; k < plan.len; ++k) {
      s += w[k] * x[plan.first[i] + k];
      g2 += w[k] * w[k];
    }
    out[i] = s;
    if (gain2 != nullptr) (*gain2)[i] = g2;
  }
  x = std::move(out);
}

// ---------------------------------------------------------------------------
// Logs with commands through an actuator map (EquationErrorOptions::actuator_map):
// the rotor speeds are functions of the map's coefficients and motor_tau,
// evaluated with ceres::Jet inside the residual.

constexpr int kMapSlots = kMaxEstimatedMapCoefficients + 1;  // + motor_tau
constexpr int kJetSize = kBlocks + kMapSlots;
using MapJet = ceres::Jet<double, kJetSize>;

/// The raw residuals of SampleCost (the same equations), on any scalar,
/// with the rotor regressors U = sum u, A = sum r_y u, B = -sum r_x u,
/// C = -sum spin u given.
template <typename T>
void rawResiduals(const std::array<T, kBlocks>& th, const T& U, const T& A, const T& B, const T& C,
                  const Eigen::Vector3d& w, const Eigen::Vector3d& wd, const Eigen::Vector3d& f,
                  const Eigen::Vector3d& vB, bool lateral, T* raw) {
  const T &k2 = th[kK2], &kappa = th[kKappa], &m = th[kMass];
  const T &Jx = th[kJx], &Jy = th[kJy], &Jz = th[kJz];
  raw[0] = f.z() - th[kBz] - (k2 * U - th[kDz] * vB.z()) / m;
  const T gx = w.y() * w.z() * (Jz - Jy), gy = w.z() * w.x() * (Jx - Jz), gz = w.x() * w.y() * (Jy - Jx);
  raw[1] = wd.x() + (gx - k2 * A) / Jx;
  raw[2] = wd.y() + (gy - k2 * B) / Jy;
  raw[3] = wd.z() + (gz - k2 * kappa * C) / Jz;
  if (lateral) {
    raw[4] = f.x() - th[kBx] + th[kDx] * vB.x() / m;
    raw[5] = f.y() - th[kBy] + th[kDy] * vB.y() / m;
  }
}

/// One log driven by commands: what the residual needs, precomputed where
/// it does not depend on the parameters.
struct MapLog {
  const ActuatorMap* map = nullptr;
  std::vector<Eigen::Vector4d> command;
  std::vector<double> voltage;  ///< empty unless the map scales with it
  std::vector<double> t;
  std::array<double, 4> spin{};
  std::array<Eigen::Vector3d, 4> position{};
  bool lag = false;
  std::unique_ptr<SmoothingPlan> smoothing;  ///< null: regressors as logged
  std::vector<std::size_t> kept;             ///< sample indices in the residual
  std::vector<Eigen::Vector3d> w, wdot, f, vB;  ///< per kept sample
  bool lateral = false;
  int nr = 4;                     ///< residuals per sample
  int series = 0;                 ///< the log's index
  std::array<const Channel*, 6> ch{};
  std::array<double, kBlocks> scale{};
  std::vector<double> map_scale;  ///< of the coefficients, then motor_tau
  std::vector<double> sqrt_w;     ///< reweighting (robust loss) per residual
  std::vector<double*> blocks;    ///< the parameter blocks, in the cost's order

  std::size_t coefficients() const { return map->coefficients.size(); }

  /// Raw residuals (nr per kept sample, sample-major) and, when `jac`, their
  /// derivatives d raw / d theta (unscaled), kJetSize per residual.
  void evaluate(double const* const* x, double* raw, double* jac) const {
    std::array<MapJet, kBlocks> th;
    for (int b = 0; b < kBlocks; ++b) th[static_cast<std::size_t>(b)] = MapJet(scale[static_cast<std::size_t>(b)] * x[b][0], b);
    const std::size_t nc = coefficients();
    std::array<MapJet, kMaxEstimatedMapCoefficients> c;
    for (std::size_t k = 0; k < nc; ++k)
      c[k] = MapJet(map_scale[k] * x[kBlocks + static_cast<int>(k)][0], kBlocks + static_cast<int>(k));
    const MapJet tau = lag ? MapJet(map_scale[nc] * x[kBlocks + static_cast<int>(nc)][0], kBlocks + static_cast<int>(nc))
                           : MapJet(0.0);
    // Rotor speeds: the map's output (never negative), lagged, signed.
    const std::size_t n = command.size();
    std::vector<std::array<MapJet, 4>> speed(n);
    std::array<MapJet, 4> cmd_prev{}, lagged{};
    for (std::size_t i = 0; i < n; ++i) {
      const double vb = voltage.empty() ? 0.0 : voltage[i];
      std::array<MapJet, 4> cmd;
      for (std::size_t k = 0; k < 4; ++k) {
        cmd[k] = map->evaluate<MapJet>(command[i](static_cast<int>(k)), vb, c.data());
        if (cmd[k].a < 0) cmd[k] = MapJet(0.0);
      }
      if (!lag || i == 0) {
        lagged = cmd;
      } else {
        // Exact discretisation of d/dt phi = (phi_cmd - phi)/tau with the
        // command of t_(i-1) held over [t_(i-1), t_i].
        const MapJet a = exp(MapJet(-(t[i] - t[i - 1])) / tau);
        for (std::size_t k = 0; k < 4; ++k) lagged[k] = a * lagged[k] + (1.0 - a) * cmd_prev[k];
      }
      cmd_prev = cmd;
      for (std::size_t k = 0; k < 4; ++k) speed[i][k] = spin[k] * lagged[k];
    }
    for (std::size_t q = 0; q < kept.size(); ++q) {
      const std::size_t i = kept[q];
      MapJet U(0.0), A(0.0), B(0.0), C(0.0);
      for (std::size_t k = 0; k < 4; ++k) {
        MapJet s(0.0);
        if (smoothing) {
          const std::vector<double>& wt = smoothing->at(i);
          for (std::size_t j = 0; j < smoothing->len; ++j) s += wt[j] * speed[smoothing->first[i] + j][k];
        } else {
          s = speed[i][k];
        }
        const MapJet u = spin[k] * (s.a < 0 ? -s : s) * s;  // spin |phi_dot| phi_dot
        U += u;
        A += position[k].y() * u;
        B -= position[k].x() * u;
        C -= spin[k] * u;
      }
      std::array<MapJet, 6> r;
      rawResiduals<MapJet>(th, U, A, B, C, w[q], wdot[q], f[q], vB[q], lateral, r.data());
      for (int j = 0; j < nr; ++j) {
        const std::size_t row = q * static_cast<std::size_t>(nr) + static_cast<std::size_t>(j);
        raw[row] = r[static_cast<std::size_t>(j)].a;
        if (jac != nullptr)
          for (int b = 0; b < kJetSize; ++b) jac[row * kJetSize + static_cast<std::size_t>(b)] = r[static_cast<std::size_t>(j)].v(b);
      }
    }
  }
};

/// The residual block of one MapLog: weight * sqrt(w) * raw per residual.
class MapLogCost final : public ceres::CostFunction {
 public:
  explicit MapLogCost(const MapLog* log) : log_(log) {
    set_num_residuals(static_cast<int>(log->kept.size()) * log->nr);
    for (std::size_t b = 0; b < log->blocks.size(); ++b) mutable_parameter_block_sizes()->push_back(1);
  }

  bool Evaluate(double const* const* x, double* r, double** jac) const override {
    const std::size_t rows = static_cast<std::size_t>(num_residuals());
    std::vector<double> d;
    if (jac != nullptr) d.resize(rows * kJetSize);
    log_->evaluate(x, r, jac != nullptr ? d.data() : nullptr);
    for (std::size_t row = 0; row < rows; ++row) {
      const double wt = log_->ch[row % static_cast<std::size_t>(log_->nr)]->weight * log_->sqrt_w[row];
      r[row] *= wt;
      if (jac == nullptr) continue;
      for (std::size_t b = 0; b < log_->blocks.size(); ++b) {
        if (jac[b] == nullptr) continue;
        // Slot of block b in the Jet: the 12 of `Block`, then c_0 .. c_n, then motor_tau.
        const double sc = b < kBlocks ? log_->scale[b] : log_->map_scale[b - kBlocks];
        jac[b][row] = wt * d[row * kJetSize + b] * sc;
      }
    }
    return std::all_of(r, r + rows, [](double v) { return std::isfinite(v); });
  }

 private:
  const MapLog* log_;
};

struct MapStore {
  std::vector<std::unique_ptr<MapLog>> logs;
  bool refitted = false;  ///< after the refit, raw residuals of the inliers only
};

/// Raw residuals of a MapLog at the parameters' current values.
std::vector<double> currentRaw(const MapLog& m) {
  std::vector<const double*> x;
  for (double* p : m.blocks) x.push_back(p);
  std::vector<double> raw(m.kept.size() * static_cast<std::size_t>(m.nr));
  m.evaluate(x.data(), raw.data(), nullptr);
  return raw;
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
  bool refitted = false;  ///< after the refit, raw residuals of the inliers only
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

/// rho'(t^2) of t = r / sigma: Huber min(1, k / |t|), Cauchy 1 / (1 + t^2 / k^2).
double robustWeight(double t, double k, bool huber) {
  return huber ? (std::abs(t) <= k ? 1.0 : k / std::abs(t)) : 1.0 / (1.0 + t * t / (k * k));
}

/// P(chi2_k > x) for even k: e^(-x/2) sum_{j < k/2} (x/2)^j / j! (for even
/// degrees of freedom the chi-square is an Erlang distribution, whose
/// survival function is this Poisson sum: Abramowitz & Stegun, sec. 26.4,
/// the chi-square's relation to the Poisson distribution).
double chiSquareTail(int k, double x) {
  if (k <= 0 || k % 2 != 0) throw std::logic_error("chiSquareTail: even degrees of freedom only");
  const double h = 0.5 * x;
  double term = 1.0, sum = 1.0;
  for (int j = 1; j < k / 2; ++j) sum += (term *= h / j);
  return std::exp(-h) * sum;
}

/// x with tail(x) = alpha for a decreasing tail function, by bisection
/// (to the double's resolution; [0, hi] must contain it).
template <typename Tail>
double upperQuantile(Tail tail, double alpha, double hi) {
  double lo = 0.0;
  for (int it = 0; it < 200 && hi - lo > 1e-14 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (tail(mid) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Brackets of the cutoffs: chi2_6 at 1 - 1e-12 is about 74, |z| at 1e-12
// about 7.1; the refit's tail probabilities are far larger.
constexpr double kChiSquareBracket = 200.0;
constexpr double kNormalBracket = 40.0;

/// The cutoff of EquationErrorOptions::refit_rule for a sample of n_c
/// channels: pooled, chi2_(n_c) at kRefitQuantile (t^2 = sum of n_c
/// squared standard normals); per channel, |z| with P(|z| > cutoff) =
/// (1 - kRefitQuantile) / n_c (Bonferroni: a clean sample keeps all its
/// channels with probability at least kRefitQuantile).
double refitCutoff(EquationErrorOptions::RefitRule rule, int n_c) {
  const double alpha = 1.0 - kRefitQuantile;
  if (rule == EquationErrorOptions::RefitRule::kPooled)
    return upperQuantile([n_c](double x) { return chiSquareTail(n_c, x); }, alpha, kChiSquareBracket);
  return upperQuantile([](double z) { return std::erfc(z / std::sqrt(2.0)); }, alpha / n_c, kNormalBracket);
}

/// Flags the outliers of one log from its standardised residuals t (n_c per
/// sample, sample-major): keep[row] = 0 for a rejected residual, 1 for the
/// others; adds the counts to `out`.
void flagOutliers(const std::vector<double>& t, int n_c, EquationErrorOptions::RefitRule rule, double cutoff,
                  std::vector<double>& keep, internal::Core::RefitResult& out) {
  const std::size_t nc = static_cast<std::size_t>(n_c), n = t.size() / nc;
  keep.assign(t.size(), 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    bool any = false;
    if (rule == EquationErrorOptions::RefitRule::kPooled) {
      double t2 = 0.0;
      for (std::size_t c = 0; c < nc; ++c) t2 += t[i * nc + c] * t[i * nc + c];
      if (t2 > cutoff) {
        any = true;
        for (std::size_t c = 0; c < nc; ++c) keep[i * nc + c] = 0.0;
        out.rejected_residuals += nc;
      }
    } else {
      for (std::size_t c = 0; c < nc; ++c)
        if (std::abs(t[i * nc + c]) > cutoff) {
          any = true;
          keep[i * nc + c] = 0.0;
          ++out.rejected_residuals;
        }
    }
    if (any) ++out.rejected_samples;
  }
}

/// The hooks of an estimator whose residuals are not one Ceres block per
/// sample (Core::raw_residuals, Core::before_pass, Core::refit): `raw(visit)`
/// calls visit(channel, series, r) for every raw residual in time order;
/// `reweight(k, huber)` sets the robust weights from the current residuals
/// (iteratively reweighted least squares, only with a robust loss);
/// `refit()` flags the outliers and sets 0/1 weights
/// (EquationErrorOptions::refit_inliers; only with a robust loss and `refit`).
template <typename Raw, typename Reweight, typename Refit>
void installHooks(Core& c, std::shared_ptr<void> store, std::size_t n_logs, Raw raw, Reweight reweight,
                  bool refit, Refit do_refit) {
  c.keep_alive = std::move(store);
  Core* core = &c;
  c.raw_residuals = [core, n_logs, raw]() {
    std::vector<std::vector<std::vector<double>>> out(core->channels.size(),
                                                      std::vector<std::vector<double>>(n_logs));
    raw([&out](int channel, int series, double r) {
      out[static_cast<std::size_t>(channel)][static_cast<std::size_t>(series)].push_back(r);
    });
    return out;
  };
  if (c.options.loss == Loss::kNone) return;
  c.max_passes = kMaxReweightingPasses;
  c.before_pass = [core, reweight]() { reweight(core->lossScale(), core->options.loss == Loss::kHuber); };
  if (refit) c.refit = do_refit;
}

void installCompressedHooks(Core& c, const std::shared_ptr<CompressedStore>& store, std::size_t n_logs,
                            const EquationErrorOptions& ee) {
  c.sample_residuals = c.samples * c.channels.size();
  CompressedStore* st = store.get();
  const Core* core = &c;
  const bool per_sample = ee.robust_weight_per_sample;
  const EquationErrorOptions::RefitRule rule = ee.refit_rule;
  // Standardised residuals t_ic = r_ic / sigma_c of each log, sample-major
  // (n_c per sample), and the number of channels of each log.
  const auto standardised = [core, st](std::vector<std::vector<double>>& t, std::vector<int>& n_c) {
    const std::size_t logs = st->series.empty() ? 0 : static_cast<std::size_t>(st->series.back()->series) + 1;
    t.assign(logs, {});
    n_c.assign(logs, 0);
    for (const auto& cs : st->series) ++n_c[static_cast<std::size_t>(cs->series)];
    for (const auto& cs : st->series) {
      const std::size_t l = static_cast<std::size_t>(cs->series), nc = static_cast<std::size_t>(n_c[l]);
      std::vector<double>& tl = t[l];
      if (tl.empty()) tl.assign(cs->phi.size() * nc, 0.0);
      if (tl.size() != cs->phi.size() * nc) throw std::logic_error("equation error: channels of one log differ in samples");
      const Coeffs a = currentCoefficients(*cs);
      const double sigma = core->channels[static_cast<std::size_t>(cs->channel)].sigma;
      // Channels are added in Kind order, the same in every log: channel index = position in the sample.
      for (std::size_t i = 0; i < cs->phi.size(); ++i)
        tl[i * nc + static_cast<std::size_t>(cs->channel)] = cs->phi[i].dot(a) / sigma;
    }
  };
  installHooks(
      c, store, n_logs,
      [st](const auto& visit) {
        for (const auto& cs : st->series) {
          const Coeffs a = currentCoefficients(*cs);
          for (std::size_t i = 0; i < cs->phi.size(); ++i)
            if (!st->refitted || cs->w[i] > 0) visit(cs->channel, cs->series, cs->phi[i].dot(a));
        }
      },
      [core, st, per_sample, standardised](double k, bool huber) {
        if (!per_sample) {
          for (const auto& cs : st->series) {
            const Coeffs a = currentCoefficients(*cs);
            const double sigma = core->channels[static_cast<std::size_t>(cs->channel)].sigma;
            for (std::size_t i = 0; i < cs->phi.size(); ++i) cs->w[i] = robustWeight(cs->phi[i].dot(a) / sigma, k, huber);
            cs->factor();
          }
          return;
        }
        // One weight per sample from its standardised residuals in every
        // channel of its log, t_i^2 = (1/n_c) sum_c (r_ic / sigma_c)^2
        // (EquationErrorOptions::robust_weight_per_sample).
        std::vector<std::vector<double>> t;
        std::vector<int> n_c;
        standardised(t, n_c);
        for (const auto& cs : st->series) {
          const std::size_t l = static_cast<std::size_t>(cs->series), nc = static_cast<std::size_t>(n_c[l]);
          for (std::size_t i = 0; i < cs->phi.size(); ++i) {
            double t2 = 0.0;
            for (std::size_t j = 0; j < nc; ++j) t2 += t[l][i * nc + j] * t[l][i * nc + j];
            cs->w[i] = robustWeight(std::sqrt(t2 / static_cast<double>(nc)), k, huber);
          }
          cs->factor();
        }
      },
      ee.refit_inliers,
      [st, rule, standardised]() {
        std::vector<std::vector<double>> t;
        std::vector<int> n_c;
        standardised(t, n_c);
        Core::RefitResult out;
        std::vector<std::vector<double>> keep(t.size());
        for (std::size_t l = 0; l < t.size(); ++l) {
          out.cutoff = refitCutoff(rule, n_c[l]);
          flagOutliers(t[l], n_c[l], rule, out.cutoff, keep[l], out);
        }
        for (const auto& cs : st->series) {
          const std::size_t l = static_cast<std::size_t>(cs->series), nc = static_cast<std::size_t>(n_c[l]);
          for (std::size_t i = 0; i < cs->phi.size(); ++i) cs->w[i] = keep[l][i * nc + static_cast<std::size_t>(cs->channel)];
          cs->factor();
        }
        st->refitted = true;
        return out;
      });
}

/// The hooks of the actuator-map path (the same IRLS as the compressed form).
void installMapHooks(Core& c, const std::shared_ptr<MapStore>& store, std::size_t n_logs,
                     const EquationErrorOptions& ee) {
  MapStore* st = store.get();
  const Core* core = &c;
  const EquationErrorOptions::RefitRule rule = ee.refit_rule;
  installHooks(
      c, store, n_logs,
      [st](const auto& visit) {
        for (const auto& m : st->logs) {
          const std::vector<double> raw = currentRaw(*m);
          for (std::size_t row = 0; row < raw.size(); ++row)
            if (!st->refitted || m->sqrt_w[row] > 0)
              visit(static_cast<int>(row % static_cast<std::size_t>(m->nr)), m->series, raw[row]);
        }
      },
      [core, st](double k, bool huber) {
        for (const auto& m : st->logs) {
          const std::vector<double> raw = currentRaw(*m);
          for (std::size_t row = 0; row < raw.size(); ++row) {
            const double sigma = core->channels[row % static_cast<std::size_t>(m->nr)].sigma;
            m->sqrt_w[row] = std::sqrt(robustWeight(raw[row] / sigma, k, huber));
          }
        }
      },
      ee.refit_inliers,
      [core, st, rule]() {
        Core::RefitResult out;
        for (const auto& m : st->logs) {
          std::vector<double> t = currentRaw(*m);
          for (std::size_t row = 0; row < t.size(); ++row) t[row] /= core->channels[row % static_cast<std::size_t>(m->nr)].sigma;
          out.cutoff = refitCutoff(rule, m->nr);
          flagOutliers(t, m->nr, rule, out.cutoff, m->sqrt_w, out);
        }
        st->refitted = true;
        return out;
      });
}

std::string suffix(std::size_t log, std::size_t logs) {
  return logs > 1 ? "[log " + std::to_string(log + 1) + "]" : "";
}

}  // namespace

Problem Problem::equationError(std::vector<FlightData> logs, const quad::VehicleParams& vehicle,
                               const ProblemOptions& options, const EquationErrorOptions& ee) {
  vehicle.validate();
  const std::optional<ActuatorMap>& amap = ee.actuator_map;
  {
    std::vector<std::string> accepted = {"k2", "kappa", "mass", "Jxx", "Jyy", "Jzz", "drag_x", "drag_y", "drag_z",
                                         "accel_bias", "motor_tau"};
    const std::size_t nc = amap ? amap->coefficients.size() : 1;
    for (std::size_t k = 0; k < nc; ++k) accepted.push_back(actuatorCoefficientName(k));
    internal::checkFreeNames(options.free, accepted, "equation error");
  }
  const bool tau_free = std::find(options.free.begin(), options.free.end(), "motor_tau") != options.free.end();
  const bool lag = amap && (ee.motor_lag || tau_free);
  if (!amap) {
    for (const std::string& f : options.free)
      if (f == "motor_tau" || f.rfind("actuator_c", 0) == 0)
        detail::throwInvalid("equation error: '", f, "' is estimated only from logs with commands through an "
                             "actuator map (EquationErrorOptions::actuator_map; liedyn identify: a column map with "
                             "\"actuator_map\")");
    if (ee.motor_lag) detail::throwInvalid("equation error: motor_lag needs an actuator map (commands)");
  } else {
    amap->validate();
    if (amap->output != ActuatorMap::Output::kRotorSpeed)
      detail::throwInvalid("equation error: an actuator map with output 'thrust' is not supported; give one with "
                           "output 'rotor_speed'");
    if (amap->coefficients.size() > static_cast<std::size_t>(kMaxEstimatedMapCoefficients))
      detail::throwInvalid("equation error: the actuator map has ", amap->coefficients.size(),
                           " coefficients; at most ", kMaxEstimatedMapCoefficients, " are supported");
    if (ee.rotor_speed_relative_sigma > 0 || ee.torque_rows_in_rotor_units)
      detail::throwInvalid("equation error: rotor_speed_relative_sigma and torque_rows_in_rotor_units apply to "
                           "logged rotor speeds, not to commands through an actuator map");
    if (lag && !(vehicle.motor_time_constant > 0))
      detail::throwInvalid("equation error: the motor lag needs the vehicle's motor_time_constant > 0 as the "
                           "initial motor_tau (it is ", vehicle.motor_time_constant, ")");
  }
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
  auto map_store = std::make_shared<MapStore>();
  const bool compress = ee.compress && !amap;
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

  // Parameter blocks: the constants, the map's coefficients and motor_tau,
  // per log mass and accelerometer biases (one arena, in this order).
  c.arena.reserve(internal::Core::kConstantBlocks + (amap ? amap->coefficients.size() + 1 : 0) + 4 * logs.size());
  const internal::Constants consts = c.addConstants();
  // The actuator map's coefficients (shared by every log: one vehicle's
  // motors), each in units of its own size (a zero one in units of the
  // largest), then motor_tau.
  std::vector<Param*> map_params;
  if (amap) {
    double cmax = 0.0;
    for (double v : amap->coefficients) cmax = std::max(cmax, std::abs(v));
    const std::string unit = amap->voltage == ActuatorMap::Voltage::kScaleOutput ? "rad/s/V" : "rad/s";
    for (std::size_t k = 0; k < amap->coefficients.size(); ++k) {
      const double v = amap->coefficients[k];
      const double sc = v != 0.0 ? std::abs(v) : (cmax > 0.0 ? cmax : 1.0);
      Param* p = c.addParam(actuatorCoefficientName(k), unit, v, sc, false, actuatorCoefficientName(k));
      if (amap->free[k]) p->free = true;
      map_params.push_back(p);
    }
    if (lag)
      map_params.push_back(c.addParam("motor_tau", "s", vehicle.motor_time_constant, vehicle.motor_time_constant,
                                      true, "motor_tau"));
  }
  Param *k2 = consts.k2, *kappa = consts.kappa, *shared_mass = consts.mass;
  const std::array<Param*, 3>&J = consts.J, &D = consts.D;
  constexpr double kBiasScale = 0.1;  // [m/s^2], the size of a MEMS accelerometer's bias
  const char axis[3] = {'x', 'y', 'z'};

  for (std::size_t l = 0; l < logs.size(); ++l) {
    FlightData& d = logs[l];
    std::vector<Signal> need = {Signal::kBodyRate, Signal::kSpecificForce,
                                amap ? Signal::kCommand : Signal::kRotorSpeed};
    if (amap && amap->needsVoltage()) need.push_back(Signal::kBatteryVoltage);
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
      if ((compress || amap) && options.loss != Loss::kNone) {
        os << (ee.robust_weight_per_sample && compress ? "; robust loss, one weight per sample, by reweighting"
                                                       : "; robust loss per residual by reweighting");
        if (ee.refit_inliers)
          os << "; then outliers rejected ("
             << (ee.refit_rule == EquationErrorOptions::RefitRule::kPooled ? "pooled chi-square" : "per channel")
             << " at " << kRefitQuantile << ") and the inliers refitted without a loss";
      }
      if (amap) {
        os << "; rotor speeds from the commands through the actuator map (" << amap->coefficients.size()
           << " coefficients, evaluated in the residual, one block per log)";
        if (lag)
          os << "; first-order motor lag, exact over each sample spacing (" << mean_dt
             << " s) with the command held";
      }
      if (ee.torque_rows_in_rotor_units) os << "; torque rows in rotor units (reverse regression)";
      c.preprocessing = os.str();
    }
    std::vector<double> gain2;  // noise gain of the smoothed rotor speeds per sample
    if (ee.smooth_regressors) {
      smooth(d.omega_B, ee.differentiator);
      if (!amap) smooth(d.rotor_speed, ee.differentiator, &gain2);
    }
    std::unique_ptr<MapLog> mlog;
    if (amap) {
      mlog = std::make_unique<MapLog>();
      mlog->map = &*amap;
      mlog->command = d.command;
      if (amap->needsVoltage()) mlog->voltage = d.battery_voltage;
      mlog->t = d.t;
      for (std::size_t k = 0; k < 4; ++k) {
        mlog->spin[k] = vehicle.rotors[k].spin;
        mlog->position[k] = vehicle.rotors[k].position_B;
      }
      mlog->lag = lag;
      if (ee.smooth_regressors) mlog->smoothing = std::make_unique<SmoothingPlan>(ee.differentiator, d.size());
      mlog->lateral = lateral;
      mlog->nr = static_cast<int>(c.channels.size());
      mlog->series = static_cast<int>(l);
      mlog->ch = ch;
      for (std::size_t i = 0; i < d.size(); ++i) {
        if (!d.command[i].allFinite() || (!mlog->voltage.empty() && !std::isfinite(mlog->voltage[i])))
          detail::throwInvalid(d.source, ": the command or battery voltage at sample ", i, " is not finite");
      }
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
    for (Param* p : blocks) ptrs.push_back(p->x);
    // This log's channels (compressed formulation).
    std::vector<ChannelSeries*> series;
    if (compress) {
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
      if (mlog) {
        mlog->kept.push_back(i);
        mlog->w.push_back(d.omega_B[i]);
        mlog->wdot.push_back(wdot[i]);
        mlog->f.push_back(d.specific_force_B[i]);
        mlog->vB.push_back(need_velocity ? SO3d::fromQuaternionUnchecked(d.q_EB[i]).inverse().act(d.v_E[i])
                                         : Eigen::Vector3d::Zero());
        ++c.samples;
        continue;
      }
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
      if (compress) {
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
    if (mlog) {
      mlog->scale = scale;
      mlog->blocks = ptrs;
      for (Param* p : map_params) {
        mlog->map_scale.push_back(p->scale);
        mlog->blocks.push_back(p->x);
      }
      mlog->sqrt_w.assign(mlog->kept.size() * static_cast<std::size_t>(mlog->nr), 1.0);
      internal::BlockRecord rec;
      rec.id = c.problem.AddResidualBlock(new MapLogCost(mlog.get()), nullptr, mlog->blocks);
      rec.series = static_cast<int>(l);
      for (std::size_t q = 0; q < mlog->kept.size(); ++q)
        for (int j = 0; j < mlog->nr; ++j) rec.channel_of_residual.push_back(j);
      c.blocks.push_back(std::move(rec));
      map_store->logs.push_back(std::move(mlog));
    }
    for (ChannelSeries* cs : series) {
      cs->w.assign(cs->phi.size(), 1.0);
      cs->factor();
      c.problem.AddResidualBlock(new CompressedCost(cs, ch[static_cast<std::size_t>(cs->channel)], scale), nullptr, ptrs);
    }
  }
  if (compress) installCompressedHooks(c, store, logs.size(), ee);
  if (amap) installMapHooks(c, map_store, logs.size(), ee);
  c.finalizeParams();
  return Problem(std::move(impl));
}

}  // namespace liedyn::ident
