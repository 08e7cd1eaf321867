// tests/ident/synthetic.hpp — synthetic identification flights: a preset
// flown through scenarios::excitation (or a hover) by the geometric
// controller, measured by the sensor model (quad/sensors.hpp).
#pragma once

#include <cstdint>
#include <random>
#include <string>

#include "liedyn/core/random.hpp"
#include "liedyn/ident/flight_data.hpp"
#include "liedyn/integrate/rkmk.hpp"
#include "liedyn/quad/controllers.hpp"
#include "liedyn/quad/scenarios.hpp"
#include "liedyn/quad/sensors.hpp"
#include "liedyn/quad/simulator.hpp"

namespace liedyn::ident::synthetic {

/// The sensor model of `--noise realistic` (quad/sensors.hpp, where its
/// values are derived).
using quad::realisticSensors;
/// The bounds: k2 within 0.5 %, kappa within 2 %, truth within 3 sigma.
inline constexpr double kK2Bound = 0.005;
inline constexpr double kKappaBound = 0.02;
inline constexpr double kSigmas = 3.0;

/// Velocity from motion capture (differentiated positions): 0.01 m/s.
inline constexpr double kVelocitySigma = 0.01;

enum class Flight { kExcitation, kExcitationFigureEight, kHover };

/// The true log of a flight of `duration` s logged at 100 Hz (RKMK4, h = 2 ms).
inline quad::FlightLog trueFlight(const quad::VehicleParams& p, Flight flight, double duration) {
  using namespace quad;
  const Eigen::Vector3d centre(0, 0, 1);
  Trajectory traj;
  if (flight == Flight::kHover) {
    traj = scenarios::hover(centre);
  } else {
    scenarios::ExcitationOptions o;
    if (flight == Flight::kExcitationFigureEight) o.figure_eight_size = 0.5;
    traj = scenarios::excitation(p, centre, o);
  }
  State<SO3xR3d, 6> y0{SO3xR3d(SO3d::identity(), traj(0.0).s), Vector6::Zero()};
  y0.x.head<3>() = traj(0.0).v;
  return simulate(p, GeometricController(p), traj, y0, duration, 0.002, 0.01, Rkmk4{});
}

/// The measured log as FlightData (velocity noise added here: the sensor
/// model leaves v_E exact). `sensors`: another model than
/// realisticSensors(seed) (its seed included), for example without the
/// rotor-speed noise.
inline FlightData measuredFlight(const quad::FlightLog& truth, std::uint64_t seed,
                                 quad::SensorBiases* biases = nullptr, const quad::SensorModel* sensors = nullptr) {
  const quad::FlightLog m = quad::measure(truth, sensors != nullptr ? *sensors : realisticSensors(seed), biases);
  FlightData d = fromFlightLog(m, "synthetic seed " + std::to_string(seed));
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  std::normal_distribution<double> n(0.0, kVelocitySigma);
  for (auto& v : d.v_E) v += drawVector3(n, rng);
  return d;
}

}  // namespace liedyn::ident::synthetic
