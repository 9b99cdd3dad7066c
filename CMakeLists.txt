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

include(cmake/eigen_config.cmake)
include(cmake/warnings.cmake)

if(WHEELLOAD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Firmware: the observer core (Eigen + freestanding std only) and, later, the application.
add_subdirectory(firmware)

# hal/ on both sides: host backends for host builds; on MCU builds (WHEELLOAD_HOST=OFF with
# toolchain/cortex-m*.cmake) hal/mcu, whose QEMU tests carry the ctest label `target`.
enable_testing()
add_subdirectory(hal)
if(WHEELLOAD_HOST)
  add_subdirectory(firmware/linux)
  add_subdirectory(host_sim)
  add_subdirectory(tests)
  add_subdirectory(bench)
endif()
