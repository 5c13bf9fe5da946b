# Fault injection through the closed loop, checked at the wire (host_sim/faults), and the
# regression tests of inputs the fuzzers found (tests/fuzz/corpus/*/regression-*).
if(TARGET cella_faults)
  cella_add_gtest(faults_test SOURCES faults_test.cpp LIBS cella_faults LABELS faults)
  set_source_files_properties(faults_test.cpp PROPERTIES COMPILE_OPTIONS "-fexceptions;-frtti")
endif()
if(TARGET cella_monte_carlo)
  cella_add_gtest(monte_carlo_test SOURCES monte_carlo_test.cpp LIBS cella_monte_carlo LABELS faults)
  set_source_files_properties(monte_carlo_test.cpp PROPERTIES COMPILE_OPTIONS "-fexceptions;-frtti")
endif()
if(NOT CELLA_PLATFORM STREQUAL "cortex_m")
  cella_add_gtest(fuzz_regressions_test SOURCES fuzz_regressions_test.cpp LIBS cella_core LABELS faults)
endif()
