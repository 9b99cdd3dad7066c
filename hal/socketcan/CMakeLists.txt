# SocketCAN backend for the Linux port and bench tests. Linux host builds only; the Linux headers
# stay in this folder's .cpp files (its public headers need the standard library only).
if(NOT WHEELLOAD_HOST OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()
add_library(wheelload_hal_socketcan STATIC socketcan_bus.cpp monotonic_clock.cpp)
add_library(wheelload::hal_socketcan ALIAS wheelload_hal_socketcan)
target_include_directories(wheelload_hal_socketcan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wheelload_hal_socketcan PUBLIC wheelload::hal)
target_compile_features(wheelload_hal_socketcan PUBLIC cxx_std_17)
wheelload_warnings(wheelload_hal_socketcan)

# Self-check against a real interface (run it in tests/vcan/run-in-vm.sh on machines without
# CAN): wheelload-socketcan-check vcan0
add_executable(wheelload-socketcan-check tools/can_echo_check.cpp)
target_link_libraries(wheelload-socketcan-check PRIVATE wheelload_hal_socketcan)
# It runs the shared CanBus contract first (a header-only, freestanding check suite).
target_include_directories(wheelload-socketcan-check PRIVATE ${PROJECT_SOURCE_DIR}/tests/contract)
wheelload_warnings(wheelload-socketcan-check)
set_target_properties(wheelload-socketcan-check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# Frames between an interface and candump logs through SocketCanBus and the log backend, for the
# VM tests that compare them with can-utils (tests/vcan/fd_round_trip.sh).
if(TARGET wheelload_hal_candump_log)
  add_executable(wheelload-can-io tools/can_io.cpp)
  target_link_libraries(wheelload-can-io PRIVATE wheelload_hal_socketcan wheelload_hal_candump_log)
  wheelload_warnings(wheelload-can-io)
  set_target_properties(wheelload-can-io PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
