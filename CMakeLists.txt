cmake_minimum_required(VERSION 3.20)
project(wheelload VERSION 0.1.0 LANGUAGES C CXX)

# The firmware core is C++17 so that it builds with every Debian cross compiler we target.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(WHEELLOAD_HOST "Build the host side (simulator, tools, tests)" ON)
option(WHEELLOAD_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

# A rebuild after switching branches or presets costs seconds instead of minutes with ccache.
option(WHEELLOAD_CCACHE "Compile through ccache when it is installed" ON)
if(WHEELLOAD_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(WHEELLOAD_CCACHE_PROGRAM ccache)
  if(WHEELLOAD_CCACHE_PROGRAM)
    set(CMAKE_C_COMPILER_LAUNCHER ${WHEELLOAD_CCACHE_PROGRAM})
    set(CMAKE_CXX_COMPILER_LAUNCHER ${WHEELLOAD_CCACHE_PROGRAM})
  endif()
endif()

include(cmake/eigen_config.cmake)
include(cmake/warnings.cmake)
include(cmake/test_tiers.cmake)

if(WHEELLOAD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Firmware: the observer core (Eigen + freestanding std only) and, later, the application.
add_subdirectory(firmware)

# MCU builds (WHEELLOAD_HOST=OFF with toolchain/cortex-m*.cmake): the board's facts first
# (boards/<board>/board.cmake), then the tools that build and run images on it.
if(WHEELLOAD_MCU_TARGET)
  set(board_file ${PROJECT_SOURCE_DIR}/boards/${WHEELLOAD_BOARD}/board.cmake)
  if(NOT EXISTS ${board_file})
    message(FATAL_ERROR "WHEELLOAD_BOARD=${WHEELLOAD_BOARD}: no ${board_file}")
  endif()
  include(${board_file})
  if(NOT WHEELLOAD_BOARD_CORE STREQUAL WHEELLOAD_MCU_TARGET)
    message(FATAL_ERROR "board ${WHEELLOAD_BOARD} has a ${WHEELLOAD_BOARD_CORE} core, the toolchain builds for "
      "${WHEELLOAD_MCU_TARGET}")
  endif()
  find_program(WHEELLOAD_ARM_SIZE arm-none-eabi-size REQUIRED)
  find_program(WHEELLOAD_QEMU_SYSTEM_ARM qemu-system-arm)
  if(NOT WHEELLOAD_QEMU_SYSTEM_ARM)
    message(WARNING "qemu-system-arm not found; images build but no target tests run "
      "(toolchain/install-deps.sh installs it)")
  endif()
  include(cmake/mcu_image.cmake)
endif()

# The rooms (docs/architecture.md): hal/ the CAN bus interface and its backends; ports/ the
# firmware's entry points (Linux, MCU); host_sim/ the plant, tools and harness; tests/.
enable_testing()
add_subdirectory(hal)
add_subdirectory(ports)
if(WHEELLOAD_HOST)
  add_subdirectory(host_sim)
  add_subdirectory(tests)
  add_subdirectory(bench)
elseif(WHEELLOAD_MCU_TARGET)
  add_subdirectory(tests/target)
endif()

# One goal for a chosen list of targets (scripts/lib/test_targets.sh, wheelload_build_selected):
# `cmake --build --target a b c` with the Makefile generator builds its goals one after another
# (the top-level Makefile is .NOTPARALLEL), so a list of test programs, each ending in one long
# compile of its own, left the second core idle for most of the sanitizer and aarch64 builds.
# A single target that depends on them all keeps -jN busy.
set(WHEELLOAD_SELECTED_TARGETS "" CACHE STRING "Targets the wheelload-selected target builds (empty: none)")
if(WHEELLOAD_SELECTED_TARGETS)
  add_custom_target(wheelload-selected)
  add_dependencies(wheelload-selected ${WHEELLOAD_SELECTED_TARGETS})
endif()
