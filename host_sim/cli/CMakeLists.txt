# What every command-line tool shares (docs/tools.md): one number-parsing rule, one exit-code
# scheme, --version, the check that no output overwrites an input, and excerpts of bad input.
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
# The version string: the project version and `git describe`, refreshed on every build (only
# rewritten when it changes, so nothing relinks for nothing).
set(wheelload_version_cpp ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_custom_target(wheelload_version_stamp
  COMMAND ${CMAKE_COMMAND} -DOUT=${wheelload_version_cpp} -DSRC=${PROJECT_SOURCE_DIR}
          -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/version_stamp.cmake
  BYPRODUCTS ${wheelload_version_cpp}
  COMMENT "wheelload version stamp" VERBATIM)
add_library(wheelload_host_cli STATIC src/numbers.cpp src/tool.cpp src/files.cpp ${wheelload_version_cpp})
add_dependencies(wheelload_host_cli wheelload_version_stamp)
add_library(wheelload::host_cli ALIAS wheelload_host_cli)
target_include_directories(wheelload_host_cli PUBLIC include)
target_link_libraries(wheelload_host_cli PUBLIC CLI11::CLI11 wheelload::host_common PRIVATE fmt::fmt)
wheelload_warnings(wheelload_host_cli)

# The firmware-running tools' shared options and counters JSON (wheelload/cli/ecu_options.hpp).
find_package(nlohmann_json 3 REQUIRED)
add_library(wheelload_ecu_cli STATIC src/ecu_options.cpp)
target_link_libraries(wheelload_ecu_cli PUBLIC wheelload_host_cli wheelload::app nlohmann_json::nlohmann_json)
wheelload_warnings(wheelload_ecu_cli)
