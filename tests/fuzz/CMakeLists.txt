# libFuzzer targets (docs/robustness.md), label `fuzz`: built only with clang and
# -DWHEELLOAD_FUZZ=ON (scripts/run-fuzz-and-sanitizers.sh configures build-fuzz so).
#
# Each target compiles the project sources it fuzzes directly into its executable with
# -fsanitize=fuzzer,address,undefined, so that the code under test carries the coverage
# instrumentation and the sanitizers while the rest of the tree builds as usual. Per target:
#   fuzz_<name>_run          libFuzzer for WHEELLOAD_FUZZ_SECONDS on corpus/<name> (new inputs go to
#                            a scratch folder in the build tree; the committed corpus is not touched)
#   fuzz_<name>_regressions  every committed seed (corpus/<name>) and crash reproducer
#                            (regressions/<name>) run once, as a plain input
wheelload_tier_tests()  # cost labels: cmake/test_tiers.cmake
option(WHEELLOAD_FUZZ "Build the libFuzzer targets and their ctest tests (clang only)" OFF)
set(WHEELLOAD_FUZZ_SECONDS 25 CACHE STRING "How long each fuzz_<name>_run test fuzzes (seconds)")
if(NOT WHEELLOAD_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "tests/fuzz: WHEELLOAD_FUZZ=ON needs clang (CXX=clang++); the fuzz targets are not built")
  return()
endif()

find_package(nlohmann_json 3 REQUIRED)

set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O2)
set(src ${PROJECT_SOURCE_DIR})
set(fuzz_work ${CMAKE_BINARY_DIR}/fuzz-work)
set(fuzz_runner ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh)
add_custom_target(fuzz-targets)

# wheelload_add_fuzzer(NAME <name> SOURCES <project sources> LIBS <header-only targets> MAX_LEN <bytes>)
function(wheelload_add_fuzzer)
  cmake_parse_arguments(F "" "NAME;MAX_LEN" "SOURCES;LIBS;INCLUDES" ${ARGN})
  set(exe fuzz_${F_NAME})
  add_executable(${exe} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${F_NAME}.cpp ${F_SOURCES})
  target_compile_options(${exe} PRIVATE ${fuzz_flags})
  target_link_options(${exe} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_include_directories(${exe} PRIVATE ${F_INCLUDES})
  target_link_libraries(${exe} PRIVATE ${F_LIBS})
  add_dependencies(fuzz-targets ${exe})

  set(dict "")
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/dict/${F_NAME}.dict)
    set(dict ${CMAKE_CURRENT_SOURCE_DIR}/dict/${F_NAME}.dict)
  endif()
  add_test(NAME ${exe}_run
    COMMAND ${fuzz_runner} fuzz $<TARGET_FILE:${exe}> ${F_NAME} ${CMAKE_CURRENT_SOURCE_DIR} ${fuzz_work}/${F_NAME}
            ${WHEELLOAD_FUZZ_SECONDS} ${F_MAX_LEN} "${dict}")
  add_test(NAME ${exe}_regressions
    COMMAND ${fuzz_runner} replay $<TARGET_FILE:${exe}> ${F_NAME} ${CMAKE_CURRENT_SOURCE_DIR} ${fuzz_work}/${F_NAME}-replay
            0 ${F_MAX_LEN} "")
  math(EXPR run_timeout "${WHEELLOAD_FUZZ_SECONDS} + 90")
  set_tests_properties(${exe}_run PROPERTIES LABELS fuzz TIMEOUT ${run_timeout})
  set_tests_properties(${exe}_regressions PROPERTIES LABELS fuzz TIMEOUT 120)
endfunction()

# The CAN codec (header-only) and the host's decoder of the ECU's frames.
wheelload_add_fuzzer(NAME codec MAX_LEN 128
  SOURCES ${src}/host_sim/harness/src/bus_frames.cpp
  INCLUDES ${src}/host_sim/harness/include
  LIBS wheelload::protocol wheelload::observer wheelload::hal)

# One candump -l line, and a whole log through CandumpLogReader and ReplayCanBus.
wheelload_add_fuzzer(NAME candump MAX_LEN 1024
  SOURCES ${src}/hal/candump_log/candump_line.cpp ${src}/hal/candump_log/candump_log_reader.cpp
          ${src}/hal/candump_log/replay_can_bus.cpp
  INCLUDES ${src}/hal/candump_log/include ${src}/host_sim/common/include
  LIBS wheelload::hal)

# read_profile_csv (the road library).
set(road_sources ${src}/host_sim/road/src/road_profile.cpp ${src}/host_sim/road/src/iso8608_synthesis.cpp
    ${src}/host_sim/road/src/profile_csv.cpp ${src}/host_sim/road/src/band_psd.cpp)
wheelload_add_fuzzer(NAME road_csv MAX_LEN 4096
  SOURCES ${road_sources}
  INCLUDES ${src}/host_sim/road/include ${src}/host_sim/common/include)

# parse_scenario and the scenario.json round trip.
wheelload_add_fuzzer(NAME scenario MAX_LEN 4096
  SOURCES ${src}/host_sim/scenario/src/scenario.cpp ${road_sources}
  INCLUDES ${src}/host_sim/scenario/include ${src}/host_sim/road/include ${src}/host_sim/common/include
  LIBS nlohmann_json::nlohmann_json)

# The truck's sensor nodes (harness/sensor_nodes.hpp) that drive the application targets; they
# need only the harness's light types (harness/types.hpp) and the protocol.
set(harness_sensor_sources ${src}/host_sim/harness/src/bus_frames.cpp ${src}/host_sim/harness/src/sensor_nodes.cpp)
# (sensor_nodes.hpp takes the profile inputs, bus_profile_inputs.hpp, which names scenario types:
# their headers only, nothing of the scenario library is linked)
set(harness_sensor_includes ${src}/host_sim/harness/include ${src}/host_sim/common/include
    ${src}/host_sim/scenario/include ${src}/host_sim/road/include)

# The firmware application (EcuApp<float>, header-only) over the in-memory bus.
wheelload_add_fuzzer(NAME app MAX_LEN 4096
  SOURCES ${src}/hal/memory/memory_can_bus.cpp ${harness_sensor_sources}
  INCLUDES ${src}/hal/memory/include ${harness_sensor_includes}
  LIBS wheelload::app)

# The firmware application built with an arbitrary EcuConfig, fed a healthy truck's traffic.
wheelload_add_fuzzer(NAME config MAX_LEN 128
  SOURCES ${src}/hal/memory/memory_can_bus.cpp ${harness_sensor_sources}
  INCLUDES ${src}/hal/memory/include ${harness_sensor_includes}
  LIBS wheelload::app)
