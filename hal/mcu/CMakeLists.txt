# Bare-metal port for Cortex-M4F / M7, run under QEMU's MPS2 boards. Built only when the toolchain
# file (toolchain/cortex-m4f.cmake, toolchain/cortex-m7.cmake) sets WHEELLOAD_MCU_TARGET.
if(NOT WHEELLOAD_MCU_TARGET)
  return()
endif()
if(NOT CMAKE_CROSSCOMPILING OR NOT CMAKE_SYSTEM_PROCESSOR STREQUAL "arm")
  message(FATAL_ERROR "hal/mcu: WHEELLOAD_MCU_TARGET=${WHEELLOAD_MCU_TARGET} needs an arm-none-eabi "
    "toolchain file (toolchain/cortex-m4f.cmake or toolchain/cortex-m7.cmake)")
endif()

find_program(WHEELLOAD_ARM_SIZE arm-none-eabi-size REQUIRED)
find_program(WHEELLOAD_QEMU_SYSTEM_ARM qemu-system-arm)
if(NOT WHEELLOAD_QEMU_SYSTEM_ARM)
  message(WARNING "hal/mcu: qemu-system-arm not found; images build but no target tests run "
    "(toolchain/install-deps.sh installs it)")
endif()

# The port's services: semihosting console, formatting, SysTick timing, stack measurement and the
# CAN controller boundary with its loopback stand-in.
add_library(wheelload_hal_mcu STATIC
  semihost.cpp
  text.cpp
  cycle_counter.cpp
  stack_usage.cpp
  can_loopback.cpp)
add_library(wheelload::hal_mcu ALIAS wheelload_hal_mcu)
target_include_directories(wheelload_hal_mcu PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wheelload_hal_mcu PUBLIC wheelload::hal)
target_compile_features(wheelload_hal_mcu PUBLIC cxx_std_17)
wheelload_warnings(wheelload_hal_mcu)

# What every image must contain as objects, not archive members: the vector table (nothing refers
# to it by name), the heap guard (its definitions must come before newlib's), and the runtime
# stubs that replace newlib's allocating abort/assert paths.
add_library(wheelload_hal_mcu_runtime OBJECT
  startup_cortex_m.cpp
  heap_guard.cpp
  runtime_stubs.cpp)
target_link_libraries(wheelload_hal_mcu_runtime PRIVATE wheelload_hal_mcu)
wheelload_warnings(wheelload_hal_mcu_runtime)

# SysTick ticks per instruction under `-icount shift=0` for each board (see cycle_counter.hpp).
set(WHEELLOAD_QEMU_INSTRUCTIONS_PER_TICK_mps2-an386 40)
set(WHEELLOAD_QEMU_INSTRUCTIONS_PER_TICK_mps2-an500 40)

# wheelload_add_mcu_image(NAME <target> SOURCES <src>...
#                         [LIBRARIES <lib>...] [STACK_SIZE <bytes>] [TIMEOUT <s>]
#                         [EXPECT_OUTPUT <regex>] [EXPECT_EXIT_CODE <n>] [REJECT_OUTPUT <regex>]
#                         [NO_TEST] [EXCLUDE_FROM_ALL])
#
# Links <target>.elf from SOURCES with the startup file, mps2.ld and the heap guard, prints its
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
  set(hal_dir ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  set(script ${hal_dir}/mps2.ld)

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
      -P ${hal_dir}/cmake/run_qemu.cmake)
  math(EXPR ctest_timeout "${arg_TIMEOUT} + 10")
  set_tests_properties(target.${arg_NAME} PROPERTIES LABELS target TIMEOUT ${ctest_timeout})
endfunction()

wheelload_add_mcu_image(NAME hello_selftest SOURCES examples/hello_selftest.cpp
  LIBRARIES wheelload::eigen)
target_compile_definitions(hello_selftest PRIVATE
  $<$<CONFIG:Debug>:WHEELLOAD_UNOPTIMISED_BUILD>
  WHEELLOAD_QEMU_MACHINE_NAME="${WHEELLOAD_QEMU_MACHINE}"
  WHEELLOAD_EXPECTED_INSTRUCTIONS_PER_TICK=${WHEELLOAD_QEMU_INSTRUCTIONS_PER_TICK_${WHEELLOAD_QEMU_MACHINE}})

wheelload_add_mcu_image(NAME can_loopback_selftest SOURCES examples/can_loopback_selftest.cpp)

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

# The firmware application on the target: self-test images (recorded scenario slice against the
# host's double-precision results), the firmware image and their footprint reports.
add_subdirectory(selftest)
