# The firmware alone on the Cortex-M boards: 1 kHz SysTick loop, no recorded data, no test code.
# It is what the footprint figures describe (scripts/footprint.sh after every build); it builds
# only, it never exits. Its behaviour is tested by tests/target's ecu_selftest images.
set(WHEELLOAD_FOOTPRINT_SCRIPT ${PROJECT_SOURCE_DIR}/scripts/footprint.sh)
# 16 KiB of stack: the pitch estimator's start-up design takes some 12 KiB of it once.
wheelload_add_mcu_image(NAME ecu_firmware SOURCES ecu_firmware.cpp calibration_section.cpp LIBRARIES wheelload::app NO_TEST STACK_SIZE 24576)
add_custom_command(TARGET ecu_firmware POST_BUILD
  COMMAND ${WHEELLOAD_FOOTPRINT_SCRIPT} $<TARGET_FILE:ecu_firmware>
  VERBATIM)
# The calibration record is in its own section (boards/mps2/mps2.ld).
add_test(NAME target.ecu_firmware_calibration_section
  COMMAND sh -c "${CMAKE_OBJDUMP} -h \"$1\" | grep -E '\\.wl_calibration' " _ $<TARGET_FILE:ecu_firmware>)
set_tests_properties(target.ecu_firmware_calibration_section PROPERTIES LABELS target TIMEOUT 60)
# No table text in the image (protocol/table_text.hpp: WHEELLOAD_TABLE_TEXTS=0 on every MCU
# build): a message name, a signal comment and a DTC name, looked for in the flash contents.
add_test(NAME target.ecu_firmware_no_table_texts
  COMMAND sh -c "${CMAKE_OBJCOPY} -O binary --only-section=.text \"$1\" \"$1.text\" && ! grep -a -q -e WL_SUSPENSION_A -e 'estimated tyre vertical load' -e RideHeightsMissing \"$1.text\"" _ $<TARGET_FILE:ecu_firmware>)
set_tests_properties(target.ecu_firmware_no_table_texts PROPERTIES LABELS target TIMEOUT 60)
