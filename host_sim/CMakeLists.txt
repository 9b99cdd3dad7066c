# Host side: the plant simulator (the truth), road and sensor models, scenario files and the
# command-line tools. Nothing in firmware/ may depend on anything here.
foreach(part common cli vehicle calibration road plant scenario harness baselines tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
