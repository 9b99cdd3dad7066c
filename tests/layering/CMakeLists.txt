# The architecture as a test: firmware/ never sees an OS header, a host header or the heap.
add_test(NAME layering_firmware COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(layering_firmware PROPERTIES LABELS unit)
# And the check itself can fail: a planted Linux include in a copy of firmware/ is caught.
add_test(NAME layering_check_catches_a_leak
  COMMAND bash -c "d=$(mktemp -d) && mkdir -p $d/firmware/x $d/hal/include && echo '#include <linux/can.h>' > $d/firmware/x/leak.hpp && ! ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh $d; rc=$?; rm -rf $d; exit $rc")
set_tests_properties(layering_check_catches_a_leak PROPERTIES LABELS unit)
