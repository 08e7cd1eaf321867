// python/src/integrate.cpp — the integrator registry (integrate/registry.hpp)
// and the built-in reference problems (problems/rigid_body.hpp): the free
// rigid body and the heavy top, integrated with the loop in C++ and the GIL
// released.
#include "integrate_common.hpp"
#include "liedyn/problems/rigid_body.hpp"

namespace liedyn::python {
namespace {

using problems::FreeRigidBody;
using problems::HeavyTop;
using Vec3 = Eigen::Vector3d;

py::dict infoDict(const MethodInfo& info) {
  py::dict d;
  d["name"] = std::string(info.name);
  d["order"] = info.order;
  d["kind"] = toString(info.kind);
  d["adaptive"] = info.adaptive;
  d["symplectic"] = info.symplectic;
  d["needs"] = std::string(info.needs);
  d["description"] = std::string(info.description);
  return d;
}

/// The initial state (R0, Pi0) of the SO3 problems.
State<SO3d, 3> so3State(const SO3d& R0, const py::handle& Pi0) {
  return {R0, toMatrix<3, 1>(Pi0, "integrate: Pi0")};
}

template <typename Sys>
py::dict integrateProblem(const Sys& sys, const std::string& method, const SO3d& R0, const py::handle& Pi0,
                          const py::handle& times_obj, double h, double atol, double rtol, double max_step,
                          long long max_steps) {
  const std::vector<double> times = toTimes(times_obj, "integrate: times");
  const MethodOptions options = methodOptions(atol, rtol, max_step, max_steps);
  return gridResult(runOnGrid(sys, method, options, so3State(R0, Pi0), times, h, /*release=*/true), times);
}

}  // namespace

void initIntegrate(py::module_& m) {
  m.def(
      "integrators",
      [] {
        py::list out;
        for (const MethodInfo& info : kMethods) out.append(infoDict(info));
        return out;
      },
      "The integrator registry: a list of dicts with name, order (global), kind\n"
      "('Lie group', 'variational', 'baseline', 'peer'), adaptive, symplectic, needs\n"
      "('any', 'mechanical', 'SO3') and description, in the order of `liedyn list integrators`.");
  m.def("method_info", [](const std::string& name) { return infoDict(methodInfo(name)); }, py::arg("name"),
        "The registry entry of one method; ValueError listing the names for an unknown one.");

  py::class_<FreeRigidBody<>>(m, "FreeRigidBody",
                              "Torque-free rigid body in Lie-Poisson form (problems/rigid_body.hpp):\n"
                              "state (R_EB, Pi_B), Pi_B = J omega_B; dR/dt = R hat(J^-1 Pi), dPi/dt = Pi x omega.")
      .def(py::init([](const py::handle& J) { return FreeRigidBody<>(toMatrix<3, 1>(J, "FreeRigidBody: J")); }),
           py::arg("principal_inertia"), "From the principal moments (Jxx, Jyy, Jzz) [kg m^2].")
      .def("energy", [](const FreeRigidBody<>& b, const py::handle& Pi) { return b.energy(toMatrix<3, 1>(Pi, "energy: Pi")); },
           py::arg("Pi"), "Kinetic energy Pi . J^-1 Pi / 2.")
      .def("casimir", [](const FreeRigidBody<>& b, const py::handle& Pi) { return b.casimir(toMatrix<3, 1>(Pi, "casimir: Pi")); },
           py::arg("Pi"), "|Pi|, conserved.")
      .def_static("reference", &problems::referenceFreeBody,
                  "The test case J = diag(2, 1, 2/3) (with reference_state()).")
      .def_static("reference_state",
                  [] {
                    const auto y = problems::referenceFreeBodyState();
                    return py::make_tuple(y.X, Vec3(y.x));
                  },
                  "(R0, Pi0) = (I, (cos 1.1, 0, sin 1.1)).")
      .def_static("dzhanibekov", &problems::dzhanibekovBody, "J = diag(1, 2, 3): the intermediate-axis instability.")
      .def_static("dzhanibekov_state",
                  [] {
                    const auto y = problems::dzhanibekovState();
                    return py::make_tuple(y.X, Vec3(y.x));
                  },
                  "(R0, Pi0) = (I, (1e-3, 2, 1e-3)).");

  py::class_<HeavyTop<>>(m, "HeavyTop",
                         "Heavy top with a fixed point (problems/rigid_body.hpp): state (R_EB, Pi_B),\n"
                         "torque m g (R^T e3) x chi.")
      .def(py::init([](const py::handle& J, double mass, const py::handle& chi, double gravity) {
             return HeavyTop<>(toMatrix<3, 1>(J, "HeavyTop: J"), mass, toMatrix<3, 1>(chi, "HeavyTop: chi"), gravity);
           }),
           py::arg("principal_inertia"), py::arg("mass"), py::arg("chi"), py::arg("gravity") = 9.81,
           "From the principal moments, the mass, the centre of mass chi_B from the fixed point, |g|.")
      .def("energy",
           [](const HeavyTop<>& b, const SO3d& R, const py::handle& Pi) { return b.energy(R, toMatrix<3, 1>(Pi, "energy: Pi")); },
           py::arg("R"), py::arg("Pi"), "Kinetic plus potential energy.")
      .def("casimir",
           [](const HeavyTop<>& b, const SO3d& R, const py::handle& Pi) { return b.casimir(R, toMatrix<3, 1>(Pi, "casimir: Pi")); },
           py::arg("R"), py::arg("Pi"), "Pi . (R^T e3), the vertical angular momentum.")
      .def_static("reference", &problems::referenceHeavyTop,
                  "J = diag(1, 1, 0.4), m = 1, chi = 0.5 e3, g = 9.81 (with reference_state()).")
      .def_static("reference_state",
                  [] {
                    const auto y = problems::referenceHeavyTopState();
                    return py::make_tuple(y.X, Vec3(y.x));
                  },
                  "(R0, Pi0) = (exp(0.3 e1), (0, 0.5, 3)).");

  const std::string doc = std::string(
                              "integrate(system, method, X0, x0, times, h, ...): a built-in problem\n"
                              "(FreeRigidBody, HeavyTop) from X0 = R0 (an SO3, R_EB) and x0 = Pi0 (3,)\n"
                              "(Pi_B = J omega_B), the loop in C++ with the GIL released.\n") +
                          kIntegrateArgsDoc;
  m.def("integrate", &integrateProblem<FreeRigidBody<>>, py::arg("system"), py::arg("method"), py::arg("X0"),
        py::arg("x0"), py::arg("times"), py::arg("h"), py::arg("atol") = 1e-9, py::arg("rtol") = 1e-9,
        py::arg("max_step") = 0.0, py::arg("max_steps") = 10'000'000LL, doc.c_str());
  m.def("integrate", &integrateProblem<HeavyTop<>>, py::arg("system"), py::arg("method"), py::arg("X0"),
        py::arg("x0"), py::arg("times"), py::arg("h"), py::arg("atol") = 1e-9, py::arg("rtol") = 1e-9,
        py::arg("max_step") = 0.0, py::arg("max_steps") = 10'000'000LL);
}

}  // namespace liedyn::python
