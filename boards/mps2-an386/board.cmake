# Arm MPS2+ FPGA image AN386: a Cortex-M4F (single-precision FPU), as qemu-system-arm emulates it.
# Included by the top-level CMakeLists.txt for MCU builds with WHEELLOAD_BOARD=mps2-an386 (the
# default of toolchain/cortex-m4f.cmake). Every fact about the board lives here.
set(WHEELLOAD_BOARD_CORE m4f)                 # the toolchain file's WHEELLOAD_MCU_TARGET must match
set(WHEELLOAD_QEMU_MACHINE mps2-an386)         # qemu-system-arm -M
# Memory map: code from 0x00000000, data from 0x20000000 (boards/mps2/mps2.ld, both MPS2 boards).
set(WHEELLOAD_BOARD_LINKER_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/../mps2/mps2.ld)
# SysTick ticks once per this many instructions under `-icount shift=0` (25 MHz system clock;
# hal/mcu/include/wheelload/hal/mcu/cycle_counter.hpp, facts checked with a 300,200-instruction loop).
set(WHEELLOAD_QEMU_INSTRUCTIONS_PER_TICK 40)
