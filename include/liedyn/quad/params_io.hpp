// liedyn/quad/params_io.hpp — vehicle parameters from and to a human-editable
// JSON file. Schema (every length in m, mass in kg, inertia in kg m^2):
//
//   {
//     "name": "my quad",
//     "mass": 1.0,
//     "inertia": [0.01, 0.01, 0.02],              // principal moments Jxx, Jyy, Jzz
//     "gravity": 9.81,                            // optional, default 9.81
//     "rotor_constants": {"k2": 1e-5, "k1": 2e-7},  // or {"k2": 1e-5, "kappa": 0.02}
//     "layout": "x", "arm_length": 0.2,           // "x" (seed 000) or "plus" (seed 001) ...
//     "rotors": [{"position": [0.13, -0.22, 0], "spin": 1}, ...],  // ... or four rotors
//     "max_rotor_speed": 0, "motor_time_constant": 0,  // optional, 0 = none
//     "linear_drag": [0, 0, 0]                    // optional
//   }
//
// Every error (unreadable file, malformed JSON, a missing, misspelt or
// mistyped key, an invalid value) throws liedyn::InvalidArgument naming the
// source and the key.
#pragma once

#include <string>

#include "liedyn/quad/params.hpp"

namespace liedyn::quad {

VehicleParams vehicleParamsFromJson(const std::string& text, const std::string& source = "<json>");
VehicleParams loadVehicleParams(const std::string& path);
/// Writes the rotors explicitly (any layout round-trips).
std::string vehicleParamsToJson(const VehicleParams& params);
void saveVehicleParams(const VehicleParams& params, const std::string& path);

}  // namespace liedyn::quad
