// src/ident/problem_impl.hpp — what every estimator shares (private): the
// named, scaled parameters, the channels and their weights, the solve loop
// with noise estimation, and the covariance and identifiability analysis.
#pragma once

#include <ceres/ceres.h>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "liedyn/ident/estimators.hpp"

namespace liedyn::ident::internal {

/// One scalar parameter, solved for as x = theta / scale.
struct Param {
  std::string name, unit;
  double initial = 0.0;  ///< theta_0
  double scale = 1.0;    ///< theta = scale * x
  double* x = nullptr;   ///< the Ceres parameter block (one double in Core::arena)
  bool free = false;
  bool positive = false;  ///< a constant > 0: lower bound on x
  bool reported = true;   ///< in the report (window start states are not Params)
  double value() const { return scale * *x; }
};

/// One contiguous buffer for every parameter block of a problem, handed out
/// in declaration order. ceres::Covariance (covariance_impl.cc) and the
/// solver's Schur ordering (VertexTotalOrdering) order parameter blocks by
/// their addresses; blocks allocated one by one get the heap's order, which
/// differs between processes (a Python interpreter's heap against a fresh
/// one), and so do the last bits of the sigmas and correlations. From one
/// buffer, address order is declaration order in every process. Sized once
/// (reserve) before the first block: the pointers stay valid.
class BlockArena {
 public:
  /// Reserves room for n doubles; once, before any allocate.
  void reserve(std::size_t n);
  /// The next n doubles, set to `init` (std::logic_error when reserve was too small).
  double* allocate(std::size_t n, double init = 0.0);
  std::size_t used() const { return used_; }

 private:
  std::unique_ptr<double[]> data_;
  std::size_t capacity_ = 0, used_ = 0;
};

/// A channel of residuals (specific force, roll torque, position, ...):
/// every cost function multiplies its raw residual by weight.
struct Channel {
  std::string name, unit;
  double weight = 1.0;     ///< 1 / sigma, read by the cost functions at evaluation
  double sigma = 1.0;
  double inflation = 1.0;  ///< sqrt(1 + 2 sum rho_k) of its residuals
};

/// Where a residual block's residuals go: channel per residual, and the
/// series (log, and within it time order) for the autocorrelation.
struct BlockRecord {
  ceres::ResidualBlockId id = nullptr;
  std::vector<int> channel_of_residual;
  int series = 0;  ///< residuals of one series are contiguous in time
};

/// The vehicle constants every flight estimator shares.
struct Constants {
  Param *k2 = nullptr, *kappa = nullptr;
  std::array<Param*, 3> J{}, D{};  ///< inertia, linear drag
  Param* mass = nullptr;           ///< nullptr with options.mass_per_log
};

struct Core {
  Method method = Method::kEquationError;
  ProblemOptions options;
  std::string integrator;
  double window = 0.0;
  std::string preprocessing;
  std::vector<std::string> sources;
  std::size_t samples = 0;
  quad::VehicleParams vehicle;
  std::vector<std::unique_ptr<Param>> params;
  std::vector<Channel> channels;
  std::vector<BlockRecord> blocks;
  /// Storage of parameter blocks that are not Params (window start states);
  /// declared before `problem` so that it outlives it.
  std::shared_ptr<void> keep_alive;
  /// Every parameter block (Params and window start states); declared before
  /// `problem` so that it outlives it. Each estimator reserves its total.
  BlockArena arena;
  /// The blocks addConstants adds (k2, kappa, Jxx..Jzz, drag_x..z, mass).
  static constexpr std::size_t kConstantBlocks = 9;
  ceres::Problem problem;
  /// Parameter blocks Ceres solves for that are not reported (window start
  /// states): Schur-complemented out of the information matrix.
  std::vector<double*> nuisance_blocks;
  std::vector<int> nuisance_sizes;  ///< their tangent sizes
  /// The covariance of the reported parameters as the inverse of the
  /// Schur-reduced information matrix (reducedInformation, already formed
  /// for the identifiability analysis) instead of a second factorisation by
  /// ceres::Covariance (output error; OutputErrorOptions::covariance_by_ceres).
  bool covariance_from_information = false;
  /// The sandwich covariance over the residual blocks (the output error's
  /// windows; OutputErrorOptions::window_sandwich).
  bool block_sandwich = false;
  bool solved = false;

  // Hooks of an estimator whose residual blocks are not one per sample (the
  // compressed equation error, equation_error.cpp). Unset: the residuals
  // come from `blocks`, and a robust loss is Ceres' (makeLoss) on each.
  /// The raw (unweighted) residuals per channel and series, in time order.
  std::function<std::vector<std::vector<std::vector<double>>>()> raw_residuals;
  /// Called after each pass's noise levels are set (channels[c].sigma),
  /// before the next pass: iteratively reweighted least squares rebuilds its
  /// blocks here with the robust weights of the current residuals.
  std::function<void()> before_pass;
  /// With a robust loss and `before_pass`: passes (IRLS iterations) until
  /// the free parameters change by less than `pass_tolerance` (relative),
  /// at most this many.
  int max_passes = 0;
  double pass_tolerance = 1e-9;
  /// What `refit` did (EquationErrorOptions::refit_inliers).
  struct RefitResult {
    std::size_t rejected_samples = 0, rejected_residuals = 0;
    double cutoff = 0.0;
  };
  /// With the reweighting: called once it has converged, with each
  /// channel's robust noise level at the robust estimate set; flags the
  /// outliers, sets 0/1 weights, and from then on raw_residuals gives the
  /// inliers only. Least-squares passes follow (a fit, the inliers' RMS as
  /// noise levels, a fit, ...) until no free parameter moves by more than
  /// the pass tolerance, at most kMaxRefitPasses (core.cpp; a note in the
  /// report if they run out).
  std::function<RefitResult()> refit;
  /// The per-sample residuals the problem stands for (report's count);
  /// 0: Ceres' NumResiduals().
  std::size_t sample_residuals = 0;

  Core();

  /// Adds a parameter; free when its name (or its base name, for a per-log
  /// "accel_bias_z[log 1]" the name "accel_bias") is in options.free.
  Param* addParam(const std::string& name, const std::string& unit, double initial, double scale,
                  bool positive, const std::string& base_name);
  Param* find(const std::string& name) const;
  /// Adds every parameter block of `params` that appears in the problem and
  /// sets constancy and bounds. Call after the residual blocks are added.
  void finalizeParams();
  /// Adds k2, kappa, Jxx..Jzz, drag_x..z and (unless mass_per_log) mass,
  /// from `vehicle`, each scaled by its own value (drag by 0.1 m/s^2 per m/s
  /// times the mass, a typical quadcopter's, when the vehicle has none).
  Constants addConstants();
  int addChannel(const std::string& name, const std::string& unit, double sigma);
  ceres::LossFunction* makeLoss() const;
  /// The robust loss's scale in units of the noise level (options.loss_scale,
  /// or the default of options.loss).
  double lossScale() const;  ///< a new loss for one residual block (or nullptr)

  /// Solves (with the noise estimation passes), then analyses.
  Report solveAndReport(ceres::Solver::Options solver_options);
  /// The vehicle with the estimates put in (k2, kappa -> k1, mass, inertia, drag).
  quad::VehicleParams identifiedVehicle() const;
};

/// Checks the names of options.free against the ones the method accepts.
void checkFreeNames(const std::vector<std::string>& free, const std::vector<std::string>& accepted,
                    const char* method);

}  // namespace liedyn::ident::internal

namespace liedyn::ident {
struct Problem::Impl {
  internal::Core core;
  std::optional<FittedActuatorMap> actuator_map;  // thrust stand
};
}  // namespace liedyn::ident
