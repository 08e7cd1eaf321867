// Implements Report::find, text and json (liedyn/ident/estimators.hpp).
#include <cmath>
#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "liedyn/ident/estimators.hpp"

namespace liedyn::ident {

const Estimate* Report::find(const std::string& name) const {
  for (const Estimate& e : estimates)
    if (e.name == name) return &e;
  return nullptr;
}

std::string Report::text() const {
  std::ostringstream os;
  os << std::setprecision(6);
  os << "identification: " << method << ", loss " << loss;
  if (!integrator.empty()) os << ", integrator " << integrator << ", window " << window << " s";
  if (!preprocessing.empty()) os << "\n  preprocessing: " << preprocessing;
  os << "\n  data: ";
  for (std::size_t i = 0; i < sources.size(); ++i) os << (i ? ", " : "") << sources[i];
  os << " (" << samples << " samples, " << residuals << " residuals)\n";
  if (refit)
    os << "  outliers: " << rejected_samples << " of " << samples << " samples rejected (" << rejected_residuals
       << " residuals; cutoff " << refit_cutoff << "), the rest refitted without a loss\n";
  os << "  solver: " << iterations << " iterations, " << solve_seconds << " s, " << termination << "\n";
  os << "  estimates (value +- 1 sigma";
  if (covariance_clusters > 0) os << ", sigma from the " << covariance << " over " << covariance_clusters << " windows";
  os << "):\n";
  for (const Estimate& e : estimates) {
    os << "    " << std::left << std::setw(22) << e.name << std::right;
    if (e.identifiable) {
      os << std::setw(14) << e.value << " +- " << std::setw(11) << e.sigma << " " << e.unit;
      if (e.value != 0) os << "  (" << std::setprecision(3) << 100 * e.sigma / std::abs(e.value) << "%)" << std::setprecision(6);
      os << "   initial " << e.initial << "\n";
    } else {
      os << "  NOT IDENTIFIABLE (" << e.note << "; solver value " << e.value << " " << e.unit << ")\n";
    }
  }
  if (estimates.size() > 1) {
    os << "  correlations:\n";
    for (std::size_t a = 0; a < estimates.size(); ++a) {
      os << "    " << std::left << std::setw(22) << estimates[a].name << std::right;
      for (std::size_t b = 0; b <= a; ++b)
        os << std::setw(8) << std::fixed << std::setprecision(3)
           << correlation(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)) << std::defaultfloat
           << std::setprecision(6);
      os << "\n";
    }
  }
  os << "  residuals (RMS, noise level used, correlation inflation):\n";
  for (const ChannelStats& c : channels)
    if (c.count > 0) os << "    " << std::left << std::setw(22) << c.name << std::right << std::setw(12) << c.rms << " " << c.unit
       << "  sigma " << c.sigma << "  x" << c.correlation_inflation << "  (" << c.count << ")\n";
  os << "  reciprocal condition of the scaled information matrix: " << reciprocal_condition << "\n";
  for (const std::string& n : notes) os << "  " << n << "\n";
  if (identifiability.empty()) {
    os << "  identifiability: every free parameter is identifiable from these data\n";
  } else {
    os << "  identifiability:\n";
    for (const std::string& s : identifiability) os << "    " << s << "\n";
  }
  return os.str();
}

std::string Report::json() const {
  using nlohmann::json;
  const auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json j;
  j["method"] = method;
  j["loss"] = loss;
  if (!integrator.empty()) {
    j["integrator"] = integrator;
    j["window_s"] = window;
  }
  if (!preprocessing.empty()) j["preprocessing"] = preprocessing;
  j["sources"] = sources;
  j["samples"] = samples;
  j["residuals"] = residuals;
  if (refit) {
    j["refit_inliers"] = true;
    j["rejected_samples"] = rejected_samples;
    j["rejected_residuals"] = rejected_residuals;
    j["refit_cutoff"] = num(refit_cutoff);
  }
  j["iterations"] = iterations;
  j["solve_seconds"] = solve_seconds;
  j["termination"] = termination;
  j["converged"] = converged;
  j["rank_deficient"] = rank_deficient;
  j["reciprocal_condition"] = num(reciprocal_condition);
  j["covariance"] = covariance;
  if (covariance_clusters > 0) j["covariance_clusters"] = covariance_clusters;
  json est = json::array();
  for (const Estimate& e : estimates) {
    json x;
    x["name"] = e.name;
    x["unit"] = e.unit;
    x["initial"] = num(e.initial);
    x["value"] = num(e.value);
    x["sigma"] = e.identifiable ? num(e.sigma) : json(nullptr);
    x["identifiable"] = e.identifiable;
    if (!e.note.empty()) x["note"] = e.note;
    est.push_back(x);
  }
  j["estimates"] = est;
  json corr = json::array();
  for (Eigen::Index a = 0; a < correlation.rows(); ++a) {
    json row = json::array();
    for (Eigen::Index b = 0; b < correlation.cols(); ++b) row.push_back(num(correlation(a, b)));
    corr.push_back(row);
  }
  j["correlation"] = corr;
  json ch = json::array();
  for (const ChannelStats& c : channels)
    ch.push_back({{"name", c.name}, {"unit", c.unit}, {"count", c.count}, {"rms", num(c.rms)},
                  {"sigma", num(c.sigma)}, {"correlation_inflation", num(c.correlation_inflation)}});
  j["channels"] = ch;
  j["identifiability"] = identifiability;
  j["notes"] = notes;
  return j.dump(2) + "\n";
}

}  // namespace liedyn::ident
