// Rotor-speed schedules: validation, evaluation, the JSON file (strict
// loader, atomic writer). Format: include/liedyn/design/schedule.hpp.
#include "liedyn/design/schedule.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "liedyn/core/error.hpp"
#include "liedyn/quad/detail/atomic_file.hpp"
#include "liedyn/quad/mixer.hpp"
#include "liedyn/quad/rotor.hpp"

namespace liedyn::design {

namespace {

using nlohmann::json;

constexpr const char* kFormat = "liedyn-rotor-schedule";
constexpr int kVersion = 1;
/// Characters of user input quoted in one message (a key, a value).
constexpr std::size_t kMaxQuoted = 80;
/// A speed may turn against its rotor's spin by this much [rad/s] and still
/// count as "own direction": the round-off of a bound at 0.
constexpr double kReverseSlack = 1e-9;

std::string capped(const std::string& s) {
  return s.size() <= kMaxQuoted ? s : s.substr(0, kMaxQuoted) + "... (" + std::to_string(s.size()) + " bytes)";
}

/// Duplicate keys are errors (nlohmann keeps the last one silently).
class DuplicateKeys {
 public:
  explicit DuplicateKeys(std::string source) : source_(std::move(source)) {}
  bool onEvent(json::parse_event_t event, const json& parsed) {
    if (event == json::parse_event_t::object_start) keys_.emplace_back();
    if (event == json::parse_event_t::object_end) keys_.pop_back();
    if (event == json::parse_event_t::key && !keys_.back().insert(parsed.get<std::string>()).second) {
      detail::throwInvalid(source_, ": duplicate key '", capped(parsed.get<std::string>()), "'");
    }
    return true;
  }

 private:
  std::string source_;
  std::vector<std::set<std::string>> keys_;
};

double finiteNumber(const json& v, const std::string& source, const std::string& key) {
  if (!v.is_number()) detail::throwInvalid(source, ": key '", key, "' must be a number, not ", v.type_name());
  const double d = v.get<double>();
  if (!std::isfinite(d)) detail::throwInvalid(source, ": key '", key, "' = ", d, " is not finite");
  return d;
}

}  // namespace

const char* toString(Interpolation i) { return i == Interpolation::kLinear ? "linear" : "zoh"; }

Interpolation interpolationFromString(std::string_view s) {
  if (s == "linear") return Interpolation::kLinear;
  if (s == "zoh") return Interpolation::kZeroOrderHold;
  detail::throwInvalid("unknown interpolation '", capped(std::string(s)), "'; the interpolations are: linear, zoh");
}

void RotorSchedule::validate() const {
  if (knots.size() < 2) detail::throwInvalid("schedule: needs at least 2 knots, has ", knots.size());
  if (speeds.size() != knots.size()) {
    detail::throwInvalid("schedule: ", knots.size(), " knots but ", speeds.size(), " rows of rotor speeds");
  }
  if (knots.front() != 0.0) detail::throwInvalid("schedule: knots[0] = ", knots.front(), " must be 0");
  for (std::size_t k = 0; k < knots.size(); ++k) {
    if (!std::isfinite(knots[k])) detail::throwInvalid("schedule: knots[", k, "] = ", knots[k], " is not finite");
    if (k > 0 && !(knots[k] > knots[k - 1])) {
      detail::throwInvalid("schedule: knots must increase, but knots[", k, "] = ", knots[k], " <= knots[", k - 1,
                           "] = ", knots[k - 1]);
    }
    for (int i = 0; i < 4; ++i) {
      if (!std::isfinite(speeds[k](i))) {
        detail::throwInvalid("schedule: rotor_speeds[", k, "][", i, "] = ", speeds[k](i), " is not finite");
      }
    }
  }
}

quad::LinearRotorSpeeds<double> RotorSchedule::piece(std::size_t k) const {
  quad::LinearRotorSpeeds<double> p;
  p.t0 = knots[k];
  p.t1 = knots[k + 1];
  p.w0 = speeds[k];
  p.w1 = interpolation == Interpolation::kLinear ? speeds[k + 1] : speeds[k];
  return p;
}

Eigen::Vector4d RotorSchedule::rotorSpeeds(double t) const {
  if (!(t > knots.front())) return speeds.front();
  if (t >= knots.back()) return interpolation == Interpolation::kLinear ? speeds.back() : speeds[speeds.size() - 2];
  const auto it = std::upper_bound(knots.begin(), knots.end(), t);
  return piece(static_cast<std::size_t>(it - knots.begin()) - 1).rotorSpeeds(t);
}

double RotorSchedule::peakSpeed() const {
  double peak = 0.0;
  for (const Eigen::Vector4d& w : speeds) peak = std::max(peak, w.cwiseAbs().maxCoeff());
  return peak;
}

double RotorSchedule::effort(const Eigen::Vector4d& hover) const {
  // int over [t0, t1] of (a + (b - a) s)^2 dt = dt (a^2 + a b + b^2) / 3 for linear, dt a^2 for zoh
  double e = 0.0;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    const quad::LinearRotorSpeeds<double> p = piece(k);
    const Eigen::Vector4d a = p.w0 - hover, b = p.w1 - hover;
    e += (p.t1 - p.t0) * (a.squaredNorm() + a.dot(b) + b.squaredNorm()) / 3.0;
  }
  return e;
}

void RotorSchedule::checkLimits(const VehicleParams& params, double max_speed, bool allow_reverse) const {
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    for (int i = 0; i < 4; ++i) {
      const double w = speeds[k](i);
      if (max_speed > 0.0 && std::abs(w) > max_speed) {
        detail::throwInvalid("schedule: rotor_speeds[", k, "][", i, "] = ", w, " rad/s exceeds the limit ",
                             max_speed, " rad/s of '", params.name, "'");
      }
      if (!allow_reverse && params.rotors[static_cast<std::size_t>(i)].spin * w < -kReverseSlack) {
        detail::throwInvalid("schedule: rotor_speeds[", k, "][", i, "] = ", w,
                             " rad/s turns rotor ", i, " against its spin ",
                             params.rotors[static_cast<std::size_t>(i)].spin);
      }
    }
  }
}

Eigen::Vector4d hoverSpeeds(const VehicleParams& params) {
  const Eigen::Vector4d c = quad::hoverThrusts(params);
  Eigen::Vector4d w;
  for (int i = 0; i < 4; ++i) {
    w(i) = quad::rotorSpeedForThrust(params.rotors[static_cast<std::size_t>(i)].spin, params.k2, c(i), 0.0);
  }
  return w;
}

RotorSchedule hoverSchedule(const VehicleParams& params, double seconds, int intervals) {
  if (!(seconds > 0.0) || !std::isfinite(seconds)) {
    detail::throwInvalid("hoverSchedule: duration ", seconds, " s must be positive and finite");
  }
  if (intervals < 1) detail::throwInvalid("hoverSchedule: ", intervals, " knot intervals; at least 1");
  RotorSchedule s;
  s.vehicle = params.name;
  const Eigen::Vector4d w = hoverSpeeds(params);
  for (int k = 0; k <= intervals; ++k) {
    s.knots.push_back(seconds * k / intervals);
    s.speeds.push_back(w);
  }
  return s;
}

RotorSchedule scheduleFromSegments(const quad::RotorSpeedSchedule& pattern) {
  const std::vector<double>& b = pattern.breakpoints();
  if (b.size() < 2 || b.front() != 0.0) {
    detail::throwInvalid("scheduleFromSegments: the pattern must have segments beginning at t = 0");
  }
  RotorSchedule s;
  s.vehicle = pattern.params().name;
  s.interpolation = Interpolation::kZeroOrderHold;
  s.knots = b;
  for (std::size_t k = 0; k + 1 < b.size(); ++k) s.speeds.push_back(pattern.pieceSpeeds(static_cast<long>(k)));
  s.speeds.push_back(s.speeds.back());
  s.validate();
  return s;
}

RotorSchedule scheduleFromJson(const std::string& text, const std::string& source) {
  if (text.size() > kMaxScheduleFileBytes) {
    detail::throwInvalid(source, ": ", text.size(), " bytes, larger than the ", kMaxScheduleFileBytes,
                         "-byte limit of a schedule file");
  }
  DuplicateKeys dup(source);
  const json::parser_callback_t cb = [&dup](int, json::parse_event_t e, json& parsed) {
    return dup.onEvent(e, parsed);
  };
  json j;
  try {
    j = json::parse(text, cb);
  } catch (const json::parse_error& e) {
    detail::throwInvalid(source, ": malformed JSON at byte ", e.byte, ": ", capped(e.what()));
  } catch (const json::exception& e) {
    detail::throwInvalid(source, ": cannot parse the JSON: ", capped(e.what()));
  }
  if (!j.is_object()) detail::throwInvalid(source, ": the top level must be a JSON object");
  const std::set<std::string> allowed{"format", "version", "vehicle", "interpolation", "units", "knots",
                                      "rotor_speeds"};
  for (const auto& item : j.items()) {
    if (allowed.count(item.key()) == 0) {
      detail::throwInvalid(source, ": unknown key '", capped(item.key()), "' (the keys are: format, version, "
                           "vehicle, interpolation, units, knots, rotor_speeds)");
    }
  }
  const auto at = [&](const char* k) -> const json& {
    if (!j.contains(k)) detail::throwInvalid(source, ": missing key '", k, "'");
    return j[k];
  };
  const auto str = [&](const char* k) {
    const json& v = at(k);
    if (!v.is_string()) detail::throwInvalid(source, ": key '", k, "' must be a string, not ", v.type_name());
    return v.get<std::string>();
  };
  if (str("format") != kFormat) {
    detail::throwInvalid(source, ": key 'format' must be \"", kFormat, "\", not \"", capped(str("format")), "\"");
  }
  const json& version = at("version");
  if (!version.is_number_integer() || version.get<long long>() != kVersion) {
    detail::throwInvalid(source, ": key 'version' must be ", kVersion, ", not ", capped(version.dump()));
  }
  RotorSchedule s;
  if (j.contains("vehicle")) s.vehicle = str("vehicle");
  if (j.contains("units") && str("units") != "rad/s") {
    detail::throwInvalid(source, ": key 'units' must be \"rad/s\", not \"", capped(str("units")), "\"");
  }
  try {
    s.interpolation = interpolationFromString(str("interpolation"));
  } catch (const InvalidArgument& e) {
    detail::throwInvalid(source, ": key 'interpolation': ", e.what());
  }
  const json& knots = at("knots");
  if (!knots.is_array()) detail::throwInvalid(source, ": key 'knots' must be an array of numbers");
  for (std::size_t k = 0; k < knots.size(); ++k) {
    s.knots.push_back(finiteNumber(knots[k], source, "knots[" + std::to_string(k) + "]"));
  }
  const json& rows = at("rotor_speeds");
  if (!rows.is_array()) detail::throwInvalid(source, ": key 'rotor_speeds' must be an array of rows of 4 numbers");
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::string key = "rotor_speeds[" + std::to_string(k) + "]";
    if (!rows[k].is_array() || rows[k].size() != 4) {
      detail::throwInvalid(source, ": key '", key, "' must be an array of 4 numbers");
    }
    Eigen::Vector4d w;
    for (std::size_t i = 0; i < 4; ++i) {
      w(static_cast<Eigen::Index>(i)) = finiteNumber(rows[k][i], source, key + "[" + std::to_string(i) + "]");
    }
    s.speeds.push_back(w);
  }
  try {
    s.validate();
  } catch (const InvalidArgument& e) {
    detail::throwInvalid(source, ": ", e.what());
  }
  return s;
}

RotorSchedule loadSchedule(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) detail::throwInvalid(path, ": cannot open the file: ", std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || S_ISDIR(st.st_mode)) {
    const bool dir = S_ISDIR(st.st_mode);
    ::close(fd);
    detail::throwInvalid(path, dir ? ": is a directory, not a schedule file" : ": cannot stat the file");
  }
  std::string text(kMaxScheduleFileBytes + 1, '\0');  // one byte past the limit tells a file too large
  std::size_t size = 0;
  while (size < text.size()) {
    const ssize_t n = ::read(fd, text.data() + size, text.size() - size);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      detail::throwInvalid(path, ": cannot read the file: ", std::strerror(err));
    }
    if (n == 0) break;
    size += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (size > kMaxScheduleFileBytes) {
    detail::throwInvalid(path, ": larger than the ", kMaxScheduleFileBytes, "-byte limit of a schedule file");
  }
  text.resize(size);
  return scheduleFromJson(text, path);
}

std::string scheduleToJson(const RotorSchedule& s) {
  s.validate();
  // Written by hand (one row per line) with max_digits10 digits: each double
  // reads back to the same bits (std::from_chars / strtod round correctly).
  std::ostringstream os;
  os.precision(std::numeric_limits<double>::max_digits10);
  const std::string vehicle = json(s.vehicle).dump(-1, ' ', false, json::error_handler_t::strict);
  os << "{\n  \"format\": \"" << kFormat << "\",\n  \"version\": " << kVersion << ",\n  \"vehicle\": " << vehicle
     << ",\n  \"interpolation\": \"" << toString(s.interpolation) << "\",\n  \"units\": \"rad/s\",\n  \"knots\": [";
  for (std::size_t k = 0; k < s.knots.size(); ++k) os << (k ? ", " : "") << s.knots[k];
  os << "],\n  \"rotor_speeds\": [\n";
  for (std::size_t k = 0; k < s.speeds.size(); ++k) {
    os << "    [" << s.speeds[k](0) << ", " << s.speeds[k](1) << ", " << s.speeds[k](2) << ", " << s.speeds[k](3)
       << "]" << (k + 1 < s.speeds.size() ? ",\n" : "\n");
  }
  os << "  ]\n}\n";
  return os.str();
}

void saveSchedule(const RotorSchedule& schedule, const std::string& path) {
  std::string text;
  try {
    text = scheduleToJson(schedule);
  } catch (const json::exception& e) {  // a vehicle name that is not UTF-8
    detail::throwInvalid("saveSchedule: the vehicle name cannot be written as JSON: ", capped(e.what()));
  }
  quad::internal::writeFileAtomically("saveSchedule", path, text);
}

}  // namespace liedyn::design
