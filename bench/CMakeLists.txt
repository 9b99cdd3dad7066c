# wheelload-bench: Google Benchmark figures for the observer, the model, the firmware tick, the
# baselines and the plant simulator. scripts/run-benchmarks.sh runs it and writes the
# benchmarks block of docs/results.md.
# Debian's libbenchmark is a host library: a cross build has no benchmark to link.
wheelload_tier_tests()  # cost labels: cmake/test_tiers.cmake
if(CMAKE_CROSSCOMPILING)
  message(STATUS "bench: wheelload-bench is not built in cross builds")
  return()
endif()
find_package(benchmark REQUIRED)
string(TOUPPER "${CMAKE_BUILD_TYPE}" wheelload_bench_type)
add_executable(wheelload-bench wheelload_bench.cpp)
target_link_libraries(wheelload-bench PRIVATE wheelload_baselines wheelload_harness wheelload_plant wheelload_road
  wheelload_scenario wheelload::app wheelload_hal_memory wheelload_host_cli benchmark::benchmark)
target_compile_definitions(wheelload-bench PRIVATE WHEELLOAD_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  WHEELLOAD_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${wheelload_bench_type}}")
wheelload_warnings(wheelload-bench)
set_target_properties(wheelload-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# A smoke run of the firmware-tick benchmark (a fraction of a second): in the sanitizer pass
# (scripts/run-fuzz-and-sanitizers.sh runs label `cli` under ASan + UBSan) it catches the bench
# reading past its arrays, which a normal build would not show. No figure is checked here:
# figures belong in docs/results.md, from scripts/run-benchmarks.sh.
add_test(NAME bench_smoke
  COMMAND wheelload-bench --benchmark_filter=EcuTick --benchmark_min_time=0.01)
add_test(NAME bench_version COMMAND wheelload-bench --version)
set_tests_properties(bench_version PROPERTIES PASS_REGULAR_EXPRESSION "^wheelload-bench [0-9]+\\.[0-9]+\\.[0-9]+ \\(")
set_tests_properties(bench_smoke bench_version PROPERTIES LABELS cli TIMEOUT 120)
