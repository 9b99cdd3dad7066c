# The firmware's entry points, one folder per platform: each adapts the ECU application
# (firmware/app) to a clock, a loop and a CAN backend (hal/), and nothing else lives here.
#   linux/  wheelload-ecu: SocketCAN and the monotonic clock (host Linux builds)
#   mcu/    ecu_firmware.elf: the bare-metal image for the Cortex-M boards (boards/)
if(WHEELLOAD_HOST)
  add_subdirectory(linux)
endif()
if(WHEELLOAD_MCU_TARGET)
  add_subdirectory(mcu)
endif()
