// python/src/ident.cpp — system identification (liedyn/ident/, docs/identification.md):
// FlightData, the log readers (the project's CSV, any CSV or PX4 ULog through
// a column map), cutting and resampling, the three estimators
// (ident::Problem::equationError / outputError / thrustStand) and their
// report as Python objects. Everything here is conversion glue around the
// library (liedyn_ident): no estimator template is instantiated in this unit.
// solve() runs with the GIL released.
#include <array>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "liedyn/core/error.hpp"
#include "liedyn/ident/column_map.hpp"
#include "liedyn/ident/estimators.hpp"
#include "liedyn/ident/flight_data.hpp"
#include "liedyn/ident/preprocess.hpp"
#include "liedyn/quad/flight_log.hpp"
#include "liedyn/quad/scenario_registry.hpp"
#include "quad_common.hpp"

namespace liedyn::python {

using namespace liedyn::ident;

namespace {

// ------------------------------------------------------------ arrays <-> series

template <int N>
py::array_t<double> seriesArray(const std::vector<Eigen::Matrix<double, N, 1>>& v) {
  auto out = newArray({static_cast<py::ssize_t>(v.size()), N});
  double* p = out.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (int k = 0; k < N; ++k) p[N * i + static_cast<std::size_t>(k)] = v[i](k);
  }
  return out;
}

py::array_t<double> quaternionSeries(const std::vector<Eigen::Quaterniond>& v) {
  auto out = newArray({static_cast<py::ssize_t>(v.size()), 4});
  double* p = out.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) {
    p[4 * i] = v[i].w();
    p[4 * i + 1] = v[i].x();
    p[4 * i + 2] = v[i].y();
    p[4 * i + 3] = v[i].z();
  }
  return out;
}

py::array_t<double> scalarSeries(const std::vector<double>& v) {
  auto out = newArray({static_cast<py::ssize_t>(v.size())});
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

/// None -> empty (the signal is absent); else an (M, N) array.
template <int N>
std::vector<Eigen::Matrix<double, N, 1>> toSeries(const py::handle& obj, const std::string& what) {
  std::vector<Eigen::Matrix<double, N, 1>> out;
  if (obj.is_none()) return out;
  const auto a = asShape(obj, what, {-1, N});
  out.resize(static_cast<std::size_t>(a.shape(0)));
  const double* p = a.data();
  for (std::size_t i = 0; i < out.size(); ++i) {
    for (int k = 0; k < N; ++k) out[i](k) = p[N * i + static_cast<std::size_t>(k)];
  }
  return out;
}

std::vector<Eigen::Quaterniond> toQuaternionSeries(const py::handle& obj, const std::string& what) {
  std::vector<Eigen::Quaterniond> out;
  if (obj.is_none()) return out;
  const auto a = asShape(obj, what + " (w, x, y, z)", {-1, 4});
  out.reserve(static_cast<std::size_t>(a.shape(0)));
  const double* p = a.data();
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out.emplace_back(p[4 * i], p[4 * i + 1], p[4 * i + 2], p[4 * i + 3]);
  return out;
}

std::vector<double> toScalarSeries(const py::handle& obj, const std::string& what) {
  if (obj.is_none()) return {};
  return toTimes(obj, what);
}

Signal signalFromName(const std::string& name) {
  static constexpr Signal kAll[] = {Signal::kPosition,      Signal::kVelocity,   Signal::kAttitude,
                                    Signal::kBodyRate,      Signal::kSpecificForce, Signal::kRotorSpeed,
                                    Signal::kCommand,       Signal::kBatteryVoltage, Signal::kThrust,
                                    Signal::kTorque};
  std::string names;
  for (const Signal s : kAll) {
    if (signalName(s) == name) return s;
    names += (names.empty() ? "" : ", ") + std::string(signalName(s));
  }
  detail::throwInvalid("unknown signal '", name, "'; the signals are: ", names);
}

std::vector<std::string> signalNames() {
  return {"position", "velocity",       "attitude", "body_rate", "specific_force",
          "rotor_speed", "command", "battery_voltage", "thrust", "torque"};
}

std::string flightDataRepr(const FlightData& d) {
  std::ostringstream out;
  out << "FlightData('" << d.source << "', " << d.size() << " samples";
  if (d.size() > 0) out << ", t " << d.t.front() << " .. " << d.t.back() << " s";
  out << "; signals:";
  bool any = false;
  for (const std::string& n : signalNames()) {
    if (d.has(signalFromName(n))) {
      out << " " << n;
      any = true;
    }
  }
  if (!any) out << " none";
  out << ")";
  return out.str();
}

quad::VehicleParams vehicleOf(const py::handle& obj) {
  if (py::isinstance<py::str>(obj)) return quad::vehicleByNameOrFile(obj.cast<std::string>());
  return obj.cast<quad::VehicleParams>();
}

std::vector<FlightData> logsOf(const py::handle& obj) {
  if (py::isinstance<FlightData>(obj)) return {obj.cast<FlightData>()};
  std::vector<FlightData> logs;
  for (const py::handle item : obj) {
    if (!py::isinstance<FlightData>(item)) {
      throw py::type_error("identification: logs must be FlightData objects (or a list of them), got " +
                           std::string(py::str(py::type::of(item))));
    }
    logs.push_back(item.cast<FlightData>());
  }
  return logs;
}

// ------------------------------------------------------------ options from dicts

/// Reads the keys of `opts` into the fields; an unknown key is a ValueError
/// naming it and the valid ones.
class OptionReader {
 public:
  OptionReader(const py::dict& opts, std::string what) : opts_(opts), what_(std::move(what)) {}

  template <typename T>
  void read(const char* key, T& field) {
    known_.emplace_back(key);
    if (opts_.contains(key)) field = opts_[key].cast<T>();
  }
  void readLoss(const char* key, Loss& field) {
    known_.emplace_back(key);
    if (opts_.contains(key)) field = lossFromName(opts_[key].cast<std::string>());
  }
  /// "pooled" or "per-channel" (EquationErrorOptions::RefitRule).
  void readRefitRule(const char* key, EquationErrorOptions::RefitRule& field) {
    known_.emplace_back(key);
    if (!opts_.contains(key)) return;
    const std::string name = opts_[key].cast<std::string>();
    if (name == "pooled") {
      field = EquationErrorOptions::RefitRule::kPooled;
    } else if (name == "per-channel") {
      field = EquationErrorOptions::RefitRule::kPerChannel;
    } else {
      detail::throwInvalid(what_, ": ", key, " = '", name, "': the rules are pooled, per-channel");
    }
  }
  /// None, a FittedActuatorMap (the thrust stand's) or the JSON text of an
  /// ActuatorMap (ident/actuator_map.hpp, the column map's "actuator_map").
  void readActuatorMap(const char* key, std::optional<ActuatorMap>& field) {
    known_.emplace_back(key);
    if (!opts_.contains(key) || opts_[key].is_none()) return;
    const py::handle v = opts_[key];
    if (py::isinstance<FittedActuatorMap>(v)) {
      field = v.cast<const FittedActuatorMap&>().map;
    } else if (py::isinstance<py::str>(v)) {
      field = ActuatorMap::fromJson(v.cast<std::string>(), what_ + ": " + key);
    } else {
      throw py::type_error(what_ + ": " + key + " must be None, a FittedActuatorMap or the JSON text of a map, got " +
                           std::string(py::str(py::type::handle_of(v).attr("__name__"))));
    }
  }
  void finish() const {
    for (const auto& [k, v] : opts_) {
      (void)v;
      const std::string key = py::str(k);
      bool ok = false;
      for (const std::string& n : known_) ok = ok || n == key;
      if (!ok) {
        std::string names;
        for (const std::string& n : known_) names += (names.empty() ? "" : ", ") + n;
        detail::throwInvalid(what_, ": unknown option '", key, "'; the options are: ", names);
      }
    }
  }

 private:
  const py::dict& opts_;
  std::string what_;
  std::vector<std::string> known_;
};

void readProblemOptions(OptionReader& r, ProblemOptions& o) {
  r.read("free", o.free);
  r.read("mass_per_log", o.mass_per_log);
  r.readLoss("loss", o.loss);
  r.read("loss_scale", o.loss_scale);
  r.read("max_iterations", o.max_iterations);
  r.read("max_relative_sigma", o.max_relative_sigma);
  r.read("min_reciprocal_condition", o.min_reciprocal_condition);
  r.read("max_correlation", o.max_correlation);
  r.read("estimate_noise", o.estimate_noise);
  r.read("verbose", o.verbose);
}

// ------------------------------------------------------------ report objects

py::dict readReportDict(const ReadReport& r) {
  py::dict d;
  d["rows_read"] = r.rows_read;
  d["rows_kept"] = r.rows_kept;
  d["rows_dropped_non_finite"] = r.rows_dropped_non_finite;
  d["dropped_lines"] = r.dropped_lines;
  d["samples_outside_ulog_span"] = r.samples_outside_ulog_span;
  d["resampling"] = r.resampling;
  return d;
}

std::vector<std::string> identifiableNames(const Report& r) {
  std::vector<std::string> names;
  for (const Estimate& e : r.estimates) {
    if (e.identifiable) names.push_back(e.name);
  }
  return names;
}

}  // namespace

void initIdent(py::module_& root) {
  py::module_ m = root.def_submodule(
      "ident",
      "System identification (liedyn/ident/, docs/identification.md): log -> FlightData ->\n"
      "Problem (equation error, output error, thrust stand) -> solve() -> Solution with the report.");

  m.def("parameter_names", &parameterNames,
        "The constants the estimators know by name: k2, kappa, mass, Jxx, Jyy, Jzz, drag_x/y/z,\n"
        "and the per-log nuisance parameters accel_bias (equation error), gyro_bias (output error).");
  m.def("signal_names", &signalNames, "The signals a FlightData may carry, as has() and require() name them.");

  // -------------------------------------------------------------- FlightData
  py::class_<FlightData>(m, "FlightData",
                         "The time series identification works on (ident/flight_data.hpp), in liedyn's\n"
                         "conventions: SI units, E = ENU, B = FLU, q_EB as (w, x, y, z), rotor speeds\n"
                         "signed [rad/s] in the vehicle's order. Absent signals are arrays with 0 rows.")
      .def(py::init([](const py::handle& t, const std::string& source, const py::handle& position,
                       const py::handle& velocity, const py::handle& attitude, const py::handle& body_rate,
                       const py::handle& specific_force, const py::handle& rotor_speed, const py::handle& command,
                       const py::handle& battery_voltage, const py::handle& thrust, const py::handle& torque,
                       const std::map<std::string, std::vector<double>>& extra,
                       const std::map<std::string, std::string>& metadata) {
             FlightData d;
             d.source = source;
             d.t = toTimes(t, "FlightData: t");
             d.s_E = toSeries<3>(position, "FlightData: position");
             d.v_E = toSeries<3>(velocity, "FlightData: velocity");
             d.q_EB = toQuaternionSeries(attitude, "FlightData: attitude");
             d.omega_B = toSeries<3>(body_rate, "FlightData: body_rate");
             d.specific_force_B = toSeries<3>(specific_force, "FlightData: specific_force");
             d.rotor_speed = toSeries<4>(rotor_speed, "FlightData: rotor_speed");
             d.command = toSeries<4>(command, "FlightData: command");
             d.battery_voltage = toScalarSeries(battery_voltage, "FlightData: battery_voltage");
             d.thrust = toScalarSeries(thrust, "FlightData: thrust");
             d.torque = toScalarSeries(torque, "FlightData: torque");
             d.extra = extra;
             d.metadata = metadata;
             d.validate();
             return d;
           }),
           py::arg("t"), py::kw_only(), py::arg("source") = "<python>", py::arg("position") = py::none(),
           py::arg("velocity") = py::none(), py::arg("attitude") = py::none(), py::arg("body_rate") = py::none(),
           py::arg("specific_force") = py::none(), py::arg("rotor_speed") = py::none(),
           py::arg("command") = py::none(), py::arg("battery_voltage") = py::none(), py::arg("thrust") = py::none(),
           py::arg("torque") = py::none(), py::arg("extra") = std::map<std::string, std::vector<double>>{},
           py::arg("metadata") = std::map<std::string, std::string>{},
           "FlightData(t, *, source, position (M, 3), velocity (M, 3), attitude (M, 4) (w, x, y, z),\n"
           "body_rate (M, 3), specific_force (M, 3), rotor_speed (M, 4), command (M, 4),\n"
           "battery_voltage (M,), thrust (M,), torque (M,), extra {name: (M,)}, metadata {str: str}):\n"
           "validated (ValueError naming source, signal and sample).")
      .def_static(
          "from_log",
          [](const py::dict& log, const std::string& source) {
            return fromFlightLog(dictToLog(log, "FlightData.from_log: log"), source);
          },
          py::arg("log"), py::arg("source") = "<python log>",
          "The project's flight log (a dict of arrays from quad.simulate / measure / read_csv) as\n"
          "identification data: every signal except the controller's command columns (fromFlightLog).")
      .def_static(
          "read_csv",
          [](const std::string& path) { return fromFlightLog(quad::readCsvFile(path), path); }, py::arg("path"),
          "A CSV log in the project's format (docs/log-format.md) as identification data.")
      .def_readwrite("source", &FlightData::source, "The file name (or names) for messages and reports.")
      .def_property(
          "t", [](const FlightData& d) { return scalarSeries(d.t); },
          [](FlightData& d, const py::handle& v) { d.t = toTimes(v, "FlightData.t"); }, "Times [s], (M,).")
      .def_property(
          "position", [](const FlightData& d) { return seriesArray(d.s_E); },
          [](FlightData& d, const py::handle& v) { d.s_E = toSeries<3>(v, "FlightData.position"); },
          "s_E [m], (M, 3) (0 rows: absent).")
      .def_property(
          "velocity", [](const FlightData& d) { return seriesArray(d.v_E); },
          [](FlightData& d, const py::handle& v) { d.v_E = toSeries<3>(v, "FlightData.velocity"); },
          "v_E [m/s], (M, 3).")
      .def_property(
          "attitude", [](const FlightData& d) { return quaternionSeries(d.q_EB); },
          [](FlightData& d, const py::handle& v) { d.q_EB = toQuaternionSeries(v, "FlightData.attitude"); },
          "q_EB as (w, x, y, z), (M, 4).")
      .def_property(
          "body_rate", [](const FlightData& d) { return seriesArray(d.omega_B); },
          [](FlightData& d, const py::handle& v) { d.omega_B = toSeries<3>(v, "FlightData.body_rate"); },
          "omega_B [rad/s], (M, 3).")
      .def_property(
          "specific_force", [](const FlightData& d) { return seriesArray(d.specific_force_B); },
          [](FlightData& d, const py::handle& v) { d.specific_force_B = toSeries<3>(v, "FlightData.specific_force"); },
          "specific_force_B = R^T (a - g) [m/s^2], (M, 3).")
      .def_property(
          "rotor_speed", [](const FlightData& d) { return seriesArray(d.rotor_speed); },
          [](FlightData& d, const py::handle& v) { d.rotor_speed = toSeries<4>(v, "FlightData.rotor_speed"); },
          "Signed rotor speeds [rad/s], the vehicle's order, (M, 4).")
      .def_property(
          "command", [](const FlightData& d) { return seriesArray(d.command); },
          [](FlightData& d, const py::handle& v) { d.command = toSeries<4>(v, "FlightData.command"); },
          "Raw actuator commands, as logged, (M, 4).")
      .def_property(
          "battery_voltage", [](const FlightData& d) { return scalarSeries(d.battery_voltage); },
          [](FlightData& d, const py::handle& v) {
            d.battery_voltage = toScalarSeries(v, "FlightData.battery_voltage");
          },
          "[V], (M,).")
      .def_property(
          "thrust", [](const FlightData& d) { return scalarSeries(d.thrust); },
          [](FlightData& d, const py::handle& v) { d.thrust = toScalarSeries(v, "FlightData.thrust"); },
          "Total measured thrust (thrust stand) [N], (M,).")
      .def_property(
          "torque", [](const FlightData& d) { return scalarSeries(d.torque); },
          [](FlightData& d, const py::handle& v) { d.torque = toScalarSeries(v, "FlightData.torque"); },
          "Measured reaction torque about 3^B (thrust stand) [N m], (M,).")
      .def_readwrite("extra", &FlightData::extra, "Named extra channels of a column map, in the log's units.")
      .def_readwrite("metadata", &FlightData::metadata, "What the reader knows about the data (str: str).")
      .def("__len__", &FlightData::size, "The number of samples.")
      .def(
          "has", [](const FlightData& d, const std::string& s) { return d.has(signalFromName(s)); },
          py::arg("signal"), "Whether the signal (a name of signal_names()) is present.")
      .def("validate", &FlightData::validate,
           "ValueError naming source, signal and sample for a length mismatch, a non-finite value,\n"
           "a time that does not increase, a quaternion off unit norm by more than 1e-6.")
      .def(
          "require",
          [](const FlightData& d, const std::vector<std::string>& signals, const std::string& method) {
            std::vector<Signal> s;
            for (const std::string& n : signals) s.push_back(signalFromName(n));
            d.require(s, method);
          },
          py::arg("signals"), py::arg("method"), "validate(), then ValueError naming the first missing signal.")
      .def("__repr__", &flightDataRepr)
      .def(py::pickle([](const FlightData& d) {
                        py::dict s;
                        s["source"] = d.source;
                        s["t"] = scalarSeries(d.t);
                        s["position"] = seriesArray(d.s_E);
                        s["velocity"] = seriesArray(d.v_E);
                        s["attitude"] = quaternionSeries(d.q_EB);
                        s["body_rate"] = seriesArray(d.omega_B);
                        s["specific_force"] = seriesArray(d.specific_force_B);
                        s["rotor_speed"] = seriesArray(d.rotor_speed);
                        s["command"] = seriesArray(d.command);
                        s["battery_voltage"] = scalarSeries(d.battery_voltage);
                        s["thrust"] = scalarSeries(d.thrust);
                        s["torque"] = scalarSeries(d.torque);
                        s["extra"] = d.extra;
                        s["metadata"] = d.metadata;
                        return s;
                      },
                      [](const py::dict& s) {
                        FlightData d;
                        d.source = s["source"].cast<std::string>();
                        d.t = toTimes(s["t"], "FlightData: t");
                        d.s_E = toSeries<3>(s["position"], "FlightData: position");
                        d.v_E = toSeries<3>(s["velocity"], "FlightData: velocity");
                        d.q_EB = toQuaternionSeries(s["attitude"], "FlightData: attitude");
                        d.omega_B = toSeries<3>(s["body_rate"], "FlightData: body_rate");
                        d.specific_force_B = toSeries<3>(s["specific_force"], "FlightData: specific_force");
                        d.rotor_speed = toSeries<4>(s["rotor_speed"], "FlightData: rotor_speed");
                        d.command = toSeries<4>(s["command"], "FlightData: command");
                        d.battery_voltage = toScalarSeries(s["battery_voltage"], "FlightData: battery_voltage");
                        d.thrust = toScalarSeries(s["thrust"], "FlightData: thrust");
                        d.torque = toScalarSeries(s["torque"], "FlightData: torque");
                        d.extra = s["extra"].cast<std::map<std::string, std::vector<double>>>();
                        d.metadata = s["metadata"].cast<std::map<std::string, std::string>>();
                        return d;
                      }));

  // -------------------------------------------------------------- readers
  py::class_<ColumnMap>(m, "ColumnMap",
                        "How a foreign log (CSV or PX4 ULog) maps onto a FlightData: columns, units,\n"
                        "frames (ident/column_map.hpp; schema in docs/identification.md, 'Column maps').")
      .def_static("from_json", &ColumnMap::fromJson, py::arg("json"), py::arg("source") = "<json>",
                  "Parses and checks a map; ValueError naming the key for anything wrong.")
      .def_static("read_file", &ColumnMap::readFile, py::arg("path"), "Reads and checks a map file.")
      .def("columns", &ColumnMap::columns, "Every column (or ULog topic field) the map reads, time first.")
      .def_readonly("source", &ColumnMap::source, "The map's file name, for messages.")
      .def_property_readonly(
          "format", [](const ColumnMap& c) { return c.format == LogFormat::kULog ? "ulog" : "csv"; },
          "'csv' or 'ulog'.")
      .def("__repr__", [](const ColumnMap& c) {
        return "ColumnMap('" + c.source + "', " + (c.format == LogFormat::kULog ? "ulog" : "csv") + ")";
      });

  m.def(
      "read_log",
      [](const std::string& path, const ColumnMap& map, const std::string& non_finite, std::size_t min_rows,
         const std::optional<std::array<int, 4>>& vehicle_spin, bool ulog_allow_truncated_end, bool with_report)
          -> py::object {
        ReadOptions ro;
        if (non_finite == "error") {
          ro.non_finite = ReadOptions::NonFinite::kError;
        } else if (non_finite == "drop") {
          ro.non_finite = ReadOptions::NonFinite::kDrop;
        } else {
          detail::throwInvalid("read_log: non_finite must be 'error' or 'drop', got '", non_finite, "'");
        }
        ro.min_rows = min_rows;
        ro.vehicle_spin = vehicle_spin;
        ro.ulog_allow_truncated_end = ulog_allow_truncated_end;
        ReadReport report;
        FlightData d;
        {
          py::gil_scoped_release release;
          d = readLogFile(path, map, ro, &report);
        }
        if (!with_report) return py::cast(std::move(d));
        return py::make_tuple(std::move(d), readReportDict(report));
      },
      py::arg("path"), py::arg("map"), py::arg("non_finite") = "error", py::arg("min_rows") = 2,
      py::arg("vehicle_spin") = py::none(), py::arg("ulog_allow_truncated_end") = false,
      py::arg("with_report") = false,
      "A CSV or PX4 ULog log through a column map (readLogFile, by the map's format).\n"
      "non_finite: 'error' (ValueError naming line and column) or 'drop' (counted);\n"
      "vehicle_spin: the 4 spins (+-1) when the map says \"spin\": \"vehicle\";\n"
      "with_report=True returns (FlightData, {rows_read, rows_kept, rows_dropped_non_finite, ...}).");
  m.def("cut_window", &cutWindow, py::arg("data"), py::arg("t0"), py::arg("t1"),
        "The samples with t0 <= t <= t1 (ValueError for t0 >= t1 or fewer than 2 left).");
  m.def("resample_uniform", &resampleUniform, py::arg("data"), py::arg("rate_hz"),
        "The data on a uniform grid: linear interpolation, slerp for the attitude.");

  // -------------------------------------------------------------- report
  py::class_<Estimate>(m, "Estimate", "One estimated quantity of a Report.")
      .def_readonly("name", &Estimate::name, "'k2', 'kappa', 'accel_bias_z[log 1]', ...")
      .def_readonly("unit", &Estimate::unit, "Its unit.")
      .def_readonly("initial", &Estimate::initial, "The start value (the vehicle's).")
      .def_readonly("value", &Estimate::value, "The estimate.")
      .def_readonly("sigma", &Estimate::sigma, "Its standard deviation (NaN when not identifiable).")
      .def_readonly("identifiable", &Estimate::identifiable, "False: the data do not determine it.")
      .def_readonly("note", &Estimate::note, "Why not identifiable, or 'at its bound'.")
      .def("__repr__", [](const Estimate& e) {
        std::ostringstream out;
        out.precision(17);
        out << "Estimate(" << e.name << " = " << e.value << " +- " << e.sigma << " " << e.unit
            << (e.identifiable ? "" : ", not identifiable") << ")";
        return out.str();
      });
  py::class_<ChannelStats>(m, "ChannelStats", "The residuals of one channel of a Report.")
      .def_readonly("name", &ChannelStats::name, "The channel ('specific_force_z', 'position', ...).")
      .def_readonly("unit", &ChannelStats::unit, "Its unit.")
      .def_readonly("count", &ChannelStats::count, "Residuals in the channel.")
      .def_readonly("rms", &ChannelStats::rms, "RMS of its residuals, in its unit.")
      .def_readonly("sigma", &ChannelStats::sigma, "The noise level used for the covariance.")
      .def_readonly("correlation_inflation", &ChannelStats::correlation_inflation,
                    "sqrt(1 + 2 sum rho_k): the autocorrelation's inflation of sigma.")
      .def("__repr__", [](const ChannelStats& c) {
        std::ostringstream out;
        out << "ChannelStats(" << c.name << ": rms " << c.rms << " " << c.unit << ", " << c.count << " residuals)";
        return out.str();
      });
  py::class_<Report>(m, "Report",
                     "What an identification found (ident/estimators.hpp Report): estimates with sigmas,\n"
                     "their correlations, the identifiability verdicts, the residuals per channel and\n"
                     "Ceres' termination. text() and json() are the C++ report's own texts.")
      .def_readonly("method", &Report::method, "'static', 'equation-error' or 'output-error'.")
      .def_readonly("loss", &Report::loss, "'none', 'huber' or 'cauchy'.")
      .def_readonly("integrator", &Report::integrator, "The output error's integrator.")
      .def_readonly("sources", &Report::sources, "The logs.")
      .def_readonly("samples", &Report::samples, "Samples used.")
      .def_readonly("residuals", &Report::residuals, "Residuals in the fit.")
      .def_readonly("window", &Report::window, "The output error's window [s].")
      .def_readonly("preprocessing", &Report::preprocessing, "The equation error's differentiator and window.")
      .def_readonly("estimates", &Report::estimates, "list of Estimate.")
      .def_readonly("correlation", &Report::correlation,
                    "Correlation matrix of the identifiable estimates, in the order of correlation_names.")
      .def_property_readonly("correlation_names", &identifiableNames,
                             "The names of the rows and columns of correlation.")
      .def_readonly("channels", &Report::channels, "list of ChannelStats.")
      .def_readonly("iterations", &Report::iterations, "Ceres iterations.")
      .def_readonly("solve_seconds", &Report::solve_seconds, "Wall time of the solve.")
      .def_readonly("termination", &Report::termination, "Ceres' termination type and message.")
      .def_readonly("converged", &Report::converged, "Whether Ceres converged.")
      .def_readonly("identifiability", &Report::identifiability,
                    "The problems found: rank deficiency (null space), unidentifiable or badly\n"
                    "conditioned parameters (empty: none).")
      .def_readonly("rank_deficient", &Report::rank_deficient, "Whether the information matrix is singular.")
      .def_readonly("notes", &Report::notes, "Further results (the thrust stand's actuator map).")
      .def_readonly("reciprocal_condition", &Report::reciprocal_condition,
                    "Of the scaled information matrix.")
      .def_readonly("refit", &Report::refit,
                    "Whether the equation error's robust-then-refit ran (refit_inliers with a loss).")
      .def_readonly("rejected_samples", &Report::rejected_samples, "Samples the refit rejected as outliers.")
      .def_readonly("rejected_residuals", &Report::rejected_residuals, "Residuals the refit rejected.")
      .def_readonly("refit_cutoff", &Report::refit_cutoff,
                    "The refit's cutoff (of the pooled t^2, or of |t| per channel).")
      .def_readonly("covariance", &Report::covariance,
                    "How the standard deviations were found: 'model' or 'window sandwich'\n"
                    "(the output error's window_sandwich).")
      .def_readonly("covariance_clusters", &Report::covariance_clusters,
                    "The window sandwich's number of windows (0 for the model covariance).")
      .def_property_readonly(
          "values",
          [](const Report& r) {
            py::dict d;
            for (const Estimate& e : r.estimates) d[py::str(e.name)] = e.value;
            return d;
          },
          "{name: value} of every estimate.")
      .def_property_readonly(
          "sigmas",
          [](const Report& r) {
            py::dict d;
            for (const Estimate& e : r.estimates) d[py::str(e.name)] = e.sigma;
            return d;
          },
          "{name: sigma} of every estimate (NaN: not identifiable).")
      .def_property_readonly(
          "rms",
          [](const Report& r) {
            py::dict d;
            for (const ChannelStats& c : r.channels) d[py::str(c.name)] = c.rms;
            return d;
          },
          "{channel: RMS of its residuals}.")
      .def(
          "estimate",
          [](const Report& r, const std::string& name) {
            const Estimate* e = r.find(name);
            if (e == nullptr) {
              std::string names;
              for (const Estimate& x : r.estimates) names += (names.empty() ? "" : ", ") + x.name;
              throw py::key_error("report: no estimate '" + name + "'; the estimates are: " + names);
            }
            return *e;
          },
          py::arg("name"), "The Estimate of that name (KeyError listing the names otherwise).")
      .def("text", &Report::text, "Human-readable: one estimate a line, the channels, the verdicts.")
      .def("json", &Report::json, "The report as JSON text (what `liedyn identify --json` prints).")
      .def("__repr__", [](const Report& r) {
        return "Report(" + r.method + ", " + std::to_string(r.estimates.size()) + " estimates, " +
               (r.converged ? "converged" : "not converged") + ")";
      });
  py::class_<FittedActuatorMap>(m, "FittedActuatorMap",
                                "The thrust stand's actuator map: rotor speed of (pwm / 65535) vbat.")
      .def_property_readonly(
          "coefficients", [](const FittedActuatorMap& a) { return a.map.coefficients; }, "c_0 .. c_n.")
      .def_readonly("sigma", &FittedActuatorMap::sigma, "Of each coefficient.")
      .def_readonly("rms", &FittedActuatorMap::rms, "[rad/s] of the fit.")
      .def_readonly("samples", &FittedActuatorMap::samples, "Samples fitted.")
      .def("to_json", [](const FittedActuatorMap& a) { return a.map.toJson(); },
           "The map as JSON (actuator_map.hpp's schema; a column map's 'actuator_map').");
  py::class_<Solution>(m, "Solution", "The result of Problem.solve().")
      .def_readonly("vehicle", &Solution::vehicle, "The input vehicle with the estimates put in.")
      .def_readonly("vehicle_valid", &Solution::vehicle_valid,
                    "False: the estimates fail VehicleParams validation (the report says why)\n"
                    "and vehicle is the input vehicle.")
      .def_readonly("report", &Solution::report, "The Report.")
      .def_readonly("actuator_map", &Solution::actuator_map,
                    "The thrust stand's FittedActuatorMap (with commands and battery voltage), else None.");

  // -------------------------------------------------------------- problems
  py::class_<Problem>(m, "Problem",
                      "One identification problem over one or more logs (shared constants, per-log\n"
                      "nuisance parameters). Build with equation_error / output_error / thrust_stand\n"
                      "(or liedyn.ident's functions of the same names); solve() once.")
      .def_static(
          "equation_error",
          [](const py::handle& logs, const py::handle& vehicle, const py::dict& options) {
            ProblemOptions po;
            EquationErrorOptions ee;
            OptionReader r(options, "equation_error");
            readProblemOptions(r, po);
            r.read("half_window", ee.differentiator.half_window);
            r.read("order", ee.differentiator.order);
            r.read("uniform_tolerance", ee.differentiator.uniform_tolerance);
            r.read("smooth_regressors", ee.smooth_regressors);
            r.read("trim", ee.trim);
            r.read("specific_force_sigma", ee.specific_force_sigma);
            r.read("body_rate_derivative_sigma", ee.body_rate_derivative_sigma);
            r.read("compress", ee.compress);
            r.read("rotor_speed_relative_sigma", ee.rotor_speed_relative_sigma);
            r.read("torque_rows_in_rotor_units", ee.torque_rows_in_rotor_units);
            r.read("robust_weight_per_sample", ee.robust_weight_per_sample);
            r.read("refit_inliers", ee.refit_inliers);
            r.readRefitRule("refit_rule", ee.refit_rule);
            r.readActuatorMap("actuator_map", ee.actuator_map);
            r.read("motor_lag", ee.motor_lag);
            r.finish();
            return Problem::equationError(logsOf(logs), vehicleOf(vehicle), po, ee);
          },
          py::arg("logs"), py::arg("vehicle"), py::arg("options") = py::dict(),
          "The equation-error problem (options: a dict of ProblemOptions and\n"
          "EquationErrorOptions fields; liedyn.ident.equation_error spells them out).")
      .def_static(
          "output_error",
          [](const py::handle& logs, const py::handle& vehicle, const py::dict& options) {
            ProblemOptions po;
            OutputErrorOptions oe;
            OptionReader r(options, "output_error");
            readProblemOptions(r, po);
            r.read("integrator", oe.integrator);
            r.read("window", oe.window);
            r.read("step", oe.step);
            r.read("position_sigma", oe.position_sigma);
            r.read("velocity_sigma", oe.velocity_sigma);
            r.read("attitude_sigma", oe.attitude_sigma);
            r.read("body_rate_sigma", oe.body_rate_sigma);
            r.read("use_position", oe.use_position);
            r.read("use_velocity", oe.use_velocity);
            r.read("use_attitude", oe.use_attitude);
            r.read("use_body_rate", oe.use_body_rate);
            r.read("numeric_diff", oe.numeric_diff);
            r.readActuatorMap("actuator_map", oe.actuator_map);
            r.read("command_zero_order_hold", oe.command_zero_order_hold);
            r.read("command_history", oe.command_history);
            r.read("covariance_by_ceres", oe.covariance_by_ceres);
            r.read("window_sandwich", oe.window_sandwich);
            r.finish();
            return Problem::outputError(logsOf(logs), vehicleOf(vehicle), po, oe);
          },
          py::arg("logs"), py::arg("vehicle"), py::arg("options") = py::dict(),
          "The output-error problem by multiple shooting (options: ProblemOptions and\n"
          "OutputErrorOptions fields; liedyn.ident.output_error spells them out).")
      .def_static(
          "thrust_stand",
          [](const FlightData& stand, const py::handle& vehicle, const py::dict& options) {
            ProblemOptions po;
            po.free = {"k2"};
            OptionReader r(options, "thrust_stand");
            readProblemOptions(r, po);
            r.finish();
            return Problem::thrustStand(stand, vehicleOf(vehicle), po);
          },
          py::arg("stand"), py::arg("vehicle"), py::arg("options") = py::dict(),
          "The static thrust-stand problem: T = k2 sum w_i^2, Q = k1 sum spin_i w_i^2.")
      .def(
          "solve",
          [](Problem& p) {
            py::gil_scoped_release release;
            return p.solve();
          },
          "Solves (Ceres, the GIL released) and returns the Solution; a second call is a ValueError.");
}

}  // namespace liedyn::python
