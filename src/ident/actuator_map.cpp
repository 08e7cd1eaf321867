// Implements liedyn/ident/actuator_map.hpp.
#include "liedyn/ident/actuator_map.hpp"

#include <cmath>

#include "json_object.hpp"

namespace liedyn::ident {

std::string_view outputName(ActuatorMap::Output o) {
  return o == ActuatorMap::Output::kRotorSpeed ? "rotor_speed" : "thrust";
}

std::string_view voltageName(ActuatorMap::Voltage v) {
  switch (v) {
    case ActuatorMap::Voltage::kNone: return "none";
    case ActuatorMap::Voltage::kScaleOutput: return "scale_output";
    case ActuatorMap::Voltage::kScaleInput: return "scale_input";
  }
  return "none";
}

void ActuatorMap::validate() const {
  if (coefficients.empty()) detail::throwInvalid("actuator map: no coefficients");
  for (std::size_t k = 0; k < coefficients.size(); ++k)
    if (!std::isfinite(coefficients[k]))
      detail::throwInvalid("actuator map: coefficient c_", k, " is not finite");
  if (free.size() != coefficients.size())
    detail::throwInvalid("actuator map: ", free.size(), " free flags for ", coefficients.size(),
                         " coefficients");
  if (!std::isfinite(command_offset)) detail::throwInvalid("actuator map: command_offset is not finite");
  if (!std::isfinite(command_scale) || command_scale == 0.0)
    detail::throwInvalid("actuator map: command_scale must be finite and non-zero, not ", command_scale);
}

ActuatorMap ActuatorMap::fromJson(std::string_view text, const std::string& source) {
  const internal::json j = internal::parseJson(text, source);
  const internal::JsonObject o(j, source, "actuator_map");
  ActuatorMap m;
  const std::string output = o.string("output");
  if (output == "rotor_speed")
    m.output = Output::kRotorSpeed;
  else if (output == "thrust")
    m.output = Output::kThrust;
  else
    o.fail("output", "must be \"rotor_speed\" or \"thrust\", not \"", output, "\"");
  m.coefficients = o.numbers("coefficients");
  if (m.coefficients.empty()) o.fail("coefficients", "must list at least c_0");
  m.free.assign(m.coefficients.size(), false);
  if (o.has("free")) {
    const internal::json& f = o.at("free");
    if (f.is_boolean()) {
      m.free.assign(m.coefficients.size(), f.get<bool>());
    } else if (f.is_array() && f.size() == m.coefficients.size()) {
      for (std::size_t k = 0; k < f.size(); ++k) {
        if (!f[k].is_boolean()) o.fail("free", "must be true, false or one boolean per coefficient");
        m.free[k] = f[k].get<bool>();
      }
    } else {
      o.fail("free", "must be true, false or one boolean per coefficient (", m.coefficients.size(), ")");
    }
  }
  m.command_offset = o.number("command_offset", 0.0);
  m.command_scale = o.number("command_scale", 1.0);
  if (m.command_scale == 0.0) o.fail("command_scale", "must not be zero");
  const std::string v = o.string("voltage", "none");
  if (v == "none")
    m.voltage = Voltage::kNone;
  else if (v == "scale_output")
    m.voltage = Voltage::kScaleOutput;
  else if (v == "scale_input")
    m.voltage = Voltage::kScaleInput;
  else
    o.fail("voltage", "must be \"none\", \"scale_output\" or \"scale_input\", not \"", v, "\"");
  o.rejectUnknown();
  m.validate();
  return m;
}

ActuatorMap ActuatorMap::readFile(const std::string& path) {
  return fromJson(internal::readTextFile(path, "ActuatorMap::readFile"), path);
}

std::string ActuatorMap::toJson() const {
  validate();
  internal::json j;
  j["output"] = std::string(outputName(output));
  j["coefficients"] = coefficients;
  j["free"] = free;
  j["command_offset"] = command_offset;
  j["command_scale"] = command_scale;
  j["voltage"] = std::string(voltageName(voltage));
  return j.dump(2);
}

}  // namespace liedyn::ident
