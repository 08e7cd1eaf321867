// The static thrust-stand estimator (liedyn/ident/estimators.hpp):
//   T = k2 sum_i phi_dot_i^2 + T_0             (seed 001 eq 2; T_0 the load cell's tare)
//   Q = k1 sum_i spin_i phi_dot_i^2 + Q_0      (seed 001 eq 1, when the torque is measured)
// and the actuator map |phi_dot| = p(x), x = (pwm / 65535) vbat.
#include <Eigen/Dense>

#include <cmath>
#include <sstream>

#include "liedyn/core/error.hpp"
#include "problem_impl.hpp"

namespace liedyn::ident {
namespace {

using internal::Channel;
using internal::Core;
using internal::Param;

/// One stand sample: S = sum phi_dot^2, Sq = sum spin phi_dot^2.
class StandCost final : public ceres::CostFunction {
 public:
  StandCost(double S, double Sq, double T, double Q, bool torque, const Channel* ct, const Channel* cq,
            std::array<double, 4> scale)
      : S_(S), Sq_(Sq), T_(T), Q_(Q), torque_(torque), ct_(ct), cq_(cq), scale_(scale) {
    set_num_residuals(torque ? 2 : 1);
    for (int i = 0; i < 4; ++i) mutable_parameter_block_sizes()->push_back(1);  // k2, kappa, T0, Q0
  }
  bool Evaluate(double const* const* x, double* r, double** jac) const override {
    const double k2 = scale_[0] * x[0][0], kappa = scale_[1] * x[1][0];
    const double T0 = scale_[2] * x[2][0], Q0 = scale_[3] * x[3][0];
    r[0] = ct_->weight * (T_ - k2 * S_ - T0);
    if (torque_) r[1] = cq_->weight * (Q_ - kappa * k2 * Sq_ - Q0);
    if (jac == nullptr) return true;
    const double dT[4] = {-S_, 0.0, -1.0, 0.0};
    const double dQ[4] = {-kappa * Sq_, -k2 * Sq_, 0.0, -1.0};
    for (int j = 0; j < 4; ++j) {
      if (jac[j] == nullptr) continue;
      jac[j][0] = ct_->weight * dT[j] * scale_[static_cast<std::size_t>(j)];
      if (torque_) jac[j][1] = cq_->weight * dQ[j] * scale_[static_cast<std::size_t>(j)];
    }
    return true;
  }

 private:
  double S_, Sq_, T_, Q_;
  bool torque_;
  const Channel *ct_, *cq_;
  std::array<double, 4> scale_;
};

// Full scale of the Crazyflie's 16-bit PWM command.
constexpr double kPwmFullScale = 65535.0;
// Degree of the actuator-map polynomial: the rotor speed of a DC motor with
// a quadratic propeller load is concave in the applied voltage; a quadratic
// captures that over the stand's range (tests report the fit's RMS).
constexpr int kActuatorMapDegree = 2;

FittedActuatorMap fitActuatorMap(const FlightData& d) {
  std::vector<double> x, y;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (!(d.rotor_speed[i].cwiseAbs().minCoeff() > 0) || !(d.command[i](0) > 0)) continue;
    x.push_back(d.command[i].mean() / kPwmFullScale * d.battery_voltage[i]);
    y.push_back(d.rotor_speed[i].cwiseAbs().mean());
  }
  const int p = kActuatorMapDegree + 1;
  if (x.size() < static_cast<std::size_t>(p) + 2)
    detail::throwInvalid(d.source, ": only ", x.size(), " stand samples with every rotor turning; the actuator map needs ",
                         p + 2);
  Eigen::MatrixXd A(static_cast<Eigen::Index>(x.size()), p);
  Eigen::VectorXd b(static_cast<Eigen::Index>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    for (int j = 0; j < p; ++j) A(static_cast<Eigen::Index>(i), j) = std::pow(x[i], j);
    b(static_cast<Eigen::Index>(i)) = y[i];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::VectorXd c = qr.solve(b);
  const Eigen::VectorXd res = b - A * c;
  const double dof = static_cast<double>(x.size() - static_cast<std::size_t>(p));
  const double s2 = res.squaredNorm() / dof;
  const Eigen::MatrixXd cov = s2 * (A.transpose() * A).inverse();
  FittedActuatorMap f;
  f.map.output = ActuatorMap::Output::kRotorSpeed;
  f.map.voltage = ActuatorMap::Voltage::kScaleInput;
  f.map.command_offset = 0.0;
  f.map.command_scale = kPwmFullScale;
  for (int j = 0; j < p; ++j) {
    f.map.coefficients.push_back(c(j));
    f.map.free.push_back(false);
    f.sigma.push_back(std::sqrt(cov(j, j)));
  }
  f.map.validate();
  f.rms = std::sqrt(res.squaredNorm() / static_cast<double>(x.size()));
  f.samples = x.size();
  return f;
}

}  // namespace

Problem Problem::thrustStand(FlightData d, const quad::VehicleParams& vehicle, const ProblemOptions& options) {
  vehicle.validate();
  internal::checkFreeNames(options.free, {"k2", "kappa"}, "thrust stand");
  d.require({Signal::kThrust, Signal::kRotorSpeed}, "thrust stand");
  const bool torque = d.has(Signal::kTorque);
  if (!torque && std::find(options.free.begin(), options.free.end(), "kappa") != options.free.end())
    detail::throwInvalid(d.source, ": kappa needs the reaction torque, which this stand log does not have");
  if (d.size() < 5) detail::throwInvalid(d.source, ": ", d.size(), " stand samples are too few (at least 5)");
  auto impl = std::make_unique<Impl>();
  Core& c = impl->core;
  c.method = Method::kStatic;
  c.options = options;
  c.vehicle = vehicle;
  c.sources.push_back(d.source);
  // Initial noise levels: 1 gram-force and 1e-4 N m (then estimated).
  const int ct = c.addChannel("thrust", "N", 9.81e-3);
  const int cq = torque ? c.addChannel("torque", "N m", 1e-4) : -1;
  const Channel* pct = &c.channels[static_cast<std::size_t>(ct)];
  const Channel* pcq = torque ? &c.channels[static_cast<std::size_t>(cq)] : pct;
  c.arena.reserve(4);  // k2, kappa, thrust_offset, torque_offset
  Param* k2 = c.addParam("k2", "N/(rad/s)^2", vehicle.k2, vehicle.k2, true, "k2");
  Param* kappa = c.addParam("kappa", "m", vehicle.kappa(), vehicle.kappa(), true, "kappa");
  const double weight = vehicle.mass * vehicle.gravity;
  Param* T0 = c.addParam("thrust_offset", "N", 0.0, 0.01 * weight, false, "thrust_offset");
  Param* Q0 = c.addParam("torque_offset", "N m", 0.0, 1e-4, false, "torque_offset");
  T0->free = true;  // the load cell's tare is always a nuisance parameter
  Q0->free = torque;
  std::array<double, 4> scale = {k2->scale, kappa->scale, T0->scale, Q0->scale};
  std::vector<double*> ptrs = {k2->x, kappa->x, T0->x, Q0->x};
  for (std::size_t i = 0; i < d.size(); ++i) {
    double S = 0.0, Sq = 0.0;
    for (int k = 0; k < 4; ++k) {
      const double w = d.rotor_speed[i](k);
      S += w * w;
      Sq += vehicle.rotors[static_cast<std::size_t>(k)].spin * w * w;
    }
    internal::BlockRecord rec;
    rec.id = c.problem.AddResidualBlock(new StandCost(S, Sq, d.thrust[i], torque ? d.torque[i] : 0.0, torque, pct,
                                                      pcq, scale),
                                        c.makeLoss(), ptrs);
    rec.channel_of_residual = torque ? std::vector<int>{ct, cq} : std::vector<int>{ct};
    c.blocks.push_back(std::move(rec));
    ++c.samples;
  }
  c.finalizeParams();
  if (d.has(Signal::kCommand) && d.has(Signal::kBatteryVoltage)) impl->actuator_map = fitActuatorMap(d);
  return Problem(std::move(impl));
}

}  // namespace liedyn::ident
