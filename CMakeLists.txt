cmake_minimum_required(VERSION 3.25)
project(liedyn VERSION 0.1.0 DESCRIPTION "Lie-group integration of rigid bodies and quadcopters"
        LANGUAGES CXX)

# Options default to ON only when liedyn is the top-level project.
set(_liedyn_top ${PROJECT_IS_TOP_LEVEL})
option(LIEDYN_BUILD_TESTS "Build the tests" ${_liedyn_top})
option(LIEDYN_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ${_liedyn_top})
option(LIEDYN_BUILD_EXAMPLES "Build the examples" ${_liedyn_top})
option(LIEDYN_SANITIZE "Build tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(_liedyn_top AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
include(LiedynWarnings)

# Debian packages only (scripts/install-deps.sh); nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Ceres: the Jet instantiations of the Lie core (src/lie/) and the variational
# integrator's Jets. The Lie headers themselves need Eigen alone
# (core/scalar.hpp: LIEDYN_NO_CERES, LIEDYN_HAS_CERES_JET).
find_package(Ceres 2.1 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)  # private: parameter files (src/quad/params_io.cpp)
# Boost (header-only) only for the opt-in Boost.Odeint baseline, liedyn::odeint.
find_package(Boost 1.74 CONFIG QUIET)

configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/liedyn/version.hpp @ONLY)

# Targets (each one's sources in its own block; the whole is liedyn::liedyn):
#   liedyn::lie        Lie groups; PUBLIC Eigen, Ceres (for the Jet instantiations)
#   liedyn::integrate  header-only integrators and test problems; depends on lie
#   liedyn::quad       quadcopter models and control; depends on integrate, lie;
#                      nlohmann_json private
#   liedyn::liedyn     INTERFACE: all of the above
#   liedyn::odeint     INTERFACE, opt-in: the Boost.Odeint baseline header, Boost::headers
#                      (only when Boost was found; component "odeint" of the package)
function(liedyn_library_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:liedyn_warnings>
                                          $<BUILD_INTERFACE:liedyn_sanitizers>)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# ---- liedyn::lie
add_library(liedyn_lie
  src/lie/so3.cpp
  src/lie/se3.cpp
)
add_library(liedyn::lie ALIAS liedyn_lie)
liedyn_library_defaults(liedyn_lie)
target_include_directories(liedyn_lie PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(liedyn_lie PUBLIC Eigen3::Eigen Ceres::ceres)
set_target_properties(liedyn_lie PROPERTIES EXPORT_NAME lie OUTPUT_NAME liedyn_lie)

# ---- liedyn::integrate (header-only today)
add_library(liedyn_integrate INTERFACE)
add_library(liedyn::integrate ALIAS liedyn_integrate)
target_link_libraries(liedyn_integrate INTERFACE liedyn_lie)
set_target_properties(liedyn_integrate PROPERTIES EXPORT_NAME integrate)

# ---- liedyn::quad
add_library(liedyn_quad
  src/quad/params.cpp
  src/quad/mixer.cpp
  src/quad/linearization.cpp
  src/quad/riccati.cpp
  src/quad/controllers.cpp
  src/quad/scenarios.cpp
  src/quad/simulator.cpp
  src/quad/flight_log.cpp
  src/quad/atomic_file.cpp
  src/quad/open_loop.cpp
  src/quad/params_io.cpp
  src/quad/sensors.cpp
  src/quad/scenario_registry.cpp
)
add_library(liedyn::quad ALIAS liedyn_quad)
liedyn_library_defaults(liedyn_quad)
target_link_libraries(liedyn_quad PUBLIC liedyn_integrate liedyn_lie
                                  PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
set_target_properties(liedyn_quad PROPERTIES EXPORT_NAME quad OUTPUT_NAME liedyn_quad)

# ---- liedyn::liedyn (the whole library; what tests, benchmarks and examples link)
# Third-party flight data (data/third_party/README.md, each folder with its
# licence), used by the identification tests, benchmarks and examples. It is
# part of the repository so that a clean clone tests the same files.
set(LIEDYN_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/data/third_party" CACHE PATH
    "Third-party flight data used by the identification tests and benchmarks")

# Identification (docs/identification.md): log readers, column maps and the
# Ceres estimators of k1, k2 and kappa.
add_library(liedyn_ident
  src/ident/flight_data.cpp
  # Reading logs (docs/identification.md, "Reading logs"): ULog, CSV, column maps.
  src/ident/ulog.cpp
  src/ident/csv_table.cpp
  src/ident/column_map.cpp
  src/ident/frames.cpp
  src/ident/actuator_map.cpp
  src/ident/preprocess.cpp
  src/ident/flight_data_set.cpp
  # estimators (docs/identification.md, "Estimators")
  src/ident/core.cpp
  src/ident/report.cpp
  src/ident/equation_error.cpp
  src/ident/thrust_stand.cpp
  src/ident/output_error.cpp  # the one TU with ceres::Jet through the integrators
)
add_library(liedyn::ident ALIAS liedyn_ident)
liedyn_library_defaults(liedyn_ident)
target_link_libraries(liedyn_ident PUBLIC liedyn_quad liedyn_integrate liedyn_lie
                                   PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
set_target_properties(liedyn_ident PROPERTIES EXPORT_NAME ident OUTPUT_NAME liedyn_ident)
# Output error (identification): the same inlining limits as src/design/defect.cpp
# below, for the same reason (GCC 12 left the Jet arithmetic of the window
# integrations out of line; docs/performance.md, "Identification").
set_source_files_properties(src/ident/output_error.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<CXX_COMPILER_ID:GNU>:--param=max-inline-insns-single=1000;--param=max-inline-insns-auto=200;--param=inline-unit-growth=200;--param=large-function-growth=400>")

add_library(liedyn INTERFACE)
add_library(liedyn::liedyn ALIAS liedyn)
target_link_libraries(liedyn INTERFACE liedyn_lie liedyn_integrate liedyn_quad liedyn_ident)
set_target_properties(liedyn PROPERTIES EXPORT_NAME liedyn)

# ---- liedyn::ensemble (issue 11, docs/performance.md "Ensembles"): independent
# simulations on every core with oneTBB (libtbb-dev), which stays private to
# src/ensemble/ensemble.cpp. Not part of liedyn::liedyn and not installed yet:
# link liedyn::ensemble explicitly.
find_package(TBB REQUIRED)
add_library(liedyn_ensemble
  src/ensemble/ensemble.cpp
)
add_library(liedyn::ensemble ALIAS liedyn_ensemble)
liedyn_library_defaults(liedyn_ensemble)
target_link_libraries(liedyn_ensemble PUBLIC liedyn_lie PRIVATE TBB::tbb)
set_target_properties(liedyn_ensemble PROPERTIES EXPORT_NAME ensemble OUTPUT_NAME liedyn_ensemble)

# ---- liedyn::odeint (opt-in, needs Boost)
if(Boost_FOUND)
  add_library(liedyn_odeint INTERFACE)
  add_library(liedyn::odeint ALIAS liedyn_odeint)
  target_link_libraries(liedyn_odeint INTERFACE liedyn_integrate Boost::headers)
  set_target_properties(liedyn_odeint PROPERTIES EXPORT_NAME odeint)
endif()

# ---- install and package config: find_package(liedyn [COMPONENTS odeint])
install(TARGETS liedyn_lie liedyn_integrate liedyn_quad liedyn_ident liedyn EXPORT liedynTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/liedyn DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/liedyn/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/liedyn)
set(_liedyn_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/liedyn)
install(EXPORT liedynTargets NAMESPACE liedyn:: DESTINATION ${_liedyn_cmake_dir})
if(TARGET liedyn_odeint)
  # A separate export set, loaded by the package config only when the odeint
  # component is requested (then Boost is looked for): users without Boost
  # can still find_package(liedyn).
  install(TARGETS liedyn_odeint EXPORT liedynOdeintTargets)
  install(EXPORT liedynOdeintTargets NAMESPACE liedyn:: DESTINATION ${_liedyn_cmake_dir})
endif()
configure_package_config_file(cmake/liedynConfig.cmake.in
  ${PROJECT_BINARY_DIR}/liedynConfig.cmake INSTALL_DESTINATION ${_liedyn_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/liedynConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/liedynConfig.cmake
              ${PROJECT_BINARY_DIR}/liedynConfigVersion.cmake
        DESTINATION ${_liedyn_cmake_dir})

# The `liedyn` command (src/cli/, docs/cli.md): CLI11 from Debian (libcli11-dev).
option(LIEDYN_BUILD_CLI "Build the liedyn command" ${_liedyn_top})
if(LIEDYN_BUILD_CLI)
  find_package(CLI11 2.1 CONFIG REQUIRED)

  # ---- liedyn::compare (issue 9): the comparison harness (include/liedyn/compare/,
  # src/compare/) and flights by scenario and integrator name. Every method of
  # the registry, so Boost (Odeint); oneTBB runs independent runs in parallel.
  # Not installed (not in the export set): the command and the bindings use it in-tree.
  find_package(TBB REQUIRED)
  find_package(Boost 1.74 CONFIG REQUIRED)
  add_library(liedyn_compare
    src/compare/harness.cpp
    src/compare/report.cpp
    src/compare/problem_rigid_body.cpp
    src/compare/problem_heavy_top.cpp
    src/compare/problem_quadcopter.cpp
    src/compare/flight.cpp
  )
  add_library(liedyn::compare ALIAS liedyn_compare)
  liedyn_library_defaults(liedyn_compare)
  target_link_libraries(liedyn_compare PUBLIC liedyn liedyn_odeint
                                       PRIVATE TBB::tbb $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
  # What the report states: the commit (git describe at configure time), the
  # compiler and the flags of this build.
  execute_process(COMMAND git describe --always --dirty --tags
                  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE _liedyn_git_describe
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT _liedyn_git_describe)
    set(_liedyn_git_describe "unknown (not a git checkout)")
  endif()
  string(TOUPPER "${CMAKE_BUILD_TYPE}" _liedyn_bt)
  set_source_files_properties(src/compare/harness.cpp PROPERTIES COMPILE_DEFINITIONS
    "LIEDYN_GIT_DESCRIBE=\"${_liedyn_git_describe}\";LIEDYN_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";LIEDYN_CXX_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\";LIEDYN_CXX_FLAGS=\"${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_liedyn_bt}}\"")
  # The plots: Debian's python3 (it has matplotlib; the pyenv python3 first
  # on the PATH may not), checked at run time (docs/cli.md).
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter)
  set(LIEDYN_PLOT_PYTHON "${Python3_EXECUTABLE}")

  add_executable(liedyn_cli
    src/cli/main.cpp
    src/cli/list.cpp
    src/cli/simulate.cpp
    src/cli/compare.cpp
    src/cli/identify.cpp
  )
  liedyn_library_defaults(liedyn_cli)
  target_link_libraries(liedyn_cli PRIVATE liedyn CLI11::CLI11 liedyn_compare
                                           $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
  # where `liedyn compare` finds its plot script and interpreter: the source
  # tree's script, else the installed copy (share/liedyn/plot_compare.py)
  target_compile_definitions(liedyn_cli PRIVATE
    LIEDYN_PLOT_PYTHON="${LIEDYN_PLOT_PYTHON}"
    LIEDYN_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_compare.py"
    LIEDYN_PLOT_SCRIPT_INSTALLED="${CMAKE_INSTALL_FULL_DATADIR}/liedyn/plot_compare.py")
  install(FILES scripts/plot_compare.py DESTINATION ${CMAKE_INSTALL_DATADIR}/liedyn)
  if(TARGET liedyn_odeint)
    target_link_libraries(liedyn_cli PRIVATE liedyn_odeint)
  endif()
  # `liedyn simulate --seeds/--vehicles` (issue 11): its flights through liedyn::runEnsemble
  target_link_libraries(liedyn_cli PRIVATE liedyn_ensemble)
  set_target_properties(liedyn_cli PROPERTIES OUTPUT_NAME liedyn)
  install(TARGETS liedyn_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# ---- liedyn::design (open-loop design by multiple shooting, docs/open-loop-design.md):
# rotor-speed schedules as data (JSON), flying them with any integrator, and
# the Ceres design problem. The Jet instantiations are in src/design/defect.cpp only.
add_library(liedyn_design
  src/design/schedule.cpp
  src/design/fly.cpp
  src/design/design.cpp
  src/design/defect.cpp
)
add_library(liedyn::design ALIAS liedyn_design)
liedyn_library_defaults(liedyn_design)
target_link_libraries(liedyn_design PUBLIC liedyn_quad liedyn_integrate liedyn_lie
                                    PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
set_target_properties(liedyn_design PROPERTIES EXPORT_NAME design OUTPUT_NAME liedyn_design)
# GCC 12 left the Jet arithmetic of the design's integrations (src/design/defect.cpp) out
# of line (Eigen's fixed-size partial-vector kernels as calls; measured with
# the former 20-partial Jet: a third of the AutoDiff design time, 1.55x
# faster with these limits); kept for the 14-partial one (docs/performance.md,
# "Open-loop design", gives the present times and compile cost).
set_source_files_properties(src/design/defect.cpp PROPERTIES COMPILE_OPTIONS
  "$<$<CXX_COMPILER_ID:GNU>:--param=max-inline-insns-single=1000;--param=max-inline-insns-auto=200;--param=inline-unit-growth=200;--param=large-function-growth=400>")
target_link_libraries(liedyn INTERFACE liedyn_design)
install(TARGETS liedyn_design EXPORT liedynTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
if(LIEDYN_BUILD_CLI)
  target_sources(liedyn_cli PRIVATE src/cli/design.cpp)
  target_link_libraries(liedyn_cli PRIVATE nlohmann_json::nlohmann_json)
endif()

if(LIEDYN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- Python bindings (python/, docs/python.md): option LIEDYN_BUILD_PYTHON,
# ON when Python 3 with NumPy and pybind11 are found (python/CMakeLists.txt).
add_subdirectory(python)
if(LIEDYN_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(LIEDYN_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
