# Hardware abstraction layer: interfaces in hal/include (no OS headers), one folder per backend.
add_library(wheelload_hal INTERFACE)
add_library(wheelload::hal ALIAS wheelload_hal)
target_include_directories(wheelload_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

foreach(backend memory candump_log socketcan mcu)  # candump_log first: a socketcan tool uses it
  # Cross builds for a microcontroller get only the MCU port; the others need an OS.
  if(NOT WHEELLOAD_HOST AND NOT backend STREQUAL "mcu")
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${backend}/CMakeLists.txt)
    add_subdirectory(${backend})
  endif()
endforeach()
