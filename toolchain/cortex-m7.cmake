# Cortex-M7 with the double-precision FPU (fpv5-d16); default board mps2-an500 (boards/).
# Use: cmake -S . -B build-m7 -DWHEELLOAD_HOST=OFF -DCMAKE_TOOLCHAIN_FILE=toolchain/cortex-m7.cmake
set(WHEELLOAD_MCU_CPU_FLAGS "-mcpu=cortex-m7 -mthumb -mfloat-abi=hard -mfpu=fpv5-d16")
set(WHEELLOAD_MCU_TARGET_DEFAULT m7)
set(WHEELLOAD_BOARD_DEFAULT mps2-an500)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
