# bench: rfulab's performance bench (docs/performance.md). A library the CLI's `rfulab bench` calls, a
# stand-alone driver, and Google Benchmark micro-benchmarks when libbenchmark-dev is installed.
add_library(bench
  src/bench.cc
  src/measure.cc
  src/workloads.cc
)
target_include_directories(bench PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(bench PUBLIC rfu dataset simgen PRIVATE fmt::fmt rfulab_warnings)
target_compile_definitions(bench PRIVATE RFULAB_BENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

# The bench without the CLI: rfulab_bench [--out DIR] [--repeats N] [--quick] [--no-memory].
add_executable(rfulab_bench src/main.cc)
target_link_libraries(rfulab_bench PRIVATE bench rfulab_warnings)

find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(rfulab_micro micro/filters_micro.cc micro/simgen_micro.cc)
  target_link_libraries(rfulab_micro PRIVATE rfu dataset simgen benchmark::benchmark_main rfulab_warnings)
else()
  message(STATUS "Google Benchmark (libbenchmark-dev) not found: bench/micro is not built")
endif()
