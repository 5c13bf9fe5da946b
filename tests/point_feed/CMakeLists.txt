# The UDP depth-point datagram format (drivers/include/cella/drivers/point_feed.hpp).
if(NOT CELLA_PLATFORM STREQUAL "cortex_m")
  cella_add_gtest(point_feed_test SOURCES point_feed_test.cpp LIBS cella_drivers LABELS drivers)
endif()
