# The firmware application: sees the observer, the protocol and hal/include only.
add_library(wheelload_app INTERFACE)
add_library(wheelload::app ALIAS wheelload_app)
target_include_directories(wheelload_app INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(wheelload_app INTERFACE wheelload::observer wheelload::protocol wheelload::hal)
