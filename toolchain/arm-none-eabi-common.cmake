# Shared part of the bare-metal Arm toolchain files (cortex-m4f.cmake, cortex-m7.cmake).
# The including file sets WHEELLOAD_MCU_CPU_FLAGS, WHEELLOAD_MCU_TARGET_DEFAULT and
# WHEELLOAD_BOARD_DEFAULT (a folder of boards/) first.
#
# Debian packages: gcc-arm-none-eabi, libnewlib-arm-none-eabi, libstdc++-arm-none-eabi-newlib
# (see toolchain/install-deps.sh).

set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
# There is no OS to link a test executable against (no startup file, no linker script yet), so
# CMake's compiler checks build a static library instead.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)

set(WHEELLOAD_MCU_TARGET ${WHEELLOAD_MCU_TARGET_DEFAULT} CACHE STRING
  "MCU core this build is for (m4f or m7); empty for host builds")
set(WHEELLOAD_BOARD ${WHEELLOAD_BOARD_DEFAULT} CACHE STRING
  "board of this build: a folder of boards/ (its board.cmake holds the board's facts)")

# Sections per function/object so that --gc-sections drops what the image does not reach;
# -fstack-usage writes a .su file next to every object (worst-case frame size per function).
set(_wheelload_common "${WHEELLOAD_MCU_CPU_FLAGS} -ffunction-sections -fdata-sections -fstack-usage")
# No exceptions or RTTI on the target; function-local statics need no guard (single core,
# statics are not first touched from interrupts).
set(_wheelload_cxx "-fno-exceptions -fno-rtti -fno-threadsafe-statics")

# Debug on the target means -Og: -O0 code is several times larger and slower, and it keeps
# Eigen's dynamic-size fallbacks (heap allocation) in fixed-size code, which the heap guard then
# refuses at link time (see hal/mcu/heap_guard.cpp).
set(CMAKE_C_FLAGS_DEBUG_INIT "-Og -g")
set(CMAKE_CXX_FLAGS_DEBUG_INIT "-Og -g")

set(CMAKE_C_FLAGS_INIT "${_wheelload_common}")
set(CMAKE_CXX_FLAGS_INIT "${_wheelload_common} ${_wheelload_cxx}")
set(CMAKE_ASM_FLAGS_INIT "${WHEELLOAD_MCU_CPU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${WHEELLOAD_MCU_CPU_FLAGS} -Wl,--gc-sections")

# Libraries and headers come only from the cross toolchain; programs (qemu, size) from the host.
set(CMAKE_FIND_ROOT_PATH /usr/lib/arm-none-eabi)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# Eigen is header-only and the same for every architecture, so the host's Debian copy
# (libeigen3-dev) serves the cross build. Pointing Eigen3_DIR at its package config makes
# find_package(Eigen3 NO_MODULE) in cmake/eigen_config.cmake find it without opening the
# package search to the host's other (x86-64) packages.
set(Eigen3_DIR /usr/share/eigen3/cmake CACHE PATH "Eigen3Config.cmake of the host's libeigen3-dev")
