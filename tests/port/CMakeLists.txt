# Port layer tests: the sim implementations everywhere they build; on Linux the termios serial
# on a real pty pair (label serial) and SocketCAN inside an emulated Debian kernel (label
# socketcan, host preset).
if(CELLA_PLATFORM STREQUAL "cortex_m")
  return()
endif()
cella_add_gtest(port_sim_test SOURCES sim_test.cpp LIBS cella_port_sim LABELS port)
