# Cortex-M4F (single-precision FPU); default board mps2-an386 (boards/).
# Use: cmake -S . -B build-m4f -DWHEELLOAD_HOST=OFF -DCMAKE_TOOLCHAIN_FILE=toolchain/cortex-m4f.cmake
set(WHEELLOAD_MCU_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16")
set(WHEELLOAD_MCU_TARGET_DEFAULT m4f)
set(WHEELLOAD_BOARD_DEFAULT mps2-an386)
include(${CMAKE_CURRENT_LIST_DIR}/arm-none-eabi-common.cmake)
