# The checks' own tests: the source checks, check-no-heap and run-suites' summary fail (or count
# a skip) when their tool, input or peer is missing, instead of passing. Host preset only.
if(CELLA_PLATFORM STREQUAL "linux" AND NOT CMAKE_CROSSCOMPILING AND NOT CELLA_SANITIZE)
  # Not a ctest test itself: test-run-suites-summary runs it in a ctest project of its own.
  add_executable(tooling_skip_probe skip_probe.cpp)
  target_link_libraries(tooling_skip_probe PRIVATE GTest::gtest_main)

  add_test(NAME tooling_lint_checks_fail_blind
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test-lint-checks ${CMAKE_BINARY_DIR})
  add_test(NAME tooling_check_no_heap_fails_blind COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test-check-no-heap)
  add_test(NAME tooling_run_suites_counts_skips
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test-run-suites-summary ${CMAKE_BINARY_DIR}
                   $<TARGET_FILE:tooling_skip_probe>)
  set_tests_properties(tooling_lint_checks_fail_blind tooling_check_no_heap_fails_blind
                       tooling_run_suites_counts_skips PROPERTIES LABELS "tooling;lint" TIMEOUT 300)
  set_tests_properties(tooling_check_no_heap_fails_blind PROPERTIES SKIP_RETURN_CODE 77)
endif()
