# liedyn_warnings: strict warnings for liedyn's own code (library, tests,
# benchmarks, examples). Linked privately, never put on global flags, so a
# project that consumes liedyn keeps its own warning settings.
add_library(liedyn_warnings INTERFACE)
target_compile_options(liedyn_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion
    -Wimplicit-fallthrough -Werror>)

# liedyn_test_options: what test binaries add on top (sanitizers on request).
add_library(liedyn_test_options INTERFACE)
target_link_libraries(liedyn_test_options INTERFACE liedyn_warnings)
if(LIEDYN_SANITIZE)
  target_compile_options(liedyn_test_options INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(liedyn_test_options INTERFACE -fsanitize=address,undefined)
endif()
