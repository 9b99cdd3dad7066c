# Baseline estimators the sliding-mode observer is compared with (docs/results.md): the direct
# eq. 5 estimate and an EKF on the same model. Host only; they implement harness::Estimator, so
# they depend on the harness and never the other way round.
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
add_library(wheelload_baselines STATIC src/ekf.cpp src/estimators.cpp)
target_include_directories(wheelload_baselines PUBLIC include)
target_link_libraries(wheelload_baselines PUBLIC wheelload_harness wheelload_scenario wheelload::observer)
wheelload_warnings(wheelload_baselines)

add_executable(wheelload-ekf-sweep tools/ekf_sweep.cpp)
target_link_libraries(wheelload-ekf-sweep PRIVATE wheelload_baselines CLI11::CLI11 fmt::fmt)
wheelload_warnings(wheelload-ekf-sweep)
set_target_properties(wheelload-ekf-sweep PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
