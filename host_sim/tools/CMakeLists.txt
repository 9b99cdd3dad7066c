wheelload_tier_tests()  # cost labels: cmake/test_tiers.cmake
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
add_executable(wheelload-sim wheelload_sim.cpp)
target_link_libraries(wheelload-sim PRIVATE wheelload_vehicle wheelload_harness wheelload_baselines wheelload::app wheelload_hal_socketcan wheelload_scenario wheelload_road wheelload_host_cli CLI11::CLI11 fmt::fmt)
wheelload_warnings(wheelload-sim)
set_target_properties(wheelload-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# wheelload-dbc: the DBC and the docs' frame table, generated from the protocol table.
add_executable(wheelload-dbc wheelload_dbc.cpp)
if(TARGET wheelload::protocol)
  target_link_libraries(wheelload-dbc PRIVATE wheelload_host_io wheelload::protocol)
else()
  target_include_directories(wheelload-dbc PRIVATE ${PROJECT_SOURCE_DIR}/firmware/protocol/include)
endif()
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(wheelload-dbc PRIVATE wheelload_host_cli CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
wheelload_warnings(wheelload-dbc)
set_target_properties(wheelload-dbc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Rewrites the committed artefacts in the source tree (firmware/protocol/wheelload.dbc,
# docs/protocol-frames.md) after a change to the protocol table.
add_custom_target(protocol-artefacts
  COMMAND wheelload-dbc --dbc --out ${PROJECT_SOURCE_DIR}/firmware/protocol/wheelload.dbc
  COMMAND wheelload-dbc --markdown --out ${PROJECT_SOURCE_DIR}/docs/protocol-frames.md
  DEPENDS wheelload-dbc
  COMMENT "Regenerating firmware/protocol/wheelload.dbc and docs/protocol-frames.md"
  VERBATIM)

# wheelload-selftest-vectors: the recorded sensor frames and the host's double-precision load
# frames that the MCU self-test replays (tests/target/ecu_selftest.cpp). The header is
# committed, because the cross builds cannot run host tools; a test here keeps it current.
add_executable(wheelload-selftest-vectors make_selftest_vectors.cpp)
target_link_libraries(wheelload-selftest-vectors PRIVATE wheelload_harness wheelload::app wheelload_hal_memory
  wheelload_scenario CLI11::CLI11 fmt::fmt)
wheelload_warnings(wheelload-selftest-vectors)
set_target_properties(wheelload-selftest-vectors PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(WHEELLOAD_SELFTEST_VECTORS ${PROJECT_SOURCE_DIR}/tests/target/selftest_vectors.hpp)
add_custom_target(selftest-vectors
  COMMAND wheelload-selftest-vectors --out ${WHEELLOAD_SELFTEST_VECTORS}
  DEPENDS wheelload-selftest-vectors
  COMMENT "Regenerating tests/target/selftest_vectors.hpp"
  VERBATIM)
# Exact text comparison: a change in the plant, sensors, harness or firmware that moves one
# frame bit or one load shows up here, and the regenerated header is a reviewed diff. Not run
# in cross builds: another libm or FMA contraction may round a last bit differently.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME selftest_vectors_current
    COMMAND wheelload-selftest-vectors --check ${WHEELLOAD_SELFTEST_VECTORS})
  set_tests_properties(selftest_vectors_current PROPERTIES LABELS unit TIMEOUT 120)
endif()

# wheelload-replay: a candump -l log (bench, test drive, wheelload-sim --record) into the firmware
# application through the log backend, its answers out as a candump -l log (docs/replay.md).
find_package(nlohmann_json 3 REQUIRED)
add_executable(wheelload-replay wheelload_replay.cpp)
target_link_libraries(wheelload-replay PRIVATE wheelload_vehicle wheelload_ecu_cli wheelload_harness_setup wheelload_scoring wheelload::app
  wheelload_hal_candump_log
  wheelload_scenario CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
wheelload_warnings(wheelload-replay)
set_target_properties(wheelload-replay PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# wheelload-sim --record writes its log with the same backend.
target_link_libraries(wheelload-sim PRIVATE wheelload_hal_candump_log)

# The replay is a bench tool: it must not carry the plant simulator (issue: one knot of harness
# headers once linked it in). No symbol of wheelload::plant nor the harness's run() may be in it
# (the road model comes with the scenario library, which validates road files).
add_test(NAME replay_links_no_plant
  COMMAND sh -c "! nm -C \"$1\" | grep -E 'wheelload::plant::|wheelload::harness::run\\(' | head -3 | grep ." _ $<TARGET_FILE:wheelload-replay>)
set_tests_properties(replay_links_no_plant PROPERTIES LABELS replay TIMEOUT 60)

# wheelload-vehicle: checks vehicle description files, writes the MCU's calibration record
# (docs/vehicles.md). ports/mcu/reference_calibration.inc is its output for vehicles/reference.json.
add_executable(wheelload-vehicle wheelload_vehicle.cpp)
target_link_libraries(wheelload-vehicle PRIVATE wheelload_vehicle wheelload::app wheelload_host_cli wheelload_host_io
  CLI11::CLI11 fmt::fmt)
wheelload_warnings(wheelload-vehicle)
set_target_properties(wheelload-vehicle PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_custom_target(reference-calibration
  COMMAND wheelload-vehicle c-array vehicles/reference.json -o ports/mcu/reference_calibration.inc
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  DEPENDS wheelload-vehicle
  COMMENT "Regenerating ports/mcu/reference_calibration.inc from vehicles/reference.json"
  VERBATIM)

# wheelload-calibrate: sensor offsets and spring-rate scales fitted to standstill logs on a
# weighbridge, written into a vehicle file (docs/calibration.md).
add_executable(wheelload-calibrate wheelload_calibrate.cpp)
target_link_libraries(wheelload-calibrate PRIVATE wheelload_calibration wheelload_vehicle wheelload_host_cli
  CLI11::CLI11 fmt::fmt)
wheelload_warnings(wheelload-calibrate)
set_target_properties(wheelload-calibrate PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
