# SHA-256 and MAVLink 2 message signing (drivers/include/cella/drivers/mavlink_signing.hpp).
if(NOT CELLA_PLATFORM STREQUAL "cortex_m")
  cella_add_gtest(signing_test SOURCES signing_test.cpp LIBS cella_drivers LABELS "drivers;security")
endif()
