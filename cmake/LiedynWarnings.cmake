# liedyn_warnings: strict warnings for liedyn's own code (library, tests,
# benchmarks, examples). Linked privately, never put on global flags, so a
# project that consumes liedyn keeps its own warning settings. Both GCC and
# Clang must stay clean: scripts/test.sh builds with each (presets ci, clang).
# The two differ: Clang's -Wdouble-promotion also flags double to long double
# (write LD(x)) and the float macros INFINITY and NAN (use numeric_limits).
add_library(liedyn_warnings INTERFACE)
target_compile_options(liedyn_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion
    -Wimplicit-fallthrough -Werror>)

# liedyn_sanitizers: ASan + UBSan when LIEDYN_SANITIZE is ON, empty otherwise.
# Linked by the test binaries and, privately, by the library itself: Eigen
# switches its aligned allocator when __SANITIZE_ADDRESS__ is defined, so an
# instrumented test and an uninstrumented library would allocate and free one
# matrix with different allocators (an ODR violation ASan reports as a bad free).
# float-cast-overflow is named on its own: GCC's -fsanitize=undefined leaves it
# out, so a double too large for the integer it is converted to (an index or
# a step count from a NaN or huge time) would pass unreported.
add_library(liedyn_sanitizers INTERFACE)
if(LIEDYN_SANITIZE)
  target_compile_options(liedyn_sanitizers INTERFACE
    -fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  target_link_options(liedyn_sanitizers INTERFACE -fsanitize=address,undefined,float-cast-overflow)
endif()

# liedyn_test_options: what test binaries add on top.
add_library(liedyn_test_options INTERFACE)
target_link_libraries(liedyn_test_options INTERFACE liedyn_warnings liedyn_sanitizers)

# liedyn_check_options: tests and examples at -O1 (LIEDYN_CHECKS_AT_O1, on in
# the CI presets). They check results, not speed: the library, the Python
# module and the benchmarks keep the build type's -O3, and the figures come
# from those. The results are the same doubles (no -ffast-math, and x86-64
# without -march has no FMA to contract). It saves about 15 % of the tests'
# and examples' compile time (their cost is parsing and template
# instantiation, not optimisation: docs/performance.md, "CI time").
option(LIEDYN_CHECKS_AT_O1 "Compile tests and examples at -O1 (they check results, not speed)" OFF)
add_library(liedyn_check_options INTERFACE)
if(LIEDYN_CHECKS_AT_O1 AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(liedyn_check_options INTERFACE -O1)
endif()
target_link_libraries(liedyn_test_options INTERFACE liedyn_check_options)
