find_package(benchmark REQUIRED)

add_executable(so3_bench so3_bench.cpp)
target_link_libraries(so3_bench PRIVATE liedyn::liedyn benchmark::benchmark liedyn_warnings)
