find_package(benchmark REQUIRED)

add_executable(so3_bench so3_bench.cpp)
target_link_libraries(so3_bench PRIVATE liedyn::liedyn benchmark::benchmark liedyn_warnings)

find_package(Boost 1.74 REQUIRED)  # header-only: Boost.Odeint, the off-the-shelf peer
add_executable(integrators_bench integrators_bench.cpp)
target_link_libraries(integrators_bench PRIVATE liedyn::liedyn benchmark::benchmark Boost::headers
                                                liedyn_warnings)

# Ensembles (issue 11): 1000 quadcopter flights on 1 thread and on 2.
add_executable(ensemble_bench ensemble_bench.cpp)
target_link_libraries(ensemble_bench PRIVATE liedyn::liedyn liedyn::ensemble benchmark::benchmark liedyn_warnings)
