# The Moving AI oracle check and the baselines' unit tests (host only: host_sim builds there).
# Written out instead of cella_add_gtest() for two things: the oracle executable gets its own
# label (baselines_oracle: `ctest -L baselines_oracle`, or `-LE oracle` to skip it while iterating), and its large 2-D files
# (every one of their problems is checked) need more than the preset's 600 s on a loaded box.
if(TARGET cella_baselines)
  foreach(t IN ITEMS baselines_test baselines_oracle_test)
    if(t STREQUAL baselines_test)
      add_executable(${t} baselines_test.cpp online_test.cpp hybrid_test.cpp)
      set(labels baselines)
    else()
      add_executable(${t} oracle_test.cpp)
      set(labels baselines_oracle)
    endif()
    target_link_libraries(${t} PRIVATE cella_test_support GTest::gtest_main cella_baselines)
    target_compile_definitions(${t} PRIVATE CELLA_SHARED_DIR="${CELLA_SHARED_DIR}")
    gtest_discover_tests(${t} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
      PROPERTIES LABELS "${labels}" TIMEOUT 3600)
  endforeach()
endif()
