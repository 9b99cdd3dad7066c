# The hal::CanBus contract (can_bus_contract.hpp) run against the host backends: the memory bus
# and the candump writer + replay pair (label fast). SocketCAN runs it in the VM
# (tests/vcan: vcan_socketcan_contract), the MCU controller boundary on the target
# (tests/target: can_bus_contract_selftest).
wheelload_tier_tests()  # cost labels: cmake/test_tiers.cmake
if(NOT TARGET wheelload_hal_memory OR NOT TARGET wheelload_hal_candump_log)
  return()
endif()
add_executable(test_can_bus_contract test_can_bus_contract.cpp)
target_include_directories(test_can_bus_contract PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_can_bus_contract PRIVATE wheelload_hal_memory wheelload_hal_candump_log
  GTest::gtest_main)
wheelload_warnings(test_can_bus_contract)
wheelload_gtest_labels(labels fast)
gtest_discover_tests(test_can_bus_contract TEST_PREFIX "contract." PROPERTIES LABELS "${labels}"
  DISCOVERY_TIMEOUT 60)
