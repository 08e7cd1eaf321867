// Implements liedyn/ident/flight_data.hpp.
#include "liedyn/ident/flight_data.hpp"

#include <cmath>

#include "liedyn/core/error.hpp"

namespace liedyn::ident {
namespace {

// A reader normalises every quaternion it reads; 1e-6 leaves room for a
// lossy 12-digit CSV and catches a quaternion that was never normalised.
constexpr double kQuaternionNormTolerance = 1e-6;

template <typename Vec>
void checkSeries(const FlightData& d, Signal s, const std::vector<Vec>& v) {
  if (v.empty()) return;
  if (v.size() != d.t.size())
    detail::throwInvalid(d.source, ": ", signalName(s), " has ", v.size(), " samples, time has ",
                         d.t.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    bool finite;
    if constexpr (std::is_same_v<Vec, double>)
      finite = std::isfinite(v[i]);
    else if constexpr (std::is_same_v<Vec, Eigen::Quaterniond>)
      finite = v[i].coeffs().allFinite();
    else
      finite = v[i].allFinite();
    if (!finite) detail::throwInvalid(d.source, ": ", signalName(s), " sample ", i, " is not finite");
  }
}

}  // namespace

std::string_view signalName(Signal s) {
  switch (s) {
    case Signal::kPosition: return "position";
    case Signal::kVelocity: return "velocity";
    case Signal::kAttitude: return "attitude";
    case Signal::kBodyRate: return "body_rate";
    case Signal::kSpecificForce: return "specific_force";
    case Signal::kRotorSpeed: return "rotor_speed";
    case Signal::kCommand: return "command";
    case Signal::kBatteryVoltage: return "battery_voltage";
    case Signal::kThrust: return "thrust";
    case Signal::kTorque: return "torque";
  }
  return "unknown signal";
}

bool FlightData::has(Signal s) const {
  if (t.empty()) return false;
  switch (s) {
    case Signal::kPosition: return !s_E.empty();
    case Signal::kVelocity: return !v_E.empty();
    case Signal::kAttitude: return !q_EB.empty();
    case Signal::kBodyRate: return !omega_B.empty();
    case Signal::kSpecificForce: return !specific_force_B.empty();
    case Signal::kRotorSpeed: return !rotor_speed.empty();
    case Signal::kCommand: return !command.empty();
    case Signal::kBatteryVoltage: return !battery_voltage.empty();
    case Signal::kThrust: return !thrust.empty();
    case Signal::kTorque: return !torque.empty();
  }
  return false;
}

void FlightData::validate() const {
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) detail::throwInvalid(source, ": time sample ", i, " is not finite");
    if (i > 0 && !(t[i] > t[i - 1]))
      detail::throwInvalid(source, ": time does not increase at sample ", i, " (", t[i - 1],
                           " then ", t[i], ")");
  }
  checkSeries(*this, Signal::kPosition, s_E);
  checkSeries(*this, Signal::kVelocity, v_E);
  checkSeries(*this, Signal::kAttitude, q_EB);
  checkSeries(*this, Signal::kBodyRate, omega_B);
  checkSeries(*this, Signal::kSpecificForce, specific_force_B);
  checkSeries(*this, Signal::kRotorSpeed, rotor_speed);
  checkSeries(*this, Signal::kCommand, command);
  checkSeries(*this, Signal::kBatteryVoltage, battery_voltage);
  checkSeries(*this, Signal::kThrust, thrust);
  checkSeries(*this, Signal::kTorque, torque);
  for (const auto& [name, v] : extra) {
    if (v.size() != t.size())
      detail::throwInvalid(source, ": extra channel '", name, "' has ", v.size(), " samples, time has ",
                           t.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        detail::throwInvalid(source, ": extra channel '", name, "' sample ", i, " is not finite");
  }
  for (std::size_t i = 0; i < q_EB.size(); ++i)
    if (std::abs(q_EB[i].norm() - 1.0) > kQuaternionNormTolerance)
      detail::throwInvalid(source, ": attitude sample ", i, " has quaternion norm ",
                           q_EB[i].norm(), " (a reader normalises what it reads)");
}

void FlightData::require(const std::vector<Signal>& required, std::string_view method) const {
  validate();
  for (Signal s : required)
    if (!has(s))
      detail::throwInvalid(source, ": the ", method, " needs ", signalName(s), ", which is missing");
}

FlightData fromFlightLog(const quad::FlightLog& log, std::string source) {
  FlightData d;
  d.source = std::move(source);
  const std::size_t n = log.rows.size();
  d.t.reserve(n);
  d.s_E.reserve(n);
  d.v_E.reserve(n);
  d.q_EB.reserve(n);
  d.omega_B.reserve(n);
  d.specific_force_B.reserve(n);
  d.rotor_speed.reserve(n);
  for (const quad::LogRow& r : log.rows) {
    d.t.push_back(r.t);
    d.s_E.push_back(r.s_E);
    d.v_E.push_back(r.v_E);
    d.q_EB.push_back(r.q_EB.normalized());
    d.omega_B.push_back(r.omega_B);
    d.specific_force_B.push_back(r.specific_force_B);
    d.rotor_speed.push_back(r.rotor_speed);
  }
  return d;
}

}  // namespace liedyn::ident
