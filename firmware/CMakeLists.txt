# firmware/ sees Eigen and the freestanding parts of the C++ standard library, nothing else.
# The layering test (tests/layering) checks that no file here includes an OS or I/O header.
add_library(wheelload_observer INTERFACE)
add_library(wheelload::observer ALIAS wheelload_observer)
target_include_directories(wheelload_observer INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/observer/include)
target_link_libraries(wheelload_observer INTERFACE wheelload::eigen)
target_compile_features(wheelload_observer INTERFACE cxx_std_17)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt)
  add_subdirectory(app)
endif()
