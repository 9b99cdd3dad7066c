# Arm MPS2+ FPGA image AN500: a Cortex-M7 with the double-precision FPU, as qemu-system-arm
# emulates it. Included for MCU builds with WHEELLOAD_BOARD=mps2-an500 (the default of
# toolchain/cortex-m7.cmake). Every fact about the board lives here.
set(WHEELLOAD_BOARD_CORE m7)
set(WHEELLOAD_QEMU_MACHINE mps2-an500)
# The same two areas of the memory map as mps2-an386 (boards/mps2/mps2.ld says which).
set(WHEELLOAD_BOARD_LINKER_SCRIPT ${CMAKE_CURRENT_LIST_DIR}/../mps2/mps2.ld)
set(WHEELLOAD_QEMU_INSTRUCTIONS_PER_TICK 40)
