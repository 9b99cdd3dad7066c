# SocketCAN tests in a QEMU guest (see README.md in this folder).
#
# The host kernel may have no CAN support; these tests boot Debian's kernel under QEMU (TCG)
# with vcan0/vcan1 and run host binaries there through tests/vcan/run-in-vm.sh. They need the
# Debian packages installed by tests/vcan/install-deps.sh and, on the first run, apt access to
# download linux-image-<ver>-amd64 (cached in WHEELLOAD_VM_CACHE_DIR).
#
# ctest -L vcan runs them all.
wheelload_tier_tests()  # cost labels: cmake/test_tiers.cmake

option(WHEELLOAD_VCAN_TESTS "Register the SocketCAN tests that run in a QEMU guest (label vcan)" ON)
# $WHEELLOAD_VM_CACHE at configure time (e.g. a folder kept between CI runs) overrides the default.
if(DEFINED ENV{WHEELLOAD_VM_CACHE} AND NOT "$ENV{WHEELLOAD_VM_CACHE}" STREQUAL "")
  set(vm_cache_default "$ENV{WHEELLOAD_VM_CACHE}")
else()
  set(vm_cache_default "${CMAKE_BINARY_DIR}/vm-cache")
endif()
set(WHEELLOAD_VM_CACHE_DIR "${vm_cache_default}" CACHE PATH
  "Cache of the vcan test VM's kernel and initramfs")
set(WHEELLOAD_VM_TIMEOUT 600 CACHE STRING
  "Default time limit (s) of one vcan test VM run; ctest's TIMEOUT is this plus 300")
set(WHEELLOAD_VM_RUNNER "${CMAKE_CURRENT_SOURCE_DIR}/run-in-vm.sh" CACHE INTERNAL
  "Runs a command in the vcan test VM")

# wheelload_add_vcan_test(NAME <name> COMMAND <cmd> [<arg>...]
#                         [WORKING_DIRECTORY <dir>] [OUT <dir>] [TIMEOUT <seconds>]
#                         [LABELS <label>...] [ENV <NAME=VALUE>...] [CLASSIC_CAN]
#                         [PROPERTIES <prop> <value>...])
#
# Registers a ctest test (label "vcan") that runs COMMAND inside the vcan test VM. By default
# the build folder is both the working directory and the writable folder (OUT), so project
# binaries are found at their build paths and files the command writes there are visible on
# the host afterwards; WHEELLOAD_VM_OUT holds the writable folder inside the guest.
# One COMMAND word is a shell command line; several words are run as an argv (generator
# expressions such as $<TARGET_FILE:tgt> work). TIMEOUT (default WHEELLOAD_VM_TIMEOUT) limits
# the VM run; ctest's TIMEOUT is set 300 s above it to leave room for the first kernel download.
function(wheelload_add_vcan_test)
  cmake_parse_arguments(PARSE_ARGV 0 ARG "CLASSIC_CAN" "NAME;WORKING_DIRECTORY;OUT;TIMEOUT"
    "COMMAND;LABELS;ENV;PROPERTIES")
  if(NOT ARG_NAME OR NOT ARG_COMMAND)
    message(FATAL_ERROR "wheelload_add_vcan_test: NAME and COMMAND are required")
  endif()
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "wheelload_add_vcan_test(${ARG_NAME}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT WHEELLOAD_VCAN_TESTS)
    return()
  endif()
  if(NOT ARG_WORKING_DIRECTORY)
    set(ARG_WORKING_DIRECTORY "${CMAKE_BINARY_DIR}")
  endif()
  if(NOT ARG_OUT)
    set(ARG_OUT "${CMAKE_BINARY_DIR}")
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT ${WHEELLOAD_VM_TIMEOUT})
  endif()
  set(opts --cache "${WHEELLOAD_VM_CACHE_DIR}" --out "${ARG_OUT}" --timeout ${ARG_TIMEOUT})
  foreach(e IN LISTS ARG_ENV)
    list(APPEND opts --env "${e}")
  endforeach()
  if(ARG_CLASSIC_CAN)
    list(APPEND opts --classic-can)
  endif()
  add_test(NAME ${ARG_NAME}
    COMMAND "${WHEELLOAD_VM_RUNNER}" ${opts} -- ${ARG_COMMAND}
    WORKING_DIRECTORY "${ARG_WORKING_DIRECTORY}")
  math(EXPR ctest_timeout "${ARG_TIMEOUT} + 300")
  set(labels vcan ${ARG_LABELS})
  list(REMOVE_DUPLICATES labels)
  set_tests_properties(${ARG_NAME} PROPERTIES
    LABELS "${labels}"
    TIMEOUT ${ctest_timeout}
    # A TCG guest keeps one host core busy; two guests at once on a 2-core machine starve each
    # other's real-time tools (candump, canplayer), so they run one at a time.
    PROCESSORS 1
    RUN_SERIAL TRUE)
  if(ARG_PROPERTIES)
    set_tests_properties(${ARG_NAME} PROPERTIES ${ARG_PROPERTIES})
  endif()
endfunction()

if(NOT WHEELLOAD_VCAN_TESTS)
  message(STATUS "vcan: SocketCAN VM tests disabled (WHEELLOAD_VCAN_TESTS=OFF)")
  return()
endif()
find_program(WHEELLOAD_QEMU_X86 qemu-system-x86_64)
if(NOT WHEELLOAD_QEMU_X86)
  message(STATUS "vcan: qemu-system-x86_64 not found: the vcan tests will fail until "
    "tests/vcan/install-deps.sh is run (or configure with -DWHEELLOAD_VCAN_TESTS=OFF)")
endif()

# Smoke test of the VM itself: vcan devices, candump -l / cansend, python-can. Its candump log
# lands in vcan-out/smoke; vcan_smoke_host then checks from the host that the file is there.
set(smoke_out "${CMAKE_BINARY_DIR}/vcan-out/smoke")
wheelload_add_vcan_test(NAME vcan_smoke
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh"
  OUT "${smoke_out}"
  TIMEOUT 600
  PROPERTIES FIXTURES_SETUP vcan_smoke_log)
add_test(NAME vcan_smoke_host
  COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh" --verify-host "${smoke_out}")
set_tests_properties(vcan_smoke_host PROPERTIES
  LABELS vcan
  TIMEOUT 60
  FIXTURES_REQUIRED vcan_smoke_log)

# The firmware over a real SocketCAN vcan0 (issue 3): accuracy over the bus against the
# in-process run, the capture decoded against wheelload.dbc, and malformed frames from cansend.
if(TARGET wheelload-ecu AND TARGET wheelload-sim)
  foreach(case accuracy malformed)
    file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/vcan-out/ecu-${case})
    wheelload_add_vcan_test(NAME vcan_ecu_${case}
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ecu_over_vcan.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin
              ${CMAKE_BINARY_DIR}/vcan-out/ecu-${case} ${case}
      OUT ${CMAKE_BINARY_DIR}/vcan-out/ecu-${case})
  endforeach()
endif()

# The shared hal::CanBus contract (tests/contract/can_bus_contract.hpp) on two SocketCanBus on
# vcan0, then wheelload-socketcan-check's own SocketCAN checks (stamps on both clocks, error
# frames from the kernel, CAN FD frames kept out, open errors, the interface going down and,
# last, being deleted: kClosed).
if(TARGET wheelload-socketcan-check)
  wheelload_add_vcan_test(NAME vcan_socketcan_contract
    COMMAND $<TARGET_FILE:wheelload-socketcan-check> --down-test --remove-test vcan0
    TIMEOUT 300
    PROPERTIES SKIP_RETURN_CODE 77)
endif()

# CAN FD over vcan0 (MTU 72) between can-utils and the project's backends (issue 16): cansend's
# FD frames received by SocketCanBus, SocketCanBus's frames logged by candump -L and read back
# by the log reader (tests/vcan/fd_round_trip.sh; about 15 s).
if(TARGET wheelload-can-io)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/vcan-out/fd)
  wheelload_add_vcan_test(NAME vcan_fd_round_trip
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fd_round_trip.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_BINARY_DIR}/vcan-out/fd
    OUT ${CMAKE_BINARY_DIR}/vcan-out/fd
    TIMEOUT 300)
endif()

# Bus load of each profile on vcan0 measured with can-utils' canbusload against the computed
# unstuffed / worst-case figures (issue 16; tests/vcan/bus_load.sh, about 40 s in the guest).
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/vcan-out/bus-load)
wheelload_add_vcan_test(NAME vcan_bus_load
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bus_load.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/vcan-out/bus-load
  OUT ${CMAKE_BINARY_DIR}/vcan-out/bus-load
  TIMEOUT 300)

# J1939-73 diagnostics read by the kernel's own J1939 stack (issue 17; tests/vcan/dm1_over_j1939.py,
# about 20 s in the guest): wheelload-ecu with only CCVS fed sends DM1 over TP.BAM, which a
# CAN_J1939 socket receives reassembled and decodes to the missing inputs; DM2 and DM11 requested
# over the kernel stack.
if(TARGET wheelload-ecu)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/vcan-out/dm1-j1939)
  wheelload_add_vcan_test(NAME vcan_dm1_j1939
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dm1_over_j1939.py ${CMAKE_BINARY_DIR}/bin
            ${CMAKE_BINARY_DIR}/vcan-out/dm1-j1939
    OUT ${CMAKE_BINARY_DIR}/vcan-out/dm1-j1939
    TIMEOUT 300
    LABELS vm)
endif()
