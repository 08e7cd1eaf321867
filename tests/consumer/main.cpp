// Built against the *installed* liedyn: exits 0 only if exp/log round-trip
// and the Ceres manifold is usable from outside the source tree.
#include <cstdio>

#include <liedyn/liedyn.hpp>

int main() {
  const Eigen::Vector3d w(0.3, -0.2, 1.1);
  const liedyn::SO3d R = liedyn::SO3d::exp(w);
  const double err = (R.log() - w).norm();
  liedyn::SO3Manifold manifold;
  std::printf("liedyn %s: |log(exp w) - w| = %.3g, manifold %d/%d\n", LIEDYN_VERSION_STRING, err,
              manifold.AmbientSize(), manifold.TangentSize());
  return (err < 1e-14 && manifold.TangentSize() == 3) ? 0 : 1;
}
