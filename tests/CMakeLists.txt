# Cross builds (toolchain/aarch64-linux-gnu.cmake) cannot link Debian's x86-64 GoogleTest
# libraries: they compile its sources (libgtest-dev ships them in /usr/src/googletest).
wheelload_tier_tests()  # cost labels: cmake/test_tiers.cmake
if(CMAKE_CROSSCOMPILING)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
else()
  find_package(GTest REQUIRED)
endif()
include(GoogleTest)

# One unit-test executable per file tests/unit/test_<name>.cpp, linked against what it needs.
# Each test file declares its dependencies in the table below.
set(WHEELLOAD_TEST_LIBS_road wheelload_road)
set(WHEELLOAD_TEST_LIBS_model wheelload::observer)
set(WHEELLOAD_TEST_LIBS_observer wheelload_plant)
set(WHEELLOAD_TEST_LIBS_plant wheelload_plant wheelload_harness)
set(WHEELLOAD_TEST_LIBS_truck_plant wheelload_plant)
set(WHEELLOAD_TEST_LIBS_yaw_plane wheelload_plant)
set(WHEELLOAD_TEST_LIBS_steer_drives wheelload_harness wheelload_plant wheelload_scenario)
set(WHEELLOAD_TEST_LIBS_truck_payload wheelload_plant wheelload_harness wheelload_scenario)
# the generated model with pitch; the truck plant only for the cross-check
set(WHEELLOAD_TEST_LIBS_pitch_model wheelload::observer wheelload_plant)
set(WHEELLOAD_TEST_LIBS_scenario wheelload_scenario)
set(WHEELLOAD_TEST_LIBS_cli wheelload_host_cli)
set(WHEELLOAD_TEST_LIBS_bus_frames wheelload_harness)
set(WHEELLOAD_TEST_LIBS_sensor_nodes wheelload_harness)
set(WHEELLOAD_TEST_LIBS_truck_sensors wheelload_harness)
set(WHEELLOAD_TEST_LIBS_hal_memory wheelload_hal_memory)
set(WHEELLOAD_TEST_LIBS_hal_candump wheelload_hal_candump_log)
set(WHEELLOAD_TEST_LIBS_protocol wheelload::protocol)
set(WHEELLOAD_TEST_LIBS_app wheelload::app wheelload_hal_memory wheelload_harness)
set(WHEELLOAD_TEST_LIBS_faults wheelload::app wheelload_hal_memory wheelload_harness)
set(WHEELLOAD_TEST_LIBS_diagnostics wheelload::app wheelload_hal_memory wheelload_harness)
set(WHEELLOAD_TEST_LIBS_scorer wheelload_harness)
set(WHEELLOAD_TEST_LIBS_ecu_parts wheelload::app)
set(WHEELLOAD_TEST_LIBS_output_profiles wheelload::app)
set(WHEELLOAD_TEST_LIBS_rollover wheelload::app wheelload_hal_memory wheelload_harness)
set(WHEELLOAD_TEST_LIBS_pitch_estimator wheelload::app wheelload_hal_memory wheelload_harness)
set(WHEELLOAD_TEST_LIBS_pitch_multirate wheelload::app)
set(WHEELLOAD_TEST_LIBS_payload wheelload::app wheelload_hal_memory wheelload_harness)
set(WHEELLOAD_TEST_LIBS_vehicle_file wheelload_vehicle wheelload::app wheelload_plant)

# The sanitizer build (scripts/run-fuzz-and-sanitizers.sh) leaves out the unit tests of the host's
# physics models (plants, road, generated model, scorer, the payload accuracy runs): they take no
# external input beyond validated scenarios, their code still runs instrumented under the
# command-line tests (wheelload-sim drives the plants), and building and running them with ASan
# was most of that stage's half hour. The firmware, the HAL, the parsers and the harness's frame
# code keep every test under the sanitizers.
set(WHEELLOAD_SANITIZE_SKIPS plant truck_plant yaw_plane steer_drives truck_payload model pitch_model road scorer payload)

# A build that runs only some unit tests names them here (their short names, test_<name>.cpp):
# scripts/build-aarch64.sh keeps the cross build to the tests of what runs on the ECU. Empty: all.
set(WHEELLOAD_UNIT_TESTS_ONLY "" CACHE STRING "Build only these unit tests (short names; empty: all)")
file(GLOB WHEELLOAD_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp)
foreach(short ${WHEELLOAD_UNIT_TESTS_ONLY})
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_${short}.cpp)
    message(FATAL_ERROR "WHEELLOAD_UNIT_TESTS_ONLY: no tests/unit/test_${short}.cpp")
  endif()
endforeach()
foreach(src ${WHEELLOAD_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "^test_" "" short ${name})
  if(WHEELLOAD_SANITIZE AND short IN_LIST WHEELLOAD_SANITIZE_SKIPS)
    continue()
  endif()
  if(WHEELLOAD_UNIT_TESTS_ONLY AND NOT short IN_LIST WHEELLOAD_UNIT_TESTS_ONLY)
    continue()
  endif()
  set(libs ${WHEELLOAD_TEST_LIBS_${short}})
  set(ok TRUE)
  foreach(lib ${libs})
    if(NOT TARGET ${lib})
      set(ok FALSE)
    endif()
  endforeach()
  if(NOT ok)
    message(STATUS "tests: skipping ${name} (a library it needs is not built)")
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${libs} GTest::gtest_main)
  wheelload_warnings(${name})
  # test_faults runs the plant for every fault (about 0.6 s a test): slow; the rest are fast.
  if(name STREQUAL "test_faults" OR name STREQUAL "test_pitch_estimator" OR name STREQUAL "test_payload")
    wheelload_gtest_labels(labels slow)
  else()
    wheelload_gtest_labels(labels fast)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS "${labels}" DISCOVERY_TIMEOUT 60)
endforeach()
# test_vehicle_file reads vehicles/*.json from the source tree.
if(TARGET test_vehicle_file)
  target_compile_definitions(test_vehicle_file PRIVATE WHEELLOAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
# test_diagnostics checks docs/diagnostics.md's DTC table against the code.
if(TARGET test_diagnostics)
  target_compile_definitions(test_diagnostics PRIVATE WHEELLOAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# The truck plant's physics tests must catch a broken sign and a broken parameter: the same
# tests built against each mutant of the plant (host_sim/plant/CMakeLists.txt) must fail.
if(TARGET wheelload_truck_plant_mutant1 AND TARGET test_truck_plant AND NOT WHEELLOAD_SANITIZE)
  foreach(m 1 2)
    add_executable(test_truck_plant_mutant${m} ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_truck_plant.cpp)
    target_link_libraries(test_truck_plant_mutant${m} PRIVATE wheelload_truck_plant_mutant${m} GTest::gtest_main)
    add_test(NAME truck_plant_physics_catches_mutant${m}
             COMMAND test_truck_plant_mutant${m} --gtest_filter=*Balance*:*Braking*:*Turn*)
    wheelload_gtest_labels(labels fast)
    set_tests_properties(truck_plant_physics_catches_mutant${m} PROPERTIES WILL_FAIL TRUE LABELS "${labels}")
  endforeach()
endif()

# The generated model with pitch is what scripts/derive/derive_pitch_model.py derives now (SymPy,
# Debian python3-sympy, installed by scripts/lib/deps.sh): it regenerates the header in memory
# and compares it byte for byte with the committed one (docs/model.md section 13). A missing
# SymPy fails the test with the package to install, never skips it.
set(WHEELLOAD_DEBIAN_PYTHON /usr/bin/python3 CACHE FILEPATH "Debian's python3, which has python3-canmatrix")
# (Python only: nothing for the sanitizers to watch.)
if(NOT WHEELLOAD_SANITIZE)
  add_test(NAME pitch_model_generated_current
    COMMAND sh -c "\"$0\" -c 'import sympy' 2>/dev/null || { echo 'pitch_model_generated_current: SymPy is missing: install the Debian package python3-sympy (scripts/lib/deps.sh)'; exit 1; }; exec \"$0\" \"$1\" --check"
            ${WHEELLOAD_DEBIAN_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/derive/derive_pitch_model.py)
  # About 45 s of SymPy: slow.
  set_tests_properties(pitch_model_generated_current PROPERTIES LABELS "unit;slow" TIMEOUT 300)
endif()

# tests/target is built by the MCU cross builds only (top-level CMakeLists.txt).
foreach(extra layering cli vcan protocol accuracy replay fuzz contract)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${extra}/CMakeLists.txt)
    add_subdirectory(${extra})
  endif()
endforeach()
