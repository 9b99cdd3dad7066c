# Tests on the MCU targets (label `target`, docs/targets.md), built by the Cortex-M cross builds
# (scripts/build-targets.sh) and run under qemu-system-arm on the build's board (boards/):
#   hello_selftest, can_loopback_selftest  the platform (hal/mcu): console, timing, stack, CAN
#   exit_code_probe, fault_probe, heap_probe_*  the port itself: a failing run fails ctest, a
#       fault is reported, heap use does not link
#   ecu_selftest(_double)  the firmware application against the host's recorded results
wheelload_tier_tests()  # cost labels: cmake/test_tiers.cmake
if(NOT WHEELLOAD_MCU_TARGET)
  return()
endif()

wheelload_add_mcu_image(NAME hello_selftest SOURCES hello_selftest.cpp
  LIBRARIES wheelload::eigen)
target_compile_definitions(hello_selftest PRIVATE
  $<$<CONFIG:Debug>:WHEELLOAD_UNOPTIMISED_BUILD>
  WHEELLOAD_QEMU_MACHINE_NAME="${WHEELLOAD_QEMU_MACHINE}"
  WHEELLOAD_EXPECTED_INSTRUCTIONS_PER_TICK=${WHEELLOAD_QEMU_INSTRUCTIONS_PER_TICK})

wheelload_add_mcu_image(NAME can_loopback_selftest SOURCES can_loopback_selftest.cpp)

# Probes of the port itself: a failing run must fail ctest, a fault must be reported, and heap
# use must not link.
wheelload_add_mcu_image(NAME exit_code_probe SOURCES probes/exit_code_probe.cpp
  EXPECT_EXIT_CODE 3 EXPECT_OUTPUT "selftest: FAIL" REJECT_OUTPUT "selftest: PASS")
wheelload_add_mcu_image(NAME fault_probe SOURCES probes/fault_probe.cpp
  EXPECT_EXIT_CODE 139 EXPECT_OUTPUT "fault: (HardFault|BusFault)" REJECT_OUTPUT "selftest: PASS")

foreach(probe heap_probe_malloc heap_probe_new)
  wheelload_add_mcu_image(NAME ${probe} SOURCES probes/${probe}.cpp NO_TEST EXCLUDE_FROM_ALL)
  add_test(NAME target.${probe}
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DTARGET=${probe}
      "-DEXPECT_OUTPUT=MCU images have no heap.*defined in discarded section .\\.wheelload_heap_is_disabled"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/expect_link_error.cmake)
  # It runs a build in this build tree; keep other tests (and their builds) out of its way.
  set_tests_properties(target.${probe} PROPERTIES LABELS target RUN_SERIAL TRUE TIMEOUT 300)
endforeach()

# The firmware application on the Cortex-M targets (docs/targets.md); the firmware image itself
# is ports/mcu:
#   ecu_selftest         EcuApp<float> replays selftest_vectors.hpp and compares its load frames
#                        with the host's double-precision ones (ctest target.ecu_selftest)
#   ecu_selftest_double  the same with EcuApp<double>, on cores with a double-precision FPU (M7)
# Each image prints its footprint after the build (scripts/footprint.sh).
#
# selftest_vectors.hpp is generated on the host (wheelload-selftest-vectors) and committed: this
# cross build cannot run host tools. The host build's ctest selftest_vectors_current keeps it
# current; regenerate with `cmake --build <host build> --target selftest-vectors`.

set(WHEELLOAD_FOOTPRINT_SCRIPT ${PROJECT_SOURCE_DIR}/scripts/footprint.sh)

function(wheelload_selftest_image name scalar source)
  # 24 KiB of stack (48 in double): the pitch estimator's start-up design (its Riccati
  # recursion over 27 states with the payload's) takes some 16 KiB of it once, at construction
  # (docs/targets.md); the ticks use under 2 KiB.
  if(scalar STREQUAL "double")
    set(stack 49152)
  else()
    set(stack 24576)
  endif()
  wheelload_add_mcu_image(NAME ${name} SOURCES ${source} LIBRARIES wheelload::app ${ARGN} TIMEOUT 120 STACK_SIZE ${stack})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    WHEELLOAD_SELFTEST_SCALAR=${scalar}
    WHEELLOAD_SELFTEST_SCALAR_NAME="${scalar}"
    WHEELLOAD_QEMU_MACHINE_NAME="${WHEELLOAD_QEMU_MACHINE}"
    WHEELLOAD_EXPECTED_INSTRUCTIONS_PER_TICK=${WHEELLOAD_QEMU_INSTRUCTIONS_PER_TICK})
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${WHEELLOAD_FOOTPRINT_SCRIPT} $<TARGET_FILE:${name}>
    VERBATIM)
endfunction()

wheelload_selftest_image(ecu_selftest float ecu_selftest.cpp)
if(WHEELLOAD_MCU_TARGET STREQUAL "m7")
  wheelload_selftest_image(ecu_selftest_double double ecu_selftest.cpp)
endif()

# The hal::CanBus contract (tests/contract/can_bus_contract.hpp, the same checks the host
# backends and SocketCAN run) on CanControllerBus and TxQueueCanBus over the loopback controller.
wheelload_add_mcu_image(NAME can_bus_contract_selftest SOURCES can_bus_contract_selftest.cpp)
target_include_directories(can_bus_contract_selftest PRIVATE ${PROJECT_SOURCE_DIR}/tests/contract)
