# Pieces every host library and test may use: the one deterministic random source, the excerpt
# of bad input for messages (header-only), and the one atomic file writer (wheelload_host_io).
add_library(wheelload_host_common INTERFACE)
add_library(wheelload::host_common ALIAS wheelload_host_common)
target_include_directories(wheelload_host_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(wheelload_host_common INTERFACE cxx_std_17)

# The one atomic file writer of the host tools (wheelload/common/atomic_file.hpp).
add_library(wheelload_host_io STATIC src/atomic_file.cpp)
add_library(wheelload::host_io ALIAS wheelload_host_io)
target_link_libraries(wheelload_host_io PUBLIC wheelload_host_common)
wheelload_warnings(wheelload_host_io)
