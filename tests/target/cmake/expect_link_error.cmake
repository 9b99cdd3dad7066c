# Builds a target that must NOT link and checks that the linker said why.
#
#   cmake -DBUILD_DIR=<dir> -DTARGET=<target> -DEXPECT_OUTPUT=<regex> -P expect_link_error.cmake
foreach(required BUILD_DIR TARGET EXPECT_OUTPUT)
  if(NOT DEFINED ${required})
    message(FATAL_ERROR "expect_link_error.cmake: -D${required}=... is required")
  endif()
endforeach()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${TARGET} -j1
  RESULT_VARIABLE result
  OUTPUT_VARIABLE output
  ERROR_VARIABLE output)
message("${output}")
if(result EQUAL 0)
  message(FATAL_ERROR "expect_link_error: ${TARGET} linked, but it must not")
endif()
if(NOT output MATCHES "${EXPECT_OUTPUT}")
  message(FATAL_ERROR "expect_link_error: ${TARGET} failed, but not with '${EXPECT_OUTPUT}'")
endif()
message("expect_link_error: ${TARGET} failed to link as expected")
