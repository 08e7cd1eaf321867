// Private to src/ident/: a JSON object read key by key with messages that
// name the file and the key path, and unknown keys rejected (a typo in a map
// must not be silently ignored).
#pragma once

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "liedyn/core/error.hpp"

namespace liedyn::ident::internal {

using nlohmann::json;

/// The whole text of a (map) file; std::runtime_error naming `who`, the
/// path and the system's reason when it cannot be read.
inline std::string readTextFile(const std::string& path, const char* who) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(std::string(who) + ": cannot open '" + path + "': " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw std::runtime_error(std::string(who) + ": cannot read '" + path + "'");
  return s.str();
}

/// The parsed document; a syntax error names the source and nlohmann's reason.
inline json parseJson(std::string_view text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    detail::throwInvalid(source, ": not valid JSON: ", e.what());
  }
}

class JsonObject {
 public:
  JsonObject(const json& j, std::string source, std::string path)
      : j_(j), source_(std::move(source)), path_(std::move(path)) {
    if (!j_.is_object()) fail("", "must be a JSON object");
  }

  template <typename... Parts>
  [[noreturn]] void fail(std::string_view key, const Parts&... parts) const {
    detail::throwInvalid(source_, ": '", where(key), "' ", parts...);
  }

  std::string where(std::string_view key) const {
    if (key.empty()) return path_.empty() ? "(top level)" : path_;
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }

  bool has(const std::string& key) const { return j_.contains(key); }

  const json& at(const std::string& key) const {
    used_.insert(key);
    if (!j_.contains(key)) fail(key, "is required and missing");
    return j_.at(key);
  }

  JsonObject object(const std::string& key) const { return JsonObject(at(key), source_, where(key)); }

  std::string string(const std::string& key) const {
    const json& v = at(key);
    if (!v.is_string()) fail(key, "must be a string");
    return v.get<std::string>();
  }
  std::string string(const std::string& key, std::string fallback) const {
    return has(key) ? string(key) : fallback;
  }

  double number(const std::string& key) const {
    const json& v = at(key);
    if (!v.is_number()) fail(key, "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) fail(key, "must be finite");
    return d;
  }
  double number(const std::string& key, double fallback) const { return has(key) ? number(key) : fallback; }

  bool boolean(const std::string& key, bool fallback) const {
    if (!has(key)) return fallback;
    const json& v = at(key);
    if (!v.is_boolean()) fail(key, "must be true or false");
    return v.get<bool>();
  }

  std::vector<std::string> strings(const std::string& key) const {
    const json& v = at(key);
    if (v.is_string()) return {v.get<std::string>()};
    if (!v.is_array()) fail(key, "must be a list of strings");
    std::vector<std::string> out;
    for (const json& e : v) {
      if (!e.is_string()) fail(key, "must be a list of strings");
      out.push_back(e.get<std::string>());
    }
    return out;
  }

  std::vector<double> numbers(const std::string& key) const {
    const json& v = at(key);
    if (!v.is_array()) fail(key, "must be a list of numbers");
    std::vector<double> out;
    for (const json& e : v) {
      if (!e.is_number()) fail(key, "must be a list of numbers");
      const double d = e.get<double>();
      if (!std::isfinite(d)) fail(key, "must hold finite numbers");
      out.push_back(d);
    }
    return out;
  }

  /// Fails on the first key that was never asked for.
  void rejectUnknown() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) fail(it.key(), "is not a known key here");
  }

  const json& raw() const { return j_; }
  const std::string& source() const { return source_; }

 private:
  const json& j_;
  std::string source_, path_;
  mutable std::set<std::string> used_;
};

}  // namespace liedyn::ident::internal
