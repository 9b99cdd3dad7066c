# The Linux port of the firmware: wheelload-ecu on a SocketCAN interface. Host Linux builds only.
if(NOT WHEELLOAD_HOST OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()
find_package(CLI11 REQUIRED)
add_executable(wheelload-ecu ecu_main.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(wheelload-ecu PRIVATE wheelload::app wheelload_vehicle wheelload_hal_socketcan wheelload_ecu_cli wheelload_host_io CLI11::CLI11
  nlohmann_json::nlohmann_json)
wheelload_warnings(wheelload-ecu)
set_target_properties(wheelload-ecu PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
