find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
add_executable(wheelload-sim wheelload_sim.cpp)
target_link_libraries(wheelload-sim PRIVATE wheelload_harness wheelload::app wheelload_scenario wheelload_road CLI11::CLI11 fmt::fmt)
wheelload_warnings(wheelload-sim)
set_target_properties(wheelload-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# wheelload-dbc: the DBC and the docs' frame table, generated from the protocol table.
add_executable(wheelload-dbc wheelload_dbc.cpp)
if(TARGET wheelload::protocol)
  target_link_libraries(wheelload-dbc PRIVATE wheelload::protocol)
else()
  target_include_directories(wheelload-dbc PRIVATE ${PROJECT_SOURCE_DIR}/firmware/protocol/include)
endif()
target_link_libraries(wheelload-dbc PRIVATE CLI11::CLI11 fmt::fmt)
wheelload_warnings(wheelload-dbc)
set_target_properties(wheelload-dbc PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Rewrites the committed artefacts in the source tree (firmware/protocol/wheelload.dbc,
# docs/protocol-frames.md) after a change to the protocol table.
add_custom_target(protocol-artefacts
  COMMAND wheelload-dbc --dbc --out ${PROJECT_SOURCE_DIR}/firmware/protocol/wheelload.dbc
  COMMAND wheelload-dbc --markdown --out ${PROJECT_SOURCE_DIR}/docs/protocol-frames.md
  DEPENDS wheelload-dbc
  COMMENT "Regenerating firmware/protocol/wheelload.dbc and docs/protocol-frames.md"
  VERBATIM)
