# Source-tree checks, on the host only: the layering rule, clang-format, clang-tidy on core.
if(CELLA_PLATFORM STREQUAL "linux" AND NOT CMAKE_CROSSCOMPILING AND NOT CELLA_SANITIZE)
  add_test(NAME lint_layering COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-layering)
  add_test(NAME lint_format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-format)
  add_test(NAME lint_tidy_core COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check-tidy ${CMAKE_BINARY_DIR})
  set_tests_properties(lint_layering lint_format lint_tidy_core PROPERTIES LABELS lint TIMEOUT 600)
endif()
