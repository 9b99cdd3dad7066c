find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_library(wheelload_harness STATIC src/simulation.cpp src/scorer.cpp src/bus_frames.cpp src/bus_estimator.cpp src/record_bus.cpp
  src/sensor_nodes.cpp)
target_include_directories(wheelload_harness PUBLIC include)
target_link_libraries(wheelload_harness PUBLIC wheelload_scenario wheelload_plant wheelload::observer wheelload::app
  wheelload::host_common
  PRIVATE wheelload_road wheelload_hal_memory fmt::fmt nlohmann_json::nlohmann_json)
wheelload_warnings(wheelload_harness)
