// liedyn/ident/flight_data_set.hpp — several logs of one vehicle, for one
// identification problem: the estimators share the vehicle's constants
// across the logs and give each log its own nuisance parameters (biases,
// optionally the mass), indexed like `logs`.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "liedyn/ident/flight_data.hpp"

namespace liedyn::ident {

struct FlightDataSet {
  std::string vehicle;  ///< the vehicle's name (preset or parameter file), for reports
  std::vector<FlightData> logs;

  std::size_t size() const { return logs.size(); }
  /// Appends a log (validated first).
  void add(FlightData d);
  /// Throws InvalidArgument unless there is at least one log, every log
  /// validates, and their sources are non-empty and distinct (they name the
  /// per-log parameters in reports).
  void validate() const;
  /// validate(), then every log has every signal in `required` (the first
  /// log without one is named).
  void require(const std::vector<Signal>& required, std::string_view method) const;
  /// Total samples over all logs.
  std::size_t totalSamples() const;
};

}  // namespace liedyn::ident
