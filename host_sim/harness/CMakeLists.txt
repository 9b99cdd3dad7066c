# The host harness in three libraries, so that each tool links only what it uses:
#   wheelload_scoring         the shared types, the scorer, summary.json, truth.csv and the
#                             ECU-answer decoding (no plant, no scenario, no firmware app)
#   wheelload_harness_setup   scenario -> the firmware's configuration and the convergence bands
#   wheelload_harness         the plant run and the estimators it drives (wheelload-sim, tests)
# wheelload-replay links the first two: it never links the plant simulator (test
# replay_links_no_plant).
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(wheelload_scoring STATIC src/scorer.cpp src/summary_json.cpp src/truth_csv.cpp src/bus_frames.cpp)
target_include_directories(wheelload_scoring PUBLIC include)
target_link_libraries(wheelload_scoring PUBLIC wheelload::observer wheelload::protocol wheelload::hal wheelload::host_io
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
wheelload_warnings(wheelload_scoring)

add_library(wheelload_harness_setup STATIC src/setup.cpp src/bus_profile_inputs.cpp)
target_link_libraries(wheelload_harness_setup PUBLIC wheelload_scoring wheelload_scenario wheelload::app PRIVATE fmt::fmt)
wheelload_warnings(wheelload_harness_setup)

add_library(wheelload_harness STATIC src/simulation.cpp src/bus_estimator.cpp src/record_bus.cpp src/sensor_nodes.cpp src/steer_drive.cpp
  src/truck_sensors.cpp)
target_link_libraries(wheelload_harness PUBLIC wheelload_harness_setup wheelload_scoring wheelload_scenario wheelload_plant
  wheelload::observer wheelload::app wheelload::host_common
  PRIVATE wheelload_road wheelload_hal_memory fmt::fmt nlohmann_json::nlohmann_json)
wheelload_warnings(wheelload_harness)
