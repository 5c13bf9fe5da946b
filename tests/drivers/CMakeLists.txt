# Driver tests: protocol vectors (label protocol-vectors), parsers under garbage, the offboard
# link against a simulated autopilot, and independent peers (node-mavlink, can-utils).
if(CELLA_PLATFORM STREQUAL "cortex_m")
  return()
endif()

cella_add_gtest(drivers_vectors_test
  SOURCES mavlink_vectors_test.cpp
  LIBS cella_drivers LABELS "drivers;protocol-vectors")
target_sources(drivers_vectors_test PRIVATE can_vectors_test.cpp)
