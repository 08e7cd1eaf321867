// liedyn/core/random.hpp — random vectors drawn in a fixed order.
//
// `Eigen::Vector3d(d(rng), d(rng), d(rng))` leaves the order of the three
// draws to the compiler: the arguments of a call are indeterminately
// sequenced (C++20 [expr.call]/7). GCC 12 evaluates them right to left (z is
// drawn first), Clang 14 left to right, so the same seed gave two different
// noise realisations, and a synthetic identification test could pass with
// one compiler and fail with the other. drawVector3 fixes the order to
// GCC's, so every seeded log, flight and test input the project had keeps
// its values, and Clang now produces the same ones.
#pragma once

#include <Eigen/Core>

namespace liedyn {

/// (x, y, z) from three draws of `dist`, z drawn first, then y, then x.
template <typename Dist, typename Rng>
Eigen::Vector3d drawVector3(Dist& dist, Rng& rng) {
  const double z = dist(rng);
  const double y = dist(rng);
  const double x = dist(rng);
  return Eigen::Vector3d(x, y, z);
}

}  // namespace liedyn
