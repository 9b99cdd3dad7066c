# candump -l log files: line parser, reader, replay bus and writer (host builds only).
if(NOT WHEELLOAD_HOST)
  return()
endif()
add_library(wheelload_hal_candump_log STATIC
  candump_line.cpp
  candump_log_reader.cpp
  replay_can_bus.cpp
  candump_log_writer.cpp)
add_library(wheelload::hal_candump_log ALIAS wheelload_hal_candump_log)
target_include_directories(wheelload_hal_candump_log PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wheelload_hal_candump_log PUBLIC wheelload::hal PRIVATE wheelload::host_common)
target_compile_features(wheelload_hal_candump_log PUBLIC cxx_std_17)
wheelload_warnings(wheelload_hal_candump_log)
