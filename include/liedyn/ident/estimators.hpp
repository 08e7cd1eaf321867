// liedyn/ident/estimators.hpp — identification of k2, kappa (= k1/k2) and
// the other vehicle constants from logs, with Ceres Solver 2.1.
//
// The pipeline (docs/identification.md):
//
//   log -> map -> FlightData            (readers: flight_data.hpp and the column maps)
//       -> Problem                      (ident::Problem::equationError / outputError / thrustStand)
//       -> solve()                      (Ceres: Levenberg-Marquardt, robust loss, bounds)
//       -> Report                       (estimates, sigma, correlations, identifiability)
//
//   ident::Problem problem = ident::Problem::equationError(logs, vehicle, options);
//   ident::Solution s = problem.solve();
//   std::cout << s.report.text();   // or s.report.json()
//   quad::saveVehicleParams(s.vehicle, "identified.json");
//
// Three estimators:
//  * thrust stand (static): T = k2 sum phi_dot_i^2 (seed 001 eq 2), and the
//    reaction torque Q = k1 sum phi_dot_i^2 when measured (seed 001 eq 1);
//  * equation error on a flight log: the specific force along 3^B,
//      f_3 = (k2 / m) sum_i u_i + b_3,       u_i = spin_i |phi_dot_i| phi_dot_i
//    (seed 000 eq 5.11, seed 001 eqs 47-49), and Euler's equation with the
//    gyroscopic term (seed 000 eq 5.15d; seed 001's (50)-(52) drop it, see
//    docs/seed-errata.md),
//      domega/dt = J^-1 (n - omega x J omega),  n = k2 (sum r_iy u_i, -sum r_ix u_i, -kappa sum spin_i u_i),
//    (residual in rad/s^2, so that (k2, m, J) -> s (k2, m, J) is an exact
//    null space) with domega/dt from the readers' Savitzky-Golay
//    differentiator (EquationErrorOptions::differentiator); linear in k2 and
//    k2 kappa, so few iterations, and the initial guess of the output error;
//    each log's channel is compressed into one block (its residual is linear
//    in per-sample features: EquationErrorOptions::compress), with an
//    optional errors-in-variables correction for the rotor-speed noise and
//    the torque rows optionally in rotor units (reverse regression);
//  * output error by multiple shooting: the model (quad/dynamics.hpp,
//    QuadcopterSystem) integrated with a Lie-group integrator of the
//    registry over windows, each from its own free start state (on the
//    library's Ceres manifold, lie/ceres_manifold.hpp), driven by the
//    logged rotor speeds, or by the logged commands through an actuator map
//    with an optional first-order motor lag ("motor_tau"); residuals in
//    position, velocity, attitude (SO(3) log, body frame) and body rate, a
//    robust loss on each; ceres::Jet through the integrator.
//
// Parameters are named ("k2", "kappa", "mass", "Jxx", "Jyy", "Jzz",
// "drag_x", "drag_y", "drag_z", "motor_tau" (output error driven by commands);
// per log "accel_bias" (equation error) and "gyro_bias" (output error)). The user frees some (ProblemOptions::free);
// the rest keep the vehicle's values. Each is solved for in units of its
// initial value (x = theta / theta_0), so that the information matrix is
// scaled by the parameters' own sizes and its conditioning means something.
//
// Noise levels. Each channel's residuals are weighted by 1/sigma_c; sigma_c
// is estimated from the fit itself (two passes, three with a robust loss:
// the first with the given or default levels, then sigma_c = RMS of the
// channel's residuals, or 1.4826 MAD with a robust loss), and for the
// covariance its residuals' autocorrelation (a smoothing differentiator and
// a window of integration both colour them) inflates sigma_c by
// sqrt(1 + 2 sum rho_k), the sum over the initial positive sequence (Geyer
// 1992, Stat. Sci. 7; the variance of a mean of correlated samples, here in
// a scalar, per-channel form: an approximation to the full correction for
// coloured residuals, which Morelli & Klein, "Aircraft System
// Identification", 2016, discuss). Only then are the covariances of
// ceres::Covariance standard deviations.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "liedyn/ident/actuator_map.hpp"
#include "liedyn/ident/flight_data.hpp"
#include "liedyn/ident/preprocess.hpp"
#include "liedyn/quad/params.hpp"

namespace liedyn::ident {

enum class Method { kStatic, kEquationError, kOutputError };
/// "static", "equation-error", "output-error".
const char* methodName(Method m);
/// The method of that name; InvalidArgument listing the three otherwise.
Method methodFromName(const std::string& name);

enum class Loss { kNone, kHuber, kCauchy };
const char* lossName(Loss l);
/// "none", "huber" or "cauchy"; InvalidArgument otherwise.
Loss lossFromName(const std::string& name);

/// The constants the estimators know by name (shared by every log).
/// "k2" [N/(rad/s)^2], "kappa" [m], "mass" [kg], "Jxx", "Jyy", "Jzz" [kg m^2],
/// "drag_x", "drag_y", "drag_z" [N s/m], and the nuisance parameters
/// "accel_bias" (3 per log, equation error) and "gyro_bias" (3 per log,
/// output error), "motor_tau" [s] (first-order motor lag) and the actuator
/// map's coefficients "actuator_c0" .. "actuator_c<n>" (listed here as
/// "actuator_c<k>"; equation error with EquationErrorOptions::actuator_map).
/// A comma-separated list of these (docs, --free).
std::vector<std::string> parameterNames();
/// "actuator_c<k>", the parameter name of the actuator map's coefficient c_k.
std::string actuatorCoefficientName(std::size_t k);

struct ProblemOptions {
  /// Parameters to estimate; the others are the vehicle's. Names from
  /// parameterNames() (accel_bias, gyro_bias: per log).
  std::vector<std::string> free = {"k2", "kappa"};
  /// When "mass" is free: one mass per log (a payload that changes between
  /// flights) instead of one shared mass.
  bool mass_per_log = false;
  Loss loss = Loss::kNone;
  /// The loss's scale in units of a channel's noise level (Huber's k; 1.345
  /// gives 95% efficiency at the Gaussian, Huber 1981 / Holland & Welsch
  /// 1977; Cauchy's 2.385 gives the same, Holland & Welsch 1977).
  double loss_scale = 0.0;  ///< 0: 1.345 for Huber, 2.385 for Cauchy
  int max_iterations = 100;
  /// Parameters whose relative standard deviation is above this are
  /// reported as not identifiable from the data (the 3-sigma interval
  /// contains zero at 1/3).
  double max_relative_sigma = 1.0 / 3.0;
  /// Reciprocal condition number of the scaled information matrix below
  /// which ceres::Covariance (DENSE_SVD) calls the problem rank-deficient.
  double min_reciprocal_condition = 1e-10;
  /// |correlation| above which a pair is reported as badly conditioned.
  double max_correlation = 0.995;
  /// Initial per-channel noise levels are then estimated (see the header);
  /// false keeps the given ones (ChannelNoise) and scales nothing.
  bool estimate_noise = true;
  bool verbose = false;  ///< Ceres' per-iteration progress on stdout
};

struct EquationErrorOptions {
  /// domega/dt by the readers' Savitzky-Golay differentiator
  /// (preprocess.hpp); its window is stated in the report.
  SavitzkyGolayOptions differentiator;
  /// Smooth the regressors (body rate and rotor speeds; the specific force,
  /// a measured left-hand side, stays as logged) with
  /// the same Savitzky-Golay window (degree `order`, derivative 0), so that
  /// both sides of each equation see the same filter and the rotor-speed
  /// noise in the regressors (errors in variables, which bias kappa towards
  /// 0) is reduced by the window.
  bool smooth_regressors = true;
  /// Samples at the start and end of each log left out (where the
  /// differentiator's window is one-sided).
  std::size_t trim = 0;
  /// Initial noise levels [m/s^2] and [rad/s^2] (then estimated).
  double specific_force_sigma = 0.1, body_rate_derivative_sigma = 1.0;
  /// Each channel's residual is linear in a few per-sample features
  /// (raw = phi_i . a(theta), e.g. phi = (f_3, 1, sum u, v_B3) and
  /// a = (1, -b_3, -k2/m, D_3/m)), so its sum of squares over a log is
  /// a^T G a with the p x p matrix G = sum w_i phi_i phi_i^T: the fit is
  /// done on one p-residual block R a per log and channel (G = R^T R), the
  /// same cost, gradient and Gauss-Newton matrix as one block per sample at
  /// O(1) cost per evaluation (docs/identification.md). A robust loss is
  /// then applied per residual by iteratively reweighted least squares
  /// (the w_i; Holland & Welsch 1977). false: one Ceres residual block per
  /// sample and Ceres' loss on each block (the reference the tests compare
  /// with; 20x slower on 1e5 samples).
  bool compress = true;
  /// The rotor-speed telemetry's noise, a fraction of the speed per sample
  /// (e.g. quad::realisticSensors' 0.002). > 0 corrects the errors-in-variables
  /// bias of the regressors built from it: E[phi phi^T] exceeds the true
  /// one by the regressor's noise variance, which is subtracted from G
  /// (corrected least squares, W. A. Fuller, "Measurement Error Models",
  /// Wiley 1987, sec. 2.2). 0: no correction (which attenuates k2 towards 0
  /// when the torques are a small difference of large rotor thrusts).
  /// Needs `compress`.
  double rotor_speed_relative_sigma = 0.0;
  /// The torque rows' residual. false: in angular acceleration,
  /// domega/dt + J^-1 (omega x J omega - n) [rad/s^2] (the rotor-speed
  /// regressor on the right: its noise attenuates k2, and a glitch in it is
  /// a high-leverage point). true: in the rotor regressor,
  /// sum r_y u - (J domega/dt + omega x J omega)_x / k2 (and pitch alike,
  /// yaw divided by k2 kappa) [m (rad/s)^2], [(rad/s)^2] — the reverse
  /// regression, whose regressors come from the gyro (far less noisy than
  /// the telemetry), so it needs no rotor-noise model and a glitch becomes an
  /// outlier of the left-hand side, which a Huber loss bounds. Both leave
  /// (k2, m, J) -> s (k2, m, J) a null space. Needs `compress`.
  bool torque_rows_in_rotor_units = false;
  /// With a robust loss (compressed form): one weight per sample, from its
  /// standardised residuals in all channels, t_i^2 = (1/n_c) sum_c
  /// (r_ic / sigma_c)^2, instead of one per sample and channel. A glitch in
  /// the rotor telemetry corrupts every channel of its sample (they share
  /// the rotor regressors); per channel, it is down-weighted only as much as
  /// it shows in each, and where a channel's signal is weak against its
  /// noise (the Crazyflie's torques) the part left is a high-leverage
  /// point. The joint form is the weight of a multivariate M-estimator
  /// (Maronna, Martin & Yohai, "Robust Statistics", Wiley 2006, sec. 6.4).
  bool robust_weight_per_sample = false;
  /// With a robust loss (the reweighting: compressed form or actuator map):
  /// robust-then-refit, the one-step reweighted least squares after a robust
  /// start (Rousseeuw & Leroy, "Robust Regression and Outlier Detection",
  /// Wiley 1987, ch. 1 and sec. 5.1). (1) The robust fit as above gives the
  /// estimate and each channel's robust noise level sigma_c (1.4826 MAD);
  /// (2) a sample is an outlier when its standardised residuals are beyond
  /// a cutoff (`refit_rule`); (3) the remaining samples are fitted again with
  /// NO loss: weights 0 or 1, independent of the inliers' noise, so that the
  /// errors-in-variables correction (rotor_speed_relative_sigma, which
  /// assumes weights independent of the noise) is consistent again, and the
  /// noise levels are then the inliers' RMS (fit and noise levels iterated
  /// until the estimate stops moving). The report gives the count of
  /// rejected samples (Report::rejected_samples). Not applied with
  /// compress = false (Ceres' loss per sample block). Measured in
  /// docs/identification.md, "The Crazyflie's robust equation error".
  bool refit_inliers = true;
  enum class RefitRule {
    /// t_i^2 = sum_c (r_ic / sigma_c)^2 over the sample's n_c channels (4,
    /// or 6 with the lateral rows) against the chi-square(n_c) quantile
    /// kRefitQuantile: a rotor glitch corrupts every channel of its sample.
    kPooled,
    /// Each residual on its own: |r_ic / sigma_c| against the normal
    /// quantile of kRefitQuantile with a Bonferroni split over the n_c
    /// channels; only that channel's residual of the sample is rejected.
    kPerChannel,
  };
  RefitRule refit_rule = RefitRule::kPooled;
  /// Logs with motor commands (FlightData::command, and battery_voltage when
  /// the map scales by it) instead of rotor speeds: the rotor speeds are this
  /// map's output (actuator_map.hpp, output "rotor_speed"), evaluated with
  /// ceres::Jet from the commands inside the residual, so that its
  /// coefficients can be estimated: "actuator_c0" .. "actuator_c<n>" in
  /// ProblemOptions::free, or the map's own `free` flags (at most
  /// kMaxEstimatedMapCoefficients coefficients). Logged rotor speeds are then
  /// not used. One residual block per log (the residuals are not linear in
  /// the map's coefficients, so not compressed; `compress`,
  /// rotor_speed_relative_sigma and torque_rows_in_rotor_units do not
  /// apply); a robust loss by reweighting, as in the compressed form.
  std::optional<ActuatorMap> actuator_map;
  /// With actuator_map: the rotor speed is the first-order lag of the map's
  /// output phi_cmd, d/dt phi = (phi_cmd - phi) / tau, discretised exactly
  /// over each sample spacing h_i = t_i - t_(i-1) with the command held
  /// (zero-order hold): phi_i = e^(-h_i/tau) phi_(i-1) + (1 - e^(-h_i/tau))
  /// phi_cmd,(i-1), from phi_0 = phi_cmd,0. tau is "motor_tau" [s] (its
  /// initial value the vehicle's motor_time_constant, which must then be
  /// > 0); implied when "motor_tau" is free.
  bool motor_lag = false;
};

/// Most coefficients of an actuator map the equation error evaluates
/// (the size of its Jet: 12 vehicle and bias parameters, these, motor_tau).
inline constexpr int kMaxEstimatedMapCoefficients = 7;

/// The probability that an inlier of Gaussian noise is kept by the refit's
/// outlier rule (EquationErrorOptions::refit_inliers): a sample is rejected
/// when its statistic is beyond this quantile: 1e-3 of the clean samples
/// if the noise were Gaussian with one level per channel (measured: 0.5-0.7 %
/// of a clean log without smoothing, 3.1 % of an 8 s Iris log with the
/// default smoothing, since the rotor noise grows with speed and the levels
/// are one per channel; docs/identification.md). The quantile is this
/// project's choice, not a published one: the reweighting step of Rousseeuw
/// & Leroy 1987 (sec. 5.1) uses a 2.5-sigma cutoff, and a stricter one is
/// taken because the glitches here stand tens of sigma out and a cutoff far
/// in the tail truncates the Gaussian noise least. For the pooled rule with 6 channels the cutoff is
/// chi2_6(0.999) = 22.458, and the truncated tail holds
/// 6 P(chi2_8 > 22.458) / 6 = 0.41 % of the noise variance.
inline constexpr double kRefitQuantile = 0.999;

struct OutputErrorOptions {
  std::string integrator = "rkmk4";  ///< a fixed-step method of the registry
  double window = 0.5;               ///< [s], 0.2 .. 1 s typical
  /// Integration step [s]; 0: the log's sample spacing.
  double step = 0.0;
  /// Initial noise levels (then estimated): position [m], velocity [m/s],
  /// attitude [rad], body rate [rad/s].
  double position_sigma = 0.01, velocity_sigma = 0.05, attitude_sigma = 0.01, body_rate_sigma = 0.05;
  /// The channels used; a log without velocity (or position) leaves it out.
  bool use_position = true, use_velocity = true, use_attitude = true, use_body_rate = true;
  /// Central differences (ceres::DynamicNumericDiffCostFunction, same blocks)
  /// instead of Jets through the integrator: the benchmark and test compare them.
  bool numeric_diff = false;
  /// Windows driven by the logged commands through this map (output
  /// "rotor_speed", coefficients fixed; battery voltage when the map scales
  /// by it) instead of logged rotor speeds. With the vehicle's
  /// motor_time_constant tau > 0 the rotors follow the commanded speeds u
  /// with the first-order lag d phi_dot/dt = (u - phi_dot) / tau ("motor_tau",
  /// fixed or free); tau = 0: the map's speeds drive the model directly.
  std::optional<ActuatorMap> actuator_map;
  /// With a lag: the command between samples is held constant (a flight
  /// controller's output updated at the log's rate) instead of linear.
  bool command_zero_order_hold = false;
  /// With a lag: the span of commands before each window [s] from which its
  /// start rotor speeds follow (the lag run from the steady state); the first
  /// window starts after it. 0: 10 time constants.
  double command_history = 0.0;
  /// The covariance by ceres::Covariance (SPARSE_QR of the whole Jacobian)
  /// instead of the inverse of the Schur-reduced information matrix that
  /// the identifiability analysis forms anyway (the same matrix; the test
  /// compares the two).
  bool covariance_by_ceres = false;
  /// The standard deviations and correlations from the cluster-robust
  /// ("sandwich") covariance over the windows, S^-1 (sum_w g_w g_w^T) S^-1
  /// G/(G-1), instead of the model's S^-1 with the correlation-inflated noise
  /// levels. The windows are independent (each has its own start state), so
  /// the sandwich needs no model of the residuals' colour within a window
  /// (the rotor-speed noise integrated over it) nor of unequal noise levels;
  /// it needs many windows (G >= 30 or so: its own scatter is about
  /// 1/sqrt(2 G) of sigma). docs/identification.md, "Sandwich covariance".
  bool window_sandwich = false;
};

/// The thrust stand's actuator map, fitted with its uncertainty.
struct FittedActuatorMap {
  ActuatorMap map;                 ///< actuator_map.hpp's schema (writable as JSON)
  std::vector<double> sigma;       ///< of each coefficient
  double rms = 0.0;                ///< [rad/s] of the fit
  std::size_t samples = 0;
};

/// One estimated quantity in the report.
struct Estimate {
  std::string name;     ///< "k2", "kappa", "accel_bias_z[log 1]", ...
  std::string unit;
  double initial = 0.0, value = 0.0, sigma = 0.0;  ///< sigma: NaN when unidentifiable
  bool identifiable = true;
  std::string note;  ///< why not, or "at its bound"
};

/// RMS of the weighted and unweighted residuals of one channel.
struct ChannelStats {
  std::string name, unit;
  std::size_t count = 0;
  double rms = 0.0;           ///< in the channel's unit
  double sigma = 0.0;         ///< the noise level used for the covariance
  double correlation_inflation = 1.0;  ///< sqrt(1 + 2 sum rho_k)
};

struct Report {
  std::string method, loss, integrator;
  std::vector<std::string> sources;
  std::size_t samples = 0, residuals = 0;
  double window = 0.0;  ///< output error [s]
  std::string preprocessing;  ///< equation error: the differentiator and its window
  std::vector<Estimate> estimates;
  Eigen::MatrixXd correlation;  ///< of the identifiable estimates, in their order
  std::vector<ChannelStats> channels;
  int iterations = 0;
  /// Solves run: the noise-estimation passes (and, for the equation error
  /// with a robust loss, the reweighting iterations).
  int passes = 0;
  double solve_seconds = 0.0;
  std::string termination;   ///< Ceres' termination type and message
  bool converged = false;
  /// Problems named: "rank-deficient: k2, mass, Jxx ... move together
  /// (null space ...)", "kappa: not identifiable: ...", "badly conditioned: ..."
  std::vector<std::string> identifiability;
  bool rank_deficient = false;
  std::vector<std::string> notes;  ///< further results (the thrust stand's actuator map)
  /// EquationErrorOptions::refit_inliers: whether the refit ran, the samples
  /// rejected as outliers (with RefitRule::kPerChannel: samples with any
  /// residual rejected) and the residuals rejected, and the cutoff used (of
  /// the pooled t^2, or of |t| per channel).
  bool refit = false;
  std::size_t rejected_samples = 0, rejected_residuals = 0;
  double refit_cutoff = 0.0;
  double reciprocal_condition = 0.0;  ///< of the scaled information matrix
  /// How the standard deviations were found: "model" (the inverse of the
  /// information with the estimated noise levels and their inflation) or
  /// "window sandwich" (OutputErrorOptions::window_sandwich).
  std::string covariance = "model";
  int covariance_clusters = 0;  ///< the sandwich's windows G (0 for the model)

  const Estimate* find(const std::string& name) const;
  /// Human-readable, one estimate per line, then the channels and the verdicts.
  std::string text() const;
  std::string json() const;
};

struct Solution {
  quad::VehicleParams vehicle;  ///< the input vehicle with the estimates put in
  /// false: the estimates failed VehicleParams::validate() (the report says
  /// why) and `vehicle` is the input vehicle.
  bool vehicle_valid = true;
  Report report;
  /// Thrust stand with commands and battery voltage: rotor speed
  /// |phi_dot| = c0 + c1 x + c2 x^2 of x = (pwm / 65535) vbat (actuator_map
  /// voltage "scale_input": the motor sees the duty cycle times the battery
  /// voltage), by linear least squares over the samples with every rotor turning.
  std::optional<FittedActuatorMap> actuator_map;
};

/// One identification problem over one or more logs (shared constants,
/// per-log nuisance parameters). Move-only; solve() may be called once.
class Problem {
 public:
  static Problem equationError(std::vector<FlightData> logs, const quad::VehicleParams& vehicle,
                               const ProblemOptions& options, const EquationErrorOptions& ee);
  static Problem outputError(std::vector<FlightData> logs, const quad::VehicleParams& vehicle,
                             const ProblemOptions& options, const OutputErrorOptions& oe);
  /// The static thrust stand (a FlightData with thrust and rotor_speed, and
  /// torque, command, battery_voltage when measured; e.g. read through
  /// tests/data/maps/crazyflie21-thrust-stand.json): T = k2 sum phi_dot_i^2
  /// and Q = k1 sum spin_i phi_dot_i^2 (k1 = kappa k2); "k2" and "kappa"
  /// (torque needed) may be free.
  static Problem thrustStand(FlightData stand, const quad::VehicleParams& vehicle,
                             const ProblemOptions& options);

  Problem(Problem&&) noexcept;
  Problem& operator=(Problem&&) noexcept;
  ~Problem();

  Solution solve();

  struct Impl;

 private:
  explicit Problem(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace liedyn::ident
