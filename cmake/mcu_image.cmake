# Building and running bare-metal images for the board of this build (boards/<board>/board.cmake
# sets WHEELLOAD_QEMU_MACHINE, WHEELLOAD_BOARD_LINKER_SCRIPT and the other board facts). Used by
# ports/mcu (the firmware image) and tests/target (the self-test and probe images).
set(WHEELLOAD_RUN_QEMU_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/run_qemu.cmake)

# wheelload_add_mcu_image(NAME <target> SOURCES <src>...
#                         [LIBRARIES <lib>...] [STACK_SIZE <bytes>] [TIMEOUT <s>]
#                         [EXPECT_OUTPUT <regex>] [EXPECT_EXIT_CODE <n>] [REJECT_OUTPUT <regex>]
#                         [NO_TEST] [EXCLUDE_FROM_ALL])
#
# Links <target>.elf from SOURCES with the startup file, the board's linker script and the heap guard, prints its
# size after every build, and registers the ctest `target.<target>` (label `target`) that boots it
# under qemu-system-arm -M ${WHEELLOAD_QEMU_MACHINE} and passes when QEMU exits with
# EXPECT_EXIT_CODE (default 0) and the console matches EXPECT_OUTPUT (default "selftest: PASS")
# and does not match REJECT_OUTPUT (default: a "selftest: FAIL", "fault:" or "abort:" line).
function(wheelload_add_mcu_image)
  cmake_parse_arguments(PARSE_ARGV 0 arg "NO_TEST;EXCLUDE_FROM_ALL"
    "NAME;STACK_SIZE;TIMEOUT;EXPECT_OUTPUT;EXPECT_EXIT_CODE;REJECT_OUTPUT" "SOURCES;LIBRARIES")
  if(NOT arg_NAME OR NOT arg_SOURCES)
    message(FATAL_ERROR "wheelload_add_mcu_image: NAME and SOURCES are required")
  endif()
  set(script ${WHEELLOAD_BOARD_LINKER_SCRIPT})

  if(arg_EXCLUDE_FROM_ALL)
    add_executable(${arg_NAME} EXCLUDE_FROM_ALL ${arg_SOURCES})
  else()
    add_executable(${arg_NAME} ${arg_SOURCES})
  endif()
  set_target_properties(${arg_NAME} PROPERTIES SUFFIX .elf LINK_DEPENDS ${script})
  target_link_libraries(${arg_NAME} PRIVATE wheelload_hal_mcu_runtime wheelload_hal_mcu
    ${arg_LIBRARIES})
  # rdimon.specs: newlib with semihosting (crt0 and syscalls that talk to the debugger or QEMU).
  target_link_options(${arg_NAME} PRIVATE
    -specs=rdimon.specs
    -T${script}
    -Wl,-Map=$<TARGET_FILE_DIR:${arg_NAME}>/${arg_NAME}.map
    -Wl,--print-memory-usage)
  if(arg_STACK_SIZE)
    target_link_options(${arg_NAME} PRIVATE -Wl,--defsym=WHEELLOAD_STACK_SIZE=${arg_STACK_SIZE})
  endif()
  wheelload_warnings(${arg_NAME})
  add_custom_command(TARGET ${arg_NAME} POST_BUILD
    COMMAND ${WHEELLOAD_ARM_SIZE} $<TARGET_FILE:${arg_NAME}>
    VERBATIM)

  if(arg_NO_TEST OR NOT WHEELLOAD_QEMU_SYSTEM_ARM)
    return()
  endif()
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 60)
  endif()
  if(NOT arg_EXPECT_OUTPUT)
    set(arg_EXPECT_OUTPUT "selftest: PASS")
  endif()
  if(NOT DEFINED arg_EXPECT_EXIT_CODE)
    set(arg_EXPECT_EXIT_CODE 0)
  endif()
  set(reject "")
  if(DEFINED arg_REJECT_OUTPUT)
    set(reject "-DREJECT_OUTPUT=${arg_REJECT_OUTPUT}")
  endif()
  add_test(NAME target.${arg_NAME}
    COMMAND ${CMAKE_COMMAND}
      -DQEMU=${WHEELLOAD_QEMU_SYSTEM_ARM}
      -DMACHINE=${WHEELLOAD_QEMU_MACHINE}
      -DELF=$<TARGET_FILE:${arg_NAME}>
      -DTIMEOUT=${arg_TIMEOUT}
      -DEXPECT_EXIT_CODE=${arg_EXPECT_EXIT_CODE}
      -DEXPECT_OUTPUT=${arg_EXPECT_OUTPUT}
      ${reject}
      -P ${WHEELLOAD_RUN_QEMU_SCRIPT})
  math(EXPR ctest_timeout "${arg_TIMEOUT} + 10")
  set_tests_properties(target.${arg_NAME} PROPERTIES LABELS target TIMEOUT ${ctest_timeout})
endfunction()
