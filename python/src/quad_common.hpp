// python/src/quad_common.hpp — what the quadcopter units share: the flight
// log as a dict of NumPy arrays, one per column of docs/log-format.md, and
// back; the trajectory object.
#pragma once

#include <string>
#include <vector>

#include "common.hpp"
#include "liedyn/quad/controllers.hpp"
#include "liedyn/quad/flight_log.hpp"

namespace liedyn::python {

/// A reference trajectory (quad/scenarios.hpp) and how it was made, so that
/// its repr says what it is.
struct PyTrajectory {
  quad::Trajectory f;
  std::string description;
};

/// {column: (M,) float64 for every column of quad::logColumns(), in order,
///  "vehicle": str, "method": str, "scenario": str}.
py::dict logToDict(const quad::FlightLog& log);

/// The indices in quad::logColumns() of the named columns; ValueError naming
/// an unknown one and listing the valid names.
std::vector<int> logColumnIndices(const std::vector<std::string>& names, const std::string& what);

/// Only those columns (indices of quad::logColumns()), {name: (M,) float64},
/// no strings: what a flight returns when it keeps a few columns.
py::dict logToDict(const quad::FlightLog& log, const std::vector<int>& columns);

/// The reverse: every column present, 1-D, of one length (ValueError naming
/// the first that is not); the strings optional.
quad::FlightLog dictToLog(const py::dict& d, const std::string& what);

}  // namespace liedyn::python
