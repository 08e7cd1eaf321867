// liedyn/quad/ensemble.hpp — Monte Carlo flights of the quadcopter on every
// core: the dispersions of one flight drawn from its seed, and the ensemble
// of flights (liedyn/ensemble.hpp: results independent of the thread count).
//
//   const auto logs = quad::simulateEnsemble<Rkmk4>(
//       1000, nominal, y0, {.position_sigma = 0.1},
//       [&](const VehicleParams&) { return GeometricController(nominal); },
//       scenarios::circle(c, 1.0, 0.5), T, h, log_dt, {.threads = 0, .seed = 7});
//
// Callers link liedyn::ensemble.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "liedyn/core/random.hpp"
#include "liedyn/core/error.hpp"
#include "liedyn/ensemble.hpp"
#include "liedyn/quad/simulator.hpp"

namespace liedyn::quad {

/// The spread of a Monte Carlo flight around the nominal one: independent
/// normal draws per axis (standard deviations).
struct Dispersion {
  double position_sigma = 0.0;  ///< on each initial position component [m]
  double velocity_sigma = 0.0;  ///< on each initial velocity component [m/s]
  double rate_sigma = 0.0;      ///< on each initial body rate component [rad/s]
  /// Relative, on the true vehicle's mass (m (1 + sigma N(0, 1))); the
  /// controller may keep the nominal one (model error). At most
  /// kMaxMassRelSigma, so that the mass stays positive (5 sigma).
  double mass_rel_sigma = 0.0;
};
/// Largest Dispersion::mass_rel_sigma: a 5-sigma draw still leaves 0 < m.
inline constexpr double kMaxMassRelSigma = 0.2;

/// A member's vehicle and initial state.
struct DispersedFlight {
  VehicleParams params;
  State<SO3xR3d, 6> y0;
};

/// Draws a member's dispersions from its seed (std::mt19937_64 and
/// std::normal_distribution: the same numbers for a given seed and standard
/// library, whichever thread draws them). Throws InvalidArgument for a
/// negative or non-finite sigma, or mass_rel_sigma > kMaxMassRelSigma.
inline DispersedFlight disperse(const VehicleParams& nominal, const State<SO3xR3d, 6>& y0,
                                const Dispersion& d, std::uint64_t seed) {
  const std::pair<const char*, double> sigmas[] = {{"position_sigma", d.position_sigma},
                                                   {"velocity_sigma", d.velocity_sigma},
                                                   {"rate_sigma", d.rate_sigma},
                                                   {"mass_rel_sigma", d.mass_rel_sigma}};
  for (const auto& [name, s] : sigmas) {
    if (!(s >= 0.0) || !std::isfinite(s)) {
      liedyn::detail::throwInvalid("disperse: ", name, " = ", s, " must be finite and >= 0");
    }
  }
  if (d.mass_rel_sigma > kMaxMassRelSigma) {
    liedyn::detail::throwInvalid("disperse: mass_rel_sigma = ", d.mass_rel_sigma, " exceeds ",
                                 kMaxMassRelSigma, " (a 5-sigma draw would make the mass negative)");
  }
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto draw = [&](double sigma) {
    return Eigen::Vector3d(sigma * drawVector3(gauss, rng));  // core/random.hpp: a fixed order
  };
  DispersedFlight f{nominal, y0};
  f.y0.X = SO3xR3d(y0.X.rotation(), y0.X.translation() + draw(d.position_sigma));
  f.y0.x.head<3>() += draw(d.velocity_sigma);
  f.y0.x.tail<3>() += draw(d.rate_sigma);
  f.params.mass = nominal.mass * (1.0 + d.mass_rel_sigma * gauss(rng));
  return f;
}

/// n flights of `trajectory` with Method (simulator.hpp's simulate), member i
/// flying disperse(nominal, y0, dispersion, taskSeed(options.seed, i)) under
/// make_controller(nominal) — the controller is designed for the nominal
/// vehicle, the flight uses the dispersed one. Logs in member order; the
/// same for every options.threads. T, h, log_dt as simulate().
template <typename Method, typename MakeController>
std::vector<FlightLog> simulateEnsemble(std::size_t n, const VehicleParams& nominal,
                                        const State<SO3xR3d, 6>& y0, const Dispersion& dispersion,
                                        MakeController make_controller, const Trajectory& trajectory,
                                        double T, double h, double log_dt,
                                        const EnsembleOptions& options = {}) {
  return runEnsemble(
      n,
      [&](std::size_t, std::uint64_t seed) {
        DispersedFlight f = disperse(nominal, y0, dispersion, seed);
        return simulate(f.params, make_controller(nominal), trajectory, f.y0, T, h, log_dt, Method{});
      },
      options);
}

}  // namespace liedyn::quad
