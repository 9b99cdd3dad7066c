# firmware/ sees Eigen, hal/include and the freestanding parts of the C++ standard library,
# nothing else. tests/layering checks that no file here includes an OS or I/O header.
add_library(wheelload_observer INTERFACE)
add_library(wheelload::observer ALIAS wheelload_observer)
target_include_directories(wheelload_observer INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/observer/include)
target_link_libraries(wheelload_observer INTERFACE wheelload::eigen)
target_compile_features(wheelload_observer INTERFACE cxx_std_17)

# The protocol table and its codec: shared by the firmware and the host tools.
add_library(wheelload_protocol INTERFACE)
add_library(wheelload::protocol ALIAS wheelload_protocol)
target_include_directories(wheelload_protocol INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/protocol/include)
target_compile_features(wheelload_protocol INTERFACE cxx_std_17)
# The tables' texts (names, units, comments, DTC conditions) are the host's: an MCU image keeps
# only their numbers (protocol/table_text.hpp; about 12 KiB of flash on the M4F).
if(WHEELLOAD_MCU_TARGET)
  target_compile_definitions(wheelload_protocol INTERFACE WHEELLOAD_TABLE_TEXTS=0)
endif()

add_subdirectory(app)
# The Linux port (wheelload-ecu) needs hal/socketcan, which is configured after firmware/: it is
# added from the top level once hal/ is known.
