// liedyn/liedyn.hpp — the whole public interface of liedyn, except two opt-in
// headers that bring a dependency into the includer's code:
//   * liedyn/lie/ceres_manifold.hpp — the ceres::Manifold adapters; Ceres'
//     <ceres/manifold.h> includes glog, which defines CHECK, LOG, ... macros;
//   * liedyn/integrate/baselines/odeint.hpp — the Boost.Odeint baseline, and
//     the two headers that include it to offer every method by name:
//     liedyn/integrate/registry.hpp and liedyn/quad/simulate_by_name.hpp;
//     they need Boost's headers (link liedyn::odeint, docs/integrators.md).
// Including this header defines no glog macro (tests/consumer checks it).
// The list is every other header under include/liedyn (detail/ headers come
// in through their facades).
#pragma once

#include "liedyn/core/error.hpp"
#include "liedyn/core/scalar.hpp"
#include "liedyn/version.hpp"

// Lie groups
#include "liedyn/lie/concept.hpp"
#include "liedyn/lie/se3.hpp"
#include "liedyn/lie/so3.hpp"
#include "liedyn/lie/so3xr3.hpp"

// Integrators and test problems
#include "liedyn/integrate/adaptive.hpp"
#include "liedyn/integrate/baselines/so3_split.hpp"
#include "liedyn/integrate/baselines/euler_angles.hpp"
#include "liedyn/integrate/baselines/quaternion.hpp"
#include "liedyn/integrate/baselines/rotation_matrix.hpp"
#include "liedyn/integrate/commutator_free.hpp"
#include "liedyn/integrate/integrator.hpp"
#include "liedyn/integrate/mechanical.hpp"
#include "liedyn/integrate/method_info.hpp"
#include "liedyn/integrate/rkmk.hpp"
#include "liedyn/integrate/system.hpp"
#include "liedyn/integrate/variational.hpp"
#include "liedyn/problems/rigid_body.hpp"

// Quadcopter
#include "liedyn/quad/controllers.hpp"
#include "liedyn/quad/dynamics.hpp"
#include "liedyn/quad/flight_log.hpp"
#include "liedyn/quad/linearization.hpp"
#include "liedyn/quad/mixer.hpp"
#include "liedyn/quad/open_loop.hpp"
#include "liedyn/quad/params.hpp"
#include "liedyn/quad/params_io.hpp"
#include "liedyn/quad/riccati.hpp"
#include "liedyn/quad/rotor.hpp"
#include "liedyn/quad/scenarios.hpp"
#include "liedyn/quad/sensors.hpp"
#include "liedyn/quad/simulator.hpp"
#include "liedyn/quad/wind.hpp"
