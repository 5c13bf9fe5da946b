# The documentation's checks, host only. readme_example builds README.md's usage example under
# the firmware's warning rules and runs it (it must arrive); readme_example_matches checks that
# README.md shows the file unchanged; benchmarks_md_generator runs the BENCHMARKS.md generator
# on canned results.
if(CELLA_PLATFORM STREQUAL "linux" AND NOT CMAKE_CROSSCOMPILING)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_executable(readme_example readme_example.cpp)
  target_link_libraries(readme_example PRIVATE cella_core cella_firmware_flags)
  add_test(NAME readme_example COMMAND readme_example)
  add_test(NAME readme_example_matches
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check-readme-example
                   ${PROJECT_SOURCE_DIR}/README.md ${CMAKE_CURRENT_SOURCE_DIR}/readme_example.cpp)
  add_test(NAME benchmarks_md_generator
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test-benchmarks-md ${PROJECT_SOURCE_DIR})
  set_tests_properties(readme_example readme_example_matches benchmarks_md_generator
                       PROPERTIES LABELS "readme;docs" TIMEOUT 120)
endif()
