#include "liedyn/quad/params_io.hpp"

#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "liedyn/core/error.hpp"

namespace liedyn::quad {

namespace {

using nlohmann::json;

class Reader {
 public:
  Reader(const json& j, std::string source) : j_(j), source_(std::move(source)) {}

  double number(const std::string& key) const {
    const json& v = at(key);
    if (!v.is_number()) fail("key '", key, "' must be a number, not ", v.type_name());
    return v.get<double>();
  }
  double number(const std::string& key, double fallback) const {
    return j_.contains(key) ? number(key) : fallback;
  }
  Eigen::Vector3d vector3(const json& v, const std::string& key) const {
    if (!v.is_array() || v.size() != 3) fail("key '", key, "' must be an array of 3 numbers");
    Eigen::Vector3d out;
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number()) fail("key '", key, "' must be an array of 3 numbers");
      out(i) = v[i].get<double>();
    }
    return out;
  }
  Eigen::Vector3d vector3(const std::string& key) const { return vector3(at(key), key); }
  std::string string(const std::string& key, const std::string& fallback) const {
    if (!j_.contains(key)) return fallback;
    if (!j_[key].is_string()) fail("key '", key, "' must be a string");
    return j_[key].get<std::string>();
  }
  const json& at(const std::string& key) const {
    if (!j_.contains(key)) fail("missing key '", key, "'");
    return j_[key];
  }
  void onlyKeys(const std::set<std::string>& allowed, const std::string& where) const {
    for (const auto& item : j_.items()) {
      if (allowed.count(item.key()) == 0) fail("unknown key '", item.key(), "' in ", where);
    }
  }
  template <typename... Parts>
  [[noreturn]] void fail(const Parts&... parts) const {
    detail::throwInvalid(source_, ": ", parts...);
  }
  const json& raw() const { return j_; }

 private:
  const json& j_;
  std::string source_;
};

}  // namespace

VehicleParams vehicleParamsFromJson(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    detail::throwInvalid(source, ": malformed JSON at byte ", e.byte, ": ", e.what());
  }
  if (!j.is_object()) detail::throwInvalid(source, ": the top level must be a JSON object");
  const Reader r(j, source);
  r.onlyKeys({"name", "mass", "inertia", "gravity", "rotor_constants", "layout", "arm_length",
              "rotors", "max_rotor_speed", "motor_time_constant", "linear_drag"},
             "the vehicle");
  const json& rc = r.at("rotor_constants");
  if (!rc.is_object()) r.fail("key 'rotor_constants' must be an object");
  const Reader rcr(rc, source);
  rcr.onlyKeys({"k1", "k2", "kappa"}, "'rotor_constants'");
  const double k2 = rcr.number("k2");
  if (rc.contains("k1") == rc.contains("kappa")) {
    r.fail("'rotor_constants' needs exactly one of 'k1' and 'kappa' beside 'k2'");
  }
  const RotorConstants constants = rc.contains("k1") ? RotorConstants::fromK1K2(rcr.number("k1"), k2)
                                                     : RotorConstants::fromK2Kappa(k2, rcr.number("kappa"));
  const std::string name = r.string("name", source);
  VehicleParams p;
  p.name = name;
  p.mass = r.number("mass");
  p.inertia = r.vector3("inertia");
  p.k1 = constants.k1;
  p.k2 = constants.k2;
  if (j.contains("layout") == j.contains("rotors")) {
    r.fail("give either 'layout' (with 'arm_length') or 'rotors', not ", j.contains("layout") ? "both" : "neither");
  }
  if (j.contains("layout")) {
    const std::string layout = r.string("layout", "");
    const double l = r.number("arm_length");
    VehicleParams geometry;
    if (layout == "x") {
      geometry = xFrame(name, 1.0, Eigen::Vector3d(1, 1, 1), l, constants);
    } else if (layout == "plus") {
      geometry = plusFrame(name, 1.0, Eigen::Vector3d(1, 1, 1), l, constants);
    } else {
      r.fail("key 'layout' must be \"x\" or \"plus\", not \"", layout, "\"");
    }
    p.rotors = geometry.rotors;
  } else {
    const json& rotors = j["rotors"];
    if (!rotors.is_array() || rotors.size() != 4) r.fail("key 'rotors' must be an array of 4 rotors");
    for (int i = 0; i < 4; ++i) {
      const Reader rr(rotors[i], source);
      if (!rotors[i].is_object()) r.fail("rotors[", i, "] must be an object");
      rr.onlyKeys({"position", "spin"}, "rotors[" + std::to_string(i) + "]");
      p.rotors[i].position_B = rr.vector3("position");
      const json& spin = rr.at("spin");
      if (!spin.is_number_integer()) r.fail("rotors[", i, "].spin must be +1 or -1");
      p.rotors[i].spin = spin.get<int>();
    }
  }
  p.gravity = r.number("gravity", 9.81);
  p.max_rotor_speed = r.number("max_rotor_speed", 0.0);
  p.motor_time_constant = r.number("motor_time_constant", 0.0);
  if (j.contains("linear_drag")) p.linear_drag = r.vector3("linear_drag");
  try {
    p.validate();
  } catch (const InvalidArgument& e) {
    detail::throwInvalid(source, ": ", e.what());
  }
  return p;
}

VehicleParams loadVehicleParams(const std::string& path) {
  std::ifstream in(path);
  if (!in) detail::throwInvalid(path, ": cannot open the file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return vehicleParamsFromJson(buffer.str(), path);
}

std::string vehicleParamsToJson(const VehicleParams& p) {
  p.validate();
  json j;
  j["name"] = p.name;
  j["mass"] = p.mass;
  j["inertia"] = {p.inertia.x(), p.inertia.y(), p.inertia.z()};
  j["gravity"] = p.gravity;
  j["rotor_constants"] = {{"k1", p.k1}, {"k2", p.k2}};
  j["rotors"] = json::array();
  for (const Rotor& r : p.rotors) {
    j["rotors"].push_back({{"position", {r.position_B.x(), r.position_B.y(), r.position_B.z()}},
                           {"spin", r.spin}});
  }
  j["max_rotor_speed"] = p.max_rotor_speed;
  j["motor_time_constant"] = p.motor_time_constant;
  j["linear_drag"] = {p.linear_drag.x(), p.linear_drag.y(), p.linear_drag.z()};
  return j.dump(2) + "\n";
}

void saveVehicleParams(const VehicleParams& p, const std::string& path) {
  std::ofstream out(path);
  if (!out) detail::throwInvalid(path, ": cannot write the file");
  out << vehicleParamsToJson(p);
  if (!out) detail::throwInvalid(path, ": writing failed");
}

}  // namespace liedyn::quad
