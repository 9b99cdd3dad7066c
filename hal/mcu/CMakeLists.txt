# The bare-metal Cortex-M4F / M7 platform: startup, heap guard, semihosting console, timing, stack
# measurement and the CAN controller boundary (with its loopback stand-in and the transmit-queue
# CanBus over it). Libraries only: the firmware image is ports/mcu, the self-tests tests/target,
# the board facts boards/. Built only when the toolchain file sets WHEELLOAD_MCU_TARGET.
if(NOT WHEELLOAD_MCU_TARGET)
  return()
endif()
if(NOT CMAKE_CROSSCOMPILING OR NOT CMAKE_SYSTEM_PROCESSOR STREQUAL "arm")
  message(FATAL_ERROR "hal/mcu: WHEELLOAD_MCU_TARGET=${WHEELLOAD_MCU_TARGET} needs an arm-none-eabi "
    "toolchain file (toolchain/cortex-m4f.cmake or toolchain/cortex-m7.cmake)")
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
