# Every test carries one cost label besides its kind (unit, cli, protocol, replay, ...), so a
# developer can run what fits the moment (README, "Running tests"):
#   fast      in-process and command-line tests: well under a minute together (the `dev` preset)
#   slow      full plant runs, fault matrices, accuracy guards
#   vm        real SocketCAN in the QEMU guest (tests/vcan)
#   target    Cortex-M images under qemu-system-arm (tests/target, MCU builds)
#   fuzz      the libFuzzer targets (build-fuzz)
#   sanitize  added to every test of a -DWHEELLOAD_SANITIZE=ON build (build-asan)
# A test is labelled where it is defined when it is slow (gtest executables: through
# wheelload_gtest_labels); every folder that defines tests calls wheelload_tier_tests() once, and
# at the end of that folder the rest get their tier from their kind.

# The label for gtest_discover_tests(... PROPERTIES LABELS ...): discovered tests are created at
# test time and GoogleTest's module flattens a list of labels there, so kind and tier go into one
# label, "unit-fast" (ctest -L takes a regular expression: -L unit and -L fast both select it).
function(wheelload_gtest_labels out_var tier)
  set(label unit-${tier})
  if(WHEELLOAD_SANITIZE)
    string(APPEND label -sanitize)
  endif()
  set(${out_var} "${label}" PARENT_SCOPE)
endfunction()

# The tier of the tests defined in the calling folder (run when the folder is done, since CMake
# sets test properties only in the folder that defined the test).
macro(wheelload_tier_tests)
  cmake_language(DEFER CALL wheelload_label_test_tiers_here)
endmacro()

function(wheelload_label_test_tiers_here)
  get_property(tests DIRECTORY PROPERTY TESTS)
  foreach(t IN LISTS tests)
    get_test_property(${t} LABELS labels)
    if(NOT labels)
      set(labels "")
    endif()
    set(tier "")
    foreach(known slow vm target fuzz)
      if(known IN_LIST labels)
        set(tier ${known})
      endif()
    endforeach()
    if(NOT tier)
      if("vcan" IN_LIST labels)
        set(tier vm)
      elseif("accuracy" IN_LIST labels)
        set(tier slow)
      else()
        set(tier fast)
      endif()
      list(APPEND labels ${tier})
    endif()
    if(WHEELLOAD_SANITIZE AND NOT "sanitize" IN_LIST labels)
      list(APPEND labels sanitize)
    endif()
    set_tests_properties(${t} PROPERTIES LABELS "${labels}")
  endforeach()
endfunction()
