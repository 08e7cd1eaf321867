// Rotor-speed schedules: validation, evaluation, the JSON file (strict
// loader, atomic writer). Format: include/liedyn/design/schedule.hpp.
#include "liedyn/design/schedule.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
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

const char* toString(Interpolation i) {
  switch (i) {
    case Interpolation::kLinear: return "linear";
    case Interpolation::kZeroOrderHold: return "zoh";
    case Interpolation::kBSpline: return "bspline";
  }
  return "?";
}

Interpolation interpolationFromString(std::string_view s) {
  if (s == "linear") return Interpolation::kLinear;
  if (s == "zoh") return Interpolation::kZeroOrderHold;
  if (s == "bspline") return Interpolation::kBSpline;
  detail::throwInvalid("unknown interpolation '", capped(std::string(s)),
                       "'; the interpolations are: linear, zoh, bspline");
}

void RotorSchedule::validate() const {
  if (knots.size() < 2) detail::throwInvalid("schedule: needs at least 2 knots, has ", knots.size());
  const bool spline = interpolation == Interpolation::kBSpline;
  const std::size_t rows = knots.size() + (spline ? 2 : 0);
  if (speeds.size() != rows) {
    detail::throwInvalid("schedule: ", knots.size(), " knots but ", speeds.size(), " rows of rotor speeds (",
                         toString(interpolation), " needs ", rows, spline ? ": N + 3 control points for N + 1 knots" : "",
                         ")");
  }
  if (knots.front() != 0.0) detail::throwInvalid("schedule: knots[0] = ", knots.front(), " must be 0");
  for (std::size_t k = 0; k < knots.size(); ++k) {
    if (!std::isfinite(knots[k])) detail::throwInvalid("schedule: knots[", k, "] = ", knots[k], " is not finite");
    if (k > 0 && !(knots[k] > knots[k - 1])) {
      detail::throwInvalid("schedule: knots must increase, but knots[", k, "] = ", knots[k], " <= knots[", k - 1,
                           "] = ", knots[k - 1]);
    }
  }
  if (spline) {  // the uniform basis needs equal spacing
    const double n = static_cast<double>(knots.size() - 1), dt = knots.back() / n;
    for (std::size_t k = 1; k < knots.size(); ++k) {
      if (std::abs(knots[k] - dt * static_cast<double>(k)) > kUniformKnotRelTol * dt) {
        detail::throwInvalid("schedule: bspline knots must be equally spaced (uniform cubic B-spline), but knots[", k,
                             "] = ", knots[k], " differs from ", k, " x ", dt, " s");
      }
    }
  }
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    for (int i = 0; i < 4; ++i) {
      if (!std::isfinite(speeds[k](i))) {
        detail::throwInvalid("schedule: rotor_speeds[", k, "][", i, "] = ", speeds[k](i), " is not finite");
      }
    }
  }
}

PieceSpeeds<double> RotorSchedule::piece(std::size_t k) const {
  PieceSpeeds<double> p;
  p.t0 = knots[k];
  p.t1 = knots[k + 1];
  p.interpolation = interpolation;
  const int n = PieceSpeeds<double>::controls(interpolation);
  for (int j = 0; j < n; ++j) p.c[static_cast<std::size_t>(j)] = speeds[k + static_cast<std::size_t>(j)];
  return p;
}

Eigen::Vector4d RotorSchedule::rotorSpeeds(double t) const {
  const std::size_t n = knots.size() - 1;  // intervals
  if (!(t > knots.front())) return piece(0).rotorSpeeds(knots.front());
  if (t >= knots.back()) {
    return interpolation == Interpolation::kZeroOrderHold ? speeds[n - 1] : piece(n - 1).rotorSpeeds(knots.back());
  }
  const auto it = std::upper_bound(knots.begin(), knots.end(), t);
  return piece(static_cast<std::size_t>(it - knots.begin()) - 1).rotorSpeeds(t);
}

std::array<double, 2> RotorSchedule::pieceRange(std::size_t k, int i) const {
  const PieceSpeeds<double> p = piece(k);
  const double a = p.rotorSpeeds(p.t0)(i), b = p.rotorSpeeds(p.t1)(i);
  std::array<double, 2> r{std::min(a, b), std::max(a, b)};
  if (interpolation != Interpolation::kBSpline) return r;
  // w(s) = a0 + a1 s + a2 s^2 + a3 s^3 from the basis (header); extrema where
  // w'(s) = a1 + 2 a2 s + 3 a3 s^2 = 0 inside (0, 1)
  const double P0 = p.c[0](i), P1 = p.c[1](i), P2 = p.c[2](i), P3 = p.c[3](i);
  const double a1 = 0.5 * (P2 - P0), a2 = 0.5 * (P0 - 2.0 * P1 + P2), a3 = (-P0 + 3.0 * P1 - 3.0 * P2 + P3) / 6.0;
  std::array<double, 2> roots{-1.0, -1.0};
  if (a3 == 0.0) {
    if (a2 != 0.0) roots[0] = -a1 / (2.0 * a2);
  } else {
    const double disc = 4.0 * a2 * a2 - 12.0 * a3 * a1;
    if (disc >= 0.0) {
      const double sq = std::sqrt(disc);
      roots = {(-2.0 * a2 - sq) / (6.0 * a3), (-2.0 * a2 + sq) / (6.0 * a3)};
    }
  }
  for (double s : roots) {
    if (s > 0.0 && s < 1.0) {
      const double w = p.rotorSpeeds(p.t0 + s * (p.t1 - p.t0))(i);
      r = {std::min(r[0], w), std::max(r[1], w)};
    }
  }
  return r;
}

double RotorSchedule::peakSpeed() const {
  double peak = 0.0;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    for (int i = 0; i < 4; ++i) {
      const std::array<double, 2> r = pieceRange(k, i);
      peak = std::max({peak, std::abs(r[0]), std::abs(r[1])});
    }
  }
  return peak;
}

double RotorSchedule::effort(const Eigen::Vector4d& hover) const {
  // linear: int over [t0, t1] of (a + (b - a) s)^2 dt = dt (a^2 + a b + b^2) / 3; zoh: dt a^2 (b = a);
  // bspline: the degree-6 integrand by 4-point Gauss-Legendre (exact to degree 7; Abramowitz & Stegun 25.4.30)
  constexpr std::array<double, 4> kNodes{-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                         0.8611363115940526};
  constexpr std::array<double, 4> kWeights{0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                           0.3478548451374538};
  double e = 0.0;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
    const PieceSpeeds<double> p = piece(k);
    const double dt = p.t1 - p.t0;
    if (interpolation != Interpolation::kBSpline) {
      const Eigen::Vector4d a = p.rotorSpeeds(p.t0) - hover, b = p.rotorSpeeds(p.t1) - hover;
      e += dt * (a.squaredNorm() + a.dot(b) + b.squaredNorm()) / 3.0;
      continue;
    }
    for (std::size_t q = 0; q < kNodes.size(); ++q) {
      const double t = p.t0 + 0.5 * (kNodes[q] + 1.0) * dt;
      e += 0.5 * dt * kWeights[q] * (p.rotorSpeeds(t) - hover).squaredNorm();
    }
  }
  return e;
}

void RotorSchedule::checkLimits(const VehicleParams& params, double max_speed, bool allow_reverse) const {
  if (interpolation == Interpolation::kBSpline) {
    for (std::size_t k = 0; k + 1 < knots.size(); ++k) {
      for (int i = 0; i < 4; ++i) {
        const std::array<double, 2> r = pieceRange(k, i);
        const double peak = std::abs(r[0]) > std::abs(r[1]) ? r[0] : r[1];
        if (max_speed > 0.0 && std::abs(peak) > max_speed) {
          detail::throwInvalid("schedule: the bspline of rotor ", i, " reaches ", peak, " rad/s on knot interval ", k,
                               " [", knots[k], ", ", knots[k + 1], "] s, beyond the limit ", max_speed, " rad/s of '",
                               params.name, "'");
        }
        const int spin = params.rotors[static_cast<std::size_t>(i)].spin;
        const double against = spin > 0 ? r[0] : -r[1];  // the most negative spin * speed
        if (!allow_reverse && against < -kReverseSlack) {
          detail::throwInvalid("schedule: the bspline of rotor ", i, " turns against its spin ", spin,
                               " on knot interval ", k, " (spin x speed down to ", against, " rad/s)");
        }
      }
    }
    return;
  }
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
