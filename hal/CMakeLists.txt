# Hardware abstraction layer: interfaces in hal/include, one folder per backend.
foreach(backend memory socketcan candump_log mcu)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${backend}/CMakeLists.txt)
    add_subdirectory(${backend})
  endif()
endforeach()
