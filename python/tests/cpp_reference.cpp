// liedyn_py_reference — the C++ library's own results, for the bit-for-bit
// checks of the bindings (python/tests/test_bitwise.py).
//
// Reads one operation per line on stdin: its name, then its inputs as
// numbers (hexadecimal floats such as 0x1.8p-1, so they reach C++ exactly as
// Python wrote them), and prints one line per operation: the outputs as
// hexadecimal floats ("%a"), or "error <message>" when the library threw.
// No binding code is involved: this is the library called from C++.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <array>
#include <exception>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <liedyn/integrate/adaptive.hpp>
#include <liedyn/integrate/registry.hpp>
#include <liedyn/integrate/rkmk.hpp>
#include <liedyn/integrate/variational.hpp>
#include <liedyn/lie/se3.hpp>
#include <liedyn/lie/so3.hpp>
#include <liedyn/lie/so3xr3.hpp>
#include <liedyn/problems/rigid_body.hpp>
#include <liedyn/quad/controllers.hpp>
#include <liedyn/quad/scenarios.hpp>
#include <liedyn/quad/simulate_by_name.hpp>
#include <liedyn/quad/simulator.hpp>
#include <liedyn/quad/sensors.hpp>
#include <liedyn/quad/wind.hpp>
#include <liedyn/ident/column_map.hpp>
#include <liedyn/ident/estimators.hpp>
#include <liedyn/quad/scenario_registry.hpp>
#ifdef LIEDYN_PY_HAVE_COMPARE
#include <liedyn/compare/flight.hpp>
#include <liedyn/compare/harness.hpp>
#endif

using namespace liedyn;

namespace {

struct Out {
  std::vector<double> v;
  void add(double x) { v.push_back(x); }
  void add(const Eigen::Quaterniond& q) {
    add(q.w());
    add(q.x());
    add(q.y());
    add(q.z());
  }
  template <typename Derived>
  void add(const Eigen::MatrixBase<Derived>& M) {  // row-major, as NumPy
    for (int r = 0; r < M.rows(); ++r) {
      for (int c = 0; c < M.cols(); ++c) add(M(r, c));
    }
  }
};

struct In {
  std::vector<double> v;
  std::size_t k = 0;
  double next() {
    if (k >= v.size()) throw std::runtime_error("too few inputs");
    return v[k++];
  }
  Eigen::Vector3d vec3() {
    const double a = next(), b = next(), c = next();
    return {a, b, c};
  }
  Eigen::Matrix<double, 6, 1> vec6() {
    Eigen::Matrix<double, 6, 1> u;
    for (int i = 0; i < 6; ++i) u(i) = next();
    return u;
  }
  Eigen::Quaterniond quat() {  // (w, x, y, z)
    const double w = next(), x = next(), y = next(), z = next();
    return {w, x, y, z};
  }
  /// An index into a table of n entries (sent as a number).
  std::size_t index(std::size_t n) {
    const double x = next();
    if (!(x >= 0.0) || x >= static_cast<double>(n) || x != static_cast<double>(static_cast<std::size_t>(x))) {
      throw std::runtime_error("bad index");
    }
    return static_cast<std::size_t>(x);
  }
  /// SE3 or SO3xR3 from (w, x, y, z, t_x, t_y, t_z), by SO3's checked
  /// quaternion constructor (what the bindings' from_quaternion calls).
  template <typename G>
  G element() {
    const SO3d R = SO3d::fromQuaternion(quat());
    return G(R, vec3());
  }
  template <int R, int C>
  Eigen::Matrix<double, R, C> mat() {
    Eigen::Matrix<double, R, C> M;
    for (int r = 0; r < R; ++r) {
      for (int c = 0; c < C; ++c) M(r, c) = next();
    }
    return M;
  }
};

/// (rotation quaternion, translation) of an SE3 or SO3xR3.
template <typename G>
void addElement(Out& out, const G& X) {
  out.add(X.rotation().quaternion());
  out.add(X.translation());
}

/// The operations SE3 and SO3xR3 share, as the bindings call them
/// (lie.cpp: compose, act (SE3's: SO3xR3 defines none), inverse, rplus, rminus, interpolate = a
/// exp(t log(a^-1 b)), the constructors from axis-angle and ZYX angles).
template <typename G>
bool productOps(const std::string& op, const std::string& g, In& in, Out& out) {
  if (op == g + "_compose") {
    const G a = in.element<G>();
    const G b = in.element<G>();
    addElement(out, a.compose(b));
  } else if (op == g + "_act") {
    if constexpr (requires(const G& x, const Eigen::Vector3d& v) { x.act(v); }) {  // SE3 only
      const G a = in.element<G>();
      out.add(a.act(in.vec3()));
    } else {
      throw std::runtime_error("no action");
    }
  } else if (op == g + "_compose_j") {  // (ab, J_ab_a, J_ab_b)
    const G a = in.element<G>();
    const G b = in.element<G>();
    typename G::Jacobian Ja, Jb;
    addElement(out, a.compose(b, &Ja, &Jb));
    out.add(Ja);
    out.add(Jb);
  } else if (op == g + "_act_j") {  // SE3: (X p, J_out_X (3, 6), J_out_p)
    if constexpr (requires(const G& x, const Eigen::Vector3d& v) { x.act(v); }) {
      const G a = in.element<G>();
      Eigen::Matrix<double, 3, 6> JX;
      Eigen::Matrix3d Jp;
      out.add(a.act(in.vec3(), &JX, &Jp));
      out.add(JX);
      out.add(Jp);
    } else {
      throw std::runtime_error("no action");
    }
  } else if (op == g + "_inverse_j") {  // (inv, J_inv_X)
    typename G::Jacobian J;
    addElement(out, in.element<G>().inverse(&J));
    out.add(J);
  } else if (op == g + "_adjoint") {
    out.add(in.element<G>().Adj());
  } else if (op == g + "_inverse") {
    addElement(out, in.element<G>().inverse());
  } else if (op == g + "_plus") {
    const G a = in.element<G>();
    addElement(out, a.rplus(in.vec6()));
  } else if (op == g + "_minus") {
    const G y = in.element<G>();
    const G x = in.element<G>();
    out.add(y.rminus(x));
  } else if (op == g + "_interpolate") {
    const G a = in.element<G>();
    const G b = in.element<G>();
    const double t = in.next();
    addElement(out, a.rplus(t * b.rminus(a)));
  } else if (op == g + "_from_quaternion") {
    addElement(out, in.element<G>());
  } else if (op == g + "_from_axis_angle") {
    const Eigen::Vector3d axis = in.vec3();
    const SO3d R = SO3d::fromAxisAngle(axis, in.next());
    addElement(out, G(R, in.vec3()));
  } else if (op == g + "_ypr") {
    const double y = in.next(), p = in.next(), r = in.next();
    const SO3d R = SO3d::fromYawPitchRoll(y, p, r);
    addElement(out, G(R, in.vec3()));
  } else {
    return false;
  }
  return true;
}

/// The columns t .. cmd_n3 of a log row (logColumns() order).
void addState(Out& out, const quad::LogRow& r) {
  out.add(r.t);
  out.add(r.s_E);
  out.add(r.v_E);
  out.add(r.q_EB);
  out.add(r.omega_B);
  out.add(r.specific_force_B);
  out.add(r.rotor_speed);
  out.add(r.command);
}

/// Every row of a flight log, every column in logColumns() order.
void addLog(Out& out, const quad::FlightLog& log) {
  out.add(static_cast<double>(log.rows.size()));
  for (const quad::LogRow& r : log.rows) {
    addState(out, r);
    out.add(r.saturated ? 1.0 : 0.0);
    out.add(r.s_ref_E);
  }
}

/// The options the bindings pass (integrate_common.hpp methodOptions with
/// the Python defaults max_step = 0, max_steps = 10^7): atol = rtol = tol.
MethodOptions bindingOptions(double tol) {
  MethodOptions o;
  o.adaptive.atol = o.adaptive.rtol = tol;
  o.adaptive.max_step = 0.0;
  o.adaptive.max_steps = 10'000'000LL;
  return o;
}

/// A built-in problem integrated by registry name onto a grid (what
/// liedyn.integrate does): every state of the grid, (w, x, y, z, Pi).
template <typename Sys>
void integrateByName(const Sys& sys, const State<SO3d, 3>& y0, std::string_view name, const std::vector<double>& times,
                     double h, double tol, Out& out) {
  withMethod<Sys>(name, bindingOptions(tol), [&](auto& method) {
    method.integrateOnGrid(sys, y0, std::span<const double>(times), h,
                           [&](std::size_t, double, const State<SO3d, 3>& y) {
                             out.add(y.X.quaternion());
                             out.add(y.x);
                           });
    return 0;
  });
}

/// The free body's final state after [0, T] with steps h.
template <typename Method>
void freeBody(Method method, double T, double h, Out& out) {
  const auto sys = problems::referenceFreeBody();
  const double times[2] = {0.0, T};
  const auto ys = method.integrate(sys, problems::referenceFreeBodyState(), std::span<const double>(times), h);
  out.add(ys.back().X.quaternion());
  out.add(ys.back().x);
}

void run(const std::string& op, In& in, Out& out) {
  if (productOps<SE3d>(op, "se3", in, out) || productOps<SO3xR3d>(op, "so3xr3", in, out)) return;
  if (op == "integrate") {  // problem (0 free body, 1 heavy top), method index, tolerance, h, times...
    const std::size_t problem = in.index(2);
    const std::string_view name = kMethods[in.index(kMethods.size())].name;
    const double tol = in.next(), h = in.next();
    std::vector<double> times;
    while (in.k < in.v.size()) times.push_back(in.next());
    if (problem == 0) {
      integrateByName(problems::referenceFreeBody(), problems::referenceFreeBodyState(), name, times, h, tol, out);
    } else {
      integrateByName(problems::referenceHeavyTop(), problems::referenceHeavyTopState(), name, times, h, tol, out);
    }
    return;
  }
  if (op == "quad_scenario") {  // scenario index, method index, T, h, log rate [Hz]: as `liedyn simulate`
#ifdef LIEDYN_PY_HAVE_COMPARE
    const quad::ScenarioInfo& info = quad::scenarioInfos()[in.index(quad::scenarioInfos().size())];
    compare::FlightOptions o;
    o.integrator = kMethods[in.index(kMethods.size())].name;
    o.method = bindingOptions(1e-9);
    o.duration = in.next();
    o.h = in.next();
    o.log_rate = in.next();
    const quad::VehicleParams p = quad::presets::hummingbird();
    addLog(out, compare::fly(quad::buildScenario(info.name, p), p, o));
    return;
#else
    throw std::runtime_error("quad_scenario needs liedyn_compare");
#endif
  }
  if (op == "quad_lqr_step") {  // method index, T, h, log_dt: LQR (Bryson) on a step, by name
    using namespace liedyn::quad;
    const std::string_view name = kMethods[in.index(kMethods.size())].name;
    const double T = in.next(), h = in.next(), log_dt = in.next();
    const VehicleParams p = presets::hummingbird();
    const Trajectory step = scenarios::step(Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 1.5), 1.0);
    const State<SO3xR3d, 6> start{SO3xR3d(SO3d(), Eigen::Vector3d(0, 0, 1)), Vector6::Zero()};
    addLog(out, simulate(name, bindingOptions(1e-9), p, LqrController::withBrysonWeights(p), step, start, T, h, log_dt,
                         Wind()));
    return;
  }
  if (op == "quad_open_loop") {  // method index, side, tilt, h, log_dt: seed 001's square, the schedule alone
#ifdef LIEDYN_PY_HAVE_COMPARE
    using namespace liedyn::quad;
    const std::string_view name = kMethods[in.index(kMethods.size())].name;
    const double side = in.next(), tilt = in.next(), h = in.next(), log_dt = in.next();
    const VehicleParams p = presets::hummingbird();
    const State<SO3xR3d, 6> start{SO3xR3d(SO3d(), Eigen::Vector3d(0, 0, 1)), Vector6::Zero()};
    addLog(out, compare::simulateOpenLoop(name, bindingOptions(1e-9), squarePattern(p, side, tilt), start, h, log_dt, Wind()));
    return;
#else
    throw std::runtime_error("quad_open_loop needs liedyn_compare");
#endif
  }
  if (op == "so3_exp") {
    Eigen::Matrix3d J;
    const SO3d R = SO3d::exp(in.vec3(), &J);
    out.add(R.quaternion());
    out.add(J);
  } else if (op == "so3_log") {
    Eigen::Matrix3d J;
    const Eigen::Vector3d w = SO3d::fromQuaternion(in.quat()).log(&J);
    out.add(w);
    out.add(J);
  } else if (op == "so3_compose") {
    const SO3d a = SO3d::fromQuaternion(in.quat());
    const SO3d b = SO3d::fromQuaternion(in.quat());
    out.add(a.compose(b).quaternion());
  } else if (op == "so3_act") {
    const SO3d a = SO3d::fromQuaternion(in.quat());
    out.add(a.act(in.vec3()));
  } else if (op == "so3_from_matrix") {
    out.add(SO3d::fromMatrix(in.mat<3, 3>()).quaternion());
  } else if (op == "so3_matrix") {
    out.add(SO3d::fromQuaternion(in.quat()).matrix());
  } else if (op == "so3_ypr") {
    const double y = in.next(), p = in.next(), r = in.next();
    const SO3d R = SO3d::fromYawPitchRoll(y, p, r);
    const YawPitchRoll<double> a = R.toYawPitchRoll();
    out.add(R.quaternion());
    out.add(a.yaw);
    out.add(a.pitch);
    out.add(a.roll);
  } else if (op == "so3_axis_angle") {
    const Eigen::Vector3d axis = in.vec3();
    out.add(SO3d::fromAxisAngle(axis, in.next()).quaternion());
  } else if (op == "so3_interpolate") {
    const SO3d a = SO3d::fromQuaternion(in.quat());
    const SO3d b = SO3d::fromQuaternion(in.quat());
    out.add(SO3d::interpolate(a, b, in.next()).quaternion());
  } else if (op == "so3_rplus") {
    const SO3d a = SO3d::fromQuaternion(in.quat());
    out.add(a.rplus(in.vec3()).quaternion());
  } else if (op == "so3_jr_inv") {
    out.add(SO3d::rightJacobianInverse(in.vec3()));
  } else if (op == "so3_hat") {
    out.add(SO3d::hat(in.vec3()));
  } else if (op == "so3_vee") {
    out.add(SO3d::vee(in.mat<3, 3>()));
  } else if (op == "so3_jr") {
    out.add(SO3d::rightJacobian(in.vec3()));
  } else if (op == "so3_jl") {
    out.add(SO3d::leftJacobian(in.vec3()));
  } else if (op == "so3_jl_inv") {
    out.add(SO3d::leftJacobianInverse(in.vec3()));
  } else if (op == "so3_ad") {
    out.add(SO3d::ad(in.vec3()));
  } else if (op == "so3_bracket") {
    const Eigen::Vector3d u = in.vec3();
    out.add(SO3d::bracket(u, in.vec3()));
  } else if (op == "so3_lplus") {
    const SO3d a = SO3d::fromQuaternion(in.quat());
    out.add(a.lplus(in.vec3()).quaternion());
  } else if (op == "so3_lminus") {
    const SO3d y = SO3d::fromQuaternion(in.quat());
    const SO3d x = SO3d::fromQuaternion(in.quat());
    out.add(y.lminus(x));
  } else if (op == "so3_rminus_j") {  // (out, J_out_y, J_out_x)
    const SO3d y = SO3d::fromQuaternion(in.quat());
    const SO3d x = SO3d::fromQuaternion(in.quat());
    Eigen::Matrix3d Jy, Jx;
    out.add(y.rminus(x, &Jy, &Jx));
    out.add(Jy);
    out.add(Jx);
  } else if (op == "so3_adjoint") {
    out.add(SO3d::fromQuaternion(in.quat()).Adj());
  } else if (op == "wind_at") {  // mean (3), gust_rms, seed, t: the wind velocity at t
    const Eigen::Vector3d mean = in.vec3();
    const double rms = in.next();
    const auto seed = static_cast<std::uint64_t>(in.next());
    out.add(quad::Wind(mean, rms, seed).at(in.next()));
  } else if (op == "trajectory") {  // kind (0 circle, 1 figure-eight, 2 square), center (3), size, rate, t
    const std::size_t kind = in.index(3);
    const Eigen::Vector3d c = in.vec3();
    const double size = in.next(), rate = in.next(), t = in.next();
    const quad::Trajectory f = kind == 0   ? quad::scenarios::circle(c, size, rate)
                               : kind == 1 ? quad::scenarios::figureEight(c, size, rate)
                                           : quad::scenarios::squareWaypoints(c, size, rate);
    const quad::Reference r = f(t);
    out.add(r.s);
    out.add(r.v);
    out.add(r.a);
    out.add(r.yaw);
  } else if (op == "lqr_gain") {  // preset index, hover yaw: Bryson's weights
    const quad::VehicleParams p = quad::vehiclePresets()[in.index(quad::vehiclePresets().size())].make();
    out.add(quad::LqrController::withBrysonWeights(p, in.next()).gain());
  } else if (op == "quad_measured") {  // scenario index, T, h, sensor seed: compare::fly, then realistic sensors
#ifdef LIEDYN_PY_HAVE_COMPARE
    const quad::ScenarioInfo& info = quad::scenarioInfos()[in.index(quad::scenarioInfos().size())];
    compare::FlightOptions o;
    o.integrator = "rkmk4";
    o.method = bindingOptions(1e-9);
    o.duration = in.next();
    o.h = in.next();
    o.log_rate = 100.0;
    const auto seed = static_cast<std::uint64_t>(in.next());
    const quad::VehicleParams p = quad::presets::hummingbird();
    const quad::FlightLog truth = compare::fly(quad::buildScenario(info.name, p), p, o);
    quad::SensorBiases biases;
    addLog(out, quad::measure(truth, quad::realisticSensors(seed), &biases));
    out.add(biases.gyro);
    out.add(biases.accel);
#else
    throw std::runtime_error("quad_measured needs liedyn_compare");
#endif
  } else if (op == "se3_exp") {
    Eigen::Matrix<double, 6, 6> J;
    const SE3d X = SE3d::exp(in.vec6(), &J);
    out.add(X.matrix());
    out.add(J);
  } else if (op == "se3_log") {
    out.add(SE3d::fromMatrix(in.mat<4, 4>()).log());
  } else if (op == "so3xr3_exp") {
    const SO3xR3d X = SO3xR3d::exp(in.vec6());
    out.add(X.rotation().quaternion());
    out.add(X.translation());
  } else if (op == "free_body") {  // method code: 0 rkmk4, 1 lgvi, 2 rkmk-dp45 (tolerance = h)
    const int code = static_cast<int>(in.next());
    const double T = in.next(), h = in.next();
    if (code == 0) freeBody(Rkmk4{}, T, h, out);
    if (code == 1) freeBody(Lgvi{}, T, h, out);
    if (code == 2) {
      AdaptiveOptions o;
      o.atol = o.rtol = h;
      freeBody(AdaptiveRkmk45(o), T, 0.0, out);
    }
  } else if (op == "quad_circle") {  // hummingbird, geometric, circle r 1 at 0.5 rad/s, RKMK4: last row
    using namespace liedyn::quad;
    const double T = in.next(), h = in.next(), log_dt = in.next();
    const VehicleParams p = presets::hummingbird();
    const Trajectory circle = scenarios::circle(Eigen::Vector3d(0, 0, 1), 1.0, 0.5);
    const State<SO3xR3d, 6> start{SO3xR3d(SO3d(), circle(0.0).s), Vector6::Zero()};
    const FlightLog log = simulate<Rkmk4>(p, GeometricController(p), circle, start, T, h, log_dt);
    out.add(static_cast<double>(log.rows.size()));
    addState(out, log.rows.back());
  } else {
    throw std::runtime_error("unknown operation '" + op + "'");
  }
}

std::vector<std::string> splitCommas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Identification from files (test_ident.py), default options but `free`:
//   ident equation-error|output-error <vehicle> <free,...> <project csv>
//   ident static <vehicle> <free,...> <stand csv> <column map> <spin0> .. <spin3>
// Prints "estimate <name> <value> <sigma> <identifiable>", "rms <channel> <rms>",
// "correlation <entries row-major>", "iterations N", then "json" and report.json().
//
// With LIEDYN_PY_REFERENCE_SCRAMBLE=N in the environment, N blocks of every
// small size are allocated and freed first (scrambleHeap): the heap of a
// process that has run other code before (a Python interpreter) instead of
// a fresh one. test_ident.py uses it to show where the results depend on
// heap addresses (docs/python.md, "Identification: to the bit?").
void scrambleHeap(int n) {
  // glibc keeps freed chunks of up to 128 bytes on LIFO lists (tcache,
  // fastbins) without coalescing them: after this, the next n allocations
  // of each such size come back in descending address order, where a fresh
  // process hands out ascending addresses.
  for (std::size_t size = 16; size <= 120; size += 8) {
    std::vector<void*> blocks;
    for (int i = 0; i < n; ++i) {
      blocks.push_back(std::malloc(size));
      if (blocks.back() == nullptr) throw std::bad_alloc();
      std::memset(blocks.back(), 0, size);
    }
    for (void* b : blocks) std::free(b);
  }
}

int identMain(int argc, char** argv) {
  if (argc < 6) throw std::runtime_error("ident: too few arguments");
  if (const char* n = std::getenv("LIEDYN_PY_REFERENCE_SCRAMBLE")) scrambleHeap(std::atoi(n));
  const std::string method = argv[2];
  const quad::VehicleParams vehicle = quad::vehicleByNameOrFile(argv[3]);
  ident::ProblemOptions po;
  po.free = splitCommas(argv[4]);
  ident::Solution s;
  if (method == "static") {
    if (argc < 11) throw std::runtime_error("ident static: too few arguments");
    ident::ReadOptions ro;
    ro.vehicle_spin = std::array<int, 4>{std::atoi(argv[7]), std::atoi(argv[8]), std::atoi(argv[9]), std::atoi(argv[10])};
    const ident::FlightData d = ident::readLogFile(argv[5], ident::ColumnMap::readFile(argv[6]), ro);
    s = ident::Problem::thrustStand(d, vehicle, po).solve();
  } else {
    const ident::FlightData d = ident::fromFlightLog(quad::readCsvFile(argv[5]), argv[5]);
    if (method == "equation-error") {
      s = ident::Problem::equationError({d}, vehicle, po, ident::EquationErrorOptions{}).solve();
    } else {
      s = ident::Problem::outputError({d}, vehicle, po, ident::OutputErrorOptions{}).solve();
    }
  }
  for (const ident::Estimate& e : s.report.estimates) {
    std::printf("estimate %s %a %a %d\n", e.name.c_str(), e.value, e.sigma, e.identifiable ? 1 : 0);
  }
  for (const ident::ChannelStats& c : s.report.channels) std::printf("rms %s %a\n", c.name.c_str(), c.rms);
  std::printf("correlation");
  for (Eigen::Index r = 0; r < s.report.correlation.rows(); ++r) {
    for (Eigen::Index c = 0; c < s.report.correlation.cols(); ++c) std::printf(" %a", s.report.correlation(r, c));
  }
  std::printf("\niterations %d\njson\n%s\n", s.report.iterations, s.report.json().c_str());
  return 0;
}

#ifdef LIEDYN_PY_HAVE_COMPARE
// compare <problems,...> <integrators,...> <steps,...> <tolerances,...> <long_steps>
// ("-" for an empty list), one thread, one repeat: "run <problem> <method>
// <step> <tolerance> <status> <error> <steps> <rhs> <exps>" and "slope
// <problem> <method> <slope> <points>" lines, "long <problem> <method>
// <max_energy_error> <final_group_error>" lines.
int compareMain(int argc, char** argv) {
  if (argc < 7) throw std::runtime_error("compare: too few arguments");
  auto list = [](const char* a) { return std::string(a) == "-" ? std::vector<std::string>{} : splitCommas(a); };
  auto numbers = [&](const char* a) {
    std::vector<double> v;
    for (const std::string& w : list(a)) v.push_back(std::strtod(w.c_str(), nullptr));
    return v;
  };
  compare::CompareOptions o;
  o.problems = list(argv[2]);
  o.integrators = list(argv[3]);
  o.steps = numbers(argv[4]);
  o.tolerances = numbers(argv[5]);
  o.long_steps = std::atoll(argv[6]);
  o.threads = 1;
  o.repeats = 1;
  const compare::CompareResults r = compare::runComparison(o);
  for (const compare::RunResult& x : r.runs) {
    std::printf("run %s %s %a %a %s %a %lld %lld %lld\n", x.problem.c_str(), x.method.c_str(), x.step, x.tolerance,
                x.status.c_str(), x.error, static_cast<long long>(x.steps), static_cast<long long>(x.rhs_evaluations),
                static_cast<long long>(x.exps));
  }
  for (const compare::SlopeResult& x : r.slopes) {
    std::printf("slope %s %s %a %d\n", x.problem.c_str(), x.method.c_str(), x.slope, x.points);
  }
  for (const compare::LongRunResult& x : r.long_runs) {
    std::printf("long %s %s %a %a\n", x.problem.c_str(), x.method.c_str(), x.max_energy_error, x.final_group_error);
  }
  return 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) {  // the file-based modes
    try {
      const std::string mode = argv[1];
      if (mode == "ident") return identMain(argc, argv);
#ifdef LIEDYN_PY_HAVE_COMPARE
      if (mode == "compare") return compareMain(argc, argv);
#endif
      throw std::runtime_error("unknown mode '" + mode + "'");
    } catch (const std::exception& e) {
      std::printf("error %s\n", e.what());
      return 1;
    }
  }
  std::string line;
  while (std::getline(std::cin, line)) {
    std::istringstream words(line);
    std::string op, word;
    words >> op;
    In in;
    while (words >> word) in.v.push_back(std::strtod(word.c_str(), nullptr));
    Out out;
    try {
      run(op, in, out);
      for (std::size_t i = 0; i < out.v.size(); ++i) std::printf(i ? " %a" : "%a", out.v[i]);
      std::printf("\n");
    } catch (const std::exception& e) {
      std::printf("error %s\n", e.what());
    }
  }
  return 0;
}
