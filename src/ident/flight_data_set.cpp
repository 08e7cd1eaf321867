// Implements liedyn/ident/flight_data_set.hpp.
#include "liedyn/ident/flight_data_set.hpp"

#include <set>

#include "liedyn/core/error.hpp"

namespace liedyn::ident {

void FlightDataSet::add(FlightData d) {
  d.validate();
  logs.push_back(std::move(d));
}

void FlightDataSet::validate() const {
  if (logs.empty()) detail::throwInvalid("FlightDataSet", vehicle.empty() ? "" : " (" + vehicle + ")", ": no logs");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    if (logs[i].source.empty())
      detail::throwInvalid("FlightDataSet: log ", i, " has no source name (it names the log's parameters)");
    if (!seen.insert(logs[i].source).second)
      detail::throwInvalid("FlightDataSet: two logs are named '", logs[i].source,
                           "' (log ", i, "); per-log parameters need distinct names");
    logs[i].validate();
  }
}

void FlightDataSet::require(const std::vector<Signal>& required, std::string_view method) const {
  validate();
  for (const FlightData& d : logs) d.require(required, method);
}

std::size_t FlightDataSet::totalSamples() const {
  std::size_t n = 0;
  for (const FlightData& d : logs) n += d.size();
  return n;
}

}  // namespace liedyn::ident
