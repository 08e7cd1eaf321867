// Implements liedyn/ident/column_map.hpp.
#include "liedyn/ident/column_map.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iomanip>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "json_object.hpp"
#include "large_buffer.hpp"
#include "liedyn/ident/csv_table.hpp"
#include "liedyn/ident/ulog.hpp"

namespace liedyn::ident {
namespace {

using internal::json;
using internal::JsonObject;

// Standard gravity, 9.80665 m/s^2 (3rd CGPM, 1901): the "g" of accelerometer
// units and of grams-force unless a map states its own "g".
constexpr double kStandardGravity = 9.80665;
constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRpmToRadPerS = 2.0 * std::numbers::pi / 60.0;  // 1 rev/min = 2 pi / 60 rad/s
// How many ULog samples the base may extend a topic's span and still count
// as inside (none: interpolation never extrapolates).
constexpr double kSpanSlack = 0.0;

struct Unit {
  std::string_view name;
  double to_si;
};

double unitFactor(const JsonObject& o, const std::string& key, std::initializer_list<Unit> units) {
  const std::string u = o.string(key);
  for (const Unit& x : units)
    if (x.name == u) return x.to_si;
  std::string names;
  for (const Unit& x : units) {
    if (!names.empty()) names += ", ";
    names += x.name;
  }
  o.fail(key, "\"", u, "\" is not one of: ", names);
}

// "name[a..b]rest" -> name[a]rest, ..., name[b]rest; anything else as it is.
std::vector<std::string> expand(const std::vector<std::string>& in, const JsonObject& o,
                                const std::string& key) {
  std::vector<std::string> out;
  for (const std::string& s : in) {
    const std::size_t dots = s.find("..");
    const std::size_t open = s.rfind('[', dots);
    const std::size_t close = dots == std::string::npos ? std::string::npos : s.find(']', dots);
    if (dots == std::string::npos || open == std::string::npos || close == std::string::npos) {
      out.push_back(s);
      continue;
    }
    int a = 0, b = 0;
    const auto ra = std::from_chars(s.data() + open + 1, s.data() + dots, a);
    const auto rb = std::from_chars(s.data() + dots + 2, s.data() + close, b);
    if (ra.ec != std::errc() || ra.ptr != s.data() + dots || rb.ec != std::errc() ||
        rb.ptr != s.data() + close || a < 0 || b < a || b - a > 64)
      o.fail(key, "range '", s, "' is not name[a..b] with 0 <= a <= b");
    for (int i = a; i <= b; ++i) {
      std::string e = s.substr(0, open + 1);
      e += std::to_string(i);
      e += s.substr(close);
      out.push_back(std::move(e));
    }
  }
  return out;
}

std::vector<std::string> columnList(const JsonObject& o, const std::string& key, std::size_t n) {
  std::vector<std::string> c = expand(o.strings(key), o, key);
  if (c.size() != n) o.fail(key, "must name ", n, " columns, it names ", c.size());
  for (const std::string& s : c)
    if (s.empty()) o.fail(key, "names an empty column");
  return c;
}

struct FrameChoice {
  bool earth;
  EarthFrame e;
  BodyFrame b;
};

FrameChoice parseFrame(const JsonObject& o, const std::string& key, const std::string& value) {
  if (value == "ENU") return {true, EarthFrame::kENU, BodyFrame::kFLU};
  if (value == "NED") return {true, EarthFrame::kNED, BodyFrame::kFLU};
  if (value == "FLU") return {false, EarthFrame::kENU, BodyFrame::kFLU};
  if (value == "FRD") return {false, EarthFrame::kENU, BodyFrame::kFRD};
  o.fail(key, "\"", value, "\" is not ENU, NED (earth) or FLU, FRD (body)");
}

ColumnMap::Vector parseVector(const JsonObject& parent, const std::string& key, const ColumnMap& m,
                              bool default_earth, bool may_be_earth, bool may_be_body,
                              std::initializer_list<Unit> units, double g = 0.0) {
  const JsonObject o = parent.object(key);
  ColumnMap::Vector v;
  const std::vector<std::string> c = columnList(o, "columns", 3);
  std::copy(c.begin(), c.end(), v.columns.begin());
  if (g > 0.0 && o.has("g")) {
    g = o.number("g");
    if (g <= 0.0) o.fail("g", "must be positive");
  }
  v.to_si = unitFactor(o, "unit", units);
  if (g > 0.0 && o.string("unit") == "g") v.to_si = g;
  v.earth = default_earth;
  v.earth_frame = m.earth_frame;
  v.body_frame = m.body_frame;
  if (o.has("frame")) {
    const FrameChoice f = parseFrame(o, "frame", o.string("frame"));
    v.earth = f.earth;
    if (f.earth) v.earth_frame = f.e; else v.body_frame = f.b;
  }
  if (v.earth && !may_be_earth) o.fail("frame", "must be a body frame (FLU or FRD)");
  if (!v.earth && !may_be_body) o.fail("frame", "must be an earth frame (ENU or NED)");
  o.rejectUnknown();
  return v;
}

ColumnMap::Rotors parseRotors(const JsonObject& parent, const std::string& key, bool speed) {
  const JsonObject o = parent.object(key);
  ColumnMap::Rotors r;
  const std::vector<std::string> c = columnList(o, "columns", 4);
  std::copy(c.begin(), c.end(), r.columns.begin());
  r.unit = o.string("unit");
  if (speed) {
    if (r.unit == "rad/s") {
      r.to_si = 1.0;
    } else if (r.unit == "rpm") {
      r.to_si = kRpmToRadPerS;
    } else if (r.unit == "erpm") {
      const double pp = o.number("pole_pairs");
      if (pp < 1.0 || pp != std::floor(pp)) o.fail("pole_pairs", "must be a positive integer");
      // Electrical rpm = pole pairs x mechanical rpm.
      r.to_si = kRpmToRadPerS / pp;
    } else {
      o.fail("unit", "\"", r.unit, "\" is not one of: rad/s, rpm, erpm");
    }
    r.is_signed = o.boolean("signed", false);
  } else if (r.unit.empty()) {
    o.fail("unit", "must name the command's unit (e.g. \"pwm_us\", \"normalized\")");
  }
  o.rejectUnknown();
  return r;
}

ColumnMap::Scalar parseScalar(const JsonObject& parent, const std::string& key,
                              std::initializer_list<Unit> units, bool with_g = false) {
  const JsonObject o = parent.object(key);
  ColumnMap::Scalar s;
  s.column = o.string("column");
  if (s.column.empty()) o.fail("column", "is empty");
  if (units.size() > 0) {
    s.to_si = unitFactor(o, "unit", units);
    if (with_g && o.has("g")) {
      if (o.string("unit") == "N") o.fail("g", "applies to the units gf and kgf only");
      const double g = o.number("g");
      if (g <= 0.0) o.fail("g", "must be positive");
      s.to_si *= g / kStandardGravity;
    }
  }
  o.rejectUnknown();
  return s;
}

std::array<int, 4> intArray4(const JsonObject& o, const std::string& key) {
  const json& v = o.at(key);
  if (!v.is_array() || v.size() != 4) o.fail(key, "must be a list of 4 integers");
  std::array<int, 4> out{};
  for (std::size_t i = 0; i < 4; ++i) {
    if (!v[i].is_number_integer()) o.fail(key, "must be a list of 4 integers");
    out[i] = v[i].get<int>();
  }
  return out;
}

}  // namespace

ColumnMap ColumnMap::fromJson(std::string_view text, std::string source) {
  const json j = internal::parseJson(text, source);
  const JsonObject o(j, source, "");
  ColumnMap m;
  m.source = source;
  const std::string format = o.string("format", "csv");
  if (format == "csv")
    m.format = LogFormat::kCsv;
  else if (format == "ulog")
    m.format = LogFormat::kULog;
  else
    o.fail("format", "must be \"csv\" or \"ulog\", not \"", format, "\"");
  if (o.has("delimiter")) {
    const std::string d = o.string("delimiter");
    if (d.size() != 1 || d == "\"" || d == "\n" || d == "\r") o.fail("delimiter", "must be one character");
    m.delimiter = d[0];
  }
  if (o.has("frames")) {
    const JsonObject f = o.object("frames");
    const std::string e = f.string("earth", "ENU"), b = f.string("body", "FLU");
    if (e != "ENU" && e != "NED") f.fail("earth", "must be \"ENU\" or \"NED\"");
    if (b != "FLU" && b != "FRD") f.fail("body", "must be \"FLU\" or \"FRD\"");
    m.earth_frame = e == "ENU" ? EarthFrame::kENU : EarthFrame::kNED;
    m.body_frame = b == "FLU" ? BodyFrame::kFLU : BodyFrame::kFRD;
    f.rejectUnknown();
  }

  {
    const JsonObject t = o.object("time");
    if (m.format == LogFormat::kULog) {
      if (t.has("topic") == t.has("rate_hz")) t.fail("", "needs exactly one of \"topic\" and \"rate_hz\"");
      if (t.has("topic")) {
        m.time_topic = t.string("topic");
      } else {
        m.time_rate_hz = t.number("rate_hz");
        if (m.time_rate_hz <= 0.0) t.fail("rate_hz", "must be positive");
      }
      m.time_start_at_zero = t.boolean("start_at_zero", false);
    } else if (t.boolean("sample_index", false)) {
      m.sample_index = true;
      m.sample_period = t.number("period", 1.0);
      if (m.sample_period <= 0.0) t.fail("period", "must be positive");
    } else {
      m.time_column = t.string("column");
      const std::string unit = t.string("unit");
      m.time_to_s = unitFactor(t, "unit",
                               {{"s", 1.0}, {"ms", 1e-3}, {"us", 1e-6}, {"ns", 1e-9}, {"unix_s", 1.0}});
      m.time_is_unix = unit == "unix_s";
      m.time_start_at_zero = t.boolean("start_at_zero", m.time_is_unix);
      if (m.time_is_unix && !m.time_start_at_zero)
        t.fail("start_at_zero", "must be true for unix_s (Unix time is offset to the first row)");
    }
    t.rejectUnknown();
  }

  const std::initializer_list<Unit> kLength = {{"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}};
  const std::initializer_list<Unit> kSpeed = {{"m/s", 1.0}, {"cm/s", 1e-2}, {"mm/s", 1e-3}};
  const std::initializer_list<Unit> kRate = {{"rad/s", 1.0}, {"deg/s", kDegToRad}};
  const std::initializer_list<Unit> kAccel = {{"m/s^2", 1.0}, {"g", kStandardGravity}};
  if (o.has("position")) m.position = parseVector(o, "position", m, true, true, false, kLength);
  if (o.has("velocity")) m.velocity = parseVector(o, "velocity", m, true, true, true, kSpeed);
  if (o.has("body_rate")) m.body_rate = parseVector(o, "body_rate", m, false, true, true, kRate);
  if (o.has("specific_force"))
    m.specific_force = parseVector(o, "specific_force", m, false, true, true, kAccel, kStandardGravity);
  if (o.has("attitude")) {
    const JsonObject a = o.object("attitude");
    Attitude att;
    att.earth_frame = m.earth_frame;
    att.body_frame = m.body_frame;
    if (a.has("quaternion") == a.has("euler_zyx"))
      a.fail("", "needs exactly one of \"quaternion\" and \"euler_zyx\"");
    if (a.has("quaternion")) {
      att.columns = columnList(a, "quaternion", 4);
      const std::string order = a.string("order");
      if (order == "wxyz")
        att.kind = Attitude::Kind::kQuaternionWxyz;
      else if (order == "xyzw")
        att.kind = Attitude::Kind::kQuaternionXyzw;
      else
        a.fail("order", "must be \"wxyz\" (scalar first) or \"xyzw\" (scalar last)");
    } else {
      att.kind = Attitude::Kind::kEulerZyx;
      att.columns = columnList(a, "euler_zyx", 3);
      att.angle_to_rad = unitFactor(a, "unit", {{"rad", 1.0}, {"deg", kDegToRad}});
      if (m.format == LogFormat::kULog)
        a.fail("euler_zyx", "is not supported for a ULog (angles do not interpolate across +-pi): "
                            "name the quaternion, e.g. vehicle_attitude.q[0..3]");
    }
    if (a.has("frames")) {
      const JsonObject f = a.object("frames");
      const std::string e = f.string("earth", std::string(frameName(m.earth_frame)));
      const std::string b = f.string("body", std::string(frameName(m.body_frame)));
      if (e != "ENU" && e != "NED") f.fail("earth", "must be \"ENU\" or \"NED\"");
      if (b != "FLU" && b != "FRD") f.fail("body", "must be \"FLU\" or \"FRD\"");
      att.earth_frame = e == "ENU" ? EarthFrame::kENU : EarthFrame::kNED;
      att.body_frame = b == "FLU" ? BodyFrame::kFLU : BodyFrame::kFRD;
      f.rejectUnknown();
    }
    a.rejectUnknown();
    m.attitude = att;
  }
  if (o.has("rotor_speed")) m.rotor_speed = parseRotors(o, "rotor_speed", true);
  if (o.has("command")) m.command = parseRotors(o, "command", false);
  if (o.has("rotors")) {
    const JsonObject r = o.object("rotors");
    if (r.has("order")) {
      m.rotor_order = intArray4(r, "order");
      std::array<int, 4> sorted = m.rotor_order;
      std::sort(sorted.begin(), sorted.end());
      if (sorted != std::array<int, 4>{0, 1, 2, 3}) r.fail("order", "must be a permutation of 0, 1, 2, 3");
    }
    if (r.has("spin")) {
      if (r.at("spin").is_string()) {
        if (r.string("spin") != "vehicle") r.fail("spin", "must be 4 signs (+1 or -1) or \"vehicle\"");
        m.rotor_spin_from_vehicle = true;
      } else {
        m.rotor_spin = intArray4(r, "spin");
        for (int s : *m.rotor_spin)
          if (s != 1 && s != -1) r.fail("spin", "must be 4 signs, +1 or -1");
      }
    }
    r.rejectUnknown();
  }
  if (m.rotor_speed && !m.rotor_speed->is_signed && !m.rotor_spin && !m.rotor_spin_from_vehicle)
    o.fail("rotors", "must give \"spin\" (4 signs or \"vehicle\"): rotor_speed is unsigned");
  if (o.has("battery_voltage")) m.battery_voltage = parseScalar(o, "battery_voltage", {{"V", 1.0}, {"mV", 1e-3}});
  if (o.has("thrust"))
    m.thrust = parseScalar(o, "thrust",
                           {{"N", 1.0}, {"gf", 1e-3 * kStandardGravity}, {"kgf", kStandardGravity}}, true);
  if (o.has("torque")) m.torque = parseScalar(o, "torque", {{"N m", 1.0}, {"N mm", 1e-3}});
  if (o.has("extra")) {
    const json& e = o.at("extra");
    if (!e.is_object()) o.fail("extra", "must be an object of name: {\"column\": ...}");
    const JsonObject eo(e, source, "extra");
    for (auto it = e.begin(); it != e.end(); ++it) m.extra[it.key()] = parseScalar(eo, it.key(), {});
  }
  if (o.has("actuator_map")) m.actuator_map = ActuatorMap::fromJson(o.at("actuator_map").dump(), source);
  o.rejectUnknown();
  if (m.actuator_map && !m.command) o.fail("actuator_map", "needs \"command\" columns");
  if (m.actuator_map && m.actuator_map->needsVoltage() && !m.battery_voltage)
    o.fail("actuator_map", "scales with the battery voltage: the map needs \"battery_voltage\"");
  if (m.format == LogFormat::kULog)
    for (const std::string& c : m.columns())
      if (c.find('.') == std::string::npos)
        o.fail("", "names '", c, "', which is not a ULog \"topic.field\"");
  return m;
}

ColumnMap ColumnMap::readFile(const std::string& path) {
  return fromJson(internal::readTextFile(path, "ColumnMap::readFile"), path);
}

std::vector<std::string> ColumnMap::columns() const {
  std::vector<std::string> c;
  auto add = [&c](const std::string& s) {
    if (!s.empty() && std::find(c.begin(), c.end(), s) == c.end()) c.push_back(s);
  };
  add(time_column);
  for (const auto* v : {&position, &velocity, &body_rate, &specific_force})
    if (*v)
      for (const std::string& s : (*v)->columns) add(s);
  if (attitude)
    for (const std::string& s : attitude->columns) add(s);
  for (const auto* r : {&rotor_speed, &command})
    if (*r)
      for (const std::string& s : (*r)->columns) add(s);
  for (const auto* s : {&battery_voltage, &thrust, &torque})
    if (*s) add((*s)->column);
  for (const auto& [name, s] : extra) add(s.column);
  return c;
}

namespace {

// The columns on the final time base, and how to name sample i in a message.
struct Table {
  std::string source;
  std::vector<double> t;
  std::function<const std::vector<double>&(const std::string&)> column;
  std::function<std::string(std::size_t, const std::string&)> where;
};

/// Takes tab.t (moved into the FlightData: the reader's own time array).
FlightData assemble(const ColumnMap& m, Table& tab, const ReadOptions& options) {
  FlightData d;
  d.source = tab.source;
  d.t = std::move(tab.t);
  const std::size_t n = d.t.size();
  auto col = [&](const std::string& name) -> const std::vector<double>& { return tab.column(name); };
  // Columns are looked up once per signal, not per sample.
  auto vec3 = [&](const ColumnMap::Vector& v) {
    const std::array<const double*, 3> c = {col(v.columns[0]).data(), col(v.columns[1]).data(),
                                            col(v.columns[2]).data()};
    const double k = v.to_si;
    return [c, k](std::size_t i) -> Eigen::Vector3d { return k * Eigen::Vector3d(c[0][i], c[1][i], c[2][i]); };
  };

  if (m.attitude) {
    const ColumnMap::Attitude& a = *m.attitude;
    internal::resizeLarge(d.q_EB, n);
    std::array<const double*, 4> ac{};
    for (std::size_t j = 0; j < a.columns.size(); ++j) ac[j] = col(a.columns[j]).data();
    for (std::size_t i = 0; i < n; ++i) {
      Eigen::Quaterniond q;
      if (a.kind == ColumnMap::Attitude::Kind::kEulerZyx) {
        q = fromRollPitchYaw(ac[0][i] * a.angle_to_rad, ac[1][i] * a.angle_to_rad, ac[2][i] * a.angle_to_rad);
      } else {
        const double c0 = ac[0][i], c1 = ac[1][i], c2 = ac[2][i], c3 = ac[3][i];
        q = a.kind == ColumnMap::Attitude::Kind::kQuaternionWxyz ? Eigen::Quaterniond(c0, c1, c2, c3)
                                                                 : Eigen::Quaterniond(c3, c0, c1, c2);
        // A zero (or denormal) quaternion is no rotation; anything else is
        // normalised (readers normalise what they read).
        if (!(q.norm() > 1e-6))
          detail::throwInvalid(tab.where(i, a.columns[0]), ": the quaternion has norm ", q.norm());
      }
      d.q_EB[i] = toEnuFlu(q.normalized(), a.earth_frame, a.body_frame);
    }
  }
  auto needAttitude = [&](std::string_view what, std::string_view frame) {
    if (!m.attitude)
      detail::throwInvalid(m.source, ": ", what, " is in the ", frame,
                           " frame, which needs \"attitude\" to be rotated");
  };
  if (m.position) {
    internal::resizeLarge(d.s_E, n);
    const auto get = vec3(*m.position);
    for (std::size_t i = 0; i < n; ++i) d.s_E[i] = toEnu(get(i), m.position->earth_frame);
  }
  if (m.velocity) {
    const ColumnMap::Vector& v = *m.velocity;
    if (!v.earth) needAttitude("velocity", frameName(v.body_frame));
    internal::resizeLarge(d.v_E, n);
    const auto get = vec3(v);
    for (std::size_t i = 0; i < n; ++i)
      d.v_E[i] = v.earth ? toEnu(get(i), v.earth_frame) : Eigen::Vector3d(d.q_EB[i] * toFlu(get(i), v.body_frame));
  }
  auto bodyVector = [&](const ColumnMap::Vector& v, std::string_view what, std::vector<Eigen::Vector3d>& out) {
    if (v.earth) needAttitude(what, frameName(v.earth_frame));
    internal::resizeLarge(out, n);
    const auto get = vec3(v);
    for (std::size_t i = 0; i < n; ++i)
      out[i] = v.earth ? Eigen::Vector3d(d.q_EB[i].conjugate() * toEnu(get(i), v.earth_frame))
                       : toFlu(get(i), v.body_frame);
  };
  if (m.body_rate) bodyVector(*m.body_rate, "body_rate", d.omega_B);
  if (m.specific_force) bodyVector(*m.specific_force, "specific_force", d.specific_force_B);

  std::array<int, 4> spin = {1, 1, 1, 1};
  if (m.rotor_speed && !m.rotor_speed->is_signed) {
    if (m.rotor_spin) {
      spin = *m.rotor_spin;
    } else {
      if (!options.vehicle_spin)
        detail::throwInvalid(m.source, ": rotors.spin is \"vehicle\", but no vehicle spins were given "
                                       "(ReadOptions::vehicle_spin)");
      spin = *options.vehicle_spin;
      for (int s : spin)
        if (s != 1 && s != -1) detail::throwInvalid("ReadOptions::vehicle_spin: spins must be +1 or -1");
    }
  }
  if (m.rotor_speed) {
    const ColumnMap::Rotors& r = *m.rotor_speed;
    // A signed speed about 3^B of an FRD body is about -3^B of FLU.
    const double frame_sign = m.body_frame == BodyFrame::kFRD ? -1.0 : 1.0;
    internal::resizeLarge(d.rotor_speed, n);
    std::array<const double*, 4> rc{};
    for (std::size_t k = 0; k < 4; ++k) rc[k] = col(r.columns[static_cast<std::size_t>(m.rotor_order[k])]).data();
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 4; ++k) {
        const std::string& c = r.columns[static_cast<std::size_t>(m.rotor_order[static_cast<std::size_t>(k)])];
        const double raw = rc[static_cast<std::size_t>(k)][i] * r.to_si;
        if (r.is_signed) {
          d.rotor_speed[i][k] = frame_sign * raw;
        } else {
          if (raw < 0.0)
            detail::throwInvalid(tab.where(i, c), ": rotor speed ", rc[static_cast<std::size_t>(k)][i],
                                 " is negative, but the map says the speeds are unsigned (\"signed\": false)");
          d.rotor_speed[i][k] = spin[static_cast<std::size_t>(k)] * raw;
        }
      }
  }
  if (m.command) {
    internal::resizeLarge(d.command, n);
    std::array<const double*, 4> cc{};
    for (std::size_t k = 0; k < 4; ++k)
      cc[k] = col(m.command->columns[static_cast<std::size_t>(m.rotor_order[k])]).data();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < 4; ++k) d.command[i][static_cast<Eigen::Index>(k)] = cc[k][i];
    d.metadata["command_unit"] = m.command->unit;
  }
  auto scalar = [&](const std::optional<ColumnMap::Scalar>& s, std::vector<double>& out) {
    if (!s) return;
    internal::resizeLarge(out, n);
    const std::vector<double>& c = col(s->column);
    for (std::size_t i = 0; i < n; ++i) out[i] = c[i] * s->to_si;
  };
  scalar(m.battery_voltage, d.battery_voltage);
  scalar(m.thrust, d.thrust);
  scalar(m.torque, d.torque);
  for (const auto& [name, s] : m.extra) scalar(s, d.extra[name]);
  d.metadata["frames"] = std::string(frameName(m.earth_frame)) + "/" + std::string(frameName(m.body_frame));
  d.metadata["column_map"] = m.source;
  d.validate();
  return d;
}

void checkMinRows(const std::string& source, std::size_t kept, std::size_t dropped, const ReadOptions& o) {
  // At least one row whatever the caller asks (time offsets start from it).
  const std::size_t need = std::max<std::size_t>(o.min_rows, 1);
  if (kept < need)
    detail::throwInvalid(source, ": ", kept, " rows", dropped ? " kept after dropping " + std::to_string(dropped) : std::string(),
                         ", fewer than the ", need, " the caller needs");
}

}  // namespace

FlightData readCsvLog(std::istream& in, const std::string& source, const ColumnMap& map,
                      const ReadOptions& options, ReadReport* report) {
  if (map.format != LogFormat::kCsv)
    detail::throwInvalid(map.source, ": a ULog map (\"format\": \"ulog\") cannot read the CSV ", source);
  CsvReadSpec spec;
  spec.columns = map.columns();
  spec.delimiter = map.delimiter;
  spec.drop_non_finite = options.non_finite == ReadOptions::NonFinite::kDrop;
  CsvColumns csv;
  csv = readCsvColumns(in, source, spec);
  std::map<std::string, const std::vector<double>*> by_name;
  for (std::size_t k = 0; k < csv.names.size(); ++k) by_name[csv.names[k]] = &csv.columns[k];
  const std::size_t n = csv.lines.size();
  checkMinRows(source, n, csv.rows_dropped, options);

  Table tab;
  tab.source = source;
  tab.column = [&](const std::string& c) -> const std::vector<double>& { return *by_name.at(c); };
  tab.where = [&](std::size_t i, const std::string& c) {
    return detail::message(source, ": line ", csv.lines[i], ", column '", c, "'");
  };
  internal::resizeLarge(tab.t, n);
  double offset = 0.0;
  if (map.sample_index) {
    for (std::size_t i = 0; i < n; ++i) tab.t[i] = static_cast<double>(i) * map.sample_period;
  } else {
    const std::vector<double>& raw = *by_name.at(map.time_column);
    if (map.time_start_at_zero) offset = raw.front() * map.time_to_s;
    for (std::size_t i = 0; i < n; ++i) {
      tab.t[i] = raw[i] * map.time_to_s - offset;
      if (i > 0 && !(tab.t[i] > tab.t[i - 1]))
        detail::throwInvalid(tab.where(i, map.time_column), ": time ",
                             raw[i] == raw[i - 1] ? "is duplicated" : "goes backwards", " (", raw[i - 1],
                             " on line ", csv.lines[i - 1], ", then ", raw[i], ")");
    }
  }
  FlightData d = assemble(map, tab, options);
  d.metadata["time"] = map.sample_index ? "sample_index" : map.time_column;
  if (map.time_start_at_zero) d.metadata["time_offset_s"] = detail::message(std::setprecision(17), offset);
  if (report) {
    report->rows_read = csv.rows_read;
    report->rows_kept = n;
    report->rows_dropped_non_finite = csv.rows_dropped;
    report->dropped_lines = csv.dropped_lines;
  }
  return d;
}

FlightData readCsvLogFile(const std::string& path, const ColumnMap& map, const ReadOptions& options,
                          ReadReport* report) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("readCsvLogFile: cannot open '" + path + "': " + std::strerror(errno));
  return readCsvLog(in, path, map, options, report);
}

namespace {

// One topic field as strictly increasing samples (equal timestamps after
// the first are dropped: a topic published twice in one microsecond).
struct Samples {
  std::vector<double> t, v;
};

Samples strictly(const ULogSeries& s, const std::string& source) {
  Samples out;
  out.t.reserve(s.t.size());
  out.v.reserve(s.t.size());
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    if (!out.t.empty() && s.t[i] < out.t.back())
      detail::throwInvalid(source, ": ", s.name, ": timestamp goes backwards at sample ", i, " (",
                           out.t.back(), " s then ", s.t[i], " s)");
    if (!out.t.empty() && s.t[i] == out.t.back()) continue;
    out.t.push_back(s.t[i]);
    out.v.push_back(s.value[i]);
  }
  return out;
}

// Index k with t[k] <= x <= t[k+1] (t strictly increasing, x inside).
std::size_t bracket(const std::vector<double>& t, double x) {
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  std::size_t k = static_cast<std::size_t>(it - t.begin());
  k = k == 0 ? 0 : k - 1;
  return std::min(k, t.size() - 2);
}

}  // namespace

FlightData readULogLog(const ULog& log, const ColumnMap& map, const ReadOptions& options,
                       ReadReport* report) {
  if (map.format != LogFormat::kULog)
    detail::throwInvalid(map.source, ": a CSV map cannot read the ULog ", log.source(),
                         " (set \"format\": \"ulog\")");
  std::map<std::string, Samples> raw;
  for (const std::string& c : map.columns()) {
    Samples s = strictly(log.series(c), log.source());
    if (s.t.size() < 2)
      detail::throwInvalid(log.source(), ": ", c, " has ", s.t.size(), " samples; interpolation needs 2");
    raw.emplace(c, std::move(s));
  }
  if (raw.empty()) detail::throwInvalid(map.source, ": the map names no ULog fields to read");
  // The base and the span every named field covers.
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  for (const auto& [name, s] : raw) {
    lo = std::max(lo, s.t.front() - kSpanSlack);
    hi = std::min(hi, s.t.back() + kSpanSlack);
  }
  std::vector<double> base;
  if (!map.time_topic.empty()) {
    Samples ts = strictly(log.series(map.time_topic + ".timestamp"), log.source());
    base = std::move(ts.t);
    if (raw.empty() && !base.empty()) {
      lo = base.front();
      hi = base.back();
    }
  } else {
    if (!(hi > lo)) detail::throwInvalid(log.source(), ": the named fields share no common time span");
    const double h = 1.0 / map.time_rate_hz;
    const auto count = static_cast<std::size_t>(std::floor((hi - lo) / h)) + 1;
    base.resize(count);
    for (std::size_t i = 0; i < count; ++i) base[i] = lo + static_cast<double>(i) * h;
  }
  std::vector<double> t;
  for (double x : base)
    if (x >= lo && x <= hi) t.push_back(x);
  const std::size_t outside = base.size() - t.size();
  checkMinRows(log.source(), t.size(), 0, options);

  std::map<std::string, std::vector<double>> cols;
  for (const auto& [name, s] : raw) {
    std::vector<double>& out = cols[name];
    out.resize(t.size());
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::size_t k = bracket(s.t, t[i]);
      const double a = (t[i] - s.t[k]) / (s.t[k + 1] - s.t[k]);
      out[i] = (1.0 - a) * s.v[k] + a * s.v[k + 1];
    }
  }
  std::string how = "linear interpolation of every field";
  if (map.attitude) {
    // The quaternion by slerp over its own topic's samples (its 4 fields
    // must come from one topic), overwriting the component-wise values.
    const auto& a = *map.attitude;
    const Samples& s0 = raw.at(a.columns[0]);
    for (const std::string& c : a.columns)
      if (raw.at(c).t != s0.t)
        detail::throwInvalid(map.source, ": attitude fields ", a.columns[0], " and ", c,
                             " do not share their timestamps (one topic, please)");
    auto quat = [&](std::size_t k) {
      const double c0 = raw.at(a.columns[0]).v[k], c1 = raw.at(a.columns[1]).v[k],
                   c2 = raw.at(a.columns[2]).v[k], c3 = raw.at(a.columns[3]).v[k];
      return a.kind == ColumnMap::Attitude::Kind::kQuaternionWxyz ? Eigen::Quaterniond(c0, c1, c2, c3)
                                                                  : Eigen::Quaterniond(c3, c0, c1, c2);
    };
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::size_t k = bracket(s0.t, t[i]);
      const double u = (t[i] - s0.t[k]) / (s0.t[k + 1] - s0.t[k]);
      const Eigen::Quaterniond q0 = quat(k), q1 = quat(k + 1);
      if (!(q0.norm() > 1e-6) || !(q1.norm() > 1e-6))
        detail::throwInvalid(log.source(), ": ", a.columns[0], ": a zero quaternion near t = ", t[i], " s");
      const Eigen::Quaterniond q = q0.normalized().slerp(u, q1.normalized());
      const Eigen::Vector4d wxyz(q.w(), q.x(), q.y(), q.z());
      const Eigen::Vector4d stored =
          a.kind == ColumnMap::Attitude::Kind::kQuaternionWxyz ? wxyz : Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
      for (int j = 0; j < 4; ++j) cols[a.columns[static_cast<std::size_t>(j)]][i] = stored[j];
    }
    how += "; attitude by slerp (shortest arc) between its topic's samples";
  }
  // PX4 logs NaN for fields it has no value for: an error naming the field
  // and time, or (kDrop) the base sample is dropped and counted.
  std::size_t dropped = 0;
  {
    std::vector<char> keep(t.size(), 1);
    for (const auto& [name, c] : cols)
      for (std::size_t i = 0; i < t.size(); ++i)
        if (!std::isfinite(c[i])) {
          if (options.non_finite == ReadOptions::NonFinite::kError)
            detail::throwInvalid(log.source(), ": ", name, " at t = ", t[i],
                                 " s is not finite (ReadOptions::non_finite = kDrop drops such samples)");
          keep[i] = 0;
        }
    std::size_t w = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (!keep[i]) {
        ++dropped;
        continue;
      }
      t[w] = t[i];
      for (auto& [name, c] : cols) c[w] = c[i];
      ++w;
    }
    t.resize(w);
    for (auto& [name, c] : cols) c.resize(w);
    checkMinRows(log.source(), t.size(), dropped, options);
  }
  Table tab;
  tab.source = log.source();
  double offset = 0.0;
  if (map.time_start_at_zero) offset = t.front();
  tab.t = t;
  for (double& x : tab.t) x -= offset;
  tab.column = [&](const std::string& c) -> const std::vector<double>& { return cols.at(c); };
  tab.where = [&](std::size_t i, const std::string& c) {
    return detail::message(log.source(), ": ", c, " at t = ", t[i], " s");
  };
  FlightData d = assemble(map, tab, options);
  d.metadata["time"] = map.time_topic.empty() ? detail::message("uniform ", map.time_rate_hz, " Hz")
                                              : map.time_topic + ".timestamp";
  d.metadata["resampling"] = how;
  if (map.time_start_at_zero) d.metadata["time_offset_s"] = detail::message(std::setprecision(17), offset);
  if (report) {
    report->rows_read = base.size();
    report->rows_kept = t.size();
    report->samples_outside_ulog_span = outside;
    report->rows_dropped_non_finite = dropped;
    report->resampling = how;
  }
  return d;
}

FlightData readLogFile(const std::string& path, const ColumnMap& map, const ReadOptions& options,
                       ReadReport* report) {
  if (map.format == LogFormat::kULog) {
    ULogOptions u;
    u.allow_truncated_end = options.ulog_allow_truncated_end;
    return readULogLog(ULog::readFile(path, u), map, options, report);
  }
  return readCsvLogFile(path, map, options, report);
}

}  // namespace liedyn::ident
