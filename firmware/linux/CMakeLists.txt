# The Linux port of the firmware: wheelload-ecu on a SocketCAN interface. Host Linux builds only.
if(NOT WHEELLOAD_HOST OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()
find_package(CLI11 REQUIRED)
add_executable(wheelload-ecu ecu_main.cpp)
target_link_libraries(wheelload-ecu PRIVATE wheelload::app wheelload_hal_socketcan CLI11::CLI11)
wheelload_warnings(wheelload-ecu)
set_target_properties(wheelload-ecu PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
