# The firmware application on the Cortex-M targets (docs/targets.md):
#   ecu_selftest         EcuApp<float> replays selftest_vectors.hpp and compares its load frames
#                        with the host's double-precision ones (ctest target.ecu_selftest)
#   ecu_selftest_double  the same with EcuApp<double>, on cores with a double-precision FPU (M7)
#   ecu_firmware         the firmware alone (1 kHz SysTick loop, no recorded data, no test code):
#                        what the footprint figures describe; builds only, it never exits
# Each image prints its footprint after the build (scripts/footprint.sh).
#
# selftest_vectors.hpp is generated on the host (wheelload-selftest-vectors) and committed: this
# cross build cannot run host tools. The host build's ctest selftest_vectors_current keeps it
# current; regenerate with `cmake --build <host build> --target selftest-vectors`.

set(WHEELLOAD_FOOTPRINT_SCRIPT ${PROJECT_SOURCE_DIR}/scripts/footprint.sh)

function(wheelload_selftest_image name scalar source)
  wheelload_add_mcu_image(NAME ${name} SOURCES ${source} LIBRARIES wheelload::app ${ARGN} TIMEOUT 120)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    WHEELLOAD_SELFTEST_SCALAR=${scalar}
    WHEELLOAD_SELFTEST_SCALAR_NAME="${scalar}"
    WHEELLOAD_QEMU_MACHINE_NAME="${WHEELLOAD_QEMU_MACHINE}"
    WHEELLOAD_EXPECTED_INSTRUCTIONS_PER_TICK=${WHEELLOAD_QEMU_INSTRUCTIONS_PER_TICK_${WHEELLOAD_QEMU_MACHINE}})
  add_custom_command(TARGET ${name} POST_BUILD
    COMMAND ${WHEELLOAD_FOOTPRINT_SCRIPT} $<TARGET_FILE:${name}>
    VERBATIM)
endfunction()

wheelload_selftest_image(ecu_selftest float ecu_selftest.cpp)
if(WHEELLOAD_MCU_TARGET STREQUAL "m7")
  wheelload_selftest_image(ecu_selftest_double double ecu_selftest.cpp)
endif()

wheelload_add_mcu_image(NAME ecu_firmware SOURCES ecu_firmware.cpp LIBRARIES wheelload::app NO_TEST)
target_include_directories(ecu_firmware PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_custom_command(TARGET ecu_firmware POST_BUILD
  COMMAND ${WHEELLOAD_FOOTPRINT_SCRIPT} $<TARGET_FILE:ecu_firmware>
  VERBATIM)
