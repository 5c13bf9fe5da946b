# Port layer tests: the sim implementations everywhere gtest runs; on Linux the POSIX clock,
# the termios serial on a real pty pair (label serial) and SocketCAN inside an emulated Debian
# kernel (label socketcan; tests/socketcan).
if(CELLA_PLATFORM STREQUAL "cortex_m")
  return()
endif()
cella_add_gtest(port_sim_test SOURCES sim_test.cpp LIBS cella_port_sim LABELS port)
cella_add_gtest(port_clock_test SOURCES posix_clock_test.cpp LIBS cella_port_linux LABELS port)
cella_add_gtest(serial_pty_test SOURCES serial_pty_test.cpp LIBS cella_port_linux LABELS serial)
