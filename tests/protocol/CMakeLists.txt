# Protocol artefacts and the DBC <-> codec agreement (label `protocol`):
#   protocol_dbc_current, protocol_docs_current  the committed wheelload.dbc and
#       docs/protocol-frames.md are what wheelload-dbc generates from protocol_table.hpp now
#   protocol_dbc_agrees_with_codec  frames encoded by the C++ codec (encode_samples) decode, with
#       the committed DBC read by canmatrix (Debian python3-canmatrix, through dbc_decode.py,
#       which adds the J1939 not-available/error codes canmatrix does not know), to the encoded values
#   protocol_dbc_decode_*  the decoder's handling of frames the DBC does not describe and of
#       malformed candump lines (file, line and fault named; --strict stops at the first)
#   protocol_wheelload_dbc_cli  wheelload-dbc's --check advice and --out guards
# Regenerate the artefacts with: cmake --build <build> --target protocol-artefacts
wheelload_tier_tests()  # cost labels: cmake/test_tiers.cmake
if(NOT TARGET wheelload-dbc OR NOT TARGET wheelload::protocol)
  message(STATUS "tests/protocol: skipped (wheelload-dbc or wheelload::protocol is not built)")
  return()
endif()

set(WHEELLOAD_DBC ${PROJECT_SOURCE_DIR}/firmware/protocol/wheelload.dbc)
set(WHEELLOAD_FRAMES_MD ${PROJECT_SOURCE_DIR}/docs/protocol-frames.md)

add_test(NAME protocol_dbc_current COMMAND wheelload-dbc --dbc --check ${WHEELLOAD_DBC})
add_test(NAME protocol_docs_current COMMAND wheelload-dbc --markdown --check ${WHEELLOAD_FRAMES_MD})

add_executable(protocol_encode_samples encode_samples.cpp)
target_link_libraries(protocol_encode_samples PRIVATE wheelload::protocol wheelload::host_common)
wheelload_warnings(protocol_encode_samples)

# canmatrix (python3-canmatrix) is packaged for Debian's interpreter only, /usr/bin/python3 (the python3 first on PATH here may be another one):
# not the python3 on PATH.
set(WHEELLOAD_DEBIAN_PYTHON /usr/bin/python3 CACHE FILEPATH "Debian's python3, which has python3-canmatrix")
set(samples ${CMAKE_CURRENT_BINARY_DIR}/samples)
add_test(NAME protocol_encode_samples
  COMMAND protocol_encode_samples ${samples}.log ${samples}.csv ${samples}-unknown.log)
set_tests_properties(protocol_encode_samples PROPERTIES FIXTURES_SETUP protocol_samples)

add_test(NAME protocol_dbc_agrees_with_codec
  COMMAND ${WHEELLOAD_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dbc_decode.py
          --dbc ${WHEELLOAD_DBC} --log ${samples}.log --strict --expect ${samples}.csv)
# The decoder matches by PGN: a CCVS frame from another source decodes, the others do not.
add_test(NAME protocol_dbc_decode_reports_unknown
  COMMAND ${WHEELLOAD_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dbc_decode.py
          --dbc ${WHEELLOAD_DBC} --log ${samples}-unknown.log --summary)
set_tests_properties(protocol_dbc_decode_reports_unknown PROPERTIES
  PASS_REGULAR_EXPRESSION "4 frames, 1 decoded, 3 not decoded\nCCVS: 1 frames, source addresses 0x17")
# --strict: exit status 1 and the reason, at the first frame it cannot decode.
add_test(NAME protocol_dbc_decode_strict_fails_on_unknown
  COMMAND sh -c "\"$0\" \"$1\" --dbc \"$2\" --log \"$3\" --strict; echo \"exit status $?\""
          ${WHEELLOAD_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dbc_decode.py ${WHEELLOAD_DBC} ${samples}-unknown.log)
set_tests_properties(protocol_dbc_decode_strict_fails_on_unknown PROPERTIES
  PASS_REGULAR_EXPRESSION "frame 1 [^\n]*cannot decode: no message with PGN 0x0FF99 in the DBC\nexit status 1")

# Malformed candump lines: one line each naming file, line and fault, never a traceback.
add_test(NAME protocol_dbc_decode_malformed
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dbc_decode_malformed.sh ${WHEELLOAD_DEBIAN_PYTHON}
          ${CMAKE_CURRENT_SOURCE_DIR}/dbc_decode.py ${WHEELLOAD_DBC} ${CMAKE_CURRENT_BINARY_DIR}/malformed)
# wheelload-dbc --check's advice names the right kind; --out refuses a folder, keeps its
# temporary file beside the target.
add_test(NAME protocol_wheelload_dbc_cli
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/wheelload_dbc_cli.sh $<TARGET_FILE:wheelload-dbc> ${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/dbc-cli)

set_tests_properties(protocol_dbc_current protocol_docs_current protocol_encode_samples
  protocol_dbc_agrees_with_codec protocol_dbc_decode_reports_unknown protocol_dbc_decode_strict_fails_on_unknown
  protocol_dbc_decode_malformed
  PROPERTIES LABELS protocol TIMEOUT 60)
# A shell script that starts wheelload-dbc itself: a command-line test (label cli), which the
# aarch64 cross build does not run (scripts/build-aarch64.sh: no binfmt_misc in containers).
set_tests_properties(protocol_wheelload_dbc_cli PROPERTIES LABELS cli TIMEOUT 60)
set_tests_properties(protocol_dbc_agrees_with_codec protocol_dbc_decode_reports_unknown
  protocol_dbc_decode_strict_fails_on_unknown PROPERTIES FIXTURES_REQUIRED protocol_samples)
# It starts Python some 36 times (about 15 s): slow.
set_tests_properties(protocol_dbc_decode_malformed PROPERTIES LABELS "protocol;slow")

# Bus load (issue 16): protocol/bus_load.hpp's frame bit counts against an independent bit-level
# frame builder (CRC-15 / CRC-17 / CRC-21, dynamic and fixed stuffing, real frames and the
# worst-case pattern).
add_executable(protocol_frame_bits_table frame_bits_table.cpp)
target_link_libraries(protocol_frame_bits_table PRIVATE wheelload::protocol)
wheelload_warnings(protocol_frame_bits_table)
add_test(NAME protocol_frame_bits_builder
  COMMAND ${WHEELLOAD_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/can_frame_bits.py ${CMAKE_CROSSCOMPILING_EMULATOR}
          $<TARGET_FILE:protocol_frame_bits_table>)
set_tests_properties(protocol_frame_bits_builder PROPERTIES LABELS protocol TIMEOUT 120)
