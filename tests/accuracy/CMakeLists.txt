# Regression guard on accuracy: a few short cells of the accuracy matrix, checked against the
# figures docs/results.md documents for them (scripts/accuracy-matrix.py writes both).
wheelload_tier_tests()  # cost labels: cmake/test_tiers.cmake
add_test(NAME accuracy_guard
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/accuracy_guard.py $<TARGET_FILE:wheelload-sim>
          ${PROJECT_SOURCE_DIR}/docs/results.md ${CMAKE_CURRENT_SOURCE_DIR}/guard_cells.json)
set_tests_properties(accuracy_guard PROPERTIES LABELS accuracy TIMEOUT 120)

# The baselines and the chattering measure the comparison rests on (fast: label unit).
add_executable(test_baselines test_baselines.cpp)
target_link_libraries(test_baselines PRIVATE wheelload_baselines wheelload_harness GTest::gtest_main)
wheelload_warnings(test_baselines)
wheelload_gtest_labels(baseline_labels slow)
gtest_discover_tests(test_baselines PROPERTIES LABELS "${baseline_labels}" DISCOVERY_TIMEOUT 60)
