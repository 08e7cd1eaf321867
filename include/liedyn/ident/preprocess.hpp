// liedyn/ident/preprocess.hpp — cutting, resampling and differentiating a
// FlightData before an estimator uses it.
//
// Differentiation is Savitzky-Golay (A. Savitzky, M. J. E. Golay, "Smoothing
// and differentiation of data by simplified least squares procedures",
// Analytical Chemistry 36(8):1627-1639, 1964): at each sample, the
// polynomial of degree `order` fitted by least squares to the 2m+1 samples
// of the window (m = half_window) is differentiated at that sample. On
// uniform samples this is a fixed FIR filter whose weights are the row of
// the fit's pseudo-inverse (A^T A)^-1 A^T, A_kj = k^j, k = -m..m. It is
// exact for polynomials of degree <= order. Near the ends the same window
// length is used, shifted to lie inside the data, with the fit
// differentiated at the end sample's offset (no padding, no shorter output).
// For a sinusoid of angular frequency w sampled at h, the error of the
// derivative is O((w h)^order * w) times the amplitude for order even (the
// symmetric filter cancels the odd term): tests/ident/preprocess_test.cpp
// measures it.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "liedyn/ident/flight_data.hpp"

namespace liedyn::ident {

/// The samples with t0 <= t <= t1, every signal cut alike (extra channels
/// and metadata kept). InvalidArgument when t0 >= t1, when either is not
/// finite, or when fewer than 2 samples remain.
FlightData cutWindow(const FlightData& d, double t0, double t1);

/// d on the uniform grid t_k = t.front() + k / rate_hz up to t.back():
/// linear interpolation for vectors and scalars (extra channels too),
/// slerp (Eigen's, shortest arc) for the attitude. InvalidArgument for a
/// rate that is not finite and positive, or a log with fewer than 2
/// samples. metadata["resampling"] says what was done.
FlightData resampleUniform(const FlightData& d, double rate_hz);

struct SavitzkyGolayOptions {
  int half_window = 5;  ///< m: the window has 2m+1 samples
  int order = 3;        ///< polynomial degree, 1 <= order <= 2m
  /// Relative tolerance on the spacing of t: max |dt_k - h| <= tol * h
  /// (the filter assumes uniform samples; resampleUniform first if not).
  double uniform_tolerance = 1e-6;
};

/// The weights w_k, k = 0..2m, of d^deriv/dt^deriv at offset `at` (-m..m)
/// within the window for unit spacing; divide by h^deriv.
std::vector<double> savitzkyGolayWeights(int half_window, int order, int deriv, int at);

/// The first derivative of each column of `x` (one row per sample, uniform
/// t) by Savitzky-Golay. InvalidArgument for a window longer than the data,
/// an order outside 1..2m, or non-uniform t (naming the sample).
Eigen::MatrixXd savitzkyGolayDerivative(const std::vector<double>& t, const Eigen::MatrixXd& x,
                                        const SavitzkyGolayOptions& options);

struct Derivatives {
  std::vector<Eigen::Vector3d> omega_dot_B;  ///< d omega_B / dt [rad/s^2] (if body rates)
  std::vector<Eigen::Vector3d> v_dot_E;      ///< d v_E / dt [m/s^2] (if velocity)
  SavitzkyGolayOptions options;              ///< for the report
  double window_s = 0.0;                     ///< (2m) h: the time the window spans
};

/// omega_dot_B and v_dot_E of a uniformly sampled FlightData (the ones whose
/// signal is present).
Derivatives differentiate(const FlightData& d, const SavitzkyGolayOptions& options = {});

}  // namespace liedyn::ident
