// python/src/quad.cpp — the quadcopter's data: vehicle parameters (quad/params.hpp)
// and their files (quad/params_io.hpp), presets, reference trajectories
// (quad/scenarios.hpp), controllers (quad/controllers.hpp), wind, open-loop
// schedules (quad/open_loop.hpp), the sensor model (quad/sensors.hpp) and
// flight logs as dicts of NumPy arrays (quad/flight_log.hpp). Simulation is
// quad_simulate.cpp.
#include <sstream>
#include <type_traits>
#include <utility>

#include "liedyn/core/error.hpp"
#include "liedyn/quad/controllers.hpp"
#include "liedyn/quad/open_loop.hpp"
#include "liedyn/quad/params.hpp"
#include "liedyn/quad/params_io.hpp"
#include "liedyn/quad/scenario_registry.hpp"
#include "liedyn/quad/scenarios.hpp"
#include "liedyn/quad/sensors.hpp"
#include "liedyn/quad/wind.hpp"
#include "quad_common.hpp"

namespace liedyn::python {

using namespace liedyn::quad;
using Vec3 = Eigen::Vector3d;

namespace {

/// f(k, value) for the k-th column of a row, in logColumns() order (the
/// table of docs/log-format.md); f may write the value when the row is not
/// const (dictToLog); a const row is read in place (logToDict: no copy).
template <typename Row, typename F>
void visitRow(Row& r, F&& f) {
  int k = 0;
  f(k++, r.t);
  for (int i = 0; i < 3; ++i) f(k++, r.s_E(i));
  for (int i = 0; i < 3; ++i) f(k++, r.v_E(i));
  f(k++, r.q_EB.w());
  f(k++, r.q_EB.x());
  f(k++, r.q_EB.y());
  f(k++, r.q_EB.z());
  for (int i = 0; i < 3; ++i) f(k++, r.omega_B(i));
  for (int i = 0; i < 3; ++i) f(k++, r.specific_force_B(i));
  for (int i = 0; i < 4; ++i) f(k++, r.rotor_speed(i));
  for (int i = 0; i < 4; ++i) f(k++, r.command(i));
  double saturated = r.saturated ? 1.0 : 0.0;
  f(k++, saturated);
  if constexpr (!std::is_const_v<Row>) r.saturated = saturated != 0.0;
  for (int i = 0; i < 3; ++i) f(k++, r.s_ref_E(i));
}

/// A preset by name from the C++ table (quad/scenario_registry.hpp,
/// vehiclePresets(): the one `liedyn list vehicles` prints).
VehicleParams presetByName(const std::string& name) {
  for (const VehiclePresetInfo& p : vehiclePresets()) {
    if (p.name == name) return p.make();
  }
  detail::throwInvalid("unknown vehicle preset '", name, "'; the presets are: ", vehiclePresetNames());
}

Eigen::Matrix<double, 4, 3> rotorPositions(const VehicleParams& p) {
  Eigen::Matrix<double, 4, 3> P;
  for (int i = 0; i < 4; ++i) P.row(i) = p.rotors[i].position_B.transpose();
  return P;
}

/// A copy of p with the given fields replaced, validated.
VehicleParams replaced(const VehicleParams& p, const py::kwargs& kw) {
  VehicleParams q = p;
  for (const auto& [key_obj, value] : kw) {
    const std::string key = py::str(key_obj);
    if (key == "name") {
      if (!py::isinstance<py::str>(value)) {
        throw py::type_error("VehicleParams.replace: name: expected a str, got " +
                             std::string(py::str(py::type::handle_of(value).attr("__name__"))));
      }
      q.name = value.cast<std::string>();
    } else if (key == "mass") {
      q.mass = fieldDouble(value, "VehicleParams.replace: mass");
    } else if (key == "inertia") {
      q.inertia = toMatrix<3, 1>(value, "VehicleParams.replace: inertia");
    } else if (key == "gravity") {
      q.gravity = fieldDouble(value, "VehicleParams.replace: gravity");
    } else if (key == "k1") {
      q.k1 = fieldDouble(value, "VehicleParams.replace: k1");
    } else if (key == "k2") {
      q.k2 = fieldDouble(value, "VehicleParams.replace: k2");
    } else if (key == "max_rotor_speed") {
      q.max_rotor_speed = fieldDouble(value, "VehicleParams.replace: max_rotor_speed");
    } else if (key == "motor_time_constant") {
      q.motor_time_constant = fieldDouble(value, "VehicleParams.replace: motor_time_constant");
    } else if (key == "linear_drag") {
      q.linear_drag = toMatrix<3, 1>(value, "VehicleParams.replace: linear_drag");
    } else if (key == "rotor_positions") {
      const Eigen::Matrix<double, 4, 3> P = toMatrix<4, 3>(value, "VehicleParams.replace: rotor_positions");
      for (int i = 0; i < 4; ++i) q.rotors[i].position_B = P.row(i).transpose();
    } else if (key == "rotor_spins") {
      const auto s = value.cast<std::vector<int>>();
      if (s.size() != 4) detail::throwInvalid("VehicleParams.replace: rotor_spins needs 4 values, got ", s.size());
      for (int i = 0; i < 4; ++i) q.rotors[i].spin = s[static_cast<std::size_t>(i)];
    } else {
      detail::throwInvalid("VehicleParams.replace: unknown field '", key,
                           "'; the fields are name, mass, inertia, gravity, k1, k2, max_rotor_speed, "
                           "motor_time_constant, linear_drag, rotor_positions, rotor_spins");
    }
  }
  q.validate();
  return q;
}

RotorConstants rotorConstants(double k2, const py::object& k1, const py::object& kappa, const char* who) {
  if (k1.is_none() == kappa.is_none()) detail::throwInvalid(who, ": give exactly one of k1 and kappa");
  return k1.is_none() ? RotorConstants::fromK2Kappa(k2, fieldDouble(kappa, std::string(who) + ": kappa"))
                      : RotorConstants::fromK1K2(fieldDouble(k1, std::string(who) + ": k1"), k2);
}

std::string vecString(const Vec3& v) {
  std::ostringstream out;
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

py::dict referenceDict(const Reference& r) {
  py::dict d;
  d["s"] = Vec3(r.s);
  d["v"] = Vec3(r.v);
  d["a"] = Vec3(r.a);
  d["yaw"] = r.yaw;
  return d;
}

}  // namespace

py::dict logToDict(const FlightLog& log) {
  // every column, in order: the one-pass conversion below, then the strings
  std::vector<int> all(static_cast<std::size_t>(kLogColumns));
  for (int k = 0; k < kLogColumns; ++k) all[static_cast<std::size_t>(k)] = k;
  py::dict d = logToDict(log, all);
  d["vehicle"] = log.vehicle;
  d["method"] = log.method;
  d["scenario"] = log.scenario;
  return d;
}

std::vector<int> logColumnIndices(const std::vector<std::string>& names, const std::string& what) {
  std::vector<int> out;
  for (const std::string& name : names) {
    int k = 0;
    for (const std::string_view c : logColumns()) {
      if (c == name) break;
      ++k;
    }
    if (k == kLogColumns) {
      std::string valid;
      for (const std::string_view c : logColumns()) valid += (valid.empty() ? "" : ", ") + std::string(c);
      detail::throwInvalid(what, ": unknown column '", name, "'; the columns are: ", valid);
    }
    out.push_back(k);
  }
  return out;
}

py::dict logToDict(const FlightLog& log, const std::vector<int>& columns) {
  const auto m = static_cast<py::ssize_t>(log.rows.size());
  // slot[k]: where column k goes among the kept ones (-1: not kept)
  std::vector<int> slot(static_cast<std::size_t>(kLogColumns), -1);
  std::vector<py::array_t<double>> arrays;
  std::vector<double*> data;
  for (const int k : columns) {
    if (slot[static_cast<std::size_t>(k)] >= 0) continue;  // named twice: one array
    slot[static_cast<std::size_t>(k)] = static_cast<int>(arrays.size());
    arrays.push_back(newArray({m}));
    data.push_back(arrays.back().mutable_data());
  }
  // One pass over the rows, read in place, into the preallocated arrays
  // through raw pointers taken once (mutable_data() checks writeability on
  // every call); no Python object is touched, so the GIL is released.
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < m; ++i) {
      visitRow(log.rows[static_cast<std::size_t>(i)], [&](int k, const double& v) {
        const int j = slot[static_cast<std::size_t>(k)];
        if (j >= 0) data[static_cast<std::size_t>(j)][i] = v;
      });
    }
  }
  py::dict d;
  for (const int k : columns) {
    d[py::str(std::string(logColumns()[static_cast<std::size_t>(k)]))] =
        arrays[static_cast<std::size_t>(slot[static_cast<std::size_t>(k)])];
  }
  return d;
}

FlightLog dictToLog(const py::dict& d, const std::string& what) {
  std::vector<py::array_t<double, py::array::c_style>> columns;
  py::ssize_t m = -1;
  for (const std::string_view name : logColumns()) {
    const std::string key(name);
    if (!d.contains(key)) detail::throwInvalid(what, ": the log has no column '", key, "'");
    auto a = asShape(d[py::str(key)], what + ": column '" + key + "'", {m});
    if (m < 0) m = a.shape(0);
    columns.push_back(std::move(a));
  }
  FlightLog log;
  const auto text = [&](const char* key) { return d.contains(key) ? py::str(d[key]).cast<std::string>() : std::string(); };
  log.vehicle = text("vehicle");
  log.method = text("method");
  log.scenario = text("scenario");
  log.rows.resize(static_cast<std::size_t>(m));
  for (py::ssize_t i = 0; i < m; ++i) {
    visitRow(log.rows[static_cast<std::size_t>(i)],
             [&](int k, double& v) { v = columns[static_cast<std::size_t>(k)].data()[i]; });
  }
  return log;
}

void initQuad(py::module_& root) {
  py::module_ m = root.def_submodule("quad", "The quadcopter (C++ part; use the Python module liedyn.quad).");

  // ---------------------------------------------------------- parameters
  py::class_<VehicleParams>(m, "VehicleParams",
                            "Immutable, validated vehicle parameters (quad/params.hpp), SI units.\n"
                            "Build from a preset, a layout (x_frame, plus_frame) or a JSON file;\n"
                            "replace(**fields) returns a validated copy (Monte Carlo over parameters).")
      .def_property_readonly("name", [](const VehicleParams& p) { return p.name; }, "The vehicle's name (reports, logs).")
      .def_property_readonly("mass", [](const VehicleParams& p) { return p.mass; }, "m [kg]")
      .def_property_readonly("inertia", [](const VehicleParams& p) { return Vec3(p.inertia); },
                             "principal moments (Jxx, Jyy, Jzz) [kg m^2]")
      .def_property_readonly("gravity", [](const VehicleParams& p) { return p.gravity; }, "|g| [m/s^2]")
      .def_property_readonly("k1", [](const VehicleParams& p) { return p.k1; },
                             "reaction torque per squared rotor speed [N m/(rad/s)^2] (seed 001 eq 1)")
      .def_property_readonly("k2", [](const VehicleParams& p) { return p.k2; },
                             "thrust per squared rotor speed [N/(rad/s)^2] (seed 001 eq 2)")
      .def_property_readonly("kappa", &VehicleParams::kappa, "k1 / k2 [m] (seed 000 eq 5.3)")
      .def_property_readonly("max_rotor_speed", [](const VehicleParams& p) { return p.max_rotor_speed; },
                             "[rad/s], 0 = unlimited")
      .def_property_readonly("motor_time_constant", [](const VehicleParams& p) { return p.motor_time_constant; },
                             "[s], 0 = none")
      .def_property_readonly("linear_drag", [](const VehicleParams& p) { return Vec3(p.linear_drag); },
                             "body-frame drag per velocity [N s/m]")
      .def_property_readonly("rotor_positions", &rotorPositions, "(4, 3): rotor positions in B [m]")
      .def_property_readonly("rotor_spins",
                             [](const VehicleParams& p) {
                               std::vector<int> s;
                               for (const Rotor& r : p.rotors) s.push_back(r.spin);
                               return s;
                             },
                             "+1 counter-clockwise about 3^B, -1 clockwise")
      .def("replace", &replaced, "A validated copy with the given fields replaced (ValueError if invalid).")
      .def("validate", &VehicleParams::validate, "Raises ValueError naming the first invalid field.")
      .def("to_json", &vehicleParamsToJson, "The JSON text (reads back to the same bits).")
      .def("save", &saveVehicleParams, py::arg("path"), "Writes the JSON file atomically.")
      .def_static("from_json", &vehicleParamsFromJson, py::arg("text"), py::arg("source") = "<json>",
                  "Parses and validates JSON (quad/params_io.hpp); ValueError naming the key.")
      .def_static("load", &loadVehicleParams, py::arg("path"), "Loads and validates a JSON file.")
      .def_static("preset", &presetByName, py::arg("name"),
                  "A preset by name: seed-generic, crazyflie2, hummingbird, iris (quad/params.hpp).")
      .def_static("presets",
                  [] {
                    std::vector<std::string> names;
                    for (const VehiclePresetInfo& p : vehiclePresets()) names.emplace_back(p.name);
                    return names;
                  },
                  "The preset names (quad/scenario_registry.hpp vehiclePresets()).")
      .def_static("by_name_or_file", &vehicleByNameOrFile, py::arg("name_or_path"),
                  "A preset by name, or else a JSON parameter file at that path, as `liedyn simulate\n"
                  "--vehicle` reads it (quad::vehicleByNameOrFile); ValueError listing the presets.")
      .def_static(
          "x_frame",
          [](const std::string& name, double mass, const py::handle& J, double l, double k2, const py::object& k1,
             const py::object& kappa) {
            return xFrame(name, mass, toMatrix<3, 1>(J, "x_frame: inertia"), l,
                          rotorConstants(k2, k1, kappa, "x_frame"));
          },
          py::arg("name"), py::arg("mass"), py::arg("inertia"), py::arg("arm_length"), py::arg("k2"),
          py::arg("k1") = py::none(), py::arg("kappa") = py::none(),
          "X layout (seed 000 eq 5.1), rotor constants as k2 and one of k1, kappa.")
      .def_static(
          "plus_frame",
          [](const std::string& name, double mass, const py::handle& J, double l, double k2, const py::object& k1,
             const py::object& kappa) {
            return plusFrame(name, mass, toMatrix<3, 1>(J, "plus_frame: inertia"), l,
                             rotorConstants(k2, k1, kappa, "plus_frame"));
          },
          py::arg("name"), py::arg("mass"), py::arg("inertia"), py::arg("arm_length"), py::arg("k2"),
          py::arg("k1") = py::none(), py::arg("kappa") = py::none(), "+ layout (seed 001 Fig. 1).")
      .def("__repr__",
           [](const VehicleParams& p) {
             std::ostringstream out;
             out << "VehicleParams('" << p.name << "', mass=" << p.mass << ", inertia=" << vecString(p.inertia)
                 << ", k2=" << p.k2 << ", kappa=" << p.kappa() << ")";
             return out.str();
           })
      .def(py::pickle([](const VehicleParams& p) { return vehicleParamsToJson(p); },
                      [](const std::string& json) { return vehicleParamsFromJson(json, "<pickle>"); }));

  m.def(
      "scenarios",
      [] {
        py::list out;
        for (const ScenarioInfo& s : scenarioInfos()) {
          py::dict d;
          d["name"] = std::string(s.name);
          d["kind"] = toString(s.kind);
          d["controller"] = toString(s.controller);
          d["default_duration"] = s.default_duration;
          d["description"] = std::string(s.description);
          out.append(d);
        }
        return out;
      },
      "The named scenarios of `liedyn simulate` (quad/scenario_registry.hpp), in the order\n"
      "`liedyn list scenarios` prints them: dicts of name, kind, controller, default_duration,\n"
      "description. quad.fly and compare.fly fly them by name.");

  // --------------------------------------------------------- trajectories
  py::class_<PyTrajectory>(m, "Trajectory", "A reference trajectory t -> (s, v, a, yaw) (quad/scenarios.hpp).")
      .def("__call__", [](const PyTrajectory& tr, double t) { return referenceDict(tr.f(finiteScalar(t, "Trajectory: t"))); }, py::arg("t"),
           "The reference at t: {'s', 'v', 'a' (in E), 'yaw'}.")
      .def("__repr__", [](const PyTrajectory& tr) { return tr.description; });
  m.def(
      "hover",
      [](const py::handle& point, double yaw) {
        const Vec3 p = toFiniteMatrix<3, 1>(point, "hover: point");
        return PyTrajectory{scenarios::hover(p, finiteScalar(yaw, "hover: yaw")), "hover(" + vecString(p) + ")"};
      },
      py::arg("point"), py::arg("yaw") = 0.0, "Hold a point.");
  m.def(
      "step",
      [](const py::handle& from, const py::handle& to, double t_step) {
        const Vec3 a = toFiniteMatrix<3, 1>(from, "step: from"), b = toFiniteMatrix<3, 1>(to, "step: to");
        return PyTrajectory{scenarios::step(a, b, t_step), "step(" + vecString(a) + " -> " + vecString(b) + ")"};
      },
      py::arg("start"), py::arg("end"), py::arg("t_step"), "Hold start, then reference end from t_step on.");
  m.def(
      "circle",
      [](const py::handle& center, double radius, double omega) {
        const Vec3 c = toFiniteMatrix<3, 1>(center, "circle: center");
        return PyTrajectory{scenarios::circle(c, radius, omega), "circle(" + vecString(c) + ")"};
      },
      py::arg("center"), py::arg("radius"), py::arg("omega"), "s = c + r (cos wt, sin wt, 0).");
  m.def(
      "figure_eight",
      [](const py::handle& center, double size, double omega) {
        const Vec3 c = toFiniteMatrix<3, 1>(center, "figure_eight: center");
        return PyTrajectory{scenarios::figureEight(c, size, omega), "figure_eight(" + vecString(c) + ")"};
      },
      py::arg("center"), py::arg("size"), py::arg("omega"), "s = c + (a sin wt, (a/2) sin 2wt, 0).");
  m.def(
      "square_waypoints",
      [](const py::handle& corner, double side, double leg_time) {
        const Vec3 c = toFiniteMatrix<3, 1>(corner, "square_waypoints: corner");
        return PyTrajectory{scenarios::squareWaypoints(c, side, leg_time), "square_waypoints(" + vecString(c) + ")"};
      },
      py::arg("corner"), py::arg("side"), py::arg("leg_time"), "A square of minimum-jerk legs, then hold.");

  // ---------------------------------------------------------- controllers
  py::class_<LqrController>(m, "LqrController", "LQR on the hover linearisation (quad/controllers.hpp).")
      .def(py::init([](const VehicleParams& p, const py::handle& Q, const py::handle& R, double yaw) {
             return LqrController(p, toMatrix<12, 12>(Q, "LqrController: Q"), toMatrix<4, 4>(R, "LqrController: R"), yaw);
           }),
           py::arg("params"), py::arg("Q"), py::arg("R"), py::arg("hover_yaw") = 0.0,
           "LqrController(params, Q, R, hover_yaw=0): LQR about hover at yaw hover_yaw\n"
           "(quad/controllers.hpp) with state weight Q (12, 12) and input weight R (4, 4).\n"
           "The 12 states, in the order of Q's rows and columns: the errors from the\n"
           "reference e = (s_x, s_y, s_z [m, E], v_x, v_y, v_z [m/s, E],\n"
           "phi, theta, psi [rad, ZYX roll, pitch, yaw], omega_x, omega_y, omega_z [rad/s, B]);\n"
           "the 4 inputs (R's order): u = (collective thrust c_Sigma - m |g| - m a_z [N],\n"
           "torques n_x, n_y, n_z [N m, B]), u = -K e (K: .gain, (4, 12)). ValueError for\n"
           "a Q or R that is not symmetric, Q not >= 0, R not > 0, or non-finite values.")
      .def_static("bryson", &LqrController::withBrysonWeights, py::arg("params"), py::arg("hover_yaw") = 0.0,
                  "Weights by Bryson's rule (quad/controllers.hpp).")
      .def_property_readonly("gain", [](const LqrController& c) { return Eigen::Matrix<double, 4, 12>(c.gain()); },
                             "K (4, 12)");
  py::class_<GeometricGains>(m, "GeometricGains", "Gains of the geometric controller (k_x, k_v, k_R, k_Omega).")
      .def(py::init([](double kx, double kv, double kR, double kOmega) { return GeometricGains{kx, kv, kR, kOmega}; }),
           py::arg("kx"), py::arg("kv"), py::arg("kR"), py::arg("kOmega"),
           "GeometricGains(kx, kv, kR, kOmega): the gains of Lee, Leok & McClamroch (2010):\n"
           "position k_x [N/m], velocity k_v [N s/m], attitude k_R [N m/rad], body rate\n"
           "k_Omega [N m s/rad]; or from_bandwidth(params, ...).")
      .def_static("from_bandwidth", &GeometricGains::fromBandwidth, py::arg("params"),
                  py::arg("position_rad_s") = 2.0, py::arg("attitude_rad_s") = 20.0, py::arg("damping") = 0.9,
                  "Gains from natural frequencies and damping: k_x = m w_p^2, k_v = 2 zeta m w_p,\n"
                  "k_R = Jbar w_a^2, k_Omega = 2 zeta Jbar w_a (Jbar the mean principal moment).")
      .def_readonly("kx", &GeometricGains::kx, "Position gain k_x [N/m].")
      .def_readonly("kv", &GeometricGains::kv, "Velocity gain k_v [N s/m].")
      .def_readonly("kR", &GeometricGains::kR, "Attitude gain k_R [N m/rad].")
      .def_readonly("kOmega", &GeometricGains::kOmega, "Body-rate gain k_Omega [N m s/rad].");
  py::class_<GeometricController>(m, "GeometricController",
                                  "Lee, Leok & McClamroch (2010) tracking on SE(3) (quad/controllers.hpp).")
      .def(py::init<const VehicleParams&>(), py::arg("params"),
           "GeometricController(params): the gains GeometricGains.from_bandwidth(params)\n"
           "(2 rad/s position, 20 rad/s attitude, damping 0.9).")
      .def(py::init<const VehicleParams&, GeometricGains>(), py::arg("params"), py::arg("gains"),
           "GeometricController(params, gains): with the given GeometricGains.");

  // ---------------------------------------------------------------- wind
  py::class_<Wind>(m, "Wind", "Constant wind plus seeded gusts (quad/wind.hpp); acts through the drag.")
      .def(py::init<>(), "Wind(): no wind.")
      .def(py::init([](const py::handle& mean, double rms, const py::handle& seed) {
             return Wind(toMatrix<3, 1>(mean, "Wind: mean"), finiteScalar(rms, "Wind: gust_rms"),
                         fieldSeed(seed, "Wind: seed"));
           }),
           py::arg("mean"), py::arg("gust_rms") = 0.0, py::arg("seed") = 1,
           "Wind(mean, gust_rms=0, seed=1): the constant wind mean (3,) in E [m/s] plus\n"
           "gusts of RMS gust_rms [m/s] per axis drawn from the seed (quad/wind.hpp).\n"
           "ValueError for non-finite values, a negative gust_rms or seed.")
      .def("at", [](const Wind& w, double t) { return Vec3(w.at(finiteScalar(t, "Wind.at: t"))); }, py::arg("t"), "The wind velocity in E at t [m/s].");

  // -------------------------------------------------------------- open loop
  py::class_<RotorSpeedSchedule>(m, "RotorSpeedSchedule",
                                 "Piecewise-constant signed rotor speeds (quad/open_loop.hpp).")
      .def(py::init([](const VehicleParams& p, const py::list& segments) {
             std::vector<ScheduleSegment> segs;
             for (const py::handle& s : segments) {
               const py::tuple t = s.cast<py::tuple>();
               if (t.size() != 3) detail::throwInvalid("RotorSpeedSchedule: a segment is (t_begin, duration, speeds)");
               segs.push_back({fieldDouble(t[0], "RotorSpeedSchedule: t_begin"), fieldDouble(t[1], "RotorSpeedSchedule: duration"),
                               toMatrix<4, 1>(t[2], "RotorSpeedSchedule: speeds")});
             }
             return RotorSpeedSchedule(p, std::move(segs));
           }),
           py::arg("params"), py::arg("segments"), "segments: [(t_begin, duration, (4,) speeds [rad/s]), ...]")
      .def("rotor_speeds", [](const RotorSpeedSchedule& s, double t) { return Eigen::Vector4d(s.rotorSpeeds(t)); },
           py::arg("t"), "Signed rotor speeds at t (hover outside the segments), saturated at max_rotor_speed.")
      .def("saturated_at", &RotorSpeedSchedule::saturatedAt, py::arg("t"),
           "Whether rotor_speeds(t) had to saturate the commanded speeds.")
      .def_property_readonly("duration", &RotorSpeedSchedule::duration, "The end of the last segment [s].")
      .def_property_readonly("breakpoints", &RotorSpeedSchedule::breakpoints,
                             "The segment boundaries t_begin_0, ..., t_end of the last [s].");
  m.def("square_pattern", &squarePattern, py::arg("params"), py::arg("side"), py::arg("tilt") = 0.1,
        "Seed 001's open-loop square as a rotor-speed schedule.");
  m.def("take_off_forward", &takeOffForward, py::arg("params"), py::arg("height"), py::arg("distance"),
        py::arg("tilt") = 0.1, "Seed 001's take off and move forward.");

  // -------------------------------------------------------------- sensors
  py::class_<SensorModel>(m, "SensorModel",
                          "Noise of motion capture, IMU and rotor speeds (quad/sensors.hpp); one seed.")
      .def(py::init([](const py::kwargs& kw) {
        SensorModel s;
        for (const auto& [k, v] : kw) {
          const std::string key = py::str(k);
          if (key == "seed") {
            s.seed = fieldSeed(v, "SensorModel: seed");
            continue;
          }
          double* field = key == "mocap_position_sigma"         ? &s.mocap_position_sigma
                          : key == "mocap_attitude_sigma"       ? &s.mocap_attitude_sigma
                          : key == "gyro_sigma"                 ? &s.gyro_sigma
                          : key == "gyro_bias_sigma"            ? &s.gyro_bias_sigma
                          : key == "accel_sigma"                ? &s.accel_sigma
                          : key == "accel_bias_sigma"           ? &s.accel_bias_sigma
                          : key == "rotor_speed_relative_sigma" ? &s.rotor_speed_relative_sigma
                                                                : nullptr;
          if (field == nullptr) detail::throwInvalid("SensorModel: unknown field '", key, "'");
          *field = fieldDouble(v, "SensorModel: " + key);
        }
        s.validate();
        return s;
      }),
           "SensorModel(**fields): every field optional, default 0 (a perfect sensor) and seed 1:\n"
           "mocap_position_sigma [m], mocap_attitude_sigma [rad], gyro_sigma [rad/s],\n"
           "gyro_bias_sigma [rad/s], accel_sigma [m/s^2], accel_bias_sigma [m/s^2],\n"
           "rotor_speed_relative_sigma [-], seed (an integer >= 0). TypeError for a value of\n"
           "the wrong type, ValueError for an unknown field or a negative or non-finite one.")
      .def_readwrite("mocap_position_sigma", &SensorModel::mocap_position_sigma, "Motion-capture position noise [m].")
      .def_readwrite("mocap_attitude_sigma", &SensorModel::mocap_attitude_sigma, "Motion-capture attitude noise [rad].")
      .def_readwrite("gyro_sigma", &SensorModel::gyro_sigma, "Gyro white noise per sample [rad/s].")
      .def_readwrite("gyro_bias_sigma", &SensorModel::gyro_bias_sigma, "Per-flight gyro bias (drawn) [rad/s].")
      .def_readwrite("accel_sigma", &SensorModel::accel_sigma, "Accelerometer white noise per sample [m/s^2].")
      .def_readwrite("accel_bias_sigma", &SensorModel::accel_bias_sigma, "Per-flight accelerometer bias (drawn) [m/s^2].")
      .def_readwrite("rotor_speed_relative_sigma", &SensorModel::rotor_speed_relative_sigma, "Rotor-speed noise, relative.")
      .def_readwrite("seed", &SensorModel::seed, "The noise seed.")
      .def("validate", &SensorModel::validate, "ValueError naming a negative or non-finite field.");
  m.def("realistic_sensors", &realisticSensors, py::arg("seed"),
        "The 'realistic' sensors of quad/sensors.hpp (realisticSensors: Vicon-class motion capture,\n"
        "BMI088-class IMU with per-flight biases, 0.2 % rotor-speed telemetry) with that seed.");
  m.def(
      "measure",
      [](const py::dict& log, const SensorModel& model, bool return_biases) -> py::object {
        const FlightLog truth = dictToLog(log, "measure: log");
        SensorBiases biases;
        FlightLog measured;
        {
          py::gil_scoped_release release;
          measured = measure(truth, model, &biases);
        }
        py::dict out = logToDict(measured);
        if (!return_biases) return out;
        py::dict b;
        b["gyro"] = Vec3(biases.gyro);
        b["accel"] = Vec3(biases.accel);
        return py::make_tuple(out, b);
      },
      py::arg("log"), py::arg("model"), py::arg("return_biases") = false,
      "The log as the sensors would have written it; return_biases=True also returns\n"
      "{'gyro', 'accel'}, the per-flight biases drawn.");

  // ---------------------------------------------------------------- logs
  m.def("log_columns",
        [] {
          std::vector<std::string> out;
          for (const std::string_view c : logColumns()) out.emplace_back(c);
          return out;
        },
        "The columns of a flight log, in order (docs/log-format.md).");
  m.def(
      "write_csv",
      [](const py::dict& log, const std::string& path, bool lossless) {
        const FlightLog l = dictToLog(log, "write_csv: log");
        l.writeCsvFile(path, CsvOptions{lossless});
      },
      py::arg("log"), py::arg("path"), py::arg("lossless") = false,
      "Validates and writes the log as CSV atomically (docs/log-format.md).");
  m.def("read_csv", [](const std::string& path) { return logToDict(readCsvFile(path)); }, py::arg("path"),
        "Reads a CSV flight log into a dict of arrays.");
  m.def("rms_position_error",
        [](const py::dict& log, double from) { return dictToLog(log, "rms_position_error: log").rmsPositionError(from); },
        py::arg("log"), py::arg("from_t") = 0.0, "RMS of |s - s_ref| over the rows with t >= from_t.");
}

}  // namespace liedyn::python
