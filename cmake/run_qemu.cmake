# Runs one MCU image under qemu-system-arm and checks both its exit code and its console output.
# ctest's PASS_REGULAR_EXPRESSION alone would ignore the exit code, and an exit code alone would
# pass an image that never printed its verdict.
#
#   cmake -DQEMU=<qemu-system-arm> -DMACHINE=<board> -DELF=<image> [-DTIMEOUT=<s>]
#         [-DEXPECT_EXIT_CODE=0] [-DEXPECT_OUTPUT=<regex>] [-DREJECT_OUTPUT=<regex>]
#         -P run_qemu.cmake
foreach(required QEMU MACHINE ELF)
  if(NOT DEFINED ${required})
    message(FATAL_ERROR "run_qemu.cmake: -D${required}=... is required")
  endif()
endforeach()
if(NOT DEFINED TIMEOUT)
  set(TIMEOUT 60)
endif()
if(NOT DEFINED EXPECT_EXIT_CODE)
  set(EXPECT_EXIT_CODE 0)
endif()
if(NOT DEFINED EXPECT_OUTPUT)
  set(EXPECT_OUTPUT "selftest: PASS")
endif()
if(NOT DEFINED REJECT_OUTPUT)
  set(REJECT_OUTPUT "selftest: FAIL|^fault: |\nfault: |^abort: |\nabort: ")
endif()

# -icount shift=0: one instruction per virtual nanosecond, so SysTick counts instructions and
# runs repeat exactly. QEMU 7.2 writes semihosting output to its stderr and, with -nographic,
# the board's first UART to stdout: both are captured and checked.
set(command ${QEMU} -M ${MACHINE} -nographic
  -semihosting-config enable=on,target=native -icount shift=0 -kernel ${ELF})
string(REPLACE ";" " " shown "${command}")
message("run_qemu: ${shown}")
execute_process(COMMAND ${command}
  TIMEOUT ${TIMEOUT}
  INPUT_FILE /dev/null
  RESULT_VARIABLE result
  OUTPUT_VARIABLE output
  ERROR_VARIABLE output)
message("${output}")

set(problems "")
if(NOT "${result}" STREQUAL "${EXPECT_EXIT_CODE}")
  string(APPEND problems "exit code '${result}', expected ${EXPECT_EXIT_CODE}; ")
endif()
if(NOT output MATCHES "${EXPECT_OUTPUT}")
  string(APPEND problems "output does not match '${EXPECT_OUTPUT}'; ")
endif()
if(NOT REJECT_OUTPUT STREQUAL "" AND output MATCHES "${REJECT_OUTPUT}")
  string(APPEND problems "output matches the rejected pattern '${REJECT_OUTPUT}'; ")
endif()
if(problems)
  message(FATAL_ERROR "run_qemu: ${problems}")
endif()
message("run_qemu: exit code ${result} and output as expected")
