// liedyn/ident/column_map.hpp — reading a foreign log (a CSV with its own
// columns, units and frames, or a PX4 ULog) into a FlightData through a
// column map: a JSON file saying, for each signal, where it is, in what
// unit and in what frame. The schema, with a worked example, is in
// docs/identification.md ("Column maps"); in short:
//
//   {
//     "format": "csv",                        "csv" (default) or "ulog"
//     "delimiter": ",",                       csv only, one character
//     "frames": {"earth": "NED", "body": "FRD"},   defaults: ENU, FLU
//     "time": {"column": "timestamp", "unit": "us", "start_at_zero": true},
//        units s, ms, us, ns, unix_s (unix_s always starts at zero);
//        or {"sample_index": true, "period": 1.0} for a log without time;
//        ulog: {"topic": "sensor_combined"} or {"rate_hz": 100}
//     "position":  {"columns": ["x","y","z"], "unit": "m"},        m, cm, mm
//     "velocity":  {"columns": [...], "unit": "m/s", "frame": "FRD"},
//        earth (ENU/NED) or body (FLU/FRD, rotated to E with the attitude)
//     "attitude":  {"quaternion": ["qw","qx","qy","qz"], "order": "wxyz"}
//               or {"quaternion": [...], "order": "xyzw"}
//               or {"euler_zyx": ["roll","pitch","yaw"], "unit": "deg"}
//     "body_rate": {"columns": [...], "unit": "deg/s"},  rad/s, deg/s;
//        "frame" body (default) or earth (rotated to B with the attitude)
//     "specific_force": {"columns": [...], "unit": "g", "g": 9.81},  m/s^2, g
//     "rotor_speed": {"columns": [4 names], "unit": "rpm"},  rad/s, rpm, erpm
//        (erpm needs "pole_pairs"); "signed": false (default) takes the
//        spin from "rotors"
//     "command": {"columns": [4 names], "unit": "pwm"},  kept as logged
//     "rotors": {"order": [0,1,2,3], "spin": [1,-1,1,-1] | "vehicle"},
//        vehicle rotor i is the order[i]-th column of rotor_speed/command;
//        spin of vehicle rotor i (+1 counter-clockwise about 3^B)
//     "battery_voltage": {"column": "vbat", "unit": "V"},   V, mV
//     "thrust": {"column": "weight[g]", "unit": "gf"},      N, gf, kgf
//     "torque": {"column": "tz", "unit": "N m"},            N m, N mm
//     "extra": {"landed": {"column": "landed"}},            kept as logged
//     "actuator_map": {...}                   actuator_map.hpp's schema
//   }
// A ulog map names topic fields "topic.field" ("topic:1.field" for
// instance 1); "name[a..b]" in a column list expands to name[a] .. name[b].
//
// Every error is liedyn::InvalidArgument naming the map (and key), or the
// log with its line and column: a missing column, a non-numeric cell, a
// NaN or Inf (or dropped with a count, ReadOptions::non_finite), time that
// does not increase, fewer rows than ReadOptions::min_rows. Nothing is
// guessed: every signal names its unit.
#pragma once

#include <array>
#include <istream>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "liedyn/ident/actuator_map.hpp"
#include "liedyn/ident/flight_data.hpp"
#include "liedyn/ident/frames.hpp"

namespace liedyn::ident {

class ULog;

enum class LogFormat { kCsv, kULog };

struct ColumnMap {
  /// A 3-vector signal: columns, a factor to SI, and the frame of its
  /// coordinates (earth or body).
  struct Vector {
    std::array<std::string, 3> columns;
    double to_si = 1.0;
    bool earth = false;  ///< true: `earth_frame` coordinates; false: `body_frame`
    EarthFrame earth_frame = EarthFrame::kENU;
    BodyFrame body_frame = BodyFrame::kFLU;
  };
  struct Attitude {
    enum class Kind { kQuaternionWxyz, kQuaternionXyzw, kEulerZyx };
    Kind kind = Kind::kQuaternionWxyz;
    std::vector<std::string> columns;  ///< 4 (quaternion) or 3 (roll, pitch, yaw)
    double angle_to_rad = 1.0;         ///< Euler angles only
    EarthFrame earth_frame = EarthFrame::kENU;
    BodyFrame body_frame = BodyFrame::kFLU;
  };
  /// Four rotor channels, in the log's numbering.
  struct Rotors {
    std::array<std::string, 4> columns;
    double to_si = 1.0;  ///< rad/s per unit (rotor_speed); 1 for commands
    bool is_signed = false;  ///< rotor_speed: the log's values carry the sign
    std::string unit;        ///< as written in the map
  };
  struct Scalar {
    std::string column;
    double to_si = 1.0;
  };

  std::string source;  ///< the map's file name, for messages
  LogFormat format = LogFormat::kCsv;
  char delimiter = ',';
  EarthFrame earth_frame = EarthFrame::kENU;  ///< the "frames" defaults
  BodyFrame body_frame = BodyFrame::kFLU;

  // time
  std::string time_column;     ///< csv; empty with sample_index
  double time_to_s = 1.0;
  bool time_start_at_zero = false;
  bool time_is_unix = false;
  bool sample_index = false;   ///< no time column: t = i * sample_period
  double sample_period = 1.0;
  std::string time_topic;      ///< ulog: the time base topic, or
  double time_rate_hz = 0.0;   ///< ulog: a uniform rate over the common span

  std::optional<Vector> position, velocity, body_rate, specific_force;
  std::optional<Attitude> attitude;
  std::optional<Rotors> rotor_speed, command;
  std::array<int, 4> rotor_order = {0, 1, 2, 3};
  std::optional<std::array<int, 4>> rotor_spin;  ///< empty: "vehicle" (ReadOptions::vehicle_spin)
  bool rotor_spin_from_vehicle = false;
  std::optional<Scalar> battery_voltage, thrust, torque;
  std::map<std::string, Scalar> extra;
  std::optional<ActuatorMap> actuator_map;

  /// Parses and checks a map (`source` names it in messages): unknown keys,
  /// units and frames, wrong column counts, a missing "unit", an order that
  /// is not a permutation of 0..3, spins other than +-1 are errors naming
  /// the key.
  static ColumnMap fromJson(std::string_view json, std::string source);
  static ColumnMap readFile(const std::string& path);

  /// Every column (or topic field) the map reads, time first.
  std::vector<std::string> columns() const;
};

struct ReadOptions {
  enum class NonFinite { kError, kDrop };
  /// A row with a NaN or Inf in a column the map reads: an error naming
  /// line and column (default), or dropped and counted in ReadReport.
  NonFinite non_finite = NonFinite::kError;
  /// Fewer rows (after dropping) is an error: the caller states what its
  /// method needs.
  std::size_t min_rows = 2;
  /// The spins when the map says "spin": "vehicle" (VehicleParams rotors).
  std::optional<std::array<int, 4>> vehicle_spin;
  /// readLogFile of a ULog: accept a file cut inside its last message
  /// (ULogOptions::allow_truncated_end).
  bool ulog_allow_truncated_end = false;
};

/// What a reader did, for the report.
struct ReadReport {
  std::size_t rows_read = 0;      ///< data rows (or base samples) seen
  std::size_t rows_kept = 0;
  std::size_t rows_dropped_non_finite = 0;
  std::vector<std::size_t> dropped_lines;  ///< first few dropped lines (1-based)
  std::size_t samples_outside_ulog_span = 0;  ///< ulog base samples outside a topic's span
  std::string resampling;  ///< ulog: what was interpolated how
};

/// A CSV through a column map. `source` names the log in messages.
FlightData readCsvLog(std::istream& in, const std::string& source, const ColumnMap& map,
                      const ReadOptions& options = {}, ReadReport* report = nullptr);
FlightData readCsvLogFile(const std::string& path, const ColumnMap& map,
                          const ReadOptions& options = {}, ReadReport* report = nullptr);
/// A ULog through a column map ("format": "ulog"): every named field is
/// interpolated onto the time base — linearly for scalars and vector
/// components, by slerp for quaternions (shortest arc) — over the span
/// every topic covers (base samples outside it are dropped and counted).
FlightData readULogLog(const ULog& log, const ColumnMap& map, const ReadOptions& options = {},
                       ReadReport* report = nullptr);
/// By the map's format: readCsvLogFile or ULog::readFile + readULogLog.
FlightData readLogFile(const std::string& path, const ColumnMap& map,
                       const ReadOptions& options = {}, ReadReport* report = nullptr);

}  // namespace liedyn::ident
