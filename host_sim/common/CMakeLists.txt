# Header-only pieces every host library and test may use: the one deterministic random source.
add_library(wheelload_host_common INTERFACE)
add_library(wheelload::host_common ALIAS wheelload_host_common)
target_include_directories(wheelload_host_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(wheelload_host_common INTERFACE cxx_std_17)
