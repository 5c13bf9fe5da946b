# The Moving AI oracle check and the baselines' unit tests (host only: host_sim builds there).
# Written out instead of cella_add_gtest() for one property: the large 2-D files (every one of
# their problems is checked) need more than the preset's 600 s default on a loaded 2-core box.
if(TARGET cella_baselines)
  add_executable(baselines_test oracle_test.cpp baselines_test.cpp online_test.cpp)
  target_link_libraries(baselines_test PRIVATE cella_test_support GTest::gtest_main cella_baselines)
  target_compile_definitions(baselines_test PRIVATE CELLA_SHARED_DIR="${CELLA_SHARED_DIR}")
  gtest_discover_tests(baselines_test DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
    PROPERTIES LABELS baselines TIMEOUT 3000)
endif()
