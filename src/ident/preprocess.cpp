// Implements liedyn/ident/preprocess.hpp.
#include "liedyn/ident/preprocess.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "liedyn/core/error.hpp"

namespace liedyn::ident {
namespace {

// Calls f(in_series, out_series) for every signal of a FlightData (extra
// channels included); the series types are double, Vector3d, Vector4d and
// Quaterniond.
template <typename F>
void forEachSeries(const FlightData& in, FlightData& out, F&& f) {
  f(in.s_E, out.s_E);
  f(in.v_E, out.v_E);
  f(in.omega_B, out.omega_B);
  f(in.specific_force_B, out.specific_force_B);
  f(in.q_EB, out.q_EB);
  f(in.rotor_speed, out.rotor_speed);
  f(in.command, out.command);
  f(in.battery_voltage, out.battery_voltage);
  f(in.thrust, out.thrust);
  f(in.torque, out.torque);
  for (const auto& [name, v] : in.extra) f(v, out.extra[name]);
}

FlightData emptyLike(const FlightData& d) {
  FlightData out;
  out.source = d.source;
  out.metadata = d.metadata;
  return out;
}

template <typename T>
T interpolate(const T& a, const T& b, double u) {
  if constexpr (std::is_same_v<T, Eigen::Quaterniond>)
    return a.slerp(u, b).normalized();
  else
    return T((1.0 - u) * a + u * b);
}

}  // namespace

FlightData cutWindow(const FlightData& d, double t0, double t1) {
  if (!std::isfinite(t0) || !std::isfinite(t1) || !(t0 < t1))
    detail::throwInvalid("cutWindow(", d.source, "): the window [", t0, ", ", t1, "] s is not an interval");
  d.validate();
  const auto first = std::lower_bound(d.t.begin(), d.t.end(), t0);
  const auto last = std::upper_bound(d.t.begin(), d.t.end(), t1);
  const auto i0 = static_cast<std::size_t>(first - d.t.begin());
  const auto i1 = static_cast<std::size_t>(last - d.t.begin());
  if (i1 < i0 + 2)
    detail::throwInvalid("cutWindow(", d.source, "): the window [", t0, ", ", t1, "] s holds ",
                         i1 > i0 ? i1 - i0 : 0, " samples of the log's [", d.t.empty() ? 0.0 : d.t.front(),
                         ", ", d.t.empty() ? 0.0 : d.t.back(), "] s; at least 2 are needed");
  FlightData out = emptyLike(d);
  out.t.assign(d.t.begin() + static_cast<std::ptrdiff_t>(i0), d.t.begin() + static_cast<std::ptrdiff_t>(i1));
  forEachSeries(d, out, [&](const auto& in, auto& o) {
    if (in.empty()) return;
    o.assign(in.begin() + static_cast<std::ptrdiff_t>(i0), in.begin() + static_cast<std::ptrdiff_t>(i1));
  });
  out.metadata["window"] = detail::message("[", t0, ", ", t1, "] s");
  return out;
}

FlightData resampleUniform(const FlightData& d, double rate_hz) {
  if (!std::isfinite(rate_hz) || !(rate_hz > 0.0))
    detail::throwInvalid("resampleUniform(", d.source, "): rate ", rate_hz, " Hz must be finite and positive");
  d.validate();
  if (d.size() < 2) detail::throwInvalid("resampleUniform(", d.source, "): ", d.size(), " samples, 2 needed");
  const double h = 1.0 / rate_hz;
  const double span = d.t.back() - d.t.front();
  // The grid ends at the last sample, not beyond it (no extrapolation);
  // the 1e-9 relative slack keeps a last grid point that round-off would
  // place a hair past t.back().
  const auto n = static_cast<std::size_t>(std::floor(span / h * (1.0 + 1e-9))) + 1;
  FlightData out = emptyLike(d);
  out.t.resize(n);
  std::vector<std::size_t> k(n);
  std::vector<double> u(n);
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = std::min(d.t.front() + static_cast<double>(i) * h, d.t.back());
    out.t[i] = t;
    while (j + 2 < d.t.size() && d.t[j + 1] < t) ++j;
    k[i] = j;
    u[i] = std::clamp((t - d.t[j]) / (d.t[j + 1] - d.t[j]), 0.0, 1.0);
  }
  forEachSeries(d, out, [&](const auto& in, auto& o) {
    if (in.empty()) return;
    o.resize(n);
    for (std::size_t i = 0; i < n; ++i) o[i] = interpolate(in[k[i]], in[k[i] + 1], u[i]);
  });
  out.metadata["resampling"] =
      detail::message("uniform ", rate_hz, " Hz: linear interpolation, attitude by slerp");
  return out;
}

std::vector<double> savitzkyGolayWeights(int half_window, int order, int deriv, int at) {
  if (half_window < 1 || order < 1 || order > 2 * half_window)
    detail::throwInvalid("savitzkyGolayWeights: need half_window >= 1 and 1 <= order <= 2 half_window, got m = ",
                         half_window, ", order ", order);
  if (deriv < 0 || deriv > order)
    detail::throwInvalid("savitzkyGolayWeights: derivative ", deriv, " outside 0..order (", order, ")");
  if (at < -half_window || at > half_window)
    detail::throwInvalid("savitzkyGolayWeights: offset ", at, " outside -m..m (m = ", half_window, ")");
  // Least squares on the scaled offsets x_k = k / m (for conditioning):
  // p(x) = sum_j c_j x^j, A_kj = x_k^j, c = (A^T A)^-1 A^T y. The derivative
  // at x_a = at / m is d^T c with d_j = j!/(j-deriv)! x_a^(j-deriv), and
  // d/dk = (1/m) d/dx, so the weights are A (A^T A)^-1 d / m^deriv.
  const int n = 2 * half_window + 1, p = order + 1;
  const double m = half_window;
  Eigen::MatrixXd A(n, p);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < p; ++c) A(r, c) = std::pow((r - half_window) / m, c);
  Eigen::VectorXd dvec = Eigen::VectorXd::Zero(p);
  const double xa = at / m;
  for (int c = deriv; c < p; ++c) {
    double f = 1.0;
    for (int q = 0; q < deriv; ++q) f *= c - q;
    dvec(c) = f * std::pow(xa, c - deriv);
  }
  const Eigen::VectorXd w = A * (A.transpose() * A).ldlt().solve(dvec) / std::pow(m, deriv);
  return std::vector<double>(w.data(), w.data() + n);
}

Eigen::MatrixXd savitzkyGolayDerivative(const std::vector<double>& t, const Eigen::MatrixXd& x,
                                        const SavitzkyGolayOptions& o) {
  const int m = o.half_window;
  const std::size_t n = t.size();
  if (static_cast<std::size_t>(x.rows()) != n)
    detail::throwInvalid("savitzkyGolayDerivative: ", x.rows(), " rows for ", n, " times");
  if (m < 1 || o.order < 1 || o.order > 2 * m)
    detail::throwInvalid("savitzkyGolayDerivative: need half_window >= 1 and 1 <= order <= 2 half_window, got m = ",
                         m, ", order ", o.order);
  const auto len = static_cast<std::size_t>(2 * m + 1);
  if (n < len)
    detail::throwInvalid("savitzkyGolayDerivative: ", n, " samples, shorter than the window of ", len);
  const double h = (t.back() - t.front()) / static_cast<double>(n - 1);
  if (!(h > 0.0) || !std::isfinite(h)) detail::throwInvalid("savitzkyGolayDerivative: time does not increase");
  for (std::size_t i = 1; i < n; ++i)
    if (std::abs((t[i] - t[i - 1]) - h) > o.uniform_tolerance * h)
      detail::throwInvalid("savitzkyGolayDerivative: samples are not uniform at sample ", i, " (dt ",
                           t[i] - t[i - 1], " s, mean ", h, " s); resampleUniform first");
  std::vector<std::vector<double>> w(len);
  for (int a = -m; a <= m; ++a) w[static_cast<std::size_t>(a + m)] = savitzkyGolayWeights(m, o.order, 1, a);
  Eigen::MatrixXd out(static_cast<Eigen::Index>(n), x.cols());
  const auto mm = static_cast<std::size_t>(m);
  for (std::size_t i = 0; i < n; ++i) {
    // The window [s, s + 2m], centred on i where the data allow it.
    const std::size_t s = std::min(i < mm ? 0 : i - mm, n - len);
    const std::vector<double>& wi = w[i - s];
    Eigen::RowVectorXd acc = Eigen::RowVectorXd::Zero(x.cols());
    for (std::size_t k = 0; k < len; ++k) acc += wi[k] * x.row(static_cast<Eigen::Index>(s + k));
    out.row(static_cast<Eigen::Index>(i)) = acc / h;
  }
  return out;
}

Derivatives differentiate(const FlightData& d, const SavitzkyGolayOptions& o) {
  d.validate();
  Derivatives out;
  out.options = o;
  auto run = [&](const std::vector<Eigen::Vector3d>& v, std::vector<Eigen::Vector3d>& dv) {
    if (v.empty()) return;
    Eigen::MatrixXd x(static_cast<Eigen::Index>(v.size()), 3);
    for (std::size_t i = 0; i < v.size(); ++i) x.row(static_cast<Eigen::Index>(i)) = v[i].transpose();
    const Eigen::MatrixXd dx = savitzkyGolayDerivative(d.t, x, o);
    dv.resize(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) dv[i] = dx.row(static_cast<Eigen::Index>(i)).transpose();
  };
  run(d.omega_B, out.omega_dot_B);
  run(d.v_E, out.v_dot_E);
  if (d.size() > 1) out.window_s = 2.0 * o.half_window * (d.t.back() - d.t.front()) / static_cast<double>(d.size() - 1);
  return out;
}

}  // namespace liedyn::ident
