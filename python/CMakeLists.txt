# python/ — the `liedyn` Python package (docs/python.md): a pure-Python
# package directory (liedyn/*.py) around the compiled extension liedyn._liedyn
# (pybind11, NumPy).
#
# Which interpreter. On the project's machines the `python3` first on the PATH
# can be a separate interpreter (pyenv) that does not see Debian's packages
# (python3-numpy, python3-pytest, python3-dask, ...). Unless Python3_EXECUTABLE
# is given, /usr/bin/python3 is preferred when it exists and imports NumPy;
# otherwise CMake's FindPython3 searches as usual. pybind11 is pointed at the
# same interpreter (PYBIND11_FINDPYTHON), so the extension's ABI tag is that
# interpreter's.

if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  execute_process(COMMAND /usr/bin/python3 -c "import numpy"
                  RESULT_VARIABLE _liedyn_debian_numpy OUTPUT_QUIET ERROR_QUIET)
  if(_liedyn_debian_numpy EQUAL 0)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
        "The Python interpreter the bindings are built and tested for (docs/python.md)")
  endif()
endif()

find_package(Python3 3.8 COMPONENTS Interpreter Development.Module QUIET)
set(_liedyn_python_found OFF)
if(Python3_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(pybind11_FOUND)
    execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy"
                    RESULT_VARIABLE _liedyn_numpy OUTPUT_QUIET ERROR_QUIET)
    if(_liedyn_numpy EQUAL 0)
      set(_liedyn_python_found ON)
    endif()
  endif()
endif()
# Off under the sanitizers: an instrumented extension cannot be loaded by an
# uninstrumented interpreter without LD_PRELOAD tricks.
if(LIEDYN_SANITIZE)
  set(_liedyn_python_found OFF)
endif()
option(LIEDYN_BUILD_PYTHON "Build the Python bindings (needs Python 3, NumPy, pybind11)"
       ${_liedyn_python_found})
if(NOT LIEDYN_BUILD_PYTHON)
  return()
endif()
if(NOT _liedyn_python_found AND NOT LIEDYN_SANITIZE)
  message(FATAL_ERROR "LIEDYN_BUILD_PYTHON is ON but Python 3 with NumPy and pybind11 were not "
                      "found (Python3_EXECUTABLE = '${Python3_EXECUTABLE}')")
endif()
message(STATUS "liedyn Python bindings for ${Python3_EXECUTABLE} (Python ${Python3_VERSION})")

# The registry (integrate/registry.hpp) includes the Boost.Odeint peers.
find_package(Boost 1.74 REQUIRED)

# Several translation units keep each compile small (memory and time on two
# cores): the groups, their vectorised forms, the integrators on the built-in
# problems and on Python systems, the quadcopter's data and its flights.
# NO_EXTRAS: no -flto. pybind11 would add it in Release, which moves the
# whole optimisation of every unit into one link step (one process, all the
# memory at once): the opposite of splitting the units.
pybind11_add_module(_liedyn NO_EXTRAS
  src/module.cpp
  src/lie.cpp
  src/lie_many.cpp
  src/integrate.cpp
  src/integrate_python.cpp
  src/quad.cpp
  src/quad_simulate.cpp
  src/ident.cpp
)
target_link_libraries(_liedyn PRIVATE liedyn::liedyn Boost::headers liedyn_warnings)
# The comparison harness and flights by scenario name (liedyn_compare, built
# with the command: LIEDYN_BUILD_CLI); without it liedyn.compare is absent.
if(TARGET liedyn_compare)
  target_sources(_liedyn PRIVATE src/compare.cpp)
  target_link_libraries(_liedyn PRIVATE liedyn_compare)
  target_compile_definitions(_liedyn PRIVATE LIEDYN_PY_HAVE_COMPARE=1)
endif()

# Systems written in Python: every evaluation is a Python call, so the
# methods' loops need no -O3 there; -O1 compiles that unit several times
# faster in a fraction of the memory (integrate_python.cpp says why the
# results are the same doubles).
# Pure glue at -O1 as well: the scalar group bindings (lie.cpp: each call is
# dominated by pybind11's dispatch) and the identification (ident.cpp), whose
# work runs inside the -O3 library liedyn_ident. Measured CPU seconds of
# GCC 12 (docs/python.md, "Build cost"): lie 26.0 -> 19.0, ident 26.7 -> 17.5.
# Not quad.cpp (26.3 -> 15.3 s): its log-to-arrays conversion is part of the
# measured 10 s flight (target 1.1x), and the flight benchmark was too noisy
# on the loaded machine to show that -O1 costs nothing there (runs gave 1.0x
# to 2.3x either way); not compare.cpp (21.4 -> 20.0: no gain).
# The results are the same doubles (x86-64 without -march has no FMA to
# contract; test_bitwise.py checks the groups to the bit). The measured
# loops stay at -O3: lie_many.cpp, integrate.cpp, quad_simulate.cpp.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/integrate_python.cpp src/lie.cpp src/ident.cpp
                              PROPERTIES COMPILE_OPTIONS "-O1")
endif()
# GCC 12's -Wnull-dereference fires on pybind11's and libstdc++'s inline code
# once inlined into these units (pybind11/detail/class.h clear_patients'
# vector move: a false positive in system headers). Source-file options come
# after liedyn_warnings' on the command line, so this is where it can be
# turned off; the rest of liedyn_warnings stays on.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_property(SOURCE src/integrate_python.cpp src/lie.cpp src/quad.cpp src/quad_simulate.cpp src/ident.cpp
                        src/compare.cpp APPEND PROPERTY
               COMPILE_OPTIONS -Wno-null-dereference)
endif()
target_compile_features(_liedyn PRIVATE cxx_std_20)

# The package in the build tree: <build>/python/liedyn/{__init__.py, ..., _liedyn*.so},
# so that PYTHONPATH=<build>/python imports it.
set(LIEDYN_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/liedyn)
set_target_properties(_liedyn PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${LIEDYN_PYTHON_PACKAGE_DIR})
set(_liedyn_py_sources
  liedyn/__init__.py
  liedyn/ensemble.py
  liedyn/quad.py
  liedyn/ident.py
  liedyn/compare.py
)
set(_liedyn_py_copies)
foreach(_f IN LISTS _liedyn_py_sources)
  add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/${_f}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different
                             ${CMAKE_CURRENT_SOURCE_DIR}/${_f} ${CMAKE_CURRENT_BINARY_DIR}/${_f}
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${_f})
  list(APPEND _liedyn_py_copies ${CMAKE_CURRENT_BINARY_DIR}/${_f})
endforeach()
add_custom_target(liedyn_python_package ALL DEPENDS ${_liedyn_py_copies})
add_dependencies(_liedyn liedyn_python_package)

# Install: <prefix>/lib/python3.X/site-packages/liedyn (the layout a venv or
# `pip install --prefix` uses; put that directory on PYTHONPATH). Component
# "python", so `cmake --install <build> --component python` installs it alone.
set(LIEDYN_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where the liedyn Python package is installed, relative to the prefix")
install(TARGETS _liedyn LIBRARY DESTINATION ${LIEDYN_PYTHON_INSTALL_DIR}/liedyn COMPONENT python)
install(FILES ${_liedyn_py_sources} DESTINATION ${LIEDYN_PYTHON_INSTALL_DIR}/liedyn COMPONENT python)

if(LIEDYN_BUILD_TESTS)
  # Reference values computed by the C++ library itself, outside the
  # bindings: reads operations with hexadecimal-float inputs on stdin and
  # prints the results as hexadecimal floats (tests/test_bitwise.py).
  add_executable(liedyn_py_reference tests/cpp_reference.cpp)
  target_link_libraries(liedyn_py_reference PRIVATE liedyn::liedyn Boost::headers liedyn_warnings)
  # Every registry method on the two built-in problems (withMethod, as
  # integrate.cpp): -O1 compiles it in a fraction of -O3's time, and the
  # doubles are the same (no FMA contraction on x86-64 without -march, no
  # reassociation without -ffast-math); test_bitwise.py checks that they are.
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    set_source_files_properties(tests/cpp_reference.cpp PROPERTIES COMPILE_OPTIONS "-O1")
  endif()
  if(TARGET liedyn_compare)
    target_link_libraries(liedyn_py_reference PRIVATE liedyn_compare)
    target_compile_definitions(liedyn_py_reference PRIVATE LIEDYN_PY_HAVE_COMPARE=1)
  endif()

  add_test(NAME python_tests
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};LIEDYN_PY_REFERENCE=$<TARGET_FILE:liedyn_py_reference>"
    TIMEOUT 300)

  # The notebook-sized walk of docs/python.md (work-precision plot, identification) as a script.
  if(TARGET liedyn_compare)
    add_test(NAME python_example_walk
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/examples/notebook_walk.py
                     ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python_example_walk PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};MPLBACKEND=Agg" TIMEOUT 300)
    # the Dask example on a local 2-worker cluster, 8 flights (~4 s)
    add_test(NAME python_example_ensemble_cluster
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/examples/ensemble_cluster.py local 8)
    set_tests_properties(python_example_ensemble_cluster PROPERTIES
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" TIMEOUT 300)
  endif()

  # Install the package into a prefix inside the build tree and import it
  # from there (the extension links liedyn statically: nothing else to install).
  set(_liedyn_py_prefix ${CMAKE_CURRENT_BINARY_DIR}/install-test)
  add_test(NAME python_install
           COMMAND ${CMAKE_COMMAND}
                   -DBUILD_DIR=${PROJECT_BINARY_DIR} -DPREFIX=${_liedyn_py_prefix}
                   -DPYTHON=${Python3_EXECUTABLE}
                   -DSITE=${_liedyn_py_prefix}/${LIEDYN_PYTHON_INSTALL_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/tests/install_test.cmake)
endif()
