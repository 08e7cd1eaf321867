find_package(benchmark REQUIRED)

add_executable(so3_bench so3_bench.cpp)
target_link_libraries(so3_bench PRIVATE liedyn::liedyn benchmark::benchmark liedyn_warnings)

find_package(Boost 1.74 REQUIRED)  # header-only: Boost.Odeint, the off-the-shelf peer
add_executable(integrators_bench integrators_bench.cpp)
target_link_libraries(integrators_bench PRIVATE liedyn::liedyn benchmark::benchmark Boost::headers
                                                liedyn_warnings)

# Identification, reading logs: 10^6 CSV rows through a column map, the ULog
# sample (docs/identification.md, "Reading logs").
set(LIEDYN_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Third-party flight data (shared/data/README.md) used by the reader tests")
add_executable(ident_bench ident_bench.cpp)
target_link_libraries(ident_bench PRIVATE liedyn::liedyn benchmark::benchmark liedyn_warnings)
target_compile_definitions(ident_bench PRIVATE LIEDYN_SHARED_DATA_DIR="${LIEDYN_SHARED_DATA_DIR}")

# Identification estimators (docs/performance.md, "Identification"): output
# error AutoDiff against NumericDiff, equation error on 1e5 samples, output
# error on 60 s.
add_executable(estimators_bench estimators_bench.cpp)
target_link_libraries(estimators_bench PRIVATE liedyn::liedyn benchmark::benchmark liedyn_warnings)
